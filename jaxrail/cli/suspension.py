"""The suspension commands: ``jaxrail suspension-map`` (the linear critical speed of a suspended vehicle over two
suspension parameters) and ``jaxrail suspension-design`` (tune to a target critical speed, or solve for one
parameter), on :class:`jaxrail.SuspendedModel` or :class:`jaxrail.BogieModel`.

    jaxrail suspension-map --example bogie_coach [--axis primary_longitudinal_stiffness=2e6:6e7:64:log]
                           [--axis yaw_damper_rate=2e4:1e6:64:log] [--speed 150] [--plot map.png] [--out map.npz]
    jaxrail suspension-design --example bogie_coach --target 200 --free primary_longitudinal_stiffness
                           yaw_damper_rate --weight primary_longitudinal_stiffness=100 [--out tuned.toml]
    jaxrail suspension-design --example bogie_coach --target 150 --solve primary_longitudinal_stiffness=5e6:3e7

The vehicle is a built-in example (``bogie_coach``, ``two_axle_elastic``; ``bogie-coach`` is accepted too) or a
vehicle file with a ``[suspended_vehicle]`` or ``[bogie_vehicle]`` section; names are the vehicle's fields (the
tables of :mod:`jaxrail.vehicle.fields`).
The model is ``--model suspended`` or ``--model bogie`` (:mod:`jaxrail.cli.registry`), by default the one that fits
the vehicle. The critical speed is :func:`jaxrail.linear_critical_speed` on ``--speed-range`` (default 10:300 m/s):
one function per command (:func:`_critical_speed_on`), passed to every study of the command, so that they share its
trace. Standard library only at module level.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from .registry import examples_of, model_class, select
from .common import load_vehicle_file, model_arg, parse_axis, print_outputs, refuse, vehicle_args

__all__ = ["SUSPENDED_MODELS", "SUSPENDED_EXAMPLES", "DEFAULT_AXES", "add_parsers"]

#: the models of these commands (:data:`jaxrail.cli.registry.MODELS`)
SUSPENDED_MODELS = ("suspended", "bogie")
#: the built-in suspended vehicles, by their command-line name (functions of :mod:`jaxrail.examples`)
SUSPENDED_EXAMPLES = examples_of(SUSPENDED_MODELS)
DEFAULT_AXES = ("primary_longitudinal_stiffness=2e6:6e7:64:log", "yaw_damper_rate=2e4:1e6:64:log")
TABLE_MAX = 12  #: a map with more points per axis prints every k-th row and column (the whole map: --out, --plot)


def _speed_range(text):
    """``V_MIN:V_MAX`` [m/s] with ``0 < V_MIN < V_MAX``."""
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give V_MIN:V_MAX in m/s, e.g. 10:300") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 < V_MIN < V_MAX [m/s], e.g. 10:300")
    return lo, hi


def _suspended_vehicle(args, cmd):
    """``(vehicle, title)``: an example of :data:`SUSPENDED_EXAMPLES` or a vehicle file of a suspended vehicle."""
    if (args.example is None) == (args.vehicle is None):
        raise SystemExit(f"jaxrail {cmd}: give either VEHICLE.toml or --example NAME "
                         f"({', '.join(SUSPENDED_EXAMPLES)}).")
    from .. import examples
    from ..vehicle import BogieVehicle, SuspendedVehicle

    if args.example is not None:
        name = args.example.replace("-", "_")
        if name not in SUSPENDED_EXAMPLES:
            raise SystemExit(f"jaxrail {cmd}: unknown example {args.example!r}; suspended vehicles: "
                             f"{', '.join(SUSPENDED_EXAMPLES)} (a rigidly guided vehicle goes to jaxrail sweep).")
        return getattr(examples, name)(), f"example {name}"
    veh = load_vehicle_file(args.vehicle)
    if not isinstance(veh, (BogieVehicle, SuspendedVehicle)):
        raise SystemExit(f"jaxrail {cmd}: {args.vehicle} describes a rigidly guided Vehicle; give a file with a "
                         "[suspended_vehicle] or [bogie_vehicle] section (or use jaxrail sweep / jaxrail design).")
    return veh, args.vehicle


def _dotted(name: str) -> str:
    """A vehicle field as the model's dotted name (``yaw_damper_rate`` -> ``vehicle.yaw_damper_rate``)."""
    return name if name.startswith("vehicle.") else f"vehicle.{name}"


def _plain(name: str) -> str:
    return name[len("vehicle."):] if name.startswith("vehicle.") else name


def _critical_speed_on(v_min: float, v_max: float, n_scan: int):
    """``model -> jaxrail.linear_critical_speed(model, v_min, v_max, n_scan=n_scan)`` [m/s].

    A command builds it once and passes the same function to each of its studies (the sweep, the tuning's value and
    gradient programs, the root find): each traces it, and the solver inside it (a stored program of
    :mod:`jaxrail.analysis.linear_stability`) is traced once and reused. It is a ``functools.partial`` of the public
    function, so that the studies' own programs can be stored on disk (:class:`jaxrail.core.runtime.stored_jit`).
    """
    import functools

    from ..analysis.linear_stability import linear_critical_speed

    speed = functools.partial(linear_critical_speed, v_min=float(v_min), v_max=float(v_max), n_scan=int(n_scan))
    speed.__name__ = linear_critical_speed.__name__  # how a sweep's result names its function
    return speed


def _setup(args, cmd):
    veh, title = _suspended_vehicle(args, cmd)
    if args.n_scan < 2:
        raise SystemExit(f"jaxrail {cmd}: --n-scan must be >= 2, got {args.n_scan}.")
    try:
        entry = select(args.model, veh, title, SUSPENDED_MODELS)
    except ValueError as err:
        refuse(cmd, err)
    return model_class(entry.name)(veh), _critical_speed_on(*args.speed_range, args.n_scan), title


def _shown(n: int) -> list[int]:
    """Indices of the rows (or columns) of an ``n``-point axis that the printed table shows: all up to
    :data:`TABLE_MAX`, else every k-th with the last one."""
    if n <= TABLE_MAX:
        return list(range(n))
    step = -(-(n - 1) // (TABLE_MAX - 1))
    return list(range(0, n - 1, step)) + [n - 1]


def _cmd_map(args) -> int:
    import numpy as np

    from ..plot import stability_map
    from ..studies.sweep import sweep

    axes = dict(parse_axis(a) for a in (args.axis or DEFAULT_AXES))
    if len(axes) != 2:
        raise SystemExit("jaxrail suspension-map: give two --axis NAME=START:STOP:NUM[:log] (or none for the "
                         "default primary_longitudinal_stiffness x yaw_damper_rate).")
    model, speed, title = _setup(args, "suspension-map")
    try:
        res = sweep(speed, model, {_dotted(k): v for k, v in axes.items()}, progress=not args.json)
    except ValueError as err:
        raise SystemExit(f"jaxrail suspension-map: {err}")
    V = np.asarray(res.values, dtype=float)
    good = res.ok & np.isfinite(V)
    rep = {
        "vehicle": title,
        "speed_range_m_per_s": list(args.speed_range),
        "axes": {k: [float(v[0]), float(v[-1]), len(v)] for k, v in axes.items()},
        "points": int(V.size),
        "failed": res.n_failed,
        "stable_on_the_range": int(np.sum(res.ok & np.isposinf(V))),
        "critical_speed_min": float(V[good].min()) if good.any() else None,
        "critical_speed_max": float(V[good].max()) if good.any() else None,
        "unit": "m/s",
        "wall_seconds": res.meta["wall_seconds"],
    }
    if args.out:
        res.save(args.out)
        rep["saved"] = args.out
    if args.plot:
        log = all(np.all(v > 0) and v[-1] / v[0] > 10 for v in axes.values())
        fig = stability_map(res, speed=args.speed, log=log, units={"value": "m/s"})
        fig.axes[0].set_title(f"{title}: linear critical speed")
        fig.savefig(args.plot, dpi=120)
        rep["plot"] = args.plot
    if args.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
        return 0
    (nx, x), (ny, y) = axes.items()
    rows, cols = _shown(len(x)), _shown(len(y))
    print(f"jaxrail suspension-map — {title}: linear critical speed [m/s] on {args.speed_range[0]:g}.."
          f"{args.speed_range[1]:g} m/s ('inf': stable on that range)")
    if len(rows) < len(x) or len(cols) < len(y):
        print(f"  shown: {len(rows)} of the {len(x)} values of {nx}, {len(cols)} of the {len(y)} of {ny} "
              "(all of them: --out, --plot)")
    print(f"  {'':>12s} " + "".join(f"{y[j]:>10.3g}" for j in cols) + f"   <- {ny}")
    for i in rows:
        print(f"  {x[i]:>12.4g} " + "".join(f"{V[i, j]:>10.1f}" if res.ok[i, j] else f"{'failed':>10s}"
                                          for j in cols))
    print(f"  ^ {nx}")
    print(f"  {rep['points']} points in {rep['wall_seconds']:.1f} s; failed: {rep['failed']}")
    print_outputs(rep)
    return 0


def _cmd_design(args) -> int:
    import numpy as np

    from ..studies.design import UnreachableTargetError, tune
    from ..studies.params import get_param, set_param
    from ..studies.search import solve_parameter

    if args.target is None:
        raise SystemExit("jaxrail suspension-design: give --target SPEED [m/s].")
    if (args.solve is None) == (not args.free):
        raise SystemExit("jaxrail suspension-design: give either --free NAME... (tune) or --solve NAME=LO:HI.")
    model, speed, title = _setup(args, "suspension-design")
    V0 = float(speed(model))
    if args.solve is not None:
        name, vals = parse_axis(args.solve.replace(":", ","))
        if len(vals) != 2:
            raise SystemExit(f"jaxrail suspension-design: --solve {args.solve!r} must read NAME=LO:HI.")
        try:
            x = float(solve_parameter(model, _dotted(name), args.target, float(vals[0]), float(vals[1]),
                                      speed_fn=speed, rtol=1e-8))
        except ValueError as err:
            raise SystemExit(f"jaxrail suspension-design: {err}")
        new = set_param(model, _dotted(name), x)
        free, message, steps = [name], f"solved for {name} by bisection", None
    else:
        free = [_plain(n) for n in args.free]
        weights = {}
        for spec in args.weight or []:
            wname, w = parse_axis(spec)
            if len(w) != 1:
                raise SystemExit(f"jaxrail suspension-design: --weight {spec!r} must read NAME=W.")
            weights[_dotted(wname)] = float(w[0])
        bounds = {}
        for spec in args.bounds or []:
            bname, b = parse_axis(spec.replace(":", ","))
            if len(b) != 2:
                raise SystemExit(f"jaxrail suspension-design: --bounds {spec!r} must read NAME=LO:HI.")
            bounds[_dotted(bname)] = (float(b[0]), float(b[1]))
        try:
            new, hist = tune(model, args.target, [_dotted(n) for n in free], steps=args.steps, starts=args.starts,
                             bounds=bounds or None, speed_fn=speed, weights=weights or None)
        except UnreachableTargetError as err:
            print(f"jaxrail suspension-design: {err}", file=sys.stderr)
            return 2
        except ValueError as err:
            raise SystemExit(f"jaxrail suspension-design: {err}")
        message, steps = hist.message, hist.steps
    V1 = float(speed(new))
    veh0, veh1 = model.vehicle, new.vehicle
    value = lambda v, n: np.asarray(get_param(v, n)).tolist()  # noqa: E731
    rep = {
        "vehicle": title,
        "unit": "m/s",
        "start": {"critical_speed": V0, **{n: value(veh0, n) for n in free}},
        "result": {"critical_speed": V1, **{n: value(veh1, n) for n in free}},
        "wheelset_yaw_stiffness": [float(np.ravel(veh0.wheelset_yaw_stiffness)[0]),
                                   float(np.ravel(veh1.wheelset_yaw_stiffness)[0])],
        "target": args.target,
        "steps": steps,
        "message": message,
    }
    if args.out:
        from ..vehicle.io import save_vehicle

        save_vehicle(veh1, args.out, comment=f"jaxrail suspension-design from {title}: {message}")
        rep["saved"] = args.out
    if args.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
        return 0
    print(f"jaxrail suspension-design — {title}")
    print(f"  {'quantity':34s} {'start':>14s} {'result':>14s} {'change':>9s}")
    rows = [(n, rep["start"][n], rep["result"][n]) for n in free]
    rows.append(("wheelset yaw stiffness 2 k_px d^2", *rep["wheelset_yaw_stiffness"]))
    for n, a, b in rows:
        a = a if isinstance(a, float) else a[0]
        b = b if isinstance(b, float) else b[0]
        change = f"{100 * (b / a - 1):+8.2f}%" if a else ""
        print(f"  {n:34s} {a:14.6g} {b:14.6g} {change}")
    print(f"  {'critical speed [m/s]':34s} {V0:14.8g} {V1:14.8g}")
    print(f"  {message}")
    if "saved" in rep:
        print(f"  saved: {rep['saved']}")
    return 0


def add_parsers(sub) -> None:
    """Add ``suspension-map`` and ``suspension-design`` to the subparsers ``sub`` of :func:`jaxrail.cli.build_parser`."""

    def model_args(p):
        vehicle_args(p, SUSPENDED_EXAMPLES)
        model_arg(p, SUSPENDED_MODELS)
        p.add_argument("--speed-range", type=_speed_range, default=(10.0, 300.0), metavar="V_MIN:V_MAX",
                       help="speeds searched for the first Hopf crossing [m/s] (default 10:300)")
        p.add_argument("--n-scan", type=int, default=48, metavar="N",
                       help="scan points that bracket the crossing (default 48)")

    mp = sub.add_parser(
        "suspension-map", help="linear critical speed of a suspended vehicle over two suspension parameters",
        description="Stability map of a suspended vehicle (jr.SuspendedModel, jr.BogieModel): the linear critical "
                    "speed over a grid "
                    "of two vehicle fields, by default the primary longitudinal stiffness [N/m per axle box] x the "
                    "yaw-damper rate [N s/m per damper].",
        epilog=f"Examples: {', '.join(SUSPENDED_EXAMPLES)} (also written with '-').")
    model_args(mp)
    mp.add_argument("--axis", action="append", metavar="NAME=START:STOP:NUM[:log]",
                    help="a swept vehicle field, twice (default: " + " and ".join(DEFAULT_AXES) + ")")
    mp.add_argument("--speed", type=float, metavar="V", help="operating speed [m/s]: outline the region stable at it")
    mp.add_argument("--out", metavar="FILE.npz|DIR", help="save the labelled result")
    mp.add_argument("--plot", metavar="FILE.png", help="write the stability map")
    mp.set_defaults(func=_cmd_map)

    de = sub.add_parser(
        "suspension-design", help="tune suspension parameters to a target critical speed, or solve for one",
        description="Design of a suspended vehicle: jr.tune over --free vehicle fields (with --weight, a change of a "
                    "field costs more: e.g. the primary longitudinal stiffness, the wheelset yaw stiffness that "
                    "curving keeps low), or jr.solve_parameter for the one value of a field in a bracket that gives "
                    "the target.",
        epilog="Exit status: 0 when the target is met; 2 for a bad argument or an unreachable target.")
    model_args(de)
    de.add_argument("--target", type=float, help="target critical speed [m/s]")
    de.add_argument("--free", nargs="+", metavar="NAME", help="vehicle fields to tune")
    de.add_argument("--weight", action="append", metavar="NAME=W", help="cost of changing a free field (default 1)")
    de.add_argument("--bounds", action="append", metavar="NAME=LO:HI", help="box of a free field")
    de.add_argument("--solve", metavar="NAME=LO:HI", help="solve for one field in the bracket [LO, HI] instead")
    de.add_argument("--steps", type=int, default=100, help="most tuning steps (default 100)")
    de.add_argument("--starts", type=int, default=1, help="tuning starts (default 1, the nominal design)")
    de.add_argument("--out", metavar="VEHICLE.toml", help="write the designed vehicle")
    de.set_defaults(func=_cmd_design)
