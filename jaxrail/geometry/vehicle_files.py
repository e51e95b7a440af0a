"""Vehicle files that name their wheel and rail profiles: ``jr.load_vehicle``.

:mod:`jaxrail.vehicle.io` reads and checks the file at the ground floor; a ``[profiles]`` section (``wheel``,
``rail``: built-in names or files relative to the vehicle file, ``inclination``, ``gauge``) is applied here, where
the contact geometry is: the profiles are read by :func:`jaxrail.profiles.vehicle_files.read_vehicle_profiles`
and the contact values computed by :func:`jaxrail.vehicle_with_profiles`.
"""

from __future__ import annotations

from ..profiles.vehicle_files import read_vehicle_profiles
from ..vehicle import io as _io
from .factory import vehicle_with_profiles

__all__ = ["load_vehicle", "apply_profiles"]


def apply_profiles(vehicle, profiles: dict):
    """``vehicle`` with ``gamma0``, ``rho0``, ``rho0_wheel``, ``contact_half_distance`` and the centred
    ``rolling_radius`` from the profiles of a vehicle file's ``[profiles]`` section.

    ``vehicle``: a :class:`jaxrail.Vehicle`, :class:`jaxrail.SuspendedVehicle` (its frame) or
    :class:`jaxrail.BogieVehicle`; ``profiles``: ``{"wheel", "rail", "gauge", "inclination"}`` as
    :func:`jaxrail.vehicle.io.read_vehicle_file` returns it (gauge [m], inclination [-]). Raises ``ValueError``
    naming the key for an unreadable profile or a wheel given as a rail.

    Example:
        >>> apply_profiles(jr.examples.two_axle(), {"wheel": "S1002", "rail": "UIC60", "gauge": 1.435,
        ...                                         "inclination": 1 / 40})
    """
    wheel, rail = read_vehicle_profiles(profiles)
    return vehicle_with_profiles(vehicle, wheel, rail, gauge=profiles["gauge"],
                                 rail_inclination=profiles["inclination"])


def load_vehicle(path):
    """Read a vehicle file (TOML, SI units; the README's key table), with the profiles it names applied.

    The keys are the field names of the vehicle classes (:mod:`jaxrail.vehicle.fields`): a ``[vehicle]`` section
    (or keys at the top of the file) is a :class:`jaxrail.Vehicle`, with a ``[suspended_vehicle]`` section a
    :class:`jaxrail.SuspendedVehicle`, a ``[bogie_vehicle]`` section a :class:`jaxrail.BogieVehicle`. With a
    ``[profiles]`` section the contact values (``gamma0``, ``rho0``, ``rho0_wheel``, ``contact_half_distance``
    and the centred ``rolling_radius``) come from the wheel and rail profiles, by
    :func:`jaxrail.vehicle_with_profiles` at the given gauge and rail inclination.

    Raises:
        ValueError: naming the file, the key and the fix (wrong type, unknown or misspelt key or section,
            missing key, list of the wrong length, an unknown profile, or a physical precondition of the vehicle).

    Example:
        >>> veh = jr.load_vehicle("wagon.toml")
        >>> jr.critical_speed_physical(veh)      # m/s
    """
    return _io.load_vehicle(path, apply_profiles=apply_profiles)
