//! The shipped 6-axis arm planned along its shipped paths, and `sim:` interface names
//! whose emulated drives power up where a trajectory starts: the set-up the executor
//! tests share.

use std::path::Path as FsPath;
use std::sync::Arc;

use tpj::{Path, PlanOptions, Robot, Trajectory};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// `robots/industrial6.urdf` planned along `robots/paths/<path_file>` with `options`.
pub fn plan(path_file: &str, options: &PlanOptions) -> Trajectory {
    let urdf = format!("{ROOT}/robots/industrial6.urdf");
    let robot = Robot::from_urdf_file(FsPath::new(&urdf), None, None).unwrap();
    let csv = format!("{ROOT}/robots/paths/{path_file}");
    let w = tpj::io::read_waypoints_csv(FsPath::new(&csv)).unwrap();
    let path = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
    tpj::plan(&Arc::new(robot), &Arc::new(path), options).unwrap()
}

/// `sim:DRIVES?offset=0:q0&...` with the first drives (up to the trajectory's joints) at
/// `trajectory`'s start, followed by the `extra` options.
pub fn sim_at_start(drives: usize, trajectory: &Trajectory, extra: &[&str]) -> String {
    let mut q = vec![0.0; trajectory.dof()];
    trajectory.sample(0.0, Some(&mut q), None, None, None);
    let options: Vec<String> = q
        .iter()
        .take(drives)
        .enumerate()
        .map(|(d, q)| format!("offset={d}:{q}"))
        .chain(extra.iter().map(|e| e.to_string()))
        .collect();
    format!("sim:{drives}?{}", options.join("&"))
}
