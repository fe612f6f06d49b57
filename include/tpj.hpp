// tpj.hpp: a small header-only C++17 layer over the C API of tpj.h.
//
// What it adds, and nothing more:
//   * ownership: tpj::Robot, tpj::Path and tpj::Trajectory are std::unique_ptr with a
//     deleter that calls the matching tpj_*_free, so a handle is freed exactly once, also
//     when an exception unwinds the stack. The functions below take raw handles
//     (`robot.get()`): they borrow, never take ownership; pass the same to any function of
//     tpj.h this header does not wrap. A Trajectory stays valid after the Robot and Path
//     it was planned from are gone.
//   * errors as exceptions: every wrapper throws tpj::Error (a std::runtime_error) when the
//     C call fails; it carries the TpjStatus and the message of tpj_last_error(), read on
//     the failing thread at once. TPJ_CLAMPED is a success and is returned, not thrown.
//
// Why exceptions: planning, loading and path building run outside any real-time loop,
// where a thrown error with its message is the clearest report and RAII frees what was
// built so far. The real-time calls (tpj_trajectory_sample, tpj_trajectory_torque) are
// left to tpj.h on purpose: call them directly in a servo loop, where neither an
// exception nor a std::string belongs; `tpj::check` turns their status into an exception
// where that is wanted (e.g. in offline post-processing).
//
// Units are those of tpj.h: rad (or m), rad/s, rad/s^2, rad/s^3, N*m, s. Vectors hold one
// value per joint, waypoints are row-major (n_waypoints x dof).
//
// Thread safety is that of the C API: a Trajectory is immutable and may be sampled from
// several threads at once; a Robot may be shared while nothing changes it (e.g. through
// tpj_robot_set_gravity); the error message is per thread, so an Error holds the message
// of the thread that threw it.
//
// Requires only the C++17 standard library and tpj.h; link with libtpj.
#ifndef TPJ_HPP
#define TPJ_HPP

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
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

// Frees any tpj handle; the deleter of the owning pointers below.
struct Deleter {
    void operator()(TpjRobot *p) const noexcept { tpj_robot_free(p); }
    void operator()(TpjPath *p) const noexcept { tpj_path_free(p); }
    void operator()(TpjTrajectory *p) const noexcept { tpj_trajectory_free(p); }
};
using Robot = std::unique_ptr<TpjRobot, Deleter>;
using Path = std::unique_ptr<TpjPath, Deleter>;
using Trajectory = std::unique_ptr<TpjTrajectory, Deleter>;

// Loads a URDF file and builds the chain base_link -> tip_link (empty: the root link and
// the single leaf link).
inline Robot load_urdf(const std::string &file, const std::string &base_link = {},
                       const std::string &tip_link = {}) {
    TpjRobot *robot = nullptr;
    check(tpj_robot_load_urdf(file.c_str(), base_link.empty() ? nullptr : base_link.c_str(),
                              tip_link.empty() ? nullptr : tip_link.c_str(), &robot),
          "tpj_robot_load_urdf");
    return Robot(robot);
}

inline std::size_t dof(const TpjRobot *robot) {
    std::size_t n = 0;
    check(tpj_robot_dof(robot, &n), "tpj_robot_dof");
    return n;
}

// The URDF limits of each joint (see tpj_robot_limits): position range (rad or m; +-inf
// for continuous joints), velocity (rad/s), effort (N*m) and Coulomb friction (N*m).
struct Limits {
    std::vector<double> lower, upper, velocity, effort, friction;
};

inline Limits limits(const TpjRobot *robot) {
    const std::size_t n = dof(robot);
    Limits l{std::vector<double>(n), std::vector<double>(n), std::vector<double>(n),
             std::vector<double>(n), std::vector<double>(n)};
    check(tpj_robot_limits(robot, l.lower.data(), l.upper.data(), l.velocity.data(), l.effort.data(),
                           l.friction.data()),
          "tpj_robot_limits");
    return l;
}

// The quintic spline through `n_waypoints` waypoints of `dof` joints, row-major.
inline Path path_from_waypoints(const double *waypoints, std::size_t n_waypoints, std::size_t dof) {
    TpjPath *path = nullptr;
    check(tpj_path_from_waypoints(waypoints, n_waypoints, dof, &path), "tpj_path_from_waypoints");
    return Path(path);
}

// The same from a row-major vector; its size must be a multiple of `dof`.
inline Path path_from_waypoints(const std::vector<double> &waypoints, std::size_t dof) {
    if (dof == 0 || waypoints.size() % dof != 0)
        throw Error(TPJ_ERR_INVALID_ARGUMENT,
                    "tpj::path_from_waypoints: waypoints.size() = " + std::to_string(waypoints.size()) +
                        " is not a multiple of dof = " + std::to_string(dof));
    return path_from_waypoints(waypoints.data(), waypoints.size() / dof, dof);
}

// The default options (torque method, 500 grid points, URDF limits, rest to rest). The
// limit arrays set afterwards must outlive the call to plan() only.
inline TpjPlanOptions plan_options() {
    TpjPlanOptions options;
    check(tpj_plan_options_default(&options), "tpj_plan_options_default");
    return options;
}

inline Trajectory plan(const TpjRobot *robot, const TpjPath *path, const TpjPlanOptions &options) {
    TpjTrajectory *trajectory = nullptr;
    check(tpj_plan(robot, path, &options, &trajectory), "tpj_plan");
    return Trajectory(trajectory);
}

// Duration T, s.
inline double duration(const TpjTrajectory *trajectory) {
    double t = 0.0;
    check(tpj_trajectory_duration(trajectory, &t), "tpj_trajectory_duration");
    return t;
}

inline std::size_t dof(const TpjTrajectory *trajectory) {
    std::size_t n = 0;
    check(tpj_trajectory_dof(trajectory, &n), "tpj_trajectory_dof");
    return n;
}

// Throws unless the loaded library has the ABI major version this header was built with.
inline void check_version() {
    const unsigned major = tpj_version() >> 16;
    if (major != TPJ_VERSION_MAJOR)
        throw Error(TPJ_ERR_UNSUPPORTED,
                    std::string("tpj::check_version: libtpj ") + tpj_version_string() + " has ABI " +
                        std::to_string(major) + ", tpj.h expects " + std::to_string(TPJ_VERSION_MAJOR));
}

}  // namespace tpj

#endif  // TPJ_HPP
