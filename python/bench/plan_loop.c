/* The C side of plan_overhead.py: plans the same robot and waypoint path `repeats` times
 * through the C ABI and prints the median wall time of one tpj_plan call, s.
 *
 *   plan_loop ROBOT.urdf WAYPOINTS.csv METHOD JERK_MAX REPEATS
 *
 * WAYPOINTS.csv: one row of comma-separated joint values per waypoint, no header. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "tpj.h"

static double now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int by_value(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc != 6) {
        fprintf(stderr, "usage: %s ROBOT.urdf WAYPOINTS.csv METHOD JERK_MAX REPEATS\n", argv[0]);
        return 2;
    }
    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    size_t dof = 0, rows = 0, count = 0;
    double waypoints[64 * TPJ_MAX_DOF];
    FILE *csv = fopen(argv[2], "r");
    char line[4096];
    while (csv && fgets(line, sizeof line, csv) && rows < 64) {
        size_t j = 0;
        for (char *field = strtok(line, ","); field && j < TPJ_MAX_DOF; field = strtok(NULL, ","))
            waypoints[count++] = strtod(field, NULL), ++j;
        dof = j;
        ++rows;
    }
    if (csv) fclose(csv);
    if (tpj_robot_load_urdf(argv[1], NULL, NULL, &robot) != TPJ_OK ||
        tpj_path_from_waypoints(waypoints, rows, dof, &path) != TPJ_OK) {
        char message[512];
        tpj_last_error(message, sizeof message);
        fprintf(stderr, "%s\n", message);
        return 1;
    }
    double jerk_max[TPJ_MAX_DOF];
    for (size_t j = 0; j < dof; ++j) jerk_max[j] = atof(argv[4]);
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    options.method = atoi(argv[3]);
    options.jerk_max = jerk_max;
    int repeats = atoi(argv[5]);
    double *times = malloc(sizeof(double) * (size_t)repeats);
    for (int k = 0; k < repeats; ++k) {
        TpjTrajectory *trajectory = NULL;
        double start = now();
        TpjStatus status = tpj_plan(robot, path, &options, &trajectory);
        times[k] = now() - start;
        tpj_trajectory_free(trajectory);
        if (status != TPJ_OK) return 1;
    }
    qsort(times, (size_t)repeats, sizeof(double), by_value);
    printf("%.9f\n", times[repeats / 2]);
    free(times);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return 0;
}
