"""Design by gradient: tune parameters so that the linear critical speed equals a target.

:func:`tune` works in the reparametrized design box of :mod:`jaxrail.studies.box` (every iterate inside the
bounds, strictly positive quantities on a log scale, those that may be 0 on a linear one) and minimises
``L(z) = log(V_c / target)^2 + weight * mean((z - z0)^2)`` with an optax optimizer: the first term reaches the target, the second keeps the design near its nominal values.
Once within 10 % of the target (``polish=True``), each further step is a Gauss-Newton step on the one residual
``f(z) = log(V_c / target)`` with a backtracking (Armijo) line search: with one equation and several
unknowns the Newton step is the minimum-norm correction ``dz = -f grad f / |grad f|^2``, a projection onto the surface
``V_c = target`` that converges quadratically and moves the design as little as possible. Both count as steps.

The critical speed is only piecewise smooth: it jumps where a window of instability closes (the example's groups
jump from about 0.6 to 1.07 along most directions), so a target can lie in a jump seen from the nominal design and
be reachable only elsewhere in the box. ``tune`` therefore runs several starts at once (vmapped: the nominal design
and random points of the box) and returns the nominal one if it converges, else the converged start nearest to it.
If the target is not met, the reachable range over the box is estimated (:func:`~jaxrail.maximize_critical_speed`
from several starts) and :class:`UnreachableTargetError` says whether the target lies outside it.

Every step evaluates the critical speed through two compiled batch functions, ``f`` and ``(f, grad f)`` over the
starts; the optimizer's update, the projection and its line search run on the host around them, so a tuning run
compiles the speed function twice (value and gradient), whatever the number of steps.

Derivatives of the critical speed come from :func:`jaxrail.critical_speed` (implicit function theorem), so each
step costs about two critical-speed evaluations.
"""

from __future__ import annotations

import math
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import optax

from ..core.cache import stored_jit
from .box import (TuneHistory, _apply, _check_start, _random_starts, _setup, _speed_fn, _weighted,
                  default_bounds, optimizer_update)
from .search import maximize_critical_speed

__all__ = ["TuneHistory", "UnreachableTargetError", "tune", "default_bounds"]


class UnreachableTargetError(ValueError):
    """The target critical speed is not reached within the allowed set.

    Attributes: ``best`` (the closest design found), ``history``, ``supremum`` / ``infimum`` (the largest and
    smallest critical speeds found over the box), ``bounds``.
    """

    def __init__(self, message, best, history, supremum, infimum, bounds):
        super().__init__(message)
        self.best, self.history, self.supremum, self.infimum, self.bounds = best, history, supremum, infimum, bounds


def _f(fn, p0, free, mp, log_target, z):
    return jnp.log(fn(_apply(p0, free, mp.x(z)))) - log_target


def _project(f, grad, f_at, Z, rows, tries=12, slope=0.1):
    """One Gauss-Newton projection step of the rows ``rows`` of ``Z`` onto ``f = 0``: ``(Z_new, f_new, moved)``.

    The step is the minimum-norm solution ``dz = -f grad f / |grad f|^2`` of the 1 x n linearisation; a backtracking
    (Armijo) search halves it until ``f(z + t dz)^2 <= (1 - 2 slope t) f^2`` (the residual ``|f|`` falls by about
    ``slope t``), ``tries`` trial lengths at most, and rejects NaN (a trial outside the model's validity). A row
    where no trial is accepted keeps ``z`` (``moved`` False). ``f_at`` evaluates ``f`` on a batch of designs: the
    search reuses the compiled batch function of the optimizer steps.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        dz = -f[:, None] * grad / np.sum(grad**2, axis=1, keepdims=True)
    Z = np.asarray(Z)
    Z_new, f_new = Z.copy(), f.copy()
    pending = rows & np.all(np.isfinite(dz), axis=1)
    moved = np.zeros_like(rows)
    t = np.ones(f.shape)
    for _ in range(tries):
        if not pending.any():
            break
        Z_try = np.where(pending[:, None], Z + t[:, None] * dz, Z)
        f_try = f_at(Z_try)
        ok = pending & np.isfinite(f_try) & (f_try**2 <= (1.0 - 2.0 * slope * t) * f**2)
        Z_new[ok], f_new[ok] = Z_try[ok], f_try[ok]
        moved |= ok
        pending &= ~ok
        t = np.where(pending, 0.5 * t, t)
    return Z_new, f_new, moved


# the batch functions compile once per (speed function, free names, parameter structure), not once per call; the
# optimizer, the projection and the search all evaluate through these two
@stored_jit
def _f_grad_b(fn, p0, free, mp, log_target, Z):
    return jax.vmap(jax.value_and_grad(lambda z: _f(fn, p0, free, mp, log_target, z)))(Z)


@stored_jit
def _f_value_b(fn, p0, free, mp, log_target, Z):
    return jax.vmap(lambda z: _f(fn, p0, free, mp, log_target, z))(Z)


@eqx.filter_jit
def _opt_update(optimizer, g, state, z, scale):
    updates, state = optimizer_update(optimizer, g, state, z)
    return z + scale * updates, state


def tune(p0, target, free=("C", "A", "Gamma"), optimizer=None, steps: int = 300, *, bounds=None,
         weight: float = 1e-4, rtol: float = 1e-6, polish: bool = True, starts: int = 8, seed: int = 0,
         speed_fn=None, weights=None):
    """Tune the ``free`` quantities of ``p0`` so that its linear critical speed equals ``target``.

    Args:
        p0: a :class:`~jaxrail.LinearLateral` (``target`` dimensionless, ``V_c`` of (54,23b)) or a
            :class:`~jaxrail.Vehicle` (``target`` in m/s, physical names in ``free``, e.g. ``"rho0_wheel"``,
            ``"gamma0"``, ``"effective_conicity"``, ``"semi_wheelbase"``, through the mapping of section 53-54).
        target: the critical speed to reach (> 0).
        free: names of the quantities to change (see :func:`jaxrail.set_param`).
        optimizer: an optax ``GradientTransformation`` (default ``optax.adam(1e-2)``).
        steps: the most steps (optimizer plus polish).
        bounds: ``{name: (lo, hi)}``, overriding :func:`default_bounds`.
        weight: weight of the nearness penalty ``mean((z - z0)^2)``.
        rtol: stop when ``|V_c - target| / target < rtol``.
        polish: Gauss-Newton projection once within 10 % (see the module docstring).
        starts: designs optimised at once (vmapped): the nominal one and ``starts - 1`` random ones in the box. The
            nominal start is returned when it converges; otherwise the converged start nearest the nominal design.
            The critical speed jumps where a window of instability closes, so some targets can only be reached from
            some starts. ``starts=1`` runs the nominal start alone.
        seed: seed of the random starts.
        speed_fn: the speed to tune (default :func:`jaxrail.critical_speed` or
            :func:`jaxrail.critical_speed_physical`); any differentiable ``fn(p) -> scalar``. Required for a model
            (e.g. ``lambda m: jr.linear_critical_speed(m, 10.0, 300.0)`` on a :class:`~jaxrail.SuspendedModel`,
            free names dotted: ``"vehicle.yaw_damper_rate"``).
        weights: ``{name: w}``, how much a change of each free quantity costs relative to the others (default 1).
            The nearness penalty becomes ``weight * mean(w (z - z0)^2)``, the Gauss-Newton projection the nearest
            point in that metric, and the optimizer moves a quantity by ``1/sqrt(w)`` of the others' steps: a
            quantity with ``w = 100`` takes about 1 % of the correction that a ``w = 1`` quantity takes while the
            target can be met. Near the nominal design ``z - z0`` is about the relative change of the quantity:
            ``log(x / x0)`` on a log scale, about ``(x - x0) / x0`` on a linear one (e.g. the primary longitudinal
            stiffness ``k_px``, which may be 0, and with it the wheelset yaw stiffness ``2 k_px d^2``, the curving
            side of the stability trade-off).

    Returns:
        ``(p_new, history)``: the tuned Module (same type as ``p0``) and a :class:`TuneHistory`.

    Raises:
        ValueError: bad names, bounds, or a start with ``V_c`` 0, inf or NaN (before any optimisation).
        UnreachableTargetError: the target was not met and lies outside the range of critical speeds found over
            the box (the message gives that range and what to widen).

    Example:
        >>> import optax, jaxrail as jr
        >>> p0 = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
        >>> p_new, history = jr.tune(p0, target=0.8, free=("C", "A", "Gamma"), optimizer=optax.adam(1e-2))
        >>> float(jr.critical_speed(p_new))   # 0.8 to 1e-6
    """
    fn = _speed_fn(p0, speed_fn)
    target = float(target)
    if not (math.isfinite(target) and target > 0):
        raise ValueError(f"tune: the target critical speed must be finite and > 0, got {target}.")
    if int(steps) < 1:
        raise ValueError(f"tune: steps must be >= 1, got {steps}.")
    optimizer = optax.adam(1e-2) if optimizer is None else optimizer
    free, box, mp, z0 = _setup(p0, free, bounds)
    mp, z0 = _weighted(mp, z0, free, weights)
    log_target = math.log(target)
    lt, w = jnp.asarray(log_target), float(weight)
    K = max(int(starts), 1)
    Z = _random_starts(mp, z0, K, seed)  # the nominal design, then random points of the box
    args = (fn, p0, free, mp, lt)

    def f_at(Z):
        return np.asarray(_f_value_b(*args, jnp.asarray(Z)))

    f = f_at(Z)
    _check_start(float(np.exp(f[0]) * target), "tune")  # row 0 is the nominal design
    state = optimizer.init(Z)
    scale = np.ones(K)
    adam_until = np.zeros(K, int)
    polish_from = np.full(K, -1)
    done_at = np.full(K, -1)
    zc = np.asarray(z0)
    hist_f, hist_Z = [f], [np.asarray(Z)]
    done = np.abs(np.expm1(f)) < rtol
    done_at[done] = 0
    k = 0
    while k < steps and not done[0] and not done.all():
        if done.any() and k - done_at[done].min() >= 100:  # a start converged: the nominal one gets 100 more steps
            break
        k += 1
        _, grad_f = _f_grad_b(*args, Z)
        grad_f = np.asarray(grad_f)
        Zh = np.asarray(Z)
        g = 2.0 * f[:, None] * grad_f + 2.0 * w * (Zh - zc) / Zh.shape[1]  # d/dz of f^2 + w mean((z - z0)^2)
        live = ~done
        use_polish = polish & (np.abs(f) < 0.1) & (k >= adam_until) & live
        use_adam = live & ~use_polish
        g = jnp.asarray(np.where(use_adam[:, None], g, 0.0))
        Z_adam, state = _opt_update(optimizer, g, state, Z, jnp.asarray(scale)[:, None])
        f_adam = f_at(Z_adam)
        bad = use_adam & ~np.isfinite(f_adam)  # left the model's validity (NaN): reject, halve that start's steps
        scale[bad] *= 0.5
        Z_new = np.where((use_adam & ~bad)[:, None], np.asarray(Z_adam), Zh)
        f_new = np.where(use_adam & ~bad, f_adam, f)  # f stays the value at Z, row by row: no re-evaluation
        if use_polish.any():
            polish_from[use_polish & (polish_from < 0)] = k
            Z_gn, f_gn, ok = _project(f, grad_f, f_at, Zh, use_polish)
            Z_new = np.where(ok[:, None], Z_gn, Z_new)
            f_new = np.where(ok, f_gn, f_new)
            # V_c is only piecewise smooth (the lowest of several crossings; it jumps where a window of instability
            # closes): where the linearisation misleads, let the optimizer move along the ridge, then polish again
            adam_until[use_polish & ~ok] = k + 25
        Z, f = jnp.asarray(Z_new), f_new
        hist_f.append(f)
        hist_Z.append(np.asarray(Z))
        newly = live & (np.abs(np.expm1(f)) < rtol)
        done_at[newly] = k
        done |= newly
    # the nominal start if it converged, else the converged start nearest the nominal design
    if done.any():
        dist = np.where(done, np.sum((np.asarray(hist_Z[-1]) - np.asarray(z0)) ** 2, axis=1), np.inf)
        j = 0 if done[0] else int(np.argmin(dist))
        last = done_at[j]
    else:
        j = int(np.nanargmin(np.where(np.isfinite(hist_f[-1]), np.abs(hist_f[-1]), np.inf)))
        last = k
    F = np.array(hist_f)[: last + 1, j]
    ZZ = np.array(hist_Z)[: last + 1, j]
    X = mp.xs(ZZ)
    hist_V = list(np.exp(F) * target)
    loss = F**2 + weight * np.mean((ZZ - np.asarray(z0)) ** 2, axis=1)
    converged = bool(done[j])
    hist = TuneHistory(
        loss=loss, speed=np.array(hist_V), params={n: X[:, i] for i, n in enumerate(free)},
        target=target, converged=converged, steps=int(last), polish_from=int(polish_from[j]), message="", start=j,
    )
    z = jnp.asarray(ZZ[-1])
    k = int(last)
    p_new = _apply(p0, free, mp.x(z))
    err = abs(hist_V[-1] / target - 1)
    if converged:
        origin = "the nominal start" if j == 0 else f"random start {j} of {K} (the nominal start did not converge)"
        hist.message = (f"reached V_c = {hist_V[-1]:.10g} (target {target:g}, rel. error {err:.1e}) in {k} steps "
                        f"from {origin}")
        return p_new, hist
    # not met: is the target outside what the box allows?
    _, hmax = maximize_critical_speed(p0, free, bounds=box, steps=100, starts=4, speed_fn=fn)
    _, hmin = maximize_critical_speed(p0, free, bounds=box, steps=100, starts=4, speed_fn=fn, minimize=True)
    sup = max(float(np.nanmax(hmax.speed)), max(hist_V))
    inf_ = min(float(np.nanmin(hmin.speed)), min(hist_V))
    box_txt = ", ".join(f"{n} in [{lo:.4g}, {hi:.4g}]" for n, (lo, hi) in box.items())
    if target > sup or target < inf_:
        side = "above the largest" if target > sup else "below the smallest"
        hist.message = (f"tune: the target {target:g} is unreachable: it lies {side} critical speed found over the "
                        f"allowed set ({box_txt}), whose range is about [{inf_:.6g}, {sup:.6g}] (local optima from "
                        "4 starts). Widen the bounds, free more quantities, or lower/raise the target. The closest "
                        f"design reached V_c = {hist_V[-1]:.6g}.")
        raise UnreachableTargetError(hist.message, p_new, hist, sup, inf_, box)
    hist.message = (f"tune: not converged in {k} steps: V_c = {hist_V[-1]:.10g}, rel. error {err:.1e} (the target "
                    f"lies inside the range [{inf_:.6g}, {sup:.6g}] found over the box); raise steps or the learning "
                    "rate.")
    warnings.warn(hist.message, stacklevel=2)
    return p_new, hist
