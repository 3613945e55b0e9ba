"""Foot sliding on a simulated runner with known truth (not a test).

A planted simulated runner (gaitfit.sim.simulate, plant_feet: its stance feet stay on the belt by
construction) runs 8 s at 2.5, 3.5 and 4.5 m/s with 2 mm of marker noise. It is fitted with
configs/fit.toml's settings (no drift or cadence terms: its cadence is constant) three ways: no
stance term, the term with the slope geared by speed, the term geared by eq 1's stride length
(the config). Each profile is replayed from constant-speed pulses at the fitted speeds and
between them (bench/bench_sliding.py's measure). Run from the repo root:

    .venv/bin/python bench/eval_sliding_sim.py [SEED]
"""
import dataclasses
import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
warnings.filterwarnings("ignore")
import bench_sliding as bs  # noqa: E402
from eval_rbds import settings  # noqa: E402
from gaitfit.fit import Trial, fit  # noqa: E402
from gaitfit.fit import result_to_profile  # noqa: E402
from gaitfit.sim.simulate import SpeedSchedule, sample_runner, simulate_run  # noqa: E402
SPEEDS_MPS = (2.5, 3.5, 4.5)                 # fitted
REPLAY_SPEEDS_MPS = (2.5, 3.0, 3.5, 4.0, 4.5)   # replayed: the fitted ones and between them
FITS = (("no term", dict(stance_sd_mps=0.0)), ("speed gear", dict(speed_slope_gearing="speed")), ("stride gear", {}))


def trials_of(seed: int) -> list:
    runner = sample_runner(seed, planted=True)
    out = []
    for k, v in enumerate(SPEEDS_MPS):
        sim = simulate_run(runner, SpeedSchedule.constant(v), duration_s=8.0, seed=10 * seed + k,
                           marker_noise_m=0.002, plant_feet=True)
        out.append(Trial(sim.markers.sagittal(), sim.events, belt_speed_mps=v, name=f"sim{v}"))
    return out


def main():
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 2
    trials = trials_of(seed)
    for label, kw in FITS:
        s = dataclasses.replace(settings(), drift_per_s=0.0, trial_cadence_sd=0.0, **kw)
        res = fit(trials, s)
        prof = result_to_profile(res)
        sl = bs.sliding(prof, "lt", REPLAY_SPEEDS_MPS)
        print(f"seed {seed} {label:12s}: {res.status}, RMSE {1000 * prof.fit['marker_rmse_all_m']:.2f} mm; slide mean (max) at "
              + " / ".join(f"{v}: {100 * r['contact']['mean_m']:.2f} ({100 * r['contact']['max_m']:.2f})" for v, r in sl.items()),
              flush=True)


if __name__ == "__main__":
    main()
