"""The nonlinear commands: ``jaxrail simulate`` (one run of a vehicle model in the time domain) and
``jaxrail bifurcation`` (limit-cycle amplitude against speed, the nonlinear critical speed).

    jaxrail simulate --example two_axle --speed 80 [--t1 10] [--y0 0.003] [--plot run.png] [--json] [--out run.npz]
    jaxrail simulate wagon.toml --speed 120 --profiles S1002 UIC60 --inclination 1:40
    jaxrail simulate --example two_axle --model second-order --speed 30 --t1 0.5
    jaxrail simulate --example bogie_coach --speed 150 --t1 5
    jaxrail bifurcation --example two_axle --speeds 60:100:21 [--t1 15] [--plot bif.png] [--out bif.npz] [--json]

The model is ``--model`` (:mod:`jaxrail.cli.registry`), by default the one that fits the vehicle:
:class:`jaxrail.FirstOrderModel` for a rigidly guided vehicle (``--model second-order``:
:class:`jaxrail.SecondOrderModel` on the same vehicle), :class:`jaxrail.SuspendedModel` for a suspended vehicle and
:class:`jaxrail.BogieModel` for a bogie vehicle. A rigidly guided vehicle runs on its circular profiles or, with ``--profiles`` or a vehicle file's
``[profiles]`` section, on the contact table of that wheel and rail (the vehicle's contact values linearized from
the same profiles by :func:`jaxrail.vehicle_with_profiles`; the table spans +-12 mm, the deadband flange spring acts
beyond 11 mm); the suspended models run on the vehicle's circular profiles. Standard library only at module level.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

from .registry import examples_of, model_class, select
from .common import inclination, model_arg, print_outputs, vehicle_args, vehicle_from_args

__all__ = ["CREEP_LAWS", "TABLE_HALF_WIDTH", "PROFILE_FLANGE_CLEARANCE", "PROFILE_Y0_LARGE", "cmd_simulate",
           "cmd_bifurcation", "add_parsers"]

#: creep laws by their command-line name (classes of :mod:`jaxrail.contact`, built with the vehicle's friction)
CREEP_LAWS = {"chartet": "Chartet", "levi": "Levi", "vermeulen-johnson": "VermeulenJohnson",
              "shen-hedrick-elkins": "ShenHedrickElkins", "polach": "Polach", "fastsim": "Fastsim"}
TABLE_HALF_WIDTH = 0.012  #: lateral span of the contact table for real profiles, +- [m]
PROFILE_FLANGE_CLEARANCE = 0.011  #: clearance of the deadband flange spring with real profiles [m]
PROFILE_Y0_LARGE = 0.005  #: default large initial offset of the bifurcation diagram with real profiles [m]


def _number(text: str, what: str, positive: bool = False) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number ({what})") from None
    if not math.isfinite(x) or (positive and x <= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number{' > 0' if positive else ''} ({what}), got {text}")
    return x


def _speed(text):
    return _number(text, "speed [m/s]", positive=True)


def _duration(text):
    return _number(text, "end time [s]", positive=True)


def _offset(text):
    return _number(text, "initial lateral offset [m]")


def _count(text, what):
    """A whole number >= 2 of ``what``, or the argument's error."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 2:
        raise argparse.ArgumentTypeError(f"must be a whole number >= 2 ({what}), got {text}")
    return n


def _n_save(text):
    return _count(text, "saved time points")


def _points(text):
    return _count(text, "cycles on the branch")


def _speed_grid(text):
    """``START:STOP:NUM`` [m/s] -> (start, stop, num) with ``0 < START < STOP``, ``NUM >= 2``."""
    parts = text.split(":")
    try:
        start, stop, num = float(parts[0]), float(parts[1]), int(parts[2])
        if len(parts) != 3:
            raise ValueError
    except (ValueError, IndexError):
        raise argparse.ArgumentTypeError(f"{text!r}: give START:STOP:NUM in m/s, e.g. 60:100:21") from None
    if not (math.isfinite(start) and math.isfinite(stop) and 0 < start < stop) or num < 2:
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 < START < STOP [m/s] and NUM >= 2, e.g. 60:100:21")
    return start, stop, num


def _interval(text):
    """``START:STOP`` [m/s] -> (start, stop) with ``0 < START < STOP``."""
    parts = text.split(":")
    try:
        if len(parts) != 2:
            raise ValueError
        start, stop = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give START:STOP in m/s, e.g. 20:250") from None
    if not (math.isfinite(start) and math.isfinite(stop) and 0 < start < stop):
        raise argparse.ArgumentTypeError(f"{text!r}: need 0 < START < STOP [m/s], e.g. 20:250")
    return start, stop


def _print_json(report: dict) -> int:
    """Print a command's report as JSON (``--json``); its exit status 0."""
    json.dump(report, sys.stdout, indent=2)
    print()
    return 0


def _cell(x, width, digits):
    """A table cell: ``x`` with ``digits`` decimals in ``width`` characters, ``-`` where it is not finite."""
    return f"{'-':>{width}s}" if not math.isfinite(x) else f"{x:{width}.{digits}f}"


def _finite_or_none(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _refuse(cmd: str, err: Exception) -> int:
    print(f"jaxrail {cmd}: {err}", file=sys.stderr)
    return 2


def _read_profile(spec: str, kind: str):
    import os

    from ..profiles.base import AbstractRailProfile, AbstractWheelProfile
    from ..profiles.readers import read

    ext = os.path.splitext(spec)[1].lower()
    try:  # plain text cannot tell wheel from rail: the position on the command line does
        prof = read(spec, kind=None if ext in ("", ".prw", ".prr", ".whl", ".ban") else kind)
    except (ValueError, OSError) as err:
        raise ValueError(f"--profiles: {kind} {spec!r}: {err}") from None
    if not isinstance(prof, AbstractWheelProfile if kind == "wheel" else AbstractRailProfile):
        from ..profiles.shipped import shipped

        raise ValueError(f"--profiles: {spec!r} is not a {kind} profile; give WHEEL RAIL, e.g. S1002 UIC60 "
                         f"(built-in profiles: {', '.join(shipped())}).")
    return prof


def _model(args, veh, title):
    """``(model, vehicle with its contact values, words for the contact geometry, registry entry)`` for the
    command's arguments; ValueError for arguments that do not fit (a ``--model`` of another vehicle, say)."""
    import os

    from .. import contact

    entry = select(args.model, veh, title)
    cls = model_class(entry.name)
    mu = _contact_vehicle(entry, veh).friction
    creep = None if args.creep == "chartet" else getattr(contact, CREEP_LAWS[args.creep])(mu=mu)
    if not entry.rigid:
        if args.profiles or args.inclination is not None:
            raise ValueError(f"--profiles and --inclination apply to the models of a rigidly guided vehicle "
                             f"(first-order, second-order); --model {entry.name} runs on the vehicle's circular "
                             "profiles.")
        return cls(veh, creep), veh, "circular profiles", entry
    wheel = rail = None
    gauge, incl, r_nominal = 1.435, 1 / 40, veh.rolling_radius
    if args.vehicle is not None:
        from ..vehicle.io import read_vehicle_file

        fields, named = read_vehicle_file(args.vehicle)
        r_nominal = fields["rolling_radius"]  # the file's radius is the nominal one; veh has the centred one
        if named:
            wheel, rail, gauge, incl = named["wheel"], named["rail"], named["gauge"], named["inclination"]
    linearized = wheel is not None  # load_vehicle applied the file's [profiles] already
    if args.profiles:
        wheel, rail = args.profiles
        linearized = False
    if args.inclination is not None:
        if wheel is None:
            raise ValueError("--inclination applies to real profiles: give --profiles WHEEL RAIL as well.")
        linearized = linearized and args.inclination == incl
        incl = args.inclination
    if wheel is None:
        return cls(veh, creep), veh, "circular profiles", entry
    import jax.numpy as jnp

    from ..geometry.factory import vehicle_with_profiles
    from ..geometry.wheelset import TabulatedGeometry

    w, r = _read_profile(wheel, "wheel"), _read_profile(rail, "rail")
    pair = f"{os.path.basename(wheel)} / {os.path.basename(rail)}"
    names = f"{pair} at 1:{1 / incl:.0f}" if incl > 0 else f"{pair} at {incl:g}" if incl else f"{pair} upright"
    print(f"contact table of {names}...", file=sys.stderr, flush=True)
    if not linearized:
        veh = vehicle_with_profiles(veh, w, r, gauge=gauge, rail_inclination=incl, rolling_radius=r_nominal)
    y = jnp.linspace(-TABLE_HALF_WIDTH, TABLE_HALF_WIDTH, 241)
    geometry = TabulatedGeometry.from_profiles(w, r, y=y, gauge=gauge, rail_inclination=incl,
                                               rolling_radius=r_nominal)
    model = cls(veh, creep, geometry=geometry, flange_clearance=PROFILE_FLANGE_CLEARANCE)
    return model, veh, f"{names} (contact table)", entry


def _contact_vehicle(entry, veh):
    """The description that carries the contact data (friction, profiles): the frame of a suspended vehicle."""
    return veh.frame if entry.vehicle == "SuspendedVehicle" else veh


def _describe(args, entry, veh) -> str:
    mu = float(_contact_vehicle(entry, veh).friction)
    return f"{args.creep} creep (mu = {mu:g})"


def cmd_simulate(args, veh, title) -> int:
    import numpy as np

    from ..analysis.simulation import simulate
    from ..core.results import RESULT, result_name
    from ..models.wheel_rail import nadal_limit

    try:
        model, veh, geometry, entry = _model(args, veh, title)
        t = time.perf_counter()
        sol = simulate(model, args.speed, args.t1, args.y0, n_save=args.n_save)
        wall = time.perf_counter() - t
    except ValueError as err:
        return _refuse("simulate", err)
    code = int(sol.result)
    rep = {
        "vehicle": title,
        "model": entry.name,
        "geometry": geometry,
        "creep": args.creep,
        "speed_m_per_s": args.speed,
        "t1_s": args.t1,
        "y0_m": args.y0,
        "result": result_name(code),
        "motion": sol.message(),
        "amplitude_mm": _finite_or_none(1e3 * sol.amplitude),
        "max_YQ": _finite_or_none(sol.max_YQ),
        "nadal_limit": float(nadal_limit()),
        "flange_contact": bool(sol.flange_contact),
        "flange_clearance_mm": 1e3 * float(np.max(np.asarray(model.flange_clearance))),
        "rms_lateral_acceleration_m_per_s2": _finite_or_none(sol.rms_acceleration),
        "steps": int(sol.num_steps),
        "wall_seconds": wall,
    }
    if args.out:
        np.savez(args.out, ts=np.asarray(sol.ts), states=np.asarray(sol.states), y=np.asarray(sol.y),
                 YQ=np.asarray(sol.YQ), lateral_acceleration=np.asarray(sol.lateral_acceleration),
                 speed=np.asarray(sol.speed), result=np.asarray(sol.result))
        rep["saved"] = args.out if args.out.endswith(".npz") else args.out + ".npz"
    if args.plot:
        from ..plot import time_history

        time_history(sol, title=f"{title}, {geometry}: V = {args.speed:g} m/s").savefig(args.plot, dpi=120)
        rep["plot"] = args.plot
    if args.json:
        json.dump(rep, sys.stdout, indent=2)
        print()
    else:
        mm = lambda x: "-" if x is None else f"{x:.4g} mm"  # noqa: E731
        print(f"jaxrail simulate — {title} at {args.speed:g} m/s for {args.t1:g} s from y0 = {1e3 * args.y0:g} mm")
        print(f"  model:          {entry.words}, {geometry}, {_describe(args, entry, veh)}")
        print(f"  result:         {rep['motion']}")
        print(f"  amplitude:      {mm(rep['amplitude_mm'])} (half peak-to-peak of wheelset 1 over the last 30 % "
              "of the run)")
        yq = "-" if rep["max_YQ"] is None else f"{rep['max_YQ']:.3g}"
        print(f"  max Y/Q:        {yq} (Nadal limit {rep['nadal_limit']:.3g})")
        where = "" if geometry == "circular profiles" else "; the profiles' own flange contact is in the table"
        print(f"  flange contact: {'yes' if rep['flange_contact'] else 'no'} "
              f"(flange spring beyond {rep['flange_clearance_mm']:g} mm{where})")
        print(f"  steps:          {rep['steps']} in {wall:.1f} s")
        print_outputs(rep)
    ok = code in (RESULT.ok, RESULT.nadal)
    if not ok:
        print(f"jaxrail simulate: the run {rep['result']}: exit status 1", file=sys.stderr)
    return 0 if ok else 1


def cmd_bifurcation(args, veh, title) -> int:
    import jax.numpy as jnp
    import numpy as np

    from ..analysis.bifurcation import bifurcation_diagram
    from ..analysis.critical_speed import critical_speed_physical
    from ..analysis.linear_stability import linear_critical_speed
    from ..core.results import result_name

    progress = lambda text: print(text, file=sys.stderr, flush=True)  # noqa: E731
    start, stop, num = args.speeds
    speeds = np.linspace(start, stop, num)
    try:
        model, veh, geometry, entry = _model(args, veh, title)
        y0_large = args.y0_large
        if y0_large is None and geometry != "circular profiles":
            y0_large = PROFILE_Y0_LARGE
        progress(f"simulating {2 * num} runs of {args.t1:g} s ({num} speeds x 2 initial offsets, one compiled "
                 "ensemble)...")
        t = time.perf_counter()
        diag = bifurcation_diagram(model, jnp.asarray(speeds), t1=args.t1, y0_large=y0_large,
                                   y0_small=args.y0_small, n_save=args.n_save)
        wall = time.perf_counter() - t
        progress(f"  done in {wall:.1f} s")
        lo, hi = 0.5 * start, 2.0 * stop
        progress(f"linear critical speeds in [{lo:g}, {hi:g}] m/s...")
        t = time.perf_counter()
        vc_model = float(linear_critical_speed(model, lo, hi))
        # the linear core (54,23b) of a rigidly guided vehicle; a suspended vehicle has none
        vc_core = float(critical_speed_physical(veh)) if entry.rigid else None
        progress(f"  done in {time.perf_counter() - t:.1f} s")
    except ValueError as err:
        return _refuse("bifurcation", err)
    V = np.asarray(diag.speeds)
    al, asm = 1e3 * np.asarray(diag.amplitude_large), 1e3 * np.asarray(diag.amplitude_small)
    decay = np.asarray(diag.decay_large)
    rl, rs = result_name(diag.result_large), result_name(diag.result_small)
    vnl, res = float(diag.critical_speed), float(diag.resolution)
    k = int(np.searchsorted(V, vnl)) if math.isfinite(vnl) else -1
    if k < 0:
        fold = f"above the grid (> {stop:g} m/s)"
    elif k == 0:
        fold = f"at or below the lowest speed ({V[0]:g} m/s)"
    else:
        fold = f"in ({V[k - 1]:.4g}, {V[k]:.4g}] m/s"
    y_l, y_s = 1e3 * float(diag.y0_large), 1e3 * float(diag.y0_small)
    linear_words = {0.0: f"unstable at {lo:g} m/s", math.inf: f"none below {hi:g} m/s"}
    rep = {
        "vehicle": title,
        "model": entry.name,
        "geometry": geometry,
        "creep": args.creep,
        "t1_s": args.t1,
        "y0_large_mm": y_l,
        "y0_small_mm": y_s,
        "threshold_mm": 1e3 * float(diag.threshold),
        "speeds_m_per_s": V.tolist(),
        "amplitude_large_mm": [_finite_or_none(a) for a in al],
        "amplitude_small_mm": [_finite_or_none(a) for a in asm],
        "decay_large": [_finite_or_none(d) for d in decay],
        "result_large": rl,
        "result_small": rs,
        "offset_large_mm": [_finite_or_none(1e3 * float(o)) for o in np.asarray(diag.offset_large)],
        "offset_small_mm": [_finite_or_none(1e3 * float(o)) for o in np.asarray(diag.offset_small)],
        "at_rest_off_centre_large": diag.at_rest_off_centre(True).tolist(),
        "at_rest_off_centre_small": diag.at_rest_off_centre(False).tolist(),
        "nonlinear_critical_speed_m_per_s": _finite_or_none(vnl),
        "interval": fold,
        "resolution_m_per_s": res,
        "linear_critical_speed_model_m_per_s": _finite_or_none(vc_model),
        "linear_critical_speed_core_m_per_s": None if vc_core is None else _finite_or_none(vc_core),
        "runs": 2 * num,
        "wall_seconds": wall,
    }
    if args.out:
        np.savez(args.out, speeds=V, amplitude_large=np.asarray(diag.amplitude_large),
                 amplitude_small=np.asarray(diag.amplitude_small), decay_large=decay,
                 result_large=np.asarray(diag.result_large), result_small=np.asarray(diag.result_small),
                 offset_large=np.asarray(diag.offset_large), offset_small=np.asarray(diag.offset_small),
                 critical_speed=vnl, resolution=res, threshold=float(diag.threshold), y0_large=float(diag.y0_large),
                 y0_small=float(diag.y0_small), linear_critical_speed_model=vc_model,
                 linear_critical_speed_core=math.nan if vc_core is None else vc_core)
        rep["saved"] = args.out if args.out.endswith(".npz") else args.out + ".npz"
    if args.plot:
        from ..plot import bifurcation

        bifurcation(diag, vc_core, title=f"{title}, {geometry}",
                    model_linear_speed=vc_model).savefig(args.plot, dpi=120)
        rep["plot"] = args.plot
    if args.json:
        return _print_json(rep)
    f = _cell
    print(f"jaxrail bifurcation — {title}, {entry.words}, {geometry}, {_describe(args, entry, veh)}")
    print(f"  {2 * num} runs of {args.t1:g} s from y0 = {y_l:g} mm (large) and {y_s:g} mm (small)")
    print("  amplitude: half peak-to-peak of wheelset 1 over the last quarter of a run; decay: its ratio to the "
          "quarter before")
    print(f"  {'V [m/s]':>9s}  {'large [mm]':>10s}  {'decay':>5s}  {'small [mm]':>10s}  result (large / small)")
    rest_l, rest_s = diag.at_rest_off_centre(True), diag.at_rest_off_centre(False)
    for i, v in enumerate(V):
        mark = "   <- V_nl" if i == k else ""
        if rest_l[i] or rest_s[i]:
            side = " / ".join(name for name, r in (("large", rest_l[i]), ("small", rest_s[i])) if r)
            mark += f"   at rest off-centre, no cycle ({side})"
        print(f"  {v:9.2f}  {f(al[i], 10, 4)}  {f(decay[i], 5, 2)}  {f(asm[i], 10, 4)}  {rl[i]} / {rs[i]}{mark}")
    head = f"{vnl:.4g} m/s, " if math.isfinite(vnl) else ""
    print(f"  nonlinear critical speed V_nl (lowest speed with a sustained cycle): {head}{fold}; resolution "
          f"{res:.3g} m/s")
    words = lambda v: linear_words.get(v, f"{v:.4g} m/s")  # noqa: E731
    core = "" if vc_core is None else f", {words(vc_core)} (linear core, 54,23b)"
    print(f"  linear critical speed: {words(vc_model)} (the model linearized){core}")
    print_outputs(rep)
    return 0


def cmd_continuation(args, veh, title) -> int:
    """``jaxrail bifurcation --continuation START:STOP``: the branch of limit cycles from the Hopf point and its
    fold (:func:`jaxrail.nonlinear_critical_mode`)."""
    import numpy as np

    from ..analysis.limit_cycles import nonlinear_critical_mode
    from ..core.results import result_name

    start, stop = args.continuation
    try:
        model, veh, geometry, entry = _model(args, veh, title)
        print(f"limit cycles from the Hopf point in [{start:g}, {stop:g}] m/s (at most {args.max_points} cycles)...",
              file=sys.stderr, flush=True)
        t = time.perf_counter()
        res = nonlinear_critical_mode(model, start, stop, max_points=args.max_points)
        vnl = float(res.speed)
        wall = time.perf_counter() - t
    except ValueError as err:
        return _refuse("bifurcation", err)
    br = res.branch
    n = int(br.n_points)
    V, T = np.asarray(br.speed)[:n], np.asarray(br.period)[:n]
    amp = 1e3 * np.asarray(br.amplitude)[:n]
    stable, fold = np.asarray(br.stable)[:n], np.asarray(br.fold)[:n]
    flange, pd = np.asarray(br.flange_contact)[:n], np.asarray(br.period_doubling)[:n]
    vc = float(res.linear_speed)
    rep = {
        "vehicle": title, "model": entry.name, "geometry": geometry, "creep": args.creep,
        "interval_m_per_s": [start, stop],
        "hopf_speed_m_per_s": _finite_or_none(br.hopf_speed),
        "hopf_frequency_hz": _finite_or_none(br.hopf_frequency),
        "nonlinear_critical_speed_m_per_s": _finite_or_none(vnl) if vnl != math.inf else "inf",
        "fold": bool(res.fold),
        "fold_amplitude_mm": [_finite_or_none(1e3 * float(a)) for a in np.asarray(res.amplitude)],
        "result": result_name(int(res.result)),
        "speeds_m_per_s": V.tolist(), "periods_s": T.tolist(),
        "amplitude_mm": [[_finite_or_none(a) for a in row] for row in amp],
        "stable": stable.tolist(), "folds": fold.tolist(), "period_doubling": pd.tolist(),
        "flange_contact": flange.tolist(),
        "branch_result": result_name(int(br.result)), "cycles": n, "wall_seconds": wall,
    }
    if args.out:
        np.savez(args.out, speeds=V, periods=T, amplitude=amp / 1e3, stable=stable, fold=fold, period_doubling=pd,
                 flange_contact=flange, multipliers=np.asarray(br.multipliers)[:n], states=np.asarray(br.state)[:n],
                 hopf_speed=float(br.hopf_speed), nonlinear_critical_speed=vnl, linear_critical_speed=vc,
                 fold_amplitude=np.asarray(res.amplitude), result=int(res.result), branch_result=int(br.result))
        rep["saved"] = args.out if args.out.endswith(".npz") else args.out + ".npz"
    if args.plot:
        from ..plot import limit_cycles

        limit_cycles(br, critical=res, title=f"{title}, {geometry}").savefig(args.plot, dpi=120)
        rep["plot"] = args.plot
    if args.json:
        return _print_json(rep)
    f = _cell
    print(f"jaxrail bifurcation --continuation — {title}, {entry.words}, {geometry}, {_describe(args, entry, veh)}")
    print(f"  Hopf point {float(br.hopf_speed):.3f} m/s, {float(br.hopf_frequency):.3f} Hz; {n} cycles "
          f"({result_name(int(br.result))}) in {wall:.1f} s")
    cols = "".join(f"  {'wheelset ' + str(i + 1) + ' [mm]':>16s}" for i in range(amp.shape[1]))
    print(f"  {'V [m/s]':>10s}  {'period [s]':>10s}{cols}  stability")
    for i in range(n):
        marks = "stable" if stable[i] else "unstable"
        marks += "   <- fold" if fold[i] else ""
        marks += "   period doubling" if pd[i] else ""
        marks += "   flange contact" if flange[i] else ""
        row = "".join(f"  {f(a, 16, 4)}" for a in amp[i])
        print(f"  {V[i]:10.3f}  {T[i]:10.4f}{row}  {marks}")
    if res.fold:
        words = f"{vnl:.3f} m/s (the fold: a stable cycle of {1e3 * float(res.amplitude[0]):.2f} mm)"
    elif math.isfinite(vnl) and int(res.result) == 0:
        words = f"{vnl:.3f} m/s (the Hopf point: the branch leaves it stable)"
    else:
        words = f"{vnl:g} m/s ({result_name(int(res.result))})"
    print(f"  nonlinear critical speed V_nl: {words}")
    print(f"  linear critical speed V_c: {vc:.3f} m/s (the model linearized)")
    print_outputs(rep)
    return 0


def _simulate(args) -> int:
    return cmd_simulate(args, *vehicle_from_args(args, "simulate", examples_of()))


def _bifurcation(args) -> int:
    if args.continuation is not None:
        return cmd_continuation(args, *vehicle_from_args(args, "bifurcation", examples_of()))
    if args.speeds is None:
        print("jaxrail bifurcation: give --speeds START:STOP:NUM (ensemble runs on a grid) or --continuation "
              "START:STOP (the branch of limit cycles from the Hopf point).", file=sys.stderr)
        return 2
    return cmd_bifurcation(args, *vehicle_from_args(args, "bifurcation", examples_of()))


def add_parsers(sub) -> None:
    """Add ``simulate`` and ``bifurcation`` to the subparsers ``sub`` of :func:`jaxrail.cli.build_parser`."""

    def model_args(p):
        vehicle_args(p, examples_of())
        model_arg(p)
        p.add_argument("--profiles", nargs=2, metavar=("WHEEL", "RAIL"),
                       help="real wheel and rail profiles (built-in names such as S1002 UIC60, or files) instead of "
                            "the vehicle's circular ones; default: the vehicle file's [profiles], if any")
        p.add_argument("--inclination", type=inclination, metavar="SLOPE",
                       help="rail inclination with --profiles, e.g. 1:40 (default), 1:20 or 0")
        p.add_argument("--creep", default="chartet", choices=tuple(CREEP_LAWS), metavar="LAW",
                       help="creep-force law, with the vehicle's friction: " + ", ".join(CREEP_LAWS)
                            + " (default chartet, the report's (46,19))")

    sim = sub.add_parser(
        "simulate", help="one run of a nonlinear vehicle model (default first-order (52,8)) in the time domain",
        description="One run of a nonlinear vehicle model (--model; default the first-order model (52,8) of a "
                    "rigidly guided vehicle) from a lateral offset: result, limit-cycle amplitude, max Y/Q, flange "
                    "contact.",
        epilog="Exit status: 0 when the run ends ok or with Nadal's Y/Q limit exceeded (a derailment risk, "
               "reported); 1 when a wheelset derailed or the solver failed; 2 for a bad argument.")
    model_args(sim)
    sim.add_argument("--speed", type=_speed, required=True, metavar="V", help="running speed [m/s]")
    sim.add_argument("--t1", type=_duration, metavar="SECONDS", default=10.0, help="end time [s] (default 10)")
    sim.add_argument("--y0", type=_offset, metavar="METRES", default=0.003,
                     help="initial lateral offset of the frame [m] (default 0.003)")
    sim.add_argument("--n-save", type=_n_save, metavar="N", default=501, help="saved time points (default 501)")
    sim.add_argument("--plot", metavar="FILE.png", help="write the time history (lateral shifts, yaw, acceleration)")
    sim.add_argument("--out", metavar="FILE.npz", help="save ts, states, y, YQ, lateral_acceleration, speed")
    sim.set_defaults(func=_simulate)

    bif = sub.add_parser(
        "bifurcation", help="limit-cycle amplitude against speed: the nonlinear critical speed",
        description="Bifurcation diagram of a nonlinear vehicle model (--model; default the first-order model "
                    "(52,8) of a rigidly guided vehicle): at each speed one run from a large and "
                    "one from a small lateral offset, all in one compiled ensemble; the nonlinear critical speed "
                    "V_nl is the lowest speed whose large-offset run sustains a hunting cycle. With --continuation "
                    "instead: the branch of limit cycles from the Hopf point (shooting and pseudo-arclength "
                    "continuation), stable and unstable, and V_nl as its lowest fold.",
        epilog="Exit status: 0 when the diagram is computed (runs that derail or fail are marked in the table); "
               "2 for a bad argument.")
    model_args(bif)
    bif.add_argument("--speeds", type=_speed_grid, metavar="START:STOP:NUM",
                     help="speed grid [m/s] of the ensemble runs, e.g. 60:100:21")
    bif.add_argument("--continuation", type=_interval, metavar="START:STOP",
                     help="instead of the runs: the branch of limit cycles from the first Hopf point in [START, STOP] "
                          "m/s by continuation, its stability and folds, and the fold as V_nl (e.g. 20:250)")
    bif.add_argument("--max-points", type=_points, metavar="N", default=60,
                     help="with --continuation: at most N cycles on the branch (default 60)")
    bif.add_argument("--t1", type=_duration, metavar="SECONDS", default=15.0,
                     help="length of each run [s] (default 15)")
    bif.add_argument("--y0-large", type=_offset, metavar="METRES",
                     help=f"large initial offset [m] (default 0.9 x the flange clearance; {PROFILE_Y0_LARGE} with "
                          "real profiles)")
    bif.add_argument("--y0-small", type=_offset, metavar="METRES", default=5e-4,
                     help="small initial offset [m] (default 0.0005)")
    bif.add_argument("--n-save", type=_n_save, metavar="N", default=801,
                     help="saved time points per run (default 801)")
    bif.add_argument("--plot", metavar="FILE.png", help="write the bifurcation diagram")
    bif.add_argument("--out", metavar="FILE.npz",
                     help="save speeds, amplitudes, decay, result codes and the critical speeds")
    bif.set_defaults(func=_bifurcation)
