"""The nonlinear model of a bogie vehicle (:class:`jaxrail.BogieVehicle`): :class:`BogieModel`.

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

from typing import ClassVar

import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array
from ..vehicle import GRAVITY
from ..vehicle.bogie import BogieVehicle
from . import wheel_rail as wr
from .base import Diagnostics, as_solver_args, require_start, within_rails
from .frame import flange_force
from .wheel_rail_model import AbstractWheelRailModel

__all__ = ["BogieModel", "TAU_NO_DAMPER"]

TAU_NO_DAMPER = 1e-3  #: relaxation time [s] of a yaw damper's series element when yaw_damper_rate = 0


class BogieModel(AbstractWheelRailModel):
    """The nonlinear lateral model of a body on bogie frames on elastically guided wheelsets (module docstring).

    Args:
        vehicle: a :class:`jaxrail.BogieVehicle` (SI); every field is an array leaf (sweepable, e.g.
            ``jr.set_param(model, "vehicle.yaw_damper_rate", 3e5)``).
        creep, geometry, track, flange_stiffness, flange_clearance, creep_scale, patch: as
            :class:`jaxrail.SuspendedModel` (``flange_clearance`` sets the vehicle's ``half_clearance``).

    ``jr.SuspendedModel(bogie_vehicle)`` builds the same model.

    Example:
        >>> coach = jr.BogieModel(jr.examples.bogie_coach())
        >>> jr.linear_critical_speed(coach, 10.0, 300.0)    # m/s
    """

    vehicle: BogieVehicle

    vehicle_class: ClassVar[type] = BogieVehicle

    @staticmethod
    def contact_data(vehicle):
        return vehicle

    # -- layout ---------------------------------------------------------------------------------------------------
    @property
    def n_bogies(self) -> int:
        return self.vehicle.n_bogies

    @property
    def n_coordinates(self) -> int:
        """Number of coordinates ``Q``: body (3), each bogie (2), each wheelset (2)."""
        return 3 + 2 * self.n_bogies + 2 * self.n_axles

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the state ``(Q, dQ/dT, F)`` (module docstring): metres, radians, their rates, newtons."""
        nb, n = self.n_bogies, self.n_axles
        q = (("y_c", "phi_c", "psi_c") + tuple(f"y_b{j}" for j in range(nb)) + tuple(f"psi_b{j}" for j in range(nb))
             + tuple(f"y_w{i}" for i in range(n)) + tuple(f"psi_w{i}" for i in range(n)))
        return q + tuple(f"{x}_dot" for x in q) + tuple(f"F_yd{j}" for j in range(nb))

    @property
    def _i0(self) -> int:
        """Index of the first wheelset coordinate in ``Q``."""
        return 3 + 2 * self.n_bogies

    def mass_diagonal(self) -> Array:
        """The diagonal of ``M`` [kg, kg m^2]."""
        veh, nb, n = self.contact_vehicle, self.n_bogies, self.n_axles
        one = lambda x, k: jnp.broadcast_to(x, (k,))  # noqa: E731
        return jnp.concatenate([jnp.stack([veh.body_mass, veh.body_roll_inertia, veh.body_yaw_inertia]),
                                one(veh.bogie_mass, nb), one(veh.bogie_yaw_inertia, nb), one(veh.wheelset_mass, n),
                                one(veh.wheelset_yaw_inertia, n)])

    def mass_matrix(self) -> Array:
        """``M = diag(m_c, I_cx, I_cz, m_b.., I_bz.., m_w.., I_wz..)`` [kg, kg m^2]."""
        return jnp.diag(self.mass_diagonal())

    # -- energies -------------------------------------------------------------------------------------------------
    def _deflections(self, Q):
        """Secondary lateral ``ds`` (nb,), relative yaw ``th`` (nb,), primary lateral ``dp`` (n,) and yaw ``dpsi``."""
        veh, nb, n = self.vehicle, self.n_bogies, self.n_axles
        yc, phic, psic = Q[0], Q[1], Q[2]
        yb, psib = Q[3:3 + nb], Q[3 + nb:3 + 2 * nb]
        yw, psiw = Q[3 + 2 * nb:3 + 2 * nb + n], Q[3 + 2 * nb + n:]
        jb = veh.axle_bogie
        ds = yc + veh.bogie_positions * psic - (veh.body_cg_height - veh.secondary_height) * phic - yb
        dp = yw - yb[jb] - veh.axle_offsets * psib[jb]
        return ds, psib - psic, dp, psiw - psib[jb]

    def _elastic(self, Q, w_i, phi_i, stiff: bool):
        """The quadratic form of the springs (``stiff``) or the Rayleigh function of the dampers (rates given)."""
        veh = self.vehicle
        ds, th, dp, dpsi = self._deflections(Q)
        phic = Q[1]
        pa = veh.per_axle
        e = wr.spring_deflections(0.0, 0.0, w_i, phi_i, pa("primary_vertical_half_spacing"))
        if stiff:
            ksy, ksz, kpy, kpx, kpz = (veh.secondary_lateral_stiffness, veh.secondary_vertical_stiffness,
                                       pa("primary_lateral_stiffness"), pa("primary_longitudinal_stiffness"),
                                       pa("primary_vertical_stiffness"))
            extra = (0.5 * veh.n_bogies * veh.anti_roll_stiffness * phic**2
                     + jnp.sum(0.5 * veh.secondary_yaw_stiffness * th**2))
        else:
            ksy, ksz, kpy, kpx, kpz = (veh.secondary_lateral_damping, veh.secondary_vertical_damping,
                                       pa("primary_lateral_damping"), pa("primary_longitudinal_damping"),
                                       pa("primary_vertical_damping"))
            extra = 0.0
        sec = jnp.sum(ksy * ds**2) + veh.n_bogies * ksz * veh.secondary_half_spacing**2 * phic**2
        prim = (jnp.sum(kpy * dp**2 + kpx * pa("primary_half_spacing")**2 * dpsi**2)
                + jnp.sum(0.5 * kpz[:, None] * e**2))
        return sec + prim + extra

    def potential(self, Q, w_i, phi_i, y) -> Array:
        """``U`` [J] of the module docstring without the yaw-damper springs (a function of the coordinates)."""
        veh, g = self.vehicle, GRAVITY
        Gw = g * veh.wheelset_mass
        Fp = veh.wheel_loads - 0.5 * Gw  # primary preload per axle box
        e = wr.spring_deflections(0.0, 0.0, w_i, phi_i, veh.per_axle("primary_vertical_half_spacing"))
        U = (self._elastic(Q, w_i, phi_i, True) + jnp.sum(Fp[:, None] * e) - jnp.sum(Gw * w_i)
             - 0.5 * g * veh.body_mass * (veh.body_cg_height - veh.secondary_height) * Q[1] ** 2)
        gap = jnp.where(jnp.abs(y) > self.flange_clearance, jnp.abs(y) - self.flange_clearance, 0.0)
        return U + 0.5 * self.flange_stiffness * jnp.sum(gap**2)

    def _split(self, t, state, args):
        args = as_solver_args(args)
        nq = self.n_coordinates
        return state[:nq], state[nq:2 * nq], state[2 * nq:], args.distance_at(t), args.speed_at(t)

    def _axles(self, Q, Qd, s, V) -> wr.AxleKinematics:
        i0, n = self._i0, self.n_axles
        return wr.axle_kinematics(self.contact_geometry, self.track, s, self.vehicle.axle_positions,
                                  Q[i0:i0 + n], Qd[i0:i0 + n], V)

    def lateral_shifts(self, t, state, args) -> Array:
        """Wheelset shifts relative to the track ``y_i = -y_wi - alignment(s + a_i)`` [m] (positive left)."""
        Q, _, _, s, _ = self._split(t, state, args)
        i0 = self._i0
        return -Q[i0:i0 + self.n_axles] - self.track(s + self.vehicle.axle_positions)[0]

    # -- forces ---------------------------------------------------------------------------------------------------
    def forces(self, t, state, speed, coefficients=None):
        """``(M^-1 Q_gen (nq,), dF/dT (nb,), Diagnostics)`` at ``(t, state)``; ``speed`` a :class:`SolverArgs` or
        ``(V0, dV/dT)``; ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed."""
        veh, g = self.contact_vehicle, GRAVITY
        nb, n, i0 = self.n_bogies, self.n_axles, self._i0
        Q, Qd, F, s, V = self._split(t, state, speed)
        k = self._axles(Q, Qd, s, V)

        # springs and dampers: gradients in the coordinates and in the constraint's w_i, phi_i (chained to y_wi)
        Uq, Uw, Up, Uy = jax.grad(self.potential, argnums=(0, 1, 2, 3))(Q, k.heave, k.roll, k.y)
        Rq, Rw, Rp = jax.grad(lambda qd, wd, pd: self._elastic(qd, wd, pd, False), argnums=(0, 1, 2))(
            Qd, k.heave_rate, k.roll_rate)
        grad = (Uq + Rq).at[i0:i0 + n].add((Uw + Rw) * k.dw_dv + (Up + Rp) * k.dphi_dv - Uy)

        # primary vertical forces on the axles (downward) and their roll moment
        Gw = g * veh.wheelset_mass
        bz = veh.per_axle("primary_vertical_half_spacing")
        e = wr.spring_deflections(0.0, 0.0, k.heave, k.roll, bz)
        ed = wr.spring_deflections(0.0, 0.0, k.heave_rate, k.roll_rate, bz)
        Fs = (veh.per_axle("primary_vertical_stiffness")[:, None] * e
              + veh.per_axle("primary_vertical_damping")[:, None] * ed + (veh.wheel_loads - 0.5 * Gw)[:, None])
        load, Mx_s = Gw + jnp.sum(Fs, axis=-1), bz * (Fs[:, 0] - Fs[:, 1])

        psiw, psiwd = Q[i0 + n:], Qd[i0 + n:]
        c = wr.contact_forces(self.creep_forces(coefficients), k, load, Mx_s, lateral_rate=Qd[i0:i0 + n], yaw=psiw,
                              yaw_rate=psiwd, speed=V, vehicle=veh)
        F_axle = c.FyT + c.FzT * k.dw_dv + c.MxT * k.dphi_dv

        # yaw dampers: moments and the series element's relaxation
        byd, kyd, cyd = veh.yaw_damper_half_spacing, veh.yaw_damper_stiffness, veh.yaw_damper_rate
        relax = jnp.where(cyd > 0, kyd / jnp.where(cyd > 0, cyd, 1.0), 1.0 / TAU_NO_DAMPER)
        thd = Qd[3 + nb:3 + 2 * nb] - Qd[2]
        dF = jnp.where(cyd > 0, kyd * byd * thd, 0.0) - relax * F  # no damper (c_yd = 0): F relaxes to 0
        Qyd = jnp.zeros_like(Q).at[3 + nb:3 + 2 * nb].add(-2 * byd * F).at[2].add(2 * byd * jnp.sum(F))

        Qgen = -grad + Qyd + jnp.zeros_like(Q).at[i0:i0 + n].add(F_axle).at[i0 + n:].add(c.Mz)
        Qdd = Qgen / self.mass_diagonal()
        diag = wr.rail_diagnostics(c, k.y, Qdd[0], flange=flange_force(k.y, self.flange_stiffness,
                                                                       self.flange_clearance),
                                   normal_resultant=(load + c.FzT) * k.dw_dv + (Mx_s + c.MxT) * k.dphi_dv,
                                   yaw=psiw, rolling_radius=veh.rolling_radius)
        return Qdd, dF, diag

    def vector_field(self, t, state, args) -> Array:
        """``dy/dT = (dQ/dT, Q'', dF/dT)`` of Lagrange's equations and the yaw dampers (module docstring) [SI]."""
        args = as_solver_args(args)
        nq = self.n_coordinates
        Qdd, dF, _ = self.forces(t, state, args, args.creep_coefficients)
        return jnp.concatenate([state[nq:2 * nq], Qdd, dF])

    __call__ = vector_field

    def diagnostics(self, t, state, args) -> Diagnostics:
        """Wheel forces, Y/Q, creepages, traction (52,10) and the body's lateral acceleration at one state."""
        args = as_solver_args(args)
        return self.forces(t, state, args, args.creep_coefficients)[2]

    def energy(self, t, state, args) -> Array:
        """``Q'^T M Q'/2 + U + sum_j F_j^2 / k_yd`` [J] (conserved without dampers and creep)."""
        Q, Qd, F, s, _ = self._split(t, state, args)
        k = self._axles(Q, jnp.zeros_like(Q), s, jnp.zeros(()))
        return (0.5 * jnp.sum(self.mass_diagonal() * Qd**2) + self.potential(Q, k.heave, k.roll, k.y)
                + jnp.sum(F**2) / self.vehicle.yaw_damper_stiffness)

    # -- states ---------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """The whole vehicle displaced as one rigid body: offset ``y0`` [m] (report sign: to the right), yaw [rad]
        and lateral rate [m/s]; every suspension undeflected. Raises ValueError for a start off the rails."""
        veh, nb, n = self.vehicle, self.n_bogies, self.n_axles
        y0, ps, vd = as_array(y0_lateral), as_array(yaw), as_array(lateral_velocity)
        require_start(y0 + veh.axle_positions * ps, ps, self.flange_clearance,
                      what=f"initial lateral offset {y0} m with yaw {ps} rad puts a wheelset at")
        lat = jnp.concatenate([y0[None], jnp.zeros(2), y0 + veh.bogie_positions * ps, jnp.full(nb, ps),
                               y0 + veh.axle_positions * ps, jnp.full(n, ps)]).at[2].set(ps)
        rate = np.zeros(self.n_coordinates)
        rate[[0] + list(range(3, 3 + nb)) + list(range(3 + 2 * nb, 3 + 2 * nb + n))] = 1.0
        return jnp.concatenate([lat, vd * jnp.asarray(rate), jnp.zeros(nb)])

    def is_possible_state(self, state) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, every yaw below 0.05 rad."""
        nb, n = self.n_bogies, self.n_axles
        yaws = jnp.concatenate([state[2:3], state[3 + nb:3 + 2 * nb], state[3 + 2 * nb + n:self.n_coordinates]])
        return within_rails(self, state, yaws=yaws)
