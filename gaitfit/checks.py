"""Range checks that work outside jit (a ValueError at once) and under jit/vmap/grad.

Outside jit the message names the offending value. Under jit the check runs as a host
callback when the value is known, so the error raised by the compiled function also
quotes the value; the range and the name are always in the message.
"""
from __future__ import annotations

import jax
import numpy as np

from gaitfit import _jax  # noqa: F401  (float64)


def _describe(lo, hi, lo_open, hi_open, unit):
    left = "(" if lo_open or lo is None else "["
    right = ")" if hi_open or hi is None else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}{right}{' ' + unit if unit else ''}"


def _bad_mask(x, lo, hi, lo_open, hi_open):
    bad = ~np.isfinite(x)
    if lo is not None:
        bad |= (x <= lo) if lo_open else (x < lo)
    if hi is not None:
        bad |= (x >= hi) if hi_open else (x > hi)
    return bad


def _raise_if_bad(x, *, name, lo, hi, lo_open, hi_open, unit):
    x = np.asarray(x, dtype=float)
    bad = _bad_mask(x, lo, hi, lo_open, hi_open)
    if np.any(bad):
        value = x[bad].ravel()[0]
        raise ValueError(f"{name} = {value:g} is outside the allowed range "
                         f"{_describe(lo, hi, lo_open, hi_open, unit)}")


def check_range(x, name: str, *, lo=None, hi=None, lo_open=False, hi_open=False, unit: str = ""):
    """Raise ValueError naming `name`, the value and the range if any element of x is outside it.

    Returns x unchanged so it can be used inline. Works eagerly and under jit/vmap/grad.
    """
    kw = dict(name=name, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, unit=unit)
    if isinstance(x, jax.core.Tracer):
        jax.debug.callback(lambda v: _raise_if_bad(v, **kw), jax.lax.stop_gradient(x))
        return x
    _raise_if_bad(np.asarray(x), **kw)
    return x


def check_positive(x, name: str, unit: str = ""):
    return check_range(x, name, lo=0.0, lo_open=True, unit=unit)
