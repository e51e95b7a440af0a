"""The figures of jr.plot read on their own: every axis names its unit, a capped colour bar says where, legends
list only what is drawn, and a maximisation shows no target."""

import re
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")

import equinox as eqx
import numpy as np
import pytest

import jaxrail as jr
from jaxrail import plot
from jaxrail.analysis.bifurcation import BifurcationDiagram
from jaxrail.studies.box import TuneHistory
from jaxrail.studies.result import SweepResult

UNIT = re.compile(r"\[[^\]]+\]")
COUNTS = {"optimizer step"}  # a count of steps has no unit


def _labelled_axes(fig):
    """Every axis of the figure carries a label with a unit in brackets (a shared x axis may leave it to the
    bottom panel; a colour bar carries it on its long side)."""
    for ax in fig.axes:
        if ax.get_label() == "<colorbar>":
            assert UNIT.search(ax.get_ylabel() or ax.get_xlabel()), ax.get_ylabel()
            continue
        y = ax.get_ylabel()
        assert y and (UNIT.search(y) or y in COUNTS), f"y label without a unit: {y!r}"
        x = ax.get_xlabel()
        shared = [o for o in ax.get_shared_x_axes().get_siblings(ax) if o is not ax]
        if not x and shared:
            x = next((o.get_xlabel() for o in shared if o.get_xlabel()), "")
        assert x and (UNIT.search(x) or x in COUNTS), f"x label without a unit: {x!r}"


def _legend(ax):
    leg = ax.get_legend()
    return [t.get_text() for t in leg.get_texts()] if leg is not None else []


def _drawn(artist, ax) -> bool:
    """Whether a labelled line shows at least one finite point inside the axes' view."""
    x, y = (np.asarray(d, dtype=float) for d in artist.get_data())
    if artist.get_transform() != ax.transData:  # axhline/axvline: one coordinate in axes units
        return bool(np.isfinite(x).any() and np.isfinite(y).any())
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    inside = np.isfinite(x) & np.isfinite(y) & (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    return bool(inside.any())


def _legend_matches_artists(ax):
    """The legend lists each labelled artist of the axes once, and each of them is drawn in the view."""
    texts = _legend(ax)
    assert len(texts) == len(set(texts)), texts
    labelled = {a.get_label(): a for a in ax.lines if not a.get_label().startswith("_")}
    assert set(texts) == set(labelled), (texts, list(labelled))
    for text in texts:
        assert text and _drawn(labelled[text], ax), f"legend entry {text!r} names nothing drawn"


def _sweep(axes, Z, status=None, function="critical_speed_physical"):
    Z = np.asarray(Z, dtype=float)
    status = np.zeros(Z.shape, np.int8) if status is None else status
    return SweepResult(axes, True, {"value": Z}, status, {"function": function})


def test_sweep_results_name_the_speed_functions_the_plots_know():
    for fn in (jr.critical_speed, jr.critical_speed_physical, jr.linear_critical_speed):
        assert fn.__name__ in plot._SPEED_LABELS


def test_root_locus_physical_and_dimensionless():
    veh = jr.examples.two_axle()
    fig = plot.root_locus(veh, np.linspace(1.0, 120.0, 40))
    _labelled_axes(fig)
    a1, a2 = fig.axes[:2]
    assert a1.get_xlabel() == "Re λ [1/s]" and a2.get_xlabel() == "speed V [m/s]"
    for ax in (a1, a2):
        assert any(t.startswith("hunting") for t in _legend(ax))
        _legend_matches_artists(ax)
    assert any("m/s" in t.get_text() for t in a2.texts)  # the critical speed, with its unit

    lat = jr.dimensionless(veh).lateral
    vc = float(jr.critical_speed(lat))
    fig = plot.root_locus(lat, np.linspace(0.05 * vc, 1.5 * vc, 30))
    _labelled_axes(fig)
    assert fig.axes[0].get_xlabel() == "Re λ [W/ℓ]" and fig.axes[1].get_xlabel() == "speed V [W]"
    for ax in fig.axes[:2]:
        _legend_matches_artists(ax)


def test_stability_map_caps_and_legend_for_what_is_drawn():
    x, y = np.linspace(0.3, 1.0, 12), np.linspace(0.02, 0.08, 10)
    X, Y = np.meshgrid(x, y, indexing="ij")
    Z = 40.0 + 30.0 * X + 300.0 * Y
    Z[0, 0] = 1000.0  # one huge crossing: the colours are capped
    Z[-1, -1], Z[-1, -2] = 0.0, np.inf
    status = np.zeros(Z.shape, np.int8)
    status[5, 5] = jr.RESULT.failed
    Z[5, 5] = np.nan
    res = _sweep({"rho0_wheel": x, "gamma0": y}, Z, status)
    fig = plot.stability_map(res, speed=70.0)
    _labelled_axes(fig)
    ax, cbar = fig.axes
    assert ax.get_xlabel() == "rho0_wheel [m]" and ax.get_ylabel() == "gamma0 [rad]"
    ok = np.isfinite(Z) & (Z > 0)
    cap = float(np.percentile(Z[ok], 95))
    assert cbar.get_ylabel() == f"critical speed V_c [m/s] (capped at {cap:.3g} m/s)"
    assert _legend(ax) == ["unstable at any speed (V_c = 0)", "stable at every speed", "failed (1)",
                           "hunting at V = 70 m/s (hatched)", "boundary of stability at V = 70 m/s"]


def test_stability_map_without_special_points_has_no_legend_and_no_cap():
    x, y = np.linspace(0.1, 1.0, 8), np.linspace(0.0, 1.0, 6)
    Z = np.minimum(0.5 + np.add.outer(x, y), 1.2)  # the top values are equal: nothing above the 95th percentile
    res = _sweep({"C": x, "A": y}, Z, function="critical_speed")
    fig = plot.stability_map(res)
    _labelled_axes(fig)
    ax, cbar = fig.axes
    assert ax.get_xlabel() == "C [-]" and ax.get_ylabel() == "A [-]"
    assert cbar.get_ylabel() == "critical speed V_c [W]"
    assert ax.get_legend() is None
    # an operating speed above every critical speed: all of it hunts, no boundary is drawn, none is listed
    fig = plot.stability_map(res, speed=5.0)
    assert _legend(fig.axes[0]) == ["hunting at V = 5 W (hatched)"]


@pytest.mark.parametrize("span", [(2e6, 6e7), (3e6, 9e6), (2e4, 1e6), (1e3, 1e9)])
def test_log_stability_map_tick_labels_do_not_overlap(span):
    """The coach map's axes (1.5 and 1.7 decades), one under a decade and one of six: every drawn tick label is
    separate from its neighbours, and at least two label each axis."""
    x = np.geomspace(*span, 16)
    y = np.geomspace(2e4, 1e6, 12)
    Z = 50.0 + 10.0 * np.log(np.outer(x / x[0], y / y[0]))
    res = _sweep({"primary_longitudinal_stiffness": x, "yaw_damper_rate": y}, Z)
    fig = plot.stability_map(res, log=True)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    ax = fig.axes[0]
    renderer = canvas.get_renderer()
    for axis in (ax.xaxis, ax.yaxis):
        ticks = axis.get_major_ticks() + axis.get_minor_ticks()
        lo, hi = sorted(axis.get_view_interval())
        boxes = [t.label1.get_window_extent(renderer) for t in ticks
                 if t.label1.get_visible() and t.label1.get_text() and lo <= t.get_loc() <= hi]
        assert len(boxes) >= 2, [t.label1.get_text() for t in ticks]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1:]:
                assert not a.overlaps(b), (a, b)


def test_stability_map_units_for_other_names():
    x, y = np.linspace(0.0, 1.0, 5), np.linspace(1.0, 2.0, 4)
    res = _sweep({"load": x, "spring": y}, 1.0 + np.add.outer(x, y), function="my_speed")
    fig = plot.stability_map(res, units={"load": "kN", "spring": "MN/m", "value": "km/h"})
    ax, cbar = fig.axes
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("load [kN]", "spring [MN/m]")
    assert cbar.get_ylabel().startswith("critical speed [km/h] (capped at ") and cbar.get_ylabel().endswith(" km/h)")


def test_critical_speed_curve_marks_only_what_there_is():
    s = np.linspace(2.0, 7.0, 11)
    Z = 30.0 + 5.0 * s
    status = np.zeros(Z.shape, np.int8)
    Z[-1] = np.inf
    status[3], Z[3] = jr.RESULT.failed, np.nan
    fig = plot.critical_speed_curve(SweepResult({"semi_wheelbase": s}, True, {"value": Z}, status,
                                                {"function": "critical_speed_physical"}))
    _labelled_axes(fig)
    (ax,) = fig.axes
    assert ax.get_xlabel() == "semi_wheelbase [m]" and ax.get_ylabel() == "critical speed V_c [m/s]"
    assert _legend(ax) == ["stable at every speed", "failed (1)"]
    _legend_matches_artists(ax)
    fig = plot.critical_speed_curve(SweepResult({"semi_wheelbase": s}, True, {"value": 30.0 + s},
                                                np.zeros(s.shape, np.int8), {"function": "critical_speed_physical"}))
    assert fig.axes[0].get_legend() is None


def _history(target, polish_from=-1, params=None):
    speed = np.linspace(50.0, 60.0, 12)
    params = params or {"rho0_wheel": np.linspace(0.5, 0.6, 12), "gamma0": np.linspace(0.05, 0.04, 12)}
    return TuneHistory(loss=np.abs(speed - 60.0), speed=speed, params=params, target=target, converged=True,
                       steps=11, polish_from=polish_from, message="")


def test_tune_history_shows_the_target_of_a_tuning():
    fig = plot.tune_history(_history(60.0, polish_from=8))
    _labelled_axes(fig)
    a1, a2 = fig.axes
    assert a1.get_ylabel() == "critical speed V_c [m/s]" and a2.get_ylabel() == "|V_c / target - 1| [-]"
    assert _legend(a1) == ["critical speed", "target 60 m/s", "Gauss-Newton polish from here"]
    _legend_matches_artists(a1)


def test_tune_history_of_a_maximisation_has_no_target():
    fig = plot.tune_history(_history(float("nan")))
    _labelled_axes(fig)
    a1, a2 = fig.axes
    assert not any("target" in line.get_label() for ax in fig.axes for line in ax.lines)
    assert all(np.isfinite(np.asarray(line.get_ydata(), dtype=float)).all() for line in a1.lines)
    assert a1.get_legend() is None  # one curve, named by its axis
    assert "target" not in a2.get_ylabel() and _legend(a2) == ["rho0_wheel", "gamma0"]
    _legend_matches_artists(a2)
    groups = _history(float("nan"), params={"C": np.linspace(0.3, 0.5, 12), "Gamma": np.linspace(0.3, 0.2, 12)})
    assert plot.tune_history(groups).axes[0].get_ylabel() == "critical speed V_c [W]"


def test_time_history_and_bifurcation_labels_and_legends():
    n = 50
    ts = np.linspace(0.0, 1.0, n)
    states = np.zeros((n, 10))
    states[:, 2] = 1e-3 * np.sin(10 * ts)
    sim = SimpleNamespace(ts=ts, y=np.stack([2e-3 * np.sin(10 * ts), 2e-3 * np.cos(10 * ts)], axis=-1),
                          states=states, lateral_acceleration=0.1 * np.sin(10 * ts), speed=np.full(n, 50.0))
    fig = plot.time_history(sim)
    _labelled_axes(fig)
    _legend_matches_artists(fig.axes[0])

    V = np.linspace(40.0, 70.0, 5)
    amp = np.array([0.0, 0.0, 2e-3, 3e-3, np.nan])
    diag = BifurcationDiagram(
        speeds=V, amplitude_large=amp, amplitude_small=np.array([0.0, 0.0, 0.0, 3e-3, np.nan]),
        decay_large=np.ones(5), result_large=np.zeros(5, np.int32), result_small=np.zeros(5, np.int32),
        critical_speed=np.array(np.nan), resolution=np.array(7.5), threshold=np.array(1e-4),
        y0_large=np.array(5e-3), y0_small=np.array(1e-3))
    fig = plot.bifurcation(diag, linear_speed=55.0, model_linear_speed=float("inf"))
    _labelled_axes(fig)
    (ax,) = fig.axes
    assert _legend(ax) == ["from y0 = 5.0 mm", "from y0 = 1.0 mm", "run without amplitude (1)",
                           "linear V_c (54,23b) = 55.0 m/s"]
    _legend_matches_artists(ax)

    # runs that end without a cycle but off-centre (mean shift beyond the threshold) are marked, not drawn as stable
    diag = eqx.tree_at(lambda d: (d.offset_large, d.offset_small), diag,
                       (np.array([0.0, -5.6e-3, 0.0, 0.0, np.nan]), np.array([5.6e-3, 0.0, 0.0, 0.0, np.nan])),
                       is_leaf=lambda x: x is None)
    np.testing.assert_array_equal(diag.at_rest_off_centre(True), [False, True, False, False, False])
    np.testing.assert_array_equal(diag.at_rest_off_centre(False), [True, False, False, False, False])
    fig = plot.bifurcation(diag)
    (ax,) = fig.axes
    assert "at rest off-centre, no cycle (2)" in _legend(ax)
    _legend_matches_artists(ax)


def test_wheel_forces_labels_and_legends():
    model = jr.FirstOrderModel(jr.examples.two_axle())
    x0 = np.asarray(model.initial_state(0.002))
    ts = np.linspace(0.0, 0.5, 6)
    sim = SimpleNamespace(ts=ts, states=np.tile(x0, (len(ts), 1)), speed=np.full(len(ts), 40.0))
    fig = plot.wheel_forces(model, sim)
    _labelled_axes(fig)
    assert _legend(fig.axes[0]) == ["axle 1 right", "axle 1 left", "axle 2 right", "axle 2 left"]
    assert _legend(fig.axes[2]) == ["axle 1", "axle 2", "Nadal limit Y/Q = 0.8"]
    for ax in (fig.axes[0], fig.axes[2]):
        _legend_matches_artists(ax)
