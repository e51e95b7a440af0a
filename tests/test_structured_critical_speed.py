"""The structured linearization J(V) = J0 + J1/V + J2 V and the crossing search built on it.

- The structure against ``jax.jacfwd`` (``jr.linearize``) at speeds other than the fit speeds, for every model of
  the package: first order (with and without gyroscopic terms), elastic two-axle, bogie coach, second order; a
  flexible track's deflection rates are rational in V, and that model says so and keeps the scan. Tolerance 1e-9 relative to the largest entry: the fit is a 3x3 solve of exact
  linearizations, so only rounding (~1e-14) separates them where the structure holds; anything speed-dependent
  beyond it would show at the percent level.
- The crossing search (LAPACK path and eig-free sign-function path, both run here on the CPU) against the scan of
  ``method="scan"`` (eigendecompositions of the jacfwd state matrix on a grid, then Newton), to 1e-8: both converge
  the same equation ``Re lambda(V) = 0`` to ~1e-12.
- The default program lowered for CUDA contains no host-bound custom call (``*hybrid*`` LAPACK) and no callback.
- ``jr.linear_critical_mode``: the eigenvector satisfies ``J(V_c) v = i omega v``.
"""

import re

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from jaxrail.analysis.hopf import structured_crossing

V_MIN, V_MAX = 10.0, 400.0
COACH_SETS = {  # primary longitudinal and lateral stiffness [N/m], yaw damper rate [N s/m]: a spread of the map
    "vehicle.primary_longitudinal_stiffness": jnp.array([3.0e6, 1.2e7, 5.0e7, 8.0e6]),
    "vehicle.primary_lateral_stiffness": jnp.array([1.0e6, 5.0e6, 1.0e7, 2.0e6]),
    "vehicle.yaw_damper_rate": jnp.array([5.0e4, 2.0e5, 5.0e5, 1.0e5]),
}


def _models():
    two_axle = jr.examples.two_axle()
    return {
        "first_order": jr.FirstOrderModel(two_axle),
        "first_order_gyroscopic": jr.FirstOrderModel(two_axle, gyroscopic=True),
        "elastic": jr.SuspendedModel(jr.examples.two_axle_elastic()),
        "bogie": jr.SuspendedModel(jr.examples.bogie_coach()),
        "second_order": jr.SecondOrderModel(two_axle),
    }


@eqx.filter_jit
def _terms_and_jacobians(model, speeds):
    T = jr.speed_terms(model, V_MIN, V_MAX)
    from jaxrail.analysis.linear_stability import state_matrix

    return T, jax.vmap(T)(speeds), jax.vmap(lambda V: state_matrix(model, V))(speeds)


@pytest.mark.parametrize("name", list(_models()))
def test_structure_matches_jacfwd_at_other_speeds(name):
    model = _models()[name]
    assert model.speed_structure
    T, fit, ref = _terms_and_jacobians(model, jnp.array([7.0, 33.3, 151.0, 555.0]))
    scale = float(jnp.max(jnp.abs(ref)))
    assert float(jnp.max(jnp.abs(fit - ref))) <= 1e-9 * scale
    assert float(T.residual) <= 1e-10


def test_a_flexible_track_lacks_the_structure_says_so_and_uses_the_scan():
    # massless track deflections follow from the creep forces: their rates are rational in V, not J0 + J1/V + J2 V
    model = jr.FirstOrderModel(jr.examples.two_axle(track_lateral_stiffness=2.0e7), flexible_track=True)
    assert not model.speed_structure
    assert float(jr.speed_terms(model, V_MIN, V_MAX).residual) > 1e-6  # the check speed sees it
    lo, hi = jnp.asarray(20.0), jnp.asarray(250.0)
    assert float(jr.linear_critical_speed(model, lo, hi)) == float(jr.linear_critical_speed(model, lo, hi,
                                                                                            method="scan"))


def test_a_model_without_the_structure_uses_the_scan():
    from tests._wickens import WickensWheelset

    wheelset = WickensWheelset()
    assert not wheelset.speed_structure
    assert float(jr.linear_critical_speed(wheelset, 5.0, 200.0)) == float(
        jr.linear_critical_speed(wheelset, 5.0, 200.0, method="scan"))
    with pytest.raises(ValueError, match="speed_structure"):
        jr.linear_critical_speed(wheelset, 5.0, 200.0, method="eigen")
    with pytest.raises(ValueError, match="method must be one of"):
        jr.linear_critical_speed(jr.FirstOrderModel(jr.examples.two_axle()), 5.0, 200.0, method="fast")


@eqx.filter_jit
def _three_methods(model, lo, hi):
    return tuple(jr.linear_critical_speed(model, lo, hi, method=m) for m in ("eigen", "sign", "scan"))


def test_coach_structured_paths_agree_with_the_scan_to_1e8():
    model = jr.SuspendedModel(jr.examples.bogie_coach())

    def one(kx, ky, cyd):
        m = jr.set_param(model, "vehicle.primary_longitudinal_stiffness", kx)
        m = jr.set_param(m, "vehicle.primary_lateral_stiffness", ky)
        m = jr.set_param(m, "vehicle.yaw_damper_rate", cyd)
        return _three_methods(m, V_MIN, V_MAX)

    eigen, sign, scan = (np.asarray(x) for x in jax.vmap(one)(*COACH_SETS.values()))
    assert np.all(np.isfinite(scan)) and np.all(scan > 0)
    np.testing.assert_allclose(eigen, scan, rtol=1e-8)
    np.testing.assert_allclose(sign, scan, rtol=1e-8)


def test_first_order_paths_agree_and_decide_the_ends_like_the_scan():
    # on [20, 250] m/s the report's two-axle vehicle is unstable from 88.8 m/s, stable again near 130 m/s and
    # unstable from 138 m/s on: the first crossing is the lower one
    model = jr.FirstOrderModel(jr.examples.two_axle())
    eigen, sign, scan = (float(x) for x in _three_methods(model, jnp.asarray(20.0), jnp.asarray(250.0)))
    assert scan == pytest.approx(88.808, abs=1e-3)
    assert np.isfinite(scan)
    assert eigen == pytest.approx(scan, rel=1e-8) and sign == pytest.approx(scan, rel=1e-8)
    below = _three_methods(model, jnp.asarray(5.0), jnp.asarray(0.5 * scan))  # stable on the interval: inf
    above = _three_methods(model, jnp.asarray(1.1 * scan), jnp.asarray(2 * scan))  # unstable at v_min: 0
    assert all(float(x) == np.inf for x in below)
    assert all(float(x) == 0.0 for x in above)


def test_a_failed_structure_check_is_nan_not_an_answer():
    model = jr.SuspendedModel(jr.examples.bogie_coach())
    T = jr.speed_terms(model, V_MIN, V_MAX)
    bad = eqx.tree_at(lambda t: t.residual, T, jnp.asarray(1e-3))
    assert int(structured_crossing(bad, V_MIN, V_MAX, "eigen").result) == int(jr.RESULT.failed)


def test_gradient_of_the_structured_speed_matches_central_differences():
    model = jr.SuspendedModel(jr.examples.bogie_coach())
    name, k = "vehicle.yaw_damper_rate", 2.0e5
    f = eqx.filter_jit(lambda x: jr.linear_critical_speed(jr.set_param(model, name, x), V_MIN, V_MAX))
    g = float(jax.grad(f)(jnp.asarray(k)))
    h = 1e-4 * k
    fd = (float(f(jnp.asarray(k + h))) - float(f(jnp.asarray(k - h)))) / (2 * h)
    assert np.isfinite(g) and g == pytest.approx(fd, rel=1e-5)  # central differences: O(h^2) ~ 1e-8, rounding ~1e-7


def test_linear_critical_mode_is_an_eigenpair_on_the_imaginary_axis():
    model = jr.SuspendedModel(jr.examples.bogie_coach())
    mode = jr.linear_critical_mode(model, V_MIN, V_MAX)
    assert int(mode.result) == int(jr.RESULT.ok)
    assert float(mode.speed) == pytest.approx(float(jr.linear_critical_speed(model, V_MIN, V_MAX)), rel=1e-12)
    J = np.asarray(jr.linearize(model, float(mode.speed)))
    lam, v, w = complex(mode.eigenvalue), np.asarray(mode.eigenvector), np.asarray(mode.left_eigenvector)
    assert abs(lam.real) <= 1e-8 * abs(lam)
    assert np.linalg.norm(J @ v - lam * v) <= 1e-9 * np.linalg.norm(J)
    assert np.linalg.norm(w @ J - lam * w) <= 1e-9 * np.linalg.norm(J) * np.linalg.norm(w)
    assert abs(w @ v - 1) <= 1e-12
    assert float(mode.frequency) == pytest.approx(abs(lam.imag) / (2 * np.pi))
    assert float(mode.wavelength) == pytest.approx(float(mode.speed) / float(mode.frequency))


def test_default_program_lowered_for_cuda_has_no_host_bound_call():
    model = jr.SuspendedModel(jr.examples.bogie_coach())
    kx = jnp.linspace(5e6, 2e7, 4)
    f = jax.vmap(lambda k: jr.linear_critical_speed(jr.set_param(model, "vehicle.primary_longitudinal_stiffness", k),
                                                     V_MIN, V_MAX))
    text = jax.jit(f).trace(kx).lower(lowering_platforms=("cuda",)).as_text()
    calls = set(re.findall(r'custom_call_target\s*=\s*"([^"]+)"', text)) | set(
        re.findall(r"stablehlo.custom_call @(\w+)", text))
    assert not [c for c in calls if "hybrid" in c or "callback" in c.lower() or "geev" in c], calls
    cpu = jax.jit(f).trace(kx).lower(lowering_platforms=("cpu",)).as_text()
    assert "geev" in cpu  # the CPU program keeps LAPACK's eigenvalues


def _lapack_calls_unordered(hlo: str):
    """Pairs of LAPACK calls of an optimized HLO module that no data dependency orders. An instruction that calls a
    computation holding a LAPACK call (a loop, a branch) counts as one. Two such calls at once hang jaxlib's
    batched LAPACK kernels on a small thread pool (see ``jaxrail.analysis.hopf._after``)."""
    comps, name = {}, None
    for line in hlo.splitlines():
        head = re.match(r"^(?:ENTRY )?%?([\w.\-]+) .*\{\s*$", line)
        if head and not line.startswith(" "):
            name = head.group(1)
            comps[name] = []
            continue
        m = re.match(r"^\s+(?:ROOT )?%([\w.\-]+) = .*?\b([\w\-]+)\((.*)$", line)
        if name is None or m is None:
            continue
        body = line.split(", metadata=")[0]
        called = re.findall(r"(?:calls|to_apply|condition|body|branch_computations|true_computation|"
                            r"false_computation)=\{?%([\w.\-]+)", body)
        called += re.findall(r"branch_computations=\{([^}]*)\}", body) and [
            c.strip().lstrip("%") for c in re.findall(r"branch_computations=\{([^}]*)\}", body)[0].split(",")]
        operands = set(re.findall(r"%([\w.\-]+)", m.group(3).split("),")[0] + ")")) - set(called)
        lapack = 'custom_call_target="lapack_' in body
        comps[name].append((m.group(1), operands, called, lapack))

    def holds(comp, seen=()):
        return any(lap or any(c not in seen and holds(c, seen + (comp,)) for c in called if c in comps)
                   for _, _, called, lap in comps.get(comp, []))

    bad = []
    for comp, instrs in comps.items():
        deps = {n: ops for n, ops, _, _ in instrs}
        nodes = [n for n, _, called, lap in instrs if lap or any(holds(c) for c in called if c in comps)]
        reach = {}

        def ancestors(n):
            if n not in reach:
                reach[n] = set()
                for o in deps.get(n, ()):
                    reach[n] |= {o} | ancestors(o)
            return reach[n]

        for i, a in enumerate(nodes):
            for b in nodes[i + 1:]:
                if a not in ancestors(b) and b not in ancestors(a):
                    bad.append((comp, a, b))
    return bad


def test_lapack_calls_of_the_cpu_program_run_one_after_the_other():
    """The vmapped coach critical speed, compiled for the CPU: every two LAPACK calls are ordered by data."""
    import sys

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 20000))
    model = jr.SuspendedModel(jr.examples.bogie_coach())
    f = jax.vmap(lambda k: jr.linear_critical_speed(jr.set_param(model, "vehicle.primary_longitudinal_stiffness", k),
                                                     V_MIN, V_MAX))
    hlo = jax.jit(f).lower(jnp.linspace(5e6, 2e7, 4)).compile().as_text()
    assert hlo.count('custom_call_target="lapack_') >= 4
    assert _lapack_calls_unordered(hlo) == []
