"""The nonlinear commands: jaxrail simulate and jaxrail bifurcation (short runs, coarse grids, few saved points), on
each --model."""

import json

import equinox as eqx
import numpy as np
import pytest

import jaxrail as jr
import jaxrail.analysis.linear_stability as linear_stability
import jaxrail.analysis.simulation as simulation
from jaxrail.cli import main

SIM = ["simulate", "--example", "two_axle", "--speed", "80", "--t1", "2", "--n-save", "101"]
BIF = ["bifurcation", "--example", "two_axle", "--speeds", "70:100:3", "--t1", "3", "--n-save", "101"]


def test_simulate_json_plot_and_arrays(tmp_path, capsys):
    png, npz = tmp_path / "run.png", tmp_path / "run.npz"
    assert main([*SIM, "--json", "--plot", str(png), "--out", str(npz)]) == 0
    rep = json.loads(capsys.readouterr().out)
    ref = jr.simulate(jr.FirstOrderModel(jr.examples.two_axle()), 80.0, 2.0, 0.003, n_save=101)
    assert rep["result"] == "ok" and rep["geometry"] == "circular profiles" and rep["flange_contact"] is False
    assert rep["amplitude_mm"] == pytest.approx(1e3 * float(ref.amplitude), rel=1e-12)
    assert rep["max_YQ"] == pytest.approx(float(ref.max_YQ), rel=1e-12) and rep["steps"] == int(ref.num_steps)
    assert rep["saved"] == str(npz) and rep["plot"] == str(png) and png.stat().st_size > 10_000
    with np.load(npz) as out:
        assert out["ts"].shape == (101,) and out["states"].shape[0] == 101
        assert out["y"].shape == out["YQ"].shape == (101, 2)
        np.testing.assert_array_equal(out["y"], np.asarray(ref.y))


def test_simulate_summary_and_exit_status_of_a_derailed_run(monkeypatch, capsys):
    assert main(SIM) == 0
    text = capsys.readouterr().out
    for words in ("result:         ok", "amplitude:", "max Y/Q:", "flange contact: no", "steps:"):
        assert words in text
    real = simulation.simulate

    def derailed(*args, **kwargs):
        sol = real(*args, **kwargs)
        return eqx.tree_at(lambda s: s.result, sol, np.int32(jr.RESULT.derailed))

    monkeypatch.setattr(simulation, "simulate", derailed)
    assert main([*SIM, "--model", "first-order"]) == 1
    out, err = capsys.readouterr()
    assert "result:         derailed" in out and "exit status 1" in err


def test_simulate_with_the_profiles_of_a_vehicle_file(tmp_path, capsys):
    jr.save_vehicle(jr.examples.two_axle(), tmp_path / "plain.toml")
    drop = ("gamma0", "rho0 ", "rho0_wheel", "contact_half_distance")
    lines = [ln for ln in (tmp_path / "plain.toml").read_text().splitlines() if not ln.startswith(drop)]
    path = tmp_path / "wagon.toml"
    path.write_text("\n".join(lines) + '\n\n[profiles]\nwheel = "S1002"\nrail = "UIC60"\n')
    assert main(["simulate", str(path), "--speed", "120", "--t1", "0.5", "--n-save", "11", "--json"]) == 0
    captured = capsys.readouterr()
    rep = json.loads(captured.out)
    assert rep["geometry"] == "S1002 / UIC60 at 1:40 (contact table)" and rep["result"] == "ok"
    assert rep["flange_clearance_mm"] == pytest.approx(11.0) and "contact table" in captured.err


def test_bifurcation_json_plot_and_arrays(tmp_path, capsys):
    png, npz = tmp_path / "bif.png", tmp_path / "bif.npz"
    assert main([*BIF, "--json", "--plot", str(png), "--out", str(npz)]) == 0
    captured = capsys.readouterr()
    rep = json.loads(captured.out)
    assert "simulating 6 runs" in captured.err and "done in" in captured.err
    assert rep["speeds_m_per_s"] == [70.0, 85.0, 100.0] and rep["runs"] == 6
    assert len(rep["amplitude_large_mm"]) == len(rep["result_small"]) == 3
    # circular profiles, symmetric: every run ends centred (mean shift well inside the 0.5 mm threshold)
    assert len(rep["offset_large_mm"]) == 3 and all(abs(o) < 0.5 for o in rep["offset_large_mm"])
    assert rep["at_rest_off_centre_large"] == rep["at_rest_off_centre_small"] == [False] * 3
    assert rep["resolution_m_per_s"] == 15.0
    model = jr.FirstOrderModel(jr.examples.two_axle())
    assert rep["linear_critical_speed_model_m_per_s"] == pytest.approx(float(jr.linear_critical_speed(model, 35.0,
                                                                                                      200.0)))
    assert rep["linear_critical_speed_core_m_per_s"] == pytest.approx(
        float(jr.critical_speed_physical(jr.examples.two_axle())))
    assert png.stat().st_size > 10_000
    with np.load(npz) as out:
        np.testing.assert_array_equal(out["speeds"], [70.0, 85.0, 100.0])
        assert out["amplitude_large"].shape == out["result_small"].shape == out["offset_small"].shape == (3,)
        vnl = rep["nonlinear_critical_speed_m_per_s"]
        assert (np.isnan(out["critical_speed"]) if vnl is None else float(out["critical_speed"]) == vnl)


def test_bifurcation_table(capsys):
    assert main([*BIF, "--model", "first-order"]) == 0
    text = capsys.readouterr().out
    assert "first-order (52,8), circular profiles" in text
    assert "V [m/s]" in text and "large [mm]" in text and "small [mm]" in text
    assert text.count(" ok / ok") + text.count("derailed") + text.count("failed") >= 3
    assert "nonlinear critical speed V_nl" in text and "linear critical speed:" in text


@pytest.mark.parametrize("argv, name", [
    (["simulate", "--example", "two_axle", "--speed", "-3"], "--speed"),
    (["simulate", "--example", "two_axle", "--speed", "80", "--t1", "0"], "--t1"),
    (["simulate", "--example", "two_axle", "--speed", "fast"], "--speed"),
    (["bifurcation", "--example", "two_axle", "--speeds", "100:70:3"], "--speeds"),
    (["bifurcation", "--example", "two_axle", "--speeds", "70:100"], "--speeds"),
    (["bifurcation", "--example", "two_axle", "--speeds", "70:100:1"], "--speeds"),
    (["bifurcation", "--example", "two_axle", "--speeds", "-10:100:5"], "--speeds"),
    (["bifurcation", "--example", "two_axle", "--speeds", "70:100:5", "--n-save", "1"], "--n-save"),
])
def test_bad_arguments_exit_2_naming_the_argument(argv, name, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert f"argument {name}" in capsys.readouterr().err


@pytest.mark.parametrize("extra, words", [
    (["--y0", "0.05"], "initial lateral offset"),
    (["--inclination", "1:20"], "--inclination applies to real profiles"),
    (["--profiles", "S1002", "S1002"], "--profiles: 'S1002' is not a rail profile"),
    (["--profiles", "S1002", "UIC6O"], "--profiles: rail 'UIC6O'"),
])
def test_refused_values_exit_2_with_the_reason(extra, words, capsys):
    assert main(["simulate", "--example", "two_axle", "--speed", "80", *extra]) == 2
    assert words in capsys.readouterr().err


def test_simulate_second_order_and_bogie_models(capsys):
    # the programs of the README's second-order run and of test_bogie's coach run (same model, shapes and options)
    assert main(["simulate", "--example", "two_axle", "--model", "second-order", "--speed", "30", "--t1", "0.5",
                 "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    ref = jr.simulate(jr.SecondOrderModel(jr.examples.two_axle()), speed=30.0, t1=0.5, y0_lateral=0.003)
    assert rep["model"] == "second-order" and rep["result"] == "ok" and rep["steps"] == int(ref.num_steps)
    assert rep["amplitude_mm"] == pytest.approx(1e3 * float(ref.amplitude), rel=1e-12)
    assert main(["simulate", "--example", "two-axle", "--model", "second-order", "--speed", "30", "--t1", "0.5"]) == 0
    assert "model:          second-order (45,1), circular profiles" in capsys.readouterr().out
    # a bogie vehicle runs its own model without --model
    assert main(["simulate", "--example", "bogie_coach", "--speed", "140", "--t1", "1", "--n-save", "101",
                 "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["model"] == "bogie" and rep["result"] == "ok" and rep["flange_clearance_mm"] == pytest.approx(7.0)


def test_bifurcation_of_the_second_order_model(monkeypatch, capsys):
    # the model's own linear critical speed (a minute of tracing for the second-order model) is replaced: the
    # command's part is the ensemble of the model it was given
    seen = []
    monkeypatch.setattr(linear_stability, "linear_critical_speed",
                        lambda model, lo, hi: seen.append((type(model), lo, hi)) or 88.9)
    assert main(["bifurcation", "--example", "two_axle", "--model", "second-order", "--speeds", "70:100:2",
                 "--t1", "0.5", "--n-save", "51", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert seen == [(jr.SecondOrderModel, 35.0, 200.0)]
    assert rep["model"] == "second-order" and rep["runs"] == 4 and rep["speeds_m_per_s"] == [70.0, 100.0]
    assert rep["result_large"] == rep["result_small"] == ["ok", "ok"]
    assert all(a > 0 for a in rep["amplitude_large_mm"])
    assert rep["linear_critical_speed_model_m_per_s"] == 88.9
    assert rep["linear_critical_speed_core_m_per_s"] == pytest.approx(
        float(jr.critical_speed_physical(jr.examples.two_axle())))


@pytest.mark.parametrize("argv, words", [
    (["simulate", "--example", "bogie_coach", "--model", "second-order", "--speed", "80"],
     "--model second-order runs on a rigidly guided vehicle (jaxrail.Vehicle), but example bogie_coach is a bogie "
     "vehicle (jaxrail.BogieVehicle): pass --model bogie, or leave --model out."),
    (["bifurcation", "--example", "two_axle", "--model", "suspended", "--speeds", "70:100:3"],
     "pass --model first-order or --model second-order, or leave --model out."),
    (["simulate", "--example", "two_axle_elastic", "--model", "bogie", "--speed", "80"],
     "pass --model suspended, or leave --model out."),
    (["simulate", "--example", "bogie_coach", "--speed", "80", "--profiles", "S1002", "UIC60"],
     "--profiles and --inclination apply to the models of a rigidly guided vehicle"),
])
def test_a_model_that_does_not_fit_the_vehicle_exits_2_saying_what_to_pass(argv, words, capsys):
    assert main(argv) == 2
    assert words in capsys.readouterr().err


def test_a_model_that_does_not_fit_a_vehicle_file(tmp_path, capsys):
    path = tmp_path / "coach.toml"
    jr.save_vehicle(jr.examples.bogie_coach(), path)
    assert main(["simulate", str(path), "--model", "second-order", "--speed", "80"]) == 2
    assert f"but {path} is a bogie vehicle (jaxrail.BogieVehicle): pass --model bogie" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(path), "--model", "third-order", "--speed", "80"])
    assert exc.value.code == 2 and "argument --model: invalid choice: 'third-order'" in capsys.readouterr().err
