// 04: tpj as a drop-in for the time-parameterization (TOPP) stage of an existing motion
// pipeline. The stage keeps the usual interface: a joint path as waypoints
// (std::vector<Eigen::VectorXd>) and per-joint velocity, acceleration and torque limits in,
// time-stamped points with the fields of ROS's trajectory_msgs/JointTrajectoryPoint
// (positions, velocities, accelerations, effort, time_from_start) out, sampled at a fixed
// period. Giving it jerk limits as well switches tpj from the torque-limited time-optimal
// method (TPJ_METHOD_TORQUE: bang-bang torque, the acceleration jumps) to the torque- and
// jerk-limited one (TPJ_METHOD_JERK), with nothing else changed for the caller.
//
// main() plans one shipped path both ways and prints the duration, the number of points
// and the peak |jerk| of each joint computed from the points by finite differences, then
// checks its own output: every point within the limits (with jerk limits also the finite-
// difference jerk), time stamps increasing from 0, the first and last points at the path's
// ends, the last one at rest (zero velocity; with jerk limits also zero acceleration). It
// exits non-zero if a check fails.
//
//   04_replace_topp_stage [robot.urdf path.csv]
//
// e.g. 04_replace_topp_stage robots/ur5e.urdf robots/paths/ur5e_pick.csv (default:
// robots/industrial6.urdf robots/paths/industrial6_pick.csv, from the source tree).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "tpj.hpp"
#include "robots_dir.h"
#include "waypoints_csv.h"

// The fields of trajectory_msgs/JointTrajectoryPoint (ROS 1 and ROS 2), without ROS:
// copy them into the message one to one.
struct JointTrajectoryPoint {
    std::vector<double> positions;      // rad
    std::vector<double> velocities;     // rad/s
    std::vector<double> accelerations;  // rad/s^2
    std::vector<double> effort;         // N*m, by inverse dynamics (gravity and friction included)
    double time_from_start = 0.0;       // s (ROS: builtin_interfaces/Duration)
};

// Per-joint limits of the stage, all > 0 and symmetric (-limit .. +limit).
struct JointLimits {
    Eigen::VectorXd velocity;             // rad/s
    Eigen::VectorXd acceleration;         // rad/s^2
    Eigen::VectorXd torque;               // N*m
    std::optional<Eigen::VectorXd> jerk;  // rad/s^3; set: jerk-limited planning
};

// The TOPP stage. Time-parameterizes the path through `waypoints` (a C^4 quintic spline,
// from rest to rest) on `robot` within `limits`, and returns it sampled every `period`
// seconds from 0 to its duration T: points at 0, period, 2 period, ..., and one at T (the
// last interval may be shorter). Throws tpj::Error when tpj cannot plan (e.g.
// TPJ_ERR_INFEASIBLE, with the grid point and joint in the message) and
// std::invalid_argument on inconsistent sizes.
std::vector<JointTrajectoryPoint> time_parameterize(const tpj::Robot &robot,
                                                    const std::vector<Eigen::VectorXd> &waypoints,
                                                    const JointLimits &limits, double period) {
    const std::size_t dof = robot.dof();
    const auto n = static_cast<Eigen::Index>(dof);
    if (limits.velocity.size() != n || limits.acceleration.size() != n || limits.torque.size() != n ||
        (limits.jerk && limits.jerk->size() != n))
        throw std::invalid_argument("time_parameterize: every limit needs one value per joint");
    if (!(period > 0.0)) throw std::invalid_argument("time_parameterize: the period must be > 0");
    std::vector<double> rows;  // row-major, as tpj_path_from_waypoints takes them
    rows.reserve(waypoints.size() * dof);
    for (const Eigen::VectorXd &w : waypoints) {
        if (w.size() != n) throw std::invalid_argument("time_parameterize: a waypoint has the wrong number of joints");
        rows.insert(rows.end(), w.data(), w.data() + w.size());
    }
    const tpj::Path path = tpj::Path::from_waypoints(rows, dof);

    auto values = [](const Eigen::VectorXd &v) { return std::vector<double>(v.data(), v.data() + v.size()); };
    tpj::PlanOptions options;  // owns copies of the limits
    options.tau_max = values(limits.torque);  // tau_min empty: -tau_max
    options.qd_max = values(limits.velocity);
    options.qdd_max = values(limits.acceleration);
    if (limits.jerk) {
        options.method = TPJ_METHOD_JERK;
        options.jerk_max = values(*limits.jerk);
        options.servo_period = std::min(period, options.servo_period);  // verified at least at the output rate
    } else {
        options.method = TPJ_METHOD_TORQUE;
    }
    const tpj::Trajectory traj = tpj::plan(robot, path, options);
    const double duration = traj.duration();

    const long intervals = std::max(1L, static_cast<long>(std::ceil(duration / period - 1e-9)));
    std::vector<JointTrajectoryPoint> points(static_cast<std::size_t>(intervals) + 1);
    for (long k = 0; k <= intervals; ++k) {
        JointTrajectoryPoint &p = points[static_cast<std::size_t>(k)];
        p.time_from_start = k < intervals ? static_cast<double>(k) * period : duration;
        p.positions.resize(dof);
        p.velocities.resize(dof);
        p.accelerations.resize(dof);
        p.effort.resize(dof);
        tpj::check(tpj_trajectory_sample(traj.get(), p.time_from_start, p.positions.data(), p.velocities.data(),
                                         p.accelerations.data(), nullptr),
                   "tpj_trajectory_sample");
        tpj::check(tpj_trajectory_torque(traj.get(), p.time_from_start, p.effort.data()), "tpj_trajectory_torque");
    }
    return points;
}

namespace {

using Eigen::VectorXd;

VectorXd as_vector(const std::vector<double> &v) {
    return Eigen::Map<const VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// Peak |jerk| of each joint by finite differences of the accelerations of the points.
VectorXd peak_jerk(const std::vector<JointTrajectoryPoint> &points) {
    VectorXd peak = VectorXd::Zero(static_cast<Eigen::Index>(points.front().positions.size()));
    for (std::size_t k = 1; k < points.size(); ++k) {
        const double h = points[k].time_from_start - points[k - 1].time_from_start;
        const VectorXd step = as_vector(points[k].accelerations) - as_vector(points[k - 1].accelerations);
        peak = peak.cwiseMax((step / h).cwiseAbs());
    }
    return peak;
}

// The stage's output checked against its input. Returns the number of failed checks
// (each printed with the time and joint).
int verify(const char *name, const std::vector<JointTrajectoryPoint> &points,
           const std::vector<Eigen::VectorXd> &waypoints, const JointLimits &limits, double tolerance) {
    int failures = 0;
    auto fail = [&](double t, Eigen::Index j, const char *what, double value, double limit) {
        if (failures++ < 10)
            std::fprintf(stderr, "%s: t=%.4f s joint %ld: %s %.9g, limit %.9g\n", name, t, static_cast<long>(j), what,
                         value, limit);
    };
    if (points.size() < 2 || points.front().time_from_start != 0.0) {
        std::fprintf(stderr, "%s: %zu points, the first at %g s\n", name, points.size(),
                     points.empty() ? NAN : points.front().time_from_start);
        return 1;
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
        const JointTrajectoryPoint &p = points[k];
        const double t = p.time_from_start;
        if (k > 0 && !(t > points[k - 1].time_from_start))
            fail(t, 0, "time stamp not after the previous one", points[k - 1].time_from_start, t);
        const VectorXd qd = as_vector(p.velocities), qdd = as_vector(p.accelerations), tau = as_vector(p.effort);
        for (Eigen::Index j = 0; j < qd.size(); ++j) {
            if (!(std::fabs(qd(j)) <= limits.velocity(j) * (1.0 + tolerance)))
                fail(t, j, "|velocity|", qd(j), limits.velocity(j));
            if (!(std::fabs(qdd(j)) <= limits.acceleration(j) * (1.0 + tolerance)))
                fail(t, j, "|acceleration|", qdd(j), limits.acceleration(j));
            if (!(std::fabs(tau(j)) <= limits.torque(j) * (1.0 + tolerance)))
                fail(t, j, "|effort|", tau(j), limits.torque(j));
            if (limits.jerk && k > 0) {
                const double h = t - points[k - 1].time_from_start;
                const double jerk = (qdd(j) - points[k - 1].accelerations[static_cast<std::size_t>(j)]) / h;
                if (!(std::fabs(jerk) <= (*limits.jerk)(j) * (1.0 + tolerance)))
                    fail(t, j, "|finite-difference jerk|", jerk, (*limits.jerk)(j));
            }
        }
    }
    const JointTrajectoryPoint &first = points.front(), &last = points.back();
    for (Eigen::Index j = 0; j < waypoints.front().size(); ++j) {
        const auto ju = static_cast<std::size_t>(j);
        if (!(std::fabs(first.positions[ju] - waypoints.front()(j)) <= 1e-9))
            fail(0.0, j, "first position, path start", first.positions[ju], waypoints.front()(j));
        if (!(std::fabs(last.positions[ju] - waypoints.back()(j)) <= 1e-9))
            fail(last.time_from_start, j, "last position, path end", last.positions[ju], waypoints.back()(j));
        if (!(std::fabs(last.velocities[ju]) <= 1e-9))
            fail(last.time_from_start, j, "last velocity, not at rest", last.velocities[ju], 0.0);
        // A torque-only plan brakes into the end (the acceleration steps to 0 after T); a
        // jerk-limited one arrives with zero acceleration.
        if (limits.jerk && !(std::fabs(last.accelerations[ju]) <= 1e-6))
            fail(last.time_from_start, j, "last acceleration, not at rest", last.accelerations[ju], 0.0);
    }
    return failures;
}

std::vector<Eigen::VectorXd> read_waypoints(const std::string &file) {
    std::vector<double> w(WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS);
    std::size_t n = 0, dof = 0;
    if (waypoints_read_csv(file.c_str(), w.data(), &n, &dof) != 0)
        throw std::invalid_argument("cannot read waypoints from " + file);
    std::vector<Eigen::VectorXd> waypoints;
    for (std::size_t i = 0; i < n; ++i)
        waypoints.push_back(Eigen::Map<const VectorXd>(w.data() + i * dof, static_cast<Eigen::Index>(dof)));
    return waypoints;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc != 1 && argc != 3) {
        std::fprintf(stderr, "usage: %s [robot.urdf path.csv]\n", argv[0]);
        return 2;
    }
    const std::string urdf = argc == 3 ? argv[1] : TPJ_ROBOTS_DIR "/industrial6.urdf";
    const std::string csv = argc == 3 ? argv[2] : TPJ_ROBOTS_DIR "/paths/industrial6_pick.csv";
    constexpr double kPeriod = 0.001;  // 1 kHz points
    // What the torque method guarantees between its grid points (see the README) and what
    // the jerk method verifies at every servo sample.
    constexpr double kTorqueMethodTolerance = 1e-4, kJerkMethodTolerance = 1e-6;
    try {
        tpj::check_version();
        const tpj::Robot robot = tpj::Robot::load_urdf(urdf);
        const tpj::Limits urdf_limits = robot.limits();
        const std::vector<Eigen::VectorXd> waypoints = read_waypoints(csv);
        const auto n = static_cast<Eigen::Index>(urdf_limits.effort.size());

        // The limits an existing stage would be configured with: velocity and torque from
        // the URDF, acceleration as in a joint_limits.yaml; jerk for the second run.
        JointLimits limits;
        limits.velocity = as_vector(urdf_limits.velocity);
        limits.torque = as_vector(urdf_limits.effort);
        limits.acceleration = VectorXd::Constant(n, 15.0);
        JointLimits jerk_limits = limits;
        jerk_limits.jerk = VectorXd::Constant(n, 250.0);

        const auto off = time_parameterize(robot, waypoints, limits, kPeriod);
        const auto on = time_parameterize(robot, waypoints, jerk_limits, kPeriod);

        std::printf("%s on %s: %zu waypoints; velocity, torque limits from the URDF, acceleration 15 rad/s^2, "
                    "points every %g ms\n",
                    csv.c_str(), urdf.c_str(), waypoints.size(), kPeriod * 1e3);
        std::printf("%-28s %10s %7s   %s\n", "", "duration", "points",
                    "peak |jerk| per joint from the points, rad/s^3");
        const struct {
            const char *name;
            const std::vector<JointTrajectoryPoint> &points;
        } rows[] = {{"jerk limits off (TORQUE)", off}, {"jerk limits 250 (JERK)", on}};
        for (const auto &row : rows) {
            std::printf("%-28s %8.4f s %7zu  ", row.name, row.points.back().time_from_start, row.points.size());
            const VectorXd peak = peak_jerk(row.points);
            for (Eigen::Index j = 0; j < peak.size(); ++j) std::printf(" %9.1f", peak(j));
            std::printf("\n");
        }
        const int failures = verify("jerk limits off", off, waypoints, limits, kTorqueMethodTolerance) +
                             verify("jerk limits on", on, waypoints, jerk_limits, kJerkMethodTolerance);
        if (failures) {
            std::fprintf(stderr, "%d checks of the stage's output failed\n", failures);
            return 1;
        }
        std::printf("both outputs within their limits, time stamps increasing, ending at rest at the path's end\n");
    } catch (const tpj::Error &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    return 0;
}
