"""One belt-speed policy (gaitfit.intake.belt) for `gaitfit events` and `gaitfit fit` alike: the
order of the sources, the check against the stance feet, and the same answer from both commands."""
from __future__ import annotations

import json

import numpy as np
import pytest

from gaitfit.cli import main
from gaitfit.errors import InputError
from gaitfit.intake.belt import GivenBelt, given_belt, resolve_belt_speed
from gaitfit.intake.markers import load_markerset
from gaitfit.io.markers_csv import save_markers_csv
from gaitfit.io.pulselog import save_pulse_log
from gaitfit.io.trc import save_trc
from gaitfit.model.pulses import PulseLog

from ._synthetic import synthetic_run


@pytest.fixture(scope="module")
def run25():
    tracks, _ = synthetic_run(duration_s=6.0, belt_mps=2.5)
    return tracks, load_markerset("model")


def _log(tmp_path, v_mps: float, delta_s_m: float = 0.01):
    n = 400
    path = tmp_path / "pulses.csv"
    save_pulse_log(path, PulseLog(seq=np.arange(n), t_s=np.arange(n) * delta_s_m / v_mps, delta_s_m=delta_s_m))
    return path


def test_sources_in_order_given_then_log_then_name(tmp_path):
    assert given_belt(speed_mps=3.0, name_path="runT25.trc").speed_mps == 3.0
    assert given_belt(name_path="runT25.trc").speed_mps == 2.5
    assert "file name" in given_belt(name_path="runT25.trc").source
    assert given_belt(name_path="static.trc").speed_mps is None
    log = given_belt(pulses_path=str(_log(tmp_path, 3.2)), name_path="runT25.trc")
    assert log.speed_mps == pytest.approx(3.2, rel=1e-3) and log.pulses is not None


def test_a_bad_given_speed_is_refused_naming_the_option():
    with pytest.raises(ValueError, match="belt_speed= -1: belt speed must be in"):
        given_belt(speed_mps=-1.0, speed_option="--trial 'x': belt_speed=")


def test_the_feet_give_the_speed_only_where_the_caller_accepts_it(run25):
    tracks, ms = run25
    none = GivenBelt(None, "")
    with pytest.raises(InputError, match="nothing given here"):
        resolve_belt_speed(none, tracks, ms, missing="nothing given here")
    belt = resolve_belt_speed(none, tracks, ms, feet_may_give_it=True)
    assert belt.speed_mps == pytest.approx(2.5, rel=0.01) and belt.source == "the stance feet"
    assert belt.given_mps is None and "from the stance feet" in belt.notes[-1]


@pytest.mark.parametrize("given, outcome", [(2.5, "agrees"), (2.7, "warns"), (3.5, "refuses")])
def test_a_given_speed_is_checked_against_the_feet(run25, given, outcome):
    tracks, ms = run25
    if outcome == "refuses":
        with pytest.raises(InputError, match="says the belt ran at 3.5"):
            resolve_belt_speed(GivenBelt(given, "--belt-speed"), tracks, ms)
        trusted = resolve_belt_speed(GivenBelt(given, "--belt-speed"), tracks, ms, trust=True)
        assert trusted.speed_mps == given and trusted.warning
        return
    belt = resolve_belt_speed(GivenBelt(given, "--belt-speed"), tracks, ms)
    assert belt.speed_mps == given and belt.from_markers_mps == pytest.approx(2.5, rel=0.01)
    assert (belt.warning is None) == (outcome == "agrees")


def test_events_and_fit_take_the_speed_from_the_same_file_name(tmp_path, run25, capsys):
    """A trial named T35 whose feet move at 2.5 m/s: both commands refuse it with the same check.
    (A gaitfit marker CSV is in gaitfit's axes, so the fit can compare along the belt; a lab file's
    axes are the lab's until its marker set maps them, and the fit then skips the check.)"""
    tracks, _ = run25
    path = tmp_path / "runT35.csv"
    save_markers_csv(path, tracks)
    assert main(["events", str(path), "--json"]) == 2
    events_err = capsys.readouterr().err
    assert main(["fit", "--trial", str(path), "--out", str(tmp_path / "p.json")]) == 2
    fit_err = capsys.readouterr().err
    for err in (events_err, fit_err):
        assert "says the belt ran at 3.5 m/s, but the stance feet move at 2.5" in err


def test_events_reports_the_given_speed_and_the_feet(tmp_path, run25, capsys):
    tracks, _ = run25
    path = tmp_path / "runT25.trc"
    save_trc(path, tracks)
    assert main(["events", str(path), "--json"]) == 0
    belt = json.loads(capsys.readouterr().out)["belt_speed_mps"]
    assert belt["given"] == 2.5 and belt["used"] == 2.5 and belt["from_markers"] == pytest.approx(2.5, rel=0.01)
