"""`compare` and `sweep` bounded (issue 29): memory that does not grow with the runs, a sweep's
workers that end with it, `--scheduler` refused in one line, and a sweep database that is
locked, read-only or cut short by a failed write told apart and left intact."""

import ctypes
import json
import os
import resource
import signal
import socket
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

import antroute
from antroute.experiments import sweep
from antroute.experiments.compare import compare

CLI = [sys.executable, "-m", "antroute.cli"]


def run(*args, **kw):
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, **kw)


def peak_mib(code: str) -> float:
    """The peak memory (ru_maxrss) of a fresh Python process running ``code``."""
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport resource\n"
         "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    return int(out.stdout.split()[-1]) / 1024


# ---- compare ----------------------------------------------------------------------------------

COMPARE = (
    "from antroute.experiments.compare import compare\n"
    "c = compare('paper-threat-free', ['aco'], seeds={n}, "
    "parameters={{'aco': {{'ants': 2, 'iterations': 1}}}})\n"
    "assert len(c.summaries[0].runs) == {n}\n"
)


def test_compare_memory_for_4000_runs_is_not_much_more_than_for_400():
    # each result (its route, pheromone map, figures) took 23 KB here: 80 MB more for 3600 runs
    small = peak_mib(COMPARE.format(n=400))
    large = peak_mib(COMPARE.format(n=4000))
    assert large - small < 16, (small, large)


def test_a_comparison_keeps_at_most_run_bytes_a_run():
    import tracemalloc

    from antroute.experiments.compare import RUN_BYTES, RunTable

    result = antroute.plan("paper-four-threats", "aco", seed=0, certify=True)
    table = RunTable("aco", keep_results=False)
    tracemalloc.start()
    try:
        start = tracemalloc.get_traced_memory()[0]
        for _ in range(50_000):
            table.append(result)
        per_run = (tracemalloc.get_traced_memory()[0] - start) / 50_000
    finally:
        tracemalloc.stop()
    assert per_run <= RUN_BYTES  # where the result itself holds 110 KB


def test_compare_keeps_each_runs_figures_and_plans_its_representative_again():
    c = compare("paper-four-threats", ["aco", "optimal"], seeds=3)
    aco = c.summaries[0]
    assert aco.runs.results is None  # no whole result is kept
    assert [r.seed for r in aco.runs] == [0, 1, 2]
    again = antroute.plan("paper-four-threats", "aco", seed=aco.runs[1].seed, certify=True)
    assert aco.runs[1].length_km == again.length_km
    assert aco.runs[-1].optimal_status == "found"
    rep = aco.representative()
    assert rep.length_km == sorted(r.length_km for r in aco.runs)[1]
    assert rep.waypoints == antroute.plan("paper-four-threats", "aco", seed=rep.seed).waypoints
    # the JSON written piece by piece is the comparison's object, one entry a run
    data = json.loads("".join(c.json_chunks()))
    assert data == json.loads(json.dumps(c.to_dict()))
    assert [(r["planner"], r["seed"]) for r in data["runs"]] == [
        ("aco", 0), ("aco", 1), ("aco", 2), ("optimal", 0),
    ]  # fmt: skip
    assert data["runs"][3]["optimality_gap"] == 0 and data["runs"][3]["turn_violations"] == 0


# ---- sweep: memory ----------------------------------------------------------------------------


def proc_children(pid: int) -> list[int]:
    """The processes whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            if int(stat.rpartition(")")[2].split()[1]) == pid:
                out.append(int(entry.name))
    return out


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie, dead but not yet reaped, does not)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rpartition(")")[2].split()[0] != "Z"


def peak_rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise AssertionError("no VmHWM")


def rows_in(db: Path) -> int:
    try:
        with sqlite3.connect(db, timeout=0.1) as c:
            return c.execute("SELECT count(*) FROM runs").fetchone()[0]
    except sqlite3.Error:
        return 0


def start_sweep(db: Path, seeds: int, **kw) -> subprocess.Popen:
    args = ["sweep", "paper-two-adjusted", "--planner", "astar", "--seeds", seeds, "--out", db]
    return subprocess.Popen(
        [*CLI, *map(str, args), "--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        **kw,
    )


def wait_for_rows(p: subprocess.Popen, db: Path, n: int) -> None:
    deadline = time.monotonic() + 300  # a guard against a hang, not a measure of speed
    while rows_in(db) < n:
        assert p.poll() is None, p.stderr.read().decode()
        assert time.monotonic() < deadline, "the sweep wrote no rows"
        time.sleep(0.1)


def test_sweep_memory_with_200000_runs_to_do_stays_that_of_a_small_sweep(tmp_path):
    # every task was submitted up front (2.4 KB each: 480 MB here before the first row), and
    # each finished row's result kept (29 KB a row)
    small = tmp_path / "small.sqlite"
    out = subprocess.run(
        [sys.executable, "-c", "import resource, sys\nfrom antroute.cli import main\n"
         f"code = main(['sweep', 'paper-two-adjusted', '--planner', 'astar', '--seeds', '200', "
         f"'--out', {str(small)!r}, '--workers', '2'])\n"
         "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\nsys.exit(code)"],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    small_mib = int(out.stdout.split()[-1]) / 1024
    large = tmp_path / "large.sqlite"
    p = start_sweep(large, 200_000)
    try:
        wait_for_rows(p, large, 1500)
        large_mib = peak_rss_mib(p.pid)
    finally:
        p.kill()
        p.wait()
    assert large_mib - small_mib < 30, (small_mib, large_mib)


def test_workers_of_a_killed_sweep_end_with_it(tmp_path):
    db = tmp_path / "k.sqlite"
    p = start_sweep(db, 100_000)
    try:
        wait_for_rows(p, db, 1)
        children = proc_children(p.pid)  # the two workers and multiprocessing's resource tracker
        assert len(children) >= 2
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait()
    deadline = time.monotonic() + 20
    while any(alive(c) for c in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [c for c in children if alive(c)]
    for c in left:
        os.kill(c, signal.SIGKILL)
    assert not left, "workers lived on after their sweep was killed"
    assert rows_in(db) >= 1  # and the rows committed before the kill are there


# ---- sweep: --scheduler -----------------------------------------------------------------------

SWEEP = ["sweep", "paper-two-adjusted", "--planner", "astar", "--seeds", 2]


def test_scheduler_without_dask_installed_is_one_line(tmp_path):
    code = (
        "import sys\nsys.modules['distributed'] = None\nfrom antroute.cli import main\n"
        f"sys.exit(main({[*map(str, SWEEP), '--out', str(tmp_path / 's.db')]!r} "
        "+ ['--scheduler', 'tcp://127.0.0.1:8786']))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr == (
        "antroute: error: --scheduler: needs Dask's `distributed` package, which is not installed "
        "(pip install 'antroute[cluster]'), or leave --scheduler out to run on local processes\n"
    )


def test_a_scheduler_that_never_answers_fails_at_the_connect_timeout(tmp_path):
    pytest.importorskip("distributed")
    from antroute.experiments.pools import CONNECT_TIMEOUT_S

    with socket.socket() as silent:  # accepts connections (the kernel does) and never replies
        silent.bind(("127.0.0.1", 0))
        silent.listen(8)
        port = silent.getsockname()[1]
        # before, the sweep waited as long as the peer held it; the timeout guards a hang only
        out = run(*SWEEP, "--out", tmp_path / "s.db", "--scheduler", f"127.0.0.1:{port}",
                  timeout=CONNECT_TIMEOUT_S + 120)  # fmt: skip
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: --scheduler: no Dask scheduler answered at tcp://127.0.0.1:{port} "
        f"within {CONNECT_TIMEOUT_S:g} s; is it running?\n"
    )


def test_a_scheduler_address_without_a_port_names_the_option(tmp_path):
    out = run(*SWEEP, "--out", tmp_path / "s.db", "--scheduler", "127.0.0.1:notaport")
    assert out.returncode == 2
    assert out.stderr == (
        "antroute: error: --scheduler: expected tcp://HOST:PORT with a port from 1 to 65535, "
        "got '127.0.0.1:notaport'\n"
    )
    assert not (tmp_path / "s.db").exists()  # told before anything is made


# ---- sweep: the database ----------------------------------------------------------------------


def test_a_locked_sweep_database_is_told_as_locked(tmp_path):
    db = tmp_path / "l.sqlite"
    assert run(*SWEEP, "--out", db, "--workers", 1).returncode == 0
    holder = subprocess.Popen(
        [sys.executable, "-c", "import sqlite3, sys, time\n"
         f"d = sqlite3.connect({str(db)!r}, isolation_level=None)\n"
         "d.execute('BEGIN EXCLUSIVE'); print('held', flush=True); time.sleep(120)"],
        stdout=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert holder.stdout.readline() == "held\n"
        out = run(*SWEEP, "--out", db)
    finally:
        holder.kill()
        holder.wait()
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {db}: the sweep database is locked by another program (another "
        "sweep writing it?); wait for it to end; or give another --out\n"
    )


def without_root_override():
    """For a subprocess run as root: without the power to write read-only files (root ignores
    the mode): CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH left out of what it may hold."""
    if os.geteuid() == 0:
        libc = ctypes.CDLL(None, use_errno=True)
        for cap in (1, 2):
            if libc.prctl(24, cap, 0, 0, 0) != 0:  # PR_CAPBSET_DROP
                raise OSError(ctypes.get_errno(), "prctl(PR_CAPBSET_DROP)")


def test_a_read_only_sweep_database_is_refused_before_any_run(tmp_path):
    db = tmp_path / "ro.sqlite"
    assert run(*SWEEP, "--out", db, "--workers", 1).returncode == 0
    db.chmod(0o444)
    before = db.read_bytes()
    # a spec list that says when the sweep first takes a spec from it
    code = (
        "import sys\nfrom antroute import load_scenario\nfrom antroute.experiments import sweep\n"
        "specs = sweep.grid_specs([load_scenario('paper-two-adjusted')], {}, 5, 'astar')\n"
        "def told():\n    for s in specs:\n        print('a run is taken', flush=True)\n"
        "        yield s\n"
        f"try:\n    sweep.run_all(told(), {str(db)!r}, workers=1)\n"
        "except sweep.DatabaseError as e:\n    print(e)\n"
    )
    try:
        out = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True,
            preexec_fn=without_root_override,
        )  # fmt: skip
    except subprocess.SubprocessError as e:
        pytest.skip(f"cannot run without root's override here: {e}")
    assert out.returncode == 0, out.stderr
    assert out.stdout == (
        f"{db}: the sweep database cannot be written (the file or its folder is read-only); "
        "or give another parameter `db_path`\n"
    )
    assert db.read_bytes() == before


def test_a_sweep_cut_short_by_a_file_size_limit_keeps_its_rows_intact(tmp_path):
    db = tmp_path / "f.sqlite"
    first = ["sweep", "paper-two-adjusted", "--planner", "astar", "--seeds", 20, "--out", db]
    assert run(*first, "--workers", 1).returncode == 0
    with sqlite3.connect(db) as c:
        kept = c.execute("SELECT * FROM runs ORDER BY key").fetchall()
    limit = db.stat().st_size + 8192

    def limited():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a failed write, not a killed process
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    more = ["sweep", "paper-two-adjusted", "--planner", "astar", "--seeds", 400, "--out", db]
    out = run(*more, "--workers", 1, preexec_fn=limited)
    assert out.returncode == 2
    assert out.stderr == (
        f"antroute: error: {db}: the sweep database cannot be written (no room: the disk is full "
        "or a file size limit is reached); the runs written before are kept; or give another "
        "--out\n"
    )
    with sqlite3.connect(db) as c:
        assert c.execute("PRAGMA integrity_check").fetchall() == [("ok",)]
        rows = c.execute("SELECT * FROM runs ORDER BY key").fetchall()
    assert set(kept) <= set(rows)  # every row written before is there, unchanged
    assert len(kept) == 20 <= len(rows) < 400  # and those committed before the limit
    again = run(*more, "--workers", 1)  # without the limit it resumes where it stopped
    assert again.returncode == 0, again.stderr
    assert f"{400 - len(rows)} runs done, {len(rows)} already there" in again.stdout
    assert sweep.load_rows(db).__len__() == 400
