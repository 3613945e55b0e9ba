"""Ahead-of-time compiled executables kept on disk: a new process calls the solver without tracing it.

JAX's persistent cache (gaitfit.compile_cache) skips only XLA's compilation: a new process
still traces and lowers the solver (seconds) to find the program's cache key. `cached_jit`
wraps a function like `eqx.filter_jit` and, while the executable cache is on, keys each
call by its signature (below) without tracing. A miss lowers and compiles the function as
one flat program over the arguments' array leaves, serialises the compiled executable
(jax.experimental.serialize_executable) and writes it atomically; a hit in a new process
loads it and calls it. The key covers everything that changes the program:

    the function (module and name) and a hash of every gaitfit source file
    the arguments' pytree structure with its node types and static fields, their non-array
    leaves, and each array leaf's shape, dtype and weak type
    jax, jaxlib, equinox, optimistix and lineax versions; backend, platform version and
    device kind; the x64, dtype-promotion, rank-promotion and matmul-precision settings;
    XLA_FLAGS

A static value without a stable text (an object whose repr is a memory address) makes the
call uncacheable: it runs through `eqx.filter_jit` as before. So do traced arguments (a
call inside another transformation) and functions that are not defined at a module's top
level (a closure's captured values are not in the key). A program with a host callback is
kept in memory only (the callback's address is baked into it). An entry that cannot be read, belongs to another
key, or fails to load is compiled afresh and replaced; nothing here raises for the cache.
Past its size cap the cache drops the entries used longest ago (gaitfit._aot_prune).
"""
from __future__ import annotations

import atexit
import contextlib
import hashlib
import os
import pickle
import re
import threading
import time
from pathlib import Path

FORMAT = 1
LOAD_EVENT = "/gaitfit/executable_cache/load_duration"     # reading back and loading an executable (gaitfit.timing)
STORE_EVENT = "/gaitfit/executable_cache/store_duration"   # serialising and writing one
HIT_EVENT = "/gaitfit/executable_cache/hits"
MISS_EVENT = "/gaitfit/executable_cache/misses"
_ADDRESS = re.compile(r"0x[0-9a-fA-F]{6,}")
_CALLBACK = re.compile(r"custom_call @\S*callback")
_PACKAGE = Path(__file__).resolve().parent

_folder: Path | None = None          # set by gaitfit.compile_cache.enable_compile_cache
_max_bytes: int | None = None        # the entries' size cap (None: no cap)
_fixed_key: str | None = None
_kernels_ready = False
stats = {"hits": 0, "misses": 0, "uncacheable": 0, "load_failures": 0, "store_failures": 0, "prefetched": 0,
         "pruned": 0}


class Uncacheable(Exception):
    """A call whose signature has no stable key (it runs through eqx.filter_jit instead)."""


def set_folder(folder, max_bytes: int | None = None) -> None:
    """Turn the executable cache on in `folder` (None: off), its entries capped at max_bytes (None:
    no cap); starts reading back, in a background thread, the executables the last process of this
    environment used (see `start_prefetch`)."""
    global _folder, _max_bytes
    _folder, _max_bytes = (None if folder is None else Path(folder)), max_bytes
    if _folder is not None:
        start_prefetch(_folder)


def folder() -> Path | None:
    return _folder


def source_hash() -> str:
    """sha256 over every gaitfit/**/*.py file (path and content)."""
    h = hashlib.sha256()
    for p in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(p.relative_to(_PACKAGE)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


def environment_key() -> str:
    """The process-wide part of every key (the sources, versions and devices hashed once)."""
    global _fixed_key
    from gaitfit import _jax  # noqa: F401  (float64 on before the settings are read)
    import jax
    if _fixed_key is None:
        from importlib.metadata import version
        dev = jax.devices()[0]
        _fixed_key = "\n".join([f"format={FORMAT}", f"gaitfit_src={source_hash()}",
                                *(f"{m}={version(m)}" for m in ("jax", "jaxlib", "equinox", "optimistix", "lineax")),
                                f"backend={jax.default_backend()}", f"platform_version={dev.client.platform_version}",
                                f"device_kind={dev.device_kind}", f"n_devices={jax.device_count()}"])
    flags = [f"{k}={getattr(jax.config, k)}" for k in ("jax_enable_x64", "jax_numpy_dtype_promotion",
                                                      "jax_numpy_rank_promotion", "jax_default_matmul_precision")]
    return "\n".join([_fixed_key, *flags, f"XLA_FLAGS={os.environ.get('XLA_FLAGS', '')}"])


def stable_text(value) -> str:
    """A text of a static value that is the same in every process, or Uncacheable. Containers,
    dataclasses (equinox Modules) and arrays by their contents; functions and classes by name."""
    import dataclasses
    import enum
    import inspect

    import numpy as np
    name = f"{type(value).__module__}.{type(value).__qualname__}"
    if value is None or isinstance(value, (bool, int, float, complex, str, bytes)):
        return f"{type(value).__name__}:{value!r}"
    if isinstance(value, (tuple, list)):
        return f"{name}(" + ",".join(stable_text(v) for v in value) + ")"
    if isinstance(value, dict):
        return f"{name}(" + ",".join(f"{stable_text(k)}:{stable_text(v)}" for k, v in value.items()) + ")"
    if isinstance(value, (set, frozenset)):
        return f"{name}(" + ",".join(sorted(stable_text(v) for v in value)) + ")"
    if isinstance(value, enum.Enum):
        return f"{name}.{value.name}"
    if isinstance(value, type) or inspect.isfunction(value) or inspect.isbuiltin(value):
        if "<locals>" in value.__qualname__ or "<lambda>" in value.__qualname__:
            raise Uncacheable(f"local function {value.__qualname__}")
        return f"{getattr(value, '__module__', '?')}.{value.__qualname__}"
    if isinstance(value, (np.ndarray, np.generic)) or type(value).__module__.startswith("jax"):
        try:
            a = np.asarray(value)
        except Exception:                  # a tracer
            raise Uncacheable(f"a traced {name}") from None
        return f"array:{a.dtype}{list(a.shape)}:{hashlib.sha256(a.tobytes()).hexdigest()}"
    if dataclasses.is_dataclass(value):
        return f"{name}(" + ",".join(f"{f.name}={stable_text(getattr(value, f.name))}"
                                     for f in dataclasses.fields(value)) + ")"
    text = repr(value)
    if _ADDRESS.search(text):
        raise Uncacheable(f"no stable text for a {type(value).__qualname__}")
    return f"{name}:{text}"


def treedef_text(treedef) -> str:
    """The structure of a pytree with its node types (module and name) and their static data."""
    data = treedef.node_data()
    if data is None:
        return "*" if treedef.num_leaves == 1 else "None"
    kind, aux = data
    kids = ",".join(treedef_text(c) for c in treedef.children())
    return f"{stable_text(kind)}[{stable_text(aux)}]({kids})"


def call_key(fun, leaves, dyn_treedef, static) -> str:
    """The full key text of one call (see the module's docstring)."""
    import jax
    static_leaves, static_treedef = jax.tree_util.tree_flatten(static)
    avals = ";".join(f"{a.dtype}{list(a.shape)}{'w' if getattr(a, 'weak_type', False) else ''}"
                     for a in (jax.typeof(x) for x in leaves))
    return "\n".join([environment_key(), f"function={fun.__module__}.{fun.__qualname__}",
                      f"arrays={treedef_text(dyn_treedef)}", f"avals={avals}",
                      f"static={treedef_text(static_treedef)}", "static_leaves=" + stable_text(static_leaves)])


def entry_path(fun, key: str) -> Path:
    return _folder / "executables" / f"{fun.__name__}-{hashlib.sha256(key.encode()).hexdigest()[:32]}.bin"


def _span(event: str, t0: float) -> None:
    from jax import monitoring
    monitoring.record_event_time_span(event, t0, time.time())


@contextlib.contextmanager
def _fresh_xla_compile():
    """XLA compiles without JAX's persistent cache: an executable that cache read back serialises
    without its compiled kernels (XLA:CPU), and would fail in the next process ("Function ... not
    found")."""
    import jax
    from jax.experimental.compilation_cache import compilation_cache
    was = jax.config.jax_enable_compilation_cache
    jax.config.update("jax_enable_compilation_cache", False)
    compilation_cache.reset_cache()
    try:
        yield
    finally:
        jax.config.update("jax_enable_compilation_cache", was)
        compilation_cache.reset_cache()


def _prepare_kernels() -> None:
    """LAPACK's kernels (Cholesky, triangular solves) find their routines only once jaxlib has
    initialised them, which lowering a linear-algebra op does; an executable loaded without any
    lowering would call null pointers. Initialise them before the first loaded executable runs."""
    global _kernels_ready
    if not _kernels_ready:
        import numpy as np
        try:
            from jaxlib import lapack
            lapack.prepare_lapack_call("potrf_ffi", np.dtype(np.float64))
        except Exception:                  # another jaxlib: lower a Cholesky, which initialises them
            import jax
            jax.jit(jax.numpy.linalg.cholesky).lower(jax.ShapeDtypeStruct((1, 1), np.float64))
        _kernels_ready = True


def read_entry(path: Path):
    """(key, compiled executable, output skeleton) of an entry file; raises for a bad one."""
    from jax.experimental.serialize_executable import deserialize_and_load
    data = pickle.loads(path.read_bytes())
    if data["format"] != FORMAT:
        raise ValueError("entry of another format")
    return data["key"], deserialize_and_load(data["payload"], data["in_tree"], data["out_tree"]), data["skeleton"]


_prefetch: dict[str, tuple] = {}       # entry file name -> (threading.Event, [result or exception])
_prefetch_folder: Path | None = None
_prefetch_thread: threading.Thread | None = None
_prefetch_stop = threading.Event()     # set at exit: the thread starts no further entry
_atexit_registered = False
_used: list[str] = []                  # entry file names this process used, in order
MAX_PREFETCH = 16


def _recent_path(folder: Path) -> Path:
    return folder / "executables" / f"recent-{hashlib.sha256(environment_key().encode()).hexdigest()[:16]}.txt"


def _note_used(path: Path) -> None:
    """Record the entries this process uses: the next process of this environment prefetches them."""
    if path.name in _used or len(_used) >= MAX_PREFETCH:
        return
    _used.append(path.name)
    try:
        from gaitfit.atomic import write_atomic
        write_atomic(_recent_path(path.parent.parent), "\n".join(_used) + "\n")
    except OSError:
        pass


def start_prefetch(folder: Path) -> None:
    """Read back, in a background thread, the entries the last process of this environment used
    (its list `executables/recent-*.txt`), once per process and folder. XLA's loading mostly releases
    Python's lock, so it runs beside the data loading and problem set-up; a call waits for its
    entry only if the thread has not finished it (that wait is the call's load time)."""
    global _prefetch_folder, _prefetch_thread, _atexit_registered
    if _prefetch_folder == folder:
        return
    _prefetch_folder = folder
    try:
        names = _recent_path(folder).read_text(encoding="utf-8").split()[:MAX_PREFETCH]
    except OSError:
        return
    _prepare_kernels()
    # each job holds its own event and box: a call may pop its entry from _prefetch before the thread
    # reaches it (then waits on the event), so the thread must not look the entry up there
    jobs = [(folder / "executables" / n, threading.Event(), []) for n in names if n not in _prefetch]
    for path, event, box in jobs:
        _prefetch[path.name] = (event, box)

    def work():
        for path, event, box in jobs:
            try:
                if _prefetch_stop.is_set():
                    raise RuntimeError("prefetch stopped")
                box.append(read_entry(path))
            except Exception as exc:       # the call reads it again and handles the failure
                box.append(exc)
            event.set()

    _prefetch_stop.clear()
    _prefetch_thread = threading.Thread(target=work, name="gaitfit-executable-prefetch", daemon=True)
    _prefetch_thread.start()
    if not _atexit_registered:
        atexit.register(stop_prefetch)
        _atexit_registered = True


def stop_prefetch() -> None:
    """Stop the prefetch thread and wait for it: it starts no further entry and finishes the one it
    is loading. Called before the process exits (gaitfit.cli, and atexit for library use): a thread
    still inside XLA's deserialiser while the interpreter tears down aborts the process
    ("terminate called after throwing an instance of ''", exit 134)."""
    _prefetch_stop.set()
    thread = _prefetch_thread
    if thread is not None and thread is not threading.current_thread():
        thread.join()


def _prefetched(path: Path):
    """The background thread's (key, compiled, skeleton) for `path` (waiting for it), or None."""
    job = _prefetch.pop(path.name, None)
    if job is None:
        return None
    job[0].wait()
    result = job[1][0]
    if isinstance(result, Exception):
        return None
    stats["prefetched"] += 1
    return result


class _Slot:
    """Where an array of the output goes, in the output's skeleton."""


class _Entry:
    """A compiled executable of the output's array leaves, and the output's skeleton: the output
    pytree with its arrays replaced by _Slot (pickled as an object, not as a PyTreeDef: equinox's
    treedefs hold a sentinel that does not survive pickling)."""

    def __init__(self, compiled, skeleton, loaded: bool):
        import jax
        self.compiled, self.skeleton, self.loaded = compiled, skeleton, loaded
        self._leaves, self._treedef = jax.tree_util.tree_flatten(skeleton)

    def __call__(self, leaves):
        import jax
        arrays = iter(self.compiled(*leaves))
        return jax.tree_util.tree_unflatten(self._treedef, [next(arrays) if isinstance(x, _Slot) else x
                                                            for x in self._leaves])


class CachedJit:
    """`eqx.filter_jit(fun)` whose compiled executables persist in the executable cache (when on)."""

    def __init__(self, fun):
        import equinox as eqx
        self._fun, self._jit, self._memory = fun, eqx.filter_jit(fun), {}
        self.__name__, self.__qualname__, self.__doc__ = fun.__name__, fun.__qualname__, fun.__doc__
        self.__module__, self.__wrapped__ = fun.__module__, fun
        # the key names the function: a closure's captured values would not be in it
        self._module_level = "<locals>" not in fun.__qualname__ and not fun.__closure__

    def __getattr__(self, name):          # .lower and the rest of filter_jit's interface
        return getattr(self._jit, name)

    def __call__(self, *args, **kwargs):
        if _folder is None or not self._module_level:
            return self._jit(*args, **kwargs)
        import equinox as eqx
        import jax
        dyn, static = eqx.partition((args, kwargs), eqx.is_array)
        leaves, dyn_treedef = jax.tree_util.tree_flatten(dyn)
        try:
            if any(isinstance(x, jax.core.Tracer) for x in leaves):
                raise Uncacheable("traced arguments")
            key = call_key(self._fun, leaves, dyn_treedef, static)
        except Uncacheable:
            stats["uncacheable"] += 1
            return self._jit(*args, **kwargs)
        entry = self._memory.get(key) or self._load(key) or self._compile(key, leaves, dyn_treedef, static)
        self._memory[key] = entry
        if not entry.loaded:
            return entry(leaves)
        try:
            out = jax.block_until_ready(entry(leaves))     # errors of a bad executable surface here
            entry.loaded = False                             # it ran: later calls need no check
            return out
        except Exception:                  # an executable that loads but does not run here: compile afresh
            stats["load_failures"] += 1
            self._memory[key] = entry = self._compile(key, leaves, dyn_treedef, static)
            return entry(leaves)

    def _compile(self, key, leaves, dyn_treedef, static) -> _Entry:
        import equinox as eqx
        import jax
        fun, holder = self._fun, {}

        def flat(*xs):
            args, kwargs = eqx.combine(jax.tree_util.tree_unflatten(dyn_treedef, xs), static)
            out, treedef = jax.tree_util.tree_flatten(fun(*args, **kwargs))
            holder["skeleton"] = jax.tree_util.tree_unflatten(treedef, [_Slot() if eqx.is_array(x) else x for x in out])
            return [x for x in out if eqx.is_array(x)]

        flat.__name__ = flat.__qualname__ = fun.__name__
        jax.monitoring.record_event(MISS_EVENT)
        stats["misses"] += 1
        lowered = jax.jit(flat).lower(*leaves)
        with _fresh_xla_compile():
            entry = _Entry(lowered.compile(), holder["skeleton"], loaded=False)
        if _CALLBACK.search(lowered.as_text()):   # a host callback's address is baked in: not for another process
            stats["store_failures"] += 1
        else:
            self._store(key, entry)
        return entry

    def _store(self, key, entry: _Entry) -> None:
        from jax.experimental.serialize_executable import serialize

        from gaitfit.atomic import write_atomic
        t0 = time.time()
        try:
            payload, in_tree, out_tree = serialize(entry.compiled)
            blob = pickle.dumps({"format": FORMAT, "key": key, "payload": payload, "in_tree": in_tree,
                                 "out_tree": out_tree, "skeleton": entry.skeleton})
            path = entry_path(self._fun, key)
            path.parent.mkdir(parents=True, exist_ok=True)
            write_atomic(path, blob)
            _note_used(path)
        except Exception:                  # not serialisable, or the folder is not writable: memory only
            stats["store_failures"] += 1
        if _max_bytes is not None:
            from gaitfit._aot_prune import prune
            with contextlib.suppress(OSError):   # the cache never fails a call: an unreadable folder is not pruned
                stats["pruned"] += len(prune(entry_path(self._fun, key).parent, _max_bytes, keep=_used))
        _span(STORE_EVENT, t0)

    def _load(self, key) -> _Entry | None:
        path = entry_path(self._fun, key)
        if not path.is_file():
            return None
        t0 = time.time()
        try:
            _prepare_kernels()
            data_key, compiled, skeleton = _prefetched(path) or read_entry(path)
            if data_key != key:
                raise ValueError("entry of another key")
            entry = _Entry(compiled, skeleton, loaded=True)
        except Exception:                  # corrupt, truncated or incompatible: compile and replace it
            stats["load_failures"] += 1
            entry = None
        _span(LOAD_EVENT, t0)
        if entry is not None:
            import jax
            jax.monitoring.record_event(HIT_EVENT)
            stats["hits"] += 1
            _note_used(path)
            from gaitfit._aot_prune import touch
            touch(path)                     # its last use, for pruning
        return entry


def cached_jit(fun) -> CachedJit:
    """Decorator: like `eqx.filter_jit`, with the executable cache (see the module's docstring)."""
    return CachedJit(fun)
