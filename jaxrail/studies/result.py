"""The result of a sweep: values labelled by their axes, a result code per point, and its files.

Status codes are those of the one enumeration :class:`jaxrail.RESULT`: a sweep produces ``ok``, ``nonfinite`` (a NaN
output), ``failed`` (the user's ``failed=`` predicate) and ``error`` (the chunk raised).
"""

from __future__ import annotations

import json

import numpy as np

from ..core.results import RESULT, deprecated_aliases
from .storage import read_directory, write_directory

__all__ = ["SweepResult", "load_sweep"]


class _STATUS:
    """The :class:`~jaxrail.RESULT` codes a sweep puts in ``SweepResult.status`` (int8), under their old sweep names
    (deprecated: ``STATUS``): ``STATUS.nan == RESULT.nonfinite``.
    """

    ok = RESULT.ok  #: finite or +-inf output (``inf``: stable at every speed; ``0``: unstable at vanishing speed)
    nan = RESULT.nonfinite  #: some output is NaN (e.g. a parameter set outside the model's validity)
    failed = RESULT.failed  #: the user's ``failed`` predicate is true (e.g. a solver result code)
    error = RESULT.error  #: the chunk holding this point raised; its values are NaN
    names = RESULT.names


class SweepResult:
    """Values of a sweep labelled by their axes.

    Attributes:
        axes: ``{name: coordinates}`` (1-D numpy arrays), in order.
        grid: ``True`` for an outer-product grid (values shaped ``(len(ax1), len(ax2), ...) + output shape``),
            ``False`` for a list of points (values shaped ``(n,) + output shape``; every axis then has length n).
        data: ``{output name: array}``; a function returning one array gives the single name ``"value"``.
        status: int8 array of result codes (:class:`~jaxrail.RESULT`: ``ok``, ``nonfinite``, ``failed``,
            ``error``), shaped like the points.
        meta: what ran (function, chunk, devices, wall time).

    ``result.values`` is the single output (or ``result["speed"]`` one of several); ``result.ok`` the mask of good
    points; ``result.save(path)`` / :func:`load_sweep` round-trip through ``.npz`` (or a directory of ``.npy``);
    ``result.to_xarray()`` gives an ``xarray.Dataset`` when xarray is installed.
    """

    def __init__(self, axes, grid, data, status, meta):
        self.axes = dict(axes)
        self.grid = bool(grid)
        self.data = dict(data)
        self.status = status
        self.meta = dict(meta)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(self.axes) if self.grid else ("point",)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.status.shape

    @property
    def values(self):
        if len(self.data) != 1:
            raise AttributeError(f"this sweep has several outputs {list(self.data)}; use result[name].")
        return next(iter(self.data.values()))

    def __getitem__(self, name):
        return self.data[name]

    @property
    def ok(self) -> np.ndarray:
        return np.asarray(self.status) == RESULT.ok

    @property
    def n_failed(self) -> int:
        return int(np.sum(~self.ok))

    def coordinates(self) -> dict[str, np.ndarray]:
        """Coordinates of every point, broadcast to the points' shape (``np.meshgrid`` with ``indexing="ij"``)."""
        if not self.grid:
            return dict(self.axes)
        mesh = np.meshgrid(*self.axes.values(), indexing="ij")
        return dict(zip(self.axes, mesh))

    def __repr__(self):
        from ..core.display import quantity, results_summary

        # units of the outputs of jaxrail's own speed functions; other functions' outputs are shown without one
        units = {"critical_speed_physical": "m/s", "critical_speed": "[W]"}
        unit = units.get(self.meta.get("function"), "")
        axes = ", ".join(f"{k}[{len(v)}] {quantity(v)}" for k, v in self.axes.items())
        outputs = "; ".join(f"{name} {quantity(np.asarray(v)[self.ok] if self.ok.any() else v, unit)}"
                            for name, v in self.data.items() if np.asarray(v).dtype.kind in "fiu")
        wall = self.meta.get("wall_seconds")
        tail = f", {wall:.3g} s" if isinstance(wall, (int, float)) else ""
        return (f"SweepResult({self.meta.get('function', 'function')} over {'a grid' if self.grid else 'points'} "
                f"{axes}: {outputs or list(self.data)}; {self.status.size} points: "
                f"{results_summary(self.status)}{tail})")

    def save(self, path: str) -> None:
        """Write to ``path``: one ``.npz`` file if the name ends with ``.npz``, else a directory of ``.npy`` files
        (``axes.npz``, ``status.npy``, ``<output>.npy``, ``meta.json``). Both are read by :func:`load_sweep`."""
        if str(path).endswith(".npz"):
            meta = json.dumps({**self.meta, "grid": self.grid, "axes": list(self.axes), "outputs": list(self.data)})
            arrays = {f"axis:{k}": v for k, v in self.axes.items()}
            arrays.update({f"out:{k}": np.asarray(v) for k, v in self.data.items()})
            np.savez(path, status=np.asarray(self.status), meta=np.array(meta), **arrays)
            return
        write_directory(str(path), self.axes, self.status, self.data, self.meta, self.grid)

    def to_xarray(self):
        """An ``xarray.Dataset`` with the axes as coordinates (needs ``pip install xarray``)."""
        import xarray as xr

        dims = self.dims
        coords = self.axes if self.grid else {k: ("point", v) for k, v in self.axes.items()}
        data_vars = {}
        for k, v in self.data.items():
            v = np.asarray(v)
            extra = tuple(f"{k}_dim{i}" for i in range(v.ndim - len(dims)))
            data_vars[k] = (dims + extra, v)
        data_vars["status"] = (dims, np.asarray(self.status))
        return xr.Dataset(data_vars, coords=coords, attrs={k: str(v) for k, v in self.meta.items()})


def load_sweep(path: str) -> SweepResult:
    """Read a :class:`SweepResult` written by :meth:`SweepResult.save` or streamed by ``sweep(..., store=path)``.

    Raises:
        ValueError: if ``path`` is not a saved sweep.
    """
    try:
        if str(path).endswith(".npz"):
            with np.load(path) as z:
                meta = json.loads(str(z["meta"]))
                axes = {k: z[f"axis:{k}"] for k in meta["axes"]}
                data = {k: z[f"out:{k}"] for k in meta["outputs"]}
                status = z["status"]
        else:
            axes, status, data, meta = read_directory(str(path))
    except (OSError, KeyError, ValueError) as err:
        raise ValueError(f"load_sweep: {path!r} is not a saved jaxrail sweep ({err}).") from None
    grid = meta.pop("grid")
    meta.pop("axes"), meta.pop("outputs")
    return SweepResult(axes, grid, data, status, meta)


__getattr__ = deprecated_aliases(__name__, STATUS=(_STATUS, "jaxrail.RESULT (STATUS.nan is RESULT.nonfinite)"))
