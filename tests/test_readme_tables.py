"""The README's tables of physics numbers are what the code computes, at the digits printed.

- The S1002 / benchmark UIC60 conicity table (section "From profiles to a critical speed"): the four cases of
  ``experiments/conicity_s1002_uic60.py`` (1:40 and 1:20 inclination, equal wheels and wheels of 460.5/459.5 mm,
  gauge 1435 mm, flange-back 1360 mm, table every 0.1 mm over ±10 mm), recomputed with ``jr.conicity_report`` and
  compared cell by cell as printed: the equilibrium ``y0`` and the flange-contact amplitude to 0.01 mm, λe at
  ŷ = 1 … 6 mm to 0.001. These pin the real-profile values themselves (λe at 3 mm, the jump to the flange root,
  the asymmetric equilibria), which other tests only check within bands.
"""

from __future__ import annotations

import re
from pathlib import Path

import jax.numpy as jnp
import numpy as np
import pytest

import jaxrail as jr

README = Path(__file__).resolve().parent.parent / "README.md"
HEADER = "| case | equilibrium `y0` | λe 1 mm | 2 mm | 3 mm | 4 mm | 5 mm | 6 mm | flange at ŷ |"


def _conicity_rows():
    lines = README.read_text(encoding="utf-8").splitlines()
    start = lines.index(HEADER) + 2
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


ROWS = _conicity_rows()


def _case(label):
    m = re.match(r"1:(\d+), wheels ([\d.]+)/([\d.]+) mm$", label)
    assert m, label
    return 1.0 / float(m.group(1)), (float(m.group(2)) / 1000.0, float(m.group(3)) / 1000.0)  # rolling radii [mm]


def _mm(text):
    return 0.0 if text == "0" else float(text.replace("−", "-").replace(" mm", ""))


def test_the_readme_conicity_table_is_found():
    assert [r[0] for r in ROWS] == ["1:40, wheels 460/460 mm", "1:20, wheels 460/460 mm",
                                    "1:40, wheels 460.5/459.5 mm", "1:20, wheels 460.5/459.5 mm"]


@pytest.mark.parametrize("row", ROWS, ids=[r[0] for r in ROWS])
def test_readme_conicity_table_row(row):
    inclination, radii = _case(row[0])
    rep = jr.conicity_report(jr.profiles.s1002(), jr.profiles.read("UIC60"), gauge=1.435,
                             flange_back_spacing=1.360, rail_inclination=inclination, rolling_radius=radii,
                             y=jnp.linspace(-0.010, 0.010, 201))
    y0 = 1e3 * float(rep.equilibrium)
    assert (row[1] == "0" and abs(y0) < 0.005) or f"{y0:.2f}" == f"{_mm(row[1]):.2f}", (row[1], y0)
    lam = [f"{float(rep.conicity_at(a)):.3f}" for a in (0.001, 0.002, 0.003, 0.004, 0.005, 0.006)]
    assert lam == row[2:8], (lam, row[2:8])
    assert f"{1e3 * float(rep.flange_amplitude):.2f}" == f"{_mm(row[8]):.2f}", (row[8], rep.flange_amplitude)
    assert np.isfinite(rep.flange_amplitude)
    if row[0] == "1:40, wheels 460/460 mm":
        _assert_flange_root_jump(rep)


def _assert_flange_root_jump(rep):
    """The README's sentence on the S1002/UIC60 1:40 contact-point jumps: on each wheel the three jumps of the table
    lie midway between the table points at the |y| it gives, each moves the contact toward that wheel's flange
    (smaller profile coordinate ``s``), and the first is the size it gives."""
    text = re.sub(r"\s+", " ", README.read_text(encoding="utf-8"))
    m = re.search(r"1:40 contact point jumps ([\d.]+) mm across the tread toward the flange at `\|y\| ≈ ([\d.]+) mm`, "
                  r"hence the high `λe` at small amplitudes, then to the flange root at ([\d.]+) mm and onto the "
                  r"flange at ([\d.]+) mm", text)
    assert m, "the README's sentence on the jumps"
    for side, outward in (("left", 1.0), ("right", -1.0)):
        jumps = sorted((j for j in rep.jumps if j.side == side and outward * (j.y[0] + j.y[1]) > 0),
                       key=lambda j: abs(j.y[0] + j.y[1]))
        at = [f"{1e3 * abs(j.y[0] + j.y[1]) / 2:.2f}" for j in jumps]
        assert at == [m[2], m[3], m[4]], (side, at)
        for j in jumps:
            before, after = j.wheel_s if outward > 0 else j.wheel_s[::-1]  # in the order of the outward motion
            assert after < before, (side, j)
        first = jumps[0].wheel_s
        assert f"{1e3 * abs(first[1] - first[0]):.1f}" == m[1], (side, first)


# -- the coach's critical speeds: docs/suspensions.md (two decimals) and the README (one) ---------------------------
DOCS = Path(__file__).resolve().parent.parent / "docs" / "suspensions.md"
COACH_HEADER = "| contact | V_c [m/s] | V_c [km/h] | hunting frequency [Hz] |"


def _table(path, header):
    lines = path.read_text(encoding="utf-8").splitlines()
    rows = []
    for line in lines[lines.index(header) + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def _coach(label):
    """The coach model of a table row, by the contact it names."""
    wheel, rail = jr.profiles.s1002(), jr.profiles.uic60()
    if label.startswith("circular, no yaw dampers"):
        return jr.SuspendedModel(jr.examples.bogie_coach(yaw_damper_rate=0.0))
    if label.startswith("circular"):
        return jr.SuspendedModel(jr.examples.bogie_coach())
    if label.startswith("S1002/UIC60 linearized"):
        return jr.SuspendedModel(jr.vehicle_with_profiles(jr.examples.bogie_coach(), wheel, rail))
    if label.startswith("S1002/UIC60 tabulated"):
        # the patch's curvatures (rho0, rho0*) come from the vehicle, so it takes the profiles' values too
        geo = jr.TabulatedGeometry.from_profiles(wheel, rail, rail_inclination=1 / 40, rolling_radius=0.46)
        return jr.SuspendedModel(jr.vehicle_with_profiles(jr.examples.bogie_coach(), wheel, rail), geometry=geo)
    raise AssertionError(label)


@pytest.fixture(scope="module")
def coach_modes():
    """``label -> (V_c [m/s], frequency [Hz])`` of the four contacts of docs/suspensions.md, on [10, 400] m/s."""
    out = {}
    for row in _table(DOCS, COACH_HEADER):
        mode = jr.linear_critical_mode(_coach(row[0]), 10.0, 400.0)
        out[row[0]] = (float(mode.speed), float(mode.frequency))
    return out


def test_docs_coach_table_is_what_the_code_computes(coach_modes):
    rows = _table(DOCS, COACH_HEADER)
    assert len(rows) == 4
    for label, vc, kmh, f in rows:
        v, fr = coach_modes[label]
        assert (f"{v:.2f}", f"{3.6 * v:.0f}", f"{fr:.2f}") == (vc, kmh, f), label


def test_readme_coach_table_is_what_the_code_computes(coach_modes):
    rows = _table(README, "| coach | V_c [m/s] | hunting frequency [Hz] |")
    by_contact = {"circular contact, conicity 0.12 (default)": "circular, conicity 0.12 (default)",
                  "no yaw dampers": "circular, no yaw dampers (`yaw_damper_rate=0`)"}
    assert len(rows) == 3
    for label, vc, f in rows:
        key = by_contact.get(label) or next(k for k in coach_modes if k.startswith("S1002/UIC60 tabulated"))
        v, fr = coach_modes[key]
        assert (f"{v:.1f}", f"{fr:.2f}") == (vc, f), label
