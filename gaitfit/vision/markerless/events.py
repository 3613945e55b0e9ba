"""Gait events from markerless tracks, with the uncertainty a BlazePose foot allows.

- Strikes from the label-free heel envelope: per frame the lower of the two heels (largest
  image v, whatever their labels), so a left/right swap cannot move a strike. A contact is a
  run of frames with the envelope within GROUND_BAND x the body scale (at least 4 jitter SDs) of
  the ground level (the envelope's 95th percentile), runs split by jitter merged; its strike
  is the sub-frame moment (linear) the envelope comes within 3 sigma of the ground (the median
  over the contacts), extrapolated to the ground with the heel's speed there; sigma is the
  envelope's jitter (`jitter_px`, from its second differences). The foot of a contact is the
  heel that is lower on average over it (for the alternation share and the events file).
  Running only: walking's double support joins the steps into one contact.
- Cadence and stride time (what eq 1-2 are fitted to): steps per minute = 60 / median step
  time, stride time = 2 x step time, with a 95 % t-interval from the step times' scatter.
- Toe-off: the moment the lower foot index (the toe envelope) leaves 3 sigma of its own ground
  level, searched up to 0.2 s after the contact's heel run ends and never past the next contact. Each event's SD combines the
  frame quantisation (uniform, 1 / fps / sqrt 12) with the jitter over the foot's speed at
  the crossing; support time = toe-off - strike, SD from both ends. Support and flight are
  vouched for only when that SD is under VOUCH_SHARE of the support time; otherwise the result
  says so, and cadence and stride still come out.
Pixels, v down; times in seconds from the first frame.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

GROUND_BAND = 0.06        # x body scale: a heel this close to the ground level is on it
VOUCH_SHARE = 0.10        # support-time SD / support time below this: support and flight vouched for
MIN_STEPS = 4
MIN_FLIGHT_S = 0.04       # ground-band runs closer than this are one contact (jitter splits them)
MIN_CONTACT_S = 0.06      # ... and runs shorter than this are no contact


@dataclass(frozen=True)
class MarkerlessGait:
    """Strike times [s], cadence (steps/min) and stride time (s) with 95 % intervals, support time ± SD."""
    strikes_s: np.ndarray
    feet: np.ndarray                  # 0 = L, 1 = R (the lower heel at each strike)
    cadence_spm: float
    cadence_ci_spm: tuple[float, float]
    stride_s: float
    stride_ci_s: tuple[float, float]
    support_s: float
    support_sd_s: float
    vouched: bool
    reason: str
    alternating_share: float
    toe_offs_s: np.ndarray | None = None     # per strike, NaN where not found


def events_csv_text(g: MarkerlessGait) -> str:
    """The events file `gaitfit fit --trial ...,events=FILE` reads (foot,event,t_s), feet from the lower heel."""
    rows = ["foot,event,t_s"]
    for t, f, off in zip(g.strikes_s, g.feet, g.toe_offs_s):
        foot = "LR"[int(f)]
        rows.append(f"{foot},strike,{t:.5f}")
        rows.append(f"{foot},toe_off,{off:.5f}" if np.isfinite(off) else f"{foot},toe_off,nan")
    return "\n".join(rows) + "\n"


def _t95(n: int) -> float:
    from scipy.stats import t
    return float(t.ppf(0.975, max(n - 1, 1)))


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    return list(zip(edges[::2], edges[1::2]))


def jitter_px(v: np.ndarray) -> float:
    """White-noise SD of a track from its second differences (var = 6 sigma^2), robust (MAD)."""
    d2 = np.diff(v, 2)
    d2 = d2[np.isfinite(d2)]
    return float(1.4826 * np.median(np.abs(d2)) / np.sqrt(6)) if d2.size else np.nan


def _edge(v, lo, hi, level, *, rising: bool):
    """(sub-frame index, speed px/frame) where v crosses `level`: before the first frame >= level in
    [lo, hi) (rising: the foot coming down, v increasing), or after the last one (the foot leaving)."""
    idx = np.arange(max(lo, 1), min(hi, v.size - 1))
    on = idx[np.nan_to_num(v[idx], nan=-np.inf) >= level]
    if on.size == 0:
        return None
    k = int(on[0]) if rising else int(on[-1])
    j = k - 1 if rising else k + 1
    if not np.isfinite(v[j]) or v[j] == v[k]:
        return None
    frac = float(np.clip((level - v[j]) / (v[k] - v[j]), 0.0, 1.0))
    return j + frac * (k - j), abs(v[k] - v[j])


def _timing_sd(fps, sigma_px, speed_px_frame) -> float:
    """SD of one event time: frame quantisation (uniform), the jitter over the crossing speed, and half
    the extrapolation from the 3-sigma level to the ground (the speed there is itself measured)."""
    return float(np.hypot(np.hypot(1 / fps / np.sqrt(12), sigma_px / (speed_px_frame * fps)),
                          0.5 * 3 * sigma_px / (speed_px_frame * fps)))


def _envelope(v: np.ndarray) -> np.ndarray:
    """The lower of the two feet per frame (largest image v), NaN where neither is seen."""
    out = np.nanmax(np.where(np.isfinite(v), v, -np.inf), axis=1)
    out[~np.isfinite(out)] = np.nan
    return out


def _contacts(env, scale_px, fps):
    """Contacts as (first, end) frame runs within the ground band (at least 4 jitter SDs wide), runs
    closer than MIN_FLIGHT_S merged, shorter than MIN_CONTACT_S dropped; those starting in a gap left out."""
    band = max(GROUND_BAND * scale_px, 4 * jitter_px(env))
    runs = _runs(np.nan_to_num(env, nan=-np.inf) > np.nanpercentile(env, 95) - band)
    merged: list[list[int]] = []
    for a, b in runs:
        if merged and (a - merged[-1][1]) < MIN_FLIGHT_S * fps:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    return [(a, b) for a, b in merged if b - a >= MIN_CONTACT_S * fps and a > 1 and np.isfinite(env[a - 2:a]).all()]


def _ground(v, runs) -> float:
    """The ground level: the median of v over the contacts' frames."""
    inside = np.concatenate([v[a:b] for a, b in runs]) if runs else v
    return float(np.nanmedian(inside))


def _events(env, toe, runs, fps):
    """Per contact (strike s, strike SD, toe-off s or NaN, toe-off SD, first, end frame); the crossings of 3 sigma above the
    ground extrapolated to the ground with the foot's speed there."""
    g_heel, g_toe = _ground(env, runs), _ground(toe, runs)
    s_heel, s_toe = jitter_px(env), jitter_px(toe)
    out = []
    ends = [a for a, _ in runs[1:]] + [toe.size]
    for (a, b), nxt in zip(runs, ends):
        st = _edge(env, a - 1, b, g_heel - 3 * s_heel, rising=True)
        if st is None or st[1] < s_heel:          # crossing slower than the jitter: no timing from it
            continue
        off = _edge(toe, a, min(b + int(0.2 * fps), nxt), g_toe - 3 * s_toe, rising=False)
        if off is not None and off[1] < s_toe:
            off = None
        t_st = (st[0] + 3 * s_heel / st[1]) / fps
        t_off = np.nan if off is None else (off[0] - 3 * s_toe / off[1]) / fps
        out.append((t_st, _timing_sd(fps, s_heel, st[1]), t_off,
                    np.inf if off is None else _timing_sd(fps, s_toe, off[1]), a, b))
    return out


def markerless_gait(heels_v: np.ndarray, toes_v: np.ndarray, fps: float, scale_px: float) -> MarkerlessGait | None:
    """Events of heels_v, toes_v [frame, 2] (L, R image v, NaN = gap); None with fewer than MIN_STEPS steps."""
    env, toe = _envelope(heels_v), _envelope(toes_v)
    if np.isfinite(env).sum() < 10:
        return None
    ev = _events(env, toe, _contacts(env, scale_px, fps), fps)
    strikes = np.array([e[0] for e in ev])
    steps = np.diff(strikes)
    if steps.size < MIN_STEPS:
        return None
    with np.errstate(all="ignore"):
        feet = np.array([int(np.nanargmax(np.nan_to_num(np.nanmean(heels_v[e[4]:e[5]], axis=0), nan=-np.inf)))
                         for e in ev])
    step, n = float(np.median(steps)), steps.size
    half = _t95(n) * float(np.std(steps, ddof=1)) / np.sqrt(n)
    sup = np.array([e[2] - e[0] for e in ev])
    sup_sd = np.array([np.hypot(e[1], e[3]) for e in ev])
    ok = np.isfinite(sup) & np.isfinite(sup_sd)
    support = float(np.median(sup[ok])) if ok.any() else np.nan
    support_sd = float(np.median(sup_sd[ok])) if ok.any() else np.inf
    vouched = bool(np.isfinite(support) and support_sd < VOUCH_SHARE * support)
    reason = ("support and flight vouched for" if vouched else
              f"support and flight not vouched for: support time {1e3 * support:.0f} ± {1e3 * support_sd:.0f} ms "
              f"at {fps:g} fps (the timing SD must be under {100 * VOUCH_SHARE:.0f} % of it)")
    return MarkerlessGait(strikes_s=strikes, feet=feet, cadence_spm=60.0 / step,
                          cadence_ci_spm=(60.0 / (step + half), 60.0 / max(step - half, 1e-9)),
                          stride_s=2 * step, stride_ci_s=(2 * (step - half), 2 * (step + half)),
                          support_s=support, support_sd_s=support_sd, vouched=vouched, reason=reason,
                          alternating_share=float(np.mean(feet[1:] != feet[:-1])),
                          toe_offs_s=np.array([e[2] for e in ev]))
