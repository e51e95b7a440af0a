"""The linear critical speed of an n-state model from its structured linearization ``J(V) = J0 + J1 / V + J2 V``.

A wheel-rail model's lateral state matrix at the centred state depends on the speed in two ways only: creepages
are velocities divided by ``V`` (``J1 / V``) and gyroscopic and spin terms grow with ``V`` (``J2 V``). Three
linearizations (one batched ``jax.jacfwd`` over four speeds, the fourth a check) give ``J0, J1, J2``
(:func:`jaxrail.speed_terms`); after that a state matrix at any speed is a sum of three matrices, with no new
differentiation of the model.

The crossing search works with ``u = 1/V`` (``J`` is affine in ``u`` when ``J2 = 0``) and returns the lowest
speed of ``[v_min, v_max]`` at which an eigenvalue reaches ``Re lambda = 0``, with the decisions of a scan:

1. **Scan.** The stability of ``J`` at ``n_scan`` equidistant speeds gives ``V_c = 0`` (unstable at ``v_min``),
   ``V_c = inf`` (stable at every speed of the grid), or the bracket ``[lo, hi]`` below the first unstable speed.
   The grid is decided from ``v_min`` up, :data:`SCAN_BLOCK` speeds per batched call, and stops after the block
   that holds the first unstable speed. Under ``vmap`` the loop runs until the last set of the batch has found its
   own, and the sets already done probe ``-I`` meanwhile (a fraction of the cost of a state matrix).
2. **Branches.** Every unstable eigenvalue at ``hi`` crossed inside the bracket. The :data:`BRANCHES` whose
   first-order prediction ``u - Re lambda / Re(d lambda/du)`` lies lowest in speed are each followed to
   ``Re lambda(u) = 0`` by safeguarded Newton steps (a bisection of the branch's own bracket wherever a Newton
   step would leave it), each step followed by one inverse iteration with the predicted eigenvalue as shift for
   the right and left eigenvectors (one complex LU factorization), so that the iteration stays on its branch.
   The lowest converged crossing is ``V_c``; none converged is a failure (``nan``), never a silent answer.

What is guaranteed: the decisions (``0``, ``inf``, the bracket) are those of the eigenvalues on the grid, as for
``method="scan"``: a mode unstable only between two grid speeds is not seen. Inside the bracket the crossing is
found to rounding, with no further differentiation of the model and no further eigendecomposition.

Two implementations are chosen per platform (``jax.lax.platform_dependent``). On the CPU the decisions are
LAPACK's eigenvalues. Elsewhere (GPU) no eigendecomposition is used at all, because JAX runs a nonsymmetric
``eig`` on the host CPU there: the decisions count unstable eigenvalues with the matrix sign function (Newton's
iteration ``X <- (mu X + (mu X)^-1) / 2`` with determinant scaling: LU factorizations only; the count is
``(n + tr sign(J)) / 2``), :data:`SIGN_BISECTIONS` bisections narrow the bracket, the unstable pair at its upper
end comes from the two-dimensional range of the spectral projector ``(I + sign J) / 2``, and the same Newton
iteration polishes it. Derivatives, on both paths, follow from the implicit function theorem on
``Re lambda(V_c, model) = 0`` with the eigenvectors held fixed.
"""

from __future__ import annotations

import functools

import equinox as eqx
import jax
import jax.numpy as jnp
import jax.scipy.linalg as jsl
import numpy as np

from ..core._custom_types import Array
from ..core.results import RESULT

__all__ = ["SpeedTerms", "structured_terms", "Crossing", "structured_crossing", "matrix_sign", "unstable_count",
           "SCAN_BLOCK", "BRANCHES", "LAPACK_BISECTIONS", "SIGN_BISECTIONS", "TRACK_STEPS", "STRUCTURE_RTOL"]

SCAN_BLOCK = 1  #: grid speeds probed per batched call; the scan stops after the block of the first unstable one
BRANCHES = 2  #: unstable branches followed from the upper end of the bracket (CPU path)
LAPACK_BISECTIONS = 0  #: bisections of the scan's bracket decided by LAPACK eigenvalues (CPU path)
SIGN_BISECTIONS = 12  #: bisections decided by the matrix sign function (eig-free path)
TRACK_STEPS = 8  #: safeguarded Newton steps per branch
STRUCTURE_RTOL = 1e-8  #: largest relative mismatch of J0 + J1/V + J2 V at the check speed
_CONVERGED = 1e-8  #: |Re lambda| / |lambda| of a converged branch
_SIGN_ITERATIONS = 26  #: Newton steps of the matrix sign function (quadratic; scaled)
_FIT = (0.5, 1.0, 2.0)  #: fit speeds, in units of sqrt(v_min v_max)
_CHECK = 1.37  #: check speed, same unit


class SpeedTerms(eqx.Module):
    """``J(V) = J0 + J1 / V + J2 V`` [1/s]: a model's lateral state matrix as a function of the speed ``V`` [m/s].

    ``residual`` is the relative mismatch ``max|J_fit - J| / max|J|`` at a fourth speed (about 1e-14 for a
    model that has the structure). Validity: the centred state on a perfect straight rigid track; for the first-order
    model ``J`` is the state matrix whose ``O(gamma0)`` limit is the report's linear model (54,23b).

    Example:
        >>> terms = jr.speed_terms(jr.SuspendedModel(jr.examples.bogie_coach()), 10.0, 400.0)
        >>> terms(120.0)        # = jr.linearize(model, 120.0) to rounding
    """

    J0: Array
    J1: Array
    J2: Array
    residual: Array

    def __call__(self, speed) -> Array:
        return self.J0 + self.J1 / speed + self.J2 * speed

    def at_u(self, u) -> Array:
        """``J`` at ``u = 1/V`` [s/m]."""
        return self.J0 + self.J1 * u + self.J2 / u

    def du(self, u) -> Array:
        """``dJ/du`` at ``u = 1/V``."""
        return self.J1 - self.J2 / u**2

    def dV(self, V) -> Array:
        """``dJ/dV`` at ``V`` [m/s]."""
        return -self.J1 / V**2 + self.J2


def structured_terms(state_matrix, v_min, v_max) -> SpeedTerms:
    """:class:`SpeedTerms` from ``state_matrix(V)`` (evaluated under ``vmap`` at four speeds around
    ``sqrt(v_min v_max)``: three to fit, one to check)."""
    g = jnp.sqrt(jnp.asarray(v_min, float) * jnp.asarray(v_max, float))
    speeds = g * jnp.asarray(_FIT + (_CHECK,))
    Js = jax.vmap(state_matrix)(speeds)
    V = speeds[:3]
    A = jnp.stack([jnp.ones_like(V), 1.0 / V, V], axis=1)  # rows (1, 1/V, V)
    n = Js.shape[-1]
    coef = jnp.linalg.solve(A, Js[:3].reshape(3, n * n)).reshape(3, n, n)
    terms = SpeedTerms(coef[0], coef[1], coef[2], jnp.zeros(()))
    fit = terms(speeds[3])
    residual = jnp.max(jnp.abs(fit - Js[3])) / jnp.maximum(jnp.max(jnp.abs(Js[3])), jnp.finfo(float).tiny)
    return SpeedTerms(coef[0], coef[1], coef[2], residual)


class Crossing(eqx.Module):
    """A crossing found by :func:`structured_crossing` (no derivatives): ``u = 1/V`` [s/m], the eigenvalue
    ``lam`` [1/s] (``Re lam ~ 0``), its right and left eigenvectors ``x``, ``w`` (``w^T J = lam w^T``) and a
    :class:`~jaxrail.RESULT` code (``ok``, ``stable``, ``unstable_at_low_speed`` or ``failed``)."""

    u: Array
    lam: Array
    x: Array
    w: Array
    result: Array


def _c(x):
    return jnp.asarray(x).astype(complex)


def _after(value, *deps):
    """``value``, computed only after ``deps``: a data dependency between two LAPACK calls that would otherwise be
    independent. XLA's CPU runtime may run independent custom calls at once, and jaxlib's batched LAPACK kernels
    then wait on each other's share of the same thread pool (seen on two cores with 256-set batches: a hang).
    The dependency is a real one (``value`` turns NaN where a dependency holds a NaN, a result that is discarded
    as a failure anyway): XLA removes an ``optimization_barrier`` inside loops, and keeps this."""
    bad = jnp.zeros((), bool)
    for d in jax.tree_util.tree_leaves(deps):
        bad = bad | jnp.any(jnp.isnan(d))
    return jax.tree_util.tree_map(lambda v: jnp.where(bad, jnp.asarray(jnp.nan, v.dtype), v), value)


# -- the branch iteration (shared by both paths) ------------------------------------------------------------------
def _track(T: SpeedTerms, u, lam, x, w, b, steps):
    """Follow the eigenvalue ``lam`` (eigenvectors ``x``, ``w``) at ``u`` (where ``Re lam > 0``) toward lower
    speed (``u`` up to ``b``, where it is taken stable) to ``Re lam = 0`` by safeguarded Newton steps."""
    n = x.shape[0]
    eye = jnp.eye(n, dtype=x.dtype)

    def body(_, c):
        u, lam, x, w, a, b = c
        f = lam.real
        a, b = jnp.where(f > 0, u, a), jnp.where(f > 0, b, u)  # Re lam > 0 at a, < 0 at b
        dl = (w @ (T.du(u).astype(x.dtype) @ x)) / (w @ x)
        fp = dl.real
        un = u - f / jnp.where(fp != 0, fp, 1.0)
        lo, hi = jnp.minimum(a, b), jnp.maximum(a, b)
        newton = (fp != 0) & (un >= lo) & (un <= hi)
        un = jnp.where(newton, un, 0.5 * (a + b))
        # converged: stay (a bisection step from a root approached from one side would leave it)
        un = jnp.where(jnp.abs(f) <= 1e-13 * jnp.abs(lam), u, un)
        shift = lam + _c(un - u) * dl
        shift = shift + _c(1e-12 * (1.0 + jnp.abs(shift)))  # never exactly an eigenvalue
        Jn = T.at_u(un).astype(x.dtype)
        lu = jsl.lu_factor(Jn - shift * eye)
        x = jsl.lu_solve(lu, x)
        w = jsl.lu_solve(lu, _after(w, x), trans=1)
        x = x / _c(jnp.linalg.norm(x))
        w = w / _c(jnp.linalg.norm(w))
        lam = (w @ (Jn @ x)) / (w @ x)
        return un, lam, x, w, a, b

    u, lam, x, w, _, _ = jax.lax.fori_loop(0, steps, body, (u, lam, x, w, u, b))
    ok = (jnp.abs(lam.real) <= _CONVERGED * jnp.abs(lam)) & jnp.isfinite(u) & jnp.all(jnp.isfinite(x))
    return u, lam, x, w, ok


def _branches(T, u, lam, X, Xi, b):
    """Follow the :data:`BRANCHES` unstable eigenvalues (``Im >= 0``) whose linear prediction crosses lowest in
    speed; the lowest converged crossing."""
    dl = jnp.sum(Xi * (T.du(u).astype(X.dtype) @ X).T, axis=1)  # w_k dJ/du x_k with w_k x_k = 1
    unstable = (lam.real > 0) & (lam.imag >= 0)
    falling = dl.real < 0
    u_pred = jnp.where(falling, u - lam.real / jnp.where(falling, dl.real, -1.0), u)
    key = jnp.where(unstable, u_pred, -jnp.inf)
    k = min(BRANCHES, lam.shape[0])
    _, idx = jax.lax.top_k(key, k)
    track = jax.vmap(lambda j: _track(T, u, lam[j], X[:, j], Xi[j], b, TRACK_STEPS))
    us, lams, xs, ws, ok = track(idx)
    ok = ok & unstable[idx] & (us >= u) & (us <= b * (1 + 1e-12))
    best = jnp.argmax(jnp.where(ok, us, -jnp.inf))
    return us[best], lams[best], xs[best], ws[best], jnp.any(ok)


def _bracket(T: SpeedTerms, v_min, v_max, probe, n_scan, n):
    """The first unstable speed of ``n_scan`` equidistant speeds of ``[v_min, v_max]``, then ``n`` bisections of
    the interval below it: whether ``v_min`` is unstable, whether any probe is, and a bracket ``[lo, hi]`` (stable
    at ``lo``, unstable at ``hi``) with the ``aux`` of ``hi``.

    The grid is probed from ``v_min`` up in blocks of :data:`SCAN_BLOCK` speeds (one batched
    ``probe(J) -> (unstable, aux)`` per block), and the scan stops after the block that holds the first unstable
    speed: the decisions are those of the whole grid, and the speeds above that block are never probed. Each
    bisection waits for the previous probe (see :func:`_after`)."""
    blk = min(SCAN_BLOCK, n_scan)
    n_blocks = -(-n_scan // blk)
    speeds = jnp.linspace(v_min, v_max, n_scan)
    padded = jnp.concatenate([speeds, jnp.full((n_blocks * blk - n_scan,), v_max)])  # repeats of v_max
    none = n_blocks * blk
    _, aux0 = jax.eval_shape(probe, T(v_min))
    aux0 = jax.tree_util.tree_map(lambda a: jnp.zeros(a.shape, a.dtype), aux0)

    def more(c):
        i, first, _ = c
        return (i < n_blocks) & (first == none)

    idle = -jnp.eye(T.J0.shape[0], dtype=T.J0.dtype)

    def block(c):
        i, first, aux = c
        V = jax.lax.dynamic_slice(padded, (i * blk,), (blk,))
        # under vmap the loop runs until the last set of the batch is done, and the sets done before it probe a
        # diagonal matrix (LAPACK balances it in a fraction of the time of a state matrix; the result is not used)
        done = first != none
        unstable, aux_b = jax.vmap(lambda V: probe(jnp.where(done, idle, T(V))))(V)
        j = jnp.argmax(unstable)
        hit = jnp.any(unstable)
        aux = jax.tree_util.tree_map(lambda a, b: jnp.where(hit, b[j], a), aux, aux_b)
        return i + 1, jnp.where(hit, i * blk + j, first), aux

    _, first, aux = jax.lax.while_loop(more, block, (jnp.asarray(0), jnp.asarray(none), aux0))
    low = first == 0
    found = (first >= 1) & (first < n_scan)
    k = jnp.clip(first, 1, n_scan - 1)

    def body(_, c):
        lo, hi, aux = c
        mid = 0.5 * (lo + hi)
        unstable, aux_m = probe(_after(T(mid), lo, hi))
        return jnp.where(unstable, lo, mid), jnp.where(unstable, mid, hi), jax.tree_util.tree_map(
            lambda a, b: jnp.where(unstable, a, b), aux_m, aux)

    lo, hi, aux = jax.lax.fori_loop(0, n, body, (speeds[k - 1], speeds[k], aux))
    return low, found, lo, hi, aux


def _result(low, top, u, lam, x, w, ok):
    code = jnp.where(low, RESULT.unstable_at_low_speed,
                     jnp.where(~top, RESULT.stable, jnp.where(ok, RESULT.ok, RESULT.failed)))
    return Crossing(u, lam, x, w, code)


def _finite(J):
    """``J`` with non-finite entries zeroed (LAPACK's nonsymmetric eigensolver may not return on NaN input); the
    callers only use the results where ``J`` was finite."""
    return jnp.where(jnp.isfinite(J), J, 0.0)


def _probe_lapack(J):
    return jnp.max(jnp.linalg.eigvals(_finite(J)).real) > 0, jnp.zeros(())


def _lapack_crossing(T, v_min, v_max, n_scan):
    low, top, lo, hi, _ = _bracket(T, v_min, v_max, _probe_lapack, n_scan, LAPACK_BISECTIONS)
    lam, X = jnp.linalg.eig(_finite(_after(T(hi), lo)))
    Xi = jnp.linalg.inv(_after(X, lam))
    u, lam, x, w, ok = _branches(T, 1.0 / hi, lam, X, Xi, 1.0 / lo)
    return _result(low, top, u, lam, x, w, ok)


# -- the eig-free path ----------------------------------------------------------------------------------------------
def matrix_sign(J, iterations: int = _SIGN_ITERATIONS) -> Array:
    """``sign(J)`` by Newton's iteration ``X <- (mu X + (mu X)^-1) / 2``, ``mu = |det X|^(-1/n)`` (LU
    factorizations and inverses only; dimensionless). Validity: no eigenvalue on the imaginary axis; an eigenvalue
    with ``|Re lambda| / |lambda|`` below about ``2^-iterations`` is not resolved."""
    n = J.shape[0]
    eye = jnp.eye(n, dtype=J.dtype)

    def body(_, X):
        lu, piv = jsl.lu_factor(X)
        logdet = jnp.sum(jnp.log(jnp.abs(jnp.diagonal(lu))))
        mu = jnp.exp(-logdet / n)
        return 0.5 * (mu * X + jsl.lu_solve((lu, piv), eye) / mu)

    return jax.lax.fori_loop(0, iterations, body, J)


def unstable_count(J, iterations: int = _SIGN_ITERATIONS) -> Array:
    """Number of eigenvalues of ``J`` with ``Re lambda > 0``: ``(n + tr sign(J)) / 2`` (real; rounds to it)."""
    return _count(matrix_sign(J, iterations))


def _count(S):
    return 0.5 * (S.shape[0] + jnp.trace(S))


def _pair_from_projector(J, S):
    """The unstable pair of ``J`` from ``sign(J) = S`` whose unstable subspace has dimension two: eigenvalue
    (``Im >= 0``), right and left eigenvectors."""
    n = J.shape[0]
    rng = np.random.default_rng(7)
    Z = jnp.asarray(rng.standard_normal((n, 2)))

    def basis(P):
        Y = P @ Z
        q0 = Y[:, 0] / jnp.linalg.norm(Y[:, 0])
        y1 = Y[:, 1] - (q0 @ Y[:, 1]) * q0
        return jnp.stack([q0, y1 / jnp.linalg.norm(y1)], axis=1)

    def pair(Q, A):
        T2 = Q.T @ A @ Q
        tr, det = T2[0, 0] + T2[1, 1], T2[0, 0] * T2[1, 1] - T2[0, 1] * T2[1, 0]
        disc = (0.25 * tr**2 - det).astype(complex)
        lam = _c(0.5 * tr) + jnp.sqrt(disc)
        lam = jnp.where(lam.imag < 0, jnp.conj(lam), lam)
        y = jnp.stack([_c(T2[0, 1]), lam - _c(T2[0, 0])])
        alt = jnp.stack([lam - _c(T2[1, 1]), _c(T2[1, 0])])
        y = jnp.where(jnp.abs(y[0]) + jnp.abs(y[1]) >= jnp.abs(alt[0]) + jnp.abs(alt[1]), y, alt)
        return lam, Q.astype(complex) @ y

    P = 0.5 * (jnp.eye(n) + S)
    lam, x = pair(basis(P), J)
    _, w = pair(basis(P.T), J.T)
    return lam, x, w


def _probe_sign(J):
    S = matrix_sign(J)
    return _count(S) >= 0.5, S


def _sign_crossing(T, v_min, v_max, n_scan):
    low, top, lo, hi, S = _bracket(T, v_min, v_max, _probe_sign, n_scan, SIGN_BISECTIONS)
    lam, x, w = _pair_from_projector(T(hi), S)
    u, lam, x, w, ok = _track(T, 1.0 / hi, lam, x, w, 1.0 / lo, TRACK_STEPS)
    ok = ok & (u >= (1 - 1e-12) / hi) & (u <= (1 + 1e-12) / lo)
    return _result(low, top, u, lam, x, w, ok)


def structured_crossing(T: SpeedTerms, v_min, v_max, method: str = "auto", n_scan: int = 64) -> Crossing:
    """The first crossing of ``T`` on ``[v_min, v_max]`` [m/s] (no derivatives; see the module docstring).

    ``method``: ``"auto"`` (LAPACK eigenvalues on the CPU, the eig-free path on other platforms), ``"eigen"`` or
    ``"sign"`` (either path on any platform). A ``T.residual`` above :data:`STRUCTURE_RTOL` is a failure.
    """
    T = jax.lax.stop_gradient(T)
    v_min, v_max = jnp.asarray(v_min, float), jnp.asarray(v_max, float)
    if method == "eigen":
        c = _lapack_crossing(T, v_min, v_max, n_scan)
    elif method == "sign":
        c = _sign_crossing(T, v_min, v_max, n_scan)
    elif method == "auto":
        c = jax.lax.platform_dependent(T, v_min, v_max, cpu=functools.partial(_lapack_crossing, n_scan=n_scan),
                                       default=functools.partial(_sign_crossing, n_scan=n_scan))
    else:
        raise ValueError(f"structured_crossing: method must be 'auto', 'eigen' or 'sign', got {method!r}.")
    bad = ~(T.residual <= STRUCTURE_RTOL)
    return eqx.tree_at(lambda c: c.result, c, jnp.where(bad, RESULT.failed, c.result))
