"""Level L4: the first-order nonlinear model of de Pater's report, sections 51-52, equations (52,8a/b).

A single rigid frame on ``n`` rigidly guided wheelsets, linear springs and viscous dampers between frame and axle
boxes, and the *nonlinear* wheel-rail contact: geometry from the profiles (331), normal forces from the wheelset
equilibrium, creep forces from any creep law (46). Physical units (SI), physical time ``T`` [s], speed ``V``
[m/s]. The model is a pure vector field ``(t, y, args) -> dy/dt`` for diffrax.

Coordinates (report frame, docs/theory.md §0: ``x`` forward, ``y`` to the **right**, ``z`` **down**; Table I)::

    q = (v, phi, psi, w, chi)      frame lateral [m], body roll [rad], yaw [rad], body vertical [m], pitch [rad]
    y = (q, dq/dT [, d])           state; ``d`` (n,) track lateral deflections [m], only with finite ``c_r``

Wheelset ``i`` follows the frame laterally and in yaw, ``v_i = v + a_i psi`` (32,7b); its roll ``phi_i`` and
vertical position ``w_i`` are *not* free: they follow the contact geometry of the lateral shift relative to the
track, ``y_i = -(v_i - d_i) - alignment(s + a_i)`` (geometry convention, positive to the left; docs/theory.md §0),
``phi_i = roll(y_i) + cross_level``, ``w_i = -height(y_i) + level``.

Equations (how (52,8a/b) are written here)
------------------------------------------
The frame obeys Lagrange's equations with the constant mass matrix of (52,8)::

    M qdd = -dU/dq - (de/dq)^T (k/2) de/dT + Q_creep + Q_gyro + Q_flange

- ``M``: ``[[G/g, G_o h/g, 0], [G_o h/g, I_x, -I_xz], [0, -I_xz, I_z]]`` (lateral, (44,5)) and ``diag(G_o/g, I_y*)``
  (vertical/pitch, (52,6)).
- ``U``: potential energy (52, after (10)): the springs ``sum_ij (c_i/4) (e_ij + s_i)^2`` with the spring deflection
  ``e_ij = w - a_i chi - w_i +- b_i (phi - phi_i)`` (upper sign right spring) and the static preload ``c_i s_i =
  2 Q_oi - G_i``; gravity ``-G_o (w - a_o chi) - G_o h (phi^2 + chi^2)/2 - G_o a_o phi psi - sum G_i w_i``. Because
  ``w_i`` and ``phi_i`` are the functions of ``v_i`` given by the contact geometry, ``-dU/dv`` contains the
  lateral resultant of the normal contact forces (the gravitational stiffness ``C`` of (54,21)) *exactly*: by
  virtual work the normal forces do no work along the constraint, which is the report's remark that the contact
  restoring forces are monogenic ("derivable from a potential", 52).
- dampers: Rayleigh function ``sum_ij (k_i/4) (de_ij/dT)^2``.
- ``Q_creep``: the creep forces ``T_x, T_y`` of every contact (from the creep law at the creepages (46,13),
  signs of docs/theory.md §4) projected on the frame coordinates by virtual work, with the wheelset quasi-static
  in roll and heave: per axle ``F_i = F_y^T + F_z^T dw_i/dv_i + M_x^T dphi_i/dv_i`` on ``v_i`` and the yaw moment
  ``b_1 T_x1 - b_2 T_x2`` ((52,8b) third line).
- normal forces ``N_i1, N_i2``: the wheelset's vertical and roll equilibrium ((52,8b) fourth line with the
  vertical one of (52,8a)) solved for the two unknowns at the actual contact points and angles, with the creep
  forces and the suspension (spring and damper) forces; two fixed-point passes (creep depends on ``N``).
- ``Y_ij = +-N_ij sin gamma_ij + T_yij cos gamma_ij``, ``Q_ij = N_ij cos gamma_ij -+ T_yij sin gamma_ij`` (51,2b):
  forces of the wheel on the rail (the report's sign: ``-sum Y`` acts on the vehicle).
- gyroscopic terms (optional, dropped by the report at first order): the spin ``V/r`` of each wheelset gives the
  roll moment ``-I_yi (V/r) dpsi/dT`` on the wheelset and the yaw moment ``+I_yi (V/r) dphi_i/dT`` on the frame
  (power-neutral).
- flange: where the profiles have flanges their contact table carries the flange contact; in addition (and, for
  flangeless circular profiles, instead) a deadband spring ``k_f (|y_i| - sigma_f)_+`` acts laterally on the
  wheelset beyond the clearance ``sigma_f`` (default ``Vehicle.half_clearance``), documented as a *simple study*
  flange model; it is conservative (part of ``U``).
- spin perturbation ``chi_i`` (52,8a): not integrated. The wheelsets roll freely: per axle the common longitudinal
  creepage offset that makes ``T_x1 + T_x2 = 0`` (no drive torque, massless spin) is found by one Newton step. At
  first order it is zero (54,23a decouples); integrating ``chi_i`` would add a ~1 ms relaxation (stiff).
- constant speed: the traction needed, (52,10), is reported by :meth:`FirstOrderModel.diagnostics`
  (``traction``); with free-rolling wheelsets (``M_i = 0``) it is ``L_1 + L_2``.
- finite track lateral stiffness ``c_r`` (massless rail spring, (52,8b) last line ``c_r d_i = Y_i1 + Y_i2``): the
  ``d_i`` are algebraic in the report; since the creep forces depend on ``dd_i/dT`` (the rail moves under the
  wheel) the relation is a first-order ODE for ``d_i``: ``dd_i/dT`` solves ``c_r d_i = Y_i(dd_i/dT)`` by three
  Newton steps (a massless spring in series with the creep "damper"; relaxation time ``~ f_y/(V c_r)``). The
  state carries the ``d_i`` when ``flexible_track=True`` (a static option); ``c_r = inf`` then gives ``d_i = 0``.

No stale copies: everything the model needs from the vehicle (the default circular geometry, the flange clearance,
the default creep law's friction, the creep patch) is derived from ``model.vehicle`` when the model is evaluated,
so ``eqx.tree_at``, :func:`jaxrail.set_param` and :func:`jaxrail.sweep` on any vehicle field give the same result
as building the model anew with that value.

The wheel-rail force formulas (creepages (46,13), normal forces, free rolling, (51,2b), (52,10)) are the named
functions of :mod:`jaxrail.models.wheel_rail`.

Approximations, all of the first-order theory or documented choices: wheelset roll and heave inertia neglected
(``I_i phi_i''`` and ``(G_i/g) w_i''`` are ``O(gamma0^2)`` in the kinetic energy); nominal longitudinal arm
``b`` for the spin-creepage ``b psi'/V``; the flange spring acts at the wheelset centre (no roll moment); creep
patch circular by default (the ``kappa`` of :func:`jaxrail.dimensionless`) or a Hertz ellipse of fixed shape scaled
as ``N^{1/3}``.

Consistency (tested): linearized with ``c_r = inf`` it reproduces (54,23b) (``lambda W/ell``) to ``O(gamma0)``.
"""

from __future__ import annotations

from typing import Literal

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..contact import AbstractCreepLaw, Chartet
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, host, is_concrete, require
from ..geometry.wheelset import AbstractWheelsetGeometry, CircularGeometry
from ..vehicle import GRAVITY, Vehicle, frame_inertias
from . import wheel_rail as wr
from .wheel_rail import nadal_limit
from .base import AbstractVehicleModel, Diagnostics, within_rails

__all__ = ["FirstOrderModel", "Diagnostics", "nadal_limit", "frame_potential", "frame_deflections"]


_STATE = ("v", "phi", "psi", "w", "chi")


class FirstOrderModel(AbstractVehicleModel):
    """The first-order nonlinear vehicle model (52,8a/b) as a diffrax vector field (see the module docstring).

    Args:
        vehicle: the :class:`jaxrail.Vehicle` (SI); every field is an array leaf (sweepable).
        creep: a creep law (:class:`jaxrail.contact.AbstractCreepLaw`); default (``None``)
            ``Chartet(mu=vehicle.friction)`` as the report (46,19), built from the vehicle at evaluation.
        geometry: an :class:`jaxrail.geometry.AbstractWheelsetGeometry`; default (``None``) the closed-form
            circular profiles of the vehicle's ``gamma0, rho0, rho0*, b, r`` (:class:`CircularGeometry`), built
            from the vehicle at evaluation.
        track: a track input (:mod:`jaxrail.track`), default the perfect track; evaluated at ``s = s(T) + a_i``.
        flange_stiffness: deadband flange spring ``k_f`` [N/m] (default 2e7; 0 switches it off).
        flange_clearance: its clearance ``sigma_f`` [m] (default ``None``: ``vehicle.half_clearance``).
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

    vehicle: Vehicle
    creep: AbstractCreepLaw | None
    geometry: AbstractWheelsetGeometry | None
    track: eqx.Module
    flange_stiffness: Array
    clearance: Array | None
    creep_scale: Array
    gyroscopic: bool = eqx.field(static=True)
    spin_creep: bool = eqx.field(static=True)
    patch: str = eqx.field(static=True)
    flexible_track: bool = eqx.field(static=True)

    def __init__(self, vehicle: Vehicle, creep: AbstractCreepLaw | None = None, *,
                 geometry: AbstractWheelsetGeometry | None = None, track=None,
                 flange_stiffness: ArrayLike = 2.0e7, flange_clearance: ArrayLike | None = None,
                 creep_scale: ArrayLike = 1.0, gyroscopic: bool = False, spin_creep: bool = False,
                 patch: Literal["circular", "hertz"] = "circular", flexible_track: bool | None = None):
        if not isinstance(vehicle, Vehicle):
            raise ValueError(f"FirstOrderModel: vehicle must be a jaxrail.Vehicle, got {type(vehicle).__name__}.")
        if creep is not None and not isinstance(creep, AbstractCreepLaw):
            raise ValueError("FirstOrderModel: creep must be a creep law (jaxrail.contact.AbstractCreepLaw), got "
                             f"{type(creep).__name__}.")
        if patch not in ("circular", "hertz"):
            raise ValueError(f"FirstOrderModel: patch must be 'circular' or 'hertz', got {patch!r}.")
        if geometry is not None and not isinstance(geometry, AbstractWheelsetGeometry):
            raise ValueError("FirstOrderModel: geometry must be a CircularGeometry or TabulatedGeometry.")
        if track is None:
            from ..track import PerfectTrack

            track = PerfectTrack()
        if not callable(track):
            raise ValueError("FirstOrderModel: track must be a track input, track(s) -> (alignment, level, "
                             "cross_level).")
        cr = vehicle.track_lateral_stiffness
        if flexible_track is None:
            if not is_concrete(cr):
                raise ValueError("FirstOrderModel: the vehicle is traced, so whether its track is flexible cannot "
                                 "be read from track_lateral_stiffness; pass flexible_track=True or False.")
            flexible_track = bool(np.all(np.isfinite(np.asarray(cr))))
        self.vehicle = vehicle
        self.creep = creep
        self.geometry = geometry
        self.track = track
        self.flange_stiffness = as_array(flange_stiffness)
        self.clearance = None if flange_clearance is None else as_array(flange_clearance)
        self.creep_scale = as_array(creep_scale)
        self.gyroscopic = bool(gyroscopic)
        self.spin_creep = bool(spin_creep)
        self.patch = patch
        self.flexible_track = bool(flexible_track)

    def __check_init__(self):
        require(self.flange_stiffness >= 0, "FirstOrderModel: flange_stiffness must be >= 0 [N/m]",
                got=self.flange_stiffness)
        require(self.flange_clearance > 0, "FirstOrderModel: flange_clearance must be > 0 [m]",
                got=self.flange_clearance)
        require(self.creep_scale >= 0, "FirstOrderModel: creep_scale must be >= 0", got=self.creep_scale)
        if not self.flexible_track:
            require(jnp.isinf(self.vehicle.track_lateral_stiffness), "FirstOrderModel: flexible_track=False "
                    "needs a rigid track (track_lateral_stiffness = inf); pass flexible_track=True for a finite "
                    "track_lateral_stiffness", got=self.vehicle.track_lateral_stiffness)
        if self.geometry is None:
            require(jnp.isfinite(self.vehicle.rho0_wheel), "FirstOrderModel: the default circular geometry needs a "
                    "finite rho0_wheel (a hollow tread); for a cone pass geometry=jr.TabulatedGeometry.from_profiles"
                    "(...)", got=self.vehicle.rho0_wheel)

    # -- what is derived from the vehicle at evaluation ---------------------------------------------------------
    @property
    def creep_law(self) -> AbstractCreepLaw:
        """The creep law in use: ``creep``, or Chartet's law (46,19) with the vehicle's friction."""
        return Chartet(mu=self.vehicle.friction) if self.creep is None else self.creep

    @property
    def contact_geometry(self) -> AbstractWheelsetGeometry:
        """The wheelset geometry in use: ``geometry``, or the vehicle's circular profiles."""
        return CircularGeometry.from_vehicle(self.vehicle) if self.geometry is None else self.geometry

    @property
    def flange_clearance(self) -> Array:
        return self.vehicle.half_clearance if self.clearance is None else self.clearance

    # -- the contract's layout ----------------------------------------------------------------------------------
    @property
    def n_axles(self) -> int:
        return self.vehicle.n_axles

    @property
    def n_wheelsets(self) -> int:
        return self.vehicle.n_axles

    @property
    def state_names(self) -> tuple[str, ...]:
        d = tuple(f"d_{i}" for i in range(self.n_axles)) if self.flexible_track else ()
        return _STATE + tuple(f"{x}_dot" for x in _STATE) + d

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        return (0, 1, 2, 5, 6, 7) + tuple(range(10, self.n_state))

    @property
    def max_step(self) -> float:
        from ..track import PerfectTrack

        return float("inf") if isinstance(self.track, PerfectTrack) else 0.01

    def mass_matrix(self) -> Array:
        """The 5x5 mass matrix of ``q = (v, phi, psi, w, chi)`` (44,5), (52,6), (52,8) [kg, kg m, kg m^2]."""
        f = frame_inertias(self.vehicle)
        z = jnp.zeros(())
        return jnp.array([[f.mass, f.body_mass_height, z, z, z], [f.body_mass_height, f.roll, -f.roll_yaw, z, z],
                          [z, -f.roll_yaw, f.yaw, z, z], [z, z, z, self.vehicle.body_mass, z],
                          [z, z, z, z, f.pitch_reduced]])

    # -- kinematics ---------------------------------------------------------------------------------------------
    def _axles(self, geometry, q, d, s, qd=None, ddot=None, V=None):
        """Per-axle shift ``y_i`` (geometry sign), geometry array and the slope of its height and roll, ``w_i``,
        ``phi_i`` and rates (:func:`jaxrail.models.wheel_rail.axle_kinematics`; rates zero when ``qd`` is None).

        Returns ``(y, geo, dgeo, w_i, phi_i, yd, wd_i, phid_i)``.
        """
        a = self.vehicle.axle_positions
        lateral = q[0] + a * q[2] - d
        if qd is None:
            return wr.axle_kinematics(geometry, self.track, s, a, lateral, jnp.zeros_like(lateral), jnp.zeros(()))
        return wr.axle_kinematics(geometry, self.track, s, a, lateral, qd[0] + a * qd[2] - ddot, V)

    def _deflections_from(self, q, w_i, phi_i):
        """Spring deflections ``e_ij`` (n, 2), column 0 the right spring (upper sign), 1 the left."""
        return frame_deflections(self.vehicle, q, w_i, phi_i)

    def _U(self, q, w_i, phi_i, y, d):
        U = frame_potential(self.vehicle, q, w_i, phi_i, y, self.flange_stiffness, self.flange_clearance)
        if self.flexible_track:
            cr, rigid = self._track_stiffness()
            U = U + jnp.where(rigid, 0.0, 0.5 * jnp.sum(cr * d**2))
        return U

    def _track_stiffness(self):
        """``(c_r with inf replaced by 1, rigid mask)`` (double-``where``: finite values and gradients)."""
        cr = self.vehicle.track_lateral_stiffness
        rigid = jnp.isinf(cr)
        return jnp.where(rigid, 1.0, cr), rigid

    def _split(self, t, state, args):
        V0, acc = args[0], args[1]
        q, qd = state[:5], state[5:10]
        d = state[10:] if self.flexible_track else jnp.zeros(self.n_axles)
        return q, qd, d, V0 * t + 0.5 * acc * t**2, V0 + acc * t

    def potential_energy(self, q, d, s) -> Array:
        """Potential energy ``U`` [J] (springs with preload, gravity, flange spring, track spring); see module doc."""
        y, _, _, w_i, phi_i, *_ = self._axles(self.contact_geometry, q, d, s)
        return self._U(q, w_i, phi_i, y, d)

    def lateral_shifts(self, t, state, args) -> Array:
        q, _, d, s, _ = self._split(t, state, args)
        al = self.track(s + self.vehicle.axle_positions)[0]
        return -(q[0] + self.vehicle.axle_positions * q[2] - d) - al

    # -- forces -------------------------------------------------------------------------------------------------
    def forces(self, t, state, speed, coefficients=None):
        """Everything the vector field needs at ``(t, state)``; ``speed = (V0, dV/dT)`` [m/s, m/s^2];
        ``coefficients`` Kalker's coefficients of the creep patch (3,) when precomputed (:meth:`solver_args`).

        Returns ``(generalized_force (5,), ddot_d (n,) or None, Diagnostics)``.
        """
        q, qd, d, s, V = self._split(t, state, speed)
        law, geometry = self.creep_law, self.contact_geometry
        patch_at = wr.creep_patch(self.vehicle, self.patch, coefficients)  # N -> ContactPatch
        ddot = (self._track_rate(law, geometry, patch_at, q, qd, d, s, V) if self.flexible_track
                else jnp.zeros(self.n_axles))
        Qgen, diag = self._generalized(law, geometry, patch_at, q, qd, d, ddot, s, V)
        return Qgen, (ddot if self.flexible_track else None), diag

    def _track_rate(self, law, geometry, patch_at, q, qd, d, s, V):
        """``dd_i/dT`` such that ``c_r d_i = H_i`` (massless track spring), three Newton steps; 0 where rigid."""
        cr, rigid = self._track_stiffness()

        def resid(dd):
            _, diag = self._generalized(law, geometry, patch_at, q, qd, d, dd, s, V)
            return diag.H - cr * d

        def newton(_, dd):
            r, dr = jax.jvp(resid, (dd,), (jnp.ones_like(dd),))  # H_i depends on dd_i only: dr is the diagonal
            dr = jnp.where(dr < -1.0, dr, -1.0)  # H decreases with dd (creep damping); keep the step finite
            return dd - r / dr

        return jnp.where(rigid, 0.0, jax.lax.fori_loop(0, 3, newton, jnp.zeros_like(d)))

    def _generalized(self, law, geometry, patch_at, q, qd, d, ddot, s, V):
        veh, g = self.vehicle, GRAVITY
        a, n = veh.axle_positions, self.n_axles
        r0 = veh.rolling_radius
        Gi = g * veh.wheelset_mass
        pre = 2 * veh.wheel_loads - Gi
        ci, ki, bi = veh.spring_rate, veh.damper_rate, veh.suspension_half_track
        psi, psid = q[2], qd[2]

        y, geo, dgeo, w_i, phi_i, yd, wd_i, phid_i = self._axles(geometry, q, d, s, qd, ddot, V)
        e = self._deflections_from(q, w_i, phi_i)
        ed = self._deflections_from(qd, wd_i, phid_i)  # linear in its arguments
        dw_dv = dgeo[:, 0]  # w_i = -height(y), y = -v_i + ...  => dw_i/dv_i = +height'
        dphi_dv = -dgeo[:, 1]
        fd = 0.5 * ki[:, None] * ed  # damper forces (n, 2)

        # conservative part -dU/dq, chained through the constraint w_i(v_i), phi_i(v_i), y_i(v_i) (exact gradient
        # of the same U as potential_energy: the normal contact forces enter exactly), and the dampers' Rayleigh
        # force -(de/dq)^T (k/2) de/dT, chained the same way
        Uq, Uw, Uphi, Uy = jax.grad(self._U, argnums=(0, 1, 2, 3))(q, w_i, phi_i, y, d)
        Rq, Rw, Rphi = jax.vjp(lambda q_, w_, p_: self._deflections_from(q_, w_, p_), q, w_i, phi_i)[1](fd)
        per_axle = (Uw + Rw) * dw_dv + (Uphi + Rphi) * dphi_dv - Uy  # d(U)/dv_i through the axle, + damping
        U_grad = (Uq + Rq).at[0].add(jnp.sum(per_axle)).at[2].add(jnp.sum(a * per_axle))

        # suspension forces on the axle (downward positive) and roll moment (right side down positive)
        F_spring = 0.5 * ci[:, None] * e + 0.5 * pre[:, None] + fd  # (n, 2): right, left
        Fz_s = jnp.sum(F_spring, axis=-1)
        Mx_s = bi * (F_spring[:, 0] - F_spring[:, 1])
        spin_rate = veh.wheelset_spin_inertia * V / r0
        Mx_gyro = -spin_rate * psid if self.gyroscopic else jnp.zeros(n)

        # creepages, free rolling and the creep and normal forces (contact geometry in the report's indices:
        # column 0 right (1), column 1 left (2))
        load = Gi + Fz_s
        c = wr.contact_forces(law, patch_at, self.creep_scale, geo, load, Mx_s + Mx_gyro, qd[0] + a * psid,
                              jnp.full(n, psid), jnp.full(n, psi), ddot, phid_i, wd_i, veh.contact_half_distance, r0,
                              V, spin_creep=self.spin_creep)
        gam, rad, N, Tx, Ty, FzT, MxT = c["gam"], c["rad"], c["N"], c["Tx"], c["Ty"], c["FzT"], c["MxT"]
        nu_x, nu_y, FyT, Mz = c["nu_x"], c["nu_y"], c["FyT"], c["Mz"]

        # creep generalized forces (virtual work, wheelset quasi-static in roll and heave)
        F_axle = FyT + FzT * dw_dv + (MxT + Mx_gyro) * dphi_dv
        Q_creep = jnp.zeros(5).at[0].set(jnp.sum(F_axle)).at[2].set(jnp.sum(a * F_axle + Mz))
        if self.gyroscopic:  # Mx_gyro's share through dphi_dv is in F_axle; the frame's yaw moment:
            Q_creep = Q_creep.at[2].add(jnp.sum(spin_rate * phid_i))
        Qgen = -U_grad + Q_creep

        # diagnostics: forces on the rail (51,2b), flange spring added to the flanging wheel's Y
        Y, Qv = wr.rail_forces(N, Ty, gam)
        Ff = self.flange_stiffness * _ramp(jnp.abs(y) - self.flange_clearance)
        # the wheelset moving right (y < 0) flanges on the right rail (column 0) and pushes it to the right (+)
        Y = Y + jnp.stack([jnp.where(y < 0, Ff, 0.0), jnp.where(y > 0, -Ff, 0.0)], axis=-1)
        YQ = jnp.maximum(Y[:, 0] / Qv[:, 0], -Y[:, 1] / Qv[:, 1])
        # track-shifting force from the virtual-work resultant (consistent with the dynamics)
        FyN = (load + FzT) * dw_dv + (Mx_s + MxT + Mx_gyro) * dphi_dv
        H = -(FyN + FyT) + jnp.where(y < 0, Ff, -Ff)
        L = wr.traction(Tx, Y, Qv, rad, gam, jnp.full(n, psi), r0)
        diag = Diagnostics(y=y, YQ=YQ, lateral_acceleration=jnp.zeros(()), traction=L, N=N, Tx=Tx, Ty=Ty, Y=Y,
                           Q=Qv, H=H, creepage_x=nu_x, creepage_y=nu_y, flange=Ff)
        return Qgen, diag

    # -- vector field -------------------------------------------------------------------------------------------
    def inverse_mass_matrix(self) -> Array:
        """``M^-1`` (5x5), computed once per solve and passed to :meth:`vector_field` through ``args``."""
        return jnp.linalg.inv(self.mass_matrix())

    def solver_args(self, speed, acceleration=0.0):
        """``(V0, dV/dT, M^-1, C)``: the inverse mass matrix and Kalker's coefficients ``C`` (3,) of the creep patch
        once per solve, not per evaluation (they depend on the vehicle only)."""
        coefficients = wr.creep_coefficients(self.vehicle, self.patch)
        return as_array(speed), as_array(acceleration), self.inverse_mass_matrix(), coefficients

    def vector_field(self, t, state, args):
        """``dy/dT`` for diffrax: ``args = (V0, dV/dT)`` [m/s, m/s^2], optionally with ``M^-1`` and the creep
        coefficients (:meth:`solver_args`); ``V = V0 + T dV/dT``."""
        Qgen, ddot, _ = self.forces(t, state, args[:2], args[3] if len(args) > 3 else None)
        Minv = args[2] if len(args) > 2 else self.inverse_mass_matrix()
        out = [state[5:10], Minv @ Qgen]
        if self.flexible_track:
            out.append(ddot)
        else:  # a finite c_r on a rigid-track model: NaN (a sweep marks the point) rather than a silent rigid track
            out[1] = jnp.where(jnp.all(jnp.isinf(self.vehicle.track_lateral_stiffness)), out[1], jnp.nan)
        return jnp.concatenate(out)

    __call__ = vector_field

    def diagnostics(self, t, state, args) -> Diagnostics:
        """Wheel forces, Y/Q, creepages, traction (52,10) and body lateral acceleration at one state."""
        Qgen, _, diag = self.forces(t, state, args[:2], args[3] if len(args) > 3 else None)
        Minv = args[2] if len(args) > 2 else self.inverse_mass_matrix()
        qdd = Minv @ Qgen
        acc = qdd[0] + self.vehicle.cg_height * qdd[1] + self.vehicle.body_cg_offset * qdd[2]
        return eqx.tree_at(lambda x: x.lateral_acceleration, diag, acc)

    def energy(self, state, t=0.0, speed=(0.0, 0.0)) -> Array:
        """Mechanical energy ``E = qd^T M qd / 2 + U`` [J] (conserved without dampers and creep)."""
        q, qd, d, s, _ = self._split(t, state, speed)
        return 0.5 * qd @ self.mass_matrix() @ qd + self.potential_energy(q, d, s)

    # -- states -------------------------------------------------------------------------------------------------
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0, lateral_velocity: ArrayLike = 0.0):
        """State vector from an initial lateral offset [m] (report sign: to the right), yaw [rad], lateral rate.

        Raises ValueError (concrete inputs) for an impossible initial state: an offset beyond the flange clearance
        plus 10 mm or a yaw above 0.05 rad (the wheelsets would be off the rails).
        """
        y0, ps = as_array(y0_lateral), as_array(yaw)
        require(jnp.isfinite(y0) & (jnp.abs(y0) < self.flange_clearance + 0.010),
                f"initial lateral offset {y0} m is impossible: beyond the flange clearance "
                f"{self.flange_clearance} m + 10 mm (the wheelsets would be off the rails).")
        require(jnp.isfinite(ps) & (jnp.abs(ps) < 0.05), f"initial yaw {ps} rad is impossible (|yaw| < 0.05 rad).")
        x = jnp.zeros(self.n_state)
        return x.at[0].set(y0).at[2].set(ps).at[5].set(as_array(lateral_velocity))

    def is_possible_state(self, state) -> Array:
        """Finite, wheelsets within 10 mm beyond the flange clearance, and frame yaw below 0.05 rad."""
        speed = (jnp.ones(()), jnp.zeros(()))  # the shifts need no more of solver_args
        return within_rails(self, state, speed) & (jnp.abs(state[2]) < 0.05)

    def check(self) -> None:
        """Raise ``ValueError`` for physically impossible parameters (every element of a batched model)."""
        if not is_concrete(self):
            return
        veh = host(self.vehicle)
        for name in ("body_mass", "body_roll_inertia", "body_yaw_inertia", "body_pitch_inertia", "wheelset_mass",
                     "wheelset_yaw_inertia", "spring_rate", "suspension_half_track", "contact_half_distance",
                     "rolling_radius", "rho0", "wheel_loads", "track_lateral_stiffness", "young_modulus"):
            x = getattr(veh, name)
            require(x > 0, f"{name} must be > 0 everywhere (SI units): a negative or zero stiffness, mass or load "
                    "is not physical", got=x)
        require(veh.damper_rate >= 0, "damper_rate must be >= 0 [N s/m]", got=veh.damper_rate)
        require(veh.rho0_wheel > veh.rho0, "rho0_wheel must exceed rho0 (conformal hollow tread)")
        require(host(self.flange_stiffness) >= 0, "flange_stiffness must be >= 0 [N/m]", got=self.flange_stiffness)
        if not self.flexible_track:
            require(np.isinf(veh.track_lateral_stiffness), "flexible_track=False needs track_lateral_stiffness = "
                    "inf; build the model with flexible_track=True", got=veh.track_lateral_stiffness)


def frame_deflections(vehicle, q, w_i, phi_i):
    """Deflections ``e_ij = w - a_i chi - w_i +- b_i (phi - phi_i)`` (n, 2) of the vertical springs between the
    frame at ``q = (v, phi, psi, w, chi)`` and its axles (column 0 the right spring) [m]; linear in its arguments."""
    phi, w, chi = q[1], q[3], q[4]
    return wr.spring_deflections(w - vehicle.axle_positions * chi, phi, w_i, phi_i, vehicle.suspension_half_track)


def frame_potential(vehicle, q, w_i, phi_i, y, flange_stiffness, flange_clearance):
    """Potential energy [J] of a :class:`jaxrail.Vehicle` frame at ``q`` on axles at heave ``w_i`` and roll
    ``phi_i`` (the module docstring's ``U`` on a rigid track): the vertical springs with their preload, gravity,
    and the deadband flange spring ``k_f (|y_i| - sigma_f)_+^2 / 2`` of the shifts ``y_i``."""
    veh, g = vehicle, GRAVITY
    v, phi, psi, w, chi = q
    Go, Gi = g * veh.body_mass, g * veh.wheelset_mass
    pre = 2 * veh.wheel_loads - Gi  # spring preload per axle [N]
    e = frame_deflections(veh, q, w_i, phi_i)
    U_spring = jnp.sum(0.25 * veh.spring_rate[:, None] * e**2) + jnp.sum(pre * jnp.mean(e, axis=-1))
    U_grav = (-Go * (w - veh.body_cg_offset * chi) - 0.5 * Go * veh.cg_height * (phi**2 + chi**2)
              - Go * veh.body_cg_offset * phi * psi - jnp.sum(Gi * w_i))
    gap = _ramp(jnp.abs(y) - flange_clearance)
    return U_spring + U_grav + 0.5 * flange_stiffness * jnp.sum(gap**2)


def _ramp(x):
    """``max(x, 0)`` (C0; its square is C1, enough for the conservative flange spring)."""
    return jnp.where(x > 0, x, 0.0)
