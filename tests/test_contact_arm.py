"""The contact arm: one definition for every wheelset geometry.

``arm_left``, ``arm_right`` (entries 6 and 7 of the geometry array) are the lateral distances of the contact points
from the wheelset centre measured horizontally across the track (track frame), positive. The same circular profiles
are described twice: as real profiles solved into a contact table (:class:`jaxrail.TabulatedGeometry`) and in closed
form from the vehicle that :func:`jaxrail.vehicle_with_profiles` derives from them (:class:`jaxrail.CircularGeometry`).
"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr

RHO_WHEEL, RHO_RAIL, CANT = 0.45, 0.30, 1 / 40  # m, m, 1:40 tread slope and 1:40 rail cant
Y = jnp.linspace(-0.005, 0.005, 41)  # m: every 0.25 mm, most of them between the table's nodes
Y_TABLE = jnp.linspace(-0.006, 0.006, 61)  # m: nodes every 0.2 mm, 1 mm beyond Y on both sides


@pytest.fixture(scope="module")
def circles():
    """``(table, vehicle)``: the contact table of the circular pair and the vehicle linearized from it."""
    wheel = jr.profiles.circular_wheel(tread_radius=RHO_WHEEL, conicity=CANT)
    rail = jr.profiles.circular_rail(head_radius=RHO_RAIL)
    base = jr.examples.two_axle()  # nominal rolling radius 0.46 m; gauge 1.435 m and flange-back 1.360 m by default
    veh = jr.vehicle_with_profiles(base, wheel, rail, rail_inclination=CANT)
    table = jr.contact_table(wheel, rail, y=Y_TABLE, rail_inclination=CANT, rolling_radius=base.rolling_radius)
    return table, veh


def test_tabulated_and_circular_geometry_agree(circles):
    """All eight entries of the two geometries agree to 1e-9 (absolute, SI) over ``|y| <= 5`` mm.

    At the table's nodes the solved contact and the closed form differ by round-off (measured 2e-15). Between the
    nodes the table is a cubic Hermite interpolant with centred-difference slopes (:meth:`jaxrail.ContactTable.at`),
    whose error is O(h^3) in the node spacing ``h``: measured for this pair 3.6e-10 at h = 0.4 mm and 4.5e-11 at
    h = 0.2 mm (the nodes here), largest in the contact angles, 3.5e-12 or less in the other entries.
    :class:`jaxrail.TabulatedGeometry` resamples that interpolant on 401 points with its exact slopes, which adds
    O(h^4) at h = 0.03 mm (measured 1.1e-12). So 1e-9 holds with a factor 20 to spare.
    """
    table, veh = circles
    tab = jr.TabulatedGeometry.from_table(table)
    circ = jr.CircularGeometry.from_vehicle(veh)
    diff = np.abs(np.asarray(jax.jit(jax.vmap(tab))(Y) - jax.jit(jax.vmap(circ))(Y)))  # (41, 8); one program each
    assert np.all(diff.max(axis=0) < 1e-9), diff.max(axis=0)
    t = table  # at the nodes, the solved table itself: round-off
    raw = jnp.stack([t.height, t.roll, t.gamma_left, t.gamma_right, t.r_left, t.r_right, t.contact_u_left - t.y,
                     t.contact_u_right + t.y], axis=-1)
    diff_nodes = np.abs(np.asarray(raw - jax.jit(jax.vmap(circ))(t.y)))
    assert diff_nodes.max() < 1e-13, diff_nodes.max(axis=0)
    # the implicit-derivative paths of the circular geometry return the same array
    np.testing.assert_array_equal(np.asarray(jax.vmap(circ.value_and_slope)(Y)[0]), np.asarray(jax.vmap(circ)(Y)))
    np.testing.assert_array_equal(np.asarray(jax.vmap(circ.constraint_jet)(Y)[0]), np.asarray(jax.vmap(circ)(Y)))


def test_the_arm_is_the_horizontal_distance_of_the_contact_point(circles):
    """The arm equals the horizontal distance of the contact point from the wheelset centre, found two other ways.

    - From the table: the contact point's distance from the track centre line ``contact_u`` less (left) or plus
      (right) the shift ``y``, at the nodes (no interpolation), against the circular geometry: round-off (1e-13).
    - In closed form for the circular rail head: the contact point lies on the head circle (radius ``rho0``, its
      centre fixed to the track at ``b + rho0 sin(gamma0)`` from the centre line) where the normal makes the contact
      angle ``gamma`` with the vertical, so its horizontal distance from the wheelset centre is
      ``b + rho0 (sin(gamma0) - sin(gamma)) -+ y`` (left, right), exact at every shift with the geometry's own
      ``gamma``: round-off (1e-13).

    The projection on the rolled axle differs from these by about ``r sin(phi)``, 7.8e-5 m at 5 mm (checked here
    to be above 5e-5 m, so that both checks tell the two definitions apart).
    """
    table, veh = circles
    circ = jr.CircularGeometry.from_vehicle(veh)
    inside = np.abs(np.asarray(table.y)) <= 0.005 + 1e-12
    yn = table.y[inside]
    g = np.asarray(jax.vmap(circ)(yn))
    from_table = np.stack([np.asarray(table.contact_u_left - table.y)[inside],
                           np.asarray(table.contact_u_right + table.y)[inside]], axis=-1)
    np.testing.assert_allclose(g[:, 6:8], from_table, rtol=0, atol=1e-13)

    b, rho, g0 = float(circ.b), float(circ.rho0), float(circ.gamma0)
    g = np.asarray(jax.vmap(circ)(Y))
    y = np.asarray(Y)
    closed = np.stack([b + rho * (np.sin(g0) - np.sin(g[:, 2])) - y,
                       b + rho * (np.sin(g0) - np.sin(g[:, 3])) + y], axis=-1)
    np.testing.assert_allclose(g[:, 6:8], closed, rtol=0, atol=1e-13)
    rolled_minus_horizontal = np.max(np.abs(float(circ.r) * np.sin(g[:, 1])))
    assert rolled_minus_horizontal > 5e-5
