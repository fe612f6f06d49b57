/*
 * Wrong sizes and counts through the C ABI: n_waypoints 0, dof 0 and beyond TPJ_MAX_DOF
 * (and exactly TPJ_MAX_DOF, accepted), sizes whose product overflows, n_breaks 0 and
 * huge, degree 8 and beyond (7 accepted), a path with more or fewer joints than the robot,
 * grid_points out of range, a URDF chain longer than TPJ_MAX_DOF, and empty or cut URDF
 * text. Each is rejected with its status and a message naming the count, and leaves the
 * out-handle NULL.
 *
 *   sizes robots/industrial6.urdf
 */
#include <stdint.h>

#include "fixtures.h"

#define N FIXTURE_DOF
#define BIG (TPJ_MAX_DOF + 1)

/* A path of `dof` joints through `n_waypoints` (at most 3) distinct waypoints. */
static TpjStatus line_path(size_t n_waypoints, size_t dof, TpjPath **path) {
    static double w[3 * BIG];
    for (size_t j = 0; j < dof && j < BIG; ++j) {
        w[j] = 0.0;
        w[dof + j] = 0.1 + 0.01 * (double)j;
        w[2 * dof + j] = 0.2 + 0.02 * (double)j;
    }
    return tpj_path_from_waypoints(w, n_waypoints, dof, path);
}

static void waypoint_counts(void) {
    TpjPath *path = POISON(TpjPath);
    CHECK_ERROR(line_path(0, N, &path), TPJ_ERR_INVALID_ARGUMENT, "`n_waypoints`");
    CHECK_RESET(path);
    path = POISON(TpjPath);
    CHECK_ERROR(line_path(2, 0, &path), TPJ_ERR_INVALID_ARGUMENT, "`dof`");
    CHECK_RESET(path);
    path = POISON(TpjPath);
    CHECK_ERROR(line_path(2, BIG, &path), TPJ_ERR_INVALID_ARGUMENT, "`dof`");
    CHECK_ERROR(line_path(2, BIG, &path), TPJ_ERR_INVALID_ARGUMENT, "33");
    CHECK_RESET(path);
    CHECK_OK(line_path(3, TPJ_MAX_DOF, &path));
    size_t dof = 0;
    tpj_path_dof(path, &dof);
    CHECK(dof == TPJ_MAX_DOF, "a %d-joint path has %zu joints", TPJ_MAX_DOF, dof);
    tpj_path_free(path);
    /* n_waypoints * dof does not fit in memory: rejected before anything is read. */
    const double w[2] = {0.0, 1.0};
    path = POISON(TpjPath);
    CHECK_ERROR(tpj_path_from_waypoints(w, SIZE_MAX / 2, 4, &path), TPJ_ERR_INVALID_ARGUMENT, "n_waypoints * dof");
    CHECK_RESET(path);
}

static void ppoly_counts(void) {
    /* One cubic segment of one joint, q = s; and room for degree 7 on one joint. */
    const double breaks[2] = {0.0, 1.0};
    double coeffs[8] = {0};
    coeffs[2] = 1.0;
    TpjPath *path = POISON(TpjPath);
    CHECK_ERROR(tpj_path_from_ppoly(breaks, 0, coeffs, 3, 1, &path), TPJ_ERR_INVALID_ARGUMENT, "`n_breaks`");
    CHECK_RESET(path);
    path = POISON(TpjPath);
    CHECK_ERROR(tpj_path_from_ppoly(breaks, SIZE_MAX, coeffs, 3, 1, &path), TPJ_ERR_INVALID_ARGUMENT, "`n_breaks`");
    CHECK_RESET(path);
    const size_t degrees[3] = {8, 1000, SIZE_MAX};
    for (int k = 0; k < 3; ++k) {
        path = POISON(TpjPath);
        CHECK_ERROR(tpj_path_from_ppoly(breaks, 2, coeffs, degrees[k], 1, &path), TPJ_ERR_INVALID_ARGUMENT,
                    "`degree`: must be <= 7");
        CHECK_RESET(path);
    }
    const size_t dofs[3] = {0, BIG, SIZE_MAX};
    for (int k = 0; k < 3; ++k) {
        path = POISON(TpjPath);
        CHECK_ERROR(tpj_path_from_ppoly(breaks, 2, coeffs, 3, dofs[k], &path), TPJ_ERR_INVALID_ARGUMENT, "`dof`");
        CHECK_RESET(path);
    }
    /* Degree 7 (q = s as the lowest two powers) and degree 0 (a constant: no motion,
     * but a valid polynomial) are accepted. */
    double c7[8] = {0, 0, 0, 0, 0, 0, 1.0, 0.0};
    CHECK_OK(tpj_path_from_ppoly(breaks, 2, c7, 7, 1, &path));
    double q = -1.0, dq = -1.0;
    CHECK_OK(tpj_path_eval(path, 0.5, &q, &dq, NULL, NULL));
    CHECK(q == 0.5 && dq == 1.0, "degree-7 path q(0.5) = %g, q'(0.5) = %g", q, dq);
    tpj_path_free(path);
    const double c0[1] = {0.25};
    CHECK_OK(tpj_path_from_ppoly(breaks, 2, c0, 0, 1, &path));
    tpj_path_free(path);
}

static void joint_counts(const TpjRobot *robot) {
    const size_t dofs[3] = {1, N - 1, N + 1};
    for (int k = 0; k < 3; ++k) {
        TpjPath *other = NULL;
        CHECK_OK(line_path(2, dofs[k], &other));
        TpjTrajectory *traj = POISON(TpjTrajectory);
        char needle[64];
        snprintf(needle, sizeof needle, "`path`: has %zu joints but the robot has %d", dofs[k], N);
        CHECK_ERROR(tpj_plan(robot, other, NULL, &traj), TPJ_ERR_INVALID_ARGUMENT, needle);
        CHECK_RESET(traj);
        tpj_path_free(other);
    }
}

static void grid_points(const TpjRobot *robot, const TpjPath *path) {
    TpjPlanOptions opt;
    tpj_plan_options_default(&opt);
    const uint32_t bad[4] = {0, 2, 5000001, UINT32_MAX};
    for (int k = 0; k < 4; ++k) {
        opt.grid_points = bad[k];
        TpjTrajectory *traj = POISON(TpjTrajectory);
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "`grid_points`");
        CHECK_RESET(traj);
    }
    /* The smallest grids allowed plan. */
    TpjTrajectory *traj = NULL;
    opt.grid_points = 3;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_free(traj);
}

/* A URDF chain of `n` revolute joints. */
static char *chain_urdf(int n) {
    size_t cap = 256 + (size_t)n * 512, len = 0;
    char *x = malloc(cap);
    len += (size_t)snprintf(x + len, cap - len, "<robot name='chain'><link name='l0'/>");
    for (int i = 1; i <= n; ++i)
        len += (size_t)snprintf(x + len, cap - len,
                                "<link name='l%d'><inertial><mass value='1'/><inertia ixx='0.01' iyy='0.01' "
                                "izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
                                "<joint name='j%d' type='revolute'><parent link='l%d'/><child link='l%d'/>"
                                "<origin xyz='0.1 0 0'/><axis xyz='0 0 1'/>"
                                "<limit lower='-3' upper='3' effort='10' velocity='2'/></joint>",
                                i, i, i - 1, i);
    snprintf(x + len, cap - len, "</robot>");
    return x;
}

static void urdf_sizes(void) {
    TpjRobot *robot = NULL;
    char *x = chain_urdf(TPJ_MAX_DOF);
    CHECK_OK(tpj_robot_parse_urdf(x, strlen(x), NULL, NULL, &robot));
    size_t dof = 0;
    tpj_robot_dof(robot, &dof);
    CHECK(dof == TPJ_MAX_DOF, "a %d-joint chain has %zu joints", TPJ_MAX_DOF, dof);
    tpj_robot_free(robot);
    free(x);

    x = chain_urdf(BIG);
    robot = POISON(TpjRobot);
    CHECK_ERROR(tpj_robot_parse_urdf(x, strlen(x), NULL, NULL, &robot), TPJ_ERR_URDF, "32");
    CHECK_RESET(robot);
    /* Cut short: the XML is not closed. */
    robot = POISON(TpjRobot);
    CHECK_ERROR(tpj_robot_parse_urdf(x, strlen(x) / 2, NULL, NULL, &robot), TPJ_ERR_URDF, "URDF");
    CHECK_RESET(robot);
    free(x);
    robot = POISON(TpjRobot);
    CHECK_ERROR(tpj_robot_parse_urdf("", 0, NULL, NULL, &robot), TPJ_ERR_URDF, "URDF");
    CHECK_RESET(robot);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    waypoint_counts();
    ppoly_counts();
    joint_counts(f.robot);
    grid_points(f.robot, f.path);
    urdf_sizes();
    fixture_free(&f);
    return finish("every wrong size is rejected by name");
}
