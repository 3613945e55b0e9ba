"""Files of a simulated run (`gaitfit simulate --out DIR`).

    DIR/pulses.csv      pulse log (gaitfit.io.pulselog format)
    DIR/markers3d.csv   model points in 3D (gaitfit.io.markers_csv format)
    DIR/markers2d.csv   the same projected on the sagittal plane (x, y)
    DIR/events.csv      true gait events: foot,event,t_s (event = strike | toe_off)
    DIR/truth.json      the true parameters (laws, body, skeleton, profile, schedule, settings)

truth.json's "laws" holds every coefficient by name (a, b, c1, ...: gaitfit.model.laws.coefficient_name),
the normalisation and "forms" (role -> form name); files written before forms were stored
are the paper's forms (`laws_from_truth` reads both).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gaitfit import __version__
from gaitfit.model.angles import PROFILE_JOINTS
from gaitfit.errors import InputError, where
from gaitfit.io.text import read_text
from gaitfit.atomic import write_atomic
from gaitfit.io.markers_csv import save_markers_csv
from gaitfit.io.pulselog import save_pulse_log
from gaitfit.model.laws import LAW_FORMS, GaitLaws, gait_timing
from gaitfit.model.skeleton import SEGMENTS

EVENT_KINDS = ("strike", "toe_off")


def timing_dict(laws, speed_mps, body) -> dict:
    t = gait_timing(laws, speed_mps, body)
    return {"speed_mps": float(speed_mps), "stride_length_m": float(t.stride_length_m),
            "cycle_time_s": float(t.cycle_time_s), "support_time_s": float(t.support_time_s),
            "flight_time_s": float(t.flight_time_s), "cadence_spm": float(t.cadence_spm),
            "duty_factor": float(t.duty_factor), "closure_error_s": float(t.closure_error_s)}


def laws_truth(laws: GaitLaws) -> dict:
    """The laws as truth files hold them: coefficients by name, normalisation, forms by name."""
    return {**{k: float(v) for k, v in laws.coefficients().items()}, "normalization": laws.normalization,
            "forms": laws.form_names()}


def laws_from_truth(d: dict) -> GaitLaws:
    """GaitLaws from a truth file's "laws" (laws_truth; without "forms": the paper's forms)."""
    forms = {r: LAW_FORMS[n] for r, n in d.get("forms", {}).items()}
    return GaitLaws.from_coefficients(d, forms=forms, normalization=d["normalization"])


def truth_dict(sim) -> dict:
    r = sim.runner
    sk = r.skeleton
    return {
        "gaitfit_version": __version__,
        "laws": laws_truth(r.laws),
        "body": {"leg_length_m": float(sk.leg_length_m), "height_m": float(sk.height_m)},
        "skeleton": {"lengths_m": dict(zip(SEGMENTS, map(float, sk.lengths_m))),
                     "hip_half_width_m": float(sk.hip_half_width_m),
                     "shoulder_half_width_m": float(sk.shoulder_half_width_m),
                     "heel_back_m": float(sk.heel_back_m), "heel_down_m": float(sk.heel_down_m)},
        "profile": {"angle_coef_deg": dict(zip(PROFILE_JOINTS, np.rad2deg(np.asarray(r.profile.angle_coef_rad)).tolist())),
                    "root_coef_m": np.asarray(r.profile.root_coef_m).tolist()},
        "schedule": {"times_s": list(sim.schedule.times_s), "speeds_mps": list(sim.schedule.speeds_mps),
                     "ramp": sim.schedule.ramp},
        "settings": sim.settings,
        "timing": [timing_dict(r.laws, v, r.body) for v in sorted(set(sim.schedule.speeds_mps))],
    }


def _events_csv(events: dict) -> str:
    rows = [(t, foot, kind) for foot, ev in events.items() for kind in EVENT_KINDS for t in ev[f"{kind}_s"]]
    return "foot,event,t_s\n" + "".join(f"{foot},{kind},{t:.9f}\n" for t, foot, kind in sorted(rows))


def save_simulation(out_dir, sim) -> Path:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    save_pulse_log(out / "pulses.csv", sim.pulses)
    save_markers_csv(out / "markers3d.csv", sim.markers)
    save_markers_csv(out / "markers2d.csv", sim.markers.sagittal())
    write_atomic(out / "events.csv", _events_csv(sim.events))
    write_atomic(out / "truth.json", json.dumps(truth_dict(sim), indent=2) + "\n")
    return out


def load_events_csv(path) -> dict:
    """{foot: {"strike_s": array, "toe_off_s": array}} from an events.csv."""
    path = Path(path)
    lines = read_text(path).splitlines()
    if not lines or lines[0] != "foot,event,t_s":
        raise InputError(f"{where(path, 1)}: expected header 'foot,event,t_s', found {lines[:1]}")
    out = {f: {f"{k}_s": [] for k in EVENT_KINDS} for f in ("R", "L")}
    for lineno, line in enumerate(lines[1:], start=2):
        parts = line.split(",")
        if len(parts) != 3 or parts[0] not in out or parts[1] not in EVENT_KINDS:
            raise InputError(f"{where(path, lineno)}: expected 'R|L,strike|toe_off,<seconds>', found {line!r}")
        try:
            out[parts[0]][f"{parts[1]}_s"].append(float(parts[2]))
        except ValueError:
            raise InputError(f"{where(path, lineno)}: expected a time in seconds, found {parts[2]!r}") from None
    return {f: {k: np.asarray(v) for k, v in ev.items()} for f, ev in out.items()}


def load_truth(path) -> dict:
    return json.loads(read_text(path))
