//! The EtherCAT executor: streams a planned [`Trajectory`](tpj_core::Trajectory) to CiA-402
//! servo drives in cyclic synchronous position mode (CSP) over ethercrab, watches every
//! drive and stops safely on any fault.
//!
//! Flow: [`Executor::open`] opens the bus on a network interface (`raw_link`), or
//! [`Executor::open_on`] on any [`Link`](tpj_fieldbus::Link) (the emulated drives of
//! `tpj-emulator`, for one), configures every drive in PRE-OP by SDO (`bus`:
//! CSP, PDO mapping read back into a `pdo_layout`, interpolation period, SYNC0), brings
//! the bus to OP and starts the cyclic thread (`cyclic`), which exchanges one frame per
//! servo period until close; [`Executor::execute`] hands it an `execution` that checks
//! the start position (`start_check`), enables the drives (`cia402_control`), streams
//! the trajectory, holds the end for the settle time and disables them again, stopping
//! along the path (`stop_ramp`) or by quick stop when something goes wrong, and returns
//! an [`ExecReport`] with the cycle `timing`; [`Executor::stop`] may be called from any
//! thread; dropping the executor (or `close`) takes the bus back to INIT. The module
//! documentation of each of these private modules details its part (the stop design is
//! in `execution`, the ethercrab timeouts in `bus`, the allocation-free loop in
//! `cyclic`). A host that steps a [`Cycle`] on a bus of its own can have tpj's bring-up
//! without the cyclic thread: [`Master`] (`master`) leaves the process image to it.

mod bus;
mod cia402_control;
pub mod config;
mod cycle;
mod cyclic;
mod drive;
pub mod error;
mod execution;
mod executor;
pub mod fault_window;
mod link;
mod master;
mod pdo_layout;
mod raw_link;
mod realtime;
pub mod report;
mod start_check;
mod stop_ramp;
pub mod stop_reason;
#[cfg(test)]
mod test_trajectory;
mod timing;

pub use config::{ExecutorConfig, JointDrive};
pub use cycle::{Cycle, CycleState, CycleStop};
pub use drive::{DriveId, DriveInfo, ObjectAddress};
pub use error::{Error, Result, SdoAccess};
pub use execution::{DriveCommand, DriveFeedback, ExecutionPhase};
pub use executor::Executor;
pub use fault_window::FaultSummary;
pub use master::{DriveImage, Master};
pub use realtime::{DEFAULT_PRIORITY as DEFAULT_REALTIME_PRIORITY, fifo_priority, pin_to_cpu};
pub use report::{DriveFault, ExecReport, JointSample, Recording};
pub use stop_reason::StopReason;
