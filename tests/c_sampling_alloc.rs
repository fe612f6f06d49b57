//! The C entry points of the real-time loop (`tpj_trajectory_sample`,
//! `tpj_trajectory_torque`) allocate nothing, clamped or not: the panic boundary and the
//! checks around the Rust calls included.

use std::sync::Arc;

use tpj_core::{Path, Robot};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

fn root() -> &'static std::path::Path {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn c_sampling_does_not_allocate() {
    use tpj::TpjStatus;
    use tpj::trajectory::{tpj_trajectory_sample, tpj_trajectory_torque};
    let robot =
        Arc::new(Robot::from_urdf_file(&root().join("robots/ur5e.urdf"), None, None).unwrap());
    let w = tpj_core::io::read_waypoints_csv(&root().join("robots/paths/ur5e_pick.csv")).unwrap();
    let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
    let planned = tpj_core::plan(&robot, &path, &tpj_core::PlanOptions::default()).unwrap();
    let handle = tpj::trajectory::TpjTrajectory::from(planned);
    let duration = {
        let mut d = 0.0;
        // SAFETY: a live handle and a writable double.
        unsafe { tpj::trajectory::tpj_trajectory_duration(&handle, &mut d) };
        d
    };
    let (mut q, mut qd, mut qdd, mut qddd, mut tau) =
        ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
    let before = allocations();
    for i in 0..2000 {
        // From before 0 to past T: the last samples are clamped.
        let t = duration * (i as f64 / 1800.0) - 0.01;
        // SAFETY: a live handle and arrays of 6 writable doubles.
        let (a, b) = unsafe {
            (
                tpj_trajectory_sample(
                    &handle,
                    t,
                    q.as_mut_ptr(),
                    qd.as_mut_ptr(),
                    qdd.as_mut_ptr(),
                    qddd.as_mut_ptr(),
                ),
                tpj_trajectory_torque(&handle, t, tau.as_mut_ptr()),
            )
        };
        assert!(matches!(a, TpjStatus::TPJ_OK | TpjStatus::TPJ_CLAMPED));
        assert_eq!(a, b);
    }
    assert_eq!(
        allocations() - before,
        0,
        "tpj_trajectory_sample/torque allocated"
    );
}
