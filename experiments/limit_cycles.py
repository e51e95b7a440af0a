"""Limit-cycle branch by continuation and the nonlinear critical speed (its fold) of the example wagon.

The report's two-axle wagon (first-order model) on circular profiles: ``jr.nonlinear_critical_mode`` from the Hopf
point at the model's linear critical speed, the branch of cycles with its stability and folds, and the time it
took (first call, with compilation, and a second call). Writes ``limit_cycles.png``, ``limit_cycles.csv`` (the
branch) and ``limit_cycles.json`` (the summary) to ``--out``; those of the default run are kept in
``docs/results/`` and ``docs/figures/``.

``--profiles`` adds the wagon on S1002/UIC60 1:40 (contact table). There the branch is not resolved: its first
cycles (below 0.1 mm) lie inside one or two cells of the table, whose C1 interpolation makes the shooting map's
derivatives inaccurate (the trivial Floquet multiplier moves by several per cent), see ``docs/limit_cycles.md``.

Run: ``python experiments/limit_cycles.py --out out/`` (``--max-points`` to follow the branch further).
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import jax.numpy as jnp
import numpy as np

import jaxrail as jr

DATA = Path(jr.profiles.__file__).resolve().parent.parent / "data" / "profiles"


def models(profiles=False):
    yield "circular", jr.FirstOrderModel(jr.examples.two_axle()), (20.0, 250.0)
    if not profiles:
        return
    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    veh = jr.vehicle_with_profiles(jr.examples.two_axle(), jr.profiles.s1002(), rail)
    table = jr.contact_table(jr.profiles.s1002(), rail, y=jnp.linspace(-0.012, 0.012, 241))
    yield "S1002/UIC60", jr.FirstOrderModel(veh, geometry=jr.TabulatedGeometry.from_table(table),
                                            flange_clearance=0.011), (60.0, 250.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--max-points", type=int, default=60)
    ap.add_argument("--profiles", action="store_true", help="also the wagon on S1002/UIC60 (not resolved)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary, rows, results = {}, [], []
    for name, model, (lo, hi) in models(args.profiles):
        t = time.perf_counter()
        res = jr.nonlinear_critical_mode(model, lo, hi, max_points=args.max_points)
        float(res.speed)
        first = time.perf_counter() - t
        t = time.perf_counter()
        float(jr.nonlinear_critical_mode(model, lo, hi, max_points=args.max_points).speed)
        second = time.perf_counter() - t
        br = res.branch
        n = int(br.n_points)
        summary[name] = dict(linear_speed=float(res.linear_speed), nonlinear_speed=float(res.speed),
                             fold=bool(res.fold), fold_amplitude_mm=[1e3 * float(a) for a in res.amplitude],
                             result=jr.result_name(int(res.result)), branch_points=n,
                             branch_result=jr.result_name(int(br.result)), first_call_s=round(first, 1),
                             second_call_s=round(second, 1))
        for i in range(n):
            rows.append([name, f"{float(br.speed[i]):.4f}", f"{float(br.period[i]):.5f}",
                         *(f"{1e3 * float(a):.4f}" for a in br.amplitude[i]), int(br.stable[i]), int(br.fold[i]),
                         int(br.flange_contact[i])])
        results.append((name, res))
        print(f"{name}: V_c {float(res.linear_speed):.3f} m/s, V_nl {float(res.speed):.3f} m/s "
              f"({jr.result_name(int(res.result))}), fold amplitude {1e3 * float(res.amplitude[0]):.2f} mm, "
              f"{n} cycles ({jr.result_name(int(br.result))}); {first:.1f} s first call, {second:.1f} s second")
    (out / "limit_cycles.json").write_text(json.dumps(summary, indent=2) + "\n")
    with open(out / "limit_cycles.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["profiles", "speed_m_s", "period_s", "amplitude_1_mm", "amplitude_2_mm", "stable", "fold",
                    "flange_contact"])
        w.writerows(rows)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(6.5 * len(results), 4.2))
    for ax, (name, res) in zip(np.atleast_1d(axes), results):
        jr.plot.limit_cycles(res.branch, critical=res, ax=ax, title=f"two-axle wagon, {name}")
    fig.tight_layout()
    fig.savefig(out / "limit_cycles.png", dpi=110)
    print(f"wrote {out / 'limit_cycles.png'}, limit_cycles.csv, limit_cycles.json")


if __name__ == "__main__":
    main()
