"""Compiled kernels kept on disk between processes: `jit` and `executable_cache`.

JAX's persistent compilation cache saves XLA's compile step, but a fresh
process still traces every jitted function and lowers it to MLIR before it
can look the result up; with a dozen kernels that is most of what `lepp
mesh` does on a small input (docs/performance.md, fast start). `jit` is
`jax.jit` with a second cache: the compiled executables themselves
(`jax.experimental.serialize_executable`), one file per function and
argument signature, so that a later process loads them instead of tracing.

A file is found again only for the same function, the same static
arguments, the same shapes, dtypes, weak types and shardings of the array
arguments, the same x64 mode and device kind, and the same *build*: lepp's
source files, the jax and jaxlib versions, the platforms asked for and the
CPU's feature flags, hashed together. Anything else compiles as usual. Calls under a trace (inside
another `jit`, `vmap` or `grad`), with keyword arguments or with Python
scalars, and calls under `jax.disable_jit()`, go straight to `jax.jit`; so does everything while the cache is off,
which it is until `executable_cache(folder)` turns it on (the `lepp` program
does).

An executable that XLA:CPU loaded from JAX's own persistent cache cannot be
serialized again (the copy fails when it runs), so `executable_cache` puts
JAX's cache in the same build folder: a new build starts both empty, and an
executable JAX found in its cache is not stored. A stored file that fails to
load or to run is removed and the call compiles as usual. The files are
pickles: keep the folder private, as JAX's own.
"""

from __future__ import annotations

import functools
import hashlib
import os
import pickle
import shutil

import jax
import numpy as np
from jax import monitoring

__all__ = ["jit", "executable_cache"]

_FOLDER: str | None = None
_BUILD: str | None = None
#: Build folders kept in the cache (the most recently written): other lepp or jax versions side by side.
KEEP_BUILDS = 4


def executable_cache(folder: str | None) -> str | None:
    """Turn the cache of compiled `jit` kernels on in `folder` (None: off, the default).

    Executables go to `folder/builds/<build>/`, and JAX's persistent
    compilation cache is turned on in its `xla` folder (module docs); the
    `KEEP_BUILDS` most recently written build folders are kept. Returns the
    build folder, or None if it cannot be made (the cache then stays off).
    """
    global _FOLDER
    if folder is None:
        _FOLDER = None
        return None
    build = os.path.join(folder, "builds", _build())
    try:
        os.makedirs(os.path.join(build, "xla"), exist_ok=True)
    except OSError:
        return None
    _forget_old_builds(build)
    jax.config.update("jax_compilation_cache_dir", os.path.join(build, "xla"))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", 0)
    if _FOLDER is None:
        monitoring.register_event_listener(_count_cache_hits)
    _FOLDER = build
    return build


_HITS = [0]  # JAX persistent cache hits in this process
#: Store executables that XLA loaded from JAX's cache too (they fail when they run: for tests of that guard).
STORE_CACHE_HITS = False


def _count_cache_hits(event: str, **_) -> None:
    if event == "/jax/compilation_cache/cache_hits" and _FOLDER is not None:
        _HITS[0] += 1


def jit(fun=None, *, static_argnums=()):
    """`jax.jit(fun, static_argnums=...)` whose executables are kept on disk when `executable_cache` is on.

    Use as `@jit` or `@functools.partial(jit, static_argnums=0)`; the result
    behaves as the jitted function (`lower`, `trace`, ... pass through).
    """
    if fun is None:
        return functools.partial(jit, static_argnums=static_argnums)
    return _Jitted(fun, (static_argnums,) if isinstance(static_argnums, int) else tuple(static_argnums))


class _Jitted:
    def __init__(self, fun, static_argnums: tuple[int, ...]):
        self._jitted = jax.jit(fun, static_argnums=static_argnums)
        self._static = static_argnums
        self._name = f"{fun.__module__}.{fun.__qualname__}"
        self._loaded = {}  # key -> compiled executable, in this process
        functools.update_wrapper(self, fun)

    def __getattr__(self, name):
        return getattr(self._jitted, name)

    def __call__(self, *args, **kwargs):
        if _FOLDER is None or kwargs or jax.config.jax_disable_jit:
            return self._jitted(*args, **kwargs)
        dynamic = [a for i, a in enumerate(args) if i not in self._static]
        leaves, tree = jax.tree_util.tree_flatten(dynamic)
        if not all(isinstance(x, (np.ndarray, np.generic)) or
                   (isinstance(x, jax.Array) and not isinstance(x, jax.core.Tracer)) for x in leaves):
            return self._jitted(*args)
        key = (self._name, tuple(args[i] for i in self._static), tree, jax.config.jax_enable_x64,
               tuple((x.shape, x.dtype, getattr(x, "weak_type", False), getattr(x, "sharding", None)) for x in leaves))
        compiled = self._loaded.get(key)
        if compiled is None:
            compiled = self._loaded[key] = _load_or_compile(self._jitted, args, key)
        if isinstance(compiled, _Unchecked):  # loaded from a file: its first run shows that it works
            try:
                out = jax.block_until_ready(compiled.executable(*dynamic))  # errors surface when it has run
            except Exception:
                _remove(compiled.path)
                compiled = self._loaded[key] = self._jitted.lower(*args).compile()
                return compiled(*dynamic)
            self._loaded[key] = compiled.executable
            return out
        return compiled(*dynamic)


class _Unchecked:
    """An executable loaded from `path` that has not run yet."""

    def __init__(self, executable, path: str):
        self.executable, self.path = executable, path


def _remove(path: str) -> None:
    try:
        os.remove(path)
    except OSError:
        pass


def _load_or_compile(jitted, args, key):
    """The executable for `key` from the cache folder (an `_Unchecked`), else compiled here (and stored)."""
    from jax.experimental import serialize_executable

    # its parts print the same in every process (static arguments by their repr); and the device kind
    text = f"{key!r} {jax.devices()[0].device_kind}"
    path = os.path.join(_FOLDER, hashlib.sha256(text.encode()).hexdigest()[:32] + ".exe")
    try:
        with open(path, "rb") as f:
            stored, payload = pickle.load(f)
        if stored != text:  # a loaded executable does not check its arguments: the file must be this key's
            raise ValueError("another key")
        return _Unchecked(serialize_executable.deserialize_and_load(*payload), path)
    except FileNotFoundError:
        pass
    except Exception:  # truncated, another key's, or from another jaxlib: compile it again
        _remove(path)
    hits = _HITS[0]
    compiled = jitted.lower(*args).compile()
    if _HITS[0] != hits and not STORE_CACHE_HITS:  # loaded from JAX's cache: such a copy does not serialize
        return compiled
    try:
        data = pickle.dumps((text, serialize_executable.serialize(compiled)))
        tmp = f"{path}.{os.getpid()}.tmp"
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)  # whole files only: a reader never sees a partial one
        os.utime(_FOLDER)  # the build folder was written to: it is recent (`_forget_old_builds`)
    except Exception:  # a read-only or full disk: the cache is only a cache
        pass
    return compiled


def _build() -> str:
    """Hash of what an executable depends on besides its key: lepp's sources, jax, jaxlib, platforms, CPU."""
    global _BUILD
    if _BUILD is None:
        import jaxlib

        h = hashlib.sha256()
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))  # the lepp package
        for folder, subfolders, files in os.walk(root):
            subfolders.sort()
            for name in sorted(f for f in files if f.endswith(".py")):
                h.update(os.path.relpath(os.path.join(folder, name), root).encode())
                with open(os.path.join(folder, name), "rb") as f:
                    h.update(f.read())
        # (not the backend: asking would start it, and the command may still fork a reader)
        h.update(f"{jax.__version__} {jaxlib.__version__} {jax.config.jax_platforms}".encode())
        h.update(_cpu_flags())
        _BUILD = h.hexdigest()[:20]
    return _BUILD


def _cpu_flags() -> bytes:
    try:
        with open("/proc/cpuinfo", "rb") as f:
            return next((line for line in f if line.startswith(b"flags")), b"")
    except OSError:
        return b""


def _forget_old_builds(current: str) -> None:
    """Remove all but the `KEEP_BUILDS` most recently written build folders beside `current`."""
    parent = os.path.dirname(current)
    try:
        builds = sorted((os.path.join(parent, d) for d in os.listdir(parent)), key=os.path.getmtime, reverse=True)
    except OSError:
        return
    for old in [b for b in builds if b != current][KEEP_BUILDS - 1:]:
        if os.path.isdir(old):
            shutil.rmtree(old, ignore_errors=True)
