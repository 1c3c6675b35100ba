"""The error tree: every error antroute raises is one of the engine's four or derives from one.

The engine (``antroute._core``) defines them; this module re-exports them, gives each the place
attributes (``path``, ``line``, ``field``) that an error raised in Python may not know, and is
where the CLI learns what is bad input (exit 2) and what is a bug (exit 3).

- :class:`ScenarioError` (a ``ValueError``): an input file or scenario is malformed; the message
  names the file, the key and what is allowed.
- :class:`ParameterError` (a ``ValueError``): a parameter is out of range; it names the field.
- :class:`LimitError` (a ``ValueError``): a request is larger than a limit allows.
- :class:`InternalError` (a ``RuntimeError``): the engine broke one of its own invariants.

The Python layers' errors derive from these (``ExportError`` from ``ScenarioError``, and so on).

>>> issubclass(ScenarioError, ValueError), issubclass(InternalError, ValueError)
(True, False)
"""

from __future__ import annotations

from antroute._core import InternalError, LimitError, ParameterError, ScenarioError

# errors raised in Python (the geography, the CLI's own checks) may not know every part of their
# place: the class supplies None, so that `.path`, `.line` and `.field` always exist
for _cls in (ScenarioError, ParameterError, LimitError, InternalError):
    _cls.path = _cls.line = _cls.field = None
del _cls

#: The errors that report bad input (the CLI's exit code 2): every other exception is a bug.
USER_ERRORS: tuple[type[Exception], ...] = (ScenarioError, ParameterError, LimitError)

__all__ = ["USER_ERRORS", "InternalError", "LimitError", "ParameterError", "ScenarioError"]


def scenario_error(source: str, field: str | None, message: str) -> ScenarioError:
    """The ScenarioError of ``message`` about the key ``field`` (None for the whole input) of the
    file or preset ``source``, its text ``SOURCE: FIELD: MESSAGE`` and its place attributes set.

    >>> e = scenario_error("a.toml", "terrain.dem", "no such file")
    >>> str(e), e.path, e.field
    ('a.toml: terrain.dem: no such file', 'a.toml', 'terrain.dem')
    """
    err = ScenarioError(f"{source}: {field}: {message}" if field else f"{source}: {message}")
    err.path, err.field = source, field or None
    return err
