"""Atomic writes: a result file is either the old one or the complete new one.

Every result (profiles, tables, figures, videos) is written to a temp file in the target
folder, then renamed over the target, so Ctrl-C, SIGKILL or a full disk never leave a
partial file under the target name. Temp files are named `.NAME.gaitfit-partial-PID.EXT`
(recognisable, and keeping the extension that video and figure writers look at); a
later write of the same target removes those whose process is gone. Final files get the
mode the umask gives (0666 & ~umask), like any file the user creates.

`check_output` checks an output path before the work starts (extension, existing file
or folder, parent folder): commands call it first, so a bad path costs nothing;
`check_outputs` also refuses an output that is one of the command's inputs
(gaitfit.path_guard), and every commit here refuses to replace an input.

`atomic_folder` does for a folder what `atomic_target` does for a file: the folder is built
under a temp name beside the target and its entries appear under the target only when all
are written (a new folder is one rename). The list of entries it wrote is kept in the folder
(`.gaitfit-files`): the next run into the same folder removes the ones it does not write
again, so a folder never holds a mix of two runs' figures; other files there stay.

`keep_previous` moves an existing result aside (`NAME.previous.EXT`) before an untrusted
result takes its name, so a good profile is never lost to a lack-of-fit one.
"""
from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

from gaitfit.errors import InputError
from gaitfit.interrupt import register, unregister
from gaitfit.path_guard import refuse_input_target, refuse_overlap, register_inputs

PARTIAL_TAG = ".gaitfit-partial-"
OLD_TAG = ".gaitfit-old-"
FILE_LIST = ".gaitfit-files"            # in an output folder: the entries gaitfit wrote there last


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale_partials(path: str | os.PathLike) -> list[Path]:
    """Remove the temp files an interrupted or killed earlier write of `path` left; returns them."""
    path = Path(path)
    removed = []
    if not path.parent.is_dir():
        return removed
    for tag in (PARTIAL_TAG, OLD_TAG):
        for p in path.parent.glob(f".{path.name}{tag}*"):
            pid = p.name[len(f".{path.name}{tag}"):].split(".", 1)[0]
            if pid.isdigit() and (int(pid) == os.getpid() or not _alive(int(pid))):
                with contextlib.suppress(FileNotFoundError):
                    shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
                    removed.append(p)
    return removed


def partial_path(path: str | os.PathLike) -> Path:
    """The temp file of this process for `path`, in the same folder, with the same extension."""
    path = Path(path)
    return path.with_name(f".{path.name}{PARTIAL_TAG}{os.getpid()}{path.suffix}")


def commit_partial(tmp: Path, path: str | os.PathLike) -> Path:
    """fsync the finished temp file, give it the umask's mode and rename it over `path`."""
    refuse_input_target(path)
    with open(tmp, "rb+") as f:
        os.fsync(f.fileno())
    os.chmod(tmp, 0o666 & ~_umask())
    os.replace(tmp, path)
    return Path(path)


@contextlib.contextmanager
def atomic_target(path: str | os.PathLike):
    """Yield a temp path to write `path`'s content to (by any library); renamed over `path` on
    success, removed on any error or interrupt."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale_partials(path)
    tmp = partial_path(path)
    register(tmp)                                  # removed by gaitfit.interrupt if Ctrl-C cannot unwind
    try:
        yield tmp
        commit_partial(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    finally:
        unregister(tmp)


def write_atomic(path: str | os.PathLike, data: str | bytes) -> Path:
    """Write `data` to `path` via a temp file in the same folder, flush, fsync, os.replace."""
    with atomic_target(path) as tmp:
        if isinstance(data, bytes):
            tmp.write_bytes(data)
        else:
            with open(tmp, "w", encoding="utf-8", newline="") as f:
                f.write(data)
    return Path(path)


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike):
    """Yield a temp folder beside `path` to build an output folder in; on success its entries
    become `path`'s (see the module docstring), on any error or interrupt it is removed and
    `path` is as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    clean_stale_partials(path)
    tmp = path.with_name(f".{path.name}{PARTIAL_TAG}{os.getpid()}")
    tmp.mkdir()
    register(tmp)
    try:
        yield tmp
        _commit_folder(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    finally:
        unregister(tmp)


def _listed(folder: Path) -> list[str]:
    try:
        names = (folder / FILE_LIST).read_text(encoding="utf-8").split("\n")
    except (OSError, UnicodeDecodeError):
        return []
    return [n for n in names if n and "/" not in n and n not in (".", "..", FILE_LIST)]


def _commit_folder(tmp: Path, path: Path) -> None:
    names = sorted(p.name for p in tmp.iterdir())
    (tmp / FILE_LIST).write_text("".join(f"{n}\n" for n in names), encoding="utf-8")
    if not path.exists() or (path.is_dir() and not any(path.iterdir())):
        with contextlib.suppress(FileNotFoundError):
            path.rmdir()
        os.rename(tmp, path)                     # a new folder: whole, in one rename
        return
    gone = [n for n in _listed(path) if n not in names and os.path.lexists(path / n)]
    replaced = [n for n in names if os.path.lexists(path / n)]
    for n in gone + replaced:                    # nothing moves before every entry is checked
        refuse_input_target(path / n)
    old = path.with_name(f".{path.name}{OLD_TAG}{os.getpid()}")
    old.mkdir(exist_ok=True)
    for n in gone + [n for n in replaced if (path / n).is_dir() and not (path / n).is_symlink()]:
        os.replace(path / n, old / n)            # the last run's entries and folders to be swapped
    for n in [*names, FILE_LIST]:
        os.replace(tmp / n, path / n)
    shutil.rmtree(old, ignore_errors=True)
    tmp.rmdir()


def keep_previous(path: str | os.PathLike) -> Path | None:
    """Move an existing `path` aside to NAME.previous.EXT (or .previous-2, ...) and return where;
    None when there was nothing."""
    path = Path(path)
    if not path.exists():
        return None
    for k in range(1, 1000):
        aside = path.with_name(f"{path.stem}.previous{'' if k == 1 else f'-{k}'}{path.suffix}")
        if not os.path.lexists(aside):
            os.rename(path, aside)
            return aside
    raise InputError(f"{path}: 999 previous versions are kept beside it already; remove some")


def save_figure(fig, path: str | os.PathLike, **savefig_kw) -> Path:
    """A matplotlib figure as an image file, atomically (format from the extension)."""
    path = Path(path)
    with atomic_target(path) as tmp:
        fig.savefig(tmp, format=path.suffix.lstrip(".").lower() or "png", **savefig_kw)
    return path


def _describe_suffixes(suffixes) -> str:
    return " or ".join(suffixes)


def check_output(path, *, option: str = "--out", suffixes: tuple[str, ...] | None = None,
                 folder: bool = False) -> Path:
    """Check an output path before any work: InputError naming the option and the path if it
    cannot be written. `folder`: an output folder (made if missing, only its last level);
    else a file with one of `suffixes` (its folder may be made, again only the last level)."""
    if not str(path).strip():
        raise InputError(f"{option} {str(path)!r}: an empty path; name a {'folder' if folder else 'file'}")
    p = Path(path)
    where = f"{option} {p}"
    if folder:
        if p.exists() and not p.is_dir():
            raise InputError(f"{where}: is an existing file; expected a folder to write into")
        missing = p if not p.exists() else None
    else:
        if suffixes and p.suffix.lower() not in suffixes:
            raise InputError(f"{where}: expected a file name ending in {_describe_suffixes(suffixes)}, "
                             f"found {p.suffix or 'no extension'!r}")
        if p.is_dir():
            raise InputError(f"{where}: is an existing folder; expected a file name")
        missing = p.parent if not p.parent.exists() else None
    if missing is not None and not missing.parent.is_dir():
        raise InputError(f"{where}: folder {missing.parent} does not exist "
                         f"(gaitfit makes only the last folder level; create the others first)")
    base = p if p.is_dir() else (p.parent if p.parent.exists() else p.parent.parent)
    if not os.access(base, os.W_OK):
        raise InputError(f"{where}: folder {base} is not writable")
    return p


FOLDER = "folder"


def check_outputs(args, **specs) -> None:
    """check_output for each named option of parsed `args` that was given: spec FOLDER or suffixes;
    then refuse an output that is one of the command's inputs (gaitfit.path_guard)."""
    register_inputs(args, outputs=tuple(specs))
    given = {}
    for attr, spec in specs.items():
        value = getattr(args, attr, None)
        if value is not None:
            option = "--" + attr.replace("_", "-")
            given[option] = value
            if spec == FOLDER:
                check_output(value, option=option, folder=True)
            else:
                check_output(value, option=option, suffixes=tuple(spec))
    refuse_overlap(given)
