"""Marker events on the planted simulated runner against its true events.

What it measures and how: gaitfit.evaluation.planted_events (the library code this script prints).

For each (seed, belt speed): the runner `gaitfit simulate --speed V --duration 6 --marker-noise-mm 2
--seed S --plant-feet` draws (same library calls), `gaitfit events`' marker method on its 3-D markers,
and per seed the median strike and toe-off error over the matched contacts (marker minus truth), the
mean support error (the stride table's mean against the truth's support time, as the test does), and
the physical checks of the drawn feet: the landing foot's speed against the belt 10 ms before the true
strike (in units of the belt speed; a real foot is at 0.38 at the strike) and the toe's rise at the
true toe-off (m/s; a real toe: ~0.2-0.3). Prints a markdown table and how many seeds are within 5 ms.

    .venv/bin/python bench/eval_planted_events.py [--speeds 2.5,3,4] [--seeds 20,7,7] [--unplanted]

"""
from __future__ import annotations

import argparse
import os
import sys

from gaitfit.evaluation.planted_events import evaluate

NOISE_M = float(os.environ.get("NOISE_MM", "2")) / 1e3


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--speeds", default="2.5,3,4")
    p.add_argument("--seeds", default="7,20,7", help="seeds 1..N per speed, one N per speed")
    p.add_argument("--unplanted", action="store_true", help="the runner without --plant-feet")
    a = p.parse_args(argv)
    speeds = [float(x) for x in a.speeds.split(",")]
    counts = [int(x) for x in a.seeds.split(",")]
    print("| speed | seed | strike ms | toe-off ms | support ms | foot/belt 5 ms before strike | toe rise m/s "
          "| shift x, y mm | segment stretch mm | lowest swing foot mm |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for v, n in zip(speeds, counts):
        ok = 0
        for seed in range(1, n + 1):
            r = evaluate(seed, v, planted=not a.unplanted, noise_m=NOISE_M)
            ok += abs(r["support_ms"]) <= 5
            print(f"| {v:g} | {seed} | {r['strike_ms']:+.1f} | {r['toe_off_ms']:+.1f} | {r['support_ms']:+.1f} "
                  f"| {r['before']:.2f} | {r['rise']:.2f} | {1e3 * r['shift'][0]:.0f}, {1e3 * r['shift'][1]:.0f} | {1e3 * r['stretch']:.2f} | {1e3 * r['low']:.0f} |",
                  flush=True)
        print(f"\n{v:g} m/s: {ok} of {n} seeds with support within 5 ms\n", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
