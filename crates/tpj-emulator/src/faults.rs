//! Faults the emulated bus and drives can inject, chosen in the interface name:
//! `sim:N` is N healthy drives; options follow after `?`, separated by `&`
//! (the syntax is documented on [`SimSpec::parse`]).

use std::time::Duration;

/// Longest delay of a late reply, ms (a longer silence is what `linkloss` models).
pub const MAX_LATE_MS: u64 = 1000;

/// Faults of the bus itself (the emulated cable and ESCs).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BusFaults {
    /// Drop the returning frame of every `drop_every`-th process-data cycle (counted from
    /// the first cycle in OP): cycles `drop_from`, `drop_from + drop_every`, ... are
    /// lost (the devices still see them); 0 = never.
    pub drop_every: u64,
    /// First process-data cycle at which `drop_every` applies.
    pub drop_from: u64,
    /// From this process-data cycle on, no frame comes back at all (cable pulled).
    pub link_loss_at: Option<u64>,
    /// `(C, delay)`: the reply of process-data cycle C comes back `delay` late (at most
    /// [`MAX_LATE_MS`]). The ring holds it back, and every frame behind it (frames do
    /// not overtake on a ring): [`EmulatedBus::process`](super::EmulatedBus::process)
    /// returns `delay` later, so the thread carrying frames stalls as the link thread
    /// of a loaded master would.
    pub late_reply: Option<(u64, Duration)>,
    /// The ESCs have no distributed clocks: the DC feature bits (register 0x0008) are
    /// clear and the DC registers 0x0900..=0x09FF do not exist (accesses leave the
    /// working counter unchanged).
    pub no_dc: bool,
    /// `(D, C)`: at process-data cycle C, the ESC at bus position D drops from OP to
    /// SAFE-OP with the AL status error indication set and AL status code
    /// 0x001B (sync manager watchdog), as a device
    /// whose process-data watchdog expired does; its outputs are no longer written (the
    /// LRW counts only its read). One entry per ESC.
    pub safe_op_at: Vec<(usize, u64)>,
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
    /// Natural frequency of the position loop, Hz (`None`: the model's default, 40 Hz):
    /// a slow plant lags accelerating targets by a/omega^2.
    pub bandwidth_hz: Option<f64>,
}

/// A `sim:` interface name that does not describe an emulated bus; shown as an invalid
/// `interface` argument.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("invalid argument `interface`: `{spec}`: {reason}")]
pub struct SpecError {
    /// The name as given.
    pub spec: String,
    /// What is wrong, quoting the offending option.
    pub reason: String,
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

/// Largest number of emulated drives on one bus.
pub const MAX_DRIVES: usize = 64;

impl SimSpec {
    /// Parses an interface name `sim:N[?OPTION[&OPTION...]]`, N = 1..=64 drives.
    ///
    /// Options (drive indices `D` are 0-based bus positions, `< N`; cycles `C` are
    /// process-data cycles counted from the first process-data frame in OP, from 0):
    ///
    /// | option | effect |
    /// |---|---|
    /// | `fault=D@C` or `fault=D@C:CODE` | drive D faults at its cycle C (counted from Operation enabled) with error code CODE (decimal or `0x` hex, UNSIGNED16; default 0x7500) |
    /// | `drop=K` or `drop=K@C` | from cycle C (default 0) on, the returning frame of cycles C, C+K, C+2K, ... is lost; K >= 1 |
    /// | `linkloss=C` | from cycle C on, no frame comes back at all |
    /// | `late=C:MS` | the reply of cycle C (and every frame behind it) comes back MS milliseconds late, MS = 1..=1000 |
    /// | `stuck=D` | drive D never leaves Switch-on disabled |
    /// | `offset=D:RAD` | drive D starts RAD radians (finite) away from 0 |
    /// | `fixedmap=D` | drive D refuses PDO remapping |
    /// | `notorque=D` | drive D has no 0x6077 torque actual value |
    /// | `noerrorcode=D` | drive D has no 0x603F error code |
    /// | `nodc` | the ESCs have no distributed clocks |
    /// | `safeop=D@C` | drive D's ESC drops to SAFE-OP with an error (AL status code 0x001B, sync manager watchdog) at cycle C; from then on its outputs are not written and the LRW working counter lacks their 2 |
    ///
    /// Options may repeat (a later one overrides an earlier one of the same kind and
    /// drive). Example: `sim:6?fault=2@500:0x5530&drop=5@100&nodc`.
    ///
    /// # Errors
    /// [`SpecError`] for anything malformed; the reason quotes the offending option.
    pub fn parse(name: &str) -> Result<SimSpec, SpecError> {
        let bad = |reason: String| SpecError {
            spec: name.to_string(),
            reason,
        };
        let rest = name
            .strip_prefix("sim:")
            .ok_or_else(|| bad("an emulated bus is named `sim:N`".into()))?;
        let (count, options) = match rest.split_once('?') {
            Some((count, options)) => (count, Some(options)),
            None => (rest, None),
        };
        let drives: usize = count
            .parse()
            .ok()
            .filter(|n| (1..=MAX_DRIVES).contains(n))
            .ok_or_else(|| bad(format!("drive count `{count}` is not 1..={MAX_DRIVES}")))?;
        let mut spec = SimSpec {
            drives,
            bus: BusFaults::default(),
            servos: vec![ServoFaults::default(); drives],
        };
        for option in options.into_iter().flat_map(|o| o.split('&')) {
            spec.apply(option)
                .map_err(|reason| bad(format!("option `{option}`: {reason}")))?;
        }
        Ok(spec)
    }

    /// Applies one `key[=value]` option; the error is the reason it is malformed.
    fn apply(&mut self, option: &str) -> Result<(), String> {
        let (key, value) = match option.split_once('=') {
            Some((key, value)) => (key, Some(value)),
            None => (option, None),
        };
        if key == "nodc" {
            return match value {
                None => {
                    self.bus.no_dc = true;
                    Ok(())
                }
                Some(_) => Err("`nodc` takes no value".into()),
            };
        }
        let value = value.ok_or_else(|| {
            if key.is_empty() {
                "empty option".to_string()
            } else {
                format!("`{key}` needs a value")
            }
        })?;
        match key {
            "fault" => {
                let (drive, at) = split(value, '@', "`D@C[:CODE]`")?;
                let (cycle, code) = match at.split_once(':') {
                    Some((cycle, code)) => (cycle, parse_u16(code)?),
                    None => (at, 0),
                };
                let servo = self.servo(drive)?;
                servo.fault_at = Some(parse_u64(cycle)?);
                servo.fault_code = code;
            }
            "drop" => {
                let (every, from) = match value.split_once('@') {
                    Some((every, from)) => (every, parse_u64(from)?),
                    None => (value, 0),
                };
                let every = parse_u64(every)?;
                if every == 0 {
                    return Err("drop period must be >= 1".into());
                }
                self.bus.drop_every = every;
                self.bus.drop_from = from;
            }
            "linkloss" => self.bus.link_loss_at = Some(parse_u64(value)?),
            "safeop" => {
                let (drive, cycle) = split(value, '@', "`D@C`")?;
                let cycle = parse_u64(cycle)?;
                let drive = self.drive(drive)?;
                self.bus.safe_op_at.retain(|&(d, _)| d != drive);
                self.bus.safe_op_at.push((drive, cycle));
            }
            "late" => {
                let (cycle, ms) = split(value, ':', "`C:MS`")?;
                let cycle = parse_u64(cycle)?;
                let ms = ms
                    .parse()
                    .ok()
                    .filter(|ms| (1..=MAX_LATE_MS).contains(ms))
                    .ok_or_else(|| format!("`{ms}` is not a delay of 1..={MAX_LATE_MS} ms"))?;
                self.bus.late_reply = Some((cycle, Duration::from_millis(ms)));
            }
            "stuck" => self.servo(value)?.stuck_switch_on_disabled = true,
            "fixedmap" => self.servo(value)?.fixed_mapping = true,
            "notorque" => self.servo(value)?.no_torque_actual = true,
            "noerrorcode" => self.servo(value)?.no_error_code = true,
            "offset" => {
                let (drive, rad) = split(value, ':', "`D:RAD`")?;
                let rad: f64 = rad
                    .parse()
                    .ok()
                    .filter(|r: &f64| r.is_finite())
                    .ok_or_else(|| format!("`{rad}` is not a finite number of radians"))?;
                self.servo(drive)?.start_offset_rad = rad;
            }
            "bandwidth" => {
                let (drive, hz) = split(value, ':', "`D:HZ`")?;
                let hz: f64 = hz
                    .parse()
                    .ok()
                    .filter(|f: &f64| f.is_finite() && (0.01..=1000.0).contains(f))
                    .ok_or_else(|| format!("`{hz}` is not a bandwidth in [0.01, 1000] Hz"))?;
                self.servo(drive)?.bandwidth_hz = Some(hz);
            }
            _ => return Err(format!("unknown option `{key}`")),
        }
        Ok(())
    }

    /// The drive index `text` (a decimal index below the drive count).
    fn drive(&self, text: &str) -> Result<usize, String> {
        text.parse::<usize>()
            .ok()
            .filter(|&d| d < self.drives)
            .ok_or_else(|| format!("drive `{text}` is not 0..{}", self.drives))
    }

    /// The faults of drive `text` (a decimal index below the drive count).
    fn servo(&mut self, text: &str) -> Result<&mut ServoFaults, String> {
        let drive = self.drive(text)?;
        Ok(&mut self.servos[drive])
    }
}

/// Splits `value` at `sep`, or says which `form` was expected.
fn split<'a>(value: &'a str, sep: char, form: &str) -> Result<(&'a str, &'a str), String> {
    value
        .split_once(sep)
        .ok_or_else(|| format!("expected {form}, got `{value}`"))
}

fn parse_u64(text: &str) -> Result<u64, String> {
    text.parse()
        .map_err(|_| format!("`{text}` is not a cycle number"))
}

/// UNSIGNED16 in decimal or `0x` hexadecimal.
fn parse_u16(text: &str) -> Result<u16, String> {
    match text.strip_prefix("0x").or_else(|| text.strip_prefix("0X")) {
        Some(hex) => u16::from_str_radix(hex, 16),
        None => text.parse(),
    }
    .map_err(|_| format!("`{text}` is not an UNSIGNED16 error code"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(name: &str) -> String {
        match SimSpec::parse(name) {
            Err(SpecError { spec, reason }) => {
                assert_eq!(spec, name);
                reason
            }
            Ok(spec) => panic!("{name}: expected an error, got {spec:?}"),
        }
    }

    #[test]
    fn healthy_bus() {
        let spec = SimSpec::parse("sim:6").unwrap();
        assert_eq!(spec.drives, 6);
        assert_eq!(spec.bus, BusFaults::default());
        assert_eq!(spec.servos, vec![ServoFaults::default(); 6]);
        assert_eq!(SimSpec::parse("sim:1").unwrap().drives, 1);
        assert_eq!(SimSpec::parse("sim:64").unwrap().drives, 64);
    }

    #[test]
    fn every_option() {
        let spec = SimSpec::parse(
            "sim:6?fault=2@500:0x5530&drop=5@100&linkloss=800&stuck=3&offset=1:0.2\
             &fixedmap=0&notorque=4&noerrorcode=5&nodc&fault=1@7&late=300:5\
             &safeop=3@9&safeop=4@2&safeop=3@40",
        )
        .unwrap();
        assert_eq!(
            spec.bus,
            BusFaults {
                drop_every: 5,
                drop_from: 100,
                link_loss_at: Some(800),
                late_reply: Some((300, Duration::from_millis(5))),
                no_dc: true,
                safe_op_at: vec![(4, 2), (3, 40)],
            }
        );
        assert_eq!(spec.servos[2].fault_at, Some(500));
        assert_eq!(spec.servos[2].fault_code, 0x5530);
        assert_eq!(spec.servos[1].fault_at, Some(7));
        assert_eq!(spec.servos[1].fault_code, 0);
        assert_eq!(spec.servos[1].start_offset_rad, 0.2);
        let slow = SimSpec::parse("sim:3?bandwidth=1:2.5").unwrap();
        assert_eq!(
            (slow.servos[0].bandwidth_hz, slow.servos[1].bandwidth_hz),
            (None, Some(2.5))
        );
        assert!(SimSpec::parse("sim:3?bandwidth=1:0").is_err());
        assert!(spec.servos[3].stuck_switch_on_disabled);
        assert!(spec.servos[0].fixed_mapping);
        assert!(spec.servos[4].no_torque_actual);
        assert!(spec.servos[5].no_error_code);
        assert!(!spec.servos[5].no_torque_actual);
        let decimal = SimSpec::parse("sim:3?fault=0@1:21808&drop=2").unwrap();
        assert_eq!(decimal.servos[0].fault_code, 21808);
        assert_eq!((decimal.bus.drop_every, decimal.bus.drop_from), (2, 0));
        assert_eq!(
            SimSpec::parse("sim:2?offset=0:-1e-3").unwrap().servos[0].start_offset_rad,
            -1e-3
        );
    }

    #[test]
    fn malformed_names_name_the_option() {
        for (name, expected) in [
            ("eth0", "sim:N"),
            ("sim:", "drive count ``"),
            ("sim:0", "drive count `0`"),
            ("sim:65", "drive count `65`"),
            ("sim:-1", "drive count `-1`"),
            ("sim:x?nodc", "drive count `x`"),
            ("sim:6?", "option ``: empty option"),
            ("sim:6?nodc&", "option ``: empty option"),
            ("sim:6?fault=6@5", "option `fault=6@5`: drive `6`"),
            ("sim:6?fault=2", "option `fault=2`: expected `D@C[:CODE]`"),
            ("sim:6?fault=2@x", "option `fault=2@x`: `x` is not a cycle"),
            ("sim:6?fault=2@5:0x10000", "`0x10000` is not an UNSIGNED16"),
            ("sim:6?fault=2@5:", "`` is not an UNSIGNED16"),
            (
                "sim:6?drop=0@3",
                "option `drop=0@3`: drop period must be >= 1",
            ),
            ("sim:6?drop=5@", "option `drop=5@`: `` is not a cycle"),
            ("sim:6?linkloss=-3", "option `linkloss=-3`"),
            ("sim:6?linkloss", "`linkloss` needs a value"),
            ("sim:6?late=300", "option `late=300`: expected `C:MS`"),
            ("sim:6?late=x:5", "option `late=x:5`: `x` is not a cycle"),
            ("sim:6?late=300:0", "`0` is not a delay of 1..=1000 ms"),
            (
                "sim:6?late=300:1001",
                "`1001` is not a delay of 1..=1000 ms",
            ),
            ("sim:6?late=300:-5", "`-5` is not a delay"),
            ("sim:6?late=300:", "`` is not a delay"),
            ("sim:6?late", "`late` needs a value"),
            ("sim:6?stuck=", "option `stuck=`: drive ``"),
            ("sim:6?offset=1", "option `offset=1`: expected `D:RAD`"),
            ("sim:6?offset=1:nan", "`nan` is not a finite number"),
            ("sim:6?offset=1:inf", "`inf` is not a finite number"),
            ("sim:6?nodc=1", "`nodc` takes no value"),
            ("sim:6?safeop=3", "option `safeop=3`: expected `D@C`"),
            (
                "sim:6?safeop=6@5",
                "option `safeop=6@5`: drive `6` is not 0..6",
            ),
            ("sim:6?safeop=x@5", "option `safeop=x@5`: drive `x`"),
            ("sim:6?safeop=3@", "option `safeop=3@`: `` is not a cycle"),
            ("sim:6?safeop=3@-1", "`-1` is not a cycle"),
            ("sim:6?safeop", "`safeop` needs a value"),
            ("sim:6?bogus=1", "option `bogus=1`: unknown option `bogus`"),
            (
                "sim:2?notorque=2",
                "option `notorque=2`: drive `2` is not 0..2",
            ),
        ] {
            let reason = reason(name);
            assert!(
                reason.contains(expected),
                "{name}: reason `{reason}` lacks `{expected}`"
            );
        }
    }
}
