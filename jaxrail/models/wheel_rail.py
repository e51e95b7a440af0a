"""Wheel-rail forces of a rigid wheelset, as named functions of the contact state (report sections 46, 51, 52).

Shared by the nonlinear models. Arrays are per axle ``(n,)`` or per wheel ``(n, 2)`` with column 0 the right wheel
(the report's index 1, upper sign) and column 1 the left wheel (index 2); SI units. Contact geometry per wheel:
contact angle ``gam``, rolling radius ``rad``, lateral arm ``arm`` (distance of the contact point from the wheelset
centre, positive).

- :func:`creepages`: the creepages (46,13) from the slip velocity of the wheel point over the rail;
- :func:`normal_forces`: the normal forces from the wheelset's vertical and roll equilibrium ((52,8a) vertical
  line, (52,8b) fourth line), wheelset inertia in roll and heave neglected;
- :func:`free_rolling`: the longitudinal creepage offset of a free-rolling wheelset (``T_x1 + T_x2 = 0``);
- :func:`rail_forces`: the lateral and vertical forces of the wheels on the rails (51,2b);
- :func:`traction`: the traction that holds the speed with free-rolling wheelsets (52,10);
- :func:`nadal_limit`: Nadal's derailment limit of ``Y/Q``;
- :func:`creep_coefficients`, :func:`creep_patch`: Kalker's coefficients and the creep patch ``N -> ContactPatch``
  of a vehicle's centred contact;
- :func:`axle_kinematics`: each wheelset's shift relative to the track, its contact geometry and the roll and
  heave that the contact constraint gives it (with their rates);
- :func:`spring_deflections`: the deflections of the two vertical springs of each axle;
- :func:`wheel_contacts`: contact angle, rolling radius and arm per wheel from the contact geometry array;
- :func:`loaded_creep_forces`: creep forces at the normal forces they leave (three normal-force passes);
- :func:`contact_forces`: creep and normal forces of every wheelset and their generalized forces.
"""

from __future__ import annotations

import math

import jax
import jax.numpy as jnp
import numpy as np

from ..contact import (ContactPatch, circular_kalker_coefficients, circular_patch_radius, hertz_contact,
                       kalker_coefficients)
from ..core.checks import as_array, is_concrete
from ..vehicle import curvature_sum

__all__ = ["SIGN", "creepages", "normal_forces", "free_rolling", "rail_forces", "traction", "nadal_limit",
           "creep_coefficients", "creep_patch", "axle_kinematics", "spring_deflections", "wheel_contacts",
           "loaded_creep_forces", "contact_forces"]

SIGN = jnp.array([1.0, -1.0])  #: upper sign for the right wheel (column 0), lower for the left (column 1)


def creepages(lateral_rate, yaw_rate, yaw, rail_rate, rad, arm, gam, roll_rate, heave_rate, half_distance,
              rolling_radius, speed):
    """Creepages (46,13) of both wheels of each axle, before the free-rolling offset.

    Args (per axle unless noted): ``lateral_rate`` ``v_i'`` [m/s] (report sign, to the right); ``yaw_rate``
    ``psi_i'`` [rad/s]; ``yaw`` ``psi_i`` [rad] (the frame's for rigidly guided wheelsets); ``rail_rate``
    ``d_i'`` [m/s] (the rail moving under the wheel); per wheel ``rad``, ``arm``, ``gam``; ``roll_rate`` ``phi_i'``
    and ``heave_rate`` ``w_i'`` of the wheelset;
    ``half_distance`` ``b`` [m] (nominal longitudinal arm of the spin creepage ``b psi'/V``), ``rolling_radius``
    ``r0`` [m], ``speed`` ``V`` [m/s].

    Returns ``(nu_x0, nu_y)`` (n, 2): ``nu_x0 = -(r_ij - r0)/r0 -+ b psi'/V``; ``nu_y`` the slip velocity of the
    wheel point over the rail projected on the lateral tangent of the contact plane, divided by ``V``.
    """
    yarm = SIGN * arm  # lateral coordinate (report y, right positive) of the contact from the wheelset centre
    u_y = (lateral_rate - rail_rate)[:, None] - rad * roll_rate[:, None] - speed * yaw[:, None]
    u_z = heave_rate[:, None] + yarm * roll_rate[:, None]
    nu_y = (u_y * jnp.cos(gam) - u_z * SIGN * jnp.sin(gam)) / speed
    nu_x0 = -(rad - rolling_radius) / rolling_radius - SIGN * half_distance * yaw_rate[:, None] / speed
    return nu_x0, nu_y


def normal_forces(load, roll_moment, Ty, gam, rad, arm):
    """Normal forces ``N_i1, N_i2`` from the wheelset's vertical and roll equilibrium, and the creep resultants.

    ``load`` (n,) vertical force on the axle without contact forces (its weight plus the suspension forces,
    downward positive) [N]; ``roll_moment`` (n,) moment of the suspension (and gyroscopic) forces on the axle
    [N m]; ``Ty`` (n, 2) lateral creep forces. The two equilibrium equations are solved for the two unknowns at
    the actual contact points and angles (Cramer's rule: elementwise under ``vmap``).

    Returns ``(N (n, 2), FzT (n,), MxT (n,))``: the normal forces and the vertical force and roll moment of the
    lateral creep forces on the axle.
    """
    return _normal_equilibrium(gam, rad, arm)(load, roll_moment, Ty)


def _normal_equilibrium(gam, rad, arm):
    """``(load, roll_moment, Ty) -> (N, FzT, MxT)`` of :func:`normal_forces` at one contact geometry (the
    geometry's part of the 2x2 system built once for several passes)."""
    sg, cg = jnp.sin(gam), jnp.cos(gam)
    a11, a12 = cg[:, 0], cg[:, 1]
    a21 = rad[:, 0] * sg[:, 0] - arm[:, 0] * cg[:, 0]
    a22 = arm[:, 1] * cg[:, 1] - rad[:, 1] * sg[:, 1]
    det = a11 * a22 - a12 * a21
    lever = arm * sg + rad * cg  # (n, 2): roll arm of a lateral creep force

    def solve(load, roll_moment, Ty):
        FzT = Ty[:, 0] * sg[:, 0] - Ty[:, 1] * sg[:, 1]
        MxT = Ty[:, 0] * lever[:, 0] + Ty[:, 1] * lever[:, 1]
        total = load + FzT
        mom = -(roll_moment + MxT)
        N1 = (total * a22 - a12 * mom) / det
        N2 = (a11 * mom - a21 * total) / det
        return jnp.stack([N1, N2], axis=-1), FzT, MxT

    return solve


def free_rolling(creep, nu_x0, nu_y, spin, N):
    """Free rolling: the common longitudinal creepage offset per axle that makes ``T_x1 + T_x2 = 0``.

    ``creep(nu_x, nu_y, spin, N) -> (Tx, Ty)``. One Newton step from ``nu_x0`` (exact for a linear law; the
    creep law's slope at ``nu_x0`` otherwise). Stands for the spin perturbation ``chi_i`` of (52,8a) with a
    massless spin and no drive torque. Returns ``(nu_x, Tx0, Ty0)``, the latter two at ``nu_x0``.
    """
    (tx0, ty0), (dtx, _) = jax.jvp(lambda nx: creep(nx, nu_y, spin, N), (nu_x0,), (jnp.ones_like(nu_x0),))
    den = jnp.sum(dtx, axis=-1)
    den = jnp.where(den > 1e-9, den, 1.0)
    return nu_x0 - (jnp.sum(tx0, axis=-1) / den)[:, None], tx0, ty0


def rail_forces(N, Ty, gam):
    """Forces of the wheels on the rails (51,2b): ``Y = +-N sin gamma + T_y cos gamma``,
    ``Q = N cos gamma -+ T_y sin gamma`` [N] (the report's sign: ``-sum Y`` acts on the vehicle)."""
    sg, cg = jnp.sin(gam), jnp.cos(gam)
    return SIGN * N * sg + Ty * cg, N * cg - SIGN * Ty * sg


def traction(Tx, Y, Q, rad, gam, yaw, rolling_radius):
    """Traction (52,10) that holds a constant speed with free-rolling wheelsets (``M_i = 0``) [N].

    ``xi*_ij = +- r_ij psi_i tan(gamma_ij)`` (331,13b): ``L = -sum T_x xi*/r0 - sum psi_i Y + sum Q xi*/r0``;
    ``yaw`` (n,) the wheelsets' yaw angles [rad].
    """
    xi = SIGN * rad * yaw[:, None] * jnp.tan(gam)
    return (-jnp.sum(Tx * xi) / rolling_radius - jnp.sum(yaw[:, None] * Y) + jnp.sum(Q * xi) / rolling_radius)


def nadal_limit(flange_angle=70.0 * math.pi / 180, mu=0.36):
    """Nadal's derailment limit ``Y/Q = (tan g - mu) / (1 + mu tan g)`` (flange angle ``g`` [rad], friction ``mu``).

    The defaults (70 deg, 0.36) give 1.20. Acceptance tests use a fixed quotient instead (0.8 in EN 14363), which
    :func:`jaxrail.simulate` takes as ``yq_limit=0.8``. Example: ``nadal_limit()`` (1.20).
    """
    xp = np if is_concrete(flange_angle, mu) else jnp  # NumPy for constants: no compiled program
    t, mu = xp.tan(xp.asarray(flange_angle, dtype=float)), xp.asarray(mu, dtype=float)
    return as_array((t - mu) / (1 + mu * t))


def _centred_hertz(vehicle):
    """``(N0, HertzContact)``: the centred wheel's normal force at the first axle's static load, ``Q_1 / cos
    gamma0`` [N], and its Hertz contact."""
    N0 = vehicle.wheel_loads[0] / jnp.cos(vehicle.gamma0)
    return N0, hertz_contact(N0, 1 / vehicle.rolling_radius, -1 / vehicle.rho0_wheel, 1 / vehicle.rho0,
                             vehicle.young_modulus, vehicle.poisson)


def _kalker(hc, nu):
    """Kalker's ``(C11, C22, C23)`` (3,) of a circular patch (``hc`` None) or of the ellipse of ``hc``."""
    if hc is None:
        return jnp.stack(circular_kalker_coefficients(nu))
    return jnp.stack(kalker_coefficients(hc.patch.a / hc.patch.b, nu))


def creep_coefficients(vehicle, patch: str = "circular"):
    """Kalker's coefficients ``(C11, C22, C23)`` (3,) of the creep patch of :func:`creep_patch` (dimensionless).

    They depend on the patch's shape and Poisson's ratio only, so they hold at every load: the models'
    ``solver_args`` compute them once per solve and pass them to :func:`creep_patch`.
    """
    return _kalker(None if patch == "circular" else _centred_hertz(vehicle)[1], vehicle.poisson)


def creep_patch(vehicle, patch: str = "circular", coefficients=None):
    """``N -> ContactPatch``: the creep patch of the vehicle's centred contact at normal force ``N`` [N].

    ``vehicle``: any description with ``young_modulus``, ``poisson``, ``rolling_radius``, ``rho0``,
    ``rho0_wheel``, ``gamma0`` and ``wheel_loads`` (a :class:`jaxrail.Vehicle` or :class:`jaxrail.BogieVehicle`).
    ``patch``: ``"circular"`` (the circular Hertz contact of the curvature sum (46,15), the ``kappa`` of
    :func:`jaxrail.dimensionless`) or ``"hertz"`` (the Hertz ellipse of the centred contact at the first axle's
    static load, both axes scaled as ``N^{1/3}``). Both keep their shape at every load, so Kalker's
    coefficients are computed once here, not at every creep-law call. ``coefficients``: those ``(C11, C22, C23)``
    (3,) when already computed (:func:`creep_coefficients`, e.g. once per solve), else ``None``.
    """
    E, nu = vehicle.young_modulus, vehicle.poisson
    G = E / (2 * (1 + nu))
    if patch == "circular":
        coeffs = _kalker(None, nu) if coefficients is None else coefficients

        def at(N):
            a = circular_patch_radius(N, curvature_sum(vehicle), E, nu)
            return ContactPatch(a=a, b=a, shear_modulus=G, poisson=nu * jnp.ones_like(a), coefficients=coeffs)

        return at
    N0, hc = _centred_hertz(vehicle)
    coeffs = _kalker(hc, nu) if coefficients is None else coefficients

    def at(N):
        f = jnp.where(N > 0, (jnp.where(N > 0, N, 1.0) / N0) ** (1 / 3), 0.0)
        return ContactPatch(a=hc.patch.a * f, b=hc.patch.b * f, shear_modulus=G, poisson=nu * jnp.ones_like(f),
                            coefficients=coeffs)

    return at


def axle_kinematics(geometry, track, s, positions, lateral, lateral_rate, speed):
    """Each wheelset's shift relative to the track, its contact geometry, and roll and heave from the constraint.

    ``lateral``, ``lateral_rate`` (n,): the wheelsets' lateral displacements ``v_i`` [m] and rates [m/s] in the
    report's sign (to the right), rail deflection included; ``positions`` (n,) their distances ahead of the
    reference point [m], ``s`` its distance run [m], ``speed`` [m/s]; ``track(s) -> (alignment, level,
    cross_level)``; ``geometry(y) -> (8,)`` the wheelset geometry (:mod:`jaxrail.geometry`).

    Returns ``(y, geo, dgeo, w_i, phi_i, yd, wd_i, phid_i)``: the shift ``y_i = -v_i - alignment`` (geometry sign,
    positive left), the geometry (n, 8) and the slope ``d/dy`` of its height and roll (n, 2)
    (:meth:`jaxrail.geometry.AbstractWheelsetGeometry.value_and_slope`), the wheelset heave
    ``w_i = -height(y_i) + level`` and roll ``phi_i = roll(y_i) + cross_level`` (z down, right side down), and the
    rates of ``y, w, phi``.
    """
    (al, lev, cl), (dal, dlev, dcl) = jax.jvp(track, (s + positions,), (jnp.ones_like(positions),))
    y = -lateral - al
    geo, dgeo = jax.vmap(geometry.value_and_slope)(y)  # (n, 8), (n, 2)
    w_i = -geo[:, 0] + lev
    phi_i = geo[:, 1] + cl
    yd = -lateral_rate - dal * speed
    return y, geo, dgeo, w_i, phi_i, yd, -dgeo[:, 0] * yd + dlev * speed, dgeo[:, 1] * yd + dcl * speed


def spring_deflections(heave, roll, w_i, phi_i, half_track):
    """Deflections ``e_ij = heave - w_i +- b_i (roll - phi_i)`` (n, 2) of the two vertical springs of each axle
    (column 0 the right spring, upper sign), compression positive [m]; ``heave`` (n,) or scalar: the vertical
    displacement of the spring seats above each axle, ``roll``: the roll of the body above [rad]. Linear in its
    arguments (the same function gives the deflection rates)."""
    base = heave - w_i
    rr = half_track * (roll - phi_i)
    return jnp.stack([base + rr, base - rr], axis=-1)


def wheel_contacts(geo):
    """Contact angle ``gam``, rolling radius ``rad`` and arm ``arm`` (n, 2) per wheel (column 0 right, 1 left) from
    the contact geometry array (n, 8) of :class:`jaxrail.geometry.AbstractWheelsetGeometry` [rad, m, m]."""
    return (jnp.stack([geo[:, 3], geo[:, 2]], axis=-1), jnp.stack([geo[:, 5], geo[:, 4]], axis=-1),
            jnp.stack([geo[:, 7], geo[:, 6]], axis=-1))


def loaded_creep_forces(creep, nu_x0, nu_y, spin, load, roll_moment, gam, rad, arm, free_rolling_axles=True):
    """Creep forces at the normal forces they leave, with the wheelset quasi-static in roll and heave (52,8b).

    ``creep(nu_x, nu_y, spin, N) -> (Tx, Ty)`` (n, 2) [N]; ``nu_x0, nu_y, spin`` (n, 2) the creepages;
    ``load`` (n,) [N] and ``roll_moment`` (n,) [N m] as :func:`normal_forces`. The normal forces without creep,
    then (``free_rolling_axles``) the free-rolling longitudinal creepage (:func:`free_rolling`; else ``nu_x0`` is
    kept, e.g. where the spin is a coordinate), the normal forces with those creep forces, the creep forces at
    them, and the normal forces again.

    Returns ``(nu_x, Tx, Ty, N, FzT, MxT)``: the longitudinal creepage used, the creep and normal forces (n, 2) and
    the vertical force and roll moment of the creep forces on the axle (n,).
    """
    normal = _normal_equilibrium(gam, rad, arm)
    N0, _, _ = normal(load, roll_moment, jnp.zeros_like(nu_y))
    if free_rolling_axles:
        nu_x, _, ty0 = free_rolling(creep, nu_x0, nu_y, spin, N0)
    else:
        nu_x, ty0 = nu_x0, creep(nu_x0, nu_y, spin, N0)[1]
    N1, _, _ = normal(load, roll_moment, ty0)  # second pass with the creep forces
    Tx, Ty = creep(nu_x, nu_y, spin, N1)
    N, FzT, MxT = normal(load, roll_moment, Ty)
    return nu_x, Tx, Ty, N, FzT, MxT


def contact_forces(creep_law, patch_at, creep_scale, geo, load, roll_moment, lateral_rate, yaw_rate, yaw, rail_rate,
                   roll_rate, heave_rate, half_distance, rolling_radius, speed, spin_creep=False):
    """Creep and normal forces of each wheelset, with the wheelset quasi-static in roll and heave (52,8b).

    ``geo`` (n, 8) the contact geometry at the shifts; ``load`` (n,) the vertical force on each axle without the
    contact forces (weight and suspension, downward) [N]; ``roll_moment`` (n,) the suspension's roll moment on
    the axle [N m]; the wheelset rates and yaw as :func:`creepages`. The creepages (46,13), free rolling (one
    Newton step), normal forces with two passes of the creep forces.

    Returns a dict: ``N, Tx, Ty`` (n, 2), ``nu_x, nu_y`` (n, 2), ``gam, rad, arm`` (n, 2), ``FyT, FzT, MxT`` (n,)
    (lateral force, vertical force and roll moment of the creep forces on the axle) and ``Mz`` (n,) (their yaw
    moment ``b_1 T_x1 - b_2 T_x2``).
    """
    gam, rad, arm = wheel_contacts(geo)
    nu_x0, nu_y = creepages(lateral_rate, yaw_rate, yaw, rail_rate, rad, arm, gam, roll_rate, heave_rate,
                            half_distance, rolling_radius, speed)
    spin = (-SIGN * jnp.sin(gam) / rad) if spin_creep else jnp.zeros_like(nu_y)

    def creep(nx, ny, sp, N):
        tx, ty = creep_law.forces(nx, ny, sp, patch_at(N), N)
        return creep_scale * tx, creep_scale * ty

    nu_x, Tx, Ty, N, FzT, MxT = loaded_creep_forces(creep, nu_x0, nu_y, spin, load, roll_moment, gam, rad, arm)
    FyT = -(Ty[:, 0] * jnp.cos(gam[:, 0]) + Ty[:, 1] * jnp.cos(gam[:, 1]))
    Mz = arm[:, 0] * Tx[:, 0] - arm[:, 1] * Tx[:, 1]
    return dict(N=N, Tx=Tx, Ty=Ty, nu_x=nu_x, nu_y=nu_y, gam=gam, rad=rad, arm=arm, FyT=FyT, FzT=FzT, MxT=MxT, Mz=Mz)
