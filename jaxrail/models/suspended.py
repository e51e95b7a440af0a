"""A nonlinear vehicle model with elastically guided wheelsets: the frame of :class:`jaxrail.FirstOrderModel` plus,
per wheelset, its own lateral displacement and yaw relative to the frame, held by the primary suspension.

Coordinates (report frame, docs/theory.md §0: ``x`` forward, ``y`` to the **right**, ``z`` **down**)::

    Q = (v, phi, psi, w, chi, u_1..u_n, beta_1..beta_n)     y = (Q, dQ/dT)

``v, phi, psi, w, chi`` are the frame's coordinates of :class:`jaxrail.FirstOrderModel` (lateral at the plane of
the axle centres, roll, yaw, vertical, pitch); ``u_i`` [m] is the lateral displacement of wheelset ``i`` relative
to the frame and ``beta_i`` [rad] its yaw relative to the frame. Wheelset ``i`` is at ``v_i = v + a_i psi + u_i``
with yaw ``psi_i = psi + beta_i``; its roll and vertical position follow the contact geometry of its shift
relative to the track, ``y_i = -v_i - alignment(s + a_i)`` (geometry sign, positive to the left).

Equations: Lagrange's equations ``M Q'' = -dU/dQ - dR/dQ' + Q_creep + Q_flange`` with

- ``M``: the frame's mass matrix of :meth:`FirstOrderModel.mass_matrix` (which carries the wheelsets at
  ``u = beta = 0``) plus the wheelsets' relative terms: ``M[v, u_i] = m_i``, ``M[psi, u_i] = m_i a_i``,
  ``M[u_i, u_i] = m_i``, ``M[psi, beta_i] = M[beta_i, beta_i] = I_zi`` (exact kinetic energy
  ``sum m_i v_i'^2/2 + I_zi psi_i'^2/2`` of the wheelsets in the horizontal plane);
- ``U``: the potential of the first-order model (vertical springs with preload, gravity, the contact constraint,
  the deadband flange spring) plus the primary springs ``sum_i k_yi u_i^2 + k_xi d_i^2 beta_i^2`` (two axle boxes
  per axle: lateral stiffness ``2 k_y``, yaw stiffness ``2 k_x d^2``);
- ``R``: the vertical dampers of the first-order model plus ``sum_i c_yi u_i'^2 + c_xi d_i^2 beta_i'^2``;
- creep forces at the creepages (46,13) of each wheelset's own lateral rate, yaw and yaw rate, normal forces
  from the wheelset's vertical and roll equilibrium, free rolling (one Newton step): the functions of
  :mod:`jaxrail.models.wheel_rail`, with the creep law, contact geometry and creep patch of the first-order model.
  The lateral creep resultant ``F_i`` of wheelset ``i`` acts on ``v_i`` (so on ``v``, ``psi`` with arm ``a_i``,
  and ``u_i``), its yaw moment ``M_zi`` on ``psi_i`` (so on ``psi`` and ``beta_i``).

The frame, its wheelsets and the contact are described by ``vehicle.frame`` (a :class:`jaxrail.Vehicle`), the
primary suspension by the other fields of :class:`jaxrail.SuspendedVehicle`. Everything is derived from the
vehicle when the model is evaluated (as in :class:`FirstOrderModel`), so :func:`jaxrail.set_param` with a dotted
name (``"vehicle.primary_longitudinal_stiffness"``, ``"vehicle.frame.rho0_wheel"``) and :func:`jaxrail.sweep` work.

Limit (tested): as the primary stiffnesses grow, ``u`` and ``beta`` vanish and the model's linear critical speed
and hunting frequency converge to those of :class:`FirstOrderModel` on ``vehicle.frame``.

Bogie vehicles: a :class:`jaxrail.BogieVehicle` (body, bogie frames, secondary suspension, yaw dampers) is
modelled by :class:`jaxrail.BogieModel` (``docs/suspensions.md``); ``SuspendedModel(bogie_vehicle)`` returns one.

Validity (one frame): one rigid frame (no bogies, secondary suspension or yaw dampers), a rigid track
(``track_lateral_stiffness = inf``), no gyroscopic or spin terms; the approximations of the first-order model
(wheelset roll and heave inertia neglected, nominal arm ``b`` of the spin creepage ``b psi_i'/V``). The primary
springs act at the wheelset centre in the plane of the axle centres.
"""

from __future__ import annotations

from typing import ClassVar

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, is_concrete
from ..geometry.wheelset import CircularGeometry
from ..vehicle import GRAVITY, SuspendedVehicle
from ..vehicle.bogie import BogieVehicle
from . import wheel_rail as wr
from .base import Diagnostics, SolverArgs, as_solver_args, require_start, within_rails
from .bogie import BogieModel
from .frame import constrained_gradient, flange_force, frame_deflections, frame_mass_matrix, frame_potential
from .wheel_rail_model import AbstractWheelRailModel

__all__ = ["SuspendedModel"]

_FRAME = ("v", "phi", "psi", "w", "chi")


class _ByVehicle(type(AbstractWheelRailModel)):
    """``SuspendedModel(bogie_vehicle, ...)`` builds the :class:`jaxrail.BogieModel` of that vehicle."""

    def __call__(cls, vehicle=None, *args, **kwargs):
        if cls is SuspendedModel and isinstance(vehicle, BogieVehicle):
            return BogieModel(vehicle, *args, **kwargs)
        return super().__call__(vehicle, *args, **kwargs)


class SuspendedModel(AbstractWheelRailModel, metaclass=_ByVehicle):
    """The nonlinear model of a frame on elastically guided wheelsets (see the module docstring), on the contract.

    Args:
        vehicle: a :class:`jaxrail.SuspendedVehicle` (SI); every field is an array leaf (sweepable, e.g.
            ``jr.set_param(model, "vehicle.primary_longitudinal_stiffness", 3e6)``). A
            :class:`jaxrail.BogieVehicle` gives its :class:`jaxrail.BogieModel` instead.
        creep: a creep law; default (``None``) ``Chartet(mu=vehicle.frame.friction)``, as :class:`FirstOrderModel`.
        geometry: an :class:`jaxrail.geometry.AbstractWheelsetGeometry`; default the circular profiles of
            ``vehicle.frame``.
        track: a track input (:mod:`jaxrail.track`), default the perfect track.
        flange_stiffness: deadband flange spring ``k_f`` [N/m] (default 2e7; 0 switches it off).
        flange_clearance: its clearance [m]: sets ``vehicle.frame.half_clearance`` (default ``None``: the
            vehicle's).
        creep_scale: factor on all creep forces (1; 0 removes creep, e.g. for the energy check).
        patch: ``"circular"`` (default) or ``"hertz"``: the creep patch of :class:`FirstOrderModel`.

    Raises ValueError for a vehicle that is neither description, a flexible track (a finite
    ``track_lateral_stiffness``: not modelled here), and the invalid options :class:`FirstOrderModel` refuses.

    Example:
        >>> model = jr.SuspendedModel(jr.examples.two_axle_elastic())
        >>> jr.linear_critical_speed(model, 5.0, 150.0)    # m/s
    """

    vehicle: SuspendedVehicle

    vehicle_class: ClassVar[type] = SuspendedVehicle
    vehicle_hint: ClassVar[str] = (" or jaxrail.BogieVehicle (for a Vehicle with rigidly guided axles use "
                                   "jr.FirstOrderModel)")

    def __check_init__(self):
        frame = self.vehicle.frame
        if is_concrete(frame.track_lateral_stiffness) and not bool(jnp.all(jnp.isinf(frame.track_lateral_stiffness))):
            raise ValueError("SuspendedModel: the track must be rigid (vehicle.frame.track_lateral_stiffness = "
                             "inf); a flexible track is modelled by jr.FirstOrderModel only.")
        if self.geometry is None and is_concrete(frame):
            CircularGeometry.from_vehicle(frame)  # raises for treads it cannot describe (a cone)

    @staticmethod
    def contact_data(vehicle):
        return vehicle.frame

    # -- the contract's layout ----------------------------------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        """Number of generalized coordinates ``5 + 2 n``."""
        return 5 + 2 * self.n_axles

    @property
    def state_names(self) -> tuple[str, ...]:
        n = self.n_axles
        names = _FRAME + tuple(f"u_{i}" for i in range(n)) + tuple(f"beta_{i}" for i in range(n))
        return names + tuple(f"{x}_dot" for x in names)

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        """Frame lateral, roll, yaw and every wheelset's ``u_i``, ``beta_i``, with their rates."""
        nq = self.n_coordinates
        pos = (0, 1, 2) + tuple(range(5, nq))
        return pos + tuple(nq + i for i in pos)

    def mass_matrix(self) -> Array:
        """The ``(5 + 2n)``-square mass matrix of ``Q`` (module docstring) [kg, kg m, kg m^2]: the frame's (44,5),
        (52,6), (52,8) with its wheelsets at ``u = beta = 0``, plus their relative terms."""
        frame = self.contact_vehicle
        n = self.n_axles
        m, Iz, a = frame.wheelset_mass, frame.wheelset_yaw_inertia, frame.axle_positions
        iu = jnp.arange(5, 5 + n)
        ib = jnp.arange(5 + n, 5 + 2 * n)
        M = jnp.zeros((self.n_coordinates, self.n_coordinates)).at[:5, :5].set(frame_mass_matrix(frame))
        M = M.at[0, iu].set(m).at[iu, 0].set(m).at[2, iu].set(m * a).at[iu, 2].set(m * a).at[iu, iu].set(m)
        return M.at[2, ib].set(Iz).at[ib, 2].set(Iz).at[ib, ib].set(Iz)

    def inverse_mass_matrix(self) -> Array:
        """``M^-1``, computed once per solve and passed to :meth:`vector_field` through ``args``."""
        return jnp.linalg.inv(self.mass_matrix())

    def solver_args(self, speed, acceleration=0.0) -> SolverArgs:
        """The :class:`SolverArgs` with the inverse mass matrix and Kalker's coefficients of the creep patch."""
        return SolverArgs(as_array(speed), as_array(acceleration), self.inverse_mass_matrix(),
                          wr.creep_coefficients(self.contact_vehicle, self.patch))

    # -- kinematics ---------------------------------------------------------------------------------------------
    def _split(self, t, state, args):
        args = as_solver_args(args)
        nq = self.n_coordinates
        return state[:nq], state[nq:2 * nq], args.distance_at(t), args.speed_at(t)

    def lateral_shifts(self, t, state, args) -> Array:
        Q, _, s, _ = self._split(t, state, args)
        a = self.vehicle.frame.axle_positions
        al = self.track(s + a)[0]
        return -(Q[0] + a * Q[2] + Q[5:5 + self.n_axles]) - al

    def _axles(self, Q, Qd, s, V) -> wr.AxleKinematics:
        """The :class:`~jaxrail.models.wheel_rail.AxleKinematics` of the wheelsets at ``v_i = v + a_i psi + u_i``."""
        a, n = self.vehicle.frame.axle_positions, self.n_axles
        return wr.axle_kinematics(self.contact_geometry, self.track, s, a, Q[0] + a * Q[2] + Q[5:5 + n],
                                  Qd[0] + a * Qd[2] + Qd[5:5 + n], V)

    def _primary_potential(self, Q):
        sv, n = self.vehicle, self.n_axles
        u, beta = Q[5:5 + n], Q[5 + n:]
        return jnp.sum(sv.primary_lateral_stiffness * u**2
                       + sv.primary_longitudinal_stiffness * sv.primary_half_spacing**2 * beta**2)

    def _frame_potential(self, q, w_i, phi_i, y):
        return frame_potential(self.contact_vehicle, q, w_i, phi_i, y, self.flange_stiffness, self.flange_clearance)

    def potential_energy(self, Q, s=0.0) -> Array:
        """Potential energy ``U`` [J]: the first-order model's (springs, gravity, contact, flange) plus the primary
        springs."""
        k = self._axles(Q, jnp.zeros_like(Q), as_array(s), jnp.zeros(()))
        return self._frame_potential(Q[:5], k.heave, k.roll, k.y) + self._primary_potential(Q)

    # -- forces -------------------------------------------------------------------------------------------------
    def forces(self, t, state, speed, coefficients=None):
        """Generalized forces ``(5 + 2n,)`` and the :class:`Diagnostics` at ``(t, state)``; ``speed`` a
        :class:`SolverArgs` or ``(V0, dV/dT)``; ``coefficients`` Kalker's coefficients of the creep patch (3,)
        when precomputed."""
        sv, frame, g = self.vehicle, self.contact_vehicle, GRAVITY
        Q, Qd, s, V = self._split(t, state, speed)
        a, n = frame.axle_positions, self.n_axles
        q, qd = Q[:5], Qd[:5]
        ud, betad = Qd[5:5 + n], Qd[5 + n:]
        Gi = g * frame.wheelset_mass
        pre = 2 * frame.wheel_loads - Gi
        ci, ki, bi = frame.spring_rate, frame.damper_rate, frame.suspension_half_track
        psi_i, psid_i = q[2] + Q[5 + n:], qd[2] + betad

        k = self._axles(Q, Qd, s, V)
        deflections = lambda q_, w_, p_: frame_deflections(frame, q_, w_, p_)  # noqa: E731
        e = deflections(q, k.heave, k.roll)
        fd = 0.5 * ki[:, None] * deflections(qd, k.heave_rate, k.roll_rate)

        # conservative and damper forces of the frame, chained through the contact constraint; the per-axle part
        # d(U)/dv_i acts on v, psi (arm a_i) and u_i
        dq, per_axle = constrained_gradient(self._frame_potential, deflections, q, k, fd)
        grad_frame = dq.at[0].add(jnp.sum(per_axle)).at[2].add(jnp.sum(a * per_axle))
        Up = jax.grad(self._primary_potential)(Q)  # the primary springs, and their dampers below
        grad_u = per_axle + Up[5:5 + n] + 2 * sv.primary_lateral_damping * ud
        grad_beta = Up[5 + n:] + 2 * sv.primary_longitudinal_damping * sv.primary_half_spacing**2 * betad

        F_spring = 0.5 * ci[:, None] * e + 0.5 * pre[:, None] + fd
        Mx_s = bi * (F_spring[:, 0] - F_spring[:, 1])
        load = Gi + jnp.sum(F_spring, axis=-1)
        c = wr.contact_forces(self.creep_forces(coefficients), k, load, Mx_s, lateral_rate=qd[0] + a * qd[2] + ud,
                              yaw=psi_i, yaw_rate=psid_i, speed=V, vehicle=frame)

        F_axle = c.FyT + c.FzT * k.dw_dv + c.MxT * k.dphi_dv
        Q_frame = -grad_frame + jnp.zeros(5).at[0].set(jnp.sum(F_axle)).at[2].set(jnp.sum(a * F_axle + c.Mz))
        Qgen = jnp.concatenate([Q_frame, -grad_u + F_axle, -grad_beta + c.Mz])
        diag = wr.rail_diagnostics(c, k.y, jnp.zeros(()), flange=flange_force(k.y, self.flange_stiffness,
                                                                             self.flange_clearance),
                                   normal_resultant=(load + c.FzT) * k.dw_dv + (Mx_s + c.MxT) * k.dphi_dv,
                                   yaw=psi_i, rolling_radius=frame.rolling_radius)
        return Qgen, diag

    # -- vector field -------------------------------------------------------------------------------------------
    def _accelerations(self, t, state, args):
        args = as_solver_args(args)
        Qgen, diag = self.forces(t, state, args, args.creep_coefficients)
        Minv = self.inverse_mass_matrix() if args.inverse_mass is None else args.inverse_mass
        return Minv @ Qgen, diag

    def vector_field(self, t, state, args):
        """``dy/dT`` for diffrax, ``args`` from :meth:`solver_args` (or ``(V0, dV/dT)`` [m/s, m/s^2])."""
        acc, _ = self._accelerations(t, state, args)
        # a finite track stiffness (possible only when traced): NaN, so that a sweep marks the point
        acc = jnp.where(jnp.all(jnp.isinf(self.vehicle.frame.track_lateral_stiffness)), acc, jnp.nan)
        return jnp.concatenate([state[self.n_coordinates:], acc])

    __call__ = vector_field

    def diagnostics(self, t, state, args) -> Diagnostics:
        """Wheel forces, Y/Q, creepages, traction (52,10) and body lateral acceleration at one state."""
        Qdd, diag = self._accelerations(t, state, args)
        frame = self.vehicle.frame
        acc = Qdd[0] + frame.cg_height * Qdd[1] + frame.body_cg_offset * Qdd[2]
        return eqx.tree_at(lambda x: x.lateral_acceleration, diag, acc)

    def energy(self, t, state, args) -> Array:
        """Mechanical energy ``Q'^T M Q'/2 + U`` [J] (conserved without dampers and creep)."""
        Q, Qd, s, _ = self._split(t, state, args)
        return 0.5 * Qd @ self.mass_matrix() @ Qd + self.potential_energy(Q, s)

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """State from an initial frame lateral offset [m] (report sign: to the right), frame yaw [rad] and lateral
        rate [m/s], with the wheelsets centred in their axle boxes. Raises ValueError for an impossible start
        (:func:`jaxrail.models.base.require_start`)."""
        y0, ps = as_array(y0_lateral), as_array(yaw)
        require_start(y0, ps, self.flange_clearance)
        nq = self.n_coordinates
        return jnp.zeros(2 * nq).at[0].set(y0).at[2].set(ps).at[nq].set(as_array(lateral_velocity))

    def is_possible_state(self, state) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, frame and wheelset yaw below 0.05 rad."""
        n = self.n_axles
        yaws = jnp.concatenate([state[2:3], state[2] + state[5 + n:5 + 2 * n]])
        return within_rails(self, state, yaws=yaws)
