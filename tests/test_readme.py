"""The README's commands run as written, and no page of the documentation names an option that
the CLI does not have.

The README's ``sh`` blocks are the newcomer's walkthrough: they run here in order, in an empty
folder, as a shell would run them (``text`` blocks, such as the make targets, are shown only).
Every ``antroute COMMAND ... --option`` written in the README or the documentation's Markdown
pages must name an option of that command's parser, so a renamed or removed flag fails here.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

from antroute.cli import _parser

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = ROOT / "docs"
#: design notes of what is not built yet: their commands are proposals
DESIGNS = {DOCS / "design-multi-uav.md"}


def fenced_blocks(text: str, language: str) -> list[str]:
    """The bodies of the ```language blocks of a Markdown text, in order."""
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.S | re.M)


def readme_commands() -> list[str]:
    lines = []
    for block in fenced_blocks(README.read_text(encoding="utf-8"), "sh"):
        lines += [ln for ln in block.splitlines() if ln.strip() and not ln.startswith("#")]
    return lines


def test_readme_walkthrough_has_the_commands_a_newcomer_runs():
    commands = readme_commands()
    assert any(c.startswith("antroute plan paper-four-threats") for c in commands)
    assert any(c.startswith("antroute export") and "qgc-plan" in c for c in commands)
    assert any(c.startswith("antroute fly") and "--pop-up" in c for c in commands)


def test_readme_commands_run_as_written_in_an_empty_folder(tmp_path):
    bin_dir = Path(sys.executable).parent
    env = {**os.environ, "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}"}
    env["MPLBACKEND"] = "Agg"
    for command in readme_commands():
        done = subprocess.run(
            ["bash", "-c", command],
            cwd=tmp_path,
            env=env,
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert done.returncode == 0, f"{command}\n{done.stdout}\n{done.stderr}"
    for written in ["my.toml", "route.json", "route.png", "route.plan", "route.kml", "flight.gif"]:
        assert (tmp_path / written).stat().st_size > 0, written


def _subcommands() -> dict[str, set[str]]:
    parser = _parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    return {name: set(p._option_string_actions) for name, p in sub.choices.items()}


def _documented_invocations() -> list[tuple[str, str]]:
    """Every ``antroute ...`` command line of the README and the docs' Markdown pages."""
    found = []
    pages = [README, *sorted(DOCS.rglob("*.md"))]
    for page in pages:
        if "_build" in page.parts or "auto_examples" in page.parts or page in DESIGNS:
            continue
        text = page.read_text(encoding="utf-8")
        # command lines in code blocks (continued with a backslash) and in inline code
        joined = re.sub(r"\\\n\s*", " ", text)
        for m in re.finditer(r"(?:^|`)(antroute [a-z][^`\n]*)", joined, flags=re.M):
            found.append((page.relative_to(ROOT).as_posix(), m.group(1)))
    return found


def test_documented_command_lines_name_only_options_the_cli_has():
    options = _subcommands()
    stale = []
    for page, line in _documented_invocations():
        try:
            words = shlex.split(line.split("#")[0], posix=True)
        except ValueError:
            words = line.split()
        if len(words) < 2 or words[1] not in options:
            continue  # prose such as "antroute plans ..." or "antroute serve's page"
        known = options[words[1]] | {"--help", "-h"}
        for word in words[2:]:
            flag = word.split("=")[0].rstrip(".,;:)")
            if re.fullmatch(r"--[a-z][a-z0-9-]*", flag) and flag not in known:
                stale.append(f"{page}: `{line.strip()}`: {words[1]} has no option {flag}")
    assert not stale, "\n".join(stale)


def test_readme_links_lead_to_files_of_the_tree():
    links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", README.read_text(encoding="utf-8"))
    relative = [link for link in links if "://" not in link]
    assert relative, "the README links to the documentation"
    missing = [link for link in relative if not (ROOT / link).exists()]
    assert not missing, missing
