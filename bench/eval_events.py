"""Marker events against true contacts, leave one trial out: the force trial and simulated runners.

Trials: the shared 2.5 m/s trial (truth: vertical force, 20 N above the flight baseline)
and planted-foot simulated runners (gaitfit.sim.footsim: rearfoot, midfoot and
forefoot strikes, 2-6 m/s, marker noise 1 and 2 mm, 150 Hz). Methods: the first
version's fixed thresholds, the belt method (constants chosen leave-one-trial-out: for
each trial the strike fraction that does best on the other trials' strikes, then the
toe-off fraction that does best on their toe-offs), two tried toe-offs without a constant
of their own (gaitfit/evaluation/toe_pivot.py), Zeni 2008 and Alvim 2015 (gaitfit/evaluation/coordinate_events.py).
Prints a markdown table, per trial the chosen constants, per method how many trials have
their mean support time within 5 ms, and writes out/eval_events_<push-off>_<sole>.json.

    .venv/bin/python bench/eval_events.py [--quick] [--push-off rocker|toe-hinge|toe-roll|mixed]
                                          [--sole-n-per-mm K]

--push-off picks the simulated feet's push-off model (gaitfit.sim.footsim; mixed: every
simulated runner once with the rocker and once with the toe roll, 60 runners): how much the
simulated runners' verdict on toe-off depends on it; --sole-n-per-mm the sole's stiffness
(0: a rigid sole, truth where it touches).
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from gaitfit.evaluation.events_loto import evaluate, summary, trials
from gaitfit.sim.footsim import PUSH_OFFS, SOLE_STIFFNESS_N_PER_M

ROOT = Path(__file__).resolve().parents[1]


def _md(name: str, r: dict) -> str:
    s, o = r["strike"], r["toe_off"]
    return (f"| {name} | {r['contacts']} | {s['bias_ms']:+.1f} | {s['sd_ms']:.1f} | {s['p95_ms']:.1f} | "
            f"{o['bias_ms']:+.1f} | {o['sd_ms']:.1f} | {o['p95_ms']:.1f} | {100 * r['both_within_10ms']:.1f} % | "
            f"{r['worst_trial_support_ms']:.1f} |")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="3 speeds instead of 5")
    ap.add_argument("--push-off", default="rocker", choices=(*PUSH_OFFS, "mixed"),
                    help="simulated push-off model (mixed: every runner with rocker and with toe-roll)")
    ap.add_argument("--sole-n-per-mm", type=float, default=0.0,
                    help=f"simulated sole stiffness, N/mm (0: rigid; e.g. {1e-3 * SOLE_STIFFNESS_N_PER_M:g})")
    args = ap.parse_args()
    ts = trials(args.quick, args.push_off, args.sole_n_per_mm)
    res = evaluate(ts)
    methods = [k for k in res if not k.startswith("chosen")]
    print("| method | contacts | strike bias ms | SD | p95 abs | toe-off bias ms | SD | p95 abs | both within 10 ms "
          "| worst trial support-time diff ms |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    table = {}
    for groups, label in ((slice(None), "all trials"), (slice(0, 1), "force trial"), (slice(1, None), "simulated")):
        for m in methods:
            r = summary(res[m][groups])
            table[f"{m}, {label}"] = r
            print(_md(f"{m}, {label}", r))
    per_trial = [{"trial": t["name"], "chosen": res["chosen"][i], "chosen as landed": res["chosen as landed"][i],
                  **{m: {"support_ms": res[m][i]["support_ms"], **summary([res[m][i]])} for m in methods}}
                 for i, t in enumerate(ts)]
    for p in per_trial:
        b = p["belt (leave-one-trial-out)"]
        print(f"{p['trial']:<36} chosen {p['chosen']}  belt: strike {b['strike']['bias_ms']:+.1f}±{b['strike']['sd_ms']:.1f}"
              f"  toe-off {b['toe_off']['bias_ms']:+.1f}±{b['toe_off']['sd_ms']:.1f}  support {b['support_ms']:+.1f} ms"
              f"  | thresholds support {p['thresholds (present)']['support_ms']:+.1f} ms")
    for m in methods:
        sup = np.array([res[m][i]["support_ms"] for i in range(len(ts))])
        print(f"{m}: mean support time within 5 ms of the truth on {int(np.sum(np.abs(sup) <= 5))} of {len(ts)} trials")
    (ROOT / "out").mkdir(exist_ok=True)
    (ROOT / "out" / f"eval_events_{args.push_off}_{args.sole_n_per_mm:g}.json").write_text(json.dumps({"table": table, "per_trial": per_trial}, indent=1,
                                                              default=float))


if __name__ == "__main__":
    main()
