"""Vehicle files: TOML with the field names of the vehicle classes as keys, SI units; one reader, one writer.

    # a two-axle wagon
    [vehicle]
    body_mass = 20000.0            # kg
    axle_positions = [4.5, -4.5]   # m, one value per axle
    spring_rate = 2.0e6            # N/m per axle: a list, or one number for all axles
    ...

    [suspended_vehicle]            # optional: elastically guided wheelsets (a jaxrail.SuspendedVehicle)
    primary_longitudinal_stiffness = 5.0e6    # N/m per axle box: a list, or one number for all axles
    primary_lateral_stiffness = 2.0e6
    primary_half_spacing = 1.0

    [profiles]                     # optional: contact values from wheel and rail profiles
    wheel = "S1002"                # a built-in profile (jr.profiles.shipped()) or a file, relative to this file
    rail = "UIC60"
    inclination = 0.025            # rail cant (default 1/40)
    gauge = 1.435                  # m (default 1.435)

A section is named after the class whose fields it holds (:mod:`jaxrail.vehicle.fields` has the tables):
``[vehicle]`` a :class:`~jaxrail.Vehicle` (its keys may also stand at the top of the file, without the section
line); ``[vehicle]`` with ``[suspended_vehicle]`` a :class:`~jaxrail.SuspendedVehicle` whose frame is the
``[vehicle]``; ``[bogie_vehicle]`` a :class:`~jaxrail.BogieVehicle` (:mod:`jaxrail.vehicle.bogie_io`). With
``[profiles]``, ``gamma0``, ``rho0``, ``rho0_wheel`` and ``contact_half_distance`` come from the profiles (linearized
at the centred position, :func:`jaxrail.vehicle_with_profiles`) and must not be given; ``rolling_radius`` is then
the nominal radius at the tape circle. ``wheel_loads`` is derived (force and moment balance) unless given.

:func:`load_vehicle` checks the file strictly and names the key and the fix in every message: types (``true``
is not a number), unknown keys and sections (with "did you mean ..."), missing keys, list lengths, and the
physical preconditions of the class (:func:`jaxrail.vehicle.check_vehicle`). :func:`save_vehicle` writes the input
quantities only, so a file stays valid when a user edits one of them. ``jr.load_vehicle``
(:mod:`jaxrail.geometry.vehicle_files`) is :func:`load_vehicle` with the profiles applied.
"""

from __future__ import annotations

import difflib
import math
import os
import tomllib

import numpy as np

from ..core.checks import is_concrete
from .fields import BOGIE_VEHICLE_FIELDS, REQUIRED, SUSPENDED_FIELDS, VEHICLE_FIELDS
from .vehicle import GRAVITY, Vehicle, _static_wheel_loads

__all__ = ["load_vehicle", "save_vehicle", "read_vehicle_file", "read_section", "VEHICLE_KEYS", "PROFILE_KEYS",
           "SECTIONS"]

#: key: (unit, meaning) of a ``[vehicle]`` section, in the order save_vehicle writes them
VEHICLE_KEYS = {k: (f.unit, f.meaning) for k, f in VEHICLE_FIELDS.items()}

#: [profiles] key: (kind, meaning)
PROFILE_KEYS = {
    "wheel": ("name or file", "wheel profile: a built-in name (jr.profiles.shipped()) or a file path"),
    "rail": ("name or file", "rail profile: a built-in name or a file path"),
    "inclination": ("-", "rail cant toward the track centre (default 1/40)"),
    "gauge": ("m", "track gauge (default 1.435)"),
}

#: section: (class, field table) of the vehicle sections
SECTIONS = {"vehicle": ("Vehicle", VEHICLE_FIELDS), "suspended_vehicle": ("SuspendedVehicle", SUSPENDED_FIELDS),
            "bogie_vehicle": ("BogieVehicle", BOGIE_VEHICLE_FIELDS)}

_FROM_PROFILES = ("gamma0", "rho0", "rho0_wheel", "contact_half_distance")
_ALL_SECTIONS = (*SECTIONS, "profiles")


def _suggest(word, choices) -> str:
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _describe(x) -> str:
    if isinstance(x, bool):
        return f"the boolean {str(x).lower()}"
    if isinstance(x, str):
        return f"the string {x!r}"
    if isinstance(x, dict):
        return "a table"
    return repr(x)


def _check_value(where, key, field, value):
    """A number, or for per-axle and list keys a non-empty list of numbers; the message says what to write."""
    unit = field.unit
    if field.shape != "one" and isinstance(value, list):
        if not value:
            raise ValueError(f"{where}: {key} is an empty list; give one number [{unit}] per axle.")
        for i, v in enumerate(value):
            if not _is_number(v):
                raise ValueError(f"{where}: {key}[{i}] must be a number [{unit}], got {_describe(v)}; "
                                 f"write e.g. {key} = [1.0, 1.0].")
        return [float(v) for v in value]
    if field.shape == "list":
        raise ValueError(f"{where}: {key} must be a list with one number [{unit}] per axle, got "
                         f"{_describe(value)}; write e.g. {key} = [4.5, -4.5].")
    if isinstance(value, list):
        raise ValueError(f"{where}: {key} must be one number [{unit}] ({field.meaning}), got a list; write e.g. "
                         f"{key} = 1.0.")
    if not _is_number(value):
        hint = f"{key} = 1.0" if field.shape == "one" else f"{key} = 1.0 (or one value per axle)"
        raise ValueError(f"{where}: {key} must be a number [{unit}], got {_describe(value)}; write e.g. {hint}.")
    return float(value)


def read_section(where: str, section: str, data: dict, *, profiles: bool = False, n_axles=None,
                 axles: str = "axle_positions has") -> dict:
    """The checked keys of one vehicle section of a file (floats, or lists of floats).

    ``where``: the file and section, for the messages; ``section``: its name (a key of :data:`SECTIONS`);
    ``data``: its parsed keys; ``profiles``: the file has a ``[profiles]`` section (the contact keys are then not
    required, and refused); ``n_axles``: the number of values a per-axle list must have (``None``: the length of
    the section's ``axle_positions``), named in a message as ``axles``. Raises ``ValueError`` naming the key and
    the fix: a misplaced, unknown or misspelt key, a wrong type, a missing key, a list of the wrong length.
    """
    cls, table = SECTIONS[section]
    fields = {}
    for key, value in data.items():
        if key not in table:
            if key in PROFILE_KEYS:
                raise ValueError(f"{where}: {key!r} belongs in the [profiles] section: write [profiles] on a line "
                                 f"above `{key} = ...`.")
            home = [s for s, (_, t) in SECTIONS.items() if key in t and s != section and not
                    (section == "bogie_vehicle" or s == "bogie_vehicle")]
            if home:
                cls_home = SECTIONS[home[0]][0]
                raise ValueError(f"{where}: {key!r} belongs in the [{home[0]}] section (a jaxrail.{cls_home} field); "
                                 "move it there.")
            more = "; see the README's table" if section == "vehicle" else ""
            raise ValueError(f"{where}: unknown key {key!r}{_suggest(key, table)} (the keys are the "
                             f"jaxrail.{cls} field names, SI units{more}).")
        fields[key] = _check_value(where, key, table[key], value)
    if profiles:
        given = [k for k in _FROM_PROFILES if k in fields]
        if given:
            raise ValueError(f"{where.split(' [')[0]}: {', '.join(given)} come from the [profiles] section; remove "
                             f"{'them' if len(given) > 1 else 'it'} from [{section}], or remove [profiles].")
    missing = [k for k, f in table.items() if f.default is REQUIRED and k not in fields
               and not (profiles and k in _FROM_PROFILES)]
    if missing:
        key, f = missing[0], table[missing[0]]
        more = f" (also missing: {', '.join(missing[1:])})" if len(missing) > 1 else ""
        raise ValueError(f"{where}: missing required key {key!r}: {f.meaning} [{f.unit}]; add `{key} = ...`{more}.")
    n = len(fields["axle_positions"]) if n_axles is None else n_axles
    for key, f in table.items():
        value = fields.get(key)
        if f.shape == "axle" and isinstance(value, list) and len(value) != n:
            raise ValueError(f"{where}: {key} has {len(value)} values but {axles} {n} axles; give one value per "
                             f"axle{'' if f.default is None else ', or one number for all axles'}.")
        if f.shape == "axle" and f.default is None and key in fields and not isinstance(value, list):
            fields[key] = [value] * n  # a derived per-axle quantity given as one number: the same on every axle
    return fields


def _load_toml(path):
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ValueError(f"vehicle file {path!r} not found.") from None
    except tomllib.TOMLDecodeError as err:
        raise ValueError(f"{path}: not valid TOML: {err}.") from None


def _split_sections(path, data):
    """``{section: keys}`` of the parsed file, refusing unknown sections, misplaced keys and mixed classes."""
    tables = {k: v for k, v in data.items() if isinstance(v, dict)}
    for name in tables:
        if name not in _ALL_SECTIONS:
            raise ValueError(f"{path}: unknown section [{name}]{_suggest(name, _ALL_SECTIONS)} "
                             f"(sections: {', '.join(f'[{s}]' for s in _ALL_SECTIONS)}).")
    top = {k: v for k, v in data.items() if not isinstance(v, dict)}
    if "bogie_vehicle" in tables:
        extra = [k for k in data if k not in ("bogie_vehicle", "profiles")]
        if extra:
            raise ValueError(f"{path}: {extra[0]!r} stands outside the [bogie_vehicle] section; a bogie-vehicle file "
                             "has only [bogie_vehicle] and [profiles].")
        return tables
    if top and "vehicle" in tables:
        raise ValueError(f"{path}: keys {sorted(top)} stand above the [vehicle] section; put every vehicle key "
                         "under [vehicle], or drop the [vehicle] line.")
    if "suspended_vehicle" in tables and "vehicle" not in tables and not top:
        raise ValueError(f"{path}: a [suspended_vehicle] section needs a [vehicle] section with its frame (body, "
                         "wheelsets, contact, vertical suspension).")
    return {**tables, "vehicle": tables.get("vehicle", top)}


def read_vehicle_file(path):
    """The checked contents of a vehicle file: ``(fields, profiles)``.

    ``fields``: the keys given in the file (floats, or lists of floats): a :class:`~jaxrail.Vehicle`'s or a
    :class:`~jaxrail.BogieVehicle`'s, or for a :class:`~jaxrail.SuspendedVehicle` its primary keys with the
    frame's under ``"frame"``; ``profiles``: ``None``, or a dict with ``wheel`` and ``rail`` (an absolute path when
    the file's directory holds that file, else the name as written, for a built-in profile), ``inclination`` and
    ``gauge``. Raises ``ValueError`` naming the file, the key and the fix.
    """
    path = os.fspath(path)
    data = _load_toml(path)
    sections = _split_sections(path, data)
    named = bool(sections.get("profiles"))
    if "bogie_vehicle" in sections:
        nb = data["bogie_vehicle"].get("bogie_positions")
        na = data["bogie_vehicle"].get("bogie_axle_positions")
        n = len(nb) * len(na) if isinstance(nb, list) and isinstance(na, list) else -1
        fields = read_section(f"{path} [bogie_vehicle]", "bogie_vehicle", sections["bogie_vehicle"], profiles=named,
                              n_axles=n, axles="bogie_positions x bogie_axle_positions give")
    else:
        where = f"{path}" + (" [vehicle]" if "vehicle" in data else "")
        fields = read_section(where, "vehicle", sections["vehicle"], profiles=named)
        if "suspended_vehicle" in sections:
            primary = read_section(f"{path} [suspended_vehicle]", "suspended_vehicle",
                                   sections["suspended_vehicle"], n_axles=len(fields["axle_positions"]))
            fields = {"frame": fields, **primary}
    return fields, (_read_profile_keys(path, sections["profiles"]) if named else None)


def _read_profile_keys(path, profiles):
    where = f"{path} [profiles]"
    for key in profiles:
        if key not in PROFILE_KEYS:
            if any(key in t for _, t in SECTIONS.values()):
                raise ValueError(f"{where}: {key!r} is a vehicle key; move it to the [vehicle] section.")
            raise ValueError(f"{where}: unknown key {key!r}{_suggest(key, PROFILE_KEYS)} "
                             f"(keys: {', '.join(PROFILE_KEYS)}).")
    out = {"inclination": 1 / 40, "gauge": 1.435}
    for key in ("wheel", "rail"):
        if key not in profiles:
            raise ValueError(f"{where}: missing key {key!r}; give both, e.g. wheel = \"S1002\" and rail = \"UIC60\".")
        value = profiles[key]
        if not isinstance(value, str) or not value.strip():
            raise ValueError(f"{where}: {key} must be a profile name or a file path in quotes, got "
                             f"{_describe(value)}; e.g. {key} = \"{'S1002' if key == 'wheel' else 'UIC60'}\".")
        local = os.path.join(os.path.dirname(os.path.abspath(path)), os.path.expanduser(value))
        out[key] = local if os.path.exists(local) else value  # else a built-in name, checked when it is read
    for key in ("inclination", "gauge"):
        if key in profiles:
            value = profiles[key]
            if not _is_number(value) or not math.isfinite(value):
                raise ValueError(f"{where}: {key} must be a finite number [{PROFILE_KEYS[key][0]}], got "
                                 f"{_describe(value)}.")
            out[key] = float(value)
    if out["gauge"] <= 0:
        raise ValueError(f"{where}: gauge must be > 0 [m], got {out['gauge']}.")
    return out


def _with_stand_ins(fields, profiles):
    """Stand-in contact values, replaced from the profiles once the vehicle is built."""
    return {**fields, "gamma0": 0.04, "rho0": 0.3, "rho0_wheel": 0.45,
            "contact_half_distance": 0.5 * profiles["gauge"] + 0.0375}


def load_vehicle(path, *, apply_profiles=None):
    """Read a vehicle file (TOML, SI units; see the module docstring and the README's key table).

    Returns a :class:`~jaxrail.Vehicle`, :class:`~jaxrail.SuspendedVehicle` or :class:`~jaxrail.BogieVehicle`,
    after the sections the file has. ``apply_profiles(vehicle, profiles)`` takes the contact values from the
    ``[profiles]`` section (``profiles`` as :func:`read_vehicle_file` returns it) and returns the new vehicle. The
    contact geometry sits a level above the vehicle, so this layer does not do it itself: :func:`jaxrail.load_vehicle`
    passes :func:`jaxrail.geometry.vehicle_files.apply_profiles`; without it a file with ``[profiles]`` is refused.

    Raises:
        ValueError: naming the file, the key and the fix (wrong type, unknown or misspelt key or section,
            missing key, list of the wrong length, or a physical precondition of the vehicle's class).

    Example:
        >>> veh = load_vehicle("wagon.toml")       # a file without [profiles]
    """
    from .bogie import BogieVehicle
    from .suspended import SuspendedVehicle

    path = os.fspath(path)
    fields, profiles = read_vehicle_file(path)
    if profiles and apply_profiles is None:
        raise ValueError(f"{path}: the file names profiles ([profiles]); read it with jr.load_vehicle, which applies "
                         "them.")
    if "bogie_positions" in fields:
        cls, build = "BogieVehicle", lambda f: BogieVehicle(**f)
    elif "frame" in fields:
        cls = "SuspendedVehicle"

        def build(f):
            f = dict(f)
            try:
                frame = Vehicle(**f.pop("frame"))
            except ValueError as err:
                raise ValueError(f"[vehicle]: {str(err).removeprefix('Vehicle: ')}") from None
            return SuspendedVehicle(frame, **f)
    else:
        cls, build = "Vehicle", lambda f: Vehicle(**f)
    if profiles:
        fields = ({**fields, "frame": _with_stand_ins(fields["frame"], profiles)} if "frame" in fields else
                  _with_stand_ins(fields, profiles))
    try:
        veh = build(fields)
    except ValueError as err:
        raise ValueError(f"{path}: {str(err).removeprefix(cls + ': ')}") from None
    if profiles:
        try:
            veh = apply_profiles(veh, profiles)
        except ValueError as err:
            raise ValueError(f"{path} [profiles]: {str(err).removeprefix('Vehicle: ')}") from None
    return veh


def _format(x) -> str:
    x = float(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def _section_lines(vehicle, section, *, width, collapse, skip=()):
    """``[section]`` and one ``key = value  # meaning [unit]`` line per field of its table."""
    table = SECTIONS[section][1]
    lines = [f"[{section}]"]
    for key, f in table.items():
        if key in skip:
            continue
        x = np.asarray(getattr(vehicle, key), dtype=float)
        if x.ndim > (0 if f.shape == "one" else 1):
            raise ValueError("save_vehicle: a batch of vehicles cannot be written to one file; save them one by one.")
        if x.ndim == 0:
            text = _format(x)
        elif collapse and f.shape == "axle" and f.default is not None and np.all(x == x[0]):
            text = _format(x[0])
        else:
            text = "[" + ", ".join(_format(v) for v in x) + "]"
        lines.append(f"{key} = {text}".ljust(width) + f"  # {f.meaning}" + ("" if f.unit == "-" else f" [{f.unit}]"))
    return lines


def _frame_lines(vehicle):
    values = {k: np.asarray(getattr(vehicle, k), dtype=float) for k in ("body_mass", "wheelset_mass",
                                                                        "axle_positions", "wheel_loads")}
    if values["axle_positions"].ndim != 1:
        raise ValueError("save_vehicle: a batch of vehicles cannot be written to one file; save them one by one.")
    balance = np.asarray(_static_wheel_loads(GRAVITY * (values["body_mass"] + values["wheelset_mass"].sum()),
                                             values["axle_positions"]))
    derived_loads = np.allclose(values["wheel_loads"], balance, rtol=1e-12, atol=0)
    return _section_lines(vehicle, "vehicle", width=40, collapse=True, skip=("wheel_loads",) if derived_loads else ())


def save_vehicle(vehicle, path, *, comment: str | None = None) -> None:
    """Write ``vehicle`` as a TOML vehicle file that :func:`load_vehicle` reads back to the same values.

    ``vehicle``: a :class:`~jaxrail.Vehicle` (a ``[vehicle]`` section), a :class:`~jaxrail.SuspendedVehicle`
    (``[vehicle]``, its frame, and ``[suspended_vehicle]``) or a :class:`~jaxrail.BogieVehicle`
    (``[bogie_vehicle]``), not batched. Only input quantities are written: ``wheel_loads`` is left out when it is
    the force and moment balance (it is then recomputed on reading, so an edited mass stays consistent), and
    written when it was given explicitly. A per-axle quantity equal on all axles is written as one number (a
    bogie vehicle's as it was given). The contact values are written as numbers: a vehicle does not record the
    profiles it was made from (add a ``[profiles]`` section by hand, and remove ``gamma0``, ``rho0``,
    ``rho0_wheel`` and ``contact_half_distance``, to take them from profiles again). ``comment`` (one or more
    lines) heads the file.

    Example:
        >>> jr.save_vehicle(jr.examples.two_axle(cg_height=0.8), "wagon.toml")
    """
    from .bogie import BogieVehicle
    from .suspended import SuspendedVehicle

    if not isinstance(vehicle, (Vehicle, SuspendedVehicle, BogieVehicle)):
        raise TypeError(f"save_vehicle: expected a jaxrail.Vehicle, SuspendedVehicle or BogieVehicle, got "
                        f"{type(vehicle).__name__}.")
    if not is_concrete(vehicle):
        raise ValueError("save_vehicle: the vehicle has traced values (inside jit/vmap/grad); save a concrete one.")
    lines = [f"# {line}" for line in (comment or "").splitlines()]
    if isinstance(vehicle, BogieVehicle):
        lines += ["# jaxrail bogie-vehicle file: SI units; keys are the jaxrail.BogieVehicle fields", ""]
        lines += _section_lines(vehicle, "bogie_vehicle", width=44, collapse=False)
    elif isinstance(vehicle, SuspendedVehicle):
        lines += ["# jaxrail vehicle file: SI units; [vehicle]: the jaxrail.Vehicle fields of the frame (see the "
                  "README's table),", "# [suspended_vehicle]: the jaxrail.SuspendedVehicle primary suspension", ""]
        lines += _frame_lines(vehicle.frame) + [""]
        lines += _section_lines(vehicle, "suspended_vehicle", width=44, collapse=True)
    else:
        lines += ["# jaxrail vehicle file: SI units; keys are the jaxrail.Vehicle fields (see the README's table)", ""]
        lines += _frame_lines(vehicle)
    with open(os.fspath(path), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines) + "\n")
