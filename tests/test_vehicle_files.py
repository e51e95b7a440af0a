"""Vehicle files: jr.load_vehicle / jr.save_vehicle, strict checking with messages that name the key and the fix,
profiles named in the file, and the command line on them."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import jaxrail as jr
from jaxrail.cli import main

DATA = Path(jr.profiles.__file__).resolve().parent.parent / "data" / "profiles"

GOOD = """\
[vehicle]
body_mass = 20000.0
body_roll_inertia = 23483.3
body_pitch_inertia = 177083.3
body_yaw_inertia = 179733.3
cg_height = 1.0
axle_positions = [4.5, -4.5]
wheelset_mass = 1200.0
wheelset_roll_inertia = 700.0
wheelset_spin_inertia = 80.0
wheelset_yaw_inertia = 700.0
spring_rate = 2.0e6
damper_rate = 3.0e4
suspension_half_track = 1.0
contact_half_distance = 0.75
rolling_radius = 0.46
gamma0 = 0.04
rho0 = 0.30
rho0_wheel = 0.45
"""


def _write(tmp_path, text, name="veh.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_good_file_loads_and_matches_the_constructor(tmp_path):
    veh = jr.load_vehicle(_write(tmp_path, GOOD))
    ref = jr.examples.two_axle(body_roll_inertia=23483.3, body_pitch_inertia=177083.3, body_yaw_inertia=179733.3)
    assert float(jr.critical_speed_physical(veh)) == pytest.approx(float(jr.critical_speed_physical(ref)), rel=1e-13)
    # the keys may also stand at the top of the file
    top = jr.load_vehicle(_write(tmp_path, GOOD.replace("[vehicle]\n", ""), "top.toml"))
    assert float(top.body_mass) == 20000.0


@pytest.mark.parametrize("edit, key, fix", [
    # missing key
    (lambda t: t.replace("body_yaw_inertia = 179733.3\n", ""), "body_yaw_inertia", "add `body_yaw_inertia = ...`"),
    # negative mass
    (lambda t: t.replace("body_mass = 20000.0", "body_mass = -20000.0"), "body_mass", "must be > 0"),
    # boolean for a number
    (lambda t: t.replace("cg_height = 1.0", "cg_height = true"), "cg_height", "must be a number [m], got the boolean"
                                                                             " true; write e.g. cg_height = 1.0"),
    # unknown (misspelt) key
    (lambda t: t.replace("spring_rate =", "spring_rat ="), "spring_rat", "did you mean 'spring_rate'"),
    # misspelt section
    (lambda t: t.replace("[vehicle]", "[vehicel]"), "[vehicel]", "did you mean 'vehicle'"),
    # list of the wrong length
    (lambda t: t.replace("wheelset_mass = 1200.0", "wheelset_mass = [1200.0, 1200.0, 1200.0]"), "wheelset_mass",
     "has 3 values but axle_positions has 2 axles; give one value per axle, or one number for all axles"),
])
def test_broken_files_name_the_key_and_the_fix(tmp_path, edit, key, fix):
    path = _write(tmp_path, edit(GOOD))
    with pytest.raises(ValueError) as err:
        jr.load_vehicle(path)
    message = str(err.value)
    assert str(path) in message and key in message and fix in message, message
    # the command line says the same and exits with an error
    with pytest.raises(SystemExit) as cli_err:
        main(["critical-speed", str(path)])
    assert key in str(cli_err.value.code) and fix in str(cli_err.value.code)


@pytest.mark.parametrize("text, match", [
    ('wheel = "S1002"\n' + GOOD.replace("[vehicle]\n", ""), r"'wheel' belongs in the \[profiles\] section"),
    ('x = 1.0\n' + GOOD, r"stand above the \[vehicle\] section"),
    (GOOD.replace("gamma0 = 0.04", 'gamma0 = "small"'), "gamma0 must be a number .*the string 'small'"),
    (GOOD.replace("axle_positions = [4.5, -4.5]", "axle_positions = 4.5"), "axle_positions must be a list"),
    (GOOD.replace("spring_rate = 2.0e6", "spring_rate = [2.0e6, true]"), r"spring_rate\[1\] must be a number"),
    (GOOD + '[profiles]\nwheel = "S1002"\nrail = "UIC60"\n', "gamma0, rho0, rho0_wheel, contact_half_distance come "
                                                             r"from the \[profiles\] section"),
    ("body_mass = [1.0", "not valid TOML"),
])
def test_more_mistakes_are_explained(tmp_path, text, match):
    with pytest.raises(ValueError, match=match):
        jr.load_vehicle(_write(tmp_path, text))


def test_missing_file():
    with pytest.raises(ValueError, match="not found"):
        jr.load_vehicle("no_such_vehicle.toml")


def _without_contact(text):
    drop = ("gamma0", "rho0 ", "rho0_wheel", "contact_half_distance")
    return "".join(line + "\n" for line in text.splitlines() if not line.startswith(drop))


def test_profiles_by_name_are_applied(tmp_path, capsys):
    text = _without_contact(GOOD) + '\n[profiles]\nwheel = "S1002"\nrail = "uic60"\ninclination = 0.025\n'
    path = _write(tmp_path, text)
    veh = jr.load_vehicle(path)
    base = jr.load_vehicle(_write(tmp_path, GOOD, "base.toml"))
    ref = jr.vehicle_with_profiles(base, jr.profiles.s1002(), jr.profiles.uic60(), gauge=1.435,
                                   rail_inclination=0.025)
    for k in ("gamma0", "rho0", "rho0_wheel", "contact_half_distance", "rolling_radius"):
        assert float(getattr(veh, k)) == pytest.approx(float(getattr(ref, k)), rel=1e-12), k
    assert main(["critical-speed", str(path), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["critical_speed"]["m_per_s"] == pytest.approx(float(jr.critical_speed_physical(ref)), rel=1e-10)


def test_profile_files_relative_to_the_vehicle_file(tmp_path, monkeypatch):
    sub = tmp_path / "wagon"
    sub.mkdir()
    shutil.copy(DATA / "MBench_UIC60_v3.prr", sub / "my_rail.prr")
    text = _without_contact(GOOD) + '[profiles]\nwheel = "S1002"\nrail = "my_rail.prr"\n'
    path = _write(sub, text)
    monkeypatch.chdir(tmp_path)  # elsewhere than the vehicle file
    by_file = jr.load_vehicle(path)
    by_name = jr.load_vehicle(_write(sub, text.replace("my_rail.prr", "UIC60"), "named.toml"))
    assert float(by_file.rho0) == float(by_name.rho0) and float(by_file.gamma0) == float(by_name.gamma0)


@pytest.mark.parametrize("profiles, match", [
    ('wheel = "UIC60"\nrail = "UIC60"\n', "wheel = 'UIC60' is a rail profile"),
    ('wheel = "S1002"\nrail = "UIC61"\n', "rail: .*did you mean 'UIC60'"),
    ('wheel = "S1002"\n', "missing key 'rail'"),
    ('wheel = "S1002"\nrail = "UIC60"\ngauge = true\n', "gauge must be a finite number"),
    ('wheel = "S1002"\nrail = "UIC60"\ninclinaton = 0.025\n', "did you mean 'inclination'"),
])
def test_profile_mistakes_are_explained(tmp_path, profiles, match):
    with pytest.raises(ValueError, match=match):
        jr.load_vehicle(_write(tmp_path, _without_contact(GOOD) + "[profiles]\n" + profiles))


def test_save_and_load_round_trip_without_derived_loads(tmp_path):
    veh = jr.examples.two_axle(spring_rate=[2.0e6, 1.5e6], cg_height=0.8, track_lateral_stiffness=3e7)
    path = tmp_path / "saved.toml"
    jr.save_vehicle(veh, path, comment="a test wagon")
    text = path.read_text()
    assert text.startswith("# a test wagon") and "wheel_loads" not in text and "spring_rate = [2000000.0, 1500000.0]" in text
    back = jr.load_vehicle(path)
    for k in veh.__dataclass_fields__:
        np.testing.assert_array_equal(np.asarray(getattr(back, k)), np.asarray(getattr(veh, k)), err_msg=k)
    # the user edits a mass: the loads follow, the file stays valid
    path.write_text(text.replace("body_mass = 20000.0", "body_mass = 25000.0"))
    heavier = jr.load_vehicle(path)
    assert 2 * float(np.sum(heavier.wheel_loads)) == pytest.approx(jr.GRAVITY * (25000.0 + 2400.0), rel=1e-12)


def test_explicit_wheel_loads_are_kept(tmp_path):
    G = jr.GRAVITY * 22400.0
    loads = [0.15 * G, 0.2 * G, 0.15 * G]  # not the minimum-norm balance (G/6 each)
    veh = jr.examples.two_axle(axle_positions=[4.5, 0.0, -4.5], wheelset_mass=1200.0 * 2 / 3, body_mass=20000.0,
                               wheel_loads=loads)
    path = tmp_path / "three.toml"
    jr.save_vehicle(veh, path)
    assert "wheel_loads" in path.read_text()
    np.testing.assert_allclose(np.asarray(jr.load_vehicle(path).wheel_loads), loads, rtol=1e-15)


def test_design_out_file_survives_an_edited_mass(tmp_path, capsys):
    out = tmp_path / "tuned.toml"
    assert main(["design", "--example", "two-axle", "--target", "60", "--free", "rho0_wheel", "--steps", "60",
                 "--out", str(out), "--json"]) == 0
    capsys.readouterr()
    text = out.read_text()
    assert "wheel_loads" not in text
    out.write_text(text.replace("wheelset_mass = 1200.0", "wheelset_mass = 1500.0"))
    assert main(["critical-speed", str(out), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["result"] == "crossing"


def test_example_name_with_a_hyphen(capsys):
    assert main(["critical-speed", "--example", "two-axle", "--json"]) == 0
    assert "km_per_h" in json.loads(capsys.readouterr().out)["critical_speed"]
    with pytest.raises(SystemExit, match="unknown example 'three-axle'"):
        main(["critical-speed", "--example", "three-axle"])


def test_the_ground_floor_reader_refuses_profiles_it_cannot_apply(tmp_path):
    from jaxrail.vehicle import io

    path = _write(tmp_path, _without_contact(GOOD) + '[profiles]\nwheel = "S1002"\nrail = "UIC60"\n')
    with pytest.raises(ValueError, match=r"names profiles .*jr.load_vehicle"):
        io.load_vehicle(path)
    assert float(io.load_vehicle(path, apply_profiles=jr.geometry.vehicle_files.apply_profiles).gamma0) > 0
