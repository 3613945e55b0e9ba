"""A tiny simulated cohort (6 runners, 2 short trials each) and its batch results, built once per session."""
from __future__ import annotations

import shutil

import pytest

from gaitfit.cli import main

N_RUNNERS = 6
FAST_OPTIONS = "[options]\nouter_iterations = 1\nn_harmonics = 2\n"
# the batch below fits these runners with another eq 3-4 form (the simulated flight is the closure);
# one runner, so one worker compiles that form's solver while the other goes on (each form is a compile)
OTHER_FORM = "inverse_speed+step_closure"
OTHER_FORM_RUNNERS = ("r0001",)


def simulate_cohort(out, n=N_RUNNERS, seed=3):
    assert main(["simulate", "--cohort", str(n), "--seed", str(seed), "--duration", "2.5", "--cohort-trials", "2:2",
                 "--marker-rate", "50", "--out", str(out)]) == 0
    manifest = out / "manifest.toml"
    manifest.write_text(manifest.read_text().replace("[options]\n", FAST_OPTIONS, 1))
    return manifest


def give_runners_a_form(manifest, names=OTHER_FORM_RUNNERS, form=OTHER_FORM):
    """These runners' own options: timing_form = form."""
    text = manifest.read_text()
    for name in names:
        text = text.replace(f'name = "{name}"\n', f'name = "{name}"\noptions = {{timing_form = "{form}"}}\n', 1)
    manifest.write_text(text)
    return manifest


def add_corrupt_runners(cohort):
    """Three runners whose inputs are broken in three ways (copies of r0001's trials)."""
    src = cohort / "r0001"
    for name in ("bad1", "bad2", "bad3"):
        shutil.copytree(src, cohort / name)
    trials = sorted(p.name for p in src.iterdir())
    m = cohort / "bad1" / trials[0] / "markers2d.csv"
    m.write_text(m.read_text()[: len(m.read_text()) // 3] + "x,y,not numbers\n")         # truncated, garbage
    (cohort / "bad2" / trials[0] / "events.csv").write_text("foot,event,t_s\nR,strike,soon\n")
    (cohort / "bad3" / trials[1] / "markers2d.csv").unlink()                              # missing file
    rows = []
    for name in ("bad1", "bad2", "bad3"):
        specs = ", ".join(f'"{name}/{t}/markers2d.csv,belt_speed={float(t[1:]):g},events={name}/{t}/events.csv"'
                          for t in trials)
        rows.append(f'\n[[runner]]\nname = "{name}"\ntrials = [{specs}]\nheight_m = 1.75\n')
    manifest = cohort / "manifest.toml"
    manifest.write_text(manifest.read_text() + "".join(rows))
    return manifest


@pytest.fixture(scope="session")
def other_form_runners():
    """The batch_run runners fitted with OTHER_FORM."""
    return OTHER_FORM_RUNNERS


@pytest.fixture(scope="session")
def cohort(tmp_path_factory):
    out = tmp_path_factory.mktemp("cohort")
    return simulate_cohort(out)


@pytest.fixture(scope="session")
def batch_run(tmp_path_factory, cohort):
    """The 6 good runners (OTHER_FORM_RUNNERS fitted with OTHER_FORM) plus 3 corrupt ones through `gaitfit batch`
    on a 2-worker LocalCluster."""
    work = tmp_path_factory.mktemp("batchrun")
    shutil.copytree(cohort.parent, work / "cohort")
    manifest = give_runners_a_form(add_corrupt_runners(work / "cohort"))
    code = main(["batch", str(manifest), "--out", str(work / "out"), "--workers", "2"])
    return work, manifest, code
