"""The physical vehicle of de Pater's report: one rigid frame on ``n`` rigidly guided wheelsets (SI units).

Every field is an array leaf, so a vehicle can be swept (``vmap``) and differentiated (``grad``) as a whole; the
preconditions of docs/theory.md §3 are checked at construction on concrete values, with messages that say what
to change.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core.checks import as_array, is_concrete
from ..core._custom_types import Array
from .fields import GRAVITY, REQUIRED, VEHICLE_FIELDS
from .display import vehicle_repr
from .validation import check_frame_vehicle

__all__ = ["Vehicle", "GRAVITY", "DEFAULTS", "PER_AXLE_FIELDS", "INFINITE_ALLOWED"]


#: fields that may be left out, with their values (``wheel_loads = None``: from force and moment balance)
DEFAULTS = {k: f.default for k, f in VEHICLE_FIELDS.items() if f.default is not REQUIRED}

#: fields that may be ``inf``, and what ``inf`` means; every other field must be finite
INFINITE_ALLOWED = {k: f.inf for k, f in VEHICLE_FIELDS.items() if f.rule == "+inf"}

#: fields with one value per axle (a scalar is broadcast to all axles); axle_positions and wheel_loads are lists
PER_AXLE_FIELDS = tuple(k for k, f in VEHICLE_FIELDS.items() if f.shape == "axle" and k != "wheel_loads")


def _host(x):
    """``x`` as a numpy array when concrete (checks then cost no JAX dispatch or compilation), else the tracer."""
    return np.asarray(x) if is_concrete(x) else x


def _static_wheel_loads(total_weight, a):
    """Static vertical wheel loads ``Q_oi`` [N] from force and moment balance (minimum-norm for ``n > 2``).

    Computed in numpy on concrete values, in JAX (differentiable) on traced ones.
    """
    xp = np if is_concrete(total_weight, a) else jnp
    total_weight, a = (np.asarray(total_weight), np.asarray(a)) if xp is np else (total_weight, a)
    n = a.shape[-1]
    # unknowns: axle loads P_i = 2 Q_oi; sum P_i = G, sum P_i a_i = 0 (moments about the centre of mass)
    Amat = xp.stack([xp.ones(n), a])
    P = Amat.T @ xp.linalg.solve(Amat @ Amat.T, xp.stack([total_weight, xp.zeros_like(total_weight)]))
    return P / 2


class Vehicle(eqx.Module):
    """A single rigid frame with ``n`` wheelsets without lateral or longitudinal play (report chapter 2), SI units.

    Body ("caisse", index 0):
        body_mass [kg]; body_roll_inertia ``I_xo``, body_pitch_inertia ``I_yo``, body_yaw_inertia ``I_zo`` [kg m^2]
        about the body's own centre of mass; cg_height ``h`` [m], height of the body's centre of mass above the
        plane of the axle centres; body_cg_offset ``a_o`` [m] (longitudinal, from the vehicle's centre of mass);
        body_roll_yaw_product ``I_xzo`` [kg m^2] (default 0).
    Wheelsets (arrays of shape ``(n,)``, or scalars broadcast to all axles):
        axle_positions ``a_i`` [m] from the vehicle's centre of mass (positive forward); wheelset_mass [kg];
        wheelset_roll_inertia ``I_i`` and wheelset_yaw_inertia [kg m^2] (about the wheelset centre),
        wheelset_spin_inertia ``I_yi`` [kg m^2] (about the axle).
    Suspension (per axle: sum over its two springs / dampers):
        spring_rate ``c_i`` [N/m], damper_rate ``k_i`` [N s/m], suspension_half_track ``b_i`` [m].
    Contact in the central position (docs/theory.md §0 Conventions):
        contact_half_distance ``b`` [m], rolling_radius ``r`` [m], gamma0 ``gamma_0`` [rad] (central contact
        angle), rho0 [m] (rail-head transverse radius), rho0_wheel ``rho0*`` [m] (wheel-tread transverse radius,
        positive for a hollow tread, ``rho0* > rho0``; ``inf`` for a cone), young_modulus ``E`` [Pa],
        poisson ``nu`` [-], friction ``mu`` [-], half_clearance ``sigma`` [m] (half the lateral play of a wheelset
        in the track: the reference length of (54,23a)).
    Track: track_lateral_stiffness ``c_r`` [N/m] (``inf``: rigid track, the linear model's assumption).
    wheel_loads ``Q_oi`` [N] (shape ``(n,)``): static vertical load of one wheel of axle ``i``; ``None`` computes
    them from force and moment balance (exact for ``n <= 2``, minimum-norm distribution for ``n > 2``).

    Every field's unit, meaning, rule and default are in :data:`jaxrail.vehicle.fields.VEHICLE_FIELDS`;
    :func:`jaxrail.vehicle.check_vehicle` runs these checks again on any vehicle, a batched one included.

    Raises:
        ValueError: for a non-physical vehicle (docs/theory.md §3), naming the field: a value that is NaN or
            infinite (``inf`` is allowed only where it has a meaning: ``rho0_wheel``, a cone, and
            ``track_lateral_stiffness``, a rigid track); non-positive masses, inertias, radii, loads or spring
            rates; a negative damper rate or cg_height; ``poisson`` outside ``[0, 0.5]``; ``gamma0`` outside
            ``(0, pi/2)`` (at 0: no conicity, no hunting mode); ``rho0_wheel <= rho0``; a body inertia tensor that is
            not positive definite; a body statically unstable in roll (``c ell_cb^2 <= G_o h``)
            or pitch; centre of mass not at the origin of ``a_i``; loads that do not carry the weight.

    Example:
        >>> veh = jr.examples.two_axle()
        >>> jr.critical_speed_physical(veh)        # m/s
    """

    body_mass: Array = eqx.field(converter=as_array)
    body_roll_inertia: Array = eqx.field(converter=as_array)
    body_pitch_inertia: Array = eqx.field(converter=as_array)
    body_yaw_inertia: Array = eqx.field(converter=as_array)
    cg_height: Array = eqx.field(converter=as_array)
    axle_positions: Array = eqx.field(converter=as_array)
    wheelset_mass: Array = eqx.field(converter=as_array)
    wheelset_roll_inertia: Array = eqx.field(converter=as_array)
    wheelset_spin_inertia: Array = eqx.field(converter=as_array)
    wheelset_yaw_inertia: Array = eqx.field(converter=as_array)
    spring_rate: Array = eqx.field(converter=as_array)
    damper_rate: Array = eqx.field(converter=as_array)
    suspension_half_track: Array = eqx.field(converter=as_array)
    contact_half_distance: Array = eqx.field(converter=as_array)
    rolling_radius: Array = eqx.field(converter=as_array)
    gamma0: Array = eqx.field(converter=as_array)
    rho0: Array = eqx.field(converter=as_array)
    rho0_wheel: Array = eqx.field(converter=as_array)
    young_modulus: Array = eqx.field(converter=as_array)
    poisson: Array = eqx.field(converter=as_array)
    friction: Array = eqx.field(converter=as_array)
    half_clearance: Array = eqx.field(converter=as_array)
    track_lateral_stiffness: Array = eqx.field(converter=as_array)
    body_cg_offset: Array = eqx.field(converter=as_array)
    body_roll_yaw_product: Array = eqx.field(converter=as_array)
    wheel_loads: Array = eqx.field(converter=as_array)

    def __init__(self, **fields):
        names = [f for f in self.__dataclass_fields__]
        unknown = sorted(set(fields) - set(names))
        if unknown:
            raise ValueError(f"Vehicle: unknown field(s) {unknown}; valid fields are {names}.")
        defaults = DEFAULTS
        missing = sorted(n for n in names if n not in fields and n not in defaults)
        if missing:
            raise ValueError(f"Vehicle: missing required field(s) {missing} (SI units; see the Vehicle docstring).")
        values = {**defaults, **fields}
        a = as_array(values["axle_positions"])
        if a.ndim != 1 or a.shape[0] < 1:
            raise ValueError(f"Vehicle: axle_positions must be a 1-D array of the n axle positions [m], got {a}.")
        n = a.shape[0]
        per_axle = PER_AXLE_FIELDS
        for name in per_axle:
            x = as_array(values[name])
            if x.ndim == 0:
                x = as_array(np.full((n,), np.asarray(x))) if is_concrete(x) else jnp.full((n,), x)
            if x.shape != (n,):
                raise ValueError(f"Vehicle: {name} must be a scalar or have one value per axle ({n}), got shape {x.shape}.")
            values[name] = x
        values["axle_positions"] = a
        for name in names:
            if name not in per_axle and name not in ("axle_positions", "wheel_loads"):
                x = as_array(values[name])
                if x.ndim != 0 and is_concrete(x):
                    raise ValueError(f"Vehicle: {name} must be a scalar, got shape {x.shape}.")
                values[name] = x
        if values["wheel_loads"] is None:
            G = GRAVITY * (_host(values["body_mass"]) + _host(values["wheelset_mass"]).sum())
            values["wheel_loads"] = as_array(_static_wheel_loads(G, _host(a)))
        else:
            q = as_array(values["wheel_loads"])
            if q.shape != (n,):
                raise ValueError(f"Vehicle: wheel_loads must have one value per axle ({n}), got shape {q.shape}.")
            values["wheel_loads"] = q
        for name in names:
            setattr(self, name, values[name])

    def __check_init__(self):
        # the rules of VEHICLE_FIELDS, then the preconditions that join fields; on numpy copies of the concrete
        # leaves (no JAX dispatch), traced leaves skipped
        check_frame_vehicle(self)

    def __repr__(self):
        return vehicle_repr(self, VEHICLE_FIELDS)

    @property
    def n_axles(self) -> int:
        """Number of wheelsets ``n``."""
        return self.axle_positions.shape[-1]
