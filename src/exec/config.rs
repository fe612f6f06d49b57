//! What the executor needs to know about the bus, the drives and the joints. All values
//! are checked by [`ExecutorConfig::validate`] before the bus is touched; every error
//! names the field (and joint).

/// How one joint maps onto one CiA-402 drive.
#[derive(Debug, Clone, PartialEq)]
pub struct JointDrive {
    /// Index of the drive among the bus's CiA-402 drives, in bus order.
    pub drive: usize,
    /// Encoder counts per radian of joint motion (per metre for a prismatic joint), gear
    /// ratio included; finite and > 0. Also scales velocity (counts/s, 0x606C).
    pub counts_per_unit: f64,
    /// Drive position (counts) at joint position 0.
    pub offset_counts: i64,
    /// +1 when the drive counts up as the joint moves positive, -1 otherwise.
    pub direction: i8,
    /// Largest |actual - commanded| joint position while streaming, rad (m); > 0.
    pub following_error_limit: f64,
    /// Joint torque per unit of 0x6077 (torque actual, per mille of rated torque), N·m;
    /// finite and > 0.
    pub torque_per_unit: f64,
}

/// Encoder resolution the default [`JointDrive`] assumes: 2^20 counts per revolution,
/// direct drive (the emulated drives use it too).
pub const DEFAULT_COUNTS_PER_RAD: f64 = 1_048_576.0 / std::f64::consts::TAU;

impl Default for JointDrive {
    fn default() -> Self {
        JointDrive {
            drive: 0,
            counts_per_unit: DEFAULT_COUNTS_PER_RAD,
            offset_counts: 0,
            direction: 1,
            following_error_limit: 0.05,
            torque_per_unit: 0.001,
        }
    }
}

/// Executor settings. `Default` gives a 1 ms cycle and the defaults documented per field.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecutorConfig {
    /// Servo period, ns; default 1_000_000 (1 ms). Written to 0x60C2 and SYNC0.
    pub cycle_period_ns: u64,
    /// One entry per joint, in joint order. Empty: joint i is drive i with the default
    /// [`JointDrive`] (and the bus must have exactly as many drives as the trajectory has
    /// joints).
    pub joints: Vec<JointDrive>,
    /// Largest |actual - start| joint position accepted before the first cycle, rad (m);
    /// default 0.01. Beyond it `execute` refuses to move (`StopReason::StartMismatch`).
    pub start_tolerance: f64,
    /// Time the final position is held after the last sample while feedback is still
    /// recorded, s; default 0.5.
    pub settle_time: f64,
    /// Consecutive cycles without any returned frame after which the link counts as lost;
    /// default 20.
    pub link_loss_cycles: u32,
    /// Lost (or wrong working counter) frames tolerated per execution; one more stops it;
    /// default 10.
    pub lost_frame_budget: u32,
    /// Overrun cycles tolerated per execution; one more stops it; default 10.
    pub overrun_budget: u32,
    /// Time allowed for each CiA-402 state transition and for each AL state change, s;
    /// default 1.0.
    pub state_timeout: f64,
    /// Duration of the jerk-limited stop ramp along the path, s; default 0.2.
    pub stop_ramp_time: f64,
    /// Try a fault reset (controlword bit 7) when a drive is found in Fault before
    /// enabling; default true.
    pub fault_reset: bool,
    /// Use distributed clocks (SYNC0 at the cycle period) on drives that support them;
    /// default true.
    pub distributed_clocks: bool,
    /// SCHED_FIFO priority of the cyclic thread, 1..=99, or 0 for the default scheduler;
    /// default 0. Degrades with a warning when the process may not use it.
    pub realtime_priority: i32,
    /// CPU the cyclic thread is pinned to, or -1 for none; default -1.
    pub cpu: i32,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` before the first cycle; default false.
    pub lock_memory: bool,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            cycle_period_ns: 1_000_000,
            joints: Vec::new(),
            start_tolerance: 0.01,
            settle_time: 0.5,
            link_loss_cycles: 20,
            lost_frame_budget: 10,
            overrun_budget: 10,
            state_timeout: 1.0,
            stop_ramp_time: 0.2,
            fault_reset: true,
            distributed_clocks: true,
            realtime_priority: 0,
            cpu: -1,
            lock_memory: false,
        }
    }
}
