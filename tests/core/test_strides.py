"""GaitStrides: durations by hand, the older per-module readings kept, and bad input refused."""
import numpy as np
import pytest

from gaitfit.errors import InputError
from gaitfit.model.strides import GaitStrides

# R on 0.00-0.25, L on 0.36-0.60, R on 0.72-0.98, L on 1.08-1.31, R on 1.44 (toe-off not found)
EVENTS = {"R": {"strike_s": [0.0, 0.72, 1.44], "toe_off_s": [0.25, 0.98, np.nan]},
          "L": {"strike_s": [0.36, 1.08], "toe_off_s": [0.60, 1.31]}}


def test_durations_by_hand():
    g = GaitStrides.from_events(EVENTS)
    assert g.side.tolist() == ["R", "L", "R", "L", "R"]
    np.testing.assert_allclose(g.support_s(), [0.25, 0.24, 0.26, 0.23, np.nan])
    np.testing.assert_allclose(g.cycle_s(), [0.72, 0.72, 0.72, np.nan, np.nan])
    np.testing.assert_allclose(g.step_s(), [0.36, 0.36, 0.36, 0.36, np.nan])
    np.testing.assert_allclose(g.flight_s(), [0.11, 0.12, 0.10, 0.13, np.nan])
    assert g.next_index(0, same=True) == 2 and g.next_index(0, same=False) == 1 and g.next_index(4, same=True) is None


def test_fit_readings_match_an_independent_loop():
    """The fit's supports / flights / strides (now on GaitStrides) against loops written here."""
    from gaitfit.fit import flights, strides, supports
    rows = sorted((s, a, b) for s, e in EVENTS.items() for a, b in zip(e["strike_s"], e["toe_off_s"]))
    rows.sort(key=lambda r: r[1])
    sup = [(a + b) / 2 for _, a, b in rows if np.isfinite(b - a)], [b - a for _, a, b in rows if np.isfinite(b - a)]
    fl = [((r1[1] + r0[2]) / 2, r1[1] - r0[2]) for r0, r1 in zip(rows, rows[1:]) if r0[0] != r1[0] and np.isfinite(r0[2])]
    np.testing.assert_allclose(supports(EVENTS), sup)
    np.testing.assert_allclose(flights(EVENTS), np.asarray(fl).T)
    mids, cyc = strides(EVENTS)
    np.testing.assert_allclose(cyc, [0.72, 0.72, 0.72])
    np.testing.assert_allclose(mids, [0.36, 1.08, 0.72])   # right strides first, then left


def test_unpaired_times_pair_each_strike_with_its_toe_off():
    g = GaitStrides.from_times({"R": [0.72, 0.0], "L": [0.36]}, {"R": [0.25, 0.98, 0.5], "L": []})
    np.testing.assert_allclose(g.strike_s, [0.0, 0.36, 0.72])
    np.testing.assert_allclose(g.toe_off_s, [0.25, np.nan, 0.98])   # the first toe-off after each strike


@pytest.mark.parametrize("side, on, off, message", [
    (["R", "L", "R"], [0.0, 0.72, 0.36], [0.25, 0.98, 0.60], "contact 2 (R) at 0.3600 s comes before contact 1"),
    (["R", "L"], [0.0, 0.36], [0.25, 0.30], "contact 1 (L): toe-off 0.3000 s is not after its strike 0.3600 s"),
    (["R", "L"], [0.0, -np.inf], [0.25, 0.6], "contact 1 (L): strike_s = -inf"),
    (["R", "L"], [0.0, 0.36], [0.25, np.inf], "contact 1 (L): toe_off_s = inf"),
    (["R", "X"], [0.0, 0.36], [0.25, 0.60], "contact 1: side 'X'"),
    (["R", "R"], [0.0, 0.2], [0.25, 0.45], "foot R's contact 0 ends at 0.2500 s, after that foot's next contact"),
    (["R", "L"], [0.0, 0.36], [0.25], "must be 1-D of one length"),
])
def test_bad_contacts_are_refused_with_the_contact_named(side, on, off, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        GaitStrides(side, on, off, source="trial.csv")


def test_not_found_events_stay_nan_and_contacts_without_either_are_kept_in_place():
    g = GaitStrides(["R", "L", "R"], [0.0, np.nan, 0.72], [0.25, np.nan, 0.98])
    np.testing.assert_allclose(g.cycle_s(), [0.72, np.nan, np.nan])
    assert np.isnan(g.flight_s()[0]) and np.isnan(g.support_s()[1])
    assert GaitStrides.from_events({"R": {"strike_s": [0.0, np.nan], "toe_off_s": [0.25, np.nan]}}).n_contacts == 1


def test_unequal_event_lists_are_refused():
    with pytest.raises(InputError, match="foot R has 2 strikes but 1 toe-offs"):
        GaitStrides.from_events({"R": {"strike_s": [0.0, 0.7], "toe_off_s": [0.25]}})
