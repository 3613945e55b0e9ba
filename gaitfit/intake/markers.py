"""Marker files of any supported format, the unit sanity check, and marker-set files.

`load_markers(path)` picks the reader from the file's content (C3D magic byte, TRC's
`PathFileType` line, the rbds `Time<TAB>...X` header) and falls back on the extension.
Every reader converts lengths to metres; `check_units` then flags a file whose lengths
look wrong for the unit it declares (e.g. metres labelled millimetres), and the
message lands in `tracks.meta["units_warning"]` (or raises with strict_units=True).
`detect_markerset(tracks)` finds the configured marker set that the file's names fit.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from gaitfit.errors import InputError
from gaitfit.io.config_files import read_named_toml
from gaitfit.io.formats import formats, read_head, sniff
from gaitfit.model.markerset import MarkerSet, markerset_from_dict
from gaitfit.model.tracks import MarkerTracks
from gaitfit import defaults

FORMATS = tuple(f.name for f in formats("markers"))
BODY_EXTENT_M = (0.05, 10.0)    # plausible spread of a runner's markers in one frame


def sniff_format(path) -> str:
    """'c3d', 'trc', 'rbds' or 'gaitfit-csv' from the first bytes, else from the extension
    (gaitfit.io.formats' table)."""
    path = Path(path)
    head = read_head(path)
    if not head:
        raise InputError(f"{path}: empty file, expected a marker file ({', '.join(FORMATS)})")
    fmt = sniff(path, "markers", head=head)
    if fmt is None:
        raise InputError(f"{path}: unknown marker file format; expected C3D, TRC (first line "
                         f"'PathFileType') or rbds text (first line 'Time<TAB>...'), found {head[:30]!r}")
    return fmt.name


def check_units(tracks: MarkerTracks) -> str | None:
    """A warning when the markers' spread in a frame is implausible for a human in metres."""
    if tracks.positions_m.shape[1] < 2:
        return None
    with np.errstate(all="ignore"):
        extent = np.nanmax(tracks.positions_m, axis=1) - np.nanmin(tracks.positions_m, axis=1)
        size = np.nanmedian(np.linalg.norm(extent, axis=1))
    if not np.isfinite(size):
        return None
    lo, hi = BODY_EXTENT_M
    if size < lo:
        return (f"{tracks.source}: markers span only {size:.4g} m in a frame after converting from "
                f"{tracks.source_units!r}; a runner spans {lo}-{hi} m: the file's lengths may be in "
                f"metres while it declares {tracks.source_units!r}")
    if size > hi:
        return (f"{tracks.source}: markers span {size:.4g} m in a frame after converting from "
                f"{tracks.source_units!r}; a runner spans {lo}-{hi} m: the file's lengths may be in "
                f"millimetres while it declares {tracks.source_units!r}")
    return None


def load_markers(path, *, strict_units: bool = False) -> MarkerTracks:
    """Marker tracks from a C3D, TRC, rbds text or gaitfit markers CSV file, in metres."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such marker file")
    fmt = sniff_format(path)
    reader = next(f.read for f in formats("markers") if f.name == fmt)
    tracks = reader(path)
    warning = check_units(tracks)
    if warning and strict_units:
        raise InputError(warning)
    meta = dict(tracks.meta, format=fmt, **({"units_warning": warning} if warning else {}))
    return replace(tracks, meta=meta)


def load_markerset(name_or_path) -> MarkerSet:
    """A marker set by name (configs/markersets/<name>.toml) or by path to a TOML file."""
    p, data = read_named_toml("markersets", name_or_path, what="marker set")
    return markerset_from_dict(data, where=str(p))


def known_markersets() -> list[MarkerSet]:
    """Every marker set in configs/markersets (TOML files with a [points] table)."""
    out = []
    for p in sorted((defaults.config_dir() / "markersets").glob("*.toml")):
        _, data = read_named_toml("markersets", p, what="marker set")
        if isinstance(data.get("points"), dict):
            out.append(markerset_from_dict(data, where=str(p)))
    return out


def markerset_scores(names) -> list[tuple[float, bool, MarkerSet, list[str]]]:
    """(share of the set's trial markers present, all its foot markers present, set, missing), best first."""
    have = set(names)
    out = []
    for ms in known_markersets():
        need = ms.trial_markers()
        missing = [n for n in need if n not in have]
        feet = all(n in have for side in ("R", "L") for group in ms.foot_markers(side) for n in group)
        out.append((1.0 - len(missing) / max(len(need), 1), feet, ms, missing))
    return sorted(out, key=lambda s: (-s[1], -s[0]))


def detect_markerset(tracks: MarkerTracks) -> tuple[MarkerSet, str]:
    """The configured marker set that the file's marker names fit, and a note saying so.

    A set fits when all its foot markers (the events need them) are among the names; of
    several, those with every trial marker present. Several left, or none, is an error
    that lists the candidates (closest first) and says to pass --markerset."""
    scores = markerset_scores(tracks.names)
    fits = [s for s in scores if s[1]]
    if len(fits) > 1:
        fits = [s for s in fits if s[0] == 1.0] or fits
    if len(fits) == 1:
        share, _, ms, missing = fits[0]
        note = f"marker set {ms.name!r} detected from the marker names (give --markerset to override)"
        return ms, note + (f"; {len(missing)} of its markers are absent ({missing[:3]}...): events only"
                           if missing else "")
    if fits:
        raise InputError(f"{tracks.source}: the marker names fit several marker sets: "
                         f"{[s[2].name for s in fits]}; pass --markerset NAME")
    closest = "; ".join(f"{ms.name} ({100 * share:.0f} % present, missing {missing[:4]}"
                        f"{' ...' if len(missing) > 4 else ''})" for share, _, ms, missing in scores[:3])
    raise InputError(f"{tracks.source}: no marker set in configs/markersets fits the file's "
                     f"{len(tracks.names)} marker names (e.g. {list(tracks.names[:4])}); closest: {closest}. "
                     f"Pass --markerset NAME or a .toml describing the lab's set")


MARKER_SUFFIXES = (".c3d", ".trc", ".txt", ".csv")


def static_beside(trial) -> Path | None:
    """The standing trial beside a running trial: the one marker file in its folder whose name
    holds "static" and whose rest (e.g. "RBDS0041" of RBDS0041static.txt, "run" of static_run.trc)
    starts the trial's name or is one of its words; None when there is none; several is an error."""
    import re
    trial = Path(trial)
    words = {w for w in re.split(r"[^a-z0-9]+", trial.stem.lower()) if w}
    found = []
    for p in sorted(trial.parent.iterdir()):
        stem = p.stem.lower()
        if p == trial or "static" not in stem or p.suffix.lower() not in MARKER_SUFFIXES or not p.is_file():
            continue
        rest = stem.replace("static", "").strip("_-. ")
        if rest and (trial.stem.lower().startswith(rest) or set(re.split(r"[^a-z0-9]+", rest)) <= words):
            found.append(p)
    if len(found) > 1:
        raise InputError(f"{trial}: several static trials beside it ({[p.name for p in found]}); pass --static FILE")
    return found[0] if found else None
