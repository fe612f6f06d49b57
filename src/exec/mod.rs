//! The EtherCAT executor: streams a planned [`Trajectory`](crate::Trajectory) to CiA-402
//! servo drives in cyclic synchronous position mode (CSP) over ethercrab, watches every
//! drive and stops safely on any fault.
//!
//! Flow: [`Executor::open`] opens the bus (a raw-socket interface, or `sim:N` for N
//! [`emulator`] drives in-process), configures every drive in PRE-OP by SDO, brings the
//! bus to OP and starts the cyclic thread; [`Executor::execute`] enables the drives,
//! streams one trajectory at the servo period, holds the end for the settle time and
//! disables them again, returning an [`ExecReport`]; [`Executor::stop`] may be called
//! from any thread; dropping the executor (or `close`) takes the bus back to INIT.

pub mod cia402;
pub mod config;
pub mod emulator;
pub mod objects;
pub mod report;
pub mod stop_reason;

pub use config::{ExecutorConfig, JointDrive};
pub use report::{DriveFault, ExecReport, Recording};
pub use stop_reason::StopReason;
