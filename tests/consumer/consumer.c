/*
 * A program of a project outside the tpj tree, built against an installed tpj (with CMake
 * or with pkg-config): checks that the library it runs with is the one its header
 * describes, then plans a two-joint motion and checks where it ends.
 *
 *   consumer            exit 0 when all holds
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <tpj.h>

static const char ARM[] =
    "<robot name='arm'><link name='base'/>"
    "<link name='l1'><inertial><origin xyz='0.25 0 0'/><mass value='2'/>"
    "<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    "<link name='l2'><inertial><origin xyz='0.2 0 0'/><mass value='1'/>"
    "<inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' ixz='0' iyz='0'/></inertial></link>"
    "<joint name='j1' type='revolute'><parent link='base'/><child link='l1'/><axis xyz='0 1 0'/>"
    "<limit lower='-3' upper='3' effort='30' velocity='2'/></joint>"
    "<joint name='j2' type='revolute'><parent link='l1'/><child link='l2'/><origin xyz='0.5 0 0'/>"
    "<axis xyz='0 1 0'/><limit lower='-3' upper='3' effort='15' velocity='3'/></joint></robot>";

static int fail(const char *what, TpjStatus status) {
    char message[512];
    tpj_last_error(message, sizeof message);
    fprintf(stderr, "consumer: %s: %s: %s\n", what, tpj_status_name(status), message);
    return 1;
}

int main(void) {
    char expected[32];
    snprintf(expected, sizeof expected, "%d.%d.%d", TPJ_VERSION_MAJOR, TPJ_VERSION_MINOR, TPJ_VERSION_PATCH);
    uint32_t packed = ((uint32_t)TPJ_VERSION_MAJOR << 16) | ((uint32_t)TPJ_VERSION_MINOR << 8) | TPJ_VERSION_PATCH;
    if (tpj_version() != packed || strcmp(tpj_version_string(), expected) != 0) {
        fprintf(stderr, "consumer: header is tpj %s, library is %s (0x%06x)\n", expected, tpj_version_string(),
                (unsigned)tpj_version());
        return 1;
    }

    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *trajectory = NULL;
    TpjStatus status = tpj_robot_parse_urdf(ARM, strlen(ARM), NULL, NULL, &robot);
    if (status != TPJ_OK) return fail("tpj_robot_parse_urdf", status);
    const double waypoints[3 * 2] = {0.0, 0.0, 0.6, -0.4, 1.2, 0.3};
    status = tpj_path_from_waypoints(waypoints, 3, 2, &path);
    if (status != TPJ_OK) return fail("tpj_path_from_waypoints", status);
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    const double jerk_max[2] = {250.0, 250.0};
    options.method = TPJ_METHOD_JERK;
    options.jerk_max = jerk_max;
    status = tpj_plan(robot, path, &options, &trajectory);
    if (status != TPJ_OK) return fail("tpj_plan", status);

    double duration = 0.0, q[2], qd[2];
    tpj_trajectory_duration(trajectory, &duration);
    status = tpj_trajectory_sample(trajectory, duration, q, qd, NULL, NULL);
    if (status != TPJ_OK) return fail("tpj_trajectory_sample", status);
    int ok = duration > 0.0 && fabs(q[0] - 1.2) < 1e-9 && fabs(q[1] - 0.3) < 1e-9 && fabs(qd[0]) < 1e-9 &&
             fabs(qd[1]) < 1e-9;
    printf("tpj %s: %.4f s to (%.6f, %.6f) rad\n", tpj_version_string(), duration, q[0], q[1]);
    tpj_trajectory_free(trajectory);
    tpj_path_free(path);
    tpj_robot_free(robot);
    if (!ok) fprintf(stderr, "consumer: the trajectory does not end at rest on the last waypoint\n");
    return ok ? 0 : 1;
}
