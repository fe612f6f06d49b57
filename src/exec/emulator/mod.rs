//! Emulated EtherCAT: SubDevice controllers that answer real EtherCAT frames, each with a
//! CiA-402 servo drive behind it, for dry runs without hardware and for the tests.

pub mod application;
pub mod faults;
pub mod servo;
