"""The model contract: what simulation, linearization, critical speeds and sweeps need from a vehicle model.

A concrete model is an ``eqx.Module`` subclass of :class:`AbstractVehicleModel` (in the style of diffrax's
``AbstractTerm``/``AbstractSolver``): its parameters are array leaves (sweepable, differentiable), its options are
static fields, and it provides

- ``state_names`` (the state layout; ``n_state`` follows) and ``n_wheelsets``;
- ``vector_field(t, y, args)``: ``dy/dT`` [SI, per second] for diffrax, with ``args = model.solver_args(V0, a)``,
  a :class:`SolverArgs` (``V = V0 + a T``, m/s and m/s^2, and the constants a model computes once per solve);
- ``initial_state(y0_lateral, yaw, lateral_velocity)`` and ``centred_state()``;
- ``diagnostics(t, y, args)``: a :class:`Diagnostics` (wheelset lateral shifts, wheel forces, ``Y/Q``, body
  lateral acceleration, traction) for saved points;
- ``flange_clearance`` [m] (the default derailment limit is 10 mm beyond it);
- optionally ``lateral_indices`` (the lateral subspace :func:`jaxrail.linearize` returns), ``cyclic_indices``
  (states a limit cycle leaves out of its unknowns: coordinates the rest of the state does not depend on, and
  states held constant), ``lateral_shifts``
  (a cheaper path to the shifts than ``diagnostics``, used by the derailment event), ``energy``, ``check``
  (concrete validation before a solve), ``is_possible_state`` and ``max_step``.

:func:`jaxrail.simulate`, :func:`jaxrail.ensemble`, :func:`jaxrail.linearize`, :func:`jaxrail.linear_critical_speed`,
:func:`jaxrail.bifurcation_diagram`, :func:`jaxrail.ramp_down_critical_speed` and :func:`jaxrail.sweep` use only
this contract: a new model is one new file.

Sign convention of the shifts: ``y_i`` is the lateral displacement of wheelset ``i`` relative to the track,
positive toward the left rail (the contact-geometry convention of :mod:`jaxrail.geometry`).
"""

from __future__ import annotations

import abc
from typing import ClassVar

import equinox as eqx
import jax.numpy as jnp

from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, require

__all__ = ["AbstractVehicleModel", "Diagnostics", "SolverArgs", "as_solver_args", "within_rails", "require_start",
           "START_MARGIN", "START_YAW_LIMIT"]

START_MARGIN = 0.010  #: how far beyond the flange clearance [m] a wheelset may start (and stay: the derail limit)
START_YAW_LIMIT = 0.05  #: largest yaw [rad] of a possible start


class SolverArgs(eqx.Module):
    """The ``args`` of a model's vector field: the prescribed motion and the constants computed once per solve.

    ``speed`` ``V0`` [m/s] and ``acceleration`` ``a`` [m/s^2] give ``V(T) = V0 + a T`` and the distance run
    ``s(T) = V0 T + a T^2 / 2``; ``inverse_mass`` (a constant mass matrix's inverse) and ``creep_coefficients``
    (Kalker's ``C11, C22, C23`` of the creep patch, (3,)) are ``None`` where a model does not precompute them.
    Indexing gives the ``(V0, a)`` pair (``args[0]``, ``args[1]``) for models written against that form.

    Example:
        >>> args = jr.FirstOrderModel(jr.examples.two_axle()).solver_args(30.0)
        >>> args.speed_at(2.0)    # 30 m/s
    """

    speed: Array
    acceleration: Array
    inverse_mass: Array | None = None
    creep_coefficients: Array | None = None

    def speed_at(self, t) -> Array:
        """``V(T) = V0 + a T`` [m/s]."""
        return self.speed + self.acceleration * t

    def distance_at(self, t) -> Array:
        """``s(T) = V0 T + a T^2 / 2`` [m]."""
        return self.speed * t + 0.5 * self.acceleration * t**2

    def __getitem__(self, index):
        return (self.speed, self.acceleration)[index]


def as_solver_args(args) -> SolverArgs:
    """``args`` as a :class:`SolverArgs`: itself, or a ``(V0, a)`` pair [m/s, m/s^2] with nothing precomputed."""
    if isinstance(args, SolverArgs):
        return args
    if len(args) != 2:
        raise ValueError(f"solver args must be a jaxrail.SolverArgs (model.solver_args(V0, a)) or a pair (V0, a), "
                         f"got {len(args)} entries.")
    return SolverArgs(as_array(args[0]), as_array(args[1]))


def require_start(shifts, yaw, clearance, what: str = "initial lateral offset") -> None:
    """Raise ``ValueError`` (concrete values) for a start with a wheelset shift beyond the flange clearance plus
    :data:`START_MARGIN` or a yaw of :data:`START_YAW_LIMIT` or more: the wheelsets would be off the rails."""
    shifts, yaw = as_array(shifts), as_array(yaw)
    require(jnp.all(jnp.isfinite(yaw) & (jnp.abs(yaw) < START_YAW_LIMIT)),
            f"initial yaw {yaw} rad is impossible (|yaw| < {START_YAW_LIMIT} rad).")
    require(jnp.all(jnp.isfinite(shifts) & (jnp.abs(shifts) < clearance + START_MARGIN)),
            f"{what} {shifts} m is impossible: beyond the flange clearance {clearance} m + "
            f"{1000 * START_MARGIN:g} mm (the wheelsets would be off the rails).")


class Diagnostics(eqx.Module):
    """Forces and kinematics at one state (SI); per wheelset ``(n,)`` or per wheel ``(n, 2)`` (column 0 right).

    Required: ``y`` (n,) lateral shift relative to the track [m] (positive left), ``YQ`` (n,) derailment quotient
    of the flanging side, ``lateral_acceleration`` body lateral acceleration [m/s^2], ``traction`` [N] (the force
    that holds the speed, (52,10); ``nan`` where a model does not define it). Optional (``None`` where a model has
    no such quantity): ``N`` normal forces, ``Tx``, ``Ty`` creep forces (on the rail, the report's sign), ``Y``,
    ``Q`` lateral and vertical wheel forces on the rail (51,2b), ``H`` track-shifting force ``Y_1 + Y_2`` per
    axle, ``creepage_x``, ``creepage_y`` (46,13), ``flange`` flange-spring force per axle [N].
    """

    y: Array
    YQ: Array
    lateral_acceleration: Array
    traction: Array
    N: Array | None = None
    Tx: Array | None = None
    Ty: Array | None = None
    Y: Array | None = None
    Q: Array | None = None
    H: Array | None = None
    creepage_x: Array | None = None
    creepage_y: Array | None = None
    flange: Array | None = None


class AbstractVehicleModel(eqx.Module):
    """A vehicle model for simulation and analysis (see the module docstring for the contract)."""

    # -- layout -------------------------------------------------------------------------------------------------
    @property
    @abc.abstractmethod
    def state_names(self) -> tuple[str, ...]:
        """Names of the state components, e.g. ``("v", "phi", "psi", "v_dot", ...)``; fixes ``n_state``."""

    @property
    @abc.abstractmethod
    def n_wheelsets(self) -> int:
        """Number of wheelsets (the length of :attr:`Diagnostics.y`)."""

    @property
    def n_state(self) -> int:
        return len(self.state_names)

    @property
    def lateral_indices(self) -> tuple[int, ...]:
        """State indices of the lateral motion, for :func:`jaxrail.linearize` (default: the whole state)."""
        return tuple(range(self.n_state))

    @property
    def cyclic_indices(self) -> tuple[int, ...]:
        """State indices that a limit cycle leaves out of its unknowns (:func:`jaxrail.limit_cycles`): coordinates
        the rest of the state does not depend on (a distance run, a wheel's rotation angle), which need not come
        back after a period, and states held constant (a prescribed speed). Default: none."""
        return ()

    @property
    def periodic_indices(self) -> tuple[int, ...]:
        """The other state indices (all but :attr:`cyclic_indices`): the unknowns of a limit cycle and of a steady
        state (:func:`jaxrail.equilibrium_branch`)."""
        cyclic = set(self.cyclic_indices)
        return tuple(i for i in range(self.n_state) if i not in cyclic)

    #: ``True`` where the lateral state matrix at the centred state is exactly ``J0 + J1 / V + J2 V`` in the speed
    #: ``V`` (creepages scale with ``1/V``, gyroscopic terms with ``V``, nothing else depends on it): the critical
    #: speed then uses :func:`jaxrail.speed_terms` and the fast crossing search. ``False`` (the default) keeps a
    #: model on the scan of :func:`jaxrail.linearize` at every speed.
    speed_structure: ClassVar[bool] = False

    @property
    @abc.abstractmethod
    def flange_clearance(self) -> Array:
        """Lateral shift [m] at which flange contact begins (the derailment limit is 10 mm beyond it)."""

    @property
    def max_step(self) -> float:
        """Largest solver step [s] the inputs allow (``inf``: no cap; e.g. 0.01 s on an irregular track)."""
        return float("inf")

    # -- dynamics -----------------------------------------------------------------------------------------------
    def solver_args(self, speed: ArrayLike, acceleration: ArrayLike = 0.0) -> SolverArgs:
        """``args`` for :meth:`vector_field` at ``V(T) = speed + acceleration T`` (a :class:`SolverArgs`)."""
        return SolverArgs(as_array(speed), as_array(acceleration))

    @abc.abstractmethod
    def vector_field(self, t, y, args) -> Array:
        """``dy/dT`` (same shape as ``y``) with ``args`` from :meth:`solver_args`."""

    @abc.abstractmethod
    def diagnostics(self, t, y, args) -> Diagnostics:
        """Wheel forces and kinematics at one state (see :class:`Diagnostics`)."""

    def lateral_shifts(self, t, y, args) -> Array:
        """Lateral shift of each wheelset relative to the track [m], positive left; default via diagnostics."""
        return self.diagnostics(t, y, args).y

    def forward_speed(self, t, y, args) -> Array:
        """The vehicle's forward speed [m/s] at ``(t, y)``; default the prescribed ``V(T) = V0 + a T`` of
        :meth:`solver_args` (a model with the forward motion as a coordinate returns its rate)."""
        return as_solver_args(args).speed_at(t)

    def energy(self, t, y, args) -> Array:
        """Mechanical energy [J] where the model defines one."""
        raise NotImplementedError(f"{type(self).__name__} does not define a mechanical energy.")

    # -- states -------------------------------------------------------------------------------------------------
    def centred_state(self) -> Array:
        """The centred equilibrium on the perfect track (default: the zero state)."""
        return jnp.zeros(self.n_state)

    @abc.abstractmethod
    def initial_state(self, y0_lateral: ArrayLike = 0.0, yaw: ArrayLike = 0.0,
                      lateral_velocity: ArrayLike = 0.0) -> Array:
        """A state from an initial lateral offset [m] (report sign: to the right), yaw [rad] and lateral rate [m/s].

        Raises ValueError (concrete inputs) for an impossible start (:func:`require_start`)."""

    def is_possible_state(self, y) -> Array:
        """Whether ``y`` is physically possible: finite, wheelsets within :data:`START_MARGIN` beyond the flange
        clearance.

        Pure (vmappable); :func:`jaxrail.simulate` and :func:`jaxrail.ensemble` refuse a start that is not.
        """
        return within_rails(self, y)

    def check(self) -> None:
        """Raise ``ValueError`` for physically impossible parameters (concrete values; a no-op when traced)."""


def within_rails(model: AbstractVehicleModel, y, args=None, yaws=None) -> Array:
    """Whether the state ``y`` is finite with every wheelset within :data:`START_MARGIN` beyond the flange
    clearance, its shifts taken by ``model.lateral_shifts`` at ``T = 0`` with ``args`` (a :class:`SolverArgs` or
    ``(V0, a)``; default a unit speed, enough where a model's shifts need no more), and every entry of ``yaws``
    [rad] (optional) below :data:`START_YAW_LIMIT`. Pure (vmappable)."""
    args = SolverArgs(jnp.ones(()), jnp.zeros(())) if args is None else args
    shifts = model.lateral_shifts(jnp.zeros(()), jnp.where(jnp.isfinite(y), y, 0.0), args)
    ok = jnp.all(jnp.isfinite(y)) & jnp.all(jnp.abs(shifts) < model.flange_clearance + START_MARGIN)
    return ok if yaws is None else ok & jnp.all(jnp.abs(yaws) < START_YAW_LIMIT)
