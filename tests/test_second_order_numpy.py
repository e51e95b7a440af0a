"""SecondOrderModel against an independent hand-written NumPy right-hand side of (45,1) (experiments/).

The NumPy equations are derived by hand from the report's kinetic energy (44,7) (second order, with the terms
cubic in the small coordinates that the exact rotations of the JAX model also contain, ``cubic=True``); the JAX
model forms its equations from exact rotations by autodiff. Their difference is therefore of third order in the
amplitude: halving every coordinate and rate must divide it by about 8 (a disagreement in any first- or
second-order term, such as a gyroscopic coupling or an ``s'``-coupling, would divide it by 2 or 4).
"""

from __future__ import annotations

import os
import sys

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "experiments"))
from _numpy_second_order import NumpySecondOrder  # noqa: E402

V = 30.0
#: (s, v, phi, psi, w, chi, chi_1, chi_2) and rates; a lateral offset inside the flange clearance, all modes moving
BASE = np.array([0.0, 0.002, 0.001, 0.001, 0.001, 0.0005, 0.0, 0.0,
                 0.0, 0.01, 0.005, -0.004, 0.003, 0.002, 0.01, -0.01])
FLANGE = BASE.copy()
FLANGE[1] = 0.0075  # beyond the 7 mm clearance: the flange spring acts


@pytest.fixture(scope="module")
def fields():
    veh = jr.examples.two_axle()
    model = jr.SecondOrderModel(veh, creep=jr.contact.Chartet(mu=float(veh.friction)))
    args = model.solver_args(V)
    states = np.stack([BASE, 0.5 * BASE, FLANGE])
    f_jax = np.asarray(jax.jit(jax.vmap(lambda y: model.vector_field(0.0, y, args)))(jnp.asarray(states)))
    kal = jr.contact.kalker_coefficients(1.0, float(veh.poisson))
    npm = {c: NumpySecondOrder(veh, float(kal[0]), float(kal[1]), cubic=c) for c in (True, False)}
    f_np = {c: np.stack([m.rhs(0.0, x, V) for x in states]) for c, m in npm.items()}
    return f_jax, f_np


def test_accelerations_agree(fields):
    """Per quantity, not by the largest acceleration (the spins' ~40 rad/s^2 would hide the frame's): each of the
    frame's and wheelsets' accelerations ``(v, phi, psi, w, chi, chi_1, chi_2)'' `` to 5e-5 of itself, the forward
    acceleration ``s''`` (held speed: zero) to 1e-12 m/s^2 in both. The remainder is the fourth-order kinetic-energy
    terms that only the exact rotations carry: measured up to 9e-6 of the lateral accelerations, 4e-12 of the
    spins', at these amplitudes."""
    f_jax, f_np = fields
    for k in range(3):
        acc_j, acc_n = f_jax[k, 8:], f_np[True][k, 8:]
        assert abs(acc_j[0]) < 1e-12 and abs(acc_n[0]) < 1e-12, k
        rel = np.abs(acc_j[1:] - acc_n[1:]) / np.abs(acc_j[1:])
        assert np.all(rel <= 5e-5), (k, rel)
        np.testing.assert_allclose(f_jax[k, :8], f_np[True][k, :8], rtol=0, atol=1e-12)


def test_difference_is_third_order(fields):
    f_jax, f_np = fields
    d1 = np.max(np.abs(f_jax[0, 8:] - f_np[True][0, 8:]))
    d2 = np.max(np.abs(f_jax[1, 8:] - f_np[True][1, 8:]))
    assert d1 / d2 > 5.5  # ~8 for a third-order remainder (measured 5.9 with creep, 8.4 without)


def test_report_kinetic_energy_lacks_cubic_terms(fields):
    """The printed (44,7) keeps the cubic terms with s' only: against the exact kinetic energy its equations differ
    at second order in the amplitude (ratio ~4 on halving), by about 1e-3 of the frame's accelerations here."""
    f_jax, f_np = fields
    d1 = np.max(np.abs(f_jax[0, 8:] - f_np[False][0, 8:]))
    d2 = np.max(np.abs(f_jax[1, 8:] - f_np[False][1, 8:]))
    assert 3.0 < d1 / d2 < 4.5
    assert d1 > 1e-3 * np.max(np.abs(f_jax[0, 9:14]))  # of the frame's accelerations (v, phi, psi, w, chi)
