"""Contact geometry of one rigid wheelset as a smooth function of its lateral shift (level L3), for the models.

- :class:`AbstractWheelsetGeometry`: ``geometry(y) -> [height, roll, gamma_l, gamma_r, r_l, r_r, arm_l, arm_r]``;
- :class:`CircularGeometry`: the closed-form circular tread on a circular rail head of the linear theory (54,9-13),
  built from a vehicle's ``gamma0, rho0, rho0*, b, r``;
- :class:`TabulatedGeometry`: a contact table of real profiles (:func:`jaxrail.contact_table`) resampled on a
  uniform grid, C1 cubic Hermite in ``y``, or C2 after a Gaussian smoothing (:mod:`jaxrail.core.interpolation`).
"""

from __future__ import annotations

import abc

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
from jax.custom_derivatives import SymbolicZero

from ..core.checks import as_array, require
from ..core._custom_types import Array
from ..core.interpolation import gaussian_smooth, hermite_uniform, spline_slopes

__all__ = ["AbstractWheelsetGeometry", "CircularGeometry", "TabulatedGeometry"]


# ----------------------------------------------------------------------------------------------------------------


class AbstractWheelsetGeometry(eqx.Module):
    """Contact geometry of one rigid wheelset on its track as a smooth function of the lateral shift ``y`` [m].

    ``geometry(y)`` (scalar ``y``, positive toward the left rail, :mod:`jaxrail.geometry` convention) returns the
    array ``[height, roll, gamma_left, gamma_right, r_left, r_right, arm_left, arm_right]``: axle rise [m], roll
    [rad] (positive lifting the left wheel = the report's ``phi_i``), contact angles [rad], rolling radii [m] and
    contact arms [m]. Differentiable in ``y``.

    The contact arm of a wheel is the lateral distance of its contact point from the wheelset centre measured
    horizontally across the track (in the track frame, not along the rolled axle), positive for both wheels: with
    ``u`` the contact point's distance from the track centre line, ``arm_left = u_left - y`` and ``arm_right =
    u_right + y``. It is the lever of the longitudinal creep forces about the vertical axis (the yaw moment) and of
    the vertical forces about the forward axis, and it turns the roll rate into the contact point's vertical
    velocity. The rolling radius is the other way round: the distance of the contact point from the (rolled)
    axle, the lever of the wheelset's spin.
    """

    @abc.abstractmethod
    def __call__(self, y: Array) -> Array:
        raise NotImplementedError

    @abc.abstractmethod
    def central(self) -> Array:
        """The same array at ``y = 0``."""
        raise NotImplementedError

    def value_and_slope(self, y: Array) -> tuple[Array, Array]:
        """The geometry array (8,) at the scalar shift ``y`` and the ``y``-derivative (2,) of its constraint entries,
        the axle rise and roll ``[height, roll]`` [m/m, rad/m] (what the vehicle models chain their forces through).

        Differentiable in ``y`` and the geometry's parameters. This default differentiates :meth:`__call__`;
        :class:`CircularGeometry` overrides it with the implicit derivative of its contact solution.

        Example: ``g, slope = geometry.value_and_slope(jnp.asarray(0.003))`` (``slope[1]`` the roll slope [rad/m]).
        """
        g, dg = jax.jvp(self, (y,), (jnp.ones_like(y),))
        return g, dg[:2]

    def constraint_jet(self, y: Array) -> tuple[Array, Array, Array]:
        """The geometry array (8,) at the scalar shift ``y`` with the first two ``y``-derivatives (2,) each of its
        constraint entries, the axle rise and roll ``[height, roll]`` (what a second-order model differentiates).

        Differentiable in ``y`` and the geometry's parameters. This default differentiates :meth:`__call__` twice;
        :class:`CircularGeometry` overrides it with the implicit derivatives of its contact solution, which trace a
        far smaller program.

        Example: ``g, slope, curvature = geometry.constraint_jet(jnp.asarray(0.003))`` (``slope[1]`` the roll
        slope [rad/m]).
        """
        first = lambda u: jax.jvp(self, (u,), (jnp.ones_like(u),))  # noqa: E731
        (g0, g1), (_, g2) = jax.jvp(first, (y,), (jnp.ones_like(y),))
        return g0, g1[:2], g2[:2]


class CircularGeometry(AbstractWheelsetGeometry):
    """Closed-form geometry of a hollow circular tread (radius ``rho0*``) on a circular rail head (``rho0``).

    The profiles of the linear theory (54,9-13), built from the vehicle's own ``gamma0, rho0, rho0*, b, r`` so that
    the centred contact is exactly at ``(+-b, 0)`` with contact angle ``gamma0`` and rolling radius ``r``. Each wheel
    is the circle of radius ``rho0*`` whose centre is fixed to the wheelset, each rail head the circle of radius
    ``rho0`` fixed to the track; internal contact means ``|W_j - R_j| = rho0* - rho0`` for both sides (two circles
    touching from inside, (331,13a) with (331,14b-c)). For a shift ``y`` the axle rise ``z`` and roll ``theta``
    solve these two equations (Newton from the linearized solution (54,11), 4 steps: quadratic convergence to
    ``1e-16`` m for ``|y| <= 40`` mm at ``gamma0 <= 0.2``); the contact point lies on the line of centres. Exact for
    all ``y`` where the contact stays on the arcs (no flange: combine with the flange spring of
    :class:`FirstOrderModel`). The contact arm is the horizontal offset of that point from the axle centre, the
    rolling radius its distance from the rolled axle (:class:`AbstractWheelsetGeometry`). Its derivatives are the
    implicit ones of the contact conditions (exact to round-off, in ``y`` and the parameters, of any order).

    Validity: ``0 <= gamma0 < pi/2``, ``rho0* > rho0``, finite ``rho0*`` (a cone has no closed form here: use
    profiles and :class:`TabulatedGeometry`).

    Example:
        >>> g = CircularGeometry.from_vehicle(jr.examples.two_axle())
        >>> g(jnp.asarray(0.003))[1]        # roll [rad] at 3 mm to the left
    """

    gamma0: Array = eqx.field(converter=as_array)
    rho0: Array = eqx.field(converter=as_array)
    rho0_wheel: Array = eqx.field(converter=as_array)
    b: Array = eqx.field(converter=as_array)
    r: Array = eqx.field(converter=as_array)

    def __check_init__(self):
        require(jnp.isfinite(self.rho0_wheel), "CircularGeometry: rho0_wheel must be finite (a hollow circular "
                "tread); for a cone use profiles with TabulatedGeometry.from_profiles.")
        require(self.rho0_wheel > self.rho0, "CircularGeometry: rho0_wheel must exceed rho0 (conformal contact).")

    @classmethod
    def from_vehicle(cls, veh) -> "CircularGeometry":
        """The circular geometry of a :class:`jaxrail.Vehicle`'s ``gamma0, rho0, rho0*, contact_half_distance, r``."""
        return cls(gamma0=veh.gamma0, rho0=veh.rho0, rho0_wheel=veh.rho0_wheel, b=veh.contact_half_distance,
                   r=veh.rolling_radius)

    def __call__(self, y):
        return self._lean_outputs(*self._solved(y))

    # -- the contact conditions in scalar form ---------------------------------------------------------------------
    def _solved(self, y):
        """``(z, theta, y, sides)`` at the contact solution of the shift ``y``."""
        y = jnp.asarray(y, dtype=float)
        z, th = _contact_solution(self, y)
        return z, th, y, self._sides(z, th, y)

    def _sides(self, z, th, y):
        """Per side (left, right): ``(D0, D1, rot0, rot1)``, the tread centre minus the rail head centre ``D`` and
        the rotated tread-centre offset ``rot`` (its ``theta``-derivative is ``(-rot1, rot0)``), scalars."""
        s0, c0 = jnp.sin(self.gamma0), jnp.cos(self.gamma0)
        R, Rs, b, r = self.rho0, self.rho0_wheel, self.b, self.r
        p, qo, P, Q = b + Rs * s0, -Rs * c0 - r, b + R * s0, -R * c0
        c, sn = jnp.cos(th), jnp.sin(th)
        out = []
        for side in (1.0, -1.0):
            rot0, rot1 = c * (side * p) - sn * qo, sn * (side * p) + c * qo
            out.append((y + rot0 - side * P, r + z + rot1 - Q, rot0, rot1))
        return out

    def _residuals(self, sides):
        """The contact conditions ``F_j = |D_j|^2 - (rho0* - rho0)^2`` (left, right) [m^2]."""
        d2 = (self.rho0_wheel - self.rho0) ** 2
        return [D0 * D0 + D1 * D1 - d2 for D0, D1, _, _ in sides]

    @staticmethod
    def _jacobian_solve(sides):
        """``(u, v) -> F_x^-1 (u, v)``: the 2x2 system of the conditions' derivatives in ``x = (z, theta)``,
        ``dF_j/dz = 2 D_j1``, ``dF_j/dtheta = 2 (D_j1 rot_j0 - D_j0 rot_j1)`` (Cramer's rule: elementwise)."""
        (al, bl), (ar, br) = [(2 * D1, 2 * (D1 * r0 - D0 * r1)) for D0, D1, r0, r1 in sides]
        det = al * br - bl * ar
        return lambda u, v: ((br * u - bl * v) / det, (al * v - ar * u) / det)

    def _lean_step(self, z, th, y):
        """One Newton step of the contact conditions ``|D_j|^2 = (rho0* - rho0)^2`` from ``(z, theta)``."""
        sides = self._sides(z, th, y)
        dz, dth = self._jacobian_solve(sides)(*self._residuals(sides))
        return z - dz, th - dth

    def _lean_outputs(self, z, th, y, sides):
        """The geometry array at the contact solution ``(z, theta)`` (as :meth:`__call__`)."""
        Rs, k = self.rho0_wheel, 1.0 / (self.rho0_wheel - self.rho0)
        c, sn = jnp.cos(th), jnp.sin(th)
        out = []
        for (D0, D1, rot0, rot1), side in zip(sides, (1.0, -1.0)):
            e0, e1 = -k * D0, -k * D1  # unit normal, from the tread centre to the rail head centre
            rel0, rel1 = rot0 + Rs * e0, rot1 + Rs * e1  # contact point from the axle centre, track frame
            # rolling radius: distance from the (rolled) axle; arm: horizontal distance across the track
            out.append((jnp.arctan2(-side * e0, e1), rel0 * sn - rel1 * c, side * rel0))
        (gL, rL, aL), (gR, rR, aR) = out
        return jnp.stack([z, th, gL, gR, rL, rR, aL, aR])

    def value_and_slope(self, y):
        """The geometry array (8,) at the shift ``y`` [m] and the slope ``(dz/dy, dtheta/dy)`` [m/m, rad/m] of the
        axle rise and roll, in closed form: ``x' = -F_x^-1 F_y`` of the contact conditions (331,13a)/(331,14b-c)
        at the solution, ``F_y = 2 D_j0``. Validity as the class (arcs in contact, no flange).

        Example: ``g, slope = jr.CircularGeometry.from_vehicle(jr.examples.two_axle()).value_and_slope(0.003)``.
        """
        z, th, y, sides = self._solved(y)
        z1, th1 = self._jacobian_solve(sides)(*[-2 * D0 for D0, *_ in sides])  # x' = -F_x^-1 F_y, F_y = 2 D_j0
        return self._lean_outputs(z, th, y, sides), jnp.stack([z1, th1])

    def constraint_jet(self, y):
        """The geometry at ``y`` and the first two ``y``-derivatives of ``(z, theta)``, by implicit differentiation of
        the contact conditions ``F(x, y) = 0`` (no differentiation through the Newton iterations).

        The contact solution carries its implicit derivatives (in ``y`` and the parameters, of any order). With
        ``D_j = O + rot(theta) o_j - R_j``: ``x' = -F_x^-1 F_y`` (``F_y = 2 D_jy``) and ``x'' = -F_x^-1 F''`` with
        ``F_j'' = 2 (|D_j'|^2 + D_j . D_j'')`` along ``(x + e x', y + e)``: ``D_j' = (1, z') + theta' (-rot1, rot0)``,
        ``D_j'' = -theta'^2 rot_j``. The results and their derivatives are exact to round-off.
        """
        z, th, y, sides = self._solved(y)
        solve = self._jacobian_solve(sides)
        z1, th1 = solve(*[-2 * D0 for D0, *_ in sides])
        curv = [-2 * ((1.0 - th1 * r1) ** 2 + (z1 + th1 * r0) ** 2 - th1**2 * (D0 * r0 + D1 * r1))
                for D0, D1, r0, r1 in sides]
        z2, th2 = solve(*curv)
        return self._lean_outputs(z, th, y, sides), jnp.stack([z1, th1]), jnp.stack([z2, th2])

    def central(self):
        return self(jnp.zeros(()))


_NEWTON_STEPS = 4  #: Newton steps of the circular contact from the linearized solution (converged to 1e-16 m)


@jax.custom_jvp
def _contact_solution(geometry, y):
    """Axle rise ``z`` [m] and roll ``theta`` [rad] of a :class:`CircularGeometry` at the shift ``y``: Newton on the
    contact conditions ``F(z, theta; y, p) = |D_j|^2 - (rho0* - rho0)^2 = 0`` from the linearized solution (54,11).

    Its derivatives (any order, in ``y`` and the parameters ``p``) are the implicit ones, ``dx = -F_x^-1 (F_y dy +
    F_p dp)`` at the solution: the Newton iterations are never differentiated, which keeps the traced program small
    inside a vector field that the solvers differentiate again.
    """
    tg = jnp.tan(geometry.gamma0)
    x = (jnp.zeros_like(y), tg * y / (geometry.b - geometry.r * tg))
    return jax.lax.fori_loop(0, _NEWTON_STEPS, lambda _, xx: geometry._lean_step(xx[0], xx[1], y), x)


def _contact_solution_jvp(primals, tangents):
    """``dx = -F_x^-1 (F_y dy + F_p dp)``: ``F_y = 2 D_j0`` in closed form, ``F_p dp`` by ``jax.jvp`` only where a
    parameter has a tangent (symbolic zeros: a plain ``d/dy`` traces no parameter derivatives)."""
    geometry, y = primals
    dgeometry, dy = tangents
    z, th = _contact_solution(geometry, y)
    sides = geometry._sides(z, th, y)
    zero = lambda t: isinstance(t, SymbolicZero)  # noqa: E731
    dF = [jnp.zeros_like(z), jnp.zeros_like(z)] if zero(dy) else [2 * D0 * dy for D0, *_ in sides]
    if not all(zero(t) for t in jax.tree_util.tree_leaves(dgeometry, is_leaf=zero)):
        dg = jax.tree_util.tree_map(lambda t, p: jnp.zeros_like(p) if zero(t) else t, dgeometry, geometry,
                                    is_leaf=zero)
        _, dFp = jax.jvp(lambda g: g._residuals(g._sides(z, th, y)), (geometry,), (dg,))
        dF = [a + b for a, b in zip(dF, dFp)]
    dz, dth = geometry._jacobian_solve(sides)(-dF[0], -dF[1])
    return (z, th), (dz, dth)


_contact_solution.defjvp(_contact_solution_jvp, symbolic_zeros=True)


class TabulatedGeometry(AbstractWheelsetGeometry):
    """Geometry from a contact table (:func:`jaxrail.contact_table`) on a uniform grid, cubic Hermite in ``y``.

    Values and exact slopes are resampled from the table's own interpolation at construction; evaluation is a
    direct index (no search), cheap inside an ODE right-hand side. Outside ``[y0, y0 + (m-1) dy]`` the end values
    are held (zero slope): combine with the flange spring of :class:`FirstOrderModel` placed inside the range.
    The contact arms are the table's ``contact_u_left - y`` and ``contact_u_right + y`` (horizontal, as
    :class:`AbstractWheelsetGeometry` defines them).

    Smoothness: by default the geometry is C1 (continuous slopes; the second derivative jumps at the nodes), which
    is what simulations and linear analyses need. The fold of a limit-cycle branch and its derivatives
    (:func:`jaxrail.nonlinear_critical_speed`) need a C2 right-hand side, and real profiles have contact-point
    jumps (``delta_r`` jumps by tenths of a millimetre within a tenth of a millimetre of shift). ``smoothing=w``
    [m] gives that: every tabulated quantity is convolved with a Gaussian of standard deviation ``w``
    (:func:`jaxrail.core.interpolation.gaussian_smooth`) and interpolated by a C2 cubic spline on a grid of at
    most ``w / 2`` spacing. The geometry then differs from the table only within about ``3 w`` of a jump or a kink
    (a jump becomes an error-function ramp of that width); 0.1 mm is a good width for S1002/UIC60.

    Example:
        >>> tab = jr.contact_table(jr.profiles.s1002(), rail)      # see experiments/bifurcation.py
        >>> geo = TabulatedGeometry.from_table(tab)
        >>> smooth = TabulatedGeometry.from_table(tab, smoothing=1e-4)   # C2, for limit-cycle folds
    """

    y0: Array
    dy: Array
    values: Array  # (m, 8)
    slopes: Array  # (m, 8)

    @classmethod
    def from_table(cls, table, n: int | None = None, smoothing: float | None = None) -> "TabulatedGeometry":
        """Resample ``table`` on ``n`` uniform shifts (default 401, or the ``smoothing / 2`` spacing if finer).

        ``smoothing`` [m]: ``None`` (C1 Hermite with exact slopes) or the Gaussian width of a C2 table (see the
        class docstring); it must be positive and at most a tenth of the table's range.
        """

        def f(yy):
            t = table._at(yy)
            return jnp.stack([t.height, t.roll, t.gamma_left, t.gamma_right, t.r_left, t.r_right,
                              t.contact_u_left - yy, t.contact_u_right + yy])

        lo, hi = table.y[0], table.y[-1]
        if smoothing is None:
            ys = jnp.linspace(lo, hi, 401 if n is None else n)
            return cls(y0=ys[0], dy=ys[1] - ys[0], values=jax.vmap(f)(ys), slopes=jax.vmap(jax.jacfwd(f))(ys))
        span = float(hi - lo)
        width = float(smoothing)
        require(width > 0 and width <= 0.1 * span, "TabulatedGeometry.from_table: smoothing must be a Gaussian "
                f"width [m] in (0, {0.1 * span:.4g}] (a tenth of the table's range), e.g. 1e-4", got=width)
        m = max(401 if n is None else int(n), int(np.ceil(2 * span / width)) + 1)
        fine = int(np.ceil(8 * span / (width * (m - 1))))  # the smoothing samples at most width / 8 apart
        yf = jnp.linspace(lo, hi, (m - 1) * fine + 1)
        vals = gaussian_smooth(jax.vmap(f)(yf), span / ((m - 1) * fine), width)[::fine]
        ys = yf[::fine]
        return cls(y0=ys[0], dy=ys[1] - ys[0], values=vals, slopes=spline_slopes(ys, vals))

    @classmethod
    def from_profiles(cls, wheel, rail, y=None, n: int | None = None, smoothing: float | None = None,
                      **kwargs) -> "TabulatedGeometry":
        from .table import contact_table

        return cls.from_table(contact_table(wheel, rail, y, **kwargs), n=n, smoothing=smoothing)

    @property
    def y_range(self):
        return self.y0, self.y0 + (self.values.shape[0] - 1) * self.dy

    def __call__(self, y):
        return hermite_uniform(self.y0, self.dy, self.values, self.slopes, y)

    def central(self):
        return self(jnp.zeros(()))
