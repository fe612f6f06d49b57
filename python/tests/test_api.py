"""The Python API on the shipped robots: shapes, the identities that tie its parts
together (a trajectory is its path at its time law; its torque is the robot's RNEA of its
state), exact ppoly paths, errors that name what is wrong, and the GIL released while
planning."""

import threading
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import CubicSpline, PPoly

import tpj

ROBOTS = Path(__file__).resolve().parents[2] / "robots"
UR5E = ROBOTS / "ur5e.urdf"
WAYPOINTS = np.array(
    [
        [0.0, -1.2, 1.0, -1.4, -1.5, 0.0],
        [0.8, -1.0, 1.4, -1.9, -1.2, 0.5],
        [1.4, -1.6, 0.9, -1.0, -1.6, 1.0],
    ]
)
JERK_MAX = 250.0


@pytest.fixture(scope="module")
def robot():
    return tpj.Robot.from_urdf(UR5E)


@pytest.fixture(scope="module")
def spline():
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(WAYPOINTS, axis=0), axis=1))])
    return CubicSpline(s, WAYPOINTS, bc_type="clamped")


@pytest.fixture(scope="module")
def jerk_plan(robot, spline):
    return tpj.plan(robot, tpj.Path.from_ppoly(spline), "jerk", jerk_max=JERK_MAX)


def test_robot_from_a_file_and_from_xml_is_the_same_robot(robot):
    parsed = tpj.Robot.from_urdf(UR5E.read_text())
    assert parsed.joint_names == robot.joint_names == [
        "shoulder_pan_joint",
        "shoulder_lift_joint",
        "elbow_joint",
        "wrist_1_joint",
        "wrist_2_joint",
        "wrist_3_joint",
    ]
    assert (robot.base_link, robot.tip_link) == ("base_link", "tool0")
    np.testing.assert_array_equal(robot.limits.effort, [150, 150, 150, 28, 28, 28])
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-2, 2, (5, 6)) for _ in range(3))
    np.testing.assert_array_equal(parsed.inverse_dynamics(q, qd, qdd), robot.inverse_dynamics(q, qd, qdd))


def test_inverse_dynamics_of_many_states_equals_one_at_a_time(robot):
    rng = np.random.default_rng(1)
    q, qd, qdd = (rng.uniform(-2, 2, (7, 6)) for _ in range(3))
    many = robot.inverse_dynamics(q, qd, qdd)
    assert many.shape == (7, 6)
    for k in range(7):
        np.testing.assert_array_equal(robot.inverse_dynamics(q[k], qd[k], qdd[k]), many[k])


def test_mass_matrix_is_the_acceleration_part_of_the_inverse_dynamics(robot):
    q = np.array([0.3, -1.1, 1.4, -0.7, 0.5, 0.2])
    m = robot.mass_matrix(q)
    zero = np.zeros(6)
    columns = np.array([robot.inverse_dynamics(q, zero, e) for e in np.eye(6)]).T
    np.testing.assert_allclose(m, columns - robot.inverse_dynamics(q, zero, zero)[:, None], atol=1e-12)
    np.testing.assert_allclose(m, m.T, atol=1e-14)
    assert np.all(np.linalg.eigvalsh(m) > 0)


@pytest.mark.parametrize("bc_type", ["clamped", "natural", "not-a-knot"])
def test_a_scipy_spline_is_planned_on_exactly(bc_type):
    s = np.array([0.0, 0.7, 1.5, 2.1])
    waypoints = np.vstack([WAYPOINTS, WAYPOINTS[0] + 0.3])
    spline = CubicSpline(s, waypoints, bc_type=bc_type)
    path = tpj.Path.from_ppoly(spline)
    assert path.domain == (0.0, 2.1)
    points = np.linspace(0.0, 2.1, 37)
    got = path.eval(points)
    for order, values in enumerate(got):
        np.testing.assert_allclose(values, spline(points, order), rtol=1e-12, atol=1e-12)


def test_a_ppoly_of_one_joint_is_a_path_of_one_joint():
    line = PPoly(np.array([[1.0, 1.0], [0.0, 1.0]]), np.array([0.0, 1.0, 2.0]))
    assert tpj.Path.from_ppoly(line).dof == 1


def test_waypoint_paths_pass_through_their_waypoints():
    path = tpj.Path.from_waypoints(WAYPOINTS)
    start, end = path.domain
    np.testing.assert_allclose(path.eval(start).q, WAYPOINTS[0], atol=1e-12)
    np.testing.assert_allclose(path.eval(end).q, WAYPOINTS[-1], atol=1e-12)


def test_the_trajectory_is_its_path_at_its_time_law(robot, spline, jerk_plan):
    path = tpj.Path.from_ppoly(spline)
    t = np.linspace(0.0, jerk_plan.duration, 101)
    sample, state = jerk_plan.sample(t), jerk_plan.path_state(t)
    point = path.eval(state.s)
    np.testing.assert_allclose(sample.q, point.q, atol=1e-12)
    np.testing.assert_allclose(sample.qd, point.dq * state.sdot[:, None], atol=1e-9)
    np.testing.assert_allclose(
        sample.qdd, point.ddq * state.sdot[:, None] ** 2 + point.dq * state.sddot[:, None], atol=1e-7
    )
    assert np.all(np.diff(state.s) >= 0) and state.s[0] == 0.0 and state.s[-1] == pytest.approx(spline.x[-1])
    np.testing.assert_allclose(jerk_plan.time_at(state.s[1:-1]), t[1:-1], atol=1e-6)


def test_the_torque_is_the_robots_rnea_of_the_state(robot, jerk_plan):
    t, sample, tau = jerk_plan.sample_uniform(0.001)
    assert t[0] == 0.0 and t[-1] >= jerk_plan.duration and sample.q.shape == (len(t), 6)
    np.testing.assert_allclose(tau, robot.inverse_dynamics(sample.q, sample.qd, sample.qdd), rtol=1e-12, atol=1e-9)
    np.testing.assert_array_equal(jerk_plan.torque(t[:50]), tau[:50])
    np.testing.assert_array_equal(jerk_plan.sample(t[:50]).qddd, sample.qddd[:50])


def test_every_method_keeps_its_limits_and_jerk_costs_time(robot, spline):
    path = tpj.Path.from_ppoly(spline)
    plans = {m: tpj.plan(robot, path, m, jerk_max=JERK_MAX) for m in tpj.METHODS}
    # The jerk limit costs time; the convex reference is optimal on its grid only, and its
    # tracked result may come out longer than the fast method's.
    assert plans["torque"].duration < min(plans["jerk"].duration, plans["jerk-convex"].duration)
    for method in ("jerk", "jerk-convex"):
        stats = plans[method].stats()
        assert stats.samples == int(np.ceil(plans[method].duration / 0.001 - 1e-9)) + 1
        assert np.all(stats.tau_fraction <= 1 + 1e-6) and np.all(stats.qd_fraction <= 1 + 1e-6)
        assert np.all(stats.jerk_fraction <= 1 + 1e-6)
        assert np.all(stats.servo_jerk_abs <= JERK_MAX * (1 + 1e-6))
    assert plans["torque"].plan_report().guide == "none"
    report = plans["jerk"].plan_report()
    assert report.guide in ("baseline", "coarse-convex", "opened") and report.total_time > 0
    assert report.slowdown == 1.0


def test_stats_use_the_limits_the_plan_used(robot, spline):
    path = tpj.Path.from_ppoly(spline)
    tau_max = 0.5 * robot.limits.effort
    trajectory = tpj.plan(robot, path, tau_max=tau_max, qd_max=1.0)
    stats = trajectory.stats()
    assert 0.99 < stats.tau_fraction.max() <= 1 + 1e-4
    assert 0.99 < stats.qd_fraction.max() <= 1 + 1e-4
    np.testing.assert_allclose(trajectory.stats(tau_max=robot.limits.effort).tau_fraction, stats.tau_fraction / 2)


def test_errors_carry_the_status_and_name_what_is_wrong(robot, spline):
    path = tpj.Path.from_ppoly(spline)
    with pytest.raises(tpj.InvalidArgumentError, match="jerk_max") as error:
        tpj.plan(robot, path, "jerk")
    assert (error.value.status, error.value.status_name) == (3, "TPJ_ERR_INVALID_ARGUMENT")
    with pytest.raises(tpj.InfeasibleError, match=r"grid point \d+.*joint 1") as error:
        tpj.plan(robot, path, tau_max=1.0)
    assert error.value.status_name == "TPJ_ERR_INFEASIBLE"
    with pytest.raises(tpj.InvalidArgumentError, match=r"tau_max\[2\]"):
        tpj.plan(robot, path, tau_max=[150, 150, np.nan, 28, 28, 28])
    with pytest.raises(tpj.InvalidArgumentError, match=r"qd_max has shape \(5,\)"):
        tpj.plan(robot, path, qd_max=np.ones(5))
    with pytest.raises(tpj.InvalidArgumentError, match="method 'fast' is unknown"):
        tpj.plan(robot, path, "fast")
    with pytest.raises(tpj.UnknownLinkError, match="no_such_link"):
        tpj.Robot.from_urdf(UR5E, tip="no_such_link")
    with pytest.raises(tpj.UrdfError):
        tpj.Robot.from_urdf("<robot name='r'><link name='a'/></robot>")
    with pytest.raises(tpj.TpjIOError, match="missing.urdf"):
        tpj.Robot.from_urdf(ROBOTS / "missing.urdf")
    with pytest.raises(tpj.PathError, match="2"):
        tpj.Path.from_waypoints(np.vstack([WAYPOINTS, WAYPOINTS[-1]]))
    corner = PPoly(np.array([[1.0, -1.0], [0.0, 1.0]]), np.array([0.0, 1.0, 2.0]))
    with pytest.raises(tpj.PathError, match=r"breaks\[1\]"):
        tpj.Path.from_ppoly(corner)
    with pytest.raises(tpj.InvalidArgumentError, match=r"q has shape \(5,\)"):
        robot.inverse_dynamics(np.zeros(5), np.zeros(6), np.zeros(6))
    assert isinstance(error.value, tpj.TpjError)


def test_planning_releases_the_gil(robot, spline):
    """A Python thread keeps running while another one plans: the GIL is released inside
    libtpj. Compared with how far the same loop gets alone, in the same run."""
    path = tpj.Path.from_ppoly(spline)

    def spin(seconds):
        count, end = 0, time.perf_counter() + seconds
        while time.perf_counter() < end:
            count += 1
        return count

    alone_per_second = spin(0.05) / 0.05
    done, inside = threading.Event(), {}

    def worker():
        start = time.perf_counter()
        tpj.plan(robot, path, "jerk-convex", jerk_max=JERK_MAX)
        inside["seconds"] = time.perf_counter() - start
        done.set()

    thread = threading.Thread(target=worker)
    thread.start()
    count = 0
    while not done.is_set():
        count += 1
    thread.join()
    # Holding the GIL, a plan lets the loop run for at most a switch interval (5 ms).
    ran = count / alone_per_second
    assert ran > 0.05 + 0.25 * inside["seconds"], f"the loop ran {ran:.3f} s of a {inside['seconds']:.3f} s plan"
