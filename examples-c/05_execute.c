/*
 * 05: plan a jerk-limited trajectory and execute it on CiA-402 drives over EtherCAT with
 * tpj's own executor: open the bus, stream the plan at 1 ms in CSP mode, print the
 * report and write every cycle's commanded and actual joint positions as CSV. Stop it
 * early with Ctrl-C (tpj_executor_stop from a signal-watching thread: the drives ramp
 * down along the path and are disabled).
 *
 *   05_execute robot.urdf [interface] [record.csv]
 *
 * `interface` is a network interface wired to the drives (run as root or with
 * CAP_NET_RAW) or, by default, "sim:6": six emulated drives in this process. The
 * emulated drives power up at joint position 0, so this example gives them offsets
 * that put them at the trajectory's start; on real drives home the arm there first.
 * Exit status 0 only when the motion completed.
 */
#define _POSIX_C_SOURCE 200809L
#include <pthread.h>
#include <stdint.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tpj.h"
#include "robots_dir.h"

#define DOF 6

static int fail(const char *what, TpjStatus status) {
    char message[512];
    tpj_last_error(message, sizeof message);
    fprintf(stderr, "%s failed: %s: %s\n", what, tpj_status_name(status), message);
    return EXIT_FAILURE;
}

/* Waits for SIGINT or SIGTERM (blocked in every other thread) and stops the executor;
 * SIGUSR1 from main ends it. */
static void *signal_watcher(void *executor) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1); /* main's "done, exit" */
    int signal_number = 0;
    if (sigwait(&set, &signal_number) == 0 && signal_number != SIGUSR1)
        tpj_executor_stop(executor);
    return NULL;
}

int main(int argc, char **argv) {
    if (argc > 4) {
        fprintf(stderr, "usage: %s [robot.urdf [interface [record.csv]]]\n", argv[0]);
        return 2;
    }
    const char *interface = argc > 2 ? argv[2] : "sim:6";
    TpjRobot *robot = NULL;
    const char *urdf = argc > 1 ? argv[1] : TPJ_ROBOTS_DIR "/industrial6.urdf";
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
    double duration = 0.0;
    tpj_trajectory_duration(trajectory, &duration);

    /* Emulated drives: place them at the trajectory's start. */
    char name[512];
    if (strncmp(interface, "sim:", 4) == 0 && strchr(interface, '?') == NULL) {
        double q0[DOF];
        tpj_trajectory_sample(trajectory, 0.0, q0, NULL, NULL, NULL);
        int n = snprintf(name, sizeof name, "%s?", interface);
        for (int j = 0; j < DOF && n < (int)sizeof name; ++j)
            n += snprintf(name + n, sizeof name - (size_t)n, "%soffset=%d:%.17g", j ? "&" : "", j, q0[j]);
        interface = name;
    }

    /* Signals go to the watcher thread only, never into the cyclic thread. */
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGUSR1);
    pthread_sigmask(SIG_BLOCK, &set, NULL);

    TpjExecutorConfig config;
    tpj_executor_config_default(&config); /* 1 ms, drive i = joint i, default scales */
    config.settle_time = 0.3;
    if (interface == name) {
        /* A dry run on emulated drives, often on a desktop without SCHED_FIFO: missed
         * deadlines are counted and reported but do not stop the motion. On real drives
         * keep the default fault criteria (and run with a real-time priority). */
        config.overrun_budget = UINT32_MAX;
        config.overrun_run = UINT32_MAX;
        config.lost_frame_budget = 1000;
    }
    TpjExecutor *executor = NULL;
    st = tpj_executor_open(interface, &config, &executor);
    if (st != TPJ_OK) return fail("tpj_executor_open", st);
    pthread_t watcher;
    pthread_create(&watcher, NULL, signal_watcher, executor);

    size_t capacity = (size_t)((duration + config.settle_time) * 1000.0) + 16;
    double *record = malloc(capacity * (1 + 2 * DOF) * sizeof(double));
    if (!record) return EXIT_FAILURE;
    TpjExecReport report;
    tpj_exec_report_setup(&report);
    report.record_capacity = capacity;
    report.time = record;
    report.commanded_position = record + capacity;
    report.actual_position = record + capacity * (1 + DOF);
    TpjStatus run = tpj_execute(executor, trajectory, &report);
    char message[512] = "";
    if (run != TPJ_OK) tpj_last_error(message, sizeof message);

    printf("interface        %s\n", argc > 2 ? argv[2] : "sim:6");
    printf("trajectory       %.4f s\n", duration);
    printf("result           %s %s\n", tpj_status_name(run), message);
    printf("cycles           %llu (%zu recorded)\n", (unsigned long long)report.cycles,
           report.recorded_cycles);
    printf("period           mean %.1f us, max %.1f us\n", report.period_mean_ns / 1e3,
           report.period_max_ns / 1e3);
    printf("jitter           p99 %.1f us, max %.1f us\n", report.jitter_p99_ns / 1e3,
           report.jitter_max_ns / 1e3);
    printf("tpj work/cycle   mean %.2f us, max %.2f us\n", report.work_mean_ns / 1e3,
           report.work_max_ns / 1e3);
    printf("lost frames      %llu, overruns %llu\n", (unsigned long long)report.lost_frames,
           (unsigned long long)report.overruns);
    printf("following error  %.6f rad (joint %u)\n", report.max_following_error,
           report.max_following_error_joint);
    if (report.fault_drive >= 0)
        printf("first fault      drive %d, statusword 0x%04x, error code 0x%04x\n",
               report.fault_drive, report.fault_statusword, (unsigned)report.fault_error_code);

    if (argc > 3) {
        FILE *csv = fopen(argv[3], "w");
        if (!csv) {
            perror(argv[3]);
        } else {
            fprintf(csv, "t");
            for (int j = 0; j < DOF; ++j) fprintf(csv, ",q_cmd%d", j);
            for (int j = 0; j < DOF; ++j) fprintf(csv, ",q_act%d", j);
            fprintf(csv, "\n");
            for (size_t k = 0; k < report.recorded_cycles; ++k) {
                fprintf(csv, "%.6f", report.time[k]);
                for (int j = 0; j < DOF; ++j) fprintf(csv, ",%.9f", report.commanded_position[k * DOF + (size_t)j]);
                for (int j = 0; j < DOF; ++j) fprintf(csv, ",%.9f", report.actual_position[k * DOF + (size_t)j]);
                fprintf(csv, "\n");
            }
            fclose(csv);
        }
    }

    /* Wake the watcher (SIGUSR1 is blocked here, so it is delivered to sigwait). */
    pthread_kill(watcher, SIGUSR1);
    pthread_join(watcher, NULL);
    tpj_executor_close(executor);
    free(record);
    tpj_trajectory_free(trajectory);
    tpj_path_free(path);
    tpj_robot_free(robot);
    return run == TPJ_OK ? EXIT_SUCCESS : EXIT_FAILURE;
}
