"""The rigid frame of the report's vehicle (sections 42, 51-52): its spring deflections, potential energy and the
forces of its springs and dampers chained through the wheelsets' contact constraint.

Shared by :class:`jaxrail.FirstOrderModel`, :class:`jaxrail.SuspendedModel` and :class:`jaxrail.SecondOrderModel`
(the frame ``q = (v, phi, psi, w, chi)``: lateral [m], roll, yaw [rad], vertical [m], pitch [rad]; report frame,
``y`` to the right, ``z`` down). SI units.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..core._custom_types import Array
from ..vehicle import GRAVITY, frame_inertias
from . import wheel_rail as wr

__all__ = ["frame_mass_matrix", "frame_deflections", "frame_potential", "deadband", "flange_force",
           "track_potential", "constrained_gradient"]


def frame_mass_matrix(vehicle) -> Array:
    """The 5x5 mass matrix of ``q = (v, phi, psi, w, chi)`` (44,5), (52,6), (52,8) [kg, kg m, kg m^2] of a
    :class:`jaxrail.Vehicle` frame with its rigidly guided wheelsets."""
    f = frame_inertias(vehicle)
    z = jnp.zeros(())
    return jnp.array([[f.mass, f.body_mass_height, z, z, z], [f.body_mass_height, f.roll, -f.roll_yaw, z, z],
                      [z, -f.roll_yaw, f.yaw, z, z], [z, z, z, vehicle.body_mass, z], [z, z, z, z, f.pitch_reduced]])


def deadband(x) -> Array:
    """``max(x, 0)`` (C0; its square is C1, enough for the conservative flange spring)."""
    return jnp.where(x > 0, x, 0.0)


def flange_force(y, stiffness, clearance) -> Array:
    """Force [N] of the deadband flange spring ``k_f (|y_i| - sigma_f)_+`` at the shifts ``y`` [m], per axle."""
    return stiffness * deadband(jnp.abs(y) - clearance)


def frame_deflections(vehicle, q, w_i, phi_i) -> Array:
    """Deflections ``e_ij = w - a_i chi - w_i +- b_i (phi - phi_i)`` (n, 2) of the vertical springs between the
    frame at ``q = (v, phi, psi, w, chi)`` and its axles (column 0 the right spring) [m]; linear in its arguments
    (the same function gives the deflection rates). ``vehicle`` a :class:`jaxrail.Vehicle`."""
    phi, w, chi = q[1], q[3], q[4]
    return wr.spring_deflections(w - vehicle.axle_positions * chi, phi, w_i, phi_i, vehicle.suspension_half_track)


def frame_potential(vehicle, q, w_i, phi_i, y, flange_stiffness, flange_clearance) -> Array:
    """Potential energy [J] of a :class:`jaxrail.Vehicle` frame at ``q`` on axles at heave ``w_i`` and roll
    ``phi_i`` (52, after (10)) on a rigid track: the vertical springs ``sum_ij (c_i/4) (e_ij + s_i)^2`` with their
    preload ``c_i s_i = 2 Q_oi - G_i``, gravity ``-G_o (w - a_o chi) - G_o h (phi^2 + chi^2)/2 - G_o a_o phi psi
    - sum G_i w_i``, and the deadband flange spring ``k_f (|y_i| - sigma_f)_+^2 / 2`` of the shifts ``y_i``.

    Example: ``frame_potential(veh, jnp.zeros(5), jnp.zeros(2), jnp.zeros(2), jnp.zeros(2), 2e7, 0.007)``.
    """
    veh, g = vehicle, GRAVITY
    v, phi, psi, w, chi = q
    Go, Gi = g * veh.body_mass, g * veh.wheelset_mass
    pre = 2 * veh.wheel_loads - Gi  # spring preload per axle [N]
    e = frame_deflections(veh, q, w_i, phi_i)
    U_spring = jnp.sum(0.25 * veh.spring_rate[:, None] * e**2) + jnp.sum(pre * jnp.mean(e, axis=-1))
    U_grav = (-Go * (w - veh.body_cg_offset * chi) - 0.5 * Go * veh.cg_height * (phi**2 + chi**2)
              - Go * veh.body_cg_offset * phi * psi - jnp.sum(Gi * w_i))
    gap = deadband(jnp.abs(y) - flange_clearance)
    return U_spring + U_grav + 0.5 * flange_stiffness * jnp.sum(gap**2)


def track_potential(stiffness, d) -> Array:
    """``sum_i c_r d_i^2 / 2`` [J] of the massless lateral track springs at the deflections ``d`` [m] (``c_r``
    [N/m] per wheelset); a rigid track (``c_r = inf``) contributes 0, with finite values and gradients."""
    rigid = jnp.isinf(stiffness)
    cr = jnp.where(rigid, 1.0, stiffness)
    return jnp.where(rigid, 0.0, 0.5 * jnp.sum(cr * d**2))


def constrained_gradient(potential, deflections, q, kinematics: wr.AxleKinematics, damper_forces):
    """The frame's conservative and damper forces, chained through the contact constraint.

    ``potential(q, w_i, phi_i, y) -> U`` [J] and ``deflections(q, w_i, phi_i) -> e`` (n, 2) [m] (linear);
    ``kinematics`` the constraint's ``w_i(v_i)``, ``phi_i(v_i)``, ``y_i(v_i)`` and their slopes;
    ``damper_forces`` (n, 2) the dampers' forces ``(k/2) de/dT`` [N]. Returns ``(dq, per_axle)``: ``dU/dq +
    (de/dq)^T f`` at a fixed constraint, and per axle ``d/dv_i`` of the same through ``w_i, phi_i, y_i`` (the exact
    gradient of ``U``, so the normal contact forces enter exactly; the gravitational stiffness of (54,21)).
    """
    k = kinematics
    Uq, Uw, Uphi, Uy = jax.grad(potential, argnums=(0, 1, 2, 3))(q, k.heave, k.roll, k.y)
    Rq, Rw, Rphi = jax.vjp(deflections, q, k.heave, k.roll)[1](damper_forces)
    return Uq + Rq, (Uw + Rw) * k.dw_dv + (Uphi + Rphi) * k.dphi_dv - Uy
