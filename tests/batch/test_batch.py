"""`gaitfit batch` end to end on a LocalCluster: results, isolation of corrupt runners, resume."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gaitfit.cli import main

ROOT = Path(__file__).resolve().parents[2]


def _rows(out):
    from gaitfit.batch import read_table
    return {r["runner"]: r for r in read_table(out / "results.parquet")}


def test_six_runners_fitted_and_three_corrupt_reported(batch_run):
    work, _, code = batch_run
    rows = _rows(work / "out")
    assert code == 1                                    # some runners failed: the exit code says so
    assert {n for n, r in rows.items() if r["status"] == "ok"} == {f"r000{i}" for i in range(1, 7)}
    bad = {n: r for n, r in rows.items() if n.startswith("bad")}
    assert {r["status"] for r in bad.values()} == {"error"}
    assert "markers2d.csv" in bad["bad1"]["message"]
    assert "events.csv" in bad["bad2"]["message"]
    assert "markers2d.csv" in bad["bad3"]["message"] and "bad3" in bad["bad3"]["message"]


def test_results_match_the_truth_and_tables_agree(batch_run, other_form_runners):
    from gaitfit.batch import read_table
    from gaitfit.intake.cohort_files import load_population
    from gaitfit.io.profile_file import load_profile
    from gaitfit.intake.simfiles import laws_from_truth
    from gaitfit.model.laws import BodySize, gait_timing
    work, manifest, _ = batch_run
    out = work / "out"
    csv_rows = {r["runner"]: r for r in read_table(out / "results.csv")}
    truth = {t["name"]: t for t in load_population(manifest.parent / "population.json")["runners"]}
    for name, row in _rows(out).items():
        assert csv_rows[name]["status"] == row["status"]
        if row["status"] != "ok":
            continue
        assert row["a_lo"] <= row["a"] <= row["a_hi"] and row["compile_s"] >= 0 and row["solve_s"] > 0
        assert csv_rows[name]["a"] == pytest.approx(row["a"], rel=1e-9)
        prof = load_profile(out / row["profile"])
        other = name in other_form_runners          # the table holds each runner's forms and their own coefficients
        assert (row["support_form"], row["flight_form"]) == (("inverse_speed", "step_closure") if other else
                                                             ("linear_in_cycle", "linear_in_cycle"))
        assert prof.laws.form_names() == {r: row[f"{r}_form"] for r in ("stride", "support", "flight")}
        assert (row["support_k"] is not None, row["c1"] is not None, row["d1"] is not None) == (other, not other, not other)
        if other:
            assert row["support_k_lo"] <= row["support_k"] <= row["support_k_hi"]
            assert row["support_k"] == pytest.approx(float(prof.laws.support.k), rel=1e-12)
        t = truth[name]
        true_laws = laws_from_truth(t["laws"])
        body = BodySize(t["leg_length_m"], t["skeleton_height_m"])
        for v in t["speeds_mps"]:         # the fitted laws give the true cycle time at the trial speeds
            fitted = float(gait_timing(prof.laws, v, prof.body).cycle_time_s)
            assert fitted == pytest.approx(float(gait_timing(true_laws, v, body).cycle_time_s), rel=0.015)


def test_rerun_skips_finished_runners_and_retries_failed(batch_run, capsys):
    work, manifest, _ = batch_run
    before = {n: r["started_unix_s"] for n, r in _rows(work / "out").items()}
    assert main(["batch", str(manifest), "--out", str(work / "out"), "--workers", "1"]) == 1
    rows = _rows(work / "out")
    for n, r in rows.items():
        assert r["skipped"] == (r["status"] == "ok")
        assert (r["started_unix_s"] == before[n]) == r["skipped"]
    assert "skipped 6" in capsys.readouterr().err


def _finished(out):
    n = 0
    for p in (out / "runners").glob("*/result.json"):
        try:
            n += json.loads(p.read_text())["status"] == "ok"
        except (OSError, ValueError):
            pass
    return n


def test_kill_and_restart_finishes_only_what_was_left(cohort, tmp_path):
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "gaitfit", "batch", str(cohort), "--out", str(out), "--workers", "1"]
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 600
        while _finished(out) < 2 and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.2)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    done_before = {p.parent.name: json.loads(p.read_text())["started_unix_s"]
                   for p in (out / "runners").glob("*/result.json") if json.loads(p.read_text())["status"] == "ok"}
    assert 2 <= len(done_before) < 6, "the run should have been killed part-way"
    assert main(["batch", str(cohort), "--out", str(out), "--workers", "1"]) == 0
    rows = _rows(out)
    assert all(r["status"] == "ok" for r in rows.values()) and len(rows) == 6
    assert {n for n, r in rows.items() if r["skipped"]} == set(done_before)
    assert all(rows[n]["started_unix_s"] == t for n, t in done_before.items())


def test_changed_input_is_fitted_again(cohort, tmp_path):
    from gaitfit.batch import input_hash
    from gaitfit.io.manifest import load_manifest
    row = load_manifest(cohort)[0]
    h = input_hash(row)
    assert input_hash(load_manifest(cohort)[0]) == h
    events = Path(row.trials[0].split("events=")[1])
    text = events.read_text()
    try:
        events.write_text(text.replace("\n", "\n", 1) + "\n")
        assert input_hash(load_manifest(cohort)[0]) != h
    finally:
        events.write_text(text)
    faster = type(row)(**{**row.__dict__, "options": {**row.options, "max_steps": 7}})
    assert input_hash(faster) != h
    assert np.isfinite(len(h)) and len(h) == 64


def test_existing_scheduler_runs_the_same_tasks(cohort, tmp_path):
    from dask.distributed import LocalCluster
    from gaitfit.batch import run_batch
    from gaitfit.compile_cache import cache_dir
    from gaitfit.io.manifest import load_manifest
    rows = load_manifest(cohort)[:2]
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=":0") as cluster:
        res = run_batch(rows, tmp_path / "out", scheduler=cluster.scheduler_address, cache=str(cache_dir()))
    assert [r["status"] for r in res] == ["ok", "ok"] and not any(r["skipped"] for r in res)
    assert all(r["worker"].endswith(f":{os.getpid()}") for r in res)      # ran on that cluster's (in-process) worker
    assert (tmp_path / "out" / "results.parquet").is_file()
