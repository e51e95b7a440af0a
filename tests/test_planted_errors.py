"""Planted errors are caught: ``experiments/planted_errors.py`` puts each of its errors into a temporary copy of the
project and runs, in a fresh process with the compilation and program caches off, the test written for it; that
test must fail. One plant per gap that the tests cover: the contact-arm convention, the cubic and Polach creep laws,
per-axle gradients, the README's printed output and tables, the gyroscopic coupling, the geometric spin, the body's
roll-yaw product, the drive torque, the flange spring and the second-order accelerations."""

import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "experiments"))
from planted_errors import PLANTS, plant  # noqa: E402


def test_at_least_twelve_plants():
    assert len(PLANTS) >= 12 and len({p.name for p in PLANTS}) == len(PLANTS)


@pytest.mark.parametrize("p", PLANTS, ids=[p.name for p in PLANTS])
def test_planted_error_is_caught(p):
    r = plant(p)
    assert r["caught"], f"planted error {p.name!r} in {p.path} was not caught by {p.test}:\n{r['why']}"
