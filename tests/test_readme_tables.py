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
