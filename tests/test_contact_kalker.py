"""Kalker's linear theory (report 46,21–22): table rows, asymptotes, Table III, creep coefficients."""

import csv
import importlib.resources

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail.contact as jc

E_STEEL, NU_STEEL = 2.1e11, 0.28

# Table III of the report: N κ / (E a²) of a circular contact against ν
TABLE_III_NU = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
TABLE_III_KX = np.array([1.698, 1.659, 1.644, 1.651, 1.681, 1.735])
TABLE_III_KY = np.array([1.698, 1.591, 1.504, 1.434, 1.376, 1.327])


def _csv_rows():
    path = importlib.resources.files("jaxrail").joinpath("data", "kalker_linear_coefficients.csv")
    with path.open() as f:
        return list(csv.DictReader(line for line in f if not line.startswith("#")))


def test_table_rows_reproduced():
    rows = _csv_rows()
    assert len(rows) == 60
    for r in rows:
        g, nu = float(r["g"]), float(r["nu"])
        a_over_b = g if r["case"] == "a_le_b" else 1.0 / g
        c = jc.kalker_coefficients(a_over_b, nu)
        # at the nodes the interpolation returns the tabulated numbers (round-off of 1/(1/C) and of 1/g)
        np.testing.assert_allclose(c, [float(r["C11"]), float(r["C22"]), float(r["C23"])], rtol=1e-12)


def test_interpolation_between_rows_and_in_nu():
    # midway between rows: the mean (linear in g); CONTACT's rule
    c = np.asarray(jc.kalker_coefficients(0.35, 0.0))
    np.testing.assert_allclose(c, [(2.68 + 2.78) / 2, (2.68 + 2.78) / 2, (0.607 + 0.72) / 2], rtol=1e-12)
    # in ν: 1/C is quadratic through the three nodes
    nu = 0.1
    l0, l1, l2 = (nu - 0.25) * (nu - 0.5) * 8, -(nu - 0.5) * nu * 16, nu * (nu - 0.25) * 8
    inv = l0 / 3.40 + l1 / 4.12 + l2 / 5.20
    np.testing.assert_allclose(jc.kalker_coefficients(1.0, nu)[0], 1 / inv, rtol=1e-12)


def _raw_asymptotes(g, nu, a_le_b):
    pi = np.pi
    if a_le_b:
        return (pi**2 / (4 * (1 - nu)), pi**2 / 4,
                pi * np.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (np.log(16 / g) - 5)))
    lam = np.log(16 / g**2)
    d = (1 - nu) * lam + 2 * nu
    return (2 * pi / ((lam - 2 * nu) * g) * (1 + (3 - np.log(4)) / (lam - 2 * nu)),
            2 * pi / g * (1 + (1 - nu) * (3 - np.log(4)) / d) / d,
            2 * pi / (3 * g**1.5 * ((1 - nu) * lam - 2 + 4 * nu)))


@pytest.mark.parametrize("a_le_b", [True, False])
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_asymptotes_continuity_at_g_01(a_le_b, nu):
    g = 0.1
    ratio = g if a_le_b else 1 / g
    table = np.asarray(jc.kalker_coefficients(ratio, nu))
    raw = np.asarray(_raw_asymptotes(g, nu, a_le_b))
    # the leading-order asymptotes meet the table at g = 0.1 only to ~6 % (largest: C23, a << b, nu = 0.5: 6.0 %)
    np.testing.assert_allclose(raw, table, rtol=0.065)
    # switching (CONTACT's rule, blend=False) gives exactly the asymptotes just below 0.1
    just_below = g * (1 - 1e-12)
    r_below = just_below if a_le_b else 1 / just_below
    np.testing.assert_allclose(jc.kalker_coefficients(r_below, nu, blend=False), raw, rtol=1e-9)
    # the blended default is continuous at g = 0.1 (the jump is spread linearly to g = 0); 1e-9: the g-step itself
    np.testing.assert_allclose(jc.kalker_coefficients(r_below, nu), table, rtol=1e-9)
    # and tends to the asymptotes as g → 0 (relative correction O(g^{1/2}) for C23, a << b; else smaller)
    tiny = 1e-6
    r_tiny = tiny if a_le_b else 1 / tiny
    np.testing.assert_allclose(jc.kalker_coefficients(r_tiny, nu), _raw_asymptotes(tiny, nu, a_le_b), rtol=2e-3)


def test_kalker_gradients_finite():
    f = jax.grad(lambda r, nu: sum(jc.kalker_coefficients(r, nu)), argnums=(0, 1))
    r, nu = np.meshgrid([1e-3, 0.05, 0.1, 0.5, 1.0, 2.0, 10.0, 30.0], [0.0, 0.28, 0.5])
    dr_all, dnu_all = jax.jit(jax.vmap(f))(r.ravel(), nu.ravel())
    assert np.all(np.isfinite(dr_all)) and np.all(np.isfinite(dnu_all))
    # inside a table cell the derivative is the slope of the row (linear in g); ν = 0 exactly (no 1/2 from a clip)
    dr, _ = f(0.35, 0.0)
    np.testing.assert_allclose(dr, ((2.78 - 2.68) * 2 + (0.72 - 0.607)) / 0.1, rtol=1e-10)


def test_circular_kalker_coefficients_equal_the_table_at_g_1():
    """The circular shortcut is the g = 1 row of the same interpolation: equal to the last bit, gradients too."""
    for nu in (0.0, 0.1, 0.25, 0.28, 0.3, 0.5):
        a = np.asarray(jc.circular_kalker_coefficients(nu))
        b = np.asarray(jc.kalker_coefficients(1.0, nu))
        np.testing.assert_array_equal(a, b)
    ga = jax.grad(lambda n: sum(jc.circular_kalker_coefficients(n)))(0.28)
    gb = jax.grad(lambda n: sum(jc.kalker_coefficients(1.0, n)))(0.28)
    assert float(ga) == pytest.approx(float(gb), rel=1e-13)


def test_table_iii():
    nu = TABLE_III_NU
    c11, c22, _ = jc.kalker_coefficients(np.ones_like(nu), nu)
    kx = np.asarray(c11) / (2 * (1 + nu))
    ky = np.asarray(c22) / (2 * (1 + nu))
    dev = np.concatenate([kx - TABLE_III_KX, ky - TABLE_III_KY])
    # within the Kalker table's three-digit rounding (~0.005); the largest deviation is 0.0034 (κ_x at ν = 0.2)
    assert np.abs(dev).max() < 0.0035
    # the same through the physical creep coefficient: N κ_x / (E a²) for a circular Hertz contact
    n_force, sigma = 5e4, 2 / 0.46 + 0.0
    for v, ref in zip(nu, kx):
        h = jc.hertz_contact(n_force, 1 / 0.46, 0.0, 1 / 0.46, E_STEEL, v)  # equal curvatures: a circle
        kappa_x, kappa_y, _ = jc.creep_coefficients(h.patch, n_force)
        np.testing.assert_allclose(n_force * kappa_x / (E_STEEL * h.a**2), ref, rtol=1e-10)  # round-off
        kc = jc.circular_creep_coefficient(n_force, sigma, E_STEEL, v)
        np.testing.assert_allclose(kc, kappa_x, rtol=1e-10)  # same circle, same formula


def test_circular_creep_coefficient_matches_46_21():
    n_force, sigma = 5e4, 1 / 0.46 + 1 / 0.3
    k = jc.circular_creep_coefficient(n_force, sigma, E_STEEL, 0.0)
    a = (3 * n_force / (E_STEEL * sigma)) ** (1 / 3)
    ref = 16 * E_STEEL * a**2 / (3 * np.pi * n_force)
    # (46,21) has C11(1, 0) = 32/(3π)·… = 3.395; the table prints 3.40: relative difference 0.14 %
    np.testing.assert_allclose(k, ref * 3.40 / (32 / (3 * np.pi)), rtol=1e-12)
    np.testing.assert_allclose(k, ref, rtol=2e-3)
    # scaling κ ∝ N^{-1/3} Σ^{-2/3}
    np.testing.assert_allclose(jc.circular_creep_coefficient(8 * n_force, sigma, E_STEEL, 0.0), k / 2, rtol=1e-12)


def test_circular_creep_coefficient_gradients_and_jit():
    f = jax.jit(jc.circular_creep_coefficient)
    args = (5e4, 5.5, E_STEEL, NU_STEEL)
    grads = jax.grad(jc.circular_creep_coefficient, argnums=(0, 1, 2, 3))(*args)
    for i, g in enumerate(grads):
        h = 1e-6 * args[i]
        up = list(args)
        dn = list(args)
        up[i] += h
        dn[i] -= h
        fd = (f(*up) - f(*dn)) / (2 * h)
        # central differences, relative step 1e-6: truncation ~1e-12, round-off ~1e-10 relative
        np.testing.assert_allclose(g, fd, rtol=1e-6)
    # contact lost inside jit: κ = 0, zero gradient, no NaN
    assert f(0.0, 5.5, E_STEEL, NU_STEEL) == 0.0
    assert jax.grad(f)(0.0, 5.5, E_STEEL, NU_STEEL) == 0.0
    # vectorized
    out = f(jnp.array([1e4, 5e4, 1e5]), 5.5, E_STEEL, NU_STEEL)
    assert out.shape == (3,) and np.all(np.diff(out) < 0)


@pytest.mark.parametrize(
    "args, match",
    [
        ((-1.0, 5.5, E_STEEL, 0.3), "normal_force"),
        ((5e4, 0.0, E_STEEL, 0.3), "curvature_sum"),
        ((5e4, 5.5, -1.0, 0.3), "young_modulus"),
        ((5e4, 5.5, E_STEEL, 0.7), "poisson"),
    ],
)
def test_bad_inputs_raise(args, match):
    with pytest.raises(ValueError, match=match):
        jc.circular_creep_coefficient(*args)


def test_kalker_bad_inputs():
    with pytest.raises(ValueError, match="a_over_b"):
        jc.kalker_coefficients(0.0, 0.3)
    with pytest.raises(ValueError, match="poisson"):
        jc.kalker_coefficients(1.0, -0.1)


def test_linear_forces_and_creep_coefficients():
    patch = jc.ContactPatch(a=6e-3, b=4e-3, shear_modulus=8.2e10, poisson=0.28)
    c11, c22, c23 = jc.kalker_coefficients(1.5, 0.28)
    tx, ty = jc.linear_creep_forces(1e-3, 2e-3, 0.5, patch)
    ab = 6e-3 * 4e-3
    np.testing.assert_allclose(tx, 8.2e10 * ab * c11 * 1e-3, rtol=1e-14)  # same formula
    np.testing.assert_allclose(ty, 8.2e10 * ab * (c22 * 2e-3 + np.sqrt(ab) * c23 * 0.5), rtol=1e-14)
    kx, ky, ks = jc.creep_coefficients(patch, 5e4)
    np.testing.assert_allclose([kx, ky, ks], [8.2e10 * ab * c11 / 5e4, 8.2e10 * ab * c22 / 5e4,
                                              8.2e10 * ab**1.5 * c23 / 5e4], rtol=1e-14)
    assert jc.creep_coefficients(patch, 0.0) == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="poisson"):
        jc.ContactPatch(a=6e-3, b=4e-3, shear_modulus=8.2e10, poisson=0.6)
