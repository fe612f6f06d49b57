//! Runs the [`Link`] an executor was opened on: on its own scoped thread of the bus
//! thread, at the cyclic thread's real-time priority (frames must not wait for a
//! lower-priority thread) and with its stack touched first, until the MainDevice is
//! released.

use std::thread::Scope;

use ethercrab::{PduRx, PduTx};
use tpj_fieldbus::Link;

use crate::error::{Error, Result};
use crate::realtime::{fifo_priority, prefault_stack};

/// Starts `link` moving frames between `tx`/`rx` and its bus on a thread of `scope`,
/// under SCHED_FIFO at `realtime_priority` when it is > 0 and permitted.
pub fn spawn<'scope, 'env>(
    scope: &'scope Scope<'scope, 'env>,
    link: &'scope mut dyn Link,
    tx: PduTx<'env>,
    rx: PduRx<'env>,
    realtime_priority: i32,
) -> Result<()> {
    std::thread::Builder::new()
        .name("tpj-ethercat-link".to_string())
        .spawn_scoped(scope, move || {
            prefault_stack();
            // Refused for the same reason as the cyclic thread's, whose one warning line
            // says so for both.
            let _ = fifo_priority(realtime_priority);
            link.run(tx, rx);
        })
        .map(drop)
        .map_err(|e| Error::bus(format!("starting the link thread: {e}")))
}
