"""The equations of a bogie vehicle (:class:`jaxrail.BogieVehicle`) in :class:`jaxrail.SuspendedModel`.

The classic lateral model of a coach: body lateral, roll and yaw; each bogie frame lateral and yaw; each wheelset
lateral and yaw, its roll and heave following the contact geometry as in :class:`jaxrail.FirstOrderModel`; one
internal state per bogie for its yaw dampers. ``docs/suspensions.md`` gives the same equations with a worked
layout.

Coordinates (report frame: ``y`` to the right, ``z`` down; every coordinate absolute, relative to the track
centre line, lateral ones at each body's centre of mass)::

    Q = (y_c, phi_c, psi_c, y_b[0..nb-1], psi_b[0..nb-1], y_w[0..n-1], psi_w[0..n-1])
    y = (Q, dQ/dT, F[0..nb-1])

``F_j`` [N] is the force in the right yaw damper of bogie ``j`` (tension positive; the left one carries
``-F_j``). With ``l_j`` the bogie positions, ``a_i`` the wheelset positions from the body's centre of mass,
``x_i`` those from their bogie centre, ``j(i)`` the bogie of wheelset ``i``, ``h_c`` the body's centre-of-mass
height and ``h_s`` the secondary springs' height (both above the rail top):

- secondary lateral deflection ``ds_j = y_c + l_j psi_c - (h_c - h_s) phi_c - y_bj``; relative yaw
  ``th_j = psi_bj - psi_c``;
- primary lateral deflection ``dp_i = y_wi - y_bj - x_i psi_bj``; relative yaw ``dpsi_i = psi_wi - psi_bj``;
- primary vertical deflections ``e_i,right/left = -w_i -+ b_z phi_i`` (compression positive; the bogie frame does
  not roll or heave), with ``w_i``, ``phi_i`` of the contact constraint at the shift ``y_i = -y_wi - alignment``.

Mass matrix ``M = diag(m_c, I_cx, I_cz, m_b.., I_bz.., m_w.., I_wz..)`` (lateral coordinates at the centres of
mass: no coupling terms). Potential energy::

    U = sum_j [ k_sy ds_j^2 + (k_sz b_s^2 + k_arb/2) phi_c^2 + k_spsi th_j^2 / 2 ] - m_c g (h_c - h_s) phi_c^2 / 2
      + sum_i [ k_py dp_i^2 + k_px d^2 dpsi_i^2 + sum_sides (k_pz e^2 / 2 + F_p e) - m_w g w_i ]
      + k_f sum_i (|y_i| - sigma_f)_+^2 / 2 + sum_j F_j^2 / k_yd

with the primary preload ``F_p = Q_0 - m_w g / 2`` per axle box (``Q_0`` the static wheel load) and the gravity
term of the body's roll over the secondary springs (the preload of the secondary springs, second order in
``phi_c``). The Rayleigh function is the same with ``k -> c`` and deflections -> their rates (the primary
vertical dampers through ``dw_i/dT``, ``dphi_i/dT``), without the gravity, preload, flange and yaw-damper
terms. Lagrange's equations ``M Q'' = -dU/dQ - dR/dQ' + Q_creep + Q_yd`` with the creep forces of each
wheelset at its own creepages (46,13) (:func:`jaxrail.models.wheel_rail.contact_forces`): the lateral resultant
``F_i`` on ``y_wi``, the yaw moment ``M_zi`` on ``psi_wi``. The normal forces follow from the wheelset's
vertical and roll equilibrium with the axle load ``m_w g + sum_sides (k_pz e + c_pz e' + F_p)`` and the roll
moment ``b_z (F_right - F_left)`` of the primary vertical springs and dampers. The yaw dampers (Maxwell
elements, two per bogie at ``+-b_yd``): ``Q_yd`` is ``-2 b_yd F_j`` on ``psi_bj`` and ``+2 b_yd F_j`` on
``psi_c``, and ``dF_j/dT = k_yd (b_yd dth_j/dT - F_j / c_yd)``; with ``c_yd = 0`` (no damper) the element
relaxes to 0 with the time constant 1 ms instead (``dF_j/dT = -F_j / 1 ms``), so ``F_j`` stays 0.

Validity: straight track, rigid (no track lateral stiffness), linear springs and dampers, small angles; the
bogie frames neither roll nor heave (primary vertical springs act from a fixed bogie on the wheelset's
constraint roll and heave), the primary lateral springs act at the axle height, no secondary longitudinal
(traction) coupling besides the yaw stiffness, no gyroscopic or spin terms, wheelset roll and heave inertia
neglected (as the first-order model).
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array
from ..core.checks import as_array, require
from ..vehicle import GRAVITY
from . import wheel_rail as wr
from .base import Diagnostics, within_rails

__all__ = ["state_names", "mass_diagonal", "potential", "forces", "vector_field", "initial_state", "TAU_NO_DAMPER"]

TAU_NO_DAMPER = 1e-3  #: relaxation time [s] of a yaw damper's series element when yaw_damper_rate = 0


def layout(veh):
    """``(nb, n)``: the numbers of bogies and wheelsets."""
    return veh.n_bogies, veh.n_axles


def n_coordinates(veh) -> int:
    """Number of coordinates ``Q``: body (3), each bogie (2), each wheelset (2)."""
    nb, n = layout(veh)
    return 3 + 2 * nb + 2 * n


def state_names(veh) -> tuple[str, ...]:
    """Names of the state ``(Q, dQ/dT, F)`` (see the module docstring): metres, radians, their rates, newtons."""
    nb, n = layout(veh)
    q = (("y_c", "phi_c", "psi_c") + tuple(f"y_b{j}" for j in range(nb)) + tuple(f"psi_b{j}" for j in range(nb))
         + tuple(f"y_w{i}" for i in range(n)) + tuple(f"psi_w{i}" for i in range(n)))
    return q + tuple(f"{x}_dot" for x in q) + tuple(f"F_yd{j}" for j in range(nb))


def mass_diagonal(veh) -> Array:
    """The diagonal of ``M`` [kg, kg m^2]."""
    nb, n = layout(veh)
    one = lambda x, k: jnp.broadcast_to(x, (k,))  # noqa: E731
    return jnp.concatenate([jnp.stack([veh.body_mass, veh.body_roll_inertia, veh.body_yaw_inertia]),
                            one(veh.bogie_mass, nb), one(veh.bogie_yaw_inertia, nb), one(veh.wheelset_mass, n),
                            one(veh.wheelset_yaw_inertia, n)])


def _split_q(veh, Q):
    nb, n = layout(veh)
    yc, phic, psic = Q[0], Q[1], Q[2]
    yb, psib = Q[3:3 + nb], Q[3 + nb:3 + 2 * nb]
    yw, psiw = Q[3 + 2 * nb:3 + 2 * nb + n], Q[3 + 2 * nb + n:]
    return yc, phic, psic, yb, psib, yw, psiw


def _deflections(veh, Q):
    """Secondary lateral ``ds`` (nb,), relative yaw ``th`` (nb,), primary lateral ``dp`` (n,) and yaw ``dpsi``."""
    yc, phic, psic, yb, psib, yw, psiw = _split_q(veh, Q)
    jb = veh.axle_bogie
    ds = yc + veh.bogie_positions * psic - (veh.body_cg_height - veh.secondary_height) * phic - yb
    dp = yw - yb[jb] - veh.axle_offsets * psib[jb]
    return ds, psib - psic, dp, psiw - psib[jb]


def _elastic(veh, Q, w_i, phi_i, stiff: bool):
    """The quadratic form of the springs (``stiff``) or the Rayleigh function of the dampers (rates given)."""
    ds, th, dp, dpsi = _deflections(veh, Q)
    phic = Q[1]
    pa = veh.per_axle
    e = wr.spring_deflections(0.0, 0.0, w_i, phi_i, pa("primary_vertical_half_spacing"))
    if stiff:
        ksy, ksz, kpy, kpx, kpz = (veh.secondary_lateral_stiffness, veh.secondary_vertical_stiffness,
                                   pa("primary_lateral_stiffness"), pa("primary_longitudinal_stiffness"),
                                   pa("primary_vertical_stiffness"))
        extra = 0.5 * veh.n_bogies * veh.anti_roll_stiffness * phic**2 + jnp.sum(0.5 * veh.secondary_yaw_stiffness
                                                                              * th**2)
    else:
        ksy, ksz, kpy, kpx, kpz = (veh.secondary_lateral_damping, veh.secondary_vertical_damping,
                                   pa("primary_lateral_damping"), pa("primary_longitudinal_damping"),
                                   pa("primary_vertical_damping"))
        extra = 0.0
    sec = jnp.sum(ksy * ds**2) + veh.n_bogies * ksz * veh.secondary_half_spacing**2 * phic**2
    prim = jnp.sum(kpy * dp**2 + kpx * pa("primary_half_spacing")**2 * dpsi**2) + jnp.sum(0.5 * kpz[:, None] * e**2)
    return sec + prim + extra


def potential(model, Q, w_i, phi_i, y) -> Array:
    """``U`` [J] of the module docstring without the yaw-damper springs (a function of the coordinates)."""
    veh, g = model.vehicle, GRAVITY
    Gw = g * veh.wheelset_mass
    Fp = veh.wheel_loads - 0.5 * Gw  # primary preload per axle box
    e = wr.spring_deflections(0.0, 0.0, w_i, phi_i, veh.per_axle("primary_vertical_half_spacing"))
    U = (_elastic(veh, Q, w_i, phi_i, True) + jnp.sum(Fp[:, None] * e) - jnp.sum(Gw * w_i)
         - 0.5 * g * veh.body_mass * (veh.body_cg_height - veh.secondary_height) * Q[1] ** 2)
    gap = jnp.where(jnp.abs(y) > model.flange_clearance, jnp.abs(y) - model.flange_clearance, 0.0)
    return U + 0.5 * model.flange_stiffness * jnp.sum(gap**2)


def _split(model, t, state, args):
    nq = n_coordinates(model.vehicle)
    V0, acc = args[0], args[1]
    return state[:nq], state[nq:2 * nq], state[2 * nq:], V0 * t + 0.5 * acc * t**2, V0 + acc * t


def _kinematics(model, geometry, Q, Qd, s, V):
    veh = model.vehicle
    nb, n = layout(veh)
    i0 = 3 + 2 * nb
    return wr.axle_kinematics(geometry, model.track, s, veh.axle_positions, Q[i0:i0 + n], Qd[i0:i0 + n], V)


def lateral_shifts(model, t, state, args) -> Array:
    """Wheelset shifts relative to the track ``y_i = -y_wi - alignment(s + a_i)`` [m] (positive left)."""
    veh = model.vehicle
    Q, _, _, s, _ = _split(model, t, state, args)
    i0 = 3 + 2 * veh.n_bogies
    return -Q[i0:i0 + veh.n_axles] - model.track(s + veh.axle_positions)[0]


def forces(model, t, state, speed):
    """``(M^-1 Q_gen (nq,), dF/dT (nb,), Diagnostics)`` at ``(t, state)``; ``speed = (V0, dV/dT)``."""
    veh, g = model.vehicle, GRAVITY
    nb, n = layout(veh)
    i0 = 3 + 2 * nb
    law, geometry = model.creep_law, model.contact_geometry
    Q, Qd, F, s, V = _split(model, t, state, speed)
    y, geo, dgeo, w_i, phi_i, yd, wd_i, phid_i = _kinematics(model, geometry, Q, Qd, s, V)
    dw_dv, dphi_dv = dgeo[:, 0], -dgeo[:, 1]  # y = -v: d/dv = -d/dy

    # springs and dampers: gradients in the coordinates and in the constraint's w_i, phi_i (chained to y_wi)
    Uq, Uw, Up, Uy = jax.grad(lambda q, w, p, yy: potential(model, q, w, p, yy), argnums=(0, 1, 2, 3))(
        Q, w_i, phi_i, y)
    Rq, Rw, Rp = jax.grad(lambda qd, wd, pd: _elastic(veh, qd, wd, pd, False), argnums=(0, 1, 2))(Qd, wd_i, phid_i)
    grad = (Uq + Rq).at[i0:i0 + n].add((Uw + Rw) * dw_dv + (Up + Rp) * dphi_dv - Uy)

    # primary vertical forces on the axles (downward) and their roll moment
    Gw = g * veh.wheelset_mass
    bz = veh.per_axle("primary_vertical_half_spacing")
    e = wr.spring_deflections(0.0, 0.0, w_i, phi_i, bz)
    ed = wr.spring_deflections(0.0, 0.0, wd_i, phid_i, bz)
    Fs = (veh.per_axle("primary_vertical_stiffness")[:, None] * e + veh.per_axle("primary_vertical_damping")[:, None]
          * ed + (veh.wheel_loads - 0.5 * Gw)[:, None])
    load, Mx_s = Gw + jnp.sum(Fs, axis=-1), bz * (Fs[:, 0] - Fs[:, 1])

    psiw, psiwd = Q[i0 + n:], Qd[i0 + n:]
    c = wr.contact_forces(law, wr.creep_patch(veh, model.patch), model.creep_scale, geo, load, Mx_s,
                          Qd[i0:i0 + n], psiwd, psiw, jnp.zeros(n), phid_i, wd_i, veh.contact_half_distance,
                          veh.rolling_radius, V)
    F_axle = c["FyT"] + c["FzT"] * dw_dv + c["MxT"] * dphi_dv

    # yaw dampers: moments and the series element's relaxation
    byd, kyd, cyd = veh.yaw_damper_half_spacing, veh.yaw_damper_stiffness, veh.yaw_damper_rate
    relax = jnp.where(cyd > 0, kyd / jnp.where(cyd > 0, cyd, 1.0), 1.0 / TAU_NO_DAMPER)
    thd = Qd[3 + nb:3 + 2 * nb] - Qd[2]
    dF = jnp.where(cyd > 0, kyd * byd * thd, 0.0) - relax * F  # no damper (c_yd = 0): F relaxes to 0
    Qyd = jnp.zeros_like(Q).at[3 + nb:3 + 2 * nb].add(-2 * byd * F).at[2].add(2 * byd * jnp.sum(F))

    Qgen = -grad + Qyd + jnp.zeros_like(Q).at[i0:i0 + n].add(F_axle).at[i0 + n:].add(c["Mz"])
    Qdd = Qgen / mass_diagonal(veh)

    Y, Qv = wr.rail_forces(c["N"], c["Ty"], c["gam"])
    Ff = model.flange_stiffness * jnp.where(jnp.abs(y) > model.flange_clearance,
                                            jnp.abs(y) - model.flange_clearance, 0.0)
    Y = Y + jnp.stack([jnp.where(y < 0, Ff, 0.0), jnp.where(y > 0, -Ff, 0.0)], axis=-1)
    YQ = jnp.maximum(Y[:, 0] / Qv[:, 0], -Y[:, 1] / Qv[:, 1])
    FyN = (load + c["FzT"]) * dw_dv + (Mx_s + c["MxT"]) * dphi_dv
    H = -(FyN + c["FyT"]) + jnp.where(y < 0, Ff, -Ff)
    L = wr.traction(c["Tx"], Y, Qv, c["rad"], c["gam"], psiw, veh.rolling_radius)
    diag = Diagnostics(y=y, YQ=YQ, lateral_acceleration=Qdd[0], traction=L, N=c["N"], Tx=c["Tx"], Ty=c["Ty"], Y=Y,
                       Q=Qv, H=H, creepage_x=c["nu_x"], creepage_y=c["nu_y"], flange=Ff)
    return Qdd, dF, diag


def vector_field(model, t, state, args) -> Array:
    """``dy/dT = (dQ/dT, Q'', dF/dT)`` of Lagrange's equations and the yaw dampers (module docstring) [SI]."""
    nq = n_coordinates(model.vehicle)
    Qdd, dF, _ = forces(model, t, state, args[:2])
    return jnp.concatenate([state[nq:2 * nq], Qdd, dF])


def energy(model, t, state, args) -> Array:
    """``Q'^T M Q'/2 + U + sum_j F_j^2 / k_yd`` [J] (conserved without dampers and creep)."""
    veh = model.vehicle
    Q, Qd, F, s, _ = _split(model, t, state, args)
    y, _, _, w_i, phi_i, *_ = _kinematics(model, model.contact_geometry, Q, jnp.zeros_like(Q), s, jnp.zeros(()))
    return (0.5 * jnp.sum(mass_diagonal(veh) * Qd**2) + potential(model, Q, w_i, phi_i, y)
            + jnp.sum(F**2) / veh.yaw_damper_stiffness)


def initial_state(model, y0_lateral=0.0, yaw=0.0, lateral_velocity=0.0) -> Array:
    """The whole vehicle displaced as one rigid body: offset ``y0`` [m] (report sign: to the right), yaw [rad]
    and lateral rate [m/s]; every suspension undeflected. Raises ValueError for a start off the rails."""
    veh = model.vehicle
    nb, n = layout(veh)
    y0, ps, vd = as_array(y0_lateral), as_array(yaw), as_array(lateral_velocity)
    require(jnp.isfinite(ps) & (jnp.abs(ps) < 0.05), f"initial yaw {ps} rad is impossible (|yaw| < 0.05 rad).")
    lat = jnp.concatenate([y0[None], jnp.zeros(2), y0 + veh.bogie_positions * ps, jnp.full(nb, ps),
                           y0 + veh.axle_positions * ps, jnp.full(n, ps)]).at[2].set(ps)
    shift = y0 + veh.axle_positions * ps
    require(jnp.all(jnp.isfinite(shift) & (jnp.abs(shift) < model.flange_clearance + 0.010)),
            f"initial lateral offset {y0} m with yaw {ps} rad is impossible: a wheelset beyond the flange clearance "
            f"{model.flange_clearance} m + 10 mm (the wheelsets would be off the rails).")
    nq = n_coordinates(veh)
    rate = np.zeros(nq)
    rate[[0] + list(range(3, 3 + nb)) + list(range(3 + 2 * nb, 3 + 2 * nb + n))] = 1.0
    return jnp.concatenate([lat, vd * jnp.asarray(rate), jnp.zeros(nb)])


def is_possible_state(model, state) -> Array:
    """Finite, wheelsets within 10 mm beyond the flange clearance, every yaw below 0.05 rad."""
    veh = model.vehicle
    nb, n = layout(veh)
    yaws = jnp.concatenate([state[2:3], state[3 + nb:3 + 2 * nb], state[3 + 2 * nb + n:n_coordinates(veh)]])
    return within_rails(model, state, (jnp.ones(()), jnp.zeros(()))) & jnp.all(jnp.abs(yaws) < 0.05)


def check(model) -> None:
    """Concrete validation of every element (also of a batched model): each rule of BOGIE_FIELDS."""
    from ..vehicle.bogie import BOGIE_FIELDS

    veh = model.vehicle
    for name, (unit, _, rule) in BOGIE_FIELDS.items():
        x = getattr(veh, name)
        if rule == "+":
            require(x > 0, f"{name} must be > 0 everywhere [{unit}]", got=x)
        elif rule == "0+":
            require(x >= 0, f"{name} must be >= 0 everywhere [{unit}]", got=x)
    require(veh.rho0_wheel > veh.rho0, "rho0_wheel must exceed rho0 (conformal hollow tread)")
    require(model.flange_stiffness >= 0, "flange_stiffness must be >= 0 [N/m]", got=model.flange_stiffness)

