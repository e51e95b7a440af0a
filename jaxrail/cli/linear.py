"""The commands of the linear theory on a rigidly guided vehicle: ``jaxrail critical-speed`` (the report's
critical speed (54,23b) and dimensionless groups), ``jaxrail sweep`` (the critical speed over a grid of parameters)
and ``jaxrail design`` (tune parameters to a target critical speed). Standard library only at module level."""

from __future__ import annotations

import json
import math
import sys

from .common import parse_axis, print_outputs, vehicle_args, vehicle_from_args

__all__ = ["add_parsers"]


def _critical_speed_report(veh) -> dict:
    import numpy as np

    from ..core.results import result_name
    from .programs import critical_speed_report

    out = critical_speed_report(veh)
    C, A, Gamma, m_psi, m_phi, m_vphi, k_phi, W, ell = (float(x) for x in out[:9])
    kappa = np.asarray(out[9])
    Vc, omega, wavelength = float(out[10]), float(out[11]), float(out[12])
    result = int(out[13])
    return {
        "groups": {
            "C": C,
            "A": A,
            "Gamma": Gamma,
            "m_psi": m_psi,
            "m_phi": m_phi,
            "m_vphi": m_vphi,
            "k_phi": k_phi,
            "W_m_per_s": W,
            "ell_m": ell,
            "kappa": [float(k) for k in kappa],
        },
        "critical_speed": {
            "dimensionless": Vc,
            "m_per_s": Vc * W,
            "km_per_h": Vc * W * 3.6,
        },
        "hunting": {
            "omega_dimensionless": omega,
            "frequency_Hz": omega * W / (2 * math.pi * ell) if math.isfinite(omega) else None,
            "wavelength_m": wavelength * ell if math.isfinite(omega) else None,
            "wavelength_over_klingel": wavelength / (2 * math.pi) if math.isfinite(omega) else None,
        },
        "result": result_name(result, context="critical_speed"),
    }


def _print_report(rep: dict, title: str) -> None:
    g = rep["groups"]
    print(f"jaxrail linear critical speed — {title}")
    print("dimensionless groups (report 53-54):")
    for key in ("C", "A", "Gamma", "m_psi", "m_phi", "m_vphi", "k_phi"):
        print(f"  {key:8s} = {g[key]:.6g}")
    print(f"  W        = {g['W_m_per_s']:.6g} m/s   (reference speed, 53,1)")
    print(f"  ell      = {g['ell_m']:.6g} m     (reference length, 54,25)")
    c = rep["critical_speed"]
    print("critical speed:")
    print(f"  V_c      = {c['dimensionless']:.10g} (dimensionless)")
    print(f"           = {c['m_per_s']:.6g} m/s = {c['km_per_h']:.6g} km/h")
    h = rep["hunting"]
    if h["frequency_Hz"] is not None:
        print("hunting mode at V_c:")
        print(f"  frequency  = {h['frequency_Hz']:.6g} Hz")
        print(f"  wavelength = {h['wavelength_m']:.6g} m ({h['wavelength_over_klingel']:.4g} x Klingel 2 pi ell)")
    print(f"result: {rep['result']}")


def _cmd_critical_speed(args) -> int:
    import numpy as np

    veh, title = vehicle_from_args(args, "critical-speed")
    rep = _critical_speed_report(veh)
    if args.json:
        json.dump(rep, sys.stdout, indent=2, allow_nan=True)
        print()
    else:
        _print_report(rep, title)
    if args.plot:
        from ..plot import root_locus

        Vc = rep["critical_speed"]["m_per_s"]
        top = 1.5 * Vc if math.isfinite(Vc) and Vc > 0 else 150.0
        root_locus(veh, np.linspace(top / 300, top, 300)).savefig(args.plot, dpi=120)
        print(f"root locus written to {args.plot}", file=sys.stderr)
    return 0


_LATERAL_FIELDS = ("C", "A", "Gamma", "m_psi", "m_phi", "m_vphi", "k_phi")


def _study_target(veh, names, dimensionless_flag):
    """(parameters, speed function, unit) for a sweep/design on the vehicle or on its dimensionless groups."""
    from ..analysis.critical_speed import critical_speed, critical_speed_physical
    from ..models.dimensionless import dimensionless

    lateral = [n for n in names if n in _LATERAL_FIELDS]
    if dimensionless_flag or lateral:
        if len(lateral) != len(names):
            raise SystemExit(f"jaxrail: {sorted(set(names) - set(lateral))} are physical names but "
                             f"{lateral} are dimensionless groups; study one kind at a time.")
        return dimensionless(veh).lateral, critical_speed, "(dimensionless)"
    return veh, critical_speed_physical, "m/s"


def _cmd_sweep(args) -> int:
    import numpy as np

    from ..studies.sweep import sweep

    veh, title = vehicle_from_args(args, "sweep")
    if not args.axis:
        raise SystemExit("jaxrail sweep: give at least one --axis NAME=START:STOP:NUM.")
    axes = dict(parse_axis(a) for a in args.axis)
    p, fn, unit = _study_target(veh, list(axes), args.dimensionless)
    try:
        res = sweep(fn, p, axes, chunk=args.chunk, progress=None if not args.json else False)
    except ValueError as err:
        raise SystemExit(f"jaxrail sweep: {err}")
    V = np.asarray(res.values, dtype=float)
    good = res.ok & np.isfinite(V)
    summary = {
        "vehicle": title,
        "axes": {k: [float(v[0]), float(v[-1]), len(v)] for k, v in res.axes.items()},
        "points": int(V.size),
        "failed": res.n_failed,
        "stable_at_every_speed": int(np.sum(res.ok & np.isposinf(V))),
        "unstable_at_vanishing_speed": int(np.sum(res.ok & (V == 0))),
        "critical_speed_min": float(V[good].min()) if good.any() else None,
        "critical_speed_max": float(V[good].max()) if good.any() else None,
        "unit": unit,
        "wall_seconds": res.meta["wall_seconds"],
    }
    if args.out:
        res.save(args.out)
        summary["saved"] = args.out
    if args.plot:
        from ..plot import critical_speed_curve, stability_map

        if len(axes) == 2:
            fig = stability_map(res, speed=args.speed)
        elif len(axes) == 1:
            fig = critical_speed_curve(res)
            fig.axes[0].set_ylabel(f"critical speed {unit}")
        else:
            raise SystemExit("jaxrail sweep: --plot draws one or two axes.")
        fig.savefig(args.plot, dpi=120)
        summary["plot"] = args.plot
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        print()
        return 0
    print(f"jaxrail sweep — {title}: linear critical speed {unit} over "
          + " x ".join(f"{k}[{v[2]}] {v[0]:g}..{v[1]:g}" for k, v in summary["axes"].items()))
    print(f"  {summary['points']:,} points in {summary['wall_seconds']:.2f} s; failed: {summary['failed']}; "
          f"stable at every speed: {summary['stable_at_every_speed']}; "
          f"unstable at vanishing speed: {summary['unstable_at_vanishing_speed']}")
    if good.any():
        print(f"  critical speed from {summary['critical_speed_min']:.6g} to {summary['critical_speed_max']:.6g} {unit}")
    if len(axes) == 1 and V.size <= 60:
        (name, x), = res.axes.items()
        for xi, vi, st in zip(x, V, res.status):
            print(f"  {name} = {xi:<12.6g} V_c = {vi:.6g}" + ("" if st == 0 else "  (failed)"))
    print_outputs(summary)
    return 0


def _cmd_design(args) -> int:
    import numpy as np
    import optax

    from ..studies.params import get_param
    from ..studies.design import UnreachableTargetError, tune
    from ..studies.search import maximize_critical_speed

    veh, title = vehicle_from_args(args, "design")
    if not args.free:
        raise SystemExit("jaxrail design: give the quantities to change, e.g. --free rho0_wheel gamma0.")
    if (args.target is None) == (not args.maximize):
        raise SystemExit("jaxrail design: give either --target SPEED or --maximize.")
    p, fn, unit = _study_target(veh, args.free, args.dimensionless)
    bounds = {}
    for spec in args.bounds or []:
        name, vals = parse_axis(spec.replace(":", ",") if ":" in spec else spec)
        if len(vals) != 2:
            raise SystemExit(f"jaxrail design: bounds {spec!r} must read NAME=LO:HI.")
        bounds[name] = (float(vals[0]), float(vals[1]))
    opt = optax.adam(args.lr)
    V0 = float(fn(p))
    try:
        if args.maximize:
            p_new, hist = maximize_critical_speed(p, args.free, bounds=bounds or None, optimizer=opt,
                                                  steps=args.steps, starts=args.starts, speed_fn=fn)
        else:
            p_new, hist = tune(p, args.target, args.free, optimizer=opt, steps=args.steps, bounds=bounds or None,
                               speed_fn=fn)
    except UnreachableTargetError as err:
        print(f"jaxrail design: {err}", file=sys.stderr)
        return 2
    except ValueError as err:
        raise SystemExit(f"jaxrail design: {err}")
    V1 = float(fn(p_new))
    rep = {
        "vehicle": title,
        "unit": unit,
        "start": {"critical_speed": V0, **{n: np.asarray(get_param(p, n)).tolist() for n in args.free}},
        "result": {"critical_speed": V1, **{n: np.asarray(get_param(p_new, n)).tolist() for n in args.free}},
        "target": args.target,
        "steps": hist.steps,
        "message": hist.message,
    }
    if args.out:
        if p_new.__class__.__name__ != "Vehicle":
            raise SystemExit("jaxrail design: --out writes a vehicle TOML; drop --dimensionless.")
        from ..vehicle.io import save_vehicle

        save_vehicle(p_new, args.out, comment=f"tuned by jaxrail design from {title}: {hist.message}")
        rep["saved"] = args.out
    if args.plot:
        from ..plot import tune_history

        if args.maximize:
            hist.target = V1
        tune_history(hist).savefig(args.plot, dpi=120)
        rep["plot"] = args.plot
    if args.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
        return 0
    print(f"jaxrail design — {title}")
    print(f"  {'quantity':20s} {'start':>14s} {'result':>14s}")
    for n in args.free:
        a, b = rep["start"][n], rep["result"][n]
        a = a if isinstance(a, float) else a[0]
        b = b if isinstance(b, float) else b[0]
        print(f"  {n:20s} {a:14.6g} {b:14.6g}")
    print(f"  {'critical speed ' + unit:20s} {V0:14.8g} {V1:14.8g}")
    print(f"  {hist.message}")
    print_outputs(rep)
    return 0


def add_parsers(sub) -> None:
    """Add ``critical-speed``, ``sweep`` and ``design`` to the subparsers ``sub`` of :func:`jaxrail.cli.build_parser`."""
    cs = sub.add_parser("critical-speed", help="linear hunting critical speed of a vehicle (54,23b)")
    vehicle_args(cs)
    cs.add_argument("--plot", metavar="FILE.png", help="write the root locus (eigenvalues against speed)")
    cs.set_defaults(func=_cmd_critical_speed)

    sw = sub.add_parser("sweep", help="critical speed over a grid of parameters (stability map)")
    vehicle_args(sw)
    sw.add_argument("--axis", action="append", metavar="NAME=START:STOP:NUM[:log]",
                    help="a swept quantity: a Vehicle field, semi_wheelbase/wheelbase/effective_conicity, or with "
                         "--dimensionless a group C, A, Gamma, m_psi, m_phi, m_vphi, k_phi (repeat for a grid)")
    sw.add_argument("--dimensionless", action="store_true", help="sweep the dimensionless groups of the vehicle")
    sw.add_argument("--chunk", type=int, default=65536, help="points per compiled batch (memory)")
    sw.add_argument("--speed", type=float, help="operating speed: outline the region stable at it on the map")
    sw.add_argument("--out", metavar="FILE.npz|DIR", help="save the labelled result")
    sw.add_argument("--plot", metavar="FILE.png", help="write the stability map (2 axes) or curve (1 axis)")
    sw.set_defaults(func=_cmd_sweep)

    de = sub.add_parser("design", help="tune parameters to a target critical speed (gradient, optax)")
    vehicle_args(de)
    de.add_argument("--target", type=float, help="target critical speed (m/s; dimensionless with --dimensionless)")
    de.add_argument("--maximize", action="store_true", help="maximise the critical speed within the bounds")
    de.add_argument("--free", nargs="+", metavar="NAME", help="quantities to change")
    de.add_argument("--bounds", action="append", metavar="NAME=LO:HI", help="box of a free quantity")
    de.add_argument("--steps", type=int, default=300)
    de.add_argument("--lr", type=float, default=1e-2, help="adam learning rate")
    de.add_argument("--starts", type=int, default=4, help="starts for --maximize")
    de.add_argument("--dimensionless", action="store_true", help="design the dimensionless groups")
    de.add_argument("--out", metavar="VEHICLE.toml", help="write the tuned vehicle")
    de.add_argument("--plot", metavar="FILE.png", help="write the design history")
    de.set_defaults(func=_cmd_design)
