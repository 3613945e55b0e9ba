"""Tab-separated rows of numbers, shared by the rbds and TRC readers."""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError, where


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def parse_tab_row(path, lineno: int, line: str, n_cols: int, *, columns: str = "") -> list[float]:
    """One row of n_cols floats; empty fields are NaN, empty trailing fields beyond n_cols are ignored.

    Errors name the file and line, the expected field count (described by `columns`) and what arrived.
    """
    fields = line.rstrip("\r\n").split("\t")
    if len(fields) > n_cols and not any(f.strip() for f in fields[n_cols:]):
        fields = fields[:n_cols]
    if len(fields) != n_cols:
        hint = " (truncated line?)" if len(fields) < n_cols else ""
        described = f" ({columns})" if columns else ""
        raise InputError(f"{where(path, lineno)}: expected {n_cols} tab-separated fields{described}, "
                         f"found {len(fields)}{hint}")
    try:
        return [float(f) if f.strip() else np.nan for f in fields]
    except ValueError:
        bad = next(f for f in fields if f.strip() and not _is_float(f))
        raise InputError(f"{where(path, lineno)}: expected numbers, found {bad!r}") from None
