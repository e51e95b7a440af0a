"""JAX's persistent compilation cache, on by default, so a repeated command or notebook reuses compiled code.

Compiled XLA programs are stored in a per-user directory and read back by later processes; a second
``jaxrail critical-speed`` or a rerun notebook then skips compilation. ``import jaxrail`` turns the cache on
(:func:`enable_compilation_cache`); it must happen before the first compilation of the process to take effect.

Where the cache lives (first that applies):

1. ``JAXRAIL_CACHE_DIR``: a directory; ``0``, ``off``, ``false``, ``no`` or ``none`` turn the cache off;
2. JAX's own setting (``JAX_COMPILATION_CACHE_DIR`` or ``jax.config.update("jax_compilation_cache_dir", ...)``)
   when the user has made one: it is left as it is;
3. ``$XDG_CACHE_HOME/jaxrail/jax``, else ``~/.cache/jaxrail/jax``.

Every program is cached, however small or fast to compile (JAX by default keeps only those that took over a
second to compile). The directory can be deleted at any time; it is refilled as programs are compiled. On a cluster
whose nodes have different CPUs, point ``JAXRAIL_CACHE_DIR`` at a node-local directory: compiled CPU code is
specific to the processor family.

The solvers (simulation, ensembles, linear critical speeds, contact tables, sweeps, design) are also kept as
traced programs, in ``exported/`` of the same directory (:class:`stored_jit`): for them a later process skips
tracing and lowering as well as compilation, which is most of a first call's time.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

__all__ = ["CACHE_ENV", "default_cache_dir", "cache_dir", "enable_compilation_cache", "stored_jit"]

CACHE_ENV = "JAXRAIL_CACHE_DIR"  #: environment variable that moves (a path) or disables (``0``/``off``) the cache
_OFF = frozenset({"0", "off", "false", "no", "none"})


def default_cache_dir() -> Path:
    """The per-user cache directory: ``$XDG_CACHE_HOME/jaxrail/jax``, else ``~/.cache/jaxrail/jax``."""
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(root) / "jaxrail" / "jax"


def cache_dir() -> Path | None:
    """The directory jaxrail would use from the environment (``None``: cache turned off by ``JAXRAIL_CACHE_DIR``)."""
    value = os.environ.get(CACHE_ENV)
    if value is None or value.strip() == "":
        return default_cache_dir()
    if value.strip().lower() in _OFF:
        return None
    return Path(os.path.expanduser(value.strip()))


def enable_compilation_cache(path: str | os.PathLike | None = None) -> str | None:
    """Turn on JAX's persistent compilation cache in ``path`` (default :func:`cache_dir`); returns the directory used.

    Returns ``None``, leaving JAX as it is, when the cache is turned off (``JAXRAIL_CACHE_DIR=off``) or the
    directory cannot be created (e.g. a read-only home). With no ``path`` and no ``JAXRAIL_CACHE_DIR``, a cache
    directory the user already gave JAX is kept. Every program is cached: the thresholds on compile time and entry
    size are set to zero.

    Example:
        >>> jr.core.cache.enable_compilation_cache("/tmp/jaxrail-cache")   # e.g. a node-local directory
    """
    import jax

    if path is None:
        own = jax.config.jax_compilation_cache_dir
        if own and os.environ.get(CACHE_ENV) is None:
            target = Path(own)
        else:
            target = cache_dir()
            if target is None:
                return None
    else:
        target = Path(path)
    try:
        target.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    jax.config.update("jax_compilation_cache_dir", str(target))
    jax.config.update("jax_persistent_cache_min_compile_time_secs", 0.0)
    jax.config.update("jax_persistent_cache_min_entry_size_bytes", -1)
    return str(target)


@functools.cache
def _source_digest() -> str:
    """Hash of the package's files (sources and data): a program stored by one version of jaxrail is not reused by
    another."""
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
            h.update(str(path.relative_to(root)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


@functools.cache
def _versions() -> str:
    import diffrax
    import equinox
    import jax
    import lineax
    import numpy
    import optimistix

    return "|".join(m.__version__ for m in (jax, equinox, diffrax, optimistix, lineax, numpy))


def _trace_settings() -> str:
    """Everything besides the function, its arguments and the sources that changes a traced program."""
    import equinox._errors as errors
    import jax

    return "|".join([_versions(), _source_digest(), jax.default_backend(), str(jax.config.jax_enable_x64),
                     str(jax.config.jax_numpy_dtype_promotion), str(jax.config.jax_default_matmul_precision),
                     str(getattr(errors, "EQX_ON_ERROR", None))])  # equinox's runtime checks: raise or NaN


# modules whose functions and classes a stored program may name: jaxrail (its sources are hashed into the key)
# and its pinned dependencies (their versions are); a user's own function or class could change under its name
_STORABLE_MODULES = frozenset({"jaxrail", "jax", "jaxlib", "equinox", "diffrax", "optimistix", "lineax", "numpy",
                               "builtins", "collections", "functools", "operator", "math", "enum", "types",
                               "copyreg"})
_MEMO_SIZE = 64  # stored programs kept in memory per function (the least recently used is dropped first)


class _NotStorable(Exception):
    pass


def _singleton_name(o):
    """``(module, name)`` when ``o`` is a field-less object that its class's module holds as a global (a sentinel
    such as a library's ``MISSING``, which must unpickle as that same object)."""
    import sys

    cls = type(o)
    mod_name = getattr(cls, "__module__", "") or ""
    if mod_name.split(".")[0] not in _STORABLE_MODULES or mod_name == "builtins" or getattr(o, "__dict__", None):
        return None
    module = sys.modules.get(mod_name)
    if module is None or getattr(cls, "__slots__", None):
        return None
    for name, value in vars(module).items():
        if value is o:
            return mod_name, name
    return None


def _module_attr(module: str, name: str):
    import importlib

    obj = importlib.import_module(module)
    for part in name.split("."):
        obj = getattr(obj, part)
    return obj


def _pickled(obj) -> bytes:
    """Pickle of the static part of a call or of its output; :class:`_NotStorable` if it names a function or class
    from outside :data:`_STORABLE_MODULES` or cannot be pickled (lambdas, local functions)."""
    import io
    import pickle
    import types

    class Pickler(pickle.Pickler):
        def reducer_override(self, o):
            if isinstance(o, (type, types.FunctionType, types.BuiltinFunctionType, types.MethodType)):
                module = getattr(o, "__module__", None) or ""
                if module.split(".")[0] not in _STORABLE_MODULES:
                    raise _NotStorable(f"{o!r} is defined in {module!r}")
                return NotImplemented
            name = _singleton_name(o)
            return NotImplemented if name is None else (_module_attr, name)

    buf = io.BytesIO()
    try:
        Pickler(buf, protocol=4).dump(obj)
    except _NotStorable:
        raise
    except Exception as err:
        raise _NotStorable(str(err)) from err
    return buf.getvalue()


def _weakly_typed(x):
    """``x`` as a weakly typed array (what a Python scalar gives): serialized programs do not keep weak types.
    JAX has no public function for this; without its internal one the array stays strongly typed (same values)."""
    try:
        from jax._src.lax.lax import _convert_element_type
    except ImportError:
        return x
    return _convert_element_type(x, x.dtype, weak_type=True)


def _merged(is_array, arrays, static):
    """The leaves of a call or an output: ``arrays`` in the places ``is_array`` marks, ``static`` elsewhere."""
    it = iter(arrays)
    return [next(it) if a else s for a, s in zip(is_array, static)]


class _Stored:
    """A program read back or just exported: ``jax.jit`` of the exported call, and how to rebuild its output."""

    def __init__(self, exported, out_tree, out_is_array, out_static, out_weak):
        import jax

        def call(*dynamic):
            return [_weakly_typed(x) if w else x for x, w in zip(exported.call(*dynamic), out_weak)]

        self.call = jax.jit(call)
        self.out_tree, self.out_is_array, self.out_static = out_tree, out_is_array, out_static

    def __call__(self, dynamic):
        import jax

        leaves = _merged(self.out_is_array, self.call(*dynamic), self.out_static)
        return jax.tree_util.tree_unflatten(self.out_tree, leaves)


class stored_jit:  # noqa: N801  (a decorator, named like the function decorators it stands for)
    """``equinox.filter_jit(fn)`` whose traced programs are also kept on disk for later processes.

    JAX's persistent compilation cache spares a later process the compilation of a program, not its tracing and
    lowering, which for a vehicle model's solvers take longer than the compilation. A call of a stored function
    with concrete arrays (no ``jax.jit``, ``vmap`` or ``grad`` around it) is traced once, exported
    (:mod:`jax.export`, serialized StableHLO) and written to ``exported/`` of the compilation cache directory; a
    later process making the same call (the same static arguments, arrays of the same shapes and dtypes) reads the
    program back instead of tracing it, and its compilation is then a persistent-cache hit. The stored program is
    the traced program: results are the same as ``filter_jit``'s.

    Plain ``filter_jit`` serves every other call: inside a transformation, with a static argument that is a
    user's own function or class (it cannot be identified by name: its code may change), for programs JAX cannot
    serialize (host callbacks), when the cache is turned off, and with more than one device.

    The key of a stored program holds the function's name, the static arguments, the arrays' shapes and dtypes,
    the versions of JAX and its libraries, the JAX settings that change tracing (64-bit mode, dtype promotion,
    matmul precision, equinox's check mode) and a hash of jaxrail's files. The files are pickles: like JAX's own
    cache, the directory must be writable by its user only.

    Example::

        @stored_jit
        def _solve(model, speed, t1): ...   # a module-level function of jaxrail
    """

    def __init__(self, fn):
        functools.update_wrapper(self, fn)
        self._fn = fn
        self._filter_jit = None  # made on first use, so that decorating imports nothing
        self._memo = {}

    def __reduce__(self):  # pickled (e.g. as a static argument of another stored function) by its name
        try:
            same = _module_attr(self.__module__, self.__qualname__) is self
        except Exception:
            same = False
        if not same:
            raise _NotStorable(f"{self.__qualname__} is not reachable by its name")
        return _module_attr, (self.__module__, self.__qualname__)

    def _plain(self, *args, **kwargs):
        if self._filter_jit is None:
            import equinox as eqx

            self._filter_jit = eqx.filter_jit(self._fn)
        return self._filter_jit(*args, **kwargs)

    def __call__(self, *args, **kwargs):
        import equinox as eqx
        import jax
        import numpy as np

        root = jax.config.jax_compilation_cache_dir
        if not root or jax.device_count() > 1:
            return self._plain(*args, **kwargs)
        leaves, treedef = jax.tree_util.tree_flatten((args, kwargs))
        is_array = tuple(map(eqx.is_array, leaves))  # filter_jit's split: arrays are traced, the rest is static
        dynamic = [x for x, a in zip(leaves, is_array) if a]
        if any(isinstance(x, jax.core.Tracer) for x in dynamic):
            return self._plain(*args, **kwargs)
        static = tuple(None if a else x for x, a in zip(leaves, is_array))
        avals = tuple(jax.ShapeDtypeStruct(np.shape(x), jax.dtypes.result_type(x),
                                           weak_type=bool(getattr(x, "weak_type", False))) for x in dynamic)
        key = (treedef, is_array, tuple(map(type, static)), static, avals, _trace_settings())
        try:
            stored = self._memo.pop(key, None)
        except TypeError:  # an unhashable static argument: filter_jit explains
            return self._plain(*args, **kwargs)
        if stored is None:
            stored = self._load_or_export(Path(root), treedef, is_array, static, avals)
            if len(self._memo) >= _MEMO_SIZE:
                self._memo.pop(next(iter(self._memo)))
        self._memo[key] = stored  # most recently used last
        if stored is False:
            return self._plain(*args, **kwargs)
        return stored(dynamic)

    def _load_or_export(self, root: Path, treedef, is_array, static, avals):
        """The stored program of this call (read back, or traced and written now), or False: use filter_jit."""
        import pickle

        import equinox as eqx
        import jax

        try:
            blob = _pickled((self.__module__, self.__qualname__, treedef, is_array, static))
        except _NotStorable:
            return False
        key = hashlib.sha256(b"|".join([blob, repr(avals).encode(), _trace_settings().encode()])).hexdigest()[:32]
        path = root / "exported" / f"{self.__name__.strip('<>')}-{key}.jaxfn"
        if path.is_file():
            try:
                data = pickle.loads(path.read_bytes())
                if data is None:  # found before not to be storable
                    return False
                return _Stored(jax.export.deserialize(bytearray(data["exported"])), data["out_tree"],
                               data["out_is_array"], data["out_static"], data["out_weak"])
            except Exception:  # unreadable, or from an incompatible JAX: export again
                pass
        out = {}

        def flat(*dyn):
            args, kwargs = jax.tree_util.tree_unflatten(treedef, _merged(is_array, dyn, static))
            leaves, out["out_tree"] = jax.tree_util.tree_flatten(self._fn(*args, **kwargs))
            out["out_is_array"] = tuple(map(eqx.is_array, leaves))
            out["out_static"] = tuple(None if a else x for x, a in zip(leaves, out["out_is_array"]))
            arrays = [x for x, a in zip(leaves, out["out_is_array"]) if a]
            out["out_weak"] = tuple(bool(getattr(x, "weak_type", False)) for x in arrays)
            return arrays

        try:
            exported = jax.export.export(jax.jit(flat))(*avals)
            payload = _pickled(dict(exported=exported.serialize(), **out))
            back = pickle.loads(payload)  # the output structure must come back equal
            if back["out_tree"] != out["out_tree"] or back["out_static"] != out["out_static"]:
                raise _NotStorable("the output does not survive pickling")
        except Exception:  # not storable, host callbacks, or an error of the function: filter_jit (and its error)
            _write_atomic(path, pickle.dumps(None))
            return False
        _write_atomic(path, payload)
        # run what later processes will read back: the same program for the compilation cache (an Exported made in
        # this process lowers to a slightly different module than its serialized copy)
        return _Stored(jax.export.deserialize(bytearray(back["exported"])), out["out_tree"], out["out_is_array"],
                       out["out_static"], out["out_weak"])


def _write_atomic(path: Path, data: bytes) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:  # a read-only cache: the program is traced again next time
        pass
