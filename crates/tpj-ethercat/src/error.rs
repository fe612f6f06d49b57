//! The executor's error: what went wrong opening, configuring or running the bus, with
//! the drive and the object it is about as fields. How an execution *ended* (a stop, a
//! fault, a lost link while moving) is not an error but the report's
//! [`StopReason`](crate::StopReason).

use tpj_fieldbus::InterfaceError;

use crate::drive::{DriveId, ObjectAddress};

/// Everything that can go wrong in the executor.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A malformed configuration or trajectory (`InvalidArgument` naming the field), or
    /// any other error of the planner's types.
    #[error(transparent)]
    Core(#[from] tpj_core::Error),

    /// The network interface cannot carry EtherCAT frames.
    #[error("EtherCAT: {0}")]
    Interface(#[from] InterfaceError),

    /// An SDO access a drive refused or did not answer in time.
    #[error("EtherCAT: {drive}: SDO {access} of {object}: {detail}")]
    Sdo {
        drive: DriveId,
        object: ObjectAddress,
        access: SdoAccess,
        detail: String,
    },

    /// A drive whose PDO mapping or process image the executor cannot stream to
    /// (`object`: the mapping object or mandatory entry concerned, where there is one).
    #[error("EtherCAT: {drive}: {detail}")]
    Drive {
        drive: DriveId,
        object: Option<u16>,
        detail: String,
    },

    /// A joint mapped onto a drive the bus does not have.
    #[error(
        "EtherCAT: joints[{joint}] is on drive {drive} but the bus has {drives} CiA-402 drives"
    )]
    NoSuchDrive {
        joint: usize,
        drive: usize,
        drives: usize,
    },

    /// The trajectory's joints and the bus's drives do not match one to one and no
    /// mapping was given.
    #[error(
        "EtherCAT: the bus has {drives} CiA-402 drives but the trajectory has {joints} joints \
         (give config.joints to map joints onto drives)"
    )]
    DriveCount { drives: usize, joints: usize },

    /// No frame came back for `cycles` servo cycles.
    #[error("EtherCAT: the link is down: no frame came back for {cycles} cycles")]
    LinkDown { cycles: u64 },

    /// A step of the bus as a whole failed: bring-up (no SubDevice, no CSP drive, a
    /// state not reached), the threads that run it, or taking it down.
    #[error("EtherCAT: {detail}")]
    Bus { detail: String },

    /// The executor is already executing a trajectory (from another thread).
    #[error("busy: another execute is running on this executor")]
    Busy,
}

/// Which way an SDO access went.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SdoAccess {
    Read,
    Write,
}

impl std::fmt::Display for SdoAccess {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SdoAccess::Read => "read",
            SdoAccess::Write => "write",
        })
    }
}

impl Error {
    /// [`Error::Bus`] with `detail`.
    pub(crate) fn bus(detail: impl Into<String>) -> Self {
        Error::Bus {
            detail: detail.into(),
        }
    }

    /// [`Error::Core`] around an `InvalidArgument` naming `name`.
    pub(crate) fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Core(tpj_core::Error::invalid(name, reason))
    }
}

/// `Result` with the executor's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
