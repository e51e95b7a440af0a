"""Design by gradient: tune to a target, unreachable targets, maximisation, solving for one parameter."""

import warnings

import jax
import numpy as np
import optax
import pytest

import jaxrail as jr
from jaxrail.studies.design import default_bounds

P0 = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)


def test_tune_contract_example():
    V0 = float(jr.critical_speed(P0))
    assert abs(0.8 / V0 - 1) >= 0.3  # the start is >= 30 % away
    p_new, history = jr.tune(P0, target=0.8, free=("C", "A", "Gamma"), optimizer=optax.adam(1e-2), steps=300)
    assert isinstance(p_new, jr.LinearLateral)
    assert abs(float(jr.critical_speed(p_new)) - 0.8) / 0.8 < 1e-6
    assert history.converged and history.steps <= 300
    assert len(history.loss) == len(history.speed) == history.steps + 1
    assert set(history.params) == {"C", "A", "Gamma"}
    if history.start == 0:  # the history follows the start that converged (0: the nominal design)
        assert history.params["C"][0] == pytest.approx(0.3)
    assert history.params["C"][-1] == pytest.approx(float(p_new.C))
    # fixed quantities untouched
    assert float(p_new.m_psi) == 0.25 and float(p_new.k_phi) == 0.2


def test_tune_example_vehicle_groups_across_a_jump():
    """The example's groups: V_c jumps from ~0.6 to ~1.07 where a window of instability closes, so the target 0.8
    is reached only in a sliver of the box (low Gamma, higher C): found from one of the vmapped starts."""
    p0 = jr.dimensionless(jr.examples.two_axle()).lateral
    assert abs(0.8 / float(jr.critical_speed(p0)) - 1) >= 0.3
    p_new, history = jr.tune(p0, target=0.8, free=("C", "A", "Gamma"), optimizer=optax.adam(1e-2), steps=300)
    assert abs(float(jr.critical_speed(p_new)) / 0.8 - 1) < 1e-6
    assert history.converged and history.steps <= 300


def _random_case(rng):
    """A random nominal design and a target: the critical speed of a random point of the inner box."""
    while True:
        d = dict(C=rng.uniform(0.1, 1.0), A=rng.uniform(0.4, 1.0), Gamma=rng.uniform(0.1, 0.8),
                 m_psi=rng.uniform(0.05, 0.8), m_phi=rng.uniform(0.3, 2.5), k_phi=rng.uniform(0.05, 1.0))
        d["m_vphi"] = rng.uniform(-0.8, 0.8) * np.sqrt(d["m_phi"])
        p0 = jr.LinearLateral(**d)
        V0 = float(jr.critical_speed(p0))
        if not (np.isfinite(V0) and V0 > 0):
            continue
        q = p0
        for name, (lo, hi) in default_bounds(p0, ("C", "A", "Gamma")).items():
            # inner 80 % of the box (in the reparametrized coordinate): the logistic map reaches the edges only
            # asymptotically, so a target made at the very edge is reachable only in the limit
            u = rng.uniform(0.1, 0.9)
            x = lo * (hi / lo) ** u if name != "A" else lo + (hi - lo) * u
            q = jr.set_param(q, name, x)
        target = float(jr.critical_speed(q))
        if np.isfinite(target) and target > 0 and abs(target / V0 - 1) >= 0.3:
            return p0, target


def test_tune_reaches_20_random_reachable_targets():
    rng = np.random.default_rng(2026)
    steps = []
    for _ in range(20):
        p0, target = _random_case(rng)
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # "not converged" would be a failure
            p_new, h = jr.tune(p0, target=target, free=("C", "A", "Gamma"), optimizer=optax.adam(1e-2), steps=300)
        assert abs(float(jr.critical_speed(p_new)) / target - 1) < 1e-6
        steps.append(h.steps)
    assert max(steps) <= 300


def test_tune_physical_vehicle():
    veh = jr.examples.two_axle()
    V0 = float(jr.critical_speed_physical(veh))  # 83.3 m/s
    target = 0.65 * V0
    free = ("rho0_wheel", "gamma0", "semi_wheelbase")
    v_new, h = jr.tune(veh, target=target, free=free, optimizer=optax.adam(1e-2), steps=300)
    assert isinstance(v_new, jr.Vehicle)
    assert abs(float(jr.critical_speed_physical(v_new)) / target - 1) < 1e-6
    assert float(v_new.rho0_wheel) > float(v_new.rho0)  # default box keeps a hollow tread
    a = np.asarray(v_new.axle_positions)
    assert a[0] == pytest.approx(-a[1]) and a[0] == pytest.approx(h.params["semi_wheelbase"][-1])
    # loads follow the static balance after the wheelbase changed
    assert 2 * float(np.sum(v_new.wheel_loads)) == pytest.approx(jr.GRAVITY * (20000 + 2 * 1200), rel=1e-12)


def test_unreachable_target_gets_a_clear_report():
    with pytest.raises(jr.UnreachableTargetError, match="unreachable") as err:
        jr.tune(P0, target=50.0, free=("C", "Gamma"), optimizer=optax.adam(1e-2), steps=60)
    e = err.value
    assert e.supremum < 50.0 and "Widen the bounds" in str(e)
    assert isinstance(e.best, jr.LinearLateral) and not e.history.converged


def test_bad_tune_input_is_refused_before_optimising():
    with pytest.raises(ValueError, match="unknown free quantity"):
        jr.tune(P0, target=0.8, free=("semi_wheelbase",))
    with pytest.raises(ValueError, match="target"):
        jr.tune(P0, target=-1.0)
    with pytest.raises(ValueError, match="outside its bounds"):
        jr.tune(P0, target=0.8, free=("C",), bounds={"C": (0.5, 1.0)})
    with pytest.raises(ValueError, match="positive"):
        jr.tune(P0, target=0.8, free=("C",), bounds={"C": (-1.0, 1.0)})
    unstable = jr.set_param(P0, "A", -1.5)  # C (1 + A) < 0: V_c = 0, no gradient direction
    with pytest.raises(ValueError, match="finite positive critical speed"):
        jr.tune(unstable, target=0.8, free=("C",))


def test_maximize_within_bounds_against_a_grid():
    bounds = {"C": (0.1, 0.9), "Gamma": (0.1, 0.9)}
    p_best, h = jr.maximize_critical_speed(P0, free=("C", "Gamma"), bounds=bounds, starts=4, steps=300)
    best = float(jr.critical_speed(p_best))
    # independent check: a 60 x 60 grid sweep over the same box
    grid = jr.sweep(jr.critical_speed, P0, {"C": np.linspace(0.1, 0.9, 60), "Gamma": np.linspace(0.1, 0.9, 60)})
    top = float(np.nanmax(grid.values))
    # the optimum lies on/inside the box; the grid's best is below the true maximum up to its spacing
    assert best >= top * (1 - 1e-3)
    assert 0.1 <= float(p_best.C) <= 0.9 and 0.1 <= float(p_best.Gamma) <= 0.9


def test_solve_parameter_and_its_implicit_derivative():
    veh = jr.examples.two_axle()
    rho = jr.solve_parameter(veh, "rho0_wheel", 60.0, 0.32, 2.0)
    assert float(jr.critical_speed_physical(jr.set_param(veh, "rho0_wheel", rho))) == pytest.approx(60.0, rel=1e-9)
    g = float(jax.grad(lambda t: jr.solve_parameter(veh, "rho0_wheel", t, 0.32, 2.0))(60.0))
    h = 1e-3
    fd = (float(jr.solve_parameter(veh, "rho0_wheel", 60.0 + h, 0.32, 2.0))
          - float(jr.solve_parameter(veh, "rho0_wheel", 60.0 - h, 0.32, 2.0))) / (2 * h)
    # central difference error O(h^2) ~ 1e-7 relative; bisection converged to 1e-12
    assert g == pytest.approx(fd, rel=1e-5)
    with pytest.raises(ValueError, match="does not change sign"):
        jr.solve_parameter(veh, "rho0_wheel", 60.0, 0.32, 0.33)


def test_quantities_that_may_be_zero_are_designed_on_a_linear_scale():
    """damper_rate and cg_height may be 0: their box is 0 .. 3 x0 on a linear scale (the field table's rule), and the
    map's gradient stays finite however large the quantity (no overflowing exponential of a linear one)."""
    from jaxrail.studies.box import _setup

    veh = jr.examples.two_axle()
    free, box, mp, z0 = _setup(veh, ("rho0_wheel", "damper_rate"), None)
    assert box["damper_rate"] == (0.0, 90000.0) and list(np.asarray(mp.log)) == [True, False]
    jac = np.asarray(jax.jacfwd(mp.x)(z0))
    assert np.all(np.isfinite(jac)) and jac[1, 1] == pytest.approx(8 / 9 * 30000.0)  # ~x0 per unit of z at x0
    target = 0.9 * float(jr.critical_speed_physical(veh))
    v_new, h = jr.tune(veh, target, free=("rho0_wheel", "damper_rate"), optimizer=optax.adam(1e-2), steps=300)
    # measured: 5 steps from the nominal start to rho0_wheel = 0.6428 m, damper_rate = 26752 N s/m (on the old log
    # scale, 0.6426 m and 26188 N s/m)
    assert h.converged and h.start == 0 and h.steps <= 20
    assert abs(float(jr.critical_speed_physical(v_new)) / target - 1) < 1e-6
    assert 0 < float(v_new.damper_rate[0]) < 90000.0
