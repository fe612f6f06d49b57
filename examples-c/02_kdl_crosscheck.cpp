// 02: cross-check tpj's inverse dynamics against KDL (orocos_kdl + kdl_parser), an
// independent implementation of the recursive Newton-Euler algorithm, on the same URDF.
//
//   02_kdl_crosscheck robot.urdf [samples [base_link tip_link]]
//
// Without link names, the chain runs from the URDF's root to its single leaf, found by
// KDL independently of tpj's own default (so the defaults are cross-checked too).
// Exits non-zero when any torque differs by more than 1e-9 relative (to the torque
// scale of the sample). Coulomb friction, which KDL does not model, is added to KDL's
// torques from the limits tpj reports.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/tree.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include "tpj.h"

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3 && argc != 5) {
        std::fprintf(stderr, "usage: %s robot.urdf [samples [base_link tip_link]]\n", argv[0]);
        return 2;
    }
    const int samples = argc > 2 ? std::atoi(argv[2]) : 200;

    KDL::Tree tree;
    if (!kdl_parser::treeFromFile(argv[1], tree)) {
        std::fprintf(stderr, "kdl_parser could not read %s\n", argv[1]);
        return 2;
    }
    std::string base = tree.getRootSegment()->first, tip;
    for (const auto &segment : tree.getSegments())
        if (GetTreeElementChildren(segment.second).empty()) {
            if (!tip.empty()) {
                std::fprintf(stderr, "the URDF has several leaves: give base_link and tip_link\n");
                return 2;
            }
            tip = segment.first;
        }
    const char *base_arg = argc == 5 ? argv[3] : nullptr, *tip_arg = argc == 5 ? argv[4] : nullptr;
    if (base_arg) base = base_arg;
    if (tip_arg) tip = tip_arg;
    KDL::Chain chain;
    if (!tree.getChain(base, tip, chain)) {
        std::fprintf(stderr, "KDL has no chain %s -> %s\n", base.c_str(), tip.c_str());
        return 2;
    }
    TpjRobot *robot = nullptr;
    TpjStatus st = tpj_robot_load_urdf(argv[1], base_arg, tip_arg, &robot);
    if (st != TPJ_OK) {
        char msg[512];
        tpj_last_error(msg, sizeof msg);
        std::fprintf(stderr, "tpj_robot_load_urdf: %s: %s\n", tpj_status_name(st), msg);
        return 1;
    }
    size_t n = 0;
    tpj_robot_dof(robot, &n);
    if (n != chain.getNrOfJoints()) {
        std::fprintf(stderr, "dof differs: tpj %zu, KDL %u\n", n, chain.getNrOfJoints());
        return 1;
    }
    std::vector<double> lower(n), upper(n), friction(n);
    tpj_robot_limits(robot, lower.data(), upper.data(), nullptr, nullptr, friction.data());

    KDL::ChainIdSolver_RNE kdl(chain, KDL::Vector(0.0, 0.0, -9.81));
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    KDL::JntArray q(n), qd(n), qdd(n), tau_kdl(n);
    KDL::Wrenches no_external(chain.getNrOfSegments(), KDL::Wrench::Zero());
    std::vector<double> vq(n), vqd(n), vqdd(n), tau(n);
    double worst = 0.0;
    for (int k = 0; k < samples; ++k) {
        for (size_t j = 0; j < n; ++j) {
            double lo = std::isfinite(lower[j]) ? lower[j] : -M_PI;
            double hi = std::isfinite(upper[j]) ? upper[j] : M_PI;
            vq[j] = q(j) = lo + (hi - lo) * 0.5 * (unit(rng) + 1.0);
            vqd[j] = qd(j) = 2.0 * unit(rng);
            vqdd[j] = qdd(j) = 5.0 * unit(rng);
        }
        if (kdl.CartToJnt(q, qd, qdd, no_external, tau_kdl) < 0) {
            std::fprintf(stderr, "KDL RNE failed\n");
            return 1;
        }
        st = tpj_robot_inverse_dynamics(robot, vq.data(), vqd.data(), vqdd.data(), tau.data());
        if (st != TPJ_OK) return 1;
        double scale = 1.0;
        for (size_t j = 0; j < n; ++j) scale = std::fmax(scale, std::fabs(tau_kdl(j)));
        for (size_t j = 0; j < n; ++j) {
            double sign = vqd[j] > 0 ? 1.0 : (vqd[j] < 0 ? -1.0 : 0.0);
            double err = std::fabs(tau[j] - (tau_kdl(j) + friction[j] * sign)) / scale;
            if (err > worst) worst = err;
            if (err > 1e-9) {
                std::fprintf(stderr, "sample %d joint %zu: tpj %.12g, KDL %.12g (+friction %.3g)\n", k, j, tau[j],
                             tau_kdl(j), friction[j] * sign);
                return 1;
            }
        }
    }
    std::printf("%s (%s -> %s): %d samples, %zu joints, worst relative torque difference to KDL %.2e\n", argv[1], base.c_str(), tip.c_str(), samples, n,
                worst);
    tpj_robot_free(robot);
    return 0;
}
