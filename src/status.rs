//! `TpjStatus`: the result code of every C function, and its mapping from [`Error`].

use tpj_core::Error;

/// Result of every tpj C function. `TPJ_OK` is 0; `TPJ_CLAMPED` is a success that
/// tells the caller its time was clamped into [0, T]; every other value is an error whose
/// message `tpj_last_error` returns.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TpjStatus {
    /// Success.
    TPJ_OK = 0,
    /// Success, but the requested time (or path parameter) was outside its domain, [0, T]
    /// (or [s_start, s_end]), and was clamped to it; the outputs are those at the bound.
    TPJ_CLAMPED = 1,
    /// A required pointer argument was NULL.
    TPJ_ERR_NULL_POINTER = 2,
    /// An argument is malformed: wrong length, NaN or inf, non-positive limit, ...
    TPJ_ERR_INVALID_ARGUMENT = 3,
    /// A file could not be read.
    TPJ_ERR_IO = 4,
    /// The URDF is malformed or describes no usable serial chain.
    TPJ_ERR_URDF = 5,
    /// A base or tip link name that the URDF does not contain.
    TPJ_ERR_UNKNOWN_LINK = 6,
    /// The path is malformed (repeated waypoints, non-increasing breakpoints, ...).
    TPJ_ERR_PATH = 7,
    /// No trajectory satisfies the limits; the message names grid point and joint.
    TPJ_ERR_INFEASIBLE = 8,
    /// The request is valid but not supported by this build (e.g. an unknown method).
    TPJ_ERR_UNSUPPORTED = 9,
    /// A numerical solver failed.
    TPJ_ERR_SOLVER = 10,
    /// A bug inside tpj was caught at the C boundary; the message says where.
    TPJ_ERR_PANIC = 11,
    /// The EtherCAT bus could not be opened or configured; the message names the drive
    /// and the object (or the interface).
    TPJ_ERR_ETHERCAT = 12,
    /// `tpj_execute` refused to move: a joint's actual position is farther from the
    /// trajectory's start than the start tolerance.
    TPJ_ERR_SAFETY = 13,
    /// The execution was stopped by `tpj_executor_stop`.
    TPJ_ERR_STOPPED = 14,
    /// A drive reported a fault; the report holds its statusword and error code.
    TPJ_ERR_DRIVE_FAULT = 15,
    /// The EtherCAT link was lost (no frame came back for too many cycles).
    TPJ_ERR_LINK_LOST = 16,
    /// More frames were lost than the lost-frame budget allows.
    TPJ_ERR_LOST_FRAMES = 17,
    /// A joint's following error exceeded its limit.
    TPJ_ERR_FOLLOWING_ERROR = 18,
    /// More cycles overran their deadline than the overrun budget allows.
    TPJ_ERR_OVERRUN = 19,
    /// A drive did not reach the requested CiA-402 state in time (e.g. stuck in
    /// Switch-on disabled).
    TPJ_ERR_DRIVE_STATE = 20,
    /// The executor is already executing a trajectory.
    TPJ_ERR_BUSY = 21,
}

impl TpjStatus {
    /// The enumerator's name as written in `tpj.h`, NUL-terminated.
    pub fn name(self) -> &'static std::ffi::CStr {
        match self {
            TpjStatus::TPJ_OK => c"TPJ_OK",
            TpjStatus::TPJ_CLAMPED => c"TPJ_CLAMPED",
            TpjStatus::TPJ_ERR_NULL_POINTER => c"TPJ_ERR_NULL_POINTER",
            TpjStatus::TPJ_ERR_INVALID_ARGUMENT => c"TPJ_ERR_INVALID_ARGUMENT",
            TpjStatus::TPJ_ERR_IO => c"TPJ_ERR_IO",
            TpjStatus::TPJ_ERR_URDF => c"TPJ_ERR_URDF",
            TpjStatus::TPJ_ERR_UNKNOWN_LINK => c"TPJ_ERR_UNKNOWN_LINK",
            TpjStatus::TPJ_ERR_PATH => c"TPJ_ERR_PATH",
            TpjStatus::TPJ_ERR_INFEASIBLE => c"TPJ_ERR_INFEASIBLE",
            TpjStatus::TPJ_ERR_UNSUPPORTED => c"TPJ_ERR_UNSUPPORTED",
            TpjStatus::TPJ_ERR_SOLVER => c"TPJ_ERR_SOLVER",
            TpjStatus::TPJ_ERR_PANIC => c"TPJ_ERR_PANIC",
            TpjStatus::TPJ_ERR_ETHERCAT => c"TPJ_ERR_ETHERCAT",
            TpjStatus::TPJ_ERR_SAFETY => c"TPJ_ERR_SAFETY",
            TpjStatus::TPJ_ERR_STOPPED => c"TPJ_ERR_STOPPED",
            TpjStatus::TPJ_ERR_DRIVE_FAULT => c"TPJ_ERR_DRIVE_FAULT",
            TpjStatus::TPJ_ERR_LINK_LOST => c"TPJ_ERR_LINK_LOST",
            TpjStatus::TPJ_ERR_LOST_FRAMES => c"TPJ_ERR_LOST_FRAMES",
            TpjStatus::TPJ_ERR_FOLLOWING_ERROR => c"TPJ_ERR_FOLLOWING_ERROR",
            TpjStatus::TPJ_ERR_OVERRUN => c"TPJ_ERR_OVERRUN",
            TpjStatus::TPJ_ERR_DRIVE_STATE => c"TPJ_ERR_DRIVE_STATE",
            TpjStatus::TPJ_ERR_BUSY => c"TPJ_ERR_BUSY",
        }
    }

    /// All values, in numeric order.
    const ALL: [TpjStatus; 22] = [
        TpjStatus::TPJ_OK,
        TpjStatus::TPJ_CLAMPED,
        TpjStatus::TPJ_ERR_NULL_POINTER,
        TpjStatus::TPJ_ERR_INVALID_ARGUMENT,
        TpjStatus::TPJ_ERR_IO,
        TpjStatus::TPJ_ERR_URDF,
        TpjStatus::TPJ_ERR_UNKNOWN_LINK,
        TpjStatus::TPJ_ERR_PATH,
        TpjStatus::TPJ_ERR_INFEASIBLE,
        TpjStatus::TPJ_ERR_UNSUPPORTED,
        TpjStatus::TPJ_ERR_SOLVER,
        TpjStatus::TPJ_ERR_PANIC,
        TpjStatus::TPJ_ERR_ETHERCAT,
        TpjStatus::TPJ_ERR_SAFETY,
        TpjStatus::TPJ_ERR_STOPPED,
        TpjStatus::TPJ_ERR_DRIVE_FAULT,
        TpjStatus::TPJ_ERR_LINK_LOST,
        TpjStatus::TPJ_ERR_LOST_FRAMES,
        TpjStatus::TPJ_ERR_FOLLOWING_ERROR,
        TpjStatus::TPJ_ERR_OVERRUN,
        TpjStatus::TPJ_ERR_DRIVE_STATE,
        TpjStatus::TPJ_ERR_BUSY,
    ];
}

impl From<&Error> for TpjStatus {
    fn from(e: &Error) -> Self {
        match e {
            Error::InvalidArgument { .. } => TpjStatus::TPJ_ERR_INVALID_ARGUMENT,
            Error::Io { .. } => TpjStatus::TPJ_ERR_IO,
            Error::Urdf { .. } => TpjStatus::TPJ_ERR_URDF,
            Error::UnknownLink { .. } => TpjStatus::TPJ_ERR_UNKNOWN_LINK,
            Error::Path { .. } | Error::PositionLimit { .. } => TpjStatus::TPJ_ERR_PATH,
            Error::Infeasible { .. } => TpjStatus::TPJ_ERR_INFEASIBLE,
            Error::Unsupported { .. } => TpjStatus::TPJ_ERR_UNSUPPORTED,
            Error::Solver { .. } => TpjStatus::TPJ_ERR_SOLVER,
        }
    }
}

#[cfg(feature = "ethercat")]
impl From<&tpj_ethercat::Error> for TpjStatus {
    fn from(e: &tpj_ethercat::Error) -> Self {
        use tpj_ethercat::Error;
        match e {
            Error::Core(e) => TpjStatus::from(e),
            Error::Busy => TpjStatus::TPJ_ERR_BUSY,
            Error::Interface(_)
            | Error::Sdo { .. }
            | Error::Drive { .. }
            | Error::NoSuchDrive { .. }
            | Error::DriveCount { .. }
            | Error::LinkDown { .. }
            | Error::Bus { .. } => TpjStatus::TPJ_ERR_ETHERCAT,
        }
    }
}

/// The name of a status value (e.g. `"TPJ_ERR_INFEASIBLE"`), or `"TPJ_UNKNOWN_STATUS"`
/// for a value that is not a `TpjStatus`. The string is static: never free it.
#[unsafe(no_mangle)]
pub extern "C" fn tpj_status_name(status: i32) -> *const std::ffi::c_char {
    TpjStatus::ALL
        .iter()
        .find(|s| **s as i32 == status)
        .map_or(c"TPJ_UNKNOWN_STATUS".as_ptr(), |s| s.name().as_ptr())
}

#[cfg(feature = "ethercat")]
impl From<tpj_ethercat::StopReason> for TpjStatus {
    fn from(reason: tpj_ethercat::StopReason) -> Self {
        use tpj_ethercat::StopReason;
        match reason {
            StopReason::Completed => TpjStatus::TPJ_OK,
            StopReason::StopRequested => TpjStatus::TPJ_ERR_STOPPED,
            StopReason::DriveFault => TpjStatus::TPJ_ERR_DRIVE_FAULT,
            StopReason::LinkLost => TpjStatus::TPJ_ERR_LINK_LOST,
            StopReason::LostFrames => TpjStatus::TPJ_ERR_LOST_FRAMES,
            StopReason::FollowingError => TpjStatus::TPJ_ERR_FOLLOWING_ERROR,
            StopReason::Overrun => TpjStatus::TPJ_ERR_OVERRUN,
            StopReason::DriveState => TpjStatus::TPJ_ERR_DRIVE_STATE,
            StopReason::StartMismatch => TpjStatus::TPJ_ERR_SAFETY,
        }
    }
}
