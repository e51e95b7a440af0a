"""Vehicle files that name their wheel and rail profiles: ``jr.load_vehicle``.

:mod:`jaxrail.vehicle.io` reads and checks the file at the ground floor; a ``[profiles]`` section (``wheel``,
``rail``: built-in names or files relative to the vehicle file, ``inclination``, ``gauge``) is applied here, a
level up, where the profiles and the contact geometry are: the profiles are read by :func:`jaxrail.profiles.read`
and the contact values computed by :func:`jaxrail.vehicle_with_profiles`.
"""

from __future__ import annotations

import os

from ..geometry.factory import vehicle_with_profiles
from ..vehicle import Vehicle
from ..vehicle import io as _io
from .base import AbstractRailProfile, AbstractWheelProfile
from .readers import read

__all__ = ["load_vehicle", "apply_profiles"]


def _kind_for(file: str, key: str):
    """``kind`` for reading: a plain-text file cannot tell wheel from rail, the key does (names and the other
    formats know their kind)."""
    ext = os.path.splitext(file)[1].lower()
    return None if ext in ("", ".prw", ".prr", ".whl", ".ban") else key


def read_vehicle_profiles(profiles: dict):
    """``(wheel, rail)``: the profiles a vehicle file's ``[profiles]`` section names, read and checked.

    ``profiles``: ``{"wheel", "rail", ...}`` as :func:`jaxrail.vehicle.io.read_vehicle_file` returns it (built-in
    names or file paths). Raises ``ValueError`` naming the key for an unreadable profile or a wheel given as a rail.

    Example:
        >>> wheel, rail = read_vehicle_profiles({"wheel": "S1002", "rail": "UIC60"})
    """
    chosen = {}
    for key, cls in (("wheel", AbstractWheelProfile), ("rail", AbstractRailProfile)):
        try:
            chosen[key] = read(profiles[key], kind=_kind_for(profiles[key], key))
        except ValueError as err:
            raise ValueError(f"{key}: {err}") from None
        if not isinstance(chosen[key], cls):
            other = "rail" if key == "wheel" else "wheel"
            raise ValueError(f"{key} = {profiles[key]!r} is a {other} profile; give a {key} profile "
                             "(built-in: jr.profiles.shipped()).")
    return chosen["wheel"], chosen["rail"]


def apply_profiles(vehicle: Vehicle, profiles: dict) -> Vehicle:
    """``vehicle`` with ``gamma0``, ``rho0``, ``rho0_wheel``, ``contact_half_distance`` and the centred
    ``rolling_radius`` from the profiles of a vehicle file's ``[profiles]`` section.

    ``profiles``: ``{"wheel", "rail", "gauge", "inclination"}`` as :func:`jaxrail.vehicle.io.read_vehicle_file`
    returns it. Raises ``ValueError`` naming the key for an unreadable profile or a wheel given as a rail.
    """
    chosen = {}
    for key, cls in (("wheel", AbstractWheelProfile), ("rail", AbstractRailProfile)):
        try:
            chosen[key] = read(profiles[key], kind=_kind_for(profiles[key], key))
        except ValueError as err:
            raise ValueError(f"{key}: {err}") from None
        if not isinstance(chosen[key], cls):
            other = "rail" if key == "wheel" else "wheel"
            raise ValueError(f"{key} = {profiles[key]!r} is a {other} profile; give a {key} profile "
                             "(built-in: jr.profiles.shipped()).")
    return vehicle_with_profiles(vehicle, chosen["wheel"], chosen["rail"], gauge=profiles["gauge"],
                                 rail_inclination=profiles["inclination"])


def load_vehicle(path) -> Vehicle:
    """Read a vehicle file (TOML, SI units; the README's key table), with the profiles it names applied.

    The keys are the :class:`jaxrail.Vehicle` field names, under ``[vehicle]`` or at the top of the file. With a
    ``[profiles]`` section the contact values (``gamma0``, ``rho0``, ``rho0_wheel``, ``contact_half_distance``
    and the centred ``rolling_radius``) come from the wheel and rail profiles, by :func:`jaxrail.vehicle_with_profiles`
    at the given gauge and rail inclination.

    Raises:
        ValueError: naming the file, the key and the fix (wrong type, unknown or misspelt key or section,
            missing key, list of the wrong length, an unknown profile, or a physical precondition of
            :class:`jaxrail.Vehicle`).

    Example:
        >>> veh = jr.load_vehicle("wagon.toml")
        >>> jr.critical_speed_physical(veh)
    """
    return _io.load_vehicle(path, apply_profiles=apply_profiles)
