"""Where a result came from: its input files, each with its size and SHA-256 (read in blocks,
and once per file version: a batch worker hashes its inputs for the resume key, then again here)."""
from __future__ import annotations

import hashlib
from functools import lru_cache
from pathlib import Path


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


def provenance_inputs(paths) -> list[dict]:
    """Each input file with its size and SHA-256."""
    return [{"path": str(p), "bytes": Path(p).stat().st_size, "sha256": file_digest(p)} for p in paths]
