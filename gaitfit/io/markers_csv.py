"""gaitfit's plain marker CSV: one row per frame, three (or two) columns per marker.

    # gaitfit markers; format_version = 1; frame = x forward, y up, z right; rate_hz = 150
    time_s,pelvis.x_m,pelvis.y_m,pelvis.z_m,R.knee.x_m,...
    0.000000,0.000000,0.954000,0.000000,...

Empty fields are missing samples (NaN). A 2D (sagittal) file has only .x_m and .y_m.
"""
from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.io.text import read_text
from gaitfit.atomic import write_atomic
from gaitfit.model.tracks import MarkerTracks

MAGIC = "# gaitfit markers"
AXES = ("x", "y", "z")


def save_markers_csv(path, tracks: MarkerTracks) -> Path:
    axes = AXES[:tracks.dim]
    cols = ["time_s"] + [f"{n}.{a}_m" for n in tracks.names for a in axes]
    flat = tracks.positions_m.reshape(tracks.n_frames, -1)
    buf = io.StringIO()
    buf.write(f"{MAGIC}; format_version = 1; frame = x forward, y up, z right; rate_hz = {tracks.rate_hz!r}\n")
    buf.write(",".join(cols) + "\n")
    for t, row in zip(tracks.times_s, flat):
        buf.write(f"{t:.6f}," + ",".join("" if np.isnan(x) else f"{x:.6f}" for x in row) + "\n")
    return write_atomic(path, buf.getvalue())


def _parse_header(path, first: str, header: str):
    if not first.startswith(MAGIC):
        raise InputError(f"{where(path, 1)}: expected a line starting {MAGIC!r}, found {first[:60]!r}")
    fields = dict(part.strip().split(" = ", 1) for part in first.split(";")[1:] if " = " in part)
    cols = header.strip().split(",")
    if cols[0] != "time_s":
        raise InputError(f"{where(path, 2)}: expected first column 'time_s', found {cols[0]!r}")
    dim = 3 if any(c.endswith(".z_m") for c in cols) else 2
    if (len(cols) - 1) % dim:
        raise InputError(f"{where(path, 2)}: {len(cols) - 1} marker columns is not a multiple of {dim}")
    names = [c[:-4] for c in cols[1::dim]]
    for k, name in enumerate(names):
        want = [f"{name}.{a}_m" for a in AXES[:dim]]
        if cols[1 + k * dim:1 + (k + 1) * dim] != want:
            raise InputError(f"{where(path, 2)}: expected columns {want}, found {cols[1 + k * dim:1 + (k + 1) * dim]}")
    return float(fields.get("rate_hz", "nan")), names, dim, len(cols)


def load_markers_csv(path) -> MarkerTracks:
    path = Path(path)
    lines = read_text(path).splitlines()
    if len(lines) < 3:
        raise InputError(f"{path}: expected a header line, a column line and data rows; found {len(lines)} lines")
    rate_hz, names, dim, ncol = _parse_header(path, lines[0], lines[1])
    rows = []
    for lineno, line in enumerate(lines[2:], start=3):
        fields = line.split(",")
        if len(fields) != ncol:
            raise InputError(f"{where(path, lineno)}: expected {ncol} fields, found {len(fields)}")
        try:
            rows.append([float(x) if x.strip() else np.nan for x in fields])
        except ValueError:
            raise InputError(f"{where(path, lineno)}: expected numbers, found {line[:80]!r}") from None
    data = np.asarray(rows)
    if np.isnan(rate_hz):
        rate_hz = 1.0 / np.median(np.diff(data[:, 0]))
    return MarkerTracks(times_s=data[:, 0], positions_m=data[:, 1:].reshape(len(rows), len(names), dim),
                        names=tuple(names), rate_hz=rate_hz, source=str(path))
