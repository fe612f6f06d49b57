//! What an execution hands back: cycle timing, lost frames, why it stopped, the first
//! drive fault and, when asked for, the per-cycle record of every joint.

use super::StopReason;
use super::fault_window::FaultSummary;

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
    /// Trajectory time of each recorded cycle's command, s: one period per command sent
    /// since the first streamed sample (a cycle without a frame repeats the time).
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

/// One joint's values in one recorded cycle (units as in [`Recording`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointSample {
    pub commanded_position: f64,
    pub commanded_velocity: f64,
    pub commanded_torque: f64,
    pub actual_position: f64,
    pub actual_velocity: f64,
    pub actual_torque: f64,
}

impl Recording {
    /// An empty recording of `dof` joints with room for `cycles` cycles (the only
    /// allocation; [`Recording::push`] never allocates, and the memory is touched here),
    /// or `None` when that much memory is not available.
    pub fn with_capacity(dof: usize, cycles: usize) -> Option<Recording> {
        // Touching every page now keeps page faults out of the cycles that record.
        let buffer = |len: usize| {
            let mut v = Vec::new();
            v.try_reserve_exact(len).ok()?;
            v.resize(len, 0.0);
            v.clear();
            Some(v)
        };
        let per_joint = dof.checked_mul(cycles)?;
        Some(Recording {
            dof,
            cycles: 0,
            time: buffer(cycles)?,
            commanded_position: buffer(per_joint)?,
            commanded_velocity: buffer(per_joint)?,
            commanded_torque: buffer(per_joint)?,
            actual_position: buffer(per_joint)?,
            actual_velocity: buffer(per_joint)?,
            actual_torque: buffer(per_joint)?,
        })
    }

    /// Records one cycle at `time` (s) with one sample per joint; does nothing (returns
    /// false) once the capacity is reached or when `joints` is not `dof` long.
    pub fn push(&mut self, time: f64, joints: &[JointSample]) -> bool {
        let room = |v: &Vec<f64>, n: usize| v.capacity() - v.len() >= n;
        let per_joint = [
            &self.commanded_position,
            &self.commanded_velocity,
            &self.commanded_torque,
            &self.actual_position,
            &self.actual_velocity,
            &self.actual_torque,
        ];
        if joints.len() != self.dof
            || !room(&self.time, 1)
            || !per_joint.iter().all(|v| room(v, self.dof))
        {
            return false;
        }
        self.time.push(time);
        for j in joints {
            self.commanded_position.push(j.commanded_position);
            self.commanded_velocity.push(j.commanded_velocity);
            self.commanded_torque.push(j.commanded_torque);
            self.actual_position.push(j.actual_position);
            self.actual_velocity.push(j.actual_velocity);
            self.actual_torque.push(j.actual_torque);
        }
        self.cycles += 1;
        true
    }

    /// Joint `joint`'s values in recorded cycle `cycle`, if recorded.
    pub fn sample(&self, cycle: usize, joint: usize) -> Option<JointSample> {
        if cycle >= self.cycles || joint >= self.dof {
            return None;
        }
        let i = cycle * self.dof + joint;
        Some(JointSample {
            commanded_position: self.commanded_position[i],
            commanded_velocity: self.commanded_velocity[i],
            commanded_torque: self.commanded_torque[i],
            actual_position: self.actual_position[i],
            actual_velocity: self.actual_velocity[i],
            actual_torque: self.actual_torque[i],
        })
    }
}

/// The result of one execution.
#[derive(Debug, Clone, PartialEq)]
pub struct ExecReport {
    /// Cycles run from the first streamed sample until the drives were disabled (after
    /// the settle time or a stop); 0 when streaming never began.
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
    /// Overruns: in all, the longest run, the most in any fault window (a cycle that
    /// missed k deadlines counts k).
    pub overruns: FaultSummary,
    /// Cycles without fresh feedback (the frame lost, late, or back with a wrong working
    /// counter): in all, the longest run, the most in any fault window.
    pub lost_frames: FaultSummary,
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
    /// Every drive's statusword (0x6041, bus order) as last received when the execution
    /// ended: Switch-on disabled (or Fault) unless the link was lost.
    pub final_statuswords: Vec<u16>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recording_stops_at_its_capacity_without_growing() {
        let mut r = Recording::with_capacity(2, 3).unwrap();
        let s = JointSample {
            actual_position: 1.5,
            ..JointSample::default()
        };
        for i in 0..3 {
            assert!(r.push(f64::from(i), &[s, s]));
        }
        assert!(!r.push(3.0, &[s, s]));
        assert!(!Recording::with_capacity(2, 3).unwrap().push(0.0, &[s]));
        assert!(Recording::with_capacity(6, usize::MAX / 2).is_none());
        assert_eq!((r.cycles, r.time.len(), r.actual_position.len()), (3, 3, 6));
        assert_eq!(r.sample(2, 1).unwrap().actual_position, 1.5);
        assert_eq!(r.sample(3, 0), None);
    }
}
