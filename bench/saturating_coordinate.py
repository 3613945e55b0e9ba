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
from pathlib import Path
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gaitfit.model.internal import f64 as _f64  # noqa: E402
from gaitfit.model.laws import SaturatingPowerLaw  # noqa: E402


class SaturatingInverse(SaturatingPowerLaw):
    """SaturatingPowerLaw whose fit moves (log a, log b, 1 / v_sat)."""

    a: object = eqx.field(converter=_f64)
    b: object = eqx.field(converter=_f64)
    v_sat: object = eqx.field(converter=_f64)
    name: ClassVar[str] = "saturating_inv"
    internal_names: ClassVar[tuple] = ("log_a", "log_b", "inv_v_sat")

    def unconstrain(self):
        return SaturatingInverse(jnp.log(self.a), jnp.log(self.b), 1.0 / self.v_sat)

    def constrain(self):
        return SaturatingInverse(jnp.exp(self.a), jnp.exp(self.b), 1.0 / self.v_sat)


def main():
    import eval_video_fit
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", default="30")
    ap.add_argument("--out", default="out/video_fit_lin_inv")
    args = ap.parse_args()
    sys.argv = ["eval_video_fit.py", "--stage", "lab", "--seconds", args.seconds, "--law-form", "saturating_inv",
                "--timing-form", "linear_in_cycle", "--out", args.out]
    eval_video_fit.main()


if __name__ == "__main__":
    main()
