"""The library's error messages name parameters, never CLI options: a library used from Python
says ``parameter `geo_origin`: ...``, and the CLI (``cli.common.in_flags``, for every command)
turns that into the option the user typed, ``--geo-origin: ...``. The library layers' sources
are read with ast, so that no message naming an option can come back."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from antroute.cli import _parser
from antroute.cli.common import in_flags

PACKAGE = Path(__file__).resolve().parent.parent / "python" / "antroute"

#: The layers below the CLI and the server: their messages name parameters.
LIBRARY = ["api", "io", "flight", "viz", "experiments"]

#: A CLI option (``--geo-origin``), as a message would name it.
OPTION = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")
#: A whole command line quoted as such (``antroute export --geo-origin LAT,LON``): a hint about
#: what to run, not an option of the call that failed.
COMMAND_LINE = re.compile(r"antroute [a-z-]+(?: --?[a-z][\w-]*(?: [A-Z][A-Z0-9,:_]*)?)*")


def _strings(node: ast.AST) -> list[ast.Constant]:
    """Every string constant under ``node``, the literal parts of f-strings too."""
    return [n for n in ast.walk(node) if isinstance(n, ast.Constant) and isinstance(n.value, str)]


def _is_error_call(node: ast.AST) -> bool:
    """A call that makes an error: ``XError(...)``, ``scenario_error(...)``, ``_fail(...)``."""
    if not isinstance(node, ast.Call):
        return False
    f = node.func
    name = f.id if isinstance(f, ast.Name) else f.attr if isinstance(f, ast.Attribute) else ""
    return name.endswith(("Error", "_error")) or name == "_fail"


def options_named(source: str, filename: str = "<module>") -> list[tuple[int, str]]:
    """(line, text) of each string of ``source`` that names a CLI option where a message is
    made: in a ``raise``, in a call that makes an error, or any string that begins with an
    option (a label passed on into messages, as ``Scenario.from_json(text, "--geo-origin")``).
    A docstring is no message; a command line quoted whole (``antroute plan --json``) is allowed."""
    tree = ast.parse(source, filename)
    docstrings = {
        id(node.body[0].value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
        and node.body
        and isinstance(node.body[0], ast.Expr)
        and isinstance(node.body[0].value, ast.Constant)
    }
    in_messages = {
        id(c)
        for node in ast.walk(tree)
        if isinstance(node, ast.Raise) or _is_error_call(node)
        for c in _strings(node)
    }
    found = []
    for c in _strings(tree):
        if id(c) in docstrings:
            continue
        text = COMMAND_LINE.sub("", c.value)
        if (id(c) in in_messages and OPTION.search(text)) or OPTION.match(text):
            found.append((c.lineno, c.value))
    return sorted(found)


def library_modules() -> list[Path]:
    return sorted(p for layer in LIBRARY for p in (PACKAGE / layer).rglob("*.py"))


def test_no_library_message_names_a_cli_option():
    found = [
        f"{path.relative_to(PACKAGE)}:{line}: {text!r}"
        for path in library_modules()
        for line, text in options_named(path.read_text(), str(path))
    ]
    assert found == []


def test_the_scan_finds_an_option_in_a_raise_an_error_call_and_a_label():
    source = '''
"""A module about ``--pop-up`` (a docstring: allowed)."""
def f(x):
    """Reads ``--seeds``."""
    if x:
        raise ValueError(f"--seeds: must be at least 1, got {x}")
    if x is None:
        raise _fail("r.json", "x", "use --path lattice")
    load(x, "--geo-origin")
    e = DatabaseError("give another --out")
    raise ValueError("not a result of `antroute plan --json`")
'''
    assert [line for line, _ in options_named(source)] == [6, 8, 9, 10]


def _command(name: str):
    """The parser of the CLI command ``name``: its options' ``dest`` are parameter names."""
    sub = next(a for a in _parser()._actions if a.dest == "command")
    return sub.choices[name]


def _error(call):
    with pytest.raises(ValueError) as e:
        call()
    return e.value


def _pop_up():
    from antroute.flight import parse_pop_up

    parse_pop_up("at_km=4,center=2,radius=3")


def _dynamics():
    from antroute.flight.dynamics import parse_dynamics

    parse_dynamics("c172x")


def _look_ahead():
    from antroute.flight.dynamics import check_look_ahead

    check_look_ahead(-5.0)


def _seeds():
    from antroute.experiments.compare import compare

    compare("paper-two-adjusted", ["astar"], seeds=0)


def _planners():
    from antroute.experiments.compare import compare

    compare("paper-two-adjusted", [], seeds=1)


def _grid():
    from antroute.experiments.sweep import parse_grid

    parse_grid(["alpha"])


def _set():
    from antroute.experiments.sweep import parse_grid

    parse_grid(["alpha"], "set")


def _scheduler():
    from antroute.experiments.pools import scheduler_address

    scheduler_address("127.0.0.1:notaport")


def _max_deviation():
    from antroute.io.export import prepare

    prepare({"scenario": "r.json"}, source="r.json", max_deviation_m=-1.0)


def _path():
    from antroute.io.export import prepare

    prepare({"scenario": "r.json"}, source="r.json", path="straight")


def _geo_origin():
    from antroute.io.export import prepare

    prepare({"scenario": "r.json"}, source="r.json", geo_origin=[47.0])


@pytest.mark.parametrize(
    ("command", "call", "library", "cli"),
    [
        ("fly", _pop_up, "parameter `pop_up` 'at_km=4,center=2,radius=3': `center` takes 2 "
         "number(s), got 1", "--pop-up 'at_km=4,center=2,radius=3': `center` takes 2 number(s), "
         "got 1"),
        ("fly", _dynamics, "parameter `dynamics`: expected jsbsim:AIRCRAFT (e.g. jsbsim:c172x), "
         "got 'c172x'", "--dynamics: expected jsbsim:AIRCRAFT (e.g. jsbsim:c172x), got 'c172x'"),
        ("fly", _look_ahead, "parameter `look_ahead_m`: must be a positive number of metres, got "
         "-5.0", "--look-ahead-m: must be a positive number of metres, got -5.0"),
        ("compare", _seeds, "parameter `seeds`: must be a whole number of at least 1, got 0",
         "--seeds: must be a whole number of at least 1, got 0"),
        ("compare", _planners, "parameter `planners`: give at least one planner, e.g. "
         "aco,optimal", "--planners: give at least one planner, e.g. aco,optimal"),
        ("sweep", _grid, "parameter `grid`: expected NAME=V1,V2,..., got 'alpha'",
         "--grid: expected NAME=V1,V2,..., got 'alpha'"),
        ("sweep", _set, "parameter `set`: expected NAME=V1,V2,..., got 'alpha'",
         "--set: expected NAME=V1,V2,..., got 'alpha'"),
        ("sweep", _scheduler, "parameter `scheduler`: expected tcp://HOST:PORT with a port from 1 "
         "to 65535, got '127.0.0.1:notaport'", "--scheduler: expected tcp://HOST:PORT with a "
         "port from 1 to 65535, got '127.0.0.1:notaport'"),
        ("export", _max_deviation, "r.json: parameter `max_deviation_m`: must be in [0.1, 10000] "
         "metres, got -1.0", "r.json: --max-deviation-m: must be in [0.1, 10000] metres, got "
         "-1.0"),
        ("export", _path, "r.json: parameter `path`: must be lattice or trajectory, got "
         "'straight'", "r.json: --path: must be lattice or trajectory, got 'straight'"),
        ("export", _geo_origin, "r.json: parameter `geo_origin`: must be LAT,LON, two numbers, "
         "got [47.0]", "r.json: --geo-origin: must be LAT,LON, two numbers, got [47.0]"),
    ],
    ids=lambda v: v.__name__.strip("_") if callable(v) else None,
)  # fmt: skip
def test_the_library_names_the_parameter_and_the_cli_the_option(command, call, library, cli):
    error = _error(call)
    assert str(error) == library
    assert in_flags(error, _command(command)) == cli


def test_a_database_error_names_the_parameter_and_sweep_its_out_option(tmp_path):
    from antroute.experiments.sweep import open_db

    path = tmp_path / "not.db"
    path.write_text("not a database, but long enough to be read as one" * 100)
    error = _error(lambda: open_db(path))
    assert str(error).startswith(f"{path}: not a sweep database that can be written (")
    assert str(error).endswith("); give another parameter `db_path`")
    assert in_flags(error, _command("sweep")).endswith("); give another --out")


def test_a_name_no_option_of_the_command_sets_is_left_as_the_library_says():
    from antroute.errors import ParameterError

    error = ParameterError("parameter `fmt`: unknown format `x`")
    assert in_flags(error, _command("fly")) == "parameter `fmt`: unknown format `x`"


def test_a_reproduction_database_error_names_out_and_reproduce_its_out_option(tmp_path):
    from antroute.experiments.reproduce import reproduce

    (tmp_path / "results.sqlite").write_text("not a database, but long enough to be one" * 100)
    error = _error(lambda: reproduce(tmp_path, seeds=2, quick=True, workers=1))
    assert str(error).endswith("); give another parameter `out`")
    assert in_flags(error, _command("reproduce")).endswith("); give another --out")


#: A Rust string literal (escapes included), on a line that is not a comment.
RUST_STRING = re.compile(r'"((?:[^"\\]|\\.)*)"')


def test_no_engine_message_names_a_cli_option():
    found = [
        f"{path.relative_to(PACKAGE.parent.parent)}:{n}: {text!r}"
        for path in sorted((PACKAGE.parent.parent / "crates").glob("*/src/**/*.rs"))
        for n, line in enumerate(path.read_text().splitlines(), 1)
        if not line.lstrip().startswith("//")
        for text in RUST_STRING.findall(line.split(" // ")[0])
        if OPTION.search(COMMAND_LINE.sub("", text))
    ]
    assert found == []


def test_a_limit_of_the_certificate_names_certify_and_plan_its_option():
    from antroute.errors import LimitError

    error = LimitError(
        "a.toml: map.cells: planner `optimal` (the certificate, parameter `certify`) would need "
        "about 5.4 GiB"
    )
    error.path = "a.toml"
    assert in_flags(error, _command("plan")) == (
        "a.toml: map.cells: planner `optimal` (the certificate, --certify) would need about 5.4 GiB"
    )
