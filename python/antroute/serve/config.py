"""The settings of ``antroute serve`` (its options), checked before the server starts."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

from antroute.api import engine
from antroute.errors import ParameterError
from antroute.serve.guard import MAX_BODY_BYTES


@dataclass
class ServeConfig:
    """The settings of ``antroute serve`` (its options)."""

    host: str = "127.0.0.1"
    port: int = 8765
    max_cells: int = engine.MAX_MAP_CELLS
    max_walks: int = engine.MAX_WALKS
    max_runs: int = field(default_factory=lambda: os.cpu_count() or 1)
    max_queued: int = 32
    time_limit_s: float = 60.0
    max_body_bytes: int = MAX_BODY_BYTES
    allow_hosts: list[str] = field(default_factory=list)
    #: a run whose events nobody asks for this long is cancelled (its client went away)
    attach_timeout_s: float = 15.0
    #: a request's head and its body must each arrive within this many seconds, and a
    #: keep-alive connection is closed when it has been idle this long
    request_timeout_s: float = 30.0
    #: an event reader that takes nothing for this long is dropped and its run stopped
    stall_timeout_s: float = 30.0
    #: most connections held at once; more wait to be accepted
    max_connections: int = 1024

    def check(self) -> None:
        """Refuse settings out of range, naming the option (ParameterError)."""

        def need(ok: bool, option: str, allowed: str, got: Any) -> None:
            if not ok:
                raise ParameterError(f"--{option}: must be {allowed}, got {got!r}")

        need(1 <= self.port <= 65535, "port", "from 1 to 65535", self.port)
        need(
            1 <= self.max_cells <= engine.MAX_MAP_CELLS,
            "max-cells",
            f"from 1 to the core's {engine.MAX_MAP_CELLS:,}",
            self.max_cells,
        )
        need(
            1 <= self.max_walks <= engine.MAX_WALKS,
            "max-walks",
            f"from 1 to the core's {engine.MAX_WALKS:,}",
            self.max_walks,
        )
        need(1 <= self.max_runs <= 1024, "max-runs", "from 1 to 1024", self.max_runs)
        need(0 <= self.max_queued <= 10_000, "max-queued", "from 0 to 10000", self.max_queued)
        need(
            0 < self.time_limit_s <= 86_400,
            "time-limit",
            "in (0, 86400] seconds",
            self.time_limit_s,
        )
        need(
            0 < self.request_timeout_s <= 3600,
            "request-timeout",
            "in (0, 3600] seconds",
            self.request_timeout_s,
        )
        need(
            1 <= self.max_connections <= 65_535,
            "max-connections",
            "from 1 to 65535",
            self.max_connections,
        )
