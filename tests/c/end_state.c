/* The end-state rule: at and outside the ends (t <= 0, t >= T) a plan from rest to rest
 * is at rest, for every method. qd = qdd = qddd = 0 exactly, the position is the path's
 * end (or start), and tpj_trajectory_torque is the static torque, the same as
 * tpj_robot_inverse_dynamics with zero velocity and acceleration. Inside, just before T,
 * a torque-limited plan still brakes (so the rule is what makes the end quiet, not a
 * plan that happens to end at zero acceleration). */
#include "fixtures.h"

static const double ZERO[FIXTURE_DOF] = {0};

/* Every value is zero (either sign: q' * 0 is -0 where q' < 0). */
static int all_zero(const double *v) {
    for (int j = 0; j < FIXTURE_DOF; ++j)
        if (v[j] != 0.0) return 0;
    return 1;
}

static void check_rest_at(const Fixture *f, const TpjTrajectory *traj, double t,
                          TpjStatus expected, const char *method) {
    double q[FIXTURE_DOF], qd[FIXTURE_DOF], qdd[FIXTURE_DOF], qddd[FIXTURE_DOF];
    double tau[FIXTURE_DOF], tau_static[FIXTURE_DOF];
    TpjStatus s = tpj_trajectory_sample(traj, t, q, qd, qdd, qddd);
    CHECK(s == expected, "%s: sample at t = %g returned %s", method, t, tpj_status_name(s));
    CHECK(all_zero(qd) && all_zero(qdd) && all_zero(qddd),
          "%s: at t = %g not at rest: qd0 %g qdd0 %g qddd0 %g", method, t, qd[0], qdd[0],
          qddd[0]);
    s = tpj_trajectory_torque(traj, t, tau);
    CHECK(s == expected, "%s: torque at t = %g returned %s", method, t, tpj_status_name(s));
    CHECK_OK(tpj_robot_inverse_dynamics(f->robot, q, ZERO, ZERO, tau_static));
    for (int j = 0; j < FIXTURE_DOF; ++j)
        CHECK(fabs(tau[j] - tau_static[j]) <= 1e-12 * (1.0 + fabs(tau_static[j])),
              "%s: at t = %g joint %d torque %.17g, static %.17g", method, t, j, tau[j],
              tau_static[j]);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s INDUSTRIAL6_URDF\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    const double *w = fixture_waypoints();

    /* A torque-limited plan brakes hard right up to T. */
    double qdd_before[FIXTURE_DOF];
    CHECK_OK(tpj_trajectory_sample(f.traj, f.duration - 1e-4, NULL, NULL, qdd_before, NULL));
    double braking = 0.0;
    for (int j = 0; j < FIXTURE_DOF; ++j) braking = fmax(braking, fabs(qdd_before[j]));
    CHECK(braking > 1.0, "the torque plan does not brake before T (|qdd| %g)", braking);

    TpjPlanOptions options;
    double jerk_max[FIXTURE_DOF] = {250, 250, 250, 250, 250, 250};
    tpj_plan_options_default(&options);
    options.method = TPJ_METHOD_JERK;
    options.jerk_max = jerk_max;
    TpjTrajectory *jerk = NULL;
    CHECK_OK(tpj_plan(f.robot, f.path, &options, &jerk));

    const TpjTrajectory *plans[2] = {f.traj, jerk};
    const char *names[2] = {"torque", "jerk"};
    for (int m = 0; m < 2; ++m) {
        if (!plans[m]) continue;
        double T = 0.0, q_end[FIXTURE_DOF], q_start[FIXTURE_DOF];
        tpj_trajectory_duration(plans[m], &T);
        check_rest_at(&f, plans[m], T, TPJ_OK, names[m]);
        check_rest_at(&f, plans[m], T + 0.5, TPJ_CLAMPED, names[m]);
        check_rest_at(&f, plans[m], 1e9, TPJ_CLAMPED, names[m]);
        check_rest_at(&f, plans[m], 0.0, TPJ_OK, names[m]);
        check_rest_at(&f, plans[m], -0.25, TPJ_CLAMPED, names[m]);
        /* Held where the path ends and starts. */
        tpj_trajectory_sample(plans[m], T + 1.0, q_end, NULL, NULL, NULL);
        tpj_trajectory_sample(plans[m], -1.0, q_start, NULL, NULL, NULL);
        for (int j = 0; j < FIXTURE_DOF; ++j) {
            CHECK(fabs(q_end[j] - w[2 * FIXTURE_DOF + j]) < 1e-12, "%s: q_end[%d] %.17g",
                  names[m], j, q_end[j]);
            CHECK(fabs(q_start[j] - w[j]) < 1e-12, "%s: q_start[%d] %.17g", names[m], j,
                  q_start[j]);
        }
    }
    tpj_trajectory_free(jerk);
    fixture_free(&f);
    return finish("end_state: every method at rest at and outside its ends, static torque");
}
