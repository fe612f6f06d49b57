//! The executor's C face in a build without the `ethercat` feature (the planner-only
//! library): every call that needs the executor fails with `TPJ_ERR_UNSUPPORTED`.

use tpj_core::{Error, Trajectory};

use super::{TpjExecReport, TpjExecutorConfig, TpjJointDrive};
use crate::TpjStatus;
use crate::boundary::Failure;

/// No executor can be opened in this build.
pub(super) enum Executor {}

fn unsupported() -> Failure {
    Error::Unsupported {
        option: "ethercat",
        detail: "this build of tpj has no EtherCAT executor (the `ethercat` feature)".into(),
    }
    .into()
}

pub(super) fn default_config() -> Result<TpjExecutorConfig, Failure> {
    Err(unsupported())
}

pub(super) fn default_joint(_: u32) -> Result<TpjJointDrive, Failure> {
    Err(unsupported())
}

/// # Safety
/// Nothing is read.
pub(super) unsafe fn open(_: &str, _: Option<&TpjExecutorConfig>) -> Result<Executor, Failure> {
    Err(unsupported())
}

/// # Safety
/// Nothing is written.
pub(super) unsafe fn execute(
    executor: &Executor,
    _: &Trajectory,
    _: &mut TpjExecReport,
) -> Result<TpjStatus, Failure> {
    match *executor {}
}

pub(super) fn stop(executor: &Executor) {
    match *executor {}
}

/// No cycle can be made in this build.
pub(super) enum Cycle {}
pub(super) enum CycleStop {}

pub(super) unsafe fn cycle_new(
    _: &Trajectory,
    _: Option<&TpjExecutorConfig>,
    _: usize,
) -> Result<(Cycle, CycleStop), Failure> {
    Err(unsupported())
}

pub(super) fn cycle_step(
    cycle: &mut Cycle,
    _: Option<&[super::cycle::TpjDriveFeedback]>,
    _: u32,
    _: &mut [super::cycle::TpjDriveCommand],
) -> super::cycle::TpjCycleState {
    match *cycle {}
}

pub(super) fn cycle_stop(stop: &CycleStop) {
    match *stop {}
}

pub(super) fn cycle_report(cycle: &mut Cycle, _: &mut TpjExecReport) -> Result<TpjStatus, Failure> {
    match *cycle {}
}
