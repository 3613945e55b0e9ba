"""gaitfit.evaluation.saturating_coordinate: the form registers by name, gives the saturating law's
stride lengths, and its coordinate round trip puts the power law at 1 / v_sat = 0."""
from __future__ import annotations

import numpy as np

from gaitfit.evaluation.saturating_coordinate import SaturatingInverse
from gaitfit.model.laws import LAW_FORMS, SaturatingPowerLaw


def test_registered_and_equal_to_the_saturating_law():
    assert LAW_FORMS["saturating_inv"] is SaturatingInverse
    v = np.array([1.0, 2.0, 3.5])
    np.testing.assert_allclose(SaturatingInverse(1.1, 0.8, 4.0)(v), SaturatingPowerLaw(1.1, 0.8, 4.0)(v))


def test_coordinate_round_trip():
    law = SaturatingInverse(1.1, 0.8, 4.0)
    u = law.unconstrain()
    np.testing.assert_allclose([float(u.a), float(u.b), float(u.v_sat)], [np.log(1.1), np.log(0.8), 0.25])
    back = u.constrain()
    np.testing.assert_allclose([float(back.a), float(back.b), float(back.v_sat)], [1.1, 0.8, 4.0])
