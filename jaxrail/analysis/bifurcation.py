"""Nonlinear critical speed of any vehicle model: bifurcation diagram and speed ramp-down.

With creep saturation, flange contact and real profiles the loss of stability is often a *subcritical* Hopf
bifurcation: a hunting limit cycle exists below the linear critical speed ``V_c`` (54,23b), and a large enough
disturbance starts it. The **nonlinear critical speed** ``V_nl`` is the lowest speed at which a sustained hunting
limit cycle exists (the fold of the limit-cycle branch); ``V_nl <= V_c``.

Two methods, as used in the field:

- :func:`bifurcation_diagram`: brute-force continuation by many runs at once (one :func:`jaxrail.ensemble`): at
  each speed of a grid the model is started from a large lateral offset (to land on the large-amplitude branch if it
  exists) and from a small one (the linear behaviour); the limit-cycle amplitude is the half peak-to-peak lateral
  displacement of the leading wheelset over the last quarter of the run. ``V_nl`` = the lowest grid speed whose
  large-offset run sustains a cycle (amplitude above ``threshold`` and not decaying: the last quarter's amplitude at
  least 0.97 of the quarter before). *Resolution*: the grid step (the fold lies in ``(V_{k-1}, V_k]``). *Bias*:
  a run near the fold decays slowly; if it has not decayed by ``t1`` it can still pass the tests, which biases
  ``V_nl`` low (conservative); a too-small initial offset can miss the branch (biased high). Longer ``t1`` and
  several initial offsets reduce both.
- :func:`ramp_down_critical_speed`: start on the hunting cycle at a high speed and decrease the speed slowly
  (``V = V_start - a T``); ``V_nl`` is the speed at which the running amplitude (over a window of ``window`` s)
  falls below ``threshold``. *Resolution*: ``a * window``. *Bias*: the cycle needs time to collapse after the fold is
  crossed, so the detected speed lags, biased low by about ``a`` times the collapse time; halve ``a`` to check
  (the estimate should rise toward the fold).
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array
from ..models.base import AbstractVehicleModel
from ..core.results import RESULT
from .simulation import ensemble

__all__ = ["BifurcationDiagram", "RampDown", "bifurcation_diagram", "ramp_down_critical_speed"]


class BifurcationDiagram(eqx.Module):
    """Limit-cycle amplitude against speed (SI). ``amplitude_large``/``amplitude_small`` [m] (B,): from the large
    and small initial offsets; ``decay_large`` (B,) ratio of the last quarter's amplitude to the previous quarter's;
    ``result_large``/``result_small`` result codes; ``critical_speed`` [m/s] (``nan`` if no cycle on the grid, in
    which case ``V_nl`` is above the grid); ``resolution`` [m/s]; ``threshold`` [m]; ``y0_large``, ``y0_small`` [m];
    ``offset_large``/``offset_small`` [m] (B,): the leading wheelset's mean lateral shift over the last quarter. A
    run with no cycle but ``|offset| > threshold`` has come to rest off-centre (e.g. steadily against a flange),
    which is not the centred stable motion (:meth:`at_rest_off_centre`).
    """

    speeds: Array
    amplitude_large: Array
    amplitude_small: Array
    decay_large: Array
    result_large: Array
    result_small: Array
    critical_speed: Array
    resolution: Array
    threshold: Array
    y0_large: Array
    y0_small: Array
    offset_large: Array | None = None
    offset_small: Array | None = None

    def at_rest_off_centre(self, large: bool = True) -> np.ndarray:
        """(B,) bool: the run from the large (or small) offset ended without a cycle above ``threshold`` but with the
        leading wheelset's mean shift beyond it (a steady off-centre state, not centred stability)."""
        amp = np.asarray(self.amplitude_large if large else self.amplitude_small, dtype=float)
        off = self.offset_large if large else self.offset_small
        if off is None:
            return np.zeros(amp.shape, bool)
        thr = float(self.threshold)
        return (amp <= thr) & (np.abs(np.asarray(off, dtype=float)) > thr)


def _windows(y, ts, t1):
    q3 = ts >= 0.75 * t1
    q2 = (ts >= 0.5 * t1) & (ts < 0.75 * t1)

    def amp(w):
        yy = np.where(w, y, np.nan)
        return 0.5 * (np.nanmax(yy, axis=-1) - np.nanmin(yy, axis=-1))

    return amp(q3), amp(q2), np.nanmean(np.where(q3, y, np.nan), axis=-1)


def bifurcation_diagram(model: AbstractVehicleModel, speeds, *, t1: float = 20.0, y0_large: float | None = None,
                        y0_small: float = 5e-4, threshold: float = 5e-4, n_save: int = 801,
                        rtol: float = 1e-6, atol: float = 1e-9, solver=None,
                        stepsize_controller=None) -> BifurcationDiagram:
    """Bifurcation diagram and nonlinear critical speed from ``2 B`` runs in one ensemble (see module docstring).

    Args:
        model: any vehicle model (:class:`jaxrail.models.AbstractVehicleModel`).
        speeds: (B,) increasing grid [m/s].
        t1: run length [s] (long enough for transients: several hunting periods, ~10-20 s).
        y0_large: large initial lateral offset [m] (default 0.9 times the model's flange clearance).
        y0_small: small initial offset [m].
        threshold: amplitude [m] above which a cycle counts as hunting.
        solver, stepsize_controller: as :func:`jaxrail.simulate` (default Tsit5 with a PID controller at ``rtol``,
            ``atol``), e.g. ``diffrax.Kvaerno5()`` for a stiff model.

    Returns a :class:`BifurcationDiagram`. Example::

        diag = jr.bifurcation_diagram(model, jnp.linspace(30.0, 90.0, 31), t1=15.0)
        float(diag.critical_speed)
    """
    V = np.asarray(speeds, dtype=float)
    if V.ndim != 1 or V.size < 2 or not np.all(np.diff(V) > 0):
        raise ValueError("bifurcation_diagram: speeds must be an increasing 1-D grid of at least 2 speeds [m/s].")
    yl = 0.9 * float(np.max(np.asarray(model.flange_clearance))) if y0_large is None else float(y0_large)
    B = V.size
    out = ensemble(model, jnp.asarray(np.r_[V, V]), t1, jnp.asarray(np.r_[np.full(B, yl), np.full(B, y0_small)]),
                   n_save=n_save, rtol=rtol, atol=atol, tail=0.25, solver=solver,
                   stepsize_controller=stepsize_controller)
    y = np.asarray(out.y[..., 0])
    ts = np.asarray(out.ts[0])
    a3, a2, off = _windows(y, ts, t1)
    res = np.asarray(out.result)
    ok = (res == RESULT.ok) | (res == RESULT.nadal)
    a3 = np.where(ok, a3, np.nan)
    off = np.where(ok, off, np.nan)
    decay = a3 / np.where(a2 > 0, a2, np.nan)
    hunting = ok[:B] & (a3[:B] > threshold) & (decay[:B] > 0.97)
    vnl = float(V[np.argmax(hunting)]) if hunting.any() else float("nan")
    f = lambda x: jnp.asarray(x)  # noqa: E731
    return BifurcationDiagram(speeds=f(V), amplitude_large=f(a3[:B]), amplitude_small=f(a3[B:]),
                              decay_large=f(decay[:B]), result_large=f(res[:B]), result_small=f(res[B:]),
                              critical_speed=f(vnl), resolution=f(float(np.max(np.diff(V)))), threshold=f(threshold),
                              y0_large=f(yl), y0_small=f(y0_small), offset_large=f(off[:B]),
                              offset_small=f(off[B:]))


class RampDown(eqx.Module):
    """Result of :func:`ramp_down_critical_speed` per deceleration (SI): ``critical_speed`` [m/s] (``nan``: still
    hunting at the end of the ramp, or not hunting at its start), ``deceleration`` [m/s^2], ``resolution`` [m/s],
    ``extrapolated`` [m/s] (linear extrapolation of the estimates to zero deceleration; ``nan`` with one),
    ``ts``, ``speed``, ``y`` (leading-axle lateral shift [m]) and ``envelope`` [m] on the save grid, ``result``."""

    critical_speed: Array
    deceleration: Array
    resolution: Array
    extrapolated: Array
    ts: Array
    speed: Array
    y: Array
    envelope: Array
    result: Array


def ramp_down_critical_speed(model: AbstractVehicleModel, v_start: float, v_end: float, *, deceleration=1.0,
                             settle: float = 10.0, y0: float | None = None, threshold: float = 5e-4,
                             window: float = 1.0, n_save: int = 2001, rtol: float = 1e-6,
                             atol: float = 1e-9) -> RampDown:
    """Nonlinear critical speed by a slow speed ramp-down from a hunting state (see module docstring).

    First ``settle`` seconds at ``v_start`` from the offset ``y0`` (default 0.9 x flange clearance) to reach the
    cycle, then ``V = v_start - a T`` down to ``v_end`` for each deceleration ``a`` [m/s^2] (scalar or array: the
    ramps run as one ensemble). The running amplitude is the half peak-to-peak of the leading wheelset's lateral
    shift over the last ``window`` s; ``V_nl`` is the speed at which it first falls below ``threshold``.

    Example::

        ramp = jr.ramp_down_critical_speed(model, v_start=80.0, v_end=30.0, deceleration=[2.0, 1.0])
        ramp.critical_speed        # (2,) m/s: halving a should raise the estimate toward the fold
    """
    if not v_start > v_end > 0:
        raise ValueError("ramp_down_critical_speed: need v_start > v_end > 0 [m/s].")
    acc = np.atleast_1d(np.asarray(deceleration, dtype=float))
    if np.any(acc <= 0):
        raise ValueError("ramp_down_critical_speed: deceleration must be > 0 [m/s^2].")
    yl = 0.9 * float(np.max(np.asarray(model.flange_clearance))) if y0 is None else float(y0)
    settle_out = ensemble(model, jnp.asarray([v_start]), settle, yl, n_save=n_save, rtol=rtol, atol=atol)
    x0 = np.asarray(settle_out.final_state)[0]
    results, env_all, y_all, vnl = [], [], [], []
    ts_all, sp_all = [], []
    for a in acc:  # one ensemble per deceleration (their durations differ)
        t1 = (v_start - v_end) / a
        out = ensemble(model, jnp.asarray([v_start]), t1, states0=jnp.asarray(x0[None]), deceleration=float(a),
                       n_save=n_save, rtol=rtol, atol=atol)
        ts = np.asarray(out.ts[0])
        y = np.asarray(out.y[0, :, 0])
        dt = ts[1] - ts[0]
        m = max(int(round(window / dt)), 1)
        env = np.full_like(y, np.nan)
        for k in range(m, y.size):
            seg = y[k - m:k + 1]
            env[k] = 0.5 * (np.nanmax(seg) - np.nanmin(seg))
        speed = v_start - a * ts
        below = np.flatnonzero((env < threshold) & np.isfinite(env))
        hunting_at_start = np.isfinite(env[m]) and env[m] >= threshold
        vnl.append(float(speed[below[0]]) if (below.size and hunting_at_start) else float("nan"))
        results.append(int(np.asarray(out.result)[0]))
        env_all.append(env)
        y_all.append(y)
        ts_all.append(ts)
        sp_all.append(speed)
    f = lambda x: jnp.asarray(np.asarray(x))  # noqa: E731
    vv = np.asarray(vnl)
    fin = np.isfinite(vv)
    extra = float(np.polyfit(acc[fin], vv[fin], 1)[1]) if np.unique(acc[fin]).size >= 2 else float("nan")
    return RampDown(critical_speed=f(vnl), deceleration=f(acc), resolution=f(acc * window), extrapolated=f(extra),
                    ts=f(ts_all),
                    speed=f(sp_all), y=f(y_all), envelope=f(env_all), result=f(results))
