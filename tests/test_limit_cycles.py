"""Limit-cycle continuation and the nonlinear critical speed (``jr.limit_cycles``, ``jr.nonlinear_critical_speed``).

Independent references:

- the Bautin normal form of ``tests/_bautin.py``: cycles, fold speed, fold amplitude, Floquet multipliers and their
  derivatives in closed form. Tolerances: the shooting map's fixed Tsit5 step (128 steps per period) is accurate to
  about 1e-9 relative on these circles, so 1e-6 relative on values and 1e-5 on derivatives (the issue's figures)
  leave three orders of margin;
- central differences of the fold speed of the report's two-axle wagon on circular profiles and on the C2
  (smoothed) S1002/UIC60 table, to 1e-4 relative (the differences' own truncation and the corrector's tolerance,
  ~1e-7, are far below; measured 1e-6 and below);
- on S1002/UIC60, the grid of long ensemble runs of ``experiments/bifurcation.py`` (kept in ``docs/results/``):
  the fold lies in the grid interval where the large offset first ends on a cycle.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr
from _bautin import BautinModel

LO, HI = 50.0, 150.0
KW = dict(n_steps=128, max_points=40)
# subcritical (the fold of the module docstring), supercritical (c < 0: the cycles leave the Hopf point stable),
# a Hopf point above the interval (V_nl = inf), one below it (unstable at v_min: V_nl = 0)
CASES = {"subcritical": BautinModel(), "supercritical": BautinModel(cubic=-4.0e5),
         "above": BautinModel(hopf_speed=200.0), "below": BautinModel(hopf_speed=30.0)}


@pytest.fixture(scope="module")
def batch():
    models = jr.stack_models(list(CASES.values()))

    def both(m):
        r = jr.nonlinear_critical_mode(m, LO, HI, **KW)
        return jnp.stack([r.speed, r.amplitude[0]]), r

    # one program: the results and the derivatives of fold speed and amplitude
    jac, results = eqx.filter_jit(jax.vmap(jax.jacrev(both, has_aux=True)))(models)
    return models, results, jac


def _row(tree, i):
    return jax.tree_util.tree_map(lambda x: x[i], tree)


def test_fold_speed_and_amplitude_are_the_closed_forms(batch):
    _, res, _ = batch
    sub, model = _row(res, 0), CASES["subcritical"]
    assert int(sub.result) == jr.RESULT.ok and bool(sub.fold)
    assert abs(float(sub.speed) / float(model.fold_speed()) - 1) < 1e-6
    assert abs(float(sub.amplitude[0]) / float(model.fold_amplitude()) - 1) < 1e-6
    assert abs(float(sub.period) * float(model.omega) / (2 * np.pi) - 1) < 1e-6
    assert abs(float(sub.linear_speed) - 100.0) < 1e-6


def test_fold_derivatives_are_the_closed_forms(batch):
    """``d V_fold / d p`` and ``d r_fold / d p`` for the five parameters, as relative sensitivities ``p dQ/dp / Q``:
    to 1e-5 of themselves, and to 1e-9 where the closed form is 0 (``omega``, and ``V_h``, ``a`` for ``r_fold``)."""
    _, _, jac = batch
    model = CASES["subcritical"]
    for k, q in enumerate((lambda m: m.fold_speed(), lambda m: m.fold_amplitude())):
        ref, value = jax.grad(q)(model), abs(float(q(model)))
        for name in ("hopf_speed", "rate", "cubic", "quintic", "omega"):
            p = abs(float(getattr(model, name)))
            got, want = float(getattr(jac, name)[0, k]) * p / value, float(getattr(ref, name)) * p / value
            assert abs(got - want) <= max(1e-5 * abs(want), 1e-9), (k, name, got, want)


def test_branch_cycles_multipliers_and_stability_are_the_closed_forms(batch):
    _, res, _ = batch
    model, br = CASES["subcritical"], _row(res, 0).branch
    n = int(br.n_points)
    assert n >= 20 and int(np.sum(np.asarray(br.fold[:n]))) == 1
    v, amp, stable = np.asarray(br.speed[:n]), np.asarray(br.amplitude[:n, 0]), np.asarray(br.stable[:n])
    inner, outer = (np.asarray(a) for a in model.cycle_amplitudes(jnp.asarray(v)))
    ref = np.where(stable, outer, inner)
    assert np.max(np.abs(amp / ref - 1)) < 1e-6
    # the non-trivial multiplier of the cycle of radius r: exp(T dr'/dr), dr'/dr = 2 r^2 (c - 2 d r^2)
    c, d, T = float(model.cubic), float(model.quintic), 2 * np.pi / float(model.omega)
    mu = np.asarray(br.multipliers[:n])
    trivial = np.argmin(np.abs(mu - 1), axis=1)
    other = mu[np.arange(n), 1 - trivial]
    assert np.max(np.abs(other.real / np.exp(T * 2 * ref**2 * (c - 2 * d * ref**2)) - 1)) < 1e-6
    assert np.all(stable == (ref > float(model.fold_amplitude())))
    assert np.max(np.abs(np.asarray(br.period[:n]) / T - 1)) < 1e-9
    assert int(br.result) == jr.RESULT.incomplete and n == KW["max_points"]  # on the outer, stable part


def test_supercritical_and_no_hopf_cases(batch):
    _, res, jac = batch
    sup, above, below = (_row(res, i) for i in (1, 2, 3))
    assert int(sup.result) == jr.RESULT.ok and not bool(sup.fold)
    assert abs(float(sup.speed) - 100.0) < 1e-6 and float(sup.amplitude[0]) == 0.0
    assert bool(sup.branch.stable[0]) and float(sup.branch.speed[0]) > 100.0
    assert abs(float(jac.hopf_speed[1, 0]) - 1.0) < 1e-6  # V_nl = V_h: dV_nl/dV_h = 1
    assert float(above.speed) == np.inf and int(above.result) == jr.RESULT.stable
    assert float(below.speed) == 0.0 and int(below.result) == jr.RESULT.unstable_at_low_speed


def test_limit_cycles_is_the_branch_of_the_nonlinear_critical_speed(batch):
    _, res, _ = batch
    br = jr.limit_cycles(CASES["subcritical"], LO, HI, **KW)
    ref = _row(res, 0).branch
    n = int(br.n_points)
    assert n == int(ref.n_points)
    np.testing.assert_allclose(np.asarray(br.speed[:n]), np.asarray(ref.speed[:n]), rtol=1e-12)
    assert "1 fold(s)" in repr(br) and "LimitCycleBranch(" in repr(br)


def test_a_branch_followed_down_from_a_stable_cycle_finds_the_same_fold():
    """Started from a cycle of the Bautin model's stable branch at 90 m/s (given 5 % too large, so that the Newton
    start has work to do) and followed down: the fold speed, its amplitude and their derivatives are the closed
    forms, as from the Hopf point (same tolerances)."""
    model = CASES["subcritical"]
    r90 = float(model.cycle_amplitudes(90.0)[1])  # the outer, stable cycle
    cycle = (jnp.asarray([1.05 * r90, 0.0]), 2 * np.pi / float(model.omega) * 1.01)

    def both(m):
        r = jr.nonlinear_critical_mode(m, LO, 90.0, cycle=cycle, **KW)
        return jnp.stack([r.speed, r.amplitude[0]]), r

    jac, res = eqx.filter_jit(jax.jacrev(both, has_aux=True))(model)
    assert int(res.result) == jr.RESULT.ok and bool(res.fold) and bool(res.branch.stable[0])
    assert abs(float(res.branch.speed[0]) - 90.0) < 1e-9 and np.isnan(float(res.branch.hopf_speed))
    assert abs(float(res.branch.amplitude[0, 0]) / r90 - 1) < 1e-6  # the given cycle, made periodic
    assert abs(float(res.speed) / float(model.fold_speed()) - 1) < 1e-6
    assert abs(float(res.amplitude[0]) / float(model.fold_amplitude()) - 1) < 1e-6
    for k, q in enumerate((lambda m: m.fold_speed(), lambda m: m.fold_amplitude())):
        ref, value = jax.grad(q)(model), abs(float(q(model)))
        for name in ("hopf_speed", "rate", "cubic", "quintic"):
            p = abs(float(getattr(model, name)))
            got, want = float(getattr(jac, name)[k]) * p / value, float(getattr(ref, name)) * p / value
            assert abs(got - want) <= max(1e-5 * abs(want), 1e-9), (k, name, got, want)
    import matplotlib

    matplotlib.use("Agg")
    labels = jr.plot.limit_cycles(res.branch, critical=res).axes[0].get_legend_handles_labels()[1]
    assert "start 90.0 m/s" in labels and not any(lab.startswith("Hopf") for lab in labels)


@pytest.mark.parametrize("cycle, words", [
    ((jnp.zeros(3), 0.5), "must have the model's 2 states"),
    ((jnp.zeros(2), -0.5), "period must be > 0"),
    (jnp.zeros(2), "cycle must be a pair"),
])
def test_a_bad_cycle_is_refused_saying_what_to_give(cycle, words):
    with pytest.raises(ValueError, match=words):
        jr.limit_cycles(CASES["subcritical"], 90.0, LO, cycle=cycle)


def test_two_axle_wagon_fold_and_its_gradient_against_central_differences():
    """The README's call (the same stored program): a subcritical Hopf point, the fold below ``V_c``, stable cycles
    after it; the fold speed's gradient against central differences (relative step 1e-4)."""
    model = jr.FirstOrderModel(jr.examples.two_axle())
    res = jr.nonlinear_critical_mode(model, 20.0, 250.0, max_points=24)
    vc = float(jr.linear_critical_speed(model, 20.0, 250.0))
    assert int(res.result) == jr.RESULT.ok and bool(res.fold) and 88.0 < float(res.speed) < vc
    br = res.branch
    n = int(br.n_points)
    k = int(np.argmax(np.asarray(br.fold[:n])))
    assert np.all(np.asarray(br.speed[:k]) < vc) and not np.any(np.asarray(br.stable[:k]))  # the unstable cycles
    assert np.all(np.asarray(br.stable[k:n]))  # stable from the fold on
    assert float(br.amplitude[k - 1, 0]) <= float(res.amplitude[0]) <= float(br.amplitude[k, 0])
    vg = eqx.filter_jit(jax.value_and_grad(lambda m: jr.nonlinear_critical_speed(m, 20.0, 250.0, max_points=24)))
    v, g = vg(model)
    assert abs(float(v) - float(res.speed)) < 1e-8
    for name in ("damper_rate", "gamma0"):
        x = getattr(model.vehicle, name)
        h = 1e-4 * x
        f = lambda d: float(vg(eqx.tree_at(lambda m: getattr(m.vehicle, name), model, x + d))[0])  # noqa: E731
        fd = (f(h) - f(-h)) / 2
        assert abs(float(jnp.sum(getattr(g.vehicle, name) * h)) / fd - 1) < 1e-4, name


def test_s1002_wagon_fold_on_the_smoothed_table_and_its_gradient_against_central_differences():
    """The wagon on S1002/UIC60 1:40 (C2 table, 0.1 mm smoothing; ``experiments/limit_cycles.py``): the branch
    leaves the Hopf point weakly supercritical, folds back at 0.04 mm (the contact jump at 0.25 mm raises the
    conicity), and turns stable again at its lowest fold near 151.4 m/s, inside the ensemble grid's (150.7, 153.5];
    the gradient with respect to the spring and damper rates against central differences (one compiled program
    for all evaluations)."""
    rail = jr.profiles.uic60()
    veh = jr.vehicle_with_profiles(jr.examples.two_axle(), jr.profiles.s1002(), rail)
    table = jr.contact_table(jr.profiles.s1002(), rail, y=jnp.linspace(-0.012, 0.012, 241))
    model = jr.FirstOrderModel(veh, geometry=jr.TabulatedGeometry.from_table(table, smoothing=1e-4),
                               flange_clearance=0.011)

    def speed_and_mode(m):
        r = jr.nonlinear_critical_mode(m, 60.0, 250.0, max_points=100, ds=0.02)
        return r.speed, r

    vg = eqx.filter_jit(jax.value_and_grad(speed_and_mode, has_aux=True))
    (v, res), g = vg(model)
    assert int(res.result) == jr.RESULT.ok and bool(res.fold)
    assert 150.7 < float(v) <= 153.5 and float(v) < float(res.linear_speed)
    assert 0.3e-3 < float(res.amplitude[0]) < 2e-3  # past the jump, on the tread
    br = res.branch
    n = int(br.n_points)
    assert int(np.sum(np.asarray(br.fold[:n]))) >= 2  # the fold up near the Hopf point, then the one that matters
    for name in ("spring_rate", "damper_rate"):
        x = getattr(model.vehicle, name)
        h = 1e-4 * x
        f = lambda d: float(vg(eqx.tree_at(lambda m: getattr(m.vehicle, name), model, x + d))[0][0])  # noqa: E731
        fd = (f(h) - f(-h)) / 2
        assert abs(float(jnp.sum(getattr(g.vehicle, name) * h)) / fd - 1) < 1e-4, name


@pytest.mark.parametrize("kwargs, words", [
    (dict(v_min=100.0, v_max=50.0), "v_max must exceed v_min"),
    (dict(n_steps=8), "n_steps must be >= 16"),
    (dict(max_points=1), "max_points must be >= 2"),
    (dict(method="newton"), "method must be one of"),
])
def test_bad_arguments_are_refused_before_any_computation(kwargs, words):
    args = dict(v_min=LO, v_max=HI) | kwargs
    with pytest.raises(ValueError, match=words):
        jr.nonlinear_critical_speed(CASES["subcritical"], args.pop("v_min"), args.pop("v_max"), **args)


def test_plot_of_a_branch_marks_stability_fold_and_hopf_point(batch):
    import matplotlib

    matplotlib.use("Agg")
    _, res, _ = batch
    sub = _row(res, 0)
    fig = jr.plot.limit_cycles(sub.branch, critical=sub)
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert labels[:3] == ["stable cycles", "unstable cycles", "Hopf point 100.0 m/s"]
    assert "fold" in labels and "V_nl = 80.00 m/s" in labels


CONT = ["bifurcation", "--example", "two_axle", "--continuation", "20:250", "--max-points", "24"]


def test_continuation_command_table_json_arrays_and_plot(tmp_path, capsys):
    """``jaxrail bifurcation --continuation``: the README's model and call (Chartet creep is the command's default
    and the model's), so the same fold."""
    from jaxrail.cli import main

    ref = jr.nonlinear_critical_mode(jr.FirstOrderModel(jr.examples.two_axle()), 20.0, 250.0, max_points=24)
    assert main(CONT) == 0
    text = capsys.readouterr().out
    assert f"nonlinear critical speed V_nl: {float(ref.speed):.3f} m/s (the fold" in text and "<- fold" in text
    assert f"linear critical speed V_c: {float(ref.linear_speed):.3f} m/s" in text
    png, npz = tmp_path / "b.png", tmp_path / "b.npz"
    assert main([*CONT, "--json", "--plot", str(png), "--out", str(npz)]) == 0
    import json

    rep = json.loads(capsys.readouterr().out)
    assert rep["nonlinear_critical_speed_m_per_s"] == pytest.approx(float(ref.speed), rel=1e-12)
    assert rep["fold"] is True and rep["result"] == "ok" and rep["cycles"] == int(ref.branch.n_points)
    assert png.stat().st_size > 10_000
    with np.load(npz) as out:
        np.testing.assert_array_equal(out["speeds"], np.asarray(ref.branch.speed)[:rep["cycles"]])


@pytest.mark.parametrize("argv, name", [
    (["bifurcation", "--example", "two_axle", "--continuation", "250:20"], "--continuation"),
    (["bifurcation", "--example", "two_axle", "--continuation", "20:250:5"], "--continuation"),
    (["bifurcation", "--example", "two_axle", "--continuation", "fast"], "--continuation"),
    ([*CONT[:5], "--max-points", "1"], "--max-points"),
])
def test_continuation_bad_arguments_exit_2_naming_the_argument(argv, name, capsys):
    from jaxrail.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2 and f"argument {name}" in capsys.readouterr().err


def test_bifurcation_without_speeds_or_continuation_exits_2_saying_what_to_give(capsys):
    from jaxrail.cli import main

    assert main(["bifurcation", "--example", "two_axle"]) == 2
    assert "give --speeds START:STOP:NUM" in capsys.readouterr().err
