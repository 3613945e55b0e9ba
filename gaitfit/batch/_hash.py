"""The resume key of a runner: a SHA-256 of its input files' contents, its settings and gaitfit's version.

Paths do not enter the hash (a moved folder still resumes); file contents, non-file trial
options, the standing trial, the marker set and every fit setting (defaults included) do.
"""
from __future__ import annotations

import hashlib
import json

from gaitfit import __version__
from gaitfit.provenance import file_digest

FILE_KEYS = ("pulses", "forces", "events")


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
