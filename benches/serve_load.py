"""Load test of `antroute serve` on loopback only: CLIENTS clients at once each start a colony run
(POST /api/runs) and read its event stream to the `result`; every run must be answered with a
result, none lost. Reports the latency from the POST to the result (p50, p95, max), the events
read and the wall-clock time. Bounded: a fixed number of clients, each run 200 iterations of the
paper's four-threat scenario, and a deadline for the whole test.

    .venv/bin/python benches/serve_load.py [--clients 20] [--max-runs 2] [--iterations 200]
"""

from __future__ import annotations

import argparse
import json
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.request

import antroute


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def client(url: str, body: bytes, deadline: float, out: list, i: int) -> None:
    started = time.perf_counter()
    try:
        req = urllib.request.Request(
            url + "/api/runs", body, {"Content-Type": "application/json"}, method="POST"
        )
        run = json.loads(urllib.request.urlopen(req, timeout=60).read())["id"]
        events, kind, result = 0, None, None
        with urllib.request.urlopen(f"{url}/api/runs/{run}/events", timeout=120) as stream:
            for raw in stream:
                line = raw.decode().rstrip("\n")
                if line.startswith("event: "):
                    kind = line[7:]
                    events += 1
                elif line.startswith("data: ") and kind in ("result", "error"):
                    result = (kind, json.loads(line[6:]))
                    break
                if time.monotonic() > deadline:
                    break
        out[i] = (time.perf_counter() - started, events, result)
    except OSError as e:
        out[i] = (time.perf_counter() - started, 0, ("error", {"message": str(e)}))


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--clients", type=int, default=20)
    p.add_argument("--max-runs", type=int, default=2)
    p.add_argument("--iterations", type=int, default=200)
    p.add_argument("--deadline-s", type=float, default=300.0)
    args = p.parse_args()
    port = free_port()
    url = f"http://127.0.0.1:{port}"
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "antroute.cli",
            "serve",
            "--port",
            str(port),
            "--max-runs",
            str(args.max_runs),
            "--max-queued",
            str(args.clients),
        ],
        stderr=subprocess.DEVNULL,
    )
    try:
        for _ in range(600):
            try:
                urllib.request.urlopen(url + "/api/presets", timeout=1).read()
                break
            except OSError:
                time.sleep(0.1)
        body = json.dumps(
            {
                "scenario": antroute.preset_toml("paper-four-threats"),
                "seed": 0,
                "parameters": {"iterations": args.iterations},
            }
        ).encode()
        reference = antroute.plan("paper-four-threats", seed=0, iterations=args.iterations)
        out: list = [None] * args.clients
        deadline = time.monotonic() + args.deadline_s
        threads = [
            threading.Thread(target=client, args=(url, body, deadline, out, i))
            for i in range(args.clients)
        ]
        wall = time.perf_counter()
        for t in threads:
            t.start()
        for t in threads:
            t.join(max(0.0, deadline - time.monotonic()) + 5)
        wall = time.perf_counter() - wall
    finally:
        server.terminate()
        server.wait(timeout=30)
    answered = [o for o in out if o is not None and o[2] is not None and o[2][0] == "result"]
    same = sum(o[2][1]["waypoints"] == reference.waypoints for o in answered)
    latencies = sorted(o[0] for o in answered)
    events = [o[1] for o in answered]
    print(
        f"{args.clients} clients, --max-runs {args.max_runs}, {args.iterations} iterations of "
        f"paper-four-threats each, on loopback"
    )
    print(
        f"answered with a result: {len(answered)}/{args.clients}; lost: "
        f"{args.clients - len(answered)}; same route as antroute.plan: {same}"
    )
    if latencies:
        p95 = latencies[min(len(latencies) - 1, round(0.95 * (len(latencies) - 1)))]
        print(
            f"latency POST -> result: p50 {statistics.median(latencies) * 1e3:.0f} ms, "
            f"p95 {p95 * 1e3:.0f} ms, max {latencies[-1] * 1e3:.0f} ms; "
            f"events per run: median {statistics.median(events):.0f}; wall {wall:.2f} s"
        )
    return 0 if len(answered) == args.clients and same == args.clients else 1


if __name__ == "__main__":
    sys.exit(main())
