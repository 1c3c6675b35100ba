"""The error tree (antroute.errors): every error class of the package derives from one of the
engine's four, and the CLI maps those to exit 2 (bad input) or 3 (internal), and anything else,
a bug, to exit 3 with one line asking to report it (the traceback under --debug)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import antroute
from antroute import cli, errors
from antroute.cli import scenarios

PACKAGE = Path(antroute.__file__).parent


def error_classes() -> list[str]:
    """The dotted names of the exception classes the package defines (by their base's name)."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef) and node.name.endswith(("Error", "Refused")):
                rel = path.relative_to(PACKAGE.parent).with_suffix("")
                found.append(".".join(p for p in rel.parts if p != "__init__") + "." + node.name)
    return found


def test_every_error_class_of_the_package_derives_from_the_error_tree():
    import importlib

    roots = (errors.ScenarioError, errors.ParameterError, errors.LimitError, errors.InternalError)
    names = error_classes()
    assert "antroute.io.export.ExportError" in names
    outside = []
    for name in names:
        module, _, cls = name.rpartition(".")
        if not issubclass(getattr(importlib.import_module(module), cls), roots):
            outside.append(name)
    assert outside == []


def test_the_package_root_re_exports_the_error_tree():
    assert antroute.ScenarioError is errors.ScenarioError
    assert antroute.InternalError is errors.InternalError
    assert (errors.ScenarioError, errors.ParameterError, errors.LimitError) == errors.USER_ERRORS


def bug(args):
    raise ValueError("a bug, not bad input")


def test_a_bug_in_a_command_exits_3_with_one_line_asking_to_report_it(monkeypatch, capsys):
    monkeypatch.setattr(scenarios, "run", bug)
    assert cli.main(["scenarios"]) == cli.EXIT_INTERNAL == 3
    err = capsys.readouterr().err
    assert err == (
        "antroute: internal error: ValueError: a bug, not bad input; please report it "
        "(`antroute scenarios ... --debug` shows where)\n"
    )


def test_a_bug_under_debug_exits_3_with_its_traceback(monkeypatch, capsys):
    monkeypatch.setattr(scenarios, "run", bug)
    monkeypatch.setattr(cli, "_parser", _debug_parser(cli._parser))
    assert cli.main(["scenarios", "--debug"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("Traceback (most recent call last):")
    assert err.rstrip().endswith("ValueError: a bug, not bad input")


def _debug_parser(make):
    """The CLI's parser with --debug on `scenarios` too (it has no file to read)."""

    def parser():
        p = make()
        sub = next(a for a in p._actions if a.dest == "command")
        sub.choices["scenarios"].add_argument("--debug", action="store_true")
        return p

    return parser


@pytest.mark.parametrize(
    "error",
    [errors.ScenarioError("a.toml: map: bad"), errors.ParameterError("parameter `ants`: bad")],
)
def test_an_error_of_the_tree_is_bad_input_exit_2_in_one_line(monkeypatch, capsys, error):
    def refuse(args):
        raise error

    monkeypatch.setattr(scenarios, "run", refuse)
    assert cli.main(["scenarios"]) == 2
    assert capsys.readouterr().err == f"antroute: error: {error}\n"
