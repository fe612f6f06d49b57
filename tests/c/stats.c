/*
 * tpj_trajectory_stats through the C ABI: a wrong struct_size (of the stats or of the
 * options) and a bad dt or limit are rejected by name and leave the output untouched;
 * on a planned trajectory the statistics agree with what this program computes itself
 * from tpj_trajectory_torque and tpj_trajectory_sample on the same sample times (peak
 * torque and its fraction of the limit, RMS torque rate, ISTR, analytic and servo-rate
 * jerk), the peak torque stays within its limit, and the fractions follow the limits
 * passed in.
 *
 *   stats robot.urdf waypoints.csv
 */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "waypoints_csv.h"

#define DT 0.001
/* The planner bounds torque between grid points up to a third-order remainder (README:
 * at most 3e-6 of the limit at N = 500 on the shipped paths; 1 kHz samples see less). */
#define TORQUE_TOLERANCE 1e-6

static int close_rel(double got, double want, double tol) {
    return fabs(got - want) <= tol * fmax(fabs(want), 1e-300);
}

/* What the library should report, computed here from the per-sample C functions. */
typedef struct {
    size_t samples;
    double tau_abs[TPJ_MAX_DOF], tau_fraction[TPJ_MAX_DOF], rms[TPJ_MAX_DOF], istr[TPJ_MAX_DOF];
    double jerk_abs[TPJ_MAX_DOF], servo_jerk_abs[TPJ_MAX_DOF];
} Reference;

static void reference(const TpjTrajectory *traj, size_t dof, double duration, const double *tau_max,
                      Reference *r) {
    memset(r, 0, sizeof *r);
    /* The servo cycles t_k = k dt up to the first at or after T (T itself when a whole
     * number of periods, within rounding); past T the trajectory holds its end state. */
    long steps = (long)ceil(duration / DT);
    if (steps > 0 && fabs((steps - 1) * DT - duration) <= 1e-12 * fmax(duration, 1.0)) --steps;
    int last_is_t = fabs(steps * DT - duration) <= 1e-12 * fmax(duration, 1.0);
    double tau[TPJ_MAX_DOF], tau_prev[TPJ_MAX_DOF], qdd[TPJ_MAX_DOF], qdd_prev[TPJ_MAX_DOF], qddd[TPJ_MAX_DOF];
    double sum[TPJ_MAX_DOF] = {0}, t_prev = 0.0;
    for (long k = 0; k <= steps; ++k) {
        double t = k == steps && last_is_t ? duration : k * DT;
        TpjStatus in_time = t > duration ? TPJ_CLAMPED : TPJ_OK;
        CHECK(tpj_trajectory_torque(traj, t, tau) == in_time, "torque at t=%g", t);
        CHECK(tpj_trajectory_sample(traj, t, NULL, NULL, qdd, qddd) == in_time, "sample at t=%g", t);
        for (size_t j = 0; j < dof; ++j) {
            r->tau_abs[j] = fmax(r->tau_abs[j], fabs(tau[j]));
            r->tau_fraction[j] = fmax(r->tau_fraction[j], fabs(tau[j]) / tau_max[j]); /* tau_min = -tau_max */
            r->jerk_abs[j] = fmax(r->jerk_abs[j], fabs(qddd[j]));
            if (k > 0) {
                double h = t - t_prev, rate = (tau[j] - tau_prev[j]) / h;
                sum[j] += rate * rate;
                r->istr[j] += rate * rate * h;
                r->servo_jerk_abs[j] = fmax(r->servo_jerk_abs[j], fabs(qdd[j] - qdd_prev[j]) / h);
            }
            tau_prev[j] = tau[j];
            qdd_prev[j] = qdd[j];
        }
        t_prev = t;
    }
    r->samples = (size_t)steps + 1;
    for (size_t j = 0; j < dof; ++j) r->rms[j] = sqrt(sum[j] / (double)steps);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s robot.urdf waypoints.csv\n", argv[0]);
        return 2;
    }
    static double w[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t n_w = 0, dof = 0;
    if (waypoints_read_csv(argv[2], w, &n_w, &dof) != 0 || dof > TPJ_MAX_DOF) {
        fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
    }
    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;
    CHECK_ERROR(tpj_robot_load_urdf(argv[1], NULL, NULL, &robot), TPJ_OK, "");
    CHECK_ERROR(tpj_path_from_waypoints(w, n_w, dof, &path), TPJ_OK, "");
    CHECK_ERROR(tpj_plan(robot, path, NULL, &traj), TPJ_OK, "");
    if (!traj) return 1;
    double effort[TPJ_MAX_DOF], duration = 0.0;
    tpj_robot_limits(robot, NULL, NULL, NULL, effort, NULL);
    tpj_trajectory_duration(traj, &duration);

    /* Rejections: named, and the output is left as it was. */
    TpjTrajectoryStats st;
    memset(&st, 0, sizeof st);
    st.struct_size = (uint32_t)sizeof st;
    TpjStatsOptions opt;
    CHECK_ERROR(tpj_stats_options_init(NULL, sizeof(TpjStatsOptions)), TPJ_ERR_NULL_POINTER, "options");
    CHECK_ERROR(tpj_stats_options_default(&opt), TPJ_OK, "");
    CHECK(opt.struct_size == sizeof opt && opt.dt == 0.001 && !opt.tau_max && !opt.jerk_max, "defaults");
    CHECK_ERROR(tpj_trajectory_stats(NULL, &opt, &st), TPJ_ERR_NULL_POINTER, "trajectory");
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, NULL), TPJ_ERR_NULL_POINTER, "stats");
    st.struct_size = (uint32_t)sizeof st - 8;
    st.duration = -7.0;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "stats->struct_size");
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "tpj_trajectory_stats_init");
    st.struct_size = 0;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "stats->struct_size");
    st.struct_size = (uint32_t)sizeof st;
    opt.struct_size = 4;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "options->struct_size");
    opt.struct_size = (uint32_t)sizeof opt;
    const double bad_dt[] = {0.0, -0.001, 5e-7, 1.5, NAN, INFINITY};
    for (size_t k = 0; k < sizeof bad_dt / sizeof bad_dt[0]; ++k) {
        opt.dt = bad_dt[k];
        CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "options->dt");
    }
    opt.dt = DT;
    double jerk_max[TPJ_MAX_DOF];
    for (size_t j = 0; j < dof; ++j) jerk_max[j] = 200.0 + 10.0 * (double)j;
    jerk_max[2] = 0.0;
    opt.jerk_max = jerk_max;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "jerk_max[2]");
    jerk_max[2] = 220.0;
    double tau_max[TPJ_MAX_DOF];
    for (size_t j = 0; j < dof; ++j) tau_max[j] = effort[j];
    tau_max[1] = -1.0;
    opt.tau_max = tau_max;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st), TPJ_ERR_INVALID_ARGUMENT, "tau_max[1]");
    tau_max[1] = effort[1];
    CHECK(st.duration == -7.0, "stats written by a failed call");

    /* Defaults (URDF limits, no jerk limit) against this program's own sampling. */
    CHECK_ERROR(tpj_trajectory_stats(traj, NULL, &st), TPJ_OK, "");
    Reference ref;
    reference(traj, dof, duration, effort, &ref);
    CHECK(st.struct_size == sizeof st, "struct_size %u", st.struct_size);
    CHECK(st.dof == dof, "dof %u", st.dof);
    CHECK(st.dt == DT, "dt %g", st.dt);
    CHECK(st.samples == ref.samples, "samples %zu, expected %zu", st.samples, ref.samples);
    CHECK(st.duration == duration, "duration %.17g vs %.17g", st.duration, duration);
    CHECK(st.planning_time > 0.0 && st.planning_time < 10.0, "planning time %g s", st.planning_time);
    double worst = 0.0;
    for (size_t j = 0; j < dof; ++j) {
        CHECK(st.tau_fraction[j] <= 1.0 + TORQUE_TOLERANCE, "joint %zu peak torque %.9f of its limit", j,
              st.tau_fraction[j]);
        worst = fmax(worst, st.tau_fraction[j]);
        CHECK(close_rel(st.tau_abs[j], ref.tau_abs[j], 1e-12), "joint %zu |tau| %.17g vs %.17g", j, st.tau_abs[j],
              ref.tau_abs[j]);
        CHECK(close_rel(st.tau_fraction[j], ref.tau_fraction[j], 1e-12), "joint %zu tau fraction %.17g vs %.17g", j,
              st.tau_fraction[j], ref.tau_fraction[j]);
        CHECK(close_rel(st.rms_torque_rate[j], ref.rms[j], 1e-9), "joint %zu RMS %.17g vs %.17g", j,
              st.rms_torque_rate[j], ref.rms[j]);
        CHECK(close_rel(st.istr[j], ref.istr[j], 1e-9), "joint %zu ISTR %.17g vs %.17g", j, st.istr[j], ref.istr[j]);
        CHECK(close_rel(st.jerk_abs[j], ref.jerk_abs[j], 1e-12), "joint %zu jerk %.17g vs %.17g", j, st.jerk_abs[j],
              ref.jerk_abs[j]);
        CHECK(close_rel(st.servo_jerk_abs[j], ref.servo_jerk_abs[j], 1e-9), "joint %zu servo jerk %.17g vs %.17g", j,
              st.servo_jerk_abs[j], ref.servo_jerk_abs[j]);
        CHECK(st.qd_fraction[j] >= 0.0 && st.qd_fraction[j] <= 1.0 + 1e-4, "joint %zu qd fraction %g", j,
              st.qd_fraction[j]);
        CHECK(isnan(st.jerk_fraction[j]), "joint %zu jerk fraction %g without a jerk limit", j, st.jerk_fraction[j]);
        /* Units: the ISTR is RMS^2 * M dt (N^2 m^2 / s) over the M uniform intervals of
         * the servo cycles, M dt within one period of T. */
        const double cycles_time = (double)(st.samples - 1) * DT;
        CHECK(close_rel(st.istr[j], st.rms_torque_rate[j] * st.rms_torque_rate[j] * cycles_time, 1e-9),
              "joint %zu ISTR %g vs RMS^2 M dt %g", j, st.istr[j],
              st.rms_torque_rate[j] * st.rms_torque_rate[j] * cycles_time);
        CHECK(cycles_time >= duration && cycles_time < duration + DT, "M dt %g for T %g", cycles_time, duration);
    }
    /* Time-optimal: some joint rides its torque limit. */
    CHECK(worst > 0.999, "peak torque fraction %g: not time-optimal?", worst);
    for (size_t j = dof; j < TPJ_MAX_DOF; ++j)
        CHECK(isnan(st.tau_abs[j]) && isnan(st.istr[j]), "entry %zu beyond dof is not NaN", j);

    /* The same through explicit options, with twice the torque limits and a jerk limit:
     * the fractions halve, the rest is unchanged. */
    TpjTrajectoryStats st2;
    st2.struct_size = (uint32_t)sizeof st2;
    for (size_t j = 0; j < dof; ++j) tau_max[j] = 2.0 * effort[j];
    opt.tau_max = tau_max;
    opt.jerk_max = jerk_max;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st2), TPJ_OK, "");
    for (size_t j = 0; j < dof; ++j) {
        CHECK(close_rel(st2.tau_fraction[j], st.tau_fraction[j] / 2.0, 1e-12), "joint %zu fraction %g vs %g / 2", j,
              st2.tau_fraction[j], st.tau_fraction[j]);
        CHECK(st2.istr[j] == st.istr[j] && st2.rms_torque_rate[j] == st.rms_torque_rate[j], "joint %zu rates differ",
              j);
        CHECK(close_rel(st2.jerk_fraction[j], st.jerk_abs[j] / jerk_max[j], 1e-12), "joint %zu jerk fraction %g", j,
              st2.jerk_fraction[j]);
    }

    /* A finer dt: the bang-bang plan's torque jumps at grid points make the ISTR grow
     * (it would converge for a continuous torque). */
    opt.dt = DT / 10.0;
    CHECK_ERROR(tpj_trajectory_stats(traj, &opt, &st2), TPJ_OK, "");
    CHECK(st2.istr[0] > 2.0 * st.istr[0], "ISTR at dt/10 %g vs %g at dt", st2.istr[0], st.istr[0]);

    printf("%s: T = %.4f s, %zu samples, planning %.3f ms\n", argv[2], st.duration, st.samples,
           st.planning_time * 1e3);
    printf("joint  tau/lim   RMS taudot N*m/s   ISTR N^2*m^2/s   jerk rad/s^3   servo jerk rad/s^3\n");
    for (size_t j = 0; j < dof; ++j)
        printf("%5zu  %.6f  %16.4g  %15.4g  %13.4g  %19.4g\n", j, st.tau_fraction[j], st.rms_torque_rate[j],
               st.istr[j], st.jerk_abs[j], st.servo_jerk_abs[j]);

    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
    if (check_failures) fprintf(stderr, "%d checks failed\n", check_failures);
    return check_failures ? 1 : 0;
}
