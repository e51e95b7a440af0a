"""One source of truth for the contact: a model given a wheelset geometry takes the rolling radius, contact arm and
contact angle at the centre from it, in the creepages, moments and inertias alike, whatever the vehicle says."""

import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr

LAMBDA = 0.005  # conicity of the cone


@pytest.fixture(scope="module")
def cone_geometry():
    wheel, rail = jr.profiles.conical_wheel(LAMBDA), jr.profiles.circular_rail(0.3)
    return jr.TabulatedGeometry.from_profiles(wheel, rail, y=jnp.linspace(-0.006, 0.006, 61), rail_inclination=0.0)


def test_contact_vehicle_carries_the_geometrys_central_values(cone_geometry):
    g0 = np.asarray(cone_geometry(jnp.zeros(())))
    model = jr.FirstOrderModel(jr.examples.two_axle(contact_half_distance=0.70, rolling_radius=0.50),
                               geometry=cone_geometry)
    cv = model.contact_vehicle
    assert float(cv.rolling_radius) == pytest.approx(0.5 * (g0[4] + g0[5]), rel=1e-14)
    assert float(cv.contact_half_distance) == pytest.approx(0.5 * (g0[6] + g0[7]), rel=1e-14)
    assert float(cv.gamma0) == pytest.approx(0.5 * (g0[2] + g0[3]), rel=1e-14)
    # without a geometry the vehicle is the source: nothing is replaced
    plain = jr.FirstOrderModel(jr.examples.two_axle())
    assert plain.contact_vehicle is plain.vehicle


@pytest.mark.parametrize("nominal_half_distance", [0.75, 0.70])
def test_free_wheelset_on_a_cone_runs_at_klingels_frequency(cone_geometry, nominal_half_distance):
    """Klingel: a free wheelset on cones of conicity ``lambda`` oscillates kinematically at ``omega = V sqrt(lambda /
    (r0 l0))``, with the ``r0, l0`` of the contact (here 0.460 m and 0.7485 m), not the vehicle's nominal fields.

    Tolerance 0.2 %: at 2 m/s the creep forces are stiff but finite, and the circular rail head adds a small
    gravitational stiffness; both move the frequency by about 0.1 %. A model that took ``l0`` from the vehicle's
    ``contact_half_distance`` = 0.70 m is 3.5 % off."""
    g0 = np.asarray(cone_geometry(jnp.zeros(())))
    r0, l0 = 0.5 * (g0[4] + g0[5]), 0.5 * (g0[6] + g0[7])
    veh = jr.examples.two_axle_elastic(primary_longitudinal_stiffness=0.0, primary_lateral_stiffness=0.0,
                                       contact_half_distance=nominal_half_distance)
    V = 2.0
    lam = np.linalg.eigvals(np.asarray(jr.linearize(jr.SuspendedModel(veh, geometry=cone_geometry), V)))
    omega = V * np.sqrt(LAMBDA / (r0 * l0))
    osc = lam[np.abs(lam.imag) > 1e-3]
    nearest = osc[np.argmin(np.abs(np.abs(osc.imag) - omega))]
    print(f"\nKlingel {omega:.6f} rad/s, model {abs(nearest.imag):.6f} rad/s "
          f"({abs(abs(nearest.imag) - omega) / omega:.2e})")
    assert abs(abs(nearest.imag) - omega) / omega < 2e-3
