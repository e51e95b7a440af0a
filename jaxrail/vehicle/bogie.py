"""A bogie vehicle: a body on bogie frames, each bogie on its wheelsets (SI units, validated at construction).

The description of :class:`BogieVehicle` is what :class:`jaxrail.SuspendedModel` needs for the lateral dynamics
of a coach on two (or more) bogies; the equations are in :mod:`jaxrail.models.bogie` and ``docs/suspensions.md``.

Layout (report frame: ``x`` forward, ``y`` to the right, ``z`` down; heights are measured *up* from the rail top)::

    body centre of mass at x = 0, height body_cg_height
    bogie j centre at x = bogie_positions[j]                 (j = 0 the leading bogie)
    wheelset k of each bogie at x = bogie_positions[j] + bogie_axle_positions[k]
    wheelset i = j * n_per_bogie + k                          (axle order: bogie by bogie, front to back)

Per axle box (two per wheelset, at ``y = +-primary_half_spacing`` for the longitudinal springs and
``+-primary_vertical_half_spacing`` for the vertical ones): primary longitudinal, lateral and vertical springs and
viscous dampers, acting between the wheelset centre and the bogie frame. Per bogie and side: secondary lateral
and vertical springs and dampers at ``y = +-secondary_half_spacing`` and height ``secondary_height``; per bogie a
secondary yaw stiffness, an anti-roll bar (roll stiffness between body and bogie) and two yaw dampers at
``y = +-yaw_damper_half_spacing``, each a viscous damper in series with a spring (a Maxwell element).
"""

from __future__ import annotations

import math

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array
from ..core.checks import as_array
from .display import vehicle_repr
from .fields import BOGIE_VEHICLE_FIELDS, REQUIRED
from .validation import check_bogie_vehicle
from .vehicle import GRAVITY

__all__ = ["BogieVehicle", "BOGIE_FIELDS", "PER_AXLE_BOGIE_FIELDS"]

#: name: (unit, meaning, rule) of every field; the whole table (default, per axle) is
#: :data:`jaxrail.vehicle.fields.BOGIE_VEHICLE_FIELDS`, whose module docstring lists the rules
BOGIE_FIELDS = {k: (f.unit, f.meaning, f.rule) for k, f in BOGIE_VEHICLE_FIELDS.items()}

#: fields that may have one value per axle (shape ``(n_axles,)``) instead of one number for all axles
PER_AXLE_BOGIE_FIELDS = tuple(k for k, f in BOGIE_VEHICLE_FIELDS.items() if f.shape == "axle")

_DEFAULTS = {k: f.default for k, f in BOGIE_VEHICLE_FIELDS.items() if f.default is not REQUIRED}


class BogieVehicle(eqx.Module):
    """A body on ``n_bogies`` bogie frames, each on ``n_per_bogie`` elastically guided wheelsets (SI units).

    Every field of :data:`BOGIE_FIELDS` is a keyword argument (units there; the module docstring gives the
    layout). Required: the masses, inertias, positions, the primary and secondary stiffnesses and their
    spacings, and the contact data (``rolling_radius``, ``contact_half_distance``, ``gamma0``, ``rho0``,
    ``rho0_wheel``). Defaults: steel (``young_modulus = 2.1e11``, ``poisson = 0.28``), ``friction = 0.3``,
    ``half_clearance = 0.007``, every damping 0, no anti-roll bar, no yaw dampers (``yaw_damper_rate = 0``,
    ``yaw_damper_stiffness = 1e7``), no secondary yaw stiffness.

    ``bogie_positions`` (shape ``(n_bogies,)``) and ``bogie_axle_positions`` (``(n_per_bogie,)``) fix the
    structure; the primary fields (:data:`PER_AXLE_BOGIE_FIELDS`) are one number for all axles or one value per
    axle; every other field is one number. Derived: :attr:`axle_positions`, :attr:`wheel_loads` (the static
    load of one wheel, ``g (m_body + n_b m_bogie + n m_wheelset) / (2 n)``: the coach is symmetric),
    :attr:`track_lateral_stiffness` (``inf``: the track is rigid).

    The table :data:`jaxrail.vehicle.fields.BOGIE_VEHICLE_FIELDS` gives every field's unit, meaning, rule,
    default and whether it may be per axle; :func:`jaxrail.vehicle.check_vehicle` runs the checks again.

    Raises:
        ValueError: a field missing, unknown, not finite, negative (stiffness, damping, anti-roll bar) or not
            positive (masses, inertias, spacings, heights, yaw-damper series stiffness); ``gamma0`` outside
            ``(0, pi/2)``, ``poisson`` outside ``[0, 0.5]``; a bogie without
            wheelsets (empty ``bogie_axle_positions``); a vehicle without bogies; positions that coincide;
            ``rho0_wheel <= rho0``.

    Example:
        >>> veh = jr.examples.bogie_coach(yaw_damper_rate=2e5)
        >>> veh.axle_positions        # m, front to back
    """

    body_mass: Array
    body_roll_inertia: Array
    body_yaw_inertia: Array
    body_cg_height: Array
    bogie_positions: Array
    bogie_mass: Array
    bogie_yaw_inertia: Array
    bogie_axle_positions: Array
    wheelset_mass: Array
    wheelset_yaw_inertia: Array
    primary_longitudinal_stiffness: Array
    primary_lateral_stiffness: Array
    primary_vertical_stiffness: Array
    primary_longitudinal_damping: Array
    primary_lateral_damping: Array
    primary_vertical_damping: Array
    primary_half_spacing: Array
    primary_vertical_half_spacing: Array
    secondary_lateral_stiffness: Array
    secondary_lateral_damping: Array
    secondary_vertical_stiffness: Array
    secondary_vertical_damping: Array
    secondary_half_spacing: Array
    secondary_height: Array
    secondary_yaw_stiffness: Array
    anti_roll_stiffness: Array
    yaw_damper_rate: Array
    yaw_damper_stiffness: Array
    yaw_damper_half_spacing: Array
    rolling_radius: Array
    contact_half_distance: Array
    gamma0: Array
    rho0: Array
    rho0_wheel: Array
    young_modulus: Array
    poisson: Array
    friction: Array
    half_clearance: Array

    def __init__(self, **fields):
        unknown = [k for k in fields if k not in BOGIE_FIELDS]
        if unknown:
            import difflib

            hint = difflib.get_close_matches(unknown[0], list(BOGIE_FIELDS), n=1)
            raise ValueError(f"BogieVehicle: unknown field {unknown[0]!r}" + (f"; did you mean {hint[0]!r}?" if hint
                             else "") + " (the fields are listed in jaxrail.vehicle.bogie.BOGIE_FIELDS).")
        values = {**_DEFAULTS, **fields}
        missing = [k for k in BOGIE_FIELDS if k not in values]
        if missing:
            unit, meaning = BOGIE_FIELDS[missing[0]][:2]
            raise ValueError(f"BogieVehicle: missing field {missing[0]!r}: {meaning} [{unit}]"
                             + (f" (also missing: {', '.join(missing[1:])})" if len(missing) > 1 else "") + ".")
        for name in ("bogie_positions", "bogie_axle_positions"):
            x = as_array(values[name])
            if x.ndim != 1 or x.shape[0] == 0:
                what = "a bogie without wheelsets" if name == "bogie_axle_positions" else "a vehicle without bogies"
                raise ValueError(f"BogieVehicle: {name} must be a non-empty list [m] ({what} is not a bogie "
                                 f"vehicle), got shape {x.shape}; e.g. {name} = [1.28, -1.28].")
            values[name] = x
        n = values["bogie_positions"].shape[0] * values["bogie_axle_positions"].shape[0]
        for name in BOGIE_FIELDS:
            if name in ("bogie_positions", "bogie_axle_positions"):
                continue
            x = as_array(values[name])
            ok = x.shape == () or (name in PER_AXLE_BOGIE_FIELDS and x.shape == (n,))
            if not ok:
                more = f" or have one value per axle ({n})" if name in PER_AXLE_BOGIE_FIELDS else ""
                raise ValueError(f"BogieVehicle: {name} must be one number{more} [{BOGIE_FIELDS[name][0]}], got "
                                 f"shape {x.shape}.")
            values[name] = x
        for name, x in values.items():
            setattr(self, name, x)

    def __check_init__(self):
        # the rules of BOGIE_VEHICLE_FIELDS, distinct positions, rho0_wheel > rho0 (traced leaves skipped)
        check_bogie_vehicle(self)

    def __repr__(self):
        return vehicle_repr(self, BOGIE_VEHICLE_FIELDS)

    # -- structure and derived quantities -----------------------------------------------------------------------
    @property
    def n_bogies(self) -> int:
        return self.bogie_positions.shape[-1]

    @property
    def n_per_bogie(self) -> int:
        """Wheelsets per bogie."""
        return self.bogie_axle_positions.shape[-1]

    @property
    def n_axles(self) -> int:
        return self.n_bogies * self.n_per_bogie

    @property
    def axle_bogie(self) -> np.ndarray:
        """Index of the bogie of each wheelset, ``(n_axles,)`` (static)."""
        return np.repeat(np.arange(self.n_bogies), self.n_per_bogie)

    @property
    def axle_offsets(self) -> Array:
        """Position of each wheelset from its bogie centre, ``(n_axles,)`` [m]."""
        return jnp.tile(self.bogie_axle_positions, self.n_bogies)

    @property
    def axle_positions(self) -> Array:
        """Position of each wheelset from the body's centre of mass, ``(n_axles,)`` [m]."""
        return self.bogie_positions[self.axle_bogie] + self.axle_offsets

    @property
    def total_mass(self) -> Array:
        return self.body_mass + self.n_bogies * self.bogie_mass + self.n_axles * self.wheelset_mass

    @property
    def wheel_loads(self) -> Array:
        """Static load of one wheel, per axle ``(n_axles,)`` [N] (the same on every axle)."""
        return jnp.full((self.n_axles,), GRAVITY * self.total_mass / (2 * self.n_axles))

    @property
    def track_lateral_stiffness(self) -> Array:
        """``inf``: the bogie model runs on a rigid track."""
        return jnp.asarray(math.inf)

    def per_axle(self, name: str) -> Array:
        """A primary field as ``(n_axles,)`` (a scalar broadcast)."""
        return jnp.broadcast_to(getattr(self, name), (self.n_axles,))

    @property
    def wheelset_yaw_stiffness(self) -> Array:
        """Yaw stiffness of each wheelset relative to its bogie, ``2 k_x d^2`` [N m/rad]."""
        return 2 * self.per_axle("primary_longitudinal_stiffness") * self.per_axle("primary_half_spacing") ** 2

    @property
    def wheelset_lateral_stiffness(self) -> Array:
        """Lateral stiffness of each wheelset relative to its bogie, ``2 k_y`` [N/m]."""
        return 2 * self.per_axle("primary_lateral_stiffness")
