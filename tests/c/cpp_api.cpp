// tpj.hpp over the whole C API, built twice (C++17 and C++20, -Werror with conversion
// warnings) against the installed library:
//  - every wrapper gives what the C call gives (bit for bit where the C call is the same);
//  - the physics: a payload equals a payload link in the URDF, gravity off leaves no
//    static torque, a ppoly path evaluates to its polynomial, the time law inverts, a
//    jerk-limited plan keeps its limits at every servo sample;
//  - options own their arrays: a PlanOptions copied out of a scope whose vectors are gone
//    plans with its own limits, and a vector of the wrong length is an Error naming it;
//  - handles are move-only and freed once; an execution on emulated drives completes,
//    records, and a stop from another thread is returned as an outcome, not thrown.
//
//   cpp_api_17 robots/ur5e.urdf robots/industrial6.urdf
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "tpj.hpp"

namespace {

int failures = 0;

void expect(bool ok, const std::string &what) {
    if (!ok) {
        std::fprintf(stderr, "FAILED: %s\n", what.c_str());
        ++failures;
    }
}

// `body` throws tpj::Error with `status` and a message containing `needle`.
template <class Body>
void expect_error(Body body, TpjStatus status, const std::string &needle, const std::string &what) {
    try {
        body();
        expect(false, what + ": no exception");
    } catch (const tpj::Error &e) {
        expect(e.status() == status && e.message().find(needle) != std::string::npos,
               what + ": got " + e.what() + ", expected " + tpj_status_name(status) + " with \"" + needle + "\"");
    }
}

bool close(double a, double b, double tol) { return std::fabs(a - b) <= tol * std::fmax(1.0, std::fabs(b)); }

std::string read(const std::string &file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

static_assert(!std::is_copy_constructible_v<tpj::Robot> && std::is_nothrow_move_constructible_v<tpj::Robot>);
static_assert(!std::is_copy_constructible_v<tpj::Trajectory> && !std::is_copy_constructible_v<tpj::Executor>);
static_assert(std::is_copy_constructible_v<tpj::PlanOptions>);

void robot_calls(const std::string &urdf) {
    tpj::Robot robot = tpj::Robot::load_urdf(urdf);
    const std::size_t n = robot.dof();
    const std::vector<std::string> names = robot.joint_names();
    expect(n == 6 && names.size() == 6 && names[0] == "shoulder_pan_joint" && names[5] == "wrist_3_joint",
           "UR5e joint names");
    expect(robot.base_link() == "base_link" && robot.tip_link() == "tool0", "base and tip links");
    expect(robot.branch_joints().empty(), "no branch joints");
    expect_error([&] { robot.set_branch_position("elbow_joint", 0.0); }, TPJ_ERR_INVALID_ARGUMENT,
                 "no side branches", "set_branch_position on a chain joint");

    const tpj::Limits limits = robot.limits();
    std::vector<double> lower(n), upper(n), velocity(n), effort(n), friction(n);
    tpj_robot_limits(robot.get(), lower.data(), upper.data(), velocity.data(), effort.data(), friction.data());
    expect(limits.lower == lower && limits.upper == upper && limits.velocity == velocity &&
               limits.effort == effort && limits.friction == friction,
           "limits() equals tpj_robot_limits");

    const std::vector<double> q{0.3, -1.1, 1.4, -0.7, 0.5, 0.2}, qd{0.5, -0.4, 0.3, 0.2, -0.6, 0.1},
        qdd{1.0, 2.0, -1.5, 0.5, 3.0, -2.0}, zero(n, 0.0);
    const std::vector<double> tau = robot.inverse_dynamics(q, qd, qdd);
    std::vector<double> raw(n);
    tpj_robot_inverse_dynamics(robot.get(), q.data(), qd.data(), qdd.data(), raw.data());
    expect(tau == raw, "inverse_dynamics equals the C call");
    std::vector<double> raw_mass(n * n);
    tpj_robot_mass_matrix(robot.get(), q.data(), raw_mass.data());
    expect(robot.mass_matrix(q) == raw_mass, "mass_matrix equals the C call");
    expect_error([&] { robot.inverse_dynamics(q, qd, std::vector<double>(5)); }, TPJ_ERR_INVALID_ARGUMENT,
                 "qdd has 5 values, expected 6", "a short qdd");

    // The same XML parsed from memory is the same robot.
    const std::string xml = read(urdf);
    const tpj::Robot parsed = tpj::Robot::parse_urdf(xml);
    expect(parsed.inverse_dynamics(q, qd, qdd) == tau, "parse_urdf equals load_urdf");

    // A payload equals a payload link on a fixed joint at the tip.
    const tpj::Payload payload{2.0, {0.0, 0.01, 0.06}, {0.01, 0.0, 0.001, 0.012, 0.0, 0.008}};
    robot.set_payload(payload);
    std::string with_link = xml;
    with_link.insert(with_link.rfind("</robot>"),
                     "<link name='payload'><inertial><origin xyz='0 0.01 0.06'/><mass value='2'/>"
                     "<inertia ixx='0.01' ixy='0' ixz='0.001' iyy='0.012' iyz='0' izz='0.008'/></inertial></link>"
                     "<joint name='payload_joint' type='fixed'><parent link='tool0'/><child link='payload'/>"
                     "</joint>");
    const std::vector<double> reference = tpj::Robot::parse_urdf(with_link, "", "tool0").inverse_dynamics(q, qd, qdd);
    const std::vector<double> loaded = robot.inverse_dynamics(q, qd, qdd);
    for (std::size_t j = 0; j < n; ++j)
        expect(close(loaded[j], reference[j], 1e-12), "payload joint " + std::to_string(j));
    robot.clear_payload();
    expect(robot.inverse_dynamics(q, qd, qdd) == tau, "clear_payload restores the bare arm");
    expect_error([&] { robot.set_payload({-1.0, {}, {}}); }, TPJ_ERR_INVALID_ARGUMENT, "mass", "negative mass");

    // Without gravity an arm at rest needs no torque.
    robot.set_gravity({0.0, 0.0, 0.0});
    for (double t : robot.inverse_dynamics(q, zero, zero)) expect(t == 0.0, "static torque without gravity");

    // Moving hands the handle over; the moved-from object owns nothing.
    tpj::Robot moved = std::move(robot);
    expect(robot.get() == nullptr && moved.get() != nullptr, "move");
    expect_error([&] { (void)robot.dof(); }, TPJ_ERR_NULL_POINTER, "robot", "a moved-from robot");
    expect_error([] { tpj::Robot::load_urdf("/nonexistent.urdf"); }, TPJ_ERR_IO, "/nonexistent.urdf",
                 "a missing file");
}

void branch_calls() {
    const std::string xml =
        "<robot name='g'><link name='base'/>"
        "<link name='a'><inertial><origin xyz='0.2 0 0'/><mass value='2'/>"
        "<inertia ixx='0.01' ixy='0' ixz='0' iyy='0.01' iyz='0' izz='0.01'/></inertial></link>"
        "<link name='finger'><inertial><origin xyz='0 0 0.03'/><mass value='0.3'/>"
        "<inertia ixx='1e-4' ixy='0' ixz='0' iyy='1e-4' iyz='0' izz='1e-4'/></inertial></link>"
        "<link name='tip'/>"
        "<joint name='j1' type='revolute'><axis xyz='0 1 0'/><limit lower='-3' upper='3' effort='50' velocity='2'/>"
        "<parent link='base'/><child link='a'/></joint>"
        "<joint name='tipj' type='fixed'><parent link='a'/><child link='tip'/><origin xyz='0.4 0 0'/></joint>"
        "<joint name='f' type='prismatic'><axis xyz='1 0 0'/><limit lower='-0.1' upper='0.1' effort='5' "
        "velocity='1'/><parent link='a'/><child link='finger'/><origin xyz='0.3 0 0'/></joint></robot>";
    tpj::Robot robot = tpj::Robot::parse_urdf(xml, "", "tip");
    expect(robot.branch_joints() == std::vector<std::string>{"f"} && robot.branch_position("f") == 0.0,
           "one branch joint at 0");
    // Gravity torque at q = 0 (arm horizontal, axis y): (2 * 0.2 + 0.3 * (0.3 + f)) * 9.81.
    const std::vector<double> zero{0.0};
    robot.set_branch_position("f", 0.1);
    const double expected = (2.0 * 0.2 + 0.3 * 0.4) * 9.81;
    const double tau = robot.inverse_dynamics(zero, zero, zero)[0];
    expect(close(std::fabs(tau), expected, 1e-12), "finger lumped at 0.1 m: " + std::to_string(tau));
    expect_error([&] { robot.set_branch_position("f", 0.2); }, TPJ_ERR_INVALID_ARGUMENT, "outside the limits",
                 "a finger beyond its limit");
}

void path_calls(std::size_t n) {
    // Joint j: q = (j + 1) (s^3 / 6) - s on [0, 1] and its continuation on [1, 2]: one
    // cubic written as two segments (PPoly layout, highest power first).
    const std::vector<double> breaks{0.0, 1.0, 2.0};
    std::vector<double> coeffs(4 * 2 * n);
    for (std::size_t j = 0; j < n; ++j) {
        const double a = static_cast<double>(j + 1) / 6.0;
        const double at1[4] = {a, 3.0 * a, 3.0 * a - 1.0, a - 1.0};  // expanded about s = 1
        const double at0[4] = {a, 0.0, -1.0, 0.0};
        for (std::size_t m = 0; m < 4; ++m) {
            coeffs[(m * 2 + 0) * n + j] = at0[m];
            coeffs[(m * 2 + 1) * n + j] = at1[m];
        }
    }
    const tpj::Path path = tpj::Path::from_ppoly(breaks, coeffs, 3, n);
    expect(path.dof() == n && path.domain() == std::make_pair(0.0, 2.0), "ppoly dof and domain");
    const double s = 1.3;
    const tpj::PathPoint p = path.eval(s);
    for (std::size_t j = 0; j < n; ++j) {
        const double a = static_cast<double>(j + 1) / 6.0;
        expect(close(p.q[j], a * s * s * s - s, 1e-14) && close(p.dq[j], 3.0 * a * s * s - 1.0, 1e-14) &&
                   close(p.ddq[j], 6.0 * a * s, 1e-14) && close(p.dddq[j], 6.0 * a, 1e-14),
               "ppoly eval joint " + std::to_string(j));
    }
    expect(!p.clamped && path.eval(5.0).clamped, "eval clamps outside the domain");
    expect_error([&] { tpj::Path::from_ppoly(breaks, std::vector<double>(7), 3, n); }, TPJ_ERR_INVALID_ARGUMENT,
                 "coeffs has 7 values", "a short coeffs");
    expect_error([&] { tpj::Path::from_waypoints(std::vector<double>(7), n); }, TPJ_ERR_INVALID_ARGUMENT,
                 "not a multiple of dof", "ragged waypoints");
}

// Options built in a scope whose own vectors are gone when they are used.
tpj::PlanOptions jerk_options(std::size_t n, double jerk) {
    std::vector<double> limit(n, jerk);
    tpj::PlanOptions options;
    options.method = TPJ_METHOD_JERK;
    options.jerk_max = limit;
    limit.assign(n, 1e9);  // the options hold their own copy
    return options;
}

void plan_calls(const std::string &urdf, const std::vector<double> &waypoints) {
    const tpj::Robot robot = tpj::Robot::load_urdf(urdf);
    const std::size_t n = robot.dof();
    const tpj::Path path = tpj::Path::from_waypoints(waypoints, n);
    const tpj::PlanOptions defaults;
    TpjPlanOptions c;
    tpj_plan_options_default(&c);
    expect(defaults.method == c.method && defaults.grid_points == c.grid_points &&
               defaults.servo_period == c.servo_period && defaults.check_position_limits,
           "PlanOptions takes the library's defaults");

    tpj::PlanOptions options = jerk_options(n, 200.0);
    const tpj::PlanOptions copy = options;
    options.jerk_max.assign(n, 50.0);
    const tpj::Trajectory traj = tpj::plan(robot, path, copy);
    const tpj::Trajectory slower = tpj::plan(robot, path, options);
    const double duration = traj.duration();
    expect(slower.duration() > duration, "a lower jerk limit makes a slower plan");

    tpj::StatsOptions limits;
    limits.jerk_max = copy.jerk_max;
    const tpj::Stats stats = traj.stats(limits);
    expect(stats.duration == duration && stats.samples > 100 && stats.planning_time > 0.0, "stats header");
    const TpjPlanReport report = traj.plan_report();
    expect(report.total_time == stats.planning_time && report.guide != TPJ_GUIDE_NONE &&
               report.guides_tried >= 1 && report.integration_steps > 0 && report.slowdown == 1.0,
           "the plan report of a jerk-limited plan");
    for (std::size_t j = 0; j < n; ++j)
        expect(stats.jerk_fraction[j] <= 1.0 + 1e-6 && stats.tau_fraction[j] <= 1.0 + 1e-6 &&
                   stats.qd_fraction[j] <= 1.0 + 1e-6,
               "limits at every servo sample, joint " + std::to_string(j));
    expect(std::fabs(*std::max_element(stats.jerk_fraction.begin(), stats.jerk_fraction.end()) - 1.0) < 0.05,
           "the jerk limit is reached (near-optimal)");

    tpj::PlanOptions bad;
    bad.tau_max.assign(n - 1, 100.0);
    expect_error([&] { tpj::plan(robot, path, bad); }, TPJ_ERR_INVALID_ARGUMENT,
                 "PlanOptions::tau_max has " + std::to_string(n - 1) + " values", "a short tau_max");
    tpj::PlanOptions no_jerk;
    no_jerk.method = TPJ_METHOD_JERK;
    expect_error([&] { tpj::plan(robot, path, no_jerk); }, TPJ_ERR_INVALID_ARGUMENT, "jerk_max",
                 "the jerk method without a jerk limit");

    // Sampling: the wrappers give the C calls' values; sample_n equals single samples.
    const double t = 0.37 * duration;
    const tpj::State state = traj.sample(t);
    std::vector<double> q(n), qd(n), qdd(n), qddd(n), tau(n);
    tpj_trajectory_sample(traj.get(), t, q.data(), qd.data(), qdd.data(), qddd.data());
    tpj_trajectory_torque(traj.get(), t, tau.data());
    expect(state.q == q && state.qd == qd && state.qdd == qdd && state.qddd == qddd && !state.clamped,
           "sample equals the C call");
    expect(traj.torque(t) == tau, "torque equals the C call");
    const tpj::State after = traj.sample(duration + 1.0);
    for (std::size_t j = 0; j < n; ++j)
        expect(after.clamped && after.qd[j] == 0.0 && after.qdd[j] == 0.0 && after.qddd[j] == 0.0,
               "at rest after T");
    const tpj::Samples batch = traj.sample_n(0.0, 1e-3, 50);
    for (std::size_t i = 0; i < 50; ++i) {
        const double ti = static_cast<double>(i) * 1e-3;
        const tpj::State one = traj.sample(ti);
        const std::vector<double> one_tau = traj.torque(ti);
        for (std::size_t j = 0; j < n; ++j)
            expect(batch.q[i * n + j] == one.q[j] && batch.qddd[i * n + j] == one.qddd[j] &&
                       batch.tau[i * n + j] == one_tau[j],
                   "sample_n row " + std::to_string(i));
    }
    expect(traj.sample_n(0.0, 1e-3, 3, false).tau.empty(), "sample_n without torques");

    const tpj::PathState law = traj.path_state(t);
    expect(law.sdot > 0.0 && close(traj.time_at(law.s), t, 1e-9), "time_at inverts s(t)");
    expect(traj.time_at(-1.0) == 0.0 && traj.time_at(1e9) == duration, "time_at clamps");
    expect_error([&] { traj.time_at(std::nan("")); }, TPJ_ERR_INVALID_ARGUMENT, "s", "time_at(NaN)");
}

void executor_calls(const std::string &urdf, const std::vector<double> &waypoints) {
    const tpj::Robot robot = tpj::Robot::load_urdf(urdf);
    const std::size_t n = robot.dof();
    const tpj::Trajectory traj = tpj::plan(robot, tpj::Path::from_waypoints(waypoints, n));
    // The emulated drives power up at the trajectory's start.
    const tpj::State start = traj.sample(0.0);
    std::string sim = "sim:" + std::to_string(n) + "?";
    for (std::size_t j = 0; j < n; ++j)
        sim += (j ? "&offset=" : "offset=") + std::to_string(j) + ":" + std::to_string(start.q[j]);
    tpj::ExecutorConfig config;
    config.settings.settle_time = 0.05;
    config.settings.overrun_budget = UINT32_MAX;  // a shared machine: not what this is about
    config.settings.overrun_run = UINT32_MAX;
    config.settings.lost_frame_budget = 1000;
    for (uint32_t j = 0; j < n; ++j) config.joints.push_back(tpj::joint_drive(j));
    config.joints[2].following_error_limit = 0.1;

    const tpj::Executor executor = tpj::Executor::open(sim, config);
    const std::size_t cycles = static_cast<std::size_t>(traj.duration() * 1000.0) + 200;
    const tpj::Execution done = executor.execute(traj, cycles);
    expect(done.completed() && done.report.stop_status == TPJ_OK, "execution completed: " + done.message);
    const tpj::Recording &r = done.recording;
    expect(r.cycles > 0 && r.time.size() == r.cycles && r.actual_position.size() == r.cycles * n,
           "recording sized to the cycles run");
    const tpj::State end = traj.sample(traj.duration());
    for (std::size_t j = 0; j < n; ++j)
        expect(std::fabs(r.actual_position[(r.cycles - 1) * n + j] - end.q[j]) < 1e-3,
               "the drives end where the trajectory ends, joint " + std::to_string(j));

    // A stop from another thread is an outcome with its status, not an exception.
    std::thread stopper([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        executor.stop();
    });
    std::vector<double> reversed(waypoints.end() - static_cast<std::ptrdiff_t>(n), waypoints.end());
    reversed.insert(reversed.end(), waypoints.begin(), waypoints.begin() + static_cast<std::ptrdiff_t>(n));
    const tpj::Trajectory back = tpj::plan(robot, tpj::Path::from_waypoints(reversed, n));
    const tpj::Execution stopped = executor.execute(back);
    stopper.join();
    expect(stopped.status == TPJ_ERR_STOPPED && stopped.report.stop_status == TPJ_ERR_STOPPED &&
               !stopped.message.empty(),
           std::string("stopped: ") + tpj_status_name(stopped.status) + " " + stopped.message);
    expect_error([] { tpj::Executor::open("sim:0"); }, TPJ_ERR_INVALID_ARGUMENT, "sim:0", "sim:0");
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: %s UR5E_URDF INDUSTRIAL6_URDF\n", argv[0]);
        return 2;
    }
    try {
        tpj::check_version();
        robot_calls(argv[1]);
        branch_calls();
        path_calls(6);
        plan_calls(argv[1], {0.0, -1.2, 1.0, -1.4, -1.5, 0.0, 1.2, -0.6, 0.4, -1.0, -1.2, 0.8});
        // The first two rows of industrial6_short.csv.
        executor_calls(argv[2], {0.0, 0.6, -0.9, 0.0, 0.6, 0.0, 0.5, 0.8, -1.15, 0.3, 0.8, 0.4});
    } catch (const std::exception &e) {
        std::fprintf(stderr, "unexpected exception: %s\n", e.what());
        return 1;
    }
    if (failures) std::fprintf(stderr, "%d checks failed\n", failures);
    else std::printf("tpj.hpp (C++%ld): every wrapper agrees with the C API and the physics\n", __cplusplus / 100 % 100);
    return failures ? 1 : 0;
}
