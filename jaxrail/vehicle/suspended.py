"""A vehicle with elastically guided wheelsets: the rigid frame of :class:`Vehicle` on a primary suspension.

Each wheelset is joined to the frame by two axle boxes, each with a longitudinal and a lateral spring and damper
(SI units, per axle box). The wheelset's freedoms relative to the frame are its lateral displacement and its yaw;
the longitudinal springs at ``+-d`` (the axle boxes' lateral semi-spacing) give the yaw stiffness ``2 k_x d^2``
[N m/rad] and the lateral springs the lateral stiffness ``2 k_y`` [N/m] of one wheelset relative to the frame.
"""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp
import numpy as np

from ..core._custom_types import Array
from ..core.checks import as_array, is_concrete
from .display import vehicle_repr
from .fields import SUSPENDED_FIELDS
from .validation import check_suspension
from .vehicle import Vehicle

__all__ = ["SuspendedVehicle", "PRIMARY_FIELDS"]

#: the primary-suspension fields of :class:`SuspendedVehicle` (one value per axle; a scalar is broadcast), units;
#: the whole table (meaning, rule, default) is :data:`jaxrail.vehicle.fields.SUSPENDED_FIELDS`
PRIMARY_FIELDS = {k: f.unit for k, f in SUSPENDED_FIELDS.items()}


class SuspendedVehicle(eqx.Module):
    """A rigid frame on ``n`` wheelsets, each guided by a primary suspension in the horizontal plane (SI units).

    Args:
        frame: the :class:`Vehicle` that describes the body, the wheelsets, the contact data and the vertical
            (roll and pitch) suspension; with its axles rigidly guided it is this vehicle's rigid limit.
        primary_longitudinal_stiffness: ``k_x`` [N/m per axle box], one value per axle or a scalar.
        primary_lateral_stiffness: ``k_y`` [N/m per axle box].
        primary_longitudinal_damping: ``c_x`` [N s/m per axle box] (default 0).
        primary_lateral_damping: ``c_y`` [N s/m per axle box] (default 0).
        primary_half_spacing: ``d`` [m], half the lateral distance between the two axle boxes of an axle (the
            arm of the longitudinal springs in yaw).

    Per wheelset relative to the frame: lateral stiffness ``2 k_y`` [N/m] (:attr:`wheelset_lateral_stiffness`),
    yaw stiffness ``2 k_x d^2`` [N m/rad] (:attr:`wheelset_yaw_stiffness`), dampings ``2 c_y`` and ``2 c_x d^2``.
    The springs act at the wheelset centre, in the plane of the axle centres.

    Validity: one rigid frame, wheelsets guided by linear springs and viscous dampers. Bogie frames, a
    secondary suspension and yaw dampers are not part of this description.

    The fields' units, meanings, rules and defaults are in :data:`jaxrail.vehicle.fields.SUSPENDED_FIELDS`; a
    vehicle file holds the frame in ``[vehicle]`` and these fields in ``[suspended_vehicle]``.

    Raises:
        ValueError: ``frame`` not a :class:`Vehicle`; a primary field with the wrong shape, not finite, negative
            (stiffness, damping) or not positive (``primary_half_spacing``). A stiffness of 0 is a free wheelset.

    Example:
        >>> veh = jr.SuspendedVehicle(jr.examples.two_axle(), primary_longitudinal_stiffness=5e6,
        ...                           primary_lateral_stiffness=2e6, primary_half_spacing=1.0)
        >>> veh.wheelset_yaw_stiffness     # N m/rad per wheelset
    """

    frame: Vehicle
    primary_longitudinal_stiffness: Array
    primary_lateral_stiffness: Array
    primary_longitudinal_damping: Array
    primary_lateral_damping: Array
    primary_half_spacing: Array

    def __init__(self, frame: Vehicle, *, primary_longitudinal_stiffness, primary_lateral_stiffness,
                 primary_half_spacing, primary_longitudinal_damping=0.0, primary_lateral_damping=0.0):
        if not isinstance(frame, Vehicle):
            raise ValueError(f"SuspendedVehicle: frame must be a jaxrail.Vehicle (body, wheelsets, contact, "
                             f"vertical suspension), got {type(frame).__name__}.")
        n = frame.n_axles
        values = dict(primary_longitudinal_stiffness=primary_longitudinal_stiffness,
                      primary_lateral_stiffness=primary_lateral_stiffness,
                      primary_longitudinal_damping=primary_longitudinal_damping,
                      primary_lateral_damping=primary_lateral_damping,
                      primary_half_spacing=primary_half_spacing)
        self.frame = frame
        for name, x in values.items():
            x = as_array(x)
            if x.ndim == 0:
                x = as_array(np.full((n,), np.asarray(x))) if is_concrete(x) else jnp.full((n,), x)
            if x.shape != (n,):
                raise ValueError(f"SuspendedVehicle: {name} must be a scalar or have one value per axle ({n}), "
                                 f"got shape {x.shape}.")
            setattr(self, name, x)

    def __check_init__(self):
        # the rules of SUSPENDED_FIELDS (the frame was checked when it was built)
        check_suspension(self)

    def __repr__(self):
        return vehicle_repr(self, SUSPENDED_FIELDS, first=f"frame={self.frame!r}")

    @property
    def n_axles(self) -> int:
        """Number of wheelsets ``n``."""
        return self.frame.n_axles

    @property
    def wheelset_lateral_stiffness(self) -> Array:
        """Lateral stiffness of each wheelset relative to the frame, ``2 k_y`` [N/m]."""
        return 2 * self.primary_lateral_stiffness

    @property
    def wheelset_yaw_stiffness(self) -> Array:
        """Yaw stiffness of each wheelset relative to the frame, ``2 k_x d^2`` [N m/rad]."""
        return 2 * self.primary_longitudinal_stiffness * self.primary_half_spacing**2
