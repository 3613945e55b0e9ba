"""The shared running dataset's tab-separated text files (first version).

Marker files: `Time` then `<marker>X, <marker>Y, <marker>Z`, millimetres, 150 Hz;
missing samples are `NaN` or empty fields; the Time column is rounded, so time is
derived from the frame index. Axes match gaitfit's frame (x forward, y up, z right).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from gaitfit.errors import InputError, where
from gaitfit.tracks import MarkerTracks

RBDS_MARKER_RATE_HZ = 150.0


def _parse_field(text: str) -> float:
    text = text.strip()
    return float(text) if text else np.nan


def load_rbds_markers(path, *, rate_hz: float = RBDS_MARKER_RATE_HZ) -> MarkerTracks:
    path = Path(path)
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\r\n").split("\t")
        if not header or header[0] != "Time" or (len(header) - 1) % 3:
            raise InputError(f"{where(path, 1)}: expected 'Time' then X/Y/Z columns per marker, "
                             f"found {len(header)} columns starting {header[:2]}")
        names = []
        for k in range(1, len(header), 3):
            base = header[k][:-1]
            if [h[-1:] for h in header[k:k + 3]] != ["X", "Y", "Z"] or {h[:-1] for h in header[k:k + 3]} != {base}:
                raise InputError(f"{where(path, 1)}: expected <marker>X,Y,Z at columns {k}-{k + 2}, "
                                 f"found {header[k:k + 3]}")
            names.append(base)
        rows = []
        for lineno, line in enumerate(f, start=2):
            line = line.rstrip("\r\n")
            if not line:
                continue
            fields = line.split("\t")
            if len(fields) > len(header) and not any(x.strip() for x in fields[len(header):]):
                fields = fields[:len(header)]
            if len(fields) < len(header):
                fields += [""] * (len(header) - len(fields))
            if len(fields) != len(header):
                raise InputError(f"{where(path, lineno)}: expected {len(header)} fields, found {len(fields)}")
            try:
                rows.append([_parse_field(x) for x in fields[1:]])
            except ValueError as exc:
                raise InputError(f"{where(path, lineno)}: expected numbers, {exc}") from None
    if not rows:
        raise InputError(f"{path}: no data rows after the header")
    pos = np.asarray(rows, dtype=float).reshape(len(rows), len(names), 3) / 1000.0
    times = np.arange(len(rows)) / rate_hz
    return MarkerTracks(times_s=times, positions_m=pos, names=tuple(names), rate_hz=rate_hz,
                        source=str(path), source_units="mm")
