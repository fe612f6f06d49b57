/* Joint identity, side branches and the tip payload through the C ABI:
 *  - joint, base and tip link names of the UR5e, with the length query, a too small
 *    buffer and an out-of-range index;
 *  - a payload set with tpj_robot_set_payload has the inverse dynamics of the same URDF
 *    with the payload written as a link on a fixed joint at the tip, and slows a plan;
 *    a trajectory planned before keeps its dynamics;
 *  - a gripper's fingers (a prismatic branch and its mimic) are locked and lumped: the
 *    dynamics equal those of the URDF with the fingers fixed at the same opening;
 *  - every bad argument is an error naming it.
 *
 *   robot_identity robots/ur5e.urdf
 */
#include "fixtures.h"

#define DOF 6

static char *read_file(const char *path, size_t *len) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    size_t got = text ? fread(text, 1, (size_t)n, f) : 0;
    fclose(f);
    if (!text || got != (size_t)n) {
        free(text);
        return NULL;
    }
    text[n] = 0;
    *len = (size_t)n;
    return text;
}

/* `xml` with `insert` placed before its closing </robot>; malloc'd. */
static char *with_links(const char *xml, size_t len, const char *insert) {
    const char *end = strstr(xml, "</robot>");
    size_t head = (size_t)(end - xml), extra = strlen(insert);
    char *out = malloc(len + extra + 1);
    memcpy(out, xml, head);
    memcpy(out + head, insert, extra);
    memcpy(out + head + extra, end, len - head + 1);
    return out;
}

/* Both robots give the same torques (relative 1e-12) at 20 states of `dof` joints. */
static void check_same_dynamics(const char *what, const TpjRobot *a, const TpjRobot *b, size_t dof) {
    double q[DOF], qd[DOF], qdd[DOF], ta[DOF], tb[DOF];
    for (int k = 0; k < 20; ++k) {
        for (size_t j = 0; j < dof; ++j) {
            q[j] = 2.5 * sin(1.7 * k + 0.9 * (double)j);
            qd[j] = 1.5 * sin(1.7 * k + 0.9 * (double)j + 1.0);
            qdd[j] = 4.0 * sin(1.7 * k + 0.9 * (double)j + 2.0);
        }
        CHECK_OK(tpj_robot_inverse_dynamics(a, q, qd, qdd, ta));
        CHECK_OK(tpj_robot_inverse_dynamics(b, q, qd, qdd, tb));
        for (size_t j = 0; j < dof; ++j) {
            double scale = fmax(1.0, fmax(fabs(ta[j]), fabs(tb[j])));
            CHECK(fabs(ta[j] - tb[j]) <= 1e-12 * scale, "%s: state %d joint %zu: %.15g vs %.15g",
                  what, k, j, ta[j], tb[j]);
        }
    }
}

static void check_names(const TpjRobot *ur) {
    static const char *const expected[DOF] = {"shoulder_pan_joint", "shoulder_lift_joint",
                                              "elbow_joint", "wrist_1_joint", "wrist_2_joint",
                                              "wrist_3_joint"};
    char name[64];
    size_t length = 0;
    for (size_t i = 0; i < DOF; ++i) {
        CHECK_OK(tpj_robot_joint_name(ur, i, name, sizeof name, &length));
        CHECK(strcmp(name, expected[i]) == 0 && length == strlen(expected[i]), "joint %zu: %s (%zu)",
              i, name, length);
    }
    CHECK_OK(tpj_robot_base_link(ur, name, sizeof name, NULL));
    CHECK(strcmp(name, "base_link") == 0, "base link %s", name);
    CHECK_OK(tpj_robot_tip_link(ur, name, sizeof name, &length));
    CHECK(strcmp(name, "tool0") == 0 && length == 5, "tip link %s", name);

    /* The length query, then a buffer one byte short: an error, the empty string. */
    CHECK_OK(tpj_robot_joint_name(ur, 3, NULL, 0, &length));
    CHECK(length == strlen("wrist_1_joint"), "query gives %zu", length);
    char small[13];
    memset(small, 'x', sizeof small);
    length = 0;
    CHECK_ERROR(tpj_robot_joint_name(ur, 3, small, sizeof small, &length),
                TPJ_ERR_INVALID_ARGUMENT, "`wrist_1_joint` needs 14 bytes with its NUL, the buffer has 13");
    CHECK(small[0] == 0 && length == 13, "short buffer: \"%.12s\", length %zu", small, length);
    CHECK_ERROR(tpj_robot_joint_name(ur, DOF, name, sizeof name, NULL), TPJ_ERR_INVALID_ARGUMENT,
                "index");
    CHECK_ERROR(tpj_robot_joint_name(ur, 0, NULL, 8, NULL), TPJ_ERR_NULL_POINTER, "buffer");
    CHECK_ERROR(tpj_robot_tip_link(NULL, name, sizeof name, NULL), TPJ_ERR_NULL_POINTER, "robot");
    size_t count = 7;
    CHECK_OK(tpj_robot_branch_count(ur, &count));
    CHECK(count == 0, "the UR5e has %zu branch joints", count);
    CHECK_ERROR(tpj_robot_branch_joint_name(ur, 0, name, sizeof name, NULL),
                TPJ_ERR_INVALID_ARGUMENT, "0 branch joints");
    CHECK_ERROR(tpj_robot_set_branch_position((TpjRobot *)ur, "elbow_joint", 0.0),
                TPJ_ERR_INVALID_ARGUMENT, "no side branches");
}

/* Plans the two-waypoint move of `robot`: its duration, and the trajectory in *out. */
static double plan_move(const TpjRobot *robot, TpjTrajectory **out) {
    static const double w[2 * DOF] = {0.0, -1.2, 1.0, -1.4, -1.5, 0.0,
                                      1.2, -0.6, 0.4, -1.0, -1.2, 0.8};
    TpjPath *path = NULL;
    double duration = NAN;
    *out = NULL;
    CHECK_OK(tpj_path_from_waypoints(w, 2, DOF, &path));
    TpjPlanOptions options;
    tpj_plan_options_default(&options);
    CHECK_OK(tpj_plan(robot, path, &options, out));
    if (*out) CHECK_OK(tpj_trajectory_duration(*out, &duration));
    tpj_path_free(path);
    return duration;
}

static void check_payload(const char *urdf_path) {
    size_t len = 0;
    char *xml = read_file(urdf_path, &len);
    CHECK(xml != NULL, "cannot read %s", urdf_path);
    if (!xml) return;
    TpjRobot *robot = NULL, *reference = NULL;
    CHECK_OK(tpj_robot_load_urdf(urdf_path, NULL, NULL, &robot));
    TpjTrajectory *before = NULL, *after = NULL;
    double t_bare = plan_move(robot, &before);

    const double mass = 3.5, com[3] = {0.01, -0.02, 0.08};
    const double inertia[6] = {0.02, 0.001, -0.002, 0.03, 0.0005, 0.015};
    CHECK_OK(tpj_robot_set_payload(robot, mass, com, inertia));
    char *loaded = with_links(xml, len,
        "<link name=\"payload\"><inertial><origin xyz=\"0.01 -0.02 0.08\"/><mass value=\"3.5\"/>"
        "<inertia ixx=\"0.02\" ixy=\"0.001\" ixz=\"-0.002\" iyy=\"0.03\" iyz=\"0.0005\" izz=\"0.015\"/>"
        "</inertial></link><joint name=\"payload_joint\" type=\"fixed\"><parent link=\"tool0\"/>"
        "<child link=\"payload\"/></joint>");
    CHECK_OK(tpj_robot_parse_urdf(loaded, strlen(loaded), NULL, "tool0", &reference));
    if (reference) check_same_dynamics("payload vs payload link", robot, reference, DOF);

    double t_loaded = plan_move(robot, &after);
    CHECK(t_loaded > t_bare * 1.001, "3.5 kg at the tip should slow the move: %.4f s vs %.4f s",
          t_loaded, t_bare);
    /* The trajectory planned before the payload keeps the bare arm's dynamics. */
    double tau_before[DOF], tau_again[DOF];
    TpjTrajectory *again = NULL;
    CHECK_OK(tpj_robot_set_payload(robot, 0.0, NULL, NULL));
    plan_move(robot, &again);
    if (before && again) {
        CHECK_OK(tpj_trajectory_torque(before, 0.4 * t_bare, tau_before));
        CHECK_OK(tpj_trajectory_torque(again, 0.4 * t_bare, tau_again));
        for (int j = 0; j < DOF; ++j)
            CHECK(tau_before[j] == tau_again[j], "joint %d: %.17g vs %.17g after removing the payload",
                  j, tau_before[j], tau_again[j]);
    }

    const double bad_inertia[6] = {1e-3, 0.0, 0.0, -1e-3, 0.0, 1e-3};
    const double nan_com[3] = {0.0, NAN, 0.0};
    CHECK_ERROR(tpj_robot_set_payload(robot, -1.0, com, inertia), TPJ_ERR_INVALID_ARGUMENT, "mass");
    CHECK_ERROR(tpj_robot_set_payload(robot, 1.0, nan_com, inertia), TPJ_ERR_INVALID_ARGUMENT, "com");
    CHECK_ERROR(tpj_robot_set_payload(robot, 1.0, com, bad_inertia), TPJ_ERR_INVALID_ARGUMENT,
                "positive semi-definite");
    CHECK_ERROR(tpj_robot_set_payload(robot, 1.0, NULL, inertia), TPJ_ERR_NULL_POINTER, "com");
    CHECK_ERROR(tpj_robot_set_payload(robot, 1.0, com, NULL), TPJ_ERR_NULL_POINTER, "inertia");

    tpj_trajectory_free(before);
    tpj_trajectory_free(after);
    tpj_trajectory_free(again);
    tpj_robot_free(reference);
    tpj_robot_free(robot);
    free(loaded);
    free(xml);
}

/* A two-joint arm with a palm on body 2 and two fingers: `fingers` is the XML of the
 * joints from the palm to finger1 and finger2. */
static char *gripper(const char *fingers) {
    static const char *const head =
        "<robot name=\"g\"><link name=\"base\"/>"
        "<link name=\"a\"><inertial><origin xyz=\"0.2 0 0\"/><mass value=\"2\"/>"
        "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>"
        "<link name=\"b\"><inertial><origin xyz=\"0.1 0 0\"/><mass value=\"1\"/>"
        "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>"
        "<link name=\"palm\"><inertial><origin xyz=\"0.02 0 0\"/><mass value=\"0.5\"/>"
        "<inertia ixx=\"1e-3\" ixy=\"0\" ixz=\"0\" iyy=\"1e-3\" iyz=\"0\" izz=\"1e-3\"/></inertial></link>"
        "<link name=\"finger1\"><inertial><origin xyz=\"0 0.01 0.03\"/><mass value=\"0.1\"/>"
        "<inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>"
        "<link name=\"finger2\"><inertial><origin xyz=\"0 -0.01 0.03\"/><mass value=\"0.15\"/>"
        "<inertia ixx=\"1e-4\" ixy=\"0\" ixz=\"0\" iyy=\"1e-4\" iyz=\"0\" izz=\"1e-4\"/></inertial></link>"
        "<joint name=\"j1\" type=\"revolute\"><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" "
        "effort=\"50\" velocity=\"2\"/><parent link=\"base\"/><child link=\"a\"/></joint>"
        "<joint name=\"j2\" type=\"revolute\"><axis xyz=\"0 1 0\"/><limit lower=\"-3\" upper=\"3\" "
        "effort=\"50\" velocity=\"2\"/><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"0.4 0 0\"/></joint>"
        "<joint name=\"hand\" type=\"fixed\"><parent link=\"b\"/><child link=\"palm\"/>"
        "<origin xyz=\"0.3 0 0\" rpy=\"0 0.4 0\"/></joint>";
    size_t a = strlen(head), b = strlen(fingers);
    char *xml = malloc(a + b + sizeof "</robot>");
    memcpy(xml, head, a);
    memcpy(xml + a, fingers, b);
    memcpy(xml + a + b, "</robot>", sizeof "</robot>");
    return xml;
}

static void check_branches(void) {
    char *moving = gripper(
        "<joint name=\"f1\" type=\"prismatic\"><origin xyz=\"0.05 0 0\"/><axis xyz=\"0 1 0\"/>"
        "<limit lower=\"0\" upper=\"0.04\" effort=\"20\" velocity=\"0.2\"/>"
        "<parent link=\"palm\"/><child link=\"finger1\"/></joint>"
        "<joint name=\"f2\" type=\"prismatic\"><origin xyz=\"0.05 0 0\"/><axis xyz=\"0 1 0\"/>"
        "<limit lower=\"-0.04\" upper=\"0\" effort=\"20\" velocity=\"0.2\"/><mimic joint=\"f1\" multiplier=\"-1\"/>"
        "<parent link=\"palm\"/><child link=\"finger2\"/></joint>");
    char *fixed = gripper(
        "<joint name=\"f1\" type=\"fixed\"><origin xyz=\"0.05 0.025 0\"/>"
        "<parent link=\"palm\"/><child link=\"finger1\"/></joint>"
        "<joint name=\"f2\" type=\"fixed\"><origin xyz=\"0.05 -0.025 0\"/>"
        "<parent link=\"palm\"/><child link=\"finger2\"/></joint>");
    TpjRobot *robot = NULL, *reference = NULL;
    CHECK_OK(tpj_robot_parse_urdf(moving, strlen(moving), NULL, "b", &robot));
    CHECK_OK(tpj_robot_parse_urdf(fixed, strlen(fixed), NULL, "b", &reference));
    if (robot && reference) {
        size_t count = 0;
        char name[8];
        double position = NAN;
        CHECK_OK(tpj_robot_branch_count(robot, &count));
        CHECK(count == 2, "%zu branch joints", count);
        CHECK_OK(tpj_robot_branch_joint_name(robot, 1, name, sizeof name, NULL));
        CHECK(strcmp(name, "f2") == 0, "branch joint 1 is %s", name);
        CHECK_OK(tpj_robot_branch_position(robot, "f2", &position));
        CHECK(position == 0.0, "default position %g", position);

        CHECK_OK(tpj_robot_set_branch_position(robot, "f1", 0.025));
        CHECK_OK(tpj_robot_branch_position(robot, "f2", &position));
        CHECK(position == -0.025, "the mimic follows: %g", position);
        check_same_dynamics("fingers at 25 mm vs fixed fingers", robot, reference, 2);

        CHECK_ERROR(tpj_robot_set_branch_position(robot, "f2", 0.0), TPJ_ERR_INVALID_ARGUMENT,
                    "`f2` mimics `f1`");
        CHECK_ERROR(tpj_robot_set_branch_position(robot, "f1", 0.05), TPJ_ERR_INVALID_ARGUMENT,
                    "outside the limits [0, 0.04]");
        CHECK_ERROR(tpj_robot_set_branch_position(robot, "j2", 0.0), TPJ_ERR_INVALID_ARGUMENT,
                    "the branch joints are f1, f2");
        CHECK_ERROR(tpj_robot_branch_position(robot, "nope", &position), TPJ_ERR_INVALID_ARGUMENT,
                    "`nope`");
        CHECK_ERROR(tpj_robot_set_branch_position(robot, NULL, 0.0), TPJ_ERR_NULL_POINTER, "joint");
        /* A failed call leaves the lumped fingers where they were. */
        check_same_dynamics("after failed calls", robot, reference, 2);
    }
    tpj_robot_free(robot);
    tpj_robot_free(reference);
    free(moving);
    free(fixed);
}

int main(int argc, char **argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: %s UR5E_URDF\n", argv[0]);
        return 2;
    }
    TpjRobot *ur = NULL;
    CHECK_OK(tpj_robot_load_urdf(argv[1], NULL, NULL, &ur));
    if (!ur) return finish("");
    check_names(ur);
    tpj_robot_free(ur);
    check_payload(argv[1]);
    check_branches();
    return finish("robot identity: names, payload and branches agree with their URDF equivalents");
}
