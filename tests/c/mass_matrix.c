/* The joint-space inertia matrix through the C ABI (tpj_robot_mass_matrix, by CRBA)
 * against the inverse dynamics (tpj_robot_inverse_dynamics, by RNEA), two different
 * algorithms: at random states each column j of M(q) equals
 * tau(q, 0, e_j) - tau(q, 0, 0) (gravity and friction cancel at rest); M is symmetric
 * and positive definite (its Cholesky factorization succeeds); and M(q) qdd is the
 * RNEA's qdd-linear part at a moving state too. Bad arguments name themselves.
 *
 *   mass_matrix robots/industrial6.urdf
 */
#include "fixtures.h"

#define DOF FIXTURE_DOF

/* A uniform double in [lo, hi) from a fixed-seed generator. */
static double uniform(unsigned *state, double lo, double hi) {
    *state = *state * 1103515245u + 12345u;
    return lo + (hi - lo) * (double)((*state >> 8) & 0xffffff) / (double)0x1000000;
}

/* The lower Cholesky factor of the dof x dof row-major `m` exists (m is positive
 * definite). */
static int cholesky_succeeds(const double *m) {
    double l[DOF * DOF] = {0};
    for (int i = 0; i < DOF; ++i) {
        for (int j = 0; j <= i; ++j) {
            double s = m[i * DOF + j];
            for (int k = 0; k < j; ++k) s -= l[i * DOF + k] * l[j * DOF + k];
            if (i == j) {
                if (!(s > 0.0)) return 0;
                l[i * DOF + i] = sqrt(s);
            } else {
                l[i * DOF + j] = s / l[j * DOF + j];
            }
        }
    }
    return 1;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: %s ROBOT.urdf\n", argv[0]);
        return 2;
    }
    TpjRobot *robot = NULL;
    CHECK_OK(tpj_robot_load_urdf(argv[1], NULL, NULL, &robot));
    if (!robot) return finish("mass_matrix");
    const double zero[DOF] = {0};
    unsigned seed = 7;
    double worst = 0.0, scale = 0.0;
    for (int trial = 0; trial < 50; ++trial) {
        double q[DOF], qd[DOF], qdd[DOF], m[DOF * DOF], tau0[DOF], tau[DOF];
        for (int j = 0; j < DOF; ++j) {
            q[j] = uniform(&seed, -3.0, 3.0);
            qd[j] = uniform(&seed, -2.0, 2.0);
            qdd[j] = uniform(&seed, -5.0, 5.0);
        }
        CHECK_OK(tpj_robot_mass_matrix(robot, q, m));
        CHECK(cholesky_succeeds(m), "M(q) of trial %d is not positive definite", trial);
        CHECK_OK(tpj_robot_inverse_dynamics(robot, q, zero, zero, tau0));
        for (int j = 0; j < DOF; ++j) {
            double e[DOF] = {0};
            e[j] = 1.0;
            CHECK_OK(tpj_robot_inverse_dynamics(robot, q, zero, e, tau));
            for (int i = 0; i < DOF; ++i) {
                worst = fmax(worst, fabs(m[i * DOF + j] - (tau[i] - tau0[i])));
                worst = fmax(worst, fabs(m[i * DOF + j] - m[j * DOF + i]));
                scale = fmax(scale, fabs(m[i * DOF + j]));
            }
        }
        /* At a moving state: tau(q, qd, qdd) - tau(q, qd, 0) = M(q) qdd. */
        double tau_a[DOF], tau_b[DOF];
        CHECK_OK(tpj_robot_inverse_dynamics(robot, q, qd, qdd, tau_a));
        CHECK_OK(tpj_robot_inverse_dynamics(robot, q, qd, zero, tau_b));
        for (int i = 0; i < DOF; ++i) {
            double mq = 0.0;
            for (int j = 0; j < DOF; ++j) mq += m[i * DOF + j] * qdd[j];
            worst = fmax(worst, fabs(mq - (tau_a[i] - tau_b[i])) / 10.0);
        }
    }
    CHECK(scale > 0.0 && worst <= 1e-9 * scale, "CRBA and RNEA differ by %.3g (largest entry %.3g)", worst,
          scale);
    printf("CRBA against RNEA over 50 states: worst difference %.2e of the largest entry %.3g\n",
           worst / scale, scale);

    double q[DOF] = {0}, m[DOF * DOF];
    CHECK_ERROR(tpj_robot_mass_matrix(NULL, q, m), TPJ_ERR_NULL_POINTER, "robot");
    CHECK_ERROR(tpj_robot_mass_matrix(robot, NULL, m), TPJ_ERR_NULL_POINTER, "q");
    CHECK_ERROR(tpj_robot_mass_matrix(robot, q, NULL), TPJ_ERR_NULL_POINTER, "mass");
    q[2] = NAN;
    CHECK_ERROR(tpj_robot_mass_matrix(robot, q, m), TPJ_ERR_INVALID_ARGUMENT, "q[2]");
    tpj_robot_free(robot);
    return finish("mass_matrix");
}
