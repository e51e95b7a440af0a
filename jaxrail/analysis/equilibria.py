"""Steady states of a vehicle model followed in speed, with their stability and bifurcations.

A steady state of a model of the contract on a perfect track is a state ``x`` with ``f(x, V) = 0`` on the model's
non-cyclic coordinates (the forward motion and the wheels' spin angles of :class:`jaxrail.SecondOrderModel` grow
steadily and are left out). :func:`equilibrium_branch` follows one from a given state (default: the centred one)
over a grid of speeds by natural-parameter continuation: Newton's method at each speed from the state at the
previous one, then the eigenvalues of the Jacobian there.

- **Stability:** every eigenvalue in the open left half-plane (to ``1e-9`` of the largest modulus).
- **Bifurcations** between two grid speeds: a real eigenvalue crossing zero (``det J`` changes sign: a fold or a
  pitchfork, the symmetry breaking of the centred state) or a complex pair crossing the imaginary axis (a Hopf
  point: hunting starts or stops there).

For the wheel-rail models of jaxrail the steady states do not depend on the speed: at rest in the moving frame the
creepages (``Δr / r0``, the yaw angle, the spin) and every suspension force are independent of ``V``, and the
velocity-dependent terms vanish. So the centred state has no pitchfork in speed, and an off-centre steady state
(a wheelset resting against a flange root) exists at every speed; only its stability changes, at Hopf points.
Natural-parameter continuation is then exact; where a branch does fold in speed (another model), Newton stops
converging there and the result says ``failed``.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from ..core.checks import require
from ..core.display import quantity
from ..core.results import RESULT
from ..core.runtime import stored_jit
from ..models.base import AbstractVehicleModel

__all__ = ["EquilibriumBranch", "equilibrium_branch"]

_NEWTON = 12  #: Newton steps per speed
_TOL = 1e-10  #: converged: the largest residual |f| relative to the largest state rate scale (1 / s)


class EquilibriumBranch(eqx.Module):
    """Steady states along a speed grid (:func:`equilibrium_branch`).

    Fields: ``speed`` (n,) [m/s]; ``state`` (n, n_state); ``shift`` (n, n_wheelsets) the wheelsets' lateral
    shifts [m]; ``max_real`` (n,) the largest real part of the Jacobian's eigenvalues [1/s]; ``frequency`` (n,)
    the frequency of that eigenvalue [Hz]; ``stable`` (n,); ``converged`` (n,); ``real_crossing`` (n,) a real
    eigenvalue crossed zero between the previous speed and this one (a fold or pitchfork); ``hopf`` (n,) a complex
    pair crossed the imaginary axis there; ``result`` (:class:`jaxrail.RESULT`: ``ok``, or ``failed`` where Newton
    did not converge at some speed; the speeds from there on are NaN).
    """

    speed: Array
    state: Array
    shift: Array
    max_real: Array
    frequency: Array
    stable: Array
    converged: Array
    real_crossing: Array
    hopf: Array
    result: Array

    def __repr__(self):
        from ..core.display import concrete
        from ..core.results import results_summary

        if not concrete(self) or np.ndim(self.result) != 0:
            return super().__repr__()
        ok = np.asarray(self.converged)
        v, st = np.asarray(self.speed)[ok], np.asarray(self.stable)[ok]
        stable = f"stable at {int(np.sum(st))} of {len(v)} speeds" if len(v) else "no steady state"
        shift = quantity(np.nanmax(np.abs(np.asarray(self.shift)[ok])) if len(v) else np.nan, "mm", scale=1e3)
        return (f"EquilibriumBranch({len(v)} speeds, {stable}, largest shift {shift}, "
                f"{int(np.sum(np.asarray(self.hopf)))} Hopf and {int(np.sum(np.asarray(self.real_crossing)))} "
                f"real crossing(s), result: {results_summary(self.result)})")


def _rates(model, x, V, per):
    return model.vector_field(jnp.zeros(()), x, model.solver_args(V))[per]


@stored_jit
def _branch(model, speeds, x0):
    per = jnp.asarray(model.periodic_indices)

    def solve(x, V):
        def newton(i, c):
            xx, _ = c
            r = _rates(model, xx, V, per)
            J = jax.jacfwd(lambda xp: _rates(model, xx.at[per].set(xp), V, per))(xx[per])
            return xx.at[per].add(-jnp.linalg.solve(J, r)), jnp.max(jnp.abs(r))

        x, _ = jax.lax.fori_loop(0, _NEWTON, newton, (x, jnp.full((), jnp.inf)))
        J = jax.jacfwd(lambda xp: _rates(model, x.at[per].set(xp), V, per))(x[per])
        lam = jnp.linalg.eigvals(J)
        res = jnp.max(jnp.abs(_rates(model, x, V, per)))
        scale = jnp.max(jnp.abs(lam))
        conv = jnp.isfinite(res) & (res <= _TOL * jnp.maximum(scale, 1.0) * jnp.maximum(1.0, jnp.max(jnp.abs(x))))
        return x, lam, conv

    def step(c, V):
        x, ok = c
        xn, lam, conv = solve(x, V)
        ok = ok & conv
        return (jnp.where(ok, xn, x), ok), (xn, lam, ok)

    (_, ok), (xs, lams, conv) = jax.lax.scan(step, (x0, jnp.ones((), bool)), speeds)
    k = jnp.argmax(jnp.real(lams), axis=1)
    top = jnp.take_along_axis(lams, k[:, None], axis=1)[:, 0]
    scale = jnp.max(jnp.abs(lams), axis=1)
    stable = jnp.real(top) < -1e-9 * scale
    real_unstable = jnp.sum((jnp.real(lams) > 0) & (jnp.abs(jnp.imag(lams)) <= 1e-9 * scale[:, None]), axis=1)
    complex_unstable = jnp.sum((jnp.real(lams) > 0) & (jnp.abs(jnp.imag(lams)) > 1e-9 * scale[:, None]), axis=1)
    change = lambda a: jnp.concatenate([jnp.zeros(1, bool), a[1:] != a[:-1]]) & conv  # noqa: E731
    det_sign = jnp.sign(jnp.real(jnp.prod(lams, axis=1)))
    args = jax.vmap(model.solver_args)(speeds)
    shift = jax.vmap(lambda x, a: model.lateral_shifts(jnp.zeros(()), x, a))(xs, args)
    nan = jnp.nan
    mask = lambda a, fill: jnp.where(conv.reshape(conv.shape + (1,) * (a.ndim - 1)), a, fill)  # noqa: E731
    return EquilibriumBranch(
        speed=mask(speeds, nan), state=mask(xs, nan), shift=mask(shift, nan), max_real=mask(jnp.real(top), nan),
        frequency=mask(jnp.abs(jnp.imag(top)) / (2 * jnp.pi), nan), stable=stable & conv, converged=conv,
        real_crossing=change(det_sign) | (change(real_unstable) & conv),
        hopf=change(complex_unstable), result=jnp.where(ok, RESULT.ok, RESULT.failed).astype(jnp.int32))


def equilibrium_branch(model: AbstractVehicleModel, v_start: ArrayLike, v_stop: ArrayLike, n: int = 41, *,
                       state: ArrayLike | None = None) -> EquilibriumBranch:
    """A steady state of ``model`` followed over ``n`` speeds from ``v_start`` to ``v_stop`` [m/s] (either order).

    ``state``: where Newton starts at ``v_start`` (a full state of the model, e.g. the end of a
    :func:`jaxrail.simulate` run that came to rest off-centre); default the centred state. At each speed the steady
    state is solved by Newton's method from the previous one, and its stability and bifurcations come from the
    Jacobian's eigenvalues (module docstring). Pure: ``jit``/``vmap`` compatible.

    Returns an :class:`EquilibriumBranch` (speeds [m/s], states, shifts [m], largest real part [1/s] and its
    frequency [Hz], stability, real crossings (fold or pitchfork) and Hopf points, result code).

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle())
        >>> branch = jr.equilibrium_branch(model, 20.0, 150.0)     # the centred state: stable up to V_c
        >>> branch.speed[branch.hopf]                              # the first speed past the Hopf point
    """
    v0, v1 = jnp.asarray(v_start, float), jnp.asarray(v_stop, float)
    require((v0 > 0) & (v1 > 0), "equilibrium_branch: v_start and v_stop must be > 0 [m/s]", got=jnp.stack([v0, v1]))
    if int(n) < 2:
        raise ValueError("equilibrium_branch: n must be >= 2 (speeds of the grid).")
    if state is None:
        x0 = model.centred_state()
    else:
        x0 = jnp.asarray(state, float)
        if x0.shape != (model.n_state,):
            raise ValueError(f"equilibrium_branch: state must have the model's {model.n_state} states "
                             f"({', '.join(model.state_names)}), got shape {x0.shape}")
        require(jnp.all(jnp.isfinite(x0)), "equilibrium_branch: state must be finite")
    return _branch(model, jnp.linspace(v0, v1, int(n)), x0)
