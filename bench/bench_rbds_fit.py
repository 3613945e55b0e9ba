"""Benchmark: the shared runner's three-speed joint fit, the earlier solver (baseline) and the
conditioned one, in the same process and on the same data.

Baseline = the earlier settings: `conditioning = "none"` (Levenberg-Marquardt in the raw
parameters with the Cauchy rtol/atol stop) and markers at BASELINE_FIT_RATE_HZ, the rate
configs/fit.toml used before. gaitfit = configs/fit.toml as it is (`conditioning = "fisher"`:
each pass in coordinates whitened by its start information, stop at `step_tol_se`; markers
at the config's `fit_rate_hz`). Prints per fit: LM steps per pass (load-independent), compile and solve seconds
(CompileTimer: solve = everything that is not tracing, lowering or XLA), the laws, and the
accuracy table of bench/eval_rbds.py; then the largest change of each figure (cycle time and
stride length in % of the measured value, support and flight in ms, marker RMSE in mm) and
of each law coefficient in its standard errors. The load average is printed with the times.

    .venv/bin/python bench/bench_rbds_fit.py                       # full 30 s trials (../shared/data/rbds)
    .venv/bin/python bench/bench_rbds_fit.py --data data/rbds_sample   # the 10 s sample
    .venv/bin/python bench/bench_rbds_fit.py --fit-rate 50             # gaitfit at the baseline's rate
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import warnings
from pathlib import Path

import eval_rbds  # the printer beside this script (its folder is on the path when run)

from gaitfit.evaluation.rbds import SPEEDS, load, settings, table

BASELINE_FIT_RATE_HZ = 50.0   # configs/fit.toml's marker rate before the conditioned solver
FIGURES = {"cycle_time_s": ("%", True), "stride_length_m": ("%", True), "support_time_s": ("ms", False),
           "flight_time_s": ("ms", False)}


def run(trials, methods, settings, label):
    from gaitfit.fit import fit
    from gaitfit.timing import CompileTimer
    load0 = os.getloadavg()[0]
    with CompileTimer() as ct:
        res = fit(trials, settings)
    steps = [p.steps for p in res.passes]
    print(f"{label}: {res.status}; LM steps per pass {steps} = {sum(steps)}; compile {ct.compile_s:.1f} s, "
          f"solve {ct.solve_s:.1f} s, total {ct.total_s:.1f} s (load average {load0:.1f} -> {os.getloadavg()[0]:.1f})")
    print("  laws: " + ", ".join(f"{k} {v:.5f} ± {res.se()[k]:.5f}" for k, v in zip(res.law_names(), res.law_values())))
    rows = table(res, methods)
    eval_rbds.print_table(rows)
    return {"label": label, "status": str(res.status), "steps": steps, "timings": ct.as_dict(),
            "load_average": [load0, os.getloadavg()[0]], "laws": dict(zip(res.law_names(), res.law_values().tolist())),
            "se": res.se(), "rows": rows}


def figure(row, key):
    unit, rel = FIGURES[key]
    c = row[key]
    return 100 * c["fit"] / c["measured"] if rel else 1000 * c["fit"]


def compare(base, new):
    """Largest change of each accuracy figure and law coefficient, baseline -> new."""
    out = {}
    for key, (unit, _) in FIGURES.items():
        out[key] = (max(abs(figure(a, key) - figure(b, key)) for a, b in zip(base["rows"], new["rows"])), unit)
    out["marker_rmse"] = (max(1000 * abs(a["marker_rmse_m"] - b["marker_rmse_m"]) for a, b in zip(base["rows"], new["rows"])), "mm")
    out["laws"] = (max(abs(base["laws"][k] - new["laws"][k]) / base["se"][k] for k in base["laws"]), "SE")
    return out


def main():
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--skip-baseline", action="store_true")
    ap.add_argument("--fit-rate", type=float, help="gaitfit's run only: marker frames subsampled to this rate "
                    "(Hz) instead of the config's, to see what a rate costs in accuracy")
    ap.add_argument("--json")
    a = ap.parse_args()
    loaded = load(Path(a.data))
    trials, methods = [loaded[k][0] for k in SPEEDS], [loaded[k][1] for k in SPEEDS]
    s = settings()
    out = {"data": a.data, "cpus": os.cpu_count()}
    if not a.skip_baseline:
        base = dataclasses.replace(s, conditioning="none", fit_rate_hz=BASELINE_FIT_RATE_HZ)
        out["baseline"] = run(trials, methods, base, f"baseline (conditioning none, fit rate {base.fit_rate_hz:g} Hz)")
    g = s if a.fit_rate is None else dataclasses.replace(s, fit_rate_hz=a.fit_rate)
    out["gaitfit"] = run(trials, methods, g, f"gaitfit (conditioning {g.conditioning}, step_tol_se {g.step_tol_se:g}, "
                                             f"fit rate {g.fit_rate_hz:g} Hz)")
    if not a.skip_baseline:
        b, g = out["baseline"], out["gaitfit"]
        out["change"] = compare(b, g)
        print("largest change, baseline -> gaitfit: " + ", ".join(f"{k} {v:.3f} {u}" for k, (v, u) in out["change"].items()))
        print(f"LM steps {sum(b['steps'])} -> {sum(g['steps'])} ({sum(b['steps']) / sum(g['steps']):.1f}x); solve "
              f"{b['timings']['solve_s']:.1f} s -> {g['timings']['solve_s']:.1f} s "
              f"({b['timings']['solve_s'] / g['timings']['solve_s']:.1f}x)")
    if a.json:
        from gaitfit.fit import json_safe
        from gaitfit.atomic import write_atomic
        write_atomic(a.json, json.dumps(json_safe(out), indent=1) + "\n")


if __name__ == "__main__":
    main()
