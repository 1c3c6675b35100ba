import math
from pathlib import Path

import pytest


@pytest.fixture
def enclosed_toml(tmp_path: Path) -> Path:
    """A scenario whose target is ringed by radars: no feasible route exists."""
    lines = [
        'name = "enclosed"',
        "start = [0, 0]",
        "target = [20, 20]",
        "[map]",
        "cells = [32, 32]",
        "cell_km = 3.0",
        "origin = [-5, -5]",
    ]
    for k in range(16):
        a = 2 * math.pi * k / 16
        x, y = 20 + 4 * math.cos(a), 20 + 4 * math.sin(a)
        lines += ["[[radar]]", f"center = [{x}, {y}]", "radius = 1.5"]
    path = tmp_path / "enclosed.toml"
    path.write_text("\n".join(lines) + "\n")
    return path
