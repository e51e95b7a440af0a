"""The second-order model (45,1): energy balance, reduction to the first-order model, gradients, bad input.

One compiled energy run (free speed, buffer force 0, Tsit5 on the state with the non-conservative work appended)
serves the conservative and the dissipative 10 s runs (the damper rate and creep scale are array leaves), the
trajectory comparison with the first-order model and the forward-mode gradient (whose finite differences reuse it).
Measured on 2 shared cores: 48 s for this file and test_second_order_numpy.py with JAX's persistent cache warm,
140 s cold.
"""

import diffrax as dfx
import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.core.runtime import checks_as_nan
from _reference import first_crossing

V = 30.0
RTOL, ATOL = 1e-8, 1e-12


def _energy_run(model, y0, t1):
    """States, ``T + U`` and the non-conservative work ``W`` on 11 points of ``[0, t1]``; ``d(T+U)/dT`` and the
    power at the start (the pointwise identity), the centred state's energy and whether the solve succeeded.
    Traced with equinox's checks as NaN (no host callbacks), so that JAX's persistent cache keeps the program."""
    with checks_as_nan():
        return _energy_run_jit(model, y0, jnp.asarray(t1, dtype=float))  # t1 traced: one program for every length


@eqx.filter_jit
def _energy_run_jit(model, y0, t1):
    args = model.solver_args(V)

    def f(t, z, args):
        y = z[:-1]
        return jnp.concatenate([model.vector_field(t, y, args), model.power(t, y, args)[None]])

    ts = jnp.linspace(0.0, t1, 11)
    sol = dfx.diffeqsolve(dfx.ODETerm(f), dfx.Tsit5(), 0.0, t1, 1e-4, jnp.append(y0, 0.0), args=args,
                          saveat=dfx.SaveAt(ts=ts), stepsize_controller=dfx.PIDController(rtol=RTOL, atol=ATOL),
                          max_steps=20_000, adjoint=dfx.ForwardMode(), throw=False)
    E = jax.vmap(lambda t, y: model.energy(t, y, args))(ts, sol.ys[:, :-1])
    dE = jax.jvp(lambda y: model.energy(0.0, y, args), (y0,), (model.vector_field(0.0, y0, args),))[1]
    E_centred = model.energy(0.0, model.centred_state(), args)
    ok = sol.result == dfx.RESULTS.successful
    return sol.ys[:, :-1], E, sol.ys[:, -1], dE, model.power_terms(0.0, y0, args), E_centred, ok


def _model(damper_rate=30.0e3, creep_scale=1.0):
    return jr.SecondOrderModel(jr.examples.two_axle(damper_rate=damper_rate), traction=0.0,
                               creep_scale=creep_scale)


@pytest.fixture(scope="module")
def start():
    # a lateral offset, a yaw rate and a body roll rate, so that every coordinate moves
    return _model().initial_state(0.003, 0.0, 0.02).at[2 + 8].set(0.01)


@eqx.filter_jit
def _balance(model, y):
    """``d(T + U)/dT`` along the vector field and the non-conservative power at one state (no solve)."""
    args = model.solver_args(V)
    dE = jax.jvp(lambda x: model.energy(0.0, x, args), (y,), (model.vector_field(0.0, y, args),))[1]
    return dE, model.power(0.0, y, args)


def test_energy_identity_at_a_state(start):
    # an identity of Lagrange's equations (T quadratic in q', no explicit time): round-off only
    dE, P = _balance(_model(), start)
    assert float(P) < 0 and abs(float(dE - P)) < 1e-9 * abs(float(P)), (dE, P)
    dE0, P0 = _balance(_model(0.0, 0.0), start)
    assert float(P0) == 0.0 and abs(float(dE0)) < 1e-9 * abs(float(dE)), dE0


# the energy balance over 10 s runs (measured: residual 4.0 rtol without dampers and creep, 0.002 rtol of the work
# with them); the trajectory comparison and the gradient over 0.5 s, on the same compiled program
@pytest.fixture(scope="module")
def conservative(start):
    return _energy_run(_model(0.0, 0.0), start, 10.0)


@pytest.fixture(scope="module")
def dissipative(start):
    return _energy_run(_model(), start, 10.0)


@pytest.fixture(scope="module")
def dissipative_short(start):
    return _energy_run(_model(), start, 0.5)


def test_energy_conserved_without_dampers_and_creep(conservative):
    ys, E, W, dE, P, E_c, ok = conservative
    assert bool(ok) and np.all(np.isfinite(ys))
    assert float(jnp.max(jnp.abs(W))) == 0.0  # nothing does work
    # residual relative to the perturbation's energy (T + U minus that of the centred motion at the same speed);
    # the forward kinetic energy (1e7 J) is common to both and cancels
    scale = float(E[0] - E_c)
    res = float(jnp.max(jnp.abs(E - E[0]))) / scale
    assert scale > 0.1 and res < 10 * RTOL, (scale, res)


def test_energy_balance_with_dampers_and_creep(dissipative):
    ys, E, W, dE, terms, E_c, ok = dissipative
    assert bool(ok)
    P = sum(terms.values())
    # pointwise: d(T + U)/dT along the vector field equals the non-conservative power (an identity of Lagrange's
    # equations; round-off only)
    assert abs(float(dE - P)) < 1e-9 * abs(float(P)), (dE, P)
    # along the motion, to integration tolerance; relative to the work done (the perturbation loses most of it)
    res = float(jnp.max(jnp.abs(E - E[0] - W))) / float(jnp.max(jnp.abs(W)))
    assert float(W[-1]) < 0 and res < 10 * RTOL, (W[-1], res)


def test_forward_speed_is_the_free_speed(dissipative):
    # traction=0: the speed is free; the model's forward speed (what jr.simulate reports as Simulation.speed) is
    # V0 plus the state's s' deviation, and dampers and creep slow the vehicle: their work W [J] (negative) comes
    # out of the forward kinetic energy, dV ~ W / (M V) with M the translating mass and spin inertias
    model = _model()
    args, nq = model.solver_args(V), model.n_coordinates
    ys, W = dissipative[0], dissipative[2]
    ts = np.linspace(0.0, 10.0, 11)
    v = np.array([float(model.forward_speed(t, y, args)) for t, y in zip(ts, ys)])
    np.testing.assert_allclose(v, V + np.asarray(ys[:, nq]), rtol=0, atol=1e-12)
    assert v[-1] < V and float(W[-1]) < 0


def test_power_terms_sign(dissipative):
    # dampers and creep dissipate; no torque, no buffer force
    p = dissipative[4]
    assert float(p["dampers"]) < 0 and float(p["creep"]) < 0
    assert float(p["drive"]) == 0.0 and float(p["traction"]) == 0.0


def test_small_amplitude_trajectory_matches_first_order(dissipative_short, start):
    # the free-running second-order vehicle against the first-order model at constant speed: differences are the
    # wheelset roll inertia (3e-4 of the lateral mass), the speed change (second order) and the spin relaxation
    ys = dissipative_short[0]
    fo = jr.simulate(jr.FirstOrderModel(jr.examples.two_axle()), V, 0.5, state0=jnp.zeros(10).at[0].set(0.003)
                     .at[5].set(0.02).at[6].set(0.01), n_save=11, rtol=RTOL, atol=ATOL)
    v2, v1 = np.asarray(ys[:, 1]), np.asarray(fo.states[:, 0])
    assert np.max(np.abs(v2 - v1)) < 0.01 * np.max(np.abs(v1)), np.max(np.abs(v2 - v1))


@pytest.mark.parametrize("track_stiffness", [np.inf, 2.0e7])
def test_linearization_reduces_to_first_order(track_stiffness):
    # lateral state matrices at 30 m/s, gyroscopic terms off in both, on a rigid and on a flexible track (the
    # state then ends with the track deflections d_i). The force rows agree to round-off once the wheelset roll
    # inertia, which the first-order model drops, is added to its mass matrix:
    # dM = sum_i I_i phi_i'(0)^2 [1, 0, a_i]^T [1, 0, a_i] on (v, phi, psi); the massless track's rows d_i' (the
    # equation c_r d_i = H_i of both models) agree without correction
    veh = jr.examples.two_axle(track_lateral_stiffness=track_stiffness)
    so = jr.SecondOrderModel(veh, gyroscopic=False)
    fo = jr.FirstOrderModel(veh)
    n = so.n_track
    assert n == (0 if np.isinf(track_stiffness) else 2) and so.n_state == 16 + n
    J2 = np.asarray(jr.linearize(so, V, lateral=False))  # also the spin, pitch and forward rows: finite
    assert np.all(np.isfinite(J2))
    idx = np.asarray(so.lateral_indices)
    A2, A1 = J2[np.ix_(idx, idx)], np.asarray(jr.linearize(fo, V))
    assert A2.shape == A1.shape == (6 + n, 6 + n)
    geo = fo.contact_geometry
    roll_slope = float(jax.jvp(geo, (jnp.zeros(()),), (jnp.ones(()),))[1][1])
    M1 = np.asarray(fo.mass_matrix())[:3, :3]
    a = np.asarray(veh.axle_positions)
    J = np.stack([np.ones_like(a), np.zeros_like(a), a], axis=-1)
    dM = np.einsum("i,ij,ik->jk", np.asarray(veh.wheelset_roll_inertia) * roll_slope**2, J, J)
    A1c = np.linalg.solve(M1 + dM, M1 @ A1[3:6])
    scale = np.abs(A1[3:]).max(axis=1, keepdims=True)
    assert np.allclose(A2[:3], A1[:3])
    assert np.max(np.abs(A2[3:6] - A1c) / scale[:3]) < 1e-10
    assert np.max(np.abs(A2[6:] - A1[6:]) / scale[3:], initial=0.0) < 1e-10
    # uncorrected, the difference is the roll inertia's share, 3.7e-4 relative
    share = np.max(np.abs(A2[3:6] - A1[3:6]) / scale[:3])
    assert 1e-5 < share < 1e-3
    # docs/second_order.md's table, at its digits: dphi/dy = 0.0547 rad/m, sum I_i (dphi/dy)^2 = 4.2 kg added to the
    # lateral mass of 22.4 t, up to 3.7e-4 of the acceleration rows
    assert f"{abs(roll_slope):.4f}" == "0.0547" and f"{dM[0, 0]:.1f}" == "4.2" and f"{M1[0, 0] / 1e3:.1f}" == "22.4"
    assert f"{share:.1e}" == "3.7e-04"


def _flexible():
    return jr.SecondOrderModel(jr.examples.two_axle(track_lateral_stiffness=2.0e7), traction=0.0)


@pytest.fixture(scope="module")
def flexible(start):
    # the track deflected against the wheelsets' offset, so that d and d' move from the start
    y0 = jnp.concatenate([start, jnp.array([4.0e-4, -2.0e-4])])
    return _energy_run(_flexible(), y0, 10.0)


def test_energy_balance_on_a_flexible_track(flexible):
    # the massless track (45,1d): d' from its equation inside the vector field; the balance holds as on the rigid
    # track (measured: pointwise 5e-12 relative, Newton's residual on d'; along the run 0.001 rtol of the work)
    ys, E, W, dE, terms, E_c, ok = flexible
    assert bool(ok) and np.all(np.isfinite(ys))
    P = sum(terms.values())
    assert float(terms["creep"]) < 0 and float(terms["dampers"]) < 0
    assert abs(float(dE - P)) < 1e-9 * abs(float(P)), (dE, P)
    res = float(jnp.max(jnp.abs(E - E[0] - W))) / float(jnp.max(jnp.abs(W)))
    assert float(W[-1]) < 0 and res < 10 * RTOL, (W[-1], res)
    # the deflections decay with the motion (stable at 30 m/s) and stay well below the wheelset's offset
    d = np.asarray(ys[:, -2:])
    assert np.max(np.abs(d)) < 1e-3 and np.max(np.abs(d[-1])) < 0.1 * np.max(np.abs(d[0]))


def test_gradient_matches_finite_differences(start):
    # d(energy after 0.5 s)/d(damper rate) by forward mode through the solve, against central differences
    def energy_at_end(k):
        m = eqx.tree_at(lambda m: m.vehicle.damper_rate, _model(), jnp.full(2, k))
        return _energy_run(m, start, 0.5)[1][-1]

    # the finite differences take the primal output of the same forward-mode program (one compilation)
    def value_and_slope(k):
        return jax.jvp(energy_at_end, (jnp.asarray(k),), (jnp.asarray(1.0),))

    k0, h = 30.0e3, 300.0
    g = value_and_slope(k0)[1]
    fd = (value_and_slope(k0 + h)[0] - value_and_slope(k0 - h)[0]) / (2 * h)
    assert np.isfinite(float(g)) and abs(float(g - fd)) < 1e-3 * abs(float(fd)), (g, fd)


def test_bad_input():
    veh = jr.examples.two_axle()
    with pytest.raises(ValueError, match="traction"):
        jr.SecondOrderModel(veh, traction="fast")
    with pytest.raises(ValueError, match="torque"):
        jr.SecondOrderModel(veh, torque=[1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="Vehicle"):
        jr.SecondOrderModel("two_axle")
    with pytest.raises(ValueError, match="buffer force"):
        jr.SecondOrderModel(veh, traction=[1.0, 2.0])
    with pytest.raises(ValueError, match="impossible"):
        jr.SecondOrderModel(veh).initial_state(0.05)
    # a finite track stiffness with the rigid-track option, and a traced vehicle without the option
    soft = jr.examples.two_axle(track_lateral_stiffness=2.0e7)
    with pytest.raises(ValueError, match="flexible_track"):
        jr.SecondOrderModel(soft, flexible_track=False)
    with pytest.raises(ValueError, match="flexible_track"):
        eqx.filter_jit(lambda v: jr.SecondOrderModel(v).centred_state())(soft)
    assert jr.SecondOrderModel(soft).initial_state(0.003).shape == (18,)


def test_circular_constraint_jet_matches_nested_derivatives():
    # the implicit derivatives of the circular contact (no differentiation through the Newton iterations) against
    # jax.jvp twice through CircularGeometry.__call__; and their own y-derivatives (what linearize and the solver
    # Jacobians see) are consistent: d(height, roll)/dy = slope, d(slope)/dy = curvature. Round-off only (measured
    # 1e-14 relative)
    geo = jr.FirstOrderModel(jr.examples.two_axle()).contact_geometry
    ys = jnp.array([0.0, 0.003, -0.006, 0.012])
    jet, d_jet = jax.jit(jax.vmap(lambda y: jax.jvp(geo.constraint_jet, (y,), (jnp.ones(()),))))(ys)
    ref = jax.jit(jax.vmap(lambda y: jr.geometry.AbstractWheelsetGeometry.constraint_jet(geo, y)))(ys)
    for a, b in zip(jet, ref):
        assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(b)), (a, b)
    for a, b in ((d_jet[0][:, :2], jet[1]), (d_jet[1], jet[2])):
        assert np.max(np.abs(a - b)) < 1e-12 * np.max(np.abs(b)), (a, b)


def test_flexible_track_critical_speeds_are_the_readmes():
    """The README's linear critical speeds of the two-axle wagon at c_r = 2e7 N/m (96.36 m/s first order, 96.76 m/s
    second order, on [20, 250] m/s), at the digits it prints. First order: ``jr.linear_critical_speed`` (the same
    call as tests/test_structured_critical_speed.py, which checks it against the scan). Second order: the first
    zero crossing of ``max Re lambda`` of ``jr.linearize`` on the same 64-speed grid, polished by brentq on the
    host with NumPy's eigenvalues (an independent route to the number that compiles one linearization, not the
    whole search of ``linear_critical_speed``)."""
    soft = jr.examples.two_axle(track_lateral_stiffness=2.0e7)
    lo, hi = jnp.asarray(20.0), jnp.asarray(250.0)
    v1 = float(jr.linear_critical_speed(jr.FirstOrderModel(soft, flexible_track=True), lo, hi))
    so = jr.SecondOrderModel(soft)

    def growth(speed):
        return np.linalg.eigvals(np.asarray(jr.linearize(so, speed))).real.max()

    assert growth(20.0) < 0
    v2 = first_crossing(growth, 20.0, 250.0, n=64)
    assert (f"{v1:.2f}", f"{v2:.2f}") == ("96.36", "96.76")


def test_spin_relaxation_rate_is_the_docs():
    """docs/second_order.md: the wheelset spins relax at ``2 f11 r^2 / (I_y V)`` = 2230 1/s on the example at 30 m/s
    (a real eigenvalue pair of the full linearization, one per wheelset, far from the lateral modes)."""
    J = np.asarray(jr.linearize(jr.SecondOrderModel(jr.examples.two_axle()), 30.0, lateral=False))
    lam = np.linalg.eigvals(J)
    real = np.sort(lam[np.abs(lam.imag) < 1e-6].real)
    assert [f"{-x:.0f}" for x in real[:2]] == ["2230", "2230"] and real[2] > -1000.0
