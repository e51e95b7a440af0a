"""Linearization of any vehicle model and its linear critical speed (the Hopf crossing of the linearized motion).

- :func:`linearize`: the state matrix ``J = d f / d y`` at the model's centred state (``jax.jacfwd``);
- :func:`linear_critical_speed`: the lowest speed in ``[v_min, v_max]`` at which an eigenvalue of
  ``linearize(model, V)`` crosses ``Re lambda = 0``, with exact derivatives by the implicit function theorem.

Both use only the model contract (:class:`jaxrail.models.AbstractVehicleModel`), so they work on every model.
"""

from __future__ import annotations

import equinox as eqx
import jax
import jax.numpy as jnp

from ..core.cache import stored_jit
from ..core._custom_types import Array, ArrayLike
from ..core.checks import as_array, require
from ..core.results import RESULT
from ..models.base import AbstractVehicleModel
from .hopf import SpeedTerms, structured_crossing, structured_terms

__all__ = ["linearize", "linear_critical_speed", "linear_critical_mode", "LinearCriticalMode", "speed_terms",
           "state_matrix"]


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


def _scan(model, v_min, v_max, n_scan, n_iter):
    """The scan of ``max Re lambda`` on ``n_scan`` speeds and ``n_iter`` safeguarded Newton steps on the crossing
    eigenvalue (``method="scan"``; no derivatives): the last iterate ``V``, ``Re lambda`` and ``d Re lambda/dV``
    there, the left and right eigenvectors, the eigenvalue, and the result code."""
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
    code = jnp.where(low, RESULT.unstable_at_low_speed, jnp.where(found, RESULT.ok, RESULT.stable))
    return Ve, f, df, w, v, code


def _mode_from(V, f, dfdV, w, v, code, J_of):
    """Speed [m/s] with implicit-function-theorem derivatives, the crossing eigenvalue and the normalized
    eigenvectors, from a crossing found without derivatives. ``J_of(V)`` is the differentiable state matrix."""
    crossing = code == RESULT.ok
    n = v.shape[0]
    e0 = jnp.zeros(n, complex).at[0].set(1.0)
    v = jnp.where(crossing, v, e0)
    w = jnp.where(crossing, w, e0)
    wv = w @ v
    wv = jnp.where(wv != 0, wv, jnp.ones((), complex))
    V = jax.lax.stop_gradient(jnp.where(crossing, V, 1.0))
    dfdV = jnp.where(crossing & (dfdV != 0), dfdV, 1.0)
    # Re lambda(V, model) = 0: dVc = -(d Re lambda / d model) / (d Re lambda / dV), eigenvectors held fixed
    rq = w @ (J_of(V).astype(complex) @ v) / wv  # = lambda with the eigenvectors held fixed
    r = jnp.real(rq)
    Vc = V - (jax.lax.stop_gradient(f) + r - jax.lax.stop_gradient(r)) / dfdV
    speed = jnp.where(crossing, Vc, jnp.where(code == RESULT.stable, jnp.inf,
                                              jnp.where(code == RESULT.unstable_at_low_speed, 0.0, jnp.nan)))
    lam = jax.lax.stop_gradient(jnp.where(crossing, rq, jnp.full((), jnp.nan, complex)))
    # eigenvectors: the right one of unit norm with its largest component real and positive, w^T v = 1
    k = jnp.argmax(jnp.abs(v))
    v = v * (jnp.conj(v[k]) / jnp.abs(v[k]).astype(complex)) / jnp.linalg.norm(v).astype(complex)
    w = w / (w @ v)
    nan = jnp.full(n, jnp.nan, complex)
    return speed, lam, jnp.where(crossing, v, nan), jnp.where(crossing, w, nan)


def _structured(model, v_min, v_max, method, n_scan):
    terms = speed_terms(model, v_min, v_max)
    c = structured_crossing(terms, v_min, v_max, method, n_scan)
    V = 1.0 / jnp.where(c.result == RESULT.ok, c.u, 1.0)
    T = jax.lax.stop_gradient(terms)
    x, w = c.x, c.w
    wx = w @ x
    dfdV = jnp.real(w @ (T.dV(V).astype(complex) @ x) / jnp.where(wx != 0, wx, jnp.ones((), complex)))
    return (*_mode_from(V, jnp.real(c.lam), dfdV, w, x, c.result, terms), c.result)


_METHODS = ("auto", "eigen", "sign", "scan")


def _method_for(model, method):
    if method not in _METHODS:
        raise ValueError(f"linear_critical_speed: method must be one of {', '.join(map(repr, _METHODS))}, "
                         f"got {method!r}.")
    if method != "scan" and not model.speed_structure:
        if method != "auto":
            raise ValueError(f"linear_critical_speed: {type(model).__name__} does not declare the structure "
                             f"J0 + J1/V + J2 V (speed_structure = False); use method='auto' or 'scan'.")
        return "scan"
    return method


@stored_jit
def _critical_mode(model, v_min, v_max, n_scan, n_iter, method):
    """Speed, crossing eigenvalue, right and left eigenvectors and result code: the one program of
    :func:`linear_critical_speed` and :func:`linear_critical_mode`."""
    if method == "scan":
        Ve, f, df, w, v, code = _scan(model, v_min, v_max, n_scan, n_iter)
        return (*_mode_from(Ve, f, df, w, v, code, lambda V: state_matrix(model, V)), code)
    return _structured(model, v_min, v_max, method, n_scan)


def _checked_range(v_min, v_max, n_scan, name):
    lo, hi = as_array(v_min), as_array(v_max)
    require(lo > 0, f"{name}: v_min must be > 0 [m/s]", got=lo)
    require(hi > lo, f"{name}: v_max must exceed v_min [m/s]", got=hi)
    if int(n_scan) < 2:
        raise ValueError(f"{name}: n_scan must be >= 2.")
    return lo, hi


def linear_critical_speed(model: AbstractVehicleModel, v_min: ArrayLike, v_max: ArrayLike, *, n_scan: int = 64,
                          n_iter: int = 24, method: str = "auto") -> Array:
    """Linear critical speed [m/s] of any model: the lowest speed in ``[v_min, v_max]`` at which an eigenvalue of
    ``linearize(model, V)`` crosses ``Re lambda = 0``.

    Methods:

    - ``"auto"`` (default): for a model with ``speed_structure`` (every wheel-rail model of jaxrail on a rigid
      track), the structured linearization ``J(V) = J0 + J1/V + J2 V`` (:func:`jaxrail.speed_terms`, one batched
      ``jacfwd``); the stability of ``J`` at ``n_scan`` equidistant speeds brackets the first crossing, and the
      unstable branches at the bracket's upper end are followed to ``Re lambda = 0`` by safeguarded Newton steps
      with one LU factorization each (``docs/performance.md``). On the CPU the stability decisions are LAPACK
      eigenvalues; on a GPU the matrix sign function (inverses only), so that nothing runs on the host. Other
      models use ``"scan"``; ``n_iter`` is not needed by the structured search (accepted as a hint).
    - ``"eigen"``, ``"sign"``: the structured search with LAPACK eigenvalues or with the sign function, on any
      platform.
    - ``"scan"``: ``max Re lambda`` of ``linearize(model, V)`` on the same ``n_scan`` speeds, then ``n_iter``
      safeguarded Newton steps on the crossing eigenvalue, each with a new ``jacfwd`` and eigendecomposition.

    All methods decide on the same grid: a mode unstable only between two of the ``n_scan`` speeds is not seen
    (refine ``n_scan``). Derivatives with respect to the model come from the implicit function theorem on
    ``Re lambda(V_c, model) = 0``; the search itself is never differentiated.

    Returns ``inf`` if no eigenvalue crosses on the grid, ``0`` if the model is already unstable at ``v_min``,
    ``nan`` where the search failed (a structured model whose check speed disagrees, a branch that does not
    converge). ``jit``/``vmap``/``grad`` compatible (the model may be traced; ``v_min``, ``v_max`` are
    arrays).

    Validity: as :func:`linearize`; an eigenvalue that sits exactly on ``Re lambda = 0`` at every speed (a free
    rigid-body mode) must be removed from the model's ``lateral_indices``.

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle())
        >>> jr.linear_critical_speed(model, 20.0, 150.0)         # m/s
        >>> jax.grad(lambda m: jr.linear_critical_speed(m, 20.0, 150.0))(model).vehicle.rho0_wheel
    """
    lo, hi = _checked_range(v_min, v_max, n_scan, "linear_critical_speed")
    return _critical_mode(model, lo, hi, int(n_scan), int(n_iter), _method_for(model, method))[0]


class LinearCriticalMode(eqx.Module):
    """The mode that crosses at a model's linear critical speed (:func:`linear_critical_mode`).

    Fields: ``speed`` [m/s] (``inf``: no crossing, ``0``: unstable at ``v_min``, ``nan``: failed);
    ``eigenvalue`` ``lambda = i omega`` [1/s] at the crossing; ``frequency`` ``omega / 2 pi`` [Hz];
    ``wavelength`` ``V_c / f`` [m]; ``eigenvector`` (lateral state, complex) of unit norm with its largest
    component real and positive; ``left_eigenvector`` with ``w^T J = lambda w^T`` and ``w^T v = 1``; ``result``
    a :class:`~jaxrail.RESULT` code. All but ``speed`` and ``result`` are NaN unless ``result == RESULT.ok``.
    """

    speed: Array
    eigenvalue: Array
    frequency: Array
    wavelength: Array
    eigenvector: Array
    left_eigenvector: Array
    result: Array

    def __repr__(self):
        import numpy as np

        from ..core.display import concrete, quantity
        from ..core.results import results_summary

        if not concrete(self):
            return super().__repr__()
        code = np.asarray(self.result)
        batch = f"{code.size} modes: " if code.size > 1 else ""
        return (f"LinearCriticalMode({batch}speed={quantity(self.speed, 'm/s')} "
                f"({quantity(self.speed, 'km/h', scale=3.6)}), frequency={quantity(self.frequency, 'Hz')}, "
                f"wavelength={quantity(self.wavelength, 'm')}, result: {results_summary(code, context='critical_speed')})")


def linear_critical_mode(model: AbstractVehicleModel, v_min: ArrayLike, v_max: ArrayLike, *, n_scan: int = 64,
                         n_iter: int = 24, method: str = "auto") -> LinearCriticalMode:
    """The linear critical speed with its mode: the crossing eigenvalue, frequency, wavelength and eigenvectors.

    The same search as :func:`linear_critical_speed` (same arguments, same speed and derivatives). The
    eigenvector is the starting direction of a limit-cycle branch at the Hopf point.

    Example:
        >>> mode = jr.linear_critical_mode(jr.SuspendedModel(jr.examples.bogie_coach()), 10.0, 400.0)
        >>> mode.speed, mode.frequency        # m/s, Hz
    """
    lo, hi = _checked_range(v_min, v_max, n_scan, "linear_critical_mode")
    speed, lam, v, w, code = _critical_mode(model, lo, hi, int(n_scan), int(n_iter), _method_for(model, method))
    omega = jnp.abs(jnp.imag(lam))
    f = omega / (2 * jnp.pi)
    return LinearCriticalMode(speed=speed, eigenvalue=lam, frequency=f,
                              wavelength=jnp.where(f > 0, speed / jnp.where(f > 0, f, 1.0), jnp.inf),
                              eigenvector=v, left_eigenvector=w, result=code)


def speed_terms(model: AbstractVehicleModel, v_min: ArrayLike = 10.0, v_max: ArrayLike = 400.0) -> SpeedTerms:
    """The structured linearization ``J(V) = J0 + J1 / V + J2 V`` [1/s] of a model's lateral state matrix.

    One batched ``jax.jacfwd`` of the vector field at the centred state (:func:`linearize`) at the speeds
    ``g (0.5, 1, 2)``, ``g = sqrt(v_min v_max)`` [m/s], gives the three matrices; a fourth speed, ``1.37 g``,
    checks them (``residual``, the relative mismatch there: ~1e-14 for a model with the structure). Exact for a
    model whose ``speed_structure`` is true (every wheel-rail model of jaxrail: creepages ~ ``1/V``, gyroscopic
    and spin terms ~ ``V``). Pure: ``jit``/``vmap``/``grad`` compatible.

    Example:
        >>> terms = jr.speed_terms(jr.FirstOrderModel(jr.examples.two_axle()))
        >>> terms(30.0)        # = jr.linearize(model, 30.0)
    """
    return structured_terms(lambda V: state_matrix(model, V), as_array(v_min), as_array(v_max))
