"""Contact geometry: closed forms (two circles, cone on a knife edge), (54,11–13), symmetry, tables, conicity."""

from pathlib import Path

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.optimize import fsolve

import jaxrail.geometry as geo

pytestmark = pytest.mark.filterwarnings("ignore:.*(xtol|iteration is not making good progress).*:RuntimeWarning")
import jaxrail.profiles as prof

DATA = Path(prof.__file__).resolve().parent.parent / "data" / "profiles"
GAUGE, FBS, R0, CANT = 1.435, 1.360, 0.46, 1 / 40


# --- closed forms -------------------------------------------------------------------------------------------
# Track frame: Y left, Z up; wheelset pose (y, z, θ), θ lifting the left wheel. A wheel point at wheelset
# coordinates (yw, zw) is at (y + yw cosθ − zw sinθ, z + yw sinθ + zw cosθ). Per side σ = ±1 (left/right) the
# field-ward coordinate is u = σ Y. The rail of head radius R is canted by α about its crown, which sits at
# u = gauge/2 + gauge_offset; its circle centre is then at u = u_crown + R sin α, Z = Z_top − R (the top of the
# canted circle is straight above its centre; a common height offset does not change the geometry).

def _to_wheelset(Y, Z, y, z, th):
    dY, dZ = Y - y, Z - z
    return dY * np.cos(th) + dZ * np.sin(th), -dY * np.sin(th) + dZ * np.cos(th)


def _from_wheelset(yw, zw, y, z, th):
    return y + yw * np.cos(th) - zw * np.sin(th), z + yw * np.sin(th) + zw * np.cos(th)


def two_circles(y, Rw=0.5, Rr=0.3, lam=1 / 40):
    """Hollow wheel arc (radius Rw) on a rail arc (Rr): the wheel-arc centre stays at Rw − Rr from the rail's.

    Wheel arc centre in the wheelset frame: field-ward q = wheel_u0 + c, height Zc = −r0 − sqrt(Rw² − c²), with
    c = λ Rw / sqrt(1 + λ²) (height'(0) = −λ). The wheelset is a four-bar linkage: two wheel centres rigidly
    joined, each on a circle of radius Rw − Rr about a fixed rail centre. Returns Δr, γ_left, γ_right, roll, z.
    """
    c = lam * Rw / np.sqrt(1 + lam**2)
    q = FBS / 2 + 0.070 + c
    Zc = -R0 - np.sqrt(Rw**2 - c**2)
    ur = GAUGE / 2 + 0.0325 + Rr * np.sin(np.arctan(CANT))  # cant 1:40 is a slope: angle atan(1/40)
    Zr = -Rr
    d = Rw - Rr

    def centres(th, z):
        return [_from_wheelset(sg * q, Zc, y, z, th) for sg in (1.0, -1.0)]

    def res(v):
        th, z = v
        out = []
        for sg, (Y, Z) in zip((1.0, -1.0), centres(th, z)):
            out.append(np.hypot(Y - sg * ur, Z - Zr) - d)
        return out

    th, z = fsolve(res, [0.0, 0.0], xtol=1e-13)
    out = {}
    for sg, (Y, Z), side in zip((1.0, -1.0), centres(th, z), ("left", "right")):
        uY, uZ = (sg * ur - Y) / d, (Zr - Z) / d  # unit normal, wheel centre → rail centre → contact point
        PY, PZ = Y + Rw * uY, Z + Rw * uZ
        out["gamma_" + side] = np.arctan2(-sg * uY, uZ)
        out["r_" + side] = -_to_wheelset(PY, PZ, y, z, th)[1]
    out["delta_r"] = out["r_left"] - out["r_right"]
    out["roll"], out["z"] = th, z
    return out


def cone_on_knife(y, lam=0.05, Rk=1e-3):
    """Cone of conicity λ on rails of tiny head radius Rk: the rail centre stays at distance Rk below the cone line."""
    ur = GAUGE / 2 + 0.0325 + Rk * np.sin(np.arctan(CANT))
    Zr = -Rk
    u0 = FBS / 2 + 0.070
    n = np.array([-lam, 1.0]) / np.hypot(lam, 1.0)  # upward normal of the cone line (wu, zw) = (u0 + s, −r0 + λ s)

    def local(th, z, sg):
        yw, zw = _to_wheelset(sg * ur, Zr, y, z, th)
        return np.array([sg * yw - u0, zw + R0])  # rail centre relative to the cone's tape point, field-ward

    def res(v):
        return [n @ local(v[0], v[1], sg) + Rk for sg in (1.0, -1.0)]

    th, z = fsolve(res, [0.0, 0.0], xtol=1e-13)
    r = {}
    for sg, side in ((1.0, "left"), (-1.0, "right")):
        p = local(th, z, sg) + Rk * n  # contact point on the cone line
        r[side] = R0 - lam * p[0]
    return {"delta_r": r["left"] - r["right"], "roll": th}


@pytest.fixture(scope="module")
def circles_table():
    w, r = prof.circular_wheel(tread_radius=0.5), prof.circular_rail(head_radius=0.3)
    return geo.contact_table(w, r, y=jnp.linspace(-0.008, 0.008, 33), gauge=GAUGE, rail_inclination=CANT,
                             rolling_radius=R0)


@pytest.fixture(scope="module")
def s1002_uic60():
    w, r = prof.s1002(), prof.read(DATA / "MBench_UIC60_v3.prr")
    return geo.contact_table(w, r, y=jnp.linspace(-0.010, 0.010, 201), gauge=GAUGE, rail_inclination=CANT,
                             rolling_radius=R0, flange_back_spacing=FBS)


def test_two_circles_closed_form(circles_table):
    t = circles_table
    for k in range(0, 33, 4):
        y = float(t.y[k])
        ref = two_circles(y)
        # 1e-10: solver residual ~1e-16 m; fsolve's xtol 1e-14; the remainder is rounding in the transforms
        assert abs(float(t.delta_r[k]) - ref["delta_r"]) < 1e-10
        assert abs(float(t.gamma_left[k]) - ref["gamma_left"]) < 1e-9
        assert abs(float(t.gamma_right[k]) - ref["gamma_right"]) < 1e-9
        assert abs(float(t.roll[k]) - ref["roll"]) < 1e-10
    assert float(jnp.max(t.residual)) < 1e-12  # both wheels touch: gap at the contact points (m)


def test_cone_on_knife_edge():
    lam = 0.05
    w, r = prof.conical_wheel(lam), prof.knife_edge_rail(1e-3)
    y = jnp.linspace(-0.006, 0.006, 13)
    t = geo.contact_table(w, r, y=y, gauge=GAUGE, rail_inclination=CANT, rolling_radius=R0)
    for k in range(13):
        ref = cone_on_knife(float(y[k]), lam)
        assert abs(float(t.delta_r[k]) - ref["delta_r"]) < 1e-10  # closed form, rounding/fsolve level
        assert abs(float(t.roll[k]) - ref["roll"]) < 1e-10
    # Δr = 2λy up to the roll of the wheelset, which moves the contact point on the wheel by r·φ as well:
    # Δr = 2λy / (1 − λ r/b) to first order ((54,11) with ρ0* = ∞), i.e. 3.2 % more than 2λy here; the
    # remaining nonlinearity is O(λ² y/b) relative (< 1e-4)
    b = float(t.half_distance)
    lin = 2 * lam * y / (1 - lam * R0 / b)
    assert np.allclose(np.asarray(t.delta_r), np.asarray(lin), rtol=1e-4, atol=1e-12)
    assert np.allclose(np.asarray(t.delta_r), np.asarray(2 * lam * y), rtol=0.035)


def test_linearization_against_54_11_13():
    w, r = prof.circular_wheel(tread_radius=0.5), prof.circular_rail(head_radius=0.3)
    lin = geo.contact_linearization(w, r, gauge=GAUGE, rail_inclination=CANT, rolling_radius=R0)
    g0, rho, rho_w = float(lin.gamma0), float(lin.rho0), float(lin.rho0_wheel)
    b, rr = float(lin.contact_half_distance), float(lin.rolling_radius)
    assert g0 == pytest.approx(np.arctan(CANT), abs=1e-12)  # 1:40 tread on a 1:40 canted crown
    assert rho == pytest.approx(0.3, rel=1e-10) and rho_w == pytest.approx(0.5, rel=1e-10)
    assert b == pytest.approx(0.75, rel=1e-12) and rr == pytest.approx(R0, rel=1e-12)
    t = np.tan(g0)
    # (54,11): roll φ = tgγ0 · v / (r tgγ0 − b), here dφ/dy = tgγ0/(b − r tgγ0): exact to first order;
    # 1e-6 relative = central-difference noise of the linearization
    assert float(lin.roll_coefficient) == pytest.approx(t / (b - rr * t), rel=1e-6)
    # (54,11) conicity and (54,13) contact-angle change rest on (331,17) γ_ij = γ*_ij, i.e. they drop the roll in
    # the tangent condition (331,13a); here that is a 1–2 % effect (φ'/γ' ≈ 0.7 %, plus the roll's lateral shift
    # of the wheel arc centre at (r + ρ0*) instead of r)
    lam_54 = t * rho_w / (rho_w - rho) / (1 - rr / b * t)
    dgam_54 = 1 / ((rho_w - rho) * (np.cos(g0) - rr / b * np.sin(g0)))
    assert float(lin.conicity) == pytest.approx(lam_54, rel=0.02)
    assert float(lin.angle_coefficient) == pytest.approx(dgam_54, rel=0.02)
    # exact first-order geometry of the two arcs: the wheel-arc centre, hc below and q beside the axle centre,
    # moves by δy + hc δφ laterally and q δφ vertically; the line of centres (length ρ0* − ρ0) turns by
    # γ' = [(1 + hc φ') cos γ0 + q φ' sin γ0]/(ρ0* − ρ0); r = hc − ρ0* cos(γ − φ) gives
    # λ = ρ0* sin γ0 (γ' − φ')
    phi = float(lin.roll_coefficient)
    c = CANT * rho_w / np.sqrt(1 + CANT**2)  # lateral offset of the wheel-arc centre from the tape circle
    hc, q = R0 + np.sqrt(rho_w**2 - c**2), FBS / 2 + 0.070 + c  # wheel-arc centre below / beside the axle centre
    gp = ((1 + hc * phi) * np.cos(g0) + q * phi * np.sin(g0)) / (rho_w - rho)
    assert float(lin.angle_coefficient) == pytest.approx(gp, rel=1e-6)  # central differences
    assert float(lin.conicity) == pytest.approx(rho_w * np.sin(g0) * (gp - phi), rel=1e-6)
    # Γ = λ b / r with γ0 ≪ 1 (54,24): the group the linear model uses
    assert float(lin.conicity) * b / rr > 0


def test_symmetry(circles_table, s1002_uic60):
    for t in (circles_table, s1002_uic60):
        # mirror-symmetric problem: Δr(−y) = −Δr(y) to rounding (the grids are symmetric too)
        assert np.allclose(np.asarray(t.delta_r), -np.asarray(t.delta_r[::-1]), atol=1e-13)
        assert np.allclose(np.asarray(t.gamma_left), np.asarray(t.gamma_right[::-1]), atol=1e-11)
        assert np.allclose(np.asarray(t.roll), -np.asarray(t.roll[::-1]), atol=1e-13)


def test_s1002_uic60_table_reaches_flange_and_two_point(s1002_uic60):
    t = s1002_uic60
    assert float(jnp.max(t.residual)) < 1e-12  # every point solved (m)
    g = np.asarray(t.gamma_left)
    assert g[-1] > 0.8 and g[0] < 0.05  # flange contact (≈ 46–70° flange flank) at y = +10 mm, tread at −10 mm
    # the contact point jumps (tread → flange root → flange): two-point contact somewhere in between
    assert bool(jnp.any(t.two_point_left))
    # monotone rolling-radius difference (no gaps in the table)
    assert np.all(np.diff(np.asarray(t.delta_r)) > 0)


def test_equivalent_conicity_of_a_cone_is_its_conicity(circles_table):
    lam = 0.0731
    cone = eqx.tree_at(lambda t: t.delta_r, circles_table, 2 * lam * circles_table.y)
    amps = jnp.array([0.0005, 0.001, 0.003, 0.005, 0.008])
    # exact for a linear Δr at every amplitude (the Hermite interpolation of a linear function is exact):
    # rounding-level tolerance
    assert np.allclose(np.asarray(geo.equivalent_conicity(cone, amps)), lam, rtol=1e-12)


def test_equivalent_conicity_s1002_uic60(s1002_uic60):
    lam = np.asarray(geo.equivalent_conicity(s1002_uic60, jnp.array([0.001, 0.002, 0.003, 0.004, 0.005])))
    # commonly quoted 0.15–0.2 at 3 mm for new S1002/UIC60 1:40 at 1435/1360 (see the experiment); a wide
    # band, as the value is sensitive to the exact profiles and gauge
    assert 0.1 < lam[2] < 0.3
    assert np.all(np.isfinite(lam))


def test_table_interpolation(circles_table):
    t = circles_table
    # nodes reproduced exactly; midpoints within the cubic-Hermite error h⁴|f''''| ≪ 1e-9 m for this smooth table
    assert np.allclose(np.asarray(t.at(t.y).delta_r), np.asarray(t.delta_r), atol=1e-15)
    mid = 0.5 * (t.y[1:] + t.y[:-1])
    ref = np.array([two_circles(float(v))["delta_r"] for v in mid[::4]])
    assert np.allclose(np.asarray(t.at(mid[::4]).delta_r), ref, atol=1e-9)


def test_traced_table_equals_the_concrete_one(circles_table):
    # inside jax.jit the chunks of shifts run as one loop (34 shifts with the centred one: two chunks, padded),
    # outside as separate calls: the same arithmetic, so equal to rounding (1e-15 m, 1e-13 rad)
    w, r = prof.circular_wheel(tread_radius=0.5), prof.circular_rail(head_radius=0.3)
    traced = jax.jit(lambda y: geo.contact_table(w, r, y=y, gauge=GAUGE, rail_inclination=CANT,
                                                 rolling_radius=R0))(circles_table.y)
    for name in ("delta_r", "r_left", "r_right", "height", "contact_u_left"):
        assert np.allclose(np.asarray(getattr(traced, name)), np.asarray(getattr(circles_table, name)),
                           rtol=0, atol=1e-15), name
    for name in ("gamma_left", "gamma_right", "roll"):
        assert np.allclose(np.asarray(getattr(traced, name)), np.asarray(getattr(circles_table, name)),
                           rtol=0, atol=1e-13), name
    assert traced.y.shape == circles_table.y.shape


def test_gradient_with_respect_to_profile_parameter():
    r = prof.circular_rail(0.3)

    def dr(R):
        return geo.contact_geometry(prof.circular_wheel(R), r, jnp.array([0.002])).delta_r[0]

    g = jax.grad(dr)(0.5)
    fd = (dr(0.5 + 1e-6) - dr(0.5 - 1e-6)) / 2e-6
    assert float(g) == pytest.approx(float(fd), rel=1e-6)  # central-difference truncation/rounding level


def test_yaw_lead_signs(circles_table):
    lead_l, lead_r = geo.yaw_contact_lead(circles_table.at(0.0), 0.01)
    # front turned left: the left contact leads, the right one lags, by r ψ tgγ0 (331,13b)
    assert float(lead_l) == pytest.approx(R0 * 0.01 * CANT, rel=1e-3) and float(lead_r) == pytest.approx(-float(lead_l))
