"""Nothing lost on a failed write (issue 29): every file a command writes is written to a
temporary file beside it and renamed over the old one (`antroute.io.atomic`). Under a file-size
limit (`ulimit -f`), each writer exits 2 with one line naming the file, the previous file keeps
its bytes, and no temporary file is left. Before, each truncated the file and then wrote: a
valid 47 KB `prev.json` became 8 KB of broken JSON, a good KML was cut to 4 KB."""

import os
import resource
import signal
import stat
import subprocess
import sys

import pytest

import antroute
from antroute.io import atomic

#: What the file held before each run: valid, and larger than every limit below.
OLD = b'{"old": "a good previous result"}\n' + b" " * 20_000 + b"\n"


def limited(limit):
    """A preexec_fn: files of at most `limit` bytes, and SIGXFSZ ignored (the write fails
    with EFBIG instead of killing the process), as `ulimit -f` under a shell that ignores it."""

    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    return apply


def antroute_cli(*args, limit=None, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=cwd,
        preexec_fn=limited(limit) if limit else None,
        timeout=600,
    )


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """A geo-referenced scenario (for exports), a result file of it, a MovingAI map and
    problem file."""
    d = tmp_path_factory.mktemp("inputs")
    geo = antroute.preset_toml("paper-four-threats").replace(
        "[map]", "[map]\ngeo_origin = [47.0, 8.0]", 1
    )
    (d / "geo.toml").write_text(geo)
    out = antroute_cli("plan", d / "geo.toml", "--planner", "optimal", "--json", d / "r.json")
    assert out.returncode == 0, out.stderr
    (d / "ok.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n..@\n")
    (d / "ok.scen").write_text("version 1\n0\tok.map\t3\t2\t0\t0\t1\t1\t1.41421356\n")
    return d


#: files of the `inputs` fixture, by name
GEO, RESULT, MAP, SCEN = "@geo.toml", "@r.json", "@ok.map", "@ok.scen"

#: (the command, OUT standing for the file written; the file's name; a size limit below the
#: size of what it writes)
WRITERS = {
    "plan --json": (["plan", GEO, "--planner", "optimal", "--json", "OUT"], "prev.json", 2048),
    "plan --plot": (["plan", GEO, "--planner", "optimal", "--plot", "OUT"], "prev.png", 8192),
    "plan --plot3d": (
        ["plan", "terrain-ridge", "--planner", "astar", "--plot3d", "OUT"],
        "prev.png",
        8192,
    ),
    "plan --export": (
        ["plan", GEO, "--planner", "optimal", "--export", "kml:OUT"],
        "prev.kml",
        4096,
    ),
    "export --out": (["export", RESULT, "--format", "kml", "--out", "OUT"], "prev.kml", 4096),
    "fly --json": (
        ["fly", "paper-four-threats", "--planner", "optimal", "--json", "OUT"],
        "prev.json",
        2048,
    ),
    "fly --animate": (
        ["fly", "paper-four-threats", "--planner", "optimal", "--animate", "OUT"],
        "prev.gif",
        8192,
    ),
    "compare --json": (
        ["compare", "paper-four-threats", "--planners", "astar", "--json", "OUT"],
        "prev.json",
        512,
    ),
    "generate --out": (["generate", "--out", "OUT"], "prev.toml", 256),
    "movingai --json": (["movingai", MAP, SCEN, "--json", "OUT"], "prev.json", 128),
}


@pytest.mark.parametrize("writer", list(WRITERS))
def test_a_write_that_fails_keeps_the_previous_file_and_leaves_no_temporary_one(
    tmp_path, inputs, writer
):
    args, name, limit = WRITERS[writer]
    out = tmp_path / name
    out.write_bytes(OLD)
    listing = sorted(os.listdir(tmp_path))
    args = [str(inputs / a[1:]) if a.startswith("@") else a.replace("OUT", str(out)) for a in args]
    run = antroute_cli(*args, limit=limit, cwd=tmp_path)
    assert run.returncode == 2, run.stderr
    assert run.stderr.count("\n") == 1, run.stderr
    assert run.stderr.startswith("antroute: error: ") and f"{out}: " in run.stderr, run.stderr
    assert "File too large" in run.stderr, run.stderr
    assert out.read_bytes() == OLD
    assert sorted(os.listdir(tmp_path)) == listing


REPORT = """
import sys
from pathlib import Path
from antroute.io import atomic
from antroute.experiments.reproduce_report import Report
report = Report(Path(sys.argv[1]))
try:
    report.figure("fig.png", lambda ax: ax.plot(range(1000), [x * x for x in range(1000)]))
except OSError as e:
    print("figure:", e.filename, e.strerror)
try:
    atomic.write_text(Path(sys.argv[1]) / "report.md", "# report\\n" * 1000)
except OSError as e:
    print("report:", e.filename, e.strerror)
"""


def test_reproduce_writes_its_report_and_figures_whole_or_not_at_all(tmp_path):
    for name in ("fig.png", "report.md"):
        (tmp_path / name).write_bytes(OLD)
    run = subprocess.run(
        [sys.executable, "-c", REPORT, str(tmp_path)],
        capture_output=True,
        text=True,
        preexec_fn=limited(4096),
        timeout=600,
    )
    assert run.stdout == (
        f"figure: {tmp_path / 'fig.png'} File too large\n"
        f"report: {tmp_path / 'report.md'} File too large\n"
    ), run.stderr
    assert sorted(os.listdir(tmp_path)) == ["fig.png", "report.md"]
    assert all((tmp_path / n).read_bytes() == OLD for n in ("fig.png", "report.md"))


def test_a_write_replaces_the_file_keeping_its_permissions(tmp_path):
    path = tmp_path / "r.json"
    path.write_bytes(OLD)
    path.chmod(0o640)
    atomic.write_text(path, "new\n")
    assert path.read_text() == "new\n"
    assert stat.S_IMODE(path.stat().st_mode) == 0o640
    assert os.listdir(tmp_path) == ["r.json"]


def test_a_new_file_gets_the_permissions_open_gives(tmp_path):
    umask = os.umask(0o022)
    try:
        atomic.write_bytes(tmp_path / "a.bin", b"x")
    finally:
        os.umask(umask)
    assert stat.S_IMODE((tmp_path / "a.bin").stat().st_mode) == 0o644


def test_a_symbolic_link_is_followed_and_a_device_is_written_in_place(tmp_path):
    (tmp_path / "real.json").write_bytes(OLD)
    (tmp_path / "link.json").symlink_to("real.json")
    atomic.write_text(tmp_path / "link.json", "new\n")
    assert (tmp_path / "link.json").is_symlink()
    assert (tmp_path / "real.json").read_text() == "new\n"
    atomic.write_text("/dev/null", "discarded\n")  # not replaced by a regular file
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_an_error_inside_the_block_removes_the_temporary_file(tmp_path):
    path = tmp_path / "out.png"
    path.write_bytes(OLD)
    with pytest.raises(ValueError, match="drawing failed"), atomic.replacing(path) as tmp:
        assert tmp != str(path) and os.path.dirname(tmp) == str(tmp_path)
        assert tmp.endswith(".png")
        with open(tmp, "wb") as f:
            f.write(b"partial")
        raise ValueError("drawing failed")
    assert path.read_bytes() == OLD
    assert os.listdir(tmp_path) == ["out.png"]


def test_a_folder_that_cannot_be_written_is_named_as_the_file_asked_for(tmp_path):
    missing = tmp_path / "no" / "such" / "r.json"
    with pytest.raises(FileNotFoundError) as e:
        atomic.write_text(missing, "x")
    assert e.value.filename == str(missing)


def test_a_figure_goes_to_a_file_object_as_matplotlib_writes_it():
    import io

    result = antroute.plan("paper-threat-free", "astar")
    from antroute.viz.map import plot_result

    buffer = io.BytesIO()
    plot_result(result, buffer)
    assert buffer.getvalue().startswith(b"\x89PNG")
