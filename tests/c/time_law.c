/* The time law through the C ABI: tpj_trajectory_path_state (s(t) and its derivatives),
 * tpj_trajectory_time_at (its monotone inverse, used here to time-stamp the waypoints)
 * and tpj_trajectory_sample_n (a batch equal, bit for bit, to single calls). */
#include "fixtures.h"

#define N_BATCH 257

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s INDUSTRIAL6_URDF\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    const double T = f.duration;
    double s_start = 0.0, s_end = 0.0;
    CHECK_OK(tpj_path_domain(f.path, &s_start, &s_end));

    /* s(t): from the domain's start to its end, never decreasing; sdot is ds/dt. */
    double s0 = -1.0, s1 = -1.0, sd = -1.0, sdd = -1.0, sddd = -1.0;
    CHECK_OK(tpj_trajectory_path_state(f.traj, 0.0, &s0, &sd, &sdd, &sddd));
    CHECK(s0 == s_start && sd == 0.0 && sdd == 0.0 && sddd == 0.0, "start: s %g sd %g sdd %g",
          s0, sd, sdd);
    CHECK_OK(tpj_trajectory_path_state(f.traj, T, &s1, NULL, NULL, NULL));
    CHECK(fabs(s1 - s_end) <= 1e-9 * s_end, "end: s %.17g, domain ends at %.17g", s1, s_end);
    CHECK_ERROR(tpj_trajectory_path_state(f.traj, T + 1.0, &s1, NULL, NULL, NULL), TPJ_CLAMPED, "");
    double previous = s_start;
    const double h = 1e-6;
    for (int i = 1; i < 1000; ++i) {
        double t = T * i / 1000.0, s, s_minus, s_plus;
        CHECK_OK(tpj_trajectory_path_state(f.traj, t, &s, &sd, NULL, NULL));
        CHECK(s >= previous, "s decreases at t = %g: %g after %g", t, s, previous);
        previous = s;
        tpj_trajectory_path_state(f.traj, t - h, &s_minus, NULL, NULL, NULL);
        tpj_trajectory_path_state(f.traj, t + h, &s_plus, NULL, NULL, NULL);
        double fd = (s_plus - s_minus) / (2 * h);
        CHECK(fabs(fd - sd) <= 1e-4 * (1.0 + fabs(sd)), "t = %g: sdot %g, ds/dt %g", t, sd, fd);
    }
    CHECK_ERROR(tpj_trajectory_path_state(f.traj, NAN, &s0, NULL, NULL, NULL),
                TPJ_ERR_INVALID_ARGUMENT, "`t`");

    /* Time-stamping the waypoints: waypoint k sits at the joint-space length of the chords
     * before it. Their times increase from 0 to T, and the trajectory passes through each
     * waypoint then. */
    const double *w = fixture_waypoints();
    double s_k = 0.0, t_previous = -1.0;
    for (int k = 0; k < 3; ++k) {
        if (k > 0) {
            double chord = 0.0;
            for (int j = 0; j < FIXTURE_DOF; ++j) {
                double d = w[k * FIXTURE_DOF + j] - w[(k - 1) * FIXTURE_DOF + j];
                chord += d * d;
            }
            s_k += sqrt(chord);
        }
        double t_k = -1.0, q[FIXTURE_DOF];
        CHECK_OK(tpj_trajectory_time_at(f.traj, s_k, &t_k));
        CHECK(t_k > t_previous && t_k >= 0.0 && t_k <= T, "waypoint %d at t = %g", k, t_k);
        t_previous = t_k;
        tpj_trajectory_sample(f.traj, t_k, q, NULL, NULL, NULL);
        for (int j = 0; j < FIXTURE_DOF; ++j)
            CHECK(fabs(q[j] - w[k * FIXTURE_DOF + j]) < 1e-6, "waypoint %d joint %d: q %.12g at t = %g",
                  k, j, q[j], t_k);
    }
    CHECK(t_previous > 0.999 * T, "the last waypoint at %g of T = %g", t_previous, T);
    double t_out = -1.0;
    CHECK_ERROR(tpj_trajectory_time_at(f.traj, s_end + 1.0, &t_out), TPJ_CLAMPED, "");
    CHECK(t_out == T, "beyond the end: t = %g", t_out);
    CHECK_ERROR(tpj_trajectory_time_at(f.traj, s_start - 1.0, &t_out), TPJ_CLAMPED, "");
    CHECK(t_out == 0.0, "before the start: t = %g", t_out);
    CHECK_ERROR(tpj_trajectory_time_at(f.traj, NAN, &t_out), TPJ_ERR_INVALID_ARGUMENT, "`s`");
    CHECK_ERROR(tpj_trajectory_time_at(f.traj, 0.1, NULL), TPJ_ERR_NULL_POINTER, "`t`");
    CHECK_ERROR(tpj_trajectory_time_at(NULL, 0.1, &t_out), TPJ_ERR_NULL_POINTER, "`trajectory`");

    /* A batch across both ends: the same bits as single calls, and CLAMPED. */
    static double q[N_BATCH * FIXTURE_DOF], qd[N_BATCH * FIXTURE_DOF], qdd[N_BATCH * FIXTURE_DOF],
        qddd[N_BATCH * FIXTURE_DOF], tau[N_BATCH * FIXTURE_DOF];
    const double t0 = -0.01, dt = (T + 0.02) / (N_BATCH - 1);
    CHECK_ERROR(tpj_trajectory_sample_n(f.traj, t0, dt, N_BATCH, q, qd, qdd, qddd, tau), TPJ_CLAMPED, "");
    for (int i = 0; i < N_BATCH; ++i) {
        double t = t0 + i * dt;
        double q1[FIXTURE_DOF], qd1[FIXTURE_DOF], qdd1[FIXTURE_DOF], qddd1[FIXTURE_DOF], tau1[FIXTURE_DOF];
        tpj_trajectory_sample(f.traj, t, q1, qd1, qdd1, qddd1);
        tpj_trajectory_torque(f.traj, t, tau1);
        const size_t r = (size_t)i * FIXTURE_DOF;
        CHECK(same_bits(q + r, q1, FIXTURE_DOF) && same_bits(qd + r, qd1, FIXTURE_DOF) &&
                  same_bits(qdd + r, qdd1, FIXTURE_DOF) && same_bits(qddd + r, qddd1, FIXTURE_DOF) &&
                  same_bits(tau + r, tau1, FIXTURE_DOF),
              "sample %d (t = %g) differs from the single calls", i, t);
    }
    /* Inside the domain: OK; outputs may be NULL; n = 0 writes nothing. */
    CHECK_OK(tpj_trajectory_sample_n(f.traj, 0.0, T / 10.0, 11, NULL, qd, NULL, NULL, NULL));
    CHECK_OK(tpj_trajectory_sample_n(f.traj, 0.0, 0.001, 0, NULL, NULL, NULL, NULL, NULL));
    CHECK_ERROR(tpj_trajectory_sample_n(f.traj, 0.0, NAN, 4, q, NULL, NULL, NULL, NULL),
                TPJ_ERR_INVALID_ARGUMENT, "`dt`");
    CHECK_ERROR(tpj_trajectory_sample_n(f.traj, NAN, 0.001, 4, q, NULL, NULL, NULL, NULL),
                TPJ_ERR_INVALID_ARGUMENT, "`t0`");
    CHECK_ERROR(tpj_trajectory_sample_n(f.traj, 0.0, 0.001, (size_t)-1 / 2, q, NULL, NULL, NULL, NULL),
                TPJ_ERR_INVALID_ARGUMENT, "`n`");

    fixture_free(&f);
    return finish("time_law: s(t), its inverse at the waypoints, batches equal to single calls");
}
