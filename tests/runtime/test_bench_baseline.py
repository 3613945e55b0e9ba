"""bench/bench_runtime.py's JAX baseline is timed against the runtime, so it must compute the same
pose: with the default profile's speed slope, at the reference speed and at other speeds."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parents[2] / "bench" / "bench_runtime.py"


def _bench():
    spec = importlib.util.spec_from_file_location("bench_runtime", BENCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_jax_baseline_poses_agree_with_the_runtime_at_every_speed():
    from gaitfit.model.profile import paper_default_profile
    from gaitfit.runtime.model import RuntimeModel
    profile = paper_default_profile()
    assert profile.speed_slope is not None          # else the speeds below test nothing
    model = RuntimeModel.from_profile(profile)
    base = _bench().JaxPoseModel(profile, model)
    for phase in (0.0, 0.3, 0.77):
        for speed in (None, 2.5, 3.4, 4.5):
            np.testing.assert_allclose(base.angles_rad(phase, speed), model.angles_rad(phase, speed), atol=1e-9)
            np.testing.assert_allclose(base.root_xy_m(phase, speed), model.root_xy_m(phase, speed), atol=1e-9)
    assert not np.allclose(model.angles_rad(0.3, 2.5), model.angles_rad(0.3, 4.5))
