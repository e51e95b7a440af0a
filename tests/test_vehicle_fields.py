"""One field table per vehicle class (jaxrail.vehicle.fields): the classes, their checks (jr.vehicle.check_vehicle),
their files, their repr and the design box all read it."""

import math

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.studies.box import default_bounds
from jaxrail.studies.params import is_positive_param, param_rule
from jaxrail.vehicle import check_vehicle
from jaxrail.vehicle.fields import BOGIE_VEHICLE_FIELDS, REQUIRED, RULES, SUSPENDED_FIELDS, VEHICLE_FIELDS


def test_each_class_has_exactly_the_fields_of_its_table():
    assert set(jr.Vehicle.__dataclass_fields__) == set(VEHICLE_FIELDS)
    assert set(jr.SuspendedVehicle.__dataclass_fields__) == {"frame", *SUSPENDED_FIELDS}
    assert list(jr.BogieVehicle.__dataclass_fields__) == list(BOGIE_VEHICLE_FIELDS)
    for table in (VEHICLE_FIELDS, SUSPENDED_FIELDS, BOGIE_VEHICLE_FIELDS):
        for name, f in table.items():
            assert f.rule in RULES and f.shape in ("one", "axle", "list") and f.unit and f.meaning, name
            assert f.rule != "+inf" or f.inf is not None, name


def test_a_name_means_the_same_in_every_table():
    tables = (VEHICLE_FIELDS, SUSPENDED_FIELDS, BOGIE_VEHICLE_FIELDS)
    for name in set().union(*tables):
        rules = {t[name].rule for t in tables if name in t}
        units = {t[name].unit for t in tables if name in t}
        assert len(rules) == 1 and len(units) == 1, (name, rules, units)


def test_the_old_views_read_the_tables():
    from jaxrail.vehicle import bogie, suspended, vehicle

    assert vehicle.DEFAULTS == {"young_modulus": 2.1e11, "poisson": 0.28, "friction": 0.3, "half_clearance": 0.007,
                                "track_lateral_stiffness": math.inf, "body_cg_offset": 0.0,
                                "body_roll_yaw_product": 0.0, "wheel_loads": None}
    assert vehicle.PER_AXLE_FIELDS == ("wheelset_mass", "wheelset_roll_inertia", "wheelset_spin_inertia",
                                       "wheelset_yaw_inertia", "spring_rate", "damper_rate", "suspension_half_track")
    assert vehicle.INFINITE_ALLOWED == {"rho0_wheel": "inf: a conical tread", "track_lateral_stiffness":
                                        "inf: a rigid track"}
    assert suspended.PRIMARY_FIELDS["primary_lateral_damping"] == "N s/m"
    assert bogie.BOGIE_FIELDS["yaw_damper_rate"] == ("N s/m", BOGIE_VEHICLE_FIELDS["yaw_damper_rate"].meaning, "0+")
    assert bogie.PER_AXLE_BOGIE_FIELDS == tuple(k for k in BOGIE_VEHICLE_FIELDS if k.startswith("primary_"))
    assert bogie._DEFAULTS["yaw_damper_stiffness"] == 1.0e7
    assert [k for k, f in VEHICLE_FIELDS.items() if f.default is REQUIRED][:2] == ["body_mass", "body_roll_inertia"]


def test_a_quantity_that_may_be_zero_is_never_on_a_log_scale():
    for table in (VEHICLE_FIELDS, SUSPENDED_FIELDS, BOGIE_VEHICLE_FIELDS):
        for name, f in table.items():
            may_be_zero = bool(RULES[f.rule][1](np.array(0.0)))
            assert is_positive_param(name) == (f.rule in ("+", "+inf", "angle")), name
            assert not (may_be_zero and is_positive_param(name)), name
    for name in ("damper_rate", "vehicle.yaw_damper_rate", "vehicle.frame.damper_rate", "cg_height", "k_phi",
                 "vehicle.primary_longitudinal_stiffness"):
        assert not is_positive_param(name) and param_rule(name) == "0+", name
    for name in ("C", "Gamma", "rho0_wheel", "gamma0", "semi_wheelbase", "vehicle.yaw_damper_stiffness"):
        assert is_positive_param(name), name


def test_default_bounds_follow_the_rules():
    veh = jr.examples.two_axle()
    box = default_bounds(veh, ("damper_rate", "cg_height", "rho0_wheel", "poisson", "body_cg_offset", "gamma0"))
    assert box["damper_rate"] == (0.0, 90000.0) and box["cg_height"] == (0.0, 3.0)
    assert box["rho0_wheel"] == pytest.approx((0.306, 1.35)) and box["gamma0"] == pytest.approx((0.04 / 3, 0.12))
    assert box["poisson"] == pytest.approx((0.14, 0.42)) and box["body_cg_offset"] == (-0.1, 0.1)
    assert default_bounds(jr.examples.two_axle(poisson=0.45), ("poisson",))["poisson"] == pytest.approx((0.225, 0.5))
    with pytest.raises(ValueError, match="must stay >= 0"):
        jr.tune(veh, 70.0, free=("damper_rate",), bounds={"damper_rate": (-1.0, 1e5)})
    with pytest.raises(ValueError, match="nominal damper_rate is 0"):
        jr.tune(jr.examples.two_axle(damper_rate=0.0), 70.0, free=("damper_rate",))


def test_check_vehicle_names_the_element_of_a_batch_that_fails():
    veh = jr.examples.two_axle()
    for v in (veh, jr.examples.two_axle_elastic(), jr.examples.bogie_coach()):
        assert check_vehicle(v) is None
    batch = jax.vmap(lambda c: jr.set_param(veh, "damper_rate", c))(jnp.array([0.0, 1.0, -1.0]))
    with pytest.raises(ValueError, match=r"Vehicle: damper_rate must be >= 0 \[N s/m\] .*element 2 of a batch of "
                                         r"\(3,\)"):
        check_vehicle(batch)
    heavy = jax.vmap(lambda h: jr.set_param(veh, "cg_height", h))(jnp.array([1.0, 30.0]))
    with pytest.raises(ValueError, match="unstable in roll"):
        check_vehicle(heavy)
    # tree_at bypasses the constructor: check_vehicle still sees it, the frame of a SuspendedVehicle included
    elastic = jr.examples.two_axle_elastic()
    with pytest.raises(ValueError, match=r"Vehicle: body_mass must be > 0 \[kg\] \(body mass\), got -1.0"):
        check_vehicle(eqx.tree_at(lambda s: s.frame.body_mass, elastic, jnp.asarray(-1.0)))
    with pytest.raises(ValueError, match=r"primary_lateral_stiffness must be a finite number .*rigidly guided limit"):
        jr.examples.two_axle_elastic(primary_lateral_stiffness=math.inf)
    with pytest.raises(ValueError, match="SuspendedVehicle: primary_half_spacing must be > 0"):
        check_vehicle(eqx.tree_at(lambda s: s.primary_half_spacing, elastic, jnp.zeros(2)))
    coach = jr.examples.bogie_coach()
    with pytest.raises(ValueError, match=r"BogieVehicle: yaw_damper_rate must be >= 0 \[N s/m\]"):
        check_vehicle(eqx.tree_at(lambda b: b.yaw_damper_rate, coach, jnp.asarray(-1.0)))
    with pytest.raises(TypeError, match="expected a jaxrail.Vehicle"):
        check_vehicle(jr.FirstOrderModel(veh))
    # traced leaves are skipped, as in the constructors
    assert jax.jit(lambda v: check_vehicle(v) or v.body_mass)(veh) == 20000.0


def test_poisson_and_gamma0_have_one_rule_in_every_class():
    assert math.isfinite(float(jr.critical_speed_physical(jr.examples.two_axle(poisson=0.5))))
    jr.examples.bogie_coach(poisson=0.5)
    for make in (jr.examples.two_axle, jr.examples.bogie_coach):
        with pytest.raises(ValueError, match=r"gamma0 must be in \(0, pi/2\) \[rad\]"):
            make(gamma0=2.0)
        with pytest.raises(ValueError, match=r"poisson must be in \[0, 0.5\]"):
            make(poisson=0.6)


def test_repr_shows_values_and_units():
    text = repr(jr.examples.two_axle())
    assert text.startswith("Vehicle(") and "body_mass=20000 kg" in text and "axle_positions=[4.5, -4.5] m" in text
    assert "damper_rate=30000 N s/m" in text and "poisson=0.28," in text and "f64" not in text
    assert "spring_rate=[2e+06, 1.5e+06] N/m" in repr(jr.examples.two_axle(spring_rate=[2e6, 1.5e6]))
    elastic = repr(jr.examples.two_axle_elastic())
    assert elastic.startswith("SuspendedVehicle(\n  frame=Vehicle(") and "primary_half_spacing=1 m" in elastic
    assert "yaw_damper_rate=200000 N s/m" in repr(jr.examples.bogie_coach())
    batch = jax.vmap(lambda r: jr.set_param(jr.examples.two_axle(), "rho0_wheel", r))(jnp.array([0.4, 0.9]))
    assert "rho0_wheel=0.4 .. 0.9 m (2 values)" in repr(batch)
    seen = []
    jax.jit(lambda v: seen.append(repr(v)) or 0.0)(jr.examples.two_axle())
    assert "Vehicle(" in seen[0] and "f64[]" in seen[0]


def test_suspended_vehicle_file_round_trip(tmp_path):
    veh = jr.examples.two_axle_elastic(primary_lateral_stiffness=[1e6, 2e6], primary_longitudinal_damping=3e3)
    path = tmp_path / "elastic.toml"
    jr.save_vehicle(veh, path, comment="an elastic wagon")
    text = path.read_text()
    assert text.startswith("# an elastic wagon") and "[vehicle]" in text and "[suspended_vehicle]" in text
    assert "primary_lateral_stiffness = [1000000.0, 2000000.0]" in text and "wheel_loads" not in text
    back = jr.load_vehicle(path)
    assert isinstance(back, jr.SuspendedVehicle)
    for a, b in zip(jax.tree_util.tree_leaves(veh), jax.tree_util.tree_leaves(back)):
        assert np.asarray(a).shape == np.asarray(b).shape and np.array_equal(np.asarray(a), np.asarray(b))
    for edit, match in (
        (lambda t: t.replace("primary_half_spacing =", "primary_half_spacng ="), "did you mean 'primary_half_spacing'"),
        (lambda t: t.replace("[suspended_vehicle]\n", ""), r"belongs in the \[suspended_vehicle\] section"),
        (lambda t: t.replace("primary_half_spacing = 1.0", "primary_half_spacing = -1.0"),
         r"primary_half_spacing must be > 0 \[m\]"),
        (lambda t: t.replace("body_mass = 20000.0", "body_mass = true"), r"\[vehicle\]: body_mass must be a number"),
        (lambda t: t.replace("body_mass = 20000.0", "body_mass = -1.0"), r"\[vehicle\]: body_mass must be > 0"),
        (lambda t: t.replace("[1000000.0, 2000000.0]", "[1e6, 2e6, 3e6]"), "has 3 values but axle_positions has 2"),
        (lambda t: t.replace("[vehicle]\n", "[vehicl]\n"), r"unknown section \[vehicl\]"),
    ):
        path.write_text(edit(text))
        with pytest.raises(ValueError, match=match):
            jr.load_vehicle(path)


def test_suspended_vehicle_file_with_profiles(tmp_path):
    path = tmp_path / "elastic.toml"
    jr.save_vehicle(jr.examples.two_axle_elastic(), path)
    drop = ("gamma0", "rho0 ", "rho0_wheel", "contact_half_distance")
    text = "".join(line + "\n" for line in path.read_text().splitlines() if not line.startswith(drop))
    path.write_text(text + '\n[profiles]\nwheel = "S1002"\nrail = "UIC60"\n')
    veh = jr.load_vehicle(path)
    ref = jr.vehicle_with_profiles(jr.examples.two_axle(), jr.profiles.s1002(), jr.profiles.uic60())
    assert isinstance(veh, jr.SuspendedVehicle)
    for k in ("gamma0", "rho0", "rho0_wheel", "contact_half_distance", "rolling_radius"):
        assert float(getattr(veh.frame, k)) == float(getattr(ref, k)), k
