//! The emulated CiA-402 servo drive: the application behind one emulated ESC. It wires
//! the object dictionary, the PDO mapping, the device control state machine and the
//! motor model together and runs them once per process-data exchange.
//!
//! Per exchange: the RxPDO image (in OP) is unpacked into the dictionary; the state
//! machine takes the controlword; an injected or following-error fault is raised; the
//! motor moves for one interpolation period (0x60C2, default 1 ms); the actual values,
//! statusword and error code are written back and packed into the TxPDO image.
//!
//! Motion by state:
//! - Operation enabled (CSP): the motor follows the target position 0x607A with the
//!   velocity offset 0x60B1 as feed-forward (the `servo_model` module). On
//!   entering it the drive takes the target as the master sends it, without jumping or
//!   interpolating from an old target: the master is expected to send the actual
//!   position as the first target. Each new target is checked before the motor moves:
//!   one further than [`FOLLOWING_ERROR_LIMIT_RAD`] from the position (a jump, or a lag
//!   beyond the limit) is a following-error fault (0x8611) and the motor does not move.
//! - Quick stop active: the motor stops at the position it had on the quick stop, by the
//!   same position loop.
//! - Every other state: the holding brake holds the motor where it is; the target is
//!   ignored.
//!
//! Before the first exchange the drive is Not ready to switch on (statusword 0); leaving
//! OP while enabled (outputs no longer valid) is a communication fault (0x7500).

use super::application::{AlState, Application, Identity, SdoAbort};
use super::faults::ServoFaults;
use super::object_dictionary::{Access, Entry, Object, ObjectDictionary, PdoDirection, Scalar};
use super::pdo_mapping::PdoMapping;
use super::servo_model::{COUNTS_PER_RAD, NATURAL_FREQUENCY_HZ, RATED_TORQUE_NM, ServoModel};
use super::servo_state::DeviceControl;
use tpj_fieldbus::cia402::{State, error_code};
use tpj_fieldbus::objects::{
    CONTROLWORD, DEVICE_NAME, DEVICE_TYPE, ERROR_CODE, HARDWARE_VERSION, IDENTITY,
    INTERPOLATION_TIME_PERIOD, MODE_CSP, MODES_OF_OPERATION, MODES_OF_OPERATION_DISPLAY,
    MOTOR_RATED_TORQUE, POSITION_ACTUAL, SM_COMMUNICATION_TYPE, SOFTWARE_VERSION, STATUSWORD,
    SUPPORTED_DRIVE_MODES, TARGET_POSITION, TORQUE_ACTUAL, TORQUE_OFFSET, VELOCITY_ACTUAL,
    VELOCITY_OFFSET,
};

/// The emulator's vendor ID: "tpj" in ASCII, not an ETG-assigned vendor's.
pub const VENDOR_ID: u32 = 0x0074_706A;
/// The emulated servo's product code (402 for the CiA-402 profile).
pub const PRODUCT_CODE: u32 = 0x0000_0402;
/// The emulated servo's revision.
pub const REVISION: u32 = 1;
/// Device name (0x1008 and the SII).
pub const DEVICE_NAME_TEXT: &str = "tpj emulated servo";
/// Device type 0x1000: CiA 402 (0x0192), a servo drive (additional information 2).
pub const DEVICE_TYPE_VALUE: u32 = 0x0002_0192;
/// Sync manager communication types (0x1C00:1..=4, ETG.1000.6): SM0 mailbox out (1),
/// SM1 mailbox in (2), SM2 process data outputs (3), SM3 process data inputs (4).
pub const SM_TYPES: [u8; 4] = [1, 2, 3, 4];
/// Following error limit: a target further than this from the position actual while
/// tracking faults the drive with error code 0x8611, rad (≈ 41 722 counts).
pub const FOLLOWING_ERROR_LIMIT_RAD: f64 = 0.25;

/// RxPDO 0x1600 before any remap: controlword, target position, velocity offset,
/// torque offset (12 bytes).
pub const DEFAULT_RXPDO: [(u16, u8); 4] = [
    (CONTROLWORD, 0),
    (TARGET_POSITION, 0),
    (VELOCITY_OFFSET, 0),
    (TORQUE_OFFSET, 0),
];
/// TxPDO 0x1A00 before any remap: statusword, position actual, velocity actual, torque
/// actual, error code (14 bytes; objects a fault removes are left out).
pub const DEFAULT_TXPDO: [(u16, u8); 5] = [
    (STATUSWORD, 0),
    (POSITION_ACTUAL, 0),
    (VELOCITY_ACTUAL, 0),
    (TORQUE_ACTUAL, 0),
    (ERROR_CODE, 0),
];

/// An emulated CiA-402 servo drive in CSP mode.
pub struct Servo {
    index: usize,
    faults: ServoFaults,
    od: ObjectDictionary,
    mapping: PdoMapping,
    control: DeviceControl,
    model: ServoModel,
    /// The exchange cycle in which the drive first entered Operation enabled.
    first_enabled_cycle: Option<u64>,
    /// The injected fault (`fault_at`) has happened.
    injected: bool,
}

impl Servo {
    /// Drive number `index` (0-based, bus order; its serial number) with the given
    /// injected faults.
    pub fn new(index: usize, faults: ServoFaults) -> Servo {
        let mut od = dictionary(index, &faults);
        let mapping = PdoMapping::install(
            &mut od,
            &DEFAULT_RXPDO,
            &DEFAULT_TXPDO,
            faults.fixed_mapping,
        );
        let model = ServoModel::new(
            faults.start_offset_rad * COUNTS_PER_RAD,
            faults.bandwidth_hz.unwrap_or(NATURAL_FREQUENCY_HZ),
        );
        od.set(POSITION_ACTUAL, 0, model.position_actual());
        Servo {
            index,
            control: DeviceControl::new(faults.stuck_switch_on_disabled),
            faults,
            od,
            mapping,
            model,
            first_enabled_cycle: None,
            injected: false,
        }
    }

    /// The interpolation period 0x60C2 (value · 10^index), s.
    fn interpolation_period(&self) -> f64 {
        let value = self.od.get::<u8>(INTERPOLATION_TIME_PERIOD, 1).unwrap_or(1);
        let exponent = self
            .od
            .get::<i8>(INTERPOLATION_TIME_PERIOD, 2)
            .unwrap_or(-3);
        f64::from(value) * 10f64.powi(i32::from(exponent))
    }

    fn value<T: Scalar + Default>(&self, index: u16) -> T {
        self.od.get(index, 0).unwrap_or_default()
    }

    /// The master's outputs are gone: an enabled drive faults.
    fn outputs_lost(&mut self) {
        if matches!(
            self.control.state(),
            State::OperationEnabled | State::QuickStopActive
        ) {
            self.control.fault(error_code::COMMUNICATION, false);
        }
    }

    /// The drive's cycle: state machine, faults, motion, feedback into the dictionary.
    fn drive_cycle(&mut self, outputs_valid: bool, cycle: u64) {
        let mode = self.value::<i8>(MODES_OF_OPERATION);
        let csp = mode == MODE_CSP;
        self.od.set(MODES_OF_OPERATION_DISPLAY, 0, mode);
        let before = self.control.state();
        let controlword = outputs_valid.then(|| self.value::<u16>(CONTROLWORD));
        self.control.cycle(controlword, csp);

        if self.control.state() == State::OperationEnabled && self.first_enabled_cycle.is_none() {
            self.first_enabled_cycle = Some(cycle);
        }
        if let (Some(at), Some(first)) = (self.faults.fault_at, self.first_enabled_cycle)
            && !self.injected
            && cycle.saturating_sub(first) >= at
        {
            self.injected = true;
            let code = match self.faults.fault_code {
                0 => error_code::COMMUNICATION,
                code => code,
            };
            self.control.fault(code, false);
        }

        let state = self.control.state();
        let dt = self.interpolation_period();
        match state {
            State::OperationEnabled | State::QuickStopActive => {
                let entered = before != state;
                let velocity_offset = if state == State::OperationEnabled {
                    let target = self.value::<i32>(TARGET_POSITION);
                    if entered {
                        self.model.engage(target);
                    } else {
                        self.model.retarget(target);
                    }
                    f64::from(self.value::<i32>(VELOCITY_OFFSET))
                } else {
                    if entered {
                        self.model.engage(self.model.position_actual());
                    }
                    0.0
                };
                let limit = FOLLOWING_ERROR_LIMIT_RAD * COUNTS_PER_RAD;
                if self.model.following_error().abs() > limit {
                    self.control.fault(error_code::FOLLOWING_ERROR, true);
                    self.model.brake();
                } else {
                    self.model.step(velocity_offset, dt);
                }
            }
            _ => self.model.brake(),
        }

        let torque_offset = match self.control.state() {
            State::OperationEnabled => self.value::<i16>(TORQUE_OFFSET),
            _ => 0,
        };
        self.od
            .set(POSITION_ACTUAL, 0, self.model.position_actual());
        self.od
            .set(VELOCITY_ACTUAL, 0, self.model.velocity_actual());
        self.od
            .set(TORQUE_ACTUAL, 0, self.model.torque_actual(torque_offset));
        self.od.set(STATUSWORD, 0, self.control.statusword(csp));
        self.od.set(ERROR_CODE, 0, self.control.error_code());
    }
}

/// The drive's object dictionary (without the PDO objects).
fn dictionary(index: usize, faults: &ServoFaults) -> ObjectDictionary {
    use Access::{ReadOnly, ReadWrite};
    use PdoDirection::{Rx, Tx};
    let var = Object::variable;
    let mut od = ObjectDictionary::new();
    od.insert(DEVICE_TYPE, var(Entry::new(ReadOnly, DEVICE_TYPE_VALUE)));
    od.insert(DEVICE_NAME, var(Entry::visible_string(DEVICE_NAME_TEXT)));
    od.insert(HARDWARE_VERSION, var(Entry::visible_string("1")));
    od.insert(
        SOFTWARE_VERSION,
        var(Entry::visible_string(env!("CARGO_PKG_VERSION"))),
    );
    od.insert(
        SM_COMMUNICATION_TYPE,
        Object::record(SM_TYPES.iter().map(|&t| Entry::new(ReadOnly, t)).collect()),
    );
    od.insert(
        IDENTITY,
        Object::record(vec![
            Entry::new(ReadOnly, VENDOR_ID),
            Entry::new(ReadOnly, PRODUCT_CODE),
            Entry::new(ReadOnly, REVISION),
            Entry::new(ReadOnly, u32::try_from(index).unwrap_or(u32::MAX)),
        ]),
    );
    if !faults.no_error_code {
        od.insert(ERROR_CODE, var(Entry::new(ReadOnly, 0u16).mappable(Tx)));
    }
    od.insert(CONTROLWORD, var(Entry::new(ReadWrite, 0u16).mappable(Rx)));
    od.insert(STATUSWORD, var(Entry::new(ReadOnly, 0u16).mappable(Tx)));
    od.insert(
        MODES_OF_OPERATION,
        var(Entry::new(ReadWrite, 0i8).mappable(Rx).range(0..=10)),
    );
    od.insert(
        MODES_OF_OPERATION_DISPLAY,
        var(Entry::new(ReadOnly, 0i8).mappable(Tx)),
    );
    od.insert(
        POSITION_ACTUAL,
        var(Entry::new(ReadOnly, 0i32).mappable(Tx)),
    );
    od.insert(
        VELOCITY_ACTUAL,
        var(Entry::new(ReadOnly, 0i32).mappable(Tx)),
    );
    let rated_torque_mnm = (RATED_TORQUE_NM * 1000.0) as u32;
    od.insert(
        MOTOR_RATED_TORQUE,
        var(Entry::new(ReadOnly, rated_torque_mnm)),
    );
    if !faults.no_torque_actual {
        od.insert(TORQUE_ACTUAL, var(Entry::new(ReadOnly, 0i16).mappable(Tx)));
    }
    od.insert(
        TARGET_POSITION,
        var(Entry::new(ReadWrite, 0i32).mappable(Rx)),
    );
    od.insert(
        VELOCITY_OFFSET,
        var(Entry::new(ReadWrite, 0i32).mappable(Rx)),
    );
    od.insert(TORQUE_OFFSET, var(Entry::new(ReadWrite, 0i16).mappable(Rx)));
    od.insert(
        INTERPOLATION_TIME_PERIOD,
        Object::record(vec![
            Entry::new(ReadWrite, 1u8).range(1..=255),
            Entry::new(ReadWrite, -3i8).range(-6..=-3),
        ]),
    );
    let csp_supported = 1u32 << (MODE_CSP - 1);
    od.insert(
        SUPPORTED_DRIVE_MODES,
        var(Entry::new(ReadOnly, csp_supported)),
    );
    od
}

impl Application for Servo {
    fn identity(&self) -> Identity {
        Identity {
            vendor_id: VENDOR_ID,
            product_code: PRODUCT_CODE,
            revision: REVISION,
            serial: u32::try_from(self.index).unwrap_or(u32::MAX),
            name: DEVICE_NAME_TEXT.to_owned(),
        }
    }

    fn sdo_upload(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
    ) -> Result<Vec<u8>, SdoAbort> {
        self.od.upload(index, sub_index, complete_access)
    }

    fn sdo_download(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
        al_state: AlState,
    ) -> Result<(), SdoAbort> {
        self.mapping.sdo_download(
            &mut self.od,
            index,
            sub_index,
            complete_access,
            data,
            al_state,
        )
    }

    fn process_data_len(&self) -> (usize, usize) {
        self.mapping.image_lengths()
    }

    fn request_state(
        &mut self,
        from: AlState,
        to: AlState,
        sm2_len: usize,
        sm3_len: usize,
    ) -> Result<(), u16> {
        if from < AlState::SafeOp && to >= AlState::SafeOp {
            self.mapping.check_sync_managers(sm2_len, sm3_len)?;
        }
        if from == AlState::Op && to < AlState::Op {
            self.outputs_lost();
        }
        Ok(())
    }

    fn exchange(&mut self, outputs: &[u8], outputs_valid: bool, inputs: &mut [u8], cycle: u64) {
        if outputs_valid {
            self.mapping.unpack_outputs(&mut self.od, outputs);
        } else {
            self.outputs_lost();
        }
        self.drive_cycle(outputs_valid, cycle);
        self.mapping.pack_inputs(&self.od, inputs);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pdo_mapping::{MappingEntry, NOT_MAPPABLE};
    use tpj_fieldbus::cia402::{Command, controlword};
    use tpj_fieldbus::objects::{SM2_PDO_ASSIGNMENT, TXPDO_MAPPING};

    /// What the drive put into its TxPDO image in one exchange (default mapping).
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Feedback {
        statusword: u16,
        position: i32,
        velocity: i32,
        torque: i16,
        error_code: u16,
    }

    impl Feedback {
        fn state(self) -> State {
            State::from_statusword(self.statusword)
        }
    }

    /// A drive on a bus in OP, exchanging the default process image once per call.
    struct Bench {
        servo: Servo,
        cycle: u64,
    }

    impl Bench {
        fn new(faults: ServoFaults) -> Bench {
            let mut servo = Servo::new(3, faults);
            let csp = [MODE_CSP as u8];
            let r = servo.sdo_download(MODES_OF_OPERATION, 0, false, &csp, AlState::PreOp);
            assert_eq!(r, Ok(()));
            Bench { servo, cycle: 0 }
        }

        fn exchange(&mut self, controlword: u16, target: i32) -> Feedback {
            let mut outputs = [0u8; 12];
            outputs[0..2].copy_from_slice(&controlword.to_le_bytes());
            outputs[2..6].copy_from_slice(&target.to_le_bytes());
            self.exchange_raw(&outputs, true)
        }

        fn exchange_raw(&mut self, outputs: &[u8], valid: bool) -> Feedback {
            let mut inputs = [0u8; 14];
            self.servo.exchange(outputs, valid, &mut inputs, self.cycle);
            self.cycle += 1;
            let word = |i: usize| u16::from_le_bytes([inputs[i], inputs[i + 1]]);
            let long = |i: usize| i32::from_le_bytes(inputs[i..i + 4].try_into().unwrap());
            Feedback {
                statusword: word(0),
                position: long(2),
                velocity: long(6),
                torque: word(10) as i16,
                error_code: word(12),
            }
        }

        /// Shutdown, Switch on, Enable operation with the actual position as target.
        fn enable(&mut self) -> Feedback {
            let mut feedback = self.exchange(0, 0);
            assert_eq!(feedback.state(), State::SwitchOnDisabled);
            for command in [
                Command::Shutdown,
                Command::SwitchOn,
                Command::EnableOperation,
            ] {
                feedback = self.exchange(command.controlword(), feedback.position);
            }
            feedback
        }
    }

    fn upload(servo: &mut Servo, index: u16, sub: u8) -> Vec<u8> {
        servo.sdo_upload(index, sub, false).unwrap()
    }

    #[test]
    fn every_object_a_master_reads_while_configuring_answers() {
        let mut servo = Servo::new(0, ServoFaults::default());
        assert_eq!(
            upload(&mut servo, DEVICE_TYPE, 0),
            0x0002_0192u32.to_le_bytes()
        );
        assert_eq!(upload(&mut servo, HARDWARE_VERSION, 0), b"1");
        assert!(!upload(&mut servo, SOFTWARE_VERSION, 0).is_empty());
        // 0x1C00: four sync managers, types 1..=4, each subindex and complete access.
        assert_eq!(upload(&mut servo, SM_COMMUNICATION_TYPE, 0), [4]);
        for (sm, t) in SM_TYPES.iter().enumerate() {
            assert_eq!(
                upload(&mut servo, SM_COMMUNICATION_TYPE, sm as u8 + 1),
                [*t]
            );
        }
        assert_eq!(
            servo.sdo_upload(SM_COMMUNICATION_TYPE, 0, true),
            Ok(vec![4, 0, 1, 2, 3, 4])
        );
        for (index, sub) in [
            (0x1018, 1),
            (0x1C12, 0),
            (0x1C12, 1),
            (0x1C13, 1),
            (0x1600, 0),
            (0x1A00, 1),
            (SUPPORTED_DRIVE_MODES, 0),
            (INTERPOLATION_TIME_PERIOD, 1),
        ] {
            assert!(
                servo.sdo_upload(index, sub, false).is_ok(),
                "{index:#06x}:{sub}"
            );
        }
        // Absent objects and subindices abort with their standard codes.
        assert_eq!(servo.sdo_upload(0x2FFF, 0, false), Err(SdoAbort::NO_OBJECT));
        assert_eq!(
            servo.sdo_upload(SM_COMMUNICATION_TYPE, 5, false),
            Err(SdoAbort::NO_SUBINDEX)
        );
    }

    #[test]
    fn identity_and_dictionary() {
        let mut servo = Servo::new(7, ServoFaults::default());
        let identity = servo.identity();
        assert_eq!(identity.name, "tpj emulated servo");
        assert_eq!((identity.vendor_id, identity.serial), (VENDOR_ID, 7));
        assert_eq!(upload(&mut servo, DEVICE_NAME, 0), b"tpj emulated servo");
        let mut expected = vec![4, 0];
        for v in [VENDOR_ID, PRODUCT_CODE, REVISION, 7] {
            expected.extend(v.to_le_bytes());
        }
        assert_eq!(servo.sdo_upload(IDENTITY, 0, true), Ok(expected));
        assert_eq!(
            upload(&mut servo, SUPPORTED_DRIVE_MODES, 0),
            0x80u32.to_le_bytes()
        );
        assert_eq!(
            upload(&mut servo, MOTOR_RATED_TORQUE, 0),
            10_000u32.to_le_bytes()
        );
        assert_eq!(
            servo.sdo_upload(INTERPOLATION_TIME_PERIOD, 0, true),
            Ok(vec![2, 0, 1, 0xFD])
        );
        assert_eq!(
            upload(&mut servo, STATUSWORD, 0),
            [0, 0],
            "not ready before a cycle"
        );
        assert_eq!(servo.process_data_len(), (12, 14));
        let pre_op = AlState::PreOp;
        assert_eq!(
            servo.sdo_download(INTERPOLATION_TIME_PERIOD, 2, false, &[0], pre_op),
            Err(SdoAbort::VALUE_RANGE)
        );
        assert_eq!(
            servo.sdo_download(MODES_OF_OPERATION, 0, false, &[11], pre_op),
            Err(SdoAbort::VALUE_RANGE)
        );
        assert_eq!(
            servo.sdo_download(STATUSWORD, 0, false, &[0, 0], pre_op),
            Err(SdoAbort::READ_ONLY)
        );
        assert_eq!(servo.sdo_upload(0x6065, 0, false), Err(SdoAbort::NO_OBJECT));
    }

    #[test]
    fn safe_op_needs_the_sync_manager_lengths_of_the_mapping() {
        let mut servo = Servo::new(0, ServoFaults::default());
        let (pre, safe) = (AlState::PreOp, AlState::SafeOp);
        assert_eq!(servo.request_state(pre, safe, 10, 14), Err(0x001D));
        assert_eq!(servo.request_state(pre, safe, 12, 16), Err(0x001E));
        assert_eq!(servo.request_state(pre, safe, 12, 14), Ok(()));
        assert_eq!(servo.request_state(safe, AlState::Op, 0, 0), Ok(()));
    }

    #[test]
    fn enabling_reaches_operation_enabled_without_a_jump() {
        let faults = ServoFaults {
            start_offset_rad: 1.5,
            ..ServoFaults::default()
        };
        let start = (1.5 * COUNTS_PER_RAD).round() as i32;
        let mut bench = Bench::new(faults);
        let expected = [
            (State::ReadyToSwitchOn, 0x0231),
            (State::SwitchedOn, 0x0233),
            (State::OperationEnabled, 0x1237),
        ];
        let first = bench.exchange(0, 0);
        assert_eq!((first.statusword, first.position), (0x0240, start));
        for ((command, (state, word)), target) in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
        ]
        .into_iter()
        .zip(expected)
        .zip([0, 0, start])
        {
            let feedback = bench.exchange(command.controlword(), target);
            assert_eq!((feedback.state(), feedback.statusword), (state, word));
            assert_eq!(feedback.position, start, "the motor does not move");
        }
        for _ in 0..10 {
            let feedback = bench.exchange(Command::EnableOperation.controlword(), start);
            assert_eq!((feedback.position, feedback.velocity), (start, 0));
            assert_eq!((feedback.torque, feedback.error_code), (0, 0));
        }
        assert_eq!(upload(&mut bench.servo, MODES_OF_OPERATION_DISPLAY, 0), [8]);
    }

    #[test]
    fn a_streamed_ramp_lags_by_the_model_lag() {
        let mut bench = Bench::new(ServoFaults::default());
        let start = bench.enable().position;
        let per_cycle = 1000; // counts per 1 ms cycle: 10^6 counts/s
        let mut feedback = None;
        for k in 1..=300 {
            feedback = Some(bench.exchange(
                Command::EnableOperation.controlword(),
                start + k * per_cycle,
            ));
        }
        let feedback = feedback.unwrap();
        let lag = f64::from(start + 300 * per_cycle - feedback.position);
        assert!(
            (lag - ServoModel::new(0.0, NATURAL_FREQUENCY_HZ).ramp_lag(1e6, 0.0)).abs() <= 1.0,
            "lag {lag}"
        );
        assert!((feedback.velocity - 1_000_000).abs() <= 1);
        assert!(feedback.torque > 0, "viscous friction at speed");
    }

    #[test]
    fn enabling_needs_csp_mode() {
        let mut bench = Bench::new(ServoFaults::default());
        let r = bench
            .servo
            .sdo_download(MODES_OF_OPERATION, 0, false, &[1], AlState::PreOp);
        assert_eq!(r, Ok(()));
        assert_eq!(bench.enable().state(), State::SwitchedOn);
        assert_eq!(upload(&mut bench.servo, MODES_OF_OPERATION_DISPLAY, 0), [1]);
    }

    #[test]
    fn an_injected_fault_comes_at_its_cycle_and_resets() {
        let faults = ServoFaults {
            fault_at: Some(5),
            fault_code: 0x2310,
            ..ServoFaults::default()
        };
        let mut bench = Bench::new(faults);
        let enabled = bench.enable();
        assert_eq!(enabled.state(), State::OperationEnabled);
        let first_enabled = bench.cycle - 1;
        let enable = Command::EnableOperation.controlword();
        loop {
            let cycle = bench.cycle;
            let feedback = bench.exchange(enable, enabled.position);
            if cycle < first_enabled + 5 {
                assert_eq!(feedback.state(), State::OperationEnabled, "cycle {cycle}");
                assert_eq!(feedback.error_code, 0);
            } else {
                assert_eq!(feedback.state(), State::Fault);
                assert_eq!(feedback.error_code, 0x2310);
                assert_eq!(
                    upload(&mut bench.servo, ERROR_CODE, 0),
                    0x2310u16.to_le_bytes()
                );
                break;
            }
        }
        assert_eq!(
            bench.exchange(enable, enabled.position).state(),
            State::Fault
        );
        let reset = bench.exchange(controlword::FAULT_RESET, enabled.position);
        assert_eq!(
            (reset.state(), reset.error_code),
            (State::SwitchOnDisabled, 0)
        );
        let again = bench.enable();
        assert_eq!(again.state(), State::OperationEnabled);
        for _ in 0..10 {
            let feedback = bench.exchange(enable, again.position);
            assert_eq!(
                feedback.state(),
                State::OperationEnabled,
                "the fault is once"
            );
        }
    }

    #[test]
    fn the_default_injected_code_is_communication() {
        let faults = ServoFaults {
            fault_at: Some(0),
            ..ServoFaults::default()
        };
        let feedback = Bench::new(faults).enable();
        assert_eq!(
            (feedback.state(), feedback.error_code),
            (State::Fault, 0x7500)
        );
    }

    #[test]
    fn a_target_jump_is_a_following_error() {
        let mut bench = Bench::new(ServoFaults::default());
        let start = bench.enable().position;
        let enable = Command::EnableOperation.controlword();
        let limit = (FOLLOWING_ERROR_LIMIT_RAD * COUNTS_PER_RAD) as i32;
        assert_eq!(
            bench.exchange(enable, start + limit - 10).state(),
            State::OperationEnabled
        );
        let feedback = bench.exchange(enable, start + 2 * limit);
        assert_eq!(
            (feedback.state(), feedback.error_code),
            (State::Fault, 0x8611)
        );
        assert_eq!(feedback.statusword & 0x2000, 0x2000);
        assert_eq!(
            bench.exchange(enable, start + 2 * limit).velocity,
            0,
            "braked"
        );
    }

    #[test]
    fn enabling_on_a_far_target_faults_instead_of_jumping() {
        let faults = ServoFaults {
            start_offset_rad: 1.0,
            ..ServoFaults::default()
        };
        let mut bench = Bench::new(faults);
        bench.exchange(0, 0);
        for command in [
            Command::Shutdown,
            Command::SwitchOn,
            Command::EnableOperation,
        ] {
            bench.exchange(command.controlword(), 0);
        }
        let feedback = bench.exchange(Command::EnableOperation.controlword(), 0);
        assert_eq!(
            (feedback.state(), feedback.error_code),
            (State::Fault, 0x8611)
        );
        assert_eq!(feedback.position, COUNTS_PER_RAD.round() as i32);
    }

    #[test]
    fn a_stuck_drive_stays_switch_on_disabled() {
        let faults = ServoFaults {
            stuck_switch_on_disabled: true,
            ..ServoFaults::default()
        };
        let mut bench = Bench::new(faults);
        let feedback = bench.enable();
        assert_eq!(feedback.statusword, 0x0240);
    }

    #[test]
    fn quick_stop_stops_the_motor() {
        let mut bench = Bench::new(ServoFaults::default());
        let start = bench.enable().position;
        let enable = Command::EnableOperation.controlword();
        for k in 1..=100 {
            bench.exchange(enable, start + 1000 * k);
        }
        let mut feedback = bench.exchange(Command::QuickStop.controlword(), 0);
        assert_eq!(feedback.state(), State::QuickStopActive);
        for _ in 0..100 {
            feedback = bench.exchange(Command::QuickStop.controlword(), 0);
        }
        assert_eq!(feedback.velocity, 0);
        assert_eq!(feedback.state(), State::QuickStopActive);
        let settled = feedback.position;
        let feedback = bench.exchange(enable, settled);
        assert_eq!(
            (feedback.state(), feedback.position),
            (State::OperationEnabled, settled)
        );
    }

    #[test]
    fn outputs_lost_while_enabled_is_a_communication_fault() {
        let mut bench = Bench::new(ServoFaults::default());
        bench.enable();
        assert_eq!(
            bench
                .servo
                .request_state(AlState::Op, AlState::SafeOp, 12, 14),
            Ok(())
        );
        let feedback = bench.exchange_raw(&[0; 12], false);
        assert_eq!(
            (feedback.state(), feedback.error_code),
            (State::Fault, 0x7500)
        );

        let mut bench = Bench::new(ServoFaults::default());
        bench.exchange(0, 0);
        let shutdown = Command::Shutdown.controlword().to_le_bytes();
        let feedback = bench.exchange_raw(&[shutdown[0], shutdown[1]], false);
        assert_eq!(
            feedback.state(),
            State::SwitchOnDisabled,
            "SAFE-OP outputs are ignored"
        );
    }

    #[test]
    fn removed_objects_are_not_in_the_mapping_and_cannot_be_mapped() {
        let faults = ServoFaults {
            no_torque_actual: true,
            no_error_code: true,
            ..ServoFaults::default()
        };
        let mut servo = Servo::new(0, faults);
        assert_eq!(servo.process_data_len(), (12, 10));
        assert_eq!(
            servo.sdo_upload(TORQUE_ACTUAL, 0, false),
            Err(SdoAbort::NO_OBJECT)
        );
        assert_eq!(
            servo.sdo_upload(ERROR_CODE, 0, false),
            Err(SdoAbort::NO_OBJECT)
        );
        let pre_op = AlState::PreOp;
        let tx = TXPDO_MAPPING;
        assert_eq!(servo.sdo_download(tx, 0, false, &[0], pre_op), Ok(()));
        for index in [TORQUE_ACTUAL, ERROR_CODE] {
            let entry = MappingEntry {
                index,
                sub_index: 0,
                bit_len: 16,
            };
            let data = entry.encode().to_le_bytes();
            assert_eq!(
                servo.sdo_download(tx, 1, false, &data, pre_op),
                Err(NOT_MAPPABLE)
            );
        }
        assert_eq!(servo.sdo_download(tx, 0, false, &[3], pre_op), Ok(()));
        let mut inputs = [0u8; 10];
        servo.exchange(&[0; 12], true, &mut inputs, 0);
        assert_eq!(&inputs[..2], &[0x40, 0x02]);
    }

    #[test]
    fn a_fixed_mapping_refuses_a_remap() {
        let faults = ServoFaults {
            fixed_mapping: true,
            ..ServoFaults::default()
        };
        let mut servo = Servo::new(0, faults);
        let r = servo.sdo_download(SM2_PDO_ASSIGNMENT, 0, false, &[0], AlState::PreOp);
        assert_eq!(r, Err(SdoAbort::READ_ONLY));
        assert_eq!(servo.process_data_len(), (12, 14));
    }

    #[test]
    fn any_bytes_from_the_master_are_handled() {
        let mut servo = Servo::new(0, ServoFaults::default());
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let indices = [
            0x1008, 0x1018, 0x1600, 0x1601, 0x1A00, 0x1C12, 0x1C13, 0x6040, 0x6060, 0x607A, 0x60C2,
        ];
        let states = [AlState::Init, AlState::PreOp, AlState::SafeOp, AlState::Op];
        for _ in 0..20_000 {
            let r = next();
            let index = indices[(r % indices.len() as u64) as usize];
            let sub = ((r >> 8) % 12) as u8;
            let ca = (r >> 16) & 1 == 1;
            let data: Vec<u8> = (0..(r >> 20) % 12).map(|_| next() as u8).collect();
            let state = states[((r >> 32) % 4) as usize];
            let _ = servo.sdo_download(index, sub, ca, &data, state);
            let _ = servo.sdo_upload(index, sub, ca);
            let outputs: Vec<u8> = (0..(r >> 40) % 20).map(|_| next() as u8).collect();
            let mut inputs = vec![0u8; ((r >> 48) % 20) as usize];
            servo.exchange(&outputs, (r >> 56) & 1 == 1, &mut inputs, r >> 58);
        }
    }
}
