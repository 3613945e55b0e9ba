"""A small function for the executable-cache tests, shaped like the fit's entry points: an equinox
Module argument with static fields, a static keyword, a LAPACK kernel (Cholesky) inside, and an
output holding an optimistix result and a Module with a static field.

Run as a script, it enables the cache in argv[1], calls the function on inputs given by argv[2:]
(n, shift, scale, name) and prints JSON: the result (float hex), the cache counters and the
tracing/lowering time of the call."""
from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optimistix as optx

from gaitfit import _jax  # noqa: F401
from gaitfit._aot import cached_jit


class System(eqx.Module):
    a: jax.Array
    shift: float = eqx.field(static=True)
    name: str = eqx.field(static=True)


class Answer(eqx.Module):
    x: jax.Array
    result: optx.RESULTS
    label: str = eqx.field(static=True)


def _solve(system: System, b, scale: int) -> Answer:
    m = system.a @ system.a.T + system.shift * jnp.eye(system.a.shape[0], dtype=system.a.dtype)
    x = jax.scipy.linalg.cho_solve((jnp.linalg.cholesky(m), True), b) * scale
    ok = jnp.all(jnp.isfinite(x))
    return Answer(x, optx.RESULTS.where(ok, optx.RESULTS.successful, optx.RESULTS.nonlinear_divergence),
                  label=system.name)


@cached_jit
def solve(system: System, b, *, scale: int) -> Answer:
    return _solve(system, b, scale)


plain = eqx.filter_jit(_solve)

SEEN: list = []


@cached_jit
def noisy(x):
    """A host callback inside (its address is baked into the executable)."""
    jax.debug.callback(SEEN.append, x)
    return x * 2.0


def inputs(n: int, shift: float, name: str, dtype=np.float64):
    """Device arrays made without any device program (so a call's tracing is the function's own)."""
    rng = np.random.default_rng(n)
    a, b = rng.normal(size=(n, n)).astype(dtype), rng.normal(size=n).astype(dtype)
    return System(jax.device_put(a), shift, name), jax.device_put(b)


def main(argv) -> dict:
    from gaitfit import _aot
    from gaitfit.compile_cache import enable_compile_cache
    from gaitfit.timing import CompileTimer
    enable_compile_cache(argv[0], enabled=argv[0] != "off")
    n, shift, scale, name = int(argv[1]), float(argv[2]), int(argv[3]), argv[4]
    system, b = inputs(n, shift, name)
    with CompileTimer() as t:
        out = jax.block_until_ready(solve(system, b, scale=scale))
    ref = plain(system, b, scale)
    return {"x": [float(v).hex() for v in np.asarray(out.x)], "ref": [float(v).hex() for v in np.asarray(ref.x)],
            "successful": bool(out.result == optx.RESULTS.successful), "label": out.label,
            "stats": dict(_aot.stats), "trace_s": t.kind_s("trace"), "lower_s": t.kind_s("lower"),
            "executable_hits": t.executable_hits}


if __name__ == "__main__":                     # as the module aot_probe, not __main__ (the key names the module)
    import json
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import aot_probe
    print(json.dumps(aot_probe.main(sys.argv[1:])))
