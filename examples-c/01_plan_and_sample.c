/*
 * 01: plan a torque-limited trajectory through joint waypoints and sample it at the
 * servo rate. This is the README's example.
 *
 *   01_plan_and_sample [robot.urdf]
 */
#include <stdio.h>
#include <stdlib.h>

#include "tpj.h"

static int fail(const char *what, TpjStatus status) {
    char message[512];
    tpj_last_error(message, sizeof message);
    fprintf(stderr, "%s failed: %s: %s\n", what, tpj_status_name(status), message);
    return EXIT_FAILURE;
}

int main(int argc, char **argv) {
    const char *urdf = argc > 1 ? argv[1] : "robots/industrial6.urdf";
    TpjRobot *robot = NULL;
    TpjStatus st = tpj_robot_load_urdf(urdf, NULL, NULL, &robot); /* root -> single leaf */
    if (st != TPJ_OK) return fail("tpj_robot_load_urdf", st);

    /* Four waypoints of a 6-axis arm, row-major (n_waypoints x dof), rad. */
    const double waypoints[4 * 6] = {
        0.0, -0.6, 0.9, 0.0, 0.5, 0.0,
        0.5, -0.9, 1.2, 0.3, 0.2, 0.4,
        1.0, -0.5, 0.7, -0.2, 0.6, 0.8,
        1.4, -0.8, 1.0, 0.1, 0.3, 1.2,
    };
    TpjPath *path = NULL;
    st = tpj_path_from_waypoints(waypoints, 4, 6, &path);
    if (st != TPJ_OK) return fail("tpj_path_from_waypoints", st);

    TpjPlanOptions options;
    tpj_plan_options_default(&options); /* torque method, 500 grid points, URDF limits */
    TpjTrajectory *trajectory = NULL;
    st = tpj_plan(robot, path, &options, &trajectory);
    if (st != TPJ_OK) return fail("tpj_plan", st);

    double duration = 0.0;
    tpj_trajectory_duration(trajectory, &duration);
    printf("duration %.4f s\n", duration);

    const double dt = 0.001; /* 1 kHz servo cycle */
    double q[6], qd[6], tau[6];
    for (long k = 0; k * dt <= duration + dt; ++k) {
        double t = k * dt;
        st = tpj_trajectory_sample(trajectory, t, q, qd, NULL, NULL); /* TPJ_CLAMPED past T */
        if (st != TPJ_OK && st != TPJ_CLAMPED) return fail("tpj_trajectory_sample", st);
        tpj_trajectory_torque(trajectory, t, tau);
        if (k % 250 == 0)
            printf("t=%.3f q0=%+.4f qd0=%+.4f tau1=%+8.3f\n", t, q[0], qd[0], tau[1]);
    }

    tpj_trajectory_free(trajectory);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return EXIT_SUCCESS;
}
