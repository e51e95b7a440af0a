"""Sweeps: values against direct evaluation, chunking, labels, failed points, files, sharding."""

import json
import os
import subprocess
import sys
import textwrap

import jax
import numpy as np
import pytest

import jaxrail as jr

P0 = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)


def _direct(C, A):
    return np.array([[float(jr.critical_speed(jr.set_param(jr.set_param(P0, "C", c), "A", a))) for a in A] for c in C])


def test_grid_matches_direct_evaluation_and_chunking_is_invisible():
    C = np.linspace(0.1, 1.0, 7)
    A = np.linspace(0.2, 1.0, 5)
    ref = _direct(C, A)
    # chunks of 4 (not dividing 35) and one chunk give identical numbers: each point is the same program
    r1 = jr.sweep(jr.critical_speed, P0, {"C": C, "A": A}, chunk=4, progress=False)
    r2 = jr.sweep(jr.critical_speed, P0, {"C": C, "A": A}, chunk=1000, progress=False)
    assert r1.values.shape == (7, 5) and r1.dims == ("C", "A")
    np.testing.assert_array_equal(r1.values, r2.values)
    # against the unbatched call: the same algorithm compiled differently (vmap fuses and reorders float
    # operations), and the critical speed's Newton polish stops at ~1e-12 relative -> 1e-10
    np.testing.assert_allclose(r1.values, ref, rtol=1e-10)
    np.testing.assert_array_equal(r1.axes["C"], C)
    assert r1.ok.all()
    coords = r1.coordinates()
    assert coords["C"][3, 2] == C[3] and coords["A"][3, 2] == A[2]


def test_list_of_points_and_keyword_axis():
    V = np.linspace(0.05, 2.0, 9)
    r = jr.sweep(jr.lateral_eigenvalues, P0, {"V": V}, progress=False)
    assert r.values.shape == (9, 6)
    np.testing.assert_allclose(r.values[4], np.asarray(jr.lateral_eigenvalues(P0, V[4])), rtol=1e-12)
    pts = jr.sweep(jr.critical_speed, P0, {"C": [0.2, 0.5, 0.9], "Gamma": [0.3, 0.2, 0.5]}, grid=False)
    assert pts.values.shape == (3,) and pts.dims == ("point",)
    q = jr.set_param(jr.set_param(P0, "C", 0.5), "Gamma", 0.2)
    assert pts.values[1] == pytest.approx(float(jr.critical_speed(q)), rel=1e-10)


def test_pytree_outputs_are_named():
    r = jr.sweep(jr.critical_mode, P0, {"C": np.linspace(0.2, 0.8, 4)}, progress=False)
    assert set(r.data) == {"speed", "frequency", "wavelength", "eigenvector", "result"}
    assert r["eigenvector"].shape == (4, 3)


def test_failed_points_are_marked_not_dropped():
    # A = -0.9 with C = 1.5 violates 1 + A C^2 > 0: NaN inside jit -> RESULT.nonfinite; the other points are kept
    r = jr.sweep(jr.critical_speed, P0, {"C": [0.3, 1.5], "A": [-0.9, 0.9]}, progress=False)
    assert r.status[1, 0] == jr.RESULT.nonfinite and np.isnan(r.values[1, 0])
    assert r.ok.sum() == 3 and np.all(np.isfinite(r.values[r.ok]))
    # a user predicate on the output (e.g. a result code)
    r = jr.sweep(jr.critical_mode, P0, {"C": [0.3, 0.6]}, failed=lambda m: m.speed > 0.6, progress=False)
    assert list(r.status) == [jr.RESULT.ok, jr.RESULT.failed]


def test_chunk_that_raises_is_marked(monkeypatch):
    import jaxrail.studies.sweep as sw

    real = sw._evaluate
    count = {"n": 0}

    def evaluate(*args):
        if isinstance(args[4], jax.core.Tracer):  # the abstract evaluation of the output structure
            return real(*args)
        count["n"] += 1
        if count["n"] == 2:
            raise RuntimeError("device lost")
        return real(*args)

    monkeypatch.setattr(sw, "_evaluate", evaluate)
    with pytest.warns(UserWarning, match="RESULT.error"):
        r = sw.sweep(jr.critical_speed, P0, {"C": np.linspace(0.2, 0.8, 9)}, chunk=3, progress=False)
    ok, error = jr.RESULT.ok, jr.RESULT.error
    assert list(r.status) == [ok, ok, ok, error, error, error, ok, ok, ok]
    assert np.isnan(r.values[3:6]).all() and np.isfinite(r.values[[0, 1, 2, 6, 7, 8]]).all()


def test_physical_and_derived_axes():
    veh = jr.examples.two_axle()
    r = jr.sweep(jr.critical_speed_physical, veh, {"semi_wheelbase": [3.0, 4.5], "rho0_wheel": [0.45, 0.6]},
                 progress=False)
    assert r.values[1, 0] == pytest.approx(float(jr.critical_speed_physical(veh)), rel=1e-10)
    v3 = jr.set_param(veh, "semi_wheelbase", 3.0)
    np.testing.assert_allclose(v3.axle_positions, [3.0, -3.0])
    assert r.values[0, 0] == pytest.approx(float(jr.critical_speed_physical(v3)), rel=1e-10)
    lam = jr.set_param(veh, "effective_conicity", 0.2)
    assert float(jr.get_param(lam, "effective_conicity")) == pytest.approx(0.2, rel=1e-14)


def test_bad_axes_are_refused_before_computing():
    with pytest.raises(ValueError, match="neither a parameter"):
        jr.sweep(jr.critical_speed, P0, {"semi_wheelbase": [1.0]})
    with pytest.raises(ValueError, match="1-D"):
        jr.sweep(jr.critical_speed, P0, {"C": [[0.1, 0.2]]})
    with pytest.raises(ValueError, match="non-finite"):
        jr.sweep(jr.critical_speed, P0, {"C": [0.1, np.nan]})
    with pytest.raises(ValueError, match="same length"):
        jr.sweep(jr.critical_speed, P0, {"C": [0.1, 0.2], "A": [0.5]}, grid=False)
    with pytest.raises(ValueError, match="devices"):
        jr.sweep(jr.critical_speed, P0, {"C": [0.1]}, devices=len(jax.devices()) + 1)


def test_save_load_round_trip_and_streaming(tmp_path):
    axes = {"C": np.linspace(0.1, 1.0, 6), "A": np.linspace(0.3, 1.0, 4)}
    r = jr.sweep(jr.critical_speed, P0, axes, progress=False)
    for path in (tmp_path / "map.npz", tmp_path / "mapdir"):
        r.save(str(path))
        back = jr.load_sweep(str(path))
        np.testing.assert_array_equal(back.values, r.values)
        np.testing.assert_array_equal(back.axes["A"], axes["A"])
        np.testing.assert_array_equal(back.status, r.status)
        assert back.grid and back.dims == ("C", "A")
    streamed = jr.sweep(jr.critical_speed, P0, axes, chunk=5, store=str(tmp_path / "stream"), progress=False)
    np.testing.assert_array_equal(np.asarray(streamed.values), r.values)
    assert np.load(tmp_path / "stream" / "value.npy").shape == (6, 4)  # a standard .npy file
    with pytest.raises(ValueError, match="not a saved jaxrail sweep"):
        jr.load_sweep(str(tmp_path / "nothing.npz"))


def test_status_codes_are_the_result_codes():
    from jaxrail.core.results import RESULT, result_name

    with pytest.warns(DeprecationWarning, match="jaxrail.STATUS is deprecated; use jaxrail.RESULT"):
        STATUS = jr.STATUS
    assert (STATUS.ok, STATUS.nan, STATUS.failed, STATUS.error) == (
        RESULT.ok, RESULT.nonfinite, RESULT.failed, RESULT.error)
    assert STATUS.names == RESULT.names
    r = jr.sweep(jr.critical_speed, P0, {"C": [0.3, 1.5], "A": [-0.9, 0.9]}, progress=False)
    assert r.status.dtype == np.int8 and r.status[1, 0] == RESULT.nonfinite  # int codes in an int8 array
    assert result_name(r.status[1, 0]) == "non-finite"
    assert result_name(r.status) == [["ok", "ok"], ["non-finite", "ok"]]


def test_progress_bar(capsys):
    jr.sweep(jr.critical_speed, P0, {"C": np.linspace(0.1, 1, 20)}, chunk=2, progress=True)
    err = capsys.readouterr().err
    assert "20/20 points" in err and "ETA" in err
    jr.sweep(jr.critical_speed, P0, {"C": np.linspace(0.1, 1, 20)}, chunk=5)  # 4 chunks: no bar by default
    assert capsys.readouterr().err == ""


_SHARDED = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    import jax
    import jaxrail as jr
    assert len(jax.devices()) == 4, jax.devices()
    p = jr.LinearLateral(C=0.3, A=0.9, Gamma=0.3, m_psi=0.25, m_phi=1.2, m_vphi=0.3, k_phi=0.2)
    axes = {"C": np.linspace(0.05, 2.0, 37), "A": np.linspace(-0.5, 1.0, 23)}   # 851 points, not a multiple of 4
    one = jr.sweep(jr.critical_speed, p, axes, devices=1, chunk=100, progress=False)
    four = jr.sweep(jr.critical_speed, p, axes, devices=4, chunk=100, progress=False)
    a, b = one.values, four.values
    same = np.array_equal(a, b, equal_nan=True) and np.array_equal(one.status, four.status)
    print(json.dumps({"bitwise": bool(same), "nan": int(np.isnan(a).sum()), "n": int(a.size),
                      "devices": four.meta["devices"]}))
    """
)


def test_sharded_sweep_equals_single_device_bitwise():
    env = dict(os.environ, XLA_FLAGS="--xla_force_host_platform_device_count=4", JAX_PLATFORMS="cpu")
    out = subprocess.run([sys.executable, "-c", _SHARDED], env=env, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    res = json.loads(out.stdout.strip().splitlines()[-1])
    assert len(res["devices"]) == 4
    # every point is the same elementwise program on every device: identical to the last bit (incl. NaN points)
    assert res["bitwise"], res
    assert 0 < res["nan"] < res["n"]  # the map crosses the invalid region 1 + A C^2 <= 0, marked on both paths


def test_dotted_names_reach_nested_modules():
    import equinox as eqx

    class Holder(eqx.Module):
        vehicle: jr.Vehicle

    h = Holder(jr.examples.two_axle())
    h2 = jr.set_param(h, "vehicle.semi_wheelbase", 3.0)
    np.testing.assert_allclose(h2.vehicle.axle_positions, [3.0, -3.0])
    assert float(jr.get_param(h2, "vehicle.semi_wheelbase")) == 3.0
    r = jr.sweep(lambda m: jr.critical_speed_physical(m.vehicle), h, {"vehicle.rho0_wheel": [0.45, 0.6]},
                 progress=False)
    assert r.values[0] == pytest.approx(float(jr.critical_speed_physical(h.vehicle)), rel=1e-10)
    with pytest.raises(ValueError, match="unknown parameter"):
        jr.sweep(lambda m: jr.critical_speed_physical(m.vehicle), h, {"vehicle.colour": [1.0]})


def test_sweep_accepts_the_nonlinear_simulation():
    """The same sweep drives a first-order-model simulation summary (a traced model inside one compiled vmap)."""
    model = jr.FirstOrderModel(jr.examples.two_axle(), creep=jr.contact.Chartet(mu=0.3))
    V = np.array([60.0, 95.0])
    r = jr.sweep(lambda m, V: jr.simulate(m, speed=V, t1=2.0, y0_lateral=0.003, n_save=101).amplitude, model,
                 {"V": V}, progress=False)
    e = jr.ensemble(model, V, 2.0, 0.003, n_save=101)
    # two differently compiled solves of the same problem: agreement to the integration tolerance (rtol 1e-6)
    np.testing.assert_allclose(r.values, np.asarray(e.amplitude), rtol=1e-4)
    assert r.ok.all()
