"""The design box of :func:`~jaxrail.tune` and its searches: free quantities, their bounds, the reparametrization.

The free quantities ``x`` (fields or derived names of the parameter Module, see :func:`jaxrail.set_param`) are
reparametrized so that every iterate is admissible: inside the box ``[lo, hi]`` by ``x = lo + (hi - lo) s(z)``
with the logistic ``s``, and for quantities that must be strictly positive on a log scale,
``log x = log lo + (log hi - log lo) s(z)`` (positivity and bounds kept by construction, no projection). Each
quantity's rule comes from the field tables of :mod:`jaxrail.vehicle.fields`
(:func:`jaxrail.studies.params.param_rule`), and a quantity that may be 0 is never on a log scale. The default
box: a factor of 3 around the nominal value for strictly positive quantities (log scale); ``0 .. 3 x0`` for
quantities that may be 0 (a damping, an optional spring: linear); ``+-max(0.5 |x0|, 0.1)`` otherwise (linear),
kept inside the rule's interval (Poisson's ratio in ``[0, 0.5]``, a contact angle below ``pi/2``). Pass
``bounds={name: (lo, hi)}`` to change it.

:class:`TuneHistory` records what an optimisation over the box did, step by step.
"""

from __future__ import annotations

import dataclasses
import math
import weakref

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..analysis.critical_speed import critical_speed, critical_speed_physical
from ..core.runtime import padded_length
from ..models.linear import LinearLateral
from ..vehicle import Vehicle
from ..vehicle.fields import rule_limits
from .params import _check_name, get_param, is_positive_param, param_names, param_rule, set_param

__all__ = ["TuneHistory", "default_bounds"]


@dataclasses.dataclass
class TuneHistory:
    """What :func:`tune` or :func:`maximize_critical_speed` did, one entry per step (entry 0: the start).

    Attributes:
        loss: the objective per step.
        speed: the critical speed per step (units of the speed function: dimensionless for a LinearLateral, m/s
            for a Vehicle).
        params: ``{name: values per step}`` of the free quantities.
        target: the target speed (``nan`` for a maximisation).
        converged: whether ``|V_c - target| / target < rtol`` was reached (maximisation: the optimizer stalled).
        steps: steps taken.
        polish_from: first step of the Gauss-Newton polish (``-1`` if none).
        message: a one-line account.
        start: which start this history follows (``0``: the nominal design; see ``tune(starts=...)``).
    """

    loss: np.ndarray
    speed: np.ndarray
    params: dict
    target: float
    converged: bool
    steps: int
    polish_from: int
    message: str
    start: int = 0



_JITTED = weakref.WeakKeyDictionary()


def _jitted(fn):
    """``fn`` as one jitted function, the same object for the same ``fn`` (so a later call reuses the programs).

    A design traces its speed function in several programs (tune's value and gradient batches, solve_parameter's
    end-point values and bisection, maximize_critical_speed's steps); jitted, the function is traced once per
    process and each program reuses its trace. For a model's
    linear critical speed, whose trace costs seconds, that is most of a design's set-up time.
    """
    if fn is critical_speed or fn is critical_speed_physical:  # the defaults: kept as they are
        return fn
    try:
        return _JITTED[fn]
    except (KeyError, TypeError):
        pass
    wrapped = eqx.filter_jit(fn)
    try:
        _JITTED[fn] = wrapped
    except TypeError:  # not weakly referenceable (e.g. a bound method of a slotted object): no reuse across calls
        pass
    return wrapped


def _speed_fn(p, speed_fn):
    if speed_fn is not None:
        return _jitted(speed_fn)
    if isinstance(p, Vehicle):
        return critical_speed_physical
    if isinstance(p, LinearLateral):
        return critical_speed
    if hasattr(p, "vector_field") and hasattr(p, "vehicle"):  # a model on the contract: its speed range is the user's
        raise ValueError(f"a {type(p).__name__} needs speed_fn=, the critical speed to design for, e.g. "
                         "speed_fn=lambda m: jr.linear_critical_speed(m, 10.0, 300.0) (m/s, the crossing in "
                         "[10, 300] m/s); free names are dotted, e.g. 'vehicle.yaw_damper_rate'.")
    raise ValueError(f"expected a LinearLateral or a Vehicle (or pass speed_fn=), got {type(p).__name__}.")


def default_bounds(p0, free) -> dict:
    """The default design box ``{name: (lo, hi)}`` of each free quantity (see the module docstring).

    ``rho0_wheel`` keeps above ``rho0`` (a hollow tread) when ``rho0`` is not free.

    Example:
        >>> default_bounds(jr.examples.two_axle(), ("rho0_wheel", "damper_rate"))
        {'rho0_wheel': (0.306, 1.35), 'damper_rate': (0.0, 90000.0)}
    """
    out = {}
    for n in free:
        x0 = float(np.asarray(get_param(p0, n)).ravel()[0])
        rule = param_rule(n)
        low, high = rule_limits(rule)
        if is_positive_param(n):
            lo, hi = x0 / 3, min(x0 * 3, high)
            if n == "rho0_wheel" and isinstance(p0, Vehicle) and "rho0" not in free and math.isfinite(x0):
                lo = max(lo, float(p0.rho0) * 1.02)
        elif rule == "0+":
            lo, hi = 0.0, (x0 * 3 if x0 > 0 else 0.1)
        else:
            d = max(0.5 * abs(x0), 0.1)
            lo, hi = max(x0 - d, low), min(x0 + d, high)
        out[n] = (lo, hi)
    return out


class _Map(eqx.Module):
    """z (unconstrained) <-> x (box, log scale for strictly positive quantities).

    ``x = lo (hi/lo)^s(k z)`` (log) or ``x = lo + (hi - lo) s(k z)`` (linear), ``s`` the logistic function. The gain
    ``k`` makes a unit of ``z`` a relative change of one (``d log x / dz = 1``, or ``dx/dz = max(|x0|, 0.1)``) at
    the centre of the box, so an optimizer's step size means the same for every quantity: ``adam(1e-2)`` moves
    each by about 1 % per step.
    """

    lo: jax.Array
    hi: jax.Array
    log: jax.Array
    k: jax.Array

    def _span(self):
        return jnp.where(self.log, jnp.log(jnp.where(self.log, self.hi / self.lo, 2.0)), self.hi - self.lo)

    def x(self, z):
        s = jax.nn.sigmoid(self.k * z)
        lin = self.lo + (self.hi - self.lo) * s
        # the exponential only where the scale is log: exp((hi - lo) s) of a linear quantity with a large span
        # (a damper rate of 1e4 N s/m) would overflow and make its gradient NaN
        lg = jnp.where(self.log, self.lo, 1.0) * jnp.exp(jnp.where(self.log, self._span() * s, 0.0))
        return jnp.where(self.log, lg, lin)

    def xs(self, Z) -> np.ndarray:
        """:meth:`x` of each row of ``Z`` (shape ``(n, len(lo))``), as a NumPy array: one compiled program for every
        ``n`` up to the next power of two (the rows are padded), instead of one dispatch per operation."""
        Z = np.asarray(Z, dtype=float)
        size = padded_length(len(Z))
        padded = np.concatenate([Z, np.zeros((size - len(Z),) + Z.shape[1:])])
        return np.asarray(_rows_x(self, jnp.asarray(padded)))[: len(Z)]

    def z(self, x):
        frac_lin = (x - self.lo) / (self.hi - self.lo)
        frac_log = jnp.log(jnp.where(self.log, x / self.lo, 1.0)) / self._span()
        frac = jnp.clip(jnp.where(self.log, frac_log, frac_lin), 1e-9, 1 - 1e-9)
        return (jnp.log(frac) - jnp.log1p(-frac)) / self.k


@jax.jit
def _rows_x(mp: _Map, Z):
    return jax.vmap(mp.x)(Z)


def _setup(p0, free, bounds):
    if isinstance(free, str):
        free = (free,)
    free = tuple(free)
    if not free:
        raise ValueError("give at least one free quantity, e.g. free=('C', 'A', 'Gamma').")
    valid = param_names(p0)
    for n in free:
        if "." in n:  # a dotted path into a nested Module (a model's vehicle): must exist
            try:
                _check_name(p0, n)
            except ValueError as err:
                raise ValueError(f"unknown free quantity {n!r}: {err}") from None
        elif n not in valid:
            raise ValueError(f"unknown free quantity {n!r} for {type(p0).__name__}; valid names are {list(valid)}.")
    box = default_bounds(p0, free)
    for n, (lo, hi) in (bounds or {}).items():
        if n not in free:
            raise ValueError(f"bounds given for {n!r}, which is not free {free}.")
        box[n] = (float(lo), float(hi))
    for n, (lo, hi) in box.items():
        x0 = float(np.asarray(get_param(p0, n)).ravel()[0])
        if not (lo < hi):
            raise ValueError(f"bounds for {n!r} must satisfy lo < hi, got ({lo}, {hi}).")
        if is_positive_param(n) and lo <= 0:
            raise ValueError(f"{n!r} must stay positive: give a lower bound > 0, got {lo}.")
        if param_rule(n) == "0+" and lo < 0:
            raise ValueError(f"{n!r} must stay >= 0 (0: none): give a lower bound >= 0, got {lo}.")
        if param_rule(n) == "0+" and x0 == 0 and lo == 0:
            raise ValueError(f"the nominal {n} is 0 (none), the lower end of its box: a design cannot start on a "
                             f"bound. Start from a small positive value (jr.set_param(p, {n!r}, ...)).")
        if not (lo < x0 < hi):
            raise ValueError(f"the nominal {n} = {x0} lies outside its bounds ({lo}, {hi}); widen them.")
    x0 = jnp.array([float(np.asarray(get_param(p0, n)).ravel()[0]) for n in free])
    lo = jnp.array([box[n][0] for n in free])
    hi = jnp.array([box[n][1] for n in free])
    log = jnp.array([is_positive_param(n) for n in free])
    span = jnp.where(log, jnp.log(hi / lo), (hi - lo) / jnp.maximum(jnp.abs(x0), 0.1))
    mp = _Map(lo=lo, hi=hi, log=log, k=1.0 / (0.25 * span))
    return free, box, mp, mp.z(x0)


def _weighted(mp, z0, free, weights):
    """The map and start with the nearness weights folded in: ``z' = sqrt(w) z`` (gain ``k / sqrt(w)``).

    In ``z'`` the uniform penalty ``mean((z' - z0')^2)`` is the weighted ``mean(w (z - z0)^2)``, the minimum-norm
    Gauss-Newton step is the weighted one (a heavily weighted quantity takes a small share of the correction) and an
    optimizer step moves it by ``1/sqrt(w)`` of the others'.
    """
    if not weights:
        return mp, z0
    unknown = [n for n in weights if n not in free]
    if unknown:
        raise ValueError(f"weights given for {unknown[0]!r}, which is not free {free}.")
    w = np.array([float(weights.get(n, 1.0)) for n in free])
    if not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"weights must be finite and > 0 (1: the default), got {dict(zip(free, w.tolist()))}.")
    x0 = mp.x(z0)
    mp = eqx.tree_at(lambda m: m.k, mp, mp.k / jnp.sqrt(jnp.asarray(w)))
    return mp, mp.z(x0)


def _apply(p0, free, x):
    p = p0
    for j, n in enumerate(free):
        p = set_param(p, n, x[j])
    return p


def _check_start(V0, what):
    if not np.isfinite(V0) or V0 <= 0:
        kind = "NaN (outside the model's validity)" if np.isnan(V0) else ("0 (unstable at vanishing speed)"
                                                                          if V0 == 0 else "inf (stable at every speed)")
        raise ValueError(f"{what}: the critical speed at the start is {kind}; the gradient gives no direction. "
                         "Start from a design with a finite positive critical speed.")


def _random_starts(mp, z0, starts, seed):
    """``z0`` and ``starts - 1`` points drawn uniformly in the reparametrized box (rows of one array)."""
    rng = np.random.default_rng(seed)
    U = rng.uniform(0.05, 0.95, (max(int(starts), 1) - 1, z0.shape[0]))
    return jnp.concatenate([z0[None], jnp.asarray((np.log(U) - np.log1p(-U)) / np.asarray(mp.k))], axis=0)


def optimizer_update(optimizer, grads, state, params):
    """``optimizer.update(grads, state, params)`` of an optax optimizer under the standard dtype-promotion rules.

    optax mixes its integer step count with Python floats, which JAX's strict dtype promotion refuses; jaxrail's
    own code is strict-clean, so only the optimizer's arithmetic runs under the standard rules.
    """
    with jax.numpy_dtype_promotion("standard"):
        return optimizer.update(grads, state, params)
