"""One runner of a batch, as a worker runs it: load, fit, write the profile and the result row.

`fit_runner` never raises for a runner's own problem (a corrupt file, a fit that fails):
the row says status "error" and the message, so the rest of the batch goes on.
"""
from __future__ import annotations

import json
import os
import socket
import sys
import time
import traceback
from pathlib import Path

from gaitfit.atomic import write_atomic
from gaitfit.batch._hash import input_hash
from gaitfit.batch._results import FINISHED_STATUSES, error_row, result_row
from gaitfit.compile_cache import enable_compile_cache
from gaitfit.intake.markers import load_markers
from gaitfit.intake.trials import load_trial
from gaitfit.path_guard import safe_name
from gaitfit.provenance import provenance_inputs
from gaitfit.timing import CompileTimer

RESULT_FILE = "result.json"
PROFILE_FILE = "profile.json"


def xla_environment(threads: int, environ=None) -> dict:
    """Environment variables that hold XLA (and BLAS/OpenMP) to `threads` threads per process."""
    env = os.environ if environ is None else environ
    flags = env.get("XLA_FLAGS", "")
    extra = f"--xla_cpu_multi_thread_eigen={'true' if threads > 1 else 'false'} intra_op_parallelism_threads={threads}"
    if "intra_op_parallelism_threads" not in flags:
        flags = f"{flags} {extra}".strip()
    return {"XLA_FLAGS": flags, **{k: str(threads) for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}}


def configure_process(threads: int, cache: str | None) -> None:
    """Thread counts (only before this process first imports JAX) and the compile cache."""
    if "jax" not in sys.modules:
        os.environ.update(xla_environment(threads))
    enable_compile_cache(cache, enabled=cache is not None)


def runner_dir(out_dir, name: str) -> Path:
    return Path(out_dir) / "runners" / safe_name(name, "runner name")     # never outside OUT/runners


def finished_row(out_dir, name: str, digest: str) -> dict | None:
    """The stored row of a runner whose inputs and settings hash to `digest` and whose fit finished."""
    path = runner_dir(out_dir, name) / RESULT_FILE
    try:
        row = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    done = row.get("input_hash") == digest and row.get("status") in FINISHED_STATUSES
    return row if done and (path.parent / PROFILE_FILE).is_file() else None


def _fit(row, out: Path, name: str):
    from gaitfit.batch._options import runner_settings
    from gaitfit.fit import fit_choosing_forms, result_to_profile
    from gaitfit.io.profile_file import save_profile
    t0 = time.perf_counter()
    settings, auto = runner_settings(row)
    static = load_markers(row.static) if row.static else None
    loaded = [load_trial(s, markerset_name=row.markerset, static=static, trust_belt_speed=row.trust_belt_speed)
              for s in row.trials]
    load_s = time.perf_counter() - t0
    trials = [t for t, _ in loaded]
    with CompileTimer() as timer:
        result, comparison, timing_test = fit_choosing_forms(trials, settings, auto)
    files = [p for t in trials for p in t.sources.values()] + ([row.static] if row.static else [])
    profile = result_to_profile(result, name=name, inputs=provenance_inputs(files),
                                event_methods=[m for _, m in loaded],
                                law_form_comparison=comparison, timing_form_choice=timing_test)
    save_profile(out / PROFILE_FILE, profile)
    return result, profile, load_s, timer


def fit_runner(row, out_dir: str, *, threads: int = 1, cache: str | None = None) -> dict:
    """Fit one manifest row; writes runners/NAME/profile.json and result.json; returns the row dict."""
    configure_process(threads, cache)
    out = runner_dir(out_dir, row.name)
    meta = {"worker": f"{socket.gethostname()}:{os.getpid()}", "started_unix_s": time.time()}
    try:
        digest = input_hash(row)
        result, profile, load_s, timer = _fit(row, out, row.name)
        rec = result_row(row, result, profile, digest, load_s=load_s, timings=timer.as_dict(), **meta)
    except Exception as exc:                          # isolate this runner: report it, go on
        digest = locals().get("digest", "")
        rec = error_row(row, digest, f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=3), **meta)
    write_atomic(out / RESULT_FILE, json.dumps(rec, indent=2, allow_nan=False) + "\n")
    return rec
