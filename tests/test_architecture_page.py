"""The architecture page (docs/design/architecture.md) names every module of the Python package
in the entry of its subpackage and every source directory of the Rust crates, so that the
layout it describes cannot omit one: a module or directory added without a line there fails."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "design" / "architecture.md"
PACKAGE = ROOT / "python" / "antroute"


def layout(page: Path = PAGE) -> str:
    """The page's layout block (its first fenced block)."""
    return page.read_text().split("```", 2)[1]


def entries(block: str, indent: str) -> dict[str, str]:
    """The entries of ``block`` at ``indent`` (a name at that indentation, then its text up to
    the next entry at that indentation or less), by name."""
    out: dict[str, str] = {}
    name = None
    for line in block.splitlines():
        m = re.match(rf"^{indent}(\S+)", line)
        if m and (len(line) - len(line.lstrip())) == len(indent):
            name = m.group(1)
            out[name] = line[len(indent) + len(name) :]
        elif line.strip() and (len(line) - len(line.lstrip())) < len(indent):
            name = None
        elif name is not None:
            out[name] += "\n" + line
    return out


def python_block(page: Path = PAGE) -> str:
    block = layout(page)
    start = block.index("\npython/antroute/")
    end = re.search(r"\n\S", block[start + 1 :])
    return block[start + 1 : start + 1 + end.start()] if end else block[start + 1 :]


def missing_python_modules(page: Path = PAGE) -> list[str]:
    listed = entries(python_block(page), "  ")
    missing = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if len(rel.parts) == 1:
            if rel.name not in listed:
                missing.append(str(rel))
        elif len(rel.parts) == 2:
            entry = listed.get(rel.parts[0] + "/")
            if entry is None or (rel.name != "__init__.py" and rel.name not in entry):
                missing.append(str(rel))
        else:
            missing.append(f"{rel} (nested deeper than the page describes)")
    return missing


def missing_rust_directories() -> list[str]:
    text = layout()
    missing = []
    for crate in sorted((ROOT / "crates").iterdir()):
        if not (crate / "Cargo.toml").exists():
            continue
        if f"crates/{crate.name}/" not in text:
            missing.append(f"crates/{crate.name}/")
        for d in sorted(p for p in (crate / "src").rglob("*") if p.is_dir()):
            rel = d.relative_to(crate / "src").as_posix() + "/"
            if rel not in text:
                missing.append(f"crates/{crate.name}/src/{rel}")
    return missing


def test_the_architecture_page_names_every_python_module():
    assert missing_python_modules() == []


def test_the_architecture_page_names_every_rust_source_directory():
    assert missing_rust_directories() == []


def test_a_module_missing_from_the_page_is_found(tmp_path):
    """The check itself: a page without viz/map.py reports it."""
    page = tmp_path / "architecture.md"
    page.write_text(PAGE.read_text().replace("map.py (the route over", "(the route over"))
    assert missing_python_modules(page) == ["viz/map.py"]
