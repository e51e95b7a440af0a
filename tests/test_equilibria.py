"""Steady states followed in speed (``jr.equilibrium_branch``) against closed forms.

- The Bautin normal form of ``tests/_bautin.py``: the centred state's eigenvalues are ``a (V - V_h) ± i omega``, so
  the largest real part, its frequency and the Hopf point are exact (to rounding: 1e-12).
- A pitchfork model written here, ``x' = a (V - V_p) x - c x^3``, ``y' = -k y``: the centred state loses stability
  through a real eigenvalue at ``V_p`` (the symmetry breaking), and the off-centre steady states
  ``x = ±sqrt(a (V - V_p) / c)`` above it are stable with the eigenvalue ``-2 a (V - V_p)`` (to 1e-10: Newton's
  tolerance).
- The two-axle wagon: the first Hopf point of the centred state is the linear critical speed's grid interval.
"""

import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from _bautin import BautinModel


class PitchforkModel(BautinModel):
    """The Bautin model's contract with the vector field of a pitchfork in speed at ``hopf_speed``."""

    def vector_field(self, t, state, args):
        V = jr.models.base.as_solver_args(args).speed_at(t)
        x, y = state
        return jnp.stack([self.rate * (V - self.hopf_speed) * x - self.cubic * x**3, -self.omega * y])


def test_centred_state_of_the_bautin_model_is_its_closed_form():
    model = BautinModel()
    br = jr.equilibrium_branch(model, 50.0, 150.0, 21)  # 5 m/s apart: V_h = 100 lies on the grid
    v = np.asarray(br.speed)
    np.testing.assert_allclose(np.asarray(br.max_real), 0.1 * (v - 100.0), atol=1e-12)
    np.testing.assert_allclose(np.asarray(br.frequency), 12.0 / (2 * np.pi), rtol=1e-12)
    assert np.all(np.asarray(br.stable) == (v < 100.0)) and np.all(np.asarray(br.shift) == 0.0)
    assert list(v[np.asarray(br.hopf)]) == [105.0] and not np.any(np.asarray(br.real_crossing))
    assert int(br.result) == jr.RESULT.ok and "1 Hopf and 0 real crossing(s)" in repr(br)


def test_pitchfork_and_the_off_centre_branch_are_the_closed_forms():
    model = PitchforkModel()
    a, c, vp = 0.1, 4.0e5, 100.0
    centred = jr.equilibrium_branch(model, 50.0, 150.0, 20)
    v = np.asarray(centred.speed)
    assert list(v[np.asarray(centred.real_crossing)]) == [v[v > vp][0]] and not np.any(np.asarray(centred.hopf))
    assert np.all(np.asarray(centred.stable) == (v < vp))
    # followed down from an off-centre state at 150 m/s: on x = sqrt(a (V - V_p) / c), stable
    off = jr.equilibrium_branch(model, 150.0, 101.0, 15, state=jnp.asarray([0.02, 0.01]))
    v = np.asarray(off.speed)
    np.testing.assert_allclose(np.asarray(off.shift)[:, 0], np.sqrt(a * (v - vp) / c), rtol=1e-10)
    np.testing.assert_allclose(np.asarray(off.max_real), np.maximum(-2 * a * (v - vp), -12.0), rtol=1e-10)
    assert np.all(np.asarray(off.stable)) and int(off.result) == jr.RESULT.ok


def test_the_wagons_centred_state_turns_unstable_at_its_linear_critical_speed():
    model = jr.FirstOrderModel(jr.examples.two_axle())
    br = jr.equilibrium_branch(model, 20.0, 150.0, 27)
    vc = float(jr.linear_critical_speed(model, 20.0, 150.0))
    first = float(np.asarray(br.speed)[np.asarray(br.hopf)][0])
    assert first - 5.0 < vc <= first
    assert np.all(np.asarray(br.stable)[np.asarray(br.speed) < vc])


@pytest.mark.parametrize("kwargs, words", [
    (dict(v_start=-1.0), "must be > 0"),
    (dict(n=1), "n must be >= 2"),
    (dict(state=jnp.zeros(3)), "must have the model's 2 states"),
])
def test_bad_arguments_are_refused_saying_what_to_give(kwargs, words):
    args = dict(v_start=50.0, v_stop=150.0) | kwargs
    with pytest.raises(ValueError, match=words):
        jr.equilibrium_branch(BautinModel(), args.pop("v_start"), args.pop("v_stop"), **args)
