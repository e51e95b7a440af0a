"""What the second order changes: critical speeds and limit cycles of the example wagon at first vs second order.

The example vehicle (``jr.examples.two_axle()``) on S1002/UIC60 1:40 (contact table, ``jr.TabulatedGeometry``;
flange spring beyond 11 mm) as

- ``first order``: ``jr.FirstOrderModel`` (52,8), constant speed;
- ``second order``: ``jr.SecondOrderModel`` (45,1), speed held by the traction (52,10), gyroscopic terms on;
- ``second order, no gyroscopic``: the same with ``gyroscopic=False``;
- ``second order, braking d``: brake torques ``M_i = -(m + I/r^2) d r / n`` on every wheelset (the deceleration
  ``d`` [m/s^2] they would give the free vehicle), the speed held by the buffer force (steady braking, as on a
  down grade), for each ``d`` of ``--decelerations``.

For each: the linear critical speed of the model's own linearization (``jr.linear_critical_speed``; not for the
braked cases, whose centred state is not an equilibrium), the nonlinear critical speed from
``jr.bifurcation_diagram`` (lowest grid speed at which a large initial offset ends on a limit cycle: resolution
the grid step, printed), and the limit-cycle amplitude at 1.1 x the linear critical speed of the unbraked model of
the same order. Writes ``second_order.csv``, ``second_order.md`` (the table) and ``second_order.png`` to ``--out``.
The CSV and table of the default run are kept in ``docs/results/``; ``tests/test_experiment_results.py`` checks that
the README's table is that table.

Run: ``python experiments/second_order.py --out out`` (defaults: 26 speeds from 0.80 to 1.05 x the core V_c, 5 s
runs, decelerations 0.5, 1 and 2 m/s^2; about 4 minutes on 2 cores, mostly the second-order model's compilation).
A large offset that still decays at a speed prints "none up to" the grid's top speed.
"""

from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np

import jaxrail as jr

DATA = Path(jr.profiles.__file__).resolve().parent.parent / "data" / "profiles"


def _finite(x):
    x = float(x)
    return x if np.isfinite(x) and x > 0 else float("nan")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=26, help="speeds in the bifurcation grid")
    ap.add_argument("--t1", type=float, default=5.0, help="run length of the bifurcation runs [s]")
    ap.add_argument("--decelerations", type=float, nargs="*", default=[0.5, 1.0, 2.0], help="braking levels [m/s^2]")
    ap.add_argument("--lo", type=float, default=0.80, help="grid start as a fraction of the core V_c")
    ap.add_argument("--hi", type=float, default=1.05, help="grid end as a fraction of the core V_c")
    ap.add_argument("--out", default="out")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    wheel = jr.profiles.s1002()
    veh = jr.vehicle_with_profiles(jr.examples.two_axle(), wheel, rail)
    table = jr.contact_table(wheel, rail, y=jnp.linspace(-0.012, 0.012, 241))
    geo = jr.TabulatedGeometry.from_table(table)
    creep = jr.contact.Chartet(mu=float(veh.friction))
    vc_core = float(jr.critical_speed_physical(veh))
    grid = np.linspace(args.lo * vc_core, args.hi * vc_core, args.n)
    common = dict(geometry=geo, flange_clearance=0.011)
    n, r = int(veh.n_axles), float(veh.rolling_radius)
    mf = float(veh.body_mass + jnp.sum(veh.wheelset_mass) + jnp.sum(veh.wheelset_spin_inertia) / r**2)
    cases = [("first order", "1", 0.0, jr.FirstOrderModel(veh, creep, **common)),
             ("second order", "2", 0.0, jr.SecondOrderModel(veh, creep, **common)),
             ("second order, no gyroscopic", "2", 0.0, jr.SecondOrderModel(veh, creep, gyroscopic=False, **common))]
    for d in args.decelerations:
        cases.append((f"second order, braking {d:g} m/s^2", "2", d,
                      jr.SecondOrderModel(veh, creep, torque=-mf * d * r / n, **common)))
    print(f"S1002/UIC60 1:40 two-axle wagon; core linear V_c (54,23b) {vc_core:.1f} m/s; bifurcation grid "
          f"{grid[0]:.1f}..{grid[-1]:.1f} m/s, {args.n} speeds (resolution {grid[1] - grid[0]:.1f} m/s), runs of "
          f"{args.t1:g} s")
    rows, diags, vlin = [], {}, {}
    for name, order, d, model in cases:
        t = time.perf_counter()
        vl = float("nan") if d else _finite(jr.linear_critical_speed(model, 0.3 * vc_core, 1.6 * vc_core, n_scan=24))
        if not d:
            vlin.setdefault(order, vl)
        diag = jr.bifurcation_diagram(model, jnp.asarray(grid), t1=args.t1, y0_large=0.005)
        vref = vlin.get(order, float("nan"))
        amp = float("nan")
        if np.isfinite(vref):
            sol = jr.simulate(model, 1.1 * vref, args.t1, 0.005, n_save=401)
            amp = float(sol.amplitude)
        rows.append(dict(case=name, linear_vc=vl, nonlinear_vc=_finite(diag.critical_speed),
                         resolution=float(diag.resolution), amplitude_mm=1e3 * amp, speed_amp=1.1 * vref,
                         seconds=time.perf_counter() - t))
        diags[name] = diag
        print(f"  {name:38s} linear V_c {vl:6.1f} m/s, nonlinear V_c {rows[-1]['nonlinear_vc']:6.1f} m/s "
              f"(+- {rows[-1]['resolution']:.1f}), amplitude at {1.1 * vref:.1f} m/s {1e3 * amp:.2f} mm "
              f"[{rows[-1]['seconds']:.0f} s]")

    with open(os.path.join(args.out, "second_order.csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    lines = ["| model | linear V_c [m/s] | nonlinear V_c [m/s] | limit-cycle amplitude [mm] at 1.1 V_c |",
             "|---|---|---|---|"]
    for row in rows:
        lin = f"{row['linear_vc']:.1f}" if np.isfinite(row["linear_vc"]) else "- (not an equilibrium)"
        nonlin = (f"{row['nonlinear_vc']:.1f} (grid {row['resolution']:.1f})" if np.isfinite(row["nonlinear_vc"])
                  else f"none up to {grid[-1]:.1f}")
        lines.append(f"| {row['case']} | {lin} | {nonlin} | {row['amplitude_mm']:.2f} (at {row['speed_amp']:.1f} m/s) |")
    with open(os.path.join(args.out, "second_order.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print("\n".join(lines))

    from matplotlib.figure import Figure

    fig = Figure(figsize=(7, 4.2), layout="constrained")
    ax = fig.subplots()
    for name, diag in diags.items():
        ax.plot(np.asarray(diag.speeds), 1e3 * np.asarray(diag.amplitude_large), "o-", label=name)
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("limit-cycle amplitude, leading wheelset [mm]")
    ax.set_title(f"S1002/UIC60: first vs second order (grid {grid[1] - grid[0]:.1f} m/s)")
    ax.legend(fontsize=8)
    fig.savefig(os.path.join(args.out, "second_order.png"), dpi=120)
    return rows


if __name__ == "__main__":
    main()
