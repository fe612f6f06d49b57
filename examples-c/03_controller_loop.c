/*
 * 03: the shape of a 1 kHz servo loop that streams a tpj trajectory: absolute-deadline
 * sleeping on CLOCK_MONOTONIC, one tpj_trajectory_sample per cycle (no allocation, no
 * lock), position/velocity setpoints handed to the drives (here: printed every 100 ms),
 * and the worst sampling time reported at the end.
 *
 *   03_controller_loop robot.urdf waypoints.csv [--no-sleep]
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tpj.h"
#include "waypoints_csv.h"

#define CYCLE_NS 1000000L /* 1 ms */
#define MAX_JOINTS WAYPOINTS_MAX_JOINTS

static long elapsed_ns(const struct timespec *a, const struct timespec *b) {
    return (b->tv_sec - a->tv_sec) * 1000000000L + (b->tv_nsec - a->tv_nsec);
}

int main(int argc, char **argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s robot.urdf waypoints.csv [--no-sleep]\n", argv[0]);
        return 2;
    }
    int sleep_between_cycles = !(argc > 3 && strcmp(argv[3], "--no-sleep") == 0);
    static double waypoints[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t n = 0, dof = 0;
    if (waypoints_read_csv(argv[2], waypoints, &n, &dof) != 0) {
        fprintf(stderr, "cannot read waypoints from %s\n", argv[2]);
        return 2;
    }
    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;
    char msg[512];
    if (tpj_robot_load_urdf(argv[1], NULL, NULL, &robot) != TPJ_OK ||
        tpj_path_from_waypoints(waypoints, n, dof, &path) != TPJ_OK ||
        tpj_plan(robot, path, NULL, &traj) != TPJ_OK) {
        tpj_last_error(msg, sizeof msg);
        fprintf(stderr, "planning failed: %s\n", msg);
        return 1;
    }
    double duration;
    tpj_trajectory_duration(traj, &duration);

    double q[MAX_JOINTS], qd[MAX_JOINTS];
    struct timespec next, before, after;
    clock_gettime(CLOCK_MONOTONIC, &next);
    long worst_ns = 0, cycles = 0;
    for (TpjStatus st = TPJ_OK; st == TPJ_OK; ++cycles) {
        double t = cycles * (CYCLE_NS * 1e-9);
        clock_gettime(CLOCK_MONOTONIC, &before);
        st = tpj_trajectory_sample(traj, t, q, qd, NULL, NULL); /* TPJ_CLAMPED once t > T */
        clock_gettime(CLOCK_MONOTONIC, &after);
        if (st != TPJ_OK && st != TPJ_CLAMPED) return 1;
        long ns = elapsed_ns(&before, &after);
        if (ns > worst_ns) worst_ns = ns;
        /* Here a real controller writes q (CSP target position) and qd (velocity offset)
         * into the drives' process data and sends the EtherCAT frame. */
        if (cycles % 100 == 0) printf("t=%.3f q0=%+.5f qd0=%+.5f\n", t, q[0], qd[0]);
        if (sleep_between_cycles) {
            next.tv_nsec += CYCLE_NS;
            if (next.tv_nsec >= 1000000000L) { next.tv_nsec -= 1000000000L; next.tv_sec++; }
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL);
        }
    }
    printf("%ld cycles over %.3f s, worst tpj_trajectory_sample %ld ns\n", cycles, duration, worst_ns);
    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return 0;
}
