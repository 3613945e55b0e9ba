"""C3D marker files through ezc3d.

Before ezc3d reads a file, its 512-byte header is checked against the file size, so a
truncated file is reported (frames promised vs. frames present) instead of read blind;
after reading, the number of frames read is checked against the header. Points at
exactly (0, 0, 0) or with a negative residual are missing (NaN). Lengths are converted
to metres using the POINT:UNITS parameter.
"""
from __future__ import annotations

import os
import tempfile
import struct
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.model.tracks import FILE_AXES, MarkerTracks

UNIT_TO_M = {"m": 1.0, "mm": 1e-3, "cm": 1e-2, "dm": 1e-1}
_BLOCK = 512
_PROCESSORS = {84: "<", 85: "<", 86: ">"}     # Intel, DEC, MIPS


def _header_check(path: Path, raw: bytes, size: int) -> dict:
    if len(raw) < _BLOCK or raw[1] != 0x50:
        raise InputError(f"{path}: expected a C3D file (512-byte header, second byte 0x50), "
                         f"found {len(raw)} bytes" + (f", second byte {raw[1]:#04x}" if len(raw) > 1 else ""))
    param_block = raw[0]
    proc_at = (param_block - 1) * _BLOCK + 3
    proc = raw[proc_at] if 0 < param_block and proc_at < len(raw) else None
    if proc not in _PROCESSORS:
        raise InputError(f"{path}: C3D parameter section (block {param_block}) missing or truncated: "
                         f"expected processor type 84-86 at byte {proc_at}, file has {size} bytes")
    e = _PROCESSORS[proc]
    n_points, n_analog, first, last = struct.unpack(e + "4H", raw[2:10])
    sign_byte = {84: 3, 85: 1, 86: 0}[proc]
    is_float = bool(raw[12 + sign_byte] & 0x80)   # negative scale factor: float data
    data_block = struct.unpack(e + "H", raw[16:18])[0]
    n_frames = last - first + 1
    frame_bytes = (4 * n_points + n_analog) * (4 if is_float else 2)
    need = (data_block - 1) * _BLOCK + n_frames * frame_bytes
    if n_frames > 0 and data_block > 0 and size < need:
        have = max(0, (size - (data_block - 1) * _BLOCK) // max(frame_bytes, 1))
        raise InputError(f"{path}: truncated C3D: header says frames {first}-{last} ({n_frames}) of "
                         f"{n_points} points, {need} bytes; file has {size} bytes, {have} whole frames")
    return {"n_points": n_points, "first_frame": first, "last_frame": last, "n_frames": n_frames}


def _param(c, group: str, name: str, default=None):
    try:
        return c["parameters"][group][name]["value"]
    except (KeyError, TypeError):
        return default


def _units(path: Path, c) -> str:
    units = _param(c, "POINT", "UNITS", ["mm"])
    unit = str(units[0]).strip().lower() if len(units) else "mm"
    if unit not in UNIT_TO_M:
        raise InputError(f"{path}: POINT:UNITS is {unit!r}; expected one of {list(UNIT_TO_M)}")
    return unit


def load_c3d_markers(path) -> MarkerTracks:
    """Marker tracks from a C3D file, in metres; (0,0,0) and negative residuals are NaN."""
    import ezc3d

    path = Path(path)
    with open(path, "rb") as f:
        raw = f.read(256 * _BLOCK)
    head = _header_check(path, raw, path.stat().st_size)
    try:
        c = ezc3d.c3d(str(path))
    except Exception as exc:    # ezc3d raises plain RuntimeErrors
        raise InputError(f"{path}: ezc3d could not read the file: {exc}") from None
    pts = np.asarray(c["data"]["points"], dtype=float)
    if pts.ndim != 3 or pts.shape[2] != head["n_frames"]:
        raise InputError(f"{path}: header says {head['n_frames']} frames, ezc3d read "
                         f"{pts.shape[2] if pts.ndim == 3 else 0}")
    labels = [str(s).strip() for s in _param(c, "POINT", "LABELS", [])][:pts.shape[1]]
    if len(labels) != pts.shape[1]:
        raise InputError(f"{path}: {pts.shape[1]} points but {len(labels)} POINT:LABELS")
    rate = float(c["header"]["points"]["frame_rate"])
    if not rate > 0:
        raise InputError(f"{path}: point frame rate in the header is {rate}, expected > 0")
    xyz = np.transpose(pts[:3], (2, 1, 0)).copy()                   # [time, marker, 3]
    resid = np.asarray(c["data"]["meta_points"]["residuals"], dtype=float)
    missing = np.all(xyz == 0.0, axis=2)
    if resid.shape == (1, pts.shape[1], pts.shape[2]):
        missing |= resid[0].T < 0
    xyz[missing] = np.nan
    if xyz.size and np.isnan(xyz).all():
        raise InputError(f"{path}: every point of the {xyz.shape[0]} frames is (0,0,0) or invalid; "
                         f"expected at least one measured marker")
    unit = _units(path, c)
    times = (head["first_frame"] - 1 + np.arange(pts.shape[2])) / rate
    return MarkerTracks(times_s=times, positions_m=xyz * UNIT_TO_M[unit], names=tuple(labels), rate_hz=rate,
                        source=str(path), source_units=unit, meta={"format": "c3d"}, axes=FILE_AXES)


def save_c3d_markers(path, tracks: MarkerTracks, *, units: str = "mm") -> Path:
    """Write 3-D tracks as a C3D file (NaN written as (0, 0, 0)); ezc3d writes to a temp name
    in the same folder, then it is renamed over `path` (atomic)."""

    import ezc3d

    if tracks.dim != 3:
        raise InputError(f"{tracks.source}: C3D holds 3-D markers, got dim {tracks.dim}")
    path = Path(path)
    c = ezc3d.c3d()
    c["parameters"]["POINT"]["RATE"]["value"] = np.array([float(tracks.rate_hz)])
    c["parameters"]["POINT"]["LABELS"]["value"] = tuple(tracks.names)
    c["parameters"]["POINT"]["UNITS"]["value"] = [units]
    pts = np.ones((4, len(tracks.names), tracks.n_frames))
    pts[:3] = np.transpose(np.nan_to_num(tracks.positions_m / UNIT_TO_M[units], nan=0.0), (2, 1, 0))
    c["data"]["points"] = pts
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".c3d", dir=path.parent)
    os.close(fd)
    try:
        c.write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
