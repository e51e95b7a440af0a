"""Bifurcation diagram of the bogie coach (``jr.examples.bogie_coach()``) on S1002/UIC60 1:40 profiles.

The coach with the linearized S1002/UIC60 contact data (``jr.vehicle_with_profiles``) and the nonlinear contact
geometry of the profiles (``jr.TabulatedGeometry.from_profiles``, y within +-12 mm; flange spring from the
vehicle's half clearance, 7 mm), Chartet's creep law at the vehicle's friction coefficient:

- the linear critical speed and hunting frequency of the model linearized (``jr.linear_critical_speed``);
- ``jr.bifurcation_diagram``: every grid speed from a large (0.9 x the flange clearance) and a small (0.5 mm)
  lateral offset of the whole coach, in one ensemble; the nonlinear critical speed is the lowest grid speed at
  which the large offset ends on a limit cycle above 0.5 mm (resolution: the grid step). A run that ends without
  a cycle but with the leading wheelset at rest off-centre (mean shift beyond 0.5 mm: steadily against a flange)
  is marked: that is not the centred stable motion.

Writes ``coach_bifurcation.csv`` (speed, amplitudes from both offsets, result codes),
``coach_bifurcation.json`` (the linear and nonlinear critical speeds, the frequency, the grid and the offsets) and
``coach_bifurcation.png`` to ``--out``, and prints the table. The CSV and JSON files of the default run are kept in
``docs/results/``, where ``tests/test_experiment_results.py`` checks the figures the README and ``docs/`` quote.

Run: ``python experiments/coach_bifurcation.py --out out`` (defaults: 35 speeds from 50 to 220 m/s, runs of
6 s; a few minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import time

import jax.numpy as jnp
import numpy as np

import jaxrail as jr


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--v-lo", type=float, default=50.0, help="lowest grid speed [m/s]")
    ap.add_argument("--v-hi", type=float, default=220.0, help="highest grid speed [m/s]")
    ap.add_argument("--n", type=int, default=35, help="grid speeds")
    ap.add_argument("--t1", type=float, default=6.0, help="run length [s]")
    ap.add_argument("--out", default="out")
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    wheel, rail = jr.profiles.s1002(), jr.profiles.uic60()
    veh = jr.vehicle_with_profiles(jr.examples.bogie_coach(), wheel, rail)
    geo = jr.TabulatedGeometry.from_profiles(wheel, rail, y=jnp.linspace(-0.012, 0.012, 241), gauge=1.435,
                                             rail_inclination=1 / 40, rolling_radius=float(veh.rolling_radius))
    model = jr.SuspendedModel(veh, jr.contact.Chartet(mu=float(veh.friction)), geometry=geo)

    t = time.perf_counter()
    vc = float(jr.linear_critical_speed(model, 10.0, 400.0, n_scan=64))
    lam = np.linalg.eigvals(np.asarray(jr.linearize(model, vc)))
    freq = abs(lam[np.argmax(lam.real)].imag) / (2 * np.pi)
    print(f"bogie coach, S1002/UIC60 1:40 (contact table), Chartet mu {float(veh.friction):g}: linear V_c "
          f"{vc:.2f} m/s ({3.6 * vc:.0f} km/h), hunting at {freq:.2f} Hz [{time.perf_counter() - t:.0f} s]")

    t = time.perf_counter()
    speeds = np.linspace(args.v_lo, args.v_hi, args.n)
    diag = jr.bifurcation_diagram(model, jnp.asarray(speeds), t1=args.t1)
    vnl = float(diag.critical_speed)
    res = float(diag.resolution)
    print(f"bifurcation diagram: {args.n} speeds {speeds[0]:.0f}..{speeds[-1]:.0f} m/s, runs of {args.t1:g} s from "
          f"{1e3 * float(diag.y0_large):.1f} mm and {1e3 * float(diag.y0_small):.1f} mm "
          f"[{time.perf_counter() - t:.0f} s]")
    if np.isfinite(vnl):
        print(f"nonlinear critical speed {vnl:.1f} m/s (grid {res:.1f} m/s), {vnl / vc:.2f} x the linear V_c")
    else:
        print(f"no limit cycle from the large offset up to {speeds[-1]:.0f} m/s")
    print("  speed [m/s]   amplitude [mm] / mean shift [mm], from the large and the small offset   results")
    names_l, names_s = jr.result_name(diag.result_large), jr.result_name(diag.result_small)
    rest_l, rest_s = diag.at_rest_off_centre(True), diag.at_rest_off_centre(False)
    rows = []
    for k, v in enumerate(speeds):
        al, asm = 1e3 * float(diag.amplitude_large[k]), 1e3 * float(diag.amplitude_small[k])
        ol, osm = 1e3 * float(diag.offset_large[k]), 1e3 * float(diag.offset_small[k])
        tag = lambda rest: " (at rest off-centre)" if rest else ""  # noqa: E731
        print(f"  {v:11.1f}   {al:6.3f} / {ol:+6.2f}{tag(rest_l[k]):22s}   {asm:6.3f} / {osm:+6.2f}"
              f"{tag(rest_s[k]):22s}   {names_l[k]} / {names_s[k]}")
        rows.append(dict(speed=v, amplitude_large_mm=al, offset_large_mm=ol, at_rest_large=bool(rest_l[k]),
                         amplitude_small_mm=asm, offset_small_mm=osm, at_rest_small=bool(rest_s[k]),
                         result_large=names_l[k], result_small=names_s[k]))
    with open(os.path.join(args.out, "coach_bifurcation.csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    summary = dict(linear_vc=vc, frequency_hz=freq, nonlinear_vc=vnl, resolution=res, v_lo=args.v_lo,
                   v_hi=args.v_hi, n=args.n, t1=args.t1, y0_large_mm=1e3 * float(diag.y0_large),
                   y0_small_mm=1e3 * float(diag.y0_small))
    with open(os.path.join(args.out, "coach_bifurcation.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    fig = jr.plot.bifurcation(diag, model_linear_speed=vc,
                              title="bogie coach, S1002/UIC60 1:40: limit cycles of the leading wheelset")
    fig.savefig(os.path.join(args.out, "coach_bifurcation.png"), dpi=120)
    return dict(linear_vc=vc, frequency=freq, nonlinear_vc=vnl, resolution=res)


if __name__ == "__main__":
    main()
