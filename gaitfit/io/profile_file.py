"""Profile files: a RunnerProfile as versioned JSON, validated on load, written atomically.

    {"format": "gaitfit-profile", "format_version": 4, "gaitfit_version": "0.1.0", "name": ...,
     "laws": {"normalization": "leg",
              "stride": {"form": "power", "a":.., "b":..},
              "support": {"form": "linear_in_cycle", "per_cycle":.., "offset":..},
              "flight": {"form": "linear_in_cycle", "per_cycle":.., "offset":..}},
     "skeleton": {"lengths_m": {segment: m, ...}, "hip_half_width_m":.., "shoulder_half_width_m":..,
                  "heel_back_m":.., "heel_down_m":..},
     "profile": {"angle_coef_deg": {joint: [c0, a1, b1, ...], ...}, "root_coef_m": [[x...], [y...]],
                 "angle_delta_deg": {joint: [...]},     (optional: each leg its own, right - left)
                 "speed_slope": {"reference_speed_mps":.., "gearing": "stride_length" | "speed",
                                 "angle_coef_deg_per_mps": {joint: [...]},
                                 "angle_delta_deg_per_mps": {joint: [...]},   (optional)
                                 "root_coef_m_per_mps": [[...], [...]]}},   (optional)
     "fit": {...}, "provenance": {...}}

Each law is stored as its form's name (gaitfit.model.laws.LAW_FORMS) and the form's coefficients.
Version 1 files (laws as the flat a, b, c1, c0, d1, d0 of the paper's forms) are still read.
The optional speed slope (gaitfit.model.motion.SpeedSlope: the profile at speed v is the profile plus
dv(v) x the slope) is replayed by the runtime. Its "gearing" says what dv follows: "stride_length"
(eq 1 of the file's own laws and skeleton) or "speed" (v - reference). Version 3 added it; older
files (and files without it) are geared by speed, as they were written; files written before the
speed slope had its own place kept it in fit.profile_slope_per_mps, which is read as the same.
Version 4 added each leg's own series (gaitfit.model.motion.JointProfiles.side_delta_rad: right =
shared + Δ/2, left = shared - Δ/2, each in its own phase) and per-side lengths in the skeleton
(whose lengths_m always had both sides); without "angle_delta_deg" a profile is symmetric, and
every older file is read as symmetric, as it was written.
"""
from __future__ import annotations

import json
from pathlib import Path

import jax.numpy as jnp
import numpy as np

from gaitfit import __version__
from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.errors import InputError
from gaitfit.io.profile_checks import speed_range_mps, validate_profile
from gaitfit.io.text import read_text
from gaitfit.atomic import write_atomic
from gaitfit.model.laws import (LAW_COEFFICIENTS, LAW_FORMS, LAW_ROLES, NORMALIZATIONS, BodySize, GaitLaws,
                               accepts, forms_for)
from gaitfit.model.motion import SLOPE_GEARINGS, JointProfiles, SpeedSlope, StrideGearing
from gaitfit.model.profile import RunnerProfile
from gaitfit.model.skeleton import SEGMENTS, skeleton_from_lengths

FORMAT = "gaitfit-profile"
FORMAT_VERSION = 4
READABLE_VERSIONS = (1, 2, 3, 4)
SIDE_DELTA_FROM_VERSION = 4
SLOPE_SUFFIX = "_per_mps"
SKELETON_EXTRAS = ("hip_half_width_m", "shoulder_half_width_m", "heel_back_m", "heel_down_m")


def profile_to_dict(p: RunnerProfile) -> dict:
    sk = p.skeleton
    return {
        "format": FORMAT, "format_version": FORMAT_VERSION, "gaitfit_version": __version__, "name": p.name,
        "laws": laws_to_dict(p.laws),
        "skeleton": {"lengths_m": dict(zip(SEGMENTS, map(float, sk.lengths_m))),
                     **{k: float(getattr(sk, k)) for k in SKELETON_EXTRAS}},
        "profile": {**_series_to_dict(p.profile, ""), **_slope_to_dict(p.speed_slope)},
        "fit": p.fit, "provenance": p.provenance,
    }


def _series_to_dict(prof: JointProfiles, suffix: str) -> dict:
    by_joint = lambda c: dict(zip(PROFILE_JOINTS, np.rad2deg(np.asarray(c)).tolist()))
    delta = {} if prof.symmetric else {f"angle_delta_deg{suffix}": _sided_joints(by_joint(prof.side_delta_rad))}
    return {f"angle_coef_deg{suffix}": by_joint(prof.angle_coef_rad), **delta,
            f"root_coef_m{suffix}": np.asarray(prof.root_coef_m).tolist()}


def _sided_joints(rows: dict) -> dict:
    """The per-side rows without the trunk (it has no side: its row of a side difference is 0)."""
    if any(rows[PROFILE_JOINTS[0]]):
        raise ValueError("a profile's side difference has a trunk series; the trunk has no side")
    return {j: v for j, v in rows.items() if j != PROFILE_JOINTS[0]}


def _slope_to_dict(slope: SpeedSlope | None) -> dict:
    if slope is None:
        return {}
    lo, hi = float(slope.speed_min_mps), float(slope.speed_max_mps)
    held = {"speed_range_mps": [lo, hi]} if np.isfinite(lo) and np.isfinite(hi) else {}
    return {"speed_slope": {"reference_speed_mps": float(slope.reference_speed_mps), **held,
                            "gearing": slope.gearing_name, **_series_to_dict(slope.slope, SLOPE_SUFFIX)}}


def laws_to_dict(laws: GaitLaws) -> dict:
    return {"normalization": laws.normalization,
            **{r: {"form": f.name, **{k: float(v) for k, v in f.coefficients().items()}} for r, f in laws.forms().items()}}


def save_profile(path, p: RunnerProfile) -> Path:
    return write_atomic(path, json.dumps(profile_to_dict(p), indent=2, allow_nan=False) + "\n")


def _get(d: dict, key: str, kind, path, where: str):
    if key not in d:
        raise InputError(f"{path}: missing {where}{key!r}")
    value = d[key]
    if kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    if kind is not float and isinstance(value, kind):
        return value
    raise InputError(f"{path}: {where}{key!r} should be {kind.__name__}, found {type(value).__name__} {value!r:.60}")


def _laws(d, path, version: int) -> GaitLaws:
    laws = _get(d, "laws", dict, path, "")
    norm = _get(laws, "normalization", str, path, "laws.")
    if norm not in NORMALIZATIONS:
        raise InputError(f"{path}: laws.normalization = {norm!r}; expected one of {NORMALIZATIONS}")
    if version == 1:    # the paper's forms, flat coefficients
        return GaitLaws.from_coefficients({k: _get(laws, k, float, path, "laws.") for k in LAW_COEFFICIENTS},
                                          normalization=norm)
    forms = {r: _form(_get(laws, r, dict, path, "laws."), r, path) for r in LAW_ROLES}
    try:
        return GaitLaws(**forms, normalization=norm)
    except ValueError as exc:       # a flight-only form (step_closure) as eq 3
        raise InputError(f"{path}: laws: {exc}") from None


def _form(d: dict, role: str, path):
    name = _get(d, "form", str, path, f"laws.{role}.")
    cls = LAW_FORMS.get(name)
    if cls is None or not accepts(role, cls):
        why = (f" ({name!r} is a flight-only form: it needs the support time)"
               if cls is not None and role == "support" and accepts("flight", cls) else "")
        raise InputError(f"{path}: laws.{role}.form = {name!r}; expected one of {sorted(forms_for(role))}{why}")
    extra = sorted(set(d) - {"form", *cls.field_names()})
    if extra:      # e.g. a form renamed by hand with the old form's coefficients left behind
        raise InputError(f"{path}: laws.{role}: {extra} are not coefficients of the {name!r} form "
                         f"(its coefficients: {list(cls.field_names()) or 'none'})")
    return cls.from_coefficients({k: _get(d, k, float, path, f"laws.{role}.") for k in cls.field_names()})


def _skeleton(d, path):
    sk = _get(d, "skeleton", dict, path, "")
    lengths = _get(sk, "lengths_m", dict, path, "skeleton.")
    vals = [_get(lengths, s, float, path, "skeleton.lengths_m.") for s in SEGMENTS]
    try:
        return skeleton_from_lengths(np.asarray(vals), **{k: _get(sk, k, float, path, "skeleton.") for k in SKELETON_EXTRAS})
    except ValueError as exc:
        raise InputError(f"{path}: skeleton: {exc}") from None


def _profile(d, path) -> JointProfiles:
    return _series(_get(d, "profile", dict, path, ""), path, "profile.", "", sides=_has_sides(d))


def _has_sides(d) -> bool:
    """Whether the file's format has per-side series (older ones are symmetric as written)."""
    return d.get("format_version") >= SIDE_DELTA_FROM_VERSION


def _speed_slope(d, path, base: JointProfiles, laws: GaitLaws, body: BodySize) -> SpeedSlope | None:
    """profile.speed_slope, or (files written before it) the fit's profile_slope_per_mps; None without.
    Geared by stride length: eq 1 of the file's laws and body (its skeleton's)."""
    pr, fit = d["profile"], d.get("fit") or {}
    if "speed_slope" in pr:
        sl = _get(pr, "speed_slope", dict, path, "profile.")
        slope = _series(sl, path, "profile.speed_slope.", SLOPE_SUFFIX, sides=_has_sides(d))
        v_ref = _get(sl, "reference_speed_mps", float, path, "profile.speed_slope.")
    elif isinstance(fit.get("profile_slope_per_mps"), dict) and isinstance(fit.get("reference_speed_mps"), (int, float)):
        slope = _series(fit["profile_slope_per_mps"], path, "fit.profile_slope_per_mps.", "", listed=True)
        v_ref = float(fit["reference_speed_mps"])
    else:
        return None
    if slope.angle_coef_rad.shape != base.angle_coef_rad.shape or not v_ref > 0:
        raise InputError(f"{path}: profile speed slope: expected series of the profile's shape "
                         f"{tuple(base.angle_coef_rad.shape)} and a reference speed > 0; found "
                         f"{tuple(slope.angle_coef_rad.shape)} and {v_ref!r}")
    lo, hi = _slope_range(pr.get("speed_slope", {}), fit, path)
    gearing = pr.get("speed_slope", {}).get("gearing", "speed")
    if gearing not in SLOPE_GEARINGS:
        raise InputError(f"{path}: profile.speed_slope.gearing = {gearing!r:.60}; expected one of {SLOPE_GEARINGS}")
    return SpeedSlope(slope, v_ref, lo, hi, StrideGearing(laws, body) if gearing == "stride_length" else None)


def _slope_range(sl: dict, fit: dict, path) -> tuple[float, float]:
    """profile.speed_slope.speed_range_mps, else (older files) the speeds the fit's trials ran
    at, else unbounded."""
    if "speed_range_mps" not in sl:
        return speed_range_mps(fit) if fit.get("trials") else (-np.inf, np.inf)
    r = sl["speed_range_mps"]
    if not (isinstance(r, list) and len(r) == 2 and all(isinstance(v, (int, float)) for v in r) and 0 < r[0] <= r[1]):
        raise InputError(f"{path}: profile.speed_slope.speed_range_mps: expected [low, high] m/s with "
                         f"0 < low <= high, found {r!r}")
    return float(r[0]), float(r[1])


def _series(pr: dict, path, where: str, suffix: str, listed: bool = False, sides: bool = False) -> JointProfiles:
    """Angle series (degrees, by joint; or one list per joint in PROFILE_JOINTS order) and root series;
    sides: with the optional right-minus-left series (angle_delta_deg)."""
    key = f"angle_coef_deg{suffix}"
    coef = _get(pr, key, list if listed else dict, path, where)
    rows = coef if listed else [_get(coef, j, list, path, f"{where}{key}.") for j in PROFILE_JOINTS]
    root = _get(pr, f"root_coef_m{suffix}", list, path, where)
    try:
        angles, root = np.asarray(rows, dtype=float), np.asarray(root, dtype=float)
    except ValueError:
        raise InputError(f"{path}: profile coefficients must be equal-length lists of numbers") from None
    n = angles.shape[1] if angles.ndim == 2 else 0
    if n % 2 != 1 or angles.shape[0] != len(PROFILE_JOINTS) or root.shape != (2, n) or not np.all(np.isfinite(angles)) or not np.all(np.isfinite(root)):
        raise InputError(f"{path}: profile: expected {len(PROFILE_JOINTS)} angle series and 2 root series of one odd "
                         f"length 2H+1 with finite values; found shapes {angles.shape} and {root.shape}")
    delta = _side_delta(pr, path, where, suffix, angles.shape) if sides else None
    return JointProfiles(jnp.deg2rad(jnp.asarray(angles)), jnp.asarray(root), delta)


def _side_delta(pr: dict, path, where: str, suffix: str, shape):
    """The right-minus-left series (radians) or None; of the shared series' shape, no trunk term."""
    key = f"angle_delta_deg{suffix}"
    if key not in pr:
        return None
    coef = _get(pr, key, dict, path, where)
    try:
        rows = np.asarray([coef.get(j, [0.0] * shape[1]) for j in PROFILE_JOINTS], dtype=float)
    except ValueError:
        rows = np.zeros(0)
    unknown = sorted(set(coef) - set(PROFILE_JOINTS[1:]))
    if unknown or rows.shape != shape or not np.all(np.isfinite(rows)):
        found = f"joints {unknown}" if unknown else f"shape {rows.shape}, finite: {bool(np.all(np.isfinite(rows)))}"
        raise InputError(f"{path}: {where}{key}: expected one finite series of length {shape[1]} for each of "
                         f"{PROFILE_JOINTS[1:]} (the trunk has no side); found {found}")
    return jnp.deg2rad(jnp.asarray(rows))


def profile_from_dict(d: dict, path="<profile>") -> RunnerProfile:
    if d.get("format") != FORMAT:
        raise InputError(f"{path}: not a gaitfit profile (format = {d.get('format')!r}, expected {FORMAT!r})")
    version = d.get("format_version")
    if version not in READABLE_VERSIONS:
        raise InputError(f"{path}: format_version = {version!r}; this gaitfit reads {READABLE_VERSIONS}")
    profile, laws, skeleton = _profile(d, path), _laws(d, path, version), _skeleton(d, path)
    body = BodySize(skeleton.leg_length_m, skeleton.height_m)
    return RunnerProfile(laws, skeleton, profile, name=str(d.get("name", "runner")),
                         fit=d.get("fit", {}) or {}, provenance=d.get("provenance", {}) or {},
                         speed_slope=_speed_slope(d, path, profile, laws, body))


def load_profile(path) -> RunnerProfile:
    path = Path(path)
    try:
        d = json.loads(read_text(path))
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}, line {exc.lineno}: not valid JSON ({exc.msg})") from None
    if not isinstance(d, dict):
        raise InputError(f"{path}: expected a JSON object, found {type(d).__name__}")
    return validate_profile(profile_from_dict(d, path), path)
