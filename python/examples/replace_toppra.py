"""Replacing a toppra stage with tpj: the same scipy spline, the same limits, side by side.

A typical toppra pipeline parametrizes a joint-space `CubicSpline` under joint velocity
and torque limits. tpj takes the same spline object and the same limits; with a jerk
limit it also bounds the jerk at every servo sample, which removes the torque steps of a
time-optimal (bang-bang) profile. The plot shows joint 2's torque and jerk of both, and
the printout what each does at 1 kHz.

    python python/examples/replace_toppra.py [--plot replace_toppra.png]

Needs toppra, Pinocchio (only to give toppra the same inverse dynamics) and matplotlib.
"""

import argparse
import logging
from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicSpline

import tpj

URDF = Path(__file__).resolve().parents[2] / "robots" / "ur5e.urdf"
WAYPOINTS = np.array(
    [
        [0.0, -1.6, 1.4, -1.4, -1.6, 0.0],
        [0.9, -1.2, 1.9, -2.2, -1.2, 0.6],
        [1.6, -1.9, 1.1, -0.9, -1.8, 1.2],
        [2.2, -1.4, 1.6, -1.7, -1.4, 0.4],
    ]
)
GRID_POINTS = 500
JERK_MAX = 250.0  # rad/s^3


def with_toppra(spline_s, waypoints, tau_max, qd_max, friction, model):
    """The toppra stage as it is usually written: TOPPRA with velocity and torque limits."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    data = model.createData()
    path = ta.SplineInterpolator(spline_s, waypoints, bc_type="clamped")
    torque = constraint.JointTorqueConstraint(
        lambda q, v, a: pin.rnea(model, data, q, v, a), np.column_stack([-tau_max, tau_max]), friction
    )
    velocity = constraint.JointVelocityConstraint(np.column_stack([-qd_max, qd_max]))
    instance = algo.TOPPRA(
        [velocity, torque],
        path,
        gridpoints=np.linspace(spline_s[0], spline_s[-1], GRID_POINTS),
        solver_wrapper="seidel",
        parametrizer="ParametrizeConstAccel",
    )
    trajectory = instance.compute_trajectory(0.0, 0.0)
    t = np.minimum(np.arange(int(np.ceil(trajectory.duration / 1e-3)) + 1) * 1e-3, trajectory.duration)
    q, qd, qdd = trajectory(t), trajectory(t, 1), trajectory(t, 2)
    tau = np.array([pin.rnea(model, data, *state) for state in zip(q, qd, qdd)]) + friction * np.sign(qd)
    return trajectory.duration, t, qdd, tau


def with_tpj(spline, tau_max, qd_max, method):
    """The same stage with tpj: the spline object itself, the same limits."""
    robot = tpj.Robot.from_urdf(URDF)
    trajectory = tpj.plan(
        robot,
        tpj.Path.from_ppoly(spline),
        method,
        tau_max=tau_max,
        qd_max=qd_max,
        jerk_max=JERK_MAX,
        gridpoints=GRID_POINTS,
    )
    t, sample, tau = trajectory.sample_uniform(1e-3)
    return trajectory.duration, t, sample.qdd, tau


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--plot", type=Path, help="write the comparison plot (PNG) here")
    args = parser.parse_args()
    logging.getLogger("toppra").setLevel(logging.WARNING)

    robot = tpj.Robot.from_urdf(URDF)
    limits = robot.limits
    tau_max, qd_max = limits.effort, limits.velocity
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(WAYPOINTS, axis=0), axis=1))])
    spline = CubicSpline(s, WAYPOINTS, bc_type="clamped")
    model = pin.buildModelFromUrdf(str(URDF))

    results = {
        "toppra": with_toppra(s, WAYPOINTS, tau_max, qd_max, limits.friction, model),
        "tpj torque": with_tpj(spline, tau_max, qd_max, "torque"),
        "tpj jerk": with_tpj(spline, tau_max, qd_max, "jerk"),
    }
    print(f"{'planner':<12} {'T, s':>8} {'max |tau|/limit':>16} {'max servo jerk, rad/s^3':>24}")
    for name, (duration, t, qdd, tau) in results.items():
        servo_jerk = np.abs(np.diff(qdd, axis=0)).max() / 1e-3
        print(f"{name:<12} {duration:8.4f} {np.max(np.abs(tau) / tau_max):16.4f} {servo_jerk:24.0f}")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        joint = 1
        fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        for name, (duration, t, qdd, tau) in results.items():
            top.plot(t, tau[:, joint], label=f"{name} ({duration:.3f} s)")
            bottom.plot(t[1:], np.diff(qdd[:, joint]) / 1e-3, label=name)
        for limit in (tau_max[joint], -tau_max[joint]):
            top.axhline(limit, color="k", linestyle=":", linewidth=1)
        for limit in (JERK_MAX, -JERK_MAX):
            bottom.axhline(limit, color="k", linestyle=":", linewidth=1)
        top.set_ylabel(f"torque, joint {joint + 1}, N*m")
        bottom.set_ylabel(f"servo-rate jerk, joint {joint + 1}, rad/s^3")
        bottom.set_ylim(-4 * JERK_MAX, 4 * JERK_MAX)
        bottom.set_xlabel("t, s")
        top.legend()
        top.set_title("UR5e, clamped cubic spline, same limits: toppra and tpj")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"plot: {args.plot}")


if __name__ == "__main__":
    main()
