"""The figures the README and ``docs/`` quote from the long experiments are those the experiments wrote.

The bifurcation studies take minutes each (hundreds of nonlinear runs), too long to rerun in the suite. Their
scripts write their tables to ``--out``; the files of the default runs are kept in ``docs/results/``:

- ``experiments/bifurcation.py``: ``bifurcation.json`` and ``bifurcation_<profiles>.csv`` (the example wagon on
  circular and S1002/UIC60 profiles; the README's section on nonlinear hunting);
- ``experiments/coach_bifurcation.py``: ``coach_bifurcation.json`` and ``.csv`` (the bogie coach on S1002/UIC60;
  the README's suspension section and ``docs/suspensions.md``);
- ``experiments/second_order.py``: ``second_order.md`` and ``.csv`` (the README's second-order table);
- ``experiments/limit_cycles.py``: ``limit_cycles.json`` and ``.csv`` (the wagon's branches by continuation, the
  README's section on limit cycles and ``docs/limit_cycles.md``);
- ``experiments/coach_limit_cycles.py``: ``coach_limit_cycles.json`` and ``.csv`` (the coach's fold from a
  simulated cycle, its Hopf branch and its off-centre steady state; the README's coach section).

Each figure of the text is compared with these files at the digits it prints, so that the text cannot drift from
the runs. ``notebooks/04_suspension_design.ipynb`` (committed with its outputs, the full 64 x 64 map) is the source
of the README's stability-map range in the same way.
"""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "docs" / "results"
README = (ROOT / "README.md").read_text(encoding="utf-8")
SUSPENSIONS = (ROOT / "docs" / "suspensions.md").read_text(encoding="utf-8")


def _flat(text: str) -> str:
    """The text with its line breaks as spaces (a quoted figure may wrap)."""
    return re.sub(r"\s+", " ", text)


def _quotes(text: str, phrase: str) -> bool:
    return _flat(phrase) in _flat(text)


def _check(text: str, phrase: str) -> None:
    assert _quotes(text, phrase), f"the text does not say: {phrase}"


def _csv(name: str) -> list[dict]:
    with open(RESULTS / name, newline="") as fh:
        return list(csv.DictReader(fh))


def _json(name: str) -> dict:
    return json.loads((RESULTS / name).read_text())


# --- experiments/second_order.py ---------------------------------------------------------------------------------


def test_readme_second_order_table_is_the_experiments():
    table = (RESULTS / "second_order.md").read_text(encoding="utf-8").strip().splitlines()
    assert len(table) == 2 + 6, "header, rule and the six cases"
    lines = README.splitlines()
    start = lines.index(table[0])
    assert lines[start:start + len(table)] == table


# --- experiments/bifurcation.py -----------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def wagon():
    out = _json("bifurcation.json")
    for key, name in (("circular", "bifurcation_circular.csv"), ("s1002_uic60", "bifurcation_s1002_uic60.csv")):
        data = np.loadtxt(RESULTS / name, delimiter=",", comments="#")
        out[key]["diagram"] = dict(speed=data[:, 0], large=1e3 * data[:, 1], small=1e3 * data[:, 2])
        assert len(data) == out[key]["n"]
    return out


def test_readme_wagon_bifurcation_figures_are_the_experiments(wagon):
    c, s = wagon["circular"], wagon["s1002_uic60"]
    quoted = (f"circular profiles `V_c` = {c['vc_core']:.1f} m/s (linear core) / {c['vc_model']:.1f} m/s (the model "
              f"linearized), `V_nl` in ({c['fold_below']:.1f}, {c['nonlinear_vc']:.1f}] m/s")
    _check(README, quoted)
    quoted = (f"S1002/UIC60 `V_c` = {s['vc_core']:.1f} / {s['vc_model']:.1f} m/s, `V_nl` in ({s['fold_below']:.1f}, "
              f"{s['nonlinear_vc']:.1f}] m/s (subcritical)")
    _check(README, quoted)
    quoted = (f"extrapolated to zero deceleration): {c['ramp_extrapolated']:.1f} m/s (circular; biased low, the cycle "
              f"collapses slowly near the Hopf point) and {s['ramp_extrapolated']:.1f} m/s (S1002/UIC60)")
    _check(README, quoted)
    # circular profiles: the first cycle is found within a grid step of the model's own V_c (the Hopf point is only
    # weakly subcritical: tests/test_limit_cycles.py finds its fold 0.03 m/s below V_c);
    # subcritical on S1002/UIC60: cycles well below it
    assert abs(c["nonlinear_vc"] - c["vc_model"]) <= c["resolution"]
    assert s["nonlinear_vc"] < s["vc_model"] - 5 * s["resolution"]


def test_readme_wagon_small_cycles_below_the_fold_are_the_experiments(wagon):
    """"with 0.2 mm cycles from 145 m/s": the lowest grid speed where the large offset ends on a cycle of at least
    0.1 mm, and that cycle's amplitude, as printed."""
    d = wagon["s1002_uic60"]["diagram"]
    k = int(np.argmax(d["large"] >= 0.1))
    assert d["large"][k] >= 0.1 and d["speed"][k] < wagon["s1002_uic60"]["fold_below"]
    quoted = f"with {d['large'][k]:.1f} mm cycles from {d['speed'][k]:.0f} m/s"
    _check(README, quoted)


# --- experiments/coach_bifurcation.py ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def coach():
    out = _json("coach_bifurcation.json")
    rows = _csv("coach_bifurcation.csv")
    assert len(rows) == out["n"]
    out["speed"] = np.array([float(r["speed"]) for r in rows])
    for side in ("large", "small"):
        out[side] = np.array([float(r[f"amplitude_{side}_mm"]) for r in rows])
        out[f"offset_{side}"] = np.array([float(r[f"offset_{side}_mm"]) for r in rows])
        out[f"rest_{side}"] = np.array([r[f"at_rest_{side}"] == "True" for r in rows])
    return out


def _at(coach, side, speed):
    return coach[side][int(np.argmin(np.abs(coach["speed"] - speed)))]


def test_coach_run_is_the_one_the_text_describes(coach):
    """35 speeds from 50 to 220 m/s (grid 5 m/s), runs of 6 s from 6.3 mm and 0.5 mm."""
    grid = coach["speed"][1] - coach["speed"][0]
    assert (coach["n"], coach["v_lo"], coach["v_hi"], coach["t1"]) == (35, 50.0, 220.0, 6.0)
    quoted = (f"runs of {coach['t1']:g} s from {coach['y0_large_mm']:.1f} mm and {coach['y0_small_mm']:.1f} mm")
    _check(README, quoted)
    _check(SUSPENSIONS, quoted)
    _check(SUSPENSIONS, f"grid {grid:.0f} m/s from {coach['v_lo']:.0f} to {coach['v_hi']:.0f} m/s")
    _check(README, f"{coach['n']} speeds from {coach['v_lo']:.0f} to {coach['v_hi']:.0f} m/s")


def test_coach_critical_speeds_are_the_experiments(coach):
    below = coach["nonlinear_vc"] - coach["resolution"]
    ratio = coach["nonlinear_vc"] / coach["linear_vc"]
    quoted = (f"nonlinear critical speed in ({below:.0f}, {coach['nonlinear_vc']:.0f}] m/s, {ratio:.2f} × the linear "
              f"{coach['linear_vc']:.1f} m/s")
    _check(SUSPENSIONS, quoted)
    quoted = (f"the nonlinear critical speed lies in ({below:.0f}, {coach['nonlinear_vc']:.0f}] m/s, {ratio:.2f} times "
              f"the linear {coach['linear_vc']:.1f} m/s")
    _check(README, quoted)
    _check(README, f"A {coach['y0_large_mm']:.1f} mm offset ends on a limit cycle from {coach['nonlinear_vc']:.0f} m/s")


def test_coach_limit_cycle_amplitudes_are_the_experiments(coach):
    """The cycles from the large offset: their size at the nonlinear critical speed and at 155 m/s; the cycles on
    the flange root (above 4 mm, from either offset, runs at rest off-centre excluded) from 160 m/s; the speed from
    which the small offset grows into a cycle too."""
    v0 = coach["nonlinear_vc"]
    a0, a155 = _at(coach, "large", v0), _at(coach, "large", 155.0)
    quoted = f"limit cycles of the leading wheelset {a0:.1f} mm at {v0:.0f} m/s growing to {a155:.1f} mm at 155 m/s"
    _check(SUSPENSIONS, quoted)
    _check(README, f"The cycles grow from {a0:.1f} mm at {v0:.0f} m/s to {a155:.1f} mm at 155 m/s")
    root = np.concatenate([coach[side][(coach[side] > 4.0) & ~coach[f"rest_{side}"]] for side in ("large", "small")])
    first_root = min(coach["speed"][coach[side] > 4.0].min() for side in ("large", "small"))
    assert first_root == 160.0 and np.all(coach["large"][coach["speed"] < 160.0] < 4.0)
    quoted = f"then {root.min():.1f}–{root.max():.1f} mm from {first_root:.0f} m/s (flange-root contact)"
    _check(SUSPENSIONS, quoted)
    quoted = f"then jump to {root.min():.1f}–{root.max():.1f} mm (flange-root contact of the profiles)"
    _check(README, quoted)
    cycle_small = coach["small"] >= 0.5
    first_small = coach["speed"][int(np.argmax(cycle_small))]
    later = coach["speed"] >= first_small
    assert np.all(cycle_small[later] | coach["rest_small"][later]), "a cycle or at rest from there on"
    _check(SUSPENSIONS, f"from the 0.5 mm offset, cycles from {first_small:.0f} m/s")
    _check(README, f"even a 0.5 mm offset grows into a cycle from {first_small:.0f} m/s")


def test_coach_runs_at_rest_off_centre_are_the_experiments(coach):
    """Where the runs end at rest off-centre (the first and last such speed, most runs of the large offset from
    there on) and the leading wheelset's offset in them."""
    rest = coach["rest_large"] | coach["rest_small"]
    first, last = coach["speed"][rest].min(), coach["speed"][rest].max()
    band = coach["speed"] >= first
    assert coach["rest_large"][band].sum() > band.sum() / 2, "most runs from the large offset"
    offsets = np.abs(np.concatenate([coach["offset_large"][coach["rest_large"]],
                                     coach["offset_small"][coach["rest_small"]]]))
    quoted = (f"from {first:.0f} to {last:.0f} m/s most runs from the large offset (and some from the small one) end "
              f"at rest off-centre: the leading wheelset steady at {offsets.min():.1f}–{offsets.max():.1f} mm "
              f"against the flange root")
    _check(SUSPENSIONS, quoted)
    quoted = (f"From {first:.0f} to {last:.0f} m/s most runs from the large offset end without a cycle but at rest "
              f"off-centre, the leading wheelset held steadily at {offsets.min():.1f}–{offsets.max():.1f} mm "
              f"against the flange root")
    _check(README, quoted)


# --- notebooks/04_suspension_design.ipynb -----------------------------------------------------------------------


def test_readme_stability_map_range_is_the_notebooks():
    nb = nbformat.read(ROOT / "notebooks" / "04_suspension_design.ipynb", as_version=4)
    printed = "".join(o.get("text", "") for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []))
    m = re.search(r"4096 points, 0 failed; V_c from ([\d.]+) to ([\d.]+) m/s", printed)
    assert m, "the committed notebook prints the full 64 x 64 map's range"
    quoted = f"`V_c` from {m[1]} to {m[2]} m/s over k_px 2–60 MN/m per axle box × c_yd 20–1000 kN s/m"
    _check(README, quoted)


def test_readme_continuation_figures_are_the_experiments():
    """The wagon's fold speeds by continuation, the S1002/UIC60 gradient check and the smoothing widths, as the
    README and ``docs/limit_cycles.md`` print them; the S1002/UIC60 fold inside the ensemble grid's interval."""
    lc, wagon = _json("limit_cycles.json"), _json("bifurcation.json")
    docs = (ROOT / "docs" / "limit_cycles.md").read_text(encoding="utf-8")
    c, s = lc["circular"], lc["S1002/UIC60"]
    g, w = s["gradient_check"], s["other_widths"]
    _check(README, f"leaves the Hopf point at `V_c` = {s['linear_speed']:.2f} m/s")
    _check(README, f"`V_nl` = {s['nonlinear_speed']:.2f} m/s, a {s['fold_amplitude_mm'][0]:.2f} mm cycle")
    _check(README, f"to {g['spring_rate']['relative_error']:.1e} (spring rate) and "
                   f"{g['damper_rate']['relative_error']:.1e} (damper rate)")
    _check(README, f"at {w['0.00015']['nonlinear_speed']:.2f} m/s for 0.15 mm and "
                   f"{w['0.0002']['nonlinear_speed']:.2f} m/s for 0.2 mm")
    _check(docs, f"{s['nonlinear_speed']:.3f} m/s for `w` = 0.1 mm, {w['0.00015']['nonlinear_speed']:.3f} m/s for "
                 f"0.15 mm and {w['0.0002']['nonlinear_speed']:.3f} m/s for 0.2 mm")
    _check(README, f"60 cycles in {c['second_call_s']:.1f} s once compiled ({c['first_call_s']:.1f} s")
    _check(README, f"100 cycles in {s['second_call_s']:.1f} s ({s['first_call_s']:.1f} s)")
    assert all(v["relative_error"] < 1e-4 for v in g.values())
    e = wagon["s1002_uic60"]
    assert e["fold_below"] < s["nonlinear_speed"] <= e["nonlinear_vc"]
    _check(README, f"lies in the interval ({e['fold_below']:.1f}, {e['nonlinear_vc']:.1f}] m/s")


def test_readme_coach_continuation_and_rest_state_are_the_experiments():
    """The coach's fold per smoothing width and its extrapolation, the Hopf branch and the off-centre steady state
    as the README prints them; the extrapolated fold inside the ensemble grid's interval."""
    r, grid = _json("coach_limit_cycles.json"), _json("coach_bifurcation.json")
    a, b = r["0.0001"], r["0.00015"]
    _check(README, f"folds at `V_nl` = {a['nonlinear_speed']:.2f} m/s ({a['fold_amplitude_mm'][0]:.2f} mm at the "
                   "leading wheelset")
    _check(README, f"the fold lies at {b['nonlinear_speed']:.2f} m/s")
    extrapolated = 3 * a["nonlinear_speed"] - 2 * b["nonlinear_speed"]  # linear in the width: 0.1, 0.15 mm -> 0
    _check(README, f"no smoothing, {extrapolated:.1f} m/s")
    _check(README, f"lies {100 * (a['nonlinear_speed'] / 100.0 - 1):.1f} % above the 100 m/s")
    h, rest = r["hopf_branch"], r["off_centre_rest"]
    _check(README, f"at the Hopf point ({h['hopf_speed']:.2f} m/s on the smoothed table)")
    _check(README, f"of at most {max(h['max_amplitude_mm']):.2f} mm")
    s = rest["shift_mm"]
    _check(README, f"+{s[0]:.2f}, −{-s[1]:.2f}, −{-s[2]:.2f} and +{s[3]:.2f} mm")
    assert rest["speeds_converged"] == rest["speeds_stable"] == 41 and rest["speed_range"] == [50.0, 250.0]
    _check(README, f"(slowest mode {rest['slowest_rate']:.3f} 1/s at {rest['slowest_frequency_hz']:.2f} Hz)"
           .replace("-", "−"))
    assert rest["centred_real_crossings"] == 0 and rest["real_crossings"] == 0 and rest["hopf"] == 0
    _check(README, f"takes {a['second_call_s']:.1f} s ({a['branch_points']} cycles; {a['first_call_s']:.1f} s")
    hi = grid["nonlinear_vc"]
    assert hi - grid["resolution"] < extrapolated <= hi < a["nonlinear_speed"]


def test_readme_ramp_down_extrapolated_with_the_fold_passage_law_is_the_experiments():
    """The S1002/UIC60 ramp-downs of ``experiments/bifurcation.py`` at two decelerations, extrapolated to zero with
    ``V = V0 - c a^(2/3)`` (the slow passage through a saddle-node), as the README prints it, and within 0.5 % of
    the fold by continuation (the smoothing's own error is about 0.3 %)."""
    s = _json("bifurcation.json")["s1002_uic60"]
    (a1, a2), (v1, v2) = s["ramp_decelerations"], s["ramp_speeds"]
    c = (v2 - v1) / (a1 ** (2 / 3) - a2 ** (2 / 3))
    v0 = v2 + c * a2 ** (2 / 3)
    fold = _json("limit_cycles.json")["S1002/UIC60"]["nonlinear_speed"]
    _check(README, f"the same two ramps ({a1:g} and {a2:g} m/s²) give {v0:.2f} m/s, {100 * (v0 / fold - 1):.1f} % "
                   "above the fold")
    assert abs(v0 / fold - 1) < 5e-3
