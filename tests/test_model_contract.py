"""The model contract: a second model written only against it runs through every analysis function unchanged, and
the first-order model has no stale copies of its vehicle (sweeps equal rebuilding the model per value)."""

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from _reference import first_crossing
from _wickens import WickensWheelset, numpy_state_matrix


@pytest.fixture(scope="module")
def wheelset():
    return WickensWheelset()


def test_wickens_linearization_and_critical_speed_match_numpy(wheelset):
    # the model's jacfwd linearization equals the textbook equations written in numpy (round-off)
    for V in (10.0, 50.0, 120.0):
        J = np.asarray(jr.linearize(wheelset, V))
        ref = numpy_state_matrix(wheelset, V)
        assert np.max(np.abs(J - ref)) <= 1e-12 * np.max(np.abs(ref))
    ref = first_crossing(lambda V: np.max(np.linalg.eigvals(numpy_state_matrix(wheelset, V)).real), 5.0, 200.0)
    vc = float(jr.linear_critical_speed(wheelset, 5.0, 200.0))
    print(f"\nWickens wheelset: V_c = {vc:.6f} m/s (numpy scan + brentq {ref:.6f})")
    # Newton on the crossing eigenvalue converges to round-off; brentq's xtol 1e-13
    assert vc == pytest.approx(ref, rel=1e-10)
    # Klingel: at the crossing the hunting frequency lies near the kinematic V/(2 pi) sqrt(lam/(b r0))
    lam = np.linalg.eigvals(numpy_state_matrix(wheelset, vc))
    omega = np.max(np.abs(lam[np.abs(lam.real) < 1e-6].imag))
    kin = vc * np.sqrt(float(wheelset.conicity / (wheelset.half_gauge * wheelset.rolling_radius)))
    assert 0.5 < omega / kin < 2.0  # the suspension stiffens the kinematic mode; same order
    # stable everywhere in the interval: inf; already unstable at v_min: 0
    assert float(jr.linear_critical_speed(wheelset, 5.0, 0.5 * vc)) == np.inf
    assert float(jr.linear_critical_speed(wheelset, 1.1 * vc, 2 * vc)) == 0.0
    with pytest.raises(ValueError, match="v_max"):
        jr.linear_critical_speed(wheelset, 50.0, 40.0)


def test_linear_critical_speed_gradients_match_finite_differences(wheelset):
    grad = jax.grad(lambda m: jr.linear_critical_speed(m, 5.0, 200.0))(wheelset)
    for name in ("yaw_stiffness", "lateral_stiffness", "conicity", "f11", "mass"):
        x0 = float(getattr(wheelset, name))
        h = 1e-5 * x0
        f = lambda x: float(jr.linear_critical_speed(jr.set_param(wheelset, name, x), 5.0, 200.0))  # noqa: E731
        fd = (f(x0 + h) - f(x0 - h)) / (2 * h)
        # central differences: O(h^2) truncation, ~1e-14/h round-off of the 1e-14-converged crossing
        assert float(getattr(grad, name)) == pytest.approx(fd, rel=1e-6), name
    # vmap over a batch of models: the same values as one at a time
    ks = jnp.array([1e6, 2e6, 4e6])
    vb = jax.vmap(lambda k: jr.linear_critical_speed(jr.set_param(wheelset, "yaw_stiffness", k), 5.0, 200.0))(ks)
    one = [float(jr.linear_critical_speed(jr.set_param(wheelset, "yaw_stiffness", k), 5.0, 200.0)) for k in ks]
    np.testing.assert_allclose(np.asarray(vb), one, rtol=1e-12)


def test_wickens_runs_through_simulation_ensemble_bifurcation_and_sweep(wheelset):
    vc = float(jr.linear_critical_speed(wheelset, 5.0, 200.0))
    below = jr.simulate(wheelset, 0.8 * vc, 5.0, 0.003)
    above = jr.simulate(wheelset, 1.2 * vc, 5.0, 0.003)
    assert int(below.result) == jr.RESULT.ok and int(above.result) == jr.RESULT.ok
    assert float(below.amplitude) < 1e-4 < 3e-3 < float(above.amplitude)  # decays below V_c, hunts above
    assert bool(above.flange_contact)  # the cycle reaches the flange spring (7 mm clearance)
    out = jr.ensemble(wheelset, jnp.array([0.8, 1.2]) * vc, 5.0, 0.003, n_save=501)
    # the batched and the single program are compiled separately and round differently; over 5 s of a limit cycle
    # in flange contact the step-size controller amplifies that round-off to ~1e-5 of the amplitude
    np.testing.assert_allclose(np.asarray(out.amplitude), [float(below.amplitude), float(above.amplitude)],
                               rtol=1e-4)
    diag = jr.bifurcation_diagram(wheelset, jnp.array([0.6, 0.8, 1.2]) * vc, t1=6.0, n_save=301)
    assert float(diag.critical_speed) == pytest.approx(1.2 * vc)
    # a derailing run is marked and the other kept
    kicked = jr.ensemble(wheelset, jnp.array([0.8 * vc, 0.8 * vc]), 1.0, jnp.array([0.001, 0.0165]),
                         derail_limit=0.0166)
    assert int(kicked.result[0]) == jr.RESULT.ok
    # the sweep of a model parameter equals one model per value
    ks = np.array([1e6, 2e6, 4e6])
    res = jr.sweep(lambda m: jr.linear_critical_speed(m, 5.0, 200.0), wheelset, {"yaw_stiffness": ks})
    one = [float(jr.linear_critical_speed(WickensWheelset(yaw_stiffness=k), 5.0, 200.0)) for k in ks]
    np.testing.assert_allclose(np.asarray(res.values), one, rtol=1e-12)
    assert np.all(np.asarray(res.status) == jr.RESULT.ok)


def test_solver_choice_and_gradient_through_a_simulation(wheelset):
    # another diffrax solver and controller give the same decay (to the integration tolerance)
    vc = float(jr.linear_critical_speed(wheelset, 5.0, 200.0))
    ref = jr.simulate(wheelset, 0.9 * vc, 3.0, 0.003, rtol=1e-9, atol=1e-12)
    other = jr.simulate(wheelset, 0.9 * vc, 3.0, 0.003, solver=dfx.Dopri8(),
                        stepsize_controller=dfx.PIDController(rtol=1e-9, atol=1e-12))
    np.testing.assert_allclose(np.asarray(other.y), np.asarray(ref.y), atol=1e-9)

    # d(amplitude after a 3 mm offset)/d(yaw stiffness), through the solve, against central differences
    def amp(k):
        return jr.simulate(jr.set_param(wheelset, "yaw_stiffness", k), 0.9 * vc, 3.0, 0.003, rtol=1e-10,
                           atol=1e-13).amplitude

    # the finite differences take the values of the same reverse-mode programs (no separate primal compilation)
    value_and_grad = jax.value_and_grad(amp)
    k0 = float(wheelset.yaw_stiffness)
    g = float(value_and_grad(k0)[1])
    h = 1e-4 * k0
    fd = (float(value_and_grad(k0 + h)[0]) - float(value_and_grad(k0 - h)[0])) / (2 * h)
    print(f"\nd amplitude / d yaw_stiffness: grad {g:.6e}, finite differences {fd:.6e} m/(N m/rad)")
    # the amplitude is a max - min over the save grid: smooth while the arg-max points stay (checked by FD);
    # 1e-4 relative: the adaptive step sequence differs between the three runs (tolerance 1e-10)
    assert g == pytest.approx(fd, rel=1e-4)
    assert np.isfinite(g) and g != 0.0


def test_rigid_track_option_is_explicit():
    veh = jr.examples.two_axle(track_lateral_stiffness=5e7)
    assert jr.FirstOrderModel(veh).n_state == 12  # finite c_r: flexible by default
    with pytest.raises(ValueError, match="flexible_track"):
        jr.FirstOrderModel(veh, flexible_track=False)
    # built under vmap the vehicle is traced: the option must be given, and then the state keeps its size
    cr = jnp.array([5e7, 1e8])
    with pytest.raises(ValueError, match="flexible_track"):
        jax.vmap(lambda c: jr.FirstOrderModel(jr.set_param(veh, "track_lateral_stiffness", c)).n_state)(cr)
    sizes = eqx.filter_vmap(
        lambda c: jnp.asarray(jr.FirstOrderModel(jr.set_param(veh, "track_lateral_stiffness", c),
                                                 flexible_track=True).n_state))(cr)
    assert list(np.asarray(sizes)) == [12, 12]
    # inf on a flexible-track model is the rigid track: the same lateral eigenvalues as the rigid model
    rigid = jr.FirstOrderModel(jr.examples.two_axle())
    flex_inf = jr.FirstOrderModel(jr.examples.two_axle(), flexible_track=True)
    J_r = np.asarray(jr.linearize(rigid, 40.0))
    J_f = np.asarray(jr.linearize(flex_inf, 40.0))
    np.testing.assert_allclose(J_f[:6, :6], J_r, rtol=1e-12, atol=1e-12)
    assert np.all(J_f[6:, :] == 0.0)


# -- the first-order model on the contract -------------------------------------------------------------------------

V_MIN, V_MAX = 20.0, 250.0


def _lcs(model):
    return jr.linear_critical_speed(model, V_MIN, V_MAX)


def test_first_order_linear_critical_speed_scan_limit_and_gradient():
    veh = jr.examples.two_axle()
    model = jr.FirstOrderModel(veh)
    vc = float(_lcs(model))
    # independent reference: numpy eigenvalues of the same jacobian on a scan, polished by brentq
    ref = first_crossing(lambda V: np.max(np.linalg.eigvals(np.asarray(jr.linearize(model, V))).real),
                          V_MIN, V_MAX, n=120)
    print(f"\nfirst-order model: V_c = {vc:.6f} m/s (numpy scan + brentq {ref:.6f})")
    assert vc == pytest.approx(ref, rel=1e-9)
    # section 54's limit gamma0 -> 0 at a fixed effective conicity (nu = 0: C11 = C22 as the core assumes): the
    # model's crossing tends to the core's exact critical speed; the remaining difference is O(gamma0)
    errs = []
    for g0 in (0.01, 0.005):
        k = 0.12 / g0
        small = jr.examples.two_axle(gamma0=g0, rho0_wheel=0.3 * k / (k - 1), poisson=0.0)
        core = float(jr.critical_speed_physical(small))
        errs.append(abs(float(jr.linear_critical_speed(jr.FirstOrderModel(small), V_MIN, 600.0)) / core - 1))
    print(f"relative difference to critical_speed_physical at gamma0 = 0.01, 0.005: {errs[0]:.2e}, {errs[1]:.2e}")
    # measured 1.07e-2 and 5.9e-3 (1.6e-2 at 0.02): halving gamma0 roughly halves it
    assert errs[1] < 0.008 and 1.5 < errs[0] / errs[1] < 2.6
    # exact derivative (implicit function theorem) against central differences in rho0* and the damper rate
    grad = jax.grad(lambda m: _lcs(m))(model)
    for name in ("rho0_wheel", "damper_rate"):
        x0 = np.asarray(jr.get_param(model, f"vehicle.{name}"))
        h = 1e-5 * float(np.max(x0))
        f = lambda x: float(_lcs(jr.set_param(model, f"vehicle.{name}", x)))  # noqa: E731
        fd = (f(x0 + h) - f(x0 - h)) / (2 * h)
        g = float(np.sum(np.asarray(getattr(grad.vehicle, name))))
        print(f"d V_c / d {name}: {g:.6e} (central differences {fd:.6e})")
        assert g == pytest.approx(fd, rel=1e-5)


def test_sweep_of_vehicle_contact_fields_equals_rebuilding_the_model():
    base = jr.FirstOrderModel(jr.examples.two_axle())
    for name, values in (("gamma0", np.array([0.03, 0.05])), ("rho0_wheel", np.array([0.40, 0.60]))):
        res = jr.sweep(_lcs, base, {f"vehicle.{name}": values})
        rebuilt = [float(_lcs(jr.FirstOrderModel(jr.examples.two_axle(**{name: x})))) for x in values]
        # vmap compiles another fusion than the single call: agreement to round-off of the Newton polish
        np.testing.assert_allclose(np.asarray(res.values), rebuilt, rtol=1e-12)
        # eqx.tree_at on the vehicle field: identical to a new model (the geometry is derived at evaluation)
        edited = eqx.tree_at(lambda m: getattr(m.vehicle, name), base, jnp.asarray(values[1]))
        assert float(_lcs(edited)) == rebuilt[1]

    # a short simulation amplitude, swept over rho0* and the friction, equals one model per value
    def amplitude(m):
        return jr.simulate(m, 70.0, 1.0, 0.004, n_save=101).amplitude

    values = np.array([0.40, 0.60])
    res = jr.sweep(amplitude, base, {"vehicle.rho0_wheel": values})
    rebuilt = [float(amplitude(jr.FirstOrderModel(jr.examples.two_axle(rho0_wheel=x)))) for x in values]
    np.testing.assert_allclose(np.asarray(res.values), rebuilt, rtol=1e-9)  # vmapped adaptive steps: 1e-9


def test_a_cone_needs_profiles_not_the_default_circular_geometry():
    with pytest.raises(ValueError, match="rho0_wheel"):
        jr.FirstOrderModel(jr.examples.two_axle(rho0_wheel=np.inf))
