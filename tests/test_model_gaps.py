"""Model paths that no other test pins by value (issue 26, item 2), each against something independent.

- the first-order model's gyroscopic terms (magnitude and sign, not only "no work"): a closed form;
- the second-order model's brake torques with a free speed (``torque=``, ``traction=``): a closed form;
- ``spin_creep=True``: a hand computation of the spin ``-+ sin(gamma)/r`` (46,14) through the creep law;
- ``body_cg_offset`` / ``body_roll_yaw_product`` non-zero, and the nonlinear right-hand side (flange spring,
  saturated creep, normal-force redistribution) at large shifts: the NumPy reference
  ``experiments/_numpy_first_order.py``.
"""

import os
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.models import wheel_rail as wr

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "experiments"))
from _numpy_first_order import NumpyFirstOrder  # noqa: E402

V = 30.0  # m/s
ARGS = (jnp.asarray(V), jnp.asarray(0.0))


# -- 1. gyroscopic terms of the first-order model ---------------------------------------------------------------
def test_gyroscopic_coupling_is_Iy_V_over_r():
    """``M (J_gyro - J)`` of the rates equals the closed-form gyroscopic matrix of wheelsets spinning at ``V/r``.

    Derivation (``docs/first_order.md``, gyroscopic terms): a wheelset spinning at ``Omega = V/r`` whose yaw rate
    is ``psi'`` takes the roll moment ``M_x = -I_y (V/r) psi'`` (roll right side down positive), and the frame the
    yaw moment ``+I_y (V/r) phi_i'``. The wheelset roll follows the contact constraint, ``phi_i' = sigma v_i'``
    with ``v_i = v + a_i psi`` and ``sigma = dphi/dv = -dtheta/dy = -tan(gamma0)/(b - r tan(gamma0))`` (the
    linearized circular contact (54,11); ``y = -v`` the geometry's shift). By virtual work ``M_x`` acts on ``v_i``
    as ``M_x sigma``. So the generalized forces on ``(v, psi)`` are
    ``Q_v = -I_y (V/r) n sigma psi'`` and ``Q_psi = -I_y (V/r) sigma psi' sum(a_i) + I_y (V/r) sigma (n v' +
    sum(a_i) psi')``: the ``(psi, psi')`` terms cancel and ``Delta C = g [[0, -1], [1, 0]]`` on ``(v, psi)`` with
    ``g = n I_y V sigma / r`` (skew: no work), every other rate entry zero. On the example ``sigma < 0``, so
    ``d Q_v / d psi' = +570.8 N s``.

    Linearized matrices: the creep forces are linear in the creepages at the centred state (zero creepage), so the
    roll moment's change of the normal forces enters only at second order; the difference is exactly the
    gyroscopic matrix. Tolerance ``1e-9`` of ``g``: round-off of the Jacobians (measured ~1e-11 relative). The
    closed form of ``sigma`` is exact to first order for circular profiles (the constraint's slope at ``y = 0``
    agrees with it to round-off), so a wrong magnitude, both signs flipped or an ignored flag all fail.
    """
    veh = jr.examples.two_axle()  # rigid track: the rate block is the 5 x 5 block [5:10, 5:10]
    J0 = np.asarray(jr.linearize(jr.FirstOrderModel(veh), V, lateral=False))
    model = jr.FirstOrderModel(veh, gyroscopic=True)
    J1 = np.asarray(jr.linearize(model, V, lateral=False))
    M = np.asarray(model.mass_matrix())
    dC = M @ (J1 - J0)[5:10, 5:10]
    dK = M @ (J1 - J0)[5:10, 0:5]  # no displacement term: the gyroscopic forces are rate terms only

    n = veh.axle_positions.shape[0]
    Iy, r, b, g0 = (float(np.asarray(veh.wheelset_spin_inertia)[0]), float(veh.rolling_radius),
                    float(veh.contact_half_distance), float(veh.gamma0))
    tg = np.tan(g0)
    sigma = -tg / (b - r * tg)
    g = n * Iy * V * sigma / r
    expected = np.zeros((5, 5))
    expected[0, 2], expected[2, 0] = -g, g
    assert abs(g) > 500.0  # N s: the example's coupling, so that the tolerance below means something
    np.testing.assert_allclose(dC, expected, rtol=0, atol=1e-9 * abs(g))
    np.testing.assert_allclose(dK, 0.0, atol=1e-9 * abs(g))
    assert np.all(np.abs((J1 - J0)[:5]) == 0.0)  # dq/dt = q' unchanged


# -- 2. brake torques with a free speed (second order) ----------------------------------------------------------
def test_braked_free_vehicle_decelerates_at_sum_M_over_r_over_effective_mass():
    """``SecondOrderModel(traction=0, torque=M)``: the free vehicle decelerates at ``n M / r / (m + n I_y / r^2)``.

    Closed form: with the rolling angle ``s/r - chi_i`` of each wheelset, the forward motion ``s`` is cyclic and
    the torque ``M`` (between wheelset and body) does the generalized work ``M / r`` on ``s`` per wheelset, while
    the creep forces do none on ``s`` at the centred contact (the slip velocity ``s' - r (s'/r - chi_i') =
    r chi_i'`` does not contain ``s'``). So ``d/dT dT/ds' = n M / r`` with ``dT/ds' = (m + n I_y/r^2) s' - ...``
    (``m`` body plus wheelsets). The remaining terms are the body's pitch rate (its centre of mass moves at
    ``s' - h chi'``) and the spin perturbation rates ``chi_i'`` (the creep slip, settled after ~1 ms at 2230 1/s).
    ``cg_height = 0`` removes the pitch coupling (second order in the pitch then; with ``h = 1.5 m`` the body's
    pitch oscillation makes a fitted slope over 0.3 s 2.4 % off).

    The speed from 0.02 s to 0.2 s (after the creep transient) is fitted by a line: slope to ``1e-4`` relative
    (measured 5e-6: the creep slip ``chi_i'`` grows slowly as the speed falls), residual of the line below
    ``1e-7`` m/s (measured 2e-9). Leaving out the spin inertia (3.4 %), the ``1/r``, a sign, or the free speed
    (``traction`` ignored: no deceleration) all fail.
    """
    veh = jr.examples.two_axle(cg_height=0.0)
    M = -2000.0  # N m per wheelset (brake)
    model = jr.SecondOrderModel(veh, traction=0.0, torque=M)
    sol = jr.simulate(model, V, 0.2, 0.0, n_save=21)
    assert sol.message() == "ok"
    ts, v = np.asarray(sol.ts), np.asarray(sol.speed)
    n = veh.axle_positions.shape[0]
    m = float(veh.body_mass) + float(np.sum(veh.wheelset_mass))
    Iy, r = float(np.sum(veh.wheelset_spin_inertia)), float(veh.rolling_radius)
    expected = n * M / r / (m + Iy / r**2)  # m/s^2 (Iy: the sum over the wheelsets)
    sel = ts >= 0.02
    slope, icpt = np.polyfit(ts[sel], v[sel], 1)
    assert abs(slope / expected - 1.0) < 1e-4, (slope, expected)
    assert np.max(np.abs(slope * ts[sel] + icpt - v[sel])) < 1e-7


# -- 3. spin creepage ------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def spin_diagnostics():
    """Diagnostics of the first-order model with and without ``spin_creep`` for Polach (with spin) and
    Vermeulen-Johnson (without), at the centred state and at a 4 mm shift with rates."""
    veh = jr.examples.two_axle()
    out = {}
    for name, law in (("polach", jr.contact.Polach(mu=0.3)), ("vj", jr.contact.VermeulenJohnson(mu=0.3))):
        for spin in (False, True):
            model = jr.FirstOrderModel(veh, creep=law, spin_creep=spin)
            x = model.centred_state()
            states = jnp.stack([x, x.at[0].set(0.004).at[2].set(0.001).at[5].set(0.02).at[7].set(-0.01)])
            out[name, spin] = jax.jit(jax.vmap(lambda y: model.diagnostics(0.0, y, ARGS)))(states)  # one program
            out[name, "model"] = model
    return veh, states, out


def test_spin_creep_passes_minus_plus_sin_gamma_over_r_to_the_law(spin_diagnostics):
    """With ``spin_creep=True`` each wheel's creep forces are the law's at the geometric spin
    ``phi_j = -+ sin(gamma_j)/r_j`` (46,14) (upper sign the right wheel, column 0), computed here by hand from the
    contact angles and rolling radii of the circular geometry at the wheelset's shift, with the model's own
    creepages and normal forces (``Diagnostics``).

    At the centred state the spin alone gives ``Ty = -+ 2191 N`` on the two wheels (Polach, example wagon).
    Tolerance ``1e-4`` relative to the largest force: the diagnostics' normal forces are the last pass of the
    normal-force fixed point, the creep forces were evaluated at the pass before (measured 3e-6 apart; at a
    shifted state with rates 3e-3, too coarse for a hand check, so only the centred state is compared); ``tan``
    for ``sin`` (8e-4), a factor on the spin, or flipped signs all fail. The spin must change the
    lateral force by more than 1 kN (so that the flag is not ignored).
    """
    veh, states, out = spin_diagnostics
    model = out["polach", "model"]
    d = out["polach", True]
    patch = wr.creep_patch(model.contact_vehicle, model.patch, None)
    law = model.creep_law
    geometry = model.contact_geometry
    for k in (0,):  # the centred state (at the shifted one the normal-force passes differ by ~0.3 %)
        lateral = states[k, 0] + veh.axle_positions * states[k, 2]
        geo = jax.vmap(geometry)(-lateral)  # (n, 8): z, theta, gamma_L, gamma_R, r_L, r_R, arm_L, arm_R
        gamma = np.stack([geo[:, 3], geo[:, 2]], axis=-1)  # right, left
        radius = np.stack([geo[:, 5], geo[:, 4]], axis=-1)
        spin = np.array([-1.0, 1.0]) * np.sin(gamma) / radius  # 1/m
        N = d.N[k]
        tx, ty = law.forces(d.creepage_x[k], d.creepage_y[k], jnp.asarray(spin), patch(N), N)
        # the diagnostics' creep forces are the law's (the vehicle's sign), compare both components
        for got, want in ((d.Tx[k], tx), (d.Ty[k], ty)):
            got, want = np.asarray(got), np.asarray(want)
            scale = np.max(np.abs(want))
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-4 * scale)
    dTy = np.asarray(d.Ty - out["polach", False].Ty)
    assert np.min(np.abs(dTy[0])) > 1e3  # N: the spin's lateral force at the centre
    np.testing.assert_array_less(dTy[0, :, 0], 0.0)  # right wheel: spin -sin(gamma)/r < 0 gives Ty < 0
    np.testing.assert_array_less(0.0, dTy[0, :, 1])


def test_spin_creep_is_ignored_by_a_law_without_spin(spin_diagnostics):
    """Vermeulen-Johnson has no spin term: ``spin_creep=True`` must leave every force unchanged, bit for bit."""
    _, _, out = spin_diagnostics
    for field in ("N", "Tx", "Ty", "Y", "Q"):
        np.testing.assert_array_equal(np.asarray(getattr(out["vj", True], field)),
                                      np.asarray(getattr(out["vj", False], field)), err_msg=field)


# -- 4./5. the nonlinear right-hand side against the NumPy reference ------------------------------------------
#: (v, phi, psi, w, chi) and rates: inside the clearance; beyond the 7 mm flange clearance with large creepage
#: (saturated: |Ty| up to mu N); beyond it on the other side; large yaw rate (creep saturated on the whole vehicle)
STATES = np.array([
    [0.002, 0.001, 0.001, 0.001, 0.0005, 0.01, 0.005, -0.004, 0.003, 0.002],
    [-0.009, 0.002, 0.0002, 0.001, 0.0005, 0.05, 0.01, -0.02, 0.003, 0.002],
    [0.0085, -0.001, -0.0003, 0.0, 0.0, -0.3, 0.0, 0.05, 0.0, 0.0],
    [0.001, 0.0, 0.0004, 0.0, 0.0, 0.8, 0.0, 0.1, 0.0, 0.0],
])


def _offset_vehicle():
    """The example with the body's centre of mass 0.1 m ahead of the vehicle's (the axles moved back so that
    ``m_o a_o + sum(m_i a_i) = 0``, (44,5a)) and a roll-yaw product of inertia 3000 kg m^2."""
    base = jr.examples.two_axle()
    ao = 0.1
    shift = float(base.body_mass) * ao / float(np.sum(base.wheelset_mass))
    return jr.examples.two_axle(body_cg_offset=ao, body_roll_yaw_product=3000.0,
                                axle_positions=np.asarray(base.axle_positions) - shift)


@pytest.fixture(scope="module")
def fields():
    out = {}
    for name, veh in (("example", jr.examples.two_axle()), ("offset", _offset_vehicle())):
        model = jr.FirstOrderModel(veh)  # Chartet(mu = friction), the reference's law
        args = model.solver_args(V)
        f_jax = np.asarray(jax.jit(jax.vmap(lambda y: model.vector_field(0.0, y, args)))(jnp.asarray(STATES)))
        diag = jax.jit(jax.vmap(lambda y: model.diagnostics(0.0, y, args)))(jnp.asarray(STATES))
        kal = jr.contact.kalker_coefficients(1.0, float(veh.poisson))
        npm = NumpyFirstOrder(veh, float(kal[0]), float(kal[1]))
        f_np = np.stack([npm.rhs(0.0, x, V) for x in STATES])
        out[name] = (veh, f_jax, f_np, diag)
    return out


def _assert_per_quantity(f_jax, f_np, rtol):
    """Each acceleration (columns 5..9) to ``rtol`` of its own largest value over the states, the rates
    (columns 0..4) exactly as given."""
    np.testing.assert_array_equal(f_jax[:, :5], f_np[:, :5])
    scale = np.max(np.abs(f_jax[:, 5:]), axis=0)
    assert np.all(scale > 0)
    err = np.abs(f_jax[:, 5:] - f_np[:, 5:]) / scale
    assert np.all(err <= rtol), err


def test_nonlinear_rhs_with_flange_and_saturation_matches_numpy(fields):
    """The first-order vector field at large shifts (beyond the 7 mm flange clearance: the flange spring acts) and
    large creepage (Chartet saturated, ``|Ty|/N`` up to ``mu = 0.3``; the normal forces redistributed by the
    creep forces) equals the NumPy reference per quantity (each acceleration to ``1e-9`` of its own largest value
    over the states, not of the largest acceleration overall). Both evaluate the same equations in float64
    (measured 1e-13); the check that these states really are flanging and saturated is part of the test."""
    veh, f_jax, f_np, diag = fields["example"]
    y = np.abs(np.asarray(diag.y))
    assert np.max(y[1]) > float(veh.half_clearance) and np.max(y[2]) > float(veh.half_clearance)
    assert np.max(np.abs(np.asarray(diag.Ty / diag.N))) > 0.95 * float(veh.friction)
    _assert_per_quantity(f_jax, f_np, 1e-9)


def test_body_cg_offset_and_roll_yaw_product_match_numpy(fields):
    """With ``body_cg_offset = 0.1 m`` (axles moved to keep the vehicle's centre of mass) and
    ``body_roll_yaw_product = 3000 kg m^2`` the vector field equals the NumPy reference, whose mass matrix has
    ``I_xz - m_o a_o h`` and ``I_z + m_o a_o^2`` and whose gravity potential has ``a_o chi`` and ``a_o phi psi``
    (the terms of (44,5), (42,2)); per quantity to ``1e-9`` as above (measured 1e-13; dropping ``a_o`` from the
    mass matrix or the roll-yaw product moves the accelerations by far more)."""
    _, f_off, f_np, _ = fields["offset"]
    _assert_per_quantity(f_off, f_np, 1e-9)
