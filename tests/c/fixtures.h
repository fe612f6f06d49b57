/* Shared setup of the focused C tests (null_arguments, nonfinite, sizes, struct_sizes,
 * plan_options, last_error, threads): a 6-axis arm from a URDF file, a path on it, a
 * plan, and a few checks every one of them needs. Header-only, on top of check.h. */
#ifndef TPJ_TESTS_FIXTURES_H
#define TPJ_TESTS_FIXTURES_H

#include <math.h>
#include <stdlib.h>

#include "check.h"

#define FIXTURE_DOF 6

/* A non-NULL address that is no handle: out-handles start as this, so that a failing
 * constructor is seen to reset them to NULL. */
static inline void *fixture_poison(void) {
    static char poison;
    return &poison;
}
#define POISON(type) ((type *)fixture_poison())

/* The out-handle `h` is NULL after the failing call just made. */
#define CHECK_RESET(h) CHECK((h) == NULL, "out-handle %s not reset to NULL after a failure", #h)

#define CHECK_OK(call) CHECK_ERROR(call, TPJ_OK, "")

/* Three waypoints of the 6-axis arm, rad (row-major, 3 x 6), within its URDF range. */
static inline const double *fixture_waypoints(void) {
    static const double w[3 * FIXTURE_DOF] = {
        0.0, 0.5, -0.5, 0.0, 0.5, 0.0,
        0.3, 0.7, -0.8, 0.2, 0.3, 0.3,
        0.6, 0.8, -0.9, 0.3, 0.2, 0.5,
    };
    return w;
}

typedef struct {
    TpjRobot *robot;
    TpjPath *path;
    TpjTrajectory *traj; /* torque method, default options */
    double duration;
} Fixture;

/* Loads `urdf` (a 6-axis arm), makes the path through fixture_waypoints() and plans it;
 * exits when that fails, as nothing else can be checked then. */
static inline Fixture fixture_make(const char *urdf) {
    Fixture f = {NULL, NULL, NULL, 0.0};
    size_t dof = 0;
    CHECK_OK(tpj_robot_load_urdf(urdf, NULL, NULL, &f.robot));
    if (f.robot) tpj_robot_dof(f.robot, &dof);
    CHECK(dof == FIXTURE_DOF, "%s has %zu joints, the tests need %d", urdf, dof, FIXTURE_DOF);
    CHECK_OK(tpj_path_from_waypoints(fixture_waypoints(), 3, FIXTURE_DOF, &f.path));
    CHECK_OK(tpj_plan(f.robot, f.path, NULL, &f.traj));
    if (!f.traj) {
        fprintf(stderr, "cannot build the fixture from %s\n", urdf);
        exit(1);
    }
    tpj_trajectory_duration(f.traj, &f.duration);
    return f;
}

static inline void fixture_free(Fixture *f) {
    tpj_trajectory_free(f->traj);
    tpj_path_free(f->path);
    tpj_robot_free(f->robot);
}

/* The same `n` doubles, bit for bit (NaN included). */
static inline int same_bits(const double *a, const double *b, size_t n) {
    return memcmp(a, b, n * sizeof(double)) == 0;
}

static inline int finish(const char *what) {
    if (check_failures) fprintf(stderr, "%d checks failed\n", check_failures);
    else printf("%s\n", what);
    return check_failures ? 1 : 0;
}

#endif
