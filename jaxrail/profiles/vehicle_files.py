"""The wheel and rail profiles that a vehicle file's ``[profiles]`` section names, read and checked.

:mod:`jaxrail.vehicle.io` reads and checks the file at the ground floor; :func:`read_vehicle_profiles` reads the
profiles it names (built-in names, or files relative to the vehicle file). Applying them to the vehicle needs the
contact geometry, a floor above the profiles: ``jr.load_vehicle`` is
:func:`jaxrail.geometry.vehicle_files.load_vehicle`, which calls this function and
:func:`jaxrail.vehicle_with_profiles`. This module imports nothing from :mod:`jaxrail.geometry`.
"""

from __future__ import annotations

import os

from .base import AbstractRailProfile, AbstractWheelProfile
from .readers import read

__all__ = ["read_vehicle_profiles"]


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
