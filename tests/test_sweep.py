"""Sweeps (local pool, resume, Dask) and `antroute reproduce --quick`."""

import json
import re
import sqlite3
import subprocess
import sys

import pytest

from antroute.experiments import sweep


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "antroute.cli", *map(str, args)], capture_output=True, text=True
    )


def results(db):
    """key -> result JSON without the timing field, for comparing databases."""
    out = {}
    for row in sweep.load_rows(db):
        data = row["result"]
        data.pop("elapsed_ms")
        out[row["key"]] = (row["seed"], row["parameters"], data)
    return out


def test_sweep_writes_one_row_per_run_and_prints_a_summary(tmp_path):
    db = tmp_path / "s.sqlite"
    out = run(
        "sweep", "paper-two-adjusted", "paper-three-threats", "--grid", "alpha=1,2", "rho=0.1,0.2",
        "--set", "iterations=20", "--seeds", 2, "--out", db, "--workers", 2,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
    rows = sweep.load_rows(db)
    assert len(rows) == 2 * 2 * 2 * 2
    assert {r["scenario"] for r in rows} == {"paper-two-adjusted", "paper-three-threats"}
    assert all(r["parameters"]["iterations"] == 20 for r in rows)
    assert all(r["version"] and r["length_km"] > 0 and r["feasible"] == 1 for r in rows)
    assert "16 runs done, 0 already there" in out.stdout
    assert out.stdout.count("alpha=") == 8


def test_bad_grid_parameter_is_refused_before_any_run(tmp_path):
    out = run("sweep", "paper-two-adjusted", "--grid", "alhpa=1,2", "--out", tmp_path / "s.db")
    assert out.returncode == 2
    assert "did you mean `alpha`" in out.stderr
    assert not (tmp_path / "s.db").exists() or not sweep.load_rows(tmp_path / "s.db")


def test_a_huge_sweep_is_refused_at_once(tmp_path):
    out = run(
        "sweep", "paper-two-adjusted", "--grid", "q=" + ",".join(map(str, range(1, 1001))),
        "tau0=" + ",".join(map(str, range(1, 101))), "--seeds", 20, "--out", tmp_path / "h.db",
    )  # fmt: skip
    assert out.returncode == 2
    assert "sweep: 2,000,000 runs requested; at most 1,000,000 are supported" in out.stderr


def test_an_interrupted_sweep_finishes_only_the_rest(tmp_path, monkeypatch):
    from antroute import api

    specs = sweep.grid_specs(
        [api.load_scenario("paper-two-adjusted")], {"alpha": [1, 2]}, 3, base={"iterations": 10}
    )
    real = sweep._execute

    def interrupted(pending, scheduler, workers):
        for i, row in enumerate(real(pending, scheduler, 1)):
            if i == 4:
                raise KeyboardInterrupt
            yield row

    monkeypatch.setattr(sweep, "_execute", interrupted)
    db = tmp_path / "r.sqlite"
    with pytest.raises(KeyboardInterrupt):
        sweep.run_all(specs, db, workers=1)
    assert len(sweep.load_rows(db)) == 4
    monkeypatch.setattr(sweep, "_execute", real)
    assert sweep.run_all(specs, db, workers=1) == {"ran": 2, "skipped": 4}
    assert len(sweep.load_rows(db)) == 6
    assert sweep.run_all(specs, db, workers=1) == {"ran": 0, "skipped": 6}


def test_dask_cluster_gives_the_same_results_as_a_local_run(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    args = ["paper-two-adjusted", "--grid", "alpha=1,2", "--set", "iterations=15", "--seeds", 2]
    local = tmp_path / "local.sqlite"
    assert run("sweep", *args, "--out", local, "--workers", 2).returncode == 0
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = tmp_path / "dask.sqlite"
        out = run("sweep", *args, "--out", remote, "--scheduler", cluster.scheduler_address)
        assert out.returncode == 0, out.stderr
    assert results(remote) == results(local)
    assert len(results(local)) == 4


def test_reproduce_quick_writes_every_section_with_numbers(tmp_path):
    out = run("reproduce", "--quick", "--out", tmp_path / "rep")
    assert out.returncode == 0, out.stderr
    report = (tmp_path / "rep" / "report.md").read_text()
    sections = re.split(r"^## ", report, flags=re.M)[1:]
    assert [s.split(".")[0] for s in sections] == [str(i) for i in range(1, 14)]
    for s in sections:
        assert "**Verdict:**" in s
    # the paper's experiments have statistics over seeds; the exact fronts (13) have none
    for s in sections[:12]:
        assert re.search(r"\d+(\.\d+)? ± \d+", s), s[:80]
    for figure in re.findall(r"\((fig-[^)]+\.png)\)", report):
        assert (tmp_path / "rep" / figure).stat().st_size > 10_000
    db = sqlite3.connect(tmp_path / "rep" / "results.sqlite")
    experiments = {e for (e,) in db.execute("SELECT DISTINCT experiment FROM runs")}
    assert len(experiments) == 10
    # a second run reuses every row
    again = run("reproduce", "--quick", "--out", tmp_path / "rep")
    assert again.returncode == 0
    assert "0 run now" in (tmp_path / "rep" / "report.md").read_text()


def test_reproduce_is_deterministic_apart_from_timing(tmp_path):
    from antroute import api

    specs = sweep.grid_specs([api.load_scenario("paper-four-threats")], {}, 2)
    sweep.run_all(specs, tmp_path / "a.sqlite", workers=1)
    sweep.run_all(specs, tmp_path / "b.sqlite", workers=2)
    assert results(tmp_path / "a.sqlite") == results(tmp_path / "b.sqlite")
    data = json.loads(sqlite3.connect(tmp_path / "a.sqlite").execute(
        "SELECT result FROM runs").fetchone()[0])  # fmt: skip
    assert "per_iteration" not in data


def test_a_risk_mode_sweep_stores_and_summarises_the_detection_and_its_gap(tmp_path):
    from antroute import api
    from antroute.experiments.sweep_summary import summary_rows

    text = api.preset_toml("paper-four-threats").replace(
        "detection_at_radius = 0.1",
        'detection_at_radius = 0.1\nmode = "risk"\nmax_length_km = 130',
    )
    scenario = tmp_path / "risk.toml"
    scenario.write_text(text)
    db = tmp_path / "s.sqlite"
    # a database of an older sweep, without the detection columns: they are added to it
    old = sqlite3.connect(db)
    old.execute(
        "CREATE TABLE runs (key TEXT PRIMARY KEY, experiment TEXT, scenario TEXT, planner TEXT, "
        "parameters TEXT, seed INTEGER, version TEXT, status TEXT, feasible INTEGER, "
        "length_km REAL, length_cells REAL, colony_length_cells REAL, optimal_length_km REAL, "
        "optimality_gap REAL, max_turn_deg REAL, turn_violations INTEGER, "
        "threat_violations INTEGER, min_clearance_km REAL, exposure REAL, path_source TEXT, "
        "steps_total INTEGER, steps_first_iteration INTEGER, iterations INTEGER, ants INTEGER, "
        "elapsed_ms REAL, result TEXT)"
    )
    old.commit()
    old.close()
    out = run("sweep", scenario, "--set", "iterations=20", "--seeds", 2, "--out", db,
              "--workers", 1)  # fmt: skip
    assert out.returncode == 0, out.stderr
    rows = sweep.load_rows(db)
    best = api.plan(api.Scenario.from_toml(text, "risk.toml"), "optimal")
    assert len(rows) == 2
    for r in rows:
        assert r["detection"] == r["result"]["detection"]
        assert r["detection_gap"] == pytest.approx(r["detection"] - best.detection, abs=1e-12)
        assert r["detection_gap"] >= -1e-12
    (line,) = summary_rows(rows)
    assert line["detection"]["n"] == 2 and line["detection_gap"]["n"] == 2
