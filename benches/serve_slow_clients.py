"""Load test of `antroute serve` against clients that hold it, on loopback only (127.0.0.1):
stalled event readers and slow clients. Reports the server's memory (resident and peak, from
/proc, with its worker process) and the latency of a normal request (GET /api/planners) in
each phase:

1. idle;
2. READERS runs of a 512 x 512 map (POST /api/runs) whose event streams are opened and never
   read, and one POST /api/plan of the same map, for the server's --time-limit; then after the
   runs have ended;
3. SLOW clients that send part of a request head and nothing more, held for HOLD seconds: how
   many the server still holds at the end, and whether it still holds the runs of the stalled
   readers (still connected, never read).

Bounded: fixed counts, every wait has a deadline, about a minute in all.

    .venv/bin/python benches/serve_slow_clients.py [--readers 2] [--slow 1000] [--hold 35]
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

import antroute

HOST = "127.0.0.1"  # loopback only


def free_port() -> int:
    with socket.socket() as s:
        s.bind((HOST, 0))
        return s.getsockname()[1]


def family(pid: int) -> list[int]:
    """A process and its descendants (a server may run its application in a worker process)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children") as f:
                    todo.extend(int(c) for c in f.read().split())
        except OSError:
            pass
    return out


def memory_mb(pid: int) -> tuple[float, float]:
    """Resident and peak resident memory of a process and its descendants, MB (peaks added)."""
    rss = peak = 0.0
    for p in family(pid):
        try:
            with open(f"/proc/{p}/status") as f:
                fields = dict(line.split(":", 1) for line in f if ":" in line)
        except OSError:
            continue
        rss += int(fields["VmRSS"].split()[0]) / 1024
        peak += int(fields["VmHWM"].split()[0]) / 1024
    return rss, peak


def latency_ms(url: str, tries: int = 10, timeout: float = 10.0) -> tuple[float, int]:
    """Median latency of GET /api/planners (ms) and how many of the tries failed."""
    times, failed = [], 0
    for _ in range(tries):
        started = time.perf_counter()
        try:
            urllib.request.urlopen(url + "/api/planners", timeout=timeout).read()
            times.append((time.perf_counter() - started) * 1e3)
        except OSError:
            failed += 1
    return (statistics.median(times) if times else float("nan")), failed


def post(url: str, path: str, body: bytes, timeout: float) -> bytes:
    req = urllib.request.Request(
        url + path, body, {"Content-Type": "application/json"}, method="POST"
    )
    return urllib.request.urlopen(req, timeout=timeout).read()


def stalled_reader(port: int, run_id: str) -> socket.socket:
    """A connection that asks for a run's events and never reads them."""
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.connect((HOST, port))
    s.sendall(
        f"GET /api/runs/{run_id}/events HTTP/1.1\r\nHost: {HOST}:{port}\r\n\r\n".encode("ascii")
    )
    return s


def held_run(url: str, run_id: str) -> bool:
    """Whether the server still holds a run (GET /api/runs/ID is 404 once it let it go)."""
    try:
        urllib.request.urlopen(f"{url}/api/runs/{run_id}", timeout=10).read()
        return True
    except urllib.error.HTTPError:
        return False


def still_open(s: socket.socket) -> bool:
    """Whether the server still holds a connection (it has not closed or reset it)."""
    s.setblocking(False)
    try:
        while s.recv(65536):  # an answer (408) before the close is read past
            pass
    except BlockingIOError:
        return True
    except OSError:
        return False
    return False


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--readers", type=int, default=2, help="stalled event readers")
    p.add_argument("--side", type=int, default=512, help="map side of their runs, cells")
    p.add_argument("--time-limit", type=float, default=20.0, help="the server's, seconds")
    p.add_argument("--slow", type=int, default=1000, help="slow clients")
    p.add_argument("--hold", type=float, default=35.0, help="how long they hold, seconds")
    args = p.parse_args()
    port = free_port()
    url = f"http://{HOST}:{port}"
    server = subprocess.Popen(
        [
            *(sys.executable, "-m", "antroute.cli", "serve", "--host", HOST, "--port", str(port)),
            *("--max-runs", str(args.readers + 1), "--time-limit", str(args.time_limit)),
        ],
        stderr=subprocess.DEVNULL,
    )
    held: list[socket.socket] = []
    try:
        for _ in range(600):
            try:
                urllib.request.urlopen(url + "/api/presets", timeout=1).read()
                break
            except OSError:
                time.sleep(0.1)
        rss, peak = memory_mb(server.pid)
        lat, failed = latency_ms(url)
        print(f"idle: RSS {rss:.0f} MB, peak {peak:.0f} MB; GET /api/planners {lat:.1f} ms")

        scenario = antroute.generate_scenario(args.side, seed=1).to_toml()
        body = json.dumps(
            {"scenario": scenario, "planner": "aco", "parameters": {"iterations": 1_000_000}}
        ).encode()
        runs = []
        for _ in range(args.readers):
            runs.append(json.loads(post(url, "/api/runs", body, 60))["id"])
            held.append(stalled_reader(port, runs[-1]))
        planned: list = []
        plan = threading.Thread(
            target=lambda: planned.append(post(url, "/api/plan", body, args.time_limit + 60))
        )
        plan.start()
        during = []
        ends = time.monotonic() + args.time_limit + 2
        while time.monotonic() < ends:
            time.sleep(2)
            during.append(latency_ms(url, tries=3)[0])
        rss, peak = memory_mb(server.pid)
        print(
            f"{args.readers} stalled readers + 1 /api/plan of {args.side} x {args.side} for "
            f"{args.time_limit:.0f} s: RSS {rss:.0f} MB, peak {peak:.0f} MB; GET /api/planners "
            f"median {statistics.median(during):.1f} ms, worst {max(during):.1f} ms"
        )
        plan.join(60)
        time.sleep(3)
        rss, _ = memory_mb(server.pid)
        print(f"after the runs ended (readers still connected): RSS {rss:.0f} MB")

        readers = list(held)
        for _ in range(args.slow):
            s = socket.socket()
            s.connect((HOST, port))
            s.sendall(f"GET / HTTP/1.1\r\nHost: {HOST}:{port}\r\n".encode("ascii"))
            held.append(s)
        lat, failed = latency_ms(url, tries=5, timeout=5)
        print(
            f"{args.slow} slow clients (a head never finished): GET /api/planners {lat:.1f} ms, "
            f"{failed}/5 failed"
        )
        time.sleep(args.hold)
        still = sum(still_open(s) for s in held[len(readers) :])
        kept = sum(held_run(url, run) for run in runs)
        rss, peak = memory_mb(server.pid)
        print(
            f"after {args.hold:.0f} s: the server still holds {still} of them; RSS {rss:.0f} "
            f"MB, peak {peak:.0f} MB over the whole test; runs of the stalled readers still "
            f"held: {kept} of {len(runs)}"
        )
    finally:
        for s in held:
            s.close()
        server.terminate()
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
    return 0


if __name__ == "__main__":
    sys.exit(main())
