"""Benchmark: the bogie coach (``jr.examples.bogie_coach``), jaxrail against the NumPy/SciPy code a user would write.

(a) Linear critical speed of ``--n`` random suspension parameter sets (primary longitudinal and lateral stiffness,
    yaw-damper rate, secondary lateral stiffness): ``jr.sweep`` of ``jr.linear_critical_speed`` (one ``vmap``,
    one compilation), timed on its first call (tracing, compilation and run) and warm. Baseline: the independent
    NumPy model ``_numpy_bogie.py`` (written from ``docs/suspensions.md``), ``numpy.linalg.eigvals`` of its state
    matrix on the same speed grid to bracket the first sign change of ``max Re lambda``, then
    ``scipy.optimize.brentq``, in a Python loop over a subsample of ``--baseline`` sets, extrapolated to all sets.
    The baseline computes the wheelsets' linearization (central differences of the contact) once, as it does not
    depend on the swept parameters; per set it assembles the suspension and scans.
(b) Nonlinear ensemble of ``--runs`` speeds: ``jr.ensemble(jr.SuspendedModel(coach))`` (diffrax Tsit5) against
    ``scipy.integrate.solve_ivp`` (RK45, the same 5(4) order, same ``rtol``/``atol``) on the NumPy right-hand
    side, one run after the other on a subsample of ``--baseline-runs`` speeds, extrapolated to all runs;
    agreement of the leading wheelset's lateral displacement on the common save grid.

Ratios are printed including and excluding jaxrail's compilation (goals: (a) >= 10x warm and >= 5x with compilation,
(b) >= 30x with compilation);
``bench_bogie.json`` goes to ``--out``. Defaults are the full sizes (10 000 sets, 256 runs); on a 2-core CPU
that takes tens of minutes: shrink with ``--n``, ``--runs``, ``--t1``, or run one part with ``--only``. The
first calls reuse JAX's persistent compilation cache when an earlier run of the same sizes filled it: run with
``JAXRAIL_CACHE_DIR=off`` to time a cold compilation.

    python experiments/bench_bogie.py --n 200 --baseline 10 --runs 16 --baseline-runs 2 --t1 1.0
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import jax
import jax.numpy as jnp
import numpy as np
from scipy.integrate import solve_ivp

import jaxrail as jr

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _numpy_bogie import NumpyBogie  # noqa: E402

# swept fields: (low, high, log-uniform?)
RANGES = {
    "primary_longitudinal_stiffness": (3.0e6, 5.0e7, True),  # N/m per axle box
    "primary_lateral_stiffness": (1.0e6, 1.0e7, True),  # N/m per axle box
    "yaw_damper_rate": (5.0e4, 5.0e5, False),  # N s/m per damper
    "secondary_lateral_stiffness": (8.0e4, 4.0e5, False),  # N/m per bogie side
}


def random_sets(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    out = {}
    for name, (lo, hi, log) in RANGES.items():
        out[name] = np.exp(rng.uniform(np.log(lo), np.log(hi), n)) if log else rng.uniform(lo, hi, n)
    return out


def numpy_model(veh, wheelsets=None) -> NumpyBogie:
    kal = jr.contact.kalker_coefficients(1.0, float(veh.poisson))
    return NumpyBogie(veh, float(kal[0]), float(kal[1]), wheelsets=wheelsets)


def linear_part(args, res):
    veh0 = jr.examples.bogie_coach()
    model = jr.SuspendedModel(veh0)
    sets = random_sets(args.n)
    axes = {f"vehicle.{k}": v for k, v in sets.items()}
    v_min, v_max, n_scan, n_iter = args.v_min, args.v_max, args.n_scan, args.n_iter

    def coach_critical_speed(m):
        return jr.linear_critical_speed(m, v_min, v_max, n_scan=n_scan, n_iter=n_iter)

    print(f"(a) linear critical speed of the bogie coach ({model.n_state} states), {args.n} random sets of "
          + ", ".join(f"{k} {lo:.3g}..{hi:.3g}" for k, (lo, hi, _) in RANGES.items()))
    t = time.perf_counter()
    out = jr.sweep(coach_critical_speed, model, axes, grid=False, chunk=args.chunk, progress=False)
    t_first = time.perf_counter() - t
    warm = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        out = jr.sweep(coach_critical_speed, model, axes, grid=False, chunk=args.chunk, progress=False)
        warm.append(time.perf_counter() - t)
    t_warm = float(np.median(warm))
    mem = _chunk_memory(coach_critical_speed, model, sets, args.chunk)
    vc = np.asarray(out.values)
    if not np.any(np.isfinite(vc)):
        raise SystemExit("bench_bogie: no finite critical speed (a chunk failed: lower --chunk)")
    print(f"jaxrail : jr.sweep of jr.linear_critical_speed on [{v_min:g}, {v_max:g}] m/s ({n_scan} scan speeds, "
          f"{n_iter} Newton steps, chunks of {args.chunk}): first call (tracing + compilation + run) {t_first:.1f} s, "
          f"warm {t_warm:.1f} s (median of {args.repeat}) "
          f"-> {args.n / t_warm:,.1f} sets/s; V_c {np.nanmin(vc):.1f}..{np.nanmax(vc[np.isfinite(vc)]):.1f} m/s, "
          f"{int(np.sum(~np.isfinite(vc)))} without a crossing, {int(np.sum(vc == 0))} unstable at v_min, "
          f"{int(np.sum(np.isnan(vc)))} NaN")

    m = min(args.baseline, args.n)
    idx = np.unique(np.linspace(0, args.n - 1, m).round().astype(int))
    vehs = [jr.examples.bogie_coach(**{k: float(v[i]) for k, v in sets.items()}) for i in idx]  # not timed
    wheelsets = numpy_model(veh0).wheelset_linearization  # once: independent of the swept fields
    speeds = np.linspace(v_min, v_max, n_scan)
    t_nps = []
    for _ in range(args.repeat):
        t = time.perf_counter()
        ref = np.array([numpy_model(v, wheelsets).critical_speed(speeds) for v in vehs])
        t_nps.append(time.perf_counter() - t)
    t_np = float(np.median(t_nps))
    t_np_all = t_np / idx.size * args.n
    both = np.isfinite(ref) & (ref > 0) & np.isfinite(vc[idx]) & (vc[idx] > 0)
    rel = np.abs(vc[idx][both] - ref[both]) / ref[both]
    same = bool(np.all(both | (vc[idx] == ref)))
    print(f"baseline: numpy eigvals scan of the same {n_scan} speeds + brentq on the NumPy model, Python loop: "
          f"{t_np:.2f} s for {idx.size} sets ({t_np / idx.size * 1e3:.1f} ms/set, median of {args.repeat}); "
          f"extrapolated to {args.n} sets: "
          f"{t_np_all:.1f} s")
    print(f"agreement on the {idx.size} common sets: max relative difference of V_c {rel.max():.1e}; "
          f"no-crossing / unstable decisions agree: {same}")
    print(f"memory  : {mem / 1e6:.3f} MB per set in a chunk of {args.chunk} (XLA's temporary buffers of the "
          "compiled chunk, divided by its sets)")
    print(f"ratio   : {t_np_all / t_warm:,.2f}x warm (compilation excluded), {t_np_all / t_first:,.2f}x including "
          f"compilation (goals >= 10x and >= 5x; baseline extrapolated from {idx.size} sets)")
    res["linear"] = {
        "sets": args.n, "ranges": {k: list(v[:2]) for k, v in RANGES.items()}, "v_min": v_min, "v_max": v_max,
        "n_scan": n_scan, "n_iter": n_iter, "chunk": args.chunk, "jaxrail_first_call_seconds": t_first,
        "jaxrail_warm_seconds": t_warm, "jaxrail_warm_seconds_all": warm, "repeat": args.repeat,
        "memory_bytes_per_set": mem, "baseline_seconds_all": t_nps,
        "baseline_sets_timed": int(idx.size), "baseline_seconds": t_np,
        "baseline_seconds_extrapolated": t_np_all, "ratio_warm": t_np_all / t_warm,
        "ratio_with_compile": t_np_all / t_first, "max_rel_difference": float(rel.max()) if rel.size else None,
        "decisions_agree": same, "critical_speed_range": [float(np.nanmin(vc)), float(np.nanmax(vc))],
        "no_crossing": int(np.sum(np.isinf(vc))), "nan": int(np.sum(np.isnan(vc))),
    }


def _chunk_memory(fn, model, sets, chunk):
    """XLA's temporary bytes per set of one compiled chunk of ``jax.vmap(fn)`` over ``sets``."""
    first = {k: jnp.asarray(v[:chunk]) for k, v in sets.items()}

    def one(vals):
        m = model
        for k, v in vals.items():
            m = jr.set_param(m, f"vehicle.{k}", v)
        return fn(m)

    ma = jax.jit(jax.vmap(one)).lower(first).compile().memory_analysis()
    return ma.temp_size_in_bytes / next(iter(first.values())).shape[0]


def ensemble_part(args, res):
    veh = jr.examples.bogie_coach()
    model = jr.SuspendedModel(veh)
    npm = numpy_model(veh)
    vc = npm.critical_speed(np.linspace(args.v_min, args.v_max, args.n_scan))  # = jaxrail's to 1e-9 (part a)
    speeds = np.linspace(0.4 * vc, 1.2 * vc, args.runs)
    ts = np.linspace(0.0, args.t1, args.n_save)
    kw = dict(t1=args.t1, y0_lateral=args.y0, n_save=args.n_save, rtol=args.rtol, atol=args.atol)
    print(f"(b) {args.runs} nonlinear runs of {args.t1} s, speeds {speeds[0]:.1f}..{speeds[-1]:.1f} m/s (linear V_c = "
          f"{vc:.1f} m/s), the whole coach displaced {args.y0 * 1e3:g} mm, rtol {args.rtol}, atol {args.atol}")
    t = time.perf_counter()
    out = jax.block_until_ready(jr.ensemble(model, jnp.asarray(speeds), **kw))
    t_first = time.perf_counter() - t
    t = time.perf_counter()
    out = jax.block_until_ready(jr.ensemble(model, jnp.asarray(speeds), **kw))
    t_warm = time.perf_counter() - t
    steps = np.asarray(out.num_steps)
    words = ", ".join(f"{c} {w}" for w, c in zip(*np.unique(jr.result_name(out.result), return_counts=True)))
    print(f"jaxrail : jr.ensemble first call (tracing + compilation + run) {t_first:.1f} s, warm {t_warm:.2f} s "
          f"({args.runs / t_warm:.1f} runs/s); steps per run {steps.min()}..{steps.max()}; results: {words}")

    idx = np.unique(np.linspace(0, args.runs - 1, args.baseline_runs).round().astype(int))
    x0 = np.asarray(model.initial_state(args.y0))
    iw = npm.iyw[0]
    errs, nfev = [], []
    t = time.perf_counter()
    for k in idx:
        sol = solve_ivp(npm.rhs, (0.0, args.t1), x0, method="RK45", t_eval=ts, rtol=args.rtol, atol=args.atol,
                        args=(float(speeds[k]),))
        nfev.append(sol.nfev)
        errs.append(float(np.max(np.abs(sol.y[iw] - np.asarray(out.states[k, :, iw])))) if sol.success else np.inf)
    t_np = time.perf_counter() - t
    t_np_all = t_np / idx.size * args.runs
    scale = float(np.max(np.abs(np.asarray(out.states[idx][:, :, iw]))))
    print(f"baseline: scipy solve_ivp (RK45) on the NumPy right-hand side: {t_np:.1f} s for {idx.size} runs "
          f"({t_np / idx.size:.2f} s/run, {int(np.mean(nfev))} evaluations/run); extrapolated to {args.runs} runs: "
          f"{t_np_all:.0f} s")
    print(f"agreement on the {idx.size} common runs (leading wheelset y_w0 on the {args.n_save}-point save grid): "
          f"max |difference| {max(errs):.1e} m (motion up to {scale:.1e} m)")
    rng = np.random.default_rng(1)
    xt = np.concatenate([rng.normal(0, 1e-3, npm.nq), rng.normal(0, 1e-2, npm.nq), rng.normal(0, 1e3, npm.nb)])
    xt[npm.iyw] = [0.004, 0.0075, -0.008, 0.002][: npm.n]  # one wheelset in flange contact
    f_jx = np.asarray(model.vector_field(jnp.zeros(()), jnp.asarray(xt), model.solver_args(60.0)))
    rhs_rel = float(np.max(np.abs(npm.rhs(0.0, xt, 60.0) - f_jx)) / np.max(np.abs(f_jx)))
    print(f"right-hand sides at a test state (one wheelset in flange contact): max relative difference {rhs_rel:.1e}")
    print(f"ratio   : {t_np_all / t_warm:,.1f}x warm (compilation excluded), {t_np_all / t_first:,.1f}x including "
          f"compilation (goal >= 30x; baseline extrapolated from {idx.size} runs)")
    res["ensemble"] = {
        "runs": args.runs, "t1": args.t1, "rtol": args.rtol, "atol": args.atol, "n_save": args.n_save,
        "speeds": [float(speeds[0]), float(speeds[-1])], "jaxrail_first_call_seconds": t_first,
        "jaxrail_warm_seconds": t_warm, "jaxrail_warm_seconds_all": warm, "repeat": args.repeat,
        "memory_bytes_per_set": mem, "baseline_seconds_all": t_nps, "steps": [int(steps.min()), int(steps.max())],
        "baseline_runs_timed": int(idx.size), "baseline_seconds": t_np, "baseline_seconds_extrapolated": t_np_all,
        "ratio_warm": t_np_all / t_warm, "ratio_with_compile": t_np_all / t_first,
        "max_abs_difference_m": float(max(errs)), "motion_scale_m": scale, "rhs_max_rel_difference": rhs_rel,
    }


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=10_000, help="parameter sets for the linear critical speed")
    ap.add_argument("--baseline", type=int, default=50, help="sets timed for the numpy baseline")
    ap.add_argument("--v-min", type=float, default=10.0)
    ap.add_argument("--v-max", type=float, default=400.0)
    ap.add_argument("--n-scan", type=int, default=64, help="speeds of the bracketing scan (both)")
    ap.add_argument("--n-iter", type=int, default=24,
                    help="Newton steps of jr.linear_critical_speed (its default; 8 leaves some sets at 5e-6)")
    ap.add_argument("--chunk", type=int, default=256, help="sets per compiled call of jr.sweep")
    ap.add_argument("--repeat", type=int, default=3, help="warm and baseline timings: the median of this many runs")
    ap.add_argument("--runs", type=int, default=256, help="runs of the nonlinear ensemble")
    ap.add_argument("--baseline-runs", type=int, default=8, help="runs timed for the solve_ivp baseline")
    ap.add_argument("--t1", type=float, default=2.0, help="simulated time per run [s]")
    ap.add_argument("--n-save", type=int, default=41)
    ap.add_argument("--rtol", type=float, default=1e-6)
    ap.add_argument("--atol", type=float, default=1e-9)
    ap.add_argument("--y0", type=float, default=0.003, help="initial lateral displacement of the coach [m]")
    ap.add_argument("--only", choices=("linear", "ensemble"), default=None, help="run one part only")
    ap.add_argument("--out", default="out", help="folder for bench_bogie.json")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)
    cache = jr.core.cache.cache_dir()
    res = {"devices": [str(d) for d in jax.devices()], "cpu_count": os.cpu_count(),
           "compilation_cache": None if cache is None else str(cache)}
    print(f"{jax.device_count()} device(s) {res['devices']}, {os.cpu_count()} cores; persistent compilation cache: "
          + ("off" if cache is None else f"{cache} (JAXRAIL_CACHE_DIR=off for a cold first call)"))
    if args.only in (None, "linear"):
        linear_part(args, res)
    if args.only in (None, "ensemble"):
        ensemble_part(args, res)
    with open(os.path.join(args.out, "bench_bogie.json"), "w") as fh:
        json.dump(res, fh, indent=2)
    return res


if __name__ == "__main__":
    main()
