"""Result rows of a batch (one per runner) and the table: CSV and Parquet (pyarrow).

Columns carry units in their names. Laws are each role's form by name (`stride_form`,
`support_form`, `flight_form`) and the coefficients of every registered form, named as in
results and files (gaitfit.model.laws.coefficient_name: a, b, c1, c0, d1, d0 for the paper's forms,
`support_k`, ... for others), in the fit's normalisation, with 95 % intervals (`a_lo`,
`a_hi`, ...); a form's columns are empty where another form was fitted. Timings split
compile and solve.
"""
from __future__ import annotations

import io
import math
from pathlib import Path

from gaitfit.atomic import write_atomic
from gaitfit.model.laws import LAW_FORMS, LAW_ROLES, coefficient_name
from gaitfit.population import accepts


def coefficient_columns() -> tuple:
    """Every registered form's coefficient names, role by role (the paper's first: registration order)."""
    names = [coefficient_name(role, f) for role in LAW_ROLES for cls in LAW_FORMS.values() if accepts(role, cls)
             for f in cls.field_names()]
    return tuple(dict.fromkeys(names))


# gaitfit.fit.FitStatus values: USABLE, a fit whose result counts (progress, gaitfit defaults);
# FINISHED, a fit that ran to its end, whose stored row a resumed batch keeps (a lack_of_fit runner's
# fit is deterministic: refitting it gives the same answer)
USABLE_STATUSES = ("ok", "max_steps")
FINISHED_STATUSES = USABLE_STATUSES + ("lack_of_fit",)
FORM_COLUMNS = tuple(f"{r}_form" for r in LAW_ROLES)
COEFFICIENTS = coefficient_columns()
ID_COLUMNS = ("runner", "status", "message", "input_hash", "skipped", "n_trials", "speeds_mps", "height_m", "sex")
LAW_COLUMNS = ("normalization",) + FORM_COLUMNS + tuple(c for k in COEFFICIENTS for c in (k, f"{k}_lo", f"{k}_hi"))
QUALITY_COLUMNS = ("leg_length_m", "body_height_m", "marker_rmse_m", "residual_sd", "strike_rms_s", "cycle_rms_s",
                   "not_determined", "steps")
TIMING_COLUMNS = ("load_s", "compile_s", "solve_s", "fit_s", "compile_cache_hits", "executable_cache_hits", "worker",
                  "started_unix_s")
COLUMNS = ID_COLUMNS + LAW_COLUMNS + QUALITY_COLUMNS + TIMING_COLUMNS + ("profile", "detail")
NUMERIC = {c for c in COLUMNS if c not in ("runner", "status", "message", "input_hash", "skipped", "speeds_mps", "sex",
                                           "normalization", "not_determined", "worker", "profile", "detail",
                                           *FORM_COLUMNS)}


def _identity(row, digest: str) -> dict:
    return {"runner": row.name, "input_hash": digest, "skipped": False, "n_trials": len(row.trials),
            "height_m": row.height_m, "sex": row.sex or ""}


def result_row(row, result, profile, digest: str, *, load_s: float, timings: dict, worker: str,
               started_unix_s: float) -> dict:
    fit = profile.fit
    ci = fit["ci95"]
    laws = {k: float(v) for k, v in profile.laws.coefficients().items()}
    rec = {**_identity(row, digest), "status": str(result.status), "message": result.message,
           "speeds_mps": ";".join(f"{t['measured']['speed_mps']:.3f}" for t in fit["trials"]),
           "normalization": profile.laws.normalization,
           **{f"{r}_form": n for r, n in profile.laws.form_names().items()}}
    for k in COEFFICIENTS:       # NaN where another form was fitted
        lo, hi = ci.get(k, (math.nan, math.nan))
        rec |= {k: laws.get(k, math.nan), f"{k}_lo": lo, f"{k}_hi": hi}
    ev = fit["event_errors_s"]
    rec |= {"leg_length_m": fit["body"]["leg_length_m"], "body_height_m": fit["body"]["height_m"],
            "marker_rmse_m": fit["marker_rmse_all_m"], "residual_sd": fit["residual_sd"],
            "strike_rms_s": ev["strike"]["rms_s"], "cycle_rms_s": ev["cycle"]["rms_s"],
            "not_determined": ";".join(fit["identifiability"]["not_determined"]),
            "steps": sum(p["steps"] for p in fit["passes"])}
    rec |= {"load_s": load_s, "compile_s": timings["compile_s"], "solve_s": timings["solve_s"],
            "fit_s": timings["total_s"], "compile_cache_hits": timings["compile_cache_hits"],
            "executable_cache_hits": timings["executable_cache_hits"],
            "worker": worker, "started_unix_s": started_unix_s, "profile": f"runners/{row.name}/profile.json",
            "detail": ""}
    return _finite(rec)


def error_row(row, digest: str, message: str, detail: str, *, worker: str, started_unix_s: float) -> dict:
    return {**_identity(row, digest), "status": "error", "message": message, "detail": detail, "worker": worker,
            "started_unix_s": started_unix_s, "profile": ""}


def _finite(rec: dict) -> dict:
    return {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in rec.items()}


def arrow_table(rows: list[dict]):
    import pyarrow as pa
    cols = {}
    for c in COLUMNS:
        vals = [r.get(c) for r in rows]
        if c in NUMERIC:
            cols[c] = pa.array([None if v is None else float(v) for v in vals], type=pa.float64())
        elif c == "skipped":
            cols[c] = pa.array([bool(v) for v in vals], type=pa.bool_())
        else:
            cols[c] = pa.array(["" if v is None else str(v) for v in vals], type=pa.string())
    return pa.table(cols)


def write_tables(out_dir, rows: list[dict]) -> tuple[Path, Path]:
    """results.parquet and results.csv in out_dir (atomic), one row per runner in manifest order."""
    import pyarrow.csv as pacsv
    import pyarrow.parquet as pq
    table = arrow_table(rows)
    buf = io.BytesIO()
    pq.write_table(table, buf)
    parquet = write_atomic(Path(out_dir) / "results.parquet", buf.getvalue())
    buf = io.BytesIO()
    pacsv.write_csv(table, buf)
    return parquet, write_atomic(Path(out_dir) / "results.csv", buf.getvalue())


def read_table(path) -> list[dict]:
    """Rows of a results.parquet or results.csv."""
    path = Path(path)
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq
        return pq.read_table(path).to_pylist()
    import pyarrow.csv as pacsv
    return pacsv.read_csv(path).to_pylist()
