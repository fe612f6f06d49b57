/*
 * The struct_size of every struct crossing the ABI (TpjPlanOptions, TpjStatsOptions,
 * TpjTrajectoryStats). The header's rule: struct_size is sizeof the struct as the caller
 * knows it, and it is checked against the one layout this library has. So:
 *  - smaller (0, 4, sizeof - 8, sizeof - 1) and larger (sizeof + 1, a newer caller's
 *    extended struct with its extra bytes zero or not, UINT32_MAX) are all
 *    TPJ_ERR_INVALID_ARGUMENT naming the field and the size this library expects;
 *  - nothing beyond the leading struct_size is read or written for a wrong size: each
 *    struct under test ends right before an inaccessible page;
 *  - a failure leaves the trajectory handle NULL and the stats output untouched;
 *  - a newer caller that fills its extended struct with this library's default function
 *    gets this library's size and fields (and nothing else written), and plans exactly
 *    what the plain struct plans.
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

/* Memory for a struct of `size` bytes that ends right before a PROT_NONE page. */
typedef struct {
    unsigned char *base;
    size_t length;
} Guarded;

static void *guarded(Guarded *g, size_t size) {
    size_t page = (size_t)sysconf(_SC_PAGESIZE), pages = (size + page - 1) / page;
    g->length = (pages + 1) * page;
    g->base = mmap(NULL, g->length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (g->base == MAP_FAILED) {
        perror("mmap");
        exit(1);
    }
    if (mprotect(g->base + pages * page, page, PROT_NONE) != 0) {
        perror("mprotect");
        exit(1);
    }
    /* Structs hold doubles and pointers: keep 8-byte alignment. */
    return g->base + pages * page - ((size + 7) / 8) * 8;
}

static void unguard(Guarded *g) {
    munmap(g->base, g->length);
}

/* The message names the size expected, e.g. "expects 88". */
static const char *expects(size_t size) {
    static char text[64];
    snprintf(text, sizeof text, "but this libtpj expects %zu", size);
    return text;
}

/* Wrong sizes for a struct of `size` bytes (the newer caller's extended struct has `newer`). */
#define WRONG_SIZES 8
static uint32_t wrong_size(size_t size, size_t newer, int k) {
    const uint32_t s[WRONG_SIZES] = {0, 4, (uint32_t)size - 8, (uint32_t)size - 1, (uint32_t)size + 1,
                                     (uint32_t)newer, (uint32_t)size + 4096, UINT32_MAX};
    return s[k];
}

static void plan_options(const TpjRobot *robot, const TpjPath *path, double duration) {
    Guarded g;
    TpjPlanOptions *opt = guarded(&g, sizeof *opt);
    TpjTrajectory *traj = NULL;
    CHECK_OK(tpj_plan_options_default(opt));
    CHECK(opt->struct_size == sizeof *opt, "default struct_size %u, sizeof %zu", opt->struct_size, sizeof *opt);
    for (int k = 0; k < WRONG_SIZES; ++k) {
        opt->struct_size = wrong_size(sizeof *opt, sizeof(NewerPlanOptions), k);
        traj = POISON(TpjTrajectory);
        CHECK_ERROR(tpj_plan(robot, path, opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "`options->struct_size`");
        CHECK_ERROR(tpj_plan(robot, path, opt, &traj), TPJ_ERR_INVALID_ARGUMENT, expects(sizeof *opt));
        CHECK_ERROR(tpj_plan(robot, path, opt, &traj), TPJ_ERR_INVALID_ARGUMENT, "tpj_plan_options_default()");
        CHECK_RESET(traj);
    }
    unguard(&g);

    /* A newer caller's extended struct, whatever its new fields hold, with its own size. */
    NewerPlanOptions newer;
    memset(&newer, 0, sizeof newer);
    tpj_plan_options_default(&newer.known);
    for (int nonzero = 0; nonzero < 2; ++nonzero) {
        newer.known.struct_size = (uint32_t)sizeof newer;
        newer.future_flags = (uint32_t)nonzero;
        traj = POISON(TpjTrajectory);
        CHECK_ERROR(tpj_plan(robot, path, &newer.known, &traj), TPJ_ERR_INVALID_ARGUMENT, expects(sizeof newer.known));
        CHECK_RESET(traj);
    }
    /* Filled by this library's default function it is a plain struct: accepted, the
     * same plan, and the new fields were not written. */
    memset(&newer, 0x5a, sizeof newer);
    CHECK_OK(tpj_plan_options_default(&newer.known));
    CHECK(newer.known.struct_size == sizeof(TpjPlanOptions), "default struct_size %u", newer.known.struct_size);
    const unsigned char *tail = (const unsigned char *)&newer + sizeof(TpjPlanOptions);
    int untouched = 1;
    for (size_t i = 0; i < sizeof newer - sizeof(TpjPlanOptions); ++i) untouched &= tail[i] == 0x5a;
    CHECK(untouched, "tpj_plan_options_default wrote beyond sizeof(TpjPlanOptions)");
    double d = -1.0;
    CHECK_OK(tpj_plan(robot, path, &newer.known, &traj));
    tpj_trajectory_duration(traj, &d);
    CHECK(d == duration, "the newer caller's struct plans %.17g s, the plain one %.17g s", d, duration);
    tpj_trajectory_free(traj);
}

static void stats_options(const TpjTrajectory *traj) {
    Guarded g;
    TpjStatsOptions *opt = guarded(&g, sizeof *opt);
    TpjTrajectoryStats st;
    memset(&st, 0, sizeof st);
    st.struct_size = (uint32_t)sizeof st;
    st.samples = 77;
    CHECK_OK(tpj_stats_options_default(opt));
    CHECK(opt->struct_size == sizeof *opt, "default struct_size %u, sizeof %zu", opt->struct_size, sizeof *opt);
    for (int k = 0; k < WRONG_SIZES; ++k) {
        opt->struct_size = wrong_size(sizeof *opt, sizeof(NewerStatsOptions), k);
        CHECK_ERROR(tpj_trajectory_stats(traj, opt, &st), TPJ_ERR_INVALID_ARGUMENT, "`options->struct_size`");
        CHECK_ERROR(tpj_trajectory_stats(traj, opt, &st), TPJ_ERR_INVALID_ARGUMENT, expects(sizeof *opt));
    }
    CHECK(st.samples == 77, "a failed call wrote the stats");
    unguard(&g);

    NewerStatsOptions newer;
    memset(&newer, 0x5a, sizeof newer);
    CHECK_OK(tpj_stats_options_default(&newer.known));
    const unsigned char *tail = (const unsigned char *)&newer + sizeof(TpjStatsOptions);
    int untouched = 1;
    for (size_t i = 0; i < sizeof newer - sizeof(TpjStatsOptions); ++i) untouched &= tail[i] == 0x5a;
    CHECK(untouched, "tpj_stats_options_default wrote beyond sizeof(TpjStatsOptions)");
    CHECK_OK(tpj_trajectory_stats(traj, &newer.known, &st));
    newer.known.struct_size = (uint32_t)sizeof newer;
    st.samples = 77;
    CHECK_ERROR(tpj_trajectory_stats(traj, &newer.known, &st), TPJ_ERR_INVALID_ARGUMENT, "`options->struct_size`");
    CHECK(st.samples == 77, "a failed call wrote the stats");
}

static void stats_output(const TpjTrajectory *traj) {
    Guarded g;
    TpjTrajectoryStats *st = guarded(&g, sizeof *st);
    for (int k = 0; k < WRONG_SIZES; ++k) {
        memset(st, 0, sizeof *st);
        st->struct_size = wrong_size(sizeof *st, sizeof(NewerStats), k);
        st->samples = 77;
        CHECK_ERROR(tpj_trajectory_stats(traj, NULL, st), TPJ_ERR_INVALID_ARGUMENT, "`stats->struct_size`");
        CHECK_ERROR(tpj_trajectory_stats(traj, NULL, st), TPJ_ERR_INVALID_ARGUMENT, expects(sizeof *st));
        CHECK_ERROR(tpj_trajectory_stats(traj, NULL, st), TPJ_ERR_INVALID_ARGUMENT, "sizeof(TpjTrajectoryStats)");
        CHECK(st->samples == 77 && st->struct_size == wrong_size(sizeof *st, sizeof(NewerStats), k),
              "a failed call wrote the stats");
    }
    unguard(&g);

    /* A newer caller's larger output struct is refused and left alone. */
    NewerStats newer;
    memset(&newer, 0, sizeof newer);
    for (int j = 0; j < TPJ_MAX_DOF; ++j) newer.future_stat[j] = 42.0;
    newer.known.struct_size = (uint32_t)sizeof newer;
    newer.known.samples = 77;
    CHECK_ERROR(tpj_trajectory_stats(traj, NULL, &newer.known), TPJ_ERR_INVALID_ARGUMENT, "`stats->struct_size`");
    int untouched = newer.known.samples == 77;
    for (int j = 0; j < TPJ_MAX_DOF; ++j) untouched &= newer.future_stat[j] == 42.0;
    CHECK(untouched, "a refused stats struct was written");
    /* With this library's size it gets the stats. */
    newer.known.struct_size = (uint32_t)sizeof newer.known;
    CHECK_OK(tpj_trajectory_stats(traj, NULL, &newer.known));
    CHECK(newer.known.samples > 2 && newer.future_stat[0] == 42.0, "stats into the known part");
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s robot.urdf\n", argv[0]);
        return 2;
    }
    Fixture f = fixture_make(argv[1]);
    plan_options(f.robot, f.path, f.duration);
    stats_options(f.traj);
    stats_output(f.traj);
    fixture_free(&f);
    return finish("struct_size follows the header's rule");
}
