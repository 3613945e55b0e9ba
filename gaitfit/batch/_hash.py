"""The resume key of a runner: a SHA-256 of its input files' contents, its settings and gaitfit's version.

Paths do not enter the hash (a moved folder still resumes); file contents, non-file trial
options, the standing trial, the marker set and every fit setting (defaults included) do.
"""
from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from pathlib import Path

from gaitfit import __version__

FILE_KEYS = ("pulses", "forces", "events")


@lru_cache(maxsize=4096)
def _file_digest(path: str, size: int, mtime_ns: int) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def file_digest(path) -> str:
    """SHA-256 of a file ('missing:<name>' when it cannot be read: the fit will say why)."""
    try:
        st = Path(path).stat()
        return _file_digest(str(path), st.st_size, st.st_mtime_ns)
    except OSError:
        return f"missing:{Path(path).name}"


def _spec_key(spec: str) -> list:
    parts = spec.split(",")
    out = [file_digest(parts[0])]
    for part in parts[1:]:
        key, _, value = part.partition("=")
        out.append(f"{key}={file_digest(value)}" if key in FILE_KEYS else part)
    return out


def input_hash(row) -> str:
    from gaitfit.batch._options import runner_settings
    settings, auto = runner_settings(row)
    doc = {"gaitfit": __version__, "trials": [_spec_key(s) for s in row.trials],
           **({"auto_forms": list(auto)} if auto else {}),     # absent when none: older results still resume
           "static": file_digest(row.static) if row.static else None, "markerset": row.markerset,
           "trust_belt_speed": row.trust_belt_speed,
           "settings": settings.to_dict()}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()
