"""A vehicle whose contact parameters come from wheel and rail profiles (linearized at the centred position)."""

from __future__ import annotations

import equinox as eqx
import jax.numpy as jnp

from ..core._custom_types import ArrayLike
from ..profiles.base import AbstractRailProfile, AbstractWheelProfile
from .linearization import contact_linearization

__all__ = ["vehicle_with_profiles"]


def vehicle_with_profiles(vehicle, wheel: AbstractWheelProfile, rail: AbstractRailProfile, gauge: ArrayLike = 1.435,
                          rail_inclination: ArrayLike = 1 / 40, rolling_radius: ArrayLike | None = None, *,
                          flange_back_spacing: ArrayLike = 1.360):
    """A copy of ``vehicle`` with its contact fields taken from profiles (linearized at the centre).

    Replaces ``gamma0``, ``rho0``, ``rho0_wheel``, ``contact_half_distance`` and ``rolling_radius`` (the last
    being the centred rolling radius; ``rolling_radius`` here is the nominal one at the tape circle, default
    the vehicle's) by :func:`contact_linearization` with ``eqx.tree_at``. ``vehicle``: a :class:`jaxrail.Vehicle`
    or :class:`jaxrail.BogieVehicle`, or a :class:`jaxrail.SuspendedVehicle` (its frame's fields are replaced).
    ``gauge`` [m], ``rail_inclination`` [-] (the cant, 1/40 by default), ``flange_back_spacing`` [m].

    Raises:
        ValueError: the vehicle's preconditions fail with the new values (e.g. ``rho0_wheel <= rho0``).

    Example:
        >>> veh = jr.vehicle_with_profiles(jr.examples.two_axle(), jr.profiles.s1002(), jr.profiles.uic60())
        >>> float(veh.gamma0)        # rad, the central contact angle of S1002 on UIC60 at 1:40
    """
    from ..vehicle import SuspendedVehicle

    if isinstance(vehicle, SuspendedVehicle):
        frame = vehicle_with_profiles(vehicle.frame, wheel, rail, gauge, rail_inclination, rolling_radius,
                                      flange_back_spacing=flange_back_spacing)
        return eqx.tree_at(lambda v: v.frame, vehicle, frame)
    r_nom = vehicle.rolling_radius if rolling_radius is None else rolling_radius
    lin = contact_linearization(wheel, rail, gauge=gauge, rail_inclination=rail_inclination, rolling_radius=r_nom,
                                flange_back_spacing=flange_back_spacing)
    like = lambda old, new: jnp.asarray(new, dtype=jnp.result_type(old, float))  # noqa: E731
    new = eqx.tree_at(
        lambda v: (v.gamma0, v.rho0, v.rho0_wheel, v.contact_half_distance, v.rolling_radius),
        vehicle,
        (like(vehicle.gamma0, lin.gamma0), like(vehicle.rho0, lin.rho0), like(vehicle.rho0_wheel, lin.rho0_wheel),
         like(vehicle.contact_half_distance, lin.contact_half_distance),
         like(vehicle.rolling_radius, lin.rolling_radius)),
    )
    new.__check_init__()  # tree_at bypasses the constructor: re-run the Vehicle preconditions (e.g. rho0* > rho0)
    return new
