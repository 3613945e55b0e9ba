"""Normalisations of eq 1 are reparameterisations of one model for one runner."""
from __future__ import annotations

import math

import numpy as np
import pytest

from gaitfit.fit.internal import gaussian_information_criteria as information_criteria
from gaitfit.fit.internal import convert_laws
from gaitfit.model.laws import NORMALIZATIONS, BodySize, GaitLaws, gait_timing


@pytest.mark.parametrize("target", NORMALIZATIONS)
def test_converted_laws_predict_the_same_timing(target):
    body = BodySize(0.92, 1.78)
    laws = GaitLaws.from_coefficients(dict(a=1.1, b=0.65, c1=0.3, c0=0.03, d1=0.2, d0=-0.03), normalization="leg")
    conv = convert_laws(laws, target, body)
    v = np.array([2.0, 3.3, 5.1])
    a, b = gait_timing(laws, v, body), gait_timing(conv, v, body)
    for k in ("stride_length_m", "cycle_time_s", "support_time_s", "flight_time_s"):
        np.testing.assert_allclose(np.asarray(getattr(b, k)), np.asarray(getattr(a, k)), rtol=1e-12)
    assert float(conv.stride.b) == float(laws.stride.b) and float(conv.support.per_cycle) == float(laws.support.per_cycle)


def test_si_from_leg_by_hand():
    # L = leg a (v/leg)^b = a leg^(1-b) v^b  ->  a_si = a leg^(1-b)
    body = BodySize(0.9, 1.8)
    laws = GaitLaws.from_coefficients(dict(a=1.2, b=0.6, c1=0.3, c0=0.03, d1=0.2, d0=-0.03), normalization="leg")
    conv = convert_laws(laws, "si", body)
    assert float(conv.stride.a) == pytest.approx(1.2 * 0.9 ** 0.4, rel=1e-12)


def test_information_criteria_by_hand():
    ic = information_criteria(rss=50.0, n=100, p=10)
    assert ic["aic"] == pytest.approx(100 * math.log(0.5) + 20)
    assert ic["bic"] == pytest.approx(100 * math.log(0.5) + 10 * math.log(100))
