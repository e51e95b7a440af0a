"""What the commands share: the vehicle arguments (``VEHICLE.toml`` / ``--example`` / ``--json`` / ``--model``), the
vehicle they name, and the readers of axes and rail inclinations. Standard library only at module level."""

from __future__ import annotations

import argparse
import sys

from .registry import MODEL_NAMES, MODELS

__all__ = ["vehicle_args", "model_arg", "load_vehicle_file", "vehicle_from_args", "parse_axis", "inclination",
           "refuse"]


def vehicle_args(p, examples=None) -> None:
    """Add ``VEHICLE.toml``, ``--example NAME`` and ``--json`` to the command parser ``p`` (``examples``: the
    built-in vehicles it takes, default ``two_axle``)."""
    p.add_argument("vehicle", nargs="?", help="vehicle TOML file (SI units, Vehicle field names)")
    p.add_argument("--example", help="built-in example vehicle (two_axle, also written two-axle)" if examples is None
                   else f"built-in example vehicle: {', '.join(examples)} (also written with '-')")
    p.add_argument("--json", action="store_true", help="print machine-readable JSON")


def model_arg(p, names=MODEL_NAMES) -> None:
    """Add ``--model NAME`` (one of ``names``, :data:`jaxrail.cli.registry.MODELS`) to the command parser ``p``."""
    first = {}  # vehicle class -> the first model of names that runs on it: the default for that vehicle
    for n in names:
        first.setdefault(MODELS[n].vehicle, n)
    default = "; ".join(f"{n} for a {kind}" for kind, n in first.items())
    p.add_argument("--model", choices=names, metavar="NAME",
                   help=f"vehicle model: {', '.join(names)} (default: the one that fits the vehicle: {default})")


def refuse(cmd: str, message) -> None:
    """Print ``jaxrail CMD: message`` on stderr and exit with status 2 (a bad argument)."""
    print(f"jaxrail {cmd}: {message}", file=sys.stderr)
    raise SystemExit(2)


def load_vehicle_file(path: str):
    """The vehicle of a TOML file (profiles named in it applied), or exit with the loader's message."""
    from ..geometry.vehicle_files import load_vehicle

    try:
        return load_vehicle(path)
    except ValueError as err:
        raise SystemExit(f"jaxrail: {err}")


def vehicle_from_args(args, cmd, examples=None):
    """``(vehicle, title)`` of the command's ``VEHICLE.toml`` or ``--example NAME``, or exit with a message.

    ``examples``: the built-in vehicles the command takes (default those of :data:`jaxrail.examples.EXAMPLES`, the
    rigidly guided ones).
    """
    from .. import examples as builtin

    if (args.example is None) == (args.vehicle is None):
        raise SystemExit(f"jaxrail {cmd}: give either VEHICLE.toml or --example NAME.")
    if args.example is not None:
        names = tuple(builtin.EXAMPLES) if examples is None else tuple(examples)
        name = args.example.replace("-", "_")  # two-axle or two_axle
        if name not in names:
            raise SystemExit(f"jaxrail: unknown example {args.example!r}; available: {', '.join(sorted(names))}.")
        return getattr(builtin, name)(), f"example {name}"
    return load_vehicle_file(args.vehicle), args.vehicle


def parse_axis(spec: str):
    """``NAME=START:STOP:NUM[:log]`` or ``NAME=v1,v2,...`` -> ``(name, values)``, or exit with a message."""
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


def inclination(text):
    """``1:40``, ``1/40``, ``0.025`` or ``0`` -> the cant as a slope (an argparse type)."""
    t = text.strip().replace(" ", "")
    try:
        for sep in (":", "/"):
            if sep in t:
                a, b = t.split(sep)
                return float(a) / float(b)
        return float(t)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"{text!r}: give it as 1:40, 1/40, 0.025 or 0") from None


def print_outputs(report: dict, indent: str = "  ") -> None:
    """Print the files a command wrote: the ``saved`` result and the ``plot`` of its ``report``, where present."""
    for key in ("saved", "plot"):
        if key in report:
            print(f"{indent}{key}: {report[key]}")
