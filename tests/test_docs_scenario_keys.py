"""The documentation's scenario key tables list exactly the keys of the core's rules table.

The core validates a scenario with one table of rules, one per key
(``antroute._core.SCENARIO_KEYS``: key, what it allows, which check decides it), which also lists
the keys the Python package reads (GIS layers, places in degrees). The key tables of the scenario
page (``docs/guide/scenarios.md``) and of the terrain page (``docs/guide/terrain.md``, the 3D keys)
are checked against it here: a key the table has and the pages lack fails, and so does a key the
pages list and the table does not know (a renamed or removed key), and so does a row that does
not state every number of what its key allows (a range changed in one place). Print the table,
to write a missing row from, with
``python -c "from antroute import _core; [print(*row, sep=' | ') for row in _core.SCENARIO_KEYS]"``.

In the pages' first column, ``[[radar]]`` `center`, `radius` documents ``radar``,
``radar[].center`` and ``radar[].radius``; ``[terrain]`` documents ``terrain``; ``[[radar]]`` /
``[[no_fly]]`` `margin_km` both lists' ``margin_km``.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from antroute import _core

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "docs" / "guide" / "scenarios.md", ROOT / "docs" / "guide" / "terrain.md"]
HEADER = "| key | unit | default | meaning |"
NUMBER = re.compile(r"\d+(?:\.\d+)?(?:e-?\d+)?")


def row_keys(cell: str) -> list[str]:
    """The keys one first cell of a key table documents, as the rules table names them."""
    keys: list[str] = []
    tables: list[str] = []  # the [[list]]s (as "radar[]") or [table]s the keys that follow are in
    after_table = False
    for span in re.findall(r"`([^`]+)`", cell):
        table = re.fullmatch(r"\[\[([\w.]+)\]\]|\[([\w.]+)\]", span)
        if table:
            name = table.group(1) or table.group(2)
            prefix = f"{name}[]" if table.group(1) else name
            keys.append(name)
            tables = [*tables, prefix] if after_table else [prefix]
            after_table = True
        else:
            if tables:
                keys.extend(f"{t}.{span}" for t in tables)
            else:
                keys.append(span)
            after_table = False
    return keys


def key_rows(page: Path) -> list[tuple[str, str]]:
    """Every key the key tables of a page document, with the row that documents it, in order."""
    rows: list[tuple[str, str]] = []
    in_table = False
    for line in page.read_text(encoding="utf-8").splitlines():
        if line.strip() == HEADER:
            in_table = True
        elif in_table and line.startswith("|"):
            first = line.split("|")[1]
            if not set(first.strip()) <= {"-"}:
                rows.extend((key, line) for key in row_keys(first))
        else:
            in_table = False
    return rows


def documented_keys(page: Path) -> list[str]:
    """Every key the key tables of a page document, in order."""
    return [key for key, _ in key_rows(page)]


def numbers(text: str) -> set[str]:
    """The numbers written in a text, thousands separators dropped (``100,000`` is ``100000``)."""
    return set(NUMBER.findall(re.sub(r"(?<=\d),(?=\d{3})", "", text)))


def test_row_keys_reads_lists_tables_and_pairs_of_lists():
    assert row_keys(" `[[radar]]` `center`, `radius` ") == [
        "radar",
        "radar[].center",
        "radar[].radius",
    ]
    assert row_keys(" `[[radar]]` / `[[no_fly]]` `margin_km` ") == [
        "radar",
        "no_fly",
        "radar[].margin_km",
        "no_fly[].margin_km",
    ]
    assert row_keys(" `[[radar]]` `a` / `[[no_fly]]` `b` ") == [
        "radar",
        "radar[].a",
        "no_fly",
        "no_fly[].b",
    ]
    assert row_keys(" `[terrain]` ") == ["terrain"]
    assert row_keys(" `start`, `target` ") == ["start", "target"]
    assert row_keys(" `[[terrain.peak]]` `spread` ") == ["terrain.peak", "terrain.peak[].spread"]


def test_the_rules_table_names_each_key_once_with_what_it_allows():
    keys = [key for key, _, _ in _core.SCENARIO_KEYS]
    assert len(keys) == len(set(keys))
    assert all(allowed and checked for _, allowed, checked in _core.SCENARIO_KEYS)
    # a few rows as the core writes them: the ranges come from the core's constants
    rows = {key: (allowed, checked) for key, allowed, checked in _core.SCENARIO_KEYS}
    assert rows["map.cell_km"] == ("from 0.001 to 1000 km", "validate")
    assert rows["radar[].margin_km"][1] == "threat.margin_km"
    assert rows["no_fly[].file"][1] == "the Python package"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_each_page_documents_only_keys_the_rules_table_knows(page: Path):
    known = {key for key, _, _ in _core.SCENARIO_KEYS}
    unknown = [key for key in documented_keys(page) if key not in known]
    assert unknown == [], f"{page.name} documents keys the rules table does not know: {unknown}"


def test_the_pages_document_every_key_of_the_rules_table():
    documented = {key for page in PAGES for key in documented_keys(page)}
    missing = [key for key, _, _ in _core.SCENARIO_KEYS if key not in documented]
    assert missing == [], f"keys of the rules table no key table documents: {missing}"


def test_the_rows_state_every_number_the_rules_table_allows():
    # a range changed in the core and not in the documentation fails here: each number of what
    # a key allows (its bounds, its limits) is written in a row that documents the key
    rows: dict[str, str] = {}
    for page in PAGES:
        for key, line in key_rows(page):
            rows[key] = rows.get(key, "") + line
    unstated = {
        key: sorted(numbers(allowed) - numbers(rows.get(key, "")))
        for key, allowed, _ in _core.SCENARIO_KEYS
    }
    assert {k: v for k, v in unstated.items() if v} == {}


def test_a_key_the_page_lacks_or_invents_is_found(tmp_path: Path):
    page = tmp_path / "page.md"
    page.write_text(
        f"{HEADER}\n|---|---|---|---|\n| `map.cell_km` | km | | |\n| `map.cell_kms` | | | |\n",
        encoding="utf-8",
    )
    keys = documented_keys(page)
    assert keys == ["map.cell_km", "map.cell_kms"]
    known = {key for key, _, _ in _core.SCENARIO_KEYS}
    assert [k for k in keys if k not in known] == ["map.cell_kms"]
    assert "map.cells" in known - set(keys)
