"""One field table per vehicle class: the unit, meaning, rule, default and shape of every field (SI units).

Everything that needs to know about a field reads it from here: the constructors' checks and
:func:`check_vehicle`, the vehicle files (:mod:`jaxrail.vehicle.io`, reading and writing), the ``repr`` of a
vehicle, and the design box of :func:`jaxrail.tune` (a log or a linear scale, and the default bounds).

Each table maps a field name to a :class:`Field`. The rules:

======== ==================================================================== ===============================
rule     the value must be                                                    design scale, default box
======== ==================================================================== ===============================
``+``    finite and ``> 0`` (a mass, an inertia, a length, a stiffness)        log, ``x0/3 .. 3 x0``
``+inf`` ``> 0``, or ``inf`` where that has a meaning (:attr:`Field.inf`)       log, ``x0/3 .. 3 x0``
``angle`` in ``(0, pi/2)`` rad                                                  log, ``x0/3 .. min(3 x0, pi/2)``
``0+``   finite and ``>= 0`` (a damping, an optional spring; 0: none)           linear, ``0 .. 3 x0``
``nu``   in ``[0, 0.5]`` (Poisson's ratio)                                      linear, ``x0 +- d`` in [0, 0.5]
``x``    finite, any sign (an offset, a product of inertia)                     linear, ``x0 +- d``
``pos``  a list of finite positions [m]                                         linear, ``x0 +- d``
======== ==================================================================== ===============================

with ``d = max(0.5 |x0|, 0.1)``. A field that may be 0 is never on a log scale.

Example:
    >>> from jaxrail.vehicle.fields import VEHICLE_FIELDS
    >>> VEHICLE_FIELDS["damper_rate"]
    Field(unit='N s/m', meaning='vertical damper rate, per axle (sum of its two dampers)', rule='0+', ...)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

__all__ = ["GRAVITY", "Field", "REQUIRED", "RULES", "VEHICLE_FIELDS", "SUSPENDED_FIELDS", "BOGIE_VEHICLE_FIELDS",
           "rule_holds", "rule_text", "is_log_scale", "rule_limits", "field_rule"]


GRAVITY = 9.81  #: gravitational acceleration g [m/s^2] used throughout (the report's g)


class _Required:
    def __repr__(self):
        return "REQUIRED"


REQUIRED: Any = _Required()  #: the default of a field that must be given


class Field(NamedTuple):
    """One field of a vehicle class.

    Attributes:
        unit: SI unit (``"-"``: dimensionless).
        meaning: what the field is, in a few words.
        rule: what a valid value is (see the module docstring's table).
        default: the value when the field is left out (:data:`REQUIRED`: it must be given; ``None``: derived).
        shape: ``"one"`` (one number), ``"axle"`` (one number for all axles, or one value per axle) or ``"list"``
            (a list of positions, one per axle or bogie).
        inf: for rule ``+inf``, what ``inf`` means (e.g. ``"inf: a conical tread"``); for another rule, where the
            limit ``inf`` is found instead (appended to the message that refuses it).
        hint: what to do when the rule fails, appended to the message.
    """

    unit: str
    meaning: str
    rule: str
    default: Any = REQUIRED
    shape: str = "one"
    inf: str | None = None
    hint: str = ""


#: rule: (what the message says, the test on a numpy array)
RULES = {
    "+": ("> 0", lambda x: np.isfinite(x) & (x > 0)),
    "+inf": ("> 0 or inf", lambda x: ~np.isnan(x) & (x > 0)),
    "angle": ("in (0, pi/2)", lambda x: (x > 0) & (x < 0.5 * math.pi)),
    "0+": (">= 0", lambda x: np.isfinite(x) & (x >= 0)),
    "nu": ("in [0, 0.5]", lambda x: (x >= 0) & (x <= 0.5)),
    "x": ("a finite number", np.isfinite),
    "pos": ("a finite number", np.isfinite),
}

_GAMMA0_HINT = ("at gamma0 = 0 the wheelset has no conicity, the reference length ell of (54,25) is infinite and "
                "the linear model has no hunting mode. Give the central contact angle of the profiles (e.g. from "
                "jr.vehicle_with_profiles).")

#: :class:`jaxrail.Vehicle`, in the order of its vehicle files
VEHICLE_FIELDS = {
    "body_mass": Field("kg", "body mass", "+"),
    "body_roll_inertia": Field("kg m^2", "body roll inertia about its centre of mass", "+"),
    "body_pitch_inertia": Field("kg m^2", "body pitch inertia about its centre of mass", "+"),
    "body_yaw_inertia": Field("kg m^2", "body yaw inertia about its centre of mass", "+"),
    "body_roll_yaw_product": Field("kg m^2", "body roll-yaw product of inertia", "x", 0.0),
    "cg_height": Field("m", "body centre of mass above the plane of the axle centres", "0+"),
    "body_cg_offset": Field("m", "body centre of mass ahead of the vehicle's", "x", 0.0),
    "axle_positions": Field("m", "axle positions from the vehicle's centre of mass, one per axle", "pos",
                            shape="list"),
    "wheelset_mass": Field("kg", "wheelset mass, per axle", "+", shape="axle"),
    "wheelset_roll_inertia": Field("kg m^2", "wheelset roll inertia, per axle", "+", shape="axle"),
    "wheelset_spin_inertia": Field("kg m^2", "wheelset spin inertia about the axle, per axle", "+", shape="axle"),
    "wheelset_yaw_inertia": Field("kg m^2", "wheelset yaw inertia, per axle", "+", shape="axle"),
    "spring_rate": Field("N/m", "vertical spring rate, per axle (sum of its two springs)", "+", shape="axle"),
    "damper_rate": Field("N s/m", "vertical damper rate, per axle (sum of its two dampers)", "0+", shape="axle"),
    "suspension_half_track": Field("m", "half the lateral spring spacing, per axle", "+", shape="axle"),
    "contact_half_distance": Field("m", "half the distance between the nominal contact points", "+"),
    "rolling_radius": Field("m", "rolling radius", "+"),
    "gamma0": Field("rad", "central contact angle", "angle", hint=_GAMMA0_HINT),
    "rho0": Field("m", "rail-head transverse radius at the contact point", "+"),
    "rho0_wheel": Field("m", "wheel-tread transverse radius (inf for a cone)", "+inf", inf="inf: a conical tread"),
    "young_modulus": Field("Pa", "Young's modulus", "+", 2.1e11),
    "poisson": Field("-", "Poisson's ratio", "nu", 0.28),
    "friction": Field("-", "friction coefficient", "+", 0.3),
    "half_clearance": Field("m", "half the lateral play of a wheelset in the track", "+", 0.007),
    "track_lateral_stiffness": Field("N/m", "lateral track stiffness (inf: rigid track)", "+inf", math.inf,
                                     inf="inf: a rigid track"),
    "wheel_loads": Field("N", "static load of one wheel, per axle (derived from the balance unless given)", "+",
                         None, shape="axle",
                         hint="when not given, they follow from the force and moment balance over axle_positions: "
                              "every axle must carry load"),
}

_RIGID = "inf: the rigidly guided limit is the frame Vehicle itself, with jr.FirstOrderModel"

#: :class:`jaxrail.SuspendedVehicle`: its primary suspension (its ``frame`` is a :class:`jaxrail.Vehicle`)
SUSPENDED_FIELDS = {
    "primary_longitudinal_stiffness": Field("N/m", "primary longitudinal stiffness k_x per axle box (0: none)", "0+",
                                            shape="axle", inf=_RIGID),
    "primary_lateral_stiffness": Field("N/m", "primary lateral stiffness k_y per axle box (0: none)", "0+",
                                       shape="axle", inf=_RIGID),
    "primary_longitudinal_damping": Field("N s/m", "primary longitudinal damping c_x per axle box (0: none)", "0+",
                                          0.0, shape="axle"),
    "primary_lateral_damping": Field("N s/m", "primary lateral damping c_y per axle box (0: none)", "0+", 0.0,
                                     shape="axle"),
    "primary_half_spacing": Field("m", "half the lateral distance d between the two axle boxes of an axle", "+",
                                  shape="axle"),
}

#: :class:`jaxrail.BogieVehicle`
BOGIE_VEHICLE_FIELDS = {
    "body_mass": Field("kg", "body mass", "+"),
    "body_roll_inertia": Field("kg m^2", "body roll inertia about its centre of mass", "+"),
    "body_yaw_inertia": Field("kg m^2", "body yaw inertia about its centre of mass", "+"),
    "body_cg_height": Field("m", "height of the body's centre of mass above the rail top", "+"),
    "bogie_positions": Field("m", "longitudinal positions of the bogie centres from the body's centre of mass", "pos",
                             shape="list"),
    "bogie_mass": Field("kg", "bogie frame mass", "+"),
    "bogie_yaw_inertia": Field("kg m^2", "bogie frame yaw inertia", "+"),
    "bogie_axle_positions": Field("m", "axle positions in each bogie, from the bogie centre", "pos", shape="list"),
    "wheelset_mass": Field("kg", "wheelset mass", "+"),
    "wheelset_yaw_inertia": Field("kg m^2", "wheelset yaw inertia", "+"),
    "primary_longitudinal_stiffness": Field("N/m", "primary longitudinal stiffness per axle box", "0+",
                                            shape="axle"),
    "primary_lateral_stiffness": Field("N/m", "primary lateral stiffness per axle box", "0+", shape="axle"),
    "primary_vertical_stiffness": Field("N/m", "primary vertical stiffness per axle box", "+", shape="axle"),
    "primary_longitudinal_damping": Field("N s/m", "primary longitudinal damping per axle box", "0+", 0.0,
                                          shape="axle"),
    "primary_lateral_damping": Field("N s/m", "primary lateral damping per axle box", "0+", 0.0, shape="axle"),
    "primary_vertical_damping": Field("N s/m", "primary vertical damping per axle box", "0+", 0.0, shape="axle"),
    "primary_half_spacing": Field("m", "half the lateral spacing of the primary longitudinal springs", "+",
                                  shape="axle"),
    "primary_vertical_half_spacing": Field("m", "half the lateral spacing of the primary vertical springs", "+",
                                           shape="axle"),
    "secondary_lateral_stiffness": Field("N/m", "secondary lateral stiffness per bogie side", "0+"),
    "secondary_lateral_damping": Field("N s/m", "secondary lateral damping per bogie side", "0+", 0.0),
    "secondary_vertical_stiffness": Field("N/m", "secondary vertical stiffness per bogie side", "+"),
    "secondary_vertical_damping": Field("N s/m", "secondary vertical damping per bogie side", "0+", 0.0),
    "secondary_half_spacing": Field("m", "half the lateral spacing of the secondary vertical springs", "+"),
    "secondary_height": Field("m", "height of the secondary springs above the rail top", "+"),
    "secondary_yaw_stiffness": Field("N m/rad", "secondary yaw stiffness between body and bogie, per bogie", "0+",
                                     0.0),
    "anti_roll_stiffness": Field("N m/rad", "anti-roll bar between body and bogie, per bogie (0: none)", "0+", 0.0),
    "yaw_damper_rate": Field("N s/m", "yaw damper rate, per damper (two per bogie; 0: none)", "0+", 0.0),
    "yaw_damper_stiffness": Field("N/m", "stiffness in series with each yaw damper", "+", 1.0e7),
    "yaw_damper_half_spacing": Field("m", "half the lateral spacing of the yaw dampers", "+"),
    "rolling_radius": Field("m", "wheel rolling radius", "+"),
    "contact_half_distance": Field("m", "half the distance between the nominal contact points", "+"),
    "gamma0": Field("rad", "central contact angle", "angle"),
    "rho0": Field("m", "rail-head transverse radius at the contact point", "+"),
    "rho0_wheel": Field("m", "wheel-tread transverse radius (inf for a cone)", "+inf", inf="inf: a conical tread"),
    "young_modulus": Field("Pa", "Young's modulus", "+", 2.1e11),
    "poisson": Field("-", "Poisson's ratio", "nu", 0.28),
    "friction": Field("-", "friction coefficient", "+", 0.3),
    "half_clearance": Field("m", "half the lateral play of a wheelset in the track (flange clearance)", "+", 0.007),
}

_TABLES = (VEHICLE_FIELDS, SUSPENDED_FIELDS, BOGIE_VEHICLE_FIELDS)


def rule_holds(rule: str, x) -> np.ndarray:
    """Where the numpy array ``x`` satisfies ``rule`` (elementwise booleans)."""
    return np.asarray(RULES[rule][1](np.asarray(x, dtype=float)))


def rule_text(rule: str) -> str:
    """What ``rule`` asks for, as a message says it (``"> 0"``, ``">= 0"``, ...)."""
    return RULES[rule][0]


def field_rule(name: str) -> str | None:
    """The rule of the field ``name`` in the vehicle tables (the same in every table that has it), else ``None``.

    Example:
        >>> field_rule("yaw_damper_rate")
        '0+'
    """
    for table in _TABLES:
        if name in table:
            return table[name].rule
    return None


def is_log_scale(rule: str | None) -> bool:
    """Whether a quantity with ``rule`` is designed on a log scale: only when it must be strictly positive."""
    return rule in ("+", "+inf", "angle")


def rule_limits(rule: str | None) -> tuple[float, float]:
    """The interval a default design box of a quantity with ``rule`` stays in (``(-inf, inf)`` when none)."""
    return {"+": (0.0, math.inf), "+inf": (0.0, math.inf), "angle": (0.0, 0.5 * math.pi), "0+": (0.0, math.inf),
            "nu": (0.0, 0.5)}.get(rule, (-math.inf, math.inf))
