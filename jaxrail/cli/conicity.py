"""``jaxrail conicity``: the equivalent conicity of a wheel/rail pair (the EN 15302 report), on profile files,
bundled profiles or the analytic S1002 wheel. Standard library only at module level."""

from __future__ import annotations

import argparse
import json
import sys

from .common import inclination

__all__ = ["add_parsers"]


def _parse_inclination(text: str) -> float:
    """``1:40``, ``1/40``, ``0.025`` or ``0`` -> the cant as a slope, or exit with a message."""
    try:
        return inclination(text)
    except argparse.ArgumentTypeError as err:
        raise SystemExit(f"jaxrail: --inclination {err}.")


def _load_profile(spec: str, kind: str):
    """A profile file, a file of the bundled profiles (jaxrail/data/profiles) or ``s1002`` (analytic wheel)."""
    from pathlib import Path

    from .. import profiles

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
    from ..geometry.report import conicity_report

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


def add_parsers(sub) -> None:
    """Add ``conicity`` to the subparsers ``sub`` of :func:`jaxrail.cli.build_parser`."""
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
