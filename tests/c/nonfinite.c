/*
 * NaN, +inf and -inf in every floating-point input of the C ABI, arrays element by
 * element: waypoints, breakpoints and coefficients, every limit array of the plan and of
 * the stats options, the plan's scalar options, gravity, the inverse-dynamics state, and
 * the s / t of the evaluation functions. A bad value is TPJ_ERR_INVALID_ARGUMENT naming the
 * argument and element (and leaves out-handles NULL and the robot's gravity unchanged);
 * an infinite s or t is clamped (TPJ_CLAMPED, the value at the bound), a NaN one rejected.
 *
 *   nonfinite robots/industrial6.urdf
 */
#include "fixtures.h"

#define N FIXTURE_DOF

static const double BAD[3] = {NAN, INFINITY, -INFINITY};

/* `call` fails with TPJ_ERR_INVALID_ARGUMENT, naming `name` (e.g. "tau_max[3]") and
 * saying it must be finite. */
#define CHECK_NONFINITE(call, name)                                    \
    do {                                                               \
        char needle_[96];                                              \
        snprintf(needle_, sizeof needle_, "`%s`", (name));             \
        CHECK_ERROR(call, TPJ_ERR_INVALID_ARGUMENT, needle_);          \
        CHECK_ERROR(call, TPJ_ERR_INVALID_ARGUMENT, "must be finite"); \
    } while (0)

static void paths(void) {
    double w[3 * N];
    char name[64];
    TpjPath *path = NULL;
    for (int b = 0; b < 3; ++b)
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < N; ++j) {
                memcpy(w, fixture_waypoints(), sizeof w);
                w[i * N + j] = BAD[b];
                snprintf(name, sizeof name, "waypoints[%d][%d]", i, j);
                path = POISON(TpjPath);
                CHECK_NONFINITE(tpj_path_from_waypoints(w, 3, N, &path), name);
                CHECK_RESET(path);
            }

    /* Two cubic segments on two joints: q_j(s) = (j + 1) s^3 on [0, 2], written on the
     * second segment in powers of u = s - 1. */
    enum { K = 2, DEG = 3, D = 2 };
    const double breaks0[K + 1] = {0.0, 1.0, 2.0};
    double coeffs0[(DEG + 1) * K * D];
    for (int j = 0; j < D; ++j) {
        double scale = j + 1.0;
        /* segment 0: scale * s^3; segment 1: scale * (1 + 3 u + 3 u^2 + u^3), u = s - 1 */
        const double seg0[4] = {scale, 0.0, 0.0, 0.0}, seg1[4] = {scale, 3.0 * scale, 3.0 * scale, scale};
        for (int m = 0; m <= DEG; ++m) {
            coeffs0[(m * K + 0) * D + j] = seg0[m];
            coeffs0[(m * K + 1) * D + j] = seg1[m];
        }
    }
    CHECK_OK(tpj_path_from_ppoly(breaks0, K + 1, coeffs0, DEG, D, &path));
    tpj_path_free(path);
    for (int b = 0; b < 3; ++b) {
        for (int k = 0; k <= K; ++k) {
            double breaks[K + 1];
            memcpy(breaks, breaks0, sizeof breaks);
            breaks[k] = BAD[b];
            snprintf(name, sizeof name, "breaks[%d]", k);
            path = POISON(TpjPath);
            CHECK_NONFINITE(tpj_path_from_ppoly(breaks, K + 1, coeffs0, DEG, D, &path), name);
            CHECK_RESET(path);
        }
        for (int i = 0; i < (DEG + 1) * K * D; ++i) {
            double coeffs[(DEG + 1) * K * D];
            memcpy(coeffs, coeffs0, sizeof coeffs);
            coeffs[i] = BAD[b];
            snprintf(name, sizeof name, "coeffs[%d]", i);
            path = POISON(TpjPath);
            CHECK_NONFINITE(tpj_path_from_ppoly(breaks0, K + 1, coeffs, DEG, D, &path), name);
            CHECK_RESET(path);
        }
    }
}

/* s and t: NaN is rejected by name, +-inf clamped to the bound. */
static void evaluation(const TpjPath *path, const TpjTrajectory *traj, double duration) {
    double s0 = 0.0, s1 = 0.0, q[4][N], ref[4][N];
    tpj_path_domain(path, &s0, &s1);
    CHECK_ERROR(tpj_path_eval(path, NAN, q[0], q[1], q[2], q[3]), TPJ_ERR_INVALID_ARGUMENT, "`s`");
    CHECK_ERROR(tpj_path_eval(path, NAN, NULL, NULL, NULL, NULL), TPJ_ERR_INVALID_ARGUMENT, "`s`");
    CHECK_OK(tpj_path_eval(path, s1, ref[0], ref[1], ref[2], ref[3]));
    CHECK(tpj_path_eval(path, INFINITY, q[0], q[1], q[2], q[3]) == TPJ_CLAMPED, "s = inf is clamped");
    CHECK(same_bits(q[0], ref[0], 4 * N), "q(s = inf) is not q(s_end)");
    CHECK_OK(tpj_path_eval(path, s0, ref[0], ref[1], ref[2], ref[3]));
    CHECK(tpj_path_eval(path, -INFINITY, q[0], q[1], q[2], q[3]) == TPJ_CLAMPED, "s = -inf is clamped");
    CHECK(same_bits(q[0], ref[0], 4 * N), "q(s = -inf) is not q(s_start)");

    double tau[N], tau_ref[N];
    CHECK_ERROR(tpj_trajectory_torque(traj, NAN, tau), TPJ_ERR_INVALID_ARGUMENT, "`t`");
    CHECK_ERROR(tpj_trajectory_sample(traj, NAN, NULL, NULL, NULL, NULL), TPJ_ERR_INVALID_ARGUMENT, "`t`");
    const double ends[2] = {INFINITY, -INFINITY};
    for (int e = 0; e < 2; ++e) {
        double bound = e == 0 ? duration : 0.0;
        CHECK_OK(tpj_trajectory_sample(traj, bound, ref[0], ref[1], ref[2], ref[3]));
        CHECK(tpj_trajectory_sample(traj, ends[e], q[0], q[1], q[2], q[3]) == TPJ_CLAMPED, "t = %g clamped", ends[e]);
        CHECK(same_bits(q[0], ref[0], 4 * N), "sample at t = %g is not the one at %g", ends[e], bound);
        CHECK_OK(tpj_trajectory_torque(traj, bound, tau_ref));
        CHECK(tpj_trajectory_torque(traj, ends[e], tau) == TPJ_CLAMPED, "torque at t = %g clamped", ends[e]);
        CHECK(same_bits(tau, tau_ref, N), "torque at t = %g is not the one at %g", ends[e], bound);
    }
}

static void robot_inputs(TpjRobot *robot) {
    const double q0[N] = {0.1, -0.4, 0.7, 0.2, -0.3, 0.5}, qd0[N] = {0.2, 0.1, -0.3, 0.4, 0.1, -0.1};
    const double qdd0[N] = {1.0, -2.0, 0.5, 0.3, 3.0, -1.0};
    double tau[N], tau_before[N], tau_after[N], state[3][N];
    const char *names[3] = {"q", "qd", "qdd"};
    char name[32];
    CHECK_OK(tpj_robot_inverse_dynamics(robot, q0, qd0, qdd0, tau_before));
    for (int b = 0; b < 3; ++b)
        for (int a = 0; a < 3; ++a)
            for (int j = 0; j < N; ++j) {
                memcpy(state[0], q0, sizeof q0);
                memcpy(state[1], qd0, sizeof qd0);
                memcpy(state[2], qdd0, sizeof qdd0);
                state[a][j] = BAD[b];
                snprintf(name, sizeof name, "%s[%d]", names[a], j);
                CHECK_NONFINITE(tpj_robot_inverse_dynamics(robot, state[0], state[1], state[2], tau), name);
            }

    for (int b = 0; b < 3; ++b)
        for (int i = 0; i < 3; ++i) {
            double g[3] = {0.0, 0.0, -9.81};
            g[i] = BAD[b];
            snprintf(name, sizeof name, "gravity[%d]", i);
            CHECK_NONFINITE(tpj_robot_set_gravity(robot, g), name);
        }
    /* The rejected gravity was not applied. */
    CHECK_OK(tpj_robot_inverse_dynamics(robot, q0, qd0, qdd0, tau_after));
    CHECK(same_bits(tau_before, tau_after, N), "a rejected gravity changed the dynamics");
}

/* Every limit array of TpjPlanOptions, element by element, and the scalar options. */
static void plan_options(const TpjRobot *robot, const TpjPath *path) {
    double effort[N], velocity[N];
    tpj_robot_limits(robot, NULL, NULL, velocity, effort, NULL);
    double tau_min[N], tau_max[N], qd_max[N], qdd_max[N], jerk_max[N];
    double *arrays[5] = {tau_min, tau_max, qd_max, qdd_max, jerk_max};
    const char *names[5] = {"tau_min", "tau_max", "qd_max", "qdd_max", "jerk_max"};
    char name[32];
    TpjPlanOptions opt;
    tpj_plan_options_default(&opt);
    opt.method = TPJ_METHOD_JERK;
    opt.tau_min = tau_min;
    opt.tau_max = tau_max;
    opt.qd_max = qd_max;
    opt.qdd_max = qdd_max;
    opt.jerk_max = jerk_max;
    for (int b = 0; b < 3; ++b)
        for (int a = 0; a < 5; ++a)
            for (int j = 0; j < N; ++j) {
                for (int i = 0; i < N; ++i) {
                    tau_min[i] = -effort[i];
                    tau_max[i] = effort[i];
                    qd_max[i] = velocity[i];
                    qdd_max[i] = 50.0;
                    jerk_max[i] = 250.0;
                }
                arrays[a][j] = BAD[b];
                snprintf(name, sizeof name, "%s[%d]", names[a], j);
                TpjTrajectory *traj = POISON(TpjTrajectory);
                CHECK_NONFINITE(tpj_plan(robot, path, &opt, &traj), name);
                CHECK_RESET(traj);
            }

    tpj_plan_options_default(&opt);
    for (int b = 0; b < 3; ++b) {
        double *fields[4] = {&opt.sdot_start, &opt.sdot_end, &opt.servo_period, &opt.integration_step};
        const char *field_names[4] = {"`sdot_start`", "`sdot_end`", "`servo_period`", "`integration_step`"};
        for (int k = 0; k < 4; ++k) {
            TpjPlanOptions good = opt;
            *fields[k] = BAD[b];
            TpjTrajectory *traj = POISON(TpjTrajectory);
            CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, field_names[k]);
            CHECK_RESET(traj);
            opt = good;
        }
    }
}

static void stats_options(const TpjTrajectory *traj, const TpjRobot *robot) {
    double effort[N], velocity[N];
    tpj_robot_limits(robot, NULL, NULL, velocity, effort, NULL);
    double tau_min[N], tau_max[N], qd_max[N], jerk_max[N];
    double *arrays[4] = {tau_min, tau_max, qd_max, jerk_max};
    const char *names[4] = {"tau_min", "tau_max", "qd_max", "jerk_max"};
    char name[32];
    TpjStatsOptions opt;
    tpj_stats_options_default(&opt);
    opt.tau_min = tau_min;
    opt.tau_max = tau_max;
    opt.qd_max = qd_max;
    opt.jerk_max = jerk_max;
    TpjTrajectoryStats st;
    memset(&st, 0, sizeof st);
    st.struct_size = (uint32_t)sizeof st;
    st.duration = -3.0;
    for (int b = 0; b < 3; ++b)
        for (int a = 0; a < 4; ++a)
            for (int j = 0; j < N; ++j) {
                for (int i = 0; i < N; ++i) {
                    tau_min[i] = -effort[i];
                    tau_max[i] = effort[i];
                    qd_max[i] = velocity[i];
                    jerk_max[i] = 250.0;
                }
                arrays[a][j] = BAD[b];
                snprintf(name, sizeof name, "%s[%d]", names[a], j);
                CHECK_NONFINITE(tpj_trajectory_stats(traj, &opt, &st), name);
            }
    tpj_stats_options_default(&opt);
    opt.dt = -INFINITY; /* NaN and +inf: stats.c */
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "options->dt");
    CHECK(st.duration == -3.0, "a failed tpj_trajectory_stats wrote its output");
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    paths();
    evaluation(f.path, f.traj, f.duration);
    robot_inputs(f.robot);
    plan_options(f.robot, f.path);
    stats_options(f.traj, f.robot);
    fixture_free(&f);
    return finish("every NaN and inf input is rejected by name or clamped");
}
