// tpj.hpp: a header-only C++17 layer over the whole C API of tpj.h.
//
// What it adds, and nothing more:
//   * ownership: tpj::Robot, tpj::Path, tpj::Trajectory and tpj::Executor own their C
//     handle and free it exactly once (also when an exception unwinds the stack). They
//     are move-only; get() lends the raw handle to any function of tpj.h. A Trajectory
//     stays valid after the Robot and Path it was planned from are gone.
//   * options that own their arrays: tpj::PlanOptions, tpj::StatsOptions and
//     tpj::ExecutorConfig hold their limit and joint arrays as std::vector (empty means
//     NULL, i.e. the library's default), take their defaults from the library, and check
//     every array's length against the robot's joints before the C call, so no pointer
//     can dangle and no array can be short.
//   * errors as exceptions: every wrapper throws tpj::Error (a std::runtime_error) when the
//     C call fails; it carries the TpjStatus and the message of tpj_last_error(), read on
//     the failing thread at once. TPJ_CLAMPED is a success. An execution that started and
//     then stopped (TPJ_ERR_SAFETY, TPJ_ERR_DRIVE_FAULT, ...) is an outcome, not an
//     exception: Executor::execute returns it with its report.
//
// Why exceptions: loading, planning and path building run outside any real-time loop,
// where a thrown error with its message is the clearest report and RAII frees what was
// built so far. The wrappers of the sampling calls return std::vector and suit offline
// work; in a servo loop call tpj_trajectory_sample / tpj_trajectory_torque on
// trajectory.get() directly, where neither an allocation nor an exception belongs
// (`tpj::check` turns a status into an exception where that is wanted).
//
// Units are those of tpj.h: rad (or m), rad/s, rad/s^2, rad/s^3, N*m, s. Joint vectors
// hold one value per joint in the robot's joint order (Robot::joint_names); waypoints
// and batched samples are row-major (rows x dof).
//
// Thread safety is that of the C API: a Trajectory is immutable and may be sampled from
// several threads at once; a Robot may be shared while nothing changes it (set_gravity,
// set_payload, set_branch_position); Executor::stop may be called from any thread; the
// error message is per thread, so an Error holds the message of the thread that threw it.
//
// Requires only the C++17 standard library and tpj.h; link with libtpj.
#ifndef TPJ_HPP
#define TPJ_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "tpj.h"

namespace tpj {

// A failed tpj call: what() is "<message> [<status name>]", where the message is that of
// tpj_last_error() (it names the function, and the argument, joint, grid point or limit).
class Error : public std::runtime_error {
public:
    Error(TpjStatus status, const std::string &message)
        : std::runtime_error(message + " [" + tpj_status_name(status) + "]"), status_(status), message_(message) {}
    // The status the C call returned (never TPJ_OK or TPJ_CLAMPED).
    TpjStatus status() const noexcept { return status_; }
    // The message without the status name.
    const std::string &message() const noexcept { return message_; }

private:
    TpjStatus status_;
    std::string message_;
};

// The calling thread's last error message (tpj_last_error) as a string.
inline std::string last_error() {
    std::string message(tpj_last_error(nullptr, 0), '\0');
    if (!message.empty()) tpj_last_error(&message[0], message.size() + 1);  // writes the NUL too
    return message;
}

// Returns `status` if it is TPJ_OK or TPJ_CLAMPED; otherwise throws Error with the
// thread's tpj_last_error() message (or `call` if there is none).
inline TpjStatus check(TpjStatus status, const char *call) {
    if (status != TPJ_OK && status != TPJ_CLAMPED) {
        std::string message = last_error();
        throw Error(status, message.empty() ? std::string(call) : message);
    }
    return status;
}

// Throws unless the loaded library has the ABI major version this header was built with.
inline void check_version() {
    const unsigned major = tpj_version() >> 16;
    if (major != TPJ_VERSION_MAJOR)
        throw Error(TPJ_ERR_UNSUPPORTED,
                    std::string("tpj::check_version: libtpj ") + tpj_version_string() + " has ABI " +
                        std::to_string(major) + ", tpj.h expects " + std::to_string(TPJ_VERSION_MAJOR));
}

namespace detail {

// Frees any tpj handle: the deleter of the owning pointers.
struct Deleter {
    void operator()(TpjRobot *p) const noexcept { tpj_robot_free(p); }
    void operator()(TpjPath *p) const noexcept { tpj_path_free(p); }
    void operator()(TpjTrajectory *p) const noexcept { tpj_trajectory_free(p); }
    void operator()(TpjExecutor *p) const noexcept { tpj_executor_close(p); }
};

template <class T>
using Owned = std::unique_ptr<T, Deleter>;

// A name the C API copies out with (buffer, len, length): asks the length, then copies.
template <class Copy>
std::string text(Copy copy, const char *call) {
    std::size_t length = 0;
    check(copy(nullptr, 0, &length), call);
    std::string s(length, '\0');
    check(copy(&s[0], length + 1, nullptr), call);  // &s[0] holds length + 1 chars
    return s;
}

// NULL for an empty vector (the library's default), else its data; throws unless the
// vector is empty or has `n` values. `what` names it ("PlanOptions::tau_max").
inline const double *array_or_null(const std::vector<double> &v, std::size_t n, const char *what) {
    if (v.empty()) return nullptr;
    if (v.size() != n)
        throw Error(TPJ_ERR_INVALID_ARGUMENT, std::string(what) + " has " + std::to_string(v.size()) +
                                                  " values, the robot has " + std::to_string(n) + " joints");
    return v.data();
}

inline void require_size(std::size_t got, std::size_t n, const char *what) {
    if (got != n)
        throw Error(TPJ_ERR_INVALID_ARGUMENT,
                    std::string(what) + " has " + std::to_string(got) + " values, expected " + std::to_string(n));
}

}  // namespace detail

// ---------------------------------------------------------------- robot

// The URDF limits of each joint (see tpj_robot_limits): position range (rad or m; +-inf
// for continuous joints), velocity (rad/s), effort (N*m) and Coulomb friction (N*m).
struct Limits {
    std::vector<double> lower, upper, velocity, effort, friction;
};

// A rigid payload on the tip link: mass (kg), centre of mass in the tip link frame (m),
// inertia about the centre of mass in the tip link's axes (kg*m^2; ixx, ixy, ixz, iyy,
// iyz, izz as in URDF).
struct Payload {
    double mass = 0.0;
    std::array<double, 3> com{};
    std::array<double, 6> inertia{};
};

// A serial chain with dynamics and limits, loaded from a URDF.
class Robot {
public:
    // Takes ownership of a handle from tpj_robot_load_urdf / tpj_robot_parse_urdf.
    explicit Robot(TpjRobot *owned) noexcept : handle_(owned) {}

    // Loads a URDF file and builds the chain base_link -> tip_link (empty: the root link
    // and the single leaf link).
    static Robot load_urdf(const std::string &file, const std::string &base_link = {},
                           const std::string &tip_link = {}) {
        TpjRobot *robot = nullptr;
        check(tpj_robot_load_urdf(file.c_str(), base_link.empty() ? nullptr : base_link.c_str(),
                                  tip_link.empty() ? nullptr : tip_link.c_str(), &robot),
              "tpj_robot_load_urdf");
        return Robot(robot);
    }

    // Parses URDF XML text and builds the chain as load_urdf does.
    static Robot parse_urdf(std::string_view xml, const std::string &base_link = {},
                            const std::string &tip_link = {}) {
        TpjRobot *robot = nullptr;
        check(tpj_robot_parse_urdf(xml.data(), xml.size(), base_link.empty() ? nullptr : base_link.c_str(),
                                   tip_link.empty() ? nullptr : tip_link.c_str(), &robot),
              "tpj_robot_parse_urdf");
        return Robot(robot);
    }

    TpjRobot *get() const noexcept { return handle_.get(); }

    std::size_t dof() const {
        std::size_t n = 0;
        check(tpj_robot_dof(get(), &n), "tpj_robot_dof");
        return n;
    }

    // The URDF name of joint `index` (0 = nearest the base).
    std::string joint_name(std::size_t index) const {
        return detail::text(
            [&](char *b, std::size_t len, std::size_t *length) {
                return tpj_robot_joint_name(get(), index, b, len, length);
            },
            "tpj_robot_joint_name");
    }

    // Every joint's URDF name, base to tip: the order of every joint vector.
    std::vector<std::string> joint_names() const {
        std::vector<std::string> names;
        for (std::size_t i = 0, n = dof(); i < n; ++i) names.push_back(joint_name(i));
        return names;
    }

    // The chain's base link (the frame of gravity) and tip link (the frame of the payload).
    std::string base_link() const {
        return detail::text(
            [&](char *b, std::size_t len, std::size_t *length) { return tpj_robot_base_link(get(), b, len, length); },
            "tpj_robot_base_link");
    }
    std::string tip_link() const {
        return detail::text(
            [&](char *b, std::size_t len, std::size_t *length) { return tpj_robot_tip_link(get(), b, len, length); },
            "tpj_robot_tip_link");
    }

    // The side-branch joints (moving joints off the chain, such as gripper fingers), which
    // are locked at a position and lumped into the body they hang from.
    std::vector<std::string> branch_joints() const {
        std::size_t n = 0;
        check(tpj_robot_branch_count(get(), &n), "tpj_robot_branch_count");
        std::vector<std::string> names;
        for (std::size_t i = 0; i < n; ++i)
            names.push_back(detail::text(
                [&](char *b, std::size_t len, std::size_t *length) {
                    return tpj_robot_branch_joint_name(get(), i, b, len, length);
                },
                "tpj_robot_branch_joint_name"));
        return names;
    }

    // The position a branch joint is locked at, rad (m).
    double branch_position(const std::string &joint) const {
        double position = 0.0;
        check(tpj_robot_branch_position(get(), joint.c_str(), &position), "tpj_robot_branch_position");
        return position;
    }

    // Locks a branch joint at `position`, rad (m), within its URDF limits.
    void set_branch_position(const std::string &joint, double position) {
        check(tpj_robot_set_branch_position(get(), joint.c_str(), position), "tpj_robot_set_branch_position");
    }

    // Sets the tip payload, replacing any earlier one; clear_payload() removes it.
    void set_payload(const Payload &payload) {
        check(tpj_robot_set_payload(get(), payload.mass, payload.com.data(), payload.inertia.data()),
              "tpj_robot_set_payload");
    }
    void clear_payload() { check(tpj_robot_set_payload(get(), 0.0, nullptr, nullptr), "tpj_robot_set_payload"); }

    Limits limits() const {
        const std::size_t n = dof();
        Limits l{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
                 std::vector<double>(n)};
        check(tpj_robot_limits(get(), l.lower.data(), l.upper.data(), l.velocity.data(), l.effort.data(),
                               l.friction.data()),
              "tpj_robot_limits");
        return l;
    }

    // Gravity in the base frame, m/s^2 (default {0, 0, -9.81}).
    void set_gravity(const std::array<double, 3> &gravity) {
        check(tpj_robot_set_gravity(get(), gravity.data()), "tpj_robot_set_gravity");
    }

    // tau = M(q) qdd + C(q, qd) qd + g(q) + F sign(qd), N*m, by RNEA.
    std::vector<double> inverse_dynamics(const std::vector<double> &q, const std::vector<double> &qd,
                                         const std::vector<double> &qdd) const {
        const std::size_t n = dof();
        detail::require_size(q.size(), n, "Robot::inverse_dynamics: q");
        detail::require_size(qd.size(), n, "Robot::inverse_dynamics: qd");
        detail::require_size(qdd.size(), n, "Robot::inverse_dynamics: qdd");
        std::vector<double> tau(n);
        check(tpj_robot_inverse_dynamics(get(), q.data(), qd.data(), qdd.data(), tau.data()),
              "tpj_robot_inverse_dynamics");
        return tau;
    }

    // M(q), kg*m^2, by CRBA: dof x dof, row-major (M_ij at i * dof + j).
    std::vector<double> mass_matrix(const std::vector<double> &q) const {
        const std::size_t n = dof();
        detail::require_size(q.size(), n, "Robot::mass_matrix: q");
        std::vector<double> mass(n * n);
        check(tpj_robot_mass_matrix(get(), q.data(), mass.data()), "tpj_robot_mass_matrix");
        return mass;
    }

private:
    detail::Owned<TpjRobot> handle_;
};

// ---------------------------------------------------------------- path

// q and its first three derivatives with respect to s at one path point.
struct PathPoint {
    std::vector<double> q, dq, ddq, dddq;
    bool clamped = false;  // s was outside the domain and clamped to it
};

// A joint path q(s).
class Path {
public:
    // Takes ownership of a handle from tpj_path_from_waypoints / tpj_path_from_ppoly.
    explicit Path(TpjPath *owned) noexcept : handle_(owned) {}

    // The quintic spline through `n_waypoints` waypoints of `dof` joints, row-major.
    static Path from_waypoints(const double *waypoints, std::size_t n_waypoints, std::size_t dof) {
        TpjPath *path = nullptr;
        check(tpj_path_from_waypoints(waypoints, n_waypoints, dof, &path), "tpj_path_from_waypoints");
        return Path(path);
    }

    // The same from a row-major vector; its size must be a multiple of `dof`.
    static Path from_waypoints(const std::vector<double> &waypoints, std::size_t dof) {
        if (dof == 0 || waypoints.size() % dof != 0)
            throw Error(TPJ_ERR_INVALID_ARGUMENT, "tpj::Path::from_waypoints: waypoints.size() = " +
                                                      std::to_string(waypoints.size()) +
                                                      " is not a multiple of dof = " + std::to_string(dof));
        return from_waypoints(waypoints.data(), waypoints.size() / dof, dof);
    }

    // A piecewise polynomial in scipy's PPoly layout (see tpj_path_from_ppoly): `breaks`
    // s_0 < ... < s_K and `coeffs` of (degree + 1) * K * dof values, highest power first.
    static Path from_ppoly(const std::vector<double> &breaks, const std::vector<double> &coeffs, std::size_t degree,
                           std::size_t dof) {
        if (breaks.size() < 2)
            throw Error(TPJ_ERR_INVALID_ARGUMENT, "tpj::Path::from_ppoly: breaks has " +
                                                      std::to_string(breaks.size()) + " values, at least 2 needed");
        detail::require_size(coeffs.size(), (degree + 1) * (breaks.size() - 1) * dof,
                             "tpj::Path::from_ppoly: coeffs");
        TpjPath *path = nullptr;
        check(tpj_path_from_ppoly(breaks.data(), breaks.size(), coeffs.data(), degree, dof, &path),
              "tpj_path_from_ppoly");
        return Path(path);
    }

    TpjPath *get() const noexcept { return handle_.get(); }

    std::size_t dof() const {
        std::size_t n = 0;
        check(tpj_path_dof(get(), &n), "tpj_path_dof");
        return n;
    }

    // The domain [s_start, s_end] of the path parameter.
    std::pair<double, double> domain() const {
        std::pair<double, double> d{0.0, 0.0};
        check(tpj_path_domain(get(), &d.first, &d.second), "tpj_path_domain");
        return d;
    }

    // q(s), q'(s), q''(s), q'''(s); s outside the domain is clamped (and said so).
    PathPoint eval(double s) const {
        const std::size_t n = dof();
        PathPoint p{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
                    false};
        p.clamped = check(tpj_path_eval(get(), s, p.q.data(), p.dq.data(), p.ddq.data(), p.dddq.data()),
                          "tpj_path_eval") == TPJ_CLAMPED;
        return p;
    }

private:
    detail::Owned<TpjPath> handle_;
};

// ---------------------------------------------------------------- planning

// Options of plan(): the library's defaults (torque method, 500 grid points, URDF
// limits, rest to rest, position check on). Each limit vector is empty (the default:
// see TpjPlanOptions for what that means per limit) or has one value per joint.
struct PlanOptions {
    int32_t method;
    uint32_t grid_points;
    std::vector<double> tau_min, tau_max, qd_max, qdd_max, jerk_max, q_min, q_max;
    double sdot_start, sdot_end, servo_period, integration_step;
    bool check_position_limits;

    PlanOptions() {
        const TpjPlanOptions c = defaults();
        method = c.method;
        grid_points = c.grid_points;
        sdot_start = c.sdot_start;
        sdot_end = c.sdot_end;
        servo_period = c.servo_period;
        integration_step = c.integration_step;
        check_position_limits = c.check_position_limits != 0;
    }

    // The C struct for a robot of `dof` joints, pointing into these vectors: valid while
    // this object lives unchanged. Throws when a vector has neither 0 nor `dof` values.
    TpjPlanOptions to_c(std::size_t dof) const {
        TpjPlanOptions c = defaults();
        c.method = method;
        c.grid_points = grid_points;
        c.tau_min = detail::array_or_null(tau_min, dof, "PlanOptions::tau_min");
        c.tau_max = detail::array_or_null(tau_max, dof, "PlanOptions::tau_max");
        c.qd_max = detail::array_or_null(qd_max, dof, "PlanOptions::qd_max");
        c.qdd_max = detail::array_or_null(qdd_max, dof, "PlanOptions::qdd_max");
        c.jerk_max = detail::array_or_null(jerk_max, dof, "PlanOptions::jerk_max");
        c.q_min = detail::array_or_null(q_min, dof, "PlanOptions::q_min");
        c.q_max = detail::array_or_null(q_max, dof, "PlanOptions::q_max");
        c.sdot_start = sdot_start;
        c.sdot_end = sdot_end;
        c.servo_period = servo_period;
        c.integration_step = integration_step;
        c.check_position_limits = check_position_limits ? 1 : 0;
        return c;
    }

private:
    static TpjPlanOptions defaults() {
        TpjPlanOptions c;
        check(tpj_plan_options_default(&c), "tpj_plan_options_init");
        return c;
    }
};

// Options of Trajectory::stats(): pass the limits the trajectory was planned with (empty
// vectors: the URDF's torque and velocity limits, no jerk limit).
struct StatsOptions {
    double dt;
    std::vector<double> tau_min, tau_max, qd_max, jerk_max;

    StatsOptions() {
        TpjStatsOptions c;
        check(tpj_stats_options_default(&c), "tpj_stats_options_init");
        dt = c.dt;
    }
};

// Per-joint statistics of a trajectory at the servo cycles (see TpjTrajectoryStats); each
// vector has one value per joint.
struct Stats {
    double dt = 0.0, duration = 0.0, planning_time = 0.0;
    std::size_t samples = 0;
    std::vector<double> tau_abs, tau_fraction, qd_fraction, qdd_abs, jerk_abs, jerk_fraction, servo_jerk_abs,
        rms_torque_rate, istr;
};

// The joint state at one time.
struct State {
    std::vector<double> q, qd, qdd, qddd;
    bool clamped = false;  // t was outside [0, T] and clamped to it
};

// The path state at one time: s (path units), sdot (1/s), sddot (1/s^2), sdddot (1/s^3).
struct PathState {
    double s = 0.0, sdot = 0.0, sddot = 0.0, sdddot = 0.0;
    bool clamped = false;
};

// `n` samples at t_i = t0 + i dt, each matrix row-major (n x dof).
struct Samples {
    std::size_t n = 0, dof = 0;
    std::vector<double> q, qd, qdd, qddd, tau;
    bool clamped = false;  // some t_i was outside [0, T]
};

// A planned trajectory: immutable, safe to sample from several threads.
class Trajectory {
public:
    // Takes ownership of a handle from tpj_plan.
    explicit Trajectory(TpjTrajectory *owned) noexcept : handle_(owned) {}

    TpjTrajectory *get() const noexcept { return handle_.get(); }

    // Duration T, s.
    double duration() const {
        double t = 0.0;
        check(tpj_trajectory_duration(get(), &t), "tpj_trajectory_duration");
        return t;
    }

    std::size_t dof() const {
        std::size_t n = 0;
        check(tpj_trajectory_dof(get(), &n), "tpj_trajectory_dof");
        return n;
    }

    // Joint state at time t (s); the end-state rule of tpj_trajectory_sample applies.
    State sample(double t) const {
        const std::size_t n = dof();
        State s{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
                false};
        s.clamped = check(tpj_trajectory_sample(get(), t, s.q.data(), s.qd.data(), s.qdd.data(), s.qddd.data()),
                          "tpj_trajectory_sample") == TPJ_CLAMPED;
        return s;
    }

    // Joint torques at time t (s), N*m, by RNEA on the planned robot.
    std::vector<double> torque(double t) const {
        std::vector<double> tau(dof());
        check(tpj_trajectory_torque(get(), t, tau.data()), "tpj_trajectory_torque");
        return tau;
    }

    // `n` samples from t0 every dt, with torques when `with_torque`.
    Samples sample_n(double t0, double dt, std::size_t n, bool with_torque = true) const {
        Samples out;
        out.n = n;
        out.dof = dof();
        for (std::vector<double> *v : {&out.q, &out.qd, &out.qdd, &out.qddd}) v->resize(n * out.dof);
        if (with_torque) out.tau.resize(n * out.dof);
        out.clamped = check(tpj_trajectory_sample_n(get(), t0, dt, n, out.q.data(), out.qd.data(), out.qdd.data(),
                                                    out.qddd.data(), with_torque ? out.tau.data() : nullptr),
                            "tpj_trajectory_sample_n") == TPJ_CLAMPED;
        return out;
    }

    // The time law at t (s).
    PathState path_state(double t) const {
        PathState p;
        p.clamped = check(tpj_trajectory_path_state(get(), t, &p.s, &p.sdot, &p.sddot, &p.sdddot),
                          "tpj_trajectory_path_state") == TPJ_CLAMPED;
        return p;
    }

    // The first time the path reaches s (clamped to the path's domain).
    double time_at(double s) const {
        double t = 0.0;
        check(tpj_trajectory_time_at(get(), s, &t), "tpj_trajectory_time_at");
        return t;
    }

    // What tpj_plan did to make this trajectory: stages and their times, the guide kept,
    // repairs and iterations (TpjPlanReport; tpj_trajectory_plan_report).
    TpjPlanReport plan_report() const {
        TpjPlanReport r;
        check(tpj_plan_report_setup(&r), "tpj_plan_report_init");
        check(tpj_trajectory_plan_report(get(), &r), "tpj_trajectory_plan_report");
        return r;
    }

    // Limit fractions, jerks and torque rates at the servo cycles.
    Stats stats(const StatsOptions &options = StatsOptions()) const {
        const std::size_t n = dof();
        TpjStatsOptions c;
        check(tpj_stats_options_default(&c), "tpj_stats_options_init");
        c.dt = options.dt;
        c.tau_min = detail::array_or_null(options.tau_min, n, "StatsOptions::tau_min");
        c.tau_max = detail::array_or_null(options.tau_max, n, "StatsOptions::tau_max");
        c.qd_max = detail::array_or_null(options.qd_max, n, "StatsOptions::qd_max");
        c.jerk_max = detail::array_or_null(options.jerk_max, n, "StatsOptions::jerk_max");
        TpjTrajectoryStats raw;
        check(tpj_trajectory_stats_setup(&raw), "tpj_trajectory_stats_init");
        check(tpj_trajectory_stats(get(), &c, &raw), "tpj_trajectory_stats");
        auto joints = [n](const double *a) { return std::vector<double>(a, a + n); };
        Stats s;
        s.dt = raw.dt;
        s.duration = raw.duration;
        s.planning_time = raw.planning_time;
        s.samples = raw.samples;
        s.tau_abs = joints(raw.tau_abs);
        s.tau_fraction = joints(raw.tau_fraction);
        s.qd_fraction = joints(raw.qd_fraction);
        s.qdd_abs = joints(raw.qdd_abs);
        s.jerk_abs = joints(raw.jerk_abs);
        s.jerk_fraction = joints(raw.jerk_fraction);
        s.servo_jerk_abs = joints(raw.servo_jerk_abs);
        s.rms_torque_rate = joints(raw.rms_torque_rate);
        s.istr = joints(raw.istr);
        return s;
    }

private:
    detail::Owned<TpjTrajectory> handle_;
};

// Plans `robot` along `path` (see tpj_plan).
inline Trajectory plan(const Robot &robot, const Path &path, const PlanOptions &options = PlanOptions()) {
    const TpjPlanOptions c = options.to_c(robot.dof());
    TpjTrajectory *trajectory = nullptr;
    check(tpj_plan(robot.get(), path.get(), &c, &trajectory), "tpj_plan");
    return Trajectory(trajectory);
}

// ---------------------------------------------------------------- execution
// (In a library built without the executor, open() throws TPJ_ERR_UNSUPPORTED.)

// The default settings of the joint driven by drive `drive` (tpj_joint_drive_default).
inline TpjJointDrive joint_drive(uint32_t drive) {
    TpjJointDrive joint;
    check(tpj_joint_drive_default(drive, &joint), "tpj_joint_drive_default");
    return joint;
}

// Executor settings: the library's defaults, and `joints` (empty: joint i is drive i
// with the default settings). Field meanings and units as in TpjExecutorConfig.
struct ExecutorConfig {
    TpjExecutorConfig settings;  // every field but n_joints and joints, which `joints` sets
    std::vector<TpjJointDrive> joints;

    ExecutorConfig() { check(tpj_executor_config_default(&settings), "tpj_executor_config_init"); }

    // The C struct pointing into `joints`: valid while this object lives unchanged.
    TpjExecutorConfig to_c() const {
        TpjExecutorConfig c = settings;
        c.n_joints = joints.size();
        c.joints = joints.empty() ? nullptr : joints.data();
        return c;
    }
};

// What one execution recorded, per cycle: time (s; `cycles` values) and row-major
// cycles x dof matrices of commanded and actual position, velocity and torque.
struct Recording {
    std::size_t cycles = 0, dof = 0;
    std::vector<double> time, commanded_position, commanded_velocity, commanded_torque, actual_position,
        actual_velocity, actual_torque;
};

// The outcome of Executor::execute: TPJ_OK when the trajectory completed, else why it
// stopped, with the message, the report and what was recorded.
struct Execution {
    TpjStatus status = TPJ_OK;
    std::string message;
    TpjExecReport report{};
    Recording recording;
    bool completed() const noexcept { return status == TPJ_OK; }
};

// An EtherCAT bus with its CiA-402 drives in OP and the cyclic thread running.
class Executor {
public:
    explicit Executor(TpjExecutor *owned) noexcept : handle_(owned) {}

    // Opens `interface` (a network interface, or "sim:N" for N emulated drives).
    static Executor open(const std::string &interface, const ExecutorConfig &config = ExecutorConfig()) {
        const TpjExecutorConfig c = config.to_c();
        TpjExecutor *executor = nullptr;
        check(tpj_executor_open(interface.c_str(), &c, &executor), "tpj_executor_open");
        return Executor(executor);
    }

    TpjExecutor *get() const noexcept { return handle_.get(); }

    // Streams `trajectory` to the drives and blocks until it completed or stopped,
    // recording up to `record_cycles` cycles. A stop after the start (safety, fault,
    // following error, lost link or frames, overrun, drive state, stop request) is
    // returned; a failure to start (bad argument, TPJ_ERR_BUSY) is thrown.
    Execution execute(const Trajectory &trajectory, std::size_t record_cycles = 0) const {
        Execution e;
        Recording &r = e.recording;
        r.dof = trajectory.dof();
        check(tpj_exec_report_setup(&e.report), "tpj_exec_report_init");
        if (record_cycles > 0) {
            r.time.resize(record_cycles);
            std::vector<double> *matrices[] = {&r.commanded_position, &r.commanded_velocity, &r.commanded_torque,
                                               &r.actual_position,    &r.actual_velocity,    &r.actual_torque};
            for (std::vector<double> *v : matrices) v->resize(record_cycles * r.dof);
            e.report.record_capacity = record_cycles;
            e.report.time = r.time.data();
            e.report.commanded_position = r.commanded_position.data();
            e.report.commanded_velocity = r.commanded_velocity.data();
            e.report.commanded_torque = r.commanded_torque.data();
            e.report.actual_position = r.actual_position.data();
            e.report.actual_velocity = r.actual_velocity.data();
            e.report.actual_torque = r.actual_torque.data();
        }
        e.status = tpj_execute(get(), trajectory.get(), &e.report);
        if (!stopped_after_start(e.status)) check(e.status, "tpj_execute");
        if (e.status != TPJ_OK) e.message = last_error();
        r.cycles = e.report.recorded_cycles;
        r.time.resize(r.cycles);
        for (std::vector<double> *v : {&r.commanded_position, &r.commanded_velocity, &r.commanded_torque,
                                       &r.actual_position, &r.actual_velocity, &r.actual_torque})
            v->resize(r.cycles * r.dof);
        // The report's buffers pointed into vectors that may have moved: drop them.
        e.report.time = e.report.commanded_position = e.report.commanded_velocity = e.report.commanded_torque =
            e.report.actual_position = e.report.actual_velocity = e.report.actual_torque = nullptr;
        return e;
    }

    // Asks a running execute() to ramp down and stop; any thread, a no-op when idle.
    void stop() const { check(tpj_executor_stop(get()), "tpj_executor_stop"); }

private:
    static bool stopped_after_start(TpjStatus s) noexcept {
        switch (s) {
            case TPJ_ERR_SAFETY:
            case TPJ_ERR_STOPPED:
            case TPJ_ERR_DRIVE_FAULT:
            case TPJ_ERR_LINK_LOST:
            case TPJ_ERR_LOST_FRAMES:
            case TPJ_ERR_FOLLOWING_ERROR:
            case TPJ_ERR_OVERRUN:
            case TPJ_ERR_DRIVE_STATE:
                return true;
            default:
                return false;
        }
    }

    detail::Owned<TpjExecutor> handle_;
};

}  // namespace tpj

#endif  // TPJ_HPP
