"""The linear critical speed (54,23b) against independent methods, closed forms, limits and finite differences."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from _reference import max_real_part, random_parameters, scan_critical_speed

FIELDS = ("C", "A", "Gamma", "m_psi", "m_phi", "m_vphi", "k_phi")


def _p(d):
    return jr.LinearLateral(**d)


@pytest.mark.parametrize("coupled", [True, False])
def test_against_eigenvalue_scan(coupled):
    # brentq on the eigenvalue real part converges to ~1e-15 absolute; the Sturm/IFT solution is exact to
    # rounding, so 1e-9 relative leaves room only for the conditioning of max Re(lambda) near the crossing.
    rng = np.random.default_rng(11 if coupled else 12)
    for _ in range(12):
        d = random_parameters(rng, coupled)
        ref = scan_critical_speed(d)
        got = float(jr.critical_speed(_p(d)))
        if np.isfinite(ref) and ref > 0:
            assert got == pytest.approx(ref, rel=1e-9), d
            # and the system really is marginal there
            assert abs(max_real_part(d, got)) < 1e-9
        else:
            assert got == ref, d


def test_undamped_roll_plane_against_scan():
    # k_phi = 0 with roll-lateral coupling: closed form through the biquadratic factor of Delta5.
    rng = np.random.default_rng(3)
    for _ in range(6):
        d = random_parameters(rng, True)
        d["k_phi"] = 0.0
        ref = scan_critical_speed(d)
        got = float(jr.critical_speed(_p(d)))
        if np.isfinite(ref) and ref > 0:
            assert got == pytest.approx(ref, rel=1e-9), d
        else:
            assert got == ref, d


def test_closed_form_roll_decoupled():
    # Derived by hand (Hurwitz Delta3 of the lateral-yaw quartic Gamma + T11 T33 is linear in u^2):
    # V_c^2 = (Gamma + m_psi) C (1 + A) Gamma / ((Gamma + m_psi)^2 - C^2 (A Gamma - m_psi)^2).
    rng = np.random.default_rng(5)
    for _ in range(10):
        d = random_parameters(rng, coupled=False)
        C, A, G, m = d["C"], d["A"], d["Gamma"], d["m_psi"]
        den = (G + m) ** 2 - C**2 * (A * G - m) ** 2
        expected = np.sqrt((G + m) * C * (1 + A) * G / den) if den > 0 else np.inf
        assert float(jr.critical_speed(_p(d))) == pytest.approx(expected, rel=1e-12)
    # the generic (Sturm) path is continuous onto that plane: 1e-5 coupling moves V_c by O(1e-10)
    d = random_parameters(np.random.default_rng(6), coupled=False)
    base = float(jr.critical_speed(_p(d)))
    d["m_vphi"] = 1e-5
    assert float(jr.critical_speed(_p(d))) == pytest.approx(base, rel=1e-8)


def test_stable_at_every_speed_decided_exactly():
    # Roll decoupled and (Gamma + m_psi)^2 < C^2 (A Gamma - m_psi)^2: no crossing at any V.
    d = dict(C=5.0, A=1.0, Gamma=0.3, m_psi=0.05, m_phi=1.0, m_vphi=0.0, k_phi=0.3)
    assert float(jr.critical_speed(_p(d))) == np.inf
    assert jr.critical_mode(_p(d)).result == jr.RESULT.stable
    for V in (1e-2, 1.0, 1e2, 1e5):  # spot checks only; the decision itself uses no scan
        assert max_real_part(d, V) < 0


def test_unstable_at_low_speed_without_gravitational_stiffness():
    # C = 0 (conical wheels on a rigid frame): the kinematic oscillation is destabilised by inertia at any speed.
    d = dict(C=0.0, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
    assert float(jr.critical_speed(_p(d))) == 0.0
    assert max_real_part(d, 1e-2) > 0


def test_klingel_kinematic_limit():
    # Kinematic limit: when creep terms dominate inertia (V -> 0: the v'' and psi'' terms are O(V^2) against the
    # O(1) creep terms V^-1 v', Gamma V^-1 psi') and C = 0, the motion is v' = V psi, psi' = -V v: a sinusoid of
    # dimensionless wavenumber 1, wavelength 2 pi ell (Klingel). The inertia correction is O(V^2) relative:
    # at V <= 2e-3 that is < 1e-5; tolerance 1e-4.
    d = dict(C=0.0, A=0.9, Gamma=0.3, m_psi=0.2, m_phi=1.0, m_vphi=0.0, k_phi=0.5)
    for V in (5e-4, 1e-3, 2e-3):
        lam = np.asarray(jr.lateral_eigenvalues(_p(d), V))
        slow = lam[np.argsort(np.abs(lam))[:2]]  # the kinematic pair: |lambda| = O(V), far below the others
        assert np.max(np.abs(slow.imag)) / V == pytest.approx(1.0, rel=1e-4)
        assert np.max(np.abs(slow.real)) / V < 1e-4  # neutral at leading order
    # at the critical speed of the example vehicle the hunting wavelength is close to Klingel's 2 pi ell
    mode = jr.critical_mode(jr.dimensionless(jr.examples.two_axle()).lateral)
    assert 0.8 < float(mode.wavelength) / (2 * np.pi) < 1.3


def test_mode_is_a_null_vector_at_the_crossing():
    d = random_parameters(np.random.default_rng(8), True)
    p = _p(d)
    mode = jr.critical_mode(p)
    M, D, K = (np.asarray(x) for x in jr.lateral_matrices(p, mode.speed))
    w = float(mode.frequency)
    Z = -(w**2) * M + 1j * w * D + K
    vec = np.asarray(mode.eigenvector)
    assert np.linalg.norm(Z @ vec) < 1e-9 * np.linalg.norm(Z) * np.linalg.norm(vec)


def test_gradients_against_central_differences():
    # IFT derivatives vs central differences with h = 1e-6 relative (truncation ~h^2, rounding ~1e-16/h):
    # agreement to 1e-5 relative (the bound) with margin.
    rng = np.random.default_rng(21)
    for coupled in (True, True, False):
        d = random_parameters(rng, coupled)
        p = _p(d)
        grad = jax.grad(jr.critical_speed)(p)
        for name in FIELDS:
            if name == "m_vphi" and not coupled:
                # V_c is even in m_vphi: the derivative at 0 is exactly 0
                assert float(grad.m_vphi) == 0.0
                continue
            h = 1e-6 * max(abs(d[name]), 1e-2)
            up, dn = dict(d), dict(d)
            up[name] += h
            dn[name] -= h
            fd = (float(jr.critical_speed(_p(up))) - float(jr.critical_speed(_p(dn)))) / (2 * h)
            assert float(getattr(grad, name)) == pytest.approx(fd, rel=1e-5, abs=1e-8), (name, d)


def test_gradients_finite_at_edge_cases():
    base = dict(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
    cases = [
        dict(base, k_phi=0.0),  # zero roll damping
        dict(base, m_vphi=0.0),  # no coupling
        dict(base, C=0.0),  # V_c = 0
        dict(C=5.0, A=1.0, Gamma=0.3, m_psi=0.05, m_phi=1.0, m_vphi=0.0, k_phi=0.3),  # V_c = inf
    ]
    for d in cases:
        g = jax.grad(jr.critical_speed)(_p(d))
        assert all(np.isfinite(float(getattr(g, n))) for n in FIELDS), d


def test_jit_vmap_match_single_calls():
    rng = np.random.default_rng(2)
    ds = [random_parameters(rng, i % 2 == 0) for i in range(8)]
    batched = jr.LinearLateral(**{k: np.array([d[k] for d in ds]) for k in FIELDS})
    out = jax.jit(jax.vmap(jr.critical_speed))(batched)
    single = np.array([float(jr.critical_speed(_p(d))) for d in ds])
    np.testing.assert_allclose(np.asarray(out), single, rtol=1e-13)
    grads = jax.vmap(jax.grad(jr.critical_speed))(batched)
    assert grads.C.shape == (8,)


def test_invalid_point_inside_jit_is_nan_not_garbage():
    # inside vmap the constructor cannot raise; a bad point is NaN with a failed result code, the others kept
    good = dict(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
    leaves = {k: jnp.array([good[k], good[k]]) for k in FIELDS}
    leaves["m_psi"] = jnp.array([0.25, -1.0])
    out = jax.vmap(lambda **kw: jr.critical_speed(jr.LinearLateral(**kw)))(**leaves)
    assert np.isfinite(out[0]) and np.isnan(out[1])


def test_matrices_and_polynomial_agree():
    d = random_parameters(np.random.default_rng(4), True)
    p = _p(d)
    V = 0.7
    a = np.asarray(jr.lateral_polynomial(p)) @ np.array([1, 1 / V, 1 / V**2])
    np.testing.assert_allclose(np.sort_complex(np.roots(a)), np.sort_complex(np.asarray(jr.lateral_eigenvalues(p, V))), atol=1e-10)


def test_symmetric_model_is_stable():
    ps = jr.dimensionless(jr.examples.two_axle()).symmetric
    for V in (0.1, 1.0, 10.0):
        assert float(jnp.max(jr.symmetric_eigenvalues(ps, V).real)) <= 1e-12


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(Gamma=-0.1), "Gamma"),
        (dict(m_psi=0.0), "m_psi"),
        (dict(m_vphi=2.0), "positive definite"),
        (dict(k_phi=-0.1), "k_phi"),
        (dict(k_phi=0.0, m_vphi=0.0), "undamped"),
        (dict(A=-10.0, C=1.0), "1 \\+ A C"),
    ],
)
def test_linear_lateral_preconditions(change, match):
    base = dict(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
    with pytest.raises(ValueError, match=match):
        jr.LinearLateral(**dict(base, **change))


def test_wide_parameter_ranges_against_scan():
    # Stress over decades of every group (C 0.01-5, A -0.5-1, Gamma 0.01-3, m_psi 0.003-3, k_phi 1e-4-10). A
    # finite scan can only see crossings inside its range: where the two disagree, the exact method must have
    # found a crossing above the scan's top speed, and max Re(lambda) must change sign across it.
    rng = np.random.default_rng(123)
    speeds = np.geomspace(1e-4, 1e4, 1500)
    ds = []
    while len(ds) < 30:
        d = dict(
            C=10 ** rng.uniform(-2, 0.7),
            A=rng.uniform(-0.5, 1.0),
            Gamma=10 ** rng.uniform(-2, 0.5),
            m_psi=10 ** rng.uniform(-2.5, 0.5),
            m_phi=10 ** rng.uniform(-1, 1),
            k_phi=10 ** rng.uniform(-4, 1),
        )
        d["m_vphi"] = rng.uniform(-0.99, 0.99) * np.sqrt(d["m_phi"])
        if 1 + d["A"] * d["C"] ** 2 > 0:
            ds.append(d)
    batched = jr.LinearLateral(**{k: np.array([d[k] for d in ds]) for k in FIELDS})
    out = np.asarray(jax.jit(jax.vmap(jr.critical_speed))(batched))
    assert not np.any(np.isnan(out))
    for d, v in zip(ds, out):
        ref = scan_critical_speed(d, speeds)
        if np.isfinite(ref) and ref > 0:
            assert v == pytest.approx(ref, rel=1e-8), d
        elif ref == 0.0:
            assert v == 0.0, d
        else:
            assert speeds[-1] < v < np.inf, d
            assert max_real_part(d, v * (1 - 1e-6)) < 0 < max_real_part(d, v * (1 + 1e-6)), d
