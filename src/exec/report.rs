//! What an execution hands back: cycle timing, lost frames, why it stopped, the first
//! drive fault and, when asked for, the per-cycle record of every joint.

use super::StopReason;

/// The first fault a drive reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DriveFault {
    /// Drive index among the bus's CiA-402 drives, in bus order.
    pub drive: usize,
    /// Statusword (0x6041) when the fault was seen.
    pub statusword: u16,
    /// Error code (0x603F), or `None` when the drive does not map it.
    pub error_code: Option<u16>,
}

/// Per-cycle commanded and actual joint values, joint-major within a cycle:
/// `actual_position[cycle * dof + joint]`. Buffers are allocated before the first cycle
/// (`Recording::with_capacity`); cycles beyond the capacity are not recorded.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Recording {
    /// Number of joints per cycle.
    pub dof: usize,
    /// Cycles recorded.
    pub cycles: usize,
    /// Time of each recorded cycle since the first streamed sample, s.
    pub time: Vec<f64>,
    /// Commanded joint position, rad (m).
    pub commanded_position: Vec<f64>,
    /// Commanded joint velocity, rad/s (m/s).
    pub commanded_velocity: Vec<f64>,
    /// Commanded joint torque (RNEA of the sample), N·m (N).
    pub commanded_torque: Vec<f64>,
    /// Actual joint position (0x6064), rad (m).
    pub actual_position: Vec<f64>,
    /// Actual joint velocity (0x606C), rad/s (m/s); NaN when the drive does not map it.
    pub actual_velocity: Vec<f64>,
    /// Actual joint torque (0x6077), N·m (N); NaN when the drive does not map it.
    pub actual_torque: Vec<f64>,
}

/// The result of one execution.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecReport {
    /// Cycles run, from the first streamed sample to the end of the settle time or stop.
    pub cycles: u64,
    /// Mean measured cycle period, ns.
    pub period_mean_ns: f64,
    /// Largest measured cycle period, ns.
    pub period_max_ns: f64,
    /// 99th percentile of |period - nominal|, ns.
    pub jitter_p99_ns: f64,
    /// Largest |period - nominal|, ns.
    pub jitter_max_ns: f64,
    /// Mean CPU time per cycle spent in tpj's own code (sampling, scaling, checks), ns.
    pub work_mean_ns: f64,
    /// Largest CPU time of one cycle in tpj's own code, ns.
    pub work_max_ns: f64,
    /// Cycles that missed their deadline.
    pub overruns: u64,
    /// Frames lost or returned with a wrong working counter.
    pub lost_frames: u64,
    /// Largest |actual - commanded| joint position seen, rad (m), and its joint.
    pub max_following_error: (f64, usize),
    /// Why the execution ended.
    pub stop_reason: StopReason,
    /// The first fault a drive reported, if any.
    pub first_fault: Option<DriveFault>,
    /// What happened, in words (names drive, joint, object or limit when not `Completed`).
    pub detail: String,
    /// The per-cycle record, when one was asked for.
    pub recording: Option<Recording>,
}
