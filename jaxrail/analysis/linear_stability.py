"""Linearization of any vehicle model and its linear critical speed (the Hopf crossing of the linearized motion).

- :func:`linearize`: the state matrix ``J = d f / d y`` at the model's centred state (``jax.jacfwd``);
- :func:`linear_critical_speed`: the lowest speed in ``[v_min, v_max]`` at which an eigenvalue of
  ``linearize(model, V)`` crosses ``Re lambda = 0``, with exact derivatives by the implicit function theorem.

Both use only the model contract (:class:`jaxrail.models.AbstractVehicleModel`), so they work on every model.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from ..core.cache import stored_jit
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, require
from ..models.base import AbstractVehicleModel

__all__ = ["linearize", "linear_critical_speed", "state_matrix"]


def state_matrix(model: AbstractVehicleModel, speed, lateral: bool = True) -> Array:
    """``J`` at ``speed`` without checks (pure: jit/vmap/grad); see :func:`linearize`.

    One jitted function: the critical-speed search evaluates ``J`` under ``vmap`` (the scan), ``jvp`` (the Newton
    steps) and ``grad`` (the implicit derivative), and JAX then traces the model once for all of them.
    """
    return _state_matrix(model, as_array(speed), bool(lateral))


@stored_jit
def _state_matrix(model, speed, lateral):
    x0 = model.centred_state()
    args = model.solver_args(speed, 0.0)
    J = jax.jacfwd(lambda x: model.vector_field(jnp.zeros(()), x, args))(x0)
    if not lateral:
        return J
    idx = jnp.asarray(model.lateral_indices)
    return J[jnp.ix_(idx, idx)]


def linearize(model: AbstractVehicleModel, speed: ArrayLike, *, lateral: bool = True) -> Array:
    """State matrix of a model linearized about its centred equilibrium at ``speed`` [m/s] (``jax.jacfwd``).

    ``dx/dT = J x`` for the model's lateral state (``model.lateral_indices``; for :class:`jaxrail.FirstOrderModel`
    ``x = (v, phi, psi, v', phi', psi')`` [m, rad, rad, m/s, rad/s, rad/s] plus the track deflections ``d_i`` with
    a flexible track) when ``lateral`` (the default); the full ``n_state`` square matrix otherwise. Eigenvalues in
    1/s. For the first-order model, ``eig(J) ~ eig(A_dimless) W / ell`` of (54,23b) to ``O(gamma0)``.

    Validity: ``speed > 0``; symmetric profiles (the centred position is an equilibrium on the perfect track).

    Example:
        >>> J = jr.linearize(jr.FirstOrderModel(jr.examples.two_axle()), speed=30.0)   # (6, 6)
    """
    V = as_array(speed)
    require(V > 0, "linearize: speed must be > 0 [m/s]", got=V)
    return _linearize(model, V, lateral)


@stored_jit
def _linearize(model, V, lateral):
    return state_matrix(model, V, lateral)


def _growth(model, V):
    """Largest real part of the eigenvalues of ``J(V)`` [1/s]."""
    return jnp.max(jnp.real(jnp.linalg.eigvals(state_matrix(model, V))))


def _rayleigh(model, V, left, right):
    """``Re(w^T J(V) v)`` with fixed eigenvectors (``w^T v = 1``): the crossing eigenvalue's real part at the
    point where they were computed, and its exact first derivative in the model there."""
    J = state_matrix(model, V)
    return jnp.real(left @ J.astype(right.dtype) @ right)


def _crossing_eigen(model, V):
    """Real part ``f`` of the eigenvalue with the largest real part at ``V``, ``df/dV`` from the left and right
    eigenvectors (``d lambda = w^T (dJ/dV) v`` with ``w^T v = 1``), and the eigenvectors."""
    J, dJ = jax.jvp(lambda x: state_matrix(model, x), (V,), (jnp.ones_like(V),))
    lam, vec = jnp.linalg.eig(J)
    k = jnp.argmax(jnp.real(lam))
    right = vec[:, k]
    left = jnp.linalg.solve(vec.T, jnp.zeros_like(right).at[k].set(1.0))  # row k of vec^-1
    dlam = left @ dJ.astype(right.dtype) @ right
    return jnp.real(lam[k]), jnp.real(dlam), left, right


@stored_jit
def _critical(model, v_min, v_max, n_scan, n_iter):
    m = jax.lax.stop_gradient(model)
    Vs = jax.lax.stop_gradient(jnp.linspace(v_min, v_max, n_scan))
    g = jax.vmap(lambda V: _growth(m, V))(Vs)
    unstable = g > 0
    low = unstable[0]
    found = jnp.any(unstable[1:]) & ~low
    k = jnp.clip(jnp.argmax(unstable), 1, n_scan - 1)

    def step(_, c):
        # safeguarded Newton on f(V) = Re lambda_max(V): a Newton step where it stays inside the bracket, else
        # bisection; the bracket [lo, hi] keeps f(lo) <= 0 < f(hi)
        lo, hi, V = c[:3]
        f, df, w, v = _crossing_eigen(m, V)
        lo, hi = jnp.where(f > 0, lo, V), jnp.where(f > 0, V, hi)
        Vn = V - f / jnp.where(df != 0, df, 1.0)
        inside = (df != 0) & (Vn > lo) & (Vn < hi)
        return lo, hi, jnp.where(inside, Vn, 0.5 * (lo + hi)), V, f, df, w, v

    n = len(model.lateral_indices)
    zc = jnp.zeros(n, dtype=complex)
    z = jnp.zeros(())
    init = (Vs[k - 1], Vs[k], 0.5 * (Vs[k - 1] + Vs[k]), z, z, z + 1.0, zc, zc)
    *_, Ve, f, df, w, v = jax.lax.fori_loop(0, n_iter, step, init)
    # the last Newton correction as the value, and the implicit function theorem on Re lambda(V, model) = 0 for
    # the derivative: dVc = -(d Re lambda / d model) / (d Re lambda / dV), with the eigenvectors held fixed
    df = jnp.where(found & (df != 0), df, 1.0)
    r = _rayleigh(model, Ve, w, v)
    Vc = Ve - (jax.lax.stop_gradient(f) + r - jax.lax.stop_gradient(r)) / df
    return jnp.where(low, 0.0, jnp.where(found, Vc, jnp.inf))


def linear_critical_speed(model: AbstractVehicleModel, v_min: ArrayLike, v_max: ArrayLike, *, n_scan: int = 64,
                          n_iter: int = 24) -> Array:
    """Linear critical speed [m/s] of any model: the lowest speed in ``[v_min, v_max]`` at which an eigenvalue of
    ``linearize(model, V)`` crosses ``Re lambda = 0``.

    Method: ``max Re lambda`` on ``n_scan`` equidistant speeds brackets the first crossing; ``n_iter``
    safeguarded Newton steps on the real part of the crossing eigenvalue (its derivative from the left and right
    eigenvectors, ``d lambda = w^T (dJ/dV) v / (w^T v)``; a bisection of the bracket wherever a Newton step would
    leave it) converge to the crossing (quadratically once the bracket is small). Derivatives with respect to the model come from the implicit function
    theorem on ``Re lambda(V_c, model) = 0``; the scan and the iterations are never differentiated.

    Returns ``inf`` if no eigenvalue crosses in the interval (stable on it, or a crossing between two scan
    points that recrosses before the next: refine ``n_scan``), ``0`` if the model is already unstable at
    ``v_min``. ``jit``/``vmap``/``grad`` compatible (the model may be traced; ``v_min``, ``v_max`` are arrays).

    Validity: as :func:`linearize`; an eigenvalue that sits exactly on ``Re lambda = 0`` at every speed (a free
    rigid-body mode) must be removed from the model's ``lateral_indices``.

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle())
        >>> jr.linear_critical_speed(model, 20.0, 150.0)         # m/s
        >>> jax.grad(lambda m: jr.linear_critical_speed(m, 20.0, 150.0))(model).vehicle.rho0_wheel
    """
    lo, hi = as_array(v_min), as_array(v_max)
    require(lo > 0, "linear_critical_speed: v_min must be > 0 [m/s]", got=lo)
    require(hi > lo, "linear_critical_speed: v_max must exceed v_min [m/s]", got=hi)
    if int(n_scan) < 2:
        raise ValueError("linear_critical_speed: n_scan must be >= 2.")
    return _critical(model, lo, hi, int(n_scan), int(n_iter))
