/* Position limits through the C ABI: a spline that stays within the URDF's range at its
 * ends but overshoots it between them (by 0.3 mrad at s = 0.5 on joint 0 of the UR5e) is
 * TPJ_ERR_PATH naming the joint, s and the amount; `check_position_limits = 0` plans it
 * anyway, as before the check; caller-given `q_min` / `q_max` replace the URDF's range.
 *
 *   position_limits robots/ur5e.urdf
 */
#include "fixtures.h"

#define DOF 6

/* Joint 0: q0(s) = base + 4 (peak - base) s (1 - s) on [0, 1]; the others still at 0.3. */
static TpjPath *arch(double base, double peak) {
    const double breaks[2] = {0.0, 1.0};
    double coeffs[4 * DOF] = {0};
    const double a = peak - base;
    coeffs[1 * DOF + 0] = -4.0 * a;
    coeffs[2 * DOF + 0] = 4.0 * a;
    coeffs[3 * DOF + 0] = base;
    for (int j = 1; j < DOF; ++j) coeffs[3 * DOF + j] = 0.3;
    TpjPath *path = NULL;
    CHECK_OK(tpj_path_from_ppoly(breaks, 2, coeffs, 3, DOF, &path));
    return path;
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s UR5E_URDF\n", argv[0]);
        return 2;
    }
    TpjRobot *robot = NULL;
    CHECK_OK(tpj_robot_load_urdf(argv[1], NULL, NULL, &robot));
    if (!robot) return finish("");
    double lower[DOF], upper[DOF], velocity[DOF], effort[DOF], friction[DOF];
    CHECK_OK(tpj_robot_limits(robot, lower, upper, velocity, effort, friction));

    TpjPath *over = arch(6.0, upper[0] + 3e-4);
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    CHECK(options.check_position_limits == 1 && !options.q_min && !options.q_max, "defaults");
    TpjTrajectory *traj = POISON(TpjTrajectory);
    CHECK_ERROR(tpj_plan(robot, over, &options, &traj), TPJ_ERR_PATH, "joint 0 reaches");
    CHECK_ERROR(tpj_plan(robot, over, &options, &traj), TPJ_ERR_PATH, "s = 0.500000");
    CHECK_ERROR(tpj_plan(robot, over, &options, &traj), TPJ_ERR_PATH, "by 3.000e-4");
    CHECK_ERROR(tpj_plan(robot, over, NULL, &traj), TPJ_ERR_PATH, "above its position limit");
    CHECK_RESET(traj);

    /* The old behaviour, asked for explicitly. */
    options.check_position_limits = 0;
    CHECK_OK(tpj_plan(robot, over, &options, &traj));
    tpj_trajectory_free(traj);
    options.check_position_limits = 2;
    CHECK_ERROR(tpj_plan(robot, over, &options, &traj), TPJ_ERR_INVALID_ARGUMENT,
                "options->check_position_limits");
    options.check_position_limits = 1;

    /* A caller's range: wider lets it through, narrower refuses a path the URDF allows. */
    double q_max[DOF], q_min[DOF];
    for (int j = 0; j < DOF; ++j) {
        q_max[j] = 7.0;
        q_min[j] = 0.25;
    }
    options.q_max = q_max;
    CHECK_OK(tpj_plan(robot, over, &options, &traj));
    tpj_trajectory_free(traj);
    options.q_max = NULL;
    TpjPath *dip = arch(0.5, 0.1);
    CHECK_OK(tpj_plan(robot, dip, &options, &traj));
    tpj_trajectory_free(traj);
    options.q_min = q_min;
    CHECK_ERROR(tpj_plan(robot, dip, &options, &traj), TPJ_ERR_PATH, "below its position limit 0.25");
    q_min[3] = NAN;
    CHECK_ERROR(tpj_plan(robot, dip, &options, &traj), TPJ_ERR_INVALID_ARGUMENT, "q_min[3]");

    tpj_path_free(dip);
    tpj_path_free(over);
    tpj_robot_free(robot);
    return finish("position_limits: an overshoot between the ends is named; the check can be widened or off");
}
