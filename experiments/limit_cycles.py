"""Limit-cycle branches by continuation and the nonlinear critical speed (their folds) of the example wagon.

The report's two-axle wagon (first-order model), on circular profiles and on S1002/UIC60 1:40:
``jr.nonlinear_critical_mode`` from the Hopf point at the model's linear critical speed, the branch of cycles with
its stability and folds, and the time it took (first call, with compilation, and a second call).

S1002/UIC60 has contact-point jumps (``delta_r`` jumps by 0.47 mm at 0.25 mm of shift); the continuation runs on
the C2 table of the profiles smoothed with a Gaussian of 0.1 mm (``jr.TabulatedGeometry.from_table(table,
smoothing=1e-4)``). The script also gives the fold speed for other widths (``--widths``) and checks
``jax.grad`` of the fold speed against central differences (relative step 1e-4) for the spring and damper rates.

Writes ``limit_cycles.png``, ``limit_cycles.csv`` (the branches) and ``limit_cycles.json`` (the summary) to
``--out``; those of the default run are kept in ``docs/results/`` and ``docs/figures/``.

Run: ``python experiments/limit_cycles.py --out out/`` (about 6 minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import csv
import json
import time
from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np

import jaxrail as jr

def s1002_wagon(width=1e-4):
    rail = jr.profiles.uic60()
    veh = jr.vehicle_with_profiles(jr.examples.two_axle(), jr.profiles.s1002(), rail)
    table = jr.contact_table(jr.profiles.s1002(), rail, y=jnp.linspace(-0.012, 0.012, 241))
    return jr.FirstOrderModel(veh, geometry=jr.TabulatedGeometry.from_table(table, smoothing=width),
                              flange_clearance=0.011)


S1002_KW = dict(max_points=100, ds=0.02)  #: the S1002 branch's first cycles are small (the jump at 0.25 mm)


#: name, model, speed interval [m/s], continuation options
def models():
    yield "circular", jr.FirstOrderModel(jr.examples.two_axle()), (20.0, 250.0), dict(max_points=60)
    yield "S1002/UIC60", s1002_wagon(), (60.0, 250.0), S1002_KW


def gradient_check(model, lo, hi, kw, names=("spring_rate", "damper_rate"), rel=1e-4):
    """``jax.grad`` of the fold speed against central differences: the relative error per field."""
    vg = eqx.filter_jit(jax.value_and_grad(lambda m: jr.nonlinear_critical_speed(m, lo, hi, **kw)))
    _, g = vg(model)
    value = eqx.filter_jit(lambda m: jr.nonlinear_critical_speed(m, lo, hi, **kw))
    out = {}
    for name in names:
        x = getattr(model.vehicle, name)
        h = rel * x
        f = lambda d: float(value(eqx.tree_at(lambda m: getattr(m.vehicle, name), model, x + d)))  # noqa: B023,E731
        fd = (f(h) - f(-h)) / 2
        exact = float(jnp.sum(getattr(g.vehicle, name) * h))  # the change of V_nl for the step h [m/s]
        out[name] = dict(step=float(jnp.max(h)), exact_change=exact, central_change=fd,
                         relative_error=abs(exact / fd - 1))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--widths", default="1.5e-4,2e-4", help="other smoothing widths [m] for S1002/UIC60")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary, rows, results = {}, [], []
    for name, model, (lo, hi), kw in models():
        t = time.perf_counter()
        res = jr.nonlinear_critical_mode(model, lo, hi, **kw)
        float(res.speed)
        first = time.perf_counter() - t
        t = time.perf_counter()
        float(jr.nonlinear_critical_mode(model, lo, hi, **kw).speed)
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
    s = summary["S1002/UIC60"]
    s["smoothing_m"] = 1e-4
    s["gradient_check"] = gradient_check(s1002_wagon(), 60.0, 250.0, S1002_KW)
    s["other_widths"] = {}
    for w in (float(x) for x in args.widths.split(",") if x):
        r = jr.nonlinear_critical_mode(s1002_wagon(w), 60.0, 250.0, **S1002_KW)
        s["other_widths"][f"{w:g}"] = dict(linear_speed=float(r.linear_speed), nonlinear_speed=float(r.speed),
                                           fold_amplitude_mm=1e3 * float(r.amplitude[0]),
                                           result=jr.result_name(int(r.result)))
    print("S1002/UIC60: grad of V_nl against central differences:",
          ", ".join(f"{k} {v['relative_error']:.1e}" for k, v in s["gradient_check"].items()),
          "; other smoothing widths:", ", ".join(f"{k} m: V_c {v['linear_speed']:.2f}, V_nl {v['nonlinear_speed']:.3f}"
                                                 f" m/s" for k, v in s["other_widths"].items()))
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
