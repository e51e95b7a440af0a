"""The ``repr`` of a vehicle: every field of its table with its value and unit, not array shapes.

A per-axle field equal on all axles shows one number, a batch (leaves with leading axes, e.g. from ``jax.vmap``)
the range of its values; a traced vehicle (inside ``jit``/``vmap``) keeps equinox's structural repr.
"""

from __future__ import annotations

import textwrap

import equinox as eqx
import numpy as np

from ..core.checks import is_concrete

__all__ = ["vehicle_repr", "format_value"]


def _number(v: float) -> str:
    return f"{v:.6g}"


def format_value(x, unit: str, ndim: int, *, as_list: bool = False) -> str:
    """``"20000 kg"``, ``"[4.5, -4.5] m"`` (per axle), ``"0.4 .. 0.9 m (3 values)"`` (a batch).

    ``ndim``: the dimensions of one vehicle's value (0: one number, 1: per axle); a per-axle value equal on all
    axles shows one number unless ``as_list``.
    """
    a = np.asarray(x, dtype=float)
    tail = "" if unit == "-" else f" {unit}"
    if a.ndim > ndim:  # a batch: the range of the values
        lo, hi = np.nanmin(a), np.nanmax(a)
        text = _number(lo) if lo == hi else f"{_number(lo)} .. {_number(hi)}"
        return f"{text}{tail} ({a.size} values)"
    if a.ndim == 1 and (as_list or a.size == 0 or np.any(a != a[0])):
        return "[" + ", ".join(_number(float(v)) for v in a) + "]" + tail
    return _number(float(a.ravel()[0])) + tail


def vehicle_repr(vehicle, table: dict, *, first: str | None = None) -> str:
    """``Name(field=value unit, ...)`` over ``table``, wrapped at 110 characters; ``first`` (e.g. a nested
    vehicle's repr) on its own lines ahead of the fields. A traced vehicle keeps the structural repr."""
    if not is_concrete(vehicle):
        return eqx.tree_pformat(vehicle)
    lines, line = [], ""
    for name, f in table.items():
        item = f"{name}=" + format_value(getattr(vehicle, name), f.unit, 0 if f.shape == "one" else 1,
                                         as_list=f.shape == "list")
        if line and len(line) + len(item) + 2 > 108:
            lines.append(line + ",")
            line = item
        else:
            line = f"{line}, {item}" if line else item
    lines.append(line)
    head = "" if first is None else textwrap.indent(first, "  ") + ",\n"
    return f"{type(vehicle).__name__}(\n{head}" + textwrap.indent("\n".join(lines), "  ") + ")"
