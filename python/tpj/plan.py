"""`plan`: a trajectory along a path under torque (and jerk) limits (tpj_plan)."""

from typing import Optional

from ._arrays import joint_vector
from ._native import check, doubles, ffi, lib
from .errors import invalid
from .path import Path
from .robot import Robot
from .trajectory import Trajectory

METHODS = {
    "torque": lib.TPJ_METHOD_TORQUE,
    "jerk": lib.TPJ_METHOD_JERK,
    "jerk-convex": lib.TPJ_METHOD_JERK_CONVEX,
}

_LIMITS = ("tau_min", "tau_max", "qd_max", "qdd_max", "jerk_max", "q_min", "q_max")


def plan(
    robot: Robot,
    path: Path,
    method: str = "torque",
    *,
    tau_max=None,
    tau_min=None,
    qd_max=None,
    qdd_max=None,
    jerk_max=None,
    gridpoints: int = 500,
    servo_period: float = 0.001,
    integration_step: float = 0.0,
    sdot_start: float = 0.0,
    sdot_end: float = 0.0,
    q_min=None,
    q_max=None,
    check_position_limits: bool = True,
) -> Trajectory:
    """Plans `robot` along `path`.

    Args:
        method: ``"torque"`` (time-optimal under torque limits, bang-bang torque),
            ``"jerk"`` (torque and jerk limits, the paper's method) or
            ``"jerk-convex"`` (the slow sequential-convex reference of ``"jerk"``).
        tau_max: upper torque limits, N*m (None: the URDF efforts); `tau_min` the lower
            ones (None: -tau_max).
        qd_max: velocity limits, rad/s (None: the URDF's); `qdd_max` acceleration
            limits, rad/s^2 (None: none); `jerk_max` jerk limits, rad/s^3 (required by
            the jerk methods). Each limit is a scalar (every joint) or (dof,) values.
        gridpoints: grid points along the path (>= 2).
        servo_period: the period at which a jerk-limited plan is verified, s.
        integration_step: the step of the jerk-limited integration, s (0: servo_period).
        sdot_start, sdot_end: path velocity ds/dt at the ends (0: at rest).
        q_min, q_max: the joint range the path is checked against (None: the URDF's);
            `check_position_limits` False skips that check.

    Raises:
        InfeasibleError: no trajectory satisfies the limits (the message names the
            grid point and joint); InvalidArgumentError, PathError, ... (see
            `tpj.errors`). The GIL is released while libtpj plans.
    """
    if method not in METHODS:
        raise invalid(f"method {method!r} is unknown; expected one of {', '.join(METHODS)}")
    if robot.dof != path.dof:
        raise invalid(f"the robot has {robot.dof} joints and the path {path.dof}")
    options = ffi.new("TpjPlanOptions *")
    check(lib.tpj_plan_options_init(options, ffi.sizeof("TpjPlanOptions")))
    options.method = METHODS[method]
    options.grid_points = int(gridpoints)
    options.servo_period = float(servo_period)
    options.integration_step = float(integration_step)
    options.sdot_start = float(sdot_start)
    options.sdot_end = float(sdot_end)
    options.check_position_limits = 1 if check_position_limits else 0
    given = dict(zip(_LIMITS, (tau_min, tau_max, qd_max, qdd_max, jerk_max, q_min, q_max)))
    limits: "dict[str, Optional[object]]" = {}
    for name, value in given.items():
        if value is not None:
            limits[name] = joint_vector(value, robot.dof, name)
            setattr(options, name, doubles(limits[name]))
    out = ffi.new("TpjTrajectory **")
    check(lib.tpj_plan(robot._handle, path._handle, options, out))
    return Trajectory(out[0], {k: limits.get(k) for k in ("tau_min", "tau_max", "qd_max", "jerk_max")})
