"""Wheel-rail forces of a rigid wheelset, as named functions of the contact state (report sections 46, 51, 52).

Shared by the nonlinear models. Arrays are per axle ``(n,)`` or per wheel ``(n, 2)`` with column 0 the right wheel
(the report's index 1, upper sign) and column 1 the left wheel (index 2); SI units. The records:

- :class:`WheelContact`: contact angle, rolling radius and lateral arm per wheel (the one right/left order);
- :class:`AxleKinematics`: each wheelset's shift, contact, and the roll and heave of the contact constraint;
- :class:`ContactForces`: creepages, creep and normal forces per wheel, and their resultants on the axle.

- :func:`creepages`: the creepages (46,13) from the slip velocity of the wheel point over the rail;
- :func:`normal_forces`: the normal forces from the wheelset's vertical and roll equilibrium ((52,8a) vertical
  line, (52,8b) fourth line), wheelset inertia in roll and heave neglected;
- :func:`free_rolling`: the longitudinal creepage offset of a free-rolling wheelset (``T_x1 + T_x2 = 0``);
- :func:`rail_forces`: the lateral and vertical forces of the wheels on the rails (51,2b);
- :func:`traction`: the traction that holds the speed with free-rolling wheelsets (52,10);
- :func:`nadal_limit`: Nadal's derailment limit of ``Y/Q``;
- :func:`creep_coefficients`, :func:`creep_patch`: Kalker's coefficients and the creep patch ``N -> ContactPatch``
  of a vehicle's centred contact;
- :func:`axle_kinematics`: the :class:`AxleKinematics` of the wheelsets' lateral motion;
- :func:`spring_deflections`: the deflections of the two vertical springs of each axle;
- :func:`wheel_contacts`: the :class:`WheelContact` of a contact geometry array;
- :func:`loaded_creep_forces`: creep forces at the normal forces they leave (three normal-force passes);
- :func:`contact_forces`: the :class:`ContactForces` of every wheelset;
- :func:`rail_diagnostics`: the :class:`jaxrail.models.Diagnostics` (``Y``, ``Q``, ``Y/Q``, flange, ``H``,
  traction) of every model;
- :func:`central_contact`: a vehicle description with the rolling radius, contact arm and angle of a given
  geometry at the centre (the one source of those quantities).
"""

from __future__ import annotations

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..contact import (ContactPatch, circular_kalker_coefficients, circular_patch_radius, hertz_contact,
                       kalker_coefficients)
from ..core._custom_types import Array
from ..core.checks import as_array, is_concrete
from ..vehicle import curvature_sum
from .base import Diagnostics

__all__ = ["SIGN", "WheelContact", "AxleKinematics", "ContactForces", "creepages", "normal_forces", "free_rolling",
           "rail_forces", "traction", "nadal_limit", "creep_coefficients", "creep_patch", "scaled_creep",
           "axle_kinematics", "spring_deflections", "wheel_contacts", "loaded_creep_forces", "contact_forces",
           "rail_diagnostics", "central_contact", "geometric_spin"]

SIGN = jnp.array([1.0, -1.0])  #: upper sign for the right wheel (column 0), lower for the left (column 1)


class WheelContact(eqx.Module):
    """Contact angle ``angle`` [rad], rolling radius ``radius`` [m] and lateral arm ``arm`` [m] (horizontal
    distance of the contact point from the wheelset centre across the track, positive; see
    :class:`jaxrail.geometry.AbstractWheelsetGeometry`) of every wheel, each ``(n, 2)``: column 0 the right wheel,
    column 1 the left (the report's indices 1 and 2)."""

    angle: Array
    radius: Array
    arm: Array


class AxleKinematics(eqx.Module):
    """The wheelsets' lateral motion and the contact constraint (:func:`axle_kinematics`), per axle ``(n,)``.

    ``y`` the shift relative to the track (geometry sign, positive left) [m]; ``geometry`` (n, 8) the wheelset
    geometry array at ``y`` (:mod:`jaxrail.geometry`) and ``slope`` (n, 2) the ``y``-slope of its axle rise and
    roll; ``heave`` ``w_i`` [m] and ``roll`` ``phi_i`` [rad] of the constraint (z down, right side down);
    ``shift_rate``, ``heave_rate``, ``roll_rate`` their rates.
    """

    y: Array
    geometry: Array
    slope: Array
    heave: Array
    roll: Array
    shift_rate: Array
    heave_rate: Array
    roll_rate: Array

    @property
    def contact(self) -> WheelContact:
        return wheel_contacts(self.geometry)

    @property
    def dw_dv(self) -> Array:
        """``dw_i/dv_i`` (``y = -v + ...``, ``w_i = -height``): ``+height'``."""
        return self.slope[:, 0]

    @property
    def dphi_dv(self) -> Array:
        """``dphi_i/dv_i = -roll'``."""
        return -self.slope[:, 1]


class ContactForces(eqx.Module):
    """Creep and normal forces of every wheel (:func:`contact_forces`), each ``(n, 2)`` [N], with the creepages
    ``nu_x``, ``nu_y`` used and the :class:`WheelContact`; the resultants on each axle follow (n,)."""

    contact: WheelContact
    N: Array
    Tx: Array
    Ty: Array
    nu_x: Array
    nu_y: Array

    @property
    def FyT(self) -> Array:
        """Lateral force of the creep forces on the axle ``-(T_y1 cos g1 + T_y2 cos g2)`` [N]."""
        cg = jnp.cos(self.contact.angle)
        return -(self.Ty[:, 0] * cg[:, 0] + self.Ty[:, 1] * cg[:, 1])

    @property
    def FzT(self) -> Array:
        """Vertical force of the lateral creep forces on the axle [N] (:func:`normal_forces`)."""
        sg = jnp.sin(self.contact.angle)
        return self.Ty[:, 0] * sg[:, 0] - self.Ty[:, 1] * sg[:, 1]

    @property
    def MxT(self) -> Array:
        """Roll moment of the lateral creep forces on the axle [N m] (:func:`normal_forces`)."""
        c = self.contact
        lever = c.arm * jnp.sin(c.angle) + c.radius * jnp.cos(c.angle)
        return self.Ty[:, 0] * lever[:, 0] + self.Ty[:, 1] * lever[:, 1]

    @property
    def Mz(self) -> Array:
        """Yaw moment of the longitudinal creep forces ``b_1 T_x1 - b_2 T_x2`` [N m]."""
        arm = self.contact.arm
        return arm[:, 0] * self.Tx[:, 0] - arm[:, 1] * self.Tx[:, 1]


def creepages(lateral_rate, yaw_rate, yaw, rail_rate, contact: WheelContact, roll_rate, heave_rate, half_distance,
              rolling_radius, speed):
    """Creepages (46,13) of both wheels of each axle, before the free-rolling offset.

    Args (per axle unless noted): ``lateral_rate`` ``v_i'`` [m/s] (report sign, to the right); ``yaw_rate``
    ``psi_i'`` [rad/s]; ``yaw`` ``psi_i`` [rad] (the frame's for rigidly guided wheelsets); ``rail_rate``
    ``d_i'`` [m/s] (the rail moving under the wheel); ``contact`` the :class:`WheelContact`; ``roll_rate``
    ``phi_i'`` and ``heave_rate`` ``w_i'`` of the wheelset;
    ``half_distance`` ``b`` [m] (central longitudinal arm of the spin creepage ``b psi'/V``), ``rolling_radius``
    ``r0`` [m], ``speed`` ``V`` [m/s].

    Returns ``(nu_x0, nu_y)`` (n, 2): ``nu_x0 = -(r_ij - r0)/r0 -+ b psi'/V``; ``nu_y`` the slip velocity of the
    wheel point over the rail projected on the lateral tangent of the contact plane, divided by ``V``.
    """
    gam, rad, arm = contact.angle, contact.radius, contact.arm
    yarm = SIGN * arm  # lateral coordinate (report y, right positive) of the contact from the wheelset centre
    u_y = (lateral_rate - rail_rate)[:, None] - rad * roll_rate[:, None] - speed * yaw[:, None]
    u_z = heave_rate[:, None] + yarm * roll_rate[:, None]
    nu_y = (u_y * jnp.cos(gam) - u_z * SIGN * jnp.sin(gam)) / speed
    nu_x0 = -(rad - rolling_radius) / rolling_radius - SIGN * half_distance * yaw_rate[:, None] / speed
    return nu_x0, nu_y


def normal_forces(load, roll_moment, Ty, contact: WheelContact):
    """Normal forces ``N_i1, N_i2`` from the wheelset's vertical and roll equilibrium, and the creep resultants.

    ``load`` (n,) vertical force on the axle without contact forces (its weight plus the suspension forces,
    downward positive) [N]; ``roll_moment`` (n,) moment of the suspension (and gyroscopic) forces on the axle
    [N m]; ``Ty`` (n, 2) lateral creep forces. The two equilibrium equations are solved for the two unknowns at
    the actual contact points and angles (Cramer's rule: elementwise under ``vmap``).

    Returns ``(N (n, 2), FzT (n,), MxT (n,))``: the normal forces and the vertical force and roll moment of the
    lateral creep forces on the axle.
    """
    return _normal_equilibrium(contact)(load, roll_moment, Ty)


def _normal_equilibrium(contact: WheelContact):
    """``(load, roll_moment, Ty) -> (N, FzT, MxT)`` of :func:`normal_forces` at one contact geometry (the
    geometry's part of the 2x2 system built once for several passes)."""
    gam, rad, arm = contact.angle, contact.radius, contact.arm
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


def traction(Tx, Y, Q, contact: WheelContact, yaw, rolling_radius):
    """Traction (52,10) that holds a constant speed with free-rolling wheelsets (``M_i = 0``) [N].

    ``xi*_ij = +- r_ij psi_i tan(gamma_ij)`` (331,13b): ``L = -sum T_x xi*/r0 - sum psi_i Y + sum Q xi*/r0``;
    ``yaw`` (n,) the wheelsets' yaw angles [rad].
    """
    xi = SIGN * contact.radius * yaw[:, None] * jnp.tan(contact.angle)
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


def axle_kinematics(geometry, track, s, positions, lateral, lateral_rate, speed) -> AxleKinematics:
    """Each wheelset's shift relative to the track, its contact geometry, and roll and heave from the constraint.

    ``lateral``, ``lateral_rate`` (n,): the wheelsets' lateral displacements ``v_i`` [m] and rates [m/s] in the
    report's sign (to the right), rail deflection included; ``positions`` (n,) their distances ahead of the
    reference point [m], ``s`` its distance run [m], ``speed`` [m/s]; ``track(s) -> (alignment, level,
    cross_level)``; ``geometry`` an :class:`jaxrail.geometry.AbstractWheelsetGeometry`.

    Returns the :class:`AxleKinematics`: the shift ``y_i = -v_i - alignment`` (geometry sign, positive left), the
    geometry (n, 8) and the slope ``d/dy`` of its height and roll (n, 2)
    (:meth:`jaxrail.geometry.AbstractWheelsetGeometry.value_and_slope`), the wheelset heave
    ``w_i = -height(y_i) + level`` and roll ``phi_i = roll(y_i) + cross_level`` (z down, right side down), and the
    rates of ``y, w, phi``.
    """
    (al, lev, cl), (dal, dlev, dcl) = jax.jvp(track, (s + positions,), (jnp.ones_like(positions),))
    y = -lateral - al
    geo, dgeo = jax.vmap(geometry.value_and_slope)(y)  # (n, 8), (n, 2)
    yd = -lateral_rate - dal * speed
    return AxleKinematics(y=y, geometry=geo, slope=dgeo, heave=-geo[:, 0] + lev, roll=geo[:, 1] + cl, shift_rate=yd,
                          heave_rate=-dgeo[:, 0] * yd + dlev * speed, roll_rate=dgeo[:, 1] * yd + dcl * speed)


def spring_deflections(heave, roll, w_i, phi_i, half_track):
    """Deflections ``e_ij = heave - w_i +- b_i (roll - phi_i)`` (n, 2) of the two vertical springs of each axle
    (column 0 the right spring, upper sign), compression positive [m]; ``heave`` (n,) or scalar: the vertical
    displacement of the spring seats above each axle, ``roll``: the roll of the body above [rad]. Linear in its
    arguments (the same function gives the deflection rates)."""
    base = heave - w_i
    rr = half_track * (roll - phi_i)
    return jnp.stack([base + rr, base - rr], axis=-1)


def wheel_contacts(geo) -> WheelContact:
    """The :class:`WheelContact` (right wheel in column 0) of the contact geometry array (n, 8) of
    :class:`jaxrail.geometry.AbstractWheelsetGeometry`, whose entries are ``(z, theta, gamma_L, gamma_R, r_L, r_R,
    arm_L, arm_R)``: the one place where the geometry's left/right order becomes the models' right/left."""
    return WheelContact(angle=jnp.stack([geo[:, 3], geo[:, 2]], axis=-1),
                        radius=jnp.stack([geo[:, 5], geo[:, 4]], axis=-1),
                        arm=jnp.stack([geo[:, 7], geo[:, 6]], axis=-1))


def loaded_creep_forces(creep, nu_x0, nu_y, spin, load, roll_moment, contact: WheelContact,
                        free_rolling_axles=True) -> ContactForces:
    """Creep forces at the normal forces they leave, with the wheelset quasi-static in roll and heave (52,8b).

    ``creep(nu_x, nu_y, spin, N) -> (Tx, Ty)`` (n, 2) [N] (:func:`scaled_creep`); ``nu_x0, nu_y, spin`` (n, 2)
    the creepages; ``load`` (n,) [N] and ``roll_moment`` (n,) [N m] as :func:`normal_forces`. The normal forces
    without creep, then (``free_rolling_axles``) the free-rolling longitudinal creepage (:func:`free_rolling`;
    else ``nu_x0`` is kept, e.g. where the spin is a coordinate), the normal forces with those creep forces, the
    creep forces at them, and the normal forces again.

    Returns the :class:`ContactForces` (with the longitudinal creepage used).
    """
    normal = _normal_equilibrium(contact)
    N0, _, _ = normal(load, roll_moment, jnp.zeros_like(nu_y))
    if free_rolling_axles:
        nu_x, _, ty0 = free_rolling(creep, nu_x0, nu_y, spin, N0)
    else:
        nu_x, ty0 = nu_x0, creep(nu_x0, nu_y, spin, N0)[1]
    N1, _, _ = normal(load, roll_moment, ty0)  # second pass with the creep forces
    Tx, Ty = creep(nu_x, nu_y, spin, N1)
    N, _, _ = normal(load, roll_moment, Ty)
    return ContactForces(contact=contact, N=N, Tx=Tx, Ty=Ty, nu_x=nu_x, nu_y=nu_y)


def scaled_creep(law, patch_at, scale):
    """``(nu_x, nu_y, spin, N) -> (Tx, Ty)``: the creep law ``law`` on the patch ``patch_at(N)``
    (:func:`creep_patch`), times ``scale`` (the models' ``creep_scale``) [N]."""

    def creep(nx, ny, sp, N):
        tx, ty = law.forces(nx, ny, sp, patch_at(N), N)
        return scale * tx, scale * ty

    return creep


def geometric_spin(contact: WheelContact, on: bool) -> Array:
    """The geometric spin ``-+ sin(gamma) / r`` (46,14) [1/m] of every wheel (``on``), else zeros."""
    return (-SIGN * jnp.sin(contact.angle) / contact.radius) if on else jnp.zeros_like(contact.angle)


def contact_forces(creep, kinematics: AxleKinematics, load, roll_moment, *, lateral_rate, yaw, yaw_rate, speed,
                   vehicle, rail_rate=None, spin_creep=False) -> ContactForces:
    """Creep and normal forces of each wheelset, with the wheelset quasi-static in roll and heave (52,8b).

    ``creep`` the scaled creep law (:func:`scaled_creep`); ``kinematics`` the :class:`AxleKinematics`; ``load``
    (n,) the vertical force on each axle without the contact forces (weight and suspension, downward) [N];
    ``roll_moment`` (n,) the suspension's roll moment on the axle [N m]; ``lateral_rate`` ``v_i'`` [m/s],
    ``yaw`` ``psi_i`` [rad] and ``yaw_rate`` ``psi_i'`` [rad/s] of each wheelset, ``speed`` ``V`` [m/s],
    ``rail_rate`` ``d_i'`` [m/s] (default 0); ``vehicle`` the description whose ``contact_half_distance`` and
    ``rolling_radius`` enter the creepages (:func:`central_contact`). The creepages (46,13), free rolling (one
    Newton step), normal forces with two passes of the creep forces.
    """
    contact = kinematics.contact
    rail_rate = jnp.zeros_like(lateral_rate) if rail_rate is None else rail_rate
    nu_x0, nu_y = creepages(lateral_rate, yaw_rate, yaw, rail_rate, contact, kinematics.roll_rate,
                            kinematics.heave_rate, vehicle.contact_half_distance, vehicle.rolling_radius, speed)
    spin = geometric_spin(contact, spin_creep)
    return loaded_creep_forces(creep, nu_x0, nu_y, spin, load, roll_moment, contact)


def rail_diagnostics(forces: ContactForces, y, lateral_acceleration, *, flange=None, normal_resultant=None,
                     solved_traction=None, yaw=None, rolling_radius=None) -> Diagnostics:
    """The :class:`jaxrail.models.Diagnostics` of the wheel-rail forces, for every model.

    ``forces`` the :class:`ContactForces`; ``y`` (n,) the shifts [m] (positive left); ``lateral_acceleration``
    the body's [m/s^2]; ``flange`` (n,) the deadband flange spring's force [N] (added to the flanging wheel's
    ``Y``: the wheelset moving right, ``y < 0``, pushes the right rail to the right), or ``None`` where a model
    reports none; ``normal_resultant`` (n,) the lateral resultant of the normal forces on each axle [N] through
    the constraint (virtual work), which makes ``H = -(normal_resultant + F_yT) +- flange``, or ``None`` for
    ``H = -(Y_1 + Y_2)``; ``solved_traction`` [N] where the model solves it, else (52,10) from ``yaw`` (n,) [rad] and
    ``rolling_radius`` [m]. ``Y, Q`` from (51,2b), ``Y/Q`` of the flanging side.
    """
    c = forces.contact
    Y, Qv = rail_forces(forces.N, forces.Ty, c.angle)
    if flange is not None:
        Y = Y + jnp.stack([jnp.where(y < 0, flange, 0.0), jnp.where(y > 0, -flange, 0.0)], axis=-1)
    YQ = jnp.maximum(Y[:, 0] / Qv[:, 0], -Y[:, 1] / Qv[:, 1])
    if normal_resultant is None:
        H = -jnp.sum(Y, axis=-1)
    else:
        H = -(normal_resultant + forces.FyT) + (0.0 if flange is None else jnp.where(y < 0, flange, -flange))
    L = solved_traction if solved_traction is not None else traction(forces.Tx, Y, Qv, c, yaw, rolling_radius)
    return Diagnostics(y=y, YQ=YQ, lateral_acceleration=lateral_acceleration, traction=L, N=forces.N, Tx=forces.Tx,
                       Ty=forces.Ty, Y=Y, Q=Qv, H=H, creepage_x=forces.nu_x, creepage_y=forces.nu_y, flange=flange)


def central_contact(vehicle, geometry):
    """``vehicle`` with the rolling radius, contact half distance and contact angle of ``geometry`` at the centre.

    Where a model is given a wheelset geometry (e.g. from profiles), these three quantities come from it, in the
    creepages, the yaw moments and the inertias alike: the rolling radius is the mean of the two wheels' radii at
    ``y = 0`` [m], the contact half distance the mean of their arms [m] and the angle the mean of their contact
    angles [rad]. ``geometry`` ``None`` (the vehicle's own circular profiles) returns ``vehicle`` unchanged.
    ``vehicle``: any description with ``rolling_radius``, ``contact_half_distance`` and ``gamma0``.

    Example: ``central_contact(jr.examples.two_axle(), jr.TabulatedGeometry.from_profiles(wheel, rail))``.
    """
    if geometry is None:
        return vehicle
    c = wheel_contacts(geometry(jnp.zeros(()))[None])
    return eqx.tree_at(lambda v: (v.rolling_radius, v.contact_half_distance, v.gamma0), vehicle,
                       (jnp.mean(c.radius), jnp.mean(c.arm), jnp.mean(c.angle)))
