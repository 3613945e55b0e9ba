"""Per-stride table and per-trial summary from gait events (pure numpy).

A stride starts at a foot strike and ends at the next strike of the same foot (so both
feet give strides). Per stride: cycle time T_c, stride length = belt speed x T_c,
support time t_s of the starting contact, flight time t_f from its toe-off to the
other foot's strike, step time, cadence = 120 / T_c steps per minute (two steps per
stride) and duty factor t_s / T_c. A stride is dropped (and counted) when a foot-marker
gap (either foot) falls within it or within GAP_MARGIN_S of its ends, an event is
missing, or the feet do not alternate.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.events._gait import GAP_MARGIN_S, GaitEvents
from gaitfit.model.strides import GaitStrides

SUMMARY_KEYS = ("cycle_time_s", "stride_length_m", "support_time_s", "flight_time_s",
                "step_time_s", "cadence_spm", "duty_factor")
ROW_KEYS = ("foot", "strike_s", "toe_off_s", "next_strike_s") + SUMMARY_KEYS


@dataclass(frozen=True)
class StrideTable:
    """rows: one dict per kept stride (keys ROW_KEYS); dropped: reason -> count."""

    rows: tuple[dict, ...]
    dropped: dict
    belt_speed_mps: float
    method: str

    def column(self, key: str) -> np.ndarray:
        return np.array([r[key] for r in self.rows], dtype=float)

    def summary(self) -> dict:
        """{key: {mean, sd, n}} for every SUMMARY_KEYS column (sd with n-1; NaN when n < 2)."""
        out = {}
        for key in SUMMARY_KEYS:
            x = self.column(key) if self.rows else np.zeros(0)
            n = int(x.size)
            out[key] = {"mean": float(np.mean(x)) if n else float("nan"),
                        "sd": float(np.std(x, ddof=1)) if n > 1 else float("nan"), "n": n}
        return out


def _row(ev: GaitEvents, durations: dict, i: int, j: int) -> dict:
    """Stride i's row; its durations are GaitStrides' (j = the same foot's next contact)."""
    t_c, t_s = durations["cycle"][i], durations["support"][i]
    return {"foot": str(ev.side[i]), "strike_s": float(ev.strike_s[i]), "toe_off_s": float(ev.toe_off_s[i]),
            "next_strike_s": float(ev.strike_s[j]), "cycle_time_s": float(t_c),
            "stride_length_m": float(ev.meta.get("running_speed_mps", ev.belt_speed_mps) * t_c), "support_time_s": float(t_s),
            "flight_time_s": float(durations["flight"][i]), "step_time_s": float(durations["step"][i]),
            "cadence_spm": float(120.0 / t_c), "duty_factor": float(t_s / t_c)}


def _touches_gap(ev: GaitEvents, t0: float, t1: float) -> bool:
    g = ev.gaps_s
    return bool(np.any((g[:, 0] <= t1 + GAP_MARGIN_S) & (g[:, 1] >= t0 - GAP_MARGIN_S))) if g.size else False


def _reason(ev: GaitEvents, i: int, k: int | None, j: int | None) -> str | None:
    """Why the stride starting at contact i cannot be used (k: other foot's next, j: same foot's next)."""
    if j is None or k is None:
        return "end of trial"
    if k != i + 1 or j != i + 2:
        return "feet do not alternate"
    if ev.gap[i] or ev.gap[k] or ev.gap[j] or _touches_gap(ev, ev.strike_s[i], ev.strike_s[j]):
        return "marker gap"
    if not np.all(np.isfinite((ev.strike_s[i], ev.toe_off_s[i], ev.strike_s[k], ev.strike_s[j]))):
        return "event not found"
    return None


def stride_table(events: GaitEvents) -> StrideTable:
    """One row per stride that starts at a contact and ends at the same foot's next strike."""
    side = np.asarray(events.side)
    g = GaitStrides(side, events.strike_s, events.toe_off_s, source=events.source)
    durations = {"cycle": g.cycle_s(), "support": g.support_s(), "flight": g.flight_s(), "step": g.step_s()}
    rows, dropped = [], {}
    for i in range(side.size):
        j = g.next_index(i, same=True)
        k = g.next_index(i, same=False)
        reason = _reason(events, i, k, j)
        if reason is None:
            rows.append(_row(events, durations, i, j))
        else:
            dropped[reason] = dropped.get(reason, 0) + 1
    return StrideTable(rows=tuple(rows), dropped=dropped, belt_speed_mps=events.belt_speed_mps,
                       method=events.method)


def stride_csv_text(table: StrideTable) -> str:
    """The stride rows as CSV text (header = ROW_KEYS; units are in the column names)."""
    lines = [",".join(ROW_KEYS)]
    for r in table.rows:
        lines.append(",".join(r[k] if k == "foot" else f"{r[k]:.6f}" for k in ROW_KEYS))
    return "\n".join(lines) + "\n"
