"""Where a call's time goes: JAX's tracing, lowering and XLA compilation against the rest.

    with CompileTimer() as ct:
        result = fit(trials, settings)
    ct.compile_s, ct.total_s, ct.solve_s   # compile = wall time inside JAX's compile steps

JAX reports each step as a time span (jax.monitoring). Traces nest (a jitted function
traced inside another), so each kind's time is the union of its spans, and `compile_s` is
the union of all three kinds: wall time, never counted twice. With the persistent cache,
the XLA step of a cache hit is the time to read the program back. The executable cache
(gaitfit._aot) adds its own spans: "load" (reading an executable back and loading it) and
"store" (serialising and writing a new one); both count as compile.
"""
from __future__ import annotations

import time

TRACE_EVENT = "/jax/core/compile/jaxpr_trace_duration"
LOWER_EVENT = "/jax/core/compile/jaxpr_to_mlir_module_duration"
XLA_EVENT = "/jax/core/compile/backend_compile_duration"
HIT_EVENT = "/jax/compilation_cache/cache_hits"
EXE_LOAD_EVENT = "/gaitfit/executable_cache/load_duration"
EXE_STORE_EVENT = "/gaitfit/executable_cache/store_duration"
EXE_HIT_EVENT = "/gaitfit/executable_cache/hits"
KINDS = {TRACE_EVENT: "trace", LOWER_EVENT: "lower", XLA_EVENT: "xla", EXE_LOAD_EVENT: "load", EXE_STORE_EVENT: "store"}

_active: list["CompileTimer"] = []
_registered = False


def _on_span(event, start, end, **_):
    kind = KINDS.get(event)
    if kind:
        for t in _active:
            t.spans.append((kind, start, end))


def _on_event(event, **_):
    if event in (HIT_EVENT, EXE_HIT_EVENT):
        for t in _active:
            if event == HIT_EVENT:
                t.cache_hits += 1
            else:
                t.executable_hits += 1


def _register():
    global _registered
    if not _registered:
        from jax import monitoring
        monitoring.register_event_time_span_listener(_on_span)
        monitoring.register_event_listener(_on_event)
        _registered = True


def union_s(spans) -> float:
    """Total length of the union of (start, end) intervals."""
    total, cur_lo, cur_hi = 0.0, None, None
    for lo, hi in sorted(spans):
        if cur_hi is None or lo > cur_hi:
            total += 0.0 if cur_hi is None else cur_hi - cur_lo
            cur_lo, cur_hi = lo, hi
        else:
            cur_hi = max(cur_hi, hi)
    return total + (0.0 if cur_hi is None else cur_hi - cur_lo)


class CompileTimer:
    """Context manager: total wall time of a block and the part spent compiling."""

    def __init__(self):
        self.spans, self.cache_hits, self.executable_hits, self.total_s = [], 0, 0, 0.0

    def __enter__(self):
        _register()
        _active.append(self)
        self._t0 = time.time()
        return self

    def __exit__(self, *exc):
        self.total_s = time.time() - self._t0
        _active.remove(self)
        return False

    def kind_s(self, kind: str) -> float:
        return union_s([(a, b) for k, a, b in self.spans if k == kind])

    @property
    def compile_s(self) -> float:
        return union_s([(a, b) for _, a, b in self.spans])

    @property
    def solve_s(self) -> float:
        """Everything that is not compiling: data preparation, the solver's steps, intervals."""
        return max(self.total_s - self.compile_s, 0.0)

    def as_dict(self) -> dict:
        return {"total_s": self.total_s, "compile_s": self.compile_s, "solve_s": self.solve_s,
                "trace_s": self.kind_s("trace"), "lower_s": self.kind_s("lower"), "xla_s": self.kind_s("xla"),
                "executable_load_s": self.kind_s("load"), "executable_store_s": self.kind_s("store"),
                "compile_cache_hits": self.cache_hits, "executable_cache_hits": self.executable_hits}
