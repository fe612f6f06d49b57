/*
 * The executor through the C ABI, against emulated drives ("sim:6"): the defaults, every
 * NULL argument, bad settings and interface names (each named in the message), a whole
 * execution with every record buffer (the drives follow the commands with a lag and end
 * where the trajectory ends), and the ends that are not completions, each with its own
 * status: a start-position mismatch, a drive fault mid-motion, a stop from another
 * thread and a second execute while one runs; lost frames judged by run and window.
 *
 *   executor robots/industrial6.urdf
 */
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <time.h>

#include "fixtures.h"

#define N FIXTURE_DOF

#define CHECK_NULL(call, arg) CHECK_ERROR(call, TPJ_ERR_NULL_POINTER, "argument `" arg "` is NULL")

/* "sim:6?offset=0:q0&...&offset=5:q5" (the emulated drives power up at the trajectory's
 * start) followed by `extra` ("" or "&fault=..."). */
static void sim_at_start(const TpjTrajectory *traj, const char *extra, char *name, size_t size) {
    double q[N];
    tpj_trajectory_sample(traj, 0.0, q, NULL, NULL, NULL);
    int n = snprintf(name, size, "sim:%d?", N);
    for (int j = 0; j < N; ++j)
        n += snprintf(name + n, size - (size_t)n, "%soffset=%d:%.17g", j ? "&" : "", j, q[j]);
    snprintf(name + n, size - (size_t)n, "%s", extra);
}

static TpjExecutorConfig quick_config(void) {
    TpjExecutorConfig c;
    CHECK_OK(tpj_executor_config_default(&c));
    c.settle_time = 0.1;
    /* A shared machine: scheduling delays are not what these tests are about. */
    c.overrun_budget = UINT32_MAX;
    c.overrun_run = UINT32_MAX;
    c.lost_frame_budget = 1000;
    return c;
}

static void defaults_and_nulls(const Fixture *f) {
    TpjExecutorConfig c;
    CHECK_OK(tpj_executor_config_default(&c));
    CHECK(c.struct_size == sizeof c, "struct_size %u", c.struct_size);
    CHECK(c.cycle_period_ns == 1000000 && c.n_joints == 0 && c.joints == NULL,
          "defaults: period %llu, n_joints %zu", (unsigned long long)c.cycle_period_ns, c.n_joints);
    CHECK(c.lost_frame_run == 50 && c.lost_frame_budget == 10 && c.overrun_run == 50 && c.overrun_budget == 10 &&
              c.fault_window == 0.1,
          "fault criteria defaults: lost %u in a row / %u gaps per window, overruns %u / %u, window %g s",
          c.lost_frame_run, c.lost_frame_budget, c.overrun_run, c.overrun_budget, c.fault_window);
    TpjJointDrive j;
    CHECK_OK(tpj_joint_drive_default(3, &j));
    CHECK(j.drive == 3 && j.direction == 1 && fabs(j.counts_per_unit - 1048576.0 / 6.283185307179586) < 1e-9,
          "joint default: drive %u direction %d counts %g", j.drive, j.direction, j.counts_per_unit);
    TpjExecReport r;
    CHECK_OK(tpj_exec_report_setup(&r));
    CHECK(r.struct_size == sizeof r && r.record_capacity == 0 && r.fault_drive == -1, "report init");

    CHECK_NULL(tpj_executor_config_init(NULL, sizeof c), "config");
    CHECK_NULL(tpj_joint_drive_default(0, NULL), "joint");
    CHECK_NULL(tpj_exec_report_init(NULL, sizeof r), "report");
    TpjExecutor *ex = POISON(TpjExecutor);
    CHECK_NULL(tpj_executor_open(NULL, NULL, &ex), "interface");
    CHECK_RESET(ex);
    CHECK_NULL(tpj_executor_open("sim:6", NULL, NULL), "executor");
    CHECK_NULL(tpj_execute(NULL, f->traj, &r), "executor");
    CHECK_NULL(tpj_executor_stop(NULL), "executor");
    tpj_executor_close(NULL); /* a no-op */

    char name[512];
    sim_at_start(f->traj, "", name, sizeof name);
    CHECK_OK(tpj_executor_open(name, NULL, &ex));
    CHECK_NULL(tpj_execute(ex, NULL, &r), "trajectory");
    CHECK_NULL(tpj_execute(ex, f->traj, NULL), "report");
    r.struct_size = 8;
    CHECK_ERROR(tpj_execute(ex, f->traj, &r), TPJ_ERR_INVALID_ARGUMENT, "report->struct_size");
    CHECK_OK(tpj_executor_stop(ex)); /* nothing running: a no-op */
    tpj_executor_close(ex);
}

/* tpj_executor_open(name, config) fails with `status` and a message containing `needle`,
 * leaving the out-handle NULL. */
static void check_open_fails(const char *name, const TpjExecutorConfig *c, TpjStatus status,
                             const char *needle) {
    TpjExecutor *ex = POISON(TpjExecutor);
    CHECK_ERROR(tpj_executor_open(name, c, &ex), status, needle);
    CHECK_RESET(ex);
    if (ex && ex != POISON(TpjExecutor)) tpj_executor_close(ex);
}

static void bad_settings(void) {
    TpjExecutorConfig c = quick_config();
    c.struct_size = 4;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "config->struct_size");
    c = quick_config();
    c.n_joints = N;
    check_open_fails("sim:6", &c, TPJ_ERR_NULL_POINTER, "config->joints");
    TpjJointDrive joints[N];
    for (int j = 0; j < N; ++j) tpj_joint_drive_default((uint32_t)j, &joints[j]);
    c.joints = joints;
    joints[2].direction = 0;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "joints[2].direction");
    joints[2].direction = -1;
    joints[4].counts_per_unit = NAN;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "joints[4].counts_per_unit");
    joints[4].counts_per_unit = 1000.0;
    joints[5].drive = 7;
    /* Only the bus knows how many drives there are. */
    check_open_fails("sim:6", &c, TPJ_ERR_ETHERCAT, "joints[5] is on drive 7");
    c = quick_config();
    c.cycle_period_ns = 0;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "cycle_period_ns");
    c = quick_config();
    c.fault_window = 1e-4;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "fault_window");
    c.fault_window = NAN;
    check_open_fails("sim:6", &c, TPJ_ERR_INVALID_ARGUMENT, "fault_window");
    c = quick_config();
    check_open_fails("sim:0", &c, TPJ_ERR_INVALID_ARGUMENT, "interface");
    check_open_fails("sim:6?bogus=1", &c, TPJ_ERR_INVALID_ARGUMENT, "bogus");
    check_open_fails("sim:6?fault=9@10", &c, TPJ_ERR_INVALID_ARGUMENT, "9");
    check_open_fails("tpjnosuchnic0", &c, TPJ_ERR_ETHERCAT, "tpjnosuchnic0");
}

static void full_run(const Fixture *f) {
    char name[512];
    sim_at_start(f->traj, "", name, sizeof name);
    TpjExecutorConfig c = quick_config();
    TpjExecutor *ex = NULL;
    CHECK_OK(tpj_executor_open(name, &c, &ex));
    if (!ex) return;
    size_t capacity = (size_t)((f->duration + c.settle_time) * 1000.0) + 100;
    double *buf = calloc(capacity * (1 + 6 * N), sizeof(double));
    TpjExecReport r;
    tpj_exec_report_setup(&r);
    r.record_capacity = capacity;
    r.time = buf;
    r.commanded_position = buf + capacity;
    r.commanded_velocity = buf + capacity * (1 + N);
    r.commanded_torque = buf + capacity * (1 + 2 * N);
    r.actual_position = buf + capacity * (1 + 3 * N);
    r.actual_velocity = buf + capacity * (1 + 4 * N);
    r.actual_torque = buf + capacity * (1 + 5 * N);
    CHECK_OK(tpj_execute(ex, f->traj, &r));
    CHECK(r.stop_status == TPJ_OK, "stop status %s", tpj_status_name(r.stop_status));
    /* Every cycle is recorded: streaming, the settle time, then the few cycles of
     * disabling the drives, at the time of the command (held after the end). */
    size_t expected = (size_t)((f->duration + c.settle_time) * 1000.0);
    CHECK(r.recorded_cycles == r.cycles, "%zu recorded of %llu", r.recorded_cycles,
          (unsigned long long)r.cycles);
    size_t advancing = 0;
    for (size_t k = 1; k < r.recorded_cycles; ++k) {
        double step = r.time[k] - r.time[k - 1];
        CHECK(fabs(step - 1e-3) < 1e-9 || step == 0.0, "time step %zu: %g", k, step);
        advancing += step > 0.0;
    }
    CHECK(advancing + 2 >= expected && advancing <= expected + 2 && r.cycles < expected + 100,
          "%zu advancing steps of %llu cycles, expected %zu", advancing,
          (unsigned long long)r.cycles, expected);
    /* Timing is reported, not asserted (shared machines): only its consistency. */
    CHECK(r.period_mean_ns > 0.0 && r.period_max_ns >= r.period_mean_ns &&
              r.jitter_max_ns >= r.jitter_p99_ns && r.work_max_ns >= r.work_mean_ns,
          "period mean %g max %g, jitter p99 %g max %g, work mean %g max %g", r.period_mean_ns,
          r.period_max_ns, r.jitter_p99_ns, r.jitter_max_ns, r.work_mean_ns, r.work_max_ns);
    CHECK(r.fault_drive == -1, "fault on drive %d", r.fault_drive);
    /* The drives lag (second-order model) but follow within the limit, and stand at the
     * end of the trajectory after the settle time. */
    CHECK(r.max_following_error > 1e-6 && r.max_following_error < 0.05, "following error %g",
          r.max_following_error);
    double q_end[N];
    tpj_trajectory_sample(f->traj, f->duration, q_end, NULL, NULL, NULL);
    size_t last = r.recorded_cycles ? r.recorded_cycles - 1 : 0;
    for (int j = 0; j < N; ++j) {
        double q = r.actual_position[last * N + (size_t)j];
        CHECK(fabs(q - q_end[j]) < 1e-3, "joint %d ends at %g, trajectory at %g", j, q, q_end[j]);
        CHECK(fabs(r.commanded_position[last * N + (size_t)j] - q_end[j]) < 1e-9,
              "joint %d commanded %g at the end", j, r.commanded_position[last * N + (size_t)j]);
    }
    /* The commands are the trajectory's. */
    size_t mid = r.recorded_cycles / 3;
    double q_mid[N], qd_mid[N];
    tpj_trajectory_sample(f->traj, r.time[mid], q_mid, qd_mid, NULL, NULL);
    for (int j = 0; j < N; ++j) {
        CHECK(fabs(r.commanded_position[mid * N + (size_t)j] - q_mid[j]) < 1e-6,
              "joint %d commanded %g, trajectory %g", j, r.commanded_position[mid * N + (size_t)j], q_mid[j]);
        CHECK(isfinite(r.actual_velocity[mid * N + (size_t)j]) && isfinite(r.actual_torque[mid * N + (size_t)j]),
              "joint %d velocity/torque not recorded", j);
    }
    free(buf);
    tpj_executor_close(ex);
}

/* Executes the fixture's trajectory on drives that lose the returning frame of every
 * `every`-th cycle from cycle 100, with the default lost-frame criteria. */
static TpjStatus execute_dropping(const Fixture *f, int every, TpjExecReport *r) {
    char name[512], extra[32];
    snprintf(extra, sizeof extra, "&drop=%d@100", every);
    sim_at_start(f->traj, extra, name, sizeof name);
    TpjExecutorConfig c;
    tpj_executor_config_default(&c);
    c.settle_time = 0.3;
    c.overrun_budget = UINT32_MAX; /* a shared machine: not what this is about */
    c.overrun_run = UINT32_MAX;
    TpjExecutor *ex = NULL;
    tpj_exec_report_setup(r);
    CHECK_OK(tpj_executor_open(name, &c, &ex));
    if (!ex) return TPJ_ERR_ETHERCAT;
    TpjStatus status = tpj_execute(ex, f->traj, r);
    tpj_executor_close(ex);
    return status;
}

/* Lost frames are judged by run and by window: one in 25 over the whole motion (as many
 * in all as the old per-execution budget of 10 never allowed) completes; every other one
 * (gaps of one, 11 of them within 21 cycles) stops, the message naming the window, the
 * report the runs and windows.
 *
 * Under valgrind memcheck (its run sets TPJ_TEST_MEMCHECK) the servo loop runs many
 * times slower than real time, and the frames of late cycles time out as well: there the
 * one-in-25 motion lost 11 in one window once. That run checks only what lateness cannot
 * undo: the injected losses are counted, and a stop names a window over the limit; that
 * the motion completes within the limit is the plain and the sanitizer runs' to check. */
static void fault_criteria(const Fixture *f) {
    TpjExecReport r;
    if (getenv("TPJ_TEST_MEMCHECK")) {
        TpjStatus status = execute_dropping(f, 25, &r);
        CHECK(status == TPJ_OK || status == TPJ_ERR_LOST_FRAMES, "one in 25: %s",
              tpj_status_name(status));
        CHECK(r.lost_frames_worst_window >= 4 &&
                  (status == TPJ_OK ? r.lost_frames >= 16 : r.lost_frames_worst_window > 10),
              "one in 25 under memcheck: %s, %llu lost, worst window %llu",
              tpj_status_name(status), (unsigned long long)r.lost_frames,
              (unsigned long long)r.lost_frames_worst_window);
    } else {
        CHECK_OK(execute_dropping(f, 25, &r));
        CHECK(r.lost_frames >= 16 && r.lost_frames_worst_window >= 4 &&
                  r.lost_frames_worst_window <= 10,
              "one in 25: %llu lost, longest run %llu, worst window %llu",
              (unsigned long long)r.lost_frames, (unsigned long long)r.lost_frames_longest_run,
              (unsigned long long)r.lost_frames_worst_window);
    }
    CHECK_ERROR(execute_dropping(f, 2, &r), TPJ_ERR_LOST_FRAMES,
                "times within 100 ms, more often than the 10 tolerated");
    CHECK(r.stop_status == TPJ_ERR_LOST_FRAMES && r.lost_frames_worst_window > 10,
          "every other: stop %s, worst window %llu, longest run %llu", tpj_status_name(r.stop_status),
          (unsigned long long)r.lost_frames_worst_window, (unsigned long long)r.lost_frames_longest_run);
}

static void start_mismatch(const Fixture *f) {
    TpjExecutorConfig c = quick_config();
    TpjExecutor *ex = NULL;
    /* The drives power up at 0, the trajectory starts elsewhere. */
    CHECK_OK(tpj_executor_open("sim:6", &c, &ex));
    if (!ex) return;
    TpjExecReport r;
    tpj_exec_report_setup(&r);
    CHECK_ERROR(tpj_execute(ex, f->traj, &r), TPJ_ERR_SAFETY, "joint");
    CHECK(r.cycles == 0 && r.stop_status == TPJ_ERR_SAFETY, "%llu cycles, stop %s",
          (unsigned long long)r.cycles, tpj_status_name(r.stop_status));
    tpj_executor_close(ex);
}

static void drive_fault(const Fixture *f) {
    char name[512];
    sim_at_start(f->traj, "&fault=2@200", name, sizeof name);
    TpjExecutorConfig c = quick_config();
    TpjExecutor *ex = NULL;
    CHECK_OK(tpj_executor_open(name, &c, &ex));
    if (!ex) return;
    TpjExecReport r;
    tpj_exec_report_setup(&r);
    CHECK_ERROR(tpj_execute(ex, f->traj, &r), TPJ_ERR_DRIVE_FAULT, "drive 2");
    CHECK(r.fault_drive == 2 && r.fault_error_code == 0x7500 && (r.fault_statusword & 0x8),
          "fault drive %d code %#x statusword %#x", r.fault_drive, r.fault_error_code, r.fault_statusword);
    CHECK(r.cycles >= 200 && r.cycles < 200 + 1000, "%llu cycles", (unsigned long long)r.cycles);
    tpj_executor_close(ex);
}

typedef struct {
    TpjExecutor *ex;
    const TpjTrajectory *traj;
    TpjStatus status;
} Other;

static void sleep_ms(long ms) {
    struct timespec t = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&t, NULL);
}

static void *stop_later(void *arg) {
    Other *o = arg;
    sleep_ms(800); /* the joints have moved about 0.04 rad by then */
    o->status = tpj_executor_stop(o->ex);
    return NULL;
}

static void *execute_too(void *arg) {
    Other *o = arg;
    sleep_ms(200);
    TpjExecReport r;
    tpj_exec_report_setup(&r);
    o->status = tpj_execute(o->ex, o->traj, &r);
    char msg[256];
    tpj_last_error(msg, sizeof msg);
    CHECK(strstr(msg, "busy") != NULL, "second execute: %s", msg);
    return NULL;
}

/* The fixture's path planned slowly (0.05 rad/s per joint: several seconds), so that a
 * stop 300 ms in comes mid-motion however slow the machine. */
static TpjTrajectory *slow_trajectory(const Fixture *f, double *duration) {
    TpjPlanOptions o;
    tpj_plan_options_default(&o);
    const double qd_max[N] = {0.05, 0.05, 0.05, 0.05, 0.05, 0.05};
    o.qd_max = qd_max;
    TpjTrajectory *t = NULL;
    CHECK_OK(tpj_plan(f->robot, f->path, &o, &t));
    if (t) tpj_trajectory_duration(t, duration);
    return t;
}

static void stop_and_busy(const Fixture *f) {
    double duration = 0.0;
    TpjTrajectory *slow = slow_trajectory(f, &duration);
    if (!slow) return;
    char name[512];
    sim_at_start(slow, "", name, sizeof name);
    TpjExecutorConfig c = quick_config();
    TpjExecutor *ex = NULL;
    CHECK_OK(tpj_executor_open(name, &c, &ex));
    if (!ex) {
        tpj_trajectory_free(slow);
        return;
    }
    Other stopper = {ex, slow, TPJ_ERR_PANIC}, second = {ex, slow, TPJ_OK};
    pthread_t a, b;
    pthread_create(&a, NULL, stop_later, &stopper);
    pthread_create(&b, NULL, execute_too, &second);
    TpjExecReport r;
    tpj_exec_report_setup(&r);
    CHECK_ERROR(tpj_execute(ex, slow, &r), TPJ_ERR_STOPPED, "stop");
    pthread_join(a, NULL);
    pthread_join(b, NULL);
    CHECK(stopper.status == TPJ_OK, "tpj_executor_stop returned %s", tpj_status_name(stopper.status));
    CHECK(second.status == TPJ_ERR_BUSY, "the second execute returned %s", tpj_status_name(second.status));
    size_t full = (size_t)((duration + c.settle_time) * 1000.0);
    CHECK(duration > 3.0 && r.cycles > 0 && r.cycles < full, "stopped after %llu of %zu cycles",
          (unsigned long long)r.cycles, full);
    /* The executor is usable again after a stop; the drives stand where the ramp left
     * them, away from the start, so a run from the start is refused, safely. */
    tpj_exec_report_setup(&r);
    TpjStatus again = tpj_execute(ex, slow, &r);
    CHECK(again == TPJ_ERR_SAFETY, "execute after a stop returned %s", tpj_status_name(again));
    tpj_executor_close(ex);
    tpj_trajectory_free(slow);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    defaults_and_nulls(&f);
    bad_settings();
    full_run(&f);
    fault_criteria(&f);
    start_mismatch(&f);
    drive_fault(&f);
    stop_and_busy(&f);
    fixture_free(&f);
    if (check_failures) fprintf(stderr, "%d check(s) failed\n", check_failures);
    return check_failures ? 1 : 0;
}
