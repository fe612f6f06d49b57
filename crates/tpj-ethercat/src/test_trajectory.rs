//! The trajectory the executor's unit tests stream: the shipped 6-axis robot on its
//! short path (about 0.4 s), torque-limited on a coarse grid, planned once.

use std::sync::{Arc, OnceLock};

use tpj_core::{Path, PlanOptions, Robot, Trajectory};

/// The short trajectory (planned on first use).
pub fn short() -> &'static Trajectory {
    static T: OnceLock<Trajectory> = OnceLock::new();
    T.get_or_init(|| {
        let root = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
        let robot = Arc::new(
            Robot::from_urdf_file(&root.join("robots/industrial6.urdf"), None, None).unwrap(),
        );
        let w = tpj_core::io::read_waypoints_csv(&root.join("robots/paths/industrial6_short.csv"))
            .unwrap();
        let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
        let options = PlanOptions {
            grid_points: 100,
            ..PlanOptions::default()
        };
        tpj_core::plan(&robot, &path, &options).unwrap()
    })
}
