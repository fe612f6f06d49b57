"""tpj: near-time-optimal robot trajectories along a fixed path under joint torque and
jerk limits.

    import tpj
    robot = tpj.Robot.from_urdf("ur5e.urdf")
    path = tpj.Path.from_ppoly(scipy.interpolate.CubicSpline(s, waypoints, bc_type="clamped"))
    traj = tpj.plan(robot, path, "jerk", jerk_max=250.0)
    t, sample, tau = traj.sample_uniform(0.001)

SI units throughout (rad, rad/s, ..., N*m, s). A thin layer over libtpj's C ABI (cffi):
the same planner, the same checks, errors as `tpj.TpjError` subclasses carrying the C
status and message.
"""

from ._native import ffi as _ffi
from ._native import lib as _lib
from .errors import (
    InfeasibleError,
    InvalidArgumentError,
    PathError,
    SolverError,
    TpjError,
    TpjIOError,
    UnknownLinkError,
    UnsupportedError,
    UrdfError,
)
from .path import Path, PathPoint
from .plan import METHODS, plan
from .robot import Limits, Robot
from .trajectory import PathState, PlanReport, Sample, Stats, Trajectory

__version__: str = _ffi.string(_lib.tpj_version_string()).decode()

__all__ = [
    "InfeasibleError",
    "InvalidArgumentError",
    "Limits",
    "METHODS",
    "Path",
    "PathError",
    "PathPoint",
    "PathState",
    "PlanReport",
    "Robot",
    "Sample",
    "SolverError",
    "Stats",
    "TpjError",
    "TpjIOError",
    "Trajectory",
    "UnknownLinkError",
    "UnsupportedError",
    "UrdfError",
    "plan",
]
