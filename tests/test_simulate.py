"""Time-domain simulation and ensembles of the first-order model (jr.simulate, jr.ensemble)."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.analysis.simulation import check_model


def _envelope(y, ts, lo, hi):
    w = (ts >= lo) & (ts < hi)
    return float(np.max(np.abs(y[w])))


def test_simulate_contract():
    model = jr.FirstOrderModel(jr.examples.two_axle(), creep=jr.contact.Chartet(mu=0.3))
    sol = jr.simulate(model, speed=30.0, t1=5.0, y0_lateral=0.003)
    assert int(sol.result) == jr.RESULT.ok, sol.message()
    assert sol.ts.shape == (501,) and sol.states.shape == (501, 10) and sol.y.shape == (501, 2)
    # 30 m/s is far below the linear critical speed (~83 m/s): the 3 mm offset dies out
    assert float(sol.amplitude) < 1e-4  # m, vs 3 mm initially
    assert np.all(np.isfinite(np.asarray(sol.traction)))
    assert 0.0 <= float(sol.max_YQ) < 0.8


def test_small_amplitude_runs_decay_below_and_grow_above_the_linear_critical_speed():
    # a vehicle close to section 54's limit (gamma0 -> 0 with the same effective conicity, nu = 0), for which the
    # model's own linear critical speed is within 2 % of the core's (test_first_order), so +-10 % is decisive
    k = 0.12 / 0.02
    veh = jr.examples.two_axle(gamma0=0.02, rho0_wheel=0.3 * k / (k - 1), poisson=0.0)
    vc = float(jr.critical_speed_physical(veh))
    model = jr.FirstOrderModel(veh)
    out = jr.ensemble(model, jnp.array([0.9 * vc, 1.1 * vc]), t1=8.0, y0_lateral=5e-4, n_save=801)
    assert list(np.asarray(out.result)) == [0, 0], out.message()
    y, ts = np.asarray(out.y[..., 0]), np.asarray(out.ts[0])
    early = [_envelope(y[k], ts, 1.0, 3.0) for k in range(2)]
    late = [_envelope(y[k], ts, 6.0, 8.0) for k in range(2)]
    print(f"\nV_c = {vc:.1f} m/s; envelope 1-3 s / 6-8 s: 0.9 V_c {early[0]:.2e}/{late[0]:.2e} m, "
          f"1.1 V_c {early[1]:.2e}/{late[1]:.2e} m")
    assert late[0] < 0.5 * early[0]  # decays
    assert late[1] > 1.2 * early[1]  # grows


def test_ensemble_keeps_other_runs_when_one_derails_and_sweeps_parameters():
    veh = jr.examples.two_axle()
    ok = jr.FirstOrderModel(veh, track=jr.track.LateralKick(position=20.0, amplitude=0.004, length=10.0))
    bad = jr.FirstOrderModel(veh, track=jr.track.LateralKick(position=20.0, amplitude=0.030, length=4.0))
    models = jr.stack_models([ok, bad])
    out = jr.ensemble(models, jnp.array([30.0, 30.0]), t1=3.0, batched_model=True)
    res = np.asarray(out.result)
    assert res[1] == jr.RESULT.derailed  # a 30 mm kick over 4 m: the wheelset leaves the rails
    assert res[0] in (jr.RESULT.ok, jr.RESULT.nadal)
    assert np.isfinite(float(out.amplitude[0])) and np.all(np.isfinite(np.asarray(out.y[0])))


def test_bad_input_gives_value_error_before_any_solve():
    model = jr.FirstOrderModel(jr.examples.two_axle())
    negative = eqx.tree_at(lambda m: m.vehicle.spring_rate, model, -model.vehicle.spring_rate)
    with pytest.raises(ValueError, match="spring_rate"):
        jr.simulate(negative, speed=30.0, t1=1.0)
    with pytest.raises(ValueError, match="spring_rate"):
        check_model(jr.stack_models([model, negative]))
    with pytest.raises(ValueError, match="impossible"):
        jr.simulate(model, speed=30.0, t1=1.0, y0_lateral=0.05)  # 50 mm: off the rails
    with pytest.raises(ValueError, match="speed"):
        jr.simulate(model, speed=-30.0, t1=1.0)
    with pytest.raises(ValueError, match=r"run\(s\) \[1\]"):
        jr.ensemble(model, jnp.array([30.0, 40.0]), t1=1.0, y0_lateral=jnp.array([0.001, 0.04]))
    with pytest.raises(ValueError, match="t1"):
        jr.simulate(model, speed=30.0, t1=0.0)


def test_bifurcation_diagram_and_ramp_down_find_the_hunting_onset():
    # circular profiles: the cycles start at the model's own linear critical speed (a weakly subcritical Hopf
    # point: its fold lies 0.03 m/s lower, tests/test_limit_cycles.py), so the diagram's V_nl must sit at the
    # independently computed linear crossing (jr.linear_critical_speed, eigenvalues of the jacobian), within the
    # grid's resolution
    model = jr.FirstOrderModel(jr.examples.two_axle())
    vc = float(jr.linear_critical_speed(model, 20.0, 250.0))
    grid = np.arange(81.0, 97.0, 2.0)
    diag = jr.bifurcation_diagram(model, jnp.asarray(grid), t1=15.0, n_save=301)
    vnl, res = float(diag.critical_speed), float(diag.resolution)
    print(f"\nlinear crossing {vc:.2f} m/s; bifurcation diagram V_nl {vnl:.2f} m/s (grid step {res:.1f} m/s)")
    # the cycle must exceed the 0.5 mm threshold, and its amplitude grows as sqrt(V - V_c) from the crossing:
    # V_nl lies at most two grid steps above V_c, and never below it (no cycle below a supercritical Hopf point)
    assert vc <= vnl < vc + 2 * res
    small = np.asarray(diag.amplitude_small)
    assert np.all(small[grid < vc - res] < float(diag.threshold))  # below V_c small offsets die out
    # ramp-down from the cycle: the estimate lags below V_nl, and a slower ramp lags less (rises toward it)
    # (measured 74.5 and 78.7 m/s, extrapolated 82.9 m/s: the flange-contact cycle collapses slowly)
    ramp = jr.ramp_down_critical_speed(model, 1.15 * vc, 0.6 * vc, deceleration=[1.0, 0.5], settle=6.0,
                                       n_save=1201)
    fast, slow = (float(v) for v in ramp.critical_speed)
    print(f"ramp-down at 1 and 0.5 m/s^2: {fast:.2f}, {slow:.2f} m/s; extrapolated {float(ramp.extrapolated):.2f}")
    assert 0.6 * vc < fast < slow < float(ramp.extrapolated) < vnl
    with pytest.raises(ValueError):
        jr.bifurcation_diagram(model, jnp.array([50.0, 40.0]))
    with pytest.raises(ValueError):
        jr.ramp_down_critical_speed(model, 30.0, 60.0)


def test_throw_raises_where_the_result_code_would_report_a_failure():
    model = jr.FirstOrderModel(jr.examples.two_axle())
    sol = jr.simulate(model, speed=30.0, t1=1.0, y0_lateral=0.003, max_steps=5)
    assert int(sol.result) == jr.RESULT.failed  # max_steps reached: marked, not raised
    with pytest.raises(Exception, match="max_steps|maximum number"):
        jr.simulate(model, speed=30.0, t1=1.0, y0_lateral=0.003, max_steps=5, throw=True)


def test_message_names_a_limit_cycle_only_when_it_has_settled():
    """30 m/s: the offset dies out. 110 m/s: the stable cycle of the continuation (``python
    experiments/limit_cycles.py``: 5.79 mm at 110.23 m/s, in flange contact) is reached within 30 s and named, with
    that amplitude; after 6 s the run still grows, and says so with its rate. 90 m/s, near the fold (88.78 m/s),
    approaches its 4.08 mm cycle so slowly that it still grows by more than 1 % per cycle after 30 s."""
    model = jr.FirstOrderModel(jr.examples.two_axle())
    speeds = jnp.array([30.0, 90.0, 110.0])
    long = jr.ensemble(model, speeds, t1=30.0, y0_lateral=0.004, n_save=1501)
    short = jr.ensemble(model, speeds, t1=6.0, y0_lateral=0.004, n_save=1501)  # the same program
    words, early = long.message().split("; "), short.message().split("; ")
    print("\n" + long.message() + "\n" + short.message())
    assert words[0] == early[0] == "ok"
    assert words[1].startswith("ok, hunting: growing, ") and float(long.amplitude[1]) < 4.08e-3
    assert words[2].startswith("ok, hunting: ") and words[2].endswith(" mm limit cycle in flange contact")
    assert abs(float(long.amplitude[2]) - 5.79e-3) < 0.05e-3
    for w in early[1:]:
        assert w.startswith("ok, hunting: growing, ") and "% per cycle" in w


def test_checks_read_concrete_values_on_the_host_and_skip_traced_ones():
    from jaxrail.core.checks import host

    model = jr.FirstOrderModel(jr.examples.two_axle())
    out = host(model.vehicle)
    assert isinstance(out.body_mass, np.ndarray) and float(out.body_mass) == float(model.vehicle.body_mass)
    traced = jax.jit(lambda v: host(v) * 2.0)  # a traced value passes through unchanged (the check is skipped)
    assert float(traced(jnp.asarray(3.0))) == 6.0
    with pytest.raises(ValueError, match="speed must be a finite speed"):
        jr.simulate(model, speed=float("inf"), t1=1.0)
    with pytest.raises(ValueError, match="all speeds must be finite"):
        jr.ensemble(model, jnp.array([30.0, float("nan")]), t1=1.0)
