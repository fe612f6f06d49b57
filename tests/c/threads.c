/*
 * One trajectory used from 8 threads at once. The jerk method (250 rad/s^3 on every
 * joint) plans the given robot/path; a single thread then computes the reference:
 * tpj_trajectory_sample (q, qd, qdd, qddd) and tpj_trajectory_torque with their statuses
 * at every 0.5 ms from before 0 to past T (every 1 kHz sample and the points between),
 * and tpj_trajectory_stats. Then 8 threads, started together, go over all those times
 * in several rounds, each thread in its own order per round (forward, backward, strided,
 * shuffled), while two threads per round compute the stats, and every result must equal
 * the reference bit for bit. Each round every thread also fails a call with a message of
 * its own and, once all threads have failed theirs, must still read its own message from
 * tpj_last_error (the message is per thread), as must the main thread at the end.
 *
 *   threads robot.urdf waypoints.csv [rounds (default 16)]
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdint.h>

#include "fixtures.h"
#include "waypoints_csv.h"

#define THREADS 8
#define STEP 0.0005 /* half the 1 kHz servo period */
#define JERK_LIMIT 250.0
#define OUTPUTS 5 /* q, qd, qdd, qddd, tau */

typedef struct {
    const TpjTrajectory *traj;
    size_t dof, n_times, row; /* row = OUTPUTS * dof doubles per time */
    const double *times;
    const double *ref;        /* n_times rows */
    const int *ref_status;    /* n_times * 2: sample, torque */
    const TpjTrajectoryStats *ref_stats;
    pthread_barrier_t *barrier;
    int rounds;
} Shared;

typedef struct {
    const Shared *shared;
    int id;
    size_t *order;
    /* Results, read by the main thread after the join. */
    long compared, mismatches, first_mismatch, stats_runs, stats_mismatches, message_mismatches;
    char message_seen[256];
} Worker;

static uint64_t next_random(uint64_t *state) {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    return *state;
}

static size_t gcd(size_t a, size_t b) {
    while (b) {
        size_t t = a % b;
        a = b;
        b = t;
    }
    return a;
}

/* The visiting order of round `round` for worker `id`: a permutation of 0..n-1. */
static void make_order(size_t *order, size_t n, int id, int round) {
    int kind = (id + round) % 4;
    size_t stride = 7919 + 2 * (size_t)id;
    while (gcd(stride, n) != 1) ++stride;
    uint64_t state = 0x9e3779b97f4a7c15ull ^ ((uint64_t)id << 32) ^ (uint64_t)(round + 1);
    for (size_t i = 0; i < n; ++i) {
        switch (kind) {
        case 0: order[i] = i; break;
        case 1: order[i] = n - 1 - i; break;
        case 2: order[i] = (i * stride + (size_t)id) % n; break;
        default: order[i] = i; break;
        }
    }
    if (kind == 3)
        for (size_t i = n - 1; i > 0; --i) {
            size_t j = (size_t)(next_random(&state) % (i + 1)), t = order[i];
            order[i] = order[j];
            order[j] = t;
        }
}

static void *work(void *arg) {
    Worker *w = arg;
    const Shared *s = w->shared;
    double out[OUTPUTS * TPJ_MAX_DOF];
    const size_t d = s->dof;
    pthread_barrier_wait(s->barrier); /* start together */
    for (int round = 0; round < s->rounds; ++round) {
        make_order(w->order, s->n_times, w->id, round);
        for (size_t i = 0; i < s->n_times; ++i) {
            size_t k = w->order[i];
            double t = s->times[k];
            int st_sample = tpj_trajectory_sample(s->traj, t, out, out + d, out + 2 * d, out + 3 * d);
            int st_torque = tpj_trajectory_torque(s->traj, t, out + 4 * d);
            ++w->compared;
            if (st_sample != s->ref_status[2 * k] || st_torque != s->ref_status[2 * k + 1] ||
                !same_bits(out, s->ref + k * s->row, s->row)) {
                if (w->mismatches++ == 0) w->first_mismatch = (long)k;
            }
        }
        /* Two of the eight threads compute the stats while the others sample. */
        if (w->id % 4 == round % 4) {
            TpjTrajectoryStats st;
            memset(&st, 0, sizeof st);
            st.struct_size = (uint32_t)sizeof st;
            ++w->stats_runs;
            if (tpj_trajectory_stats(s->traj, NULL, &st) != TPJ_OK || memcmp(&st, s->ref_stats, sizeof st) != 0)
                ++w->stats_mismatches;
        }
        /* A failure of this thread's own, then, once every thread has had one, its own
         * message must still be there. */
        char file[64], buf[256];
        snprintf(file, sizeof file, "/nonexistent/thread-%d-round-%d.urdf", w->id, round);
        TpjRobot *robot = NULL;
        tpj_robot_load_urdf(file, NULL, NULL, &robot);
        pthread_barrier_wait(s->barrier);
        tpj_trajectory_sample(s->traj, 0.0, out, NULL, NULL, NULL); /* a success keeps it */
        tpj_last_error(buf, sizeof buf);
        if (strstr(buf, file) == NULL) {
            if (w->message_mismatches++ == 0) snprintf(w->message_seen, sizeof w->message_seen, "%s", buf);
        }
        pthread_barrier_wait(s->barrier);
    }
    return NULL;
}

int main(int argc, char **argv) {
    if (argc < 3 || argc > 4) {
        fprintf(stderr, "usage: %s robot.urdf waypoints.csv [rounds]\n", argv[0]);
        return 2;
    }
    int rounds = argc == 4 ? atoi(argv[3]) : 16;
    if (rounds < 1) return 2;
    static double w[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t n_w = 0, dof = 0;
    if (waypoints_read_csv(argv[2], w, &n_w, &dof) != 0 || dof > TPJ_MAX_DOF) {
        fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
    }
    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;
    CHECK_OK(tpj_robot_load_urdf(argv[1], NULL, NULL, &robot));
    CHECK_OK(tpj_path_from_waypoints(w, n_w, dof, &path));
    TpjPlanOptions opt;
    tpj_plan_options_default(&opt);
    double jerk[TPJ_MAX_DOF];
    for (size_t j = 0; j < dof; ++j) jerk[j] = JERK_LIMIT;
    opt.method = TPJ_METHOD_JERK;
    opt.jerk_max = jerk;
    CHECK_OK(tpj_plan(robot, path, &opt, &traj));
    if (!traj) return 1;
    double duration = 0.0;
    tpj_trajectory_duration(traj, &duration);

    /* Times: from -2 STEP to T + 2 STEP, so the clamped ends are in too. */
    size_t n_times = (size_t)floor(duration / STEP) + 5, row = OUTPUTS * dof;
    double *times = malloc(n_times * sizeof *times), *ref = malloc(n_times * row * sizeof *ref);
    int *ref_status = malloc(2 * n_times * sizeof *ref_status);
    for (size_t k = 0; k < n_times; ++k) {
        times[k] = ((double)k - 2.0) * STEP;
        double *r = ref + k * row;
        ref_status[2 * k] = tpj_trajectory_sample(traj, times[k], r, r + dof, r + 2 * dof, r + 3 * dof);
        ref_status[2 * k + 1] = tpj_trajectory_torque(traj, times[k], r + 4 * dof);
    }
    CHECK(ref_status[0] == TPJ_CLAMPED && ref_status[2 * (n_times - 1)] == TPJ_CLAMPED, "the ends are not clamped");
    CHECK(ref_status[2 * 2] == TPJ_OK && ref_status[2 * 3 + 1] == TPJ_OK, "inside [0, T] is not TPJ_OK");
    CHECK(!same_bits(ref + 2 * row, ref + (n_times / 2) * row, dof), "the reference does not move");
    TpjTrajectoryStats ref_stats;
    memset(&ref_stats, 0, sizeof ref_stats);
    ref_stats.struct_size = (uint32_t)sizeof ref_stats;
    CHECK_OK(tpj_trajectory_stats(traj, NULL, &ref_stats));

    /* The main thread's own message, to be kept through everything the workers do. */
    TpjRobot *none = NULL;
    CHECK(tpj_robot_load_urdf("/nonexistent/main-thread.urdf", NULL, NULL, &none) == TPJ_ERR_IO, "missing file");

    pthread_barrier_t barrier;
    pthread_barrier_init(&barrier, NULL, THREADS);
    Shared shared = {traj, dof, n_times, row, times, ref, ref_status, &ref_stats, &barrier, rounds};
    Worker workers[THREADS];
    pthread_t threads[THREADS];
    for (int i = 0; i < THREADS; ++i) {
        memset(&workers[i], 0, sizeof workers[i]);
        workers[i].shared = &shared;
        workers[i].id = i;
        workers[i].order = malloc(n_times * sizeof(size_t));
        CHECK(pthread_create(&threads[i], NULL, work, &workers[i]) == 0, "pthread_create %d", i);
    }
    long compared = 0, stats_runs = 0;
    for (int i = 0; i < THREADS; ++i) {
        pthread_join(threads[i], NULL);
        Worker *wk = &workers[i];
        compared += wk->compared;
        stats_runs += wk->stats_runs;
        CHECK(wk->mismatches == 0, "thread %d: %ld of %ld samples differ from the reference, first at t = %g", i,
              wk->mismatches, wk->compared, wk->mismatches ? times[wk->first_mismatch] : 0.0);
        CHECK(wk->stats_mismatches == 0, "thread %d: %ld of %ld stats differ", i, wk->stats_mismatches, wk->stats_runs);
        CHECK(wk->message_mismatches == 0, "thread %d: %ld rounds saw another message: %s", i, wk->message_mismatches,
              wk->message_seen);
        free(wk->order);
    }
    pthread_barrier_destroy(&barrier);
    CHECK(compared == (long)THREADS * rounds * (long)n_times, "compared %ld samples", compared);
    CHECK(stats_runs == 2L * rounds, "%ld concurrent stats runs", stats_runs);
    char buf[256];
    tpj_last_error(buf, sizeof buf);
    CHECK(strstr(buf, "/nonexistent/main-thread.urdf") != NULL, "the main thread's message changed: %s", buf);

    printf("%s: T = %.4f s, %d threads x %d rounds x %zu times sampled, %ld stats in parallel\n", argv[2], duration,
           THREADS, rounds, n_times, stats_runs);
    free(times);
    free(ref);
    free(ref_status);
    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return finish("concurrent sampling agrees with the reference bit for bit");
}
