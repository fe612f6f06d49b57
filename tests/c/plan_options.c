/*
 * Out-of-range values of the fields of TpjPlanOptions and TpjStatsOptions (beyond the
 * few cases errors.c and stats.c try): a zero, negative or -0.0 maximum and a zero,
 * positive or -0.0 minimum on every joint of every limit array; sdot_start / sdot_end
 * below 0; servo_period and integration_step outside their ranges (and the range ends
 * accepted); dt just outside [1e-6, 1]; and method values that are no method, which the
 * header calls unsupported. Each is rejected with its status and a message naming the
 * field, the joint and the rule, and leaves the trajectory handle NULL.
 *
 *   plan_options robots/industrial6.urdf
 */
#include <stdint.h>

#include "fixtures.h"

#define N FIXTURE_DOF

typedef struct {
    const char *name;
    int is_min; /* a lower limit: must be < 0 */
} Field;

/* Sets every array of `arrays` to valid limits on the robot. */
static void valid_limits(double arrays[5][N], const double *effort, const double *velocity) {
    for (int j = 0; j < N; ++j) {
        arrays[0][j] = -effort[j];
        arrays[1][j] = effort[j];
        arrays[2][j] = velocity[j];
        arrays[3][j] = 50.0;
        arrays[4][j] = 250.0;
    }
}

static void plan_limits(const TpjRobot *robot, const TpjPath *path) {
    double effort[N], velocity[N], arrays[5][N];
    tpj_robot_limits(robot, NULL, NULL, velocity, effort, NULL);
    const Field fields[5] = {{"tau_min", 1}, {"tau_max", 0}, {"qd_max", 0}, {"qdd_max", 0}, {"jerk_max", 0}};
    TpjPlanOptions opt;
    tpj_plan_options_default(&opt);
    opt.method = TPJ_METHOD_JERK;
    opt.tau_min = arrays[0];
    opt.tau_max = arrays[1];
    opt.qd_max = arrays[2];
    opt.qdd_max = arrays[3];
    opt.jerk_max = arrays[4];
    char name[64];
    for (int a = 0; a < 5; ++a) {
        /* A maximum must be > 0, a minimum < 0; -0.0 is neither. */
        const double bad_max[3] = {0.0, -0.0, -1.0}, bad_min[3] = {0.0, -0.0, 1.0};
        for (int b = 0; b < 3; ++b)
            for (int j = 0; j < N; ++j) {
                valid_limits(arrays, effort, velocity);
                arrays[a][j] = fields[a].is_min ? bad_min[b] : bad_max[b];
                snprintf(name, sizeof name, "`%s[%d]`: must be %s", fields[a].name, j,
                         fields[a].is_min ? "< 0" : "> 0");
                TpjTrajectory *traj = POISON(TpjTrajectory);
                CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, name);
                CHECK_RESET(traj);
            }
    }
    /* The jerk methods need jerk_max: the convex one too (errors.c: TPJ_METHOD_JERK). */
    valid_limits(arrays, effort, velocity);
    opt.jerk_max = NULL;
    opt.method = TPJ_METHOD_JERK_CONVEX;
    TpjTrajectory *traj = POISON(TpjTrajectory);
    CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "`jerk_max`: is required");
    CHECK_RESET(traj);
}

static void plan_scalars(const TpjRobot *robot, const TpjPath *path) {
    TpjPlanOptions opt, good;
    tpj_plan_options_default(&good);
    TpjTrajectory *traj = NULL;
    struct {
        double *field;
        double value;
        const char *needle;
    } cases[] = {
        {&opt.sdot_start, -1.0, "`sdot_start`: must be finite and >= 0"},
        {&opt.sdot_start, -1e-300, "`sdot_start`"},
        {&opt.sdot_end, -1e-300, "`sdot_end`"},
        {&opt.servo_period, 0.0, "`servo_period`: must be in [1e-6, 1] s"},
        {&opt.servo_period, -1e-3, "`servo_period`"},
        {&opt.servo_period, 9.99e-7, "`servo_period`"},
        {&opt.servo_period, 1.000001, "`servo_period`"},
        {&opt.integration_step, -2.5e-4, "`integration_step`"},
        {&opt.integration_step, 9.99e-7, "`integration_step`"},
        {&opt.integration_step, 0.0011, "`integration_step`: must be 0 (the servo period) or in [1e-6 s, servo_period = 0.001 s]"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        opt = good;
        *cases[k].field = cases[k].value;
        traj = POISON(TpjTrajectory);
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_INVALID_ARGUMENT, cases[k].needle);
        CHECK_RESET(traj);
    }
    /* The ends of the ranges plan (the torque method does not integrate: cheap). */
    opt = good;
    opt.servo_period = 1.0;
    opt.integration_step = 1.0;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_free(traj);
    opt.servo_period = 1e-6;
    opt.integration_step = 1e-6;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_free(traj);
    opt.integration_step = 0.0; /* the servo period */
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    tpj_trajectory_free(traj);
}

static void methods(const TpjRobot *robot, const TpjPath *path) {
    TpjPlanOptions opt;
    tpj_plan_options_default(&opt);
    const int32_t unknown[6] = {-1, 3, 7, 100, INT32_MIN, INT32_MAX};
    for (int k = 0; k < 6; ++k) {
        opt.method = unknown[k];
        char needle[64];
        snprintf(needle, sizeof needle, "unknown method %d", (int)unknown[k]);
        TpjTrajectory *traj = POISON(TpjTrajectory);
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_UNSUPPORTED, "`options->method`");
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_UNSUPPORTED, needle);
        CHECK_ERROR(tpj_plan(robot, path, &opt, &traj), TPJ_ERR_UNSUPPORTED, "TPJ_METHOD_JERK_CONVEX = 2");
        CHECK_RESET(traj);
    }
}

static void stats_fields(const TpjTrajectory *traj, const TpjRobot *robot) {
    double effort[N], velocity[N], arrays[5][N];
    tpj_robot_limits(robot, NULL, NULL, velocity, effort, NULL);
    TpjStatsOptions opt;
    tpj_stats_options_default(&opt);
    TpjTrajectoryStats st;
    memset(&st, 0, sizeof st);
    st.struct_size = (uint32_t)sizeof st;
    st.samples = 77;
    /* arrays[3] (qdd_max) has no place in the stats options. */
    opt.tau_min = arrays[0];
    opt.tau_max = arrays[1];
    opt.qd_max = arrays[2];
    opt.jerk_max = arrays[4];
    const Field fields[5] = {{"tau_min", 1}, {"tau_max", 0}, {"qd_max", 0}, {NULL, 0}, {"jerk_max", 0}};
    char name[64];
    for (int a = 0; a < 5; ++a) {
        if (!fields[a].name) continue;
        const double bad_max[2] = {0.0, -1.0}, bad_min[2] = {0.0, 1.0};
        for (int b = 0; b < 2; ++b)
            for (int j = 0; j < N; ++j) {
                valid_limits(arrays, effort, velocity);
                arrays[a][j] = fields[a].is_min ? bad_min[b] : bad_max[b];
                snprintf(name, sizeof name, "`%s[%d]`", fields[a].name, j);
                CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, name);
            }
    }
    valid_limits(arrays, effort, velocity);
    const double bad_dt[2] = {nextafter(1e-6, 0.0), nextafter(1.0, 2.0)};
    for (int k = 0; k < 2; ++k) {
        opt.dt = bad_dt[k];
        CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "`options->dt`");
    }
    CHECK(st.samples == 77, "a failed tpj_trajectory_stats wrote its output");
    /* dt = 1 s, longer than the trajectory: two samples, 0 and T. */
    opt.dt = 1.0;
    CHECK_OK(tpj_trajectory_stats(traj, &opt, &st));
    CHECK(st.samples == 2 && st.dt == 1.0, "dt = 1 s: %zu samples, dt %g", st.samples, st.dt);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    plan_limits(f.robot, f.path);
    plan_scalars(f.robot, f.path);
    methods(f.robot, f.path);
    stats_fields(f.traj, f.robot);
    fixture_free(&f);
    return finish("every out-of-range option is rejected by name");
}
