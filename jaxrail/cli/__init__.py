"""The ``jaxrail`` command line, one module per group of commands, on TOML vehicles or built-in examples:

- :mod:`~jaxrail.cli.linear`: ``critical-speed``, ``sweep`` and ``design``, the linear theory of a rigidly guided
  vehicle;
- :mod:`~jaxrail.cli.conicity`: ``conicity``, the equivalent conicity of a wheel/rail pair;
- :mod:`~jaxrail.cli.nonlinear`: ``simulate`` and ``bifurcation``, a nonlinear model in the time domain;
- :mod:`~jaxrail.cli.suspension`: ``suspension-map`` and ``suspension-design``, the linear critical speed of a
  suspended vehicle over its suspension;
- :mod:`~jaxrail.cli.registry`: the models a command runs, by their ``--model`` name (``first-order``,
  ``second-order``, ``suspended``, ``bogie``).

::

    jaxrail critical-speed --example two_axle [--plot root_locus.png] [--json]
    jaxrail sweep --example two_axle --axis rho0_wheel=0.35:1.0:60 --axis gamma0=0.02:0.08:40 --plot map.png
    jaxrail sweep --example two_axle --dimensionless --axis C=0.05:2:200 --axis A=0:1:200 --out map.npz
    jaxrail design --example two_axle --target 60 --free rho0_wheel gamma0 semi_wheelbase --out tuned.toml
    jaxrail conicity s1002 MBench_UIC60_v3.prr --gauge 1435 --flange-back 1360 --inclination 1:40 [--json]
    jaxrail simulate --example two_axle --speed 80 [--profiles S1002 UIC60] [--plot run.png] [--out run.npz] [--json]
    jaxrail simulate --example two_axle --model second-order --speed 30 --t1 0.5
    jaxrail bifurcation --example two_axle --speeds 60:100:21 [--plot bifurcation.png] [--out bifurcation.npz]
    jaxrail suspension-map --example bogie_coach [--plot map.png]

Vehicle files are TOML with the :class:`jaxrail.Vehicle` field names as keys, in SI units, and may name wheel and
rail profiles (:mod:`jaxrail.vehicle.io`, the README's key table); per-axle fields take a list or one number for
all axles.

Every module of this package imports only the standard library at module level, and each command imports the
library when it runs: ``jaxrail --help``, ``--version`` and a wrong argument answer without importing JAX when the
command line is started by the ``jaxrail`` script (``_jaxrail_cli.py``, which reads this package before the rest
of jaxrail).
"""

from __future__ import annotations

import argparse

# names, not modules: ``from . import linear`` would make Python import the top package jaxrail (and JAX) to
# return it when the launcher has read this package on its own
from .conicity import add_parsers as _conicity_parsers
from .linear import add_parsers as _linear_parsers
from .nonlinear import add_parsers as _nonlinear_parsers
from .suspension import add_parsers as _suspension_parsers

__all__ = ["build_parser", "main"]


def _version() -> str:
    try:
        from importlib.metadata import version

        return version("jaxrail")
    except Exception:  # not installed (e.g. run from a source tree)
        from ..core.version import __version__

        return __version__


def build_parser() -> argparse.ArgumentParser:
    """The parser of every ``jaxrail`` command (each sets ``func``, the function that runs it)."""
    parser = argparse.ArgumentParser(prog="jaxrail", description="Railway vehicle-track interaction (de Pater).")
    parser.add_argument("--version", action="version", version=f"jaxrail {_version()}")
    sub = parser.add_subparsers(dest="command", required=True)
    _linear_parsers(sub)  # critical-speed, sweep, design
    _conicity_parsers(sub)
    _nonlinear_parsers(sub)  # simulate, bifurcation
    _suspension_parsers(sub)  # suspension-map, suspension-design
    return parser


def main(argv=None) -> int:
    """Run ``jaxrail`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    args = build_parser().parse_args(argv)
    return args.func(args)
