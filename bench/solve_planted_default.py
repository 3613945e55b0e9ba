"""Solves the planted default profile's constants (gaitfit/model/planted_default.py) and prints them (not a test).

What it measures and how: gaitfit.evaluation.planted_default (the library code this script prints).

    nice -n 10 .venv/bin/python bench/solve_planted_default.py [--steps 400]
    nice -n 10 .venv/bin/python bench/solve_planted_default.py --check [--height 1.75] [--mode lt]

"""
from __future__ import annotations

import argparse
import time

import jax.numpy as jnp
import numpy as np

from gaitfit.evaluation.planted_default import POSE, Problem, check_rows, constants, solve
from gaitfit.model import planting
from gaitfit.model.motion import JointProfiles, speed_pose
from gaitfit.model.profile import DEFAULT_HEIGHT_M


def report(pb: Problem, th, steps: int, seconds: float):
    print(f"LM steps {steps}, {seconds:.0f} s; start: swing scale {pb.k:.3f} at {pb.v_ref:.3f} m/s")
    prof, slope = pb.profiles(jnp.asarray(th))
    for v, L, duty in zip(pb.v, pb.L, pb.duty):
        dv = v - pb.v_ref
        at = JointProfiles(prof.angle_coef_rad + dv * slope.slope.angle_coef_rad, prof.root_coef_m + dv * slope.slope.root_coef_m)
        slip, height = planting.stance_slip_m(pb.sk, at, float(L), float(duty))
        ang = np.rad2deg(np.asarray(speed_pose(prof, slope, np.linspace(0, 1, 200, endpoint=False), v)[0]))
        rng = ", ".join(f"{j} {ang[:, i].min():.0f} to {ang[:, i].max():.0f}" for j, i in zip(planting.SWING_JOINTS, POSE))
        print(f"  {v:.3f} m/s: stride {L:.3f} m, duty {duty:.3f}; stance slip {1000 * slip:.2f} mm, contact height "
              f"range {1000 * height:.2f} mm; deg: {rng}")
    for name, value in constants(pb, th).items():
        print(f"{name} = {{")
        for k, (mean, peaks) in value.items():
            print(f"    {k!r}: ({mean}, {[tuple(p) for p in peaks]}),")
        print("}")


def check(height_m: float, mode: str):
    rows = check_rows(height_m, mode)
    print(f"{rows[0]['name']}, {height_m:g} m, {mode} mode: slide per stance at the contact point (mean / max), "
          f"stance foot height, swing foot's lowest point {1000 * planting.CLEAR_AWAY_S:.0f} ms from its contacts")
    for r in rows:
        slide, (px, py) = r["slide_m"], r["pelvis_range_m"]
        rng = ", ".join(f"{j} {lo:.0f} to {hi:.0f}" for j, (lo, hi) in r["joint_range_deg"].items())
        print(f"  {r['speed_mps']:.2f} m/s: {slide.size} stances, slide {100 * slide.mean():.2f} / {100 * slide.max():.2f} cm; "
              f"stance foot within {1000 * r['stance_height_m']:.1f} mm of the belt; swing foot >= {1000 * r['swing_low_m']:.1f} mm; "
              f"pelvis range fore-aft {100 * px:.1f} cm, height {100 * py:.1f} cm; deg: {rng}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=400, help="Levenberg-Marquardt steps at most")
    ap.add_argument("--check", action="store_true", help="replay the stored constants through the runtime instead")
    ap.add_argument("--height", type=float, default=DEFAULT_HEIGHT_M, help="with --check: the runner's height (m); "
                                                                          "the speeds scale with it")
    ap.add_argument("--mode", default="lt", choices=("lt", "exact"), help="with --check: the runtime's mode")
    args = ap.parse_args()
    if args.check:
        return check(args.height, args.mode)
    t0 = time.perf_counter()
    pb, th, steps = solve(args.steps)
    report(pb, th, steps, time.perf_counter() - t0)


if __name__ == "__main__":
    main()
