"""The S1002 wheel profile (EN 13715), analytic definition.

Piecewise polynomials and circle arcs in the DLR formulation (H. Netter), as listed in
``jaxrail/data/profiles/README.md``; ``S`` [mm] from the tape circle, positive toward the field side, result the
tread height (radius increase) [mm]. It agrees with the Manchester benchmark file ``MBench_S1002_v3.prw``
(with ``S = −y_file``) to a few µm (tests/test_profiles.py).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from .base import AbstractWheelProfile

__all__ = ["S1002", "s1002"]

# Section boundaries in mm (field side first): A | B | C | D | E | F | G | H
_BOUNDS = (32.15796, -26.0, -35.0, -38.426669071, -39.764473993, -49.662510381, -62.764705882)
_B = (0.0, -3.358537058e-2, 1.565681624e-3, -2.810427944e-5, 5.844240864e-8, -1.562379023e-8, 5.309217349e-15,
      -5.957839843e-12, 2.646656573e-13)
_C = (4.320221063e3, 1.038384026e3, 1.065501873e2, 6.051367875, 2.054332446e-1, 4.169739389e-3, 4.687195829e-5,
      2.252755540e-7)


def _pad(c):
    return tuple(c) + (0.0,) * (9 - len(c))


# One row per section A…H: polynomial coefficients (ascending powers of S) plus an optional circle arc
# ``sign · sqrt(R² − (S − c)²)``; a section is selected by counting the boundaries above S.
_POLY = np.array([
    _pad((1.364323640, -0.066666667)),
    _pad(_B),
    _pad(tuple(-c for c in _C)),
    _pad((16.446,)),
    _pad((-93.576667419, -2.747477419)),
    _pad((8.834924130,)),
    _pad((16.0,)),
    _pad((9.519259302,)),
])
_ARC = np.array([  # sign, R, centre
    (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (-1.0, 13.0, -26.210665), (0.0, 1.0, 0.0),
    (1.0, 20.0, -58.558326413), (1.0, 12.0, -55.0), (1.0, 20.5, -49.5),
])


def _sqrt_pos(x):
    # double-where: finite value and gradient where the argument reaches 0 (the flange back, S = −70 mm)
    ok = x > 1e-12
    return jnp.where(ok, jnp.sqrt(jnp.where(ok, x, 1.0)), 0.0)


@jax.jit  # traced once and reused by every height, slope and curvature evaluation of a solve
def _s1002_mm(S):
    k = sum((S < b).astype(int) for b in _BOUNDS)
    coef = jnp.asarray(_POLY)[k]  # (..., 9)
    arc = jnp.asarray(_ARC)[k]
    out = jnp.zeros_like(S)
    for j in range(8, -1, -1):
        out = out * S + coef[..., j]
    return out + arc[..., 0] * _sqrt_pos(arc[..., 1] ** 2 - (S - arc[..., 2]) ** 2)


class S1002(AbstractWheelProfile):
    """Analytic S1002 wheel (EN 13715): flange at ``s < 0``, tape circle ``s = 0``, inner face at ``s = −0.070``.

    ``height(s)`` [m] for ``s`` [m] on ``[−0.070, 0.060]``; outside, continued linearly (C1). ``scale`` multiplies
    the height (1 = nominal; a leaf, so derivatives of contact quantities with respect to it are available).
    Example: ``jr.profiles.s1002().height(0.0) == 0``; flange height ``height(-0.055) ≈ 0.028``.
    """

    scale: Array
    s_min: Array
    s_max: Array
    flange_back: Array

    def _h(self, s):
        return self.scale * _s1002_mm(1e3 * s) * 1e-3

    def height(self, s: ArrayLike) -> Array:
        s = jnp.asarray(s, dtype=float)
        lo, hi = self.s_min + 2e-4, self.s_max  # the last 0.2 mm of the flange back is vertical: continue linearly
        sc = jnp.clip(s, lo, hi)
        h = self._h(sc)
        d_hi = -0.066666667 * self.scale
        d_lo = (self._h(lo + 1e-6) - self._h(lo)) / 1e-6
        return h + jnp.where(s > hi, d_hi * (s - hi), 0.0) + jnp.where(s < lo, d_lo * (s - lo), 0.0)


def s1002(scale: ArrayLike = 1.0) -> S1002:
    """The analytic S1002 wheel profile (SI units); see :class:`S1002`."""
    f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731
    return S1002(scale=f(scale), s_min=f(-0.070), s_max=f(0.060), flange_back=f(-0.070))
