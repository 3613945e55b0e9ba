"""Force files of any supported kind: the rbds text format, a C3D's force plates, OpenSim .mot/.sto.

`load_forces(path, belts=...)` sniffs the file (C3D magic byte, an OpenSim `endheader`
header or .mot/.sto extension, else the rbds `Time` header);
`trial_forces(trial, spec)` resolves `--forces auto|none|FILE`: `auto` uses the plates of
a C3D trial when it has any, the one OpenSim ground-reaction file beside a TRC trial
(`beside_trc`), and no forces otherwise. OpenSim plates named per foot (R_/L_ columns) stay
apart, each carrying its side. Several plates (an instrumented
treadmill's two belts) are summed into one surface (`belts="sum"`, both feet may land
on either belt) or kept apart (`belts="per-belt"`, each plate's contacts found alone).
"""
from __future__ import annotations

import re
from pathlib import Path

from gaitfit.errors import InputError
from gaitfit.io.c3d_forces import load_c3d_plates, sum_plates
from gaitfit.io.formats import is_format, sniff
from gaitfit.io.mot import is_mot, load_mot_forces
from gaitfit.io.rbds import load_rbds_forces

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
    if sniff(path, "forces").name == "mot":
        plates = load_mot_forces(path)
        if any(p.meta.get("side") for p in plates):
            return plates                      # per-foot columns: each plate keeps its foot
        return _combine(plates, path, belts)
    return load_rbds_forces(path)


def trial_forces(trial, spec: str | None, *, belts: str = "sum"):
    """Forces for a marker trial: spec None/'auto' (the trial's own C3D plates, if any), 'none', or a file."""
    trial = Path(trial)
    if spec == "none":
        return None
    if spec in (None, "auto"):
        if trial.is_file() and trial.suffix.lower() == ".trc":
            found = beside_trc(trial)
            return None if found is None else load_forces(found, belts=belts)
        if not (trial.is_file() and _is_c3d(trial)):
            return None
        plates = load_c3d_plates(trial)
        return _combine(plates, trial, belts) if plates else None
    return load_forces(spec, belts=belts)


def _grf_files(folder: Path) -> list[Path]:
    out = []
    for p in sorted(folder.iterdir()):
        if p.suffix.lower() in (".mot", ".sto") and p.is_file() and is_mot(p):
            with open(p, "rb") as f:
                if b"force_v" in f.read(65536).lower():
                    out.append(p)
    return out


def _tokens(path: Path) -> set[str]:
    return {t for t in re.split(r"[^a-z0-9]+", path.stem.lower()) if t}


def beside_trc(trial: Path) -> Path | None:
    """The OpenSim ground-reaction file (.mot/.sto with force columns) beside a TRC trial: the only
    one in its folder, else the one sharing most name words with the trial (e.g. motion_run.trc and
    grf_run.mot); None when there is none; several that tie is an error that names them."""
    files = _grf_files(trial.parent)
    if len(files) <= 1:
        return files[0] if files else None
    score = {p: len(_tokens(p) & _tokens(trial)) for p in files}
    best = max(score.values())
    top = [p for p in files if score[p] == best]
    if len(top) > 1 or best == 0:
        raise InputError(f"{trial}: several ground-reaction files beside it ({[p.name for p in top]}); "
                         f"pass --forces FILE or --forces none")
    return top[0]
