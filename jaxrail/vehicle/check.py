"""``check_vehicle``: every check of a vehicle's constructor, run again on any vehicle, single or batched."""

from __future__ import annotations

from .bogie import BogieVehicle
from .suspended import SuspendedVehicle
from .validation import check_bogie_vehicle, check_frame_vehicle, check_suspension
from .vehicle import Vehicle

__all__ = ["check_vehicle"]


def check_vehicle(vehicle) -> None:
    """Raise ``ValueError`` unless every element of ``vehicle`` satisfies its class's field table and preconditions.

    ``vehicle``: a :class:`jaxrail.Vehicle`, :class:`jaxrail.SuspendedVehicle` (its frame included) or
    :class:`jaxrail.BogieVehicle`, single or batched (leaves with leading batch axes, e.g. returned by
    ``jax.vmap``). The checks run on the host, in numpy, on concrete values; traced leaves (inside ``jit``,
    ``vmap``, ``grad``) are skipped, as in the constructors. They are the constructor's: each field's rule of
    :mod:`jaxrail.vehicle.fields` (finite, ``> 0``, ``>= 0``, ...), then the preconditions that join fields
    (``rho0_wheel > rho0``, static stability in roll and pitch, the centre of mass, the loads).

    Raises:
        ValueError: naming the class, the field, the rule with its unit and meaning, and the value found (for a
            batch, the first failing element and its index), e.g. ``"Vehicle: body_mass must be > 0 [kg] (body
            mass), got -1.0."``; ``TypeError`` for an object that is not one of the three vehicle classes.

    Example:
        >>> batch = jax.vmap(lambda c: jr.set_param(jr.examples.two_axle(), "damper_rate", c))(jnp.array([0.0, -1.0]))
        >>> jr.vehicle.check_vehicle(batch)      # ValueError: ... got [-1. -1.] in element 1 of a batch of (2,)
    """
    if isinstance(vehicle, Vehicle):
        check_frame_vehicle(vehicle)
    elif isinstance(vehicle, SuspendedVehicle):
        check_frame_vehicle(vehicle.frame)
        check_suspension(vehicle)
    elif isinstance(vehicle, BogieVehicle):
        check_bogie_vehicle(vehicle)
    else:
        raise TypeError(f"check_vehicle: expected a jaxrail.Vehicle, SuspendedVehicle or BogieVehicle, got "
                        f"{type(vehicle).__name__}.")

