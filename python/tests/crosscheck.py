"""tpj against the field's own tools: Pinocchio (rigid-body dynamics) and toppra
(time-optimal path parametrization), on robots from example-robot-data and the shipped
ones. The pytest files assert on these measurements;

    python python/tests/crosscheck.py docs/python-crosscheck.md

writes them as the tables of that docs page.
"""

import datetime
import logging
import os
import platform
import sys
import sysconfig
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicSpline

import tpj

ROOT = Path(__file__).resolve().parents[2]
GRID_POINTS = 500
JERK_MAX = 250.0  # rad/s^3, every joint
SERVO_DT = 0.001  # s


def example_robot_data() -> Path:
    """The robots/ directory of the installed example-robot-data package (or
    $TPJ_EXAMPLE_ROBOT_DATA)."""
    if "TPJ_EXAMPLE_ROBOT_DATA" in os.environ:
        return Path(os.environ["TPJ_EXAMPLE_ROBOT_DATA"])
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix/share/example-robot-data/robots"


@dataclass(frozen=True)
class Arm:
    """A robot of the cross-checks: its URDF and the chain's tip (None: the single leaf)."""

    name: str
    file: Path
    tip: Optional[str] = None


def arms() -> "list[Arm]":
    """Seven arms whose URDFs were written by other tools, and the three shipped ones."""
    erd = example_robot_data()
    return [
        Arm("erd-ur3", erd / "ur_description/urdf/ur3_robot.urdf", "tool0"),
        Arm("erd-ur5", erd / "ur_description/urdf/ur5_robot.urdf", "tool0"),
        Arm("erd-ur10", erd / "ur_description/urdf/ur10_robot.urdf", "tool0"),
        Arm("erd-panda", erd / "panda_description/urdf/panda.urdf", "panda_hand"),
        Arm("erd-kinova", erd / "kinova_description/robots/kinova.urdf", "j2s6s200_end_effector"),
        Arm("erd-xarm7", erd / "xarm_description/urdf/xarm7.urdf", "link_eef"),
        Arm("erd-z1", erd / "z1_description/urdf/z1.urdf", "link06"),
        Arm("industrial6", ROOT / "robots/industrial6.urdf"),
        Arm("ur5e", ROOT / "robots/ur5e.urdf"),
        Arm("panda", ROOT / "robots/panda.urdf"),
    ]


def _set_joint(q: np.ndarray, joint, value: float) -> None:
    """Joint `joint`'s position in Pinocchio's configuration vector (cos, sin for a
    continuous joint)."""
    if joint.nq == 2:
        q[joint.idx_q : joint.idx_q + 2] = (np.cos(value), np.sin(value))
    else:
        q[joint.idx_q] = value


class PinocchioArm:
    """Pinocchio's model of the chain tpj builds from the same URDF: every joint off the
    chain (gripper fingers) locked where tpj locks it; tpj's joint order."""

    def __init__(self, arm: Arm, robot: tpj.Robot) -> None:
        full = pin.buildModelFromUrdf(str(arm.file))
        chain = robot.joint_names
        branches = set(robot.branch_joints)
        reference = pin.neutral(full)
        locked = []
        for joint_id in range(1, full.njoints):
            name = full.names[joint_id]
            if name not in chain:
                position = robot.branch_position(name) if name in branches else 0.0
                _set_joint(reference, full.joints[joint_id], position)
                locked.append(joint_id)
        self.model = pin.buildReducedModel(full, locked, reference) if locked else full
        self.data = self.model.createData()
        self.joints = [self.model.joints[self.model.getJointId(name)] for name in chain]
        self.friction = robot.limits.friction
        if self.model.nv != len(chain):
            raise AssertionError(f"{arm.name}: Pinocchio has {self.model.nv} joints, tpj {len(chain)}")

    def _configuration(self, q: np.ndarray) -> np.ndarray:
        config = pin.neutral(self.model)
        for joint, value in zip(self.joints, q):
            _set_joint(config, joint, value)
        return config

    def _velocity(self, v: np.ndarray) -> np.ndarray:
        out = np.zeros(self.model.nv)
        for joint, value in zip(self.joints, v):
            out[joint.idx_v] = value
        return out

    def _to_tpj(self, v: np.ndarray) -> np.ndarray:
        return np.array([v[joint.idx_v] for joint in self.joints])

    def rnea(self, q, qd, qdd, friction: bool = True) -> np.ndarray:
        """Pinocchio's RNEA plus tpj's Coulomb friction F sign(qd), tpj's order."""
        tau = pin.rnea(self.model, self.data, self._configuration(q), self._velocity(qd), self._velocity(qdd))
        return self._to_tpj(tau) + (self.friction * np.sign(qd) if friction else 0.0)

    def crba(self, q) -> np.ndarray:
        """Pinocchio's CRBA (its upper triangle mirrored), tpj's order."""
        upper = pin.crba(self.model, self.data, self._configuration(q))
        full = np.triu(upper) + np.triu(upper, 1).T
        index = [joint.idx_v for joint in self.joints]
        return full[np.ix_(index, index)]


def random_states(robot: tpj.Robot, n: int, seed: int) -> "tuple[np.ndarray, np.ndarray, np.ndarray]":
    """`n` states within the joint range (or +-pi), at up to the velocity limit (or 3
    rad/s) and +-10 rad/s^2."""
    rng = np.random.default_rng(seed)
    limits = robot.limits
    lower = np.where(np.isfinite(limits.lower), limits.lower, -np.pi)
    upper = np.where(np.isfinite(limits.upper), limits.upper, np.pi)
    speed = np.where(np.isfinite(limits.velocity), limits.velocity, 3.0)
    q = rng.uniform(lower, upper, (n, robot.dof))
    qd = rng.uniform(-speed, speed, (n, robot.dof))
    qdd = rng.uniform(-10.0, 10.0, (n, robot.dof))
    return q, qd, qdd


def relative(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b| over the last axis, worst over the rest."""
    scale = np.max(np.abs(b), axis=-1)
    return float(np.max(np.max(np.abs(a - b), axis=-1) / np.maximum(scale, 1e-300)))


@dataclass(frozen=True)
class Dynamics:
    """Worst relative differences of tpj and Pinocchio over random states."""

    rnea: float
    crba: float
    states: int


def dynamics(arm: Arm, states: int = 200, seed: int = 1) -> Dynamics:
    robot = tpj.Robot.from_urdf(arm.file, tip=arm.tip)
    reference = PinocchioArm(arm, robot)
    q, qd, qdd = random_states(robot, states, seed)
    tau = robot.inverse_dynamics(q, qd, qdd)
    tau_pin = np.array([reference.rnea(*state) for state in zip(q, qd, qdd)])
    mass = robot.mass_matrix(q)
    mass_pin = np.array([reference.crba(qk) for qk in q])
    return Dynamics(relative(tau, tau_pin), relative(mass.reshape(states, -1), mass_pin.reshape(states, -1)), states)


@dataclass(frozen=True)
class Problem:
    """A planning problem on one arm: a clamped scipy spline through 4 waypoints (the
    joints at rest at both ends) and the limits."""

    robot: tpj.Robot
    pinocchio: PinocchioArm
    s: np.ndarray
    waypoints: np.ndarray
    spline: CubicSpline
    tau_max: np.ndarray
    qd_max: np.ndarray


def problem(arm: Arm, seed: int = 3) -> Problem:
    """Waypoints drawn within 40% of each joint's range about its middle (+-pi where the
    URDF gives none); the URDF's effort and velocity limits."""
    robot = tpj.Robot.from_urdf(arm.file, tip=arm.tip)
    limits = robot.limits
    lower = np.maximum(limits.lower, -np.pi)
    upper = np.minimum(limits.upper, np.pi)
    middle, half = (lower + upper) / 2, (upper - lower) / 2
    rng = np.random.default_rng(seed)
    waypoints = middle + 0.4 * half * rng.uniform(-1.0, 1.0, (4, robot.dof))
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1))])
    spline = CubicSpline(s, waypoints, bc_type="clamped")
    return Problem(robot, PinocchioArm(arm, robot), s, waypoints, spline, limits.effort, limits.velocity)


@dataclass(frozen=True)
class Planned:
    """A plan of a `Problem` sampled at 1 kHz, its torques by Pinocchio."""

    duration: float
    planning_time: float
    torque_ratio: float  # worst |tau| / tau_max
    interior_torque_ratio: float  # the same over the middle 90% of the duration
    torque_exceedances: int  # samples with a torque beyond its limit by more than 1e-6
    samples: int
    velocity_ratio: float  # worst |qd| / qd_max
    jerk_ratio: float  # worst servo-rate |qdd(t + dt) - qdd(t)| / dt / jerk_max

    @staticmethod
    def measure(p: Problem, duration: float, planning_time: float, t, q, qd, qdd) -> "Planned":
        tau = np.array([p.pinocchio.rnea(*state) for state in zip(q, qd, qdd)])
        ratio = np.max(np.abs(tau) / p.tau_max, axis=1)
        interior = (t >= 0.05 * duration) & (t <= 0.95 * duration)
        servo_jerk = np.abs(np.diff(qdd, axis=0)) / SERVO_DT
        return Planned(
            duration,
            planning_time,
            float(np.max(ratio)),
            float(np.max(ratio[interior])),
            int(np.sum(ratio > 1 + 1e-6)),
            len(t),
            float(np.max(np.abs(qd) / p.qd_max)),
            float(np.max(servo_jerk) / JERK_MAX),
        )


def plan(p: Problem, method: str) -> Planned:
    path = tpj.Path.from_ppoly(p.spline)
    start = time.perf_counter()
    trajectory = tpj.plan(
        p.robot, path, method, tau_max=p.tau_max, qd_max=p.qd_max, jerk_max=JERK_MAX, gridpoints=GRID_POINTS
    )
    elapsed = time.perf_counter() - start
    t, sample, _ = trajectory.sample_uniform(SERVO_DT)
    return Planned.measure(p, trajectory.duration, elapsed, t, sample.q, sample.qd, sample.qdd)


def toppra(p: Problem) -> Planned:
    """toppra 0.6's TOPPRA on the same spline and grid: joint velocity and torque
    (Pinocchio's RNEA, friction as toppra's `fs_coef`, collocation at the grid points),
    Seidel solver, constant acceleration between grid points; its output sampled at
    1 kHz."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    logging.getLogger("toppra").setLevel(logging.WARNING)
    path = ta.SplineInterpolator(p.s, p.waypoints, bc_type="clamped")

    def inverse_dynamics(q, v, a):
        return p.pinocchio.rnea(q, v, a, friction=False)

    velocity = constraint.JointVelocityConstraint(np.column_stack([-p.qd_max, p.qd_max]))
    torque = constraint.JointTorqueConstraint(
        inverse_dynamics, np.column_stack([-p.tau_max, p.tau_max]), p.pinocchio.friction
    )
    gridpoints = np.linspace(p.s[0], p.s[-1], GRID_POINTS)
    start = time.perf_counter()
    instance = algo.TOPPRA(
        [velocity, torque], path, gridpoints=gridpoints, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )
    trajectory = instance.compute_trajectory(0.0, 0.0)
    elapsed = time.perf_counter() - start
    if trajectory is None:
        raise AssertionError("toppra found no trajectory")
    duration = float(trajectory.duration)
    t = np.minimum(np.arange(int(np.ceil(duration / SERVO_DT)) + 1) * SERVO_DT, duration)
    return Planned.measure(p, duration, elapsed, t, trajectory(t), trajectory(t, 1), trajectory(t, 2))


def report(out: Path) -> None:
    """Runs every cross-check and writes the docs page's tables to `out`."""
    lines = [
        "# tpj against Pinocchio and toppra",
        "",
        "Generated by `python python/tests/crosscheck.py docs/python-crosscheck.md` "
        f"(in the test environment of `scripts/python-env`) on {datetime.date.today()}, "
        f"{platform.machine()} {platform.processor() or ''}, Python {platform.python_version()}, "
        f"Pinocchio {pin.__version__}, tpj {tpj.__version__}. The tests in `python/tests` assert on "
        "the same measurements.",
        "",
        "## Inverse dynamics and mass matrix",
        "",
        "200 random states per robot within the joint range, up to the velocity limit, "
        "+-10 rad/s^2. RNEA: max |tau_tpj - tau_pin| / max |tau_pin| per state (Pinocchio's "
        "RNEA plus tpj's Coulomb friction), worst state; CRBA: the same on M(q).",
        "",
        "| robot | joints | RNEA worst relative | CRBA worst relative |",
        "|---|---:|---:|---:|",
    ]
    for arm in arms():
        d = dynamics(arm)
        robot = tpj.Robot.from_urdf(arm.file, tip=arm.tip)
        lines.append(f"| {arm.name} | {robot.dof} | {d.rnea:.1e} | {d.crba:.1e} |")
    lines += [
        "",
        "## Plans sampled at 1 kHz, torques recomputed by Pinocchio",
        "",
        f"Per robot a clamped scipy `CubicSpline` through 4 random waypoints, N = {GRID_POINTS}, the "
        f"URDF's effort and velocity limits, jerk limit {JERK_MAX:g} rad/s^3. The ratios are the worst "
        "over every 1 kHz sample: |tau| / tau_max (tau by Pinocchio), |qd| / qd_max and the "
        "servo-rate jerk |qdd(t + 1 ms) - qdd(t)| / 1 ms / jerk_max. toppra 0.6: TOPPRA with "
        "Seidel, collocation, `ParametrizeConstAccel`, the same spline and grid.",
        "",
        "| robot | T tpj torque | T toppra / T tpj - 1 | tpj torque: tau ratio | toppra: tau ratio "
        "(middle 90%) | toppra: samples over | T tpj jerk | tpj jerk: tau ratio | tpj jerk: servo jerk "
        "ratio | toppra: servo jerk ratio |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for arm in arms():
        p = problem(arm)
        torque, jerk, peer = plan(p, "torque"), plan(p, "jerk"), toppra(p)
        lines.append(
            f"| {arm.name} | {torque.duration:.4f} s | {peer.duration / torque.duration - 1:+.3%} | "
            f"{torque.torque_ratio:.6f} | {peer.torque_ratio:.3f} ({peer.interior_torque_ratio:.3f}) | "
            f"{peer.torque_exceedances} / {peer.samples} | {jerk.duration:.4f} s | {jerk.torque_ratio:.6f} | "
            f"{jerk.jerk_ratio:.6f} | {peer.jerk_ratio:.0f} |"
        )
    out.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    report(Path(sys.argv[1]))
