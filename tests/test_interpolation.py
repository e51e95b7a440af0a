"""The C2 spline slopes and the Gaussian smoothing of :mod:`jaxrail.core.interpolation`, and the C2 contact tables
built with them (``TabulatedGeometry.from_table(..., smoothing=w)``), against independent references."""

from math import erf, sqrt

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import jaxrail as jr
from jaxrail.core.interpolation import gaussian_smooth, hermite, hermite_uniform, spline_slopes


def test_spline_slopes_are_scipys_clamped_cubic_spline():
    """Against SciPy's cubic spline with the same end slopes, on a non-uniform grid and two columns (to rounding:
    both solve the same tridiagonal system)."""
    x = jnp.sort(jnp.asarray(np.random.default_rng(0).uniform(0.0, 3.0, 14)))
    f = jnp.stack([jnp.sin(x), jnp.exp(x)], axis=1)
    d = spline_slopes(x, f)
    xx = np.linspace(float(x[0]), float(x[-1]), 201)
    for j in range(2):
        ref = CubicSpline(np.asarray(x), np.asarray(f[:, j]), bc_type=((1, float(d[0, j])), (1, float(d[-1, j]))))
        np.testing.assert_allclose(np.asarray(d[:, j]), ref(np.asarray(x), 1), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.asarray(hermite(x, f[:, j], d[:, j], jnp.asarray(xx))), ref(xx),
                                   rtol=1e-12, atol=1e-12)
    # exact for quadratics (the end slopes are the end parabolas')
    np.testing.assert_allclose(np.asarray(spline_slopes(x, x**2)), 2 * np.asarray(x), atol=1e-12)


def test_spline_second_derivative_is_continuous_at_the_nodes():
    """C2: the second derivative from the left and from the right of every interior node agree (the C1 centred
    slopes of the same data jump there by much more)."""
    x0, dx = 0.0, 0.1
    x = x0 + dx * jnp.arange(21.0)
    f = jnp.tanh(8 * (x - 1.0))
    d2 = jax.vmap(jax.grad(jax.grad(lambda s, d: hermite_uniform(x0, dx, f, d, s))), in_axes=(0, None))
    eps = 1e-9
    for slopes, expect_c2 in ((spline_slopes(x, f), True), (jr.core.interpolation.centred_slopes(x, f), False)):
        jump = np.max(np.abs(np.asarray(d2(x[1:-1] + eps, slopes) - d2(x[1:-1] - eps, slopes))))
        assert (jump < 1e-5) == expect_c2, jump


def test_gaussian_smoothing_of_a_step_is_the_error_function():
    """A unit step smoothed with width w is Φ((x - x_j) / w), the jump half a cell before the first 1; to 5e-4: the
    discrete weights are a midpoint sum of the Gaussian on a grid of w / 8 (error about (dx / w)² / 24 = 6.5e-4
    of the density's peak; measured 1.7e-4)."""
    dx, w = 0.01, 0.08
    x = dx * np.arange(401) - 2.0
    step = jnp.asarray(np.where(x >= 0.0, 1.0, 0.0))
    g = np.asarray(gaussian_smooth(step, dx, w))
    ref = np.array([0.5 * (1 + erf((xi + 0.5 * dx) / (w * sqrt(2)))) for xi in x])  # the jump lies mid-cell
    np.testing.assert_allclose(g, ref, atol=5e-4)
    lin = jnp.asarray(3.0 * x + 1.0)
    inner = slice(40, -40)  # beyond 4 w of the ends: linear data are reproduced
    np.testing.assert_allclose(np.asarray(gaussian_smooth(lin, dx, w))[inner], np.asarray(lin)[inner], atol=1e-12)


@pytest.fixture(scope="module")
def s1002_table():
    return jr.contact_table(jr.profiles.s1002(), jr.profiles.uic60(), y=jnp.linspace(-0.012, 0.012, 241))


def test_smoothed_table_is_c2_and_equals_the_table_away_from_its_jumps(s1002_table):
    """S1002/UIC60 1:40 has contact-point jumps of delta_r at 0.25, 4.85 and 6.25 mm. Smoothed with w = 0.1 mm, the
    C2 table's second derivative is continuous at its nodes (to 1e-6 of its largest value: rounding), and away from
    the jumps (more than 4 w) it is the table: to 2 µm of delta_r on the tread, 1 % on the flange (smoothing
    changes a curved function by about its curvature times w²/2)."""
    w = 1e-4
    geo = jr.TabulatedGeometry.from_table(s1002_table, smoothing=w)
    assert float(geo.dy) <= w / 2 + 1e-15
    nodes = geo.y0 + geo.dy * jnp.arange(5.0, geo.values.shape[0] - 5)
    d2 = jax.vmap(jax.jacfwd(jax.jacfwd(geo)))
    jump = np.abs(np.asarray(d2(nodes + 1e-14) - d2(nodes - 1e-14)))  # either side of each node
    scale = np.max(np.abs(np.asarray(d2(nodes))), axis=0)
    assert np.all(jump.max(axis=0) <= 1e-6 * scale + 1e-12)
    ys = np.linspace(-0.011, 0.011, 881)
    far = np.all(np.abs(np.abs(ys)[:, None] - np.array([0.25e-3, 4.85e-3, 6.25e-3])) > 4 * w, axis=1)
    ref = np.asarray(s1002_table.at(jnp.asarray(ys[far])).delta_r)
    got = np.asarray(jax.vmap(geo)(jnp.asarray(ys[far])))
    tread = np.abs(ys[far]) < 4.85e-3
    np.testing.assert_allclose((got[:, 4] - got[:, 5])[tread], ref[tread], atol=2e-6)
    # on the flange root and flange (delta_r up to 25 mm, its slope changing from 5 to 80 within 0.2 mm around
    # 6.3 mm): within 1 % (measured 0.37 %)
    np.testing.assert_allclose((got[:, 4] - got[:, 5])[~tread], ref[~tread], rtol=1e-2)
    # odd in y as the table is (symmetric profiles and grid)
    np.testing.assert_allclose(np.asarray(jax.vmap(geo)(jnp.asarray(ys)))[:, 4] - np.asarray(
        jax.vmap(geo)(jnp.asarray(-ys)))[:, 5], 0.0, atol=1e-12)


@pytest.mark.parametrize("width", [0.0, -1e-4, 0.01])
def test_smoothing_width_out_of_range_is_refused_saying_what_to_give(s1002_table, width):
    with pytest.raises(ValueError, match="smoothing must be a Gaussian width"):
        jr.TabulatedGeometry.from_table(s1002_table, smoothing=width)
