/*
 * Plans every given robot/path pair through the C ABI, with the torque method and with the
 * jerk method (250 rad/s^3 on every joint), samples the trajectory at 1 kHz and checks the
 * physics: torques (by RNEA) and joint velocities within their limits up to the stated
 * tolerance, for the jerk method also the analytic joint jerk and the servo-rate jerk
 * (acceleration step / 1 ms) within 1e-6 of the jerk limit, the path endpoints reached
 * at rest, continuity of q and qd between samples, clamping outside [0, T], and identical
 * results when two threads sample one trajectory at once.
 *
 *   plan_limits robot.urdf waypoints.csv [robot.urdf waypoints.csv ...]
 */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>

#include "check.h"
#include "waypoints_csv.h"

/* Torque and velocity between grid points may exceed the limit by this fraction of the
 * limit: the planner bounds every limit over each whole grid segment up to a third-order
 * remainder, measured at most 3e-6 (torque) and 1e-5 (velocity) at N = 500 on the
 * shipped paths; see the README. */
#define TORQUE_TOLERANCE 1e-4
#define VELOCITY_TOLERANCE 1e-4
/* The jerk method verifies every servo sample itself: 1e-6 is what it promises. */
#define JERK_METHOD_TOLERANCE 1e-6
#define JERK_LIMIT 250.0
#define DT 0.001
#define MAX_SAMPLES 200000

typedef struct {
    const TpjTrajectory *traj;
    size_t dof;
    long n_samples;
    double *out; /* n_samples * dof positions */
} SampleJob;

static void *sample_all(void *arg) {
    SampleJob *job = arg;
    for (long k = 0; k < job->n_samples; ++k)
        tpj_trajectory_sample(job->traj, k * DT, job->out + k * job->dof, NULL, NULL, NULL);
    return NULL;
}

static void check_pair(const char *urdf, const char *csv, int method) {
    static double w[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t n_w = 0, dof = 0;
    CHECK(waypoints_read_csv(csv, w, &n_w, &dof) == 0, "cannot read %s", csv);
    if (n_w == 0) return;

    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;
    CHECK_ERROR(tpj_robot_load_urdf(urdf, NULL, NULL, &robot), TPJ_OK, "");
    CHECK_ERROR(tpj_path_from_waypoints(w, n_w, dof, &path), TPJ_OK, "");
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    double jerk_max[WAYPOINTS_MAX_JOINTS];
    for (size_t j = 0; j < dof; ++j) jerk_max[j] = JERK_LIMIT;
    options.method = method;
    if (method == TPJ_METHOD_JERK) options.jerk_max = jerk_max;
    const double tol = method == TPJ_METHOD_JERK ? JERK_METHOD_TOLERANCE : TORQUE_TOLERANCE;
    const double vtol = method == TPJ_METHOD_JERK ? JERK_METHOD_TOLERANCE : VELOCITY_TOLERANCE;
    CHECK_ERROR(tpj_plan(robot, path, &options, &traj), TPJ_OK, "");
    if (!traj) return;

    size_t n = 0;
    tpj_trajectory_dof(traj, &n);
    CHECK(n == dof, "trajectory dof %zu, path dof %zu", n, dof);
    double lower[WAYPOINTS_MAX_JOINTS], upper[WAYPOINTS_MAX_JOINTS];
    double vmax[WAYPOINTS_MAX_JOINTS], effort[WAYPOINTS_MAX_JOINTS];
    tpj_robot_limits(robot, lower, upper, vmax, effort, NULL);
    double duration = 0.0;
    tpj_trajectory_duration(traj, &duration);
    CHECK(duration > 0.05 && duration < 60.0, "implausible duration %g s", duration);

    double q[WAYPOINTS_MAX_JOINTS], qd[WAYPOINTS_MAX_JOINTS], tau[WAYPOINTS_MAX_JOINTS];
    double qdd[WAYPOINTS_MAX_JOINTS], qddd[WAYPOINTS_MAX_JOINTS];
    double q_prev[WAYPOINTS_MAX_JOINTS], qd_prev[WAYPOINTS_MAX_JOINTS], qdd_prev[WAYPOINTS_MAX_JOINTS];
    double worst_tau = 0.0, worst_qd = 0.0, worst_jerk = 0.0;
    long n_samples = (long)floor(duration / DT) + 1;
    int failures_before = check_failures;
    for (long k = 0; k < n_samples && check_failures == failures_before; ++k) { /* stop at the first bad sample */
        double t = k * DT;
        CHECK(tpj_trajectory_sample(traj, t, q, qd, qdd, qddd) == TPJ_OK, "sample at t=%g", t);
        CHECK(tpj_trajectory_torque(traj, t, tau) == TPJ_OK, "torque at t=%g", t);
        for (size_t j = 0; j < n; ++j) {
            double ft = fabs(tau[j]) / effort[j], fv = fabs(qd[j]) / vmax[j];
            if (ft > worst_tau) worst_tau = ft;
            if (fv > worst_qd) worst_qd = fv;
            CHECK(ft <= 1.0 + tol, "%s: t=%.3f joint %zu torque %.3f beyond limit %.3f", csv, t, j, tau[j],
                  effort[j]);
            CHECK(fv <= 1.0 + vtol, "%s: t=%.3f joint %zu velocity %.3f beyond %.3f", csv, t, j, qd[j], vmax[j]);
            if (method == TPJ_METHOD_JERK) {
                double fj = fabs(qddd[j]) / JERK_LIMIT;
                if (fj > worst_jerk) worst_jerk = fj;
                CHECK(fj <= 1.0 + JERK_METHOD_TOLERANCE, "%s: t=%.3f joint %zu jerk %.3f beyond %g", csv, t, j,
                      qddd[j], JERK_LIMIT);
                if (k > 0)
                    CHECK(fabs(qdd[j] - qdd_prev[j]) <= JERK_LIMIT * DT * (1.0 + JERK_METHOD_TOLERANCE),
                          "%s: servo-rate jerk beyond the limit at t=%.3f joint %zu", csv, t, j);
            }
            qdd_prev[j] = qdd[j];
            CHECK(q[j] >= lower[j] - 1e-9 && q[j] <= upper[j] + 1e-9, "joint %zu leaves its range at t=%.3f", j, t);
            if (k > 0) {
                /* q changes by at most qd_max * dt; qd by at most a bounded acceleration. */
                CHECK(fabs(q[j] - q_prev[j]) <= vmax[j] * DT * 1.05, "q jumps at t=%.3f joint %zu", t, j);
                CHECK(fabs(qd[j] - qd_prev[j]) <= 1000.0 * DT, "qd jumps at t=%.3f joint %zu", t, j);
            }
            q_prev[j] = q[j];
            qd_prev[j] = qd[j];
        }
    }
    /* The ends: the first and last waypoints, at rest; past T the state is clamped. */
    CHECK(tpj_trajectory_sample(traj, duration, q, qd, NULL, NULL) == TPJ_OK, "sample at T");
    for (size_t j = 0; j < n; ++j) {
        CHECK(fabs(q[j] - w[(n_w - 1) * dof + j]) < 1e-9, "q(T)[%zu] = %.12f, last waypoint %.12f", j, q[j],
              w[(n_w - 1) * dof + j]);
        CHECK(fabs(qd[j]) < 1e-6, "qd(T)[%zu] = %g, not at rest", j, qd[j]);
    }
    CHECK(tpj_trajectory_sample(traj, -1.0, q, qd, NULL, NULL) == TPJ_CLAMPED, "t < 0 is clamped");
    for (size_t j = 0; j < n; ++j) CHECK(fabs(q[j] - w[j]) < 1e-9 && fabs(qd[j]) < 1e-9, "q(0)[%zu]", j);
    CHECK(tpj_trajectory_sample(traj, duration + 1.0, q, NULL, NULL, NULL) == TPJ_CLAMPED, "t > T is clamped");

    /* Two threads sampling one trajectory agree bit for bit with each other. */
    long m = n_samples < MAX_SAMPLES ? n_samples : MAX_SAMPLES;
    double *a = malloc(sizeof(double) * (size_t)m * n), *b = malloc(sizeof(double) * (size_t)m * n);
    SampleJob ja = {traj, n, m, a}, jb = {traj, n, m, b};
    pthread_t ta, tb;
    pthread_create(&ta, NULL, sample_all, &ja);
    pthread_create(&tb, NULL, sample_all, &jb);
    pthread_join(ta, NULL);
    pthread_join(tb, NULL);
    CHECK(memcmp(a, b, sizeof(double) * (size_t)m * n) == 0, "concurrent samples differ");
    free(a);
    free(b);

    printf("%s (%s): T = %.4f s, %ld samples, peak |tau|/limit %.6f, |qd|/limit %.6f, |jerk|/limit %.6f\n", csv,
           method == TPJ_METHOD_JERK ? "jerk" : "torque", duration, n_samples, worst_tau, worst_qd, worst_jerk);
    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
}

int main(int argc, char **argv) {
    CHECK(tpj_version() >> 16 == TPJ_VERSION_MAJOR, "library ABI %u, header %d", tpj_version() >> 16,
          TPJ_VERSION_MAJOR);
    CHECK(strlen(tpj_version_string()) > 0, "version string");
    if (argc < 3 || argc % 2 == 0) {
        fprintf(stderr, "usage: %s robot.urdf waypoints.csv [...]\n", argv[0]);
        return 2;
    }
    for (int i = 1; i + 1 < argc; i += 2) {
        check_pair(argv[i], argv[i + 1], TPJ_METHOD_TORQUE);
        check_pair(argv[i], argv[i + 1], TPJ_METHOD_JERK);
    }
    if (check_failures) fprintf(stderr, "%d checks failed\n", check_failures);
    return check_failures ? 1 : 0;
}
