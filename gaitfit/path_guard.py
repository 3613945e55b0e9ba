"""The path guard: no output of a command is, or replaces, one of its inputs (one definition for all).

Paths are compared by the file they name, not by their spelling: two paths are the same file when
`os.stat` gives the same (st_dev, st_ino), so another spelling (`./x`, `../d/x`), a symbolic link
(stat follows it) and a hard link of an input are all caught.

    register_inputs(args, outputs)   every path named on the command line that exists and is not
                                     an output option is an input (trial specs' parts included)
    refuse_overlap(outputs)          before any work: an output that is an input -> InputError
                                     naming both (gaitfit.atomic.check_outputs calls both)
    refuse_input_target(path)        the last check of every atomic write (gaitfit.atomic): a file
                                     a command derives from an output's name, or an entry of an output
                                     folder, cannot replace an input either

An output *folder* that merely holds inputs is allowed (a report beside its profile); what is
refused is replacing or removing one of them (`refuse_input_target`, checked for every entry
before a folder's content is swapped in).
"""
from __future__ import annotations

import os
from pathlib import Path

from gaitfit.errors import InputError

_inputs: dict[tuple[int, int], str] = {}      # (st_dev, st_ino) -> "OPTION PATH" of an input


def file_id(path) -> tuple[int, int] | None:
    """(st_dev, st_ino) of the file `path` names (symlinks followed), or None where nothing is."""
    try:
        st = os.stat(path)
    except (OSError, ValueError):             # missing, a bad name, or a NUL in it
        return None
    return st.st_dev, st.st_ino


def _candidates(value: str):
    """The path-like parts of an option's text: itself, and a trial spec's MARKERS and key=PATH parts."""
    yield value
    if "," in value or "=" in value:
        for part in value.split(","):
            yield part.partition("=")[2] if "=" in part else part


def _option_name(args, attr: str) -> str:
    """How the command line spells `attr` (gaitfit.cli records each parser's options in args._options)."""
    return getattr(args, "_options", {}).get(attr) or "--" + attr.replace("_", "-")


def register_inputs(args, outputs=()) -> None:
    """Record as inputs the existing paths named by `args`' attributes other than `outputs`."""
    for attr, value in vars(args).items():
        if attr.startswith("_") or attr in outputs:
            continue
        for text in value if isinstance(value, (list, tuple)) else [value]:
            if isinstance(text, (str, os.PathLike)):
                for part in _candidates(os.fspath(text)):
                    key = file_id(part) if part else None
                    if key is not None:
                        _inputs.setdefault(key, f"{_option_name(args, attr)} {part}")


def add_input(path, label: str) -> None:
    """Record one input a command reads that is not on its command line (e.g. a manifest's trials)."""
    key = file_id(path)
    if key is not None:
        _inputs.setdefault(key, f"{label} {path}")


def input_named(path) -> str | None:
    """The input (as 'OPTION PATH') that `path` is the same file as, or None."""
    key = file_id(path)
    return None if key is None else _inputs.get(key)


def refuse_overlap(outputs: dict[str, str]) -> None:
    """InputError naming both when an output (option -> path) is the same file or folder as an input."""
    for option, path in outputs.items():
        same = input_named(path)
        if same is not None:
            raise InputError(f"{option} {path}: is the input {same} (the same file); writing it would destroy "
                             f"the input; choose another {option}")


def refuse_input_target(path) -> None:
    """InputError when writing or removing `path` would replace an input of this command."""
    same = input_named(path)
    if same is not None:
        raise InputError(f"{Path(path)}: is the input {same}; gaitfit does not replace its own inputs "
                         f"(nothing was written)")


def update_in_place(path) -> None:
    """`path` is an input the command updates by design (documented, e.g. `calibrate plane CAL`
    without --out adds the plane to CAL): no longer guarded; the write stays atomic."""
    key = file_id(path)
    if key is not None:
        _inputs.pop(key, None)


def clear_inputs() -> None:
    """Forget the registered inputs (a new command in the same process)."""
    _inputs.clear()


# names are data, never paths: a runner's or trial's name becomes one file or folder name, nothing more
_RESERVED = {"con", "prn", "aux", "nul", *(f"com{i}" for i in range(10)), *(f"lpt{i}" for i in range(10))}
MAX_NAME_CHARS = 100


def name_problem(name) -> str | None:
    """Why `name` cannot be one file name inside an output folder, or None when it can: it must be
    text of 1-100 characters without '/', '\\', NUL or control characters, not start with '.' (not
    '.', '..' or a hidden name) nor end with a space or '.', and not be a reserved device name (CON,
    NUL, COM1, ... on Windows)."""
    if not isinstance(name, str) or not name:
        return "an empty name"
    if len(name) > MAX_NAME_CHARS:
        return f"{len(name)} characters (at most {MAX_NAME_CHARS})"
    bad = sorted({c for c in name if c in "/\\" or ord(c) < 32 or ord(c) == 127})
    if bad:
        return "the character(s) " + ", ".join(repr(c) for c in bad) + " (a name is not a path)"
    if name.startswith("."):
        return "a leading '.' ('.', '..' and hidden names are not runner names)"
    if name[-1] in " .":
        return "a trailing space or '.'"
    if name.split(".")[0].lower() in _RESERVED:
        return f"a reserved device name ({name.split('.')[0]})"
    return None


def safe_name(name, what: str = "name") -> str:
    """`name` itself when it is a safe file name (name_problem), else InputError saying why."""
    problem = name_problem(name)
    if problem is not None:
        raise InputError(f"{what} {name!r}: {problem}; use letters, digits, '-', '_' and '.' inside")
    return name
