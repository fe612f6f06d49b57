/*
 * NULL for every pointer argument of every tpj function, one argument at a time: a
 * required pointer gives TPJ_ERR_NULL_POINTER with a message naming that argument (and
 * the function), and a failing constructor leaves its out-handle NULL; where the header
 * allows NULL (optional outputs, default options, default links, limit arrays, the free
 * functions) the call succeeds and does what the header says NULL means.
 *
 *   null_arguments robots/industrial6.urdf
 */
#include "fixtures.h"

#define N FIXTURE_DOF

/* The NULL argument `arg` of `call` is reported by name. */
#define CHECK_NULL(call, arg) CHECK_ERROR(call, TPJ_ERR_NULL_POINTER, "argument `" arg "` is NULL")

static void constructors(const char *urdf) {
    const double *w = fixture_waypoints();
    TpjPath *path = POISON(TpjPath);
    TpjRobot *robot = POISON(TpjRobot);

    CHECK_NULL(tpj_path_from_waypoints(w, 3, N, NULL), "path");
    CHECK_NULL(tpj_path_from_waypoints(NULL, 3, N, &path), "waypoints");
    CHECK_RESET(path);
    path = POISON(TpjPath);
    /* NULL is an error even when there is nothing to read. */
    CHECK_NULL(tpj_path_from_waypoints(NULL, 0, N, &path), "waypoints");
    CHECK_RESET(path);

    /* A cubic through (0, 0), (1, 1) on one joint: q = s. */
    const double breaks[2] = {0.0, 1.0}, coeffs[4] = {0.0, 0.0, 1.0, 0.0};
    path = POISON(TpjPath);
    CHECK_NULL(tpj_path_from_ppoly(NULL, 2, coeffs, 3, 1, &path), "breaks");
    CHECK_RESET(path);
    path = POISON(TpjPath);
    CHECK_NULL(tpj_path_from_ppoly(breaks, 2, NULL, 3, 1, &path), "coeffs");
    CHECK_RESET(path);
    CHECK_NULL(tpj_path_from_ppoly(breaks, 2, coeffs, 3, 1, NULL), "path");
    CHECK_OK(tpj_path_from_ppoly(breaks, 2, coeffs, 3, 1, &path));
    tpj_path_free(path);

    CHECK_NULL(tpj_robot_load_urdf(NULL, NULL, NULL, &robot), "path");
    CHECK_RESET(robot);
    CHECK_NULL(tpj_robot_load_urdf(urdf, NULL, NULL, NULL), "robot");
    robot = POISON(TpjRobot);
    CHECK_NULL(tpj_robot_parse_urdf(NULL, 100, NULL, NULL, &robot), "xml");
    CHECK_RESET(robot);
    const char *xml = "<robot name='r'><link name='a'/></robot>";
    CHECK_NULL(tpj_robot_parse_urdf(xml, strlen(xml), NULL, NULL, NULL), "robot");

    /* NULL links are the root and the single leaf: the same chain as naming them. */
    TpjRobot *named = NULL, *by_default = NULL, *from_root = NULL, *to_leaf = NULL;
    CHECK_OK(tpj_robot_load_urdf(urdf, "base_link", "flange", &named));
    CHECK_OK(tpj_robot_load_urdf(urdf, NULL, NULL, &by_default));
    CHECK_OK(tpj_robot_load_urdf(urdf, NULL, "flange", &from_root));
    CHECK_OK(tpj_robot_load_urdf(urdf, "base_link", NULL, &to_leaf));
    /* A shorter chain, to see that the names are used at all. */
    TpjRobot *part = NULL;
    CHECK_OK(tpj_robot_load_urdf(urdf, "link_2", NULL, &part));
    size_t d[5] = {0, 0, 0, 0, 0};
    tpj_robot_dof(named, &d[0]);
    tpj_robot_dof(by_default, &d[1]);
    tpj_robot_dof(from_root, &d[2]);
    tpj_robot_dof(to_leaf, &d[3]);
    tpj_robot_dof(part, &d[4]);
    CHECK(d[0] == N && d[1] == N && d[2] == N && d[3] == N, "dof %zu %zu %zu %zu", d[0], d[1], d[2], d[3]);
    CHECK(d[4] == 4, "link_2 -> flange has %zu joints, expected 4", d[4]);
    /* Same dynamics: torques at one state agree bit for bit. */
    const double q[N] = {0.1, -0.4, 0.7, 0.2, -0.3, 0.5}, qd[N] = {0.2, 0.1, -0.3, 0.4, 0.0, -0.1};
    const double qdd[N] = {1.0, -2.0, 0.5, 0.0, 3.0, -1.0};
    double t0[N], t1[N];
    CHECK_OK(tpj_robot_inverse_dynamics(named, q, qd, qdd, t0));
    CHECK_OK(tpj_robot_inverse_dynamics(by_default, q, qd, qdd, t1));
    CHECK(same_bits(t0, t1, N), "NULL links give other dynamics than base_link -> flange");
    tpj_robot_free(named);
    tpj_robot_free(by_default);
    tpj_robot_free(from_root);
    tpj_robot_free(to_leaf);
    tpj_robot_free(part);
}

static void robot_queries(TpjRobot *robot) {
    size_t dof = 0;
    CHECK_NULL(tpj_robot_dof(NULL, &dof), "robot");
    CHECK_NULL(tpj_robot_limits(NULL, NULL, NULL, NULL, NULL, NULL), "robot");

    /* Every output of tpj_robot_limits is optional: with any one of them NULL the others
     * are what a call with all of them gives. */
    double all[5][N], one[5][N];
    CHECK_OK(tpj_robot_limits(robot, all[0], all[1], all[2], all[3], all[4]));
    CHECK_OK(tpj_robot_limits(robot, NULL, NULL, NULL, NULL, NULL));
    for (int skip = 0; skip < 5; ++skip) {
        double *out[5];
        for (int k = 0; k < 5; ++k) {
            for (int j = 0; j < N; ++j) one[k][j] = -12345.0;
            out[k] = k == skip ? NULL : one[k];
        }
        CHECK_OK(tpj_robot_limits(robot, out[0], out[1], out[2], out[3], out[4]));
        for (int k = 0; k < 5; ++k)
            CHECK(k == skip ? one[k][0] == -12345.0 : same_bits(one[k], all[k], N),
                  "tpj_robot_limits with output %d NULL: output %d differs", skip, k);
    }

    /* Names: the robot is required, the length output optional, a NULL buffer of length
     * 0 only asks for the length. */
    char name[64];
    size_t length = 0;
    CHECK_NULL(tpj_robot_joint_name(NULL, 0, name, sizeof name, &length), "robot");
    CHECK_NULL(tpj_robot_base_link(NULL, name, sizeof name, &length), "robot");
    CHECK_NULL(tpj_robot_tip_link(NULL, name, sizeof name, &length), "robot");
    CHECK_NULL(tpj_robot_joint_name(robot, 0, NULL, 1, &length), "buffer");
    CHECK_OK(tpj_robot_joint_name(robot, 0, name, sizeof name, NULL));
    CHECK_OK(tpj_robot_tip_link(robot, NULL, 0, &length));
    CHECK(length == strlen("flange"), "tip link length %zu", length);
    size_t count = 0;
    double position = 0.0;
    CHECK_NULL(tpj_robot_branch_count(NULL, &count), "robot");
    CHECK_NULL(tpj_robot_branch_count(robot, NULL), "count");
    CHECK_NULL(tpj_robot_branch_joint_name(NULL, 0, name, sizeof name, NULL), "robot");
    CHECK_NULL(tpj_robot_branch_position(NULL, "f", &position), "robot");
    CHECK_NULL(tpj_robot_branch_position(robot, NULL, &position), "joint");
    CHECK_NULL(tpj_robot_branch_position(robot, "f", NULL), "position");
    CHECK_NULL(tpj_robot_set_branch_position(NULL, "f", 0.0), "robot");
    CHECK_NULL(tpj_robot_set_branch_position(robot, NULL, 0.0), "joint");
    /* A payload needs its arrays, except when mass 0 removes it. */
    const double com[3] = {0.0, 0.0, 0.05}, inertia[6] = {1e-3, 0.0, 0.0, 1e-3, 0.0, 1e-3};
    CHECK_NULL(tpj_robot_set_payload(NULL, 1.0, com, inertia), "robot");
    CHECK_NULL(tpj_robot_set_payload(robot, 1.0, NULL, inertia), "com");
    CHECK_NULL(tpj_robot_set_payload(robot, 1.0, com, NULL), "inertia");
    CHECK_OK(tpj_robot_set_payload(robot, 0.0, NULL, NULL));

    const double g[3] = {0.0, 0.0, -9.81};
    CHECK_NULL(tpj_robot_set_gravity(NULL, g), "robot");
    CHECK_NULL(tpj_robot_set_gravity(robot, NULL), "gravity");

    const double q[N] = {0}, qd[N] = {0}, qdd[N] = {0};
    double tau[N];
    CHECK_NULL(tpj_robot_inverse_dynamics(NULL, q, qd, qdd, tau), "robot");
    CHECK_NULL(tpj_robot_inverse_dynamics(robot, NULL, qd, qdd, tau), "q");
    CHECK_NULL(tpj_robot_inverse_dynamics(robot, q, NULL, qdd, tau), "qd");
    CHECK_NULL(tpj_robot_inverse_dynamics(robot, q, qd, NULL, tau), "qdd");
}

static void path_queries(const TpjPath *path) {
    size_t dof = 0;
    double a = 0.0, b = 0.0;
    CHECK_NULL(tpj_path_dof(NULL, &dof), "path");
    CHECK_NULL(tpj_path_dof(path, NULL), "dof");
    CHECK_NULL(tpj_path_domain(NULL, &a, &b), "path");
    CHECK_NULL(tpj_path_domain(path, NULL, &b), "s_start");
    CHECK_NULL(tpj_path_domain(path, &a, NULL), "s_end");
    double q[N];
    CHECK_NULL(tpj_path_eval(NULL, 0.0, q, NULL, NULL, NULL), "path");

    /* Every output of tpj_path_eval is optional. */
    CHECK_OK(tpj_path_domain(path, &a, &b));
    const double s = 0.37 * b;
    double all[4][N], one[4][N];
    CHECK_OK(tpj_path_eval(path, s, all[0], all[1], all[2], all[3]));
    CHECK_OK(tpj_path_eval(path, s, NULL, NULL, NULL, NULL));
    for (int skip = 0; skip < 4; ++skip) {
        double *out[4];
        for (int k = 0; k < 4; ++k) out[k] = k == skip ? NULL : one[k];
        CHECK_OK(tpj_path_eval(path, s, out[0], out[1], out[2], out[3]));
        for (int k = 0; k < 4; ++k)
            if (k != skip) CHECK(same_bits(one[k], all[k], N), "tpj_path_eval with output %d NULL: %d differs", skip, k);
    }
}

static void planning(const TpjRobot *robot, const TpjPath *path, const TpjTrajectory *reference) {
    TpjPlanOptions opt;
    CHECK_OK(tpj_plan_options_default(&opt));
    TpjTrajectory *traj = POISON(TpjTrajectory);
    CHECK_NULL(tpj_plan(NULL, path, &opt, &traj), "robot");
    CHECK_RESET(traj);
    traj = POISON(TpjTrajectory);
    CHECK_NULL(tpj_plan(robot, NULL, &opt, &traj), "path");
    CHECK_RESET(traj);

    /* NULL options are the defaults: the fixture's plan (options NULL) and one with the
     * filled defaults agree bit for bit. */
    double d0 = 0.0, d1 = -1.0;
    tpj_trajectory_duration(reference, &d0);
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_duration(traj, &d1);
    CHECK(d0 == d1, "duration %.17g with NULL options, %.17g with the defaults", d0, d1);
    double q0[N], q1[N];
    tpj_trajectory_sample(reference, 0.5 * d0, q0, NULL, NULL, NULL);
    tpj_trajectory_sample(traj, 0.5 * d0, q1, NULL, NULL, NULL);
    CHECK(same_bits(q0, q1, N), "NULL options plan another trajectory than the defaults");
    tpj_trajectory_free(traj);

    /* NULL limit arrays: tau_max = URDF effort, tau_min = -tau_max, qd_max = URDF velocity,
     * qdd_max none. Passing those values explicitly plans the same trajectory. */
    double velocity[N], effort[N], tau_min[N], half[N], minus_half[N];
    tpj_robot_limits(robot, NULL, NULL, velocity, effort, NULL);
    for (int j = 0; j < N; ++j) {
        tau_min[j] = -effort[j];
        half[j] = 0.5 * effort[j];
        minus_half[j] = -0.5 * effort[j];
    }
    opt.tau_max = effort;
    opt.tau_min = tau_min;
    opt.qd_max = velocity;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_duration(traj, &d1);
    CHECK(d0 == d1, "explicit URDF limits: duration %.17g, NULL limits %.17g", d1, d0);
    tpj_trajectory_free(traj);
    /* tau_min NULL follows a given tau_max: -tau_max, not the URDF effort. */
    double d_half = 0.0, d_half_explicit = -1.0;
    opt.tau_max = half;
    opt.tau_min = NULL;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_duration(traj, &d_half);
    tpj_trajectory_free(traj);
    opt.tau_min = minus_half;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_duration(traj, &d_half_explicit);
    tpj_trajectory_free(traj);
    CHECK(d_half == d_half_explicit && d_half > d0, "half torque: %.17g (tau_min NULL), %.17g (explicit), %.17g full",
          d_half, d_half_explicit, d0);
}

static void trajectory_queries(const TpjTrajectory *traj, double duration) {
    double d = 0.0;
    size_t dof = 0;
    CHECK_NULL(tpj_trajectory_duration(NULL, &d), "trajectory");
    CHECK_NULL(tpj_trajectory_duration(traj, NULL), "duration");
    CHECK_NULL(tpj_trajectory_dof(NULL, &dof), "trajectory");
    CHECK_NULL(tpj_trajectory_dof(traj, NULL), "dof");
    double tau[N];
    CHECK_NULL(tpj_trajectory_torque(NULL, 0.0, tau), "trajectory");

    /* Every output of tpj_trajectory_sample is optional. */
    const double t = 0.41 * duration;
    double all[4][N], one[4][N];
    CHECK_OK(tpj_trajectory_sample(traj, t, all[0], all[1], all[2], all[3]));
    for (int skip = 0; skip < 4; ++skip) {
        double *out[4];
        for (int k = 0; k < 4; ++k) out[k] = k == skip ? NULL : one[k];
        CHECK_OK(tpj_trajectory_sample(traj, t, out[0], out[1], out[2], out[3]));
        for (int k = 0; k < 4; ++k)
            if (k != skip)
                CHECK(same_bits(one[k], all[k], N), "tpj_trajectory_sample with output %d NULL: %d differs", skip, k);
    }

    TpjPlanReport report;
    CHECK_NULL(tpj_plan_report_init(NULL, sizeof report), "report");
    CHECK_OK(tpj_plan_report_setup(&report));
    CHECK_NULL(tpj_trajectory_plan_report(NULL, &report), "trajectory");
    CHECK_NULL(tpj_trajectory_plan_report(traj, NULL), "report");

    TpjStatsOptions sopt;
    TpjTrajectoryStats a, b;
    a.struct_size = b.struct_size = (uint32_t)sizeof a;
    CHECK_NULL(tpj_trajectory_stats(NULL, NULL, &a), "trajectory");
    CHECK_NULL(tpj_trajectory_stats(traj, NULL, NULL), "stats");
    /* NULL options are the defaults. */
    CHECK_OK(tpj_stats_options_default(&sopt));
    CHECK_OK(tpj_trajectory_stats(traj, NULL, &a));
    CHECK_OK(tpj_trajectory_stats(traj, &sopt, &b));
    CHECK(a.samples == b.samples && same_bits(a.istr, b.istr, TPJ_MAX_DOF) &&
              same_bits(a.tau_fraction, b.tau_fraction, TPJ_MAX_DOF) &&
              same_bits(a.jerk_fraction, b.jerk_fraction, TPJ_MAX_DOF),
          "stats with NULL options differ from those with the default options");
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    constructors(argv[1]);
    robot_queries(f.robot);
    path_queries(f.path);
    planning(f.robot, f.path, f.traj);
    trajectory_queries(f.traj, f.duration);

    /* The message names the function too. */
    CHECK_ERROR(tpj_path_dof(NULL, NULL), TPJ_ERR_NULL_POINTER, "tpj_path_dof: ");
    /* Static strings: never NULL. */
    CHECK(tpj_status_name(-1) != NULL && tpj_version_string() != NULL, "static strings");
    /* Freeing NULL is a no-op (twice, to be sure nothing is kept). */
    for (int k = 0; k < 2; ++k) {
        tpj_path_free(NULL);
        tpj_robot_free(NULL);
        tpj_trajectory_free(NULL);
    }
    fixture_free(&f);
    return finish("every NULL argument is handled");
}
