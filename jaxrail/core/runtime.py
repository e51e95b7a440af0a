"""jaxrail's runtime settings, in one module: float64, XLA's CPU flags, JAX's persistent compilation cache, and the
solvers' stored programs (:class:`stored_jit`).

``import jaxrail`` calls :func:`setup`, which in this order

1. adds :data:`CPU_FLAGS` to ``XLA_FLAGS`` (:func:`apply_xla_defaults`): XLA's element-wise CPU emitters, which
   compile jaxrail's many small kernels faster with the same results to round-off. It takes effect only if JAX has
   not yet created its CPU backend, so import jaxrail before the first JAX computation; a setting of the same flag
   already in ``XLA_FLAGS`` is kept, and ``JAXRAIL_XLA_DEFAULTS=off`` (or ``0``, ``false``, ``no``, ``none``) adds
   nothing. GPU compilation is unchanged;
2. switches JAX to float64 (:func:`enable_x64`): eigenvalues, Sturm sequences and critical speeds need it;
3. turns on JAX's persistent compilation cache (:func:`enable_compilation_cache`), so that a repeated command or a
   rerun notebook reuses the compiled code. It must happen before the first compilation of the process.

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
tracing and lowering as well as compilation. ``docs/performance.md`` has the measurements behind these defaults.

Two things here need another package's private API, because neither package has a public one; both live in the
section *Private APIs* at the end of this module, each guarded (without it jaxrail still runs, slower or with
strongly typed outputs) and checked by ``tests/test_runtime.py``, which fails when it disappears:

- :func:`checks_as_nan`: equinox's check mode (``EQX_ON_ERROR``) for the duration of a trace;
- the weak type of a stored program's outputs (JAX's internal ``_convert_element_type``).

``jaxrail.core.cache`` and ``jaxrail.core.xla`` are other names of this module.

Example:
    >>> import os; os.environ["JAXRAIL_CACHE_DIR"] = "/tmp/jaxrail-cache"   # before importing jaxrail
    >>> import jaxrail as jr
    >>> jr.core.runtime.cache_dir()
    PosixPath('/tmp/jaxrail-cache')
"""

from __future__ import annotations

import contextlib
import functools
import hashlib
import os
from pathlib import Path

__all__ = ["setup", "XLA_ENV", "CPU_FLAGS", "apply_xla_defaults", "enable_x64", "CACHE_ENV", "default_cache_dir",
           "cache_dir", "enable_compilation_cache", "stored_jit", "padded_length", "checks_as_nan", "private_apis"]

_OFF = frozenset({"0", "off", "false", "no", "none"})


def setup() -> None:
    """What ``import jaxrail`` does: XLA flags (before JAX's CPU backend starts), float64, the compilation cache."""
    apply_xla_defaults()
    enable_x64()
    enable_compilation_cache()


# ---------------------------------------------------------------------------------------------------------------
# XLA flags

XLA_ENV = "JAXRAIL_XLA_DEFAULTS"  #: environment variable that turns jaxrail's XLA flags off (``off``/``0``)
#: the flags ``import jaxrail`` adds to ``XLA_FLAGS``: XLA's element-wise CPU emitters (faster compilation), and its
#: plain scheduler, which does not reorder independent LAPACK calls to run at once (jaxlib's batched LAPACK kernels
#: share the CPU thread pool, and two of them at once can wait on each other forever)
CPU_FLAGS = ("--xla_cpu_use_fusion_emitters=false", "--xla_cpu_enable_concurrency_optimized_scheduler=false")


def apply_xla_defaults() -> tuple[str, ...]:
    """Add :data:`CPU_FLAGS` to the ``XLA_FLAGS`` environment variable; returns the flags added.

    A flag whose name ``XLA_FLAGS`` already sets is skipped, and nothing is added when ``JAXRAIL_XLA_DEFAULTS`` is
    ``off``. Called by ``import jaxrail``; effective for a CPU backend that JAX creates afterwards.

    Example:
        >>> import os; os.environ["JAXRAIL_XLA_DEFAULTS"] = "off"   # before importing jaxrail: XLA's defaults
    """
    if os.environ.get(XLA_ENV, "").strip().lower() in _OFF:
        return ()
    current = os.environ.get("XLA_FLAGS", "")
    names = {tok.split("=", 1)[0] for tok in current.split()}
    added = tuple(f for f in CPU_FLAGS if f.split("=", 1)[0] not in names)
    if added:
        os.environ["XLA_FLAGS"] = " ".join([current.strip(), *added]).strip()
    return added


# ---------------------------------------------------------------------------------------------------------------
# float64


def enable_x64() -> None:
    """Switch JAX to 64-bit floats and integers (``jax_enable_x64``); called by ``import jaxrail``."""
    import jax

    jax.config.update("jax_enable_x64", True)


# ---------------------------------------------------------------------------------------------------------------
# the persistent compilation cache

CACHE_ENV = "JAXRAIL_CACHE_DIR"  #: environment variable that moves (a path) or disables (``0``/``off``) the cache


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
        >>> jr.core.runtime.enable_compilation_cache("/tmp/jaxrail-cache")   # e.g. a node-local directory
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


# ---------------------------------------------------------------------------------------------------------------
# stored programs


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
    import jax

    return "|".join([_versions(), _source_digest(), jax.default_backend(), str(jax.config.jax_enable_x64),
                     str(jax.config.jax_numpy_dtype_promotion), str(jax.config.jax_default_matmul_precision),
                     str(_equinox_check_mode())])  # equinox's runtime checks: raise or NaN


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
    Without JAX's internal converter (:func:`private_apis`) the array stays strongly typed, with the same values."""
    convert = _jax_weak_converter()
    return x if convert is None else convert(x, x.dtype, weak_type=True)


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


def padded_length(n: int, minimum: int = 8) -> int:
    """The batch length a compiled program is built for when ``n`` items are padded to it: the next power of two,
    at least ``minimum``. Padding a batch axis to it lets one program serve every ``n`` up to that length.

    Example:
        >>> [padded_length(n) for n in (1, 8, 9, 66)]
        [8, 8, 16, 128]
    """
    return max(int(minimum), 1 << max(int(n) - 1, 0).bit_length())


def _write_atomic(path: Path, data: bytes) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".tmp{os.getpid()}")
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError:  # a read-only cache: the program is traced again next time
        pass


# ---------------------------------------------------------------------------------------------------------------
# Private APIs: the only two places where jaxrail reaches into another package, each guarded. Neither package has
# a public way to do these things; tests/test_runtime.py fails when one disappears, so that an upgrade says so.


@functools.cache
def _jax_weak_converter():
    """JAX's internal ``_convert_element_type(x, dtype, weak_type=True)``, or ``None`` where it is gone.

    JAX has no public function that marks an array as weakly typed (``jax.lax.convert_element_type`` always makes
    it strong), and ``jax.export`` does not keep weak types: a stored program's outputs get theirs back with it.
    """
    try:
        from jax._src.lax.lax import _convert_element_type
    except ImportError:
        return None
    return _convert_element_type


def _equinox_errors():
    """equinox's module that holds the check mode it reads at trace time (``EQX_ON_ERROR``), or ``None``."""
    try:
        import equinox._errors as errors
    except ImportError:
        return None
    return errors if isinstance(getattr(errors, "EQX_ON_ERROR", None), str) else None


def _equinox_check_mode() -> str | None:
    """The mode of equinox's runtime checks that a trace made now would use (``"raise"``, ``"nan"``, ...)."""
    errors = _equinox_errors()
    return None if errors is None else errors.EQX_ON_ERROR


@contextlib.contextmanager
def checks_as_nan():
    """Trace with equinox's runtime checks (``eqx.error_if``) giving NaN instead of a host callback.

    diffrax checks its inputs with ``eqx.error_if`` (``SaveAt(ts=...)`` increasing and inside ``[t0, t1]``,
    ``(t1 - t0) dt0 >= 0``); with a traced ``t1`` each check becomes a host callback, and neither JAX's persistent
    compilation cache nor :class:`stored_jit` keeps a program with host callbacks, so every new process would
    trace and compile the solve again. A caller that builds valid inputs by construction traces inside this
    context: a check that still fires gives NaN, which the caller turns into a result code (a simulation reports
    ``RESULT.nonfinite``).

    equinox has no public switch for this: its check mode is the environment variable ``EQX_ON_ERROR``, read
    once when equinox is imported (for the whole process, the user's own checks included). This context sets
    equinox's module-level copy of it for the duration of a trace and restores it after; where that copy is gone,
    nothing changes (the programs are then traced and compiled in every process). Not thread-safe: traces made in
    other threads meanwhile see the same mode. equinox keeps one trace of each check per shape whatever the mode,
    so a check traced earlier in the process outside this context, on arrays of the same shapes, keeps its callback.

    Example::

        with checks_as_nan():
            out = _solve_stored(model, ...)   # traced (or read back) without host callbacks
    """
    errors = _equinox_errors()
    if errors is None:
        yield
        return
    old = errors.EQX_ON_ERROR
    errors.EQX_ON_ERROR = "nan"
    try:
        yield
    finally:
        errors.EQX_ON_ERROR = old


def private_apis() -> dict[str, bool]:
    """Which of the other packages' private APIs that jaxrail uses are there (all ``True`` on a supported install).

    ``"jax weak-type converter"``: weak types of stored programs' outputs; ``"equinox check mode"``:
    :func:`checks_as_nan`.
    """
    return {"jax weak-type converter": _jax_weak_converter() is not None,
            "equinox check mode": _equinox_errors() is not None}
