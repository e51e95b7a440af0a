"""Level L5: the second-order model of de Pater's report, chapters 3-4, equations (45,1a-d), formed by JAX.

One rigid frame on ``n`` rigidly guided wheelsets (the :class:`jaxrail.Vehicle` of :class:`FirstOrderModel`), with
the forward motion ``s`` and the wheelset spins as coordinates. Nothing of (44,7) or (45,1) is transcribed term
by term: the Lagrangian ``L = T - U`` is a pure function of the coordinates and their rates, the
non-conservative forces enter through their power (virtual work), and Lagrange's equations
``d/dT dL/dq' - dL/dq = Q`` are formed by automatic differentiation::

    M(q) q'' = dL/dq - (d/dq dL/dq') q' + Q(q, q', T),    M = d2T/dq'2

in Kane's form (:mod:`jaxrail.models.second_order_kinematics`): ``T = u . K u / 2`` with the velocity components
``u = A(q) q'`` (centre-of-mass velocities, wheelset rolls, body and wheelset rotation rates), ``M = A^T K A`` and
the velocity terms from ``jax.jvp`` of the positions and rotation rates (no second derivative of ``T`` is traced).

Coordinates (report frame, docs/theory.md §0; Table I)::

    q = (s, v, phi, psi, w, chi, chi_1..chi_n)   forward motion, frame lateral, roll, yaw, vertical, pitch [m, rad],
                                                 wheelset spin perturbations chi_i [rad] (rolling angle s/r - chi_i)
    y = (q - s_ref e_s, q' - V e_s)              state: ``s`` and ``s'`` as deviations from the reference motion
                                                 s_ref(T) = V0 T + a T^2/2, V(T) = V0 + a T of ``solver_args(V0, a)``

so that the centred state (zeros) is an equilibrium at every speed and :func:`jaxrail.linearize` and
:func:`jaxrail.linear_critical_speed` work unchanged. Wheelset ``i`` follows the frame laterally and in yaw,
``v_i = v + a_i psi`` (32,7b); its heave ``w_i`` and roll ``phi_i`` follow the contact geometry of the shift
``y_i = -v_i - alignment(s + a_i)`` (331; the constraint is solved inside the geometry, and its derivatives are
taken through it), exactly as in :class:`FirstOrderModel`.

Terms (equation numbers of the report)
--------------------------------------
- ``T``: (44,1) body + (44,3) wheelsets from exact rotations (:mod:`jaxrail.models.second_order_kinematics`):
  body mass and inertia tensor, wheelset mass, roll/yaw inertia ``I_i`` and spin inertia ``I_yi``. It contains
  the forward kinetic energy ``(G/g + I/r^2) s'^2/2`` of (44,7), the couplings of ``s'`` with pitch and the
  glissieres (44,4), the wheelset heave and roll inertia, and the gyroscopic terms (option ``gyroscopic``).
- ``U``: (42,5) gravity to second order plus the suspension springs with their preload and the flange spring;
  the same function as :meth:`FirstOrderModel.potential_energy` (section 51 keeps (42,5) unchanged). The normal
  contact forces are constraint forces: through ``w_i(y_i)``, ``phi_i(y_i)`` their lateral resultant (the
  gravitational stiffness) is in ``dU/dq`` exactly.
- dampers: Rayleigh function ``R = sum_ij (k_i/4) e_ij'^2`` of the spring deflections ``e_ij = w - a_i chi - w_i
  +- b_i (phi - phi_i)`` ((46,1) with the first-order deflection), ``Q = -dR/dq'``, power ``-2R``.
- creep (43,14a-c): the creep forces ``T_x, T_y`` (on the rail) of every contact from the creep law at the
  creepages ``nu = u/s'``, with ``u`` the slip velocity of the wheel's contact point (35, (46,13)):
  ``u_x = s' (1 - r_ij/r) -+ arm_ij psi' + r_ij chi_i'`` and ``u_y`` the lateral slip of
  :func:`jaxrail.models.wheel_rail.creepages`. ``u`` is linear in ``q'``, so ``Q_creep = -(du/dq')^T T`` (a
  ``jax.vjp``) and the creep power is ``-sum T . u``. The normal forces in the creep law are those of the
  wheelset's quasi-static vertical and roll equilibrium (:func:`jaxrail.models.wheel_rail.normal_forces`, as
  the first-order model; wheel and rail deformations ``e_ij`` are rigid).
- drive/brake torques ``M_i`` (41h, (43,14a-c)): the power ``M_i (s'/r - chi_i' + chi')`` (the torque acts between
  the wheelset and the body): ``Q_s = sum M_i / r``, ``Q_chi_i = -M_i`` (as (54,23a)), ``Q_chi = sum M_i``.
- traction (41g, (52,10)): with ``traction="hold"`` (default) the speed is held, ``s'' = dV/dT``, by a force
  ``L`` on ``s`` solved together with the accelerations (a Lagrange multiplier; ``Diagnostics.traction``);
  otherwise ``traction`` is a prescribed buffer force ``L_1 + L_2`` [N] on ``s`` (a number or ``t -> L``) and the
  speed is free.

Energy balance (end of 45): ``d(T + U)/dT = power(t, y, args)``, the power of dampers, creep, torques and traction
(exact identity of Lagrange's equations, since ``T`` is quadratic in ``q'`` and ``L`` has no explicit time);
:meth:`SecondOrderModel.energy` gives ``T + U`` (absolute, with the forward motion), :meth:`power_terms` the
separate powers.

Solver: the spin perturbations relax in ``~ I_yi s' / (2 f11 r^2)`` (an eigenvalue of -2230 1/s at 30 m/s on the
example, 0.45 ms), far faster than the lateral motion (1-3 Hz). The default explicit Tsit5 of
:func:`jaxrail.simulate` is stable on it with steps of ~1.3 ms (747 steps per simulated second, 1.2 s of CPU);
the implicit, L-stable ``diffrax.Kvaerno5()`` also works (``solver=``) but measured 10x slower here (1467 steps
and 13 s per simulated second: each step's Newton solve needs the Jacobian of this Lagrangian field). Use Tsit5 unless the speed is very low (the spin mode's rate grows as ``1/V``: below
~5 m/s prefer Kvaerno5).

Differences to :class:`FirstOrderModel` at first order (tested): the wheelset heave and roll inertia
(``O(gamma0^2)`` in ``T``), the gyroscopic terms (default on here, off there), and the pitch inertia: here
``I_y`` with the speed held (the first-order model's ``I_y*`` of (52,6) is the free-running pitch inertia); the
longitudinal creepage uses the actual contact arm (the first-order model the nominal ``b``), and the spin is
integrated instead of the quasi-static free rolling.

Example:
    >>> model = jr.SecondOrderModel(jr.examples.two_axle())
    >>> sol = jr.simulate(model, speed=30.0, t1=1.0, y0_lateral=0.003, solver=diffrax.Kvaerno5())
"""

from __future__ import annotations

from typing import Literal

import equinox as eqx
import jax
import jax.numpy as jnp

from ..contact import AbstractCreepLaw
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, require
from ..geometry.wheelset import AbstractWheelsetGeometry
from ..vehicle import GRAVITY, Vehicle
from . import wheel_rail as wr
from .base import AbstractVehicleModel, Diagnostics
from .first_order import FirstOrderModel
from .second_order_kinematics import positions, rotation_rates, weighted

__all__ = ["SecondOrderModel"]

_BODY = ("s", "v", "phi", "psi", "w", "chi")


def _value(x, t):
    """A prescribed input: an array, or a function of time ``t -> array``."""
    return as_array(x(t)) if callable(x) else x


def _wheels(geo):
    """Contact angle, rolling radius and arm (n, 2) per wheel (column 0 right, 1 left) from the geometry (n, 8)."""
    return (jnp.stack([geo[:, 3], geo[:, 2]], axis=-1), jnp.stack([geo[:, 5], geo[:, 4]], axis=-1),
            jnp.stack([geo[:, 7], geo[:, 6]], axis=-1))


class SecondOrderModel(AbstractVehicleModel):
    """The second-order model (45,1) as a diffrax vector field (see the module docstring).

    Args:
        vehicle: the :class:`jaxrail.Vehicle` (SI), rigid track (``track_lateral_stiffness = inf``).
        creep, geometry, track, flange_stiffness, flange_clearance, creep_scale, spin_creep, patch: as
            :class:`FirstOrderModel` (``creep_scale=0`` removes creep).
        traction: ``"hold"`` (default): the speed is held at ``V(T)`` of ``solver_args`` by the traction (52,10);
            or a buffer force ``L_1 + L_2`` [N] (positive forward; a number or a function ``t -> L``): the speed is
            free and ``V0`` is only its initial value.
        torque: drive (positive) or brake (negative) torques ``M_i`` [N m] on the wheelsets, reacting on the body:
            a number, an ``(n,)`` array or a function ``t -> (n,)``. Default 0 (free rolling).
        gyroscopic: keep the wheelset gyroscopic couplings (default ``True``, the second-order theory).

    Example (braking at 2 kN m per axle with a free speed, the brake's power in ``power_terms``)::

        model = jr.SecondOrderModel(jr.examples.two_axle(), traction=0.0, torque=-2000.0)
        sol = jr.simulate(model, 30.0, 2.0, 0.003, solver=diffrax.Kvaerno5())
        model.energy(t, y, args), model.power(t, y, args)      # args = model.solver_args(30.0)
    """

    vehicle: Vehicle
    creep: AbstractCreepLaw | None
    geometry: AbstractWheelsetGeometry | None
    track: eqx.Module
    flange_stiffness: Array
    clearance: Array | None
    creep_scale: Array
    buffer_force: object
    torque: object
    hold_speed: bool = eqx.field(static=True)
    gyroscopic: bool = eqx.field(static=True)
    spin_creep: bool = eqx.field(static=True)
    patch: str = eqx.field(static=True)

    def __init__(self, vehicle: Vehicle, creep: AbstractCreepLaw | None = None, *,
                 geometry: AbstractWheelsetGeometry | None = None, track=None, traction="hold", torque=0.0,
                 flange_stiffness: ArrayLike = 2.0e7, flange_clearance: ArrayLike | None = None,
                 creep_scale: ArrayLike = 1.0, gyroscopic: bool = True, spin_creep: bool = False,
                 patch: Literal["circular", "hertz"] = "circular"):
        if not isinstance(vehicle, Vehicle):
            raise ValueError(f"SecondOrderModel: vehicle must be a jaxrail.Vehicle, got {type(vehicle).__name__}.")
        if track is None:
            from ..track import PerfectTrack

            track = PerfectTrack()
        # the shared options are validated by the first-order model that carries the contact formulas
        FirstOrderModel(vehicle, creep, geometry=geometry, track=track, flange_stiffness=flange_stiffness,
                        flange_clearance=flange_clearance, creep_scale=creep_scale, spin_creep=spin_creep,
                        patch=patch, flexible_track=False)
        if isinstance(traction, str):
            if traction != "hold":
                raise ValueError(f"SecondOrderModel: traction must be 'hold' or a buffer force [N] (a number or "
                                 f"a function of time), got {traction!r}.")
            buffer = jnp.zeros(())
        else:
            buffer = traction if callable(traction) else as_array(traction)
            if not callable(buffer) and buffer.shape != ():
                raise ValueError(f"SecondOrderModel: the buffer force must be one number [N], got shape "
                                 f"{buffer.shape}.")
        n = vehicle.axle_positions.shape[0]
        if not callable(torque):
            torque = as_array(torque)
            if torque.shape not in ((), (n,)):
                raise ValueError(f"SecondOrderModel: torque must be a number or one value per wheelset ({n}) "
                                 f"[N m], got shape {torque.shape}.")
            torque = jnp.broadcast_to(torque, (n,))
        self.vehicle = vehicle
        self.creep = creep
        self.geometry = geometry
        self.track = track
        self.flange_stiffness = as_array(flange_stiffness)
        self.clearance = None if flange_clearance is None else as_array(flange_clearance)
        self.creep_scale = as_array(creep_scale)
        self.buffer_force = buffer
        self.torque = torque
        self.hold_speed = isinstance(traction, str)
        self.gyroscopic = bool(gyroscopic)
        self.spin_creep = bool(spin_creep)
        self.patch = patch

    # -- derived from the vehicle at evaluation -----------------------------------------------------------------
    @property
    def rigid_model(self) -> FirstOrderModel:
        """The :class:`FirstOrderModel` with the same options: its potential energy, contact and creep formulas."""
        return FirstOrderModel(self.vehicle, self.creep, geometry=self.geometry, track=self.track,
                               flange_stiffness=self.flange_stiffness, flange_clearance=self.clearance,
                               creep_scale=self.creep_scale, spin_creep=self.spin_creep, patch=self.patch,
                               flexible_track=False)

    @property
    def flange_clearance(self) -> Array:
        return self.vehicle.half_clearance if self.clearance is None else self.clearance

    @property
    def n_wheelsets(self) -> int:
        return self.vehicle.n_axles

    @property
    def n_coordinates(self) -> int:
        return 6 + self.n_wheelsets

    @property
    def state_names(self) -> tuple[str, ...]:
        q = _BODY + tuple(f"chi_{i + 1}" for i in range(self.n_wheelsets))
        return q + tuple(f"{x}_dot" for x in q)

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        nq = self.n_coordinates
        return (1, 2, 3, nq + 1, nq + 2, nq + 3)

    @property
    def max_step(self) -> float:
        return self.rigid_model.max_step

    # -- coordinates ------------------------------------------------------------------------------------------
    def coordinates(self, t, y, args):
        """Absolute ``(q, q')`` from the state: ``s = s_rel + V0 T + a T^2/2``, ``s' = s_rel' + V0 + a T``."""
        V0, acc = args[0], args[1]
        nq = self.n_coordinates
        q = y[:nq].at[0].add(V0 * t + 0.5 * acc * t**2)
        qd = y[nq:].at[0].add(V0 + acc * t)
        return q, qd

    def shifts(self, q) -> Array:
        """Wheelset shifts ``y_i = -(v + a_i psi) - alignment(s + a_i)`` [m] (geometry sign, positive left)."""
        a = self.vehicle.axle_positions
        return -(q[1] + a * q[3]) - self.track(q[0] + a)[0]

    def contact_jet(self, q):
        """The contact geometry at the wheelset shifts of ``q``, with the first two ``y``-derivatives of its constraint
        entries, the axle rise and roll (331).

        Returns ``(y, g, g', g'')``: ``(n,)``, ``(n, 8)``, ``(n, 2)``, ``(n, 2)``
        (:meth:`jaxrail.geometry.AbstractWheelsetGeometry.constraint_jet`; implicit derivatives of the circular
        geometry's contact solution). The Lagrangian machinery differentiates the constraint through its
        second-order Taylor polynomial about these shifts (:meth:`constraint`), which has the same value and first
        two derivatives there: the equations of motion are exact, and derivatives of the vector field (solver
        Jacobians, :func:`jaxrail.linearize`, gradients) flow through this function's dependence on ``q``, so they
        are exact too; the geometry is evaluated once per evaluation, not once per derivative.
        """
        y = self.shifts(q)
        return (y,) + jax.vmap(self.rigid_model.contact_geometry.constraint_jet)(y)

    def constraint(self, q, jet):
        """Contact constraint (331): ``(w_i, phi_i, y_i, geometry (n, 8))`` of ``q``, with the axle rise and roll as
        the Taylor polynomials of ``jet`` (:meth:`contact_jet`) about its shifts; ``w_i = -height + level``,
        ``phi_i = roll + cross_level`` as in :class:`FirstOrderModel`. The geometry array is that at the jet's
        shifts (the contact angles, radii and arms enter the forces, not the energies)."""
        y0, g0, g1, g2 = jet
        a = self.vehicle.axle_positions
        _, lev, cl = self.track(q[0] + a)
        y = self.shifts(q)
        dy = (y - y0)[:, None]
        hr = g0[:, :2] + g1 * dy + 0.5 * g2 * dy**2
        return -hr[:, 0] + lev, hr[:, 1] + cl, y, g0

    @staticmethod
    def _q5(q):
        """The first-order model's ``(v, phi, psi, w, chi)``."""
        return q[1:6]

    # -- energies ---------------------------------------------------------------------------------------------
    def _positions(self, q, jet):
        """:func:`positions` at ``q`` (the constrained wheelset heave and roll), with ``(w_i, phi_i, y_i)``."""
        w_i, phi_i, y, _ = self.constraint(q, jet)
        return positions(self.vehicle, q, w_i, phi_i), (w_i, phi_i, y)

    def _rates(self, q, qd, jet):
        """The velocity components ``u`` of ``T`` (:func:`velocities`) at ``(q, q')`` and the constrained rates
        ``(w_i', phi_i', y_i')``; all linear in ``q'``."""
        (p_d, (wd_i, phid_i, yd)) = jax.jvp(lambda qq: self._positions(qq, jet), (q,), (qd,))[1]
        phi_i = self.constraint(q, jet)[1]
        return jnp.concatenate([p_d, rotation_rates(self.vehicle, q, qd, phi_i, self.gyroscopic)]), (wd_i, phid_i, yd)

    def kinetic_energy(self, q, qd, jet=None) -> Array:
        """``T(q, q')`` [J] (44,6): body and wheelsets, with the forward motion and the spins."""
        jet = self.contact_jet(q) if jet is None else jet
        u = self._rates(q, qd, jet)[0]
        return 0.5 * jnp.dot(u, weighted(self.vehicle, u))

    def potential_energy(self, q, jet=None) -> Array:
        """``U(q)`` [J]: (42,5) gravity, springs with preload, flange spring (the first-order model's ``U``)."""
        jet = self.contact_jet(q) if jet is None else jet
        w_i, phi_i, y, _ = self.constraint(q, jet)
        return self.rigid_model._U(self._q5(q), w_i, phi_i, y, jnp.zeros(self.n_wheelsets))

    def energy(self, t, y, args) -> Array:
        """Mechanical energy ``T + U`` [J] (absolute: it includes the forward kinetic energy)."""
        q, qd = self.coordinates(t, y, args)
        jet = self.contact_jet(q)
        return self.kinetic_energy(q, qd, jet) + self.potential_energy(q, jet)

    # -- non-conservative forces --------------------------------------------------------------------------------
    def _slip(self, q, qd, wd_i, phid_i, geo):
        """Slip velocities ``(u_x, u_y)`` (n, 2) [m/s] of the wheels' contact points over the rails (35), (46,13),
        linear in ``(q', w_i', phi_i')``: the creepages are ``u / s'``."""
        veh = self.vehicle
        a, r0, n = veh.axle_positions, veh.rolling_radius, self.n_wheelsets
        gam, rad, arm = _wheels(geo)
        sd, psid = qd[0], qd[3]
        # (46,13) at unit speed with the yaw term s' psi: the slip velocity itself
        _, u_y = wr.creepages(qd[1] + a * psid, jnp.full(n, psid), jnp.full(n, sd * q[3]), jnp.zeros(n), rad, arm,
                              gam, phid_i, wd_i, veh.contact_half_distance, r0, jnp.ones(()))
        u_x = sd * (1.0 - rad / r0) - wr.SIGN * arm * psid + rad * qd[6:6 + n, None]
        return u_x, u_y

    def _rate_maps(self, q, qd, jet):
        """Everything linear in the rates, at the rate vectors ``e_k`` (rows ``k < nq``: the ``q'``-Jacobians) and
        ``q'`` (row ``nq``: the values), in one vmapped pass: the position rates ``dp/dT`` (:func:`positions`), the
        constrained rates ``(w_i', phi_i', y_i')``, the spring deflection rates and the slip velocities."""
        rigid, geo = self.rigid_model, jet[1]

        def at(rate):
            p_d, (wd_i, phid_i, yd) = jax.jvp(lambda qq: self._positions(qq, jet), (q,), (rate,))[1]
            ed = rigid._deflections_from(self._q5(rate), wd_i, phid_i)  # linear: the deflection rates
            return p_d, wd_i, phid_i, yd, ed, self._slip(q, rate, wd_i, phid_i, geo)

        return jax.vmap(at)(jnp.concatenate([jnp.eye(self.n_coordinates), qd[None]]))

    def _inertia_terms(self, q, qd, jet, P_d):
        """``M`` and the velocity terms ``h`` of ``d/dT dT/dq' - dT/dq = M q'' + h`` (Kane's form, see
        :mod:`jaxrail.models.second_order_kinematics`); ``P_d`` the position rates of :meth:`_rate_maps`."""
        veh, nq = self.vehicle, self.n_coordinates
        pos = lambda qq: self._positions(qq, jet)[0]  # noqa: E731
        acc_p = jax.jvp(lambda qq: jax.jvp(pos, (qq,), (qd,))[1], (q,), (qd,))[1]  # A_p' q'
        A_p, u_p = P_d[:nq], P_d[nq]

        def omega(qq, rate):
            return rotation_rates(veh, qq, rate, self.constraint(qq, jet)[1], self.gyroscopic)

        eye, qds = jnp.eye(nq), jnp.broadcast_to(qd, (nq, nq))
        O, dO = jax.vmap(lambda a, b: jax.jvp(lambda qq: omega(qq, a), (q,), (b,)))(
            jnp.concatenate([eye, qds]), jnp.concatenate([qds, eye]))
        A_w, A_w_dot, D_w, u_w = O[:nq], dO[:nq], dO[nq:], O[nq]  # u_w = omega(q, q'), D_w[k] = d omega/dq_k
        KA = jax.vmap(lambda x: weighted(veh, x))(jnp.concatenate([A_p, A_w], axis=1))
        Ku = weighted(veh, jnp.concatenate([u_p, u_w]))
        A = jnp.concatenate([A_p, A_w], axis=1)
        Ku_w = Ku[A_p.shape[1]:]
        M = A @ KA.T
        h = KA @ jnp.concatenate([acc_p, qd @ A_w_dot]) + A_w_dot @ Ku_w - D_w @ Ku_w
        return M, h

    # -- equations of motion ------------------------------------------------------------------------------------
    def accelerations(self, t, q, qd, acceleration=0.0, coefficients=None):
        """``(q'', L, powers, wheel)`` from Lagrange's equations (45,1) at absolute ``(q, q')``.

        ``L`` [N] is the traction on ``s`` (solved so that ``s'' = acceleration`` with ``traction="hold"``, else the
        buffer force); ``powers`` the non-conservative powers [W] (dampers, creep, drive, traction);
        ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed (:meth:`solver_args`).

        Kane's form of ``d/dT dT/dq' - dT/dq`` for ``T = u . K u / 2``, ``u = A(q) q'``
        (:mod:`jaxrail.models.second_order_kinematics`): ``M = A^T K A`` from one vmapped ``jax.jvp`` of the
        positions, the velocity terms from one second-order ``jax.jvp`` of the positions along ``q'`` and a vmapped
        ``jax.jvp`` of the rotation rates (the same equations as ``jax.jacfwd``/``jax.grad`` of ``T``, without
        differentiating ``T`` twice). ``dU/dq`` is chained through the constraint's ``q``-Jacobian; the
        non-conservative forces enter through their power, ``Q = dP/dq'``.
        """
        veh, g = self.vehicle, GRAVITY
        n, r0, nq = self.n_wheelsets, veh.rolling_radius, self.n_coordinates
        rigid = self.rigid_model
        jet = self.contact_jet(q)
        w_i, phi_i, y, geo = self.constraint(q, jet)
        P_d, Wd, Phid, Yd, Ed, (Sx, Sy) = self._rate_maps(q, qd, jet)
        wd_i, phid_i, ed, u_x, u_y = Wd[nq], Phid[nq], Ed[nq], Sx[nq], Sy[nq]
        M, h = self._inertia_terms(q, qd, jet, P_d)
        # potential energy, chained through w_i(q), phi_i(q), y_i(q)
        Uq, Uw, Uphi, Uy = jax.grad(rigid._U, argnums=(0, 1, 2, 3))(self._q5(q), w_i, phi_i, y, jnp.zeros(n))
        dU_dq = jnp.zeros(nq).at[1:6].set(Uq) + Wd[:nq] @ Uw + Phid[:nq] @ Uphi + Yd[:nq] @ Uy
        # dampers: Rayleigh function R = sum (k_i/4) e_ij'^2, Q = -dR/dq'
        fd = 0.5 * veh.damper_rate[:, None] * ed
        Q_damp = -jnp.einsum("kij,ij->k", Ed[:nq], fd)
        # creep forces at the creepages u/s' with the quasi-static normal forces (as the first-order model)
        gam, rad, arm = _wheels(geo)
        law, patch_at = rigid.creep_law, wr.creep_patch(veh, self.patch, coefficients)
        nu_x, nu_y = u_x / qd[0], u_y / qd[0]
        spin = (-wr.SIGN * jnp.sin(gam) / rad) if self.spin_creep else jnp.zeros_like(nu_y)
        e = rigid._deflections_from(self._q5(q), w_i, phi_i)
        pre = 2 * veh.wheel_loads - g * veh.wheelset_mass  # spring preload per axle [N]
        F_spring = 0.5 * veh.spring_rate[:, None] * e + 0.5 * pre[:, None] + fd
        load = g * veh.wheelset_mass + jnp.sum(F_spring, axis=-1)
        Mx = veh.suspension_half_track * (F_spring[:, 0] - F_spring[:, 1])
        if self.gyroscopic:  # the spin's roll moment on the wheelset, -I_yi (s'/r) psi' (45,1c)
            Mx = Mx - veh.wheelset_spin_inertia * qd[0] / r0 * qd[3]

        def creep(N):
            tx, ty = law.forces(nu_x, nu_y, spin, patch_at(N), N)
            return self.creep_scale * tx, self.creep_scale * ty

        N0, _, _ = wr.normal_forces(load, Mx, jnp.zeros_like(nu_y), gam, rad, arm)
        N1, _, _ = wr.normal_forces(load, Mx, creep(N0)[1], gam, rad, arm)  # second pass with the creep forces
        Tx, Ty = creep(N1)
        N, _, _ = wr.normal_forces(load, Mx, Ty, gam, rad, arm)
        Q_creep = -(jnp.einsum("kij,ij->k", Sx[:nq], Tx) + jnp.einsum("kij,ij->k", Sy[:nq], Ty))
        # drive/brake torques between wheelsets and body; buffer force on s
        Mt = _value(self.torque, t)
        L = _value(self.buffer_force, t)
        Q_drive = jnp.zeros(nq).at[0].set(jnp.sum(Mt) / r0 + L).at[5].set(jnp.sum(Mt)).at[6:].set(-Mt)
        powers = dict(dampers=Q_damp @ qd, creep=-jnp.sum(Tx * u_x + Ty * u_y), drive=Q_drive @ qd)
        wheel = dict(N=N, Tx=Tx, Ty=Ty, gam=gam, nu_x=nu_x, nu_y=nu_y, y=jet[0], L=L)
        F = -h - dU_dq + Q_damp + Q_creep + Q_drive
        if self.hold_speed:  # s'' prescribed; the traction L is the multiplier of the s equation
            e0 = jnp.zeros_like(F).at[0].set(1.0)
            qdd = jnp.linalg.solve(M.at[0].set(e0), F.at[0].set(as_array(acceleration)))
            L = M[0] @ qdd - F[0]
            powers = dict(powers, traction=L * qd[0])
        else:
            qdd = jnp.linalg.solve(M, F)
            powers = dict(powers, traction=jnp.zeros(()))
        return qdd, L, powers, wheel

    def solver_args(self, speed, acceleration=0.0):
        """``(V0, dV/dT, C)``: the reference motion and Kalker's coefficients ``C`` (3,) of the creep patch, computed
        once per solve rather than at every evaluation (``(V0, dV/dT)`` alone also works)."""
        coefficients = self.rigid_model._patch_at()(jnp.ones(())).coefficients
        return as_array(speed), as_array(acceleration), coefficients

    def _at(self, t, y, args):
        q, qd = self.coordinates(t, y, args)
        return q, qd, self.accelerations(t, q, qd, args[1], args[2] if len(args) > 2 else None)

    def vector_field(self, t, y, args):
        """``dy/dT`` (the state is described in the module docstring); ``args`` from :meth:`solver_args`:
        ``(V0, dV/dT)`` [m/s, m/s^2], optionally with the creep coefficients."""
        q, qd, (qdd, *_) = self._at(t, y, args)
        return jnp.concatenate([qd.at[0].add(-(args[0] + args[1] * t)), qdd.at[0].add(-args[1])])

    __call__ = vector_field

    def power(self, t, y, args) -> Array:
        """Power of the non-conservative forces [W]: dampers, creep, torques, traction; ``= d(T + U)/dT``."""
        return sum(self.power_terms(t, y, args).values())

    def power_terms(self, t, y, args) -> dict:
        """The powers [W] by source: ``dampers``, ``creep``, ``drive`` (torques and buffer force), ``traction``."""
        return self._at(t, y, args)[2][2]

    def diagnostics(self, t, y, args) -> Diagnostics:
        """Wheel forces, ``Y/Q``, creepages, the traction ``L`` and the body's lateral acceleration at one state."""
        _, _, (qdd, L, _, wh) = self._at(t, y, args)
        veh = self.vehicle
        Y, Qv = wr.rail_forces(wh["N"], wh["Ty"], wh["gam"])
        YQ = jnp.maximum(Y[:, 0] / Qv[:, 0], -Y[:, 1] / Qv[:, 1])
        acc = qdd[1] + veh.cg_height * qdd[2] + veh.body_cg_offset * qdd[3]
        return Diagnostics(y=wh["y"], YQ=YQ, lateral_acceleration=acc, traction=L, N=wh["N"], Tx=wh["Tx"],
                           Ty=wh["Ty"], Y=Y, Q=Qv, H=-jnp.sum(Y, axis=-1), creepage_x=wh["nu_x"],
                           creepage_y=wh["nu_y"])

    def forward_speed(self, t, y, args) -> Array:
        """``s'`` [m/s]: the held ``V0 + a T`` with ``traction="hold"``, else the free speed of the motion."""
        return self.coordinates(t, y, args)[1][0]

    def lateral_shifts(self, t, y, args) -> Array:
        q, _ = self.coordinates(t, y, args)
        a = self.vehicle.axle_positions
        return -(q[1] + a * q[3]) - self.track(q[0] + a)[0]

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """A state from a lateral offset [m] (report sign: to the right), yaw [rad] and lateral rate [m/s]; the
        speed is ``V0`` of ``solver_args`` (the state holds deviations from the reference motion).

        Raises ValueError (concrete inputs) for an offset beyond the flange clearance + 10 mm or a yaw above
        0.05 rad.
        """
        x = self.rigid_model.initial_state(y0_lateral, yaw, lateral_velocity)
        nq = self.n_coordinates
        return jnp.zeros(2 * nq).at[1].set(x[0]).at[3].set(x[2]).at[nq + 1].set(x[5])

    def is_possible_state(self, y) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, frame yaw below 0.05 rad."""
        return super().is_possible_state(y) & (jnp.abs(y[3]) < 0.05)

    def check(self) -> None:
        """Raise ``ValueError`` for physically impossible parameters (those of :meth:`FirstOrderModel.check`)."""
        self.rigid_model.check()
        if not callable(self.torque):
            require(jnp.all(jnp.isfinite(self.torque)), "SecondOrderModel: torque must be finite [N m]",
                    got=self.torque)
        if not callable(self.buffer_force):
            require(jnp.isfinite(self.buffer_force), "SecondOrderModel: traction (buffer force) must be finite "
                    "[N]", got=self.buffer_force)
