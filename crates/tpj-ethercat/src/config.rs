//! What the executor needs to know about the bus, the drives and the joints. All values
//! are checked by [`ExecutorConfig::validate`] before the bus is touched; every error
//! names the field (and joint). [`JointDrive`] also converts between joint units and
//! drive units (counts, counts/s, per mille of rated torque).

use crate::error::{Error, Result};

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

/// Longest fault window, in cycles (its counts are kept per cycle).
const MAX_FAULT_WINDOW_CYCLES: f64 = 1e6;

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
    /// Gaps of fresh feedback (runs of cycles whose frame was lost, late, or back with a
    /// wrong working counter) tolerated beginning within any `fault_window`; one more stops
    /// the motion; default 10. A frame not back when the next cycle starts is given up
    /// (and a new one sent).
    pub lost_frame_budget: u32,
    /// Consecutive cycles without fresh feedback tolerated; one more stops the motion;
    /// default 50: half a typical drive's SyncManager watchdog (100 ms).
    pub lost_frame_run: u32,
    /// Runs of overruns tolerated beginning within any `fault_window`; one more stops the
    /// motion; default 10.
    pub overrun_budget: u32,
    /// Consecutive overruns tolerated (a cycle that started k periods late counts k); one
    /// more stops the motion; default 50, as `lost_frame_run`.
    pub overrun_run: u32,
    /// The window of `lost_frame_budget` and `overrun_budget`, s; default 0.1 (the
    /// SyncManager watchdog time most drives default to); from one cycle to a million.
    pub fault_window: f64,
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
    /// SCHED_FIFO priority of the cyclic thread and of the thread that moves its frames,
    /// 1..=99, or 0 for the default scheduler; default
    /// [`crate::DEFAULT_REALTIME_PRIORITY`] (80). Degrades with one warning line when
    /// the process may not use it.
    pub realtime_priority: i32,
    /// CPU the cyclic thread is pinned to (below `CPU_SETSIZE`, 1024), or -1 for none;
    /// default -1. Degrades with a warning when the process may not use it.
    pub cpu: i32,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` before the first cycle (the whole process's
    /// memory stays resident); default true. Degrades with the same warning line.
    pub lock_memory: bool,
    /// Lateness of a cycle's start beyond its deadline that counts as an overrun, ns;
    /// default 500_000 (half the default period); > 0.
    pub overrun_threshold_ns: u64,
    /// Time over which the difference between the actual position and the trajectory's
    /// start (at most `start_tolerance`) is blended out of the commands, s; default 0.1.
    /// 0 takes the difference up in the first cycle.
    pub start_blend_time: f64,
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
            lost_frame_run: 50,
            overrun_budget: 10,
            overrun_run: 50,
            fault_window: 0.1,
            state_timeout: 1.0,
            stop_ramp_time: 0.2,
            fault_reset: true,
            distributed_clocks: true,
            realtime_priority: crate::realtime::DEFAULT_PRIORITY,
            cpu: -1,
            lock_memory: true,
            overrun_threshold_ns: 500_000,
            start_blend_time: 0.1,
        }
    }
}

impl JointDrive {
    /// Drive position (counts, 0x607A/0x6064) of joint position `q` (rad or m), rounded
    /// and saturated to the INTEGER32 range.
    pub fn position_to_counts(&self, q: f64) -> i32 {
        let counts =
            self.offset_counts as f64 + f64::from(self.direction) * self.counts_per_unit * q;
        saturate_i32(counts.round())
    }

    /// Joint position (rad or m) of drive position `counts`.
    pub fn counts_to_position(&self, counts: i32) -> f64 {
        (f64::from(counts) - self.offset_counts as f64) / self.counts_per_unit
            * f64::from(self.direction)
    }

    /// Drive velocity (counts/s, 0x60B1) of joint velocity `qd`, saturated to INTEGER32.
    pub fn velocity_to_counts(&self, qd: f64) -> i32 {
        saturate_i32((f64::from(self.direction) * self.counts_per_unit * qd).round())
    }

    /// Joint velocity of drive velocity `counts` (counts/s, 0x606C).
    pub fn counts_to_velocity(&self, counts: i32) -> f64 {
        f64::from(counts) / self.counts_per_unit * f64::from(self.direction)
    }

    /// Drive torque (per mille of rated torque, 0x60B2) of joint torque `tau`, saturated
    /// to INTEGER16.
    pub fn torque_to_units(&self, tau: f64) -> i16 {
        let units = (f64::from(self.direction) * tau / self.torque_per_unit).round();
        units.clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16
    }

    /// Joint torque of drive torque `units` (per mille of rated torque, 0x6077).
    pub fn units_to_torque(&self, units: i16) -> f64 {
        f64::from(units) * self.torque_per_unit * f64::from(self.direction)
    }
}

/// `x` (already rounded) clamped to the INTEGER32 range; NaN gives 0.
fn saturate_i32(x: f64) -> i32 {
    if x.is_nan() {
        0
    } else {
        x.clamp(f64::from(i32::MIN), f64::from(i32::MAX)) as i32
    }
}

impl ExecutorConfig {
    /// Checks every field. With `dof` (the trajectory's joint count) also checks that an
    /// explicit joint map has one entry per joint. Errors are
    /// [`Error::Core`] around an `InvalidArgument` naming the field, e.g.
    /// `joints[2].counts_per_unit`.
    pub fn validate(&self, dof: Option<usize>) -> Result<()> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("is {v}; it must be finite and > 0"),
                ))
            }
        };
        let non_negative = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::invalid(
                    name,
                    format!("is {v}; it must be finite and >= 0"),
                ))
            }
        };
        // SYNC0 and ethercrab's DC configuration take the period as u32 nanoseconds.
        if self.cycle_period_ns < 100_000 || self.cycle_period_ns > u64::from(u32::MAX) {
            return Err(Error::invalid(
                "cycle_period_ns",
                format!(
                    "is {}; it must be in [100000, {}] (0.1 ms to 4.29 s)",
                    self.cycle_period_ns,
                    u32::MAX
                ),
            ));
        }
        positive("start_tolerance", self.start_tolerance)?;
        non_negative("settle_time", self.settle_time)?;
        positive("state_timeout", self.state_timeout)?;
        positive("stop_ramp_time", self.stop_ramp_time)?;
        non_negative("start_blend_time", self.start_blend_time)?;
        let window_cycles = self.fault_window / self.period();
        if !(window_cycles.is_finite() && (1.0..=MAX_FAULT_WINDOW_CYCLES).contains(&window_cycles))
        {
            return Err(Error::invalid(
                "fault_window",
                format!(
                    "is {} s; it must be between one cycle period ({} s) and \
                     {MAX_FAULT_WINDOW_CYCLES:e} of them",
                    self.fault_window,
                    self.period()
                ),
            ));
        }
        if self.link_loss_cycles == 0 {
            return Err(Error::invalid("link_loss_cycles", "is 0; it must be >= 1"));
        }
        if self.overrun_threshold_ns == 0 {
            return Err(Error::invalid(
                "overrun_threshold_ns",
                "is 0; it must be > 0",
            ));
        }
        if !(0..=99).contains(&self.realtime_priority) {
            return Err(Error::invalid(
                "realtime_priority",
                format!(
                    "is {}; it must be 0 (none) or 1..=99",
                    self.realtime_priority
                ),
            ));
        }
        // A CPU at or beyond CPU_SETSIZE cannot be in an affinity mask on any machine.
        if self.cpu < -1 || self.cpu >= libc::CPU_SETSIZE {
            return Err(Error::invalid(
                "cpu",
                format!(
                    "is {}; it must be -1 (none) or a CPU number below {}",
                    self.cpu,
                    libc::CPU_SETSIZE
                ),
            ));
        }
        self.validate_joints(dof, positive)
    }

    /// The joint map's part of [`ExecutorConfig::validate`].
    fn validate_joints(
        &self,
        dof: Option<usize>,
        positive: impl Fn(&str, f64) -> Result<()>,
    ) -> Result<()> {
        for (i, j) in self.joints.iter().enumerate() {
            positive(&format!("joints[{i}].counts_per_unit"), j.counts_per_unit)?;
            positive(
                &format!("joints[{i}].following_error_limit"),
                j.following_error_limit,
            )?;
            positive(&format!("joints[{i}].torque_per_unit"), j.torque_per_unit)?;
            if j.direction != 1 && j.direction != -1 {
                return Err(Error::invalid(
                    format!("joints[{i}].direction"),
                    format!("is {}; it must be +1 or -1", j.direction),
                ));
            }
            if let Some(k) = self.joints[..i].iter().position(|o| o.drive == j.drive) {
                return Err(Error::invalid(
                    format!("joints[{i}].drive"),
                    format!("is {}, the drive of joints[{k}] too", j.drive),
                ));
            }
        }
        match dof {
            Some(dof) if !self.joints.is_empty() && self.joints.len() != dof => {
                Err(Error::invalid(
                    "joints",
                    format!(
                        "has {} entries but the trajectory has {dof} joints",
                        self.joints.len()
                    ),
                ))
            }
            _ => Ok(()),
        }
    }

    /// The joint map for a trajectory of `dof` joints: the explicit one, or joint i on
    /// drive i with the default settings.
    pub fn joint_map(&self, dof: usize) -> Vec<JointDrive> {
        if self.joints.is_empty() {
            (0..dof)
                .map(|drive| JointDrive {
                    drive,
                    ..JointDrive::default()
                })
                .collect()
        } else {
            self.joints.clone()
        }
    }

    /// The servo period, s.
    pub fn period(&self) -> f64 {
        self.cycle_period_ns as f64 * 1e-9
    }

    /// `seconds` as a whole number of cycles, rounded up (at least 1).
    pub fn cycles(&self, seconds: f64) -> u64 {
        ((seconds / self.period()).ceil() as u64).max(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scaling_round_trips_with_direction_and_offset() {
        let j = JointDrive {
            counts_per_unit: 1000.0,
            offset_counts: -500,
            direction: -1,
            torque_per_unit: 0.5,
            ..JointDrive::default()
        };
        assert_eq!(j.position_to_counts(1.0), -1500);
        assert_eq!(j.counts_to_position(-1500), 1.0);
        assert_eq!(j.velocity_to_counts(2.0), -2000);
        assert_eq!(j.counts_to_velocity(-2000), 2.0);
        assert_eq!(j.torque_to_units(10.0), -20);
        assert_eq!(j.units_to_torque(-20), 10.0);
        assert_eq!(j.position_to_counts(1e12), i32::MIN);
        assert_eq!(j.torque_to_units(1e9), i16::MIN);
    }

    #[test]
    fn validate_names_the_field_and_joint() {
        let mut c = ExecutorConfig {
            joints: vec![JointDrive::default(); 3],
            ..ExecutorConfig::default()
        };
        for (i, j) in c.joints.iter_mut().enumerate() {
            j.drive = i;
        }
        assert!(c.validate(Some(3)).is_ok());
        c.joints[2].counts_per_unit = 0.0;
        let e = c.validate(None).unwrap_err().to_string();
        assert!(e.contains("joints[2].counts_per_unit"), "{e}");
        c.joints[2].counts_per_unit = 1.0;
        c.joints[1].drive = 0;
        let e = c.validate(None).unwrap_err().to_string();
        assert!(e.contains("joints[1].drive"), "{e}");
        c.joints[1].drive = 1;
        let e = c.validate(Some(4)).unwrap_err().to_string();
        assert!(e.contains("joints") && e.contains('4'), "{e}");
        c.cycle_period_ns = 10;
        let e = c.validate(None).unwrap_err().to_string();
        assert!(e.contains("cycle_period_ns"), "{e}");
        c.cycle_period_ns = 1_000_000;
        c.cpu = 1024;
        let e = c.validate(None).unwrap_err().to_string();
        assert!(e.contains("`cpu`") && e.contains("below 1024"), "{e}");
    }
}
