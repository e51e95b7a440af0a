"""The bogie coach's nonlinear critical speed on S1002/UIC60 1:40 by continuation (``jr.examples.bogie_coach()``).

The coach of ``experiments/coach_bifurcation.py`` (Chartet's creep law, the profiles' contact table within
+-12 mm) on the table made C2 by a Gaussian smoothing (``jr.TabulatedGeometry.from_profiles(..., smoothing=w)``):

- a simulation at 120 m/s from a 6.3 mm offset settles on hunting; its end state and period (from the leading
  wheelset's zero crossings over the last 3 s) start the continuation;
- ``jr.nonlinear_critical_mode(model, 50, 120, cycle=(state, period))`` follows that stable cycle down in speed to
  its fold, the nonlinear critical speed, for the widths ``--widths`` (the smoothing's error);
- ``jr.limit_cycles`` from the first Hopf point, for comparison: that branch carries the cycles of one bogie;
- the off-centre rest of ``experiments/coach_bifurcation.py``: on the C1 table (as there) a run at 190 m/s from the
  same offset comes to rest off-centre; ``jr.equilibrium_branch`` follows that steady state from 250 to 50 m/s
  (its shifts, stability and slowest mode) and the centred one for comparison.

Writes ``coach_limit_cycles.json`` (the fold per width, the times of a first and a second call), ``.csv`` (the
branches) and ``.png`` to ``--out``; those of the default run are kept in ``docs/results/`` and ``docs/figures/``.

Run: ``python experiments/coach_limit_cycles.py --out out/`` (about 6 minutes on 2 cores).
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

SPEED = 120.0  #: [m/s] the simulated hunting cycle's speed
OFFSET = 0.0063  #: [m] its initial lateral offset (0.9 x the flange clearance)


def coach(width):
    wheel, rail = jr.profiles.s1002(), jr.profiles.uic60()
    veh = jr.vehicle_with_profiles(jr.examples.bogie_coach(), wheel, rail)
    geo = jr.TabulatedGeometry.from_profiles(wheel, rail, y=jnp.linspace(-0.012, 0.012, 241), gauge=1.435,
                                             rail_inclination=1 / 40, rolling_radius=float(veh.rolling_radius),
                                             smoothing=width)
    return jr.SuspendedModel(veh, jr.contact.Chartet(mu=float(veh.friction)), geometry=geo)


def period_of(sol, last=3.0):
    """The mean period [s] of the leading wheelset's upward zero crossings (about its mean) over the last seconds."""
    ts, y = np.asarray(sol.ts), np.asarray(sol.y)[:, 0]
    keep = ts > ts[-1] - last
    t, yy = ts[keep], y[keep] - np.mean(y[keep])
    up = np.where((yy[:-1] <= 0) & (yy[1:] > 0))[0]
    crossings = t[up] - yy[up] * (t[up + 1] - t[up]) / (yy[up + 1] - yy[up])
    return float(np.mean(np.diff(crossings)))


def rows(name, br):
    n = int(br.n_points)
    for i in range(n):
        yield [name, f"{float(br.speed[i]):.4f}", f"{float(br.period[i]):.5f}",
               *(f"{1e3 * float(a):.4f}" for a in br.amplitude[i]), int(br.stable[i]), int(br.fold[i])]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out")
    ap.add_argument("--widths", default="1e-4,1.5e-4", help="smoothing widths [m]; the first is the reference")
    ap.add_argument("--max-points", type=int, default=60)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summary, table, branches = {}, [], {}
    for k, width in enumerate(float(w) for w in args.widths.split(",")):
        model = coach(width)
        sol = jr.simulate(model, speed=SPEED, t1=8.0, y0_lateral=OFFSET, n_save=4001)
        T = period_of(sol)
        cycle = (sol.final_state, T)
        kw = dict(cycle=cycle, max_points=args.max_points, ds=0.1)
        t = time.perf_counter()
        res = jr.nonlinear_critical_mode(model, 50.0, SPEED, **kw)
        float(res.speed)
        first = time.perf_counter() - t
        t = time.perf_counter()
        float(jr.nonlinear_critical_mode(model, 50.0, SPEED, **kw).speed)
        second = time.perf_counter() - t
        br = res.branch
        summary[f"{width:g}"] = dict(
            simulation=sol.message(), period_s=T, nonlinear_speed=float(res.speed),
            fold_amplitude_mm=[1e3 * float(a) for a in res.amplitude], result=jr.result_name(int(res.result)),
            branch_points=int(br.n_points),
            first_call_s=round(first, 1), second_call_s=round(second, 1))
        print(f"smoothing {1e3 * width:g} mm: at {SPEED:g} m/s {sol.message()} (period {T:.4f} s); followed down: "
              f"V_nl {float(res.speed):.2f} m/s ({jr.result_name(int(res.result))}), fold amplitudes "
              f"{np.round(1e3 * np.asarray(res.amplitude), 2)} mm; "
              f"{first:.1f} s first call, {second:.1f} s second", flush=True)
        table += rows(f"cycle {width:g}", br)
        if k == 0:
            branches["from a cycle at 120 m/s"] = res
            hopf = jr.limit_cycles(model, 10.0, 400.0, max_points=120, ds=0.02)
            n = int(hopf.n_points)
            amp = 1e3 * np.asarray(hopf.amplitude)[:n]
            unstable = ~np.asarray(hopf.stable)[:n]
            summary["hopf_branch"] = dict(
                hopf_speed=float(hopf.hopf_speed), points=n, result=jr.result_name(int(hopf.result)),
                max_amplitude_mm=np.max(amp, axis=0).tolist(),
                first_fold_speed=float(np.asarray(hopf.speed)[np.argmax(np.asarray(hopf.fold)[:n])]),
                unstable_after_first_fold=bool(np.all(unstable[np.argmax(np.asarray(hopf.fold)[:n]) + 1:])))
            print(f"from the Hopf point at {float(hopf.hopf_speed):.2f} m/s: {n} cycles, amplitudes up to "
                  f"{np.round(np.max(amp, axis=0), 3)} mm (front bogie, rear bogie), "
                  f"{jr.result_name(int(hopf.result))}", flush=True)
            table += rows("hopf", hopf)
            branches["from the Hopf point"] = hopf
    rest_model = coach(None)
    sol = jr.simulate(rest_model, speed=190.0, t1=8.0, y0_lateral=OFFSET, n_save=2001)
    rest = jr.equilibrium_branch(rest_model, 250.0, 50.0, 41, state=sol.final_state)
    centred = jr.equilibrium_branch(rest_model, 250.0, 50.0, 41)
    ok = np.asarray(rest.converged)
    summary["off_centre_rest"] = dict(
        simulation_190=sol.message(), shift_mm=(1e3 * np.asarray(rest.shift)[0]).tolist(),
        speeds_converged=int(np.sum(ok)), speeds_stable=int(np.sum(np.asarray(rest.stable))),
        speed_range=[float(np.min(np.asarray(rest.speed)[ok])), float(np.max(np.asarray(rest.speed)[ok]))],
        slowest_rate=float(np.max(np.asarray(rest.max_real)[ok])),
        slowest_frequency_hz=float(np.asarray(rest.frequency)[ok][np.argmax(np.asarray(rest.max_real)[ok])]),
        hopf=int(np.sum(np.asarray(rest.hopf))), real_crossings=int(np.sum(np.asarray(rest.real_crossing))),
        centred_hopf_speeds=np.asarray(centred.speed)[np.asarray(centred.hopf)].tolist(),
        centred_real_crossings=int(np.sum(np.asarray(centred.real_crossing))))
    r = summary["off_centre_rest"]
    print(f"C1 table, 190 m/s from {1e3 * OFFSET:g} mm: {sol.message()}; its steady state, wheelset shifts "
          f"{np.round(r['shift_mm'], 2)} mm, solved at {r['speeds_converged']} of 41 speeds from 250 to 50 m/s, "
          f"stable at {r['speeds_stable']}, slowest mode {r['slowest_rate']:.3f} 1/s at "
          f"{r['slowest_frequency_hz']:.2f} Hz; {r['hopf']} Hopf point(s), {r['real_crossings']} real crossing(s). "
          f"Centred state: Hopf between grid speeds at {r['centred_hopf_speeds']} m/s, "
          f"{r['centred_real_crossings']} real crossing(s)", flush=True)
    (out / "coach_limit_cycles.json").write_text(json.dumps(summary, indent=2) + "\n")
    with open(out / "coach_limit_cycles.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["branch", "speed_m_s", "period_s", *(f"amplitude_{i + 1}_mm" for i in range(4)), "stable",
                    "fold"])
        w.writerows(table)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(13, 4.2))
    res = branches["from a cycle at 120 m/s"]
    jr.plot.limit_cycles(res.branch, critical=res, ax=axes[0],
                         title="bogie coach, S1002/UIC60: hunting cycle followed down from 120 m/s")
    jr.plot.limit_cycles(branches["from the Hopf point"], ax=axes[1], wheelset=2,
                         title="bogie coach: branch of the first Hopf point (rear bogie)")
    fig.tight_layout()
    fig.savefig(out / "coach_limit_cycles.png", dpi=110)
    print(f"wrote {out / 'coach_limit_cycles.png'}, coach_limit_cycles.csv, coach_limit_cycles.json")


if __name__ == "__main__":
    main()
