"""The suspension commands: jaxrail suspension-map and suspension-design on the bogie coach (small grids; the
commands share one jitted speed function per speed range, so the module traces the coach's critical speed once)."""

import json

import pytest

import jaxrail as jr
from jaxrail.cli import main

KX0, CYD0 = 3.1391e7, 2.0e5  # the coach's primary longitudinal stiffness [N/m] and yaw-damper rate [N s/m]
VC0 = 174.56  # m/s, the coach's linear critical speed (docs/suspensions.md, circular contact)


def test_suspension_map_file_plot_and_table(tmp_path, capsys):
    out, png = tmp_path / "map.npz", tmp_path / "map.png"
    rc = main(["suspension-map", "--example", "bogie-coach", "--axis", f"primary_longitudinal_stiffness={KX0},1e7",
               "--axis", f"yaw_damper_rate={CYD0},4e5", "--speed", "150", "--out", str(out), "--plot", str(png),
               "--json"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["points"] == 4 and rep["failed"] == 0 and rep["unit"] == "m/s"
    res = jr.load_sweep(str(out))
    assert list(res.axes) == ["vehicle.primary_longitudinal_stiffness", "vehicle.yaw_damper_rate"]
    assert res.meta["function"] == "linear_critical_speed"
    # the nominal corner is the coach itself (the table gives 2 decimals)
    assert res.values[0, 0] == pytest.approx(VC0, abs=0.01)
    # more yaw damping, a higher critical speed at the nominal stiffness (measured 174.6 -> 199.8 m/s)
    assert res.values[0, 1] > res.values[0, 0] + 10
    assert png.stat().st_size > 10_000
    # the table (no --json), same compiled program; --model bogie is the default of a bogie vehicle
    assert main(["suspension-map", "--example", "bogie_coach", "--model", "bogie", "--axis",
                 f"primary_longitudinal_stiffness={KX0},1e7", "--axis", f"yaw_damper_rate={CYD0},4e5"]) == 0
    text = capsys.readouterr().out
    assert "linear critical speed [m/s]" in text and "174.6" in text


def test_suspension_design_solve_and_tune(tmp_path, capsys):
    rc = main(["suspension-design", "--example", "bogie_coach", "--target", "150",
               "--solve", "primary_longitudinal_stiffness=5e6:3.1391e7", "--json"])
    assert rc == 0
    rep = json.loads(capsys.readouterr().out)
    # bisection to 1e-8 relative in the stiffness: the critical speed to ~1e-8 m/s
    assert rep["result"]["critical_speed"] == pytest.approx(150.0, rel=1e-6)
    assert 5e6 < rep["result"]["primary_longitudinal_stiffness"] < KX0
    toml = tmp_path / "tuned.toml"
    rc = main(["suspension-design", "--example", "bogie_coach", "--target", "180", "--free",
               "primary_longitudinal_stiffness", "yaw_damper_rate", "--weight", "primary_longitudinal_stiffness=100",
               "--out", str(toml)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "wheelset yaw stiffness" in text and "reached V_c" in text
    veh = jr.load_vehicle(toml)
    assert isinstance(veh, jr.BogieVehicle)
    # weight 100 on k_px: the yaw damper takes the change (target 3 % above nominal)
    assert abs(float(veh.primary_longitudinal_stiffness) / KX0 - 1) < 0.01
    assert float(veh.yaw_damper_rate) > CYD0


def test_suspension_commands_refuse_bad_input(tmp_path):
    with pytest.raises(SystemExit, match="unknown example 'two_axle'"):
        main(["suspension-map", "--example", "two_axle"])
    rigid = tmp_path / "rigid.toml"
    jr.save_vehicle(jr.examples.two_axle(), rigid)
    with pytest.raises(SystemExit, match="rigidly guided"):
        main(["suspension-map", str(rigid)])
    with pytest.raises(SystemExit, match="two --axis"):
        main(["suspension-map", "--example", "bogie_coach", "--axis", "yaw_damper_rate=1e5,2e5"])
    with pytest.raises(SystemExit, match="either --free"):
        main(["suspension-design", "--example", "bogie_coach", "--target", "150"])
    with pytest.raises(SystemExit):  # argparse: 0 < V_MIN < V_MAX
        main(["suspension-map", "--example", "bogie_coach", "--speed-range", "300:10"])


def test_suspension_commands_refuse_a_model_of_another_vehicle(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["suspension-map", "--example", "bogie_coach", "--model", "suspended"])
    assert exc.value.code == 2
    assert ("--model suspended runs on a vehicle on elastically guided wheelsets (jaxrail.SuspendedVehicle), but "
            "example bogie_coach is a bogie vehicle (jaxrail.BogieVehicle): pass --model bogie, or leave --model "
            "out.") in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["suspension-design", "--example", "two_axle_elastic", "--model", "bogie", "--target", "150", "--free",
              "yaw_damper_rate"])
    assert exc.value.code == 2 and "pass --model suspended" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # argparse: the rigidly guided models have no suspension to design
        main(["suspension-map", "--example", "bogie_coach", "--model", "first-order"])
    assert exc.value.code == 2 and "invalid choice: 'first-order'" in capsys.readouterr().err


def test_suspension_map_default_is_64_by_64_and_a_large_map_prints_a_subsampled_table(capsys):
    from jaxrail.cli.common import parse_axis
    from jaxrail.cli.suspension import DEFAULT_AXES, _shown

    assert [len(parse_axis(a)[1]) for a in DEFAULT_AXES] == [64, 64]
    assert _shown(12) == list(range(12)) and _shown(64)[0] == 0 and _shown(64)[-1] == 63 and len(_shown(64)) <= 12
    assert main(["suspension-map", "--example", "bogie_coach", "--axis",
                 "primary_longitudinal_stiffness=2e6:6e7:13:log", "--axis", f"yaw_damper_rate={CYD0},4e5"]) == 0
    text = capsys.readouterr().out
    assert "shown: 7 of the 13 values of primary_longitudinal_stiffness, 2 of the 2 of yaw_damper_rate" in text
    rows = [line for line in text.splitlines() if line.strip() and line.split()[0].replace(".", "").replace(
        "e+", "").isdigit() and len(line.split()) == 3]
    assert len(rows) == 7
    assert "26 points in" in text
