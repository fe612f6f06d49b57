//! The planner-only library (`--no-default-features`): the executor's functions exist,
//! so the header is the same, and each that needs the executor says it is not built in.
#![cfg(not(feature = "ethercat"))]

use std::ffi::{CStr, c_char};

use tpj::TpjStatus;
use tpj::exec::{
    TpjExecReport, TpjExecutor, TpjExecutorConfig, TpjJointDrive, tpj_exec_report_init,
    tpj_executor_close, tpj_executor_config_init, tpj_executor_open, tpj_joint_drive_default,
};
use tpj::last_error::tpj_last_error;

fn last_error() -> String {
    let mut buffer = [0 as c_char; 512];
    // SAFETY: 512 writable bytes.
    unsafe { tpj_last_error(buffer.as_mut_ptr(), buffer.len()) };
    // SAFETY: NUL-terminated within the buffer.
    unsafe { CStr::from_ptr(buffer.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

#[test]
fn the_executor_is_unsupported_and_says_why() {
    let mut config = std::mem::MaybeUninit::<TpjExecutorConfig>::zeroed();
    // SAFETY: a writable config.
    let status = unsafe {
        tpj_executor_config_init(
            config.as_mut_ptr(),
            std::mem::size_of::<TpjExecutorConfig>(),
        )
    };
    assert_eq!(status, TpjStatus::TPJ_ERR_UNSUPPORTED);
    assert!(
        last_error().contains("`ethercat` feature"),
        "{}",
        last_error()
    );

    let mut joint = std::mem::MaybeUninit::<TpjJointDrive>::zeroed();
    // SAFETY: a writable joint.
    let status = unsafe { tpj_joint_drive_default(0, joint.as_mut_ptr()) };
    assert_eq!(status, TpjStatus::TPJ_ERR_UNSUPPORTED);

    let mut executor: *mut TpjExecutor = std::ptr::dangling_mut();
    for interface in [c"sim:6", c"eth0"] {
        // SAFETY: a NUL-terminated name, NULL config (the defaults), a writable handle.
        let status =
            unsafe { tpj_executor_open(interface.as_ptr(), std::ptr::null(), &mut executor) };
        assert_eq!(status, TpjStatus::TPJ_ERR_UNSUPPORTED);
        assert!(executor.is_null(), "a failed open leaves the handle NULL");
        let message = last_error();
        assert!(
            message.starts_with("tpj_executor_open:") && message.contains("EtherCAT executor"),
            "{message}"
        );
    }
    // SAFETY: NULL is a no-op.
    unsafe { tpj_executor_close(executor) };

    // What needs no executor still works: a report can be set up.
    let mut report = std::mem::MaybeUninit::<TpjExecReport>::zeroed();
    // SAFETY: a writable report.
    let status =
        unsafe { tpj_exec_report_init(report.as_mut_ptr(), std::mem::size_of::<TpjExecReport>()) };
    assert_eq!(status, TpjStatus::TPJ_OK);
}

#[test]
fn the_per_cycle_execution_is_unsupported_and_says_why() {
    use tpj::exec::cycle::{TpjCycle, tpj_cycle_new};
    use tpj::path::{TpjPath, tpj_path_free, tpj_path_from_waypoints};
    use tpj::plan::tpj_plan;
    use tpj::robot::{TpjRobot, tpj_robot_free, tpj_robot_parse_urdf};
    use tpj::trajectory::{TpjTrajectory, tpj_trajectory_free};
    let pendulum = b"<robot name='p'><link name='base'/><link name='arm'><inertial>\
        <origin xyz='0.3 0 0'/><mass value='1'/><inertia ixx='0.01' iyy='0.01' izz='0.01' \
        ixy='0' ixz='0' iyz='0'/></inertial></link><joint name='j' type='revolute'>\
        <parent link='base'/><child link='arm'/><axis xyz='0 1 0'/>\
        <limit lower='-3' upper='3' effort='20' velocity='4'/></joint></robot>";
    let (mut robot, mut path, mut traj): (*mut TpjRobot, *mut TpjPath, *mut TpjTrajectory) = (
        std::ptr::null_mut(),
        std::ptr::null_mut(),
        std::ptr::null_mut(),
    );
    let waypoints = [0.0, 1.0];
    // SAFETY: valid buffers and out-handles; the handles are freed below.
    unsafe {
        let null = std::ptr::null();
        let xml = pendulum.as_ptr().cast::<c_char>();
        assert_eq!(
            tpj_robot_parse_urdf(xml, pendulum.len(), null, null, &mut robot),
            TpjStatus::TPJ_OK
        );
        assert_eq!(
            tpj_path_from_waypoints(waypoints.as_ptr(), 2, 1, &mut path),
            TpjStatus::TPJ_OK
        );
        assert_eq!(
            tpj_plan(robot, path, std::ptr::null(), &mut traj),
            TpjStatus::TPJ_OK
        );
        let mut cycle: *mut TpjCycle = std::ptr::dangling_mut();
        assert_eq!(
            tpj_cycle_new(traj, std::ptr::null(), 1, &mut cycle),
            TpjStatus::TPJ_ERR_UNSUPPORTED
        );
        assert!(cycle.is_null());
        assert!(
            last_error().starts_with("tpj_cycle_new:"),
            "{}",
            last_error()
        );
        tpj_trajectory_free(traj);
        tpj_path_free(path);
        tpj_robot_free(robot);
    }
}
