"""The angle convention: Table 1 mapping by hand, round trips, and range excess."""
import pytest
from hypothesis import given, strategies as st

from gaitfit.model.angles import PAPER_MAPPING, from_paper_deg, range_excess_deg, table1_range_deg, to_paper_deg


def test_table1_running_ranges_in_gaitfit_convention():
    # By hand from the mapping in gaitfit.model.angles: paper hip 315..180 -> flexion 135..0, etc.
    assert table1_range_deg("hip") == (0.0, 135.0)
    assert table1_range_deg("knee") == (30.0, 135.0)
    assert table1_range_deg("ankle") == (0.0, 45.0)
    assert table1_range_deg("shoulder") == (-45.0, 45.0)
    assert table1_range_deg("elbow") == (90.0, 135.0)
    assert table1_range_deg("r_knee", running=False) == (0.0, 165.0)


def test_straight_joints_map_to_paper_neutral():
    assert to_paper_deg("knee", 0.0) == 180.0     # straight knee
    assert to_paper_deg("hip", 0.0) == 180.0      # thigh along the trunk line
    assert to_paper_deg("ankle", 0.0) == 270.0    # foot at right angles to the shank
    assert to_paper_deg("elbow", 90.0) == 270.0


@given(st.sampled_from(sorted(PAPER_MAPPING)), st.floats(-180, 180))
def test_round_trip(joint, angle):
    assert from_paper_deg(joint, to_paper_deg(joint, angle)) == pytest.approx(angle, abs=1e-9)


def test_range_excess_says_by_how_much():
    assert range_excess_deg("ankle", -20.0, 30.0) == (20.0, 0.0)
    assert range_excess_deg("knee", 35.0, 140.0) == (0.0, 5.0)


def test_unknown_joint_named_in_error():
    with pytest.raises(ValueError, match="'wrist'"):
        to_paper_deg("wrist", 0.0)
