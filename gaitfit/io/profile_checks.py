"""Physical plausibility of a loaded profile: laws, segment lengths and format versions.

A profile file can be valid JSON with finite numbers and still describe no runner: a
negative support time, a 1 km thigh, a fit section from a newer gaitfit. Replaying or
reporting such a profile gives an avatar that floats or strides kilometres with exit 0,
so `load_profile` refuses it here, with the file, the quantity, its value and the range.

Ranges (physical reasons, not fitted on data):
- laws over the profile's speed range (its fitted trials' speeds, else 2-6 m/s, the paper's
  running range): support time > 0; flight time >= -DOUBLE_SUPPORT_MARGIN_S (slow jogging
  may have a brief double support, running has none); stride length within
  STRIDE_LENGTH_M (shuffling to the longest sprint strides, ~2.8 m steps); cycle time
  within CYCLE_TIME_S (cadence 60-300 steps/min).
- segment lengths and skeleton extras: the paper's proportions at statures 1.0-2.3 m,
  each proportion allowed SEGMENT_PROPORTION_SLACK either way; and, from the table of
  plausible ranges (gaitfit.checks.PLAUSIBLE, with sources): each segment against the
  profile's own stature (Winter's proportions), right against left of each paired segment
  (swapped or mislabelled sides), the laws' duty factor, and every joint angle and its excursion over a cycle (a joint's
  anatomical range of motion).
"""
from __future__ import annotations

import numpy as np

from gaitfit.checks import outside, plausible
from gaitfit.errors import InputError
from gaitfit.model.angles import PROFILE_JOINTS

FIT_FORMAT_VERSION = 1   # the profile's "fit" block (gaitfit.fit writes it, this reader checks it)

DEFAULT_SPEED_RANGE_MPS = (2.0, 6.0)
DOUBLE_SUPPORT_MARGIN_S = 0.05
STRIDE_LENGTH_M = (0.3, 6.0)
CYCLE_TIME_S = (0.4, 2.0)
STATURE_M = (1.0, 2.3)
SEGMENT_PROPORTION_SLACK = 0.3


def speed_range_mps(fit: dict) -> tuple[float, float]:
    """The speeds the profile was fitted at, else DEFAULT_SPEED_RANGE_MPS."""
    speeds = [t.get("predicted", {}).get("speed_mps") for t in fit.get("trials", []) if isinstance(t, dict)]
    speeds = [float(v) for v in speeds if isinstance(v, (int, float))]
    return (min(speeds), max(speeds)) if speeds else DEFAULT_SPEED_RANGE_MPS


def _law_problems(profile, speeds) -> list[str]:
    from gaitfit.model.laws import gait_timing
    t = gait_timing(profile.laws, speeds, profile.body, validate=False)
    checks = (("support time", np.asarray(t.support_time_s), 0.0, np.inf, "s"),
              ("flight time", np.asarray(t.flight_time_s), -DOUBLE_SUPPORT_MARGIN_S, np.inf, "s"),
              ("stride length", np.asarray(t.stride_length_m), *STRIDE_LENGTH_M, "m"),
              ("cycle time", np.asarray(t.cycle_time_s), *CYCLE_TIME_S, "s"))
    out = []
    for name, x, lo, hi, unit in checks:
        bad = ~np.isfinite(x) | (x <= lo if name == "support time" else x < lo) | (x > hi)
        if bad.any():
            k = int(np.argmax(bad))
            rng = "> 0" if name == "support time" else f"within [{lo:g}, {hi:g}]"
            out.append(f"the laws give {name} {x[k]:.4g} {unit} at {speeds[k]:.2f} m/s; a runner's is {rng} {unit}")
    return out


def _skeleton_problems(profile) -> list[str]:
    from gaitfit.model.skeleton import PAPER_EXTRAS, PAPER_LENGTHS, SEGMENTS, STANDING_HEIGHT_UNITS
    sk = profile.skeleton
    items = list(zip(SEGMENTS, PAPER_LENGTHS, np.asarray(sk.lengths_m, float)))
    items += [(f"{k}_m", v, float(getattr(sk, f"{k}_m"))) for k, v in PAPER_EXTRAS.items()]
    out = []
    for name, units, value in items:
        lo = units / STANDING_HEIGHT_UNITS * STATURE_M[0] * (1 - SEGMENT_PROPORTION_SLACK)
        hi = units / STANDING_HEIGHT_UNITS * STATURE_M[1] * (1 + SEGMENT_PROPORTION_SLACK)
        if not (np.isfinite(value) and lo <= value <= hi):
            out.append(f"skeleton {name} = {value:.4g} m is outside the human range [{lo:.3f}, {hi:.3f}] m")
    return out


PAIRS = (("r_thigh", "l_thigh"), ("r_shank", "l_shank"), ("r_foot", "l_foot"), ("r_upper_arm", "l_upper_arm"),
         ("r_forearm", "l_forearm"))
SIDES_CAUSE = "are the left and right markers swapped or mislabelled (--markerset, the static trial)?"
UNITS_CAUSE = "are the markers in the units and axes the marker set says (mm read as m, axes swapped)?"


def _body_problems(profile) -> list[str]:
    """Segments against the profile's own stature, and right against left (gaitfit.checks.PLAUSIBLE)."""
    from gaitfit.model.skeleton import PAPER_LENGTHS, SEG, SEGMENTS, STANDING_HEIGHT_UNITS
    lengths = np.asarray(profile.skeleton.lengths_m, float)
    height = float(profile.skeleton.height_m)
    slack = plausible("segment_proportion_slack")[1]
    out = []
    for name, units, value in zip(SEGMENTS, PAPER_LENGTHS, lengths):
        ratio = value / height / (units / STANDING_HEIGHT_UNITS)
        if np.isfinite(ratio) and abs(ratio - 1.0) > slack:
            out.append(f"skeleton {name} = {value:.3f} m is {100 * (ratio - 1):+.0f} % off a {height:.2f} m "
                       f"runner's proportion ({units / STANDING_HEIGHT_UNITS:.3f} x stature, within +-{100 * slack:.0f} "
                       f"%: Winter 2009); {UNITS_CAUSE}")
    for r, lft in PAIRS:
        a, b = lengths[SEG[r]], lengths[SEG[lft]]
        line = outside("left_right_asymmetry", abs(a - b) / ((a + b) / 2), f"|{r} - {lft}| / mean "
                       f"({a:.3f} m vs {b:.3f} m)", SIDES_CAUSE)
        out += [line] if line else []
    return out


def _timing_problems(profile, speeds) -> list[str]:
    from gaitfit.model.laws import gait_timing
    t = gait_timing(profile.laws, speeds, profile.body, validate=False)
    cyc, sup = np.asarray(t.cycle_time_s, float), np.asarray(t.support_time_s, float)
    out = []
    for name, x, what in (("duty_factor", sup / cyc, "duty factor (support / cycle)"),):
        lines = [(k, outside(name, float(v), f"the laws' {what} at {speeds[k]:.2f} m/s")) for k, v in enumerate(x)]
        out += [line for _, line in lines if line][:1]
    return out


def _pose_problems(profile) -> list[str]:
    from gaitfit.model.motion import fourier_series
    deg = np.rad2deg(np.asarray(fourier_series(np.linspace(0, 1, 101), profile.profile.angle_coef_rad), float))
    out = []
    for j, name in enumerate(PROFILE_JOINTS):
        x = deg[..., j]
        worst = float(x[np.argmax(np.abs(x))])
        for line in (outside("joint_angle_deg", worst, f"profile {name} angle"),
                     outside(f"rom_deg_{name}", float(x.max() - x.min()), f"profile {name} excursion over a cycle",
                             "angles in radians read as degrees, or a joint's markers swapped?")):
            out += [line] if line else []
    return out


def _version_problems(fit: dict) -> list[str]:
    if "fit_format_version" not in fit:
        return []
    v = fit["fit_format_version"]
    if v != FIT_FORMAT_VERSION:
        return [f"fit.fit_format_version = {v!r}; this gaitfit reads {FIT_FORMAT_VERSION}"]
    return []


def profile_problems(profile) -> list[str]:
    """Every reason the profile is not a plausible runner ([] when it is)."""
    lo, hi = speed_range_mps(profile.fit)
    speeds = np.linspace(lo, hi, 25)
    return (_version_problems(profile.fit) + _skeleton_problems(profile) + _body_problems(profile)
            + _law_problems(profile, speeds) + _timing_problems(profile, speeds) + _pose_problems(profile))


def validate_profile(profile, path="<profile>"):
    """The profile unchanged, or InputError naming the file and every implausible quantity."""
    problems = profile_problems(profile)
    if problems:
        raise InputError(f"{path}: not a plausible runner profile:\n" + "\n".join(f"  * {p}" for p in problems))
    return profile
