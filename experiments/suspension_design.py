"""Suspension design of the bogie coach: a stability map, a tuning with the least yaw-stiffness change, a root find.

On ``jr.SuspendedModel(jr.examples.bogie_coach())`` (circular contact, effective conicity 0.12) with the linear
critical speed ``jr.linear_critical_speed(model, V_MIN, V_MAX)`` [m/s]:

1. the stability map: ``jr.sweep`` over the primary longitudinal stiffness ``k_px`` [N/m per axle box] x the
   yaw-damper rate ``c_yd`` [N s/m per damper], both on log grids;
2. ``jr.tune`` to ``--target`` m/s over ``k_px`` and ``c_yd``, once with equal weights and once with the weight
   ``--yaw-weight`` on ``k_px``: with the axle-box spacing fixed, the wheelset yaw stiffness ``2 k_px d^2`` (what
   curving asks to keep low) changes by the same relative amount as ``k_px``;
3. ``jr.solve_parameter`` for the ``k_px`` at which the critical speed equals ``--solve-target`` m/s;
4. the critical speed with S1002/UIC60 contact values (``jr.vehicle_with_profiles``, 1:40, gauge 1435 mm).

    python experiments/suspension_design.py --out out/            # defaults: a 64 x 64 map, about 2 min on 2 cores

Writes ``suspension_map.png``, ``suspension_map.npz``, ``suspension_tune.png`` and ``suspension_design.json``
to ``--out`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

KX, CYD = "vehicle.primary_longitudinal_stiffness", "vehicle.yaw_damper_rate"
V_MIN, V_MAX, N_SCAN = 10.0, 300.0, 48  # m/s: the crossing is searched on [V_MIN, V_MAX], N_SCAN scan points


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=64, help="points per map axis (the map has n x n points)")
    ap.add_argument("--kx", type=float, nargs=2, default=(2e6, 6e7), metavar=("LO", "HI"),
                    help="primary longitudinal stiffness range [N/m per axle box]")
    ap.add_argument("--cyd", type=float, nargs=2, default=(2e4, 1e6), metavar=("LO", "HI"),
                    help="yaw-damper rate range [N s/m per damper]")
    ap.add_argument("--target", type=float, default=200.0, help="critical speed to tune to [m/s]")
    ap.add_argument("--yaw-weight", type=float, default=100.0, help="weight on the change of k_px in the tuning")
    ap.add_argument("--solve-target", type=float, default=150.0, help="critical speed for solve_parameter [m/s]")
    ap.add_argument("--out", default="out")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    import equinox as eqx
    import jaxrail as jr

    t_start = time.perf_counter()
    coach = jr.examples.bogie_coach()
    model = jr.SuspendedModel(coach)
    # one jitted speed function: traced once, its trace reused by the sweep, the tunings and the root find
    speed = eqx.filter_jit(lambda m: jr.linear_critical_speed(m, V_MIN, V_MAX, n_scan=N_SCAN))
    d = float(coach.primary_half_spacing)
    kx0, c0 = float(coach.primary_longitudinal_stiffness), float(coach.yaw_damper_rate)
    t = time.perf_counter()
    vc0 = float(speed(model))
    times = {"nominal": time.perf_counter() - t}

    # 1. the stability map
    t = time.perf_counter()
    axes = {KX: np.geomspace(*args.kx, args.n), CYD: np.geomspace(*args.cyd, args.n)}
    res = jr.sweep(speed, model, axes, progress=False)
    times["map"] = time.perf_counter() - t
    res.save(os.path.join(args.out, "suspension_map.npz"))
    fig = jr.plot.stability_map(res, speed=args.solve_target, log=True, units={"value": "m/s"})
    fig.axes[0].plot([kx0], [c0], "r*", ms=12, label="bogie_coach")
    fig.axes[0].set_title("bogie coach: linear critical speed [m/s]")
    fig.savefig(os.path.join(args.out, "suspension_map.png"), dpi=120)
    V = np.asarray(res.values, float)
    good = res.ok & np.isfinite(V)

    # 2. tune to the target: equal weights, then the yaw stiffness kept
    tunes = {}
    for label, weights in (("equal weights", None), (f"weight {args.yaw_weight:g} on k_px", {KX: args.yaw_weight})):
        t = time.perf_counter()
        tuned, hist = jr.tune(model, args.target, free=(KX, CYD), speed_fn=speed, starts=1, weights=weights)
        kx1, c1 = float(tuned.vehicle.primary_longitudinal_stiffness), float(tuned.vehicle.yaw_damper_rate)
        tunes[label] = {"primary_longitudinal_stiffness": kx1, "yaw_damper_rate": c1,
                        "wheelset_yaw_stiffness": 2 * kx1 * d**2,
                        "yaw_stiffness_change": kx1 / kx0 - 1, "yaw_damper_change": c1 / c0 - 1,
                        "critical_speed": float(speed(tuned)), "steps": hist.steps, "converged": hist.converged,
                        "seconds": time.perf_counter() - t}
        if weights is not None:
            jr.plot.tune_history(hist).savefig(os.path.join(args.out, "suspension_tune.png"), dpi=120)

    # 3. the primary stiffness for a target speed
    t = time.perf_counter()
    kx_solved = float(jr.solve_parameter(model, KX, args.solve_target, args.kx[0], kx0, speed_fn=speed, rtol=1e-8))
    times["solve_parameter"] = time.perf_counter() - t
    vc_solved = float(speed(jr.set_param(model, KX, kx_solved)))

    # 4. S1002/UIC60 contact values (the same compiled program: only array values change)
    t = time.perf_counter()
    real = jr.vehicle_with_profiles(coach, jr.profiles.s1002(), jr.profiles.uic60(), gauge=1.435,
                                    rail_inclination=1 / 40)
    vc_real = float(speed(jr.SuspendedModel(real)))
    times["s1002_uic60"] = time.perf_counter() - t
    times["total"] = time.perf_counter() - t_start

    rep = {
        "nominal": {"primary_longitudinal_stiffness": kx0, "yaw_damper_rate": c0, "wheelset_yaw_stiffness":
                    2 * kx0 * d**2, "critical_speed": vc0},
        "map": {"axes": {k: [float(v[0]), float(v[-1]), len(v)] for k, v in res.axes.items()},
                "critical_speed_min": float(V[good].min()), "critical_speed_max": float(V[good].max()),
                "failed": res.n_failed, "values": V.tolist()},
        "tune": {"target": args.target, **tunes},
        "solve_parameter": {"target": args.solve_target, "primary_longitudinal_stiffness": kx_solved,
                            "critical_speed": vc_solved},
        "s1002_uic60": {"effective_conicity": float(real.gamma0 / (1 - real.rho0 / real.rho0_wheel)),
                        "critical_speed": vc_real},
        "seconds": times,
    }
    with open(os.path.join(args.out, "suspension_design.json"), "w") as f:
        json.dump(rep, f, indent=2)

    print(f"bogie_coach, linear critical speed on [{V_MIN:g}, {V_MAX:g}] m/s (circular contact, conicity 0.12)")
    print(f"  nominal: k_px = {kx0:.4g} N/m, c_yd = {c0:.4g} N s/m, 2 k_px d^2 = {2 * kx0 * d**2:.4g} N m/rad: "
          f"V_c = {vc0:.2f} m/s")
    print(f"  map {args.n} x {args.n}, k_px {args.kx[0]:.3g}..{args.kx[1]:.3g} N/m x c_yd {args.cyd[0]:.3g}.."
          f"{args.cyd[1]:.3g} N s/m: V_c from {V[good].min():.1f} to {V[good].max():.1f} m/s, "
          f"{res.n_failed} failed, {times['map']:.1f} s")
    print(f"  tune to {args.target:g} m/s:")
    print(f"    {'':24s} {'k_px [N/m]':>12s} {'c_yd [N s/m]':>13s} {'d(2 k_px d^2)':>14s} {'d c_yd':>8s} "
          f"{'V_c [m/s]':>10s} {'steps':>6s} {'s':>6s}")
    for label, r in tunes.items():
        print(f"    {label:24s} {r['primary_longitudinal_stiffness']:12.5g} {r['yaw_damper_rate']:13.5g} "
              f"{100 * r['yaw_stiffness_change']:13.2f}% {100 * r['yaw_damper_change']:7.1f}% "
              f"{r['critical_speed']:10.4f} {r['steps']:6d} {r['seconds']:6.1f}")
    print(f"  solve_parameter: V_c = {args.solve_target:g} m/s at k_px = {kx_solved:.6g} N/m "
          f"(check: V_c = {vc_solved:.6f} m/s), {times['solve_parameter']:.1f} s")
    print(f"  S1002/UIC60 1:40 (conicity {rep['s1002_uic60']['effective_conicity']:.3f}): V_c = {vc_real:.2f} m/s")
    print(f"  total {times['total']:.1f} s; written to {args.out}/")
    return rep


if __name__ == "__main__":
    main()
