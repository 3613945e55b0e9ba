"""Population defaults on a simulated cohort: leave-one-runner-out from body size alone, and one-trial runners.

Each runner's trials are simulated events (gaitfit.sim.cohort, the stated population); the
durations go to the population model as `gaitfit defaults` gives it a batch's results.
Two tables:
1. every runner predicted by the model of all the others from height and sex alone,
   against the paper's laws (the shipped default);
2. runners keep only their first (slowest) trial: shrunken laws against their own
   one-trial law fit (with the full fit's weak priors), at their other speeds.

    .venv/bin/python bench/eval_defaults.py [--runners 200] [--seed 2]
"""
from __future__ import annotations

import argparse
import time

from gaitfit.evaluation.defaults import cohort, own_one_trial_fits


def pct(s):
    return f"{100 * s['median']:.2f} % (p90 {100 * s['p90']:.2f} %)"


def main():
    from gaitfit.population import leave_one_out, one_trial
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runners", type=int, default=200)
    ap.add_argument("--seed", type=int, default=2)
    a = ap.parse_args()
    t0 = time.perf_counter()
    crs, durs, runners = cohort(a.runners, a.seed)
    print(f"{len(runners)} runners, {sum(r.speed_mps.size for r in runners)} trials ({time.perf_counter() - t0:.0f} s)")
    loo = leave_one_out(runners)
    print("leave-one-runner-out, cycle time from height and sex alone, median |error| over runners:")
    print(f"  population defaults: {pct(loo['defaults'])}")
    print(f"  paper's laws (leg normalisation): {pct(loo['paper'])}  -> {loo['paper_over_defaults']:.1f}x the defaults' error")
    res = one_trial(runners, own_one_trial_fits(crs, durs, runners))
    print(f"one trial per runner ({res['shrunken']['n']} runners), cycle time at its other speeds:")
    print(f"  shrunken laws: {pct(res['shrunken'])}; own one-trial fit: {pct(res['own_fit'])}; "
          f"body size alone: {pct(res['body_only'])}; shrunken better for {100 * res['shrunken_better_share']:.0f} %")


if __name__ == "__main__":
    main()
