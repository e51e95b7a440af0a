"""Kalker's linear theory of rolling contact: coefficients C11, C22, C23 and creep coefficients (report 46,21–22).

Kalker's linear theory gives, for small creepages of an elliptic Hertz contact with semi-axes ``a`` (rolling
direction) and ``b`` (lateral), and equal elastic constants of wheel and rail (shear modulus
``G = E / (2 (1 + ν))``),

    T_x = G a b C11 ν_x,        T_y = G a b C22 ν_y + G (a b)^{3/2} C23 φ,

with ``ν_x, ν_y`` the (dimensionless) creepages and ``φ`` the spin creepage ``ω_n / V`` (1/m), in the report's
sign convention (the tangential force has the sign of the creepage, (46,22)). The creep coefficients of the report
are ``κ_x = G a b C11 / N`` and ``κ_y = G a b C22 / N`` (so ``τ = T/N = κ ν``).

The coefficients ``C_ij(a/b, ν)`` are Kalker's table (Kalker 1967; Kalker 1990, *Three-dimensional elastic
bodies in rolling contact*, table E.3), stored in ``jaxrail/data/kalker_linear_coefficients.csv``: rows at
``g = min(a/b, b/a) = 0.1, 0.2, …, 1.0`` for ``ν = 0, 0.25, 0.5``. They are interpolated linearly in ``g`` and
then in ``ν`` by quadratic Lagrange interpolation of ``1/C`` through ``ν = 0, 0.25, 0.5`` (as Vollebregt's
CONTACT does). Below ``g = 0.1`` Kalker's asymptotes of the slender contact (Kalker 1967) are used.
"""

from __future__ import annotations

import csv
import functools
import importlib.resources
import math

import jax
import jax.numpy as jnp
import numpy as np

from ..core.checks import as_float, require, require_elastic
from ..core.safe import clamp, positive_or
from .hertz import circular_patch_radius

__all__ = [
    "kalker_coefficients",
    "circular_kalker_coefficients",
    "circular_creep_coefficient",
    "kalker_table",
    "creep_coefficients",
    "kalker_stiffnesses",
    "linear_creep_forces",
]

_G_MIN = 0.1  # smallest g of the table; asymptotes below
_NU_NODES = (0.0, 0.25, 0.5)


def _load_table() -> np.ndarray:
    """Kalker's table as an array ``[case, row, nu, coef]``: case 0 is ``a <= b``, 1 is ``a > b``; rows g=0.1…1."""
    path = importlib.resources.files("jaxrail").joinpath("data", "kalker_linear_coefficients.csv")
    table = np.full((2, 10, 3, 3), np.nan)
    with path.open("r", encoding="utf-8") as f:
        rows = [line for line in f if not line.lstrip().startswith("#")]
    for rec in csv.DictReader(rows):
        case = {"a_le_b": 0, "a_gt_b": 1}[rec["case"]]
        row = int(round(float(rec["g"]) * 10)) - 1
        inu = _NU_NODES.index(float(rec["nu"]))
        table[case, row, inu] = [float(rec["C11"]), float(rec["C22"]), float(rec["C23"])]
    if np.isnan(table).any():
        raise RuntimeError("kalker_linear_coefficients.csv is incomplete")
    return table


_TABLE = _load_table()


def kalker_table() -> np.ndarray:
    """A copy of Kalker's table, shape ``(2, 10, 3, 3)`` = ``[case (a<=b, a>b), g=0.1…1.0, ν=0,.25,.5, C11/C22/C23]``."""
    return _TABLE.copy()


def _asymptotes(g, nu, a_le_b: bool):
    """Kalker's asymptotes for ``g = min(a/b, b/a) → 0`` (Kalker 1967); ``g > 0`` required."""
    pi = math.pi
    if a_le_b:  # a << b: the contact is a thin strip across the rolling direction
        c11 = pi**2 / (4.0 * (1.0 - nu))
        c22 = jnp.full_like(g, pi**2 / 4.0) + 0.0 * nu
        c23 = pi * jnp.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (jnp.log(16.0 / g) - 5.0))
    else:  # a >> b: a long strip along the rolling direction
        lam = jnp.log(16.0 / g**2)
        ln4 = math.log(4.0)
        c11 = 2.0 * pi / ((lam - 2.0 * nu) * g) * (1.0 + (3.0 - ln4) / (lam - 2.0 * nu))
        d = (1.0 - nu) * lam + 2.0 * nu
        c22 = 2.0 * pi / g * (1.0 + (1.0 - nu) * (3.0 - ln4) / d) / d
        c23 = 2.0 * pi / (3.0 * g**1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
    return c11 * jnp.ones_like(g), c22, c23 * jnp.ones_like(nu)


def _table_interp(g, nu, case: int):
    """Linear interpolation in ``g ∈ [0.1, 1]`` then Lagrange interpolation of ``1/C`` in ``ν``."""
    tab = jnp.asarray(_TABLE[case], dtype=g.dtype)  # (10 rows, 3 nu, 3 coef)
    x = clamp(g * 10.0 - 1.0, 0.0, 9.0)  # fractional row index
    i0 = jnp.minimum(jnp.floor(x), 8.0).astype(jnp.int32)  # no gradient through the index
    w = (x - i0.astype(x.dtype))[..., None, None]
    c = (1.0 - w) * tab[i0] + w * tab[i0 + 1]  # (..., 3 nu, 3 coef)
    nu_ = nu[..., None]
    l0 = (nu_ - 0.25) * (nu_ - 0.5) * 8.0
    l1 = -(nu_ - 0.5) * nu_ * 16.0
    l2 = nu_ * (nu_ - 0.25) * 8.0
    inv = l0 / c[..., 0, :] + l1 / c[..., 1, :] + l2 / c[..., 2, :]
    return inv[..., 0] ** -1, inv[..., 1] ** -1, inv[..., 2] ** -1


def _one_case(g, nu, case: int, blend: bool):
    g_tab = clamp(g, _G_MIN)
    g_asy = clamp(g, 1e-12, _G_MIN)
    tab = _table_interp(g_tab, nu, case)
    asy = _asymptotes(g_asy, nu, case == 0)
    if blend:
        # table and asymptotes at the edge g = 0.1 (constants of ν): spread their difference linearly down to g = 0
        t_edge = _TABLE[case, 0]  # (3 nu, 3 coef) at g = 0.1
        inv_edge = [_lagrange_inv(nu, t_edge[:, i]) for i in range(3)]
        s_edge = _asymptotes(jnp.full_like(g, _G_MIN), nu, case == 0)
        asy = tuple(s + (1.0 / ie - se) * (g_asy / _G_MIN) for s, ie, se in zip(asy, inv_edge, s_edge))
    return tuple(jnp.where(g >= _G_MIN, t, s) for t, s in zip(tab, asy))


def _lagrange_inv(nu, c):
    """``1/C(ν)`` interpolated quadratically through ``ν = 0, 0.25, 0.5`` from the three values ``c``."""
    return ((nu - 0.25) * (nu - 0.5) * 8.0 / c[0] - (nu - 0.5) * nu * 16.0 / c[1] + nu * (nu - 0.25) * 8.0 / c[2])


def kalker_coefficients(a_over_b, nu, *, blend: bool = True):
    """Kalker's linear creep coefficients ``C11, C22, C23`` of an elliptic contact (report 46,22; Kalker table E.3).

    ``T_x = G a b C11 ν_x``, ``T_y = G a b C22 ν_y + G (a b)^{3/2} C23 φ`` (``G`` shear modulus, ``φ`` spin in 1/m).

    Args:
        a_over_b: ratio of the semi-axis ``a`` in the rolling direction to the lateral semi-axis ``b``; ``> 0``
            (dimensionless, any shape).
        nu: Poisson's ratio, ``0 <= ν <= 0.5`` (broadcasts against ``a_over_b``).
        blend: below ``g = min(a/b, b/a) = 0.1`` Kalker's asymptotes are used. The bare asymptotes jump by up to 6 %
            against the table at ``g = 0.1`` (CONTACT switches with that jump); with ``blend=True`` (default) the
            jump is spread linearly in ``g`` down to ``g = 0`` (``C = C_asym(g) + (C_tab(0.1) − C_asym(0.1)) g/0.1``),
            so the coefficients are continuous and still tend to the asymptotes. ``blend=False`` switches.

    Returns:
        ``(C11, C22, C23)``, dimensionless, broadcast shape of the inputs.

    Validity: table range ``0.1 <= g <= 1`` to Kalker's printed three digits; asymptotes exact as ``g → 0``.
    Interpolation: linear in ``g``, then quadratic Lagrange interpolation of ``1/C`` in ``ν`` (CONTACT's rule).

    Example:
        >>> import jaxrail as jr
        >>> C11, C22, C23 = jr.contact.kalker_coefficients(1.0, 0.25)   # 4.12, 3.67, 1.47
    """
    a_over_b, nu = as_float(a_over_b, nu)
    require(a_over_b > 0, "a_over_b must be > 0", got=a_over_b)
    require((nu >= 0) & (nu <= 0.5), "poisson ratio nu must lie in [0, 0.5]", got=nu)
    return _kalker_core(a_over_b, nu, blend)


@functools.partial(jax.jit, static_argnums=2)
def _kalker_core(a_over_b, nu, blend):
    a_over_b, nu = jnp.broadcast_arrays(a_over_b, nu)
    r = positive_or(a_over_b)
    le = r <= 1.0
    g = jnp.where(le, r, 1.0 / r)
    c_le = _one_case(g, nu, 0, blend)
    c_gt = _one_case(g, nu, 1, blend)
    return tuple(jnp.where(le, x, y) for x, y in zip(c_le, c_gt))


def circular_kalker_coefficients(nu):
    """Kalker's ``C11, C22, C23`` of a circular contact (``a = b``) at Poisson's ratio ``nu`` (report 46,22).

    The same values as :func:`kalker_coefficients` ``(1.0, nu)`` (the table's row ``g = 1``, quadratic Lagrange
    interpolation of ``1/C`` in ``ν``), computed without the interpolation in ``g``: a far smaller program inside a
    traced model. ``0 <= ν <= 0.5`` (not checked here: callers validate the vehicle).

    Example:
        >>> C11, C22, C23 = jr.contact.circular_kalker_coefficients(0.25)   # 4.12, 3.67, 1.47
    """
    nu = as_float(nu)
    row = _TABLE[0, -1]  # a <= b, g = 1: (3 nu, 3 coef)
    return tuple(_lagrange_inv(nu, row[:, i]) ** -1 for i in range(3))


def circular_creep_coefficient(normal_force, curvature_sum, young_modulus, poisson):
    """Creep coefficient ``κ = T / (N ν) = G a² C11(1, ν) / N`` of a circular Hertz contact (report 46,21).

    The circle has the curvature sum ``Σ`` of the actual contact (46,15 with ``m = n = 1``):
    ``a = (3 N (1 − ν²) / (E Σ))^{1/3}`` (:func:`~jaxrail.contact.circular_patch_radius`), ``G = E / (2 (1 + ν))``.
    For ``ν = 0`` this is ``16 E a² / (3π N)`` (46,21) up to the table's rounding ``C11(1, 0) = 3.40``
    (exact ``π²·…``: ``32/(3π) = 3.395``).
    ``κ ∝ N^{-1/3}``; Table III of the report is ``N κ / (E a²) = C11 / (2 (1 + ν))``.

    Args:
        normal_force: ``N`` in newton, ``> 0``.
        curvature_sum: ``Σ = 1/ρ_y + 1/ρ_x* + 1/ρ_y*`` in 1/m, ``> 0``.
        young_modulus: ``E`` in pascal, ``> 0``.
        poisson: ``ν`` in ``[0, 0.5]``.

    Returns:
        ``κ`` (dimensionless), broadcast shape of the inputs. Inside ``jit`` a non-positive ``N`` or ``Σ`` (contact
        lost) gives ``κ = 0`` with zero gradient instead of an error (``T = κ N ν`` is then 0 either way).

    Example:
        >>> import jaxrail as jr
        >>> kappa = jr.contact.circular_creep_coefficient(50e3, 1 / 0.46 + 1 / 0.3, 2.1e11, 0.28)
    """
    n_, s_, e_, p_ = as_float(normal_force, curvature_sum, young_modulus, poisson)
    require(n_ > 0, "normal_force must be > 0 (N)", got=n_)
    require(s_ > 0, "curvature_sum must be > 0 (1/m)", got=s_)
    require_elastic(e_, p_)
    return _circular_core(n_, s_, e_, p_)


@jax.jit
def _circular_core(n_, s_, e_, p_):
    ok = (n_ > 0) & (s_ > 0) & (e_ > 0)
    n_safe = jnp.where(ok, n_, 1.0)
    g_mod = jnp.where(ok, e_, 1.0) / (2.0 * (1.0 + p_))
    a = circular_patch_radius(n_, s_, e_, p_)
    c11 = circular_kalker_coefficients(clamp(p_, 0.0, 0.5))[0]
    kappa = g_mod * a * a * c11 / n_safe
    return jnp.where(ok, kappa, 0.0)


def creep_coefficients(patch, normal_force):
    """Kalker's creep coefficients ``κ_x, κ_y`` and spin coefficient ``κ_s`` of a contact (report 46,21–22).

    ``κ_x = G a b C11 / N``, ``κ_y = G a b C22 / N`` (dimensionless), ``κ_s = G (a b)^{3/2} C23 / N`` (m), so that for
    small creepages ``τ_x = κ_x ν_x``, ``τ_y = κ_y ν_y + κ_s φ``. ``N <= 0`` (contact lost) gives zeros.

    Args:
        patch: a :class:`~jaxrail.contact.ContactPatch`.
        normal_force: ``N`` (newton).

    Example:
        >>> kx, ky, ks = creep_coefficients(ContactPatch(6e-3, 4e-3, 8.2e10, 0.28), 50e3)
    """
    n_ = as_float(normal_force)
    fx, fy, fs = kalker_stiffnesses(patch)
    pos = n_ > 0
    n_safe = jnp.where(pos, n_, 1.0)
    return tuple(jnp.where(pos, f / n_safe, 0.0) for f in (fx, fy, fs))


def kalker_stiffnesses(patch):
    """``(G a b C11, G a b C22, G (a b)^{3/2} C23)``: Kalker's linear force per unit creepage (N, N, N·m).

    Zero for a degenerate patch (``a b = 0``), with zero gradient. Uses ``patch.coefficients`` when given.
    """
    a, b, gm, nu = as_float(patch.a, patch.b, patch.shear_modulus, patch.poisson)
    if patch.coefficients is None:
        return _stiffness_core(a, b, gm, nu)
    c = jnp.asarray(patch.coefficients)
    return _scaled_stiffness(a, b, gm, c[..., 0], c[..., 1], c[..., 2])


@jax.jit
def _stiffness_core(a, b, gm, nu):
    ok = (a > 0) & (b > 0)
    a_s = jnp.where(ok, a, 1.0)
    b_s = jnp.where(ok, b, 1.0)
    c11, c22, c23 = _kalker_core(a_s / b_s, clamp(nu, 0.0, 0.5), True)
    return _scaled_stiffness(a, b, gm, c11, c22, c23)


def _scaled_stiffness(a, b, gm, c11, c22, c23):
    ok = (a > 0) & (b > 0)
    a_s = jnp.where(ok, a, 1.0)
    b_s = jnp.where(ok, b, 1.0)
    ab = a_s * b_s
    fx = jnp.where(ok, gm * ab * c11, 0.0)
    fy = jnp.where(ok, gm * ab * c22, 0.0)
    fs = jnp.where(ok, gm * ab * jnp.sqrt(ab) * c23, 0.0)
    return fx, fy, fs


def linear_creep_forces(creepage_x, creepage_y, spin, patch):
    """Kalker's linear creep forces (report 46,22): ``T_x = G a b C11 ν_x``, ``T_y = G a b C22 ν_y + G (ab)^{3/2} C23 φ``.

    No saturation (valid for ``|T| << μ N``). Units: creepages dimensionless, ``spin`` 1/m, forces in newton, with the
    sign of the creepage. Returns ``(T_x, T_y)``.
    """
    vx, vy, sp = as_float(creepage_x, creepage_y, spin)
    fx, fy, fs = kalker_stiffnesses(patch)
    return fx * vx, fy * vy + fs * sp
