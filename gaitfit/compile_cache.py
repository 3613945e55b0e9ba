"""JAX's persistent compilation cache, kept in the user's cache folder.

A new process that compiles the same solver for the same shapes (a second `gaitfit fit`,
every worker of `gaitfit batch`) reads the compiled program from disk instead of
compiling it again. The folder is

    $GAITFIT_COMPILE_CACHE          a folder, or "off" / "0" / "" to turn the cache off
    $XDG_CACHE_HOME/gaitfit/jax     else
    ~/.cache/gaitfit/jax            else

    $GAITFIT_COMPILE_CACHE_MAX_MB   size cap of the executable cache in MB (default
                                    DEFAULT_MAX_MB = 1024, "0": no cap): past it, the
                                    entries used longest ago are removed (gaitfit._aot_prune)

and every command that compiles has `--no-compile-cache`. Two caches share the folder:
JAX's persistent cache (XLA's compiled programs; a new process still traces and lowers
each function to find its key) and, in `executables/`, gaitfit's executable cache for the
fit's solver, Jacobian and residuals (gaitfit._aot: keyed by the call's signature, so a new
process loads the compiled executable without tracing or lowering).
`GAITFIT_EXECUTABLE_CACHE=off` turns off the executable cache alone (JAX's stays on; the
benchmark compares the two). Importing this module does not import JAX.
"""
from __future__ import annotations

import os
from pathlib import Path
from gaitfit import _aot
from gaitfit.errors import InputError

ENV_VAR = "GAITFIT_COMPILE_CACHE"
EXECUTABLE_ENV_VAR = "GAITFIT_EXECUTABLE_CACHE"
MAX_MB_ENV_VAR = "GAITFIT_COMPILE_CACHE_MAX_MB"
DEFAULT_MAX_MB = 1024         # about 150-200 of the fit's signatures (5-7 MB each)
OFF_VALUES = ("", "0", "off", "false", "no", "none")


def cache_dir(environ=None) -> Path | None:
    """The cache folder these settings name, or None when the cache is turned off."""
    env = os.environ if environ is None else environ
    if ENV_VAR in env:
        value = env[ENV_VAR].strip()
        return None if value.lower() in OFF_VALUES else Path(value).expanduser()
    base = env.get("XDG_CACHE_HOME") or str(Path("~").expanduser() / ".cache")
    return Path(base) / "gaitfit" / "jax"


def _make_folder(folder: Path, *, named_by_env: bool):
    """The cache folder made (with its parents), or InputError naming where it was asked for."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        where = f"${ENV_VAR} = {os.environ[ENV_VAR]!r}" if named_by_env else f"compile cache folder {str(folder)!r}"
        raise InputError(f"{where}: cannot make the cache folder ({exc.strerror or exc}); name a folder, or "
                         f"'off' (or --no-compile-cache) to compile without the cache") from None


def max_cache_bytes(environ=None) -> int | None:
    """The executable cache's size cap in bytes (None: no cap), from MAX_MB_ENV_VAR or DEFAULT_MAX_MB."""
    env = os.environ if environ is None else environ
    text = env.get(MAX_MB_ENV_VAR, "").strip()
    try:
        mb = float(text) if text else float(DEFAULT_MAX_MB)
    except ValueError:
        mb = float("nan")
    if not mb >= 0 or mb == float("inf"):
        raise InputError(f"{MAX_MB_ENV_VAR}={text!r}: expected a size in MB >= 0 (0: no cap)")
    return None if mb == 0 else int(mb * 1e6)


def enable_compile_cache(path: str | os.PathLike | None = None, *, enabled: bool = True) -> Path | None:
    """Point JAX's persistent cache and the executable cache at `path` (default: `cache_dir()`);
    returns the folder in use (None: both off).

    Every compiled program is stored, however quick its compile (the solver's is seconds,
    the small helpers' milliseconds add up over a fit).
    """
    import jax

    folder = (Path(path) if path is not None else cache_dir()) if enabled else None
    executables = os.environ.get(EXECUTABLE_ENV_VAR, "on").strip().lower() not in OFF_VALUES
    if folder is not None:          # before the executable cache starts reading it
        _make_folder(folder, named_by_env=path is None and ENV_VAR in os.environ)
    _aot.set_folder(folder if executables else None, max_bytes=max_cache_bytes())
    if folder is None:
        jax.config.update("jax_enable_compilation_cache", False)
        return None
    jax.config.update("jax_enable_compilation_cache", True)
    jax.config.update("jax_compilation_cache_dir", str(folder))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    return folder
