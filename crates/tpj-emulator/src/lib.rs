//! Emulated EtherCAT: SubDevice controllers that answer real EtherCAT frames, each with a
//! CiA-402 servo drive behind it, for dry runs without hardware and for the tests.
//!
//! - [`bus::EmulatedBus`] is the ring: one `esc` per device, processing Ethernet frames
//!   in place (`frame`), with faults from a `sim:` interface name ([`faults::SimSpec`]).
//! - Each ESC has the registers of `registers`, an SII EEPROM (`sii`), the AL state
//!   machine (`al`), a mailbox (`mailbox`) with a CoE SDO server (`coe`) and
//!   distributed clocks (`dc`); behind it an [`application::Application`]: the
//!   [`servo::Servo`] (with `object_dictionary`, `pdo_mapping`, `servo_model` and
//!   `servo_state`), or the [`io_device::IoDevice`].
//! - The bus is reached through [`in_process::run`] (ethercrab's PDU loop in a thread of
//!   this process) or [`raw_socket::serve`] (a real network interface).

mod al;
pub mod application;
pub mod bus;
mod coe;
mod dc;
mod esc;
pub mod faults;
mod frame;
pub mod in_process;
pub mod io_device;
mod mailbox;
mod object_dictionary;
mod pdo_mapping;
pub mod raw_socket;
mod registers;
pub mod servo;
mod servo_model;
mod servo_state;
mod sii;

pub use bus::EmulatedBus;
pub use faults::{BusFaults, ServoFaults, SimSpec, SpecError};
pub use in_process::SimLink;
