"""The `antroute` command run as a user runs it: in a subprocess of this Python, its output
captured as text. One helper for the tests that call the CLI."""

from __future__ import annotations

import subprocess
import sys


def antroute(*args, cwd=None, env=None, timeout=None) -> subprocess.CompletedProcess:
    """``antroute ARGS...`` (each argument made a string) in ``cwd``, with ``env`` if given."""
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=timeout,
    )
