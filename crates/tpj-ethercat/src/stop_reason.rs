//! Why an execution ended: every way out of the cyclic loop has its own reason, and
//! every reason but `Completed` its own C status.

/// Why [`Executor::execute`](super::Executor::execute) ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The whole trajectory was streamed and the settle time held.
    Completed,
    /// `stop` was called from another thread.
    StopRequested,
    /// A drive reported a fault (statusword bit 3, error code 0x603F).
    DriveFault,
    /// The link went down: no frame came back for the configured number of cycles.
    LinkLost,
    /// More frames were lost than the lost-frame budget allows.
    LostFrames,
    /// A joint's actual position differed from its command by more than its limit.
    FollowingError,
    /// More cycles overran their deadline than the overrun budget allows.
    Overrun,
    /// A drive did not reach the requested CiA-402 state in time.
    DriveState,
    /// Before the first cycle, a joint's actual position differed from the trajectory's
    /// start by more than the start tolerance; nothing was moved.
    StartMismatch,
}
