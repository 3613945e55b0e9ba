"""Where a result came from: its input files, each with its size and SHA-256."""
from __future__ import annotations

import hashlib
from pathlib import Path


def provenance_inputs(paths) -> list[dict]:
    """Each input file with its size and SHA-256."""
    out = []
    for p in paths:
        data = Path(p).read_bytes()
        out.append({"path": str(p), "bytes": len(data), "sha256": hashlib.sha256(data).hexdigest()})
    return out
