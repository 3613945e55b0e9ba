"""Gap filling with an explicit limit: only short interior gaps, every filled sample flagged."""
from __future__ import annotations

import numpy as np

from gaitfit.errors import InputError


def fill_gaps(pixels: np.ndarray, max_gap_frames: int):
    """(filled pixels, filled mask): interior NaN runs of at most max_gap_frames filled by cubic interpolation.

    Only gaps with measured samples on both sides are filled; longer gaps, and gaps at the
    start or end, stay NaN. max_gap_frames = 0 fills nothing.
    """
    from scipy.interpolate import PchipInterpolator
    if max_gap_frames < 0:
        raise InputError(f"gap filling: max_gap_frames must be >= 0, got {max_gap_frames}")
    out = pixels.copy()
    filled = np.zeros(pixels.shape[:2], dtype=bool)
    if max_gap_frames == 0:
        return out, filled
    t = np.arange(pixels.shape[0])
    for m in range(pixels.shape[1]):
        ok = ~np.isnan(pixels[:, m, 0])
        if ok.sum() < 2:
            continue
        gap = ~ok
        edges = np.diff(np.concatenate([[0], gap.astype(int), [0]]))
        for s, e in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
            if s == 0 or e == len(t) or e - s > max_gap_frames:
                continue
            near = np.concatenate([t[:s][ok[:s]][-3:], t[e:][ok[e:]][:3]])
            f = PchipInterpolator(near, pixels[near, m], axis=0)
            out[s:e, m] = f(t[s:e])
            filled[s:e, m] = True
    return out, filled
