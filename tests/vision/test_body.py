"""Occlusion geometry: segment distance against brute force; capsules hide what lies behind them."""
import numpy as np
from hypothesis import given, settings, strategies as st

from gaitfit.vision.body import Capsules, hidden_mask, segment_distance

coord = st.floats(-2, 2, allow_nan=False)
point = st.tuples(coord, coord, coord).map(np.array)


@settings(max_examples=60, deadline=None)
@given(point, point, point, point)
def test_segment_distance_matches_dense_sampling(p0, p1, q0, q1):
    s = np.linspace(0, 1, 401)
    a = p0 + s[:, None] * (p1 - p0)
    b = q0 + s[:, None] * (q1 - q0)
    brute = np.min(np.linalg.norm(a[:, None] - b[None], axis=2))
    got = float(segment_distance(p0, p1, q0, q1))
    step = (np.linalg.norm(p1 - p0) + np.linalg.norm(q1 - q0)) / 400
    assert got <= brute + 1e-9
    assert got >= brute - step - 1e-9


def test_capsule_hides_marker_behind_it_only():
    cam = np.array([0.0, 1.0, 4.0])
    caps = Capsules(a_m=np.array([[[0.0, 0.5, 0.0]]]), b_m=np.array([[[0.0, 1.5, 0.0]]]),
                    radius_m=np.array([0.06]), names=("limb",))
    markers = np.array([[[0.0, 1.0, -0.10],      # behind the limb: hidden
                         [0.0, 1.0, 0.08],       # on the camera side of the limb: seen
                         [0.3, 1.0, -0.10],      # behind, but beside the limb: seen
                         [np.nan, np.nan, np.nan]]])   # missing: hidden
    assert hidden_mask(markers, cam, caps, 0.007).tolist() == [[True, False, False, True]]
