"""The bogie coach against an independent NumPy model written from docs/suspensions.md (experiments/_numpy_bogie.py:
no autodiff, no jaxrail code): the state matrix at the centred state, the linear critical speed, and the nonlinear
right-hand side at a state in flange contact. One compiled program serves every check (the models differ in array
values only)."""

import os
import sys

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.analysis.linear_stability import state_matrix

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "experiments"))
from _numpy_bogie import NumpyBogie  # noqa: E402

V_TEST = 120.0  # m/s, the speed of the right-hand-side check


@eqx.filter_jit
def _jaxrail(model, x, V):
    """The vector field at the state ``x`` (at ``V_TEST``) and the state matrix at speed ``V`` (jr.linearize's)."""
    f = model.vector_field(jnp.zeros(()), x, model.solver_args(jnp.asarray(V_TEST)))
    return f, state_matrix(model, V)


def _numpy(veh):
    kal = jr.contact.kalker_coefficients(1.0, float(veh.poisson))
    return NumpyBogie(veh, float(kal[0]), float(kal[1]))


def _test_state(npm):
    rng = np.random.default_rng(1)
    x = np.concatenate([rng.normal(0, 1e-3, npm.nq), rng.normal(0, 1e-2, npm.nq), rng.normal(0, 1e3, npm.nb)])
    x[npm.iyw] = [0.004, 0.0075, -0.008, 0.002]  # the second wheelset 0.5 mm into flange contact
    return x


# the default coach, and one with the elements the example leaves out (anti-roll bar, primary dampers), at the same
# shapes (no recompilation)
VARIANTS = {"coach": {}, "damped": dict(anti_roll_stiffness=1.5e6, primary_longitudinal_damping=3e3,
                                         primary_lateral_damping=8e3, yaw_damper_rate=1.2e5)}


@pytest.fixture(scope="module", params=list(VARIANTS))
def pair(request):
    veh = jr.examples.bogie_coach(**VARIANTS[request.param])
    return request.param, jr.SuspendedModel(veh), _numpy(veh)


def test_state_matrix(pair):
    name, model, npm = pair
    assert model.state_names[npm.iyw[0]] == "y_w0" and model.n_state == npm.state_matrix(1.0).shape[0]
    for V in (40.0, 170.0):
        J = np.asarray(_jaxrail(model, jnp.zeros(model.n_state), jnp.asarray(V))[1])
        A = npm.state_matrix(V)
        err = np.max(np.abs(A - J) / np.max(np.abs(J), axis=1, keepdims=True))
        print(f"\n{name}, V = {V} m/s: state matrix, max difference relative to its row's largest entry {err:.1e}")
        # the NumPy wheelset linearization is a Richardson-extrapolated central difference (O(h^4), round-off
        # ~1e-11 of the row); the suspension part is exact (measured 9e-11, docs/suspensions.md states this bound)
        assert err < 1e-9


def test_critical_speed(pair):
    name, model, npm = pair
    vc_np = npm.critical_speed(np.linspace(10.0, 400.0, 64))

    def growth(V):
        J = np.asarray(_jaxrail(model, jnp.zeros(model.n_state), jnp.asarray(V))[1])
        return np.max(np.linalg.eigvals(J).real)

    # jaxrail's crossing of max Re lambda = 0 by the secant through two speeds 1e-5 apart around the NumPy one
    lo, hi = vc_np * (1 - 1e-5), vc_np * (1 + 1e-5)
    g_lo, g_hi = growth(lo), growth(hi)
    assert g_lo < 0 < g_hi
    vc_jx = lo - g_lo * (hi - lo) / (g_hi - g_lo)
    rel = abs(vc_jx - vc_np) / vc_np
    print(f"\n{name}: V_c NumPy {vc_np:.8f} m/s, jaxrail {vc_jx:.8f} m/s, relative difference {rel:.1e}")
    # brentq to 1e-10 m/s; the secant's error is (1e-5)^2 of the curvature of Re lambda(V); the state matrices agree
    # to 1e-10 of a row (measured 5e-10; docs/suspensions.md states this bound)
    assert rel < 5e-9


def test_right_hand_side(pair):
    name, model, npm = pair
    x = _test_state(npm)
    f_jx = np.asarray(_jaxrail(model, jnp.asarray(x), jnp.asarray(V_TEST))[0])
    f_np = npm.rhs(0.0, x, V_TEST)
    err = np.max(np.abs(f_np - f_jx)) / np.max(np.abs(f_jx))
    print(f"\n{name}: right-hand side at a state in flange contact, max difference {err:.1e} of its largest entry")
    assert np.all(np.isfinite(f_jx)) and abs(f_jx[npm.nq + npm.iyw[1]]) > 0
    # the same equations in a different order of operations: round-off only (measured 2e-16; docs/suspensions.md)
    assert err < 1e-13
