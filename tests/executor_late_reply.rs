//! A reply that comes back after the executor gave up on its frame, over a real network
//! interface: `tpj emulate` in a network namespace holds the reply of one process-data
//! cycle back (`late=300:5`) while the executor streams the short path of the shipped
//! 6-axis robot across a veth pair. The raw link must survive the late reply (ethercrab
//! refuses it, the link ignores it) and the motion complete.
//!
//! Needs root (network namespaces, raw sockets) and iproute2; without them the test says
//! so and passes without running.

#[path = "support/veth.rs"]
mod veth;

use std::path::Path as FsPath;
use std::sync::Arc;

use tpj::exec::{ExecutorConfig, StopReason};
use tpj::{Path, PlanOptions, Robot, Trajectory};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// The industrial 6-axis robot on the shipped short path (about 0.4 s), torque-limited.
fn plan_short() -> Trajectory {
    let robot = Arc::new(
        Robot::from_urdf_file(
            FsPath::new(&format!("{ROOT}/robots/industrial6.urdf")),
            None,
            None,
        )
        .unwrap(),
    );
    let csv = format!("{ROOT}/robots/paths/industrial6_short.csv");
    let w = tpj::io::read_waypoints_csv(FsPath::new(&csv)).unwrap();
    let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).unwrap());
    let options = PlanOptions {
        grid_points: 200,
        ..PlanOptions::default()
    };
    tpj::plan(&robot, &path, &options).unwrap()
}

#[test]
fn a_late_reply_over_veth_is_survived_and_the_motion_completes() {
    let mut veth = match veth::Veth::create("tpjl") {
        Ok(v) => v,
        Err(why) => {
            eprintln!("SKIPPED: the late-reply veth test needs root and iproute2: {why}");
            return;
        }
    };
    let trajectory = plan_short();
    let mut q0 = [0.0; 6];
    trajectory.sample(0.0, Some(&mut q0), None, None, None);
    // The emulated drives power up where the trajectory starts.
    let offsets: Vec<String> = q0
        .iter()
        .enumerate()
        .map(|(d, q)| format!("offset={d}:{q}"))
        .collect();
    veth.emulate(&format!("sim:6?{}&late=300:5", offsets.join("&")));

    // The cyclic loop gives a frame up after 9 / 2 = 4 cycles, before the 5 ms late
    // reply arrives, and declares the link lost only after 9 silent cycles.
    // Real-time priority (when permitted) keeps the machine's other load from adding
    // silent cycles; overruns are not what this test is about.
    let config = ExecutorConfig {
        settle_time: 0.2,
        overrun_budget: u32::MAX,
        lost_frame_budget: 100,
        link_loss_cycles: 9,
        realtime_priority: 50,
        ..ExecutorConfig::default()
    };
    let executor = veth.open(&config);
    let report = executor.execute(&trajectory, 0).unwrap();
    executor.close();
    assert_eq!(
        report.stop_reason,
        StopReason::Completed,
        "{}",
        report.detail
    );
    assert!(
        (1..=u64::from(config.lost_frame_budget)).contains(&report.lost_frames),
        "{} lost frames",
        report.lost_frames
    );
    eprintln!(
        "late reply over veth: {} cycles, {} lost frames",
        report.cycles, report.lost_frames
    );
}
