"""The contact point on a real runner's own markers (the 10 s sample at 2.5 m/s, contacts from
its treadmill forces): the heel's contact point barely moves while the heel marker swings and the
sole midpoint moves by most of the foot's length; and the NumPy and JAX heel carries agree."""
import jax.numpy as jnp
import numpy as np
import pytest

from gaitfit.model.contact import carry_heel, contact_point_slide_m, contact_points_m, heel_down, heel_sole_offset


@pytest.fixture(scope="module")
def contacts_2p5(data_dir):
    from gaitfit.fit import trial_data
    from gaitfit.fit.internal import contacts
    from gaitfit.intake.markers import load_markers
    from gaitfit.intake.trials import load_trial
    d0 = data_dir / "rbds_sample"
    trial, _ = load_trial(f"{d0 / 'RBDS0041runT252.txt'},forces={d0 / 'RBDS0041runT252forces.txt'}",
                       static=load_markers(d0 / "RBDS0041static.txt"))
    d = trial_data(trial, fit_rate_hz=trial.tracks.rate_hz, pulse_speed_window_s=0.2)
    t, s = np.asarray(d.t_s), np.asarray(d.s_m)
    obs = np.where(np.asarray(d.valid)[..., None] > 0, np.asarray(d.obs_m), np.nan)
    out = []
    for side, on, off in contacts(trial.events):
        k = np.flatnonzero((t >= on) & (t <= off))
        if k.size > 10:
            out.append(tuple(obs[k, d.points.index(f"{side}.{p}")] for p in ("heel", "toe")) + (s[k],))
    assert len(out) >= 20
    return out


def test_the_heel_contact_point_stays_put_on_the_belt_while_the_heel_marker_swings(contacts_2p5):
    point, marker = [], []
    for heel, toe, belt in contacts_2p5:
        low = heel_down(heel, toe)
        hc, _ = contact_points_m(heel, toe)
        if low.sum() > 2:
            point.append(np.ptp(hc[low, 0] + belt[low]))
            marker.append(np.ptp(heel[low, 0] + belt[low]))
    assert len(point) >= 20
    assert np.median(point) < 0.5 * np.median(marker), (np.median(point), np.median(marker))   # 0.25 vs 1.1 cm


def test_the_contact_point_slides_less_than_the_midpoint_moves(contacts_2p5):
    contact = [contact_point_slide_m(h, t, b) for h, t, b in contacts_2p5]
    mid = [np.ptp(0.5 * (h[:, 0] + t[:, 0]) + b) for h, t, b in contacts_2p5]
    assert np.mean(mid) > 0.05 and np.mean(contact) < 0.5 * np.mean(mid), (np.mean(contact), np.mean(mid))   # 2.6 vs 7.2 cm
    # the sole sits 3.1-3.4 cm under the heel marker in the foot's lowest frame
    off = np.array([heel_sole_offset(h, t) for h, t, _ in contacts_2p5])
    assert np.all((off[:, 1] < -0.02) & (off[:, 1] > -0.06)), off


def test_the_jax_heel_carry_is_the_numpy_one():
    rng = np.random.default_rng(0)
    heel, toe, off = rng.normal(size=(50, 2)), rng.normal(size=(50, 2)), rng.normal(size=2)
    np.testing.assert_allclose(np.asarray(carry_heel(jnp.asarray(heel), jnp.asarray(toe), jnp.asarray(off), xp=jnp)),
                               carry_heel(heel, toe, off), atol=1e-12)
