"""Results print their values with units, not array shapes."""

import jax
import jax.numpy as jnp
import numpy as np

import jaxrail as jr


def test_hunting_mode_and_critical_mode_show_values_and_units():
    veh = jr.examples.two_axle()
    text = repr(jr.hunting_mode_physical(veh))
    vc = float(jr.critical_speed_physical(veh))
    assert text.startswith("HuntingMode(speed=") and f"{vc:.4g} m/s" in text
    assert " Hz" in text and " m," in text and "km/h" in text and "result: crossing" in text
    assert "f64" not in text
    mode = repr(jr.critical_mode(jr.dimensionless(veh).lateral))
    assert "[W]" in mode and "[ell]" in mode and "Klingel" in mode and "eigenvector" in mode and "f64" not in mode
    cone = repr(jr.hunting_mode_physical(jr.examples.two_axle(rho0_wheel=np.inf)))
    assert "unstable at vanishing speed" in cone


def test_a_batch_of_modes_shows_ranges_and_counts():
    veh = jr.examples.two_axle()
    modes = jax.vmap(lambda r: jr.hunting_mode_physical(jr.set_param(veh, "rho0_wheel", r)))(
        jnp.array([0.4, 0.5, jnp.inf]))
    text = repr(modes)
    assert text.startswith("HuntingMode(3 vehicles:") and " .. " in text
    assert "2 crossing, 1 unstable at vanishing speed" in text


def test_traced_results_keep_the_structural_repr():
    seen = []
    jax.jit(lambda v: seen.append(repr(jr.hunting_mode_physical(v))) or 0.0)(jr.examples.two_axle())
    assert seen and "HuntingMode(" in seen[0]


def test_sweep_result_shows_axes_values_and_status():
    veh = jr.examples.two_axle()
    res = jr.sweep(jr.critical_speed_physical, veh, {"rho0_wheel": np.linspace(0.4, 0.9, 4)}, progress=False)
    text = repr(res)
    assert "critical_speed_physical" in text and "rho0_wheel[4] 0.4 .. 0.9" in text
    assert " m/s" in text and "4 points: 4 ok" in text


def test_simulation_shows_amplitude_and_result():
    model = jr.FirstOrderModel(jr.examples.two_axle(), creep=jr.contact.Chartet(mu=0.3))
    sol = jr.simulate(model, speed=30.0, t1=0.5, y0_lateral=0.003)
    text = repr(sol)
    assert text.startswith("Simulation(1 run over 0.5 s from 30 m/s:")
    assert " mm" in text and "max Y/Q=" in text and "result: ok" in text and "f64" not in text


def test_vehicles_show_their_fields_with_units():
    text = repr(jr.examples.two_axle())
    assert "body_mass=20000 kg" in text and "rho0_wheel=0.45 m" in text and "f64" not in text
    assert "primary_half_spacing=1 m" in repr(jr.examples.two_axle_elastic())
    assert "bogie_positions=[9.5, -9.5] m" in repr(jr.examples.bogie_coach())
