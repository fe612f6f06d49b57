//! Object dictionary indices both sides of the bus use: the CoE communication area
//! (ETG.1000.6) and the CiA-402 drive profile objects tpj maps (IEC 61800-7-201).

/// Device type (UNSIGNED32): device profile in the low word (402 = 0x0192 for a drive),
/// additional information in the high word (2: a servo drive).
pub const DEVICE_TYPE: u16 = 0x1000;
/// Device name (VISIBLE_STRING).
pub const DEVICE_NAME: u16 = 0x1008;
/// Hardware version (VISIBLE_STRING).
pub const HARDWARE_VERSION: u16 = 0x1009;
/// Software version (VISIBLE_STRING).
pub const SOFTWARE_VERSION: u16 = 0x100A;
/// Identity object: 1 vendor ID, 2 product code, 3 revision, 4 serial number.
pub const IDENTITY: u16 = 0x1018;
/// First RxPDO mapping object (0x1600..=0x17FF): subindex 0 count, 1.. entries
/// `index << 16 | sub_index << 8 | bit_length`.
pub const RXPDO_MAPPING: u16 = 0x1600;
/// First TxPDO mapping object (0x1A00..=0x1BFF), same layout as [`RXPDO_MAPPING`].
pub const TXPDO_MAPPING: u16 = 0x1A00;
/// Sync manager communication types (0x1C00): subindex n is SM n-1's type.
pub const SM_COMMUNICATION_TYPE: u16 = 0x1C00;
/// SM2 (outputs) PDO assignment: subindex 0 count, 1.. RxPDO mapping object indices.
pub const SM2_PDO_ASSIGNMENT: u16 = 0x1C12;
/// SM3 (inputs) PDO assignment: subindex 0 count, 1.. TxPDO mapping object indices.
pub const SM3_PDO_ASSIGNMENT: u16 = 0x1C13;

/// Error code (UNSIGNED16): the last fault's code, 0 when none.
pub const ERROR_CODE: u16 = 0x603F;
/// Controlword (UNSIGNED16).
pub const CONTROLWORD: u16 = 0x6040;
/// Statusword (UNSIGNED16).
pub const STATUSWORD: u16 = 0x6041;
/// Modes of operation (INTEGER8); 8 = cyclic synchronous position (CSP).
pub const MODES_OF_OPERATION: u16 = 0x6060;
/// Modes of operation display (INTEGER8).
pub const MODES_OF_OPERATION_DISPLAY: u16 = 0x6061;
/// Position actual value (INTEGER32), counts.
pub const POSITION_ACTUAL: u16 = 0x6064;
/// Velocity actual value (INTEGER32), counts/s.
pub const VELOCITY_ACTUAL: u16 = 0x606C;
/// Motor rated torque (UNSIGNED32), mN·m.
pub const MOTOR_RATED_TORQUE: u16 = 0x6076;
/// Torque actual value (INTEGER16), per mille of the rated torque.
pub const TORQUE_ACTUAL: u16 = 0x6077;
/// Target position (INTEGER32), counts.
pub const TARGET_POSITION: u16 = 0x607A;
/// Velocity offset (INTEGER32), counts/s: CSP velocity feed-forward.
pub const VELOCITY_OFFSET: u16 = 0x60B1;
/// Torque offset (INTEGER16), per mille of the rated torque: CSP torque feed-forward.
pub const TORQUE_OFFSET: u16 = 0x60B2;
/// Interpolation time period: 1 value (UNSIGNED8), 2 index (INTEGER8, power of ten
/// seconds): period = value * 10^index s.
pub const INTERPOLATION_TIME_PERIOD: u16 = 0x60C2;
/// Supported drive modes (UNSIGNED32); bit 7 = CSP.
pub const SUPPORTED_DRIVE_MODES: u16 = 0x6502;

/// Mode of operation value for cyclic synchronous position.
pub const MODE_CSP: i8 = 8;
