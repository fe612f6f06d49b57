/*
 * Every kind of bad input through the C ABI gets its specific status and a message that
 * names what is wrong; nothing crashes; out-handles are NULL after a failure.
 *
 *   errors robots/industrial6.urdf
 */
#include <math.h>
#include <stdlib.h>

#include "check.h"

static const char *TWO_LINK =
    "<robot name='r'>"
    "<link name='base'/>"
    "<link name='l1'><inertial><mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    "<link name='l2'><inertial><mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    "<joint name='j1' type='revolute'><parent link='base'/><child link='l1'/><axis xyz='0 0 1'/>"
    "<limit lower='-3' upper='3' effort='10' velocity='2'/></joint>"
    "<joint name='j2' type='revolute'><parent link='l1'/><child link='l2'/><origin xyz='1 0 0'/><axis xyz='0 1 0'/>"
    "<limit lower='-3' upper='3' effort='10' velocity='2'/></joint>"
    "</robot>";

static const char *MASSLESS =
    "<robot name='r'><link name='base'/><link name='l1'/>"
    "<joint name='j1' type='revolute'><parent link='base'/><child link='l1'/><axis xyz='0 0 1'/>"
    "<limit lower='-3' upper='3' effort='10' velocity='2'/></joint></robot>";

int main(int argc, char **argv) {
    if (argc < 2) return 2;
    const char *urdf = argv[1];
    TpjRobot *robot = (TpjRobot *)&robot; /* must be reset to NULL on failure */
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;

    /* Robots. */
    CHECK_ERROR(tpj_robot_load_urdf(NULL, NULL, NULL, &robot), TPJ_ERR_NULL_POINTER, "path");
    CHECK_ERROR(tpj_robot_load_urdf(urdf, NULL, NULL, NULL), TPJ_ERR_NULL_POINTER, "robot");
    CHECK_ERROR(tpj_robot_load_urdf("/no/such/file.urdf", NULL, NULL, &robot), TPJ_ERR_IO, "/no/such/file.urdf");
    CHECK(robot == NULL, "handle not reset after a failure");
    CHECK_ERROR(tpj_robot_load_urdf(urdf, "no_such_base", NULL, &robot), TPJ_ERR_UNKNOWN_LINK, "no_such_base");
    CHECK_ERROR(tpj_robot_load_urdf(urdf, NULL, "no_such_tip", &robot), TPJ_ERR_UNKNOWN_LINK, "no_such_tip");
    const char *broken = "<robot name='r'><link name='a'>";
    CHECK_ERROR(tpj_robot_parse_urdf(broken, strlen(broken), NULL, NULL, &robot), TPJ_ERR_URDF, "URDF");
    CHECK_ERROR(tpj_robot_parse_urdf(MASSLESS, strlen(MASSLESS), NULL, NULL, &robot), TPJ_ERR_URDF, "mass");
    CHECK_ERROR(tpj_robot_parse_urdf(NULL, 10, NULL, NULL, &robot), TPJ_ERR_NULL_POINTER, "xml");

    CHECK_ERROR(tpj_robot_parse_urdf(TWO_LINK, strlen(TWO_LINK), NULL, NULL, &robot), TPJ_OK, "");
    size_t dof = 0;
    CHECK_ERROR(tpj_robot_dof(robot, NULL), TPJ_ERR_NULL_POINTER, "dof");
    CHECK(tpj_robot_dof(robot, &dof) == TPJ_OK && dof == 2, "two-link dof %zu", dof);
    double q[2] = {0.1, NAN}, qd[2] = {0, 0}, qdd[2] = {0, 0}, tau[2];
    CHECK_ERROR(tpj_robot_inverse_dynamics(robot, q, qd, qdd, tau), TPJ_ERR_INVALID_ARGUMENT, "q[1]");
    CHECK_ERROR(tpj_robot_inverse_dynamics(robot, q, qd, qdd, NULL), TPJ_ERR_NULL_POINTER, "tau");
    tpj_robot_free(robot);

    /* Paths. */
    double w[3 * 2] = {0, 0, 1, 1, 2, 0};
    CHECK_ERROR(tpj_path_from_waypoints(NULL, 3, 2, &path), TPJ_ERR_NULL_POINTER, "waypoints");
    CHECK_ERROR(tpj_path_from_waypoints(w, 1, 2, &path), TPJ_ERR_INVALID_ARGUMENT, "n_waypoints");
    w[3] = INFINITY;
    CHECK_ERROR(tpj_path_from_waypoints(w, 3, 2, &path), TPJ_ERR_INVALID_ARGUMENT, "waypoints[1][1]");
    w[3] = NAN;
    CHECK_ERROR(tpj_path_from_waypoints(w, 3, 2, &path), TPJ_ERR_INVALID_ARGUMENT, "waypoints[1][1]");
    w[3] = 1.0;
    double repeated[3 * 2] = {0, 0, 1, 1, 1, 1};
    CHECK_ERROR(tpj_path_from_waypoints(repeated, 3, 2, &path), TPJ_ERR_PATH, "waypoint 2");
    double breaks[3] = {0.0, 1.0, 1.0}, coeffs[4 * 2 * 1] = {0};
    CHECK_ERROR(tpj_path_from_ppoly(breaks, 3, coeffs, 3, 1, &path), TPJ_ERR_PATH, "breaks[2]");
    CHECK_ERROR(tpj_path_from_ppoly(breaks, 1, coeffs, 3, 1, &path), TPJ_ERR_INVALID_ARGUMENT, "n_breaks");
    CHECK_ERROR(tpj_path_from_ppoly(breaks, 3, coeffs, 9, 1, &path), TPJ_ERR_INVALID_ARGUMENT, "degree");
    CHECK(path == NULL, "path handle not reset after a failure");

    /* Plans on the industrial arm. */
    CHECK_ERROR(tpj_robot_load_urdf(urdf, NULL, NULL, &robot), TPJ_OK, "");
    tpj_robot_dof(robot, &dof);
    double wp[2 * 6] = {0.0, 0.5, -0.5, 0.0, 0.5, 0.0, 0.6, 0.8, -0.9, 0.3, 0.2, 0.5};
    CHECK_ERROR(tpj_path_from_waypoints(wp, 2, 6, &path), TPJ_OK, "");
    TpjPlanOptions opt;
    CHECK_ERROR(tpj_plan_options_init(NULL, sizeof(TpjPlanOptions)), TPJ_ERR_NULL_POINTER, "options");
    tpj_plan_options_default(&opt);
    CHECK_ERROR(tpj_plan(NULL, path, &opt, &traj), TPJ_ERR_NULL_POINTER, "robot");
    CHECK_ERROR(tpj_plan(robot, NULL, &opt, &traj), TPJ_ERR_NULL_POINTER, "path");
    CHECK_ERROR(tpj_plan(robot, path, &opt, NULL), TPJ_ERR_NULL_POINTER, "trajectory");

    double limits[6] = {120, 120, 120, 42, 42, 20};
    opt.tau_max = limits;
    limits[2] = -5.0;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "tau_max[2]");
    limits[2] = 0.0;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "tau_max[2]");
    limits[2] = NAN;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "tau_max[2]");
    limits[2] = 120.0;
    double vel[6] = {3, 3, 3, 3, 0, 3};
    opt.qd_max = vel;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "qd_max[4]");
    opt.qd_max = NULL;
    opt.grid_points = 1;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "grid_points");
    opt.grid_points = 500;
    opt.sdot_end = -1.0;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "sdot_end");
    opt.sdot_end = 0.0;
    opt.method = 7; /* no method of this build: unsupported, as the header says */
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_UNSUPPORTED, "method");
    /* The jerk method needs a jerk limit per joint, each finite and > 0. */
    opt.method = TPJ_METHOD_JERK;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "jerk_max");
    double jerk[6] = {250, 250, 250, 250, 250, 250};
    opt.jerk_max = jerk;
    const double bad_jerk[] = {0.0, -250.0, NAN};
    for (int k = 0; k < 3; ++k) {
        jerk[2] = bad_jerk[k];
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "jerk_max[2]");
        CHECK(traj == NULL, "trajectory handle not reset after a bad jerk limit");
    }
    opt.jerk_max = NULL;
    opt.method = TPJ_METHOD_TORQUE;
    opt.struct_size = 8;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "struct_size");
    opt.struct_size = sizeof opt;

    /* Gravity alone needs more than 1 N*m at the shoulder: infeasible, naming joint 1. */
    limits[1] = 1.0;
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INFEASIBLE, "joint 1");
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INFEASIBLE, "torque");
    CHECK(traj == NULL, "trajectory handle not reset after a failure");
    limits[1] = 120.0;

    /* A path with another number of joints than the robot. */
    TpjPath *path2 = NULL;
    CHECK_ERROR(tpj_path_from_waypoints(w, 2, 2, &path2), TPJ_OK, "");
    CHECK_ERROR(tpj_plan(robot, path2, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "joints");
    tpj_path_free(path2);

    /* Sampling. */
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_OK, "");
    double qs[6];
    CHECK_ERROR(tpj_trajectory_sample(traj, NAN, qs, NULL, NULL, NULL), TPJ_ERR_INVALID_ARGUMENT, "t");
    CHECK_ERROR(tpj_trajectory_sample(NULL, 0.0, qs, NULL, NULL, NULL), TPJ_ERR_NULL_POINTER, "trajectory");
    CHECK_ERROR(tpj_trajectory_torque(traj, 0.0, NULL), TPJ_ERR_NULL_POINTER, "tau");
    CHECK(tpj_trajectory_sample(traj, 0.0, NULL, NULL, NULL, NULL) == TPJ_OK, "all outputs NULL is fine");

    /* Misc. */
    CHECK(strcmp(tpj_status_name(TPJ_ERR_INFEASIBLE), "TPJ_ERR_INFEASIBLE") == 0, "status name");
    CHECK(strcmp(tpj_status_name(999), "TPJ_UNKNOWN_STATUS") == 0, "unknown status name");
    tpj_path_from_waypoints(NULL, 3, 2, &path2);
    size_t len = tpj_last_error(NULL, 0);
    char small[4];
    CHECK(tpj_last_error(small, sizeof small) == len && strlen(small) == 3, "truncation keeps the full length");
    tpj_trajectory_free(NULL);
    tpj_path_free(NULL);
    tpj_robot_free(NULL);

    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
    if (check_failures) fprintf(stderr, "%d checks failed\n", check_failures);
    else printf("all error paths behave\n");
    return check_failures ? 1 : 0;
}
