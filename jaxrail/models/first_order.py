"""Level L4: the first-order nonlinear model of de Pater's report, sections 51-52, equations (52,8a/b).

A single rigid frame on ``n`` rigidly guided wheelsets, linear springs and viscous dampers between frame and axle
boxes, and the *nonlinear* wheel-rail contact: geometry from the profiles (331), normal forces from the wheelset
equilibrium, creep forces from any creep law (46). Physical units (SI), physical time ``T`` [s], speed ``V``
[m/s]; the state ``y = (q, dq/dT [, d])`` with the frame ``q = (v, phi, psi, w, chi)`` (lateral [m], roll, yaw
[rad], vertical [m], pitch [rad]; report frame, ``y`` to the right, ``z`` down) and, on a flexible track, the
track's lateral deflections ``d_i`` [m].

The frame obeys Lagrange's equations with the constant mass matrix of (52,8),
``M q'' = -dU/dq - (de/dq)^T (k/2) de/dT + Q_creep + Q_gyro + Q_flange``, with the wheelsets' roll and heave
following the contact constraint of their shifts. ``docs/first_order.md`` gives every term, the approximations
and the tests that hold them.

Example:
    >>> model = jr.FirstOrderModel(jr.examples.two_axle())
    >>> jr.linear_critical_speed(model, 5.0, 150.0)    # m/s
"""

from __future__ import annotations

import warnings

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array
from ..vehicle import GRAVITY
from . import wheel_rail as wr
from .base import Diagnostics, SolverArgs, as_solver_args, require_start, within_rails
from .frame import constrained_gradient, flange_force, frame_deflections, frame_mass_matrix
from .wheel_rail_model import AbstractRigidFrameModel

__all__ = ["FirstOrderModel"]


_STATE = ("v", "phi", "psi", "w", "chi")


class FirstOrderModel(AbstractRigidFrameModel):
    """The first-order nonlinear vehicle model (52,8a/b) as a diffrax vector field (``docs/first_order.md``).

    Args:
        vehicle: the :class:`jaxrail.Vehicle` (SI); every field is an array leaf (sweepable).
        creep: a creep law (:class:`jaxrail.contact.AbstractCreepLaw`); default (``None``)
            ``Chartet(mu=vehicle.friction)`` as the report (46,19), built from the vehicle at evaluation.
        geometry: an :class:`jaxrail.geometry.AbstractWheelsetGeometry`; default (``None``) the closed-form
            circular profiles of the vehicle's ``gamma0, rho0, rho0*, b, r`` (:class:`CircularGeometry`), built
            from the vehicle at evaluation. A given geometry's rolling radius, contact arm and angle at the centre
            replace the vehicle's nominal ones everywhere (:attr:`contact_vehicle`).
        track: a track input (:mod:`jaxrail.track`), default the perfect track; evaluated at ``s = s(T) + a_i``.
        flange_stiffness: deadband flange spring ``k_f`` [N/m] (default 2e7; 0 switches it off).
        flange_clearance: its clearance ``sigma_f`` [m]: sets the vehicle's ``half_clearance`` (default ``None``:
            the vehicle's).
        creep_scale: factor on all creep forces (1; 0 removes creep, e.g. for the energy test).
        gyroscopic: include the wheelset gyroscopic terms (default ``False``, as the report's first order).
        spin_creep: pass the geometric spin ``-+ sin(gamma)/r`` (46,14) to the creep law (default ``False``: the
            report's Chartet law (46,19) and linear model have no spin). *Experimental*: not validated against a
            reference; it lowers the critical speed of the example markedly (Kalker's ``C23`` term).
        patch: ``"circular"`` (default: circular Hertz contact with the central curvature sum, as
            :func:`jaxrail.dimensionless`, so the linearization matches (54,23b)) or ``"hertz"`` (the Hertz ellipse
            at the central curvatures, both axes scaled as ``N^{1/3}``).
        flexible_track: whether the state carries the track's lateral deflections ``d_i`` (a static option that
            fixes the state size). Default ``None``: ``True`` when the vehicle's ``track_lateral_stiffness`` is
            finite. Pass it explicitly when the vehicle is traced (inside ``vmap``/``jit``) or when you will sweep
            ``track_lateral_stiffness`` (``inf`` is then a rigid track: ``d_i = 0``).

    Raises ValueError for a non-positive flange stiffness/clearance, a creep law that is not one, or a rigid-track
    model (``flexible_track=False``) on a vehicle with a finite ``track_lateral_stiffness``.

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle(), creep=jr.contact.Chartet(mu=0.3))
        >>> J = jr.linearize(model, speed=30.0)
    """

    # -- the contract's layout ----------------------------------------------------------------------------------
    @property
    def state_names(self) -> tuple[str, ...]:
        d = tuple(f"d_{i}" for i in range(self.n_axles)) if self.flexible_track else ()
        return _STATE + tuple(f"{x}_dot" for x in _STATE) + d

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        return (0, 1, 2, 5, 6, 7) + tuple(range(10, self.n_state))

    def mass_matrix(self) -> Array:
        """The 5x5 mass matrix of ``q = (v, phi, psi, w, chi)`` (44,5), (52,6), (52,8) [kg, kg m, kg m^2]."""
        return frame_mass_matrix(self.contact_vehicle)

    # -- kinematics ---------------------------------------------------------------------------------------------
    def _axles(self, q, d, s, qd=None, ddot=None, V=None) -> wr.AxleKinematics:
        """The :class:`~jaxrail.models.wheel_rail.AxleKinematics` of the wheelsets (rates zero when ``qd`` is
        None)."""
        a = self.vehicle.axle_positions
        lateral = q[0] + a * q[2] - d
        geometry = self.contact_geometry
        if qd is None:
            return wr.axle_kinematics(geometry, self.track, s, a, lateral, jnp.zeros_like(lateral), jnp.zeros(()))
        return wr.axle_kinematics(geometry, self.track, s, a, lateral, qd[0] + a * qd[2] - ddot, V)

    def _split(self, t, state, args):
        args = as_solver_args(args)
        q, qd = state[:5], state[5:10]
        d = state[10:] if self.flexible_track else jnp.zeros(self.n_axles)
        return q, qd, d, args.distance_at(t), args.speed_at(t)

    def potential_energy(self, q, d, s) -> Array:
        """Potential energy ``U`` [J] (springs with preload, gravity, flange spring, track spring)."""
        k = self._axles(q, d, s)
        return self.frame_potential(q, k.heave, k.roll, k.y, d)

    def lateral_shifts(self, t, state, args) -> Array:
        q, _, d, s, _ = self._split(t, state, args)
        al = self.track(s + self.vehicle.axle_positions)[0]
        return -(q[0] + self.vehicle.axle_positions * q[2] - d) - al

    # -- forces -------------------------------------------------------------------------------------------------
    def forces(self, t, state, speed, coefficients=None):
        """Everything the vector field needs at ``(t, state)``; ``speed`` a :class:`SolverArgs` or ``(V0, dV/dT)``
        [m/s, m/s^2]; ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed.

        Returns ``(generalized_force (5,), ddot_d (n,) or None, Diagnostics)``.
        """
        q, qd, d, s, V = self._split(t, state, speed)
        creep = self.creep_forces(coefficients)
        ddot = self._track_rate(creep, q, qd, d, s, V) if self.flexible_track else jnp.zeros(self.n_axles)
        Qgen, diag = self._generalized(creep, q, qd, d, ddot, s, V)
        return Qgen, (ddot if self.flexible_track else None), diag

    def _track_rate(self, creep, q, qd, d, s, V):
        """``dd_i/dT`` such that ``c_r d_i = H_i`` (massless track spring), three Newton steps; 0 where rigid."""
        cr = self.vehicle.track_lateral_stiffness
        rigid = jnp.isinf(cr)
        cr = jnp.where(rigid, 1.0, cr)

        def resid(dd):
            _, diag = self._generalized(creep, q, qd, d, dd, s, V)
            return diag.H - cr * d

        def newton(_, dd):
            r, dr = jax.jvp(resid, (dd,), (jnp.ones_like(dd),))  # H_i depends on dd_i only: dr is the diagonal
            dr = jnp.where(dr < -1.0, dr, -1.0)  # H decreases with dd (creep damping); keep the step finite
            return dd - r / dr

        return jnp.where(rigid, 0.0, jax.lax.fori_loop(0, 3, newton, jnp.zeros_like(d)))

    def _generalized(self, creep, q, qd, d, ddot, s, V):
        veh, g = self.contact_vehicle, GRAVITY
        a, n = veh.axle_positions, self.n_axles
        r0 = veh.rolling_radius
        Gi = g * veh.wheelset_mass
        pre = 2 * veh.wheel_loads - Gi
        ci, ki, bi = veh.spring_rate, veh.damper_rate, veh.suspension_half_track
        psi, psid = q[2], qd[2]

        k = self._axles(q, d, s, qd, ddot, V)
        deflections = lambda q_, w_, p_: frame_deflections(veh, q_, w_, p_)  # noqa: E731
        e = deflections(q, k.heave, k.roll)
        fd = 0.5 * ki[:, None] * deflections(qd, k.heave_rate, k.roll_rate)  # damper forces (n, 2)

        # conservative part -dU/dq and the dampers' Rayleigh force, chained through the constraint
        potential = lambda q_, w_, p_, y_: self.frame_potential(q_, w_, p_, y_, d)  # noqa: E731
        dq, per_axle = constrained_gradient(potential, deflections, q, k, fd)
        U_grad = dq.at[0].add(jnp.sum(per_axle)).at[2].add(jnp.sum(a * per_axle))

        # suspension forces on the axle (downward positive) and roll moment (right side down positive)
        F_spring = 0.5 * ci[:, None] * e + 0.5 * pre[:, None] + fd  # (n, 2): right, left
        Mx_s = bi * (F_spring[:, 0] - F_spring[:, 1])
        spin_rate = veh.wheelset_spin_inertia * V / r0
        Mx_gyro = -spin_rate * psid if self.gyroscopic else jnp.zeros(n)

        load = Gi + jnp.sum(F_spring, axis=-1)
        c = wr.contact_forces(creep, k, load, Mx_s + Mx_gyro, lateral_rate=qd[0] + a * psid, yaw=jnp.full(n, psi),
                              yaw_rate=jnp.full(n, psid), rail_rate=ddot, speed=V, vehicle=veh,
                              spin_creep=self.spin_creep)

        # creep generalized forces (virtual work, wheelset quasi-static in roll and heave)
        FzT, MxT = c.FzT, c.MxT
        F_axle = c.FyT + FzT * k.dw_dv + (MxT + Mx_gyro) * k.dphi_dv
        Q_creep = jnp.zeros(5).at[0].set(jnp.sum(F_axle)).at[2].set(jnp.sum(a * F_axle + c.Mz))
        if self.gyroscopic:  # Mx_gyro's share through dphi_dv is in F_axle; the frame's yaw moment:
            Q_creep = Q_creep.at[2].add(jnp.sum(spin_rate * k.roll_rate))
        diag = wr.rail_diagnostics(c, k.y, jnp.zeros(()), flange=flange_force(k.y, self.flange_stiffness,
                                                                             self.flange_clearance),
                                   normal_resultant=(load + FzT) * k.dw_dv + (Mx_s + MxT + Mx_gyro) * k.dphi_dv,
                                   yaw=jnp.full(n, psi), rolling_radius=r0)
        return -U_grad + Q_creep, diag

    # -- vector field -------------------------------------------------------------------------------------------
    def inverse_mass_matrix(self) -> Array:
        """``M^-1`` (5x5), computed once per solve and passed to :meth:`vector_field` through ``args``."""
        return jnp.linalg.inv(self.mass_matrix())

    def solver_args(self, speed, acceleration=0.0) -> SolverArgs:
        """The :class:`SolverArgs` with the inverse mass matrix and Kalker's coefficients of the creep patch, once
        per solve, not per evaluation (they depend on the vehicle only)."""
        return SolverArgs(as_array(speed), as_array(acceleration), self.inverse_mass_matrix(),
                          wr.creep_coefficients(self.contact_vehicle, self.patch))

    def _accelerations(self, t, state, args):
        args = as_solver_args(args)
        Qgen, ddot, diag = self.forces(t, state, args, args.creep_coefficients)
        Minv = self.inverse_mass_matrix() if args.inverse_mass is None else args.inverse_mass
        return Minv @ Qgen, ddot, diag

    def vector_field(self, t, state, args):
        """``dy/dT`` for diffrax, ``args`` from :meth:`solver_args` (or ``(V0, dV/dT)`` [m/s, m/s^2]);
        ``V = V0 + T dV/dT``."""
        qdd, ddot, _ = self._accelerations(t, state, args)
        out = [state[5:10], qdd]
        if self.flexible_track:
            out.append(ddot)
        else:  # a finite c_r on a rigid-track model: NaN (a sweep marks the point) rather than a silent rigid track
            out[1] = jnp.where(jnp.all(jnp.isinf(self.vehicle.track_lateral_stiffness)), out[1], jnp.nan)
        return jnp.concatenate(out)

    __call__ = vector_field

    def diagnostics(self, t, state, args) -> Diagnostics:
        """Wheel forces, Y/Q, creepages, traction (52,10) and body lateral acceleration at one state."""
        qdd, _, diag = self._accelerations(t, state, args)
        acc = qdd[0] + self.vehicle.cg_height * qdd[1] + self.vehicle.body_cg_offset * qdd[2]
        return eqx.tree_at(lambda x: x.lateral_acceleration, diag, acc)

    def energy(self, t, y=None, args=(0.0, 0.0)) -> Array:
        """Mechanical energy ``E = qd^T M qd / 2 + U`` [J] (conserved without dampers and creep) at ``(t, y)`` with
        ``args`` from :meth:`solver_args`. The older form ``energy(state, t=0.0, speed=(0.0, 0.0))`` (a state first)
        still works, with a ``DeprecationWarning``."""
        if jnp.ndim(t) == 1:  # energy(state, t, speed)
            warnings.warn("FirstOrderModel.energy(state, t, speed) is deprecated: call energy(t, y, args).",
                          DeprecationWarning, stacklevel=2)
            t, y = (0.0 if y is None else y), t
        q, qd, d, s, _ = self._split(t, y, args)
        return 0.5 * qd @ self.mass_matrix() @ qd + self.potential_energy(q, d, s)

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """State vector from an initial lateral offset [m] (report sign: to the right), yaw [rad], lateral rate.

        Raises ValueError (concrete inputs) for an impossible initial state: an offset beyond the flange clearance
        plus 10 mm or a yaw above 0.05 rad (the wheelsets would be off the rails).
        """
        y0, ps = as_array(y0_lateral), as_array(yaw)
        require_start(y0, ps, self.flange_clearance)
        x = jnp.zeros(self.n_state)
        return x.at[0].set(y0).at[2].set(ps).at[5].set(as_array(lateral_velocity))

    def is_possible_state(self, state) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, and frame yaw below 0.05 rad."""
        return within_rails(self, state, yaws=state[2])
