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
