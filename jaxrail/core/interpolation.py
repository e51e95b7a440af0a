"""The one interpolation module of jaxrail: piecewise-cubic Hermite and linear interpolation in JAX.

Used by the contact tables (:mod:`jaxrail.geometry`), the wheelset geometry inside an ODE right-hand side and the
sampled track irregularities (:mod:`jaxrail.track`). All functions are pure, jittable, vmappable and
differentiable in the data and in ``x``; values are arrays of shape ``(m, ...)`` (the grid on axis 0).

Slopes for :func:`hermite`:

- :func:`centred_slopes`: second-order node slopes (weighted centred differences, one-sided at the ends); the
  interpolant is C1 and exact for quadratics, but it can over- and undershoot next to a jump.
- :func:`monotone_slopes`: Fritsch–Carlson (PCHIP-type) slopes: the interpolant stays inside the range of the two
  neighbouring table values on every interval (no new extrema), which is what a table with a jump of the contact
  point needs (an overshoot there would create rolling-radius differences that are not in the data).
- :func:`spline_slopes`: the slopes of the interpolating cubic spline; the interpolant is C2 (continuous second
  derivative), which the derivatives of a fold of limit cycles need. It rings next to a jump: smooth a table with a
  jump first (:func:`gaussian_smooth`).

Outside the grid the end values are held (slope 0).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

__all__ = ["locate", "hermite", "hermite_uniform", "linear", "centred_slopes", "monotone_slopes", "spline_slopes",
           "gaussian_smooth"]


def _bcast(w, f):
    """Append trailing unit axes to ``w`` (shape of ``x``) to broadcast against ``f`` (``x.shape + value shape``)."""
    return jnp.reshape(w, w.shape + (1,) * (f.ndim - w.ndim))


def locate(xp, x):
    """Interval index ``k`` and local coordinate ``t in [0, 1]`` of ``x`` on the increasing grid ``xp``.

    ``x`` is clipped to ``[xp[0], xp[-1]]`` (hold outside). Shapes follow ``x``.
    """
    n = xp.shape[0]
    # where-based clamp: at exactly an end of the grid the derivative in x stays 1 (jnp.clip would halve it)
    xc = jnp.where(x < xp[0], xp[0], jnp.where(x > xp[-1], xp[-1], x))
    k = jnp.clip(jnp.searchsorted(xp, xc, side="right") - 1, 0, n - 2)
    t = (xc - xp[k]) / (xp[k + 1] - xp[k])
    return k, t


def _hermite_basis(t):
    h00 = (1 + 2 * t) * (1 - t) ** 2
    h10 = t * (1 - t) ** 2
    h01 = t**2 * (3 - 2 * t)
    h11 = t**2 * (t - 1)
    return h00, h10, h01, h11


def _hermite_at(k, t, h, f, d):
    h00, h10, h01, h11 = (_bcast(w, f[k]) for w in _hermite_basis(t))
    hh = _bcast(h, f[k])
    return h00 * f[k] + h10 * hh * d[k] + h01 * f[k + 1] + h11 * hh * d[k + 1]


def hermite(xp, fp, dp, x):
    """Cubic Hermite interpolant through ``(xp, fp)`` with node slopes ``dp``, at ``x``; C1 in ``x``.

    ``xp`` (m,) increasing; ``fp``, ``dp`` (m, ...). Returns ``x.shape + fp.shape[1:]``.
    """
    k, t = locate(xp, x)
    return _hermite_at(k, t, xp[k + 1] - xp[k], fp, dp)


def hermite_uniform(x0, dx, fp, dp, x):
    """:func:`hermite` on the uniform grid ``x0 + k dx`` (``k = 0..m-1``): a direct index, no search.

    Cheap inside an ODE right-hand side. ``fp``, ``dp`` (m, ...); end values held outside the grid.
    """
    m = fp.shape[0]
    u = (jnp.asarray(x, dtype=float) - x0) / dx
    u = jnp.where(u < 0.0, 0.0, jnp.where(u > m - 1.0, m - 1.0, u))
    k = jnp.clip(jnp.floor(u).astype(int), 0, m - 2)
    return _hermite_at(k, u - k.astype(u.dtype), dx * jnp.ones_like(u), fp, dp)


def linear(xp, fp, x):
    """Piecewise-linear interpolant through ``(xp, fp)`` at ``x`` (``fp`` (m, ...)); never leaves the data range."""
    k, t = locate(xp, x)
    tt = _bcast(t, fp[k])
    return (1 - tt) * fp[k] + tt * fp[k + 1]


def centred_slopes(xp, fp):
    """Second-order node slopes of ``fp`` (m, ...) on ``xp``: the slope at each node of the parabola through it
    and its two neighbours (weighted centred differences), and of the end parabola at the two end nodes (one-sided,
    second order). The interpolant is then exact for quadratics. Needs ``m >= 3`` (two nodes: the secant)."""
    h = jnp.diff(xp)
    d = jnp.diff(fp, axis=0) / _bcast(h, fp[1:])
    if xp.shape[0] < 3:
        return jnp.concatenate([d, d], axis=0)
    h0, h1 = _bcast(h[:-1], d[1:]), _bcast(h[1:], d[1:])
    mid = (d[1:] * h0 + d[:-1] * h1) / (h0 + h1)
    first = d[:1] - h0[:1] * (d[1:2] - d[:1]) / (h0[:1] + h1[:1])
    last = d[-1:] + h1[-1:] * (d[-1:] - d[-2:-1]) / (h0[-1:] + h1[-1:])
    return jnp.concatenate([first, mid, last], axis=0)


def monotone_slopes(xp, fp):
    """Fritsch–Carlson node slopes: a weighted harmonic mean of the neighbouring secants, 0 at a local extremum.

    With these slopes :func:`hermite` is monotone on every interval where the data are, so it never leaves the
    range of the two neighbouring values (no overshoot at a jump). End slopes: the one-sided secant, limited the
    same way. ``fp`` (m, ...) on ``xp`` (m,).
    """
    h = jnp.diff(xp)
    d = jnp.diff(fp, axis=0) / _bcast(h, fp[1:])
    h0, h1 = _bcast(h[:-1], d[1:]), _bcast(h[1:], d[1:])
    d0, d1 = d[:-1], d[1:]
    w1, w2 = 2 * h1 + h0, h1 + 2 * h0
    same = (d0 * d1) > 0
    den = jnp.where(same, w1 / jnp.where(same, d0, 1.0) + w2 / jnp.where(same, d1, 1.0), 1.0)
    mid = jnp.where(same, (w1 + w2) / den, 0.0)
    return jnp.concatenate([d[:1], mid, d[-1:]], axis=0)


def spline_slopes(xp, fp):
    """Node slopes of the C2 interpolating cubic spline through ``fp`` (m, ...) on ``xp`` (m,).

    With them :func:`hermite` is the cubic spline: its second derivative is continuous at the nodes (C2). Interior
    nodes solve the tridiagonal continuity conditions
    ``h_k d_(k-1) + 2 (h_(k-1) + h_k) d_k + h_(k-1) d_(k+1) = 3 (h_k s_(k-1) + h_(k-1) s_k)``, ``s_k`` the secants;
    the two end slopes are those of the end parabolas (as in :func:`centred_slopes`), so the spline is exact for
    quadratics. Needs ``m >= 3``. Next to a jump of the data the spline rings (decaying by about 0.27 per node):
    smooth such data first with :func:`gaussian_smooth`.
    """
    ends = centred_slopes(xp, fp)
    m = xp.shape[0]
    if m < 4:
        return ends
    h = jnp.diff(xp)
    s = jnp.diff(fp, axis=0) / _bcast(h, fp[1:])
    h0, h1 = h[:-1], h[1:]  # h_(k-1), h_k for the interior nodes k = 1..m-2
    rhs = 3 * (_bcast(h1, s[1:]) * s[:-1] + _bcast(h0, s[1:]) * s[1:])
    rhs = rhs.at[0].add(-_bcast(h1[:1], rhs[:1])[0] * ends[0])
    rhs = rhs.at[-1].add(-_bcast(h0[-1:], rhs[:1])[0] * ends[-1])
    lower = jnp.concatenate([jnp.zeros(1, h.dtype), h1[1:]])
    upper = jnp.concatenate([h0[:-1], jnp.zeros(1, h.dtype)])
    diag = 2 * (h0 + h1)
    shape = rhs.shape
    mid = jax.lax.linalg.tridiagonal_solve(lower, diag, upper, jnp.reshape(rhs, (m - 2, -1)))
    return jnp.concatenate([ends[:1], jnp.reshape(mid, shape), ends[-1:]], axis=0)


def gaussian_smooth(fp, dx, width):
    """``fp`` (m, ...) sampled on a uniform grid of spacing ``dx`` convolved with a Gaussian of standard deviation
    ``width`` (same unit as ``dx``), the end values held beyond the grid.

    A jump of height ``J`` becomes an error function ``J Φ((x - x_j) / width)``, a kink a parabola-rounded corner:
    the smoothed data differ from the data only within about ``3 width`` of such points, and by at most ``J / 2``
    there. Discrete weights over ``±4 width`` (normalised to sum 1; exact on linear data away from the ends).
    ``dx`` and ``width`` are Python floats (they size the kernel); ``width`` should be at least ``2 dx``.
    """
    half = max(1, int(-(-4.0 * width // dx)))
    u = jnp.arange(-half, half + 1, dtype=float) * dx / width
    w = jnp.exp(-0.5 * u**2)
    w = w / jnp.sum(w)
    pad = jnp.concatenate([jnp.repeat(fp[:1], half, axis=0), fp, jnp.repeat(fp[-1:], half, axis=0)], axis=0)
    flat = jnp.reshape(pad, (pad.shape[0], -1))
    out = jax.vmap(lambda c: jnp.convolve(c, w, mode="valid"), in_axes=1, out_axes=1)(flat)
    return jnp.reshape(out, fp.shape)
