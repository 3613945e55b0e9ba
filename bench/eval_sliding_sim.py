"""Foot sliding on a simulated runner with known truth (not a test).

A planted simulated runner (gaitfit.sim.simulate, plant_feet: its stance feet stay on the belt by
construction) runs 8 s at 2.5, 3.5 and 4.5 m/s with 2 mm of marker noise. It is fitted with
configs/fit.toml's settings (no drift or cadence terms: its cadence is constant) three ways: no
stance term, the term with the slope geared by speed, the term geared by eq 1's stride length
(the config). Each profile is replayed from constant-speed pulses at the fitted speeds and
between them (bench/bench_sliding.py's measure). Run from the repo root:

    .venv/bin/python bench/eval_sliding_sim.py [SEED]
"""
import sys
import warnings

from gaitfit.evaluation.sliding import PLANTED_FITS as FITS
from gaitfit.evaluation.sliding import REPLAY_SPEEDS_MPS, planted_settings, planted_trials, sliding
from gaitfit.fit import fit, result_to_profile

warnings.filterwarnings("ignore")


def main():
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    trials = planted_trials(seed)
    for label, kw in FITS:
        s = planted_settings(kw)
        res = fit(trials, s)
        prof = result_to_profile(res)
        sl = sliding(prof, "lt", REPLAY_SPEEDS_MPS)
        print(f"seed {seed} {label:12s}: {res.status}, RMSE {1000 * prof.fit['marker_rmse_all_m']:.2f} mm; slide mean (max) at "
              + " / ".join(f"{v}: {100 * r['contact']['mean_m']:.2f} ({100 * r['contact']['max_m']:.2f})" for v, r in sl.items()),
              flush=True)


if __name__ == "__main__":
    main()
