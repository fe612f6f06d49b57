//! URDF parsing through `tpj_robot_parse_urdf`, fed the raw fuzz input (XML or anything
//! else). Property: a status, never a panic or crash; an error comes with its message and
//! a NULL handle; a robot that loads has a dof in [1, TPJ_MAX_DOF], positive velocity and
//! effort limits, finite non-negative friction, and inverse dynamics that at a few
//! plausible states is finite or an error (never inf or NaN with TPJ_OK), and rejects a NaN
//! state by name.

#![no_main]

#[allow(dead_code)]
mod common;

use std::ptr;

use common::{check_handle, ffi, garbage, succeeded};
use libfuzzer_sys::fuzz_target;
use tpj::TpjStatus;
use tpj::robot::{
    TpjRobot, tpj_robot_dof, tpj_robot_free, tpj_robot_inverse_dynamics, tpj_robot_limits,
    tpj_robot_parse_urdf,
};
use tpj::stats::TPJ_MAX_DOF;

/// Plausible states (q, qd, qdd) every joint is put in, one value for all joints.
const STATES: [(f64, f64, f64); 4] = [
    (0.0, 0.0, 0.0),
    (0.7, -1.5, 3.0),
    (-2.5, 4.0, -40.0),
    (10.0, 10.0, 100.0),
];

fuzz_target!(|data: &[u8]| {
    let mut robot: *mut TpjRobot = garbage();
    let status = ffi("tpj_robot_parse_urdf", || {
        // SAFETY: `data` has `len` readable bytes; NULL link names are the defaults.
        unsafe {
            tpj_robot_parse_urdf(
                data.as_ptr().cast(),
                data.len(),
                ptr::null(),
                ptr::null(),
                &mut robot,
            )
        }
    });
    check_handle("tpj_robot_parse_urdf", status, robot);
    if !succeeded(status) {
        return;
    }
    check_robot(robot);
    // SAFETY: a live handle, freed once.
    unsafe { tpj_robot_free(robot) };
});

/// The properties of a robot that loaded (see the module docs).
fn check_robot(robot: *mut TpjRobot) {
    let mut dof = 0usize;
    // SAFETY: live handle, writable out.
    let status = ffi("tpj_robot_dof", || unsafe {
        tpj_robot_dof(robot, &mut dof)
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    assert!((1..=TPJ_MAX_DOF).contains(&dof), "dof {dof}");
    let mut limits = [[0.0f64; TPJ_MAX_DOF]; 5];
    let [lower, upper, velocity, effort, friction] = &mut limits;
    let status = ffi("tpj_robot_limits", || {
        // SAFETY: live handle; every array has at least dof writable doubles.
        unsafe {
            tpj_robot_limits(
                robot,
                lower.as_mut_ptr(),
                upper.as_mut_ptr(),
                velocity.as_mut_ptr(),
                effort.as_mut_ptr(),
                friction.as_mut_ptr(),
            )
        }
    });
    assert_eq!(status, TpjStatus::TPJ_OK);
    for j in 0..dof {
        assert!(
            !lower[j].is_nan() && !upper[j].is_nan() && lower[j] <= upper[j],
            "joint {j}: position range [{}, {}]",
            lower[j],
            upper[j]
        );
        assert!(
            velocity[j] > 0.0 && effort[j] > 0.0,
            "joint {j}: velocity {} effort {}",
            velocity[j],
            effort[j]
        );
        assert!(
            friction[j].is_finite() && friction[j] >= 0.0,
            "joint {j}: friction {}",
            friction[j]
        );
    }
    let mut tau = [0.0f64; TPJ_MAX_DOF];
    for (q, qd, qdd) in STATES {
        let (q, qd, qdd) = ([q; TPJ_MAX_DOF], [qd; TPJ_MAX_DOF], [qdd; TPJ_MAX_DOF]);
        let status = ffi("tpj_robot_inverse_dynamics", || {
            // SAFETY: live handle; every array has at least dof doubles.
            unsafe {
                tpj_robot_inverse_dynamics(
                    robot,
                    q.as_ptr(),
                    qd.as_ptr(),
                    qdd.as_ptr(),
                    tau.as_mut_ptr(),
                )
            }
        });
        if !succeeded(status) {
            // Finite inputs whose torque overflows (huge lengths or masses in the URDF).
            assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
            continue;
        }
        assert!(
            tau[..dof].iter().all(|t| t.is_finite()),
            "inverse dynamics at q = {}, qd = {}, qdd = {} gave {:?}",
            q[0],
            qd[0],
            qdd[0],
            &tau[..dof]
        );
    }
    let nan = [f64::NAN; TPJ_MAX_DOF];
    let zero = [0.0; TPJ_MAX_DOF];
    let status = ffi("tpj_robot_inverse_dynamics", || {
        // SAFETY: as above.
        unsafe {
            tpj_robot_inverse_dynamics(
                robot,
                zero.as_ptr(),
                nan.as_ptr(),
                zero.as_ptr(),
                tau.as_mut_ptr(),
            )
        }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT);
}
