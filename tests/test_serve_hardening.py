"""`antroute serve` as a server must be: it reads no file a request names (one message whatever
the path), holds a few events per reader however slowly it reads (and drops a reader that
stalls), bounds slow clients (a deadline for the request head and body, an idle keep-alive
deadline, a connection limit), parses Host as a URL authority, takes only its own origin, and
exports only a result that `antroute export` accepts. The slow-client tests run the real server
on loopback and talk to it through raw sockets."""

import contextlib
import json
import socket
import subprocess
import sys
import time

import pytest
from fastapi.testclient import TestClient

import antroute
from antroute.serve import ServeConfig, create_app
from antroute.serve.runs import Mailbox
from antroute.serve.scenario import FILE_REFUSED

FOUR = antroute.preset_toml("paper-four-threats")
SMALL = """name = "small"
start = [1, 1]
target = [8, 8]
[map]
cells = [10, 10]
"""


def client(**settings) -> TestClient:
    settings.setdefault("allow_hosts", ["testserver"])
    return TestClient(create_app(ServeConfig(**settings)))


@pytest.fixture(scope="module")
def api():
    with client() as c:
        yield c


# ---- no file a request names --------------------------------------------------------------


@pytest.fixture()
def secret_layer(tmp_path):
    """A real GIS layer on this machine, with an attribute whose value must never be told."""
    path = tmp_path / "zones.geojson"
    zone = [[[2.0, 2.0], [6.0, 2.0], [6.0, 6.0], [2.0, 6.0], [2.0, 2.0]]]
    path.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {
                        "type": "Feature",
                        "properties": {"name": "s3cret-name", "r": "s3cret-radius"},
                        "geometry": {"type": "Polygon", "coordinates": zone},
                    }
                ],
            }
        )
    )
    return path


def file_scenarios(path: str) -> dict[str, str]:
    """A scenario naming ``path`` under each key that names a file, by that key."""
    return {
        "no_fly[0].file": f'{SMALL}[[no_fly]]\nfile = "{path}"\n',
        "radar[0].file": f'{SMALL}[[radar]]\nfile = "{path}"\nradius_field = "r"\n',
        "obstacles[0].raster": f'{SMALL}[[obstacles]]\nraster = "{path}"\n',
        "terrain.dem": f'{SMALL}[terrain]\ndem = "{path}"\n',
    }


def test_every_key_naming_a_file_is_refused_with_one_message_whatever_the_file(api, secret_layer):
    paths = [str(secret_layer), "/no/such/file.geojson", "/etc/shadow", "/dev/zero", "/etc"]
    for key in file_scenarios("x"):
        expected = {"message": f"<scenario>: {key}: {FILE_REFUSED}", "field": key, "line": None}
        for path in paths:
            toml = file_scenarios(path)[key]
            for endpoint in ("/api/validate", "/api/plan", "/api/runs"):
                r = api.post(endpoint, json={"scenario": toml})
                assert r.status_code == 400, (key, path, endpoint)
                # the same answer for a real layer, a missing file, a non-GIS file, a device
                assert r.json()["detail"] == expected, (key, path, endpoint)
                assert "s3cret" not in r.text


def test_a_file_is_refused_in_the_json_and_geojson_forms_too(api, secret_layer):
    definition = api.get("/api/presets/paper-threat-free").json()["scenario"]
    definition["no_fly"] = [{"file": str(secret_layer)}]
    for value in (definition, json.dumps(definition)):
        r = api.post("/api/validate", json={"scenario": value})
        assert r.status_code == 400
        assert r.json()["detail"]["field"] == "no_fly[0].file"
    geojson = {
        "type": "FeatureCollection",
        "antroute": {"name": "g", "radar": [{"file": str(secret_layer), "radius_field": "r"}]},
        "features": [],
    }
    r = api.post("/api/validate", json={"scenario": geojson})
    assert r.status_code == 400
    assert r.json()["detail"]["field"] == "radar[0].file"
    assert "s3cret" not in r.text


def test_data_sent_with_its_provenance_is_accepted(api):
    # a preset's JSON carries its DEM's name beside the heights read from it: nothing is read
    definition = api.get("/api/presets/terrain-jacksboro").json()["scenario"]
    assert "dem" in definition["terrain"] and "heights_m" in definition["terrain"]
    assert api.post("/api/validate", json={"scenario": definition}).status_code == 200


# ---- bounded events per reader ------------------------------------------------------------


def iteration(i: int, pheromone: bool) -> dict:
    row = dict.fromkeys(antroute.api.ITERATION_FIELDS, 1.0) | {"iteration": i}
    event = {"iteration": i, "route": [[i, 0]], "history": [row]}
    if pheromone:
        event["pheromone"] = {"rows": 1, "columns": 1, "levels": [i % 256]}
    return event


def test_a_reader_that_reads_nothing_holds_at_most_three_events_and_loses_no_iteration():
    async def scenario():
        box = Mailbox()
        box.put("status", {"status": "queued"})
        box.put("status", {"status": "running"})
        for i in range(20_000):
            box.put("iteration", iteration(i, pheromone=i % 10 == 0))
            assert len(box.pending) <= 2
        box.put("result", {"route": "r"})
        box.put("iteration", iteration(99_999, pheromone=True))  # nothing after the result
        assert len(box.pending) == 3
        got = [await box.get() for _ in range(3)]
        assert [kind for kind, _ in got] == ["status", "iteration", "result"]
        assert got[0][1] == {"status": "running"}
        latest = got[1][1]
        # the latest route; the latest pheromone sent (19,999 had none); every row, in order
        assert latest["route"] == [[19_999, 0]]
        assert latest["pheromone"]["levels"] == [19_990 % 256]
        assert [row["iteration"] for row in latest["history"]] == list(range(20_000))
        box.close()
        assert box.pending == {} and await box.get() is None

    import asyncio

    asyncio.run(scenario())


def test_a_plan_answered_whole_makes_no_events_and_a_streamed_run_does(api):
    runs = api.app.app.state.runs
    started = []
    start = runs.start

    def spy(request):
        run = start(request)
        started.append(run)
        return run

    runs.start = spy
    try:
        assert api.post("/api/plan", json={"scenario": FOUR, "seed": 1}).status_code == 200
        r = api.post("/api/runs", json={"scenario": FOUR, "parameters": {"iterations": 5}})
        assert r.status_code == 202
        with api.stream("GET", f"/api/runs/{r.json()['id']}/events") as stream:
            assert any(line.startswith("event: result") for line in stream.iter_lines())
    finally:
        runs.start = start
    plan, streamed = started
    assert plan.mailbox is None and streamed.mailbox is not None
    # both are let go once answered (the stream's run just after its end), with what was kept
    # for the reader
    deadline = time.monotonic() + 30
    while streamed.id in runs.runs and time.monotonic() < deadline:
        time.sleep(0.05)
    assert plan.id not in runs.runs and streamed.id not in runs.runs
    assert streamed.mailbox.closed and streamed.mailbox.pending == {}


# ---- a real server on loopback: stalled readers and slow clients ---------------------------


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def server():
    """`antroute serve` with short deadlines: 2 s for a request, 2 s for a stalled reader, and
    at most 4 connections."""
    port = free_port()
    proc = subprocess.Popen(
        [
            *(sys.executable, "-m", "antroute.cli", "serve", "--port", str(port)),
            *("--request-timeout", "2", "--stall-timeout", "2", "--max-connections", "4"),
            *("--time-limit", "600", "--max-runs", "1"),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 60
    while True:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1) as s:
                s.sendall(request("GET", "/api/presets", port))
                if s.recv(12).startswith(b"HTTP/1.1 200"):
                    break
        except OSError:
            pass
        if proc.poll() is not None or time.monotonic() > deadline:
            proc.kill()
            raise RuntimeError("antroute serve did not start")
        time.sleep(0.2)
    yield port
    proc.terminate()
    proc.wait(timeout=30)


def request(method: str, path: str, port: int, body: bytes | None = None) -> bytes:
    head = f"{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
    if body is not None:
        head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
    return head.encode() + b"\r\n" + (body or b"")


def closed_by_server(s: socket.socket, within_s: float = 60.0) -> bytes:
    """Read until the server closes the connection (loose bound: never a timed assertion)."""
    s.settimeout(within_s)
    got = b""
    while chunk := s.recv(65536):
        got += chunk
    return got


def answer(port: int, method: str, path: str, body: bytes | None = None) -> bytes:
    with socket.create_connection(("127.0.0.1", port), timeout=60) as s:
        s.sendall(
            request(method, path, port, body).replace(
                b"\r\n\r\n", b"\r\nConnection: close\r\n\r\n", 1
            )
        )
        return closed_by_server(s)


def test_a_connection_that_never_finishes_its_head_is_closed_and_others_are_served(server):
    with socket.create_connection(("127.0.0.1", server)) as slow:
        slow.sendall(f"GET /api/presets HTTP/1.1\r\nHost: 127.0.0.1:{server}\r\n".encode())
        assert b"HTTP/1.1 200" in answer(server, "GET", "/api/presets")
        closed_by_server(slow)  # at the head's deadline, without an answer to a head unfinished


def test_an_idle_keep_alive_connection_is_closed(server):
    with socket.create_connection(("127.0.0.1", server)) as s:
        s.sendall(request("GET", "/api/presets", server))
        s.settimeout(60)
        assert s.recv(12) == b"HTTP/1.1 200"
        closed_by_server(s)  # kept alive after its answer, then idle: closed


def test_a_body_slower_than_the_deadline_is_408_and_the_connection_closed(server):
    with socket.create_connection(("127.0.0.1", server)) as s:
        body = json.dumps({"scenario": FOUR}).encode()
        s.sendall(request("POST", "/api/validate", server, body)[: -len(body) // 2])
        got = closed_by_server(s)
    assert got.startswith(b"HTTP/1.1 408")
    assert b"request body: not received within 2 s (--request-timeout)" in got


def test_connections_beyond_the_limit_wait_until_the_held_ones_are_let_go(server):
    held = [socket.create_connection(("127.0.0.1", server)) for _ in range(4)]
    try:
        for s in held:
            s.sendall(b"GET / HTTP/1.1\r\n")
        # the fifth is accepted only once the server has closed one of the four at its deadline
        assert b"HTTP/1.1 200" in answer(server, "GET", "/api/presets")
        for s in held:
            s.setblocking(False)
        closed = 0
        for s in held:
            with contextlib.suppress(BlockingIOError):
                closed += s.recv(1) == b""
        assert closed >= 1
    finally:
        for s in held:
            s.close()


def test_a_stalled_event_reader_is_dropped_and_its_run_let_go(server):
    scenario = antroute.generate_scenario(128, seed=1).to_toml()
    body = json.dumps({"scenario": scenario, "parameters": {"iterations": 1_000_000}}).encode()
    reply = answer(server, "POST", "/api/runs", body)
    run = json.loads(reply.split(b"\r\n\r\n", 1)[1])["id"]
    reader = socket.socket()
    reader.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    reader.connect(("127.0.0.1", server))
    try:
        reader.sendall(request("GET", f"/api/runs/{run}/events", server))
        deadline = time.monotonic() + 120
        while b"HTTP/1.1 200" in answer(server, "GET", f"/api/runs/{run}"):
            assert time.monotonic() < deadline, "the stalled reader's run is still held"
            time.sleep(0.5)
        # let go well before its 600 s limit: its reader read nothing and was dropped
        assert b"HTTP/1.1 404" in answer(server, "GET", f"/api/runs/{run}")
        closed_by_server(reader)  # the server ended the stream
    finally:
        reader.close()


# ---- Host, Origin, export -----------------------------------------------------------------


def test_a_host_header_that_is_not_a_url_authority_is_refused():
    with TestClient(create_app(ServeConfig())) as c:
        for host in ("localhost:80@evil.com", "evil.com@localhost", "localhost:abc",
                     "localhost/x", "localhost:99999", "[::1", "local host"):  # fmt: skip
            r = c.get("/api/presets", headers={"host": host})
            assert r.status_code == 400, host
            assert r.json()["detail"]["message"].startswith(f"Host header {host!r}: "), host
        assert c.get("/api/presets", headers={"host": "LocalHost:8765"}).status_code == 200


def test_only_the_pages_own_origin_is_same_site():
    with TestClient(create_app(ServeConfig())) as c:
        host = {"host": "localhost:8765"}
        for origin in ("http://localhost:8765", "http://LOCALHOST:8765"):
            r = c.post("/api/validate", json={"scenario": FOUR}, headers={**host, "origin": origin})
            assert r.status_code == 200, origin
        others = ("http://localhost:1234", "https://localhost:8765", "http://localhost",
                  "http://127.0.0.1:8765", "http://localhost:8765@evil.com", "file://")  # fmt: skip
        for origin in others:
            r = c.post("/api/validate", json={"scenario": FOUR}, headers={**host, "origin": origin})
            assert r.status_code == 403, origin
            assert r.json()["detail"]["message"] == (
                f"Origin {origin!r}: cross-site requests are refused"
            )


def test_export_refuses_nan_and_infinity_and_checks_the_json_as_export_does(api):
    result = api.post("/api/plan", json={"scenario": FOUR, "seed": 3}).json()
    text = json.dumps(result)
    nan, infinite = (text.replace('"seed": 3', f'"seed": {c}') for c in ("NaN", "-Infinity"))
    for bad, constant in ((nan, "NaN"), (infinite, "-Infinity")):
        for fmt in ("json", "csv"):
            r = api.post(
                f"/api/export?format={fmt}",
                content=bad,
                headers={"content-type": "application/json"},
            )
            assert r.status_code == 400, fmt
            assert r.json()["detail"]["message"] == (
                f"<result>: not a result JSON: {constant} is not a JSON number (JSON has no NaN "
                "or Infinity)"
            )
    # a route changed after planning is refused in the JSON as in every other format
    tampered = json.loads(text)
    tampered["headings_deg"][0] += 90.0
    r = api.post("/api/export?format=json", json=tampered)
    assert r.status_code == 400
    with pytest.raises(antroute.io.export.ExportError) as e:
        antroute.io.export.prepare(tampered, source="<result>")
    assert r.json()["detail"]["message"] == str(e.value)


def test_serve_refuses_a_port_another_server_listens_on_with_exit_2():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        out = subprocess.run(
            [sys.executable, "-m", "antroute.cli", "serve", "--port", str(port)],
            capture_output=True,
            text=True,
            check=False,
            timeout=60,
        )
    assert out.returncode == 2
    assert out.stderr.strip() == (
        f"antroute: error: --port: {port} on 127.0.0.1: Address already in use"
    )


def test_the_servers_worker_process_ends_when_the_server_is_killed():
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "antroute.cli", "serve", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    try:
        deadline = time.monotonic() + 60
        while b"HTTP/1.1 200" not in _try_answer(port):
            assert proc.poll() is None and time.monotonic() < deadline, "did not start"
            time.sleep(0.2)
        with open(f"/proc/{proc.pid}/task/{proc.pid}/children") as f:
            workers = [int(pid) for pid in f.read().split()]
        assert workers
    finally:
        proc.kill()
        proc.wait()
    deadline = time.monotonic() + 60
    while any(_alive(pid) for pid in workers):
        assert time.monotonic() < deadline, "a worker outlived its server"
        time.sleep(0.2)


def _try_answer(port: int) -> bytes:
    try:
        return answer(port, "GET", "/api/presets")
    except OSError:
        return b""


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(")")[-1].split()[0] != "Z"  # a zombie has exited
    except OSError:
        return False
