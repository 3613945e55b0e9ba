"""A large program for the exit-code test: run as a script, it fills the executable cache in argv[1]
with argv[2] entries of an unrolled chain of argv[3] steps (each a distinct shape), whose loading
takes long enough that a process exiting during the prefetch would be inside XLA's deserialiser."""
from __future__ import annotations

import jax
import jax.numpy as jnp

from gaitfit import _jax  # noqa: F401
from gaitfit._aot import cached_jit


@cached_jit
def chain(x, *, steps: int):
    for k in range(steps):                 # unrolled: a large program, as the fit's solver is
        x = jnp.sin(x * (1.0 + k / steps)) @ jnp.cos(x.T) + jnp.tanh(x) * k
    return x


if __name__ == "__main__":                 # as the module prefetch_probe, not __main__ (the key names the module)
    import sys
    from pathlib import Path
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import prefetch_probe

    from gaitfit.compile_cache import enable_compile_cache
    enable_compile_cache(sys.argv[1])
    for n in range(2, 2 + int(sys.argv[2])):
        jax.block_until_ready(prefetch_probe.chain(jnp.ones((n, n)), steps=int(sys.argv[3])))
