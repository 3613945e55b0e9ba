"""Errors gaitfit raises for bad input. All are ValueErrors, so callers may catch either."""
from __future__ import annotations


class InputError(ValueError):
    """Bad input: the message names the file (and line or frame), what was expected and what arrived."""


def where(path, line: int | None = None, frame: int | None = None) -> str:
    """'file', 'file, line 12' or 'file, frame 40': the location part of an error message."""
    loc = str(path)
    if line is not None:
        loc += f", line {line}"
    if frame is not None:
        loc += f", frame {frame}"
    return loc
