// The C++ side of the out-of-tree consumer: tpj.h and tpj.hpp in strict C++17, the owning
// handles and exceptions of tpj.hpp, and a planning error that must name its argument.
//
//   consumer_cpp        exit 0 when all holds
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <tpj.hpp>

namespace {

const char kPendulum[] =
    "<robot name='pendulum'><link name='base'/>"
    "<link name='arm'><inertial><origin xyz='0.3 0 0'/><mass value='1.5'/>"
    "<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    "<joint name='j' type='revolute'><parent link='base'/><child link='arm'/><axis xyz='0 1 0'/>"
    "<limit lower='-3' upper='3' effort='20' velocity='4'/></joint></robot>";

}  // namespace

int main() {
    try {
        tpj::check_version();
        const tpj::Robot robot = tpj::Robot::parse_urdf(kPendulum);
        const tpj::Path path = tpj::Path::from_waypoints(std::vector<double>{0.0, 0.8, 1.5}, 1);

        tpj::PlanOptions options;
        const tpj::Trajectory fast = tpj::plan(robot, path, options);
        options.method = TPJ_METHOD_JERK;
        options.jerk_max = {250.0};
        const tpj::Trajectory smooth = tpj::plan(robot, path, options);
        const double t_fast = fast.duration(), t_smooth = smooth.duration();
        std::printf("pendulum 0 -> 1.5 rad: %.4f s torque-limited, %.4f s torque- and jerk-limited\n", t_fast,
                    t_smooth);
        if (!(t_fast > 0.0 && t_smooth >= t_fast)) {
            std::fprintf(stderr, "consumer_cpp: a jerk limit cannot make the motion faster\n");
            return 1;
        }

        options.jerk_max = {-1.0};
        try {
            tpj::plan(robot, path, options);
            std::fprintf(stderr, "consumer_cpp: a negative jerk limit was accepted\n");
            return 1;
        } catch (const tpj::Error &e) {
            if (e.status() != TPJ_ERR_INVALID_ARGUMENT || e.message().find("jerk_max") == std::string::npos) {
                std::fprintf(stderr, "consumer_cpp: unexpected error for a negative jerk limit: %s\n", e.what());
                return 1;
            }
        }
        return 0;
    } catch (const tpj::Error &e) {
        std::fprintf(stderr, "consumer_cpp: %s\n", e.what());
        return 1;
    }
}
