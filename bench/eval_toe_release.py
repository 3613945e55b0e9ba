"""What the foot markers show around toe-off: the shared force trial against the simulated push-offs.

What it measures and how: gaitfit.evaluation.toe_release (the library code this script prints).

    .venv/bin/python bench/eval_toe_release.py          # about 10 s

"""
from __future__ import annotations

from pathlib import Path


from gaitfit.evaluation.toe_release import LAGS_MS, force_trial, lag_rows, rear_foot_angle_deg, simulated
from gaitfit.sim.footsim import HEEL_MARKER, PUSH_OFFS, TOE_EXTENSION

ROOT = Path(__file__).resolve().parents[1]
RBDS = ROOT.parent / "shared" / "data" / "rbds"


def report(name, tracks, ms, contacts, *, v, sole_m, toe_ext) -> None:
    for side, rows in lag_rows(tracks, ms, contacts, v=v, sole_m=sole_m, toe_ext=toe_ext).items():
        for key, vals in rows.items():
            print(f"{name:<22} {side} {key:<22} " + " ".join(f"{x:+6.2f}" if "m/s" in key else f"{x:+6.1f}" for x in vals))


def main() -> None:
    print(f"{'':<24} {'lag from toe-off, ms':<22} " + " ".join(f"{lag:+6d}" for lag in LAGS_MS))
    if (RBDS / "RBDS0041runT252.txt").exists():
        tr, st, ms, ref, sole = force_trial(RBDS)
        report("force trial 2.5 m/s", tr, ms, {s: ref.of_side(s) for s in ("R", "L")}, v=2.5, sole_m=sole,
               toe_ext=ms.toe_extension)
        angles = rear_foot_angle_deg(tr, st, ms, ref)
        print(f"force trial: forefoot markers {100 * sole:.1f} cm above the floor (static); rear foot at force toe-off "
              + ", ".join(f"{s} {a:.0f} deg" for s, a in angles.items()))
    for push_off in PUSH_OFFS:
        tracks, ms, contacts = simulated(push_off)
        report(f"sim {push_off} 3 m/s", tracks, ms, contacts, v=3.0, sole_m=float(HEEL_MARKER[1]), toe_ext=TOE_EXTENSION)


if __name__ == "__main__":
    main()
