"""Searches over the design box: the largest (or smallest) critical speed, and the one value of a quantity that
gives a target critical speed.

:func:`maximize_critical_speed` climbs ``log V_c`` with an optax optimizer from several starts at once (vmapped) in
the reparametrized box of :mod:`jaxrail.studies.box`. :func:`solve_parameter` brackets one quantity and finds the
root of ``V_c - target`` by bisection (optimistix), with implicit-function-theorem derivatives.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax
import optimistix as optx

from ..core.cache import stored_jit
from .box import TuneHistory, _apply, _check_start, _random_starts, _setup, _speed_fn, optimizer_update
from .params import _check_name, param_names, set_param

__all__ = ["maximize_critical_speed", "solve_parameter"]


def maximize_critical_speed(p0, free=("C", "A", "Gamma"), *, bounds=None, optimizer=None, steps: int = 300,
                            starts: int = 1, seed: int = 0, speed_fn=None, minimize: bool = False):
    """Largest critical speed within bounds by gradient ascent on ``log V_c`` (several starts run at once).

    The first start is the nominal design, the others uniform in the (reparametrized) box. A local method: the
    critical speed is only piecewise smooth (it jumps where another crossing of the imaginary axis appears first),
    so more ``starts`` give more confidence. A design stable at every speed (``V_c = inf``) is returned at once.

    Args:
        p0, free, bounds, optimizer, steps, speed_fn: as :func:`tune` (default optimizer ``optax.adam(5e-2)``).
        starts: number of starts.
        seed: seed of the random starts.
        minimize: find the smallest critical speed instead.

    Returns:
        ``(p_best, history)``: the best design and a :class:`TuneHistory` of the best start (``target`` is NaN).

    Example:
        >>> p_best, h = jr.maximize_critical_speed(p0, free=("C", "Gamma"), bounds={"C": (0.1, 1), "Gamma": (0.1, 1)})
    """
    fn = _speed_fn(p0, speed_fn)
    optimizer = optax.adam(5e-2) if optimizer is None else optimizer
    free, box, mp, z0 = _setup(p0, free, bounds)
    _check_start(float(fn(p0)), "maximize_critical_speed")
    Z = _random_starts(mp, z0, starts, seed)
    sign = 1.0 if minimize else -1.0
    sign_arr = jnp.asarray(sign)
    state = optimizer.init(Z)
    V = np.asarray(_speeds_b(fn, p0, free, mp, Z))
    hV, hX = [V], [mp.xs(Z)]
    k = 0
    for k in range(1, int(steps) + 1):
        if not minimize and np.any(np.isposinf(V)):
            break
        Z, state = _step(optimizer, _loss_grads_b(fn, p0, free, mp, sign_arr, Z), state, Z)
        V = np.asarray(_speeds_b(fn, p0, free, mp, Z))
        hV.append(V)
        hX.append(mp.xs(Z))
    HV, HX = np.array(hV), np.array(hX)
    score = np.where(np.isnan(HV), np.inf, HV if minimize else -HV)  # lower is better; NaN never wins
    best = np.unravel_index(np.argmin(score), score.shape)
    j = best[1]
    x_best, v_best = HX[best[0], j], HV[best]
    # the logistic map reaches the bounds only asymptotically: snap coordinates that ended next to a bound onto it
    lo, hi = np.asarray(mp.lo), np.asarray(mp.hi)
    near_lo = np.abs(x_best - lo) <= 0.02 * (hi - lo)
    near_hi = np.abs(hi - x_best) <= 0.02 * (hi - lo)
    if near_lo.any() or near_hi.any():
        x_snap = np.where(near_lo, lo, np.where(near_hi, hi, x_best))
        v_snap = float(fn(_apply(p0, free, jnp.asarray(x_snap))))
        better = v_snap < v_best if minimize else v_snap > v_best
        if np.isfinite(v_snap) and better or np.isposinf(v_snap) and not minimize:
            x_best, v_best = x_snap, v_snap
            HX = np.concatenate([HX, np.broadcast_to(x_snap, (1,) + HX.shape[1:])])
            HV = np.concatenate([HV, np.full((1,) + HV.shape[1:], v_snap)])
            best = (len(HV) - 1, j)
    p_best = _apply(p0, free, jnp.asarray(x_best))
    v = HV[:, j]
    hist = TuneHistory(
        loss=sign * np.log(np.where(v > 0, v, np.nan)), speed=v, params={n: HX[:, j, i] for i, n in enumerate(free)},
        target=float("nan"), converged=True, steps=k, polish_from=-1,
        message=(f"{'smallest' if minimize else 'largest'} critical speed found: {HV[best]:.8g} "
                 f"({len(Z)} start(s), {k} steps)"),
    )
    return p_best, hist


# compiled once per (speed function, free names, parameter structure, number of starts), not once per call
@stored_jit
def _speeds_b(fn, p0, free, mp, Z):
    """``V_c`` at each row of ``Z`` (the box coordinates of one start)."""
    return jax.vmap(lambda z: fn(_apply(p0, free, mp.x(z))))(Z)


@stored_jit
def _loss_grads_b(fn, p0, free, mp, sign, Z):
    """Gradient of the loss ``sign log V_c`` at each row of ``Z`` (an unstable or failed design: a flat 1e3, an
    always stable one ``-sign 1e3``); non-finite components set to 0."""

    def loss_one(z):
        V = fn(_apply(p0, free, mp.x(z)))
        ok = jnp.isfinite(V) & (V > 0)
        return jnp.where(ok, sign * jnp.log(jnp.where(ok, V, 1.0)), jnp.where(jnp.isposinf(V), -sign * 1e3, 1e3))

    g = jax.vmap(jax.grad(loss_one))(Z)
    return jnp.where(jnp.isfinite(g), g, 0.0)


@eqx.filter_jit
def _step(optimizer, g, state, Z):
    updates, state = optimizer_update(optimizer, g, state, Z)
    return Z + updates, state


def solve_parameter(p0, name: str, target, lower, upper, *, rtol: float = 1e-12, speed_fn=None,
                    throw: bool = False):
    """The value of one quantity at which the critical speed equals ``target`` (root find, implicit derivatives).

    Solves ``V_c(p0 with name = x) = target`` for ``x`` in ``[lower, upper]`` by bisection
    (:class:`optimistix.Bisection`); derivatives of ``x`` with respect to ``p0`` and ``target`` come from the
    implicit function theorem (optimistix's ``ImplicitAdjoint``), ``dx/dθ = -(dV_c/dθ) / (dV_c/dx)``.

    Args:
        p0: a :class:`~jaxrail.LinearLateral` or a :class:`~jaxrail.Vehicle` (then ``target`` in m/s), or a model
            with ``speed_fn`` (e.g. a :class:`~jaxrail.SuspendedModel` and
            ``lambda m: jr.linear_critical_speed(m, 10.0, 300.0)``).
        name: the quantity to solve for (see :func:`jaxrail.set_param`; dotted into a model's vehicle,
            e.g. ``"vehicle.primary_longitudinal_stiffness"``).
        target: the critical speed wanted.
        lower, upper: a bracket of ``x`` in which ``V_c - target`` changes sign once.
        speed_fn: the speed function (default as :func:`tune`; required for a model).

    ``throw=True`` makes optimistix raise if the bisection fails (default: the result is NaN instead, so a sweep
    or a vmapped call keeps its other points).

    Raises:
        ValueError: when ``V_c - target`` has the same sign at both ends of the bracket (the message gives the
            critical speeds there), checked on concrete values before the solve.

    Example:
        >>> rho = jr.solve_parameter(jr.examples.two_axle(), "rho0_wheel", 60.0, 0.32, 2.0)   # m, V_c = 60 m/s
    """
    fn = _speed_fn(p0, speed_fn)
    if "." in name:  # a dotted path into a nested Module (a model's vehicle)
        try:
            _check_name(p0, name)
        except ValueError as err:
            raise ValueError(f"solve_parameter: unknown quantity {name!r}: {err}") from None
    elif name not in param_names(p0):
        raise ValueError(f"solve_parameter: unknown quantity {name!r}; valid names are {list(param_names(p0))}.")

    lo, hi = jnp.asarray(lower, float), jnp.asarray(upper, float)
    sign = None  # orientation of the residual: known here on concrete values, else found inside the solve
    if not isinstance(target, jax.core.Tracer) and not any(
        isinstance(v, jax.core.Tracer) for v in jax.tree_util.tree_leaves((p0, lo, hi))
    ):
        r_lo = float(fn(set_param(p0, name, lo))) - float(target)
        r_hi = float(fn(set_param(p0, name, hi))) - float(target)
        if np.isnan(r_lo) or np.isnan(r_hi) or r_lo * r_hi > 0:
            raise ValueError(
                f"solve_parameter: the critical speed minus the target does not change sign on [{float(lo)}, "
                f"{float(hi)}]: V_c = {r_lo + float(target):.6g} at {name} = {float(lo)} and "
                f"{r_hi + float(target):.6g} at {float(hi)} (target {float(target):g}). Choose another bracket."
            )
        sign = jnp.asarray(-1.0 if r_lo > r_hi else 1.0)
    return _solve_parameter(fn, name, p0, jnp.asarray(target, float), lo, hi, rtol, bool(throw), sign)


def _residual(x, args):
    fn, name, p, tgt, sign = args
    return sign * (fn(set_param(p, name, x)) - tgt)


@stored_jit
def _solve_parameter(fn, name, p0, target, lo, hi, rtol, throw, sign):
    # the residual is oriented to increase along the bracket, so the bisection needs no "detect" pass: that pass
    # would trace the speed function twice more and add a host callback (no persistent compilation cache)
    if sign is None:
        r_lo = fn(set_param(p0, name, lo)) - target
        r_hi = fn(set_param(p0, name, hi)) - target
        sign = jnp.where(r_lo > r_hi, -1.0, 1.0)
    scale = jnp.maximum(jnp.abs(lo), jnp.abs(hi))
    solver = optx.Bisection(rtol=rtol, atol=rtol * scale, flip=False)
    sol = optx.root_find(_residual, solver, (lo + hi) / 2, args=(fn, name, p0, target, sign),
                         options=dict(lower=lo, upper=hi), max_steps=200, throw=throw)
    return jnp.where(sol.result == optx.RESULTS.successful, sol.value, jnp.nan)
