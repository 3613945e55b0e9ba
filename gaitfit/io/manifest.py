"""Batch manifests: one row per runner (its trials, standing trial, body size, fit options).

TOML (what `gaitfit simulate --cohort` writes):

    format = "gaitfit-manifest"
    format_version = 1
    [options]                       # fit settings for every runner (keys of FitSettings)
    outer_iterations = 2
    [[runner]]
    name = "r0001"
    trials = ["r0001/v2.50/markers2d.csv,belt_speed=2.5,events=r0001/v2.50/events.csv"]
    static = "r0001/static.trc"     # optional
    markerset = "rbds"              # optional
    height_m = 1.71                 # optional: body size and sex for the population defaults
    sex = "F"                       # optional: F or M
    options = {n_harmonics = 3}     # optional: this runner's own fit settings
    trust_belt_speed = true         # optional: skip the check of a given belt speed against the stance
                                    # feet (`gaitfit fit --trust-belt-speed`; the simulator's is exact)

CSV: a header `name,trials,static,markerset,height_m,sex,options` (only name and trials are
required), trials separated by ';', options as 'key=value;key=value'. Each trial is a
`gaitfit fit --trial` spec; relative paths are relative to the manifest's folder.
"""
from __future__ import annotations

import csv
import io
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from gaitfit.errors import InputError, where
from gaitfit.path_guard import safe_name

FORMAT = "gaitfit-manifest"
FORMAT_VERSION = 1
FILE_KEYS = ("pulses", "forces", "events")
CSV_COLUMNS = ("name", "trials", "static", "markerset", "height_m", "sex", "options", "trust_belt_speed")
SEXES = ("F", "M")


@dataclass(frozen=True)
class ManifestRow:
    name: str
    trials: tuple                    # --trial specs with absolute paths
    static: str | None = None
    markerset: str | None = None
    height_m: float | None = None
    sex: str | None = None
    options: dict = field(default_factory=dict)
    trust_belt_speed: bool = False


def _resolve_spec(spec: str, base: Path) -> str:
    parts = spec.split(",")
    out = [str((base / parts[0]).resolve())]
    for part in parts[1:]:
        key, sep, value = part.partition("=")
        out.append(f"{key}={(base / value).resolve()}" if sep and key in FILE_KEYS else part)
    return ",".join(out)


def _row(d: dict, base: Path, loc: str, defaults: dict) -> ManifestRow:
    name = safe_name(d.get("name"), f"{loc}: runner name")     # it becomes OUT/runners/NAME: never a path
    trials = d.get("trials")
    if not isinstance(trials, (list, tuple)) or not trials or not all(isinstance(t, str) and t for t in trials):
        raise InputError(f"{loc}: runner {name!r}: trials should be a non-empty list of --trial specs, found {trials!r}")
    sex = d.get("sex") or None
    if sex is not None and sex not in SEXES:
        raise InputError(f"{loc}: runner {name!r}: sex should be one of {SEXES} or empty, found {sex!r}")
    height = d.get("height_m")
    if height is not None and not (isinstance(height, (int, float)) and 0.5 < float(height) < 2.8):
        raise InputError(f"{loc}: runner {name!r}: height_m should be a height in metres, found {height!r}")
    opts = d.get("options") or {}
    if not isinstance(opts, dict):
        raise InputError(f"{loc}: runner {name!r}: options should be a table of fit settings, found {opts!r}")
    static = d.get("static") or None
    trust = d.get("trust_belt_speed", False)
    if not isinstance(trust, bool):
        trust = str(trust).strip().lower() in ("1", "true", "yes")
    return ManifestRow(name, tuple(_resolve_spec(t, base) for t in trials),
                       str((base / static).resolve()) if static else None, d.get("markerset") or None,
                       None if height is None else float(height), sex, {**defaults, **opts}, trust)


def _parse_options(text: str, loc: str) -> dict:
    out = {}
    for item in filter(None, (t.strip() for t in text.split(";"))):
        key, sep, value = item.partition("=")
        if not sep:
            raise InputError(f"{loc}: options: expected 'key=value;key=value', found {item!r}")
        try:
            out[key.strip()] = tomllib.loads(f"v = {value.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            out[key.strip()] = value.strip()
    return out


def _csv_rows(text: str, path: Path) -> tuple[list, dict]:
    reader = csv.DictReader(io.StringIO(text))
    missing = {"name", "trials"} - set(reader.fieldnames or ())
    if missing:
        raise InputError(f"{where(path, 1)}: manifest header {reader.fieldnames} lacks {sorted(missing)}; "
                         f"columns: {', '.join(CSV_COLUMNS)}")
    rows = []
    for lineno, r in enumerate(reader, start=2):
        d = {k: (v or "").strip() for k, v in r.items() if k}
        d["trials"] = [t.strip() for t in d.get("trials", "").split(";") if t.strip()]
        d["options"] = _parse_options(d.get("options", ""), where(path, lineno))
        try:
            d["height_m"] = float(d["height_m"]) if d.get("height_m") else None
        except ValueError:
            raise InputError(f"{where(path, lineno)}: height_m should be a number in m, found {d['height_m']!r}") from None
        rows.append((d, where(path, lineno)))
    return rows, {}


def _toml_rows(text: str, path: Path) -> tuple[list, dict]:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML: {exc}") from None
    if doc.get("format", FORMAT) != FORMAT or doc.get("format_version", FORMAT_VERSION) != FORMAT_VERSION:
        raise InputError(f"{path}: expected format = {FORMAT!r}, format_version = {FORMAT_VERSION}; found "
                         f"{doc.get('format')!r}, {doc.get('format_version')!r}")
    runners = doc.get("runner", [])
    if not isinstance(runners, list):
        raise InputError(f"{path}: expected [[runner]] tables, found {type(runners).__name__}")
    return [(r, f"{path}: runner {i + 1}") for i, r in enumerate(runners)], dict(doc.get("options", {}))


def load_manifest(path) -> list[ManifestRow]:
    """The rows of a TOML or CSV manifest (by suffix), paths resolved, names unique."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such manifest file")
    text = path.read_text(encoding="utf-8")
    pairs, defaults = _csv_rows(text, path) if path.suffix.lower() == ".csv" else _toml_rows(text, path)
    rows = [_row(d, path.parent, loc, defaults) for d, loc in pairs]
    if not rows:
        raise InputError(f"{path}: the manifest lists no runners")
    seen = set()
    for r in rows:
        if r.name in seen:
            raise InputError(f"{path}: runner name {r.name!r} appears twice; names must be unique")
        seen.add(r.name)
    return rows


def manifest_toml(runners: list[dict], options: dict | None = None) -> str:
    """A TOML manifest for runner dicts (keys of ManifestRow; trial paths as given)."""
    import tomli_w
    clean = [{k: v for k, v in r.items() if v not in (None, {}, "")} for r in runners]
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION, "options": dict(options or {}), "runner": clean}
    return tomli_w.dumps(doc)
