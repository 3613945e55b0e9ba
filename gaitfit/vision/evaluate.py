"""Compare tracked pixels with true pixel tracks: centre error, identity swaps, invented samples."""
from __future__ import annotations

import numpy as np
from gaitfit.model.pulses import PulseLog

SWAP_PX = 3.0      # a measured sample this far from its truth and nearer another marker's truth is a swap


def compare_tracks(tracked: np.ndarray, filled: np.ndarray, truth: np.ndarray, hidden: np.ndarray) -> dict:
    """Statistics of tracked [frame, marker, 2] (with filled mask) against truth (NaN where hidden)."""
    measured = ~np.isnan(tracked[..., 0]) & ~filled
    both = measured & ~hidden
    err = np.linalg.norm(tracked - truth, axis=2)
    d_other = np.linalg.norm(tracked[:, :, None, :] - truth[:, None, :, :], axis=3)
    idx = np.arange(truth.shape[1])
    d_other[:, idx, idx] = np.inf
    nearest_other = np.nanmin(np.where(np.isnan(d_other), np.inf, d_other), axis=2)
    wrong = both & (err > SWAP_PX) & (nearest_other < err)
    ok = both & ~wrong
    e = err[ok]
    invented = measured & hidden
    unflagged_hidden = hidden & ~np.isnan(tracked[..., 0]) & ~filled
    return {
        "frames": int(tracked.shape[0]),
        "visible_samples": int((~hidden).sum()),
        "measured_samples": int(both.sum()),
        "coverage": float(both.sum() / max((~hidden).sum(), 1)),
        "rms_px": float(np.sqrt(np.mean(e ** 2))) if e.size else float("nan"),
        "p99_px": float(np.percentile(e, 99)) if e.size else float("nan"),
        "max_px": float(e.max()) if e.size else float("nan"),
        "swapped_samples": int(wrong.sum()),
        "swap_events": int((np.diff(wrong.astype(int), axis=0) == 1).sum() + wrong[:1].sum()),
        "far_samples": int((both & ~wrong & (err > SWAP_PX)).sum()),
        "hidden_samples": int(hidden.sum()),
        "hidden_reported_unflagged": int(unflagged_hidden.sum()),
        "invented_samples": int(invented.sum()),
        "filled_samples": int(filled.sum()),
    }


def labels_from_truth(truth: np.ndarray, names) -> dict[int, dict[int, tuple[float, float]]]:
    """Labels as a person would click them: each marker at the first frame where it is visible, to 0.5 px."""
    labels: dict[int, dict[int, tuple[float, float]]] = {}
    for m in range(truth.shape[1]):
        seen = np.flatnonzero(~np.isnan(truth[:, m, 0]))
        if seen.size:
            f = int(seen[0])
            labels.setdefault(f, {})[m] = tuple(float(v) for v in np.round(truth[f, m] * 2) / 2)
    return labels


def belt_pulse_log(speed_mps: float, duration_s: float, *, delta_s_m: float = 0.01, clock_offset_s: float = 0.0,
                   jitter_s: float = 0.0, seed: int = 0):
    """A simulated treadmill pulse log at a constant belt speed, for rendered videos (time 0 = the video's).

    Pulse k is at k delta_s / v - clock_offset_s (+ Gaussian jitter): a positive offset
    means the pulse clock reads clock_offset_s less than the video's at the same moment.
    The log starts a second before the video and ends a second after it.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(-1.0, duration_s + 1.0, delta_s_m / speed_mps)
    t = np.sort(t + rng.normal(0.0, jitter_s, t.size)) - clock_offset_s if jitter_s else t - clock_offset_s
    return PulseLog(seq=np.arange(t.size), t_s=t, delta_s_m=delta_s_m,
                    meta={"clock": "simulated", "belt_speed_mps": speed_mps}, source="simulated belt")
