//! What an EtherCAT MainDevice and its CiA 402 drives both speak, shared by tpj's
//! executor and its emulated drives so that neither imports the other: the CiA 402 state
//! machine words ([`cia402`]), the CoE object indices of a CSP drive ([`objects`]), the
//! raw packet socket that carries EtherCAT frames on a network interface
//! ([`packet_socket`]) and the [`Link`] that moves a MainDevice's frames to a bus.

pub mod cia402;
mod link;
pub mod objects;
pub mod packet_socket;

pub use link::Link;
pub use packet_socket::{ETHERTYPE, InterfaceError, PacketSocket};
