"""Creep laws between the linear limit and full sliding, their gradients there, and per-axle gradients (issue 26).

The references are written here from the papers, in plain NumPy, not from the package's code:

- Vermeulen & Johnson (1964) in the polynomial form used by Shen, Hedrick & Elkins (1983): with ``x = |T_lin|/(μN)``,
  ``|T|/(μN) = x − x²/3 + x³/27`` for ``x < 3``, ``1`` beyond, ``T`` parallel to ``T_lin`` (the package documents
  ``1 − (1 − u)³`` with ``u = x/3``, the same polynomial). Vermeulen–Johnson without spin, Shen–Hedrick–Elkins with
  Kalker's spin force inside ``T_lin``.
- Polach (1999, 2005): ``F = (2 μN/π) [k_A ε/(1 + (k_A ε)²) + arctan(k_S ε)]`` with the gradient of the tangential
  stress ``ε = G π a b c_jj s_C/(4 μN)``, and the spin force ``F_yS = (9/16) a μN K_M [1 + 6.3 (1 − e^{−a/b})] φ/s_C``
  with ``K_M = |ε_S| (δ³/3 − δ²/2 + 1/6) − (1/3) sqrt((1 − δ²)³)`` (Polach's sign convention, the force opposing the
  creepage; this package's forces have the sign of the creepage, so the reference flips both signs).

Kalker's coefficients ``C11, C22, C23`` come from :func:`jaxrail.contact.kalker_coefficients` (tested against
Kalker's table elsewhere); what is checked here is what each law does with them.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
import jaxrail.contact as jc

MU, N0, G_STEEL, NU_STEEL = 0.3, 5e4, 8.2e10, 0.28
# two patch shapes, as one batched patch of shape (2,): a > b and a < b
A_SEMI, B_SEMI = np.array([6e-3, 3e-3]), np.array([4e-3, 7e-3])
X_MID = np.array([0.5, 1.0, 2.0, 2.9])  # |T_lin|/(μN): between the linear limit (0) and full sliding (3)


@pytest.fixture(scope="module")
def patch():
    return jc.ContactPatch(a=A_SEMI, b=B_SEMI, shear_modulus=G_STEEL, poisson=NU_STEEL)


def _kalker():
    """``(C11, C22, C23)`` of each patch, shape (2,) each."""
    return tuple(np.asarray(c) for c in jc.kalker_coefficients(A_SEMI / B_SEMI, NU_STEEL))


def _linear(patch, vx, vy, sp):
    """Kalker's linear forces ``(G a b C11 ν_x, G a b C22 ν_y + G (ab)^{3/2} C23 φ)`` (sign of the creepage)."""
    c11, c22, c23 = _kalker()
    gab = G_STEEL * A_SEMI * B_SEMI
    return gab * c11 * vx, gab * c22 * vy + gab * np.sqrt(A_SEMI * B_SEMI) * c23 * sp


def _vermeulen_johnson_ref(tx_lin, ty_lin, limit):
    """Vermeulen–Johnson / Shen–Hedrick–Elkins: ``F' = μN (x − x²/3 + x³/27)`` (``x < 3``), ``μN`` beyond."""
    f = np.hypot(tx_lin, ty_lin)
    x = f / limit
    f_sat = np.where(x < 3.0, limit * (x - x**2 / 3.0 + x**3 / 27.0), limit)
    return tx_lin * f_sat / f, ty_lin * f_sat / f


def _directions():
    """Creepage directions (unit ``(cos θ, sin θ)``), shape (n_dir, 1) each, broadcasting against the patches."""
    theta = np.array([0.0, 0.4, np.pi / 2, 2.2, -0.9, np.pi])[:, None]
    return np.cos(theta), np.sin(theta)


@pytest.mark.parametrize("law_name", ["VermeulenJohnson", "ShenHedrickElkins"])
def test_cubic_laws_match_the_published_polynomial_at_mid_creepage(law_name, patch):
    """Vermeulen–Johnson and Shen–Hedrick–Elkins at ``x = |T_lin|/(μN) = 0.5, 1, 2, 2.9`` (and 3.5, saturated), six
    directions of ``(ν_x, ν_y)``, two patch shapes, and for Shen–Hedrick–Elkins a spin that adds to or opposes the
    lateral force: the published polynomial ``x − x²/3 + x³/27`` applied to the resultant of Kalker's linear forces.

    Tolerance: 1e-12 relative to ``μN`` per component (a few hundred ulp; the two evaluations of the same polynomial
    differ by round-off only, ~1e-15). A coefficient 28 for 27 moves ``|T|/(μN)`` by ``x³/756`` = 3e-2 at ``x = 2.9``.
    """
    law = getattr(jc, law_name)(mu=MU)
    cx, cy = _directions()
    spins = [0.0] if law_name == "VermeulenJohnson" else [0.0, 0.5, -1.2]  # 1/m
    x_all = np.append(X_MID, 3.5)
    for phi in spins:
        # unit-magnitude translational creepage along each direction with spin phi * |ν|, then scaled to hit x
        tx1, ty1 = _linear(patch, cx, cy, phi)
        unit = np.hypot(tx1, ty1)  # |T_lin| per unit |ν|, (n_dir, 2)
        nu = x_all[:, None, None] * MU * N0 / unit  # (n_x, n_dir, 2)
        vx, vy, sp = nu * cx, nu * cy, nu * phi
        tx, ty = (np.asarray(t) for t in law(vx, vy, sp, patch, N0))
        rx, ry = _vermeulen_johnson_ref(*_linear(patch, vx, vy, sp), MU * N0)
        np.testing.assert_allclose(tx, rx, rtol=1e-12, atol=1e-12 * MU * N0)
        np.testing.assert_allclose(ty, ry, rtol=1e-12, atol=1e-12 * MU * N0)
        np.testing.assert_allclose(np.hypot(tx, ty)[-1], MU * N0, rtol=1e-14)  # x = 3.5: full sliding


def _polach_ref(vx, vy, sp, k_a=1.0, k_s=1.0):
    """Polach's forces, written from the papers (1999 eqs. for ε, K_M, ε_S; 2005 for k_A, k_S), this package's sign.

    ``s_yC = s_y + φ a`` if ``|s_y + φ a| > |s_y|`` else ``s_y``; ``s_C = sqrt(s_x² + s_yC²)``; ``s = sqrt(s_x² +
    s_y²)``; ``c_jj = sqrt((c11 s_x/s)² + (c22 s_y/s)²)``; ``ε = G π a b c_jj s_C/(4 μN)``;
    ``F = (2 μN/π)(k_A ε/(1 + (k_A ε)²) + arctan(k_S ε))``; ``F_x = F s_x/s_C``, ``F_y = F s_y/s_C + F_yS``.
    """
    c11, c22, c23 = _kalker()
    a, b, g, q_mu = A_SEMI, B_SEMI, G_STEEL, MU * N0
    s_y_spin = vy + sp * a
    s_yc = np.where(np.abs(s_y_spin) > np.abs(vy), s_y_spin, vy)
    s_c = np.sqrt(vx**2 + s_yc**2)
    s = np.sqrt(vx**2 + vy**2)
    c_jj = np.sqrt((c11 * vx / s) ** 2 + (c22 * vy / s) ** 2)
    eps = g * np.pi * a * b * c_jj * s_c / (4.0 * q_mu)
    f = 2.0 * q_mu / np.pi * (k_a * eps / (1.0 + (k_a * eps) ** 2) + np.arctan(k_s * eps))
    shape = 1.0 + 6.3 * (1.0 - np.exp(-a / b))
    eps_s = 8.0 / 3.0 * g * b * np.sqrt(a * b) / q_mu * c23 * s_yc / shape
    delta = (eps_s**2 - 1.0) / (eps_s**2 + 1.0)
    k_m = np.abs(eps_s) * (delta**3 / 3.0 - delta**2 / 2.0 + 1.0 / 6.0) - np.sqrt((1.0 - delta**2) ** 3) / 3.0
    f_ys = 9.0 / 16.0 * a * q_mu * k_m * shape * sp / s_c
    # Polach: F_x = −F s_x/s_C, F_y = −F s_y/s_C + F_yS with K_M < 0; this package: the opposite sign throughout
    return f * vx / s_c, f * vy / s_c - f_ys


@pytest.mark.parametrize("k_a, k_s", [(1.0, 1.0), (0.7, 0.35)])
def test_polach_matches_the_published_formula_with_spin(k_a, k_s, patch):
    """Polach's method at mid creepage (``ε`` from 0.1 to ~6), six directions of ``(ν_x, ν_y)``, spins that
    augment ``s_yC`` (``|s_y + φ a| > |s_y|``) and that do not, ``|ε_S|`` from ~0.01 to ~6, the 1999 method
    (``k_A = k_S = 1``) and the 2005 reduction factors. The spin terms (``ε_S``, ``δ``, ``K_M``, ``F_yS``) had no
    test against the formula before.

    Tolerance: 1e-12 relative to ``μN`` per component. The package rewrites ``(1 − δ²)^{3/2}/|ε_S|`` as
    ``8 ε_S²/(1 + ε_S²)³`` and factors ``ε`` out of ``F``; both are exact identities, differing by round-off
    (measured 5e-16 ``μN``).
    """
    law = jc.Polach(mu=MU, k_a=k_a, k_s=k_s)
    cx, cy = _directions()
    mag = np.array([2e-4, 1e-3, 3e-3, 1e-2])[:, None, None]  # |ν|: ε ~ 0.1 ... 6 on these patches
    for phi_per_nu in (0.0, 0.8, -0.8, 4.0):  # φ = phi_per_nu · |ν| / a  (1/m): small to spin-dominated
        vx, vy = mag * cx, mag * cy
        sp = phi_per_nu * mag / A_SEMI + 0.0 * vx
        tx, ty = (np.asarray(t) for t in law(vx, vy, sp, patch, N0))
        rx, ry = _polach_ref(vx, vy, sp, k_a, k_s)
        np.testing.assert_allclose(tx, rx, rtol=1e-12, atol=1e-12 * MU * N0)
        np.testing.assert_allclose(ty, ry, rtol=1e-12, atol=1e-12 * MU * N0)
    # both branches of s_yC and a wide range of ε_S were exercised: the spin force is a real part of T_y
    rx0, ry0 = _polach_ref(mag * cx, mag * cy, 0.0 * mag * cx, k_a, k_s)
    assert np.max(np.abs(ry - ry0)) > 0.1 * MU * N0


# --- finite-difference gradients at mid creepage -----------------------------------------------------------------

FD_LAWS = {
    "Levi": jc.Levi(mu=MU),
    "Chartet": jc.Chartet(mu=MU),
    "VermeulenJohnson": jc.VermeulenJohnson(mu=MU),
    "ShenHedrickElkins": jc.ShenHedrickElkins(mu=MU),
    "Polach": jc.Polach(mu=MU),
    "Polach2005": jc.Polach(mu=MU, k_a=0.7, k_s=0.35),
}

# (ν_x, ν_y, φ [1/m], N [N], μ): x = |T_lin|/(μN) from 0.37 to 2.47 on the two patches; away from the cubic's
# C¹ point x = 3 and from Polach's switch |s_y + φa| = |s_y| (s_y = −φa/2 or φ = 0)
FD_POINTS = np.array([
    [1.0e-3, -6.0e-4, 0.3, N0, MU],
    [-4.0e-4, 1.5e-3, -0.8, 0.7 * N0, 0.25],
    [3.0e-3, 4.5e-4, 2.25, 1.3 * N0, 0.35],
])


@pytest.mark.parametrize("name", FD_LAWS)
def test_gradient_at_mid_creepage_matches_central_differences(name, patch):
    """``∂(T_x, T_y)/∂(ν_x, ν_y, φ, N, μ)`` by ``jax.jacrev`` (reverse mode, as ``jax.grad``) against central
    differences, at three points of mid creepage and two patch shapes (the patch held fixed when ``N`` moves: the
    law's own dependence on its normal-force argument).

    Step ``h = 1e-4 |p_j|`` in each variable ``p_j``. Compared: ``p_j ∂T/∂p_j`` in units of ``μN``. Truncation error
    of the central difference ``(h²/6) p_j ∂³T/∂p_j³``: the laws vary on the scale of ``p_j`` itself (``x`` of order
    one), so ``p_j³ ∂³T/∂p_j³ = O(μN)`` and the error is ``~1e-9 μN``; round-off ``~ε_mach T/1e-4 ~ 2e-12 μN``.
    Tolerance 1e-7 ``μN`` (measured below 1e-8). A gradient that misses one path (e.g. a stop-gradient on the
    saturation factor, or on Polach's spin term) is wrong by O(1) ``μN``.
    """
    law = FD_LAWS[name]

    def forces(p):
        vx, vy, sp, n_force, mu = p
        return jnp.stack(eqx.tree_at(lambda l: l.mu, law, mu).forces(vx, vy, sp, patch, n_force))  # (2, 2 patches)

    jac = np.asarray(eqx.filter_jit(jax.vmap(jax.jacrev(forces)))(jnp.asarray(FD_POINTS)))  # (3, 2, 2, 5)
    h = 1e-4 * np.abs(FD_POINTS)
    # all ± steps in one batched evaluation: rows point i, variable j, sign
    ups = FD_POINTS[:, None, :] + h[:, None, :] * np.eye(5)[None]
    dns = FD_POINTS[:, None, :] - h[:, None, :] * np.eye(5)[None]
    both = np.concatenate([ups, dns]).reshape(-1, 5)
    vals = np.asarray(eqx.filter_jit(jax.vmap(forces))(jnp.asarray(both))).reshape(2, 3, 5, 2, 2)
    fd = (vals[0] - vals[1]) / (2 * h[:, :, None, None])  # (3 points, 5 variables, 2 forces, 2 patches)
    fd = np.moveaxis(fd, 1, -1)  # (3, 2, 2, 5)
    scale = FD_POINTS[:, None, None, :] / (FD_POINTS[:, None, None, 4:5] * FD_POINTS[:, None, None, 3:4])
    err = np.abs(jac - fd) * scale  # p_j |∂T/∂p_j − FD| / (μN)
    assert np.all(np.isfinite(jac))
    assert err.max() <= 1e-7, (name, err.max(), np.unravel_index(err.argmax(), err.shape))
    # the points are really in the nonlinear range: the tangent is below Kalker's slope by a clear margin
    fx = np.asarray(jc.kalker_stiffnesses(patch)[0])
    assert np.all(jac[:, 0, :, 0] < 0.9 * fx)


# --- per-axle gradients, one axle at a time --------------------------------------------------------------------------


def test_critical_speed_gradient_per_axle_one_axle_at_a_time():
    """``∂V_c/∂k_x[i]`` for the elastically guided two-axle wagon with a different primary longitudinal stiffness on
    each axle (5 and 3 MN/m per axle box) and different wheelset yaw inertias (700 and 900 kg m²), so that the two
    axles' sensitivities differ (measured ``2.9e-7`` and ``8.3e-6`` m/s per N/m: a factor 29). Each component of
    ``jax.grad`` is compared with a central difference that moves only that axle's entry. Existing gradient tests
    scale whole fields (all axles together: ``test_bogie.py``'s ``k_x`` scale factor), so gradients swapped between
    axles, or summed onto one, would pass them.

    Step ``h = 1e-4 k_x[i]``: truncation ``(h²/6) ∂³V_c/∂k³ ~ 1e-8`` relative (``V_c`` varies on the scale of
    ``k`` itself), round-off of the crossing (~1e-10 m/s) over ``2h`` ~ 1e-10 m/s per kN/m. Tolerance 1e-5 relative
    per component (as ``test_bogie.py``; measured ~1e-8).
    """
    model = jr.SuspendedModel(jr.examples.two_axle_elastic(primary_longitudinal_stiffness=[5e6, 3e6],
                                                           wheelset_yaw_inertia=[700.0, 900.0]))
    k0 = jnp.array([5e6, 3e6])

    def vc(k):
        m = eqx.tree_at(lambda m: m.vehicle.primary_longitudinal_stiffness, model, k)
        return jr.linear_critical_speed(m, 5.0, 150.0)

    grad = np.asarray(eqx.filter_jit(jax.grad(vc))(k0))
    h = 1e-4 * np.asarray(k0)
    steps = jnp.asarray(np.concatenate([np.asarray(k0) + np.diag(h), np.asarray(k0) - np.diag(h)]))  # (4, 2)
    v = np.asarray(eqx.filter_jit(jax.vmap(vc))(steps))
    fd = (v[:2] - v[2:]) / (2 * h)
    np.testing.assert_allclose(grad, fd, rtol=1e-5)
    assert fd[1] > 10 * fd[0] > 0  # the axles differ: a swap is far outside the tolerance
