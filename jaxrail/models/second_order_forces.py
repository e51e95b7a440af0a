"""Non-conservative forces of the second-order model (report 43, (46,1), (46,13)): dampers, creep, massless track.

The functions here serve :meth:`jaxrail.SecondOrderModel.accelerations`; everything is linear in the rates of the
extended coordinates ``x = (q, d)`` (``d`` the lateral track deflections of a flexible track), so the forces are
evaluated at a rate vector ``x'`` through the rate maps (Jacobian rows, one per entry of ``x``) of
:meth:`jaxrail.SecondOrderModel._rate_maps`:

- dampers: Rayleigh function ``R = sum_ij (k_i/4) e_ij'^2`` of the spring deflections ``e_ij = w - a_i chi - w_i
  +- b_i (phi - phi_i)`` ((46,1) with the first-order deflection), ``Q = -dR/dq'``, power ``-2R``.
- creep (43,14a-c): the creep forces ``T_x, T_y`` (on the rail) of every contact from the creep law at the
  creepages ``nu = u/s'``, with ``u`` the slip velocity of the wheel's contact point (35, (46,13)):
  ``u_x = s' (1 - r_ij/r) -+ arm_ij psi' + r_ij chi_i'`` and ``u_y`` the lateral slip of
  :func:`jaxrail.models.wheel_rail.creepages`. ``u`` is linear in ``q'``, so ``Q_creep = -(du/dq')^T T`` and the
  creep power is ``-sum T . u``. The normal forces in the creep law are those of the wheelset's quasi-static
  vertical and roll equilibrium (:func:`jaxrail.models.wheel_rail.normal_forces`, as the first-order model; wheel
  and rail deformations ``e_ij`` are rigid), with the spin's roll moment ``-I_yi (s'/r) psi'`` of (45,1c).
- massless track (45,1d): ``dT/dd - dU/dd + Q_d(d') = 0`` solved for ``d'`` by Newton's method
  (:func:`track_rates`).

Units SI; report frame and signs as docs/theory.md §0.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..core._custom_types import Array
from ..vehicle import GRAVITY
from . import wheel_rail as wr
from .frame import frame_deflections

__all__ = ["slip_velocities", "contact_forces", "generalized_forces", "track_rates"]


def slip_velocities(vehicle, q: Array, qd: Array, dd: Array, wd_i: Array, phid_i: Array, geo: Array):
    """Slip velocities ``(u_x, u_y)`` (n, 2) [m/s] of the wheels' contact points over the rails (35), (46,13),
    linear in the rates ``(q', d', w_i', phi_i')`` (``q`` the coordinates, ``qd`` their rates, ``dd`` the track
    deflection rates): the creepages are ``u / s'``."""
    a, r0 = vehicle.axle_positions, vehicle.rolling_radius
    n = a.shape[0]
    contact = wr.wheel_contacts(geo)
    rad = contact.radius
    sd, psid = qd[0], qd[3]
    # (46,13) at unit speed with the yaw term s' psi: the slip velocity itself; d' moves the rail under the wheel
    _, u_y = wr.creepages(qd[1] + a * psid, jnp.full(n, psid), jnp.full(n, sd * q[3]), dd, contact, phid_i, wd_i,
                          vehicle.contact_half_distance, r0, jnp.ones(()))
    u_x = sd * (1.0 - rad / r0) - wr.SIGN * contact.arm * psid + rad * qd[6:, None]
    return u_x, u_y


def contact_forces(model, q: Array, qd: Array, w_i: Array, phi_i: Array, geo: Array, maps, coefficients=None):
    """The damper and creep forces of ``model`` (a :class:`jaxrail.SecondOrderModel`) as a function of the rates.

    ``(q, q')`` absolute coordinates and rates, ``w_i, phi_i`` the constrained wheelset heave and roll, ``geo``
    the contact geometry (n, 8), ``maps = (Ed, Sx, Sy)`` the rate maps of the spring deflections and slip
    velocities, ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed.

    Returns ``forces(x') -> (fd, Tx, Ty, N, u_x, u_y, ed)``: the damper forces per spring [N], the creep forces
    [N] and normal forces [N] per wheel, the slip velocities [m/s] and the deflection rates [m/s] (each (n, 2)).
    """
    veh, g = model.contact_vehicle, GRAVITY
    Ed, Sx, Sy = maps
    nx, n, r0 = Ed.shape[0], model.n_wheelsets, veh.rolling_radius
    contact = wr.wheel_contacts(geo)
    creep = model.creep_forces(coefficients)
    spin = wr.geometric_spin(contact, model.spin_creep)
    e = frame_deflections(veh, q[1:6], w_i, phi_i)
    pre = 2 * veh.wheel_loads - g * veh.wheelset_mass  # spring preload per axle [N]
    Mgyro = veh.wheelset_spin_inertia * qd[0] / r0 * qd[3] if model.gyroscopic else jnp.zeros(())

    def forces(xd):
        u_x, u_y = xd @ Sx.reshape(nx, -1), xd @ Sy.reshape(nx, -1)
        u_x, u_y, ed = u_x.reshape(n, 2), u_y.reshape(n, 2), (xd @ Ed.reshape(nx, -1)).reshape(n, 2)
        fd = 0.5 * veh.damper_rate[:, None] * ed  # Rayleigh function R = sum (k_i/4) e_ij'^2
        F_spring = 0.5 * veh.spring_rate[:, None] * e + 0.5 * pre[:, None] + fd
        load = g * veh.wheelset_mass + jnp.sum(F_spring, axis=-1)
        # the spin's roll moment on the wheelset, -I_yi (s'/r) psi' (45,1c)
        Mx = veh.suspension_half_track * (F_spring[:, 0] - F_spring[:, 1]) - Mgyro
        nu_x, nu_y = u_x / qd[0], u_y / qd[0]
        # the spin is a coordinate: the longitudinal creepage is the slip's own, no free-rolling step
        c = wr.loaded_creep_forces(creep, nu_x, nu_y, spin, load, Mx, contact, free_rolling_axles=False)
        return fd, c.Tx, c.Ty, c.N, u_x, u_y, ed

    return forces


def generalized_forces(maps, fd: Array, Tx: Array, Ty: Array) -> Array:
    """``Q = -dR/dx' - (du/dx')^T T`` of the dampers and creep (one entry per coordinate of ``x``), from the rate
    maps ``(Ed, Sx, Sy)`` and the damper and creep forces of :func:`contact_forces`."""
    Ed, Sx, Sy = maps
    return -(jnp.einsum("kij,ij->k", Ed, fd) + jnp.einsum("kij,ij->k", Sx, Tx) + jnp.einsum("kij,ij->k", Sy, Ty))


def track_rates(residual, n: int, dtype) -> Array:
    """The deflection rates ``d'`` (n,) [m/s] of a massless track: the root of ``residual(d') = Q_d(d') + dT/dd -
    dU/dd`` of (45,1d), by four Newton steps from ``d' = 0``.

    ``Q_d`` depends on ``d_i'`` only through wheelset ``i`` (diagonal Jacobian, one ``jax.jvp`` per step); the
    creep and dampers resist ``d'`` (negative slope), and where they are off the step stays finite.
    """
    def newton(_, dd):
        r, dr = jax.jvp(residual, (dd,), (jnp.ones_like(dd),))
        dr = jnp.where(dr < 0.0, dr, -1.0)
        return dd - r / dr

    return jax.lax.fori_loop(0, 4, newton, jnp.zeros(n, dtype=dtype))
