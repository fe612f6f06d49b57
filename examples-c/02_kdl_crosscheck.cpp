// 02: check tpj against an independent implementation. KDL (orocos_kdl + kdl_parser)
// reads the same URDF and computes the joint torques by its own recursive Newton-Euler
// algorithm (ChainIdSolver_RNE); this program compares them with tpj's
//   1. at random states (q within the joint range, |qd| <= 2 rad/s, |qdd| <= 5 rad/s^2):
//      tpj_robot_inverse_dynamics, to 1e-9 of the torque scale of the state;
//   2. along a planned trajectory (given a path CSV): the path is planned with torque and
//      jerk limits (TPJ_METHOD_JERK, URDF torque and velocity limits, the jerk limit on
//      every joint), sampled at 1 kHz, and at every sample KDL's torque is compared with
//      tpj_trajectory_torque (to 1e-6 relative, or 1e-9 N*m absolute for torques below
//      1e-3 N*m). The independent torques must be within the torque limits, the
//      velocities within the URDF velocity limits and the joint jerk within its limit,
//      both the analytic jerk and the finite difference (qdd(t + dt) - qdd(t)) / dt, which
//      is the mean of the jerk over the interval (all to 1e-6 relative).
// It shows the C++ side of the API: the RAII handles and exceptions of tpj.hpp, and
// Eigen vectors (KDL's own JntArray::data is an Eigen::VectorXd) as sampling buffers.
//
//   02_kdl_crosscheck robot.urdf [path.csv] [--samples N] [--jerk J] [--base LINK --tip LINK]
//                     [--payload M,CX,CY,CZ,IXX,IXY,IXZ,IYY,IYZ,IZZ]
//
//   --samples N    random states for check 1 (default 200; 0 skips it)
//   --jerk J       joint jerk limit for check 2, rad/s^3 (default 250)
//   --base, --tip  the chain (default: the URDF's root link and its single leaf, found by
//                  KDL independently of tpj's own default, so the defaults are compared too)
//   --payload      a payload on the tip link: mass (kg), centre of mass in the tip frame
//                  (m), inertia about it (kg*m^2, URDF order); tpj_robot_set_payload on
//                  tpj's side, one more KDL segment with that KDL::RigidBodyInertia on KDL's
//
// e.g. 02_kdl_crosscheck robots/ur5e.urdf robots/paths/ur5e_pick.csv --samples 300
// Exits 0 when everything agrees, 1 naming the sample time and joint of the first
// disagreement or violated limit, 2 on bad arguments or files. Coulomb friction, which KDL
// does not model, is added to KDL's torques as friction * sign(qd) with the friction that
// tpj_robot_limits reports (tpj's model).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "tpj.hpp"
#include "robots_dir.h"
#include "waypoints_csv.h"

namespace {

using Eigen::VectorXd;

constexpr double kRandomTolerance = 1e-9;   // of the torque scale of a random state
constexpr double kTorqueRelative = 1e-6;    // trajectory torques, tpj vs KDL ...
constexpr double kTorqueAbsolute = 1e-9;    // ... or absolute, N*m
constexpr double kLimitTolerance = 1e-6;    // torque, velocity and jerk limits, relative
constexpr double kDt = 1e-3;                // sampling period, s (1 kHz)

struct Args {
    std::string urdf, csv, base, tip;
    int samples = 200;
    double jerk = 250.0;
    std::vector<double> payload;  // empty, or mass, com[3], inertia[6]
};

// "a,b,c" -> {a, b, c}; false unless every field is a number.
bool parse_list(const std::string &text, std::vector<double> &out) {
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = std::min(text.find(',', start), text.size());
        const std::string field = text.substr(start, comma - start);
        char *end = nullptr;
        const double v = std::strtod(field.c_str(), &end);
        if (field.empty() || *end != '\0') return false;
        out.push_back(v);
        start = comma + 1;
    }
    return true;
}

bool parse(int argc, char **argv, Args &a) {
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        const bool has_value = i + 1 < argc;
        if (arg == "--samples" && has_value) {
            a.samples = std::atoi(argv[++i]);
        } else if (arg == "--jerk" && has_value) {
            a.jerk = std::atof(argv[++i]);
        } else if (arg == "--base" && has_value) {
            a.base = argv[++i];
        } else if (arg == "--tip" && has_value) {
            a.tip = argv[++i];
        } else if (arg == "--payload" && has_value) {
            if (!parse_list(argv[++i], a.payload) || a.payload.size() != 10) return false;
        } else if (arg.rfind("--", 0) == 0) {
            return false;
        } else {
            positional.push_back(arg);
        }
    }
    if (positional.size() > 2 || a.base.empty() != a.tip.empty() || a.samples < 0 || !(a.jerk > 0.0))
        return false;
    a.urdf = positional.empty() ? TPJ_ROBOTS_DIR "/industrial6.urdf" : positional[0];
    if (positional.size() == 2) a.csv = positional[1];
    if (positional.empty()) a.csv = TPJ_ROBOTS_DIR "/paths/industrial6_fig6.csv";
    return true;
}

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

// KDL's torque plus tpj's Coulomb friction model: the reference torque at (q, qd, qdd).
class KdlDynamics {
public:
    KdlDynamics(const KDL::Chain &chain, const std::vector<double> &friction)
        : solver_(chain, KDL::Vector(0.0, 0.0, -9.81)),
          external_(chain.getNrOfSegments(), KDL::Wrench::Zero()),
          q_(chain.getNrOfJoints()), qd_(chain.getNrOfJoints()), qdd_(chain.getNrOfJoints()),
          tau_(chain.getNrOfJoints()), friction_(Eigen::Map<const VectorXd>(friction.data(), friction.size())) {}

    VectorXd torque(const VectorXd &q, const VectorXd &qd, const VectorXd &qdd) {
        q_.data = q;
        qd_.data = qd;
        qdd_.data = qdd;
        if (solver_.CartToJnt(q_, qd_, qdd_, external_, tau_) < 0) throw std::runtime_error("KDL RNE failed");
        return tau_.data + friction_.cwiseProduct(qd.unaryExpr(&sign));
    }

private:
    KDL::ChainIdSolver_RNE solver_;
    KDL::Wrenches external_;
    KDL::JntArray q_, qd_, qdd_, tau_;
    VectorXd friction_;
};

// Check 1: tpj_robot_inverse_dynamics against KDL at random states. Returns false on a
// disagreement (printed).
bool check_random_states(const tpj::Robot &robot, KdlDynamics &kdl, const tpj::Limits &limits, int samples) {
    const Eigen::Index n = static_cast<Eigen::Index>(limits.lower.size());
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    VectorXd q(n), qd(n), qdd(n), tau(n);
    double worst = 0.0;
    for (int k = 0; k < samples; ++k) {
        for (Eigen::Index j = 0; j < n; ++j) {
            const auto ju = static_cast<std::size_t>(j);
            const double lo = std::isfinite(limits.lower[ju]) ? limits.lower[ju] : -M_PI;
            const double hi = std::isfinite(limits.upper[ju]) ? limits.upper[ju] : M_PI;
            q(j) = lo + (hi - lo) * 0.5 * (unit(rng) + 1.0);
            qd(j) = 2.0 * unit(rng);
            qdd(j) = 5.0 * unit(rng);
        }
        tpj::check(tpj_robot_inverse_dynamics(robot.get(), q.data(), qd.data(), qdd.data(), tau.data()),
                   "tpj_robot_inverse_dynamics");
        const VectorXd reference = kdl.torque(q, qd, qdd);
        const double scale = std::fmax(1.0, reference.cwiseAbs().maxCoeff());
        Eigen::Index j = 0;
        const double err = (tau - reference).cwiseAbs().maxCoeff(&j) / scale;
        worst = std::fmax(worst, err);
        if (!(err <= kRandomTolerance)) {
            std::fprintf(stderr, "random state %d joint %ld: tpj %.12g N*m, KDL %.12g N*m (+friction)\n", k,
                         static_cast<long>(j), tau(j), reference(j));
            return false;
        }
    }
    std::printf("random states: %d, %ld joints, worst torque difference to KDL %.2e of the torque scale\n", samples,
                static_cast<long>(n), worst);
    return true;
}

// Check 2: plan `csv` with torque and jerk limits, then check every 1 kHz sample against
// KDL and against the limits. Returns false on the first disagreement (printed).
bool check_trajectory(const tpj::Robot &robot, KdlDynamics &kdl, const tpj::Limits &limits, const Args &args) {
    std::vector<double> w(WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS);
    std::size_t n_waypoints = 0, path_dof = 0;
    if (waypoints_read_csv(args.csv.c_str(), w.data(), &n_waypoints, &path_dof) != 0)
        throw std::invalid_argument("cannot read waypoints from " + args.csv);
    const std::size_t dof = limits.effort.size();
    if (path_dof != dof)
        throw std::invalid_argument(args.csv + " has " + std::to_string(path_dof) + " joints, the robot " +
                                    std::to_string(dof));
    const tpj::Path path = tpj::Path::from_waypoints(w.data(), n_waypoints, dof);

    tpj::PlanOptions options;
    options.method = TPJ_METHOD_JERK;
    options.jerk_max.assign(dof, args.jerk);  // tau_max, qd_max empty: the URDF's limits
    options.servo_period = kDt;
    const tpj::Trajectory traj = tpj::plan(robot, path, options);
    const double duration = traj.duration();

    const Eigen::Index n = static_cast<Eigen::Index>(dof);
    const Eigen::Map<const VectorXd> effort(limits.effort.data(), n), velocity(limits.velocity.data(), n);
    VectorXd q(n), qd(n), qdd(n), qddd(n), tau(n), qdd_prev(n);
    double t_prev = 0.0;
    double max_abs = 0.0, max_rel = 0.0, t_max_abs = 0.0;
    double tau_peak = 0.0, qd_peak = 0.0, jerk_peak = 0.0, fd_peak = 0.0, t_fd_peak = 0.0;
    Eigen::Index j_max_abs = 0, j_fd_peak = 0;
    // t_k = k dt up to T, and T itself (the last interval may be shorter than dt).
    const long intervals = static_cast<long>(std::ceil(duration / kDt - 1e-9));
    for (long k = 0; k <= intervals; ++k) {
        const double t = k < intervals ? k * kDt : duration;
        tpj::check(tpj_trajectory_sample(traj.get(), t, q.data(), qd.data(), qdd.data(), qddd.data()),
                   "tpj_trajectory_sample");
        tpj::check(tpj_trajectory_torque(traj.get(), t, tau.data()), "tpj_trajectory_torque");
        const VectorXd reference = kdl.torque(q, qd, qdd);

        // tpj vs KDL: |diff| <= max(1e-9 N*m, 1e-6 |tau|), i.e. relative to max(|tau|, 1e-3).
        const VectorXd diff = (tau - reference).cwiseAbs();
        const VectorXd rel = diff.cwiseQuotient(reference.cwiseAbs().cwiseMax(kTorqueAbsolute / kTorqueRelative));
        Eigen::Index j = 0;
        if (diff.maxCoeff(&j) > max_abs) {
            max_abs = diff(j);
            t_max_abs = t;
            j_max_abs = j;
        }
        if (!(rel.maxCoeff(&j) <= kTorqueRelative)) {
            std::fprintf(stderr, "t=%.3f s joint %ld: tpj_trajectory_torque %.12g N*m, KDL %.12g N*m (diff %.3g)\n",
                         t, static_cast<long>(j), tau(j), reference(j), diff(j));
            return false;
        }
        max_rel = std::fmax(max_rel, rel.maxCoeff());

        // The limits, judged by the independent torques.
        const double tau_fraction = reference.cwiseAbs().cwiseQuotient(effort).maxCoeff(&j);
        tau_peak = std::fmax(tau_peak, tau_fraction);
        if (!(tau_fraction <= 1.0 + kLimitTolerance)) {
            std::fprintf(stderr, "t=%.3f s joint %ld: torque %.9g N*m beyond its limit %g N*m\n", t,
                         static_cast<long>(j), reference(j), effort(j));
            return false;
        }
        const double qd_fraction = qd.cwiseAbs().cwiseQuotient(velocity).maxCoeff(&j);
        qd_peak = std::fmax(qd_peak, qd_fraction);
        if (!(qd_fraction <= 1.0 + kLimitTolerance)) {
            std::fprintf(stderr, "t=%.3f s joint %ld: velocity %.9g rad/s beyond its limit %g rad/s\n", t,
                         static_cast<long>(j), qd(j), velocity(j));
            return false;
        }
        const double jerk_fraction = qddd.cwiseAbs().maxCoeff(&j) / args.jerk;
        jerk_peak = std::fmax(jerk_peak, jerk_fraction);
        if (!(jerk_fraction <= 1.0 + kLimitTolerance)) {
            std::fprintf(stderr, "t=%.3f s joint %ld: analytic jerk %.9g rad/s^3 beyond its limit %g\n", t,
                         static_cast<long>(j), qddd(j), args.jerk);
            return false;
        }
        if (k > 0) {  // finite-difference jerk over [t_prev, t]: the mean of the jerk there
            const double fd = ((qdd - qdd_prev) / (t - t_prev)).cwiseAbs().maxCoeff(&j) / args.jerk;
            if (fd > fd_peak) {
                fd_peak = fd;
                t_fd_peak = t_prev;
                j_fd_peak = j;
            }
            if (!(fd <= 1.0 + kLimitTolerance)) {
                std::fprintf(stderr,
                             "t=%.3f s joint %ld: finite-difference jerk (qdd(%.3f) - qdd(%.3f)) / %.3g s = %.9g "
                             "rad/s^3 beyond its limit %g\n",
                             t_prev, static_cast<long>(j), t, t_prev, t - t_prev, (qdd(j) - qdd_prev(j)) / (t - t_prev),
                             args.jerk);
                return false;
            }
        }
        qdd_prev = qdd;
        t_prev = t;
    }
    std::printf("trajectory %s (jerk limit %g rad/s^3, URDF torque and velocity limits): T = %.4f s, %ld samples "
                "at 1 kHz\n",
                args.csv.c_str(), args.jerk, duration, intervals + 1);
    std::printf("  torque vs KDL: largest difference %.3e N*m (t=%.3f s, joint %ld), largest relative %.3e (to "
                "max(|tau|, 1e-3 N*m))\n",
                max_abs, t_max_abs, static_cast<long>(j_max_abs), max_rel);
    std::printf("  peak |tau|/limit %.7f, |qd|/limit %.7f, analytic |jerk|/limit %.7f, finite-difference "
                "|jerk|/limit %.7f (t=%.3f s, joint %ld)\n",
                tau_peak, qd_peak, jerk_peak, fd_peak, t_fd_peak, static_cast<long>(j_fd_peak));
    return true;
}

}  // namespace

int main(int argc, char **argv) {
    Args args;
    if (!parse(argc, argv, args)) {
        std::fprintf(stderr,
                     "usage: %s robot.urdf [path.csv] [--samples N] [--jerk J] [--base LINK --tip LINK]\n"
                     "       [--payload M,CX,CY,CZ,IXX,IXY,IXZ,IYY,IYZ,IZZ]\n",
                     argv[0]);
        return 2;
    }
    KDL::Tree tree;
    if (!kdl_parser::treeFromFile(args.urdf, tree)) {
        std::fprintf(stderr, "kdl_parser could not read %s\n", args.urdf.c_str());
        return 2;
    }
    std::string base = args.base, tip = args.tip;
    if (base.empty()) {  // the root and the single leaf, found by KDL
        base = tree.getRootSegment()->first;
        for (const auto &segment : tree.getSegments())
            if (GetTreeElementChildren(segment.second).empty()) {
                if (!tip.empty()) {
                    std::fprintf(stderr, "the URDF has several leaves: give --base and --tip\n");
                    return 2;
                }
                tip = segment.first;
            }
    }
    KDL::Chain chain;
    if (!tree.getChain(base, tip, chain)) {
        std::fprintf(stderr, "KDL has no chain %s -> %s\n", base.c_str(), tip.c_str());
        return 2;
    }
    try {
        tpj::check_version();
        tpj::Robot robot = tpj::Robot::load_urdf(args.urdf, args.base, args.tip);
        const tpj::Limits limits = robot.limits();
        if (limits.effort.size() != chain.getNrOfJoints()) {
            std::fprintf(stderr, "dof differs: tpj %zu, KDL %u\n", limits.effort.size(), chain.getNrOfJoints());
            return 1;
        }
        std::printf("%s (%s -> %s), %zu joints\n", args.urdf.c_str(), base.c_str(), tip.c_str(),
                    limits.effort.size());
        if (!args.payload.empty()) {
            const std::vector<double> &p = args.payload;
            robot.set_payload({p[0], {p[1], p[2], p[3]}, {p[4], p[5], p[6], p[7], p[8], p[9]}});
            // KDL's RotationalInertia takes (Ixx, Iyy, Izz, Ixy, Ixz, Iyz) about the COM.
            chain.addSegment(KDL::Segment("payload", KDL::Joint(KDL::Joint::None), KDL::Frame::Identity(),
                                          KDL::RigidBodyInertia(p[0], KDL::Vector(p[1], p[2], p[3]),
                                                                KDL::RotationalInertia(p[4], p[7], p[9], p[5],
                                                                                       p[6], p[8]))));
            std::printf("payload %g kg at (%g, %g, %g) m in %s\n", p[0], p[1], p[2], p[3], tip.c_str());
        }
        KdlDynamics kdl(chain, limits.friction);
        if (!check_random_states(robot, kdl, limits, args.samples)) return 1;
        if (!args.csv.empty() && !check_trajectory(robot, kdl, limits, args)) return 1;
    } catch (const tpj::Error &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    } catch (const std::invalid_argument &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}
