"""A Vicon Plug-in Gait lab's TRC files (z up, names only) through `gaitfit events --forces none`:
the marker set from the names, the axes detected on the running trial and applied to its static
trial (a standing trial shows no motion to detect them from), the same events as the library on
the same feet in gaitfit's frame."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np

from gaitfit.cli import main
from gaitfit.events import sole_events
from gaitfit.sim.footsim import simulate_feet
from gaitfit.io.trc import save_trc
from gaitfit.model.markerset import markerset_from_dict

NAMES = {"R.heel": "RHEE", "R.toe": "RTOE", "L.heel": "LHEE", "L.toe": "LTOE", "pelvis": "SACR"}


def _to_vicon(tr):
    """gaitfit (x fwd, y up, z right) -> a z-up lab with the walkway along -y: (X, Y, Z) = (z, -x, y)."""
    p = tr.positions_m
    lab = np.stack([p[..., 2], -p[..., 0], p[..., 1]], axis=-1)
    return replace(tr, positions_m=lab, names=tuple(NAMES[n] for n in tr.names))


def test_plugin_gait_trc_pair_no_marker_flags(tmp_path, capsys):
    sim = simulate_feet(speed_mps=3.0, strike="rearfoot", duration_s=4.0, noise_m=0.0005, seed=7400)
    save_trc(tmp_path / "run1.trc", _to_vicon(sim.tracks), units="mm")
    save_trc(tmp_path / "static_run1.trc", _to_vicon(sim.static), units="mm")
    capsys.readouterr()
    assert main(["events", str(tmp_path / "run1.trc"), "--forces", "none", "--belt-speed", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["markerset"] == "plugin_gait" and out["marker_method"] == "sole"
    assert any("static_run1.trc" in n for n in out["notes"])
    assert any("axes detected: forward -y, up +z" in n for n in out["notes"])
    ref = sole_events(sim.tracks, markerset=markerset_from_dict(sim.markerset_dict), ground_speed_mps=3.0,
                      static=sim.static)
    got = np.array([c["strike_s"] for c in out["contacts"]], dtype=float)
    np.testing.assert_allclose(got, ref.strike_s, atol=2e-4)      # the same feet, through a TRC in mm
