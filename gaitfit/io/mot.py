"""OpenSim ground-reaction files (.mot / .sto): one TreadmillForces per plate or per foot.

Layout (OpenSim's "Storage" text, as written by OpenSim and its example data):

    name grf_run.mot            <- free header lines (key value or key=value), any number
    datacolumns 19
    endheader                   <- the header ends here (case-insensitive)
    <blank lines, optional>
    time  R_ground_force_vx  R_ground_force_vy ... L_ground_torque_z
    0.000  0.0  ...             <- rows; fields padded with spaces and/or tab-separated

A plate (or foot) is a column prefix carrying `ground_force_v{x,y,z}` (also `force_v*`):
`R_`/`r_`/`right_` give the right foot, `L_`/`l_`/`left_` the left, digits (`1_`) or no prefix
a plate that either foot may step on. Points `..._p{x,y,z}` are the centre of pressure (m),
`ground_torque_{x,y,z}` (or `moment`) the free moment (its y component, N*m). OpenSim's ground
frame has Y up, so the vertical force is `_vy`. Forces are newtons by the format's convention;
a plate whose vertical force never exceeds MIN_PEAK_N is refused as uncalibrated (volts or
counts), and one that mostly reads negative is refused as pointing down (action, not reaction).
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.events import TreadmillForces

MIN_PEAK_N = 100.0     # a runner's vertical force peaks at 1.5-3 body weights (> 1000 N); a plate
                       # whose peak stays below 100 N reads volts or counts, not newtons
HEADER_MAX_LINES = 200
_FORCE = re.compile(r"^(?P<prefix>.*?)(ground_)?force_v(?P<axis>[xyz])$", re.IGNORECASE)
_SIDES = {"r": "R", "right": "R", "l": "L", "left": "L"}


def is_mot(path) -> bool:
    """True for a .mot/.sto file or a text whose header ends with `endheader`."""
    path = Path(path)
    if path.suffix.lower() in (".mot", ".sto"):
        return True
    with open(path, "rb") as f:
        head = f.read(8192).decode("utf-8", errors="replace").lower()
    return "\nendheader" in head


def _split_header(path: Path, lines: list[str]) -> int:
    for k, line in enumerate(lines[:HEADER_MAX_LINES]):
        if line.strip().lower() == "endheader":
            return k
    raise InputError(f"{path}: expected an OpenSim storage header ending with a line 'endheader' "
                     f"within {HEADER_MAX_LINES} lines; found none")


def _table(path: Path, lines: list[str]) -> tuple[list[str], np.ndarray]:
    k = _split_header(path, lines) + 1
    while k < len(lines) and not lines[k].strip():
        k += 1
    if k >= len(lines):
        raise InputError(f"{where(path, k)}: expected the column names after 'endheader', found the end of the file")
    names, first = lines[k].split(), k + 1
    rows = []
    for i, line in enumerate(lines[first:], start=first + 1):
        if not line.strip():
            continue
        fields = line.split()
        if len(fields) != len(names):
            raise InputError(f"{where(path, i)}: expected {len(names)} fields ({names[0]}, {names[1]}, ...), "
                             f"found {len(fields)}")
        try:
            rows.append([float(x) for x in fields])
        except ValueError:
            bad = next(x for x in fields if not _number(x))
            raise InputError(f"{where(path, i)}: expected numbers, found {bad!r}") from None
    if len(rows) < 2:
        raise InputError(f"{path}: {len(rows)} data rows after the header; expected a ground-reaction record")
    return names, np.array(rows)


def _number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _plates(names: list[str]) -> dict[str, dict[str, int]]:
    """prefix -> {"vx": col, "vy": col, "vz": col, "px".., "ty": col} for every prefix with a full force."""
    out: dict[str, dict[str, int]] = {}
    for j, n in enumerate(names):
        m = _FORCE.match(n)
        if m:
            out.setdefault(m["prefix"], {})["v" + m["axis"].lower()] = j
    for prefix, cols in out.items():
        low = {n.lower(): j for j, n in enumerate(names)}
        for ax in "xyz":
            for stem in ("ground_force_p", "force_p"):
                if f"{prefix}{stem}{ax}".lower() in low:
                    cols.setdefault("p" + ax, low[f"{prefix}{stem}{ax}".lower()])
        for stem in ("ground_torque_y", "torque_y", "moment_y", "ground_moment_y"):
            if f"{prefix}{stem}".lower() in low:
                cols.setdefault("ty", low[f"{prefix}{stem}".lower()])
    return {p: c for p, c in out.items() if {"vx", "vy", "vz"} <= set(c)}


def plate_side(prefix: str) -> str | None:
    """'R', 'L' or None (a plate for either foot) from a column prefix such as 'R_' or '1_'."""
    key = prefix.strip("_. ").lower()
    return _SIDES.get(key)


def _check_plate(path: Path, prefix: str, fy: np.ndarray) -> None:
    what = f"{path}: plate {prefix.strip('_') or '(no prefix)'} ({prefix}ground_force_vy)"
    peak, trough = float(np.nanmax(fy)), float(np.nanmin(fy))
    if -trough > max(peak, 0.0) and -trough >= MIN_PEAK_N:
        raise InputError(f"{what}: the vertical force reads down to {trough:.0f} N and up to {peak:.0f} N; "
                         f"expected the ground reaction on the runner (up, positive); the file holds the "
                         f"force on the plate (negate the column)")
    if peak < MIN_PEAK_N:
        raise InputError(f"{what}: the vertical force peaks at {peak:.3g}, below {MIN_PEAK_N:.0f} N; a runner "
                         f"loads a plate with > 1000 N: the column looks like volts or an uncalibrated plate")


def _rate(path: Path, t: np.ndarray) -> float:
    dt = np.diff(t)
    if not np.all(dt > 0):
        k = int(np.flatnonzero(dt <= 0)[0])
        raise InputError(f"{path}: time must increase; row {k + 2} has {t[k + 1]:g} after {t[k]:g}")
    return float((t.size - 1) / (t[-1] - t[0]))     # the mean step: printed times round each step


def load_mot_forces(path) -> list[TreadmillForces]:
    """One TreadmillForces per plate (or per foot) of an OpenSim .mot/.sto file, in gaitfit's axes
    (OpenSim's X forward, Y up, Z right); `meta["side"]` is 'R', 'L' or None (either foot)."""
    path = Path(path)
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    names, data = _table(path, lines)
    if names[0].lower() != "time":
        raise InputError(f"{where(path)}: expected the first column 'time', found {names[0]!r}")
    plates = _plates(names)
    if not plates:
        raise InputError(f"{path}: no ground-reaction force columns; expected <prefix>ground_force_vx/vy/vz "
                         f"(e.g. R_ground_force_vy), found {names[1:6]}...")
    t, rate = data[:, 0], _rate(path, data[:, 0])
    out = []
    for prefix, c in plates.items():
        force = data[:, [c["vx"], c["vy"], c["vz"]]]
        _check_plate(path, prefix, force[:, 1])
        cop = data[:, [c[k] for k in ("px", "py", "pz")]] if all(k in c for k in ("px", "py", "pz")) \
            else np.full((t.size, 3), np.nan)
        moment = data[:, c["ty"]] if "ty" in c else np.zeros(t.size)
        side = plate_side(prefix)
        out.append(TreadmillForces(times_s=t, force_n=force, cop_m=cop, free_moment_nm=moment, rate_hz=rate,
                                   vertical_axis=1, source=f"{path} [{prefix.strip('_') or 'plate'}]",
                                   meta={"side": side, "format": "mot", "prefix": prefix}))
    return out
