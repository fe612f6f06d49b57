//! Faults the emulated bus and drives can inject, chosen in the interface name:
//! `sim:N` is N healthy drives; options follow after `?`, separated by `&`
//! (the syntax is documented on [`SimSpec::parse`]).

/// Faults of the bus itself (the emulated cable and ESCs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BusFaults {
    /// Drop the returning frame of every `drop_every`-th process-data cycle (counted from
    /// the first cycle in OP), starting at cycle `drop_from`; 0 = never.
    pub drop_every: u64,
    /// First process-data cycle at which `drop_every` applies.
    pub drop_from: u64,
    /// From this process-data cycle on, no frame comes back at all (cable pulled).
    pub link_loss_at: Option<u64>,
}

/// Faults of one emulated servo drive.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ServoFaults {
    /// Enter Fault (statusword bit 3, error code `fault_code`) at this process-data cycle
    /// counted from the first cycle in Operation enabled.
    pub fault_at: Option<u64>,
    /// Error code (0x603F) of the injected fault; 0 means 0x7500 (communication).
    pub fault_code: u16,
    /// Never leave Switch-on disabled, whatever the controlword says.
    pub stuck_switch_on_disabled: bool,
    /// Start with the motor this many radians away from 0 (position offset at start).
    pub start_offset_rad: f64,
    /// Refuse PDO remapping (fixed mapping, SDO abort on 0x1C12/0x1C13/0x16xx/0x1Axx writes).
    pub fixed_mapping: bool,
    /// The object dictionary has no 0x6077 (torque actual).
    pub no_torque_actual: bool,
    /// The object dictionary has no 0x603F (error code).
    pub no_error_code: bool,
}

/// A parsed `sim:` interface name: how many drives and which faults.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimSpec {
    /// Number of emulated CiA-402 drives on the bus, 1..=64.
    pub drives: usize,
    /// Bus-level faults.
    pub bus: BusFaults,
    /// One entry per drive.
    pub servos: Vec<ServoFaults>,
}
