/*
 * 06: bring your own master. A controller that owns its EtherCAT master, as a SOEM
 * application does, executes a tpj trajectory with the per-cycle API: tpj plans and
 * decides every cycle's commands (start check, CiA-402 enabling, CSP set-points,
 * following-error and fault handling, the stop ramp); the controller's own master moves
 * the process image. The master is reached through master.h, a small interface whose
 * comments name the SOEM call at each place; libtpj_sim_master.so implements it on
 * tpj's emulated drives, so the example runs anywhere.
 *
 *   06_own_master [robot.urdf [interface]] [--stop-at SECONDS]
 *
 * Threads, as in a real-time controller (docs/executor.md, "Xenomai and PREEMPT_RT"):
 *   - main, not real-time: plans, opens the bus, takes it to OP, creates the cycle;
 *     after the motion takes the report and frees everything;
 *   - the servo thread (SCHED_FIFO 80 where permitted; a real controller also locks its
 *     memory first, as 03_controller_loop does), one cycle per 1 ms deadline:
 *     receive -> feedback from the input image -> tpj_cycle_step -> commands into the
 *     output image -> send, until the cycle is done;
 *   - a signal watcher: Ctrl-C (SIGINT, SIGTERM) asks for the stop ramp with
 *     tpj_cycle_request_stop, lock-free, from outside the servo thread.
 * `--stop-at S` requests the stop from the servo thread itself once the trajectory time
 * passes S s, as a controller would on an e-stop input of its image.
 *
 * `interface` is "sim:6" by default: six emulated drives that power up at joint
 * position 0, so they are given offsets that put them at the trajectory's start. On a
 * real arm, home it there first. Exit status 0 when the motion completed (with
 * --stop-at: stopped) with the following error within its limit and the drives disabled
 * at the end; the servo thread counts the allocations inside tpj_cycle_step (none).
 */
#define _GNU_SOURCE /* RTLD_NEXT for alloc_count.h; clock_nanosleep, sigwait */
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "alloc_count.h"
#include "master.h"
#include "robots_dir.h"
#include "tpj.h"

#define DOF 6
#define PERIOD_NS 1000000

static int fail(const char *what, TpjStatus status) {
    char message[512];
    tpj_last_error(message, sizeof message);
    fprintf(stderr, "%s failed: %s: %s\n", what, tpj_status_name(status), message);
    return EXIT_FAILURE;
}

/* ---- The process image: little-endian fields at the drive's offsets ----------------- */
static uint32_t get_le(const uint8_t *p, int bytes) {
    uint32_t v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
    return v;
}

static void put_le(uint8_t *p, int bytes, uint32_t v) {
    for (int i = 0; i < bytes; ++i, v >>= 8) p[i] = (uint8_t)v;
}

/* One drive's inputs, read from its block of the input image (SOEM: ec_slave[i + 1].inputs). */
static TpjDriveFeedback feedback_of(const uint8_t *in, const MasterDriveImage *d) {
    TpjDriveFeedback fb = {0};
    fb.statusword = (uint16_t)get_le(in + d->statusword, 2);
    fb.position = (int32_t)get_le(in + d->position_actual, 4);
    if (d->velocity_actual >= 0) {
        fb.velocity = (int32_t)get_le(in + d->velocity_actual, 4);
        fb.mapped |= TPJ_FEEDBACK_VELOCITY;
    }
    if (d->torque_actual >= 0) {
        fb.torque = (int16_t)get_le(in + d->torque_actual, 2);
        fb.mapped |= TPJ_FEEDBACK_TORQUE;
    }
    if (d->error_code >= 0) {
        fb.error_code = (uint16_t)get_le(in + d->error_code, 2);
        fb.mapped |= TPJ_FEEDBACK_ERROR_CODE;
    }
    return fb;
}

/* One drive's outputs, written into its block of the output image (SOEM:
 * ec_slave[i + 1].outputs). */
static void write_command(uint8_t *out, const MasterDriveImage *d, const TpjDriveCommand *c) {
    put_le(out + d->controlword, 2, c->controlword);
    put_le(out + d->target_position, 4, (uint32_t)c->target_position);
    if (d->velocity_offset >= 0) put_le(out + d->velocity_offset, 4, (uint32_t)c->velocity_offset);
    if (d->torque_offset >= 0) put_le(out + d->torque_offset, 2, (uint16_t)c->torque_offset);
}

/* ---- The servo thread -------------------------------------------------------------- */
typedef struct {
    Master *master;
    TpjCycle *cycle;
    MasterDriveImage drives[DOF];
    int expected_wkc;
    long max_cycles;
    double stop_at;      /* trajectory time of the stop request, or < 0 */
    /* Out: */
    TpjCycleState state;
    TpjDriveFeedback last[DOF]; /* the last fresh feedback */
    int stop_ramp_seen;
    long cycles, lost, allocations;
    TpjStatus step_error;
} Servo;

static void next_deadline(struct timespec *t) {
    t->tv_nsec += PERIOD_NS;
    while (t->tv_nsec >= 1000000000L) {
        t->tv_nsec -= 1000000000L;
        t->tv_sec += 1;
    }
}

static void *servo_loop(void *arg) {
    Servo *s = arg;
    TpjDriveFeedback feedback[DOF] = {{0}}; /* read by tpj only when fresh */
    TpjDriveCommand commands[DOF];
    uint8_t *outputs = master_outputs(s->master, NULL);
    const uint8_t *inputs = master_inputs(s->master, NULL);
    int stop_requested = 0;
    struct timespec deadline, now;
    clock_gettime(CLOCK_MONOTONIC, &deadline);
    for (s->cycles = 0; s->cycles < s->max_cycles; ++s->cycles) {
        next_deadline(&deadline);
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL) == EINTR) {
        }
        /* Deadlines missed since the last cycle: skipped, and told to tpj. */
        uint32_t overruns = 0;
        clock_gettime(CLOCK_MONOTONIC, &now);
        while (now.tv_sec > deadline.tv_sec ||
               (now.tv_sec == deadline.tv_sec && now.tv_nsec - deadline.tv_nsec >= PERIOD_NS)) {
            next_deadline(&deadline);
            ++overruns;
        }

        /* SOEM: wkc = ec_receive_processdata(EC_TIMEOUTRET); the inputs are fresh when the
         * working counter is the expected one (every drive read and wrote its data). */
        int wkc = master_receive_processdata(s->master);
        int fresh = wkc == s->expected_wkc;
        if (fresh)
            for (int d = 0; d < DOF; ++d) feedback[d] = feedback_of(inputs + s->drives[d].inputs, &s->drives[d]);
        else
            ++s->lost;

        counting = 1; /* alloc_count.h: count this thread's allocations from here */
        TpjStatus st = tpj_cycle_step(s->cycle, fresh, overruns, feedback, commands, &s->state);
        counting = 0;
        if (st != TPJ_OK) { /* only for bad arguments: a bug of this program */
            s->step_error = st;
            break;
        }

        for (int d = 0; d < DOF; ++d) write_command(outputs + s->drives[d].outputs, &s->drives[d], &commands[d]);
        master_send_processdata(s->master); /* SOEM: ec_send_processdata() */

        if (fresh) memcpy(s->last, feedback, sizeof feedback);
        s->stop_ramp_seen |= s->state.phase == TPJ_PHASE_STOPPING;
        if (s->stop_at >= 0.0 && !stop_requested && s->state.time >= s->stop_at) {
            tpj_cycle_request_stop(s->cycle); /* real-time safe, as tpj_cycle_step */
            stop_requested = 1;
        }
        if (s->state.phase == TPJ_PHASE_DONE) break;
    }
    s->allocations = atomic_load(&counted_allocations) + atomic_load(&counted_frees);
    return NULL;
}

/* Starts the servo thread at SCHED_FIFO priority 80, or at normal priority (one warning
 * line) without the permission. */
static int start_servo(pthread_t *thread, Servo *servo) {
    pthread_attr_t attr;
    pthread_attr_init(&attr);
    struct sched_param param = {.sched_priority = 80};
    pthread_attr_setinheritsched(&attr, PTHREAD_EXPLICIT_SCHED);
    pthread_attr_setschedpolicy(&attr, SCHED_FIFO);
    pthread_attr_setschedparam(&attr, &param);
    int err = pthread_create(thread, &attr, servo_loop, servo);
    if (err == EPERM) {
        fprintf(stderr, "warning: no permission for SCHED_FIFO: the servo thread runs at normal priority\n");
        pthread_attr_setinheritsched(&attr, PTHREAD_INHERIT_SCHED);
        err = pthread_create(thread, &attr, servo_loop, servo);
    }
    pthread_attr_destroy(&attr);
    return err;
}

/* Waits for SIGINT or SIGTERM (blocked in every other thread) and asks for the stop;
 * SIGUSR1 from main ends it. */
static void *signal_watcher(void *cycle) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1);
    int signal_number = 0;
    if (sigwait(&set, &signal_number) == 0 && signal_number != SIGUSR1) tpj_cycle_request_stop(cycle);
    return NULL;
}

/* Sends and receives until every SubDevice has been in OP for `settle` frames in a row,
 * at most `cycles` periods (SOEM: ec_send_processdata and ec_receive_processdata each
 * period, with ec_statecheck(0, EC_STATE_OPERATIONAL, ...) until it says OP). The frames
 * after OP is reached make the inputs the drives' own: an ESC's input buffer holds what
 * its drive last wrote there, zeros before the first write. */
static int reach_op(Master *master, int cycles, int settle) {
    const struct timespec period = {0, PERIOD_NS};
    for (int k = 0, in_op = 0; k < cycles; ++k) {
        master_send_processdata(master);
        master_receive_processdata(master);
        in_op = master_all_op(master) ? in_op + 1 : 0;
        if (in_op >= settle) return 1;
        nanosleep(&period, NULL);
    }
    return 0;
}

int main(int argc, char **argv) {
    const char *urdf = TPJ_ROBOTS_DIR "/industrial6.urdf";
    const char *interface = "sim:6";
    double stop_at = -1.0;
    int positional = 0;
    for (int i = 1; i < argc; ++i) {
        if (strcmp(argv[i], "--stop-at") == 0 && i + 1 < argc) {
            stop_at = atof(argv[++i]);
        } else if (argv[i][0] != '-' && positional < 2) {
            *(positional++ == 0 ? &urdf : &interface) = argv[i];
        } else {
            fprintf(stderr, "usage: %s [robot.urdf [interface]] [--stop-at SECONDS]\n", argv[0]);
            return 2;
        }
    }

    /* Signals go to the watcher thread only: blocked here, before any thread starts (the
     * master's included), so that every thread inherits the mask. */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, NULL);

    /* ---- Before the motion, not real-time: plan. ---- */
    TpjRobot *robot = NULL;
    TpjStatus st = tpj_robot_load_urdf(urdf, NULL, NULL, &robot);
    if (st != TPJ_OK) return fail("tpj_robot_load_urdf", st);
    const double waypoints[3 * DOF] = {
        0.0, 0.3, -0.9, 0.0, 0.5, 0.0,
        0.5, 0.6, -1.2, 0.3, 0.2, 0.4,
        1.0, 0.2, -0.7, -0.2, 0.6, 0.8,
    };
    TpjPath *path = NULL;
    st = tpj_path_from_waypoints(waypoints, 3, DOF, &path);
    if (st != TPJ_OK) return fail("tpj_path_from_waypoints", st);
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    const double jerk_max[DOF] = {250, 250, 250, 250, 250, 250};
    options.method = TPJ_METHOD_JERK;
    options.jerk_max = jerk_max;
    TpjTrajectory *trajectory = NULL;
    st = tpj_plan(robot, path, &options, &trajectory);
    if (st != TPJ_OK) return fail("tpj_plan", st);
    double duration = 0.0, q0[DOF], q_end[DOF];
    tpj_trajectory_duration(trajectory, &duration);
    tpj_trajectory_sample(trajectory, 0.0, q0, NULL, NULL, NULL);
    tpj_trajectory_sample(trajectory, duration, q_end, NULL, NULL, NULL);

    /* Emulated drives: place them at the trajectory's start. */
    char name[512];
    if (strncmp(interface, "sim:", 4) == 0 && strchr(interface, '?') == NULL) {
        int n = snprintf(name, sizeof name, "%s?", interface);
        for (int j = 0; j < DOF && n < (int)sizeof name; ++j)
            n += snprintf(name + n, sizeof name - (size_t)n, "%soffset=%d:%.17g", j ? "&" : "", j, q0[j]);
        interface = name;
    }

    /* ---- Open the bus and take it to OP (the master's business, not tpj's). ---- */
    Master *master = NULL;
    char error[512];
    if (master_open(interface, PERIOD_NS, &master, error, sizeof error) != 0) {
        fprintf(stderr, "master_open %s: %s\n", interface, error);
        return EXIT_FAILURE;
    }
    if (master_drive_count(master) != DOF) {
        fprintf(stderr, "the bus has %zu drives, the robot %d joints\n", master_drive_count(master), DOF);
        return EXIT_FAILURE;
    }
    Servo servo = {.master = master, .stop_at = stop_at, .step_error = TPJ_OK};
    for (int d = 0; d < DOF; ++d)
        if (master_drive_image(master, (size_t)d, &servo.drives[d]) != 0) {
            fprintf(stderr, "master_drive_image %d failed\n", d);
            return EXIT_FAILURE;
        }
    servo.expected_wkc = master_expected_wkc(master);
    if (!reach_op(master, 5000, 10)) {
        fprintf(stderr, "the bus did not reach OP\n");
        return EXIT_FAILURE;
    }

    /* ---- Create the cycle, outside the real-time context (it allocates). ---- */
    TpjExecutorConfig config;
    tpj_executor_config_default(&config); /* drive i = joint i, 2^20 counts/rev, limits */
    config.settle_time = 0.3;
    /* A dry run on emulated drives, often on a desktop without SCHED_FIFO: missed deadlines
     * and late frames are counted and reported but do not stop the motion. On real drives
     * keep the default fault criteria. */
    config.overrun_budget = UINT32_MAX;
    config.overrun_run = UINT32_MAX;
    config.lost_frame_budget = 1000;
    st = tpj_cycle_new(trajectory, &config, DOF, &servo.cycle);
    if (st != TPJ_OK) return fail("tpj_cycle_new", st);
    servo.max_cycles = (long)((duration + config.settle_time + 10.0) * 1e9 / PERIOD_NS);

    pthread_t watcher, thread;
    pthread_create(&watcher, NULL, signal_watcher, servo.cycle);

    /* ---- The motion: the servo thread's cycles. ---- */
    int err = start_servo(&thread, &servo);
    if (err != 0) {
        fprintf(stderr, "pthread_create: %s\n", strerror(err));
        return EXIT_FAILURE;
    }
    pthread_join(thread, NULL);

    /* ---- After the motion: the report, then free everything. ---- */
    pthread_kill(watcher, SIGUSR1);
    pthread_join(watcher, NULL);
    TpjExecReport report;
    tpj_exec_report_setup(&report);
    TpjStatus run = tpj_cycle_report(servo.cycle, &report);
    char message[512] = "";
    if (run != TPJ_OK) tpj_last_error(message, sizeof message);

    /* The joint map of the default configuration: counts per rad, following-error limit. */
    TpjJointDrive joint;
    tpj_joint_drive_default(0, &joint);
    int disabled = 1;
    double end_error = 0.0;
    for (int j = 0; j < DOF; ++j) {
        disabled &= (servo.last[j].statusword & 0x4F) == 0x40; /* Switch on disabled */
        end_error = fmax(end_error, fabs(servo.last[j].position / joint.counts_per_unit - q_end[j]));
    }
    printf("interface        %s\n", interface);
    printf("result           %s %s\n", tpj_status_name(run), message);
    printf("trajectory       T = %.6f s, ended at t = %.6f s\n", duration, servo.state.time);
    printf("cycles           %ld servo cycles, %llu streamed, %ld without fresh inputs\n", servo.cycles,
           (unsigned long long)report.cycles, servo.lost);
    printf("following error  %.6f rad (joint %u), limit %.3f rad\n", report.max_following_error,
           report.max_following_error_joint, joint.following_error_limit);
    printf("stop ramp        %s\n", servo.stop_ramp_seen ? "yes" : "no");
    printf("end              %s, max |q - q(T)| %.6f rad\n", disabled ? "drives disabled" : "drives NOT disabled",
           end_error);
    printf("statuswords     ");
    for (int j = 0; j < DOF; ++j) printf(" %#06x", servo.last[j].statusword);
    printf("\n");
    printf("tpj_cycle_step   %ld allocations or frees\n", servo.allocations);

    int ok = servo.step_error == TPJ_OK && servo.allocations == 0 && disabled &&
             report.max_following_error > 0.0 && report.max_following_error <= joint.following_error_limit;
    if (stop_at < 0.0)
        ok = ok && run == TPJ_OK && fabs(servo.state.time - duration) < 1e-9 && end_error < 1e-3;
    else
        ok = ok && run == TPJ_ERR_STOPPED && servo.stop_ramp_seen && servo.state.time < duration;

    tpj_cycle_free(servo.cycle);
    master_close(master);
    tpj_trajectory_free(trajectory);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
