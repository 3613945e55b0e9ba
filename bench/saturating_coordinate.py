"""Is the saturating eq 1's slow lab fit a matter of its coordinate? The same lab fit as
bench/eval_video_fit.py --stage lab with eq 3-4 linear in the cycle time, but the saturating
form's fit moving (log a, log b, 1 / v_sat) instead of (log a, log b, log v_sat): with 1 / v_sat
the power law is a finite point (0), not log v_sat -> infinity. The form is defined here, not
registered by the package (the forms are data: defining the class registers it for this run).

    nice -n 10 .venv/bin/python bench/saturating_coordinate.py [--seconds 30] [--out out/video_fit_lin_inv]
"""
from __future__ import annotations

import argparse
import sys

from gaitfit.evaluation.saturating_coordinate import SaturatingInverse  # noqa: F401  (registers the form)


def main():
    import eval_video_fit           # the script beside this one (its folder is on the path when run)
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", default="30")
    ap.add_argument("--out", default="out/video_fit_lin_inv")
    args = ap.parse_args()
    sys.argv = ["eval_video_fit.py", "--stage", "lab", "--seconds", args.seconds, "--law-form", "saturating_inv",
                "--timing-form", "linear_in_cycle", "--out", args.out]
    eval_video_fit.main()


if __name__ == "__main__":
    main()
