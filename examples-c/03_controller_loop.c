/*
 * 03: the shape of a vendor servo application (SOEM / Xenomai style) that streams a tpj
 * trajectory to EtherCAT drives in cyclic synchronous position mode (CiA-402 CSP):
 *
 *   - plan once, before the loop (TPJ_METHOD_JERK, 250 rad/s^3 on every joint, URDF
 *     torque and velocity limits, verified at the 1 ms servo period);
 *   - a dedicated periodic 1 ms POSIX thread that sleeps to absolute deadlines with
 *     clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), optionally at SCHED_FIFO priority
 *     with all memory locked (mlockall); without the permission it warns in one line and
 *     runs at normal priority;
 *   - each cycle: tpj_trajectory_sample (position, velocity) and tpj_trajectory_torque
 *     (feed-forward) at the cycle's time, written into the process-data buffer: one
 *     CiA-402 CSP RxPDO per axis (controlword, target position in encoder counts, velocity
 *     offset, torque offset), where a real application would then send the frame;
 *   - at the end: the wake-up latency against the deadline (mean, p99, max, measured with
 *     clock_gettime), overruns, and the time of the tpj calls.
 *
 * It also proves that the tpj calls of the cycle allocate nothing: this program defines
 * malloc, calloc, realloc, free, posix_memalign and aligned_alloc itself (forwarding to
 * the C library's through dlsym(RTLD_NEXT, ...)), so every allocation of the process,
 * libtpj's included, passes through them; a per-thread flag counts those made inside the
 * two tpj calls of the servo thread. A self-test at start-up checks that the counter sees
 * a deliberate allocation and the allocations of a tpj call that does allocate
 * (tpj_trajectory_stats), so the check can fail. The exit status is non-zero if any
 * allocation or free happened in a cycle, or the last setpoint is not the path's end.
 *
 *   03_controller_loop robot.urdf path.csv [--no-sleep] [--cycles N] [--priority P] [--no-mlock]
 *
 *   (default)      real time: 1 ms cycles for the whole trajectory plus 100 ms holding
 *                  the end, SCHED_FIFO priority 80 and mlockall where permitted
 *   --no-sleep     run the cycles back to back, no real-time setup (for tests: the
 *                  allocation check in a fraction of a second; no latency measured)
 *   --cycles N     run N cycles (the setpoint holds the end pose after the trajectory)
 *   --priority P   SCHED_FIFO priority 1-99, 0 = normal scheduling (default 80)
 *   --no-mlock     do not lock memory
 *
 * e.g. 03_controller_loop robots/industrial6.urdf robots/paths/industrial6_pick.csv
 * (as root, or with CAP_SYS_NICE and CAP_IPC_LOCK, for SCHED_FIFO and locked memory).
 */
#define _GNU_SOURCE /* RTLD_NEXT */
#include <dlfcn.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "tpj.h"
#include "alloc_count.h"
#include "robots_dir.h"
#include "waypoints_csv.h"

#define PERIOD_NS 1000000L /* 1 ms servo cycle */
#define NS_PER_S 1000000000L
#define JERK_LIMIT 250.0 /* rad/s^3, every joint */
#define ENABLE_CYCLES 3  /* CiA-402: shutdown, switch on, enable operation */
#define HOLD_CYCLES 100  /* after the trajectory, hold its end for 100 ms */
#define COUNTS_PER_RAD (131072.0 * 100.0 / (2.0 * 3.14159265358979323846)) /* 17-bit encoder, 100:1 gear */

/* ---- Process data --------------------------------------------------------------------
 * One axis' CSP RxPDO as a typical drive maps it (0x1600). With SOEM this is a packed
 * struct laid over the IOmap at the slave's `outputs`; here it is a plain array. */
typedef struct {
    uint16_t controlword;    /* 0x6040: 0x06 shutdown, 0x07 switch on, 0x0F enable operation */
    int32_t target_position; /* 0x607A, encoder counts */
    int32_t velocity_offset; /* 0x60B1, counts/s */
    int16_t torque_offset;   /* 0x60B2, per mille of rated torque (here: the URDF effort) */
} RxPdo;

typedef struct {
    const TpjTrajectory *traj;
    size_t dof;
    double effort[WAYPOINTS_MAX_JOINTS];
    int sleep;
    long cycles;
    /* results */
    RxPdo *pdo;           /* dof entries: the outputs of the last cycle */
    int64_t *latency_ns;  /* wake-up minus deadline, per cycle (when sleeping) */
    int64_t work_max_ns, work_sum_ns;
    long overruns, missed_periods;
    TpjStatus error;      /* first status that was neither OK nor CLAMPED */
} Loop;

static int64_t ns_between(const struct timespec *a, const struct timespec *b) {
    return (int64_t)(b->tv_sec - a->tv_sec) * NS_PER_S + (b->tv_nsec - a->tv_nsec);
}

static void add_period(struct timespec *t) {
    t->tv_nsec += PERIOD_NS;
    if (t->tv_nsec >= NS_PER_S) {
        t->tv_nsec -= NS_PER_S;
        t->tv_sec++;
    }
}

/* Touch the stack the loop will use, so that its pages are mapped (and locked) now. */
static void prefault_stack(void) {
    volatile unsigned char stack[64 * 1024];
    for (size_t i = 0; i < sizeof stack; i += 4096) stack[i] = 0;
}

static int32_t to_int32(double v) {
    return v >= INT32_MAX ? INT32_MAX : (v <= INT32_MIN ? INT32_MIN : (int32_t)lround(v));
}

static void *servo_loop(void *arg) {
    Loop *L = arg;
    double q[WAYPOINTS_MAX_JOINTS], qd[WAYPOINTS_MAX_JOINTS], tau[WAYPOINTS_MAX_JOINTS];
    prefault_stack();
    struct timespec deadline, now, before, after;
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    add_period(&deadline);
    long period = 0; /* index of the current 1 ms period since the start */
    for (long c = 0; c < L->cycles; ++c, ++period) {
        if (L->sleep) {
            while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL) == EINTR) {
            }
            clock_gettime(CLOCK_MONOTONIC, &now);
            L->latency_ns[c] = ns_between(&deadline, &now);
        }
        /* Inputs: a real application receives the frame here (ec_receive_processdata) and
         * runs the drives' state machines from their statuswords. */
        uint16_t controlword = period == 0 ? 0x06 : (period == 1 ? 0x07 : 0x0F);
        double t = (double)(period - (ENABLE_CYCLES - 1)) * (PERIOD_NS * 1e-9); /* < 0: clamped */

        clock_gettime(CLOCK_MONOTONIC, &before);
        counting = 1;
        TpjStatus st = tpj_trajectory_sample(L->traj, t, q, qd, NULL, NULL);
        TpjStatus st_tau = tpj_trajectory_torque(L->traj, t, tau);
        counting = 0;
        clock_gettime(CLOCK_MONOTONIC, &after);
        int64_t work = ns_between(&before, &after);
        L->work_sum_ns += work;
        if (work > L->work_max_ns) L->work_max_ns = work;
        if ((st != TPJ_OK && st != TPJ_CLAMPED) || (st_tau != TPJ_OK && st_tau != TPJ_CLAMPED)) {
            L->error = st != TPJ_OK && st != TPJ_CLAMPED ? st : st_tau;
            break;
        }

        for (size_t j = 0; j < L->dof; ++j) {
            L->pdo[j].controlword = controlword;
            L->pdo[j].target_position = to_int32(q[j] * COUNTS_PER_RAD);
            L->pdo[j].velocity_offset = to_int32(qd[j] * COUNTS_PER_RAD);
            L->pdo[j].torque_offset = (int16_t)to_int32(fmax(-1000.0, fmin(1000.0, 1000.0 * tau[j] / L->effort[j])));
        }
        /* Outputs: here the frame goes out (ec_send_processdata). */

        if (L->sleep) {
            add_period(&deadline);
            clock_gettime(CLOCK_MONOTONIC, &now);
            if (ns_between(&deadline, &now) >= 0) { /* the next deadline has passed already */
                ++L->overruns;
                while (ns_between(&deadline, &now) >= 0) { /* skip the lost periods */
                    add_period(&deadline);
                    ++period;
                    ++L->missed_periods;
                }
            }
        }
    }
    return NULL;
}

/* Starts the servo thread with a small stack (it is locked and prefaulted), at SCHED_FIFO
 * `priority` if > 0 and permitted. */
static int start_servo_thread(pthread_t *thread, Loop *loop, int priority) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    pthread_attr_setstacksize(&attr, 256 * 1024);
    int err = EPERM;
    if (priority > 0) {
        struct sched_param param = {.sched_priority = priority};
        pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
        pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
        pthread_attr_setschedparam(&attr, &param);
        err = pthread_create(thread, &attr, servo_loop, loop);
        if (err == 0) printf("servo thread: SCHED_FIFO priority %d\n", priority);
        else if (err == EPERM)
            fprintf(stderr, "warning: SCHED_FIFO not permitted (needs CAP_SYS_NICE or an rtprio limit): "
                            "the servo thread runs at normal priority\n");
        pthread_attr_setinheritsched(&attr, PTHREAD_INHERIT_SCHED);
    }
    if (err == EPERM) err = pthread_create(thread, &attr, servo_loop, loop);
    pthread_attr_destroy(&attr);
    if (err != 0) fprintf(stderr, "pthread_create: %s\n", strerror(err));
    return err == 0 ? 0 : -1;
}

static int compare_int64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The counter must see one deliberate allocation, and libtpj's own allocations. */
static int self_test(const TpjTrajectory *traj) {
    void *(*volatile allocate)(size_t) = malloc; /* volatile: the call cannot be optimized out */
    atomic_store(&counted_allocations, 0);
    counting = 1;
    void *p = allocate(64);
    counting = 0;
    free(p);
    long deliberate = atomic_load(&counted_allocations);

    TpjTrajectoryStats stats = {.struct_size = sizeof stats};
    atomic_store(&counted_allocations, 0);
    counting = 1;
    TpjStatus st = tpj_trajectory_stats(traj, NULL, &stats); /* documented to allocate */
    counting = 0;
    long in_library = atomic_load(&counted_allocations);
    atomic_store(&counted_allocations, 0);
    atomic_store(&counted_frees, 0);
    if (deliberate != 1 || st != TPJ_OK || in_library == 0) {
        fprintf(stderr, "allocation counter self-test failed: %ld of 1 deliberate allocation, %ld inside "
                        "tpj_trajectory_stats (%s)\n", deliberate, in_library, tpj_status_name(st));
        return -1;
    }
    printf("allocation counter self-test: sees 1 of 1 deliberate allocation and %ld inside "
           "tpj_trajectory_stats\n", in_library);
    return 0;
}

static int usage(const char *argv0) {
    fprintf(stderr, "usage: %s [robot.urdf path.csv] [--no-sleep] [--cycles N] [--priority P] [--no-mlock]\n",
            argv0);
    return 2;
}

int main(int argc, char **argv) {
    /* The robot and the path, or neither: the installed robots' industrial6 on its short path. */
    const int given = argc >= 3 && strncmp(argv[1], "--", 2) != 0;
    const char *urdf = given ? argv[1] : TPJ_ROBOTS_DIR "/industrial6.urdf";
    const char *csv = given ? argv[2] : TPJ_ROBOTS_DIR "/paths/industrial6_short.csv";
    int sleeping = 1, priority = 80, lock = 1;
    long cycles = -1;
    for (int i = given ? 3 : 1; i < argc; ++i) {
        if (strcmp(argv[i], "--no-sleep") == 0) sleeping = 0;
        else if (strcmp(argv[i], "--no-mlock") == 0) lock = 0;
        else if (strcmp(argv[i], "--cycles") == 0 && i + 1 < argc) cycles = atol(argv[++i]);
        else if (strcmp(argv[i], "--priority") == 0 && i + 1 < argc) priority = atoi(argv[++i]);
        else return usage(argv[0]);
    }
    if ((cycles != -1 && cycles < 1) || priority < 0 || priority > 99) return usage(argv[0]);

    /* Planning: allocates, takes milliseconds to seconds, so before the loop. */
    static double waypoints[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t n = 0, dof = 0;
    if (waypoints_read_csv(csv, waypoints, &n, &dof) != 0) {
        fprintf(stderr, "cannot read waypoints from %s\n", csv);
        return 2;
    }
    static Loop loop;
    TpjRobot *robot = NULL;
    TpjPath *path = NULL;
    TpjTrajectory *traj = NULL;
    double jerk_max[WAYPOINTS_MAX_JOINTS];
    for (size_t j = 0; j < dof; ++j) jerk_max[j] = JERK_LIMIT;
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    options.method = TPJ_METHOD_JERK;
    options.jerk_max = jerk_max;
    options.servo_period = PERIOD_NS * 1e-9;
    TpjStatus st = tpj_robot_load_urdf(urdf, NULL, NULL, &robot);
    if (st == TPJ_OK) st = tpj_robot_limits(robot, NULL, NULL, NULL, loop.effort, NULL);
    if (st == TPJ_OK) st = tpj_path_from_waypoints(waypoints, n, dof, &path);
    if (st == TPJ_OK) st = tpj_plan(robot, path, &options, &traj);
    if (st != TPJ_OK) {
        char msg[512];
        tpj_last_error(msg, sizeof msg);
        fprintf(stderr, "planning failed: %s: %s\n", tpj_status_name(st), msg);
        return 1;
    }
    double duration = 0.0;
    tpj_trajectory_duration(traj, &duration);
    if (self_test(traj) != 0) return 1;

    /* Everything the loop touches is allocated now. */
    loop.traj = traj;
    loop.dof = dof;
    loop.sleep = sleeping;
    loop.cycles = cycles > 0 ? cycles : ENABLE_CYCLES - 1 + (long)ceil(duration / (PERIOD_NS * 1e-9)) + HOLD_CYCLES;
    loop.pdo = calloc(dof, sizeof *loop.pdo);
    loop.latency_ns = calloc((size_t)loop.cycles, sizeof *loop.latency_ns);
    if (!loop.pdo || !loop.latency_ns) {
        fprintf(stderr, "out of memory\n");
        return 1;
    }
    loop.error = TPJ_OK;

    if (sleeping && lock && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
        fprintf(stderr, "warning: mlockall: %s: memory is not locked (page faults may add latency)\n",
                strerror(errno));
    pthread_t thread;
    if (start_servo_thread(&thread, &loop, sleeping ? priority : 0) != 0) return 1;
    pthread_join(thread, NULL);
    if (sleeping && lock) munlockall();

    int failed = 0;
    long allocations = atomic_load(&counted_allocations), frees = atomic_load(&counted_frees);
    printf("%ld cycles of 1 ms (%s), trajectory %.4f s\n", loop.cycles, sleeping ? "real time" : "--no-sleep",
           duration);
    if (sleeping) {
        int64_t *sorted = malloc((size_t)loop.cycles * sizeof *sorted);
        if (!sorted) return 1;
        memcpy(sorted, loop.latency_ns, (size_t)loop.cycles * sizeof *sorted);
        qsort(sorted, (size_t)loop.cycles, sizeof *sorted, compare_int64);
        double sum = 0.0;
        for (long c = 0; c < loop.cycles; ++c) sum += (double)sorted[c];
        long p99 = (long)ceil(0.99 * (double)loop.cycles) - 1;
        printf("wake-up latency: mean %.1f us, p99 %.1f us, max %.1f us; overruns %ld (%ld periods missed)\n",
               sum / (double)loop.cycles * 1e-3, (double)sorted[p99] * 1e-3, (double)sorted[loop.cycles - 1] * 1e-3,
               loop.overruns, loop.missed_periods);
        free(sorted);
    } else {
        printf("wake-up latency: not measured (--no-sleep)\n");
    }
    printf("tpj_trajectory_sample + tpj_trajectory_torque: mean %.2f us, max %.2f us per cycle\n",
           (double)loop.work_sum_ns / (double)loop.cycles * 1e-3, (double)loop.work_max_ns * 1e-3);
    printf("allocations in the cycles: %ld, frees: %ld\n", allocations, frees);
    if (loop.error != TPJ_OK) { /* the message is the servo thread's: only the status is known here */
        fprintf(stderr, "FAILED: sampling in the servo cycle returned %s\n", tpj_status_name(loop.error));
        failed = 1;
    }
    if (allocations != 0 || frees != 0) {
        fprintf(stderr, "FAILED: the tpj calls of the servo cycle allocated %ld times and freed %ld times\n",
                allocations, frees);
        failed = 1;
    }
    /* With the default cycle count the last setpoint is the path's end, at rest. */
    for (size_t j = 0; cycles < 0 && !failed && j < dof; ++j) {
        int32_t end = to_int32(waypoints[(n - 1) * dof + j] * COUNTS_PER_RAD);
        if (loop.pdo[j].controlword != 0x0F || abs(loop.pdo[j].target_position - end) > 1 ||
            loop.pdo[j].velocity_offset != 0) {
            fprintf(stderr, "FAILED: axis %zu ends at %ld counts, %ld counts/s, controlword 0x%02x; the path ends at "
                            "%ld counts\n", j, (long)loop.pdo[j].target_position, (long)loop.pdo[j].velocity_offset,
                    (unsigned)loop.pdo[j].controlword, (long)end);
            failed = 1;
        }
    }
    if (!failed) printf("last RxPDO of axis 0: controlword 0x%02x, target %ld counts, velocity offset %ld counts/s\n",
                        (unsigned)loop.pdo[0].controlword, (long)loop.pdo[0].target_position,
                        (long)loop.pdo[0].velocity_offset);
    free(loop.pdo);
    free(loop.latency_ns);
    tpj_trajectory_free(traj);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
