"""Property tests: any pulse stream keeps the avatar's phase monotone and bounded per tick;
the pose CSV reader takes back what the writer wrote and names bad files."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.export.pose_csv import load_pose_csv, save_pose_csv
from gaitfit.model.profile import paper_default_profile
from gaitfit.runtime.model import RuntimeModel
from gaitfit.runtime.phase import PhaseSettings
from gaitfit.runtime.pipeline import Runtime

MODEL = RuntimeModel.from_profile(paper_default_profile())
FPS = 60.0

# a pulse stream: intervals between rows (s) and pulses per row; some intervals long (stops)
rows = st.lists(st.tuples(st.floats(0.0005, 0.4), st.integers(1, 4)), min_size=2, max_size=120)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rows=rows, mode=st.sampled_from(["lt", "exact"]), gap_at=st.integers(0, 200))
# found by hypothesis: a 3-pulse report 1 ms after the first row read as 30 m/s (0.43 m in a frame)
@example(rows=[(0.284, 4), (0.001, 3), (0.4, 1)], mode="lt", gap_at=200)
@example(rows=[(0.284, 4), (0.001, 3), (0.4, 1)], mode="exact", gap_at=200)
def test_any_pulse_stream_keeps_phase_monotone_and_bounded(rows, mode, gap_at):
    rt = Runtime(MODEL, delta_s_m=0.01, mode=mode)
    t, seq, events = 0.0, 0, []
    for i, (dt, n) in enumerate(rows):
        t += dt
        seq += n
        events.append(("pulse", seq, t))
        if i == gap_at:
            events.append(("gap", t + 1e-3, math.inf))
    phases, dists, k = [], [], 0
    for n in range(int((t + 0.5) * FPS)):
        now = n / FPS
        while k < len(events) and events[k][-1 if events[k][0] == "pulse" else 1] <= now:
            e = events[k]
            rt.push(e[1], e[2]) if e[0] == "pulse" else rt.gap(e[1], e[2])
            k += 1
        f = rt.frame(now)
        assert np.all(np.isfinite(f.points_m)) and np.all(np.isfinite(f.angles_rad))
        phases.append(f.phase)
        dists.append(f.distance_m)
    steps = np.diff(phases)
    assert steps.min() >= 0
    cap = PhaseSettings().max_rate_factor * 10.0 + PhaseSettings().max_rate_extra_mps   # 10 m/s: debounce limit
    assert np.diff(dists).max(initial=0) <= cap / FPS + 1e-9


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(speed=st.floats(0.5, 6.0), n=st.integers(1, 30))
def test_pose_csv_round_trip_property(tmp_path, speed, n):
    rt = Runtime(MODEL, delta_s_m=0.01, mode="exact")
    dt = 0.01 / speed
    for k in range(400):
        rt.push(k, k * dt)
    frames = [rt.frame(400 * dt * (i + 1) / (n + 1)) for i in range(n)]
    path = tmp_path / f"p{n}.csv"
    back = load_pose_csv(save_pose_csv(path, frames))
    assert len(back["frame"]) == n
    np.testing.assert_allclose(back["speed [m/s]"], [f.speed_mps for f in frames], atol=1e-6)
    np.testing.assert_allclose(back["R.toe x [m]"], [f.points_m[9, 0] for f in frames], atol=1e-6)


@given(text=st.text(max_size=200))
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_pose_csv_reader_names_the_file_on_garbage(tmp_path, text):
    path = tmp_path / "bad.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match="bad.csv"):
        load_pose_csv(path)


@given(row=st.lists(st.text(alphabet="0123456789.,-eax", max_size=8), min_size=1, max_size=5))
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
def test_pose_csv_reader_names_the_line_of_a_bad_row(tmp_path, row):
    from gaitfit.export.pose_csv import COLUMNS
    path = tmp_path / "rows.csv"
    path.write_text(",".join(COLUMNS) + "\n" + ",".join(row) + "\n", encoding="utf-8")
    with pytest.raises(InputError, match="rows.csv, line 2"):
        load_pose_csv(path)
