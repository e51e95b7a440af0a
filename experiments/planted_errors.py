"""Planted errors: each one, put into a temporary copy of the project, must make the test written for it fail.

Every entry of :data:`PLANTS` names a file of the project, a piece of its text, the wrong text to put in its place
and the test that must catch it. For each, the project (``jaxrail/``, ``tests/``, ``experiments/``, ``README.md``,
``pyproject.toml``) is copied to a temporary folder, the error is planted there, and ``pytest`` runs the named test
on the copy in a fresh process with jaxrail's compilation and program caches off (``JAXRAIL_CACHE_DIR=off``), so
that no stored program hides the error and none is written from the planted copy. A plant is *caught* when that
test fails (pytest's exit status 1; a collection error or a timeout is no proof). The plant's original text must
occur exactly once in its file. The same tests pass unplanted: they are part of the suite.

    python experiments/planted_errors.py                 # all plants, a table of caught / missed
    python experiments/planted_errors.py --only cubic    # the plants whose name contains "cubic"

Exit status 0 when every plant is caught.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPIED = ("jaxrail", "tests", "experiments", "README.md", "pyproject.toml")


@dataclass(frozen=True)
class Plant:
    name: str  #: what the error is
    path: str  #: the file, relative to the project root
    old: str  #: text that is in the file exactly once
    new: str  #: the wrong text put in its place
    test: str  #: the pytest node (or ``-k`` selection after a space) that must fail


KX = "sv.primary_longitudinal_stiffness"
PLANTS = (
    Plant("contact arm along the rolled axle", "jaxrail/geometry/wheelset.py",
          "rel1 * c, side * rel0))", "rel1 * c, side * (rel0 * c + rel1 * sn)))",
          "tests/test_contact_arm.py"),
    Plant("cubic creep law 27 -> 28", "jaxrail/contact/_cubic.py",
          "x * x / 27.0", "x * x / 28.0",
          "tests/test_creep_gaps.py -k cubic"),
    Plant("Polach spin shape factor 6.3 -> 6.2", "jaxrail/contact/polach.py",
          "q = 1.0 + 6.3 * (1.0 - jnp.exp(-a / b))", "q = 1.0 + 6.2 * (1.0 - jnp.exp(-a / b))",
          "tests/test_creep_gaps.py -k polach"),
    Plant("per-axle gradients of the primary stiffness swapped", "jaxrail/models/suspended.py",
          f"+ {KX} * sv.primary_half_spacing**2 * beta**2)",
          f"+ ({KX}[::-1] + jax.lax.stop_gradient({KX} - {KX}[::-1])) * sv.primary_half_spacing**2 * beta**2)",
          "tests/test_creep_gaps.py -k per_axle"),
    Plant("README prints block one digit off", "README.md",
          "HuntingMode(speed=83.31 m/s", "HuntingMode(speed=83.32 m/s",
          "tests/test_readme.py -k 'Use and section'"),
    Plant("README conicity table one digit off", "README.md",
          "| 1:40, wheels 460/460 mm | 0 | 0.369 | 0.229 | 0.184 |",
          "| 1:40, wheels 460/460 mm | 0 | 0.369 | 0.229 | 0.185 |",
          "tests/test_readme_tables.py::test_readme_conicity_table_row[1:40, wheels 460/460 mm]"),
    Plant("gyroscopic roll moment of the first-order model with its sign flipped", "jaxrail/models/first_order.py",
          "Mx_gyro = -spin_rate * psid if self.gyroscopic", "Mx_gyro = spin_rate * psid if self.gyroscopic",
          "tests/test_model_gaps.py -k gyroscopic"),
    Plant("geometric spin with its sign flipped", "jaxrail/models/wheel_rail.py",
          "return (-SIGN * jnp.sin(contact.angle) / contact.radius) if on",
          "return (SIGN * jnp.sin(contact.angle) / contact.radius) if on",
          "tests/test_model_gaps.py -k spin_creep_passes"),
    Plant("body roll-yaw product dropped", "jaxrail/vehicle/formulas.py",
          "Ixz = veh.body_roll_yaw_product - mo * ao * h", "Ixz = - mo * ao * h",
          "tests/test_model_gaps.py -k body_cg_offset"),
    Plant("drive/brake torque on the forward motion with its sign flipped", "jaxrail/models/second_order.py",
          ".at[0].set(jnp.sum(Mt) / r0 + L)", ".at[0].set(-jnp.sum(Mt) / r0 + L)",
          "tests/test_model_gaps.py -k braked"),
    Plant("flange spring 1.5 times too stiff", "jaxrail/models/frame.py",
          "U_spring + U_grav + 0.5 * flange_stiffness * jnp.sum(gap**2)",
          "U_spring + U_grav + 0.75 * flange_stiffness * jnp.sum(gap**2)",
          "tests/test_model_gaps.py -k nonlinear_rhs"),
    Plant("second-order generalized creep forces 2e-4 too large", "jaxrail/models/second_order.py",
          "F = -h - dU_dx[:nq] + Q_nc[:nq] + Q_drive", "F = -h - dU_dx[:nq] + Q_nc[:nq] * (1 + 2e-4) + Q_drive",
          "tests/test_second_order_numpy.py -k accelerations_agree"),
)


def _copy(dest: Path) -> None:
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "out"))
        else:
            shutil.copy2(src, dest / name)


def _run(copy: Path, test: str, timeout: float) -> tuple[int, float, str]:
    node, _, select = test.partition(" -k ")
    cmd = [sys.executable, "-m", "pytest", "-q", "-x", "-n", "0", "-p", "no:cacheprovider", "-o", "addopts=",
           str(copy / node)]
    if select:
        cmd += ["-k", select.strip("'\"")]
    env = {**os.environ, "JAXRAIL_CACHE_DIR": "off", "PYTHONPATH": str(copy), "MPLBACKEND": "Agg"}
    t = time.perf_counter()
    proc = subprocess.run(cmd, cwd=copy, env=env, capture_output=True, text=True, timeout=timeout)
    return proc.returncode, time.perf_counter() - t, proc.stdout[-3000:] + proc.stderr[-2000:]


def plant(p: Plant, timeout: float = 600.0) -> dict:
    """Plant ``p`` in a fresh copy of the project and run its test: ``{"name", "caught", "returncode", ...}``."""
    with tempfile.TemporaryDirectory(prefix="jaxrail-plant-") as tmp:
        copy = Path(tmp)
        _copy(copy)
        target = copy / p.path
        text = target.read_text(encoding="utf-8")
        count = text.count(p.old)
        if count != 1:
            return {"name": p.name, "caught": False, "returncode": None, "seconds": 0.0,
                    "why": f"the original text occurs {count} times in {p.path}, not once"}
        target.write_text(text.replace(p.old, p.new), encoding="utf-8")
        # where the test process will import jaxrail from (an editable install's finder included), without
        # importing it: finding the package runs none of its code
        find = "import importlib.util as u; print(u.find_spec('jaxrail').origin)"
        where = subprocess.run([sys.executable, "-c", find], cwd=copy,
                               env={**os.environ, "PYTHONPATH": str(copy), "JAXRAIL_CACHE_DIR": "off"},
                               capture_output=True, text=True, timeout=timeout).stdout.strip()
        if not where.startswith(str(copy)):
            return {"name": p.name, "caught": False, "returncode": None, "seconds": 0.0,
                    "why": f"the test process imports jaxrail from {where!r}, not from the planted copy"}
        rc, seconds, out = _run(copy, p.test, timeout)
    # pytest: 1 = tests failed; 0 = passed (missed); other codes (collection errors, usage) are no proof
    return {"name": p.name, "caught": rc == 1, "returncode": rc, "seconds": seconds, "test": p.test,
            "why": "" if rc == 1 else out}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=None, help="run the plants whose name contains this text")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per plant")
    args = ap.parse_args(argv)
    chosen = [p for p in PLANTS if args.only is None or args.only in p.name]
    results = []
    for p in chosen:
        r = plant(p, args.timeout)
        results.append(r)
        print(f"{'caught' if r['caught'] else 'MISSED':7s} {r['seconds']:6.1f} s  {p.name}  <- {p.test}", flush=True)
        if not r["caught"]:
            print("   ", r["why"][-1500:].replace("\n", "\n    "))
    missed = sum(not r["caught"] for r in results)
    print(f"{len(results) - missed} of {len(results)} planted errors caught")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
