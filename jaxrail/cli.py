"""Command line: ``jaxrail critical-speed``, ``sweep``, ``design``, ``conicity``, and the nonlinear ``simulate`` and
``bifurcation`` (:mod:`jaxrail.cli_nonlinear`), and ``suspension-map`` and ``suspension-design`` for suspended
vehicles (:mod:`jaxrail.cli_suspension`), on TOML vehicles or examples.

    jaxrail critical-speed --example two_axle [--plot root_locus.png] [--json]
    jaxrail sweep --example two_axle --axis rho0_wheel=0.35:1.0:60 --axis gamma0=0.02:0.08:40 --plot map.png
    jaxrail sweep --example two_axle --dimensionless --axis C=0.05:2:200 --axis A=0:1:200 --out map.npz
    jaxrail design --example two_axle --target 60 --free rho0_wheel gamma0 semi_wheelbase --out tuned.toml
    jaxrail conicity s1002 MBench_UIC60_v3.prr --gauge 1435 --flange-back 1360 --inclination 1:40 [--json]
    jaxrail simulate --example two_axle --speed 80 [--profiles S1002 UIC60] [--plot run.png] [--out run.npz] [--json]
    jaxrail bifurcation --example two_axle --speeds 60:100:21 [--plot bifurcation.png] [--out bifurcation.npz]

Vehicle files are TOML with the :class:`jaxrail.Vehicle` field names as keys, in SI units, and may name wheel and
rail profiles (:mod:`jaxrail.vehicle.io`, the README's key table); per-axle fields take a list or one number for
all axles.
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import sys

# Only the standard library at import time: `jaxrail --help` and `--version` answer without importing JAX; each
# command imports what it needs.


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("jaxrail")
    except Exception:  # not installed (e.g. run from a source tree)
        from .core.version import __version__

        return __version__


def _sibling(name: str):
    """The command-line module ``jaxrail.<name>`` beside this one (standard library only at import time).

    The ``jaxrail`` entry point loads this module without the package (whose ``__init__`` imports JAX); the sibling
    is then loaded the same way, from its file, so that ``--help`` still imports no JAX.
    """
    import importlib
    import importlib.util
    import os

    full = f"{__package__}.{name}"
    if full in sys.modules or __package__ in sys.modules:
        return importlib.import_module(full)
    spec = importlib.util.spec_from_file_location(full, os.path.join(os.path.dirname(__file__), f"{name}.py"))
    module = importlib.util.module_from_spec(spec)
    sys.modules[full] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[full]
        raise
    return module


def _load_vehicle(path: str):
    """The vehicle of a TOML file (profiles named in it applied), or exit with the loader's message."""
    from .profiles.vehicle_files import load_vehicle

    try:
        return load_vehicle(path)
    except ValueError as err:
        raise SystemExit(f"jaxrail: {err}")


@functools.cache
def _report_program():
    """One program for the whole critical-speed report, kept on disk so that a repeated command skips tracing."""
    from .analysis.critical_speed import critical_mode
    from .core.cache import stored_jit
    from .models.dimensionless import dimensionless

    def _report(veh):
        grp = dimensionless(veh)
        lat, mode = grp.lateral, critical_mode(grp.lateral)
        return (lat.C, lat.A, lat.Gamma, lat.m_psi, lat.m_phi, lat.m_vphi, lat.k_phi, grp.W, grp.ell, grp.kappa,
                mode.speed, mode.frequency, mode.wavelength, mode.result)

    return stored_jit(_report)


def _critical_speed_report(veh) -> dict:
    import numpy as np

    from .core.results import result_name

    out = _report_program()(veh)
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


def _vehicle_from_args(args, cmd):
    from .examples import EXAMPLES

    if (args.example is None) == (args.vehicle is None):
        raise SystemExit(f"jaxrail {cmd}: give either VEHICLE.toml or --example NAME.")
    if args.example is not None:
        name = args.example.replace("-", "_")  # two-axle or two_axle
        if name not in EXAMPLES:
            raise SystemExit(
                f"jaxrail: unknown example {args.example!r}; available: {', '.join(sorted(EXAMPLES))}."
            )
        return EXAMPLES[name](), f"example {name}"
    return _load_vehicle(args.vehicle), args.vehicle


def _cmd_critical_speed(args) -> int:
    import numpy as np

    veh, title = _vehicle_from_args(args, "critical-speed")
    rep = _critical_speed_report(veh)
    if args.json:
        json.dump(rep, sys.stdout, indent=2, allow_nan=True)
        print()
    else:
        _print_report(rep, title)
    if args.plot:
        from .plot import root_locus

        Vc = rep["critical_speed"]["m_per_s"]
        top = 1.5 * Vc if math.isfinite(Vc) and Vc > 0 else 150.0
        root_locus(veh, np.linspace(top / 300, top, 300)).savefig(args.plot, dpi=120)
        print(f"root locus written to {args.plot}", file=sys.stderr)
    return 0


_LATERAL_FIELDS = ("C", "A", "Gamma", "m_psi", "m_phi", "m_vphi", "k_phi")


def _parse_axis(spec: str):
    """``NAME=START:STOP:NUM[:log]`` or ``NAME=v1,v2,...``."""
    import numpy as np

    if "=" not in spec:
        raise SystemExit(f"jaxrail: axis {spec!r} must read NAME=START:STOP:NUM[:log] or NAME=v1,v2,...")
    name, rng = spec.split("=", 1)
    try:
        if ":" in rng:
            parts = rng.split(":")
            log = len(parts) == 4 and parts[3] == "log"
            if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
                raise ValueError
            start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
            if num < 1 or (log and (start <= 0 or stop <= 0)):
                raise ValueError
            values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
        else:
            values = np.array([float(v) for v in rng.split(",")])
    except ValueError:
        raise SystemExit(f"jaxrail: cannot read axis {spec!r}: use NAME=START:STOP:NUM (NUM >= 1), "
                         "NAME=START:STOP:NUM:log (positive ends) or NAME=v1,v2,...")
    return name.strip(), values


def _study_target(veh, names, dimensionless_flag):
    """(parameters, speed function, unit) for a sweep/design on the vehicle or on its dimensionless groups."""
    from .analysis.critical_speed import critical_speed_physical
    from .models.dimensionless import dimensionless
    from .analysis.critical_speed import critical_speed

    lateral = [n for n in names if n in _LATERAL_FIELDS]
    if dimensionless_flag or lateral:
        if len(lateral) != len(names):
            raise SystemExit(f"jaxrail: {sorted(set(names) - set(lateral))} are physical names but "
                             f"{lateral} are dimensionless groups; study one kind at a time.")
        return dimensionless(veh).lateral, critical_speed, "(dimensionless)"
    return veh, critical_speed_physical, "m/s"


def _cmd_sweep(args) -> int:
    import numpy as np

    from .studies.sweep import sweep

    veh, title = _vehicle_from_args(args, "sweep")
    if not args.axis:
        raise SystemExit("jaxrail sweep: give at least one --axis NAME=START:STOP:NUM.")
    axes = dict(_parse_axis(a) for a in args.axis)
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
        from .plot import critical_speed_curve, stability_map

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
    for key in ("saved", "plot"):
        if key in summary:
            print(f"  {key}: {summary[key]}")
    return 0


def _cmd_design(args) -> int:
    import numpy as np
    import optax

    from .studies.params import get_param
    from .studies.design import UnreachableTargetError, tune
    from .studies.search import maximize_critical_speed

    veh, title = _vehicle_from_args(args, "design")
    if not args.free:
        raise SystemExit("jaxrail design: give the quantities to change, e.g. --free rho0_wheel gamma0.")
    if (args.target is None) == (not args.maximize):
        raise SystemExit("jaxrail design: give either --target SPEED or --maximize.")
    p, fn, unit = _study_target(veh, args.free, args.dimensionless)
    bounds = {}
    for spec in args.bounds or []:
        name, vals = _parse_axis(spec.replace(":", ",") if ":" in spec else spec)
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
        from .vehicle.io import save_vehicle

        save_vehicle(p_new, args.out, comment=f"tuned by jaxrail design from {title}: {hist.message}")
        rep["saved"] = args.out
    if args.plot:
        from .plot import tune_history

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
    for key in ("saved", "plot"):
        if key in rep:
            print(f"  {key}: {rep[key]}")
    return 0


def _parse_inclination(text: str) -> float:
    """``1:40``, ``1/40``, ``0.025`` or ``0`` -> the cant as a slope (the nonlinear commands' parser)."""
    try:
        return _sibling("cli_nonlinear")._inclination(text)
    except argparse.ArgumentTypeError as err:
        raise SystemExit(f"jaxrail: --inclination {err}.")


def _load_profile(spec: str, kind: str):
    """A profile file, a file of the bundled profiles (jaxrail/data/profiles) or ``s1002`` (analytic wheel)."""
    from pathlib import Path

    from . import profiles

    if kind == "wheel" and spec.lower().replace("_", "").replace("-", "") == "s1002":
        return profiles.s1002()
    path = Path(spec)
    bundled = Path(profiles.__file__).resolve().parent.parent / "data" / "profiles" / spec
    if not path.exists() and bundled.exists():
        path = bundled
    try:
        return profiles.read(path if path.exists() else spec, kind=kind)
    except (ValueError, OSError) as err:
        raise SystemExit(f"jaxrail: {kind} profile {spec!r}: {err} (give a profile file, a bundled profile "
                         f"name{' or s1002' if kind == 'wheel' else ''}).")


def _cmd_conicity(args) -> int:
    from .geometry.report import conicity_report

    wheel = _load_profile(args.wheel, "wheel")
    rail = _load_profile(args.rail, "rail")
    r, dr = 1e-3 * args.radius, 1e-3 * args.radius_difference
    rep = conicity_report(wheel, rail, gauge=1e-3 * args.gauge, flange_back_spacing=1e-3 * args.flange_back,
                          rail_inclination=_parse_inclination(args.inclination),
                          rolling_radius=(r + 0.5 * dr, r - 0.5 * dr), method=args.method,
                          interpolation=args.interpolation)
    if args.json:
        json.dump(rep.to_dict(), sys.stdout, indent=2, allow_nan=True)
        print()
    else:
        print(rep)
    if args.plot:
        rep.plot(args.plot)
        print(f"Δr, contact points and conicity written to {args.plot}", file=sys.stderr)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="jaxrail", description="Railway vehicle-track interaction (de Pater).")
    parser.add_argument("--version", action="version", version=f"jaxrail {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)

    def vehicle_args(p):
        p.add_argument("vehicle", nargs="?", help="vehicle TOML file (SI units, Vehicle field names)")
        p.add_argument("--example", help="built-in example vehicle (two_axle, also written two-axle)")
        p.add_argument("--json", action="store_true", help="print machine-readable JSON")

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

    co = sub.add_parser("conicity", help="equivalent conicity of a wheel/rail pair (EN 15302 report)")
    co.add_argument("wheel", help="wheel profile file (or a bundled profile name, or s1002 for the analytic S1002)")
    co.add_argument("rail", help="rail profile file (or a bundled profile name, e.g. MBench_UIC60_v3.prr)")
    co.add_argument("--gauge", type=float, default=1435.0, help="track gauge [mm] (default 1435)")
    co.add_argument("--flange-back", type=float, default=1360.0, help="flange-back spacing [mm] (default 1360)")
    co.add_argument("--inclination", default="1:40", help="rail inclination, e.g. 1:40, 1:20 or 0 (default 1:40)")
    co.add_argument("--radius", type=float, default=460.0, help="nominal wheel radius [mm] (default 460)")
    co.add_argument("--radius-difference", type=float, default=0.0,
                    help="left minus right wheel radius [mm] (default 0; 1 for EN 15302's 920/918 mm diameters)")
    co.add_argument("--method", default="integral", choices=("integral", "harmonic", "regression"),
                    help="integral (the EN 15302 definition, default), harmonic or regression")
    co.add_argument("--interpolation", default="linear", choices=("linear", "monotone"),
                    help="interpolation of the Δr table (default linear)")
    co.add_argument("--json", action="store_true", help="print machine-readable JSON (SI units)")
    co.add_argument("--plot", metavar="FILE.png", help="write Δr(y), the contact points and λe(ŷ)")
    co.set_defaults(func=_cmd_conicity)
    _sibling("cli_nonlinear").add_parsers(sub, vehicle_args, _vehicle_from_args)  # simulate, bifurcation
    _sibling("cli_suspension").add_parsers(sub, vehicle_args, _parse_axis)  # suspension-map, suspension-design
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
