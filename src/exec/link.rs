//! The link between ethercrab's frame queue and the wire: a network interface opened as a
//! raw socket (`raw_link`), or the in-process emulator (`sim:N...`). Either runs on its
//! own scoped thread of the bus thread, at the cyclic thread's real-time priority
//! (frames must not wait for a lower-priority thread), survives replies that come too
//! late, and ends when the MainDevice is released.

use std::thread::Scope;

use ethercrab::{PduRx, PduTx};

use super::cyclic::fifo_priority;
use super::emulator::{EmulatedBus, SimSpec, in_process};
use super::raw_link::RawLink;
use crate::error::{Error, Result};

/// Where the frames go.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkSpec {
    /// A network interface by name.
    Raw(String),
    /// The emulated bus a `sim:` name describes, and the name.
    Sim(String, SimSpec),
}

impl LinkSpec {
    /// The link an interface name stands for.
    pub fn parse(interface: &str) -> Result<LinkSpec> {
        if interface.is_empty() {
            return Err(Error::invalid("interface", "is empty"));
        }
        if interface.starts_with("sim:") {
            return Ok(LinkSpec::Sim(
                interface.to_string(),
                SimSpec::parse(interface)?,
            ));
        }
        Ok(LinkSpec::Raw(interface.to_string()))
    }

    /// The interface name, for messages.
    pub fn name(&self) -> &str {
        match self {
            LinkSpec::Raw(name) | LinkSpec::Sim(name, _) => name,
        }
    }

    /// Starts moving frames between `tx`/`rx` and the link on a thread of `scope`, under
    /// SCHED_FIFO at `realtime_priority` when it is > 0 (a warning on stderr when not
    /// permitted).
    pub fn spawn<'scope, 'env>(
        &self,
        scope: &'scope Scope<'scope, 'env>,
        tx: PduTx<'env>,
        rx: PduRx<'env>,
        realtime_priority: i32,
    ) -> Result<()> {
        let prioritise = move || {
            if let Err(w) = fifo_priority(realtime_priority) {
                eprintln!("tpj: link thread: {w}; continuing without it");
            }
        };
        match self {
            LinkSpec::Raw(name) => {
                let link = RawLink::open(name)?;
                spawn_named(scope, move || {
                    prioritise();
                    link.run(tx, rx);
                })
            }
            LinkSpec::Sim(_, spec) => {
                let mut bus = EmulatedBus::from_spec(spec);
                spawn_named(scope, move || {
                    prioritise();
                    in_process::run(&mut bus, tx, rx);
                })
            }
        }
    }
}

fn spawn_named<'scope, 'env>(
    scope: &'scope Scope<'scope, 'env>,
    f: impl FnOnce() + Send + 'scope,
) -> Result<()> {
    std::thread::Builder::new()
        .name("tpj-ethercat-link".to_string())
        .spawn_scoped(scope, f)
        .map(drop)
        .map_err(|e| Error::EtherCat(format!("starting the link thread: {e}")))
}
