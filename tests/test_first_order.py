"""The first-order nonlinear model (52,8): consistency with the linear core (54,23b), energy, gradients, inputs."""

import re
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
import equinox as eqx

import jaxrail as jr
from jaxrail.geometry import CircularGeometry
from jaxrail import FirstOrderModel, linearize

_README_FLAT = re.sub(r"\s+", " ", (Path(__file__).resolve().parent.parent / "README.md").read_text(encoding="utf-8"))


def _vehicle(gamma0, **kw):
    """The example with ``gamma0`` and the same effective conicity ``gamma0 rho0*/(rho0* - rho0) = 0.12``.

    Section 54 keeps ``gamma0 << 1`` with ``ell gamma0 rho0*/(r (rho0* - rho0)) = O(1)``: this is that limit.
    ``poisson = 0``: the linear core uses one creep coefficient (Kalker's C11 of a circle) for both directions,
    the model C11 and C22, which coincide only for nu = 0.
    """
    k = 0.12 / gamma0
    return jr.examples.two_axle(gamma0=gamma0, rho0_wheel=0.3 * k / (k - 1), poisson=0.0, **kw)


def _match_error(model_eigs, core_eigs):
    """Max relative distance from each core eigenvalue to the nearest model eigenvalue."""
    return max(float(np.min(np.abs(model_eigs - lam)) / abs(lam)) for lam in core_eigs)


def test_consistency_with_linear_core_error_shrinks_with_gamma0():
    rows = []
    for g0 in (0.04, 0.02, 0.01):
        veh = _vehicle(g0)
        V = 30.0
        J = np.asarray(linearize(FirstOrderModel(veh), V))
        grp = jr.dimensionless(veh)
        A = np.asarray(jr.lateral_state_matrix(grp.lateral, V / grp.W))
        core = np.linalg.eigvals(A) * float(grp.W / grp.ell)  # lambda_phys = lambda W / ell (section 3 mapping)
        rows.append((g0, _match_error(np.linalg.eigvals(J), core)))
    print("\ngamma0   max relative eigenvalue error (model vs (54,23b))")
    for g0, err in rows:
        print(f"{g0:6.3f}   {err:.4e}")
    errs = [e for _, e in rows]
    # first-order terms neglected by section 54 (r tg(gamma0)/b, roll of the wheelsets, ...) give O(gamma0):
    # halving gamma0 must roughly halve the error (ratio 2 +- 30 %, the O(gamma0^2) remainder)
    assert errs[0] < 0.08
    for e_big, e_small in zip(errs, errs[1:]):
        assert 1.5 < e_big / e_small < 2.6
    # the README quotes these errors at the digits it prints
    quoted = "with a relative error " + ", ".join(f"{100 * e:.1f} %" for e in errs) + " for"
    assert quoted in _README_FLAT, quoted


def test_linearize_contract_and_hopf_crossing():
    veh = jr.examples.two_axle()
    model = jr.FirstOrderModel(veh, creep=jr.contact.Chartet(mu=0.3))
    J = jr.linearize(model, speed=30.0)
    assert J.shape == (6, 6) and bool(jnp.all(jnp.isfinite(J)))
    # centred equilibrium: the vector field vanishes there (no creepage, no net contact force)
    f0 = model.vector_field(0.0, model.centred_state(), (jnp.asarray(30.0), jnp.asarray(0.0)))
    assert float(jnp.max(jnp.abs(f0))) < 1e-9  # round-off of the preload / gravity balance, m/s^2
    # near-gamma0 -> 0 vehicle: the model's own linear critical speed is within 3 % of the core's
    veh2 = _vehicle(0.02)
    vc = float(jr.critical_speed_physical(veh2))
    m2 = FirstOrderModel(veh2)
    re = [float(np.max(np.linalg.eigvals(np.asarray(linearize(m2, f * vc))).real)) for f in (0.97, 1.03)]
    assert re[0] < 0 < re[1]


def test_gradients_finite_at_centred_contact():
    """d(vector field)/d(parameters) at zero creepage and centred contact: finite (safe sqrt/where everywhere)."""
    model = FirstOrderModel(jr.examples.two_axle())
    x0 = model.centred_state().at[5].set(1e-3)  # a lateral velocity: creepage through zero at the contact

    def out(m):
        f = lambda x: m.vector_field(0.0, x, (jnp.asarray(30.0), jnp.asarray(0.0)))  # noqa: E731
        return jnp.sum(f(x0) ** 2) + jnp.sum(f(m.centred_state()))  # through zero creepage and exactly at it

    grads = eqx.filter_grad(out)(model)
    leaves = [x for x in jax.tree_util.tree_leaves(grads) if x is not None]
    assert leaves and all(bool(jnp.all(jnp.isfinite(x))) for x in leaves)


def test_energy_conserved_without_damping_and_creep():
    veh = jr.examples.two_axle(damper_rate=0.0)
    model = FirstOrderModel(veh, creep_scale=0.0)  # all creep removed, dampers zero; flange spring engaged (8 mm)
    drifts = []
    for rtol in (1e-6, 1e-8):
        sol = jr.simulate(model, speed=30.0, t1=5.0, y0_lateral=0.008, rtol=rtol, atol=1e-3 * rtol)
        assert int(sol.result) in (jr.RESULT.nadal, jr.RESULT.ok)
        args = model.solver_args(30.0)
        E = jax.vmap(lambda y: model.energy(0.0, y, args))(sol.states)
        drifts.append(float(jnp.max(jnp.abs(E - E[0])) / E[0]))
    print(f"\nrelative energy drift over 5 s: rtol 1e-6: {drifts[0]:.2e}, rtol 1e-8: {drifts[1]:.2e}")
    # conserved to the integrator tolerance: drift of the order of rtol (x a few hundred steps) and falling with it
    assert drifts[0] < 1e-3
    assert drifts[1] < 1e-5
    assert drifts[1] < 0.05 * drifts[0]
    # the README quotes the two drifts at the digits it prints (mantissa and exponent as written there)
    quoted = " and ".join(f"{m}e{int(x)} (rtol {r})" for (m, x), r in
                          zip((f"{d:.1e}".split("e") for d in drifts), ("1e-6", "1e-8")))
    assert f"Energy drift without dampers and creep {quoted} over 5 s" in _README_FLAT, quoted


def test_gyroscopic_terms_are_power_neutral():
    veh = jr.examples.two_axle(damper_rate=0.0)
    model = FirstOrderModel(veh, creep_scale=0.0, gyroscopic=True)
    x = model.initial_state(0.004).at[7].set(0.01).at[5].set(0.02)
    dx = model.vector_field(0.0, x, (jnp.asarray(30.0), jnp.asarray(0.0)))
    dE = jax.jvp(lambda y: model.energy(0.0, y, model.solver_args(30.0)), (x,), (dx,))[1]
    assert abs(float(dE)) < 1e-9  # W; exact up to round-off (the gyroscopic forces do no work)


def test_flexible_track_adds_deflections_and_tends_to_rigid():
    J_rigid = np.asarray(linearize(FirstOrderModel(jr.examples.two_axle()), 30.0))
    J_flex = np.asarray(linearize(FirstOrderModel(jr.examples.two_axle(track_lateral_stiffness=1e12)), 30.0))
    assert J_flex.shape == (8, 8)
    e_r = np.linalg.eigvals(J_rigid)
    e_f = np.linalg.eigvals(J_flex)
    # a very stiff track: the six rigid-track eigenvalues are recovered (within 0.1 %: the series compliance of track and creep is ~K lambda/(V c_r) ~ 1e-4; the two extra ones are fast)
    for lam in e_r:
        assert np.min(np.abs(e_f - lam)) / abs(lam) < 1e-3


def test_circular_geometry_matches_linearization():
    veh = jr.examples.two_axle()
    geo = CircularGeometry.from_vehicle(veh)
    c = np.asarray(geo.central())
    assert abs(c[2] - 0.04) < 1e-12 and abs(c[4] - 0.46) < 1e-12 and abs(c[6] - 0.75) < 1e-12
    d = np.asarray(jax.jacfwd(geo)(jnp.asarray(0.0)))
    g0, tg, r, b, rho, rs = 0.04, np.tan(0.04), 0.46, 0.75, 0.30, 0.45
    # (54,11): roll, exact to first order
    phi = tg / (b - r * tg)
    assert d[1] == pytest.approx(phi, rel=1e-9)
    # exact first-order geometry of two arcs in internal contact (the wheel-arc centre hc below and q beside the
    # axle centre; the same closed form as tests/test_geometry.py): gamma' and lambda = rho0* sin(gamma0)(gamma'-phi')
    hc, q = r + rs * np.cos(g0), b + rs * np.sin(g0)
    gp = ((1 + hc * phi) * np.cos(g0) + q * phi * np.sin(g0)) / (rs - rho)
    assert d[2] == pytest.approx(gp, rel=1e-9)
    assert 0.5 * (d[4] - d[5]) == pytest.approx(rs * np.sin(g0) * (gp - phi), rel=1e-9)
    # the report's (54,12-13) drop the roll in the tangent condition (331,17): 1.6 % and 2.4 % here
    lam_54 = tg * rs / (rs - rho) / (1 - r / b * tg)
    dgam_54 = 1 / ((rs - rho) * (np.cos(g0) - r / b * np.sin(g0)))
    assert 0.5 * (d[4] - d[5]) == pytest.approx(lam_54, rel=0.03)
    assert d[2] == pytest.approx(dgam_54, rel=0.03)


def test_circular_geometry_contact_solution_and_its_implicit_derivatives():
    """The contact conditions hold at the solution up to 40 mm, and the implicit derivatives (custom_jvp) of the
    geometry, of its slope and of its parameter gradient equal central differences (step errors O(h^2): 1e-7)."""
    veh = jr.examples.two_axle()
    geo = CircularGeometry.from_vehicle(veh)
    for y in (0.0, 0.004, -0.012, 0.025, 0.04):
        z, th = np.asarray(geo(jnp.asarray(y)))[:2]
        for D0, D1, _, _ in geo._sides(jnp.asarray(z), jnp.asarray(th), jnp.asarray(y)):
            # |W_j - R_j| = rho0* - rho0 = 0.15 m to round-off: the Newton steps converged
            assert abs(float(jnp.hypot(D0, D1)) - 0.15) < 1e-15
    h, ys = 1e-5, jnp.linspace(-0.012, 0.012, 7)
    g, slope = jax.vmap(geo.value_and_slope)(ys)
    np.testing.assert_allclose(np.asarray(g), np.asarray(jax.vmap(geo)(ys)), rtol=0, atol=1e-15)
    fd = (jax.vmap(geo)(ys + h) - jax.vmap(geo)(ys - h)) / (2 * h)
    np.testing.assert_allclose(np.asarray(slope), np.asarray(fd[:, :2]), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(np.asarray(jax.vmap(jax.jacfwd(geo))(ys)), np.asarray(fd), rtol=1e-7, atol=1e-9)
    curv = jax.vmap(jax.jacfwd(lambda y: geo.value_and_slope(y)[1]))(ys)  # a second derivative through the rule
    fd2 = (jax.vmap(geo.value_and_slope)(ys + h)[1] - jax.vmap(geo.value_and_slope)(ys - h)[1]) / (2 * h)
    np.testing.assert_allclose(np.asarray(curv), np.asarray(fd2), rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(np.asarray(jax.vmap(geo.constraint_jet)(ys)[2]), np.asarray(curv), rtol=1e-12,
                               atol=1e-12)

    def roll_slope(gamma0):  # a parameter derivative (reverse mode) through the implicit rule
        g_ = CircularGeometry(gamma0=gamma0, rho0=geo.rho0, rho0_wheel=geo.rho0_wheel, b=geo.b, r=geo.r)
        return g_.value_and_slope(jnp.asarray(0.006))[1][1]

    dp = float(jax.grad(roll_slope)(jnp.asarray(0.04)))
    fdp = (float(roll_slope(jnp.asarray(0.04 + 1e-6))) - float(roll_slope(jnp.asarray(0.04 - 1e-6)))) / 2e-6
    assert dp == pytest.approx(fdp, rel=1e-6) and np.isfinite(dp)


def test_bad_input_is_refused():
    with pytest.raises(ValueError):
        jr.examples.two_axle(spring_rate=-1e6)
    with pytest.raises(ValueError):
        FirstOrderModel(jr.examples.two_axle(), flange_stiffness=-1.0)
    with pytest.raises(ValueError):
        FirstOrderModel(jr.examples.two_axle(), creep="chartet")
    with pytest.raises(ValueError):
        jr.linearize(FirstOrderModel(jr.examples.two_axle()), speed=-3.0)


def test_wheel_forces_from_the_wheelset_equilibrium():
    veh = jr.examples.two_axle()
    model = FirstOrderModel(veh, creep_scale=0.0)
    V = (jnp.asarray(30.0), jnp.asarray(0.0))
    d0 = model.diagnostics(0.0, model.centred_state(), V)
    Q0 = np.asarray(veh.wheel_loads)
    # centred: each wheel carries its static load; its lateral force is the normal force's +-Q tan(gamma0), which
    # cancels over the axle (1e-9 relative: round-off)
    assert np.allclose(np.asarray(d0.Q), Q0[:, None], rtol=1e-9)
    assert np.allclose(np.asarray(d0.Y)[:, 0], Q0 * np.tan(0.04), rtol=1e-9)
    assert np.max(np.abs(np.asarray(d0.Y).sum(axis=1))) < 1e-9 * Q0.max()
    d3 = model.diagnostics(0.0, model.initial_state(0.003), V)
    # 3 mm to the right: the load moves to the right wheel; the axle load grows by the spring force of the axle's
    # rise (the body held at w = 0): c_i * height(y)
    Q = np.asarray(d3.Q)
    rise = np.asarray(jax.vmap(model.contact_geometry)(d3.y))[:, 0]
    assert np.all(Q[:, 0] > Q[:, 1])
    assert np.allclose(Q.sum(axis=1), 2 * Q0 + np.asarray(veh.spring_rate) * rise, rtol=1e-9)
    # the lateral force from the normal forces (51,2b) equals the virtual-work resultant the dynamics uses, up to
    # the lever arms of the normal-force solve (rolling radius for the vertical arm): 1e-3 relative
    assert np.allclose(np.asarray(d3.Y).sum(axis=1), np.asarray(d3.H), rtol=1e-3)
    assert np.all(np.asarray(d3.H) > 0)  # the wheelset pushes the track to the right (report sign)
