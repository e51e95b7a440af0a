"""The checks of a vehicle against its field table, by class (host-side, every element of a batch).

The constructors of :class:`~jaxrail.Vehicle`, :class:`~jaxrail.SuspendedVehicle` and
:class:`~jaxrail.BogieVehicle` run them on concrete values; :func:`jaxrail.vehicle.check_vehicle` runs them again
on any vehicle, also one made by ``eqx.tree_at`` or returned batched by ``jax.vmap``, and says which element fails.
This module sits below the classes (it imports only the tables), so that they can call it.
"""

from __future__ import annotations

import numpy as np

from ..core.checks import is_concrete, require
from .fields import BOGIE_VEHICLE_FIELDS, GRAVITY, SUSPENDED_FIELDS, VEHICLE_FIELDS, rule_holds, rule_text

__all__ = ["check_fields", "check_frame_vehicle", "check_suspension", "check_bogie_vehicle"]

def _host(x):
    """``x`` as a numpy array when concrete (checks then cost no JAX dispatch or compilation), else the tracer."""
    return np.asarray(x) if is_concrete(x) else x


def _show(x, ok, ndim: int) -> str:
    """The offending value: the whole field for one vehicle, else the first failing element and its index."""
    x, ok = np.asarray(x), np.broadcast_to(np.asarray(ok), np.shape(x))
    if x.ndim <= ndim:
        return str(x)
    idx = tuple(int(i) for i in np.argwhere(~ok)[0])
    batch = idx[: x.ndim - ndim]
    return f"{x[batch]} in element {batch if len(batch) > 1 else batch[0]} of a batch of {x.shape[: x.ndim - ndim]}"


def _ndim(field) -> int:
    return 0 if field.shape == "one" else 1


def _hint(field) -> str:
    return f": {field.hint.rstrip('.')}." if field.hint else "."


def check_fields(values: dict, table: dict, cls: str) -> None:
    """Each field of ``values`` (numpy arrays, or tracers: skipped) against its rule in ``table``.

    Non-finite values are refused first, so that the message names the field given rather than a consequence.
    """
    for name, f in table.items():
        x = values[name]
        if x is None or not is_concrete(x):
            continue
        if f.rule == "+inf":
            ok = ~np.isnan(x) & (x != -np.inf)
            if not ok.all():
                raise ValueError(f"{cls}: {name} must be a number or inf ({f.inf}), > 0 [{f.unit}] ({f.meaning}), "
                                 f"got {_show(x, ok, _ndim(f))}.")
        else:
            ok = np.isfinite(x)
            if not ok.all():
                raise ValueError(f"{cls}: {name} must be a finite number [{f.unit}] ({f.meaning}), got "
                                 f"{_show(x, ok, _ndim(f))}" + (f" ({f.inf})." if f.inf else _hint(f)))
    for name, f in table.items():
        x = values[name]
        if x is None or not is_concrete(x) or f.rule in ("x", "pos"):
            continue
        ok = rule_holds(f.rule, x)
        if not ok.all():
            what = rule_text(f.rule).replace("or inf", f"[{f.unit}] or inf") if f.rule == "+inf" else \
                f"{rule_text(f.rule)} [{f.unit}]"
            zero = "; 0: none" if f.rule == "0+" and "0: none" not in f.meaning else ""
            raise ValueError(f"{cls}: {name} must be {what} ({f.meaning}{zero}), got {_show(x, ok, _ndim(f))}"
                             + _hint(f))


def _check_frame(v: dict) -> None:
    """The cross-field preconditions of a :class:`Vehicle` (docs/theory.md §3), on every element of a batch."""
    require(
        v["body_roll_yaw_product"] ** 2 < v["body_roll_inertia"] * v["body_yaw_inertia"],
        "Vehicle: the body's inertia tensor is not positive definite: body_roll_yaw_product^2 = "
        f"{v['body_roll_yaw_product'] ** 2} kg^2 m^4 >= body_roll_inertia * body_yaw_inertia = "
        f"{v['body_roll_inertia'] * v['body_yaw_inertia']} kg^2 m^4. Reduce body_roll_yaw_product.",
    )
    require(
        v["rho0_wheel"] > v["rho0"],
        "Vehicle: the wheel-tread transverse radius rho0_wheel (rho0*) must exceed the rail-head radius rho0 "
        f"(got rho0*={v['rho0_wheel']} m <= rho0={v['rho0']} m): the gravitational stiffness C of (54,21) "
        "would be infinite or negative. Use a hollow tread radius larger than the rail radius (inf for a cone).",
    )
    ell_cb2_c = (v["spring_rate"] * v["suspension_half_track"] ** 2).sum(axis=-1)
    Go_h = GRAVITY * v["body_mass"] * v["cg_height"]
    require(
        ell_cb2_c > Go_h,
        "Vehicle: the body is statically unstable in roll: sum(c_i b_i^2) = "
        f"{ell_cb2_c} N m <= G_o h = {Go_h} N m (53,4). Stiffen the springs, widen suspension_half_track or "
        "lower cg_height.",
    )
    ell_ca2_c = (v["spring_rate"] * v["axle_positions"] ** 2).sum(axis=-1)
    require(
        ell_ca2_c > Go_h,
        "Vehicle: the body is statically unstable in pitch: sum(c_i a_i^2) = "
        f"{ell_ca2_c} N m <= G_o h = {Go_h} N m (53,4). Stiffen the springs or lengthen the wheelbase.",
    )
    moment = v["body_mass"] * v["body_cg_offset"] + (v["wheelset_mass"] * v["axle_positions"]).sum(axis=-1)
    scale = (v["body_mass"] + v["wheelset_mass"].sum(axis=-1)) * (abs(v["axle_positions"]).max(axis=-1) + 1.0)
    require(
        abs(moment) <= 1e-9 * scale,
        "Vehicle: axle_positions and body_cg_offset must be measured from the vehicle's centre of mass: "
        f"m_o a_o + sum(m_i a_i) = {moment} kg m, not 0 (44,5a).",
    )
    G = GRAVITY * (v["body_mass"] + v["wheelset_mass"].sum(axis=-1))
    require(
        abs(2 * v["wheel_loads"].sum(axis=-1) - G) <= 1e-6 * G,
        f"Vehicle: the wheel loads must carry the weight: 2 sum(Q_oi) = {2 * v['wheel_loads'].sum(axis=-1)} N, "
        f"weight G = {G} N.",
    )


def check_frame_vehicle(vehicle) -> None:
    """Every precondition of a :class:`jaxrail.Vehicle` (its constructor's check)."""
    v = {name: _host(getattr(vehicle, name)) for name in VEHICLE_FIELDS}
    check_fields(v, VEHICLE_FIELDS, "Vehicle")
    _check_frame(v)


def check_suspension(vehicle) -> None:
    """The primary-suspension fields of a :class:`jaxrail.SuspendedVehicle` (not its frame)."""
    v = {name: _host(getattr(vehicle, name)) for name in SUSPENDED_FIELDS}
    check_fields(v, SUSPENDED_FIELDS, "SuspendedVehicle")


def check_bogie_vehicle(vehicle) -> None:
    """Every precondition of a :class:`jaxrail.BogieVehicle` (its constructor's check)."""
    v = {name: _host(getattr(vehicle, name)) for name in BOGIE_VEHICLE_FIELDS}
    check_fields(v, BOGIE_VEHICLE_FIELDS, "BogieVehicle")
    for name in ("bogie_positions", "bogie_axle_positions"):
        x = v[name]
        if is_concrete(x) and x.shape[-1] > 1:
            gap = np.abs(x[..., :, None] - x[..., None, :]) + np.eye(x.shape[-1]) * 1e9
            require(gap.min(axis=(-2, -1)) > 0, f"BogieVehicle: the {name} must differ from one another [m]", got=x)
    require(v["rho0_wheel"] > v["rho0"],
            "BogieVehicle: rho0_wheel must exceed rho0 (a conformal hollow tread, or inf for a cone)",
            got=v["rho0_wheel"])
