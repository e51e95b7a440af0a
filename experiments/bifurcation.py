"""Nonlinear critical speed and bifurcation diagram of the example wagon: circular profiles and S1002/UIC60.

For each profile set: the linear critical speed of the linear core (54,23b) (``jr.critical_speed_physical``, with
the contact parameters linearized at the centre for S1002/UIC60, ``jr.vehicle_with_profiles``), the linear critical
speed of the first-order model's own linearization (``jr.linear_critical_speed``), the
bifurcation diagram (``jr.bifurcation_diagram``: one ensemble of 2 x speeds runs) with its nonlinear critical speed,
and the speed ramp-down estimate (``jr.ramp_down_critical_speed``) at two decelerations. Prints a table and writes
``bifurcation_<profiles>.csv`` (the diagram), ``bifurcation.json`` (the critical speeds of both profile sets) and
``bifurcation.png`` to ``--out``. The CSV and JSON files of the default run are kept in ``docs/results/``, where
``tests/test_experiment_results.py`` checks the figures the README quotes.

Run: ``python experiments/bifurcation.py --out out/`` (``--quick`` for coarse grids).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np

import jaxrail as jr

DATA = Path(jr.profiles.__file__).resolve().parent.parent / "data" / "profiles"


def model_linear_critical_speed(model, lo, hi):
    """Lowest Hopf crossing of the model's linearization in [lo, hi] [m/s] (``jr.linear_critical_speed``)."""
    v = float(jr.linear_critical_speed(model, lo, hi))
    return v if 0 < v < np.inf else float("nan")


def study(name, model, vc_core, grid, ramp, t1, out, y0_large=None):
    t = time.perf_counter()
    vc_model = model_linear_critical_speed(model, 0.3 * vc_core, 1.5 * vc_core)
    diag = jr.bifurcation_diagram(model, jnp.asarray(grid), t1=t1, y0_large=y0_large)
    t_bif = time.perf_counter() - t
    t = time.perf_counter()
    rd = jr.ramp_down_critical_speed(model, ramp[0], ramp[1], deceleration=ramp[2], y0=y0_large)
    t_ramp = time.perf_counter() - t
    print(f"\n== {name} ==")
    print(f"linear critical speed, linear core (54,23b):         {vc_core:8.2f} m/s")
    print(f"linear critical speed, first-order model linearized: {vc_model:8.2f} m/s")
    vnl = float(diag.critical_speed)
    k = int(np.argmax(np.asarray(grid) >= vnl)) if np.isfinite(vnl) else -1
    lo = grid[k - 1] if k > 0 else float("nan")
    print(f"nonlinear critical speed, bifurcation diagram:       {vnl:8.2f} m/s  (fold in ({lo:.2f}, {vnl:.2f}] m/s; "
          f"resolution {float(diag.resolution):.2f} m/s; {2 * len(grid)} runs of {t1} s in {t_bif:.1f} s)")
    for a, v in zip(np.asarray(rd.deceleration), np.asarray(rd.critical_speed)):
        print(f"nonlinear critical speed, ramp-down at {a:4.1f} m/s^2:   {v:8.2f} m/s  (resolution "
              f"{a * 1.0:.1f} m/s, biased low by the collapse lag)")
    print(f"nonlinear critical speed, ramp-down extrapolated to a -> 0: {float(rd.extrapolated):8.2f} m/s  "
          f"(ramps: {t_ramp:.1f} s)")
    print("   V [m/s]  amp(large) [mm]  decay  amp(small) [mm]  codes")
    for V, al, dl, as_, rl, rs in zip(grid, np.asarray(diag.amplitude_large), np.asarray(diag.decay_large),
                                      np.asarray(diag.amplitude_small), np.asarray(diag.result_large),
                                      np.asarray(diag.result_small)):
        print(f"  {V:8.2f}  {1e3 * al:15.4f}  {dl:5.2f}  {1e3 * as_:15.4f}  {int(rl)},{int(rs)}")
    ok = (np.isfinite(vnl) and vnl <= vc_core + float(diag.resolution)) or not np.isfinite(vnl)
    print(f"check V_nl <= V_c (within the grid resolution): core {'yes' if ok else 'NO'}; model "
          f"{'yes' if (not np.isfinite(vnl)) or vnl <= vc_model + float(diag.resolution) else 'NO'}")
    np.savetxt(out / f"bifurcation_{name.split()[0].lower().replace('/', '_')}.csv",
               np.column_stack([grid, np.asarray(diag.amplitude_large), np.asarray(diag.amplitude_small),
                                np.asarray(diag.decay_large)]), delimiter=",",
               header="speed_m_s,amplitude_large_m,amplitude_small_m,decay_large", comments="# ")
    summary = dict(vc_core=vc_core, vc_model=vc_model, nonlinear_vc=vnl, fold_below=float(lo),
                   resolution=float(diag.resolution), ramp_decelerations=np.asarray(rd.deceleration).tolist(),
                   ramp_speeds=np.asarray(rd.critical_speed).tolist(), ramp_extrapolated=float(rd.extrapolated),
                   t1=t1, n=len(grid))
    return dict(diag=diag, ramp=rd, vc_core=vc_core, vc_model=vc_model, summary=summary)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--quick", action="store_true", help="coarse grids, short runs")
    ap.add_argument("--t1", type=float, default=15.0)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n = 12 if args.quick else 36
    t1 = 8.0 if args.quick else args.t1

    veh = jr.examples.two_axle()
    vc = float(jr.critical_speed_physical(veh))
    circ = study("circular (gamma0 0.04, rho0 0.30, rho0* 0.45)", jr.FirstOrderModel(veh), vc,
                 np.linspace(0.5 * vc, 1.25 * vc, n), (1.2 * vc, 0.6 * vc, [2.0, 1.0]), t1, out)

    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    wheel = jr.profiles.s1002()
    veh_s = jr.vehicle_with_profiles(jr.examples.two_axle(), wheel, rail)
    vc_s = float(jr.critical_speed_physical(veh_s))
    table = jr.contact_table(wheel, rail, y=jnp.linspace(-0.012, 0.012, 241))
    model_s = jr.FirstOrderModel(veh_s, geometry=jr.TabulatedGeometry.from_table(table), flange_clearance=0.011)
    s1002 = study("S1002/UIC60 1:40 (contact table; flange in the table, spring beyond 11 mm)", model_s, vc_s,
                  np.linspace(0.55 * vc_s, 1.1 * vc_s, n), (1.05 * vc_s, 0.5 * vc_s, [4.0, 2.0]), t1, out,
                  y0_large=0.005)

    from matplotlib.figure import Figure

    fig = Figure(figsize=(13, 4.2), layout="constrained")
    ax = fig.subplots(1, 2)
    jr.plot.bifurcation(circ["diag"], circ["vc_core"], title="circular profiles", ax=ax[0],
                        model_linear_speed=circ["vc_model"])
    jr.plot.bifurcation(s1002["diag"], s1002["vc_core"], title="S1002 / UIC60", ax=ax[1],
                        model_linear_speed=s1002["vc_model"])
    fig.savefig(out / "bifurcation.png", dpi=120)
    (out / "bifurcation.json").write_text(json.dumps({"circular": circ["summary"], "s1002_uic60": s1002["summary"]},
                                                     indent=1))
    print(f"\nwrote {out / 'bifurcation.png'}, bifurcation.json and the CSV files")

if __name__ == "__main__":
    main()
