"""Parameter sweeps: evaluate any jaxrail function over a grid or a list of parameter sets, in chunks.

``sweep(fn, p0, axes)`` replaces the named quantities of the parameter PyTree ``p0`` (fields such as ``"C"`` or
``"rho0_wheel"``, or derived names such as ``"semi_wheelbase"``, see :func:`jaxrail.set_param`) by the values of
each point and evaluates ``fn(p)``; an axis whose name is not a parameter of ``p0`` is passed to ``fn`` as a
keyword argument (``"V"`` for :func:`jaxrail.lateral_eigenvalues`). The points are processed in chunks of fixed
size by one compiled ``vmap`` (one compilation per sweep), so device memory is set by the chunk, not by the sweep;
the parameter grid is never materialised (each chunk computes its own coordinates from the flat index), and with
``store=DIR`` the results stream to standard ``.npy`` files so host memory stays flat too.

Scale-out: the batch axis of each chunk is sharded over ``devices`` with a 1-D :func:`jax.make_mesh`; the same
code runs on one CPU, on the CPU cores exposed as devices (``XLA_FLAGS=--xla_force_host_platform_device_count=N``),
on several GPUs, or on several hosts after :func:`jax.distributed.initialize` (every process computes the same
chunk coordinates, feeds its addressable shards and gathers the result). Each point is computed by the same
elementwise program whatever the sharding, so sharded and single-device sweeps agree to the last bit.

Failed points are marked in ``status`` (codes of :class:`jaxrail.RESULT`), never dropped: NaN outputs
(``nonfinite``), a user ``failed`` predicate (``failed``; e.g. a diffrax result code), or a chunk that raised
(``error``: its points are marked, the sweep goes on).
"""

from __future__ import annotations

import math
import os
import time
import warnings
from collections.abc import Callable, Mapping, Sequence

import jax
import jax.numpy as jnp
import numpy as np

from ..core.runtime import stored_jit
from ..core.results import RESULT
from .params import _check_name, param_names, set_param
from .progress import progress_bar
from .result import SweepResult, load_sweep
from .storage import ArrayWriter, NpyWriter, fill_value, write_meta

__all__ = ["sweep"]


def _leaf_names(tree) -> list[str]:
    paths = jax.tree_util.tree_flatten_with_path(tree)[0]
    if len(paths) == 1 and not paths[0][0]:
        return ["value"]
    names = []
    for path, _ in paths:
        parts = []
        for k in path:
            for attr in ("name", "key", "idx"):
                if hasattr(k, attr):
                    parts.append(str(getattr(k, attr)))
                    break
        names.append(".".join(parts))
    return names


def _resolve_devices(devices):
    if devices is None:
        return jax.devices()
    if isinstance(devices, int):
        if devices < 1 or devices > len(jax.devices()):
            raise ValueError(f"sweep: devices={devices}, but {len(jax.devices())} device(s) are available.")
        return jax.devices()[:devices]
    devices = list(devices)
    if not devices:
        raise ValueError("sweep: devices is empty.")
    return devices


@stored_jit
def _evaluate(fn, p0, names, keyword, coords, failed):
    def one(x):
        p = p0
        kwargs = {}
        for j, name in enumerate(names):
            if name in keyword:
                kwargs[name] = x[j]
            else:
                p = set_param(p, name, x[j])
        out = fn(p, **kwargs)
        leaves = jax.tree_util.tree_leaves(out)
        nan = jnp.zeros((), bool)
        for leaf in leaves:
            leaf = jnp.asarray(leaf)
            nan = nan | jnp.any(jnp.isnan(leaf))
        status = jnp.where(nan, RESULT.nonfinite, RESULT.ok)
        if failed is not None:
            status = jnp.where(jnp.asarray(failed(out), bool), RESULT.failed, status)
        return out, status.astype(jnp.int8)

    return jax.vmap(one)(coords)


def sweep(
    fn: Callable,
    p0,
    axes: Mapping[str, Sequence[float]],
    *,
    grid: bool = True,
    chunk: int = 65536,
    devices=None,
    progress: bool | None = None,
    failed: Callable | None = None,
    store: str | None = None,
) -> SweepResult:
    """Evaluate ``fn`` over a grid (or a list) of parameter sets, in chunks, sharded over ``devices``.

    Args:
        fn: a jaxrail function of the parameters, ``fn(p, **extra) -> array or PyTree of arrays``
            (e.g. :func:`jaxrail.critical_speed` on a :class:`~jaxrail.LinearLateral`,
            :func:`jaxrail.critical_speed_physical` on a :class:`~jaxrail.Vehicle`, or a lambda).
        p0: the nominal parameter Module; quantities not swept keep its values.
        axes: ``{name: 1-D values}``. A name is a parameter of ``p0`` (see :func:`jaxrail.set_param`) or, if not,
            a keyword argument of ``fn`` (``"V"``).
        grid: ``True``: the outer product of the axes (first axis slowest, like ``np.meshgrid(indexing="ij")``);
            ``False``: a list of points, every axis of the same length.
        chunk: points per compiled call (rounded up to a multiple of the device count). Memory scales with it.
        devices: ``None`` (all of ``jax.devices()``), a count, or a list of devices to shard each chunk over.
        progress: show a progress bar on stderr (default: when there are more than 4 chunks).
        failed: optional predicate ``failed(out) -> bool`` marking points as ``RESULT.failed``.
        store: a directory to stream the results to (``.npy`` files, see :meth:`SweepResult.save`); the returned
            result then reads them memory-mapped, so host memory does not grow with the sweep.

    Returns:
        :class:`SweepResult` with the values, their coordinates and a status per point.

    Raises:
        ValueError: for an unknown axis name, an axis that is not 1-D and finite, unequal lengths with
            ``grid=False``, or a bad ``chunk``/``devices``; before anything is computed.

    Example:
        >>> p = jr.examples.two_axle()
        >>> res = jr.sweep(jr.critical_speed_physical, p, {"rho0_wheel": np.linspace(0.35, 0.8, 40),
        ...                                                 "gamma0": np.linspace(0.02, 0.08, 30)})
        >>> res.values.shape    # (40, 30), m/s
    """
    if not axes:
        raise ValueError("sweep: give at least one axis, e.g. {'C': np.linspace(0.1, 1, 50)}.")
    fields = set(param_names(p0))
    names = tuple(axes)
    for n in names:
        if "." in n:
            _check_name(p0, n)  # a dotted path into a nested Module: must exist
    keyword = tuple(n for n in names if n not in fields and "." not in n)
    for n in keyword:
        if n in ("V", "speed") or _accepts_keyword(fn, n):
            continue
        raise ValueError(
            f"sweep: axis {n!r} is neither a parameter of {type(p0).__name__} (valid: {sorted(fields)}) nor a "
            f"keyword argument of {getattr(fn, '__name__', fn)!r}."
        )
    coords = {}
    for n, v in axes.items():
        v = np.asarray(v, dtype=float)
        if v.ndim != 1 or v.size == 0:
            raise ValueError(f"sweep: axis {n!r} must be a non-empty 1-D array of values, got shape {v.shape}.")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"sweep: axis {n!r} holds non-finite values; give finite coordinates.")
        coords[n] = v
    if grid:
        shape = tuple(len(v) for v in coords.values())
    else:
        lengths = {len(v) for v in coords.values()}
        if len(lengths) != 1:
            raise ValueError(f"sweep: with grid=False every axis must have the same length, got "
                             f"{ {k: len(v) for k, v in coords.items()} }.")
        shape = (lengths.pop(),)
    total = math.prod(shape)
    if int(chunk) < 1:
        raise ValueError(f"sweep: chunk must be >= 1, got {chunk}.")
    devs = _resolve_devices(devices)
    ndev = len(devs)
    size = min(int(chunk), total)
    size = -(-size // ndev) * ndev
    sharding = None
    if ndev > 1:
        axis_type = getattr(jax.sharding, "AxisType", None)  # JAX >= 0.6; older meshes are Auto already
        kw = {"axis_types": (axis_type.Auto,)} if axis_type is not None else {}
        mesh = jax.sharding.Mesh(np.array(devs), ("batch",), **kw)
        sharding = jax.sharding.NamedSharding(mesh, jax.sharding.PartitionSpec("batch"))
    axis_values = list(coords.values())

    def chunk_coords(start):
        idx = np.minimum(np.arange(start, start + size), total - 1)  # pad the last chunk with its last point
        if grid:
            sub = np.unravel_index(idx, shape)
            return np.stack([ax[i] for ax, i in zip(axis_values, sub)], axis=-1)
        return np.stack([ax[idx] for ax in axis_values], axis=-1)

    def to_device(x):
        if sharding is None:
            return jax.device_put(x, devs[0])
        return jax.make_array_from_callback(x.shape, sharding, lambda index: x[index])

    def to_host(x):
        if jax.process_count() > 1:
            from jax.experimental import multihost_utils

            return np.asarray(multihost_utils.process_allgather(x, tiled=True))
        return np.asarray(x)

    # output structure and names from one abstract evaluation (no compute)
    out_struct = jax.eval_shape(lambda c: _evaluate(fn, p0, names, keyword, c, failed),
                                jnp.zeros((size, len(names))))[0]
    leaf_structs = jax.tree_util.tree_leaves(out_struct)
    out_names = _leaf_names(out_struct)
    if store is not None:
        os.makedirs(store, exist_ok=True)
        writers = [NpyWriter(os.path.join(store, f"{k}.npy"), shape, s.shape[1:], s.dtype)
                   for k, s in zip(out_names, leaf_structs)]
        status_w = NpyWriter(os.path.join(store, "status.npy"), shape, (), np.int8)
    else:
        writers = [ArrayWriter(total, s.shape[1:], s.dtype) for s in leaf_structs]
        status_w = ArrayWriter(total, (), np.int8)

    n_chunks = -(-total // size)
    show = progress if progress is not None else n_chunks > 4
    bar = progress_bar(total, show, f"sweep {getattr(fn, '__name__', 'fn')}")
    t0 = time.perf_counter()
    n_error = 0
    for k in range(n_chunks):
        start = k * size
        m = min(size, total - start)
        try:
            out, status = _evaluate(fn, p0, names, keyword, to_device(chunk_coords(start)), failed)
            leaves = [to_host(x)[:m] for x in jax.tree_util.tree_leaves(out)]
            status = to_host(status)[:m]
        except Exception as err:  # keep the sweep going; mark the chunk
            n_error += 1
            if n_error == 1:
                warnings.warn(f"sweep: chunk {k} (points {start}..{start + m - 1}) raised {err!r}; its points are "
                              "marked RESULT.error and the sweep goes on.", stacklevel=2)
            leaves = [np.full((m,) + s.shape[1:], fill_value(s.dtype), s.dtype) for s in leaf_structs]
            status = np.full((m,), RESULT.error, np.int8)
        for w, x in zip(writers, leaves):
            w.write(start, x)
        status_w.write(start, status)
        bar.update(m)
    bar.close()
    wall = time.perf_counter() - t0
    meta = {"function": getattr(fn, "__name__", repr(fn)), "chunk": size, "devices": [str(d) for d in devs],
            "wall_seconds": wall, "points": total, "jaxrail_version": _version()}
    if store is not None:
        write_meta(store, meta, grid=grid, axes=list(coords), outputs=out_names)
        np.savez(os.path.join(store, "axes.npz"), **coords)
        return load_sweep(store)
    data = {k: w.array.reshape(shape + w.array.shape[1:]) for k, w in zip(out_names, writers)}
    return SweepResult(coords, grid, data, status_w.array.reshape(shape), meta)


def _accepts_keyword(fn, name):
    import inspect

    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return True
    return name in sig.parameters or any(p.kind is p.VAR_KEYWORD for p in sig.parameters.values())


def _version():
    from ..core.version import __version__

    return __version__
