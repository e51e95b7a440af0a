"""Equivalent conicity to EN 15302 against an independent implementation of the standard's definitions.

The reference here shares no code with jaxrail: it integrates the wheelset's kinematic equation
``d²y/dx² = −Δr(y) / (e r0)`` (``e r0 = 1``; it cancels) from rest at a turning point ``y1`` with scipy's DOP853
until the lateral speed is zero again (the other turning point ``y2``, half a wavelength ``x12`` later), so the
equilibrium, the turning points of equal potential and ŷ = (y2 − y1)/2 come out of the motion itself; Klingel's
formula then gives ``λe = (e r0 / 2) (π / x12)²``. Δr between table points is linear (``numpy.interp``). The
harmonic-linearisation and regression references are plain numerical quadrature / ``numpy.polyfit``.
"""

import json
import math
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import jaxrail as jr
from jaxrail import geometry as geo
from jaxrail.geometry.table import _place

DATA = Path(jr.profiles.__file__).resolve().parent.parent / "data" / "profiles"
Y = np.round(np.arange(-100, 101) * 0.1, 10) * 1e-3  # ±10 mm in 0.1 mm steps [m]


# --- the independent reference ---------------------------------------------------------------------------------


def kinematic_half_wave(y, dr, y_start):
    """(ŷ, λe, y1, y2) of the kinematic motion released from rest at ``y_start`` (left of the equilibrium)."""
    def rhs(x, u):
        return [u[1], -np.interp(u[0], y, dr)]

    def back_at_rest(x, u):
        return u[1]

    back_at_rest.terminal, back_at_rest.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 1e4), [y_start, 0.0], method="DOP853", rtol=1e-12, atol=1e-16, events=back_at_rest)
    x12, y2 = sol.t_events[0][0], sol.y_events[0][0][0]
    return 0.5 * (y2 - y_start), 0.5 * (np.pi / x12) ** 2, y_start, y2


def zero_crossing(y, dr):
    """Equilibrium Δr = 0 (− to + sign change nearest y = 0) of the linear interpolant."""
    k = [i for i in range(len(y) - 1) if dr[i] <= 0 < dr[i + 1]]
    i = min(k, key=lambda i: abs(y[i]))
    return y[i] - dr[i] * (y[i + 1] - y[i]) / (dr[i + 1] - dr[i])


def harmonic_reference(y, dr, A, n=400001):
    """Describing function about the centre c where the cycle mean of Δr vanishes (midpoint rule in φ)."""
    phi = (np.arange(n) + 0.5) * 2 * np.pi / n
    mean = lambda c: np.mean(np.interp(c + A * np.sin(phi), y, dr))  # noqa: E731
    c = brentq(mean, y[0] + A, y[-1] - A, xtol=1e-15)
    return np.mean(np.interp(c + A * np.sin(phi), y, dr) * np.sin(phi)) / A


def regression_reference(y, dr, A, n=400001):
    """Least-squares line through Δr on [y0 − A, y0 + A] (dense uniform sampling of the interpolant)."""
    y0 = zero_crossing(y, dr)
    w = np.linspace(y0 - A, y0 + A, n)
    return 0.5 * np.polyfit(w, np.interp(w, y, dr), 1)[0]


# --- synthetic tables built to be hard ------------------------------------------------------------------------


def table_jump():
    """A 0.1 cone with a jump of 5 mm in Δr within the one 0.1 mm step 3.0 → 3.1 mm (odd)."""
    return 0.2 * Y + np.sign(Y) * np.where(np.abs(Y) > 3.05e-3, 5e-3, 0.0)


def table_flange_plateau():
    """A 0.15 cone, a steep flange from 5 mm and Δr held at ±12 mm beyond (the flange plateau)."""
    return np.clip(0.3 * Y + 40 * np.sign(Y) * np.maximum(np.abs(Y) - 5e-3, 0.0), -12e-3, 12e-3)


def table_asymmetric():
    """Non-linear, Δr(0) = 1 mm (equilibrium near −2 mm) and unequal jumps on the two sides."""
    return 0.3 * Y + 2e3 * Y**3 + 1e-3 + np.where(Y > 4e-3, 3e-3, 0.0) - np.where(Y < -2e-3, 2e-3, 0.0)


def table_stairs():
    """Stair-stepped: 0.4 mm steps every 0.6 mm, with a flat Δr = 0 step around the centre."""
    return 0.4e-3 * np.round(Y / 0.6e-3)


HARD = {"jump": table_jump, "flange plateau": table_flange_plateau, "asymmetric": table_asymmetric,
        "stairs": table_stairs}


@pytest.mark.parametrize("name", list(HARD))
def test_integral_method_matches_the_kinematic_motion(name):
    dr = HARD[name]()
    y0 = zero_crossing(Y, dr)
    starts = [y0 - d for d in np.array([0.6, 1.4, 2.3, 3.05, 4.1, 5.3]) * 1e-3]
    ref = [kinematic_half_wave(Y, dr, s) for s in starts if s > Y[0] and np.interp(s, Y, dr) < 0]
    A = np.array([r[0] for r in ref])
    lam = np.asarray(jr.equivalent_conicity((Y, dr), A))
    assert np.allclose(lam, [r[1] for r in ref], rtol=0, atol=1e-4)  # the acceptance; in fact ~1e-9
    # the turning points are those of the motion (equal potential, ŷ half the peak-to-peak)
    osc = geo.conicity._oscillation(jnp.asarray(Y), jnp.asarray(dr), jnp.asarray(A))
    assert np.allclose(np.asarray(osc["y_min"]), [r[2] for r in ref], atol=1e-9)
    assert np.allclose(np.asarray(osc["y_max"]), [r[3] for r in ref], atol=1e-9)


@pytest.mark.parametrize("name", list(HARD))
def test_harmonic_and_regression_methods_match_their_definitions(name):
    dr = HARD[name]()
    A = np.array([1.0, 2.5, 4.0]) * 1e-3
    harm = np.asarray(jr.equivalent_conicity((Y, dr), A, method="harmonic"))
    reg = np.asarray(jr.equivalent_conicity((Y, dr), A, method="regression"))
    assert np.allclose(harm, [harmonic_reference(Y, dr, a) for a in A], atol=1e-4)
    assert np.allclose(reg, [regression_reference(Y, dr, a) for a in A], atol=1e-4)


def test_the_jump_is_not_smoothed_into_overshoot():
    # ŷ below the jump: exactly the cone; the old cubic interpolation bled the jump into smaller amplitudes
    lam = np.asarray(jr.equivalent_conicity((Y, table_jump()), np.array([1.0, 2.0, 2.9]) * 1e-3))
    assert np.allclose(lam, 0.1, rtol=1e-12)
    # monotone cubic interpolation stays between neighbouring values too
    y, d = geo.conicity._refine_monotone(jnp.asarray(Y), jnp.asarray(table_jump()), 8)
    d, k = np.asarray(d), np.searchsorted(Y, np.asarray(y), side="right") - 1
    k = np.clip(k, 0, len(Y) - 2)
    lo = np.minimum(table_jump()[k], table_jump()[k + 1]) - 1e-15
    hi = np.maximum(table_jump()[k], table_jump()[k + 1]) + 1e-15
    assert np.all((d >= lo) & (d <= hi))


@pytest.mark.parametrize("method", geo.conicity.METHODS)
@pytest.mark.parametrize("interpolation", ["linear", "monotone"])
def test_a_cone_gives_its_conicity_centred_or_not(method, interpolation):
    A = np.array([0.5, 1.0, 3.0, 6.0]) * 1e-3
    for shift in (0.0, 0.0021):  # Δr(0) ≠ 0: the equilibrium moves to −2.1 mm, the conicity does not change
        dr = 2 * 0.137 * (Y + shift)
        lam = np.asarray(jr.equivalent_conicity((Y, dr), A, method=method, interpolation=interpolation))
        assert np.allclose(lam, 0.137, rtol=1e-11)


def test_asymmetric_pair_oscillates_about_its_equilibrium():
    dr = table_asymmetric()
    osc = geo.conicity._oscillation(jnp.asarray(Y), jnp.asarray(dr), jnp.asarray([0.003]))
    y1, y2, y0 = float(osc["y_min"][0]), float(osc["y_max"][0]), float(osc["equilibrium"][0])
    assert y0 == pytest.approx(zero_crossing(Y, dr), abs=1e-15) and y0 < -1e-3
    assert y2 - y1 == pytest.approx(0.006, abs=1e-12) and y1 < y0 < y2
    P = lambda x: np.trapezoid(np.interp(np.linspace(y0, x, 200001), Y, dr), np.linspace(y0, x, 200001))  # noqa: E731
    assert P(y1) == pytest.approx(P(y2), rel=1e-6)  # turning points of equal potential
    assert abs(y1 + y2 - 2 * y0) > 1e-4  # and not symmetric about y0: the old ±ŷ about 0 was wrong twice


def test_amplitudes_default_beyond_table_and_errors():
    lam = np.asarray(jr.equivalent_conicity((Y, 0.2 * Y)))
    assert lam.shape == geo.STANDARD_AMPLITUDES.shape == (66,)
    assert geo.STANDARD_AMPLITUDES[0] == pytest.approx(1e-3) and geo.STANDARD_AMPLITUDES[-1] == pytest.approx(7.5e-3)
    assert np.allclose(lam, 0.1)
    assert np.isnan(float(jr.equivalent_conicity((Y, 0.2 * Y), 0.0105)))  # a turning point beyond ±10 mm
    assert np.isnan(float(jr.equivalent_conicity((Y, 0.2 * Y + 1.0), 0.003)))  # Δr > 0 everywhere: no equilibrium
    assert np.asarray(jr.equivalent_conicity((Y, 0.2 * Y), jnp.ones((2, 3)) * 1e-3)).shape == (2, 3)
    with pytest.raises(ValueError, match="amplitude"):
        jr.equivalent_conicity((Y, 0.2 * Y), 0.0)
    with pytest.raises(ValueError, match="method"):
        jr.equivalent_conicity((Y, 0.2 * Y), 0.003, method="klingel")
    with pytest.raises(ValueError, match="increasing"):
        jr.equivalent_conicity((Y[::-1], 0.2 * Y), 0.003)


@pytest.mark.parametrize("method", geo.conicity.METHODS)
def test_gradient_with_respect_to_the_table(method):
    dr = jnp.asarray(table_asymmetric())
    bump = jnp.asarray(np.exp(-((Y + 2.5e-3) / 1e-3) ** 2)) * 1e-4

    def f(eps, a):
        return jr.equivalent_conicity((jnp.asarray(Y), dr + eps * bump), a, method=method)

    for a in (0.0021, 0.0037):  # turning points between table points and inside the jumps' steps
        g = jax.grad(f)(0.0, a)
        fd = (f(1e-6, a) - f(-1e-6, a)) / 2e-6
        assert np.isfinite(float(g)) and float(g) == pytest.approx(float(fd), rel=1e-6, abs=1e-9)
        ga = jax.grad(f, argnums=1)(0.0, a)
        fda = (f(0.0, a + 1e-9) - f(0.0, a - 1e-9)) / 2e-9
        assert float(ga) == pytest.approx(float(fda), rel=1e-5)


# --- S1002 on UIC60 ---------------------------------------------------------------------------------------------


CASES = {  # (rail inclination, (left, right) nominal wheel radii)
    "1:40": (1 / 40, (0.46, 0.46)), "1:20": (1 / 20, (0.46, 0.46)),
    "1:40, radii 460.5/459.5 mm": (1 / 40, (0.4605, 0.4595)),
    "1:20, radii 460.5/459.5 mm": (1 / 20, (0.4605, 0.4595)),
}


@pytest.fixture(scope="module")
def s1002_uic60_tables():
    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    return {k: jr.contact_table(jr.profiles.s1002(), rail, jnp.asarray(Y), rail_inclination=inc, rolling_radius=r)
            for k, (inc, r) in CASES.items()}


@pytest.mark.parametrize("case", list(CASES))
def test_s1002_uic60_against_the_kinematic_motion(s1002_uic60_tables, case):
    t = s1002_uic60_tables[case]
    dr = np.asarray(t.delta_r)
    y0 = zero_crossing(Y, dr)
    ref = [kinematic_half_wave(Y, dr, y0 - d) for d in np.array([0.8, 1.9, 3.1]) * 1e-3 if y0 - d > Y[0]]
    lam = np.asarray(jr.equivalent_conicity(t, np.array([r[0] for r in ref])))
    assert np.allclose(lam, [r[1] for r in ref], atol=1e-4)
    rep = jr.conicity_report(t)
    assert rep.equilibrium == pytest.approx(y0, abs=1e-12)
    if case in ("1:40", "1:20"):  # symmetric: Δr odd, oscillation centred, turning points at ±ŷ
        assert np.allclose(dr, -dr[::-1], atol=1e-12) and abs(y0) < 1e-12
        ok = np.isfinite(rep.conicity)
        assert np.allclose(rep.turning_points[ok], np.stack([-rep.amplitude, rep.amplitude], 1)[ok], atol=1e-9)
    else:  # the 1 mm larger left wheel pushes the wheelset to the right
        assert dr[100] > 0.9e-3 and y0 < -1e-3


def test_s1002_uic60_values(s1002_uic60_tables):
    lam = {k: float(jr.equivalent_conicity(t, 0.003)) for k, t in s1002_uic60_tables.items()}
    assert 0.15 < lam["1:40"] < 0.22  # new S1002/UIC60 1:40 at 1435/1360: commonly quoted 0.15–0.2 at 3 mm
    assert lam["1:20"] < 0.05  # the 1:20 rail meets the S1002 tread nearly conformally at low conicity
    assert all(np.isfinite(v) for v in lam.values())


def test_gradient_through_the_contact_table():
    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    y = jnp.linspace(-0.008, 0.008, 81)

    def lam(scale):
        return jr.equivalent_conicity(jr.contact_table(jr.profiles.s1002(scale), rail, y), 0.003)

    # one compiled program for the derivative and the two finite-difference values (its primal output)
    value_and_slope = jax.jit(lambda s: jax.jvp(lam, (s,), (jnp.ones_like(s),)))
    _, d = value_and_slope(jnp.asarray(1.0))
    fd = (value_and_slope(jnp.asarray(1 + 1e-5))[0] - value_and_slope(jnp.asarray(1 - 1e-5))[0]) / 2e-5
    assert np.isfinite(float(d)) and float(d) == pytest.approx(float(fd), rel=1e-3)


# --- placement --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("inclination", [1 / 40, 1 / 20, 0.0])
def test_gauge_point_placement_to_a_tenth_of_a_micrometre(inclination):
    rail = jr.profiles.read(DATA / "MBench_UIC60_v3.prr")
    pl = _place(jr.profiles.s1002(), rail, 1.435, inclination, 1.360, 0.46)
    cant = math.atan(inclination) - math.atan(float(rail.inclination))
    c, s = math.cos(cant), math.sin(cant)
    z = lambda x: x * s + float(rail.height(x)) * c  # noqa: E731
    grid = np.linspace(float(rail.s_min), float(rail.s_max), 40001)
    zz = grid * s + np.asarray(rail.height(jnp.asarray(grid))) * c
    k = int(np.argmax(zz))
    top_s = brentq(lambda x: s + float(rail.slope(x)) * c, grid[k - 1], grid[k + 1], xtol=1e-16)
    level = z(top_s) - 0.014
    j = np.nonzero(zz[:k] < level)[0][-1]
    sg = brentq(lambda x: z(x) - level, grid[j], grid[j + 1], xtol=1e-16)
    u_gauge = sg * c - float(rail.height(sg)) * s
    assert abs((1.435 / 2 - float(pl.rail_u0)) - u_gauge) < 1e-7
    assert abs(-float(pl.rail_z0) - z(top_s)) < 1e-9


# --- the report -------------------------------------------------------------------------------------------------


def test_report_python_and_cli(s1002_uic60_tables, tmp_path, capsys):
    t = s1002_uic60_tables["1:40"]
    rep = jr.conicity_report(t)
    text = str(rep)
    assert "EN 15302" in text and "contact-point jumps" in text and "flange" in text and repr(rep) == text
    assert len(rep.jumps) >= 4 and {j.side for j in rep.jumps} == {"left", "right"}
    assert 5e-3 < rep.flange_y[0] < 7e-3 and rep.flange_y[1] == pytest.approx(-rep.flange_y[0])
    assert rep.flange_amplitude == pytest.approx(rep.flange_y[0], abs=1e-9)
    assert rep.conicity_at(0.003) == pytest.approx(float(jr.equivalent_conicity(t, 0.003)))
    d = json.loads(rep.to_json())
    assert len(d["equivalent_conicity"]) == 66 and d["method"] == "integral"

    from jaxrail.cli import main

    png = tmp_path / "conicity.png"
    assert main(["conicity", "s1002", "MBench_UIC60_v3.prr", "--inclination", "1:40", "--json",
                 "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rail_inclination"] == pytest.approx(1 / 40) and png.stat().st_size > 10_000
    assert out["equivalent_conicity"][20] == pytest.approx(float(jr.equivalent_conicity(t, 0.003)), abs=1e-9)
    assert main(["conicity", "s1002", "MBench_UIC60_v3.prr", "--radius-difference", "1"]) == 0
    assert "460.50 / 459.50 mm" in capsys.readouterr().out
