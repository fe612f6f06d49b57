"""tpj's torque method against toppra on the same scipy spline and grid (see
crosscheck.py): the same duration, and tpj within its limits at every 1 kHz sample. What
toppra's own output does at 1 kHz is printed (`pytest -s`) and tabled in
docs/python-crosscheck.md."""

import pytest

import crosscheck
from test_pinocchio import TORQUE_METHOD_REMAINDER

ARMS = crosscheck.arms()


@pytest.mark.parametrize("arm", ARMS, ids=[arm.name for arm in ARMS])
def test_torque_method_matches_toppra(arm):
    p = crosscheck.problem(arm)
    tpj_plan, toppra_plan = crosscheck.plan(p, "torque"), crosscheck.toppra(p)
    gap = toppra_plan.duration / tpj_plan.duration - 1
    print(
        f"{arm.name}: T tpj {tpj_plan.duration:.5f} s, toppra {toppra_plan.duration:.5f} s ({gap:+.4%}); "
        f"1 kHz torque / limit: tpj {tpj_plan.torque_ratio:.5f}, toppra {toppra_plan.torque_ratio:.5f}"
    )
    assert abs(gap) <= 1e-3, f"durations differ by {gap:+.4%}"
    assert tpj_plan.torque_ratio <= 1 + TORQUE_METHOD_REMAINDER
