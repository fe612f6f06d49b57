/*
 * Growth of the structs that cross the ABI (TpjPlanOptions, TpjStatsOptions,
 * TpjTrajectoryStats, TpjPlanReport, TpjExecutorConfig, TpjExecReport), by the header's rule: an init
 * function takes the caller's sizeof and writes no further; a struct is read and written
 * only up to its struct_size; a smaller size than the first release's is refused by name;
 * a newer caller's larger struct works, its unknown fields zeroed by the init function,
 * and a non-zero unknown field is refused, naming its byte.
 *
 * Every struct under test ends right before an inaccessible page (a write or read past its
 * end is a crash), and an "older header" prefix of each (its first fields only) is refused
 * without a byte beyond it being touched.
 *
 *   struct_sizes robots/industrial6.urdf
 */
#define _DEFAULT_SOURCE
#include <stdint.h>
#include <sys/mman.h>
#include <unistd.h>

#include "fixtures.h"

/* What a caller built against a newer tpj.h has: new fields after the known ones. */
typedef struct {
    TpjPlanOptions known;
    double future_limit;
    uint32_t future_flags;
} NewerPlanOptions;

typedef struct {
    TpjStatsOptions known;
    const double *future_array;
} NewerStatsOptions;

typedef struct {
    TpjTrajectoryStats known;
    double future_stat[TPJ_MAX_DOF];
} NewerStats;

typedef struct {
    TpjPlanReport known;
    double future_time;
} NewerPlanReport;

typedef struct {
    TpjExecutorConfig known;
    double future_setting;
} NewerConfig;

typedef struct {
    TpjExecReport known;
    double future_output;
} NewerReport;

/* TpjPlanOptions as the 0.1 header had it: everything before the position limits. */
typedef struct {
    uint32_t struct_size;
    int32_t method;
    uint32_t grid_points;
    const double *tau_min, *tau_max, *qd_max, *qdd_max, *jerk_max;
    double sdot_start, sdot_end, servo_period, integration_step;
} PlanOptions_0_1;

/* No header ever had this: the first fields only. */
typedef struct {
    uint32_t struct_size;
    int32_t method;
    uint32_t grid_points;
} TruncatedPlanOptions;

/* Memory for `size` bytes that end right before a PROT_NONE page, filled with 0x5a. */
typedef struct {
    unsigned char *base;
    size_t length;
} Guarded;

static void *guarded(Guarded *g, size_t size) {
    size_t page = (size_t)sysconf(_SC_PAGESIZE), pages = (size + page - 1) / page + 1;
    g->length = (pages + 1) * page;
    g->base = mmap(NULL, g->length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (g->base == MAP_FAILED || mprotect(g->base + pages * page, page, PROT_NONE) != 0) {
        perror("mmap/mprotect");
        exit(1);
    }
    /* The structs hold doubles and pointers: 8-byte aligned, so sizes are multiples of 8. */
    unsigned char *p = g->base + pages * page - size;
    memset(g->base, 0x5a, pages * page);
    return p;
}

static void unguard(Guarded *g) {
    munmap(g->base, g->length);
}

/* Bytes [from, to) of `p` all hold `value`. */
static int bytes_are(const void *p, size_t from, size_t to, unsigned char value) {
    const unsigned char *b = p;
    for (size_t i = from; i < to; ++i)
        if (b[i] != value) return 0;
    return 1;
}

typedef TpjStatus (*InitFn)(void *, size_t);
static TpjStatus init_plan(void *p, size_t n) { return tpj_plan_options_init(p, n); }
static TpjStatus init_stats_options(void *p, size_t n) { return tpj_stats_options_init(p, n); }
static TpjStatus init_stats(void *p, size_t n) { return tpj_trajectory_stats_init(p, n); }
static TpjStatus init_config(void *p, size_t n) { return tpj_executor_config_init(p, n); }
static TpjStatus init_plan_report(void *p, size_t n) { return tpj_plan_report_init(p, n); }
static TpjStatus init_report(void *p, size_t n) { return tpj_exec_report_init(p, n); }

/* The init rules for one struct of `size` bytes whose first release had `first` (`newer`:
 * the size of a newer caller's): released and larger sizes are filled up to the caller's
 * end and no further, the unknown tail zeroed; smaller sizes and sizes between releases
 * are refused, naming `argument`, and nothing is written. */
static void check_init(const char *what, InitFn init, size_t size, size_t first, size_t newer,
                       const char *argument) {
    Guarded g;
    unsigned char *p = guarded(&g, newer);
    CHECK_OK(init(p, newer));
    CHECK(*(uint32_t *)p == newer, "%s: init(%zu) set struct_size %u", what, newer, *(uint32_t *)p);
    CHECK(bytes_are(p, size, newer, 0), "%s: the unknown tail is not zeroed", what);
    unguard(&g);

    p = guarded(&g, size);
    CHECK_OK(init(p, size));
    CHECK(*(uint32_t *)p == size, "%s: init(sizeof) set struct_size %u", what, *(uint32_t *)p);
    unguard(&g);

    p = guarded(&g, first);
    CHECK_OK(init(p, first));
    CHECK(*(uint32_t *)p == first, "%s: init(first release) set struct_size %u", what, *(uint32_t *)p);
    unguard(&g);

    const size_t smaller[] = {0, 4, 8, first - 8};
    char needle[96];
    snprintf(needle, sizeof needle, "`%s->struct_size`", argument);
    for (size_t k = 0; k < sizeof smaller / sizeof smaller[0]; ++k) {
        p = guarded(&g, smaller[k] ? smaller[k] : 8);
        CHECK_ERROR(init(p, smaller[k]), TPJ_ERR_INVALID_ARGUMENT, needle);
        CHECK_ERROR(init(p, smaller[k]), TPJ_ERR_INVALID_ARGUMENT, "first release");
        CHECK(bytes_are(p, 0, smaller[k] ? smaller[k] : 8, 0x5a), "%s: a refused init wrote", what);
        unguard(&g);
    }
    if (first < size) {
        p = guarded(&g, first + 8);
        CHECK_ERROR(init(p, first + 8), TPJ_ERR_INVALID_ARGUMENT, "not the size of any release");
        CHECK(bytes_are(p, 0, first + 8, 0x5a), "%s: a refused init wrote", what);
        unguard(&g);
    }
    CHECK_ERROR(init(NULL, size), TPJ_ERR_NULL_POINTER, argument);
}

static void plan_options(const TpjRobot *robot, const TpjPath *path, double duration) {
    check_init("TpjPlanOptions", init_plan, sizeof(TpjPlanOptions), sizeof(PlanOptions_0_1),
               sizeof(NewerPlanOptions), "options");

    /* A newer caller's struct, set up by its init function: the same plan. */
    Guarded g;
    NewerPlanOptions *newer = guarded(&g, sizeof *newer);
    TpjTrajectory *traj = NULL;
    CHECK_OK(tpj_plan_options_init(&newer->known, sizeof *newer)); /* as its header's macro does */
    CHECK(newer->known.struct_size == sizeof *newer, "struct_size %u", newer->known.struct_size);
    CHECK_OK(tpj_plan(robot, path, &newer->known, &traj));
    double d = -1.0;
    tpj_trajectory_duration(traj, &d);
    CHECK(d == duration, "the newer caller's struct plans %.17g s, the plain one %.17g s", d, duration);
    tpj_trajectory_free(traj);
    /* A new field set to something this library cannot honour: refused, naming its byte. */
    newer->future_flags = 1;
    char needle[64];
    snprintf(needle, sizeof needle, "byte %zu is set", offsetof(NewerPlanOptions, future_flags));
    traj = POISON(TpjTrajectory);
    CHECK_ERROR(tpj_plan(robot, path, &newer->known, &traj), TPJ_ERR_INVALID_ARGUMENT, needle);
    CHECK_RESET(traj);
    unguard(&g);

    /* A 0.1 program's struct, at the edge of a page: accepted, the same plan, and the
     * fields it lacks take their defaults (the position check on). Nothing past it is read
     * or written. */
    CHECK(offsetof(TpjPlanOptions, q_min) == sizeof(PlanOptions_0_1), "the 0.1 layout is a prefix");
    PlanOptions_0_1 *old = guarded(&g, sizeof *old);
    CHECK_OK(tpj_plan_options_init((TpjPlanOptions *)(void *)old, sizeof *old));
    CHECK(old->struct_size == sizeof *old && old->grid_points == 500 && old->servo_period == 0.001,
          "0.1 struct: size %u, %u grid points", old->struct_size, old->grid_points);
    traj = NULL;
    CHECK_OK(tpj_plan(robot, path, (const TpjPlanOptions *)(const void *)old, &traj));
    d = -1.0;
    tpj_trajectory_duration(traj, &d);
    CHECK(d == duration, "the 0.1 struct plans %.17g s, the plain one %.17g s", d, duration);
    tpj_trajectory_free(traj);
    unguard(&g);

    /* A size no header had is refused by it; nothing past it is read. */
    TruncatedPlanOptions *cut = guarded(&g, 16);
    cut->struct_size = sizeof *cut;
    cut->method = TPJ_METHOD_TORQUE;
    cut->grid_points = 100;
    traj = POISON(TpjTrajectory);
    CHECK_ERROR(tpj_plan(robot, path, (const TpjPlanOptions *)(const void *)cut, &traj),
                TPJ_ERR_INVALID_ARGUMENT, "smaller than the first release");
    CHECK_RESET(traj);
    unguard(&g);
}

static void stats(const TpjTrajectory *traj) {
    check_init("TpjStatsOptions", init_stats_options, sizeof(TpjStatsOptions), sizeof(TpjStatsOptions),
               sizeof(NewerStatsOptions), "options");
    check_init("TpjTrajectoryStats", init_stats, sizeof(TpjTrajectoryStats), sizeof(TpjTrajectoryStats),
               sizeof(NewerStats), "stats");

    /* Plain structs at the edge of a page: the statistics arrive, nothing beyond. */
    Guarded g, h;
    TpjStatsOptions *opt = guarded(&g, sizeof *opt);
    TpjTrajectoryStats *st = guarded(&h, sizeof *st);
    CHECK_OK(tpj_stats_options_default(opt));
    CHECK_OK(tpj_trajectory_stats_setup(st));
    CHECK_OK(tpj_trajectory_stats(traj, opt, st));
    const size_t samples = st->samples;
    CHECK(samples > 2, "samples %zu", samples);
    unguard(&g);
    unguard(&h);

    /* A newer caller's output struct: the known part written, its own fields untouched. */
    NewerStats *newer = guarded(&h, sizeof *newer);
    CHECK_OK(tpj_trajectory_stats_init(&newer->known, sizeof *newer));
    for (int j = 0; j < TPJ_MAX_DOF; ++j) newer->future_stat[j] = 42.0;
    CHECK_OK(tpj_trajectory_stats(traj, NULL, &newer->known));
    int untouched = 1;
    for (int j = 0; j < TPJ_MAX_DOF; ++j) untouched &= newer->future_stat[j] == 42.0;
    CHECK(newer->known.samples == samples && untouched, "newer stats: samples %zu, tail untouched %d",
          newer->known.samples, untouched);
    CHECK(newer->known.struct_size == sizeof *newer, "struct_size changed to %u", newer->known.struct_size);
    unguard(&h);

    /* A refused output (too small) is left as it was. */
    st = guarded(&h, sizeof *st);
    CHECK_OK(tpj_trajectory_stats_setup(st));
    st->struct_size = 16;
    st->samples = 77;
    CHECK_ERROR(tpj_trajectory_stats(traj, NULL, st), TPJ_ERR_INVALID_ARGUMENT, "`stats->struct_size`");
    CHECK(st->samples == 77 && st->struct_size == 16, "a failed call wrote the stats");
    unguard(&h);
}

static void plan_report(const TpjTrajectory *traj) {
    check_init("TpjPlanReport", init_plan_report, sizeof(TpjPlanReport), sizeof(TpjPlanReport),
               sizeof(NewerPlanReport), "report");
    /* At the edge of a page: the report arrives, nothing beyond. */
    Guarded h;
    TpjPlanReport *r = guarded(&h, sizeof *r);
    CHECK_OK(tpj_plan_report_setup(r));
    CHECK_OK(tpj_trajectory_plan_report(traj, r));
    CHECK(r->total_time > 0.0 && r->struct_size == sizeof *r, "report: total %g s", r->total_time);
    unguard(&h);
    /* A newer caller's struct: the known part written, its own field untouched. */
    NewerPlanReport *newer = guarded(&h, sizeof *newer);
    CHECK_OK(tpj_plan_report_init(&newer->known, sizeof *newer));
    newer->future_time = 42.0;
    CHECK_OK(tpj_trajectory_plan_report(traj, &newer->known));
    CHECK(newer->future_time == 42.0 && newer->known.total_time > 0.0 &&
              newer->known.struct_size == sizeof *newer,
          "newer report: tail %g, total %g s", newer->future_time, newer->known.total_time);
    unguard(&h);
    /* A refused output (too small) is left as it was. */
    r = guarded(&h, sizeof *r);
    CHECK_OK(tpj_plan_report_setup(r));
    r->struct_size = 8;
    r->total_time = 77.0;
    CHECK_ERROR(tpj_trajectory_plan_report(traj, r), TPJ_ERR_INVALID_ARGUMENT, "`report->struct_size`");
    CHECK(r->total_time == 77.0 && r->struct_size == 8, "a failed call wrote the report");
    unguard(&h);
}

static void executor(const TpjTrajectory *traj) {
    /* 0.1 ended both before the fault-window fields. */
    const size_t config_0_1 = offsetof(TpjExecutorConfig, lost_frame_run);
    const size_t report_0_1 = offsetof(TpjExecReport, lost_frames_longest_run);
    check_init("TpjExecutorConfig", init_config, sizeof(TpjExecutorConfig), config_0_1, sizeof(NewerConfig),
               "config");
    check_init("TpjExecReport", init_report, sizeof(TpjExecReport), report_0_1, sizeof(NewerReport), "report");

    char name[512];
    double q[FIXTURE_DOF];
    tpj_trajectory_sample(traj, 0.0, q, NULL, NULL, NULL);
    int n = snprintf(name, sizeof name, "sim:%d?", FIXTURE_DOF);
    for (int j = 0; j < FIXTURE_DOF; ++j)
        n += snprintf(name + n, sizeof name - (size_t)n, "%soffset=%d:%.17g", j ? "&" : "", j, q[j]);

    /* Newer config and report structs at the edge of a page: opened, executed, the
     * report's known part filled and its new field left as the caller set it. */
    Guarded g, h, g2, h2;
    NewerConfig *config = guarded(&g, sizeof *config);
    NewerReport *report = guarded(&h, sizeof *report);
    CHECK_OK(tpj_executor_config_init(&config->known, sizeof *config));
    config->known.settle_time = 0.05;
    config->known.overrun_budget = UINT32_MAX;
    config->known.overrun_run = UINT32_MAX;
    config->known.lost_frame_budget = 1000;
    CHECK_OK(tpj_exec_report_init(&report->known, sizeof *report));
    report->future_output = 42.0;
    TpjExecutor *ex = NULL;
    CHECK_OK(tpj_executor_open(name, &config->known, &ex));
    if (ex) {
        CHECK_OK(tpj_execute(ex, traj, &report->known));
        CHECK(report->known.cycles > 10 && report->known.stop_status == TPJ_OK, "report: %llu cycles, %s",
              (unsigned long long)report->known.cycles, tpj_status_name(report->known.stop_status));
        CHECK(report->future_output == 42.0 && report->known.struct_size == sizeof *report,
              "the report's own field or size was written");
        tpj_executor_close(ex);
    }
    /* A 0.1 program's config and report at the edge of a page: the fault window takes
     * its default, the report's 0.1 part is filled, nothing past either is touched. */
    TpjExecutorConfig *old_config = guarded(&g2, config_0_1);
    TpjExecReport *old_report = guarded(&h2, report_0_1);
    CHECK_OK(tpj_executor_config_init(old_config, config_0_1));
    old_config->settle_time = 0.05;
    old_config->overrun_budget = UINT32_MAX;
    old_config->lost_frame_budget = 1000;
    CHECK_OK(tpj_exec_report_init(old_report, report_0_1));
    ex = NULL;
    CHECK_OK(tpj_executor_open(name, old_config, &ex));
    if (ex) {
        CHECK_OK(tpj_execute(ex, traj, old_report));
        CHECK(old_report->cycles > 10 && old_report->stop_status == TPJ_OK && old_report->struct_size == report_0_1,
              "0.1 report: %llu cycles, %s", (unsigned long long)old_report->cycles,
              tpj_status_name(old_report->stop_status));
        tpj_executor_close(ex);
    }
    unguard(&g2);
    unguard(&h2);

    /* A new config field set: refused by name before the bus is touched. */
    config->future_setting = 1.0;
    ex = POISON(TpjExecutor);
    CHECK_ERROR(tpj_executor_open(name, &config->known, &ex), TPJ_ERR_INVALID_ARGUMENT, "`config`");
    CHECK_RESET(ex);
    unguard(&g);
    unguard(&h);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    plan_options(f.robot, f.path, f.duration);
    stats(f.traj);
    plan_report(f.traj);
    executor(f.traj);
    fixture_free(&f);
    return finish("struct_size: structs grow in both directions, nothing past the caller's struct");
}
