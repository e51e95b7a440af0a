"""Design on the bogie coach's suspension (jr.SuspendedModel(jr.examples.bogie_coach())): jr.tune over the primary
longitudinal stiffness and the yaw-damper rate with the least change of the wheelset yaw stiffness 2 k_px d^2,
jr.solve_parameter for the primary stiffness that gives a target critical speed, and the studies' refusals on a
model's dotted names. The gradients of the coach's critical speed against central differences are in
tests/test_bogie.py."""

import equinox as eqx
import numpy as np
import pytest

import jaxrail as jr

KX, CYD = "vehicle.primary_longitudinal_stiffness", "vehicle.yaw_damper_rate"
# one jitted speed function for the module: traced once, its trace reused by every program of tune and solve
SPEED = eqx.filter_jit(lambda m: jr.linear_critical_speed(m, 10.0, 300.0, n_scan=48))
TARGET = 200.0  # m/s, 15 % above the coach's 174.56 m/s


@pytest.fixture(scope="module")
def coach():
    return jr.SuspendedModel(jr.examples.bogie_coach())


@pytest.fixture(scope="module")
def tuned(coach):
    """The coach tuned to TARGET with equal weights and with the weight 100 on k_px (same programs: only the
    map's arrays differ)."""
    out = {}
    for key, weights in (("equal", None), ("yaw", {KX: 100.0})):
        out[key] = jr.tune(coach, TARGET, free=(KX, CYD), speed_fn=SPEED, starts=1, weights=weights)
    return out


def _changes(coach, new):
    dk = float(new.vehicle.wheelset_yaw_stiffness[0] / coach.vehicle.wheelset_yaw_stiffness[0]) - 1
    dc = float(new.vehicle.yaw_damper_rate / coach.vehicle.yaw_damper_rate) - 1
    return dk, dc


def test_tune_reaches_the_target_with_a_small_yaw_stiffness_change(coach, tuned):
    for key, (new, hist) in tuned.items():
        dk, dc = _changes(coach, new)
        print(f"\ntune ({key}): V_c = {float(SPEED(new)):.7f} m/s in {hist.steps} steps; wheelset yaw stiffness "
              f"{100 * dk:+.2f} %, yaw-damper rate {100 * dc:+.1f} %")
        assert hist.converged and hist.steps <= 40
        # tune stops at |V_c / target - 1| < rtol = 1e-6
        assert float(SPEED(new)) == pytest.approx(TARGET, rel=1e-6)
        assert set(hist.params) == {KX, CYD}
        # the other fields untouched
        assert float(new.vehicle.primary_lateral_stiffness) == float(coach.vehicle.primary_lateral_stiffness)
    dk_equal, dc_equal = _changes(coach, tuned["equal"][0])
    dk_yaw, dc_yaw = _changes(coach, tuned["yaw"][0])
    # measured: equal weights -16.4 % yaw stiffness / +72 % damping; weight 100 on k_px: -1.32 % / +74 %. The
    # weighted projection gives k_px about 1/10 (1/sqrt(100)) of the share of the equal one: the yaw damper does
    # the work and the curving side of the trade-off (2 k_px d^2) barely moves
    assert abs(dk_yaw) < 0.02 and abs(dk_yaw) < abs(dk_equal) / 5
    assert dc_yaw > 0.5
    # the README's figures, at the digits it prints ("-1.32 % and +74 % (equal weights: -16.4 % and +72 %)")
    assert (f"{100 * dk_yaw:+.2f}", f"{100 * dc_yaw:+.0f}") == ("-1.32", "+74")
    assert (f"{100 * dk_equal:+.1f}", f"{100 * dc_equal:+.0f}") == ("-16.4", "+72")


def test_solve_parameter_gives_the_target_speed(coach):
    target = 150.0  # m/s: a softer primary (the coach's V_c rises with k_px at this yaw damping)
    k = float(jr.solve_parameter(coach, KX, target, 5e6, float(coach.vehicle.primary_longitudinal_stiffness),
                                 speed_fn=SPEED, rtol=1e-8))
    vc = float(SPEED(jr.set_param(coach, KX, k)))
    print(f"\nsolve_parameter: V_c = {target} m/s at k_px = {k:.6g} N/m per axle box (V_c there {vc:.8f} m/s)")
    # bisection to 1e-8 relative in k_px (~0.3 N/m): V_c to ~1e-8 m/s; measured 6e-7 m/s off
    assert vc == pytest.approx(target, rel=1e-6)
    assert 5e6 < k < 3.1391e7
    assert f"{k / 1e6:.2f}" == "9.55"  # the README's "k_px = 9.55 MN/m for V_c = 150 m/s"
    with pytest.raises(ValueError, match="does not change sign"):
        jr.solve_parameter(coach, KX, 400.0, 5e6, 3e7, speed_fn=SPEED)


def test_model_designs_refuse_bad_input_before_optimising(coach):
    with pytest.raises(ValueError, match="needs speed_fn="):
        jr.tune(coach, TARGET, free=(KX, CYD))
    with pytest.raises(ValueError, match="needs speed_fn="):
        jr.solve_parameter(coach, KX, TARGET, 1e6, 1e8)
    with pytest.raises(ValueError, match="unknown free quantity 'vehicle.yaw_damper_rte'"):
        jr.tune(coach, TARGET, free=("vehicle.yaw_damper_rte",), speed_fn=SPEED)
    with pytest.raises(ValueError, match="unknown quantity 'vehicle.primary_stiffness'"):
        jr.solve_parameter(coach, "vehicle.primary_stiffness", TARGET, 1e6, 1e8, speed_fn=SPEED)
    with pytest.raises(ValueError, match="weights given for"):
        jr.tune(coach, TARGET, free=(CYD,), speed_fn=SPEED, weights={KX: 10.0})
    with pytest.raises(ValueError, match="finite and > 0"):
        jr.tune(coach, TARGET, free=(KX, CYD), speed_fn=SPEED, weights={KX: 0.0})
    # the dotted suspension names read the vehicle's field table: a stiffness or a damper rate may be 0 (none), so
    # its box is 0 .. 3 x nominal on a linear scale; the yaw damper's series stiffness must be > 0: log, factor 3
    from jaxrail.studies.design import default_bounds
    from jaxrail.studies.params import is_positive_param

    box = default_bounds(coach, (KX, CYD, "vehicle.yaw_damper_stiffness"))
    np.testing.assert_allclose(box[KX], [0.0, 3.1391e7 * 3])
    np.testing.assert_allclose(box[CYD], [0.0, 2e5 * 3])
    np.testing.assert_allclose(box["vehicle.yaw_damper_stiffness"], [6e6 / 3, 6e6 * 3])
    assert not is_positive_param(KX) and not is_positive_param(CYD)
