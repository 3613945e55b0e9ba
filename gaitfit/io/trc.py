"""OpenSim TRC marker files: read and write (tab-separated, OpenSim's 5-line header).

    PathFileType  4  (X/Y/Z)  <file name>
    DataRate  CameraRate  NumFrames  NumMarkers  Units  OrigDataRate  OrigDataStartFrame  OrigNumFrames
    150  150  4500  48  mm  150  1  4500
    Frame#  Time  <marker 1>  <tab>  <tab>  <marker 2> ...
    <tab>  <tab>  X1  Y1  Z1  X2  Y2  Z2 ...
    <blank line>
    1  0.0  x  y  z ...

Missing samples are empty fields (NaN is read too). Lengths are converted from the
declared unit to metres on read. Writing uses the shortest repr of each float, so a
file written in metres reads back bit for bit.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.io._tabular import parse_tab_row
from gaitfit.atomic import write_atomic
from gaitfit.model.tracks import FILE_AXES, MarkerTracks

UNIT_TO_M = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "dm": 1e-1}
HEADER_KEYS = ("DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units",
               "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames")


def _header(path: Path, lines: list[str]) -> dict:
    if len(lines) < 5 or not lines[0].startswith("PathFileType"):
        raise InputError(f"{where(path, 1)}: expected an OpenSim TRC header (5 lines, the first "
                         f"'PathFileType'), found {len(lines)} lines starting {lines[0][:30]!r}"
                         if lines else f"{path}: empty file, expected an OpenSim TRC header")
    keys, vals = lines[1].split("\t"), lines[2].split("\t")
    head = {k.strip(): v.strip() for k, v in zip(keys, vals)}
    missing = [k for k in ("DataRate", "NumFrames", "NumMarkers", "Units") if k not in head]
    if missing:
        raise InputError(f"{where(path, 2)}: expected header keys {list(HEADER_KEYS)}, missing {missing}")
    try:
        rate, n_frames, n_markers = float(head["DataRate"]), int(head["NumFrames"]), int(head["NumMarkers"])
    except ValueError:
        raise InputError(f"{where(path, 3)}: expected numbers for DataRate, NumFrames, NumMarkers, "
                         f"found {head['DataRate']!r}, {head['NumFrames']!r}, {head['NumMarkers']!r}") from None
    if head["Units"] not in UNIT_TO_M:
        raise InputError(f"{where(path, 3)}: expected Units one of {list(UNIT_TO_M)}, found {head['Units']!r}")
    return {"rate_hz": rate, "n_frames": n_frames, "n_markers": n_markers, "units": head["Units"]}


def _names(path: Path, line: str, n_markers: int) -> list[str]:
    cols = line.rstrip("\r\n").split("\t")
    if cols[:2] != ["Frame#", "Time"]:
        raise InputError(f"{where(path, 4)}: expected 'Frame#<TAB>Time' then marker names, found {cols[:2]}")
    names = [c.strip() for c in cols[2:] if c.strip()]
    if len(names) != n_markers:
        raise InputError(f"{where(path, 4)}: header says NumMarkers {n_markers}, found {len(names)} names")
    return names


def _row(path: Path, lineno: int, line: str, n_cols: int) -> list[float]:
    return parse_tab_row(path, lineno, line, n_cols, columns="Frame#, Time, X/Y/Z per marker")


def _regular_times(times: np.ndarray, rate_hz: float) -> np.ndarray:
    """The frame clock t0 + k / rate when the Time column only rounds it (files that print
    3 decimals at 150 Hz are up to 0.5 ms off), else the column as written."""
    regular = times[0] + np.arange(times.size) / rate_hz
    step = 10.0 ** -_decimals(times)
    return regular if np.all(np.abs(times - regular) <= 0.5 * step + 1e-9) else times


def _decimals(times: np.ndarray) -> int:
    for d in range(1, 10):
        if np.allclose(times, np.round(times, d), atol=1e-12, rtol=0):
            return d
    return 10


def load_trc(path) -> MarkerTracks:
    """Marker tracks from an OpenSim TRC file, in metres."""
    path = Path(path)
    lines = Path(path).read_text(encoding="utf-8", errors="replace").splitlines()
    head = _header(path, lines)
    names = _names(path, lines[3], head["n_markers"])
    n_cols = 2 + 3 * len(names)
    data = [(k + 1, ln) for k, ln in enumerate(lines[5:], start=5) if ln.strip()]
    if len(data) != head["n_frames"]:
        last = data[-1][0] if data else 5
        raise InputError(f"{where(path, last)}: header says NumFrames {head['n_frames']}, found "
                         f"{len(data)} data rows (truncated file?)")
    if not data:
        raise InputError(f"{where(path, 6)}: no data rows, expected {head['n_frames']}")
    rows = np.array([_row(path, k, ln, n_cols) for k, ln in data])
    times = rows[:, 1]
    if np.isnan(times).any():
        k = int(np.flatnonzero(np.isnan(times))[0])
        raise InputError(f"{where(path, data[k][0])}: expected a time in column 2, found an empty field")
    times = _regular_times(times, head["rate_hz"])
    pos = rows[:, 2:].reshape(len(rows), len(names), 3) * UNIT_TO_M[head["units"]]
    if np.isnan(pos).all():
        raise InputError(f"{path}: every marker sample of the {len(rows)} frames is empty or NaN; "
                         f"expected at least one measured marker")
    return MarkerTracks(times_s=times, positions_m=pos, names=tuple(names), rate_hz=head["rate_hz"],
                        source=str(path), source_units=head["units"], meta={"format": "trc"}, axes=FILE_AXES)


def trc_text(tracks: MarkerTracks, *, units: str = "m", name: str = "markers.trc") -> str:
    """The TRC file text of 3-D tracks (OpenSim layout; missing samples as empty fields)."""
    if tracks.dim != 3:
        raise InputError(f"{tracks.source}: TRC holds 3-D markers, got dim {tracks.dim}")
    if units not in UNIT_TO_M:
        raise InputError(f"TRC units must be one of {list(UNIT_TO_M)}, got {units!r}")
    n, m = tracks.n_frames, len(tracks.names)
    rate = repr(float(tracks.rate_hz))
    out = [f"PathFileType\t4\t(X/Y/Z)\t{name}", "\t".join(HEADER_KEYS),
           "\t".join([rate, rate, str(n), str(m), units, rate, "1", str(n)]),
           "\t".join(["Frame#", "Time"] + [f"{nm}\t\t" for nm in tracks.names]).rstrip("\t"),
           "\t".join(["", ""] + [f"{a}{k + 1}" for k in range(m) for a in "XYZ"]), ""]
    vals = tracks.positions_m.reshape(n, 3 * m) / UNIT_TO_M[units]
    for i in range(n):
        cells = ["" if np.isnan(v) else repr(float(v)) for v in vals[i]]
        out.append("\t".join([str(i + 1), repr(float(tracks.times_s[i]))] + cells))
    return "\n".join(out) + "\n"


def save_trc(path, tracks: MarkerTracks, *, units: str = "m") -> Path:
    """Write tracks as an OpenSim TRC file, atomically."""
    path = Path(path)
    return write_atomic(path, trc_text(tracks, units=units, name=path.name))
