"""gaitfit.evaluation.sole_events on small data: the simulated rows (one speed, one seed, 3 s) that
bench/eval_sole_events.py prints beside the lab trials."""
from __future__ import annotations

from gaitfit.evaluation.sole_events import sim_rows


def test_simulated_rows_name_each_runner():
    rows = list(sim_rows(7400, strikes=("midfoot",), speeds_mps=(3.0,), seeds=(0,), duration_s=3.0))
    assert [n for n, _ in rows] == ["sim rigid rocker midfoot 3.0 s7400", "sim soft toe-roll midfoot 3.0 s7400"]
    for _, c in rows:
        assert c["n_reference"] >= 5 and set(c["feet"]) == {"R", "L"}
