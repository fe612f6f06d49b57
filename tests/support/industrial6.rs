//! The shipped 6-axis arm planned along its shipped paths, and `sim:` interface names
//! whose emulated drives power up where a trajectory starts: the set-up the executor
//! tests share.

use std::path::Path as FsPath;
use std::sync::Arc;

use tpj_core::{Path, PlanOptions, Robot, Trajectory};

/// The checkout's root: this file serves the tests of the root package and of
/// crates/tpj-ethercat.
fn root() -> std::path::PathBuf {
    FsPath::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|d| d.join("robots/industrial6.urdf").is_file())
        .expect("the checkout has robots/")
        .to_path_buf()
}

/// `robots/industrial6.urdf` planned along `robots/paths/<path_file>` with `options`.
pub fn plan(path_file: &str, options: &PlanOptions) -> Trajectory {
    let urdf = root().join("robots/industrial6.urdf");
    let robot = Robot::from_urdf_file(FsPath::new(&urdf), None, None).unwrap();
    let csv = root().join("robots/paths").join(path_file);
    let w = tpj_core::io::read_waypoints_csv(FsPath::new(&csv)).unwrap();
    let path = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
    tpj_core::plan(&Arc::new(robot), &Arc::new(path), options).unwrap()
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

/// An executor on the in-process emulated bus `interface` names (`sim:...`). The veth
/// tests, which include this file too, open theirs on a network interface.
#[allow(dead_code)]
pub fn open_sim(
    interface: &str,
    config: &tpj_ethercat::ExecutorConfig,
) -> tpj_ethercat::Result<tpj_ethercat::Executor> {
    let link = tpj_emulator::SimLink::parse(interface)
        .unwrap_or_else(|e| panic!("a test's sim: name is malformed: {e}"));
    tpj_ethercat::Executor::open_on(Box::new(link), config)
}
