"""Treadmill force files of any supported kind: the rbds text format or a C3D's force plates.

`load_forces(path, belts=...)` sniffs the file (C3D magic byte, else the rbds `Time` header);
`trial_forces(trial, spec)` resolves `--forces auto|none|FILE`: `auto` uses the plates of
a C3D trial when it has any, and no forces otherwise. Several plates (an instrumented
treadmill's two belts) are summed into one surface (`belts="sum"`, both feet may land
on either belt) or kept apart (`belts="per-belt"`, each plate's contacts found alone).
"""
from __future__ import annotations

from pathlib import Path

from gaitfit.errors import InputError
from gaitfit.io.formats import is_format
from gaitfit.io.c3d_forces import sum_plates
from gaitfit.io.rbds import load_rbds_forces
from gaitfit.io.c3d_forces import load_c3d_plates

BELT_MODES = ("sum", "per-belt")
FORCE_SPECS = ("auto", "none")


def _is_c3d(path: Path) -> bool:
    return is_format(path, "forces", "c3d")


def _combine(plates, path, belts: str):
    if belts not in BELT_MODES:
        raise InputError(f"belts: expected one of {BELT_MODES}, got {belts!r}")
    if not plates:
        raise InputError(f"{path}: the C3D file declares no force plates (FORCE_PLATFORM:USED = 0)")
    return sum_plates(plates) if belts == "sum" else list(plates)


def load_forces(path, *, belts: str = "sum"):
    """TreadmillForces (or, per belt, a list of them) from an rbds force text or a C3D with plates."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such force file")
    if _is_c3d(path):
        return _combine(load_c3d_plates(path), path, belts)
    return load_rbds_forces(path)


def trial_forces(trial, spec: str | None, *, belts: str = "sum"):
    """Forces for a marker trial: spec None/'auto' (the trial's own C3D plates, if any), 'none', or a file."""
    trial = Path(trial)
    if spec == "none":
        return None
    if spec in (None, "auto"):
        if not (trial.is_file() and _is_c3d(trial)):
            return None
        plates = load_c3d_plates(trial)
        return _combine(plates, trial, belts) if plates else None
    return load_forces(spec, belts=belts)
