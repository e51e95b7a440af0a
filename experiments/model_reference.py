"""Forces, state matrices and linear critical speeds of every vehicle model on every built-in example.

Records, for each model configuration below, the vector field and the diagnostics at three fixed states (a small
perturbation, a larger one with flange contact, the centred state), the lateral state matrix at 20 and 60 m/s,
the mechanical energy where the model defines one, and the linear critical speed in [5, 300] m/s. Use it to
check that a change of the code leaves the models' answers where they were::

    python experiments/model_reference.py --out out/ref_before.npz
    ... change the code ...
    python experiments/model_reference.py --out out/ref_after.npz --compare out/ref_before.npz

``--compare`` prints the largest relative difference per configuration and quantity (relative to the largest
entry of that quantity) and exits with 1 when one exceeds ``--rtol`` (default 1e-12).
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

import jax.numpy as jnp
import numpy as np

import jaxrail as jr


def configurations():
    """``name -> model``: every model class, its options and the built-in examples."""
    two = jr.examples.two_axle()
    elastic = jr.examples.two_axle_elastic()
    coach = jr.examples.bogie_coach()
    flexible = jr.examples.two_axle(track_lateral_stiffness=3.0e7)
    offset = jr.examples.two_axle(body_cg_offset=0.3, axle_positions=[2.0, -7.0], body_roll_yaw_product=500.0)
    kick = jr.track.LateralKick(position=10.0, amplitude=0.004, length=20.0)
    wheel, rail = jr.profiles.s1002(), jr.profiles.uic60()
    table = jr.TabulatedGeometry.from_profiles(wheel, rail, rail_inclination=1 / 40, rolling_radius=0.46)
    return {
        "first_order": jr.FirstOrderModel(two),
        "first_order_gyro_spin_hertz": jr.FirstOrderModel(two, gyroscopic=True, spin_creep=True, patch="hertz"),
        "first_order_flexible": jr.FirstOrderModel(flexible),
        "first_order_cg_offset_kick": jr.FirstOrderModel(offset, track=kick),
        "first_order_s1002": jr.FirstOrderModel(two, geometry=table),
        "first_order_polach": jr.FirstOrderModel(two, creep=jr.contact.Polach(mu=0.3)),
        "suspended": jr.SuspendedModel(elastic),
        "suspended_kick": jr.SuspendedModel(elastic, track=kick),
        "bogie": jr.SuspendedModel(coach),
        "bogie_s1002": jr.SuspendedModel(coach, geometry=table),
        "bogie_kick": jr.SuspendedModel(coach, track=kick),
        "second_order": jr.SecondOrderModel(two),
        "second_order_flexible": jr.SecondOrderModel(flexible),
        "second_order_brake": jr.SecondOrderModel(offset, traction=0.0, torque=-2000.0, spin_creep=True),
    }


def _scale(name: str) -> float:
    if name.startswith("F_yd"):
        return 200.0  # N
    if name in ("s", "s_dot"):
        return 0.0
    base = name.removesuffix("_dot")
    angle = base.startswith(("phi", "psi", "beta", "chi"))
    size = 1.0e-3 if angle else 2.0e-3
    return size * (20.0 if name.endswith("_dot") else 1.0)


def states(model):
    """Three states: a small perturbation, one with a wheelset in flange contact, the centred state."""
    rng = np.random.default_rng(7)
    scale = np.array([_scale(n) for n in model.state_names])
    centred = np.asarray(model.centred_state())
    small = centred + scale * rng.standard_normal(scale.shape)
    large = centred + 3.0 * scale * rng.standard_normal(scale.shape)
    shift = np.asarray(model.initial_state(float(model.flange_clearance) + 0.002))
    large = large + shift
    return np.stack([small, large, centred])


def record(name, model):
    """Arrays of one configuration, keyed ``name/quantity``."""
    out = {}
    args = model.solver_args(30.0, 0.2)
    t = 0.3
    ys = jnp.asarray(states(model))
    out[f"{name}/states"] = np.asarray(ys)
    out[f"{name}/vector_field"] = np.stack([np.asarray(model.vector_field(t, y, args)) for y in ys])
    diags = [model.diagnostics(t, y, args) for y in ys]
    for field in ("y", "YQ", "lateral_acceleration", "traction", "N", "Tx", "Ty", "Y", "Q", "H", "creepage_x",
                  "creepage_y", "flange"):
        if getattr(diags[0], field) is not None:
            out[f"{name}/diag_{field}"] = np.stack([np.asarray(getattr(d, field)) for d in diags])
    energy = _energy(model, t, ys, args)
    if energy is not None:
        out[f"{name}/energy"] = energy
    out[f"{name}/J20"] = np.asarray(jr.linearize(model, 20.0))
    out[f"{name}/J60"] = np.asarray(jr.linearize(model, 60.0))
    out[f"{name}/critical_speed"] = np.array(float(jr.linear_critical_speed(model, 5.0, 300.0)))
    return out


def _energy(model, t, ys, args):
    """The mechanical energy at each state, ``None`` where the model defines none."""
    try:
        return np.array([float(model.energy(t, y, args)) for y in ys])
    except NotImplementedError:
        return None
    except (TypeError, IndexError, ValueError):  # jaxrail 0.1.0's FirstOrderModel.energy(state, t, speed)
        return np.array([float(model.energy(y, t, args[:2])) for y in ys])


def compare(new: dict, old: dict, rtol: float) -> int:
    """Print, per configuration, the largest relative difference (to the largest entry of each quantity) and its
    quantity, the critical speeds before and after, and the quantities above ``rtol``; 1 if any is above."""
    bad = []
    for conf in sorted({k.split("/")[0] for k in old}):
        errs = {}
        for key in (k for k in old if k.startswith(conf + "/") and not k.endswith("/states")):
            quantity = key.split("/", 1)[1]
            if key not in new or np.shape(new[key]) != np.shape(old[key]):
                errs[quantity] = math.inf
                continue
            a, b = np.asarray(new[key], float), np.asarray(old[key], float)
            fin = np.isfinite(b)
            if not (np.array_equal(np.isfinite(a), fin) and np.array_equal(a[~fin], b[~fin], equal_nan=True)):
                errs[quantity] = math.inf
                continue
            ref = np.max(np.abs(b[fin])) if fin.any() else 0.0
            errs[quantity] = float(np.max(np.abs(a[fin] - b[fin])) / ref) if ref > 0 else 0.0
        worst = max(errs, key=errs.get)
        moved = sorted(q for q, e in errs.items() if e > rtol)
        bad += [f"{conf}/{q}" for q in moved]
        vc = f"{float(old[conf + '/critical_speed']):.4f} -> {float(new.get(conf + '/critical_speed', np.nan)):.4f}"
        print(f"{conf:32s} largest {errs[worst]:9.2e} ({worst}); V_c {vc} m/s"
              + (f"; above {rtol:g}: {', '.join(moved)}" if moved else ""))
    print(f"{len(bad)} quantities above {rtol:g}")
    return 1 if bad else 0


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="out/model_reference.npz")
    p.add_argument("--compare", default=None, help="an earlier record to compare with")
    p.add_argument("--rtol", type=float, default=1e-12)
    p.add_argument("--only", default=None, help="comma-separated configuration names")
    a = p.parse_args(argv)
    confs = configurations()
    if a.only:
        confs = {k: v for k, v in confs.items() if k in a.only.split(",")}
    data = {}
    for name, model in confs.items():
        t0 = time.perf_counter()
        data.update(record(name, model))
        print(f"{name:32s} V_c = {float(data[name + '/critical_speed']):8.3f} m/s  ({time.perf_counter() - t0:.1f} s)",
              flush=True)
        pathlib.Path(a.out).parent.mkdir(parents=True, exist_ok=True)
        np.savez(a.out, **data)  # after every configuration: a long run keeps what it has
    print(f"wrote {a.out}")
    if a.compare:
        old = dict(np.load(a.compare))
        if a.only:
            old = {k: v for k, v in old.items() if k.split("/")[0] in confs}
        return compare(data, old, a.rtol)
    return 0


if __name__ == "__main__":
    sys.exit(main())
