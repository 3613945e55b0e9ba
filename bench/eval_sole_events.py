"""Leave-one-runner-out table of the sole event method (gaitfit.evaluation.events): the shared runners'
plates, another lab's OpenSim overground run, and fresh simulated runners (rearfoot, midfoot and
forefoot strikers; rigid rocker soles and compliant soles with toe roll).

No constant of the method was fitted to any of these trials, so every runner is held out; the
method's structure (which cue marks strike and toe-off) was looked at on the shared plates while
it was built (docs/labdata.md). Usage: python bench/eval_sole_events.py DATA_ROOT [--seed-offset N]
(DATA_ROOT holds rbds/ and opensim/bmclab_run/). Prints one row per trial; slow (~1 min).
"""
from __future__ import annotations

import argparse
from pathlib import Path

from gaitfit.evaluation.events import summary_row
from gaitfit.evaluation.sole_events import lab_rows, sim_rows


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("root", type=Path)
    ap.add_argument("--seed-offset", type=int, default=5000)
    args = ap.parse_args()
    for name, c in list(lab_rows(args.root)) + list(sim_rows(args.seed_offset)):
        print(summary_row(name, c))
        for foot, f in c["feet"].items():
            print(f"    {foot}: strike {f['strike']['mean_ms']:+.1f} ± {f['strike']['sd_ms']:.1f}, toe-off "
                  f"{f['toe_off']['mean_ms']:+.1f} ± {f['toe_off']['sd_ms']:.1f} ms, both <= 10 ms "
                  f"{100 * f['agree_10ms']:.0f} % (n {f['n_reference']})")


if __name__ == "__main__":
    main()
