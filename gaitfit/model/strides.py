"""GaitStrides: the foot contacts of one trial, validated once, and every duration read off them.

Contact i is foot side[i] ("R" or "L") on the belt from strike_s[i] to toe_off_s[i], contacts
in time order. An event that was not found is NaN (the event detectors give that at a marker
gap or where a trial cuts a contact); the other event of that contact still counts. From the
contacts, in this one place:

    support_s[i]  toe_off_s[i] - strike_s[i]                       (the contact's duration)
    cycle_s[i]    the same foot's next found strike - strike_s[i]   (stride / cycle time)
    step_s[i]     the next contact's strike - strike_s[i], when it is the other foot's
    flight_s[i]   the next contact's strike - toe_off_s[i], when it is the other foot's

NaN where an event is missing or there is no such next contact. Validation refuses, naming the
contact: a side other than R/L, arrays of different lengths, a time that is infinite, contacts
out of time order, a toe-off at or before its strike, and a contact of one foot that lasts past
that foot's next strike. NaN is not refused: it is how the detectors say "not found", and they
report contacts with neither event too (kept in place, so that a stride table's rows keep the
detector's contact numbers; from_events drops them, having no time to sort them by).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gaitfit.errors import InputError

SIDES = ("R", "L")


@dataclass(frozen=True)
class GaitStrides:
    side: np.ndarray          # [contact] "R" / "L"
    strike_s: np.ndarray      # [contact] s, NaN where not found
    toe_off_s: np.ndarray     # [contact] s, NaN where not found
    source: str = ""

    def __post_init__(self):
        for name in ("side", "strike_s", "toe_off_s"):
            object.__setattr__(self, name, np.asarray(getattr(self, name), dtype=str if name == "side" else float))
        _validate(self)

    @classmethod
    def from_events(cls, events: dict, source: str = "") -> "GaitStrides":
        """From {"R"/"L": {"strike_s": [...], "toe_off_s": [...]}} (pairs by index, each foot's
        lists of one length); contacts sorted into time order, contacts with neither event dropped."""
        rows = []
        for side in SIDES:
            e = events.get(side, {})
            on, off = (np.asarray(e.get(k, []), dtype=float).ravel() for k in ("strike_s", "toe_off_s"))
            if on.size != off.size:
                raise InputError(f"{source or 'events'}: foot {side} has {on.size} strikes but {off.size} toe-offs; "
                                 f"expected one toe-off per strike (NaN where one was not found)")
            rows += [(side, a, b) for a, b in zip(on, off) if np.isfinite(a) or np.isfinite(b)]
        rows.sort(key=lambda r: r[1] if np.isfinite(r[1]) else r[2])
        return cls(*_columns(rows), source=source)

    @classmethod
    def from_times(cls, strikes: dict, toe_offs: dict, source: str = "") -> "GaitStrides":
        """From unpaired event times per foot ({"R"/"L": [s, ...]}): each strike takes the first toe-off
        of its foot after it and before that foot's next strike (NaN if none); lone toe-offs are dropped."""
        rows = []
        for side in SIDES:
            on = np.sort(np.asarray(strikes.get(side, []), dtype=float))
            off = np.sort(np.asarray(toe_offs.get(side, []), dtype=float))
            for a, b in zip(on, np.append(on[1:], np.inf)):
                after = off[(off > a) & (off < b)]
                rows.append((side, a, after[0] if after.size else np.nan))
        rows.sort(key=lambda r: r[1])
        return cls(*_columns(rows), source=source)

    @property
    def n_contacts(self) -> int:
        return int(self.side.size)

    def of_side(self, side: str) -> np.ndarray:
        """[contact] True where the contact is foot `side`'s."""
        return self.side == side

    def strikes(self, side: str) -> np.ndarray:
        """Foot `side`'s found strikes, in time order."""
        s = self.strike_s[self.of_side(side)]
        return s[np.isfinite(s)]

    def support_s(self) -> np.ndarray:
        return self.toe_off_s - self.strike_s

    def cycle_s(self) -> np.ndarray:
        """The same foot's next found strike - strike_s (NaN where this strike was not found)."""
        out = np.full(self.n_contacts, np.nan)
        for side in SIDES:
            idx = np.flatnonzero(self.of_side(side) & np.isfinite(self.strike_s))
            out[idx[:-1]] = np.diff(self.strike_s[idx])
        return out

    def _to_next_other(self, t: np.ndarray) -> np.ndarray:
        out = np.full(self.n_contacts, np.nan)
        alt = self.side[1:] != self.side[:-1]
        out[:-1] = np.where(alt, self.strike_s[1:] - t[:-1], np.nan)
        return out

    def step_s(self) -> np.ndarray:
        return self._to_next_other(self.strike_s)

    def flight_s(self) -> np.ndarray:
        return self._to_next_other(self.toe_off_s)

    def next_index(self, i: int, same: bool) -> int | None:
        """The next contact of the same foot (same=True) or of the other foot after contact i."""
        for j in range(i + 1, self.n_contacts):
            if (self.side[j] == self.side[i]) == same:
                return j
        return None


def _columns(rows):
    if not rows:
        return np.zeros(0, dtype=str), np.zeros(0), np.zeros(0)
    side, on, off = zip(*rows)
    return np.asarray(side), np.asarray(on, dtype=float), np.asarray(off, dtype=float)


def _validate(g: GaitStrides) -> None:
    where = g.source or "gait events"
    n = g.side.size
    if g.side.ndim != 1 or g.strike_s.shape != (n,) or g.toe_off_s.shape != (n,):
        raise InputError(f"{where}: side, strike_s and toe_off_s must be 1-D of one length; got shapes "
                         f"{g.side.shape}, {g.strike_s.shape}, {g.toe_off_s.shape}")
    bad = [i for i in range(n) if g.side[i] not in SIDES]
    if bad:
        raise InputError(f"{where}: contact {bad[0]}: side {str(g.side[bad[0]])!r}; expected one of {SIDES}")
    for name in ("strike_s", "toe_off_s"):
        inf = np.flatnonzero(np.isinf(getattr(g, name)))
        if inf.size:
            raise InputError(f"{where}: contact {inf[0]} ({g.side[inf[0]]}): {name} = {getattr(g, name)[inf[0]]}; "
                             f"expected a time in seconds (NaN where not found)")
    _validate_order(g, where)


def _validate_order(g: GaitStrides, where: str) -> None:
    key = np.where(np.isfinite(g.strike_s), g.strike_s, g.toe_off_s)
    back = np.flatnonzero(np.diff(key) < 0)
    if back.size:
        i = back[0] + 1
        raise InputError(f"{where}: contact {i} ({g.side[i]}) at {key[i]:.4f} s comes before contact {i - 1} at "
                         f"{key[i - 1]:.4f} s; expected contacts in time order")
    sup = g.support_s()
    early = np.flatnonzero(sup <= 0)
    if early.size:
        i = early[0]
        raise InputError(f"{where}: contact {i} ({g.side[i]}): toe-off {g.toe_off_s[i]:.4f} s is not after its "
                         f"strike {g.strike_s[i]:.4f} s")
    end = np.where(np.isfinite(g.toe_off_s), g.toe_off_s, g.strike_s)
    for side in SIDES:
        idx = np.flatnonzero(g.of_side(side))
        over = np.flatnonzero(end[idx[:-1]] > key[idx[1:]])
        if over.size:
            i, j = idx[over[0]], idx[over[0] + 1]
            raise InputError(f"{where}: foot {side}'s contact {i} ends at {end[i]:.4f} s, after that foot's next "
                             f"contact ({j}) starts at {key[j]:.4f} s")
