"""Measured or tabulated profiles: a cubic spline through (or smoothing) the points, evaluated in JAX.

Fitting happens once, at load time, in float64 numpy/scipy (``scipy.interpolate.UnivariateSpline``); the result
is stored as piecewise-cubic coefficients (array leaves), so evaluation, slopes and curvatures are JAX functions
and differentiable with respect to the coefficients.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from .base import AbstractRailProfile, AbstractWheelProfile

__all__ = ["SplineWheel", "SplineRail", "spline_coefficients", "spline_wheel", "spline_rail", "mirror"]


def spline_coefficients(s, h, smoothing: float = 0.0, *, name: str = "profile", step: float = 5e-5):
    """Cubic spline of the points ``(s, h)`` [m] as ``(breaks (m+1,), coeffs (4, m))`` (highest power first).

    ``smoothing`` [m] is the RMS measurement noise the spline may leave (``UnivariateSpline`` with
    ``s = n · smoothing²``); 0 interpolates (not-a-knot cubic). The fitted curve is then resampled onto
    uniform breaks ``step`` [m] apart (default 0.05 mm; re-interpolation error ~ step³ × the jumps of the third
    derivative, below 1e-9 m for real profiles), so evaluation needs no search. ``s`` must be strictly increasing
    (``ValueError`` naming ``name`` otherwise).
    """
    import scipy.interpolate as si  # here, not at import: it takes half a second to import

    s = np.asarray(s, dtype=np.float64)
    h = np.asarray(h, dtype=np.float64)
    if s.ndim != 1 or s.shape != h.shape:
        raise ValueError(f"{name}: need matching 1-D arrays of lateral and height values, got {s.shape}, {h.shape}")
    if s.size < 8:
        raise ValueError(f"{name}: too few profile points ({s.size}; need at least 8)")
    if not np.all(np.isfinite(s)) or not np.all(np.isfinite(h)):
        raise ValueError(f"{name}: profile points contain NaN or inf")
    d = np.diff(s)
    if np.any(d <= 0):
        k = int(np.argmax(d <= 0))
        raise ValueError(f"{name}: lateral coordinate not strictly increasing at point {k + 1} "
                         f"(s = {s[k]:.6g} m then {s[k + 1]:.6g} m)")
    if smoothing > 0:
        spl = si.UnivariateSpline(s, h, k=3, s=s.size * float(smoothing) ** 2)
        pp = si.PPoly.from_spline(spl._eval_args)
    else:
        pp = si.CubicSpline(s, h, bc_type="not-a-knot")
    m = max(int(np.ceil((s[-1] - s[0]) / step)), 8)
    xu = np.linspace(s[0], s[-1], m + 1)
    pu = si.CubicSpline(xu, pp(xu), bc_type=((1, float(pp(s[0], 1))), (1, float(pp(s[-1], 1)))))
    return np.asarray(pu.x), np.asarray(pu.c)


@jax.jit  # traced once and reused by every height, slope and curvature evaluation of a solve
def _eval_pp(breaks, coeffs, s):
    s = jnp.asarray(s, dtype=float)
    n = coeffs.shape[1]
    lo, hi = breaks[0], breaks[-1]
    sc = jnp.clip(s, lo, hi)
    step = (hi - lo) / n  # uniform breaks (see spline_coefficients)
    idx = jnp.clip(jnp.floor((sc - lo) / step).astype(int), 0, n - 1)
    t = sc - breaks[idx]
    c = coeffs[:, idx]
    h = ((c[0] * t + c[1]) * t + c[2]) * t + c[3]
    # linear continuation outside the data (C1): slope of the end pieces
    d_lo = coeffs[2, 0]
    tl = breaks[-1] - breaks[-2]
    d_hi = (3 * coeffs[0, -1] * tl + 2 * coeffs[1, -1]) * tl + coeffs[2, -1]
    return h + jnp.where(s < lo, d_lo * (s - lo), 0.0) + jnp.where(s > hi, d_hi * (s - hi), 0.0)


class SplineWheel(AbstractWheelProfile):
    """Wheel profile from points: piecewise cubic ``breaks``/``coeffs`` [m] (see :func:`spline_coefficients`).

    ``name`` (static) is the source, used in error messages and plot labels.
    """

    breaks: Array
    coeffs: Array
    s_min: Array
    s_max: Array
    flange_back: Array
    name: str = eqx.field(static=True, default="wheel")

    def height(self, s: ArrayLike) -> Array:
        return _eval_pp(self.breaks, self.coeffs, s)


class SplineRail(AbstractRailProfile):
    """Rail profile from points (see :class:`SplineWheel`); ``gauge_offset`` NaN: located from the shape."""

    breaks: Array
    coeffs: Array
    s_min: Array
    s_max: Array
    inclination: Array
    gauge_offset: Array
    name: str = eqx.field(static=True, default="rail")

    def height(self, s: ArrayLike) -> Array:
        return _eval_pp(self.breaks, self.coeffs, s)


def spline_wheel(s, h, *, smoothing: float = 0.0, flange_back: float = -0.070, name: str = "wheel") -> SplineWheel:
    """Wheel profile through points ``s`` [m] (toward field side, tape circle 0), radius increase ``h`` [m]."""
    x, c = spline_coefficients(s, h, smoothing, name=name)
    f = lambda v: jnp.asarray(v, dtype=float)  # noqa: E731
    return SplineWheel(breaks=f(x), coeffs=f(c), s_min=f(x[0]), s_max=f(x[-1]), flange_back=f(flange_back), name=name)


def spline_rail(s, h, *, smoothing: float = 0.0, inclination: float = 0.0, gauge_offset: float = float("nan"),
                name: str = "rail") -> SplineRail:
    """Rail profile through points ``s`` [m] (toward field side), height ``h`` [m] up."""
    x, c = spline_coefficients(s, h, smoothing, name=name)
    f = lambda v: jnp.asarray(v, dtype=float)  # noqa: E731
    return SplineRail(breaks=f(x), coeffs=f(c), s_min=f(x[0]), s_max=f(x[-1]), inclination=f(inclination),
                      gauge_offset=f(gauge_offset), name=name)


def _mirror_pp(breaks, coeffs):
    """Exact coefficients of ``h(−s)``: piece on [x_k, x_k+1] becomes one on [−x_k+1, −x_k]."""
    x = np.asarray(breaks)
    c = np.asarray(coeffs)  # (4, m), c[0] t³ + c[1] t² + c[2] t + c[3], t = s − x_k
    dx = np.diff(x)
    # q(v) = p(Δ − v) with v = s' + x_k+1 on the mirrored piece; expand (Δ − v)^m
    a3, a2, a1, a0 = c
    q3 = -a3
    q2 = 3 * a3 * dx + a2
    q1 = -(3 * a3 * dx**2 + 2 * a2 * dx + a1)
    q0 = a3 * dx**3 + a2 * dx**2 + a1 * dx + a0
    q = np.stack([q3, q2, q1, q0])[:, ::-1]
    return -x[::-1], q


def mirror(profile):
    """The profile mirrored about ``s = 0`` (``height(−s)``), for points given with the other lateral sense.

    Works for spline profiles (exact) and keeps the placement fields; analytic profiles are symmetric in use
    (the placement mirrors left and right) and are returned as spline samples of ``height(−s)``.
    """
    if isinstance(profile, (SplineWheel, SplineRail)):
        x, q = _mirror_pp(profile.breaks, profile.coeffs)
        f = lambda v: jnp.asarray(v, dtype=float)  # noqa: E731
        new = eqx.tree_at(lambda p: (p.breaks, p.coeffs, p.s_min, p.s_max), profile,
                          (f(x), f(q), f(x[0]), f(x[-1])))
        return new
    s = np.linspace(-float(profile.s_max), -float(profile.s_min), 801)
    h = np.asarray(profile.height(-s))
    if isinstance(profile, AbstractWheelProfile):
        return spline_wheel(s, h, flange_back=-float(profile.flange_back), name="mirrored wheel")
    return spline_rail(s, h, inclination=-float(profile.inclination), gauge_offset=float(profile.gauge_offset),
                       name="mirrored rail")
