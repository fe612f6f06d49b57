//! A reply that comes back after the executor gave up on its frame, over a real network
//! interface: `tpj emulate` in a network namespace holds the reply of one process-data
//! cycle back (`late=300:5`) while the executor streams the short path of the shipped
//! 6-axis robot across a veth pair. The raw link must survive the late reply (ethercrab
//! refuses it, the link ignores it) and the motion complete.
//!
//! Needs root (network namespaces, raw sockets) and iproute2; without them the test says
//! so and passes without running.

#[path = "../../../tests/support/industrial6.rs"]
mod industrial6;
#[path = "../../../tests/support/veth.rs"]
mod veth;

use tpj_core::PlanOptions;
use tpj_ethercat::{ExecutorConfig, StopReason};

#[test]
fn a_late_reply_over_veth_is_survived_and_the_motion_completes() {
    let mut veth = match veth::Veth::create("tpjl") {
        Ok(v) => v,
        Err(why) => {
            eprintln!("SKIPPED: the late-reply veth test needs root and iproute2: {why}");
            return;
        }
    };
    // The short path (about 0.4 s), torque-limited on a coarse grid.
    let options = PlanOptions {
        grid_points: 200,
        ..PlanOptions::default()
    };
    let trajectory = industrial6::plan("industrial6_short.csv", &options);
    // The emulated drives power up where the trajectory starts.
    veth.emulate(&industrial6::sim_at_start(6, &trajectory, &["late=300:5"]));

    // The cyclic loop gives a frame up after 9 / 2 = 4 cycles, before the 5 ms late
    // reply arrives, and declares the link lost only after 9 silent cycles.
    // Real-time priority (when permitted) keeps the machine's other load from adding
    // silent cycles; overruns are not what this test is about.
    let config = ExecutorConfig {
        settle_time: 0.2,
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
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
        (1..=u64::from(config.lost_frame_budget)).contains(&report.lost_frames.total),
        "{} lost frames",
        report.lost_frames.total
    );
    eprintln!(
        "late reply over veth: {} cycles, {} lost frames",
        report.cycles, report.lost_frames.total
    );
}
