"""The shared running dataset's tab-separated text files.

Marker files: `Time` then `<marker>X, <marker>Y, <marker>Z`, millimetres, 150 Hz;
missing samples are `NaN` or empty fields (trailing tabs included); the Time column is
rounded, so time is derived from the frame index. Axes match gaitfit's frame
(x forward, y up, z right).

Force files: `Time Fx Fy Fz COPx COPy COPz Ty`, 300 Hz; `Time` is a 1-based sample
index; forces in N, COP in mm, Ty (free moment) in N*mm; Fy is vertical. Force
sample 2k lines up with marker frame k, so sample index i (0-based) is at t = i / 300 s.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.io._tabular import parse_tab_row
from gaitfit.events import TreadmillForces
from gaitfit.model.tracks import MarkerTracks

RBDS_MARKER_RATE_HZ = 150.0
RBDS_FORCE_RATE_HZ = 300.0
RBDS_FORCE_COLUMNS = ("Time", "Fx", "Fy", "Fz", "COPx", "COPy", "COPz", "Ty")
_BELT_SPEED_RES = (re.compile(r"T(\d)(\d)\d?(?!\d)"),                             # T25, T252, runT35
                   re.compile(r"(?<![\d.])(\d{1,2})[.p_](\d{1,2})\s*(?:m/?s|mps)(?![a-z])", re.I))   # 2.5ms


def _marker_names(path: Path, header: list[str]) -> list[str]:
    if not header or header[0] != "Time" or len(header) < 4 or (len(header) - 1) % 3:
        raise InputError(f"{where(path, 1)}: expected 'Time' then <marker>X, <marker>Y, <marker>Z "
                         f"columns, found {len(header)} columns starting {header[:2]}")
    names = []
    for k in range(1, len(header), 3):
        base = header[k][:-1]
        if [h[-1:] for h in header[k:k + 3]] != ["X", "Y", "Z"] or {h[:-1] for h in header[k:k + 3]} != {base}:
            raise InputError(f"{where(path, 1)}: expected <marker>X, <marker>Y, <marker>Z at columns "
                             f"{k + 1}-{k + 3}, found {header[k:k + 3]}")
        names.append(base)
    return names


def _parse_rows(path: Path, lines: list[str], n_cols: int, first_line: int) -> np.ndarray:
    """Rows of floats [row, n_cols]; empty fields and 'NaN' become NaN."""
    out = np.empty((len(lines), n_cols))
    for i, line in enumerate(lines):
        out[i] = parse_tab_row(path, first_line + i, line, n_cols)
    return out


def _read_table(path: Path) -> tuple[list[str], list[str]]:
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: expected UTF-8/ASCII text, found bytes that are not ({exc.reason} "
                         f"at byte {exc.start})") from None
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError(f"{where(path, 1)}: empty file, expected a header row starting with 'Time'")
    while lines and not lines[-1].strip():
        lines.pop()
    return lines[0].rstrip("\r\n").split("\t"), lines[1:]


def load_rbds_markers(path, *, rate_hz: float = RBDS_MARKER_RATE_HZ) -> MarkerTracks:
    """Marker tracks from an rbds text file, in metres, time from the frame index."""
    path = Path(path)
    header, lines = _read_table(path)
    names = _marker_names(path, header)
    if not lines:
        raise InputError(f"{where(path, 2)}: no data rows after the header, expected one row per frame")
    data = _parse_rows(path, lines, len(header), first_line=2)
    pos = data[:, 1:].reshape(len(lines), len(names), 3) / 1000.0
    if np.isnan(pos).all():
        raise InputError(f"{path}: every marker sample of the {len(lines)} rows is empty or NaN; "
                         f"expected at least one measured marker")
    times = np.arange(len(lines)) / rate_hz
    return MarkerTracks(times_s=times, positions_m=pos, names=tuple(names), rate_hz=rate_hz,
                        source=str(path), source_units="mm",
                        meta={"axes": "x forward, y up, z right (as declared by the dataset)"})


def load_rbds_forces(path, *, rate_hz: float = RBDS_FORCE_RATE_HZ) -> TreadmillForces:
    """Treadmill forces from an rbds force file: N, COP in metres, free moment in N*m."""
    path = Path(path)
    header, lines = _read_table(path)
    if [h.strip() for h in header] != list(RBDS_FORCE_COLUMNS):
        raise InputError(f"{where(path, 1)}: expected columns {' '.join(RBDS_FORCE_COLUMNS)}, "
                         f"found {' '.join(header)}")
    if not lines:
        raise InputError(f"{where(path, 2)}: no data rows after the header, expected one row per sample")
    data = _parse_rows(path, lines, len(header), first_line=2)
    idx = data[:, 0]
    bad = np.flatnonzero(~(np.diff(idx) == 1))
    if np.isnan(idx[0]) or bad.size:
        k = 0 if np.isnan(idx[0]) else int(bad[0]) + 1
        raise InputError(f"{where(path, k + 2)}: expected consecutive sample indices in 'Time', "
                         f"found {idx[k]}" + (f" after {idx[k - 1]}" if k else ""))
    t0 = (idx[0] - 1) / rate_hz
    times = t0 + np.arange(len(lines)) / rate_hz
    return TreadmillForces(times_s=times, force_n=data[:, 1:4], cop_m=data[:, 4:7] / 1000.0,
                           free_moment_nm=data[:, 7] / 1000.0, rate_hz=rate_hz,
                           vertical_axis=1, source=str(path))


def belt_speed_from_name(path) -> float | None:
    """Belt speed in a file name, else None: rbds's T252 = 2.5 m/s (a third digit is the trial),
    T25 and runT35 alike, or a speed with its unit, 2.5ms, 3.5mps, 2_5ms."""
    name = Path(path).name
    for pattern in _BELT_SPEED_RES:
        m = pattern.search(name)
        if m is not None:
            return float(f"{m.group(1)}.{m.group(2)}")
    return None
