"""`Trajectory`: a planned motion q(t) = q(s(t)), sampled, with its time law, torques,
statistics and the planner's report."""

from dataclasses import dataclass, fields
from typing import NamedTuple, Optional

import numpy as np

from ._arrays import joint_vector
from ._native import check, doubles, ffi, lib


class Sample(NamedTuple):
    """Joint position (rad), velocity (rad/s), acceleration (rad/s^2) and jerk (rad/s^3):
    arrays of shape (dof,) at one time, (n, dof) at n times."""

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray


class PathState(NamedTuple):
    """The time law at one time or at n times: s (path units), sdot (1/s), sddot (1/s^2),
    sdddot (1/s^3); floats or arrays of shape (n,)."""

    s: np.ndarray
    sdot: np.ndarray
    sddot: np.ndarray
    sdddot: np.ndarray


@dataclass(frozen=True)
class Stats:
    """Per-joint statistics of a trajectory sampled every `dt` (tpj_trajectory_stats);
    every array has shape (dof,). Fractions are of the limits the plan used: 1 = at the
    limit."""

    dof: int
    dt: float
    samples: int
    duration: float
    planning_time: float
    tau_abs: np.ndarray
    tau_fraction: np.ndarray
    qd_fraction: np.ndarray
    qdd_abs: np.ndarray
    jerk_abs: np.ndarray
    jerk_fraction: np.ndarray
    servo_jerk_abs: np.ndarray
    rms_torque_rate: np.ndarray
    istr: np.ndarray


@dataclass(frozen=True)
class PlanReport:
    """What the planner did (tpj_trajectory_plan_report): the guide kept (``"none"``,
    ``"baseline"``, ``"coarse-convex"``), counts, the slow-down factor (1 unless the last
    resort was taken) and the time of each stage, s."""

    guide: str
    guides_tried: int
    convex_iterations: int
    dents: int
    rounds: int
    integration_steps: int
    slowdown: float
    total_time: float
    coefficients_time: float
    baseline_time: float
    reference_time: float
    refinement_time: float
    convex_guide_time: float


_GUIDES = {
    lib.TPJ_GUIDE_NONE: "none",
    lib.TPJ_GUIDE_BASELINE: "baseline",
    lib.TPJ_GUIDE_COARSE_CONVEX: "coarse-convex",
}


def _fields_of(cls, struct, dof: int) -> dict:
    """The dataclass `cls`'s fields read from the cffi struct of the same field names,
    per-joint arrays cut to `dof`."""
    values = {}
    for field in fields(cls):
        value = getattr(struct, field.name)
        if isinstance(value, ffi.CData):
            value = np.array(ffi.unpack(value, dof))
        values[field.name] = value
    return values


class Trajectory:
    """A trajectory made by `tpj.plan`. Immutable; it owns everything it needs (the
    robot and path it was planned on may be dropped). Times outside [0, duration] are
    clamped: the trajectory holds its start before 0 and its end after the duration."""

    def __init__(self, handle, limits: "dict[str, Optional[np.ndarray]]") -> None:
        self._handle = ffi.gc(handle, lib.tpj_trajectory_free)
        self._limits = limits
        duration, dof = ffi.new("double *"), ffi.new("size_t *")
        check(lib.tpj_trajectory_duration(self._handle, duration))
        check(lib.tpj_trajectory_dof(self._handle, dof))
        self.duration: float = duration[0]
        self.dof: int = dof[0]

    def sample(self, t) -> Sample:
        """q, qd, qdd, qddd at a scalar time `t` (arrays (dof,)) or at an array of times
        (arrays (n, dof)), s."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        out = [np.empty((times.shape[0], self.dof)) for _ in range(4)]
        for k, tk in enumerate(times):
            check(lib.tpj_trajectory_sample(self._handle, float(tk), *(doubles(a[k]) for a in out)))
        return Sample(*(a[0] for a in out)) if np.ndim(t) == 0 else Sample(*out)

    def torque(self, t) -> np.ndarray:
        """Joint torques by RNEA on the planned robot (gravity and friction included),
        N*m: shape (dof,) at a scalar `t`, (n, dof) at n times."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        tau = np.empty((times.shape[0], self.dof))
        for k, tk in enumerate(times):
            check(lib.tpj_trajectory_torque(self._handle, float(tk), doubles(tau[k])))
        return tau[0] if np.ndim(t) == 0 else tau

    def sample_uniform(self, dt: float = 0.001) -> "tuple[np.ndarray, Sample, np.ndarray]":
        """The trajectory at t_i = i * dt from 0 through the duration (the last sample at
        or after it, held at the end) in one call (tpj_trajectory_sample_n): the times
        (n,), the `Sample` and the torques (n, dof)."""
        n = int(np.ceil(self.duration / dt - 1e-9)) + 1
        out = [np.empty((n, self.dof)) for _ in range(5)]
        check(lib.tpj_trajectory_sample_n(self._handle, 0.0, float(dt), n, *(doubles(a) for a in out)))
        return np.arange(n) * dt, Sample(*out[:4]), out[4]

    def path_state(self, t) -> PathState:
        """s, sdot, sddot, sdddot at a scalar time `t` (floats) or an array of times
        (arrays (n,))."""
        times = np.atleast_1d(np.asarray(t, dtype=np.float64))
        out = np.empty((4, times.shape[0]))
        state = ffi.new("double[4]")
        for k, tk in enumerate(times):
            check(lib.tpj_trajectory_path_state(self._handle, float(tk), state, state + 1, state + 2, state + 3))
            out[:, k] = ffi.unpack(state, 4)
        return PathState(*(float(v[0]) for v in out)) if np.ndim(t) == 0 else PathState(*out)

    def time_at(self, s) -> np.ndarray:
        """The first time the path reaches `s` (the inverse of s(t)), s: a float for a
        scalar `s`, an array for an array."""
        points = np.atleast_1d(np.asarray(s, dtype=np.float64))
        times = np.empty(points.shape[0])
        t = ffi.new("double *")
        for k, sk in enumerate(points):
            check(lib.tpj_trajectory_time_at(self._handle, float(sk), t))
            times[k] = t[0]
        return float(times[0]) if np.ndim(s) == 0 else times

    def stats(self, dt: float = 0.001, **limits) -> Stats:
        """Per-joint peaks and torque-rate measures sampled every `dt`, as fractions of the
        limits the plan used (override any with ``tau_min``, ``tau_max``, ``qd_max``,
        ``jerk_max``: scalars or (dof,) arrays)."""
        chosen = {**self._limits, **limits}
        options = ffi.new("TpjStatsOptions *")
        check(lib.tpj_stats_options_init(options, ffi.sizeof("TpjStatsOptions")))
        options.dt = float(dt)
        keep = []
        for name in ("tau_min", "tau_max", "qd_max", "jerk_max"):
            if chosen.get(name) is not None:
                array = joint_vector(chosen[name], self.dof, name)
                keep.append(array)
                setattr(options, name, doubles(array))
        stats = ffi.new("TpjTrajectoryStats *")
        check(lib.tpj_trajectory_stats_init(stats, ffi.sizeof("TpjTrajectoryStats")))
        check(lib.tpj_trajectory_stats(self._handle, options, stats))
        return Stats(**_fields_of(Stats, stats, self.dof))

    def plan_report(self) -> PlanReport:
        """What `tpj.plan` did to make this trajectory."""
        report = ffi.new("TpjPlanReport *")
        check(lib.tpj_plan_report_init(report, ffi.sizeof("TpjPlanReport")))
        check(lib.tpj_trajectory_plan_report(self._handle, report))
        values = _fields_of(PlanReport, report, self.dof)
        values["guide"] = _GUIDES.get(report.guide, str(report.guide))
        return PlanReport(**values)

    def __repr__(self) -> str:
        return f"Trajectory({self.dof} joints, {self.duration:.6g} s)"
