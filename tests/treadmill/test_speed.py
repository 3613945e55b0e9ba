"""Speed and distance from pulses: simulated belts with known speed, every rule of gaitfit.model.speed."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import event, given, settings
from hypothesis import strategies as st

from gaitfit.errors import InputError
from gaitfit.model.pulses import PulseGap
from gaitfit.model.speed import SpeedEstimator, SpeedSettings, analyse_pulses, summarise

TOL = 0.002          # the 0.2 %
DS = 0.01


def belt(v_of_t, duration_s, *, delta_s_m=DS, jitter_s=0.0, seed=0, dt=1e-5):
    """Pulse times of a belt with speed v_of_t (m/s): pulse k when the travelled distance
    reaches k * delta_s_m, plus Gaussian timing jitter (kept non-decreasing)."""
    t = np.arange(0.0, duration_s, dt)
    s = np.concatenate([[0.0], np.cumsum(0.5 * (v_of_t(t[1:]) + v_of_t(t[:-1])) * dt)])
    k = np.arange(int(s[-1] / delta_s_m) + 1)
    tk = np.interp(k * delta_s_m, s, t)
    tk = tk + np.random.default_rng(seed).normal(0.0, jitter_s, tk.size)
    return np.maximum.accumulate(tk)


def constant(v):
    return lambda t: np.full_like(t, v)


@pytest.mark.parametrize("v, delta", [(1.0, 0.01), (3.0, 0.01), (6.0, 0.01), (3.0, 0.05)])
def test_constant_speed_within_0p2_percent_and_distance_exact(v, delta):
    t = belt(constant(v), 20.0, delta_s_m=delta, jitter_s=1e-4, seed=int(v * 10))
    a = analyse_pulses(np.arange(t.size), t, delta_s_m=delta)
    assert a.distance_m == (t.size - 1) * delta and a.dropouts == 0 and a.bounces == 0
    steady = t[t > t[0] + 1.0]
    err = np.abs(a.speed_at(steady) / v - 1)
    assert err.max() < TOL, err.max()
    s = summarise(a)
    assert abs(s["speed_mps"]["mean"] / v - 1) < TOL and s["pulses"] == t.size


def test_missed_pulses_are_detected_and_distance_stays_exact():
    t = belt(constant(3.0), 20.0, jitter_s=1e-4, seed=3)
    rng = np.random.default_rng(4)
    singles = rng.choice(np.arange(20, t.size - 20, 40), 80, replace=False)
    drop = np.concatenate([singles, [1001, 1002, 3001, 3002, 3003]])          # isolated, pairs, a triple
    kept = np.setdiff1d(np.arange(t.size), drop)
    a = analyse_pulses(np.arange(kept.size), t[kept], delta_s_m=DS)          # the sensor missed them: renumbered
    assert a.dropouts == drop.size
    assert a.distance_m == pytest.approx((t.size - 1) * DS, abs=1e-9)
    assert np.abs(a.speed_at(t[kept][t[kept] > 1.5]) / 3.0 - 1).max() < TOL


def test_pulses_counted_but_not_timed_keep_the_distance_without_inference():
    t = belt(constant(3.0), 10.0, jitter_s=1e-4, seed=5)
    kept = np.setdiff1d(np.arange(t.size), np.arange(50, t.size - 50, 7))     # seq keeps the count
    a = analyse_pulses(kept, t[kept], delta_s_m=DS)
    assert a.dropouts == 0 and a.distance_m == pytest.approx((t.size - 1) * DS, abs=1e-9)
    assert np.abs(a.speed_at(t[kept][t[kept] > 1.5]) / 3.0 - 1).max() < TOL


def test_duplicates_and_bounces_are_dropped_and_counted():
    t = belt(constant(3.0), 10.0, jitter_s=1e-4, seed=6)
    clean = analyse_pulses(np.arange(t.size), t, delta_s_m=DS)
    dup = np.sort(np.concatenate([np.arange(t.size), np.arange(100, 2000, 50)]))
    a = analyse_pulses(dup, t[dup], delta_s_m=DS)
    assert a.duplicates == len(range(100, 2000, 50)) and a.distance_m == clean.distance_m
    bounce_after = np.arange(200, 2500, 100)
    tb = np.sort(np.concatenate([t, t[bounce_after] + 2e-4]))               # contact bounce 0.2 ms later
    b = analyse_pulses(np.arange(tb.size), tb, delta_s_m=DS)
    assert b.bounces == bounce_after.size and b.distance_m == pytest.approx(clean.distance_m, abs=1e-9)
    np.testing.assert_allclose(b.speed_at(t[300:]), clean.speed_at(t[300:]), rtol=1e-9)


@pytest.mark.parametrize("window_s", [SpeedSettings().window_s, SpeedSettings().wobble_window_s, 0.3])
def test_speed_step_settles_within_the_stated_lag(window_s):
    v1, v2, t_step = 2.0, 4.0, 5.0
    t = belt(lambda x: np.where(x < t_step, v1, v2), 10.0)
    a = analyse_pulses(np.arange(t.size), t, delta_s_m=DS, settings=SpeedSettings(window_s=window_s))
    lag = window_s + DS / v2                                                  # window + one pulse interval
    before = t[(t > 1.0) & (t <= t_step)]
    after = t[t >= t_step + lag]
    assert np.abs(a.speed_at(before) / v1 - 1).max() < TOL
    assert np.abs(a.speed_at(after) / v2 - 1).max() < TOL
    assert a.speed_at(t_step + window_s / 2)[0] == pytest.approx((v1 + v2) / 2, rel=0.02)  # delay window/2
    assert a.speed_at(t_step + 0.9 * window_s)[0] < v2 * (1 - TOL)                     # not settled before


def test_timeout_reads_zero_and_a_restart_after_a_stop_invents_no_pulses():
    def v(x):   # run at 3 m/s, brake to a stop at 4 s, stand, accelerate again from 8 s
        return np.clip(3.0 - 1.5 * np.clip(x - 2.0, 0, None), 0, None) + np.clip(0.5 * (x - 8.0), 0, 3.0)
    t = belt(v, 14.0, jitter_s=5e-5, seed=7)
    a = analyse_pulses(np.arange(t.size), t, delta_s_m=DS)
    timeout = SpeedSettings().timeout_s(DS)
    last_before = t[t < 6.0][-1]
    assert a.speed_at(last_before + 1.01 * timeout)[0] == 0.0 and a.speed_at(7.0)[0] == 0.0
    assert a.speed_at(last_before + 0.5 * timeout)[0] > 0.0
    assert a.stops >= 1 and a.dropouts == 0 and a.distance_m == (t.size - 1) * DS


def wobble_belt(v0, amp, f_hz):
    return lambda x: v0 * (1 + amp * np.sin(2 * np.pi * f_hz * x))


@pytest.mark.parametrize("which", ["wobble_window_s", "window_s"])
def test_within_stride_wobble_is_kept_or_smoothed_as_stated(which):
    v0, amp, f = 3.0, 0.05, 2.8                                               # ~3 % at the step frequency
    t = belt(wobble_belt(v0, amp, f), 12.0, jitter_s=5e-5, seed=8)
    w = getattr(SpeedSettings(), which)
    a = analyse_pulses(np.arange(t.size), t, delta_s_m=DS, settings=SpeedSettings(window_s=w))
    q = np.linspace(3.0, 11.0, 4000)
    est = a.speed_at(q)
    basis = np.stack([np.ones_like(q), np.sin(2 * np.pi * f * q), np.cos(2 * np.pi * f * q)], axis=1)
    coef = np.linalg.lstsq(basis, est, rcond=None)[0]
    measured = np.hypot(coef[1], coef[2]) / v0
    expected = amp * abs(np.sinc(f * w))                                      # the boxcar's stated gain
    assert measured == pytest.approx(expected, rel=0.1, abs=0.002)
    if which == "wobble_window_s":
        assert measured > 0.9 * amp


def test_gap_makes_speed_unknown_and_counts_only_pulses_seen():
    t = belt(constant(3.0), 10.0, jitter_s=1e-4, seed=9)
    seen = (t < 4.0) | (t > 6.0)
    seq = np.arange(t.size)[seen]
    before = seq[t[seen] < 4.0][-1]
    seq = np.where(seq > before, seq - (seq[seq > before][0] - before - 3), seq)  # reader's count: 3 after baseline
    gap = PulseGap(int(before), 4.0, 6.0, "unplugged")
    a = analyse_pulses(seq, t[seen], delta_s_m=DS, gaps=[gap])
    assert np.isnan(a.speed_at([4.5, 5.9, 6.0])).all()
    assert a.dropouts == 0 and a.distance_m == pytest.approx((seq[-1] - seq[0]) * DS)
    after = t[seen][t[seen] > 6.5]
    assert np.abs(a.speed_at(after) / 3.0 - 1).max() < TOL


def test_decreasing_timestamps_are_an_error():
    with pytest.raises(InputError, match="non-decreasing"):
        analyse_pulses([0, 1, 2], [0.0, 0.2, 0.1], delta_s_m=DS)
    e = SpeedEstimator(delta_s_m=DS)
    e.push(0, 1.0)
    with pytest.raises(InputError, match="non-decreasing"):
        e.push(1, 0.5)


ROW_KINDS = {"ok": (1, 3.3e-3), "dup": (0, 0.0), "bounce": (1, 2e-4), "drop": (1, 6.6e-3), "drop2": (1, 9.9e-3),
             "stop": (1, 0.08), "multi": (2, 6.6e-3), "same_t": (1, 0.0)}


@st.composite
def pulse_rows(draw):
    n = draw(st.integers(1, 150))
    kinds = draw(st.lists(st.sampled_from(["ok"] * 8 + sorted(ROW_KINDS)), min_size=n, max_size=n))
    jitter = draw(st.lists(st.floats(-3e-4, 3e-4), min_size=n, max_size=n))
    steps = [(ROW_KINDS[k][0], ROW_KINDS[k][1] + (j if ROW_KINDS[k][1] > 1e-3 else 0.0)) for k, j in zip(kinds, jitter)]
    gap_at = draw(st.lists(st.integers(0, max(n - 2, 0)), max_size=3))
    return steps, gap_at


@settings(max_examples=200, deadline=None)
@given(pulse_rows(), st.sampled_from([0.05, 0.3, 1.0]), st.booleans())
def test_live_estimator_gives_the_offline_numbers(rows_and_gaps, window_s, infer):
    steps, gap_at = rows_and_gaps
    seq = np.cumsum([s for s, _ in steps])
    t = np.cumsum([d for _, d in steps])
    gap_rows = sorted(set(i for i in gap_at if i < len(steps) - 1))
    gaps = [PulseGap(int(seq[i]), float(t[i]), float(t[i + 1]), "unplugged") for i in gap_rows
            if seq[i + 1] > seq[i]]
    s = SpeedSettings(window_s=window_s, infer_dropouts=infer)
    offline = analyse_pulses(seq, t, delta_s_m=DS, gaps=gaps, settings=s)
    live = SpeedEstimator(delta_s_m=DS, settings=s)
    for name in ("dropouts", "bounces", "duplicates", "stops"):
        event(f"{name}: {bool(getattr(offline, name))}")
    event(f"gaps: {bool(gaps)}")
    pending = {g.after_seq: g for g in gaps}
    for i, (q, ti) in enumerate(zip(seq.tolist(), t.tolist())):
        live.push(q, ti)
        nxt = t[i + 1] if i + 1 < t.size else ti + 0.2
        if q in pending and (i + 1 == t.size or seq[i + 1] != q):
            g = pending.pop(q)
            queries = [ti]
            live.mark_gap(g.t_start_s, g.t_end_s)
            queries += [max(ti, g.t_start_s)]
        else:
            queries = [ti, 0.5 * (ti + nxt), nxt - 1e-9 if nxt > ti else ti]
        for tq in queries:
            if tq >= ti and (i + 1 == t.size or tq < nxt):
                np.testing.assert_allclose(live.speed_at(tq), offline.speed_at(tq)[0], rtol=1e-9, atol=1e-12)
    assert live.distance_m == pytest.approx(offline.distance_m, abs=1e-12)
    assert (live.pulses, live.dropouts, live.bounces, live.duplicates, live.stops) == \
        (offline.pulses, offline.dropouts, offline.bounces, offline.duplicates, offline.stops)


def test_summary_has_the_documented_keys():
    t = belt(constant(2.5), 5.5, jitter_s=1e-4)
    s = summarise(analyse_pulses(np.arange(t.size), t, delta_s_m=DS))
    assert {"duration_s", "pulses", "distance_m", "speed_mps", "dropouts"} <= set(s)
    assert set(s["speed_mps"]) == {"mean", "min", "max"} and len(s["speed_per_s_mps"]) == 5


def test_speed_never_reads_above_the_belt_bound_at_a_segment_start():
    # one row, then a report counting 3 pulses 1 ms later (accepted: not faster than the
    # debounce interval per row); the window clipped at the start would say 30 m/s
    seq, t = np.array([4, 7, 8]), np.array([0.2840, 0.2850, 0.30])
    s = SpeedSettings()
    offline = analyse_pulses(seq, t, delta_s_m=0.01, settings=s).speed_at(np.array([0.2855]))
    live = SpeedEstimator(delta_s_m=0.01, settings=s)
    live.push_many(seq[:2], t[:2])
    assert offline[0] == pytest.approx(s.max_speed_mps)
    assert live.speed_at(0.2855) == pytest.approx(s.max_speed_mps)
