"""Vehicle files of bogie vehicles: TOML with a ``[bogie_vehicle]`` section of :class:`BogieVehicle` fields (SI).

    # a coach on two bogies
    [bogie_vehicle]
    body_mass = 32000.0                       # kg
    bogie_positions = [9.5, -9.5]             # m
    bogie_axle_positions = [1.28, -1.28]      # m
    primary_longitudinal_stiffness = 3.1e7    # N/m per axle box: one number, or one per axle
    ...

    [profiles]                                # optional, as for a Vehicle file
    wheel = "S1002"
    rail = "UIC60"

:func:`jaxrail.load_vehicle` and :func:`jaxrail.save_vehicle` read and write these files (they recognise the
section) with the one reader and writer of :mod:`jaxrail.vehicle.io`, which reads the keys from
:data:`jaxrail.vehicle.fields.BOGIE_VEHICLE_FIELDS`; the checks name the key and the fix as for a
:class:`Vehicle` file. The functions here are that reader and writer for this one section.
"""

from __future__ import annotations

import os

from .bogie import BogieVehicle

__all__ = ["SECTION", "read_bogie_fields", "bogie_from_file", "save_bogie_vehicle"]

SECTION = "bogie_vehicle"


def read_bogie_fields(where, table, suggest=None, describe=None, is_number=None) -> dict:
    """The checked ``[bogie_vehicle]`` keys ``table`` as floats or lists of floats (``ValueError`` naming key and
    fix); ``where`` names the file and section in the messages. The last three arguments are not used (the
    reader's own helpers do their work)."""
    from .io import read_section

    nb, na = table.get("bogie_positions"), table.get("bogie_axle_positions")
    n = len(nb) * len(na) if isinstance(nb, list) and isinstance(na, list) else -1
    return read_section(where, SECTION, table, n_axles=n, axles="bogie_positions x bogie_axle_positions give")


def bogie_from_file(path, fields, profiles, apply_profiles) -> BogieVehicle:
    """Build the vehicle from checked ``fields`` (contact values from ``[profiles]`` when given), as
    :func:`jaxrail.vehicle.io.load_vehicle` does."""
    from .io import _FROM_PROFILES, _with_stand_ins

    if profiles:
        given = [k for k in _FROM_PROFILES if k in fields]
        if given:
            raise ValueError(f"{path}: {', '.join(given)} come from the [profiles] section; remove them from "
                             f"[{SECTION}], or remove [profiles].")
        if apply_profiles is None:
            raise ValueError(f"{path}: the file names profiles ([profiles]); read it with jr.load_vehicle.")
        fields = _with_stand_ins(fields, profiles)
    try:
        veh = BogieVehicle(**fields)
        return apply_profiles(veh, profiles) if profiles else veh
    except ValueError as err:
        raise ValueError(f"{path}: {str(err).removeprefix('BogieVehicle: ')}") from None


def save_bogie_vehicle(vehicle: BogieVehicle, path, *, comment: str | None = None) -> None:
    """Write ``vehicle`` as a ``[bogie_vehicle]`` file that :func:`jaxrail.load_vehicle` reads back exactly."""
    from .io import save_vehicle

    save_vehicle(vehicle, os.fspath(path), comment=comment)
