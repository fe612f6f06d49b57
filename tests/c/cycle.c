/* Bring your own master: tpj_cycle_step stepped by the program's own loop against six
 * CiA-402 drives of its own (a plain C model: the state machine, and a position that
 * takes the target while enabled), as a SOEM application would step it with its process
 * image:
 *  - the drives are enabled, the trajectory runs to its end at one period per step, the
 *    drives end at q(T) and disabled, the report says completed;
 *  - 10,000 steps make no allocation (a counting allocator) and no system call: they run
 *    again in a child process under seccomp's strict mode, where any system call but
 *    read, write, exit and sigreturn kills it (not under valgrind, which makes system
 *    calls of its own);
 *  - a stop requested from another thread while moving ends in the stop ramp with the
 *    drives disabled and TPJ_ERR_STOPPED; a host that loses every frame loses the link;
 *  - a lost reply (the drives took the frame, the host has no fresh inputs) at any step
 *    of the enabling sequence never sends a drive back along it, with a command buffer
 *    poisoned before every step, and the motion still completes; a lost reply's
 *    feedback is not read at all (it is given as a page that may not be read);
 *  - bad arguments are named.
 *
 *   cycle robots/industrial6.urdf
 */
#define _GNU_SOURCE /* RTLD_NEXT */
#include <linux/seccomp.h>
#include <pthread.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alloc_count.h"
#include "fixtures.h"

#define N FIXTURE_DOF
#define STEPS 10000
#define COUNTS_PER_RAD (1048576.0 / 6.283185307179586) /* tpj_joint_drive_default's */

/* One drive of the host's bus: CiA-402 states by statusword, position in counts. */
typedef struct {
    uint16_t statusword;
    int32_t position;
} Drive;

static void drive_apply(Drive *d, const TpjDriveCommand *c) {
    const uint16_t cw = c->controlword, sw = d->statusword & 0x6F;
    if (sw == 0x27) d->position = c->target_position; /* enabled: follows the target */
    if ((cw & 0x82) == 0) d->statusword = 0x40;                          /* disable voltage */
    else if ((cw & 0x87) == 0x06) d->statusword = 0x21;                  /* shutdown */
    else if ((cw & 0x8F) == 0x07 && (sw == 0x21 || sw == 0x27)) d->statusword = 0x23; /* switch on */
    else if ((cw & 0x8F) == 0x0F && (sw == 0x23 || sw == 0x27)) d->statusword = 0x27; /* enable */
}

static void drives_at_start(const TpjTrajectory *traj, Drive drives[N]) {
    double q[N];
    tpj_trajectory_sample(traj, 0.0, q, NULL, NULL, NULL);
    for (int j = 0; j < N; ++j) drives[j] = (Drive){0x40, (int32_t)lround(q[j] * COUNTS_PER_RAD)};
}

static void feedback_of(const Drive drives[N], TpjDriveFeedback fb[N]) {
    for (int j = 0; j < N; ++j)
        fb[j] = (TpjDriveFeedback){drives[j].statusword, drives[j].position, 0, 0, 0, TPJ_FEEDBACK_ERROR_CODE};
}

/* What the stepping thread saw. */
typedef struct {
    TpjCycle *cycle;
    const TpjTrajectory *traj;
    int strict;
    TpjStatus worst;
    TpjCycleState last;
    int moving_steps, done_at;
    long allocations;
    Drive drives[N];
} Run;

/* Steps the whole run; with `r->strict`, in seccomp's strict mode, leaving by the exit
 * system call (the only way out of it). */
static void step_all(Run *r) {
    TpjDriveFeedback fb[N];
    TpjDriveCommand cmd[N];
    drives_at_start(r->traj, r->drives);
    counting = 1;
    if (r->strict && prctl(PR_SET_SECCOMP, SECCOMP_MODE_STRICT) != 0) syscall(SYS_exit, 3);
    for (int k = 0; k < STEPS; ++k) {
        feedback_of(r->drives, fb);
        TpjStatus s = tpj_cycle_step(r->cycle, 1, 0, fb, cmd, &r->last);
        if (s != TPJ_OK) r->worst = s;
        for (int j = 0; j < N; ++j) drive_apply(&r->drives[j], &cmd[j]);
        r->moving_steps += r->last.phase == TPJ_PHASE_MOVING;
        if (r->last.phase == TPJ_PHASE_DONE && r->done_at < 0) r->done_at = k;
    }
    counting = 0;
    r->allocations = atomic_load(&counted_allocations);
    if (r->strict) syscall(SYS_exit, 0);
}

static int under_valgrind(void) {
    const char *preload = getenv("LD_PRELOAD");
    return preload && strstr(preload, "vgpreload");
}

static TpjExecutorConfig quick(void) {
    TpjExecutorConfig c;
    tpj_executor_config_default(&c);
    c.settle_time = 0.1;
    return c;
}

static void completes_without_allocation_or_system_call(const Fixture *f) {
    TpjExecutorConfig c = quick();
    const int strict = !under_valgrind();
    if (strict) {
        /* The same run in a child in strict mode: killed by the first system call. */
        Run *shared = mmap(NULL, sizeof *shared, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
        *shared = (Run){.traj = f->traj, .strict = 1, .worst = TPJ_OK, .done_at = -1};
        CHECK_OK(tpj_cycle_new(f->traj, &c, N, &shared->cycle));
        fflush(NULL);
        pid_t child = fork();
        if (child == 0) step_all(shared);
        int status = 0;
        waitpid(child, &status, 0);
        CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0,
              "the stepping process under seccomp strict mode %s %d (a system call kills it)",
              WIFEXITED(status) ? "exited with" : "was killed by signal",
              WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
        CHECK(shared->last.phase == TPJ_PHASE_DONE && shared->worst == TPJ_OK,
              "strict run: phase %d, %s", (int)shared->last.phase, tpj_status_name(shared->worst));
        tpj_cycle_free(shared->cycle);
        munmap(shared, sizeof *shared);
    }
    Run r = {.traj = f->traj, .strict = 0, .worst = TPJ_OK, .done_at = -1};
    CHECK_OK(tpj_cycle_new(f->traj, &c, N, &r.cycle));
    if (!r.cycle) return;
    step_all(&r);
    CHECK(r.worst == TPJ_OK, "a step returned %s", tpj_status_name(r.worst));
    CHECK(r.allocations == 0, "%ld allocations in %d steps", r.allocations, STEPS);
    CHECK(r.last.phase == TPJ_PHASE_DONE && r.last.stop_status == TPJ_OK && r.done_at > 0,
          "phase %d, stop %s, done at %d", (int)r.last.phase, tpj_status_name(r.last.stop_status), r.done_at);
    CHECK(fabs(r.last.time - f->duration) < 1e-9, "time %.9f of %.9f", r.last.time, f->duration);
    /* One period per step while moving: the trajectory's duration in steps. */
    CHECK(abs(r.moving_steps - (int)ceil(f->duration / 1e-3)) <= 1, "%d moving steps for %.4f s",
          r.moving_steps, f->duration);
    double q_end[N];
    tpj_trajectory_sample(f->traj, f->duration, q_end, NULL, NULL, NULL);
    for (int j = 0; j < N; ++j) {
        CHECK(labs(r.drives[j].position - lround(q_end[j] * COUNTS_PER_RAD)) <= 1,
              "drive %d ends at %d counts, q(T) is %ld", j, r.drives[j].position, lround(q_end[j] * COUNTS_PER_RAD));
        CHECK((r.drives[j].statusword & 0x4F) == 0x40, "drive %d ends with statusword %#x", j, r.drives[j].statusword);
    }
    TpjExecReport report;
    tpj_exec_report_setup(&report);
    CHECK_OK(tpj_cycle_report(r.cycle, &report));
    /* The model answers one cycle later than it is commanded: one cycle of travel. */
    CHECK(report.stop_status == TPJ_OK && report.cycles > 10 && report.max_following_error < 0.01,
          "report: %s, %llu cycles, following error %g", tpj_status_name(report.stop_status),
          (unsigned long long)report.cycles, report.max_following_error);
    CHECK_ERROR(tpj_cycle_report(r.cycle, &report), TPJ_ERR_INVALID_ARGUMENT, "report was taken");
    tpj_cycle_free(r.cycle);
    printf("tpj_cycle_step: %d steps, %ld allocations, %s\n", STEPS, r.allocations,
           strict ? "no system call (seccomp strict)" : "system calls not checked (valgrind)");
}

static void *request_stop(void *cycle) {
    tpj_cycle_request_stop(cycle);
    return NULL;
}

static void stop_from_another_thread(const Fixture *f) {
    TpjExecutorConfig c = quick();
    TpjCycle *cycle = NULL;
    CHECK_OK(tpj_cycle_new(f->traj, &c, N, &cycle));
    if (!cycle) return;
    Drive drives[N];
    drives_at_start(f->traj, drives);
    TpjDriveFeedback fb[N];
    TpjDriveCommand cmd[N];
    TpjCycleState s = {TPJ_PHASE_START_CHECK, 0.0, TPJ_OK};
    int stopping = 0;
    pthread_t t;
    int started = 0;
    for (int k = 0; k < 20000 && s.phase != TPJ_PHASE_DONE; ++k) {
        feedback_of(drives, fb);
        CHECK_OK(tpj_cycle_step(cycle, 1, 0, fb, cmd, &s));
        for (int j = 0; j < N; ++j) drive_apply(&drives[j], &cmd[j]);
        if (s.phase == TPJ_PHASE_MOVING && !started) {
            pthread_create(&t, NULL, request_stop, cycle);
            started = 1;
        }
        stopping |= s.phase == TPJ_PHASE_STOPPING;
        usleep(1000); /* a 1 ms servo period */
    }
    if (started) pthread_join(t, NULL);
    CHECK(stopping && s.phase == TPJ_PHASE_DONE && s.stop_status == TPJ_ERR_STOPPED,
          "stop: ramp seen %d, phase %d, %s", stopping, (int)s.phase, tpj_status_name(s.stop_status));
    CHECK(s.time > 0.0 && s.time < f->duration, "stopped at t = %g of %g", s.time, f->duration);
    for (int j = 0; j < N; ++j) CHECK((drives[j].statusword & 0x4F) == 0x40, "drive %d not disabled", j);
    TpjExecReport report;
    tpj_exec_report_setup(&report);
    CHECK_ERROR(tpj_cycle_report(cycle, &report), TPJ_ERR_STOPPED, "stop");
    tpj_cycle_free(cycle);
}

/* Where a statusword is along the enabling sequence: Switch on disabled 0, Ready to
 * switch on 1, Switched on 2, Operation enabled 3; -1 for any other state. */
static int enabling_rank(uint16_t statusword) {
    switch (statusword & 0x6F) {
    case 0x40: case 0x60: return 0;
    case 0x21: return 1;
    case 0x23: return 2;
    case 0x27: return 3;
    default: return -1;
    }
}

static void lost_replies_while_enabling(const Fixture *f) {
    TpjExecutorConfig c = quick();
    /* A lost frame's feedback: reading it is a segmentation fault. */
    const TpjDriveFeedback *unreadable = mmap(NULL, 4096, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    CHECK(unreadable != MAP_FAILED, "mmap of a PROT_NONE page");
    if (unreadable == MAP_FAILED) return;
    /* One reply in 12 lost (within the default budget of 10 per 100 cycles), at each of
     * the 12 offsets: every step of the enabling sequence meets a lost reply once. */
    for (int offset = 0; offset < 12; ++offset) {
        TpjCycle *cycle = NULL;
        CHECK_OK(tpj_cycle_new(f->traj, &c, N, &cycle));
        if (!cycle) break;
        Drive drives[N];
        drives_at_start(f->traj, drives);
        TpjDriveFeedback fb[N];
        TpjDriveCommand cmd[N];
        TpjCycleState s = {TPJ_PHASE_START_CHECK, 0.0, TPJ_OK};
        int rank[N] = {0}, backwards = -1;
        for (int k = 0; k < STEPS && s.phase != TPJ_PHASE_DONE; ++k) {
            const int fresh = k % 12 != offset;
            if (fresh) feedback_of(drives, fb);
            memset(cmd, 0xA5, sizeof cmd); /* nothing of the last cycle's is left */
            CHECK_OK(tpj_cycle_step(cycle, fresh, 0, fresh ? fb : unreadable, cmd, &s));
            for (int j = 0; j < N; ++j) {
                drive_apply(&drives[j], &cmd[j]);
                const int now = enabling_rank(drives[j].statusword);
                if (s.phase == TPJ_PHASE_ENABLING && now < rank[j] && backwards < 0) backwards = k;
                rank[j] = now;
            }
        }
        CHECK(backwards < 0, "offset %d: a drive went back along the enabling sequence in cycle %d", offset,
              backwards);
        CHECK(s.phase == TPJ_PHASE_DONE && s.stop_status == TPJ_OK, "offset %d: phase %d, %s", offset,
              (int)s.phase, tpj_status_name(s.stop_status));
        CHECK(fabs(s.time - f->duration) < 1e-9, "offset %d: time %.9f of %.9f", offset, s.time, f->duration);
        for (int j = 0; j < N; ++j)
            CHECK((drives[j].statusword & 0x4F) == 0x40, "offset %d: drive %d ends with statusword %#x", offset, j,
                  drives[j].statusword);
        tpj_cycle_free(cycle);
    }
    munmap((void *)unreadable, 4096);
}

static void lost_link_and_bad_arguments(const Fixture *f) {
    TpjExecutorConfig c = quick();
    TpjCycle *cycle = POISON(TpjCycle);
    CHECK_ERROR(tpj_cycle_new(f->traj, &c, 0, &cycle), TPJ_ERR_INVALID_ARGUMENT, "n_drives");
    CHECK_RESET(cycle);
    CHECK_ERROR(tpj_cycle_new(NULL, &c, N, &cycle), TPJ_ERR_NULL_POINTER, "trajectory");
    CHECK_ERROR(tpj_cycle_new(f->traj, &c, 3, &cycle), TPJ_ERR_ETHERCAT, "joint");
    c.settle_time = -1.0;
    CHECK_ERROR(tpj_cycle_new(f->traj, &c, N, &cycle), TPJ_ERR_INVALID_ARGUMENT, "config->settle_time");
    c = quick();
    CHECK_OK(tpj_cycle_new(f->traj, NULL, N, &cycle));
    TpjDriveFeedback fb[N] = {{0}};
    TpjDriveCommand cmd[N];
    TpjCycleState s;
    CHECK_ERROR(tpj_cycle_step(NULL, 1, 0, fb, cmd, &s), TPJ_ERR_NULL_POINTER, "cycle");
    CHECK_ERROR(tpj_cycle_step(cycle, 1, 0, NULL, cmd, &s), TPJ_ERR_NULL_POINTER, "feedback");
    CHECK_ERROR(tpj_cycle_step(cycle, 1, 0, fb, NULL, &s), TPJ_ERR_NULL_POINTER, "commands");
    CHECK_ERROR(tpj_cycle_step(cycle, 1, 0, fb, cmd, NULL), TPJ_ERR_NULL_POINTER, "state");
    CHECK_ERROR(tpj_cycle_request_stop(NULL), TPJ_ERR_NULL_POINTER, "cycle");
    TpjExecReport report;
    tpj_exec_report_setup(&report);
    CHECK_ERROR(tpj_cycle_report(cycle, &report), TPJ_ERR_INVALID_ARGUMENT, "has not ended");
    /* No frame ever comes back: the link is lost after link_loss_cycles. */
    for (int k = 0; k < 100; ++k) CHECK_OK(tpj_cycle_step(cycle, 0, 0, fb, cmd, &s));
    CHECK(s.phase == TPJ_PHASE_DONE && s.stop_status == TPJ_ERR_LINK_LOST, "phase %d, %s", (int)s.phase,
          tpj_status_name(s.stop_status));
    tpj_cycle_free(cycle);
    tpj_cycle_free(NULL);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    completes_without_allocation_or_system_call(&f);
    stop_from_another_thread(&f);
    lost_replies_while_enabling(&f);
    lost_link_and_bad_arguments(&f);
    fixture_free(&f);
    return finish("tpj_cycle_step: enables (also through lost replies), streams, stops and reports without allocating or a system call");
}
