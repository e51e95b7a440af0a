"""Wheel/rail contact geometry for arbitrary profiles: gauge-point placement, the contact solver, contact tables.

Level L3 (report sections 331–332). A rigid wheelset with two wheels (one profile, mirrored for the right side,
or a left/right pair) on two rails (likewise) of a straight, rigid track is shifted laterally by ``y``; the
solver finds its roll and vertical position such that each wheel touches its rail (coincident points with a
common tangent, (331,13a), (331,14b–c)), and the contact points, contact angles, rolling radii and transverse
curvatures there. The report shows all of these depend only on ``v_i − d_i`` (331,16), so they are tabulated
once per profile pair against ``y``: a contact table.

Sign conventions (track frame ``x`` forward, ``y`` **to the left**, ``z`` up, seen in the running direction):

- ``y`` [m]: lateral displacement of the wheelset relative to the track centre line, **positive toward the
  left rail**. (The report's ``v_i`` points to the right, ``z`` down: ``y = −(v_i − d_i)``.)
- ``delta_r = r_left − r_right`` [m]: positive for ``y > 0`` (the left wheel climbs onto a larger radius);
  for a cone of conicity ``λ`` on knife edges ``delta_r ≈ 2 λ y / (1 − λ r/b)`` (the roll term of (54,11)).
- ``gamma_left``, ``gamma_right`` [rad]: contact angles, the slope angle of the common tangent in the track
  frame, **positive when the surface rises toward the field side** (normal tilted toward the track centre):
  ``γ0 ≈ 1/40`` for a 1:40 tread, large positive at flange contact of that wheel. These are the report's
  ``γ_ij`` ((331,5a); upper sign ``j = 1`` right).
- ``roll`` [rad]: wheelset roll about the forward axis, positive when the left wheel rises; equal to the report's
  ``φ_i`` (the same physical rotation), so for small ``y``, ``roll ≈ tgγ0 · y / (b − r tgγ0)`` (54,11).
- ``height`` [m]: rise of the axle centre above its centred position (``−w_i`` of the report).
- Curvatures [1/m]: ``rail_curvature = 1/ρ`` positive for a convex rail head; ``wheel_curvature = 1/ρ*``
  positive for a hollow tread (the signs of ρ0, ρ0* in section 332).

Placement: rail ``j`` is canted by ``rail_inclination`` toward the track centre (less the cant already in its data)
and placed so that its gauge point (14 mm below the top of rail, or ``rail.gauge_offset``) is at ``gauge/2`` from
the centre line (the top of rail and the gauge point are root finds, converged to rounding); wheel ``j`` has its
inner face at ``flange_back_spacing/2`` and rolling radius ``rolling_radius`` (one value, or left/right) at its
tape circle.

Not modelled here: yaw of the wheelset (the contact points then lead or lag by ``ξ*_ij = ± r ψ tgγ_ij``,
(331,13b); see :func:`yaw_contact_lead`), elastic penetration, track irregularities (they enter through ``y``).
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.cache import stored_jit
from ..core.checks import host, is_concrete
from ..core._custom_types import Array, ArrayLike
from ..core.interpolation import centred_slopes, hermite, locate
from ..profiles.base import AbstractRailProfile, AbstractWheelProfile

__all__ = ["ContactTable", "contact_geometry", "contact_table"]

_GAUGE_DEPTH = 0.014  # gauge measured 14 mm below the top of rail (EN 13848-1)
_FAR = 1.0  # gap [m] assigned where a wheel point is outside the rail's lateral domain


class _Placement(eqx.Module):
    """Where the profiles sit: wheel tape circle and rail frame in the track frame (one side, field-ward ``u``)."""

    wheel_u0: Array  # lateral (field-ward) position of the wheel's s = 0 in the wheelset frame [m]
    rolling_radius: Array  # nominal rolling radius at the tape circle [m]
    rail_u0: Array  # field-ward position of the rail frame origin [m]
    rail_z0: Array  # height of the rail frame origin [m]
    cant: Array  # rotation of the rail frame [rad], positive: surface rises toward the field side


def _place(wheel, rail, gauge, rail_inclination, flange_back_spacing, rolling_radius, n=801, iterations=60):
    """Placement of one side. The rail top and the gauge point are root finds, converged to rounding.

    A grid of ``n`` points brackets them; the top of rail is then the root of ``dz/ds = 0`` (Newton, kept inside
    its grid neighbours) and the gauge point the root of ``z(s) = top − 14 mm`` (``iterations`` bisections of its
    grid interval). One last Newton step of each carries the derivatives with respect to the profile and the
    cant (implicit function theorem), so the placement stays differentiable.
    """
    f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731
    cant = jnp.arctan(f(rail_inclination)) - jnp.arctan(rail.inclination)
    c, sn = jnp.cos(cant), jnp.sin(cant)

    def zf(s):  # height of the canted rail surface at profile coordinate s
        return s * sn + rail.height(s) * c

    def dz(s):
        return sn + rail.slope(s) * c

    def d2z(s):
        return rail.second_derivative(s) * c

    s = jnp.linspace(rail.s_min, rail.s_max, n)
    z = zf(s)
    k_top = jnp.argmax(z)
    lo_t, hi_t = s[jnp.maximum(k_top - 1, 0)], s[jnp.minimum(k_top + 1, n - 1)]

    def newton_top(_, x):
        step = dz(x) / jnp.where(d2z(x) < 0, d2z(x), -1.0)  # only toward a maximum
        return jnp.clip(x - step, lo_t, hi_t)

    st = jax.lax.stop_gradient(jax.lax.fori_loop(0, 12, newton_top, s[k_top]))
    st = jnp.where(zf(st) >= z[k_top], st, s[k_top])  # never worse than the grid
    top = zf(st)  # envelope: the derivative of the maximum is the partial derivative at the maximiser
    level = top - _GAUGE_DEPTH
    # gauge point: the most gauge-ward (lowest s) point of the contiguous part above `level` around the top
    above = (z >= level) & (jnp.arange(n) <= k_top)
    below_run = jnp.where(~above & (jnp.arange(n) < k_top), jnp.arange(n), -1)
    k1 = jnp.max(below_run) + 1  # first index of the part above level
    k0 = jnp.maximum(k1 - 1, 0)
    lev = jax.lax.stop_gradient(level)

    def bisect(_, ab):
        a, b = ab
        m = 0.5 * (a + b)
        up = zf(m) >= lev
        return jnp.where(up, a, m), jnp.where(up, m, b)

    a, b = jax.lax.stop_gradient(jax.lax.fori_loop(0, iterations, bisect, (s[k0], s[k1])))
    sg = 0.5 * (a + b)
    slope = dz(sg)
    sg = sg - (zf(sg) - level) / jnp.where(slope != 0, slope, 1.0)  # the differentiable last Newton step
    u_gauge_shape = jnp.where(k1 > 0, sg * c - rail.height(sg) * sn, jnp.nan)
    u_gauge = jnp.where(jnp.isnan(rail.gauge_offset), u_gauge_shape, -rail.gauge_offset)
    return _Placement(
        wheel_u0=f(flange_back_spacing) / 2 - wheel.flange_back,
        rolling_radius=f(rolling_radius),
        rail_u0=f(gauge) / 2 - u_gauge,
        rail_z0=-top,
        cant=cant,
    )


@eqx.filter_jit
def _place_sides(wheels, rails, radii, gauge, rail_inclination, flange_back_spacing):
    """:func:`_place` of both sides, as one compiled program (eagerly, each of its operations compiles alone)."""
    return tuple(_place(w, r, gauge, rail_inclination, flange_back_spacing, rr) for w, r, rr in zip(wheels, rails, radii))


# jitted for its trace: the solver evaluates the gap some forty times per shift (grid, Newton steps, their
# derivatives), and JAX then traces it once per argument shape and reuses the trace and its jvp/vmap transforms
# (the contact table's tracing drops about threefold; the compiled program is the same)
@functools.partial(jax.jit, static_argnums=3)
def _gap(wheel, rail, pl, sigma, y, theta, z, s):
    """Gap [m] between wheel point ``s`` (profile coordinate) and the rail below it, along the rail's normal axis.

    ``sigma`` = +1 left, −1 right. Returns ``(gap, s_rail)``; zero gap with zero ``d gap/ds`` is a contact
    (coincident points, common tangent).
    """
    wu = pl.wheel_u0 + s
    wz = -(pl.rolling_radius + wheel.height(s))
    c, sn = jnp.cos(theta), jnp.sin(theta)
    u = sigma * y + wu * c - sigma * wz * sn
    Z = z + sigma * wu * sn + wz * c
    du, dz = u - pl.rail_u0, Z - pl.rail_z0
    cc, cs = jnp.cos(pl.cant), jnp.sin(pl.cant)
    s_loc = du * cc + dz * cs
    h_loc = -du * cs + dz * cc
    inside = (s_loc >= rail.s_min) & (s_loc <= rail.s_max)
    g = h_loc - rail.height(jnp.clip(s_loc, rail.s_min, rail.s_max))
    return jnp.where(inside, g, _FAR), s_loc


def _derivs(gfun, s):
    """``(g, g', g'')`` of a scalar function at ``s`` by nested forward-mode autodiff."""
    def d1(x):
        return jax.jvp(gfun, (x,), (jnp.ones_like(x),))
    (g, g1), (_, g2) = jax.jvp(d1, (s,), (jnp.ones_like(s),))
    return g, g1, g2


def _refine(gfun, s0, ds, iters=3):
    """Newton on ``d gap/ds = 0`` from grid point ``s0``, kept within ``±ds``."""
    def body(i, s):
        _, g1, g2 = _derivs(gfun, s)
        g2 = jnp.where(g2 > 1e-12, g2, 1e-12)
        return jnp.clip(s - g1 / g2, s0 - ds, s0 + ds)

    return jax.lax.fori_loop(0, iters, body, s0)


class ContactTable(eqx.Module):
    """Contact geometry of a wheelset on a track against the lateral shift ``y`` (a contact table).

    Every per-``y`` field has the shape of ``y``; ``_left``/``_right`` name the wheel. Sign conventions: see the
    module docstring of :mod:`jaxrail.geometry.table` (``y`` positive to the left, ``delta_r = r_left − r_right``,
    contact angles positive rising toward the field side, roll positive lifting the left wheel).

    Fields (SI units): ``y``; ``delta_r``, ``r_left``, ``r_right`` (rolling radii); ``gamma_left``,
    ``gamma_right``; ``roll``; ``height`` (axle rise over the centred position); ``wheel_s_*`` and ``rail_s_*``
    (contact point in each profile's own coordinate, toward the field side); ``contact_u_*`` (distance of the rail
    contact point from the track centre line); ``rail_curvature_*`` (1/ρ, convex positive), ``wheel_curvature_*``
    (1/ρ*, hollow positive); the second contact candidate on each wheel: ``gap2_*`` (its clearance, 0 at
    two-point contact), ``wheel_s2_*``, ``gamma2_*``, ``r2_*``; ``two_point_*`` (``gap2 < two_point_gap``);
    ``residual`` (max contact-equation residual, m). Scalars: ``rolling_radius`` (nominal, at the tape circle),
    ``half_distance`` ``b`` (half distance of the centred contact points), ``radius0`` (centred rolling radius).

    Interpolate with :meth:`at` (C1 cubic Hermite in ``y``, for simulations). Example::

        table = jr.contact_table(wheel, rail, y=jnp.linspace(-0.008, 0.008, 161))
        table.at(0.001).delta_r
    """

    y: Array
    delta_r: Array
    r_left: Array
    r_right: Array
    gamma_left: Array
    gamma_right: Array
    roll: Array
    height: Array
    wheel_s_left: Array
    wheel_s_right: Array
    rail_s_left: Array
    rail_s_right: Array
    contact_u_left: Array
    contact_u_right: Array
    rail_curvature_left: Array
    rail_curvature_right: Array
    wheel_curvature_left: Array
    wheel_curvature_right: Array
    gap2_left: Array
    gap2_right: Array
    wheel_s2_left: Array
    wheel_s2_right: Array
    gamma2_left: Array
    gamma2_right: Array
    r2_left: Array
    r2_right: Array
    two_point_left: Array
    two_point_right: Array
    residual: Array
    rolling_radius: Array
    half_distance: Array
    radius0: Array

    _SCALARS = ("rolling_radius", "half_distance", "radius0")

    def at(self, y: ArrayLike) -> "ContactTable":
        """The table interpolated at ``y`` (any shape): C1 cubic Hermite through the tabulated points.

        Slopes are centred differences (one-sided at the ends); outside the tabulated range the end values are
        held. The flags ``two_point_*`` are taken from the nearest tabulated point.
        """
        return _table_at(self, jnp.asarray(y, dtype=float))

    def _at(self, y):
        x = self.y
        k, t = locate(x, y)
        out = {}
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            if name == "y":
                out[name] = y
            elif name in self._SCALARS:
                out[name] = v
            elif name.startswith("two_point"):
                out[name] = v[jnp.where(t < 0.5, k, k + 1)]
            else:
                out[name] = hermite(x, v, centred_slopes(x, v), y)
        return ContactTable(**out)


@eqx.filter_jit
def _table_at(table, y):
    return table._at(y)


def _solve_one(wheel, rail, pl, y, n_grid, iterations, sep):
    # ``wheel``, ``rail``, ``pl``: (left, right) pairs. The iterations run on gradient-free copies: only the last
    # Newton steps carry derivatives (implicit function theorem at the converged solution), which keeps
    # reverse/forward-mode graphs small.
    ws, rs, ps, yst = jax.lax.stop_gradient((wheel, rail, pl, y))

    def side(sigma):  # index of the side: sigma = +1 left, -1 right (a Python float, static)
        return 0 if sigma > 0 else 1

    grids = [jnp.linspace(w.s_min, w.s_max, n_grid) for w in ws]

    def side_min(theta, z, sigma):
        i = side(sigma)
        g = _gap(ws[i], rs[i], ps[i], sigma, yst, theta, z, grids[i])[0]
        k = jnp.argmin(g)
        gfun = lambda s: _gap(ws[i], rs[i], ps[i], sigma, yst, theta, z, s)[0]  # noqa: E731
        return _refine(gfun, grids[i][k], grids[i][1] - grids[i][0]), g, k

    def G(tz, s_l, s_r, args):
        theta, z = tz
        w_, r_, p_, y_ = args
        return jnp.stack([_gap(w_[0], r_[0], p_[0], 1.0, y_, theta, z, s_l)[0],
                          _gap(w_[1], r_[1], p_[1], -1.0, y_, theta, z, s_r)[0]])

    def newton(tz, args):
        tzs = jax.lax.stop_gradient(tz)
        s_l = jax.lax.stop_gradient(side_min(tzs[0], tzs[1], 1.0)[0])
        s_r = jax.lax.stop_gradient(side_min(tzs[0], tzs[1], -1.0)[0])
        r = G(tz, s_l, s_r, args)
        J = jax.jacfwd(G)(tzs, s_l, s_r, jax.lax.stop_gradient(args))
        return tz - jnp.linalg.solve(jax.lax.stop_gradient(J), r)

    r_mean = 0.5 * (ps[0].rolling_radius + ps[1].rolling_radius)
    tz0 = jnp.stack([jnp.zeros_like(r_mean), r_mean])
    tz = jax.lax.fori_loop(0, iterations, lambda i, v: newton(v, (ws, rs, ps, yst)), tz0)
    tz = newton(tz, (wheel, rail, pl, y))  # the last step carries the derivatives
    theta, z = tz

    def contact(sigma):
        i = side(sigma)
        wheel_, rail_, pl_ = wheel[i], rail[i], pl[i]
        ws_, rs_, ps_, s_grid = ws[i], rs[i], ps[i], grids[i]
        ds = s_grid[1] - s_grid[0]
        s_c, g_grid, k = side_min(jax.lax.stop_gradient(theta), jax.lax.stop_gradient(z), sigma)
        gfun = lambda s: _gap(wheel_, rail_, pl_, sigma, y, theta, z, s)[0]  # noqa: E731
        # differentiable last Newton step on d gap/ds = 0 (implicit derivative of the contact point)
        sc = jax.lax.stop_gradient(s_c)
        _, g1, g2 = _derivs(gfun, sc)
        s_c = sc - g1 / jnp.where(jnp.abs(g2) > 1e-12, g2, 1e-12)
        gap, s_rail = _gap(wheel_, rail_, pl_, sigma, y, theta, z, s_c)
        gamma = jnp.arctan(rail_.slope(s_rail)) + pl_.cant
        radius = pl_.rolling_radius + wheel_.height(s_c)
        u_c = pl_.rail_u0 + s_rail * jnp.cos(pl_.cant) - rail_.height(s_rail) * jnp.sin(pl_.cant)
        kr = -rail_.curvature(s_rail)
        kw = wheel_.curvature(s_c)
        # second candidate: the lowest local minimum of the gap at least `sep` away from the first contact
        gl = jnp.concatenate([g_grid[:1] + 1.0, g_grid[:-1]])
        gr = jnp.concatenate([g_grid[1:], g_grid[-1:] + 1.0])
        is_min = (g_grid <= gl) & (g_grid <= gr) & (jnp.abs(s_grid - sc) > sep) & (g_grid < 0.5 * _FAR)
        k2 = jnp.argmin(jnp.where(is_min, g_grid, jnp.inf))
        gfun_s = lambda s: _gap(ws_, rs_, ps_, sigma, yst, *jax.lax.stop_gradient((theta, z)), s)[0]  # noqa: E731
        s2 = jax.lax.stop_gradient(_refine(gfun_s, s_grid[k2], ds))
        gap2, s2_rail = _gap(wheel_, rail_, pl_, sigma, y, theta, z, s2)
        has2 = jnp.any(is_min)
        gap2 = jnp.where(has2, gap2, jnp.inf)
        gamma2 = jnp.where(has2, jnp.arctan(rail_.slope(s2_rail)) + pl_.cant, jnp.nan)
        r2 = jnp.where(has2, pl_.rolling_radius + wheel_.height(s2), jnp.nan)
        return dict(gap=gap, s=s_c, s_rail=s_rail, gamma=gamma, radius=radius, u=u_c, kr=kr, kw=kw,
                    gap2=gap2, s2=jnp.where(has2, s2, jnp.nan), gamma2=gamma2, r2=r2)

    L, R = contact(1.0), contact(-1.0)
    return theta, z, L, R


def _pair(x):
    """``(left, right)`` from one value for both sides or from a pair (tuple, list or a length-2 1-D array)."""
    if isinstance(x, (tuple, list)):
        if len(x) != 2:
            raise ValueError(f"a (left, right) pair needs 2 entries, got {len(x)}")
        return tuple(x)
    if isinstance(x, (jax.Array, np.ndarray)) and jnp.ndim(x) == 1 and jnp.shape(x)[0] == 2:
        return x[0], x[1]
    return x, x


_CHUNK = 32  # shifts solved per compiled call: tables of any length reuse one compilation


@stored_jit
def _solve_chunk(wheel, rail, pl, y, n_grid, iterations, separation):
    return jax.vmap(lambda yy: _solve_one(wheel, rail, pl, yy, n_grid, iterations, separation))(y)


def _solve_all(wheel, rail, pl, y, n_grid, iterations, separation):
    n = y.shape[0]
    m = -(-n // _CHUNK) * _CHUNK
    yp = jnp.concatenate([y, jnp.broadcast_to(y[-1:], (m - n,))])
    if not is_concrete(wheel, rail, pl, y):
        # traced (inside the caller's jit, jvp, grad or vmap): the chunks are the iterations of one loop, so the
        # caller's program holds a single copy of the solver whatever the number of shifts (XLA would inline one
        # copy per chunk, each costing compile time and memory for the loaded program)
        out = jax.lax.map(lambda yc: _solve_chunk(wheel, rail, pl, yc, n_grid, iterations, separation),
                          yp.reshape(-1, _CHUNK))
        return jax.tree_util.tree_map(lambda a: a.reshape(-1, *a.shape[2:])[:n], out)
    parts = [_solve_chunk(wheel, rail, pl, yp[i:i + _CHUNK], n_grid, iterations, separation)
             for i in range(0, m, _CHUNK)]
    return jax.tree_util.tree_map(lambda *a: jnp.concatenate(a)[:n], *parts)


def contact_geometry(wheel: AbstractWheelProfile, rail: AbstractRailProfile, y: ArrayLike, *,
                     gauge: ArrayLike = 1.435, rail_inclination: ArrayLike = 1 / 40,
                     rolling_radius: ArrayLike = 0.46, flange_back_spacing: ArrayLike = 1.360,
                     n_grid: int = 521, iterations: int = 12, separation: float = 0.003,
                     two_point_gap: float = 5e-5) -> ContactTable:
    """Solve the rigid contact geometry (331) of a wheelset at each lateral shift ``y`` [m] (1-D array).

    Method: for a trial roll ``θ`` and height ``z`` the gap between each wheel and its rail is minimized over
    the wheel profile (dense grid of ``n_grid`` points, then Newton on ``d gap/ds = 0``); Newton on ``(θ, z)``
    drives both minimum gaps to zero (``iterations`` steps; the envelope theorem gives the Jacobian). A zero
    minimum gap is a point contact with coincident points and a common tangent plane, (331,13a) with (331,14b–c).
    At a discontinuity of the contact point (the jump from tread to flange) the wheel touches in two places; the
    second local minimum of the gap (at least ``separation`` [m] from the first) is reported with its clearance
    ``gap2`` and flagged ``two_point`` where ``gap2 < two_point_gap`` [m] (the order of the Hertz approach).

    Vectorized over ``y`` (``jax.vmap``) and differentiable with respect to the profiles' array leaves and the
    placement parameters wherever the contact point on each wheel is unique (the last Newton steps carry the
    implicit-function derivatives).

    Args:
        wheel, rail: profiles (``jaxrail.profiles``), one for both sides (mirrored by the placement), or a
            ``(left, right)`` pair each for an asymmetric wheelset or track.
        y: lateral shifts [m], positive toward the left rail.
        gauge: track gauge [m] (1.435 standard), between gauge points 14 mm below the top of rail.
        rail_inclination: rail cant toward the track centre (``1/40``, ``1/20`` or 0).
        rolling_radius: nominal rolling radius at the tape circle [m], or ``(left, right)`` (wheels of unequal
            diameter: ``(0.460, 0.459)`` gives ``Δr(0) ≈ +1 mm``).
        flange_back_spacing: distance between the wheels' inner faces [m] (1.360 standard).

    Returns a :class:`ContactTable` (see it for the fields and the module docstring for the signs). With unequal
    sides ``rolling_radius`` holds the mean nominal radius, and ``half_distance``, ``radius0`` refer to ``y = 0``.
    """
    y = jnp.atleast_1d(jnp.asarray(y, dtype=float))
    wheels, rails, radii = _pair(wheel), _pair(rail), _pair(rolling_radius)
    f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731  (arrays: traced, never a static float)
    pl = _place_sides(wheels, rails, tuple(map(f, radii)), f(gauge), f(rail_inclination), f(flange_back_spacing))
    for r, p in zip(rails, pl):
        if is_concrete(p.rail_u0) and not np.isfinite(float(p.rail_u0)):
            name = getattr(r, "name", type(r).__name__)
            raise ValueError(f"{name}: cannot locate the gauge point (the rail profile does not reach "
                             f"{1e3 * _GAUGE_DEPTH:.0f} mm below its top on the gauge side); give gauge_offset")
    theta, z, L, R = _solve_all(wheels, rails, pl, jnp.concatenate([jnp.zeros(1), y]), n_grid, iterations,
                                separation)
    z0, Lc, Rc = z[0], {k: v[0] for k, v in L.items()}, {k: v[0] for k, v in R.items()}
    theta, z = theta[1:], z[1:]
    L = {k: v[1:] for k, v in L.items()}
    R = {k: v[1:] for k, v in R.items()}
    return ContactTable(
        y=y, delta_r=L["radius"] - R["radius"], r_left=L["radius"], r_right=R["radius"],
        gamma_left=L["gamma"], gamma_right=R["gamma"], roll=theta, height=z - z0,
        wheel_s_left=L["s"], wheel_s_right=R["s"], rail_s_left=L["s_rail"], rail_s_right=R["s_rail"],
        contact_u_left=L["u"], contact_u_right=R["u"],
        rail_curvature_left=L["kr"], rail_curvature_right=R["kr"],
        wheel_curvature_left=L["kw"], wheel_curvature_right=R["kw"],
        gap2_left=L["gap2"], gap2_right=R["gap2"], wheel_s2_left=L["s2"], wheel_s2_right=R["s2"],
        gamma2_left=L["gamma2"], gamma2_right=R["gamma2"], r2_left=L["r2"], r2_right=R["r2"],
        two_point_left=L["gap2"] < two_point_gap, two_point_right=R["gap2"] < two_point_gap,
        residual=jnp.maximum(jnp.abs(L["gap"]), jnp.abs(R["gap"])),
        rolling_radius=0.5 * (pl[0].rolling_radius + pl[1].rolling_radius),
        half_distance=0.5 * (Lc["u"] + Rc["u"]),
        radius0=0.5 * (Lc["radius"] + Rc["radius"]),
    )


def contact_table(wheel: AbstractWheelProfile, rail: AbstractRailProfile, y: ArrayLike | None = None, *,
                  gauge: ArrayLike = 1.435, rail_inclination: ArrayLike = 1 / 40, rolling_radius: ArrayLike = 0.46,
                  flange_back_spacing: ArrayLike = 1.360, **kwargs) -> ContactTable:
    """Tabulate the contact geometry over ``y`` once per profile pair (report (331,16)); see :func:`contact_geometry`.

    ``y`` defaults to ``linspace(-0.010, 0.010, 201)`` m, which covers flange contact of standard profiles
    (flangeway clearance about ±7 mm for S1002/UIC60 at 1435/1360). Interpolate with ``table.at(y)``. ``wheel``,
    ``rail`` and ``rolling_radius`` may be ``(left, right)`` pairs (asymmetric wheelsets, EN 15302's unequal
    wheel diameters).

    Example::

        import jaxrail as jr, jax.numpy as jnp
        wheel = jr.profiles.circular_wheel(tread_radius=0.5)
        rail = jr.profiles.circular_rail(head_radius=0.3)
        table = jr.contact_table(wheel, rail, y=jnp.linspace(-0.008, 0.008, 161), gauge=1.435,
                                 rail_inclination=1/40, rolling_radius=0.46)
        table.delta_r  # (161,) r_left − r_right [m]
    """
    if y is None:
        y = jnp.linspace(-0.010, 0.010, 201)
    y = jnp.asarray(y, dtype=float)
    yh = host(y)  # NumPy when concrete (also a constant grid inside jax.jit): the check compiles nothing
    if is_concrete(y) and (yh.ndim != 1 or yh.size < 3 or not bool(np.all(np.diff(yh) > 0))):
        raise ValueError("contact_table: y must be a strictly increasing 1-D array of at least 3 shifts [m]")
    return contact_geometry(wheel, rail, y, gauge=gauge, rail_inclination=rail_inclination,
                            rolling_radius=rolling_radius, flange_back_spacing=flange_back_spacing, **kwargs)
