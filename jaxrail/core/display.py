"""Readable summaries of results for ``__repr__``: a value with its unit, or the range of a batch of values.

Used by the result classes (critical modes, hunting modes, simulations, sweeps) so that printing one shows numbers
and units, not array shapes. Traced values (inside ``jit``/``vmap``) cannot be shown: :func:`concrete` says
whether they can, and the classes then fall back to the structural repr.
"""

from __future__ import annotations

import numpy as np

from .checks import is_concrete
from .results import results_summary as results_summary  # the words come from results.result_name

__all__ = ["concrete", "quantity", "results_summary", "batch_size"]


def concrete(*xs) -> bool:
    """True when every leaf of ``xs`` has a value that can be printed (no tracer)."""
    return is_concrete(*xs)


def batch_size(x) -> int | None:
    """Number of values of ``x`` (``None`` for a single value)."""
    a = np.asarray(x)
    return None if a.size == 1 else int(a.size)


def quantity(x, unit: str = "", fmt: str = ".4g", scale: float = 1.0) -> str:
    """``"1.234 Hz"`` for one value; ``"1.2 .. 3.4 Hz"`` (finite range, with the count of non-finite) for several.

    ``scale`` multiplies the values first (e.g. 1e3 to show metres as mm with ``unit="mm"``).
    """
    a = np.asarray(x, dtype=float) * scale
    tail = f" {unit}" if unit else ""
    if a.size == 1:
        v = float(a.reshape(()))
        return f"{v:{fmt}}{tail}" if np.isfinite(v) else f"{v}{tail}"
    finite = a[np.isfinite(a)]
    other = a.size - finite.size
    if finite.size == 0:
        return f"none finite ({a.size} values)"
    lo, hi = f"{finite.min():{fmt}}", f"{finite.max():{fmt}}"
    text = f"{lo}{tail}" if lo == hi else f"{lo} .. {hi}{tail}"
    if other:
        kinds = sorted({str(v) for v in a[~np.isfinite(a)]})
        text += f" ({other} {'/'.join(kinds)})"
    return text
