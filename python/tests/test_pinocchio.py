"""tpj's dynamics and plans against Pinocchio on seven arms of example-robot-data and the
three shipped robots (see crosscheck.py)."""

import pytest

import crosscheck

ARMS = crosscheck.arms()
IDS = [arm.name for arm in ARMS]

# The torque method bounds its rows between grid points up to a third-order remainder
# (docs/torque-method.md): at N = 500 at most 4e-5 of a limit on these robots (a velocity
# of erd-kinova), held to 1e-4. The jerk methods verify every servo sample and hold 1e-6.
TORQUE_METHOD_REMAINDER = 1e-4
VERIFIED = 1e-6


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_inverse_dynamics_and_mass_matrix_match_pinocchio(arm):
    d = crosscheck.dynamics(arm)
    assert d.rnea <= 1e-9, f"RNEA differs by {d.rnea:.2e} of the torque"
    assert d.crba <= 1e-9, f"CRBA differs by {d.crba:.2e} of the largest entry"


@pytest.mark.parametrize("method", ["torque", "jerk"])
@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_plans_keep_their_limits_at_1_khz_by_pinocchio(arm, method):
    p = crosscheck.problem(arm)
    planned = crosscheck.plan(p, method)
    tolerance = TORQUE_METHOD_REMAINDER if method == "torque" else VERIFIED
    assert planned.torque_ratio <= 1 + tolerance, f"torque at {planned.torque_ratio:.7f} of its limit"
    assert planned.velocity_ratio <= 1 + tolerance, f"velocity at {planned.velocity_ratio:.7f} of its limit"
    if method == "jerk":
        assert planned.jerk_ratio <= 1 + VERIFIED, f"servo-rate jerk at {planned.jerk_ratio:.7f} of its limit"
