"""Level L5: the second-order model of de Pater's report, chapters 3-4, equations (45,1a-d), formed by JAX.

One rigid frame on ``n`` rigidly guided wheelsets (the :class:`jaxrail.Vehicle` of :class:`FirstOrderModel`), with
the forward motion ``s`` and the wheelset spins as coordinates. The Lagrangian ``L = T - U`` is a pure function of
the coordinates and their rates, the non-conservative forces enter through their power, and Lagrange's equations
``M(q) q'' = dL/dq - (d/dq dL/dq') q' + Q`` are formed by automatic differentiation in Kane's form
(:mod:`jaxrail.models.second_order_kinematics`)::

    q = (s, v, phi, psi, w, chi, chi_1..chi_n)   forward motion, frame lateral, roll, yaw, vertical, pitch [m, rad],
                                                 wheelset spin perturbations chi_i [rad] (rolling angle s/r - chi_i)
    y = (q - s_ref e_s, q' - V e_s [, d])        state: ``s`` and ``s'`` as deviations from the reference motion
                                                 s_ref(T) = V0 T + a T^2/2, V(T) = V0 + a T of ``solver_args(V0, a)``;
                                                 with a flexible track the lateral track deflections d_i [m]

so that the centred state (zeros) is an equilibrium at every speed. ``docs/second_order.md`` gives the energies,
the forces, the massless track (45,1d), the energy balance and the differences from the first-order model.

Solver: the default explicit Tsit5 of :func:`jaxrail.simulate`; the spin perturbations relax at ``2 f11 r^2 /
(I_yi s')`` (2230 1/s at 30 m/s on the example, growing as ``1/V``): below ~5 m/s prefer ``diffrax.Kvaerno5()``.

Example:
    >>> model = jr.SecondOrderModel(jr.examples.two_axle())
    >>> sol = jr.simulate(model, speed=30.0, t1=1.0, y0_lateral=0.003)
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from ..contact import AbstractCreepLaw
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, require
from ..vehicle import Vehicle
from . import wheel_rail as wr
from .base import Diagnostics, as_solver_args, require_start, within_rails
from .frame import frame_deflections
from .second_order_forces import contact_forces, generalized_forces, slip_velocities, track_rates
from .wheel_rail_model import AbstractRigidFrameModel
from .second_order_kinematics import kane_terms, positions, rotation_rates, weighted

__all__ = ["SecondOrderModel"]

_BODY = ("s", "v", "phi", "psi", "w", "chi")


def _value(x, t):
    """A prescribed input: an array, or a function of time ``t -> array``."""
    return as_array(x(t)) if callable(x) else x


class SecondOrderModel(AbstractRigidFrameModel):
    """The second-order model (45,1) as a diffrax vector field (see the module docstring).

    Args:
        vehicle: the :class:`jaxrail.Vehicle` (SI); a finite ``track_lateral_stiffness`` gives a flexible track.
        creep, geometry, track, flange_stiffness, flange_clearance, creep_scale, spin_creep, patch: as
            :class:`FirstOrderModel` (``creep_scale=0`` removes creep; ``flange_clearance`` sets the vehicle's
            ``half_clearance``).
        traction: ``"hold"`` (default): the speed is held at ``V(T)`` of ``solver_args`` by the traction (52,10);
            or a buffer force ``L_1 + L_2`` [N] (positive forward; a number or a function ``t -> L``): the speed is
            free and ``V0`` is only its initial value.
        torque: drive (positive) or brake (negative) torques ``M_i`` [N m] on the wheelsets, reacting on the body:
            a number, an ``(n,)`` array or a function ``t -> (n,)``. Default 0 (free rolling).
        gyroscopic: keep the wheelset gyroscopic couplings (default ``True``, the second-order theory).
        flexible_track: whether the state carries the track's lateral deflections ``d_i`` (static), as
            :class:`FirstOrderModel`: default ``True`` when the vehicle's ``track_lateral_stiffness`` is finite; pass
            it when the vehicle is traced.

    Example (braking at 2 kN m per axle with a free speed, the brake's power in ``power_terms``)::

        model = jr.SecondOrderModel(jr.examples.two_axle(), traction=0.0, torque=-2000.0)
        sol = jr.simulate(model, 30.0, 2.0, 0.003, solver=diffrax.Kvaerno5())
        model.energy(t, y, args), model.power(t, y, args)      # args = model.solver_args(30.0)
    """

    buffer_force: object
    torque: object
    hold_speed: bool = eqx.field(static=True)

    def __init__(self, vehicle: Vehicle, creep: AbstractCreepLaw | None = None, *, traction="hold", torque=0.0,
                 gyroscopic: bool = True, **options):
        super().__init__(vehicle, creep, gyroscopic=gyroscopic, **options)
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
        self.buffer_force = buffer
        self.torque = torque
        self.hold_speed = isinstance(traction, str)

    # -- layout -------------------------------------------------------------------------------------------------
    @property
    def n_coordinates(self) -> int:
        """Number of Lagrangian coordinates with inertia, ``6 + n`` (the track deflections are massless)."""
        return 6 + self.n_wheelsets

    @property
    def state_names(self) -> tuple[str, ...]:
        q = _BODY + tuple(f"chi_{i + 1}" for i in range(self.n_wheelsets))
        d = tuple(f"d_{i + 1}" for i in range(self.n_track))
        return q + tuple(f"{x}_dot" for x in q) + d

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        nq = self.n_coordinates
        return (1, 2, 3, nq + 1, nq + 2, nq + 3) + tuple(range(2 * nq, 2 * nq + self.n_track))

    @property
    def cyclic_indices(self) -> tuple[int, ...]:
        """The forward motion ``s`` and the spin angles ``chi_i`` (the vector field depends on their rates only) and,
        with ``traction="hold"``, the forward speed's deviation ``s'`` (held at 0: nothing changes it)."""
        nq = self.n_coordinates
        return (0,) + tuple(range(len(_BODY), nq)) + ((nq,) if self.hold_speed else ())

    # -- coordinates ------------------------------------------------------------------------------------------
    def coordinates(self, t, y, args):
        """Absolute ``(q, q')`` from the state: ``s = s_rel + V0 T + a T^2/2``, ``s' = s_rel' + V0 + a T``."""
        args = as_solver_args(args)
        nq = self.n_coordinates
        q = y[:nq].at[0].add(args.distance_at(t))
        qd = y[nq:2 * nq].at[0].add(args.speed_at(t))
        return q, qd

    def track_deflections(self, y) -> Array:
        """The track's lateral deflections ``d_i`` [m] (331,15) of a state: its last ``n`` entries with a flexible
        track, zeros on a rigid one."""
        nq = self.n_coordinates
        return y[2 * nq:] if self.flexible_track else jnp.zeros(self.n_wheelsets, dtype=y.dtype)

    def _split(self, x):
        """``(q, d)`` of the extended coordinates ``x = (q, d)`` (``x = q`` on a rigid track)."""
        nq = self.n_coordinates
        return x[:nq], (x[nq:] if self.flexible_track else jnp.zeros(self.n_wheelsets, dtype=x.dtype))

    def shifts(self, q, d=None) -> Array:
        """Wheelset shifts ``y_i = -(v + a_i psi - d_i) - alignment(s + a_i)`` [m] (geometry sign, positive left),
        with the track deflections ``d`` (default none)."""
        a = self.vehicle.axle_positions
        d = jnp.zeros_like(a) if d is None else d
        return -(q[1] + a * q[3] - d) - self.track(q[0] + a)[0]

    def contact_jet(self, q, d=None):
        """The contact geometry at the wheelset shifts of ``q`` (and track deflections ``d``), with the first two
        ``y``-derivatives of its constraint entries, the axle rise and roll (331).

        Returns ``(y, g, g', g'')``: ``(n,)``, ``(n, 8)``, ``(n, 2)``, ``(n, 2)``
        (:meth:`jaxrail.geometry.AbstractWheelsetGeometry.constraint_jet`; implicit derivatives of the circular
        geometry's contact solution). The Lagrangian machinery differentiates the constraint through its
        second-order Taylor polynomial about these shifts (:meth:`constraint`), which has the same value and first
        two derivatives there: the equations of motion are exact, and derivatives of the vector field (solver
        Jacobians, :func:`jaxrail.linearize`, gradients) flow through this function's dependence on ``q``, so they
        are exact too; the geometry is evaluated once per evaluation, not once per derivative.
        """
        y = self.shifts(q, d)
        return (y,) + jax.vmap(self.contact_geometry.constraint_jet)(y)

    def constraint(self, q, jet, d=None):
        """Contact constraint (331): ``(w_i, phi_i, y_i, geometry (n, 8))`` of ``q`` (and ``d``), with the axle rise
        and roll as the Taylor polynomials of ``jet`` (:meth:`contact_jet`) about its shifts; ``w_i = -height +
        level``, ``phi_i = roll + cross_level`` as in :class:`FirstOrderModel`. The geometry array is that at the
        jet's shifts (the contact angles, radii and arms enter the forces, not the energies)."""
        y0, g0, g1, g2 = jet
        a = self.vehicle.axle_positions
        _, lev, cl = self.track(q[0] + a)
        y = self.shifts(q, d)
        dy = (y - y0)[:, None]
        hr = g0[:, :2] + g1 * dy + 0.5 * g2 * dy**2
        return -hr[:, 0] + lev, hr[:, 1] + cl, y, g0

    @staticmethod
    def _q5(q):
        """The first-order model's ``(v, phi, psi, w, chi)``."""
        return q[1:6]

    # -- energies ---------------------------------------------------------------------------------------------
    def _positions(self, x, jet):
        """:func:`positions` at ``x = (q, d)`` (the constrained wheelset heave and roll), with
        ``(w_i, phi_i, y_i)``."""
        q, d = self._split(x)
        w_i, phi_i, y, _ = self.constraint(q, jet, d)
        return positions(self.contact_vehicle, q, w_i, phi_i), (w_i, phi_i, y)

    def _omega(self, x, rate, jet):
        """The rotation rates of ``T`` at ``x = (q, d)`` for the coordinate rates ``rate`` (linear in ``rate``)."""
        q, d = self._split(x)
        return rotation_rates(self.contact_vehicle, q, rate, self.constraint(q, jet, d)[1], self.gyroscopic)

    def _x(self, q, d):
        return jnp.concatenate([q, d]) if self.flexible_track else q

    def _xq(self, qd):
        """A coordinate rate ``q'`` as a rate of ``x = (q, d)`` with ``d' = 0``: the rates that enter ``T``."""
        return jnp.concatenate([qd, jnp.zeros(self.n_track, dtype=qd.dtype)]) if self.flexible_track else qd

    def _T(self, x, qd, jet):
        u = jnp.concatenate([jax.jvp(lambda xx: self._positions(xx, jet)[0], (x,), (self._xq(qd),))[1],
                             self._omega(x, qd, jet)])
        return 0.5 * jnp.dot(u, weighted(self.contact_vehicle, u))

    def kinetic_energy(self, q, qd, jet=None, d=None) -> Array:
        """``T(q, q')`` [J] (44,6): body and wheelsets, with the forward motion and the spins. With a flexible track,
        ``d`` the track deflections: they move the constrained wheelset heave and roll, but the deflection rates do
        not enter ``T`` (the massless deformation of (45,1d); see the module docstring)."""
        d = jnp.zeros(self.n_wheelsets) if d is None else d
        jet = self.contact_jet(q, d) if jet is None else jet
        return self._T(self._x(q, d), qd, jet)

    def potential_energy(self, q, jet=None, d=None) -> Array:
        """``U(q)`` [J]: (42,5) gravity, springs with preload, flange spring (the first-order model's ``U``), and
        the track springs ``c_r d_i^2 / 2`` with a flexible track."""
        d = jnp.zeros(self.n_wheelsets) if d is None else d
        jet = self.contact_jet(q, d) if jet is None else jet
        w_i, phi_i, y, _ = self.constraint(q, jet, d)
        return self.frame_potential(self._q5(q), w_i, phi_i, y, d)

    def energy(self, t, y, args) -> Array:
        """Mechanical energy ``T + U`` [J] (absolute: it includes the forward kinetic energy)."""
        q, qd = self.coordinates(t, y, args)
        d = self.track_deflections(y)
        jet = self.contact_jet(q, d)
        return self.kinetic_energy(q, qd, jet, d) + self.potential_energy(q, jet, d)

    # -- non-conservative forces --------------------------------------------------------------------------------
    def _rate_maps(self, x, jet):
        """Everything linear in the rates of ``x = (q, d)``, at the unit rate vectors ``e_k`` (the Jacobians, one row
        per entry of ``x``), in one vmapped pass: the position rates ``dp/dT`` (:func:`positions`), the constrained
        rates ``(w_i', phi_i', y_i')``, the spring deflection rates and the slip velocities. A value at the rates
        ``x'`` is ``x' @ map``."""
        veh, geo = self.contact_vehicle, jet[1]
        q, _ = self._split(x)

        def at(rate):
            p_d, (wd_i, phid_i, yd) = jax.jvp(lambda xx: self._positions(xx, jet), (x,), (rate,))[1]
            ed = frame_deflections(veh, self._q5(rate), wd_i, phid_i)  # linear: the deflection rates
            qd, dd = self._split(rate)
            return p_d, wd_i, phid_i, yd, ed, slip_velocities(veh, q, qd, dd, wd_i, phid_i, geo)

        return jax.vmap(at)(jnp.eye(x.shape[0], dtype=x.dtype))

    def _inertia_terms(self, x, xd, jet, A_p):
        """``M`` and the velocity terms ``h`` of ``d/dT dT/dq' - dT/dq = M q'' + h`` at ``x = (q, d)`` moving at
        ``x' = (q', d')`` (:func:`~jaxrail.models.second_order_kinematics.kane_terms`); ``A_p`` the position rates
        of :meth:`_rate_maps`."""
        return kane_terms(self.contact_vehicle, lambda xx: self._positions(xx, jet)[0],
                          lambda xx, rate: self._omega(xx, rate, jet), x, xd, self._xq(xd[:self.n_coordinates]),
                          A_p[:self.n_coordinates], self.flexible_track)

    # -- equations of motion ------------------------------------------------------------------------------------
    def accelerations(self, t, q, qd, acceleration=0.0, coefficients=None, d=None):
        """``(q'', L, powers, wheel, d')`` from Lagrange's equations (45,1) at absolute ``(q, q')`` and the track
        deflections ``d`` (flexible track; default none).

        ``L`` [N] is the traction on ``s`` (solved so that ``s'' = acceleration`` with ``traction="hold"``, else the
        buffer force); ``powers`` the non-conservative powers [W] (dampers, creep, drive, traction);
        ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed (:meth:`solver_args`);
        ``d'`` the track deflection rates (zeros on a rigid track).

        Kane's form of ``d/dT dT/dq' - dT/dq`` for ``T = u . K u / 2``, ``u = A(q) q'``
        (:mod:`jaxrail.models.second_order_kinematics`): ``M = A^T K A`` from one vmapped ``jax.jvp`` of the
        positions, the velocity terms from one second-order ``jax.jvp`` of the positions along ``q'`` and a vmapped
        ``jax.jvp`` of the rotation rates (the same equations as ``jax.jacfwd``/``jax.grad`` of ``T``, without
        differentiating ``T`` twice). ``dU/dq`` is chained through the constraint's ``q``-Jacobian; the
        non-conservative forces enter through their power, ``Q = dP/dq'``. With a flexible track, the massless
        deflections obey ``dT/dd - dU/dd + Q_d = 0`` ((45,1d) with ``e_ij + e*_ij = +- d_i``), an equation for
        ``d'`` (in ``Q_d``, through the creep and damper forces) solved by Newton's method before ``q''``.
        """
        veh = self.contact_vehicle
        n, r0, nq = self.n_wheelsets, veh.rolling_radius, self.n_coordinates
        d = jnp.zeros(n, dtype=q.dtype) if d is None else d
        x = self._x(q, d)
        nx = x.shape[0]
        jet = self.contact_jet(q, d)
        w_i, phi_i, y, geo = self.constraint(q, jet, d)
        P_d, Wd, Phid, Yd, Ed, (Sx, Sy) = self._rate_maps(x, jet)
        # potential energy, chained through w_i(x), phi_i(x), y_i(x); the track springs directly on d
        Uq, Uw, Uphi, Uy, Ud = jax.grad(self.frame_potential, argnums=(0, 1, 2, 3, 4))(self._q5(q), w_i, phi_i, y, d)
        dU_dx = jnp.zeros(nx).at[1:6].set(Uq) + Wd @ Uw + Phid @ Uphi + Yd @ Uy
        if self.flexible_track:
            dU_dx = dU_dx.at[nq:].add(Ud)
        # damper and creep forces (creep at u/s' with the quasi-static normal forces, as the first-order model)
        maps = (Ed, Sx, Sy)
        contact = contact_forces(self, q, qd, w_i, phi_i, geo, maps, coefficients)
        if self.flexible_track:
            # (45,1d): dT/dd - dU/dd + Q_d(d') = 0; Q_d depends on d_i' only through wheelset i (diagonal Jacobian)
            T_d = jax.vmap(lambda ek: jax.jvp(lambda xx: self._T(xx, qd, jet), (x,), (ek,))[1])(
                jnp.eye(nx, dtype=x.dtype)[nq:])
            static = T_d - dU_dx[nq:]

            def resid(dd):
                xd = jnp.concatenate([qd, dd])
                return generalized_forces(maps, *contact(xd)[:3])[nq:] + static

            dd = track_rates(resid, n, q.dtype)
            xd = jnp.concatenate([qd, dd])
        else:
            dd, xd = jnp.zeros(0, dtype=q.dtype), qd
        out = contact(xd)
        fd, Tx, Ty, N, u_x, u_y, ed = out
        Q_nc = generalized_forces(maps, fd, Tx, Ty)
        M, h = self._inertia_terms(x, xd, jet, P_d)
        # drive/brake torques between wheelsets and body; buffer force on s
        Mt = _value(self.torque, t)
        L = _value(self.buffer_force, t)
        Q_drive = jnp.zeros(nq).at[0].set(jnp.sum(Mt) / r0 + L).at[5].set(jnp.sum(Mt)).at[6:].set(-Mt)
        Q_damp = -jnp.einsum("kij,ij->k", Ed, fd)
        powers = dict(dampers=Q_damp @ xd, creep=-jnp.sum(Tx * u_x + Ty * u_y), drive=Q_drive @ qd)
        wheel = wr.ContactForces(contact=wr.wheel_contacts(geo), N=N, Tx=Tx, Ty=Ty, nu_x=u_x / qd[0], nu_y=u_y / qd[0])
        F = -h - dU_dx[:nq] + Q_nc[:nq] + Q_drive
        if self.hold_speed:  # s'' prescribed; the traction L is the multiplier of the s equation
            e0 = jnp.zeros_like(F).at[0].set(1.0)
            qdd = jnp.linalg.solve(M.at[0].set(e0), F.at[0].set(as_array(acceleration)))
            L = M[0] @ qdd - F[0]
            powers = dict(powers, traction=L * qd[0])
        else:
            qdd = jnp.linalg.solve(M, F)
            powers = dict(powers, traction=jnp.zeros(()))
        return qdd, L, powers, wheel, dd

    def _at(self, t, y, args):
        args = as_solver_args(args)
        q, qd = self.coordinates(t, y, args)
        return q, qd, self.accelerations(t, q, qd, args.acceleration, args.creep_coefficients,
                                         self.track_deflections(y))

    def vector_field(self, t, y, args):
        """``dy/dT`` (the state is described in the module docstring); ``args`` from :meth:`solver_args`:
        ``(V0, dV/dT)`` [m/s, m/s^2], optionally with the creep coefficients."""
        args = as_solver_args(args)
        q, qd, (qdd, *_, dd) = self._at(t, y, args)
        return jnp.concatenate([qd.at[0].add(-args.speed_at(t)), qdd.at[0].add(-args.acceleration), dd])

    __call__ = vector_field

    def power(self, t, y, args) -> Array:
        """Power of the non-conservative forces [W]: dampers, creep, torques, traction; ``= d(T + U)/dT``."""
        return sum(self.power_terms(t, y, args).values())

    def power_terms(self, t, y, args) -> dict:
        """The powers [W] by source: ``dampers``, ``creep``, ``drive`` (torques and buffer force), ``traction``."""
        return self._at(t, y, args)[2][2]

    def diagnostics(self, t, y, args) -> Diagnostics:
        """Wheel forces, ``Y/Q``, creepages, the traction ``L`` and the body's lateral acceleration at one state."""
        q, _, (qdd, L, _, wheel, _) = self._at(t, y, args)
        veh = self.vehicle
        acc = qdd[1] + veh.cg_height * qdd[2] + veh.body_cg_offset * qdd[3]
        return wr.rail_diagnostics(wheel, self.shifts(q, self.track_deflections(y)), acc, solved_traction=L)

    def forward_speed(self, t, y, args) -> Array:
        """``s'`` [m/s]: the held ``V0 + a T`` with ``traction="hold"``, else the free speed of the motion."""
        return self.coordinates(t, y, args)[1][0]

    def lateral_shifts(self, t, y, args) -> Array:
        return self.shifts(self.coordinates(t, y, args)[0], self.track_deflections(y))

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """A state from a lateral offset [m] (report sign: to the right), yaw [rad] and lateral rate [m/s]; the
        speed is ``V0`` of ``solver_args`` (the state holds deviations from the reference motion).

        Raises ValueError (concrete inputs) for an offset beyond the flange clearance + 10 mm or a yaw above
        0.05 rad.
        """
        y0, ps = as_array(y0_lateral), as_array(yaw)
        require_start(y0, ps, self.flange_clearance)
        nq = self.n_coordinates
        return (jnp.zeros(2 * nq + self.n_track).at[1].set(y0).at[3].set(ps)
                .at[nq + 1].set(as_array(lateral_velocity)))

    def is_possible_state(self, y) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, frame yaw below 0.05 rad."""
        return within_rails(self, y, yaws=y[3])

    def check_options(self) -> None:
        """The torques and the buffer force must be finite, besides the rigid frame's rule."""
        super().check_options()
        if not callable(self.torque):
            require(jnp.all(jnp.isfinite(self.torque)), "SecondOrderModel: torque must be finite [N m]",
                    got=self.torque)
        if not callable(self.buffer_force):
            require(jnp.isfinite(self.buffer_force), "SecondOrderModel: traction (buffer force) must be finite "
                    "[N]", got=self.buffer_force)
