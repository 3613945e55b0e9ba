"""Marker events against true contacts, leave one trial out (docs/labdata.md, the events table):
the force trial (truth: vertical force, 20 N above the flight baseline) and planted-foot simulated
runners (gaitfit.sim.footsim: rearfoot, midfoot and forefoot strikes, 2-6 m/s, marker noise 1 and
2 mm, 150 Hz). Methods: the first version's fixed thresholds, the belt method (constants chosen
leave-one-trial-out: for each trial the strike fraction that does best on the other trials' strikes,
then the toe-off fraction that does best on their toe-offs), two tried toe-offs without a constant of
their own (gaitfit.evaluation.toe_pivot), Zeni 2008 and Alvim 2015
(gaitfit.evaluation.coordinate_events). bench/eval_events.py prints the table.
"""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from gaitfit.evaluation.coordinate_events import alvim_events, zeni_events
from gaitfit.evaluation.toe_pivot import forefoot_departure_events, toe_pivot_events
from gaitfit.events import GaitEvents, compare_events, force_events, marker_events
from gaitfit.model.markerset import markerset_from_dict
from gaitfit.sim.footsim import HEEL_MARKER, simulate_feet
from gaitfit.intake.markers import load_markers
from gaitfit.intake.markers import load_markerset
from gaitfit.io.rbds import load_rbds_forces

STRIKE_GRID = (0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.5)
TOE_GRID = (0.1, 0.15, 0.2, 0.25, 0.3, 0.4)    # m/s, the virtual toe's rise
RBDS = Path(__file__).resolve().parents[3] / "shared" / "data" / "rbds"   # beside the checkout


def _truth(sim) -> GaitEvents:
    sides, on, off = [], [], []
    for side, (a, b) in sim.truth.items():
        sides += [side] * len(a)
        on += list(a)
        off += list(b)
    o = np.argsort(on)
    return GaitEvents(side=np.array(sides)[o], strike_s=np.array(on)[o], toe_off_s=np.array(off)[o],
                      gap=np.zeros(len(on), bool), belt_speed_mps=sim.belt_speed_mps, method="truth")


def trials(quick: bool, push_off: str = "rocker", sole_n_per_mm: float = 0.0, *, rbds: Path = RBDS,
           duration_s: float = 8.0, strikes=("rearfoot", "midfoot", "forefoot"), speeds=None) -> list[dict]:
    """The force trial (where `rbds` has it) and the simulated runners, each with its true events."""
    out = []
    if (rbds / "RBDS0041runT252.txt").exists():
        tr = load_markers(rbds / "RBDS0041runT252.txt")
        ms = load_markerset("rbds")
        ref = force_events(tr, load_rbds_forces(rbds / "RBDS0041runT252forces.txt"), markerset=ms, belt_speed_mps=2.5)
        sacrum = 0.5 * (tr.marker("R.PSIS") + tr.marker("L.PSIS"))
        out.append(dict(name="RBDS0041 2.5 m/s (force)", tracks=tr, ms=ms, ref=ref, belt=2.5, sacrum=sacrum,
                        sole_m=_static_forefoot_height_m(ms, rbds)))
    speeds = speeds or (2.0, 3.0, 4.0, 5.0, 6.0)[::2 if quick else 1]
    push_offs = ("rocker", "toe-roll") if push_off == "mixed" else (push_off,)
    for k, (po, strike, v, noise) in enumerate(itertools.product(push_offs, strikes,
                                                                 speeds, (0.001, 0.002))):
        sim = simulate_feet(speed_mps=v, strike=strike, duration_s=duration_s, noise_m=noise, seed=k % 30,
                            push_off=po, sole_stiffness_n_per_m=1e3 * sole_n_per_mm or None)
        out.append(dict(name=f"sim {po} {strike} {v:g} m/s {1e3 * noise:g} mm", tracks=sim.tracks,
                        ms=markerset_from_dict(sim.markerset_dict), ref=_truth(sim), belt=v,
                        sacrum=sim.tracks.marker("pelvis"), sole_m=float(HEEL_MARKER[1])))
    return out


def _static_forefoot_height_m(ms, rbds: Path = RBDS) -> float:
    """The forefoot markers' height above the floor in the static trial (both feet): the
    marker-to-sole distance of the toe-pivot method."""
    st = load_markers(rbds / "RBDS0041static.txt")
    return float(np.nanmedian([st.marker(n)[:, 1] for side in ("R", "L") for n in ms.foot_markers(side)[1]]))


def _diffs(test: GaitEvents, ref: GaitEvents) -> dict:
    c = compare_events(test, ref)
    return {"on": c["strike_diff_s"], "off": c["toe_off_diff_s"], "support_ms": c["support_time"]["diff_mean_ms"]}


def _score(ds: list[dict], key: str) -> float:
    """Mean over trials of the RMS error of one event (unmatched or missing events count as 60 ms)."""
    return float(np.mean([np.sqrt(np.mean(np.nan_to_num(d[key], nan=0.06) ** 2)) for d in ds]))


def _choose(belt: dict, i: int) -> tuple[float, float]:
    """The strike fraction that does best on strikes, then the toe-off fraction best on toe-offs,
    on every trial but i."""
    others = lambda key: [d for j, d in enumerate(belt[key]) if j != i]  # noqa: E731
    a = min(STRIKE_GRID, key=lambda a: _score(others((a, TOE_GRID[0])), "on"))
    b = min(TOE_GRID, key=lambda b: _score(others((a, b)), "off"))
    return a, b


def _landed_belt(t: dict, a: float, b: float) -> GaitEvents:
    """The belt method as it landed first: belt strikes, toe-offs from the central-difference toe
    velocity. The thresholds path finds the same contacts and gives those toe-offs; each contact
    takes the one of the same foot whose strike is within 60 ms of its own (or, without a strike,
    whose toe-off is within 40 ms)."""
    kw = {"markerset": t["ms"], "belt_speed_mps": t["belt"]}
    new, old = marker_events(t["tracks"], constants=(a, b), **kw), marker_events(t["tracks"], method="thresholds",
                                                                                 constants=(a, b), **kw)
    toe = np.full(new.n_contacts, np.nan)
    for i, (side, on, off) in enumerate(zip(new.side, new.strike_s, new.toe_off_s)):
        key, ref, tol = (old.strike_s, on, 0.06) if np.isfinite(on) else (old.toe_off_s, off, 0.04)
        near = np.flatnonzero((old.side == side) & (np.abs(key - ref) < tol))
        if near.size:
            toe[i] = old.toe_off_s[near[np.argmin(np.abs(key[near] - ref))]]
    return GaitEvents(side=new.side, strike_s=new.strike_s, toe_off_s=toe, gap=new.gap,
                      belt_speed_mps=new.belt_speed_mps, method="markers")


def _loto(ts: list[dict], events) -> tuple[list[dict], list]:
    grid = {(a, b): [_diffs(events(t, a, b), t["ref"]) for t in ts] for a in STRIKE_GRID for b in TOE_GRID}
    chosen = [_choose(grid, i) for i in range(len(ts))]
    return [grid[c][i] for i, c in enumerate(chosen)], chosen


def evaluate(ts: list[dict]) -> dict:
    loto, chosen = _loto(ts, lambda t, a, b: marker_events(t["tracks"], markerset=t["ms"], belt_speed_mps=t["belt"],
                                                           constants=(a, b)))
    res = {"belt (leave-one-trial-out)": loto, "chosen": chosen}
    res["belt as landed (leave-one-trial-out)"], res["chosen as landed"] = _loto(ts, _landed_belt)
    res["thresholds (present)"] = [_diffs(marker_events(t["tracks"], markerset=t["ms"], belt_speed_mps=t["belt"],
                                                        method="thresholds"), t["ref"]) for t in ts]
    res["toe pivot (tried)"] = [_diffs(toe_pivot_events(t["tracks"], markerset=t["ms"], belt_speed_mps=t["belt"],
                                                        sole_m=t["sole_m"]), t["ref"]) for t in ts]
    res["forefoot leaves the belt speed (tried)"] = [
        _diffs(forefoot_departure_events(t["tracks"], markerset=t["ms"], belt_speed_mps=t["belt"]), t["ref"]) for t in ts]
    res["Zeni 2008"] = [_diffs(zeni_events(t["tracks"], t["ms"], sacrum=t["sacrum"], belt_speed_mps=t["belt"]),
                               t["ref"]) for t in ts]
    res["Alvim 2015 (our reading)"] = [_diffs(alvim_events(t["tracks"], t["ms"], belt_speed_mps=t["belt"]),
                                              t["ref"]) for t in ts]
    return res


def summary(ds: list[dict]) -> dict:
    on = np.concatenate([d["on"] for d in ds])
    off = np.concatenate([d["off"] for d in ds])
    ok = np.isfinite(on) & np.isfinite(off)
    both10 = np.mean(np.where(ok, (np.abs(on) <= 0.010) & (np.abs(off) <= 0.010), False))
    sup = np.array([d["support_ms"] for d in ds])
    row = {"contacts": int(on.size), "unmatched": int((~ok).sum()), "both_within_10ms": float(both10),
           "worst_trial_support_ms": float(np.nanmax(np.abs(sup)))}
    for key, d in (("strike", on), ("toe_off", off)):
        d = d[np.isfinite(d)] * 1e3
        if not d.size:                       # a trial where a method found none of this event
            row[key] = {"bias_ms": np.nan, "sd_ms": np.nan, "p95_ms": np.nan}
            continue
        row[key] = {"bias_ms": float(d.mean()), "sd_ms": float(d.std()), "p95_ms": float(np.percentile(np.abs(d), 95))}
    return row


