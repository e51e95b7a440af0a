"""Equivalent conicity of a rolling-radius-difference function Δr(y), to EN 15302 (and UIC 519).

The wheelset's kinematic (Klingel) motion on straight track, for a rolling radius difference ``Δr(y)`` [m] at the
lateral shift ``y`` [m] (``Δr = r_left − r_right``, ``y`` positive to the left, :mod:`jaxrail.geometry.table`),
is ``d²y/dx² = −Δr(y) / (e r0)`` (``e`` the distance between the contact points, ``r0`` the rolling radius). A cone
of conicity ``λ`` (``Δr = 2 λ y``) runs a sine of wavelength ``L = 2π sqrt(e r0 / (2 λ))`` (Klingel). The
equivalent conicity ``λe(ŷ)`` of any profile pair is the conicity of the cone whose wavelength equals the
wavelength of the pair's kinematic motion at amplitude ``ŷ``.

Definitions (EN 15302:2008+A1:2010, Annex B, and EN 15302:2021; UIC Code 519, 1st ed. 2004), method
``"integral"``, the default:

- the motion oscillates about the **equilibrium** ``y0`` where ``Δr(y0) = 0`` (the sign change of Δr from − to +;
  nearest to ``y = 0`` if there are several) — not about ``y = 0`` when the pair is asymmetric;
- its **turning points** ``y1 < y0 < y2`` have equal potential ``S(y) = −∫ Δr dy``, i.e. ``P(y1) = P(y2)`` with
  ``P(y) = ∫_{y0}^{y} Δr du`` (the first points on either side of ``y0`` where ``P`` reaches the level), which
  follows from the first integral ``ψ² = (2 / (e r0)) (P(y_turn) − P(y))`` of the motion (``ψ = dy/dx``);
- the **amplitude** is half the peak-to-peak motion: ``ŷ = (y2 − y1) / 2``;
- the half wavelength is ``L/2 = ∫_{y1}^{y2} dy / ψ``, and with Klingel's formula::

      λe(ŷ) = (π / J)²,     J = ∫_{y1}^{y2} dy / sqrt(P(y2) − P(y))        (e and r0 cancel)

  For a cone this returns ``λ`` at every amplitude; for a symmetric pair ``y0 = 0``, ``y1 = −ŷ``, ``y2 = ŷ``.

Two other calculation methods (``method=``), at the same amplitude:

- ``"regression"`` — linear regression of the Δr function (EN 15302 Annex C): the least-squares straight line
  through ``Δr`` over ``[y0 − ŷ, y0 + ŷ]`` about the equilibrium (continuous, unweighted, with intercept),
  ``λe = slope / 2``. Valid only for Δr functions close to linear over the window; it does not see the
  oscillation's asymmetry.
- ``"harmonic"`` — harmonic linearisation (the describing function of Δr, the quasi-linear method of vehicle
  dynamics applied to the same kinematic equation) for ``y = c + ŷ sin φ``: the mean of ``Δr`` over a cycle
  vanishes (this fixes the centre ``c``) and its first harmonic gives the cone,
  ``λe = (1 / (2π ŷ)) ∫_0^{2π} Δr(c + ŷ sin φ) sin φ dφ``. Equal to ``"integral"`` for a cone; for a non-linear
  Δr it weights the table like the time a sine spends at each ``y`` (a regression weighted that way gives the
  same slope).

Interpolation of the table (``interpolation=``): ``"linear"`` (default) or ``"monotone"`` (Fritsch–Carlson
cubic, :func:`jaxrail.core.interpolation.monotone_slopes`). Neither creates Δr values outside the two
neighbouring table values, so a contact-point jump (several millimetres of Δr within one table step) is spread
over that step and never over- or undershoots. With ``"linear"`` every integral above is done in closed form
on each table interval (``P`` is piecewise quadratic), so the result is exact for the interpolated table to
rounding; ``"monotone"`` integrates the cubic on ``n`` linear sub-steps per table step (error ``O((h/n)²)``).

Gradients. ``λe`` is differentiable (forward and reverse mode) with respect to the table values and, through
:func:`jaxrail.contact_table`, with respect to profile parameters: the turning points come from a bisection whose
last step is a Newton step carrying the implicit derivative. A contact-point jump makes the true Δr(y)
discontinuous; in the table it is a steep but continuous interval, so λe stays smooth in the table values.
As a profile parameter changes, the jump moves; while it stays between the same two table points its motion is
invisible to the table (the gradient misses it), and when it crosses a table point that point's Δr changes by the
jump height, so λe as a function of the parameter has small steps of the order of
``(jump height) × (table step) / (amplitude²)``. Gradients are correct between such steps (tested against finite
differences); a finer ``y`` grid makes the steps smaller, not the gradient more complete.

References: EN 15302:2008+A1:2010 "Railway applications — Method for determining the equivalent conicity"
(Annex B: integration of the non-linear differential equation with Klingel's formula; Annex C: linear regression
of the Δr function; reference results at ŷ = 1 to 7.5 mm); EN 15302:2021 "Railway applications — Wheel-rail
contact geometry parameters — Definitions and methods for evaluation"; UIC Code 519 "Method for determining the
equivalent conicity" (1st ed., December 2004).
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from ..core.checks import is_concrete
from ..core.interpolation import hermite, monotone_slopes
from ..core.runtime import padded_length

__all__ = ["STANDARD_AMPLITUDES", "METHODS", "equivalent_conicity", "delta_r_table"]

#: The amplitudes [m] at which EN 15302 reports equivalent conicity: ŷ = 1.0, 1.1, …, 7.5 mm.
STANDARD_AMPLITUDES = np.round(np.arange(10, 76) * 0.1, 1) * 1e-3

METHODS = ("integral", "harmonic", "regression")
_INTERPOLATIONS = ("linear", "monotone")
_BISECT = 80  # bisection steps: the bracket shrinks by 2^-80, below rounding for any table


def delta_r_table(table) -> tuple[Array, Array]:
    """``(y, delta_r)`` [m] of a :class:`jaxrail.ContactTable`, of any object with ``y`` and ``delta_r``, or of a pair.

    ``y`` strictly increasing, at least 3 points; ``delta_r = r_left − r_right`` at each ``y``.
    Example: ``delta_r_table((np.linspace(-0.01, 0.01, 201), 0.3 * np.linspace(-0.01, 0.01, 201)))``.
    """
    if hasattr(table, "y") and hasattr(table, "delta_r"):
        y, dr = table.y, table.delta_r
    else:
        try:
            y, dr = table
        except (TypeError, ValueError):
            raise ValueError("equivalent_conicity: give a ContactTable or a pair (y, delta_r) of 1-D arrays [m]")
    y, dr = jnp.asarray(y, dtype=float), jnp.asarray(dr, dtype=float)
    if y.ndim != 1 or dr.shape != y.shape or y.shape[0] < 3:
        raise ValueError(f"equivalent_conicity: y and delta_r must be 1-D of equal length >= 3 "
                         f"(got shapes {y.shape} and {dr.shape})")
    if is_concrete(y) and not bool(jnp.all(jnp.diff(y) > 0)):
        raise ValueError("equivalent_conicity: y must be strictly increasing [m]")
    return y, dr


def equivalent_conicity(table, amplitude: ArrayLike | None = None, *, method: str = "integral",
                        interpolation: str = "linear", n: int = 8) -> Array:
    """Equivalent conicity ``λe(ŷ)`` of a Δr table at amplitudes ``ŷ`` [m] (EN 15302; see the module docstring).

    Args:
        table: a :class:`jaxrail.ContactTable` (from :func:`jaxrail.contact_table`, symmetric or not) or a pair
            ``(y, delta_r)`` of 1-D arrays [m], ``y`` strictly increasing.
        amplitude: ``ŷ`` [m], half the peak-to-peak lateral motion; scalar or array. Default: the standard's
            amplitudes 1.0–7.5 mm (:data:`STANDARD_AMPLITUDES`).
        method: ``"integral"`` (EN 15302 definition: Klingel wavelength of the non-linear kinematic motion
            about the equilibrium Δr = 0, turning points of equal potential), ``"harmonic"`` (harmonic
            linearisation) or ``"regression"`` (linear regression of Δr over ``y0 ± ŷ``).
        interpolation: ``"linear"`` (exact closed-form integrals) or ``"monotone"`` (Fritsch–Carlson cubic on
            ``n`` sub-steps per table step); both stay within neighbouring table values.

    Returns ``λe`` (dimensionless), the shape of ``amplitude``. NaN where the motion does not fit in the table (a
    turning point beyond its end; for ``"harmonic"``/``"regression"`` the window ``c ± ŷ``) or where Δr has no
    − to + sign change (no equilibrium). Validity: ``ŷ > 0``; a cone gives its conicity at every ``ŷ``.

    Example::

        y = jnp.linspace(-0.01, 0.01, 201)
        jr.equivalent_conicity((y, 2 * 0.15 * y), 0.003)        # 0.15
        jr.equivalent_conicity(table)                             # at ŷ = 1.0, 1.1, ..., 7.5 mm
    """
    if method not in METHODS:
        raise ValueError(f"equivalent_conicity: method must be one of {METHODS}, got {method!r}")
    if interpolation not in _INTERPOLATIONS:
        raise ValueError(f"equivalent_conicity: interpolation must be one of {_INTERPOLATIONS}, "
                         f"got {interpolation!r}")
    y, dr = delta_r_table(table)
    A = jnp.asarray(STANDARD_AMPLITUDES if amplitude is None else amplitude, dtype=float)
    if is_concrete(A) and bool(jnp.any(~(A > 0))):
        raise ValueError(f"equivalent_conicity: amplitude must be > 0 [m] (got {np.asarray(A)})")
    if interpolation == "monotone":
        y, dr = _refine_monotone(y, dr, int(n))
    # the amplitudes padded to a power of two (at least 8, with copies of the first): one compiled program serves
    # every count up to that size, and each amplitude's result is computed on its own (a vmapped lane)
    flat = jnp.ravel(A)
    if flat.size == 0:
        return jnp.reshape(flat, jnp.shape(A))
    size = padded_length(flat.size)
    padded = jnp.concatenate([flat, jnp.broadcast_to(flat[:1], (size - flat.size,))])
    return jnp.reshape(_conicity(y, dr, padded, method)[: flat.size], jnp.shape(A))


def _refine_monotone(y, dr, n):
    """The Fritsch–Carlson cubic of ``(y, dr)`` sampled at ``n`` sub-steps per table step."""
    t = jnp.arange(n) / n
    yf = jnp.concatenate([(y[:-1, None] + (y[1:] - y[:-1])[:, None] * t[None, :]).ravel(), y[-1:]])
    return yf, hermite(y, dr, monotone_slopes(y, dr), yf)


@eqx.filter_jit
def _conicity(y, dr, A, method):
    """λe of the table ``(y, dr)`` at each amplitude of the 1-D ``A``."""
    fn = {"integral": _integral, "harmonic": _harmonic, "regression": _regression}[method]
    tab = _Table.of(y, dr)
    return jax.vmap(lambda a: fn(tab, a)["conicity"])(A)


@jax.jit
def _oscillation(y, dr, A):
    """EN 15302 integral method with its by-products (equilibrium, turning points), vectorized over ``A``
    (one compiled program: eagerly, each of its operations would compile alone)."""
    tab = _Table.of(y, dr)
    return jax.vmap(lambda a: _integral(tab, a))(jnp.atleast_1d(A))


@jax.jit
def _half_width(y, dr, level):
    """Amplitude ŷ = (y2 − y1)/2 of the oscillation whose turning points are at the potential ``level``
    (``P`` counted from ``y[0]``, the trapezoid integral of Δr); NaN if a turning point is beyond the table."""
    tab = _Table.of(y, dr)
    y1, y2 = _turning_points(tab, tab.mirrored(), level - tab.P0)
    return 0.5 * (y2 - y1)


# --- the piecewise-linear table ---------------------------------------------------------------------------------


def _safe_sqrt(x):
    """``sqrt(max(x, 0))`` with a zero (not infinite) derivative at 0 (double ``where``)."""
    pos = x > 0
    return jnp.where(pos, jnp.sqrt(jnp.where(pos, x, 1.0)), 0.0)


class _Table(eqx.Module):
    """``(y, d)`` with interval slopes ``s`` and the potential ``P(y_i) = ∫_{y_0}^{y_i} Δr`` (trapezoid, exact)."""

    y: Array
    d: Array
    s: Array
    P: Array
    y0: Array  # equilibrium: Δr(y0) = 0 (sign change − to +, nearest to y = 0)
    P0: Array  # P(y0), the bottom of the potential well
    has_eq: Array

    @classmethod
    def of(cls, y, d):
        h = jnp.diff(y)
        s = jnp.diff(d) / h
        P = jnp.concatenate([jnp.zeros(1), jnp.cumsum(0.5 * h * (d[:-1] + d[1:]))])
        cross = (d[:-1] <= 0) & (d[1:] > 0)
        step = jnp.where(cross, d[1:] - d[:-1], 1.0)
        yc = y[:-1] + jnp.where(cross, -d[:-1] / step, 0.0) * h
        k = jnp.argmin(jnp.where(cross, jnp.abs(yc), jnp.inf))
        y0 = yc[k]
        u = y0 - y[k]
        P0 = P[k] + d[k] * u + 0.5 * s[k] * u**2
        return cls(y=y, d=d, s=s, P=P, y0=y0, P0=P0, has_eq=jnp.any(cross))

    def mirrored(self):
        """The table seen from the other side: ``y → −y``, ``Δr → −Δr`` (the same potential, reversed)."""
        return _Table(y=-self.y[::-1], d=-self.d[::-1], s=self.s[::-1], P=self.P[::-1], y0=-self.y0, P0=self.P0,
                      has_eq=self.has_eq)

    def seg_at(self, x):
        """Potential and Δr at ``x`` on each interval's line (``x`` broadcast against the intervals)."""
        u = x - self.y[:-1]
        return self.P[:-1] + self.d[:-1] * u + 0.5 * self.s * u**2, self.d[:-1] + self.s * u

    def reach(self):
        """The highest potential above ``P0`` reachable on the right of ``y0`` (interval ends and interior maxima)."""
        a = jnp.maximum(self.y[:-1], self.y0)
        Pa, da = self.seg_at(a)
        interior = (da > 0) & (self.d[1:] < 0)
        Pint = jnp.where(interior, Pa + da**2 / (2 * jnp.where(interior, -self.s, 1.0)), -jnp.inf)
        active = self.y[1:] > self.y0
        top = jnp.maximum(jnp.maximum(Pa, self.P[1:]), Pint)
        return jnp.max(jnp.where(active, top, -jnp.inf)) - self.P0

    def turning_point(self, L):
        """First ``y > y0`` where ``P(y) = P0 + L`` (exact on the interval's quadratic); NaN beyond the table."""
        a = jnp.maximum(self.y[:-1], self.y0)
        Pa, da = self.seg_at(a)
        interior = (da > 0) & (self.d[1:] < 0)
        Pint = jnp.where(interior, Pa + da**2 / (2 * jnp.where(interior, -self.s, 1.0)), -jnp.inf)
        top = jnp.maximum(jnp.maximum(Pa, self.P[1:]), Pint)
        target = self.P0 + L
        hit = (self.y[1:] > self.y0) & (top >= target)
        j = jnp.argmax(hit)
        D = jnp.maximum(target - Pa[j], 0.0)
        disc = da[j] ** 2 + 2.0 * self.s[j] * D
        den = da[j] + _safe_sqrt(disc)
        v = jnp.where(den > 0, 2.0 * D / jnp.where(den > 0, den, 1.0), 0.0)  # no clipping: it would cut the
        return jnp.where(jnp.any(hit), a[j] + v, jnp.nan), j  # derivative where y2 falls on a table point

    def slope_at(self, x):
        """Δr at ``x`` (linear interpolation)."""
        k = jnp.clip(jnp.searchsorted(self.y, x, side="right") - 1, 0, self.y.shape[0] - 2)
        return self.d[k] + self.s[k] * (x - self.y[k])


# --- method "integral" ----------------------------------------------------------------------------------------


def _segment_integral(sa, sb, K):
    """``∫_0^1 dt / sqrt(q(t))`` for the quadratic ``q = qa (1−t) + qb t + K t (1−t)``, ``sa = √qa``, ``sb = √qb``.

    Closed form ``(2/√K) atan(√K/(sa+sb))`` (``K > 0``), ``(2/√−K) atanh(√−K/(sa+sb))`` (``K < 0``), a series for
    small ``|K|/(sa+sb)²``; finite gradients everywhere the integral is.
    """
    S = sa + sb
    small = jnp.abs(K) <= 1e-4 * S**2
    pos = (K > 0) & ~small
    neg = (K < 0) & ~small
    rk = jnp.sqrt(jnp.where(pos, K, 1.0))
    f_pos = 2.0 / rk * jnp.arctan2(rk, jnp.where(pos, S, 1.0))
    rn = jnp.sqrt(jnp.where(neg, -K, 1.0))
    x = jnp.minimum(rn / jnp.where(neg, S, 2.0), 1.0 - 1e-15)
    f_neg = 2.0 / rn * jnp.arctanh(x)
    Ss = jnp.where(small, S, 1.0)
    z = jnp.where(small, K, 0.0) / Ss**2
    f_small = 2.0 / Ss * (1.0 - z / 3.0 + z**2 / 5.0 - z**3 / 7.0)
    return jnp.where(small, f_small, jnp.where(pos, f_pos, f_neg))


def _wave_integral(tab, L, y1, y2):
    """``J = ∫_{y1}^{y2} dy / sqrt(P0 + L − P(y))``, summed exactly over the table intervals."""
    target = tab.P0 + L
    # interval ends clipped to [y1, y2]; a tie goes to the turning point, whose derivative is the one that counts
    a = jnp.where(tab.y[:-1] <= y1, y1, jnp.where(tab.y[:-1] >= y2, y2, tab.y[:-1]))
    b = jnp.where(tab.y[1:] >= y2, y2, jnp.where(tab.y[1:] <= y1, y1, tab.y[1:]))
    h = b - a
    # radicand at the table points; next to a turning point from the interval's own quadratic (no cancellation)
    n = tab.y.shape[0]
    Qn = target - tab.P
    k2 = jnp.clip(jnp.searchsorted(tab.y, y2, side="left") - 1, 0, n - 2)  # y_k2 < y2 <= y_k2+1
    u2 = y2 - tab.y[k2]
    Qn = Qn.at[k2].set(u2 * (tab.d[k2] + 0.5 * tab.s[k2] * u2))
    k1 = jnp.clip(jnp.searchsorted(tab.y, y1, side="right") - 1, 0, n - 2)  # y_k1 <= y1 < y_k1+1
    u1 = tab.y[k1 + 1] - y1
    Qn = Qn.at[k1 + 1].set(-u1 * (tab.d[k1] + tab.s[k1] * (y1 - tab.y[k1]) + 0.5 * tab.s[k1] * u1))
    # at a turning point the radicand is zero by construction: keep it structurally zero (finite gradients)
    qa = jnp.where(tab.y[:-1] <= y1, 0.0, Qn[:-1])
    qb = jnp.where(tab.y[1:] >= y2, 0.0, Qn[1:])
    K = 0.5 * h**2 * tab.s
    on = h > 0
    I = h * _segment_integral(_safe_sqrt(qa), _safe_sqrt(qb), jnp.where(on, K, 1.0))
    return jnp.sum(jnp.where(on, I, 0.0))


def _turning_points(tab, mir, L):
    y2, _ = tab.turning_point(L)
    m, _ = mir.turning_point(L)
    return -m, y2


def _integral(tab, A):
    mir = tab.mirrored()
    L_max = jnp.minimum(tab.reach(), mir.reach())
    stop = jax.lax.stop_gradient

    def half_width(L):
        y1, y2 = _turning_points(tab, mir, L)
        return 0.5 * (y2 - y1)

    lo, hi = jnp.zeros(()), stop(L_max) * (1.0 - 1e-12)  # just below the table's end (rounding)
    A_max = half_width(hi)

    def bisect(_, lh):
        lo, hi = lh
        mid = 0.5 * (lo + hi)
        up = half_width(mid) >= stop(A)
        return jnp.where(up, lo, mid), jnp.where(up, mid, hi)

    lo, hi = jax.lax.fori_loop(0, _BISECT, bisect, (lo, stop(hi)))
    Lb = stop(0.5 * (lo + hi))
    # one Newton step on ŷ(L) = A carries the implicit derivative: dŷ/dL = (1/Δr(y2) − 1/Δr(y1)) / 2
    y1, y2 = _turning_points(tab, mir, Lb)
    g = 0.5 * (1.0 / tab.slope_at(y2) - 1.0 / tab.slope_at(y1))
    res = 0.5 * (y2 - y1) - A
    ok = jnp.isfinite(g) & (g > 0) & (jnp.abs(res) <= 1e-9 * A)
    L = Lb - jnp.where(ok, res / jnp.where(ok, g, 1.0), 0.0)
    y1, y2 = _turning_points(tab, mir, L)
    J = _wave_integral(tab, L, y1, y2)
    valid = tab.has_eq & (A <= A_max * (1 + 1e-9)) & jnp.isfinite(y1) & jnp.isfinite(y2)
    lam = jnp.where(valid, (jnp.pi / J) ** 2, jnp.nan)
    return dict(conicity=lam, equilibrium=jnp.where(tab.has_eq, tab.y0, jnp.nan), y_min=jnp.where(valid, y1, jnp.nan),
                y_max=jnp.where(valid, y2, jnp.nan), level=L)


# --- methods "harmonic" and "regression" -----------------------------------------------------------------------


def _window(tab, c, A):
    """Per interval: the clipped window coordinates ``w = y − c`` in ``[−A, A]`` and ``Δr = α + s w`` there."""
    wa = jnp.clip(tab.y[:-1] - c, -A, A)
    wb = jnp.clip(tab.y[1:] - c, -A, A)
    alpha = tab.d[:-1] + tab.s * (c - tab.y[:-1])
    return wa, wb, alpha


def _arc(w, A):
    """``asin(w/A)`` and ``sqrt(A² − w²)`` with finite gradients at ``|w| = A``."""
    inside = jnp.abs(w) < A
    x = jnp.where(inside, w / A, 0.0)
    asin = jnp.where(inside, jnp.arcsin(x), jnp.sign(w) * 0.5 * jnp.pi)
    root = jnp.where(inside, jnp.sqrt(jnp.where(inside, A**2 - w**2, 1.0)), 0.0)
    return asin, root


def _harmonic_moments(tab, c, A):
    """``M = ∫ Δr / sqrt(A² − w²)``, ``N = ∫ Δr w / sqrt(A² − w²)`` and ``dM/dc`` over ``y = c + w``, ``|w| ≤ A``."""
    wa, wb, alpha = _window(tab, c, A)
    (ta, ra), (tb, rb) = _arc(wa, A), _arc(wb, A)
    dth = tb - ta
    M = jnp.sum(alpha * dth - tab.s * (rb - ra))
    N = jnp.sum(-alpha * (rb - ra) + tab.s * (0.5 * A**2 * dth - 0.5 * (wb * rb - wa * ra)))
    dM = jnp.sum(tab.s * dth)
    return M, N, dM


def _harmonic(tab, A):
    stop = jax.lax.stop_gradient
    lo = jnp.maximum(tab.y0 - A, tab.y[0] + A)
    hi = jnp.minimum(tab.y0 + A, tab.y[-1] - A)

    def bisect(_, lh):
        lo, hi = lh
        mid = 0.5 * (lo + hi)
        up = _harmonic_moments(stop(tab), mid, stop(A))[0] >= 0
        return jnp.where(up, lo, mid), jnp.where(up, mid, hi)

    lo_, hi_ = jax.lax.fori_loop(0, _BISECT, bisect, (stop(lo), stop(hi)))
    cb = stop(0.5 * (lo_ + hi_))
    M, _, dM = _harmonic_moments(tab, cb, A)
    ok = dM > 0
    c = cb - jnp.where(ok, M / jnp.where(ok, dM, 1.0), 0.0)
    _, N, _ = _harmonic_moments(tab, c, A)
    valid = tab.has_eq & (lo <= hi)
    return dict(conicity=jnp.where(valid, N / (jnp.pi * A**2), jnp.nan), centre=c)


def _regression(tab, A):
    c = tab.y0
    wa, wb, alpha = _window(tab, c, A)
    num = jnp.sum(0.5 * alpha * (wb**2 - wa**2) + tab.s * (wb**3 - wa**3) / 3.0)
    slope = num / (2.0 * A**3 / 3.0)
    valid = tab.has_eq & (c - A >= tab.y[0]) & (c + A <= tab.y[-1])
    return dict(conicity=jnp.where(valid, 0.5 * slope, jnp.nan), centre=c)
