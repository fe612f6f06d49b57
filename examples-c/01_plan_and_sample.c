/*
 * 01: plan a torque- and jerk-limited trajectory of a 6-axis arm through joint waypoints,
 * sample it at the 1 kHz servo rate, and print a summary of its peaks as fractions of
 * the limits (exit 1 if any is above its limit). This is the README's example.
 *
 *   01_plan_and_sample [robot.urdf]      (default: industrial6.urdf of the installed robots)
 */
#include <stdio.h>
#include <stdlib.h>

#include "tpj.h"
#include "robots_dir.h"

static int fail(const char *what, TpjStatus status) {
    char message[512];
    tpj_last_error(message, sizeof message);
    fprintf(stderr, "%s failed: %s: %s\n", what, tpj_status_name(status), message);
    return EXIT_FAILURE;
}

int main(int argc, char **argv) {
    const char *urdf = argc > 1 ? argv[1] : TPJ_ROBOTS_DIR "/industrial6.urdf";
    TpjRobot *robot = NULL;
    TpjStatus st = tpj_robot_load_urdf(urdf, NULL, NULL, &robot); /* root -> single leaf */
    if (st != TPJ_OK) return fail("tpj_robot_load_urdf", st);

    /* Four waypoints of a 6-axis arm, row-major (n_waypoints x dof), rad. */
    const double waypoints[4 * 6] = {
        0.0, 0.3, -0.9, 0.0, 0.5, 0.0,
        0.5, 0.6, -1.2, 0.3, 0.2, 0.4,
        1.0, 0.2, -0.7, -0.2, 0.6, 0.8,
        1.4, 0.4, -0.5, 0.1, 0.3, 1.2,
    };
    size_t dof = 0;
    tpj_robot_dof(robot, &dof);
    if (dof != 6) {
        fprintf(stderr, "%s has %zu joints; this example plans a 6-axis arm\n", urdf, dof);
        return EXIT_FAILURE;
    }
    TpjPath *path = NULL;
    st = tpj_path_from_waypoints(waypoints, 4, 6, &path);
    if (st != TPJ_OK) return fail("tpj_path_from_waypoints", st);

    TpjPlanOptions options;
    tpj_plan_options_default(&options); /* torque method, 500 grid points, URDF limits */
    const double jerk_max[6] = {250, 250, 250, 250, 250, 250}; /* rad/s^3 */
    options.method = TPJ_METHOD_JERK;   /* torque (URDF effort) and jerk limits */
    options.jerk_max = jerk_max;
    TpjTrajectory *trajectory = NULL;
    st = tpj_plan(robot, path, &options, &trajectory);
    if (st != TPJ_OK) return fail("tpj_plan", st);

    double duration = 0.0;
    tpj_trajectory_duration(trajectory, &duration);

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

    /* The summary, from the 1 kHz samples; pass the limits the plan was made with. */
    TpjStatsOptions stats_options;
    tpj_stats_options_default(&stats_options);
    stats_options.jerk_max = jerk_max;
    TpjTrajectoryStats stats = {.struct_size = sizeof stats};
    st = tpj_trajectory_stats(trajectory, &stats_options, &stats);
    if (st != TPJ_OK) return fail("tpj_trajectory_stats", st);
    printf("duration %.4f s, planned in %.1f ms, %zu samples at 1 kHz\n", stats.duration,
           stats.planning_time * 1e3, stats.samples);
    printf("joint  peak |tau|/limit  peak |qd|/limit  peak |jerk|/limit\n");
    int within = 1;
    for (size_t j = 0; j < dof; ++j) {
        printf("%5zu  %15.4f  %15.4f  %17.4f\n", j, stats.tau_fraction[j], stats.qd_fraction[j],
               stats.jerk_fraction[j]);
        within &= stats.tau_fraction[j] <= 1 + 1e-6 && stats.qd_fraction[j] <= 1 + 1e-6 &&
                  stats.jerk_fraction[j] <= 1 + 1e-6;
    }

    tpj_trajectory_free(trajectory);
    tpj_path_free(path);
    tpj_robot_free(robot);
    if (!within) fprintf(stderr, "a peak is above its limit\n");
    return within ? EXIT_SUCCESS : EXIT_FAILURE;
}
