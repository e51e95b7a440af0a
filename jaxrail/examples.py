"""Built-in example vehicles.

``two_axle``: a two-axle wagon with rigidly guided axles (no lateral or longitudinal play), the vehicle class of
de Pater's report. The values are *illustrative*, chosen in the range of a European two-axle freight wagon
(9 m wheelbase, 920 mm wheels, ~22 t) and a moderately worn hollow tread on a 300 mm rail head; they are not a
measured vehicle. Masses and inertias of the body follow a uniform box of the stated size.

``two_axle_elastic``: the same wagon with elastic axle guidance (a primary suspension in the horizontal plane,
:class:`jaxrail.SuspendedVehicle`); the primary values are *illustrative* as well.
"""

from __future__ import annotations

from .vehicle import BogieVehicle, SuspendedVehicle, Vehicle
from .vehicle.fields import SUSPENDED_FIELDS

__all__ = ["two_axle", "two_axle_elastic", "bogie_coach", "EXAMPLES"]


def two_axle(**overrides) -> Vehicle:
    """A two-axle wagon with rigidly guided axles (illustrative values, SI units).

    Body 20 t, box 10 m x 2.8 m x 2.5 m (``I = m (l1^2 + l2^2)/12``), centre of mass 1.0 m above the axle centres;
    wheelbase 9 m (``a_i = +-4.5 m``); wheelsets 1.2 t, 920 mm wheels; per axle two 1 MN/m springs and
    15 kN s/m dampers at +-1.0 m; contact points at +-0.75 m; central contact angle 0.04 rad, rail-head radius
    0.30 m, worn tread radius 0.45 m (effective conicity ``gamma0 rho0*/(rho0* - rho0) = 0.12``); steel
    ``E = 210 GPa``, ``nu = 0.28``; ``mu = 0.3``; half clearance 7 mm. Any field can be overridden by keyword.

    Example:
        >>> veh = jr.examples.two_axle(cg_height=0.8)
    """
    values = dict(
        body_mass=20000.0,
        body_roll_inertia=20000.0 * (2.8**2 + 2.5**2) / 12,
        body_pitch_inertia=20000.0 * (10.0**2 + 2.5**2) / 12,
        body_yaw_inertia=20000.0 * (10.0**2 + 2.8**2) / 12,
        cg_height=1.0,
        axle_positions=[4.5, -4.5],
        wheelset_mass=1200.0,
        wheelset_roll_inertia=700.0,
        wheelset_spin_inertia=80.0,
        wheelset_yaw_inertia=700.0,
        spring_rate=2 * 1.0e6,
        damper_rate=2 * 15.0e3,
        suspension_half_track=1.0,
        contact_half_distance=0.75,
        rolling_radius=0.46,
        gamma0=0.04,
        rho0=0.30,
        rho0_wheel=0.45,
        young_modulus=2.1e11,
        poisson=0.28,
        friction=0.3,
        half_clearance=0.007,
    )
    values.update(overrides)
    return Vehicle(**values)


def two_axle_elastic(**overrides) -> SuspendedVehicle:
    """The wagon of :func:`two_axle` with elastically guided axles (illustrative values, SI units).

    Primary suspension per axle box: longitudinal stiffness ``k_x = 5 MN/m``, lateral ``k_y = 2 MN/m``, no
    viscous damping, axle boxes at ``d = +-1.0 m`` (wheelset yaw stiffness ``2 k_x d^2 = 10 MN m/rad``, lateral
    ``2 k_y = 4 MN/m``). Overrides by field name: the primary fields (``primary_longitudinal_stiffness``,
    ``primary_lateral_stiffness`` [N/m per axle box], ``primary_longitudinal_damping``,
    ``primary_lateral_damping`` [N s/m per axle box], ``primary_half_spacing`` [m]) and every field of
    :func:`two_axle` (body, wheelsets, contact).

    Example:
        >>> veh = jr.examples.two_axle_elastic(primary_longitudinal_stiffness=2e6)
        >>> jr.linear_critical_speed(jr.SuspendedModel(veh), 5.0, 150.0)
    """
    primary = dict(primary_longitudinal_stiffness=5.0e6, primary_lateral_stiffness=2.0e6,
                   primary_longitudinal_damping=0.0, primary_lateral_damping=0.0, primary_half_spacing=1.0)
    frame = {k: v for k, v in overrides.items() if k not in SUSPENDED_FIELDS}
    primary.update({k: v for k, v in overrides.items() if k in SUSPENDED_FIELDS})
    return SuspendedVehicle(two_axle(**frame), **primary)


#: the Manchester Benchmarks' vehicle 1 (see :func:`bogie_coach`): the values a published source gives, SI
MANCHESTER_CONFIRMED = dict(
    body_mass=32000.0,
    bogie_positions=[9.5, -9.5],
    bogie_mass=2615.0,
    bogie_axle_positions=[1.28, -1.28],
    wheelset_mass=1813.0,
    primary_vertical_stiffness=1.2e6,
    primary_vertical_damping=4.0e3,
    secondary_vertical_stiffness=4.3e5,
    secondary_vertical_damping=2.0e4,
)

#: the values of :func:`bogie_coach` that are not confirmed by a source: illustrative, SI
COACH_ILLUSTRATIVE = dict(
    body_roll_inertia=5.68e4,
    body_yaw_inertia=1.97e6,
    body_cg_height=1.8,
    bogie_yaw_inertia=3067.0,
    wheelset_yaw_inertia=1120.0,
    primary_longitudinal_stiffness=3.1391e7,
    primary_lateral_stiffness=3.884e6,
    primary_half_spacing=1.0,
    primary_vertical_half_spacing=1.0,
    secondary_lateral_stiffness=1.6e5,
    secondary_lateral_damping=3.2e4,
    secondary_half_spacing=1.0,
    secondary_height=1.0,
    secondary_yaw_stiffness=3.2e5,
    anti_roll_stiffness=0.0,
    yaw_damper_rate=2.0e5,
    yaw_damper_stiffness=6.0e6,
    yaw_damper_half_spacing=1.3,
    rolling_radius=0.46,
    contact_half_distance=0.75,
    gamma0=0.04,
    rho0=0.30,
    rho0_wheel=0.45,
    friction=0.3,
    half_clearance=0.007,
)


def bogie_coach(**overrides) -> BogieVehicle:
    """A passenger coach on two two-axle bogies after the Manchester Benchmarks' vehicle 1 (SI units).

    Source: S. Iwnicki, "The Manchester Benchmarks for Rail Vehicle Simulation", Vehicle System Dynamics 30
    (1998) 295-313, and S. Iwnicki (ed.), *The Manchester Benchmarks for Rail Vehicle Simulation*, Swets &
    Zeitlinger (1999). No reference critical speed or hunting frequency of this vehicle was found in the sources
    consulted, so none is recorded here; the values of this model are in ``docs/suspensions.md``.

    Confirmed (the benchmark's values, as a published vertical model of the vehicle citing the paper gives them;
    :data:`MANCHESTER_CONFIRMED`): ``body_mass`` 32 000 kg;
    ``bogie_positions`` +-9.5 m (bogie centres 19 m apart); ``bogie_mass`` 2615 kg; ``bogie_axle_positions``
    +-1.28 m (wheelbase 2.56 m); ``wheelset_mass`` 1813 kg; per axle box ``primary_vertical_stiffness``
    1.2 MN/m and ``primary_vertical_damping`` 4 kN s/m; per bogie side ``secondary_vertical_stiffness``
    430 kN/m and ``secondary_vertical_damping`` 20 kN s/m.

    **Illustrative** (not confirmed from the source; :data:`COACH_ILLUSTRATIVE`), per field: ``body_roll_inertia``
    56 800 kg m^2, ``body_yaw_inertia`` 1.97e6 kg m^2 (the body's pitch inertia of the benchmark, taken for yaw),
    ``body_cg_height`` 1.8 m, ``bogie_yaw_inertia`` 3067 kg m^2, ``wheelset_yaw_inertia`` 1120 kg m^2,
    ``primary_longitudinal_stiffness`` 31.391 MN/m, ``primary_lateral_stiffness`` 3.884 MN/m,
    ``primary_half_spacing`` and ``primary_vertical_half_spacing`` 1.0 m, ``secondary_lateral_stiffness``
    160 kN/m, ``secondary_lateral_damping`` 32 kN s/m, ``secondary_half_spacing`` 1.0 m, ``secondary_height``
    1.0 m, ``secondary_yaw_stiffness`` 320 kN m/rad (160 kN/m longitudinal springs at +-1 m), no anti-roll bar,
    ``yaw_damper_rate`` 200 kN s/m with ``yaw_damper_stiffness`` 6 MN/m at ``yaw_damper_half_spacing`` 1.3 m
    (the benchmark vehicle has no yaw dampers: these are added for design studies; ``yaw_damper_rate=0``
    removes them), ``rolling_radius`` 0.46 m, and a circular contact in place of the benchmark's profiles
    (``contact_half_distance`` 0.75 m, ``gamma0`` 0.04, ``rho0`` 0.30 m, ``rho0_wheel`` 0.45 m: effective
    conicity 0.12; use ``jr.vehicle_with_profiles`` for S1002/UIC60), ``friction`` 0.3, ``half_clearance`` 7 mm.

    Overrides by field name (any field of :class:`jaxrail.BogieVehicle`).

    Example:
        >>> veh = jr.examples.bogie_coach(primary_longitudinal_stiffness=5e6)
        >>> jr.linear_critical_speed(jr.SuspendedModel(veh), 10.0, 150.0)
    """
    return BogieVehicle(**{**MANCHESTER_CONFIRMED, **COACH_ILLUSTRATIVE, **overrides})


EXAMPLES = {"two_axle": two_axle}
