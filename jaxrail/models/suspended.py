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
modelled by the equations of :mod:`jaxrail.models.bogie` (``docs/suspensions.md``); :class:`SuspendedModel`
chooses them by the vehicle's type, so every analysis takes either vehicle through the same model class.

Validity (one frame): one rigid frame (no bogies, secondary suspension or yaw dampers), a rigid track
(``track_lateral_stiffness = inf``), no gyroscopic or spin terms; the approximations of the first-order model
(wheelset roll and heave inertia neglected, nominal arm ``b`` of the spin creepage ``b psi_i'/V``). The primary
springs act at the wheelset centre in the plane of the axle centres.
"""

from __future__ import annotations

from typing import Literal

import equinox as eqx
import jax
import jax.numpy as jnp

from ..contact import AbstractCreepLaw
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, is_concrete, require
from ..geometry.wheelset import AbstractWheelsetGeometry, CircularGeometry
from ..contact import Chartet
from ..vehicle import GRAVITY, SuspendedVehicle
from ..vehicle.bogie import BogieVehicle
from . import bogie as _bogie
from . import wheel_rail as wr
from .base import AbstractVehicleModel, Diagnostics
from .first_order import FirstOrderModel, frame_deflections, frame_potential

__all__ = ["SuspendedModel"]

_FRAME = ("v", "phi", "psi", "w", "chi")


class SuspendedModel(AbstractVehicleModel):
    """The nonlinear model of a frame on elastically guided wheelsets (see the module docstring), on the contract.

    Two topologies, chosen by the vehicle's type (a static choice, so one model class serves both):

    - a :class:`jaxrail.SuspendedVehicle`: one rigid frame on elastically guided wheelsets (the module docstring);
    - a :class:`jaxrail.BogieVehicle`: a body on bogie frames on elastically guided wheelsets, with secondary
      suspension and yaw dampers (the equations of :mod:`jaxrail.models.bogie` and ``docs/suspensions.md``).

    Args:
        vehicle: a :class:`jaxrail.SuspendedVehicle` or :class:`jaxrail.BogieVehicle` (SI); every field is an
            array leaf (sweepable, e.g. ``jr.set_param(model, "vehicle.yaw_damper_rate", 3e5)``).
        creep: a creep law; default (``None``) ``Chartet(mu=vehicle.frame.friction)``, as :class:`FirstOrderModel`.
        geometry: an :class:`jaxrail.geometry.AbstractWheelsetGeometry`; default the circular profiles of
            ``vehicle.frame``.
        track: a track input (:mod:`jaxrail.track`), default the perfect track.
        flange_stiffness: deadband flange spring ``k_f`` [N/m] (default 2e7; 0 switches it off).
        flange_clearance: its clearance [m] (default ``None``: ``vehicle.frame.half_clearance``).
        creep_scale: factor on all creep forces (1; 0 removes creep, e.g. for the energy check).
        patch: ``"circular"`` (default) or ``"hertz"``: the creep patch of :class:`FirstOrderModel`.

    Raises ValueError for a vehicle that is neither description, a flexible track (a finite
    ``track_lateral_stiffness``: not modelled here), and the invalid options :class:`FirstOrderModel` refuses.

    Example:
        >>> model = jr.SuspendedModel(jr.examples.two_axle_elastic())
        >>> jr.linear_critical_speed(model, 5.0, 150.0)    # m/s
        >>> coach = jr.SuspendedModel(jr.examples.bogie_coach())
    """

    vehicle: SuspendedVehicle | BogieVehicle
    creep: AbstractCreepLaw | None
    geometry: AbstractWheelsetGeometry | None
    track: eqx.Module
    flange_stiffness: Array
    clearance: Array | None
    creep_scale: Array
    patch: str = eqx.field(static=True)

    def __init__(self, vehicle: SuspendedVehicle, creep: AbstractCreepLaw | None = None, *,
                 geometry: AbstractWheelsetGeometry | None = None, track=None,
                 flange_stiffness: ArrayLike = 2.0e7, flange_clearance: ArrayLike | None = None,
                 creep_scale: ArrayLike = 1.0, patch: Literal["circular", "hertz"] = "circular"):
        if isinstance(vehicle, BogieVehicle):
            _check_options(vehicle, creep, geometry, track, flange_stiffness, flange_clearance, creep_scale, patch)
            if track is None:
                from ..track import PerfectTrack

                track = PerfectTrack()
        else:
            if not isinstance(vehicle, SuspendedVehicle):
                raise ValueError("SuspendedModel: vehicle must be a jaxrail.SuspendedVehicle or jaxrail.BogieVehicle "
                                 "(for a Vehicle with rigidly guided axles use jr.FirstOrderModel), got "
                                 f"{type(vehicle).__name__}.")
            cr = vehicle.frame.track_lateral_stiffness
            if is_concrete(cr) and not bool(jnp.all(jnp.isinf(cr))):
                raise ValueError("SuspendedModel: the track must be rigid (vehicle.frame.track_lateral_stiffness = "
                                 "inf); a flexible track is modelled by jr.FirstOrderModel only.")
            if track is None:
                from ..track import PerfectTrack

                track = PerfectTrack()
            if geometry is None and is_concrete(vehicle.frame):
                CircularGeometry.from_vehicle(vehicle.frame)  # raises for treads it cannot describe (a cone)
            # the options are validated by the first-order model that carries the frame's formulas
            FirstOrderModel(vehicle.frame, creep, geometry=geometry, track=track, flange_stiffness=flange_stiffness,
                            flange_clearance=flange_clearance, creep_scale=creep_scale, patch=patch,
                            flexible_track=False)
        self.vehicle = vehicle
        self.creep = creep
        self.geometry = geometry
        self.track = track
        self.flange_stiffness = as_array(flange_stiffness)
        self.clearance = None if flange_clearance is None else as_array(flange_clearance)
        self.creep_scale = as_array(creep_scale)
        self.patch = patch

    # -- derived from the vehicle at evaluation -----------------------------------------------------------------
    @property
    def is_bogie(self) -> bool:
        """Whether the vehicle is a :class:`jaxrail.BogieVehicle` (static: the topology of the equations)."""
        return isinstance(self.vehicle, BogieVehicle)

    @property
    def contact_vehicle(self):
        """The description that carries the contact data: ``vehicle.frame``, or the bogie vehicle itself."""
        return self.vehicle if self.is_bogie else self.vehicle.frame

    @property
    def creep_law(self) -> AbstractCreepLaw:
        """``creep``, or Chartet's law (46,19) with the vehicle's friction."""
        return Chartet(mu=self.contact_vehicle.friction) if self.creep is None else self.creep

    @property
    def contact_geometry(self) -> AbstractWheelsetGeometry:
        """``geometry``, or the circular profiles of the vehicle's contact data."""
        return CircularGeometry.from_vehicle(self.contact_vehicle) if self.geometry is None else self.geometry

    @property
    def rigid_model(self) -> FirstOrderModel:
        """The :class:`FirstOrderModel` of ``vehicle.frame`` with the same options: the rigidly guided limit (a
        :class:`jaxrail.SuspendedVehicle` only)."""
        if self.is_bogie:
            raise ValueError("SuspendedModel.rigid_model: a bogie vehicle has no single rigid frame.")
        return FirstOrderModel(self.vehicle.frame, self.creep, geometry=self.geometry, track=self.track,
                               flange_stiffness=self.flange_stiffness, flange_clearance=self.clearance,
                               creep_scale=self.creep_scale, patch=self.patch, flexible_track=False)

    @property
    def flange_clearance(self) -> Array:
        return self.contact_vehicle.half_clearance if self.clearance is None else self.clearance

    # -- the contract's layout ----------------------------------------------------------------------------------
    @property
    def n_axles(self) -> int:
        return self.vehicle.n_axles

    @property
    def n_wheelsets(self) -> int:
        return self.vehicle.n_axles

    @property
    def n_coordinates(self) -> int:
        """Number of generalized coordinates ``5 + 2 n`` (bogie vehicle: ``3 + 2 n_bogies + 2 n``)."""
        return _bogie.n_coordinates(self.vehicle) if self.is_bogie else 5 + 2 * self.n_axles

    @property
    def state_names(self) -> tuple[str, ...]:
        if self.is_bogie:
            return _bogie.state_names(self.vehicle)
        n = self.n_axles
        names = _FRAME + tuple(f"u_{i}" for i in range(n)) + tuple(f"beta_{i}" for i in range(n))
        return names + tuple(f"{x}_dot" for x in names)

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        """Frame lateral, roll, yaw and every wheelset's ``u_i``, ``beta_i``, with their rates (bogie vehicle: the
        whole state, which is lateral)."""
        if self.is_bogie:
            return tuple(range(self.n_state))
        nq = self.n_coordinates
        pos = (0, 1, 2) + tuple(range(5, nq))
        return pos + tuple(nq + i for i in pos)

    @property
    def max_step(self) -> float:
        from ..track import PerfectTrack

        return float("inf") if isinstance(self.track, PerfectTrack) else 0.01

    def mass_matrix(self) -> Array:
        """The ``(5 + 2n)``-square mass matrix of ``Q`` (module docstring) [kg, kg m, kg m^2]; diagonal for a bogie
        vehicle."""
        if self.is_bogie:
            return jnp.diag(_bogie.mass_diagonal(self.vehicle))
        frame = self.vehicle.frame
        n = self.n_axles
        m, Iz, a = frame.wheelset_mass, frame.wheelset_yaw_inertia, frame.axle_positions
        iu = jnp.arange(5, 5 + n)
        ib = jnp.arange(5 + n, 5 + 2 * n)
        M = jnp.zeros((self.n_coordinates, self.n_coordinates)).at[:5, :5].set(self.rigid_model.mass_matrix())
        M = M.at[0, iu].set(m).at[iu, 0].set(m).at[2, iu].set(m * a).at[iu, 2].set(m * a).at[iu, iu].set(m)
        return M.at[2, ib].set(Iz).at[ib, 2].set(Iz).at[ib, ib].set(Iz)

    def inverse_mass_matrix(self) -> Array:
        """``M^-1``, computed once per solve and passed to :meth:`vector_field` through ``args``."""
        return jnp.linalg.inv(self.mass_matrix())

    def solver_args(self, speed, acceleration=0.0):
        """``(V0, dV/dT, M^-1)`` (bogie vehicle: ``(V0, dV/dT)``, its mass matrix is diagonal)."""
        if self.is_bogie:
            return as_array(speed), as_array(acceleration)
        return as_array(speed), as_array(acceleration), self.inverse_mass_matrix()

    # -- kinematics ---------------------------------------------------------------------------------------------
    def _split(self, t, state, args):
        V0, acc = args[0], args[1]
        nq = self.n_coordinates
        return state[:nq], state[nq:2 * nq], V0 * t + 0.5 * acc * t**2, V0 + acc * t

    def lateral_shifts(self, t, state, args) -> Array:
        if self.is_bogie:
            return _bogie.lateral_shifts(self, t, state, args)
        Q, _, s, _ = self._split(t, state, args)
        a = self.vehicle.frame.axle_positions
        al = self.track(s + a)[0]
        return -(Q[0] + a * Q[2] + Q[5:5 + self.n_axles]) - al

    def _axles(self, geometry, Q, Qd, s, V):
        """Per wheelset: shift ``y_i``, geometry and its height and roll slopes, ``w_i``, ``phi_i`` and their rates
        (:func:`jaxrail.models.wheel_rail.axle_kinematics`)."""
        a, n = self.vehicle.frame.axle_positions, self.n_axles
        return wr.axle_kinematics(geometry, self.track, s, a, Q[0] + a * Q[2] + Q[5:5 + n],
                                  Qd[0] + a * Qd[2] + Qd[5:5 + n], V)

    def _primary_potential(self, Q):
        sv, n = self.vehicle, self.n_axles
        u, beta = Q[5:5 + n], Q[5 + n:]
        return jnp.sum(sv.primary_lateral_stiffness * u**2
                       + sv.primary_longitudinal_stiffness * sv.primary_half_spacing**2 * beta**2)

    def potential_energy(self, Q, s=0.0) -> Array:
        """Potential energy ``U`` [J]: the first-order model's (springs, gravity, contact, flange) plus the primary
        springs."""
        y, _, _, w_i, phi_i, *_ = self._axles(self.contact_geometry, Q, jnp.zeros_like(Q), as_array(s),
                                              jnp.zeros(()))
        return self._frame_potential(Q[:5], w_i, phi_i, y) + self._primary_potential(Q)

    def _frame_potential(self, q, w_i, phi_i, y):
        return frame_potential(self.vehicle.frame, q, w_i, phi_i, y, self.flange_stiffness, self.flange_clearance)

    # -- forces -------------------------------------------------------------------------------------------------
    def forces(self, t, state, speed):
        """Generalized forces ``(5 + 2n,)`` and the :class:`Diagnostics` at ``(t, state)``; ``speed = (V0, dV/dT)``.

        Bogie vehicle: ``(M^-1 Q_gen, dF/dT, Diagnostics)`` of :func:`jaxrail.models.bogie.forces`."""
        if self.is_bogie:
            return _bogie.forces(self, t, state, speed)
        sv, frame, g = self.vehicle, self.vehicle.frame, GRAVITY
        law, geometry = self.creep_law, self.contact_geometry
        Q, Qd, s, V = self._split(t, state, speed)
        a, n = frame.axle_positions, self.n_axles
        q, qd = Q[:5], Qd[:5]
        ud, betad = Qd[5:5 + n], Qd[5 + n:]
        r0 = frame.rolling_radius
        Gi = g * frame.wheelset_mass
        pre = 2 * frame.wheel_loads - Gi
        ci, ki, bi = frame.spring_rate, frame.damper_rate, frame.suspension_half_track
        psi_i, psid_i = q[2] + Q[5 + n:], qd[2] + betad

        y, geo, dgeo, w_i, phi_i, yd, wd_i, phid_i = self._axles(geometry, Q, Qd, s, V)
        e = frame_deflections(frame, q, w_i, phi_i)
        ed = frame_deflections(frame, qd, wd_i, phid_i)
        dw_dv, dphi_dv = dgeo[:, 0], -dgeo[:, 1]
        fd = 0.5 * ki[:, None] * ed

        # conservative and damper forces of the first-order model, chained through the contact constraint; the
        # per-axle part d(U)/dv_i acts on v, psi (arm a_i) and u_i
        zero_d = jnp.zeros(n)
        Uq, Uw, Uphi, Uy = jax.grad(self._frame_potential, argnums=(0, 1, 2, 3))(q, w_i, phi_i, y)
        Rq, Rw, Rphi = jax.vjp(lambda q_, w_, p_: frame_deflections(frame, q_, w_, p_), q, w_i, phi_i)[1](fd)
        per_axle = (Uw + Rw) * dw_dv + (Uphi + Rphi) * dphi_dv - Uy
        grad_frame = (Uq + Rq).at[0].add(jnp.sum(per_axle)).at[2].add(jnp.sum(a * per_axle))
        Up = jax.grad(self._primary_potential)(Q)  # the primary springs, and their dampers below
        grad_u = per_axle + Up[5:5 + n] + 2 * sv.primary_lateral_damping * ud
        grad_beta = Up[5 + n:] + 2 * sv.primary_longitudinal_damping * sv.primary_half_spacing**2 * betad

        F_spring = 0.5 * ci[:, None] * e + 0.5 * pre[:, None] + fd
        Fz_s = jnp.sum(F_spring, axis=-1)
        Mx_s = bi * (F_spring[:, 0] - F_spring[:, 1])

        load = Gi + Fz_s
        c = wr.contact_forces(law, wr.creep_patch(frame, self.patch), self.creep_scale, geo, load, Mx_s,
                              qd[0] + a * qd[2] + ud, psid_i, psi_i, zero_d, phid_i, wd_i, frame.contact_half_distance,
                              r0, V)
        gam, rad, N, Tx, Ty, FzT, MxT = c["gam"], c["rad"], c["N"], c["Tx"], c["Ty"], c["FzT"], c["MxT"]
        nu_x, nu_y, FyT, Mz = c["nu_x"], c["nu_y"], c["FyT"], c["Mz"]

        F_axle = FyT + FzT * dw_dv + MxT * dphi_dv
        Q_frame = -grad_frame + jnp.zeros(5).at[0].set(jnp.sum(F_axle)).at[2].set(jnp.sum(a * F_axle + Mz))
        Qgen = jnp.concatenate([Q_frame, -grad_u + F_axle, -grad_beta + Mz])

        Y, Qv = wr.rail_forces(N, Ty, gam)
        Ff = self.flange_stiffness * jnp.where(jnp.abs(y) > self.flange_clearance, jnp.abs(y) - self.flange_clearance,
                                               0.0)
        Y = Y + jnp.stack([jnp.where(y < 0, Ff, 0.0), jnp.where(y > 0, -Ff, 0.0)], axis=-1)
        YQ = jnp.maximum(Y[:, 0] / Qv[:, 0], -Y[:, 1] / Qv[:, 1])
        FyN = (load + FzT) * dw_dv + (Mx_s + MxT) * dphi_dv
        H = -(FyN + FyT) + jnp.where(y < 0, Ff, -Ff)
        L = wr.traction(Tx, Y, Qv, rad, gam, psi_i, r0)
        diag = Diagnostics(y=y, YQ=YQ, lateral_acceleration=jnp.zeros(()), traction=L, N=N, Tx=Tx, Ty=Ty, Y=Y,
                           Q=Qv, H=H, creepage_x=nu_x, creepage_y=nu_y, flange=Ff)
        return Qgen, diag

    # -- vector field -------------------------------------------------------------------------------------------
    def vector_field(self, t, state, args):
        """``dy/dT`` for diffrax: ``args = (V0, dV/dT)`` or ``(V0, dV/dT, M^-1)`` [m/s, m/s^2]."""
        if self.is_bogie:
            return _bogie.vector_field(self, t, state, args)
        Qgen, _ = self.forces(t, state, args[:2])
        Minv = args[2] if len(args) > 2 else self.inverse_mass_matrix()
        acc = Minv @ Qgen
        # a finite track stiffness (possible only when traced): NaN, so that a sweep marks the point
        acc = jnp.where(jnp.all(jnp.isinf(self.vehicle.frame.track_lateral_stiffness)), acc, jnp.nan)
        return jnp.concatenate([state[self.n_coordinates:], acc])

    __call__ = vector_field

    def diagnostics(self, t, state, args) -> Diagnostics:
        """Wheel forces, Y/Q, creepages, traction (52,10) and body lateral acceleration at one state."""
        if self.is_bogie:
            return _bogie.forces(self, t, state, args[:2])[2]
        Qgen, diag = self.forces(t, state, args[:2])
        Minv = args[2] if len(args) > 2 else self.inverse_mass_matrix()
        Qdd = Minv @ Qgen
        frame = self.vehicle.frame
        acc = Qdd[0] + frame.cg_height * Qdd[1] + frame.body_cg_offset * Qdd[2]
        return eqx.tree_at(lambda x: x.lateral_acceleration, diag, acc)

    def energy(self, t, state, args) -> Array:
        """Mechanical energy ``Q'^T M Q'/2 + U`` [J] (conserved without dampers and creep)."""
        if self.is_bogie:
            return _bogie.energy(self, t, state, args)
        Q, Qd, s, _ = self._split(t, state, args)
        return 0.5 * Qd @ self.mass_matrix() @ Qd + self.potential_energy(Q, s)

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """State from an initial frame lateral offset [m] (report sign: to the right), frame yaw [rad] and lateral
        rate [m/s], with the wheelsets centred in their axle boxes. Raises ValueError as
        :meth:`FirstOrderModel.initial_state` for an impossible start. Bogie vehicle: the whole vehicle displaced
        as one rigid body (:func:`jaxrail.models.bogie.initial_state`)."""
        if self.is_bogie:
            return _bogie.initial_state(self, y0_lateral, yaw, lateral_velocity)
        x5 = self.rigid_model.initial_state(y0_lateral, yaw, lateral_velocity)
        nq = self.n_coordinates
        return jnp.zeros(2 * nq).at[:3].set(x5[:3]).at[nq].set(x5[5])

    def is_possible_state(self, state) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, frame and wheelset yaw below 0.05 rad."""
        if self.is_bogie:
            return _bogie.is_possible_state(self, state)
        n = self.n_axles
        yaw = state[2] + state[5 + n:5 + 2 * n]
        return super().is_possible_state(state) & (jnp.abs(state[2]) < 0.05) & jnp.all(jnp.abs(yaw) < 0.05)

    def check(self) -> None:
        """Raise ``ValueError`` for physically impossible parameters (every element of a batched model)."""
        if self.is_bogie:
            return _bogie.check(self)
        self.rigid_model.check()
        sv = self.vehicle
        for name in ("primary_longitudinal_stiffness", "primary_lateral_stiffness", "primary_longitudinal_damping",
                     "primary_lateral_damping"):
            require(getattr(sv, name) >= 0, f"{name} must be >= 0 everywhere (SI units)", got=getattr(sv, name))
        require(sv.primary_half_spacing > 0, "primary_half_spacing must be > 0 [m]", got=sv.primary_half_spacing)


def _check_options(vehicle, creep, geometry, track, flange_stiffness, flange_clearance, creep_scale, patch):
    """The options of a bogie-vehicle model (the rules of :class:`FirstOrderModel`)."""
    if creep is not None and not isinstance(creep, AbstractCreepLaw):
        raise ValueError("SuspendedModel: creep must be a creep law (jaxrail.contact.AbstractCreepLaw), got "
                         f"{type(creep).__name__}.")
    if patch not in ("circular", "hertz"):
        raise ValueError(f"SuspendedModel: patch must be 'circular' or 'hertz', got {patch!r}.")
    if geometry is not None and not isinstance(geometry, AbstractWheelsetGeometry):
        raise ValueError("SuspendedModel: geometry must be a CircularGeometry or TabulatedGeometry.")
    if track is not None and not callable(track):
        raise ValueError("SuspendedModel: track must be a track input, track(s) -> (alignment, level, cross_level).")
    require(as_array(flange_stiffness) >= 0, "SuspendedModel: flange_stiffness must be >= 0 [N/m]",
            got=flange_stiffness)
    if flange_clearance is not None:
        require(as_array(flange_clearance) > 0, "SuspendedModel: flange_clearance must be > 0 [m]",
                got=flange_clearance)
    require(as_array(creep_scale) >= 0, "SuspendedModel: creep_scale must be >= 0", got=creep_scale)
    if geometry is None:
        require(jnp.isfinite(vehicle.rho0_wheel), "SuspendedModel: the default circular geometry needs a finite "
                "rho0_wheel (a hollow tread); for a cone pass geometry=jr.TabulatedGeometry.from_profiles(...)",
                got=vehicle.rho0_wheel)
