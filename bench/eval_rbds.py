"""Real data: joint fit of the shared dataset's three speeds, and speed hold-out predictions.

Prints, per speed, the fitted laws' cycle, support and flight times and stride length next
to the measured means (forces at 2.5 m/s, foot markers at 3.5 and 4.5 m/s), the paper's
coefficients' errors on the same strides, and per-point marker RMSE; then fits 2.5 + 4.5
and predicts 3.5, and fits two speeds to extrapolate to the third.
Run: .venv/bin/python bench/eval_rbds.py [--data ../shared/data/rbds] [--json out/rbds_eval.json]
"""
from __future__ import annotations

import argparse
import json
import time
import warnings
from pathlib import Path


from gaitfit.evaluation.rbds import KEYS, SPEEDS, holdout, load, settings, table


def print_table(rows):
    print(f"{'trial':18s} {'v':>4s} {'events':7s} | " + " | ".join(f"{k:>30s}" for k in KEYS) + " | marker RMSE")
    for r in rows:
        cells = []
        for k in KEYS:
            c = r[k]
            unit = 1000 if k != "cycle_time_s" and k != "stride_length_m" else 100 / c["measured"]
            lab = "ms" if unit == 1000 else "%"
            cells.append(f"meas {c['measured']:.3f} fit {c['fit_error'] * unit:+6.1f}{lab} paper {c['paper_error'] * unit:+7.1f}{lab}")
        print(f"{r['trial']:18s} {r['speed_mps']:4.1f} {r['events']:7s} | " + " | ".join(cells) + f" | {1000 * r['marker_rmse_m']:.1f} mm")


def main():
    warnings.filterwarnings("ignore", category=RuntimeWarning)
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(Path(__file__).resolve().parents[2] / "shared" / "data" / "rbds"))
    ap.add_argument("--json")
    ap.add_argument("--skip-holdout", action="store_true")
    args = ap.parse_args()
    from gaitfit.fit import fit
    s = settings()
    loaded = load(Path(args.data))
    t0 = time.perf_counter()
    res = fit([loaded[k][0] for k in SPEEDS], s)
    print(f"joint fit of {len(SPEEDS)} speeds: {res.status} ({res.message}); {time.perf_counter() - t0:.0f} s; "
          f"normalisation {res.laws.normalization}")
    print("laws: " + ", ".join(f"{k} {v:.4f} [{res.ci95()[k][0]:.4f}, {res.ci95()[k][1]:.4f}]"
                               for k, v in zip(res.ci95(), res.law_values())))
    rows = table(res, [loaded[k][1] for k in SPEEDS])
    print_table(rows)
    print("per-point RMSE (mm): " + ", ".join(f"{k} {1000 * v:.1f}" for k, v in sorted(res.marker_rmse_m.items(), key=lambda kv: -kv[1])))
    out = {"joint": {"status": res.status, "message": res.message, "rows": rows,
                     "laws": dict(zip(res.ci95(), res.law_values().tolist())), "ci95": res.ci95()}}
    if not args.skip_holdout:
        out["holdout"] = []
        for fit_on, pred in ((("252", "452"), "352"), (("252", "352"), "452")):
            h = holdout(loaded, fit_on, pred, s)
            out["holdout"].append(h)
            print(f"fit {'+'.join(fit_on)} -> predict {pred}: " + ", ".join(
                f"{k} {h[k]['predicted']:.3f} vs {h[k]['measured']:.3f} ({h[k]['error_pct']:+.1f}%)" for k in KEYS))
    if args.json:
        from gaitfit.fit import json_safe
        from gaitfit.atomic import write_atomic
        write_atomic(args.json, json.dumps(json_safe(out), indent=1) + "\n")


if __name__ == "__main__":
    main()
