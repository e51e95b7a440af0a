"""Time-domain simulation of any vehicle model (:class:`jaxrail.models.AbstractVehicleModel`) with diffrax.

- :func:`simulate`: one run, fixed-size output on a grid (``SaveAt(ts=...)``), reductions and result code.
- :func:`ensemble`: many runs at once (``eqx.filter_vmap`` over speeds, initial offsets and optionally a batch of
  models), one ``jit``, ``throw=False``, a result code per run; a failing or derailing run is marked and the others
  are kept.

Result codes (:class:`jaxrail.RESULT`, in words by :func:`jaxrail.result_name`): ``ok``; ``derailed`` (a wheelset
left the rails: ``|y_i| > derail_limit``, a terminating event); ``nadal`` (the run finished but ``Y/Q`` exceeded
Nadal's limit at some saved point: derailment *risk*); ``failed`` (diffrax did not reach ``t1``: ``max_steps`` or
step-size failure); ``nonfinite``. ``flange_contact`` is a separate flag (a wheelset beyond the flange clearance at a
saved point).

Reductions, computed inside the jitted solve from the saved grid only (never from every step; the grid is
``n_save`` points, fixed size): ``amplitude`` (limit-cycle amplitude: half the peak-to-peak lateral displacement
of the leading wheelset over the last ``tail`` fraction of the run [m]), ``rms_acceleration`` (RMS body lateral
acceleration over the same window [m/s^2]), ``max_YQ`` (over the whole run).

Example:
    >>> sol = jr.simulate(jr.FirstOrderModel(jr.examples.two_axle()), speed=30.0, t1=5.0, y0_lateral=0.003)
    >>> int(sol.result) == jr.RESULT.ok, 1e3 * float(sol.amplitude)   # True, the amplitude [mm]
"""

from __future__ import annotations

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core.runtime import checks_as_nan, stored_jit
from ..core.checks import as_array, host, is_concrete, require
from ..core._custom_types import Array, ArrayLike
from ..core.results import RESULT, deprecated_aliases, result_name
from ..models.base import AbstractVehicleModel
from ..models.wheel_rail import nadal_limit

__all__ = ["RESULT", "Simulation", "simulate", "ensemble", "stack_models", "check_model"]


class _SimulationResult:
    """The :class:`jaxrail.RESULT` codes of :func:`simulate` / :func:`ensemble` under their old simulation names
    (deprecated: ``SimulationResult``): ``OK``, ``DERAILED``, ``NADAL``, ``SOLVER_FAILED``, ``NONFINITE``."""

    OK = RESULT.ok
    DERAILED = RESULT.derailed
    NADAL = RESULT.nadal
    SOLVER_FAILED = RESULT.failed
    NONFINITE = RESULT.nonfinite
    names = RESULT.names


class Simulation(eqx.Module):
    """Output of :func:`simulate` (one run) or :func:`ensemble` (leading batch axis on every field).

    Fields: ``ts`` (n_save,) [s]; ``states`` (n_save, n_state) (report sign, SI; ``inf`` after a terminating
    event); ``y`` (n_save, n) wheelset lateral shift relative to the track [m] (positive to the left, geometry
    convention); ``YQ`` (n_save, n); ``lateral_acceleration`` (n_save,) [m/s^2]; ``speed`` (n_save,) [m/s] (the
    model's forward speed: prescribed, or free for a model with the forward motion as a coordinate);
    ``traction`` (n_save,) [N] (52,10); ``amplitude`` [m], ``rms_acceleration`` [m/s^2], ``max_YQ`` [-];
    ``flange_contact`` (bool), ``result`` (int32, a :class:`jaxrail.RESULT` code), ``num_steps`` (int),
    ``final_state``.
    """

    ts: Array
    states: Array
    y: Array
    YQ: Array
    lateral_acceleration: Array
    speed: Array
    traction: Array
    amplitude: Array
    rms_acceleration: Array
    max_YQ: Array
    flange_contact: Array
    result: Array
    num_steps: Array
    final_state: Array

    def __repr__(self):
        from ..core.display import concrete, quantity, results_summary

        if not concrete(self):
            return super().__repr__()
        ts = np.asarray(self.ts)
        runs = int(np.asarray(self.result).size)
        span = quantity(ts[..., -1] - ts[..., 0], "s", fmt=".3g")
        flange = np.asarray(self.flange_contact)
        contact = ("yes" if flange.all() else "no") if flange.size == 1 else f"{int(flange.sum())} of {flange.size}"
        head = "1 run" if runs == 1 else f"{runs} runs"
        return (f"Simulation({head} over {span} from {quantity(np.asarray(self.speed)[..., 0], 'm/s')}: "
                f"amplitude={quantity(self.amplitude, 'mm', scale=1e3)}, max Y/Q={quantity(self.max_YQ, fmt='.3g')}, "
                f"rms lateral acceleration={quantity(self.rms_acceleration, 'm/s^2', fmt='.3g')}, "
                f"flange contact: {contact}, steps={quantity(self.num_steps, fmt='.0f')}, "
                f"result: {results_summary(self.result)})")

    @property
    def ys(self) -> Array:
        """The saved states, named as in a ``diffrax.Solution`` (the same array as ``states``)."""
        return self.states

    def message(self, hunting_threshold: float = 5e-4, converged: float = 0.01) -> str:
        """The outcome of each run in words: its result code, and whether it ends on a hunting cycle.

        A run *hunts* when its amplitude over the tail window is at least ``hunting_threshold`` [m] (0.5 mm). It
        is called a *limit cycle* only when the cycle has settled: the leading wheelset's half-cycle amplitudes over
        the run's second half (the largest excursion from the median between two crossings of it) change by at most
        ``converged`` (1 %) per cycle over the last two cycles; otherwise the words say *growing* or *decaying*,
        with the amplitude at the end and the change per cycle, or that the run holds too few cycles to tell.
        *In flange contact*: a wheelset also passed the flange clearance at a saved point. Runs are separated by
        ``"; "``. Example: ``"ok, hunting: 5.8 mm limit cycle in flange contact"``, ``"ok, hunting: growing,
        3.7 mm at the end, +4.1 % per cycle"``.
        """
        codes = np.atleast_1d(np.asarray(self.result))
        amps = np.broadcast_to(np.asarray(self.amplitude, dtype=float), codes.shape)
        flange = np.broadcast_to(np.asarray(self.flange_contact, dtype=bool), codes.shape)
        lead = np.asarray(self.y, dtype=float)[..., 0].reshape(codes.shape + (-1,))
        ts = np.broadcast_to(np.asarray(self.ts, dtype=float), lead.shape)
        words = []
        for code, amp, fl, y, t in zip(codes, amps, flange, lead, ts):
            text = result_name(code)
            if int(code) in (RESULT.ok, RESULT.nadal) and np.isfinite(amp) and amp >= hunting_threshold:
                end, rate = _cycle_trend(y, _second_half(t))
                where = " in flange contact" if fl else ""
                if rate is None:
                    text += f", hunting: {1e3 * amp:.1f} mm{where} (too few cycles to tell whether it is a limit cycle)"
                elif abs(rate) <= converged:
                    text += f", hunting: {1e3 * amp:.1f} mm limit cycle{where}"
                else:
                    trend = "growing" if rate > 0 else "decaying"
                    text += f", hunting: {trend}, {1e3 * end:.1f} mm at the end, {100 * rate:+.1f} % per cycle{where}"
            elif fl:
                text += ", flange contact during the run"
            words.append(text)
        return "; ".join(words)


def _second_half(t):
    """The window of a run's saved times ``t`` in which :meth:`Simulation.message` follows the cycle: its second
    half."""
    return t >= t[-1] - 0.5 * (t[-1] - t[0])


def _cycle_trend(y, window):
    """``(amplitude at the end [m], relative change per cycle)`` of the oscillation of the samples ``y`` in
    ``window``: half-cycle amplitudes are the largest excursions from the window's median between two crossings of
    it (the incomplete first and last half-cycles dropped); the change per cycle is the larger of the last two
    one-cycle ratios minus one, by magnitude. ``(nan, None)`` with fewer than four complete half-cycles."""
    ok = window & np.isfinite(y)
    y = y[ok]
    if y.size < 8:
        return np.nan, None
    x = y - np.median(y)
    cross = np.flatnonzero(np.signbit(x[1:]) != np.signbit(x[:-1])) + 1
    halves = [np.max(np.abs(x[a:b])) for a, b in zip(cross[:-1], cross[1:])]
    if len(halves) < 4:
        return np.nan, None
    r1, r2 = halves[-1] / halves[-3] - 1, halves[-2] / halves[-4] - 1
    return halves[-1], (r1 if abs(r1) >= abs(r2) else r2)


def stack_models(models) -> AbstractVehicleModel:
    """Stack models of the same structure into one batched model (leading axis on every array leaf).

    For :func:`ensemble` with ``batched_model=True`` (parameter sweeps: vehicles, creep laws, tracks). Example::

        models = jr.stack_models([jr.FirstOrderModel(jr.examples.two_axle(damper_rate=k)) for k in (1e4, 3e4)])
        out = jr.ensemble(models, jnp.array([70.0, 70.0]), t1=10.0, y0_lateral=0.003, batched_model=True)
    """
    leaves = [eqx.filter(m, eqx.is_array) for m in models]
    stacked = jax.tree_util.tree_map(lambda *xs: jnp.stack(xs), *leaves)
    return eqx.combine(stacked, eqx.filter(models[0], eqx.is_array, inverse=True))


def check_model(model: AbstractVehicleModel) -> None:
    """Raise ``ValueError`` for physically impossible parameters (also for a batched or ``tree_at``-edited model).

    Runs the model's own :meth:`~jaxrail.models.AbstractVehicleModel.check` (for :class:`jaxrail.FirstOrderModel`:
    positive masses, inertias, spring rates, loads, radii, track stiffness; non-negative damper rates;
    ``rho0* > rho0``). Called by :func:`simulate` and :func:`ensemble` before any solve. Example:
    ``check_model(eqx.tree_at(lambda m: m.vehicle.spring_rate, model, -model.vehicle.spring_rate))`` raises.
    """
    if not isinstance(model, AbstractVehicleModel):
        raise ValueError(f"model must be a jaxrail vehicle model (an AbstractVehicleModel), got "
                         f"{type(model).__name__}.")
    model.check()


@eqx.filter_jit
def _vector_field(model, t, y, args):
    """``model.vector_field`` as one jitted function: diffrax evaluates the vector field in several places (the
    first stage, the stage loop, shape inference), and JAX then traces it once and reuses the trace
    (docs/performance.md). The compiled program is the same."""
    return model.vector_field(t, y, args)


def _solve(model, V0, acc, x0, t1, ts, derail_limit, tail, yq_limit, dt0, max_steps, solver, controller, adjoint,
           throw=False):
    args = model.solver_args(V0, acc)

    def derailed(t, y, args, **kwargs):
        return jnp.max(jnp.abs(model.lateral_shifts(t, y, args))) > derail_limit

    sol = dfx.diffeqsolve(
        dfx.ODETerm(lambda t, y, a: _vector_field(model, t, y, a)), solver, t0=0.0, t1=t1, dt0=dt0, y0=x0, args=args,
        saveat=dfx.SaveAt(ts=ts), stepsize_controller=controller, max_steps=max_steps, throw=throw,
        event=dfx.Event(derailed), adjoint=adjoint,
    )
    ys = sol.ys
    ok_row = jnp.all(jnp.isfinite(ys), axis=-1)
    ysafe = jnp.where(ok_row[:, None], ys, 0.0)
    diag = jax.vmap(lambda t, y: model.diagnostics(t, y, args))(ts, ysafe)
    speed = jax.vmap(lambda t, y: model.forward_speed(t, y, args))(ts, ysafe)
    nan = jnp.nan
    y_ax = jnp.where(ok_row[:, None], diag.y, nan)
    YQ = jnp.where(ok_row[:, None], diag.YQ, nan)
    acc_lat = jnp.where(ok_row, diag.lateral_acceleration, nan)
    # reductions over the last `tail` of the run (fixed-size window on the save grid)
    win = (ts >= (1.0 - tail) * t1) & ok_row
    lead = y_ax[:, 0]
    hi = jnp.max(jnp.where(win, lead, -jnp.inf))
    lo = jnp.min(jnp.where(win, lead, jnp.inf))
    amplitude = jnp.where(jnp.any(win), 0.5 * (hi - lo), nan)
    nwin = jnp.maximum(jnp.sum(win), 1).astype(acc_lat.dtype)
    rms = jnp.sqrt(jnp.sum(jnp.where(win, acc_lat**2, 0.0)) / nwin)
    max_yq = jnp.max(jnp.where(ok_row[:, None], YQ, -jnp.inf))
    flange = jnp.any(jnp.where(ok_row[:, None], jnp.abs(diag.y) > model.flange_clearance, False))
    event = sol.event_mask if sol.event_mask is not None else False
    succeeded = dfx.is_successful(sol.result)
    finite = jnp.all(jnp.isfinite(jnp.where(ok_row[:, None], ys, 0.0)))
    code = jnp.where(
        jnp.asarray(event), RESULT.derailed,
        jnp.where(~succeeded, RESULT.failed,
                  jnp.where(~finite, RESULT.nonfinite, jnp.where(max_yq > yq_limit, RESULT.nadal, RESULT.ok))))
    last = jnp.max(jnp.where(ok_row, jnp.arange(ts.shape[0]), 0))
    return Simulation(
        ts=ts, states=ys, y=y_ax, YQ=YQ, lateral_acceleration=acc_lat,
        speed=jnp.where(ok_row, speed, V0 + acc * ts),
        traction=jnp.where(ok_row, diag.traction, nan), amplitude=amplitude, rms_acceleration=rms,
        max_YQ=max_yq, flange_contact=flange, result=code.astype(jnp.int32), num_steps=sol.stats["num_steps"],
        final_state=ys[last],
    )


# diffrax's checks of the save grid and dt0 as NaN instead of host callbacks, so that the solve's program can be
# stored: the grid is built here and valid by construction, and a check that still fires gives NaN, which the run's
# result code reports as ``nonfinite`` (the solve uses ``throw=False`` anyway)
_checks_as_nan = checks_as_nan


_solve_stored = stored_jit(_solve)


def _solve_jit(*args):
    if args[-1]:  # throw: diffrax's checks raise
        return _solve_stored(*args)
    with checks_as_nan():
        return _solve_stored(*args)


@stored_jit
def _ensemble_stored(model, V0, acc, x0, t1, ts, derail_limit, tail, yq_limit, dt0, max_steps, solver, controller,
                     adjoint, batched_model, throw=False):
    def one(m, v, x):
        return _solve(m, v, acc, x, t1, ts, derail_limit, tail, yq_limit, dt0, max_steps, solver, controller,
                      adjoint, throw)

    if batched_model:
        return eqx.filter_vmap(one)(model, V0, x0)
    return eqx.filter_vmap(one, in_axes=(None, 0, 0))(model, V0, x0)


def _ensemble_jit(*args):
    if args[-1]:  # throw: diffrax's checks raise
        return _ensemble_stored(*args)
    with checks_as_nan():
        return _ensemble_stored(*args)


@eqx.filter_jit
def _initial_states(model, y0, batched_model):
    axes = (0, 0) if batched_model else (None, 0)
    return eqx.filter_vmap(lambda m, y: m.initial_state(y), in_axes=axes)(model, y0)


@eqx.filter_jit
def _possible_states(model, x0, batched_model):
    axes = (0, 0) if batched_model else (None, 0)
    return eqx.filter_vmap(lambda m, x: m.is_possible_state(x), in_axes=axes)(model, x0)


def _common_checks(model, t1, n_save, tail, derail_limit, deceleration):
    check_model(model)
    t1 = float(t1)
    if not (np.isfinite(t1) and t1 > 0):
        raise ValueError(f"simulate: t1 must be a finite time > 0 [s], got {t1}.")
    if int(n_save) < 2:
        raise ValueError("simulate: n_save must be >= 2.")
    if not (0 < tail <= 1):
        raise ValueError("simulate: tail must be in (0, 1].")
    # an array, not a float: the model may be traced (e.g. inside jr.sweep over model parameters)
    dl = host(model.flange_clearance).max() + 0.010 if derail_limit is None else host(as_array(derail_limit))
    require(dl > 0, "simulate: derail_limit must be > 0 [m].")
    if deceleration < 0:
        raise ValueError("simulate: deceleration must be >= 0 [m/s^2] (a speed ramp-down).")
    return t1, dl


def _options(model, rtol, atol, dtmax, solver, stepsize_controller, adjoint):
    """The defaults: Tsit5, a PID controller (``rtol``, ``atol``, the step capped at the model's ``max_step``
    unless ``dtmax`` is given) and diffrax's recursive-checkpoint adjoint."""
    if stepsize_controller is None:
        dtmax = model.max_step if dtmax is None else float(dtmax)
        stepsize_controller = dfx.PIDController(rtol=rtol, atol=atol, dtmax=dtmax)
    solver = dfx.Tsit5() if solver is None else solver
    return solver, stepsize_controller, dfx.RecursiveCheckpointAdjoint() if adjoint is None else adjoint


def simulate(model: AbstractVehicleModel, speed: ArrayLike, t1: ArrayLike, y0_lateral: ArrayLike = 0.0, *,
             yaw0: ArrayLike = 0.0, state0: ArrayLike | None = None, deceleration: float = 0.0,
             n_save: int = 501, rtol: float = 1e-6, atol: float = 1e-9, max_steps: int = 200_000,
             derail_limit: float | None = None, tail: float = 0.3, yq_limit: float | None = None,
             dt0: float = 1e-3, dtmax: float | None = None, solver: dfx.AbstractSolver | None = None,
             stepsize_controller: dfx.AbstractStepSizeController | None = None,
             adjoint: dfx.AbstractAdjoint | None = None, throw: bool = False) -> Simulation:
    """One run of a vehicle model from ``T = 0`` to ``t1`` [s] at ``speed`` [m/s] (diffrax).

    Integrator: ``solver`` (default Tsit5, an explicit 5(4) Runge-Kutta method) with ``stepsize_controller``
    (default a PID controller with ``rtol``, ``atol`` — states in SI, so ``atol = 1e-9`` is 1 nm / 1 nrad — and the
    step capped at ``dtmax`` [s], by default the model's ``max_step``: 0.01 s on an irregular track so that short
    track features such as a kick are not stepped over, no cap on the perfect track). ``max_steps`` explicit;
    saved on ``n_save`` equidistant times (``SaveAt(ts=...)``); by default (``throw=False``) failures come back as
    :attr:`Simulation.result`, and ``throw=True`` makes diffrax raise instead. ``adjoint``: how gradients flow
    through the solve (default diffrax's ``RecursiveCheckpointAdjoint``; e.g. ``diffrax.BacksolveAdjoint()``);
    ``jax.grad`` of any output works. The speed may ramp down, ``V(T) = speed - deceleration T`` (used by :func:`jaxrail.ramp_down_critical_speed`).

    Args:
        model: any :class:`jaxrail.models.AbstractVehicleModel` (e.g. :class:`jaxrail.FirstOrderModel`).
        speed: ``V`` [m/s] (> 0 over the whole run).
        t1: end time [s].
        y0_lateral: initial lateral offset of the frame [m], report sign (to the right); ``yaw0`` [rad].
        state0: a full initial state instead (``model.n_state``,), e.g. the final state of another run.
        derail_limit: ``|y_i|`` [m] at which a run is stopped as derailed (default flange clearance + 10 mm).
        tail: fraction of the run at its end over which amplitude and RMS are taken.
        yq_limit: Nadal limit for the ``nadal`` code (default :func:`jaxrail.nadal_limit` at 70 deg, mu = 0.36).

    Raises:
        ValueError: before any solve, for impossible parameters (negative stiffness, ...), a non-positive speed,
            an impossible initial state (offset beyond the flange clearance + 10 mm, yaw above 0.05 rad).

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle())
        >>> sol = jr.simulate(model, speed=30.0, t1=5.0, y0_lateral=0.003)
        >>> float(sol.amplitude), sol.message()
    """
    t1, dl = _common_checks(model, t1, n_save, tail, derail_limit, deceleration)
    V0 = as_array(speed)
    v0 = host(V0)  # NumPy when concrete: the checks compile nothing
    require((v0 > 0) & (v0 < np.inf), "simulate: speed must be a finite speed > 0 [m/s]", got=V0)
    require(v0 - deceleration * t1 > 0, "simulate: the speed ramp reaches 0 before t1; shorten t1 or the ramp.")
    if state0 is None:
        x0 = model.initial_state(y0_lateral, yaw0)
    else:
        x0 = as_array(state0)
        if x0.shape != (model.n_state,):
            raise ValueError(f"simulate: state0 must have shape ({model.n_state},), got {x0.shape}.")
    require(model.is_possible_state(x0), "simulate: the initial state is impossible: a wheelset beyond the flange "
            "clearance + 10 mm, a yaw above 0.05 rad or a non-finite value (the wheelsets would be off the rails)")
    yq = nadal_limit() if yq_limit is None else as_array(yq_limit)  # arrays: the model may be traced (jr.sweep)
    ts = jnp.linspace(0.0, t1, int(n_save))
    f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731  (arrays, not static: no recompile per value)
    solver, controller, adjoint = _options(model, rtol, atol, dtmax, solver, stepsize_controller, adjoint)
    return _solve_jit(model, V0, -f(deceleration), x0, f(t1), ts, f(dl), f(tail), f(yq), f(dt0), int(max_steps),
                      solver, controller, adjoint, bool(throw))


def ensemble(model: AbstractVehicleModel, speeds: ArrayLike, t1: ArrayLike, y0_lateral: ArrayLike = 0.0, *,
             states0: ArrayLike | None = None, batched_model: bool = False, deceleration: float = 0.0,
             n_save: int = 201, rtol: float = 1e-6, atol: float = 1e-9, max_steps: int = 200_000,
             derail_limit: float | None = None, tail: float = 0.3, yq_limit: float | None = None,
             dt0: float = 1e-3, dtmax: float | None = None, solver: dfx.AbstractSolver | None = None,
             stepsize_controller: dfx.AbstractStepSizeController | None = None,
             adjoint: dfx.AbstractAdjoint | None = None, throw: bool = False) -> Simulation:
    """Many runs of a vehicle model at once: ``eqx.filter_vmap`` of :func:`simulate`'s solve, one ``jit``.

    ``speeds`` (B,) [m/s] and ``y0_lateral`` (scalar or (B,)) [m] broadcast to ``B`` runs; ``states0`` (B,
    n_state) replaces ``y0_lateral``; with ``batched_model=True`` every array leaf of ``model`` carries a leading
    axis of size ``B`` (build it with :func:`stack_models`), so vehicles / creep laws / tracks are swept too.
    ``throw=False``: each run has its own :attr:`Simulation.result` (a derailing or failing run is marked, the
    others are kept). Under ``vmap`` every run takes as many solver steps as the longest one. ``solver``,
    ``stepsize_controller``, ``adjoint``, ``throw``: as :func:`simulate`.

    Raises ValueError before any solve for impossible parameters or initial states (every element is checked).

    Example:
        >>> out = jr.ensemble(model, speeds=jnp.linspace(20.0, 90.0, 64), t1=10.0, y0_lateral=0.004)
        >>> out.amplitude.shape, out.result
    """
    t1, dl = _common_checks(model, t1, n_save, tail, derail_limit, deceleration)
    V0 = jnp.atleast_1d(as_array(speeds))
    if V0.ndim != 1:
        raise ValueError("ensemble: speeds must be a 1-D array [m/s].")
    B = V0.shape[0]
    v0 = host(V0)
    require((v0 > 0) & (v0 < np.inf), "ensemble: all speeds must be finite and > 0 [m/s]", got=V0)
    require(v0 - deceleration * t1 > 0, "ensemble: a speed ramp reaches 0 before t1.")
    if batched_model:
        sizes = {x.shape[0] for x in jax.tree_util.tree_leaves(eqx.filter(model, eqx.is_array))
                 if getattr(x, "ndim", 0) > 0}
        if sizes != {B}:
            raise ValueError(f"ensemble: batched_model=True needs a leading axis of size {B} on every array leaf "
                             f"(got sizes {sorted(sizes)}); use jr.stack_models.")
    if states0 is None:
        x0 = _initial_states(model, jnp.broadcast_to(as_array(y0_lateral), (B,)), batched_model)
    else:
        x0 = as_array(states0)
        if x0.shape != (B, model.n_state):
            raise ValueError(f"ensemble: states0 must have shape ({B}, {model.n_state}), got {x0.shape}.")
    possible = np.asarray(_possible_states(model, x0, batched_model))
    if not possible.all():
        raise ValueError(f"ensemble: impossible initial state for run(s) {np.flatnonzero(~possible).tolist()}: a "
                         "wheelset beyond the flange clearance + 10 mm, a yaw >= 0.05 rad or a non-finite value.")
    yq = float(nadal_limit()) if yq_limit is None else float(yq_limit)
    ts = jnp.linspace(0.0, t1, int(n_save))
    f = lambda x: jnp.asarray(x, dtype=float)  # noqa: E731
    solver, controller, adjoint = _options(model, rtol, atol, dtmax, solver, stepsize_controller, adjoint)
    return _ensemble_jit(model, V0, -f(deceleration), x0, f(t1), ts, f(dl), f(tail), f(yq), f(dt0), int(max_steps),
                         solver, controller, adjoint, batched_model, bool(throw))


__getattr__ = deprecated_aliases(__name__, SimulationResult=(_SimulationResult, "jaxrail.RESULT (OK is RESULT.ok, "
                                                             "SOLVER_FAILED is RESULT.failed, ...)"))
