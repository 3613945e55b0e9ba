"""What the law forms can do for the shared runner, from its measured per-trial means alone (no fit).

What it measures and how: gaitfit.evaluation.law_shape (the library code this script prints).

    .venv/bin/python bench/law_shape_check.py [--seconds 30]

"""
from __future__ import annotations

import argparse

import numpy as np

from gaitfit.evaluation.law_shape import TRIALS, best_any_eq1, holdout, joint_fit, trial_means


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=30.0)
    args = ap.parse_args()
    m = trial_means(args.seconds)
    v = np.array(list(TRIALS.values()))
    print("measured means (s): cycle", m["cycle"][:, 0].round(4), "support", m["support"][:, 0].round(4),
          "flight", m["flight"][:, 0].round(4))
    x, y = np.log(v), np.log(v * m["cycle"][:, 0])
    chord = y[0] + (y[2] - y[0]) * (x[1] - x[0]) / (x[2] - x[0])
    print(f"1. the middle speed lies {100 * (y[1] - chord):.2f} % above the chord: a power law misses some speed "
          f"by >= {50 * (y[1] - chord):.2f} %")
    fmt = lambda a, d: "/".join(f"{z:+.{d}f}" for z in a)   # noqa: E731
    for form in ("power", "saturating"):
        for timing in ("coupled", "measured T_c", "1/v"):
            c, s, f = joint_fit(m, form, timing)
            print(f"2. eq 1 {form:10s} eq 3-4 in {timing:12s}: cycle {fmt(c, 2)} %, support {fmt(s, 1)} ms, "
                  f"flight {fmt(f, 1)} ms")
    worst, e = best_any_eq1(m)
    print(f"3. any eq 1, eq 3-4 linear in T_c, minimax: largest error {worst:.2f} of a target: cycle {fmt(e[:3], 2)} %, "
          f"support {fmt(10 * e[3:6], 1)} ms, flight {fmt(10 * e[6:], 1)} ms")

    for name, x in (("linear in T_c", m["cycle"][:, 0]), ("k / v + t0", 1 / v)):
        s, f = holdout(m, x)
        print(f"5. leave one speed out, eq 3-4 {name:13s}: support {fmt(s, 1)} ms, flight {fmt(f, 1)} ms "
              "(held-out 2.5 / 3.5 / 4.5 m/s)")


if __name__ == "__main__":
    main()
