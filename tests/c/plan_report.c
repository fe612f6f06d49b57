/*
 * tpj_trajectory_plan_report through the C ABI: what tpj_plan did, per method. The
 * torque method runs no refinement; the jerk method reports the guide it kept, at least
 * one guide tried, integration steps and no uniform slow-down on the shipped short move;
 * the convex reference reports its subproblems (at least 2: the sequence stops on a
 * change between two). The stage times are positive where a stage ran, 0 where it did
 * not, and add up to at most the total, which is tpj_trajectory_stats' planning time.
 * Bad sizes and NULLs are refused by name.
 *
 *   plan_report robot.urdf waypoints.csv
 */
#include <math.h>
#include <stdlib.h>

#include "check.h"
#include "waypoints_csv.h"

static TpjTrajectory *plan(TpjRobot *robot, TpjPath *path, int32_t method, size_t dof) {
    double jerk[TPJ_MAX_DOF];
    for (size_t j = 0; j < dof; ++j) jerk[j] = 250.0;
    TpjPlanOptions options;
    CHECK(tpj_plan_options_default(&options) == TPJ_OK, "options");
    options.method = method;
    options.jerk_max = method == TPJ_METHOD_TORQUE ? NULL : jerk;
    TpjTrajectory *traj = NULL;
    CHECK(tpj_plan(robot, path, &options, &traj) == TPJ_OK, "plan with method %d", (int)method);
    if (!traj) exit(1);
    return traj;
}

static TpjPlanReport report_of(const TpjTrajectory *traj) {
    TpjPlanReport r;
    CHECK(tpj_plan_report_setup(&r) == TPJ_OK, "setup");
    CHECK(tpj_trajectory_plan_report(traj, &r) == TPJ_OK, "report");
    return r;
}

static void check_times(const char *what, const TpjTrajectory *traj, const TpjPlanReport *r) {
    double parts = r->coefficients_time + r->baseline_time + r->reference_time + r->refinement_time;
    CHECK(r->total_time > 0.0 && r->coefficients_time > 0.0 && r->baseline_time > 0.0,
          "%s: total %g, coefficients %g, baseline %g s", what, r->total_time, r->coefficients_time,
          r->baseline_time);
    CHECK(parts <= r->total_time * (1.0 + 1e-9), "%s: stages %g s > total %g s", what, parts, r->total_time);
    CHECK(r->convex_guide_time <= r->refinement_time, "%s: convex guide %g s > refinement %g s", what,
          r->convex_guide_time, r->refinement_time);
    TpjTrajectoryStats stats;
    CHECK(tpj_trajectory_stats_setup(&stats) == TPJ_OK, "stats setup");
    CHECK(tpj_trajectory_stats(traj, NULL, &stats) == TPJ_OK, "stats");
    CHECK(stats.planning_time == r->total_time, "%s: stats say %g s, the report %g s", what,
          stats.planning_time, r->total_time);
}

int main(int argc, char **argv) {
    if (argc != 3) {
        fprintf(stderr, "usage: %s robot.urdf waypoints.csv\n", argv[0]);
        return 2;
    }
    TpjRobot *robot = NULL;
    CHECK(tpj_robot_load_urdf(argv[1], NULL, NULL, &robot) == TPJ_OK, "load %s", argv[1]);
    static double w[WAYPOINTS_MAX_ROWS * WAYPOINTS_MAX_JOINTS];
    size_t dof = 0, n = 0;
    if (waypoints_read_csv(argv[2], w, &n, &dof) != 0 || dof > TPJ_MAX_DOF) {
        fprintf(stderr, "cannot read %s\n", argv[2]);
        return 1;
    }
    TpjPath *path = NULL;
    CHECK(tpj_path_from_waypoints(w, n, dof, &path) == TPJ_OK, "path from %s", argv[2]);
    if (!robot || !path) return 1;

    TpjTrajectory *torque = plan(robot, path, TPJ_METHOD_TORQUE, dof);
    TpjPlanReport r = report_of(torque);
    check_times("torque", torque, &r);
    CHECK(r.guide == TPJ_GUIDE_NONE && r.guides_tried == 0 && r.integration_steps == 0 &&
              r.refinement_time == 0.0 && r.reference_time == 0.0 && r.convex_iterations == 0 &&
              r.slowdown == 1.0,
          "torque: guide %u, %u tried, %llu steps, refinement %g s", r.guide, r.guides_tried,
          (unsigned long long)r.integration_steps, r.refinement_time);

    TpjTrajectory *jerk = plan(robot, path, TPJ_METHOD_JERK, dof);
    r = report_of(jerk);
    check_times("jerk", jerk, &r);
    CHECK(r.guide != TPJ_GUIDE_NONE && r.guide <= TPJ_GUIDE_COARSE_CONVEX && r.guides_tried >= 1 &&
              r.integration_steps > 0 && r.rounds >= 1 && r.refinement_time > 0.0 &&
              r.reference_time == 0.0 && r.slowdown == 1.0,
          "jerk: guide %u, %u tried, %u rounds, %llu steps, refinement %g s, slowdown %g", r.guide,
          r.guides_tried, r.rounds, (unsigned long long)r.integration_steps, r.refinement_time, r.slowdown);
    printf("jerk: guide %u of %u tried, %u dents, %u rounds, %llu steps; %.2f ms (refinement %.2f ms)\n",
           r.guide, r.guides_tried, r.dents, r.rounds, (unsigned long long)r.integration_steps,
           r.total_time * 1e3, r.refinement_time * 1e3);

    TpjTrajectory *reference = plan(robot, path, TPJ_METHOD_JERK_CONVEX, dof);
    r = report_of(reference);
    check_times("jerk-convex", reference, &r);
    CHECK(r.convex_iterations >= 2 && r.reference_time > 0.0 && r.refinement_time > 0.0 &&
              r.guide == TPJ_GUIDE_BASELINE,
          "jerk-convex: %u subproblems, reference %g s, refinement %g s, guide %u", r.convex_iterations,
          r.reference_time, r.refinement_time, r.guide);
    printf("jerk-convex: %u subproblems in %.1f ms, refinement %.1f ms\n", r.convex_iterations,
           r.reference_time * 1e3, r.refinement_time * 1e3);

    /* Sizes and NULLs. */
    TpjPlanReport small;
    CHECK_ERROR(tpj_plan_report_init(&small, 4), TPJ_ERR_INVALID_ARGUMENT, "report");
    CHECK_ERROR(tpj_plan_report_init(NULL, sizeof small), TPJ_ERR_NULL_POINTER, "report");
    CHECK_ERROR(tpj_trajectory_plan_report(NULL, &r), TPJ_ERR_NULL_POINTER, "trajectory");
    CHECK_ERROR(tpj_trajectory_plan_report(jerk, NULL), TPJ_ERR_NULL_POINTER, "report");
    small.struct_size = 4;
    CHECK_ERROR(tpj_trajectory_plan_report(jerk, &small), TPJ_ERR_INVALID_ARGUMENT, "report");

    tpj_trajectory_free(torque);
    tpj_trajectory_free(jerk);
    tpj_trajectory_free(reference);
    tpj_path_free(path);
    tpj_robot_free(robot);
    if (check_failures) fprintf(stderr, "%d checks failed\n", check_failures);
    return check_failures ? 1 : 0;
}
