"""Law forms are data: a form defined here, in the test, is fitted without touching gaitfit.fit."""
from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest
from jaxtyping import Array, Float

from gaitfit.model.laws import AbstractStrideLaw, gait_timing

from .conftest import noisy_trial


class LinearStride(AbstractStrideLaw):
    """A toy eq 1: L_c = a (1 + k V_R), a > 0 and k > 0 (the fit moves log a, log k); no `initial`
    and no `rescaled`: the fit's generic start and the profile's comparison must cope."""

    a: Float[Array, ""] = eqx.field(converter=jnp.asarray)
    k: Float[Array, ""] = eqx.field(converter=jnp.asarray)
    name: ClassVar[str] = "toy_linear"
    prior_mean: ClassVar[dict] = dict(a=1.0, k=0.5)
    prior_sd: ClassVar[dict] = dict(a=1.0, k=0.5)
    internal_names: ClassVar[tuple] = ("log_a", "log_k")

    def __call__(self, v_r):
        return self.a * (1.0 + self.k * v_r)

    def unconstrain(self):
        return LinearStride(jnp.log(self.a), jnp.log(self.k))

    def constrain(self):
        return LinearStride(jnp.exp(self.a), jnp.exp(self.k))


@pytest.fixture(scope="module")
def toy_fit():
    from gaitfit.fit import FitSettings, fit
    from gaitfit.sim.simulate import sample_runner
    runner = sample_runner(8)
    trials = [noisy_trial(runner, v, seed=40 + i, duration_s=3.0)[0] for i, v in enumerate((2.5, 4.5))]
    return runner, fit(trials, FitSettings(law_form="toy_linear", outer_iterations=1)), trials


def test_a_form_defined_in_a_test_is_fitted(toy_fit):
    runner, res, trials = toy_fit
    assert res.ok, res.message
    assert isinstance(res.laws.stride, LinearStride)
    assert list(res.ci95()) == ["a", "k", "c1", "c0", "d1", "d0"]
    assert all(lo < hi for lo, hi in res.ci95().values())
    for v in (2.5, 4.5):      # two speeds: a line through both true stride lengths
        truth = float(gait_timing(runner.laws, v, runner.body).stride_length_m)
        got = float(gait_timing(res.laws, v, res.body).stride_length_m)
        assert got == pytest.approx(truth, rel=0.01)
    assert res.marker_rmse_m["R.ankle"] < 0.004


def test_the_toy_form_goes_into_a_profile_and_back(toy_fit, tmp_path):
    from gaitfit.fit import result_to_profile
    from gaitfit.io.profile_file import load_profile, save_profile
    _, res, _ = toy_fit
    prof = result_to_profile(res, name="toy")
    assert "has no closed form" in prof.fit["normalization_comparison"]["by_normalization"]["si"]["error"]
    save_profile(tmp_path / "toy.json", prof)
    back = load_profile(tmp_path / "toy.json")
    assert isinstance(back.laws.stride, LinearStride)
    np.testing.assert_allclose(float(back.laws.stride.k), float(res.laws.stride.k), rtol=1e-15)


def test_information_criteria_by_hand(two_speed_fit):
    """log L with one variance per group (each point's coordinates, each event kind), AIC, BIC."""
    from gaitfit.fit import information_criteria
    _, res, _ = two_speed_fit
    ll, n, groups = 0.0, 0, 0

    def add(r):
        nonlocal ll, n, groups
        if r.size:
            ll += -0.5 * r.size * (np.log(2 * np.pi * np.mean(r ** 2)) + 1)
            n, groups = n + r.size, groups + 1
    for d, raw in zip(res.problem.trials, res.raw):
        m, valid = np.asarray(raw["markers"]), np.asarray(d.valid) > 0
        for i in range(valid.shape[1]):
            add(m[valid[:, i], i].ravel())
        for kind, mask in (("strike", d.strike_valid), ("support", d.support_valid), ("flight", d.flight_valid)):
            add(np.asarray(raw[kind])[np.asarray(mask) > 0])      # cycle: off without free trial cadences
    ic = information_criteria(res)
    assert ic["n"] == n and ic["k"] == res.theta.size + groups
    assert ic["loglik"] == pytest.approx(ll, rel=1e-12)
    assert ic["aic"] == pytest.approx(-2 * ll + 2 * ic["k"]) and ic["bic"] == pytest.approx(-2 * ll + ic["k"] * np.log(n))


def test_law_form_option_reaches_the_settings_and_bad_names_are_refused():
    import argparse

    from gaitfit.commands.fit import load_settings
    from gaitfit.errors import InputError
    args = argparse.Namespace(config=None, normalization=None, harmonics=None, law_form="saturating")
    assert load_settings(args).law_form == "saturating"
    assert load_settings(argparse.Namespace(config=None, normalization=None, harmonics=None, law_form="auto")).law_form == "power"
    with pytest.raises(InputError, match=r"law_form = 'cubic'; expected one of \[.*'power'.*'saturating'"):
        load_settings(argparse.Namespace(config=None, normalization=None, harmonics=None, law_form="cubic"))
