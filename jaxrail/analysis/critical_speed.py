"""Stability of the linear lateral model (54,23b): the exact, differentiable linear critical speed.

Method (no speed scan). With ``u = 1/V`` the characteristic polynomial ``P(lambda; u)`` of (54,23b) has degree 6 in
``lambda``, coefficients quadratic in ``u`` and constant leading and trailing coefficients
(``det M > 0``, ``det K = Gamma (1 + A C^2) > 0``). Eigenvalues can therefore leave the left half-plane only
through a conjugate pair ``+-i omega``, which happens exactly where the fifth Hurwitz determinant ``Delta5(u)``
vanishes (Orlando's formula: ``Delta5 ~ prod_{i<j}(lambda_i + lambda_j)``). ``Delta5`` is a polynomial of
degree 8 in ``u``; its real roots are counted exactly with a Sturm sequence after the map ``x = u/(sigma + u)`` of
``(0, inf)`` onto ``(0, 1)``, and the largest root in ``u`` (the lowest speed) is isolated by bisection on the
Sturm count and polished by Newton's method. Two degenerate planes have closed forms: ``m_vphi = 0`` (roll
decoupled; ``Delta5`` factors into the Hurwitz determinant of the lateral-yaw quartic) and ``k_phi = 0``
(``Delta5 = Gamma m_vphi^2 u^3 Q(u^2)`` with ``Q`` quadratic).

Which crossing is returned: the linear critical speed is ``V_c = sup{V : stable on (0, V)}``, the lowest speed at
which an eigenvalue reaches ``Re lambda = 0`` coming from the stable low-speed side. If stability is regained at
higher speed, or another mode crosses later, those later crossings are not returned. ``V_c = 0`` when the model is
already unstable at vanishing speed (``C (1 + A) <= 0``: no gravitational stiffness, e.g. conical wheels on a
rigid frame, as Wickens found), and ``V_c = inf`` when the model is stable at every speed; this last decision is
exact (no root of ``Delta5`` on ``(0, inf)``), i.e. decided by the ``V -> inf`` limit, not by a finite scan.

Derivatives: the crossing is the root ``u*`` of ``F(u, p) = Delta5(u; p)``; derivatives follow from the implicit
function theorem ``du*/dp = -F_p / F_u`` at the crossing (the iteration itself is never differentiated).
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core.runtime import stored_jit
from ..core._custom_types import Array
from ..core.results import RESULT, deprecated_aliases, results_summary
from ..core.poly import horner, hurwitz_terms, mobius_matrix, sturm_chain, sturm_count, sturm_count_fast
from ..models.dimensionless import dimensionless
from ..models.linear import LinearLateral, lateral_eigenvalues, lateral_matrices, lateral_polynomial_terms

__all__ = ["critical_speed", "critical_mode", "CriticalMode", "hurwitz_delta5", "is_stable", "critical_speed_physical", "HuntingMode",
           "hunting_mode_physical"]

_DEGREE = 8
_TERMS = hurwitz_terms(6, 5)
_MOBIUS = mobius_matrix(_DEGREE)
_BISECTIONS = 26
_NEWTON = 6


class _RESULTS:
    """The :data:`jaxrail.RESULT` codes of :func:`critical_mode` under their old critical-speed names (deprecated:
    ``RESULTS``)."""

    crossing = RESULT.ok  #: a finite critical speed was found
    stable = RESULT.stable  #: stable at every speed, ``V_c = inf``
    unstable_at_low_speed = RESULT.unstable_at_low_speed  #: unstable at vanishing speed, ``V_c = 0``
    failed = RESULT.failed  #: invalid parameters or numerical failure, ``V_c = nan``


# the codes a critical speed takes: RESULT.ok is a crossing (a finite V_c), stable V_c = inf, unstable at low speed
# V_c = 0, failed V_c = nan
_CROSSING = RESULT.ok


def hurwitz_delta5(p: LinearLateral) -> Array:
    """Coefficients (ascending powers of ``u = 1/V``, shape (9,)) of the fifth Hurwitz determinant ``Delta5(u)``.

    ``Delta5(u) > 0`` wherever the lateral model is stable; it vanishes where a pair ``+-i omega`` crosses.
    """
    return jnp.stack(_delta5_coefficients(p))


def _list_polymul(a, b):
    return [
        sum(a[i] * b[k - i] for i in range(max(0, k - len(b) + 1), min(k, len(a) - 1) + 1))
        for k in range(len(a) + len(b) - 1)
    ]


def _delta5_coefficients(p: LinearLateral) -> list:
    """``Delta5`` coefficients as a list of 9 scalars (separate batch vectors under ``vmap``)."""
    polys = lateral_polynomial_terms(p)  # polys[k]: the u-polynomial multiplying lambda^(6-k)
    total = [jnp.zeros_like(p.C) for _ in range(_DEGREE + 1)]
    for sign, idx in _TERMS:
        factors = sorted((polys[k] for k in idx), key=len)
        prod = factors[0]
        for q in factors[1:]:
            prod = _list_polymul(prod, q)
        for j, cj in enumerate(prod):
            total[j] = total[j] + sign * cj
    return total


def _delta5_at(p: LinearLateral, u):
    """``Delta5`` evaluated at one ``u`` straight from the scalar coefficients (cheap to differentiate)."""
    a = [horner(row, u) for row in lateral_polynomial_terms(p)]
    return sum(sign * functools.reduce(lambda x, y: x * y, [a[k] for k in idx]) for sign, idx in _TERMS)


def _closed_form_roll_decoupled(p: LinearLateral):
    """``m_vphi = 0``: Hurwitz condition of the quartic ``Gamma + T11 T33``, linear in ``u^2``.

    ``V_c^2 = (Gamma + m_psi) C (1 + A) Gamma / ((Gamma + m_psi)^2 - C^2 (A Gamma - m_psi)^2)``.
    Returns ``(u_c^2, code)``.
    """
    C, A, G, mp = p.C, p.A, p.Gamma, p.m_psi
    num = (G + mp) ** 2 - C**2 * (A * G - mp) ** 2
    den = (G + mp) * C * (1 + A) * G
    low_ok = C * (1 + A) > 0
    finite = low_ok & (num > 0)
    u2 = jnp.where(finite, num / jnp.where(finite, den, 1.0), 0.0)
    code = jnp.where(~low_ok, RESULT.unstable_at_low_speed, jnp.where(finite, _CROSSING, RESULT.stable))
    return u2, code


def _closed_form_undamped_roll(c):
    """``k_phi = 0``: ``Delta5 = u^3 (c3 + c5 u^2 + c7 u^4)``; largest positive root in ``w = u^2``."""
    c3, c5, c7 = c[3], c[5], c[7]
    disc = c5**2 - 4 * c7 * c3
    sq = jnp.sqrt(jnp.where(disc >= 0, disc, 0.0))
    safe_c7 = jnp.where(c7 != 0, c7, 1.0)
    w1 = (-c5 + sq) / (2 * safe_c7)
    w2 = (-c5 - sq) / (2 * safe_c7)
    w_lin = -c3 / jnp.where(c5 != 0, c5, 1.0)
    w_max = jnp.where(c7 != 0, jnp.maximum(w1, w2), w_lin)
    has = (disc >= 0) & (w_max > 0)
    code = jnp.where(has, _CROSSING, RESULT.stable)
    return jnp.where(has, w_max, 0.0), code


def _largest_root_generic(c, sigma):
    """Largest root ``u`` of ``Delta5`` (coefficient list ``c``) on ``(0, inf)`` by Sturm counting in
    ``x = u/(sigma + u)``. Coefficients are kept as separate scalars: under ``vmap`` each is a contiguous batch
    vector, which the bisection loop reads at every step."""
    scaled = [c[j] * sigma**j for j in range(_DEGREE + 1)]
    s_list = [
        sum(scaled[j] * float(_MOBIUS[j, i]) for j in range(_DEGREE + 1) if _MOBIUS[j, i] != 0)
        for i in range(_DEGREE + 1)
    ]  # coefficients of S(x) = (1 - x)^8 Delta5(sigma x / (1 - x)), ascending
    rows = sturm_chain(s_list)
    v_top = sturm_count(rows, jnp.ones_like(sigma))

    def bisect(_, bounds):
        lo, hi = bounds
        mid = 0.5 * (lo + hi)
        above = (sturm_count_fast(rows, mid) - v_top) >= 1  # a root lies in (mid, 1]
        return jnp.where(above, mid, lo), jnp.where(above, hi, mid)

    lo, hi = jax.lax.fori_loop(0, _BISECTIONS, bisect, (jnp.zeros_like(sigma), jnp.ones_like(sigma)))
    has_root = (sturm_count(rows, jnp.zeros_like(sigma)) - v_top) >= 1
    ds_list = [j * s_list[j] for j in range(1, _DEGREE + 1)]

    def newton(_, state):
        x, lo, hi = state
        f = horner(s_list, x)
        fp = horner(ds_list, x)
        step = f / jnp.where(fp != 0, fp, 1.0)
        xn = x - step
        inside = (xn > lo) & (xn < hi) & (fp != 0)
        return jnp.where(inside, xn, x), lo, hi

    x, _, _ = jax.lax.fori_loop(0, _NEWTON, newton, (0.5 * (lo + hi), lo, hi))
    u = sigma * x / (1 - x)
    return u, has_root


def _solve(p: LinearLateral):
    """Primal solve (no gradients): ``(u_c, code)`` with ``u_c = 1/V_c`` (0 for ``V_c = inf``)."""
    c = _delta5_coefficients(p)
    low_ok = p.C * (1 + p.A) > 0

    # m_vphi = 0: exact closed form
    u2_rd, code_rd = _closed_form_roll_decoupled(p)
    # k_phi = 0: biquadratic
    w_ur, code_ur = _closed_form_undamped_roll(c)
    # generic: Sturm; scale u by the roll-free estimate so that the hunting root sits near x = 1/2
    sigma = jnp.where(u2_rd > 0, jnp.sqrt(jnp.where(u2_rd > 0, u2_rd, 1.0)), 1.0)
    u_gen, has_gen = _largest_root_generic(c, sigma)
    code_gen = jnp.where(has_gen, _CROSSING, RESULT.stable)

    decoupled = p.m_vphi == 0
    undamped = (p.k_phi == 0) & ~decoupled
    u_c = jnp.where(decoupled, jnp.sqrt(u2_rd), jnp.where(undamped, jnp.sqrt(w_ur), u_gen))
    code = jnp.where(decoupled, code_rd, jnp.where(undamped, code_ur, code_gen))
    code = jnp.where(low_ok | decoupled, code, RESULT.unstable_at_low_speed)

    valid = (
        (p.Gamma > 0)
        & (p.m_psi > 0)
        & (p.m_phi > p.m_vphi**2)
        & (p.k_phi >= 0)
        & ((p.k_phi > 0) | (p.m_vphi != 0))
        & (1 + p.A * p.C**2 > 0)
    )
    finite_params = jnp.all(jnp.isfinite(jnp.stack(jax.tree_util.tree_leaves(p))))
    ok = valid & finite_params & jnp.isfinite(u_c)
    code = jnp.where(ok, code, RESULT.failed)
    return u_c, code


def _critical_u(p: LinearLateral):
    """``u_c = 1/V_c`` with implicit-function-theorem derivatives, and the result code."""
    p_stop = jax.lax.stop_gradient(p)
    u_star, code = _solve(p_stop)
    crossing = code == _CROSSING
    u_safe = jnp.where(crossing, u_star, 1.0)
    # One Newton step on F(u, p) = Delta5(u; p): its value is u* (F(u*) ~ 0, so this also polishes the root) and
    # its derivative is the implicit-function-theorem derivative -F_p / F_u.
    F = _delta5_at(p, u_safe)
    F_u = jax.grad(_delta5_at, argnums=1)(p_stop, u_safe)
    F_u = jax.lax.stop_gradient(jnp.where(F_u != 0, F_u, 1.0))
    u_ift = u_safe - F / F_u
    u_out = jnp.where(crossing, u_ift, jnp.where(code == RESULT.unstable_at_low_speed, jnp.inf, 0.0))
    u_out = jnp.where(code == RESULT.failed, jnp.nan, u_out)
    return u_out, code


@stored_jit
def critical_speed(p: LinearLateral) -> Array:
    """Linear critical speed ``V_c`` (dimensionless, ``V_phys / W``) of the lateral model (54,23b).

    ``V_c = sup{V : all eigenvalues of (54,23b) have Re < 0 on (0, V)}``: the lowest speed at which the hunting
    (or another lateral) mode reaches ``Re lambda = 0``. Returns ``jnp.inf`` where the model is stable at every
    speed, ``0.0`` where it is unstable at vanishing speed, ``nan`` for invalid parameters (inside ``jit``; outside,
    ``LinearLateral`` raises at construction). Exact to rounding (about 1e-13 relative); ``jit``, ``vmap`` and
    ``grad`` compatible, with implicit-function-theorem derivatives (finite; zero where ``V_c`` is 0 or inf).
    Multiply by ``W`` (:func:`jaxrail.dimensionless`) for m/s.

    Example:
        >>> p = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
        >>> Vc = jr.critical_speed(p)
        >>> dVc = jax.grad(jr.critical_speed)(p)   # a LinearLateral of derivatives
    """
    u, code = _critical_u(p)
    return _speed_from_u(u, code)


def _speed_from_u(u, code):
    crossing = code == _CROSSING
    V = 1.0 / jnp.where(crossing, u, 1.0)
    V = jnp.where(crossing, V, jnp.where(code == RESULT.stable, jnp.inf, 0.0))
    return jnp.where(code == RESULT.failed, jnp.nan, V)


class CriticalMode(eqx.Module):
    """The lateral mode at the linear critical speed.

    Fields (dimensionless unless stated): ``speed`` ``V_c``; ``frequency`` ``omega`` of the crossing pair
    ``+-i omega`` per unit dimensionless time; ``wavelength`` ``2 pi V_c / omega`` in units of ``ell``
    (the kinematic Klingel value is ``2 pi``); ``eigenvector`` (3,) complex ``(v, phi, psi)`` amplitudes
    normalised to ``|psi| = 1`` (or ``|v| = 1`` if psi vanishes); ``result`` a :class:`~jaxrail.RESULT` code
    (``ok``: a crossing; ``stable``: ``V_c = inf``; ``unstable_at_low_speed``: ``V_c = 0``; ``failed``: ``V_c = nan``).
    Frequency, wavelength and eigenvector are NaN unless ``result == RESULT.ok``.
    """

    speed: Array
    frequency: Array
    wavelength: Array
    eigenvector: Array
    result: Array

    def __repr__(self):
        import numpy as np

        from ..core.display import concrete, quantity

        if not concrete(self):
            return super().__repr__()
        code = np.asarray(self.result)
        result = results_summary(code, context="critical_speed")
        klingel = np.asarray(self.wavelength) / (2 * np.pi)
        text = (f"speed={quantity(self.speed, '[W]')}, frequency={quantity(self.frequency, '[W/ell]')}, "
                f"wavelength={quantity(self.wavelength, '[ell]')} ({quantity(klingel, fmt='.3g')} x Klingel 2 pi ell)")
        if code.size == 1 and int(code) == _CROSSING:
            v, phi, psi = (complex(z) for z in np.asarray(self.eigenvector))
            text += f", eigenvector (v, phi, psi)=({v:.3g}, {phi:.3g}, {psi:.3g})"
        batch = f"{code.size} modes: " if code.size > 1 else ""
        return f"CriticalMode({batch}{text}, result: {result})"


@stored_jit
def critical_mode(p: LinearLateral) -> CriticalMode:
    """Critical speed with its mode: frequency and wavelength of the hunting motion at ``V_c``.

    Physical values: frequency ``omega W / (2 pi ell)`` Hz, wavelength ``wavelength * ell`` m
    (:func:`jaxrail.dimensionless` gives ``W`` and ``ell``).
    """
    u, code = _critical_u(p)
    V = _speed_from_u(u, code)
    crossing = code == _CROSSING
    V_safe = jnp.where(crossing, V, 1.0)
    lam = lateral_eigenvalues(jax.lax.stop_gradient(p), jax.lax.stop_gradient(V_safe))
    # the crossing pair: the eigenvalue closest to the imaginary axis with positive imaginary part
    score = jnp.abs(lam.real) + jnp.where(lam.imag > 0, 0.0, jnp.inf)
    lam_c = lam[jnp.argmin(score)]
    omega = jnp.abs(lam_c.imag)
    M, D, K = lateral_matrices(jax.lax.stop_gradient(p), V_safe)
    Z = (K - omega**2 * M).astype(complex) + 1j * (omega * D).astype(complex)
    # null vector of Z: smallest singular vector
    _, _, vh = jnp.linalg.svd(Z)
    vec = jnp.conj(vh[-1])
    ref = jnp.where(jnp.abs(vec[2]) > 1e-12 * jnp.max(jnp.abs(vec)), vec[2], vec[0])
    vec = vec / ref
    nan = jnp.nan
    return CriticalMode(
        speed=V,
        frequency=jnp.where(crossing, omega, nan),
        wavelength=jnp.where(crossing, 2 * jnp.pi * V_safe / jnp.where(omega > 0, omega, 1.0), nan),
        eigenvector=jnp.where(crossing, vec, nan),
        result=code,
    )


def is_stable(p: LinearLateral, V) -> Array:
    """True where all eigenvalues of (54,23b) at speed ``V`` have negative real part (dense eigen-solver)."""
    return jnp.max(lateral_eigenvalues(p, V).real) < 0


@stored_jit
def critical_speed_physical(veh: Vehicle) -> Array:
    """Linear critical speed of a physical vehicle in m/s: ``V_c W`` (54,23b), (53,1).

    ``inf`` if stable at every speed, ``0`` if unstable at vanishing speed. Differentiable with respect to every
    ``Vehicle`` field. Multiply by 3.6 for km/h.

    Example:
        >>> jr.critical_speed_physical(jr.examples.two_axle())   # m/s
    """
    grp = dimensionless(veh)
    return critical_speed(grp.lateral) * grp.W


class HuntingMode(eqx.Module):
    """Physical hunting mode at the critical speed: speed [m/s], frequency [Hz], wavelength [m], result code."""

    speed: Array
    frequency: Array
    wavelength: Array
    result: Array

    def __repr__(self):
        import numpy as np

        from ..core.display import concrete, quantity

        if not concrete(self):
            return super().__repr__()
        code = np.asarray(self.result)
        result = results_summary(code, context="critical_speed")
        batch = f"{code.size} vehicles: " if code.size > 1 else ""
        return (f"HuntingMode({batch}speed={quantity(self.speed, 'm/s')} ({quantity(self.speed, 'km/h', scale=3.6)}), "
                f"frequency={quantity(self.frequency, 'Hz')}, wavelength={quantity(self.wavelength, 'm')}, "
                f"result: {result})")


@stored_jit
def hunting_mode_physical(veh: Vehicle) -> HuntingMode:
    """Critical speed [m/s], hunting frequency [Hz] and wavelength [m] of a physical vehicle.

    ``f = omega W / (2 pi ell)``, ``L = 2 pi ell V_c / omega`` with ``omega`` the dimensionless frequency of the
    crossing pair (:func:`jaxrail.critical_mode`).
    """
    grp = dimensionless(veh)
    mode = critical_mode(grp.lateral)
    return HuntingMode(
        speed=mode.speed * grp.W,
        frequency=mode.frequency * grp.W / (2 * jnp.pi * grp.ell),
        wavelength=mode.wavelength * grp.ell,
        result=mode.result,
    )


__getattr__ = deprecated_aliases(__name__, RESULTS=(_RESULTS, "jaxrail.RESULT (RESULTS.crossing is RESULT.ok)"))
