"""Limit-cycle branches by continuation, and the nonlinear critical speed: the lowest speed of a stable cycle.

A hunting cycle of a vehicle model ``y' = f(y, V)`` (any :class:`~jaxrail.models.AbstractVehicleModel`) is a
periodic orbit: a state ``x0`` and a period ``T`` with ``phi_T(x0; V) = x0``, where ``phi_T`` is the flow over one
period. The cycles form a branch in ``(x0, T, V)`` that is born at the Hopf point of the centred state (the linear
critical speed ``V_c``, :func:`jaxrail.linear_critical_mode`). Here it is followed numerically:

- **Shooting.** ``phi_T`` is ``n_steps`` constant steps of diffrax's Tsit5 (a 5th-order Runge-Kutta method) over
  the rescaled period ``tau = t / T`` in ``[0, 1]``, written as a ``lax.scan``: the map is smooth in ``x0``, ``T``,
  ``V`` and every model parameter, forward and reverse differentiable, and its monodromy matrix
  ``M = d phi_T / d x0`` is one ``jax.jacfwd``. Its error is that of the fixed step, about
  ``(|lambda|_max T / n_steps)^5`` relative (``|lambda|_max`` the fastest rate of the model, ``T`` the period).
- **Equations.** Periodicity ``phi_T(x0) - x0 = 0`` (the model's ``cyclic_indices`` are left out: coordinates
  the rest of the state does not depend on, and states held constant), the phase condition
  ``<f(x_prev), x0 - x_prev> = 0`` (a section through the previous cycle) and the pseudo-arclength condition
  ``<t, z - z_prev> = ds`` in scaled variables ``z = (x0, T, V)``: one millimetre of the leading wheelset's
  shift, 1 % of the period and 1 % of ``V_c`` are one unit each.
- **Continuation.** A predictor along the tangent ``t`` (the null vector of the Jacobian at the last cycle),
  Broyden's method as corrector from that Jacobian (rank-one updates, no differentiation inside the corrector),
  one ``jax.jacfwd`` of the shooting map at each new cycle (its Jacobian, tangent and monodromy matrix), and a
  step ``ds`` that grows after quick convergence and halves after a failure. The first step leaves the
  Hopf point along the real part of the critical eigenvector; or, with ``cycle=(state, period)``, the branch
  starts from a given cycle made periodic at its speed by Newton's method (hunting found by simulation, on a
  branch not connected to the Hopf point).
- **Per cycle:** speed, period, amplitude per wheelset (half the peak-to-peak lateral shift, refined by a parabola
  through the three samples at each extreme), the Floquet multipliers (eigenvalues of ``M``; one is 1, the phase
  shift along the cycle), stability (every other multiplier inside the unit circle), folds (``dV/ds`` changes
  sign: a multiplier passes +1) and period doublings (a real multiplier passes -1).

The nonlinear critical speed (:func:`nonlinear_critical_speed`) is the lowest speed at which a stable cycle
exists on the branch born at the first Hopf point: the lowest fold at which the branch becomes stable, or ``V_c``
where the branch leaves the Hopf point stable and stays above it. The fold is located on the branch (regula falsi
on ``dV/ds``, on the section ``y_1 = 0`` that does not move with the parameters); the implicit function theorem on
the fold gives its derivatives with respect to the model's parameters: those of its speed from first derivatives
of the shooting map, those of its amplitude and period from the fold system ``g(y, V) = 0, g_y(y, V) phi = 0,
<phi0, phi> = 1`` (``y = (x0, T)``) in a backward pass.

Scope: only the branch connected to the first Hopf point of ``[v_min, v_max]``, or to a given cycle, is followed;
cycles on other branches (isolas, branches born at other equilibria) are out of reach of the continuation: the
ensemble diagram (:func:`jaxrail.bifurcation_diagram`) still finds them. The shooting map is as smooth as the
model's right-hand side: a deadband flange spring makes the fold's derivatives jump where the cycle first touches
it, and contact tables of real profiles need the C2 smoothing of ``jr.TabulatedGeometry.from_table(...,
smoothing=w)`` (``docs/limit_cycles.md``).
"""

from __future__ import annotations

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array, ArrayLike
from ..core.checks import require
from ..core.results import RESULT
from ..core.runtime import stored_jit
from ..models.base import START_MARGIN, AbstractVehicleModel
from .linear_stability import _checked_range, _critical_mode, _method_for

__all__ = ["LimitCycleBranch", "limit_cycles", "nonlinear_critical_speed", "NonlinearCriticalSpeed",
           "nonlinear_critical_mode"]

A_REF = 1e-3  #: the amplitude [m] of the leading wheelset that is one unit of the scaled continuation variables
_CORRECTOR_TOL = 1e-9  #: the corrector's convergence: largest scaled correction (1 pm on a 1 mm cycle)
_CORRECTOR_ITER = 12
_TRIVIAL = 1e-6  #: a Floquet multiplier this close to 1 may be the trivial one


class LimitCycleBranch(eqx.Module):
    """A branch of limit cycles from :func:`limit_cycles`: ``max_points`` rows, of which the first ``n_points`` hold
    cycles (the rest NaN, ``False``).

    Fields: ``speed`` [m/s], ``period`` [s], ``amplitude`` (per wheelset) [m], ``state`` (a state on the cycle,
    where the leading wheelset's shift is near its extreme), ``multipliers`` (Floquet multipliers, complex,
    largest modulus first, the trivial one included), ``stable``, ``fold`` (the branch turned in speed between the
    previous cycle and this one), ``period_doubling`` (a real multiplier passed -1 there), ``flange_contact`` (a
    wheelset's amplitude exceeds the flange clearance), ``n_points``,
    ``hopf_speed`` [m/s] and ``hopf_frequency`` [Hz] of the Hopf point the branch starts from, and ``result``
    (:class:`jaxrail.RESULT`: ``ok`` the branch left ``[v_start, v_stop]``; ``returned`` it came back to the centred
    state; ``derailed`` its amplitude passed the flange clearance + 10 mm; ``incomplete`` it reached
    ``max_points``; ``failed`` the corrector did not converge at the smallest step; ``stable`` no Hopf point in the
    interval; ``unstable_at_low_speed`` unstable already at the lower speed).
    """

    speed: Array
    period: Array
    amplitude: Array
    state: Array
    multipliers: Array
    stable: Array
    fold: Array
    period_doubling: Array
    flange_contact: Array
    n_points: Array
    hopf_speed: Array
    hopf_frequency: Array
    result: Array

    def __repr__(self):
        from ..core.display import concrete, quantity
        from ..core.results import results_summary

        if not concrete(self) or np.ndim(self.n_points) > 0:
            return super().__repr__()
        n = int(self.n_points)
        amp = np.asarray(self.amplitude)[:n, 0]
        v = np.asarray(self.speed)[:n]
        span = f"{np.nanmin(v):.1f}-{np.nanmax(v):.1f} m/s" if n else "no cycle"
        top = quantity(np.nanmax(amp) if n else np.nan, "mm", scale=1e3)
        return (f"LimitCycleBranch({n} cycles, {span}, amplitude up to {top}, "
                f"Hopf {quantity(self.hopf_speed, 'm/s')}, {int(np.sum(np.asarray(self.fold)))} fold(s), "
                f"result: {results_summary(self.result)})")


class _Problem(eqx.Module):
    """The shooting problem of one model: what the periodic unknowns are and how they are scaled."""

    model: AbstractVehicleModel
    base: Array  # the centred state (the cyclic coordinates keep its values)
    scale: Array  # (m + 2,) scale of (x0[periodic], T, V)
    n_steps: int = eqx.field(static=True)
    periodic: tuple = eqx.field(static=True)

    @property
    def m(self):
        return len(self.periodic)

    def full(self, xp):
        return self.base.at[jnp.asarray(self.periodic)].set(xp)

    def start(self):
        """The scaled unknowns of the Hopf point: the centred state, the Hopf period and speed (100 units each)."""
        return jnp.concatenate([self.base[jnp.asarray(self.periodic)] / self.scale[:self.m], jnp.full(2, 100.0)])

    def flow(self, xp, T, V, trajectory=False):
        """``phi_T(x0)`` by ``n_steps`` Tsit5 steps in ``tau = t / T``; with ``trajectory`` also the states."""
        model = self.model
        args = model.solver_args(V)
        h = 1.0 / self.n_steps
        y0 = self.full(xp)

        def f(tau, y):
            return T * model.vector_field(T * tau, y, args)

        def step(y, k):
            y1 = _explicit_rk_step(f, k * h, y, h)
            return y1, (y1 if trajectory else None)

        yN, ys = jax.lax.scan(step, y0, jnp.arange(self.n_steps, dtype=float))
        return (yN, ys) if trajectory else yN

    def periodicity(self, u):
        """Scaled periodicity residual of the scaled unknowns ``u`` (m + 2,)."""
        z = u * self.scale
        xp, T, V = z[:self.m], z[self.m], z[self.m + 1]
        yN = self.flow(xp, T, V)
        return (yN[jnp.asarray(self.periodic)] - xp) / self.scale[:self.m]

    def rate(self, u):
        """Scaled ``f(x0)`` (the phase direction of the cycle through ``x0``)."""
        z = u * self.scale
        V = z[self.m + 1]
        f = self.model.vector_field(jnp.zeros(()), self.full(z[:self.m]), self.model.solver_args(V))
        return f[jnp.asarray(self.periodic)] / self.scale[:self.m]

    def trajectory(self, xp, T, V):
        """The states after each of the ``n_steps`` steps (N, n) and the wheelsets' lateral shifts there (N, nw)."""
        _, ys = self.flow(xp, T, V, trajectory=True)
        args = self.model.solver_args(V)
        return ys, jax.vmap(lambda y: self.model.lateral_shifts(jnp.zeros(()), y, args))(ys)

    def amplitude(self, u):
        """Half the peak-to-peak lateral shift of each wheelset over the cycle [m] (parabolic refinement)."""
        z = u * self.scale
        _, shifts = self.trajectory(z[:self.m], z[self.m], z[self.m + 1])
        return 0.5 * (_peak(shifts) + _peak(-shifts))


# Tsit5's Butcher tableau as diffrax defines it, as dense arrays: the stages run in a ``lax.scan`` (one vector-field
# evaluation in the loop body: a small program), forward and reverse differentiable
def _tableau():
    tab = dfx.Tsit5.tableau
    n = len(tab.b_sol) - (1 if tab.b_sol[-1] == 0 else 0)  # first-same-as-last: the last stage is not needed
    a = np.zeros((n, n))
    for i in range(1, n):
        a[i, :i] = tab.a_lower[i - 1]
    c = np.concatenate([[0.0], np.asarray(tab.c)[:n - 1]])
    return a, np.asarray(tab.b_sol)[:n], c


_A, _B, _C = _tableau()


def _explicit_rk_step(f, t, y, h):
    """One step ``y(t) -> y(t + h)`` of Tsit5 (its 5th-order solution), the stages in a ``lax.scan``."""
    a, b, c = jnp.asarray(_A), jnp.asarray(_B), jnp.asarray(_C)

    def stage(ks, i):
        yi = y + h * (a[i] @ ks)
        return ks.at[i].set(f(t + c[i] * h, yi)), None

    ks, _ = jax.lax.scan(stage, jnp.zeros((b.shape[0],) + y.shape, y.dtype), jnp.arange(b.shape[0]))
    return y + h * (b @ ks)


def _peak(s):
    """Largest value of each column of periodic samples ``s`` (N, k), refined by the parabola through the largest
    sample and its two neighbours."""
    k = jnp.argmax(s, axis=0)
    n = s.shape[0]
    cols = jnp.arange(s.shape[1])
    a, b, c = s[(k - 1) % n, cols], s[k, cols], s[(k + 1) % n, cols]
    curv = 2 * b - a - c
    return b + jnp.where(curv > 0, (c - a) ** 2 / (8 * jnp.where(curv > 0, curv, 1.0)), 0.0)


def _broyden(F, u0, J):
    """Broyden's method on the square system ``F(u) = 0`` from the matrix ``J`` (the Jacobian at a nearby point),
    with a rank-one update per iteration and no new differentiation: the solution, whether it converged and the
    iterations. It gives up when a correction does not shrink."""

    def cond(c):
        u, r, J, step, k, ok, bad = c
        return (k < _CORRECTOR_ITER) & ~ok & ~bad

    def body(c):
        u, r, J, step, k, ok, bad = c
        du = -jnp.linalg.solve(J, r)
        size = jnp.max(jnp.abs(du))
        u = u + du
        rn = F(u)
        J = J + jnp.outer(rn, du) / jnp.maximum(du @ du, 1e-300)  # J du = -r: the secant condition J' du = rn - r
        ok = size < _CORRECTOR_TOL * jnp.maximum(1.0, jnp.max(jnp.abs(u[:-2])))
        bad = ~jnp.isfinite(size) | ((k > 0) & (size > 0.9 * step))
        return u, rn, J, size, k + 1, ok, bad

    init = (u0, F(u0), J, jnp.full((), jnp.inf), jnp.zeros((), int), jnp.zeros((), bool), jnp.zeros((), bool))
    u, _, _, _, k, ok, bad = jax.lax.while_loop(cond, body, init)
    return u, ok & ~bad & jnp.all(jnp.isfinite(u)), k


def _multipliers(Jg, m, scale):
    """Floquet multipliers from the scaled periodicity Jacobian: ``M = I + S Jg S^-1`` (largest modulus first)."""
    block = Jg[:, :m] * scale[:m, None] / scale[None, :m]
    mu = jnp.linalg.eigvals(jnp.eye(m) + block)
    return mu[jnp.argsort(-jnp.abs(mu))]


def _is_stable(mu):
    """Every multiplier but the trivial one (the one nearest 1) inside the unit circle."""
    trivial = jnp.argmin(jnp.abs(mu - 1.0))
    others = jnp.where(jnp.arange(mu.shape[0]) == trivial, 0.0, jnp.abs(mu))
    return jnp.max(others) < 1.0 - _TRIVIAL


class _Hopf(eqx.Module):
    speed: Array
    omega: Array
    re: Array  # the real and imaginary parts of the critical eigenvector on the periodic states, leading shift 1
    im: Array
    result: Array


def _hopf(model, mode, periodic):
    """The Hopf point of the critical mode ``mode`` (speed, eigenvalue, right and left eigenvectors, result code)
    and its eigenvector on the periodic states, scaled so that the leading wheelset's shift is ``cos(omega t)``
    (a unit amplitude)."""
    speed, lam, v, w, code = jax.lax.stop_gradient(mode)
    ok = code == RESULT.ok
    n = model.n_state
    full = jnp.zeros(n, complex).at[jnp.asarray(model.lateral_indices)].set(jnp.where(ok, v, 0.0))
    # the leading wheelset's shift along the eigenvector (its linear part, by a forward derivative)
    args = model.solver_args(jnp.where(ok, speed, 1.0))
    x0 = model.centred_state()
    shift = lambda d: jax.jvp(lambda x: model.lateral_shifts(jnp.zeros(()), x, args)[0], (x0,), (d,))[1]  # noqa: E731
    c = jax.lax.complex(shift(jnp.real(full)), shift(jnp.imag(full)))
    c = jnp.where(jnp.abs(c) > 0, c, 1.0)
    full = full / c
    per = jnp.asarray(periodic)
    return _Hopf(speed=speed, omega=jnp.abs(jnp.imag(lam)), re=jnp.real(full)[per], im=jnp.imag(full)[per],
                 result=code)


def _problem(model, hopf, n_steps, periodic):
    ok = hopf.result == RESULT.ok
    # each state's scale is its magnitude in the Hopf eigenvector (per unit of the leading shift), floored at 1e-3
    # of the median magnitude (_scales): states of other units (damper forces in N, 1e6 per metre) set no floor
    # for the rest
    mag = jnp.sqrt(hopf.re**2 + hopf.im**2)
    mag = jnp.where(ok & (jnp.max(mag) > 0), mag, 1.0)
    T0 = jnp.where(ok, 2 * jnp.pi / jnp.where(ok, hopf.omega, 1.0), 1.0)
    V0 = jnp.where(ok, hopf.speed, 1.0)
    return _Problem(model=model, base=model.centred_state(), scale=_scales(mag, T0, V0), n_steps=n_steps,
                    periodic=periodic)


def _scales(mag, T0, V0):
    """The scales of ``(x0[periodic], T, V)``: ``A_REF`` times each state's magnitude per unit of the leading shift,
    floored at 1e-3 of the median magnitude, 1 % of the period ``T0`` and 1 % of the speed ``V0``."""
    typical = jnp.nanmedian(jnp.where(mag > 0, mag, jnp.nan))
    mag = jnp.maximum(mag, 1e-3 * typical)
    return jax.lax.stop_gradient(jnp.concatenate([A_REF * mag, jnp.stack([0.01 * T0, 0.01 * V0])]))


def _system(prob, u, p, u_ref, t, u_prev, ds):
    """Periodicity, phase and pseudo-arclength residuals (m + 2,) of the scaled unknowns ``u``."""
    return jnp.concatenate([prob.periodicity(u), jnp.stack([p @ (u - u_ref), t @ (u - u_prev) - ds])])


def _phase(prob, u):
    """The phase row at the cycle through ``u``: its unit rate ``f(x0)`` (zeros for ``T``, ``V``)."""
    r = prob.rate(u)
    return jnp.concatenate([r / jnp.linalg.norm(r), jnp.zeros(2)])


def _tangent(Jg, p, t):
    """The branch's unit tangent: the null vector of the periodicity and phase rows, oriented along ``t``."""
    tn = jnp.linalg.solve(jnp.concatenate([Jg, p[None], t[None]]), jnp.zeros(t.shape[0]).at[-1].set(1.0))
    tn = tn / jnp.linalg.norm(tn)
    return jnp.where(tn @ t < 0, -tn, tn)


def _corrected(prob, u, t, Jg, p, ds):
    """The cycle a pseudo-arclength step ``ds`` from ``u`` along ``t``: Broyden's corrector from the periodicity
    Jacobian ``Jg`` of ``u``, then the Jacobian and tangent at the new cycle."""
    J = jnp.concatenate([Jg, p[None], t[None]])
    un, conv, iters = _broyden(lambda v: _system(prob, v, p, u, t, u, ds), u + ds * t, J)
    Jn = jax.jacfwd(prob.periodicity)(un)
    pn = _phase(prob, un)
    tn = _tangent(Jn, pn, t)
    return un, conv & jnp.all(jnp.isfinite(tn)) & jnp.all(jnp.isfinite(Jn)), iters, Jn, pn, tn


class _Start(eqx.Module):
    """Where a branch starts: scaled unknowns, unit tangent, periodicity Jacobian, phase row, whether the start is a
    cycle to record as the first point (not the Hopf point), its result code, and the amplitude ratio below which
    the branch counts as returned to the centred state."""

    u: Array
    t: Array
    J: Array
    p: Array
    ok: Array
    code: Array
    record: bool = eqx.field(static=True)
    returned_ratio: float = eqx.field(static=True)


def _hopf_start(prob: _Problem, hopf: _Hopf, ds0):
    """The first step leaves the Hopf point along the real part of the critical eigenvector; the phase direction
    is its imaginary part."""
    m = prob.m
    ok0 = hopf.result == RESULT.ok
    u_h = prob.start()
    re = hopf.re * A_REF / prob.scale[:m]
    im = hopf.im * A_REF / prob.scale[:m]
    t_h = jnp.concatenate([re / jnp.linalg.norm(re), jnp.zeros(2)])
    p_h = jnp.concatenate([im / jnp.maximum(jnp.linalg.norm(im), 1e-300), jnp.zeros(2)])
    # at the Hopf point itself the centred state is a cycle of every period and speed (zero columns for T and V):
    # the first corrector's matrix is the Jacobian at the first predictor instead
    J_h = jax.jacfwd(prob.periodicity)(u_h + ds0 * t_h)
    code0 = jnp.where(ok0, RESULT.incomplete, hopf.result)
    return _Start(u=u_h, t=t_h, J=J_h, p=p_h, ok=ok0, code=code0, record=False, returned_ratio=0.5)


_START_ITER = 10  #: Newton steps that make a given cycle periodic at its speed


def _cycle_start(prob: _Problem, state, direction):
    """A given cycle through ``state`` (full), its period and speed being the scale's references (100 units each):
    Newton at that speed on periodicity and the phase through the given state, then the tangent towards
    ``direction`` (+1 up in speed, -1 down)."""
    m = prob.m
    u0 = jnp.concatenate([state[jnp.asarray(prob.periodic)] / prob.scale[:m], jnp.full(2, 100.0)])
    p0 = _phase(prob, u0)
    eV = jnp.zeros(m + 2).at[m + 1].set(1.0)

    def body(i, c):
        u, _, _ = c
        Jg = jax.jacfwd(prob.periodicity)(u)
        r = jnp.concatenate([prob.periodicity(u), jnp.stack([p0 @ (u - u0), eV @ (u - u0)])])
        du = -jnp.linalg.solve(jnp.concatenate([Jg, p0[None], eV[None]]), r)
        return u + du, jnp.max(jnp.abs(du)), Jg

    u, size, _ = jax.lax.fori_loop(0, _START_ITER, body, (u0, jnp.full((), jnp.inf), jnp.eye(m, m + 2)))
    J = jax.jacfwd(prob.periodicity)(u)
    t = _tangent(J, p0, direction * eV)
    ok = (size < 1e3 * _CORRECTOR_TOL) & jnp.all(jnp.isfinite(u)) & jnp.all(jnp.isfinite(t))
    return _Start(u=u, t=t, J=J, p=p0, ok=ok, code=jnp.where(ok, RESULT.incomplete, RESULT.failed), record=True,
                  returned_ratio=0.02)


def _continue(prob: _Problem, start: _Start, v_lo, v_hi, max_points, ds0, ds_max):
    """Pseudo-arclength continuation from ``start``: the branch's arrays, scaled unknowns and tangents."""
    m = prob.m
    nw = prob.model.n_wheelsets
    scale = prob.scale
    clearance = jnp.max(prob.model.flange_clearance)
    derail = clearance + START_MARGIN
    nan = jnp.nan

    def record(out, k, un, conv, Jn, tn, t):
        """The branch's arrays with the cycle ``un`` (if ``conv``) as point ``k``; and its amplitudes and speed."""
        amp = jnp.where(conv, prob.amplitude(un), nan)
        mu = _multipliers(Jn, m, scale)
        z = un * scale
        fold = (k > 0) & (jnp.sign(tn[m + 1]) != jnp.sign(t[m + 1])) & (t[m + 1] != 0)
        det_plus = jnp.real(jnp.prod(mu + 1.0))
        pd = (k > 0) & (jnp.sign(det_plus) != jnp.sign(out["det_plus"][jnp.maximum(k - 1, 0)]))
        new = dict(speed=z[m + 1], period=z[m], amplitude=amp, state=prob.full(z[:m]), multipliers=mu,
                   stable=_is_stable(mu), fold=fold, period_doubling=pd, flange_contact=jnp.max(amp) > clearance,
                   det_plus=det_plus, u=un, t=tn)
        return {key: jnp.where(conv, out[key].at[k].set(new[key]), out[key]) for key in out}, amp, z[m + 1]

    def step(c):
        (k, u, t, Jg, p, ds, fails, done, code, first_amp, out) = c
        un, conv, iters, Jn, pn, tn = _corrected(prob, u, t, Jg, p, ds)
        out, amp, speed = record(out, k, un, conv, Jn, tn, t)
        lead = amp[0]
        fa = jnp.where(conv & (k == 0), lead, first_amp)
        left = (speed < v_lo) | (speed > v_hi)
        returned = (k > 1) & (lead < start.returned_ratio * fa)
        derailed = jnp.max(amp) > derail
        grow = jnp.where(iters <= 5, 1.5, jnp.where(iters <= 8, 1.0, 0.6))
        fails = jnp.where(conv, 0, fails + 1)
        ds_new = jnp.where(conv, jnp.minimum(ds * grow, ds_max), 0.5 * ds)
        kn = jnp.where(conv, k + 1, k)
        code_acc = jnp.where(left, RESULT.ok, jnp.where(returned, RESULT.returned,
                                                        jnp.where(derailed, RESULT.derailed, RESULT.incomplete)))
        stop_acc = conv & (left | returned | derailed | (kn >= max_points))
        failed = ~conv & (fails >= 6)
        code = jnp.where(stop_acc, code_acc, jnp.where(failed, RESULT.failed, code))
        keep = lambda a, b: jnp.where(conv, a, b)  # noqa: E731
        return (kn, keep(un, u), keep(tn, t), keep(Jn, Jg), keep(pn, p), ds_new, fails, stop_acc | failed, code,
                fa, out)

    P = max_points
    out = dict(speed=jnp.full(P, nan), period=jnp.full(P, nan), amplitude=jnp.full((P, nw), nan),
               state=jnp.full((P, prob.model.n_state), nan), multipliers=jnp.full((P, m), nan + 0j),
               stable=jnp.zeros(P, bool), fold=jnp.zeros(P, bool), period_doubling=jnp.zeros(P, bool),
               flange_contact=jnp.zeros(P, bool), det_plus=jnp.full(P, nan), u=jnp.full((P, m + 2), nan),
               t=jnp.full((P, m + 2), nan))
    k0, first_amp = jnp.zeros((), int), jnp.zeros(())
    if start.record:  # the given cycle is the branch's first point
        out, amp, _ = record(out, 0, start.u, start.ok, start.J, start.t, start.t)
        k0, first_amp = jnp.where(start.ok, 1, 0), jnp.where(start.ok, amp[0], 0.0)
    init = (k0, start.u, start.t, start.J, start.p, jnp.asarray(ds0, float), jnp.zeros((), int), ~start.ok,
            start.code, first_amp, out)
    k, *_, code, _, out = jax.lax.while_loop(lambda c: ~c[7], step, init)
    return k, code, out


def _linear_mode(model, v_lo, v_hi, n_scan, method):
    """The first Hopf crossing of ``[v_lo, v_hi]`` as :func:`jaxrail.linear_critical_mode` finds it (its default
    ``n_iter``), with its implicit derivatives: speed, eigenvalue, right and left eigenvectors, result code."""
    return _critical_mode(model, v_lo, v_hi, n_scan, 24, method)


def _cycle_problem(model, state, period, speed, n_steps, periodic):
    """The shooting problem of a branch started from a given cycle: each state scaled by its half peak-to-peak
    over one period of the given state (per unit of the leading shift, floored as in :func:`_problem`)."""
    per = jnp.asarray(periodic)
    unit = _Problem(model=model, base=model.centred_state(), scale=jnp.ones(len(periodic) + 2), n_steps=n_steps,
                    periodic=periodic)
    ys, shifts = unit.trajectory(state[per], period, speed)
    half = 0.5 * (jnp.max(ys[:, per], axis=0) - jnp.min(ys[:, per], axis=0))
    mag = half / jnp.maximum(0.5 * (jnp.max(shifts[:, 0]) - jnp.min(shifts[:, 0])), 1e-12)
    return _Problem(model=model, base=model.centred_state(), scale=_scales(mag, period, speed), n_steps=n_steps,
                    periodic=periodic)


def _branch(model, v_lo, v_hi, n_steps, max_points, ds0, ds_max, mode, cycle=None):
    """The branch from the Hopf point of the linear critical ``mode`` (or from ``cycle``: state, period, speed and
    direction), its Hopf point, the shooting problem and the internal arrays (scaled unknowns, tangents)."""
    periodic = model.periodic_indices
    hopf = _hopf(model, mode, periodic)
    if cycle is None:
        prob = _problem(model, hopf, n_steps, periodic)
        start = _hopf_start(prob, hopf, ds0)
        hopf_speed, hopf_frequency = hopf.speed, hopf.omega / (2 * jnp.pi)
    else:
        state, period, speed, direction = (jax.lax.stop_gradient(c) for c in cycle)
        prob = _cycle_problem(model, state, period, speed, n_steps, periodic)
        start = _cycle_start(prob, state, direction)
        hopf_speed = hopf_frequency = jnp.full((), jnp.nan)
    k, code, out = _continue(prob, start, v_lo, v_hi, max_points, ds0, ds_max)
    inner = {key: out.pop(key) for key in ("det_plus", "u", "t")}
    branch = LimitCycleBranch(n_points=k, hopf_speed=hopf_speed, hopf_frequency=hopf_frequency,
                              result=code.astype(jnp.int32), **out)
    return branch, hopf, prob, inner


def _no_mode(model):
    """A placeholder for the linear mode where a branch starts from a given cycle (no Hopf point is needed)."""
    n = len(model.lateral_indices)
    return (jnp.full((), jnp.nan), jnp.zeros((), complex), jnp.zeros(n, complex), jnp.zeros(n, complex),
            jnp.asarray(RESULT.ok, jnp.int32))


@stored_jit
def _limit_cycles(model, v_lo, v_hi, n_steps, max_points, ds0, ds_max, method, n_scan, cycle=None):
    mode = _linear_mode(model, v_lo, v_hi, n_scan, method) if cycle is None else _no_mode(model)
    return _branch(model, v_lo, v_hi, n_steps, max_points, ds0, ds_max, mode, cycle)[0]


def _checked_cycle(model, cycle, v_start, v_stop, name):
    """The given cycle as (state, period, speed, direction): a full state of the model and a period > 0 [s]."""
    if cycle is None:
        return None
    if not isinstance(cycle, (tuple, list)) or len(cycle) != 2:
        raise ValueError(f"{name}: cycle must be a pair (state, period): a state of the model on the cycle at "
                         "v_start and the cycle's period [s]")
    state, period = cycle
    state, period = jnp.asarray(state, float), jnp.asarray(period, float)
    if state.shape != (model.n_state,):
        raise ValueError(f"{name}: the cycle's state must have the model's {model.n_state} states "
                         f"({', '.join(model.state_names)}), got shape {state.shape}")
    require(period > 0, f"{name}: the cycle's period must be > 0 [s]", got=period)
    require(jnp.all(jnp.isfinite(state)), f"{name}: the cycle's state must be finite")
    v0, v1 = jnp.asarray(v_start, float), jnp.asarray(v_stop, float)
    return state, period, v0, jnp.sign(v1 - v0)


def _checked(model, v_start, v_stop, n_steps, max_points, method, name):
    lo, hi = _checked_range(v_start, v_stop, 2, name)
    if int(n_steps) < 16:
        raise ValueError(f"{name}: n_steps must be >= 16 (steps per period of the shooting map).")
    if int(max_points) < 2:
        raise ValueError(f"{name}: max_points must be >= 2.")
    return lo, hi, _method_for(model, method)


def limit_cycles(model: AbstractVehicleModel, v_start: ArrayLike, v_stop: ArrayLike, *, n_steps: int = 256,
                 max_points: int = 80, ds: float = 0.3, ds_max: float = 2.0, n_scan: int = 64,
                 method: str = "auto", cycle=None) -> LimitCycleBranch:
    """The branch of limit cycles born at the first Hopf point of ``[v_start, v_stop]`` [m/s], by continuation.

    The Hopf point is the linear critical speed (:func:`jaxrail.linear_critical_mode`, with ``n_scan`` and
    ``method``); from there periodic orbits are followed by shooting (``n_steps`` Tsit5 steps per period) and
    pseudo-arclength continuation (first step ``ds``, at most ``ds_max``, in units of about 1 mm of the leading
    wheelset's amplitude or 1 % of the Hopf speed) until the branch leaves the interval, returns to the centred
    state, passes the flange clearance + 10 mm or reaches ``max_points`` cycles (see the module docstring for the
    equations). Works for any model of the contract on a perfect track (time-independent vector field). Pure:
    ``jit``/``vmap`` compatible (fixed-size output).

    ``cycle=(state, period)``: start instead from a cycle through ``state`` (a full state of the model, e.g. the
    end of a :func:`jaxrail.simulate` run that settled on hunting) of about ``period`` [s] at the speed
    ``v_start``, and follow its branch towards ``v_stop`` (either side of ``v_start``): the branches that are not
    connected to the Hopf point. The cycle is first made periodic at ``v_start`` (Newton); it is the branch's first
    point, and ``hopf_speed``/``hopf_frequency`` are NaN.

    Returns a :class:`LimitCycleBranch` (speeds [m/s], periods [s], amplitudes [m], Floquet multipliers,
    stability, folds, period doublings, result code).

    Example:
        >>> branch = jr.limit_cycles(jr.FirstOrderModel(jr.examples.two_axle()), 20.0, 250.0)
        >>> branch.speed[:branch.n_points], 1e3 * branch.amplitude[:branch.n_points, 0]   # m/s, mm
    """
    if cycle is None:
        lo, hi, method = _checked(model, v_start, v_stop, n_steps, max_points, method, "limit_cycles")
    else:
        v0, v1 = jnp.asarray(v_start, float), jnp.asarray(v_stop, float)
        lo, hi, method = _checked(model, jnp.minimum(v0, v1), jnp.maximum(v0, v1), n_steps, max_points, method,
                                  "limit_cycles")
    start = _checked_cycle(model, cycle, v_start, v_stop, "limit_cycles")
    return _limit_cycles(model, lo, hi, int(n_steps), int(max_points), float(ds), float(ds_max), method,
                         int(n_scan), start)


class NonlinearCriticalSpeed(eqx.Module):
    """The nonlinear critical speed with its cycle (:func:`nonlinear_critical_mode`).

    Fields: ``speed`` [m/s] (``inf``: no Hopf point in the interval; ``0``: unstable at ``v_min``; ``nan``: failed
    or unresolved), ``amplitude`` (per wheelset) [m] and ``period`` [s] of the cycle at that speed (the fold cycle;
    0 amplitude at a supercritical Hopf point), ``fold`` (the speed is a fold, not the Hopf point),
    ``linear_speed`` [m/s] (``V_c``), ``branch`` (the :class:`LimitCycleBranch` it was read from) and ``result``
    (:class:`jaxrail.RESULT`; ``unresolved``: the branch ended without a stable cycle).
    """

    speed: Array
    amplitude: Array
    period: Array
    fold: Array
    linear_speed: Array
    branch: LimitCycleBranch
    result: Array


def _fold_index(branch: LimitCycleBranch, tangent_speed):
    """Index of the branch point just after the lowest fold at which the branch turns up in speed and becomes
    stable (``-1`` if none); and whether the branch leaves the Hopf point stable and upward in speed.
    ``tangent_speed``: ``dV/ds`` at each point."""
    P = branch.speed.shape[0]
    idx = jnp.arange(P)
    valid = (idx < branch.n_points) & (idx > 0)
    prev_v = jnp.concatenate([branch.speed[:1], branch.speed[:-1]])
    # stable on one side of the turn, at the two points there: past the fold (a branch from the Hopf point turning
    # up onto its stable part) or before it (a branch followed down from a stable cycle); a multiplier passing +1
    # at the fold then does not count as stability where another one stays outside the unit circle
    next_stable = jnp.concatenate([branch.stable[1:], jnp.ones(1, bool)]) | (idx + 1 >= branch.n_points)
    prev_stable = jnp.concatenate([branch.stable[:1], branch.stable[:-1]])
    prev2_stable = jnp.concatenate([branch.stable[:2], branch.stable[:-2]]) | (idx < 2)
    turn_up = (valid & branch.fold & (tangent_speed > 0)
               & ((branch.stable & next_stable) | (prev_stable & prev2_stable)))
    cand = jnp.where(turn_up, jnp.minimum(prev_v, branch.speed), jnp.inf)
    j = jnp.argmin(cand)
    supercritical = (branch.n_points > 0) & branch.stable[0] & (branch.speed[0] >= branch.hopf_speed)
    return jnp.where(jnp.isfinite(cand[j]), j, -1), supercritical


_FOLD_ITER = 12  #: regula falsi steps on dV/ds along the branch


def _section(prob: _Problem):
    """The row of the fold's section, the leading wheelset's shift ``y_1 = 0`` (its derivative at the centred state,
    in scaled unknowns; zeros for ``T`` and ``V``), and a point on it (the centred state)."""
    m = prob.m
    args = prob.model.solver_args(jnp.ones(()))
    x0 = jax.lax.stop_gradient(prob.base)
    shift = lambda xp: prob.model.lateral_shifts(jnp.zeros(()), prob.full(xp), args)[0]  # noqa: E731
    q = jax.lax.stop_gradient(jax.grad(shift)(x0[jnp.asarray(prob.periodic)])) * prob.scale[:m]
    return jnp.concatenate([q / jnp.linalg.norm(q), jnp.zeros(2)]), prob.start()


def _onto_section(prob: _Problem, u):
    """The cycle through the scaled unknowns ``u`` restarted where its leading wheelset's shift crosses zero upward
    (linear interpolation between the fixed steps; the corrector then puts it on the section exactly)."""
    m = prob.m
    z = u * prob.scale
    ys, shifts = prob.trajectory(z[:m], z[m], z[m + 1])
    y1 = shifts[:, 0]
    y1n = jnp.roll(y1, -1)
    k = jnp.argmax((y1 <= 0) & (y1n > 0))
    w = y1[k] / jnp.where(y1n[k] != y1[k], y1[k] - y1n[k], 1.0)
    per = jnp.asarray(prob.periodic)
    x = (1 - w) * ys[k][per] + w * jnp.roll(ys, -1, axis=0)[k][per]
    return u.at[:m].set(x / prob.scale[:m])


def _fold_on_branch(prob: _Problem, inner, j):
    """The fold between branch points ``j - 1`` and ``j``: the zero of the tangent's speed component ``dV/ds`` along
    the branch, by regula falsi (Illinois) on the pseudo-arclength from point ``j - 1``; the scaled unknowns,
    whether they converged, the periodicity Jacobian and the phase row there.

    The phase condition here is the section ``y_1 = 0`` (the leading wheelset crossing the centre line upward), not
    the continuation's section through the previous cycle: it does not depend on where the branch's points fell,
    so that the fold found is a function of the model's parameters alone, as its derivatives assume (the fixed steps
    make the fold speed depend slightly on the section, by about 1e-8 of it)."""
    m = prob.m
    a = jnp.maximum(j - 1, 0)
    ua, ta = inner["u"][a], inner["t"][a]
    ub = inner["u"][jnp.maximum(j, 0)]
    ok = (j > 0) & jnp.all(jnp.isfinite(ua)) & jnp.all(jnp.isfinite(ub))
    ua = jnp.where(ok, ua, jnp.ones(m + 2))  # a placeholder where there is no fold (its result is not used)
    ub = jnp.where(ok, ub, jnp.ones(m + 2))
    ta = jnp.where(ok, ta, jnp.zeros(m + 2).at[0].set(1.0))
    pa, u_sec = _section(prob)
    ua = _onto_section(prob, ua)
    ua = ua - (pa @ (ua - u_sec)) * pa  # exactly on the section (a small step off the cycle)
    ub = _onto_section(prob, ub)
    Ja = jax.jacfwd(prob.periodicity)(ua)
    tn = _tangent(Ja, pa, ta)
    ta = jnp.where(tn[m + 1] * ta[m + 1] < 0, -tn, tn)  # the same direction in speed as the branch's tangent
    s_b = jnp.where(ok, ta @ (ub - ua), 1.0)

    def body(i, c):
        # bracket [s0, s1] of the arclength with dV/ds values h0, h1 (h1 unknown before the first step)
        s0, h0, s1, h1, side, u, conv, Jn = c
        rf = s1 - h1 * (s1 - s0) / jnp.where(h1 != h0, h1 - h0, 1.0)
        s = jnp.where(i == 0, s1, jnp.clip(jnp.where(h1 != h0, rf, 0.5 * (s0 + s1)), jnp.minimum(s0, s1),
                                           jnp.maximum(s0, s1)))
        un, cv, _, Jn, _, _ = _corrected(prob, ua, ta, Ja, pa, s)
        h = _tangent(Jn, pa, ta)[m + 1]  # the tangent of the curve on the section
        first = i == 0
        same = jnp.sign(h) == jnp.sign(h1)
        # Illinois: halve the value kept at the end that stays, so that both ends move
        s0n = jnp.where(first | same, s0, s1)
        h0n = jnp.where(first, h0, jnp.where(same, jnp.where(side == 1, 0.5 * h0, h0), h1))
        return s0n, h0n, s, h, jnp.where(same & ~first, 1, -1), un, cv, Jn

    init = (jnp.zeros(()), ta[m + 1], s_b, ta[m + 1], jnp.zeros((), int), ua, jnp.zeros((), bool), Ja)
    *_, un, conv, Jn = jax.lax.fori_loop(0, _FOLD_ITER, body, init)
    return un, conv & ok, Jn, pa


def _null_vectors(Jg, p):
    """At a fold, the Jacobian ``g_y`` of the periodicity and phase rows with respect to ``y = (x0, T)`` is singular:
    its left and right null vectors ``psi``, ``phi`` (one SVD), and ``g_V``, the column of the speed."""
    m = Jg.shape[0]
    gy = jax.lax.stop_gradient(jnp.concatenate([Jg[:, :m + 1], p[None, :m + 1]]))
    U, _, Vt = jnp.linalg.svd(gy)
    gV = jax.lax.stop_gradient(jnp.concatenate([Jg[:, m + 1], jnp.zeros(1)]))
    return U[:, -1], Vt[-1], gV


def _fold_speed(prob: _Problem, u, psi, gV):
    """The fold's speed [m/s] with its implicit derivatives: at a fold ``g_y`` is singular with left null vector
    ``psi``, and ``dV/dp = -psi^T g_p / psi^T g_V`` (first derivatives only)."""
    m = prob.m
    sg = jax.lax.stop_gradient
    u = sg(u)
    r = prob.periodicity(u)  # depends on the model's parameters only
    den = psi @ gV
    dv = -(psi[:m] @ (r - sg(r))) / jnp.where(den != 0, den, 1.0)
    return (u[m + 1] + dv) * prob.scale[m + 1]


def _fold_cycle(prob: _Problem, u, phi, p, valid):
    """Amplitude per wheelset [m] and period [s] of the fold cycle at the scaled unknowns ``u`` (found on the
    branch), with the implicit derivatives of the fold system ``F(w) = (g, g_y phi, <phi, phi0> - 1) = 0``
    (``w = (y, V, phi)``, ``y = (x0, T)``) with respect to the model's arrays.

    The values need no second derivatives; the backward pass (only under ``jax.grad``/``jax.vjp``) forms ``F_w``
    (second derivatives of the shooting map), solves ``F_w^T mu = -o_w^T o_bar`` by least squares (finite where
    ``valid`` is false and the system is the identity) and returns ``o_bar o_p + mu^T F_p``."""
    m = prob.m
    sg = jax.lax.stop_gradient
    dyn, static = eqx.partition(prob.model, eqx.is_array)
    u, p, valid = sg(u), sg(p), sg(valid)
    w = jnp.concatenate([u, phi])  # phi: the right null vector at the fold

    # every traced value enters as an argument (a custom_vjp's backward pass may not close over the forward's)
    aux = (p, valid, prob.base, prob.scale, w)

    def with_model(d, a):
        return _Problem(model=eqx.combine(d, static), base=a[2], scale=a[3], n_steps=prob.n_steps,
                        periodic=prob.periodic)

    def outputs_at(u_, d, a):
        return with_model(d, a).amplitude(u_), u_[m] * a[3][m]

    def fn(w_, d, a):
        p_, valid_, _, _, w0 = a
        pr = with_model(d, a)
        y, V, ph = w_[:m + 1], w_[m + 1], w_[m + 2:]

        def g(yy):
            phase = p_[:m + 1] @ (yy - w0[:m + 1])
            return jnp.concatenate([pr.periodicity(jnp.concatenate([yy, V[None]])), phase[None]])

        full = jnp.concatenate([g(y), jax.jvp(g, (y,), (ph,))[1], (w0[m + 2:] @ ph - 1.0)[None]])
        return jnp.where(valid_, full, w_ - w0)

    @jax.custom_vjp
    def cycle(d, a):
        return outputs_at(a[4][:m + 2], d, a)

    def fwd(d, a):
        return cycle(d, a), (d, a)

    def bwd(res, ct):
        d, a = res
        w_ = a[4]
        _, out_vjp = jax.vjp(lambda dd, uu: outputs_at(uu, dd, a), d, w_[:m + 2])
        d_direct, u_bar = out_vjp(ct)
        w_bar = jnp.concatenate([u_bar, jnp.zeros(m + 1)])
        Fw = jax.jacfwd(lambda ww: fn(ww, d, a))(w_)
        mu = jnp.linalg.lstsq(Fw.T, -w_bar)[0]
        _, f_vjp = jax.vjp(lambda dd: fn(w_, dd, a), d)
        (d_implicit,) = f_vjp(mu)
        total = jax.tree_util.tree_map(lambda x, y: jnp.where(a[1], x + y, 0.0 * x), d_direct, d_implicit)
        return total, jax.tree_util.tree_map(jnp.zeros_like, a)

    cycle.defvjp(fwd, bwd)
    return cycle(dyn, aux)


@stored_jit
def _nonlinear(model, v_lo, v_hi, n_steps, max_points, ds0, ds_max, method, n_scan, cycle=None):
    dyn, static = eqx.partition(model, eqx.is_array)
    frozen = eqx.combine(jax.lax.stop_gradient(dyn), static)
    mode = _linear_mode(model, v_lo, v_hi, n_scan, method)  # the Hopf point, with its implicit derivatives
    vc = mode[0]
    branch, hopf, prob_sg, inner = _branch(frozen, v_lo, v_hi, n_steps, max_points, ds0, ds_max, mode, cycle)
    m = prob_sg.m
    j, supercritical = _fold_index(branch, inner["t"][:, m + 1])
    u, fold_ok, Jg, p = _fold_on_branch(prob_sg, inner, j)
    # where there is no fold, the derivative paths below run on the centred state (an equilibrium: a finite flow
    # of any period) with identity matrices, so that their unused derivatives stay finite
    valid = jax.lax.stop_gradient(fold_ok & jnp.all(jnp.isfinite(u)) & jnp.all(jnp.isfinite(Jg)))
    scale = prob_sg.scale
    u = jnp.where(valid, u, prob_sg.start())
    Jg = jnp.where(valid, Jg, jnp.eye(m, m + 2))
    p = jnp.where(valid, p, jnp.zeros(m + 2).at[m].set(1.0))
    prob = _Problem(model=model, base=prob_sg.base, scale=scale, n_steps=prob_sg.n_steps, periodic=prob_sg.periodic)
    psi, phi, gV = _null_vectors(Jg, p)
    v_fold = _fold_speed(prob, u, psi, gV)
    amp, fold_period = _fold_cycle(prob, u, phi, p, valid)
    has_fold = j >= 0
    if cycle is None:
        code_h = hopf.result
        code = jnp.where(code_h != RESULT.ok, code_h,
                         jnp.where(has_fold, jnp.where(fold_ok, RESULT.ok, RESULT.failed),
                                   jnp.where(supercritical, RESULT.ok,
                                             jnp.where(branch.result == RESULT.failed, RESULT.failed,
                                                       RESULT.unresolved))))
        speed = jnp.where(has_fold, v_fold, vc)
        speed = jnp.where(code_h == RESULT.stable, jnp.inf,
                          jnp.where(code_h == RESULT.unstable_at_low_speed, 0.0,
                                    jnp.where(code == RESULT.ok, speed, jnp.nan)))
    else:  # a branch through a given cycle: only a fold gives the speed
        code = jnp.where(has_fold, jnp.where(fold_ok, RESULT.ok, RESULT.failed),
                         jnp.where(branch.result == RESULT.failed, RESULT.failed, RESULT.unresolved))
        speed = jnp.where(code == RESULT.ok, v_fold, jnp.nan)
    at_fold = has_fold & fold_ok
    at_hopf = (code == RESULT.ok) & ~has_fold
    amplitude = jnp.where(at_fold, amp, jnp.where(at_hopf, 0.0, jnp.nan))
    period = jnp.where(at_fold, fold_period, jnp.where(at_hopf, 2 * jnp.pi / hopf.omega, jnp.nan))
    return NonlinearCriticalSpeed(speed=speed, amplitude=amplitude, period=period, fold=at_fold, linear_speed=vc,
                                  branch=branch, result=code.astype(jnp.int32))


def nonlinear_critical_mode(model: AbstractVehicleModel, v_min: ArrayLike, v_max: ArrayLike, *, n_steps: int = 256,
                            max_points: int = 80, ds: float = 0.3, ds_max: float = 2.0, n_scan: int = 64,
                            method: str = "auto", cycle=None) -> NonlinearCriticalSpeed:
    """The nonlinear critical speed with its fold cycle and branch (:class:`NonlinearCriticalSpeed`); the arguments
    and the definition are those of :func:`nonlinear_critical_speed`.

    Example:
        >>> res = jr.nonlinear_critical_mode(jr.FirstOrderModel(jr.examples.two_axle()), 20.0, 250.0)
        >>> res.speed, 1e3 * res.amplitude    # m/s, mm
    """
    lo, hi, method = _checked(model, v_min, v_max, n_steps, max_points, method, "nonlinear_critical_speed")
    start = _checked_cycle(model, cycle, v_max, v_min, "nonlinear_critical_speed")
    return _nonlinear(model, lo, hi, int(n_steps), int(max_points), float(ds), float(ds_max), method,
                      int(n_scan), start)


def nonlinear_critical_speed(model: AbstractVehicleModel, v_min: ArrayLike, v_max: ArrayLike, *,
                             n_steps: int = 256, max_points: int = 80, ds: float = 0.3, ds_max: float = 2.0,
                             n_scan: int = 64, method: str = "auto", cycle=None) -> Array:
    """Nonlinear critical speed [m/s]: the lowest speed in ``[v_min, v_max]`` at which a stable limit cycle exists
    on the branch born at the first Hopf point of the interval.

    - A subcritical Hopf point (the unstable cycles start below ``V_c``): the lowest fold of the branch at which it
      becomes stable, solved as a fold of the shooting map (module docstring).
    - A supercritical one (the branch leaves the Hopf point stable, upward in speed, and does not fold back below
      it): ``V_c`` itself.
    - ``inf`` with no Hopf point in the interval, ``0`` when the centred state is unstable at ``v_min``, ``nan``
      when the continuation fails or the branch leaves the interval (or derails, or returns to the centred state)
      without a stable cycle (:func:`nonlinear_critical_mode` gives the result code).

    Derivatives with respect to the model's parameters come from the implicit function theorem on the fold system
    (or on the Hopf condition): ``jax.grad`` works; the continuation itself is not differentiated. Cycles on
    branches not connected to the first Hopf point are out of its scope (use :func:`jaxrail.bifurcation_diagram`).
    The arguments are those of :func:`limit_cycles`. ``jit``/``vmap``/``grad`` compatible.

    ``cycle=(state, period)``: a stable cycle at ``v_max`` (e.g. the end state of a simulation there and its
    period) whose branch is followed down in speed instead: the speed is then the lowest fold of that branch at
    which it is stable on one side (``nan``, ``unresolved``, without one). This reaches hunting cycles that are
    not connected to the first Hopf point.

    Validity: a perfect track; the fold's derivatives need a right-hand side twice differentiable along the fold
    cycle (see ``docs/limit_cycles.md`` for flange deadbands and contact tables).

    Example:
        >>> model = jr.FirstOrderModel(jr.examples.two_axle())
        >>> jr.nonlinear_critical_speed(model, 20.0, 250.0)                        # m/s
        >>> jax.grad(lambda m: jr.nonlinear_critical_speed(m, 20.0, 250.0))(model)   # d V_nl / d parameters
    """
    lo, hi, method = _checked(model, v_min, v_max, n_steps, max_points, method, "nonlinear_critical_speed")
    start = _checked_cycle(model, cycle, v_max, v_min, "nonlinear_critical_speed")
    return _nonlinear(model, lo, hi, int(n_steps), int(max_points), float(ds), float(ds_max), method,
                      int(n_scan), start).speed
