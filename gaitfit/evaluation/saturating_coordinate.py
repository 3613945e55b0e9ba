"""The saturating eq 1 in another coordinate (README, "law forms"): SaturatingPowerLaw
(gaitfit.model.laws: L_c = a V_R^b / (1 + (V_R / v_sat)^b)) whose fit moves (log a, log b, 1 / v_sat)
instead of (log a, log b, log v_sat): with 1 / v_sat the power law is a finite point (0), not
log v_sat -> infinity. The form is defined here, not by the model package: importing this module
registers "saturating_inv" for the run (the forms are data). bench/saturating_coordinate.py runs
bench/eval_video_fit.py's lab fit with it.
"""
from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

from gaitfit.model.internal import f64 as _f64
from gaitfit.model.laws import SaturatingPowerLaw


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
