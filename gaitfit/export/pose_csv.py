"""Pose stream CSV: one row per rendered frame, units in the column names.

Columns: frame, t [s], phase [strides] (unwrapped), distance [m] (belt), speed [m/s],
stride [m], cadence [steps/min], pin offset [m], R contact, L contact (0/1), then each
POSE_ANGLES entry as "<angle> [deg]", then "<point> x [m]", "<point> y [m]" for every
MODEL_POINTS entry in the treadmill frame (x forward, y up; pinning included).
"""
from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from gaitfit.model.angles import POSE_ANGLES
from gaitfit.errors import InputError
from gaitfit.atomic import write_atomic
from gaitfit.model.skeleton import MODEL_POINTS

BASE_COLUMNS = ("frame", "t [s]", "phase [strides]", "distance [m]", "speed [m/s]", "stride [m]",
                "cadence [steps/min]", "pin offset [m]", "R contact", "L contact")
COLUMNS = BASE_COLUMNS + tuple(f"{a} [deg]" for a in POSE_ANGLES) + tuple(
    f"{p} {c} [m]" for p in MODEL_POINTS for c in ("x", "y"))


def pose_row(f) -> list:
    base = [f.index, f"{f.t_s:.6f}", f"{f.phase:.6f}", f"{f.distance_m:.6f}", f"{f.speed_mps:.6f}",
            f"{f.stride_length_m:.6f}", f"{f.cadence_spm:.3f}", f"{f.pin_offset_m:.6f}", int(f.contact[0]), int(f.contact[1])]
    return base + [f"{v:.6f}" for v in np.rad2deg(f.angles_rad)] + [f"{v:.6f}" for v in np.asarray(f.points_m).ravel()]


def save_pose_csv(path, frames) -> Path:
    """Write the frames (an iterable of runtime Frames) as CSV, atomically."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(COLUMNS)
    n = 0
    for f in frames:
        w.writerow(pose_row(f))
        n += 1
    if not n:
        raise InputError(f"{path}: no frames to write (is the pulse log empty?)")
    return write_atomic(path, buf.getvalue())


def load_pose_csv(path) -> dict:
    """column name -> float array; checks the header."""
    path = Path(path)
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows or tuple(rows[0]) != COLUMNS:
        raise InputError(f"{path}, line 1: not a gaitfit pose CSV header (expected {COLUMNS[:3]}...)")
    values = []
    for lineno, row in enumerate(rows[1:], start=2):
        try:
            if len(row) != len(COLUMNS):
                raise ValueError
            values.append([float(v) for v in row])
        except ValueError:
            raise InputError(f"{path}, line {lineno}: expected {len(COLUMNS)} numbers, found {len(row)} fields "
                             f"starting {row[:3]!r}") from None
    data = np.asarray(values, dtype=float).reshape(-1, len(COLUMNS))
    return {c: data[:, i] for i, c in enumerate(COLUMNS)}
