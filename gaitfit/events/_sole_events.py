"""Gait events from calibrated soles: `sole_events(tracks, markerset=..., ground_speed_mps=..., static=...)`.

Each foot's sole is placed from the static trial (gaitfit.events._sole) or, without one, from
its flattest stance pose (stated in the events' meta); its contacts with the belt or floor
come from gaitfit.events._contact. The events' meta says, per foot, how the sole was placed,
the ground level and contact tolerance used, and which sole point landed first in each
contact (heel: a rearfoot strike; ball or tip: a midfoot or forefoot strike).
"""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError
from gaitfit.events._contact import FLAT_RAD, MATCH_MPS, sole_contacts
from gaitfit.events._gait import SIDES, _foot_points, _gap_near, _sorted_events, foot_gaps_s
from gaitfit.events._sole import edge_heights_m, edge_soles, sole_from_static, sole_from_stance

SOLE_METHOD = "sole"


def _flat_frames(heel, fore):
    """No static trial: the frames standing in for it, the lowest fifth of the heel's frames with the
    foot's pitch within FLAT_RAD of its median there (the foot flat on the ground)."""
    d = fore[:, :2] - heel[:, :2]
    pitch = np.arctan2(d[:, 1], d[:, 0])
    with np.errstate(invalid="ignore"):
        low = heel[:, 1] < np.nanpercentile(heel[:, 1], 20)
        return low & (np.abs(pitch - np.nanmedian(pitch[low])) < FLAT_RAD)


def _model(tracks, markerset, side, heel, fore, static):
    if static is not None:
        sh, sf = _foot_points(static, markerset, side)
        return sole_from_static(sh, sf, side=side, toe_extension=markerset.toe_extension, source=static.source)
    return sole_from_stance(heel, fore, side=side, toe_extension=markerset.toe_extension,
                            flat_frames=_flat_frames(heel, fore))


def _edges(tracks, markerset, side, model, static, heel, fore):
    """The sole under each forefoot marker, its height below the marker from the static trial (or, without
    one, from the flat stance frames that placed the sole); None with fewer than two forefoot markers."""
    names = markerset.foot_markers(side)[1]
    if len(names) < 2 or not np.isfinite(model.floor_m):
        return None
    if static is not None:
        h = edge_heights_m(model, [static.marker(n) for n in names])
    else:
        flat = _flat_frames(heel, fore)
        h = edge_heights_m(model, [tracks.marker(n)[flat] for n in names])
    return edge_soles(h, [tracks.marker(n) for n in names], heel, fore) if np.isfinite(h).all() else None


def sole_events(tracks, *, markerset, ground_speed_mps: float, static=None):
    """GaitEvents (method "markers", meta marker_method "sole") from each foot's calibrated sole."""
    if not markerset.sole:
        raise InputError(f"marker set {markerset.name}: its foot markers are not declared to sit on the shoe "
                         f"([events] sole = true), so no sole can be placed under them")
    t = tracks.times_s
    sides, strikes, toe_offs, gaps, per_foot = [], [], [], [], {}
    for side in SIDES:
        heel, fore = _foot_points(tracks, markerset, side)
        missing = np.isnan(heel).any(axis=1) | np.isnan(fore).any(axis=1)
        if missing.all():
            raise InputError(f"{tracks.source}: the {side} foot markers {sum(markerset.foot_markers(side), ())} "
                             f"are missing in every frame")
        model = _model(tracks, markerset, side, heel, fore, static)
        try:
            c = sole_contacts(model, heel, fore, rate_hz=tracks.rate_hz, ground_speed_mps=ground_speed_mps,
                              edges=_edges(tracks, markerset, side, model, static, heel, fore))
        except ValueError as exc:
            raise InputError(f"{tracks.source}: {exc}") from None
        frames = np.arange(t.size)
        on_s, off_s = np.interp(c.strike_f, frames, t), np.interp(c.toe_off_f, frames, t)
        for a, b in zip(on_s, off_s):
            sides.append(side), strikes.append(a), toe_offs.append(b)
            gaps.append(_gap_near(missing, t, a if np.isfinite(a) else b, b if np.isfinite(b) else a))
        per_foot[side] = {"sole_basis": model.basis, "ground_m": c.ground_m, "tolerance_m": c.tol_m,
                          "noise_m": c.noise_m, "first_point": list(c.first_point)}
    return _sorted_events(sides, strikes, toe_offs, gaps, belt_speed_mps=float(ground_speed_mps), method="markers",
                          source=tracks.source, gaps_s=foot_gaps_s(tracks, markerset),
                          meta={"marker_method": SOLE_METHOD, "feet": per_foot, "match_mps": MATCH_MPS,
                                "static": static is not None})
