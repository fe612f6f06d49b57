//! Hostile input to the executor's C functions, called as a C program calls them:
//! random interface names (bytes, invalid UTF-8, very long names, `sim:` names with
//! random drive counts and option lists), random `TpjExecutorConfig` and `TpjJointDrive`
//! values, hostile `TpjExecReport` structs, trajectories of the wrong dof, and random
//! fault combinations on short executions against emulated drives (`sim:N`).
//!
//! Every call is checked against the boundary contract of `support/boundary_contract.rs`
//! (never `TPJ_ERR_PANIC`; an error has a message of its own naming the argument; the
//! out-handle is NULL after a failure). Beyond it: a rejected value is named (the option
//! of an interface name, the field of a config); an accepted one opens a bus with the
//! drive count asked for; an execution ends in a documented status that its report
//! repeats, with every drive disabled.
//!
//! Cases come from a fixed seed and are few (a bus takes up to 0.5 s to open, an
//! execution up to 2 s); `PROPTEST_CASES=N` and `PROPTEST_RNG_SEED=S` explore further.
//! One bus is open at a time, so that executions keep their timing on a loaded machine.

use std::ffi::{CStr, CString};
use std::ptr;
use std::sync::{Mutex, MutexGuard, OnceLock};

use proptest::collection::vec;
use proptest::prelude::*;
use proptest::test_runner::Config;

use tpj::TpjStatus;
use tpj::exec::{
    TpjExecReport, TpjExecutor, TpjExecutorConfig, TpjJointDrive, tpj_exec_report_init,
    tpj_execute, tpj_executor_close, tpj_executor_config_init, tpj_executor_open,
    tpj_executor_stop, tpj_joint_drive_default,
};
use tpj::trajectory::TpjTrajectory;
use tpj_core::{PlanOptions, Trajectory};
use tpj_ethercat::{ExecutorConfig, JointDrive, StopReason};
use tpj_fieldbus::cia402::State;

#[path = "support/boundary_contract.rs"]
mod boundary_contract;
#[path = "support/proptest_config.rs"]
mod proptest_config;
use boundary_contract::{check_handle, ffi, garbage, last_error, succeeded};
#[path = "support/industrial6.rs"]
mod industrial6;

/// Drive count of the shipped 6-axis robot, and of the bus its trajectory runs on.
const DOF: usize = 6;

/// The proptest configuration of this file's properties (see `proptest_config`).
fn config(cases: u32) -> Config {
    proptest_config::config(cases, 20_261_213, 64)
}

/// One bus at a time.
fn turn() -> MutexGuard<'static, ()> {
    static TURN: Mutex<()> = Mutex::new(());
    TURN.lock().unwrap_or_else(|e| e.into_inner())
}

// ---------------------------------------------------------------------------------------
// Handles and calls
// ---------------------------------------------------------------------------------------

/// Owns an executor handle (or NULL) and closes it.
struct Exec(*mut TpjExecutor);

impl Drop for Exec {
    fn drop(&mut self) {
        // SAFETY: a handle of tpj_executor_open (or NULL), closed once, not in use.
        unsafe { tpj_executor_close(self.0) }
    }
}

/// `tpj_executor_open(interface, config, &out)` under the boundary contract: the
/// status, the handle (NULL on failure) and the error message (empty on success).
fn open(interface: &CStr, config: Option<&TpjExecutorConfig>) -> (TpjStatus, Exec, String) {
    let mut out = garbage();
    let config = config.map_or(ptr::null(), ptr::from_ref);
    let status = ffi("tpj_executor_open", || {
        // SAFETY: NUL-terminated name; config NULL or whole with `n_joints` joints.
        unsafe { tpj_executor_open(interface.as_ptr(), config, &mut out) }
    });
    check_handle("tpj_executor_open", status, out);
    let message = if succeeded(status) {
        String::new()
    } else {
        last_error()
    };
    (status, Exec(out), message)
}

/// `tpj_execute` under the boundary contract: the status and the error message.
fn execute(
    executor: &Exec,
    trajectory: &TpjTrajectory,
    report: *mut TpjExecReport,
) -> (TpjStatus, String) {
    let status = ffi("tpj_execute", || {
        // SAFETY: live handles; the report is NULL or whole, its buffers as large as its
        // record capacity says.
        unsafe { tpj_execute(executor.0, trajectory, report) }
    });
    let message = if succeeded(status) {
        String::new()
    } else {
        last_error()
    };
    (status, message)
}

fn default_config() -> TpjExecutorConfig {
    let mut c = std::mem::MaybeUninit::<TpjExecutorConfig>::uninit();
    // SAFETY: a writable struct, filled whole on TPJ_OK.
    let status = unsafe {
        tpj_executor_config_init(c.as_mut_ptr(), std::mem::size_of::<TpjExecutorConfig>())
    };
    assert_eq!(status, TpjStatus::TPJ_OK);
    // SAFETY: filled above.
    unsafe { c.assume_init() }
}

fn default_joint(drive: u32) -> TpjJointDrive {
    let mut j = std::mem::MaybeUninit::<TpjJointDrive>::uninit();
    // SAFETY: a writable struct, filled whole on TPJ_OK.
    let status = unsafe { tpj_joint_drive_default(drive, j.as_mut_ptr()) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    // SAFETY: filled above.
    unsafe { j.assume_init() }
}

fn report_init() -> TpjExecReport {
    let mut r = std::mem::MaybeUninit::<TpjExecReport>::uninit();
    // SAFETY: a writable struct, filled whole on TPJ_OK.
    let status =
        unsafe { tpj_exec_report_init(r.as_mut_ptr(), std::mem::size_of::<TpjExecReport>()) };
    assert_eq!(status, TpjStatus::TPJ_OK);
    // SAFETY: filled above.
    unsafe { r.assume_init() }
}

// ---------------------------------------------------------------------------------------
// The trajectory and the settings executions run with
// ---------------------------------------------------------------------------------------

/// The shipped 6-axis robot on its short path (about 0.4 s), planned once.
fn trajectory() -> &'static Trajectory {
    static TRAJECTORY: OnceLock<Trajectory> = OnceLock::new();
    TRAJECTORY.get_or_init(|| {
        let options = PlanOptions {
            grid_points: 200,
            ..PlanOptions::default()
        };
        industrial6::plan("industrial6_short.csv", &options)
    })
}

/// The short trajectory as a C handle.
fn c_trajectory() -> TpjTrajectory {
    TpjTrajectory::from(trajectory().clone())
}

/// `sim:N?offset=...` with the first six drives at the trajectory's start, then `extra`.
fn sim_at_start(drives: usize, extra: &[String]) -> String {
    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
    industrial6::sim_at_start(drives, trajectory(), &extra)
}

/// Settings for executions that are not about timing: a loaded machine's scheduling
/// delays must not stop them, a stuck drive is found within 0.5 s, the end is held
/// briefly.
fn run_config() -> TpjExecutorConfig {
    TpjExecutorConfig {
        settle_time: 0.05,
        state_timeout: 0.5,
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
        lost_frame_budget: 50,
        link_loss_cycles: 100,
        ..default_config()
    }
}

/// The same settings in Rust.
fn run_config_rust() -> ExecutorConfig {
    ExecutorConfig {
        settle_time: 0.05,
        state_timeout: 0.5,
        overrun_budget: u32::MAX,
        overrun_run: u32::MAX,
        lost_frame_budget: 50,
        link_loss_cycles: 100,
        ..ExecutorConfig::default()
    }
}

// ---------------------------------------------------------------------------------------
// 1. Interface names
// ---------------------------------------------------------------------------------------

/// The host's network interfaces: a random name that happens to be one is skipped (it
/// would send EtherCAT frames on a real link).
fn is_host_interface(name: &[u8]) -> bool {
    let Ok(name) = std::str::from_utf8(name) else {
        return false;
    };
    std::fs::read_dir("/sys/class/net").is_ok_and(|entries| {
        entries
            .flatten()
            .any(|e| e.file_name().to_str() == Some(name))
    })
}

/// One option of a `sim:` name, and whether the syntax accepts it.
#[derive(Debug, Clone)]
struct SimOption {
    text: String,
    valid: bool,
}

fn ok(text: String) -> SimOption {
    SimOption { text, valid: true }
}

fn bad(text: String) -> SimOption {
    SimOption { text, valid: false }
}

/// A drive count: (text, the count when the syntax accepts it).
fn drive_count() -> impl Strategy<Value = (String, Option<usize>)> {
    let garbage = prop_oneof![
        Just("0"),
        Just("65"),
        Just("-1"),
        Just("-6"),
        Just(""),
        Just("6.0"),
        Just("1e1"),
        Just(" 6"),
        Just("6 "),
        Just("0x6"),
        Just("inf"),
        Just("NaN"),
        Just("18446744073709551616"),
        Just("99999999999999999999999999"),
        Just("\u{0666}"),
    ];
    prop_oneof![
        6 => (1usize..=8).prop_map(|n| (n.to_string(), Some(n))),
        1 => Just(("64".to_string(), Some(64))),
        1 => Just(("06".to_string(), Some(6))),
        2 => garbage.prop_map(|s| (s.to_string(), None)),
        1 => (65usize..100_000).prop_map(|n| (n.to_string(), None)),
    ]
}

/// A drive index of a bus of `n` drives: (text, valid).
fn drive_index(n: usize) -> impl Strategy<Value = (String, bool)> {
    prop_oneof![
        12 => (0..n).prop_map(|d| (d.to_string(), true)),
        1 => (n..n + 70).prop_map(|d| (d.to_string(), false)),
        1 => prop_oneof![
            Just("-1"),
            Just(""),
            Just("x"),
            Just("1.0"),
            Just("0x1"),
            Just("18446744073709551616"),
        ]
        .prop_map(|s| (s.to_string(), false)),
    ]
}

/// A process-data cycle: (text, valid). Valid ones are late (from 5000 cycles on) so
/// that a link loss or dropped frames do not hit the bring-up of `open`.
fn cycle() -> impl Strategy<Value = (String, bool)> {
    prop_oneof![
        8 => (5000u64..1_000_000).prop_map(|c| (c.to_string(), true)),
        1 => Just((u64::MAX.to_string(), true)),
        1 => prop_oneof![
            Just("-3"),
            Just(""),
            Just("1.5"),
            Just("x"),
            Just("1e3"),
            Just("18446744073709551616"),
        ]
        .prop_map(|s| (s.to_string(), false)),
    ]
}

/// An error code: (text, valid).
fn error_code() -> impl Strategy<Value = (String, bool)> {
    prop_oneof![
        any::<u16>().prop_map(|c| (c.to_string(), true)),
        any::<u16>().prop_map(|c| (format!("{c:#x}"), true)),
        any::<u16>().prop_map(|c| (format!("0X{c:X}"), true)),
        prop_oneof![
            Just("0x10000"),
            Just("65536"),
            Just(""),
            Just("-1"),
            Just("0x"),
            Just("0xg"),
        ]
        .prop_map(|s| (s.to_string(), false)),
    ]
}

/// Radians: (text, valid).
fn radians() -> impl Strategy<Value = (String, bool)> {
    prop_oneof![
        6 => (-3.0..3.0f64).prop_map(|r| (r.to_string(), true)),
        1 => prop_oneof![Just("1e300"), Just("-0"), Just("5e-324")]
            .prop_map(|s| (s.to_string(), true)),
        1 => prop_oneof![
            Just("nan"),
            Just("inf"),
            Just("-inf"),
            Just("1e400"),
            Just(""),
            Just("x"),
        ]
        .prop_map(|s| (s.to_string(), false)),
    ]
}

/// One option from the real option names with random, garbage or missing values, for a
/// bus of `n` drives.
fn sim_option(n: usize) -> impl Strategy<Value = SimOption> {
    let per_drive = prop_oneof![
        Just("stuck"),
        Just("fixedmap"),
        Just("notorque"),
        Just("noerrorcode")
    ];
    prop_oneof![
        3 => (drive_index(n), cycle(), proptest::option::of(error_code())).prop_map(
            |((d, dv), (c, cv), code)| match code {
                None => SimOption {
                    text: format!("fault={d}@{c}"),
                    valid: dv && cv,
                },
                Some((code, kv)) => SimOption {
                    text: format!("fault={d}@{c}:{code}"),
                    valid: dv && cv && kv,
                },
            }
        ),
        1 => drive_index(n).prop_map(|(d, _)| bad(format!("fault={d}"))),
        3 => (1u64..1000, proptest::option::of(cycle())).prop_map(|(k, from)| match from {
            // From cycle 0 on, every k-th frame would be lost during open: k huge.
            None => ok(format!("drop={}", k * 1_000_000)),
            Some((c, cv)) => SimOption {
                text: format!("drop={k}@{c}"),
                valid: cv,
            },
        }),
        1 => prop_oneof![Just("drop=0"), Just("drop=0@5000"), Just("drop=x"), Just("drop=5@")]
            .prop_map(|s| bad(s.to_string())),
        3 => cycle().prop_map(|(c, valid)| SimOption {
            text: format!("linkloss={c}"),
            valid,
        }),
        6 => (per_drive.clone(), drive_index(n)).prop_map(|(key, (d, valid))| SimOption {
            text: format!("{key}={d}"),
            valid,
        }),
        1 => per_drive.prop_map(|key| bad(key.to_string())),
        3 => (drive_index(n), radians()).prop_map(|((d, dv), (r, rv))| SimOption {
            text: format!("offset={d}:{r}"),
            valid: dv && rv,
        }),
        1 => drive_index(n).prop_map(|(d, _)| bad(format!("offset={d}"))),
        3 => Just(ok("nodc".to_string())),
        1 => prop_oneof![
            Just("nodc="),
            Just("nodc=1"),
            Just(""),
            Just("="),
            Just("bogus=1"),
            Just("NODC"),
            Just("Fault=0@5000"),
            Just(" nodc"),
            Just("nodc?"),
            Just("linkloss"),
        ]
        .prop_map(|s| bad(s.to_string())),
    ]
}

/// A `sim:` name: the text, and the drive count when the whole name is valid.
#[derive(Debug, Clone)]
struct SimName {
    text: String,
    drives: Option<usize>,
    options: Vec<SimOption>,
}

fn sim_name() -> impl Strategy<Value = SimName> {
    (
        drive_count(),
        prop::bool::weighted(0.1),
        prop::bool::weighted(0.1),
    )
        .prop_flat_map(|((count, drives), question, trailing)| {
            let n = drives.unwrap_or(DOF);
            (
                vec(sim_option(n), 0..6),
                Just((count, drives, question, trailing)),
            )
        })
        .prop_map(|(mut options, (count, drives, question, trailing))| {
            let mut text = format!("sim:{count}");
            // `sim:N?` and a trailing `&` are empty options.
            if trailing {
                options.push(bad(String::new()));
            }
            if question || !options.is_empty() {
                if options.is_empty() {
                    options.push(bad(String::new()));
                }
                text.push('?');
                text.push_str(
                    &options
                        .iter()
                        .map(|o| o.text.as_str())
                        .collect::<Vec<_>>()
                        .join("&"),
                );
            }
            let valid = drives.is_some() && options.iter().all(|o| o.valid);
            SimName {
                text,
                drives: drives.filter(|_| valid),
                options,
            }
        })
}

/// Opens a `sim:` name with a joint map onto drives 64..70, past any bus, so that the
/// bus of a valid name comes up and is refused, naming its drive count.
fn check_sim_name(name: &SimName) {
    let joints: Vec<TpjJointDrive> = (0..DOF as u32).map(|j| default_joint(64 + j)).collect();
    let config = TpjExecutorConfig {
        n_joints: joints.len(),
        joints: joints.as_ptr(),
        ..default_config()
    };
    let interface = CString::new(name.text.clone()).unwrap();
    let (status, _executor, message) = open(&interface, Some(&config));
    let Some(drives) = name.drives else {
        assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT, "{name:?}");
        assert!(message.contains("argument `interface`"), "{message}");
        // The first malformed option is quoted (none when the count is).
        if let Some(option) = name.options.iter().find(|o| !o.valid) {
            if message.contains("option `") {
                assert!(
                    message.contains(&format!("option `{}`", option.text)),
                    "{name:?}: {message}"
                );
            } else {
                assert!(message.contains("drive count"), "{name:?}: {message}");
            }
        }
        return;
    };
    assert_eq!(status, TpjStatus::TPJ_ERR_ETHERCAT, "{name:?}: {message}");
    assert!(
        message.contains(&format!(
            "joints[0] is on drive 64 but the bus has {drives} CiA-402 drives"
        )),
        "{name:?}: {message}"
    );
}

proptest! {
    #![proptest_config(config(40))]

    /// `sim:` names from the real option names with random and garbage values: a valid
    /// name opens a bus of its drive count; a malformed one is refused naming
    /// `interface` and quoting the first malformed option.
    #[test]
    fn sim_names_are_checked(name in sim_name()) {
        let _turn = turn();
        check_sim_name(&name);
    }
}

/// Opens a name that is not a valid `sim:` name: never a bus; an error naming
/// `interface` or quoting the name.
fn check_refused_name(bytes: &[u8]) {
    let interface = CString::new(bytes).expect("no NUL");
    let (status, executor, message) = open(&interface, None);
    assert!(executor.0.is_null(), "{bytes:?} opened");
    let text = String::from_utf8_lossy(bytes);
    assert!(!message.contains("panic"), "{bytes:?}: {message}");
    match status {
        TpjStatus::TPJ_ERR_INVALID_ARGUMENT => {
            assert!(message.contains("argument `interface`"), "{message}");
        }
        TpjStatus::TPJ_ERR_ETHERCAT => {
            assert!(
                std::str::from_utf8(bytes).is_ok() && message.contains(&*text),
                "{bytes:?}: {message}"
            );
        }
        other => panic!("{bytes:?}: unexpected {other:?}: {message}"),
    }
}

proptest! {
    #![proptest_config(config(120))]

    /// Random bytes (also invalid UTF-8), random text, and random text after `sim:`: a
    /// name that is no network interface of the host and no valid `sim:` name is refused.
    /// (A non-`sim:` name is taken for a network interface and opened as a raw socket.)
    #[test]
    fn random_names_are_refused(
        bytes in prop_oneof![
            vec(1u8..=255, 0..40),
            "[ -~]{0,40}".prop_map(String::into_bytes),
            "\\PC{0,5}".prop_map(String::into_bytes),
            "[a-z:?&=@0-9]{0,20}".prop_map(|s| format!("sim:{s}").into_bytes()),
            vec(1u8..=255, 0..20).prop_map(|b| [b"sim:".as_slice(), &b].concat()),
        ]
    ) {
        prop_assume!(!is_host_interface(&bytes));
        let valid_sim = std::str::from_utf8(&bytes)
            .is_ok_and(|s| tpj_emulator::SimSpec::parse(s).is_ok());
        prop_assume!(!valid_sim);
        let _turn = turn();
        check_refused_name(&bytes);
    }
}

/// Very long names: a `sim:` name with thousands of options opens (a later option
/// overrides an earlier one), a long malformed one is refused, naming `interface`.
#[test]
fn very_long_names() {
    let _turn = turn();
    let many = format!(
        "sim:2?{}",
        vec!["nodc&stuck=1&offset=0:0.5"; 2000].join("&")
    );
    let (status, _executor, message) = open(&CString::new(many).unwrap(), None);
    assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
    let long_count = format!("sim:{}", "9".repeat(100_000));
    check_refused_name(long_count.as_bytes());
    let long_option = format!("sim:6?{}", "x".repeat(100_000));
    check_refused_name(long_option.as_bytes());
}

/// Names at and beyond the 16 bytes of a Linux interface name (IFNAMSIZ, NUL included)
/// are refused naming the interface. Taken through ethercrab's raw-socket task, a name of
/// 17 bytes or more indexed past its 16-byte `ifreq` name and panicked on the bus
/// thread, which `tpj_executor_open` reported as "the bus thread ended during bring-up
/// by a panic".
#[test]
fn regression_a_long_interface_name_is_refused_without_a_panic() {
    let _turn = turn();
    for n in [15, 16, 17, 100, 10_000] {
        check_refused_name(&"tpj-no-such-nic-".repeat(n).as_bytes()[..n]);
    }
}

// ---------------------------------------------------------------------------------------
// 2. Executor configs
// ---------------------------------------------------------------------------------------

/// A config value and the name an error must give when it is rejected (`None`: valid).
type Field<T> = (T, Option<&'static str>);

fn f64_field(
    name: &'static str,
    valid: impl Strategy<Value = f64> + 'static,
    zero_ok: bool,
) -> impl Strategy<Value = Field<f64>> {
    let zero = if zero_ok { None } else { Some(name) };
    prop_oneof![
        24 => valid.prop_map(|v| (v, None)),
        1 => Just((0.0, zero)),
        1 => Just((-0.0, zero)),
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(-1.0),
            Just(-1e300),
            Just(-5e-324),
        ]
        .prop_map(move |v| (v, Some(name))),
    ]
}

/// A `TpjJointDrive` for joint `i`, on drive `i` with valid settings, or (one in nine)
/// hostile: any field may be invalid, the drive beyond the bus or another joint's. The
/// value and the names of the fields an error may give.
fn joint_drive(i: usize) -> impl Strategy<Value = (TpjJointDrive, Vec<String>)> {
    prop_oneof![8 => Just(false), 1 => Just(true)].prop_flat_map(move |hostile| {
        let positive = move |name: String| {
            let valid = prop_oneof![
                4 => 1e-3..1e9f64,
                1 => Just(f64::MAX),
                1 => Just(5e-324),
            ]
            .prop_map(|v| (v, None));
            if !hostile {
                return valid.boxed();
            }
            let invalid = prop_oneof![
                Just(0.0),
                Just(-0.0),
                Just(-1.0),
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(f64::NEG_INFINITY),
            ]
            .prop_map(move |v| (v, Some(name.clone())));
            prop_oneof![valid, invalid].boxed()
        };
        let drive = if hostile {
            prop_oneof![0u32..6, 6u32..100, Just(u32::MAX)].boxed()
        } else {
            Just(i as u32).boxed()
        };
        let direction = if hostile {
            prop_oneof![
                Just(1),
                Just(-1),
                Just(0),
                Just(2),
                Just(-2),
                Just(i32::MIN),
                Just(i32::MAX)
            ]
            .boxed()
        } else {
            prop_oneof![Just(1), Just(-1)].boxed()
        };
        (
            drive,
            direction,
            positive(format!("joints[{i}].counts_per_unit")),
            prop_oneof![Just(0i64), Just(i64::MIN), Just(i64::MAX), any::<i64>()],
            positive(format!("joints[{i}].following_error_limit")),
            positive(format!("joints[{i}].torque_per_unit")),
        )
            .prop_map(move |(drive, direction, cpu, offset, fel, tpu)| {
                let mut names: Vec<String> = [cpu.1, fel.1, tpu.1].into_iter().flatten().collect();
                if direction != 1 && direction != -1 {
                    names.push(format!("joints[{i}].direction"));
                }
                let joint = TpjJointDrive {
                    drive,
                    direction,
                    counts_per_unit: cpu.0,
                    offset_counts: offset,
                    following_error_limit: fel.0,
                    torque_per_unit: tpu.0,
                };
                (joint, names)
            })
    })
}

/// How `n_joints` and `joints` of a hostile config relate.
#[derive(Debug, Clone, Copy)]
enum JointCount {
    /// `n_joints` is the number of joints given (`joints` NULL when there are none).
    Given,
    /// `n_joints` is this (> 0) with `joints` NULL.
    Null(usize),
    /// `n_joints` is this (more than tpj drives) with a non-NULL `joints` that must not
    /// be read.
    Huge(usize),
}

/// A hostile config (its joints held by the case) and every name an error may give.
#[derive(Debug, Clone)]
struct HostileConfig {
    config: TpjExecutorConfig,
    joints: Vec<TpjJointDrive>,
    count: JointCount,
    invalid: Vec<String>,
}

#[expect(
    clippy::too_many_lines,
    reason = "one test of every argument of the executor's C functions"
)]
fn hostile_config() -> impl Strategy<Value = HostileConfig> {
    let struct_size = prop_oneof![
        30 => Just((std::mem::size_of::<TpjExecutorConfig>() as u32, None)),
        // Refused sizes only: a larger one would claim memory the struct does not have.
        1 => prop_oneof![
            Just(0u32),
            Just(4),
            Just(64),
            Just(std::mem::size_of::<TpjExecutorConfig>() as u32 - 8)
        ]
        .prop_map(|s| (s, Some("config->struct_size"))),
    ];
    // Periods that open quickly; longer valid ones (up to 4.29 s) take that long per
    // cycle of the bring-up.
    let period = prop_oneof![
        10 => prop_oneof![Just(250_000u64), Just(500_000), Just(1_000_000), Just(2_000_000)]
            .prop_map(|p| (p, None)),
        1 => prop_oneof![
            Just(0u64),
            Just(1),
            Just(99_999),
            Just(u64::from(u32::MAX) + 1),
            Just(u64::MAX),
        ]
        .prop_map(|p| (p, Some("cycle_period_ns"))),
    ];
    let counters = (
        prop_oneof![
            20 => prop_oneof![Just(1u32), Just(20), Just(u32::MAX), 2u32..1000]
                .prop_map(|v| (v, None)),
            1 => Just((0u32, Some("link_loss_cycles"))),
        ],
        prop_oneof![Just(0u32), Just(10), Just(u32::MAX), any::<u32>()],
        prop_oneof![Just(0u32), Just(10), Just(u32::MAX), any::<u32>()],
    );
    let scheduling = (
        // No SCHED_FIFO in a test on a shared machine: valid priorities are 0 only.
        prop_oneof![
            20 => Just((0i32, None)),
            1 => prop_oneof![Just(-1i32), Just(100), Just(i32::MIN), Just(i32::MAX)]
                .prop_map(|p| (p, Some("realtime_priority"))),
        ],
        prop_oneof![
            // A CPU the machine lacks (below 1024) degrades with a warning.
            20 => prop_oneof![Just(-1i32), Just(0), Just(1), Just(1023)].prop_map(|c| (c, None)),
            1 => prop_oneof![Just(-2i32), Just(i32::MIN), Just(1024), Just(4096), Just(i32::MAX)]
                .prop_map(|c| (c, Some("cpu"))),
        ],
        any::<i32>(),
        any::<i32>(),
    );
    let times = (
        f64_field("start_tolerance", 1e-6..1.0f64, false),
        f64_field("settle_time", 0.0..10.0f64, true),
        // A state timeout too short for the bring-up fails it (TPJ_ERR_ETHERCAT): valid
        // ones are long enough.
        f64_field(
            "state_timeout",
            prop_oneof![1.0..10.0f64, Just(1e300)],
            false,
        ),
        f64_field(
            "stop_ramp_time",
            prop_oneof![1e-3..5.0f64, Just(1e300)],
            false,
        ),
    );
    let timing = (
        prop_oneof![
            20 => prop_oneof![Just(1u64), Just(500_000), Just(u64::MAX), any::<u64>()]
                .prop_filter("nonzero", |v| *v > 0)
                .prop_map(|v| (v, None)),
            1 => Just((0u64, Some("overrun_threshold_ns"))),
        ],
        f64_field(
            "start_blend_time",
            prop_oneof![0.0..1.0f64, Just(1e300)],
            true,
        ),
        // At least one of the valid periods above (2 ms), at most a million of them.
        prop_oneof![
            20 => f64_field("fault_window", prop_oneof![0.002..1.0f64, Just(25.0)], false),
            1 => prop_oneof![Just(1e-4), Just(1e300)].prop_map(|v| (v, Some("fault_window"))),
        ],
        (any::<u32>(), any::<u32>()),
    );
    let joints = prop_oneof![
        2 => Just(0usize),
        1 => 1usize..8,
        2 => Just(DOF),
    ]
    .prop_flat_map(|n| (0..n).map(joint_drive).collect::<Vec<_>>());
    let count = prop_oneof![
        20 => Just(JointCount::Given),
        1 => (1usize..4).prop_map(JointCount::Null),
        1 => prop_oneof![Just(33usize), Just(usize::MAX), Just(1 << 40)].prop_map(JointCount::Huge),
    ];
    (
        struct_size,
        period,
        counters,
        scheduling,
        times,
        timing,
        joints,
        count,
    )
        .prop_map(
            |(size, period, counters, scheduling, times, timing, joints, count)| {
                let (joints, joint_names): (Vec<_>, Vec<_>) = joints.into_iter().unzip();
                let mut invalid: Vec<String> = [size.1, period.1, counters.0.1]
                    .into_iter()
                    .chain([scheduling.0.1, scheduling.1.1])
                    .chain([times.0.1, times.1.1, times.2.1, times.3.1])
                    .chain([timing.0.1, timing.1.1, timing.2.1])
                    .flatten()
                    .map(String::from)
                    .collect();
                invalid.extend(joint_names.into_iter().flatten());
                for (i, j) in joints.iter().enumerate() {
                    if joints[..i].iter().any(|o| o.drive == j.drive) {
                        invalid.push(format!("joints[{i}].drive"));
                    }
                }
                match count {
                    JointCount::Given => {}
                    JointCount::Null(_) => invalid.push("config->joints".into()),
                    JointCount::Huge(_) => invalid.push("config->n_joints".into()),
                }
                let config = TpjExecutorConfig {
                    struct_size: size.0,
                    fault_reset: scheduling.2,
                    cycle_period_ns: period.0,
                    n_joints: joints.len(),
                    joints: ptr::null(),
                    start_tolerance: times.0.0,
                    settle_time: times.1.0,
                    link_loss_cycles: counters.0.0,
                    lost_frame_budget: counters.1,
                    overrun_budget: counters.2,
                    distributed_clocks: scheduling.3,
                    state_timeout: times.2.0,
                    stop_ramp_time: times.3.0,
                    realtime_priority: scheduling.0.0,
                    cpu: scheduling.1.0,
                    lock_memory: 0,
                    overrun_threshold_ns: timing.0.0,
                    start_blend_time: timing.1.0,
                    lost_frame_run: timing.3.0,
                    overrun_run: timing.3.1,
                    fault_window: timing.2.0,
                };
                HostileConfig {
                    config,
                    joints,
                    count,
                    invalid,
                }
            },
        )
}

/// Opens `sim:6` with a hostile config: refused naming one of its invalid fields, or
/// opened when it has none. An opened bus whose joint map does not fit the 6-axis
/// trajectory refuses it before anything moves, naming the map.
fn check_config(h: &HostileConfig) {
    let mut config = h.config;
    (config.n_joints, config.joints) = match h.count {
        JointCount::Given if h.joints.is_empty() => (0, ptr::null()),
        JointCount::Given => (h.joints.len(), h.joints.as_ptr()),
        JointCount::Null(n) => (n, ptr::null()),
        JointCount::Huge(n) => (n, ptr::dangling()),
    };
    let (status, executor, message) = open(c"sim:6", Some(&config));
    if !h.invalid.is_empty() {
        assert!(
            matches!(
                status,
                TpjStatus::TPJ_ERR_INVALID_ARGUMENT | TpjStatus::TPJ_ERR_NULL_POINTER
            ),
            "{h:?}: {status:?} {message}"
        );
        assert!(
            h.invalid
                .iter()
                .any(|name| message.contains(&format!("{name}`"))),
            "{message} names none of {:?}",
            h.invalid
        );
        return;
    }
    if let Some(j) = h.joints.iter().position(|j| j.drive as usize >= DOF) {
        assert_eq!(status, TpjStatus::TPJ_ERR_ETHERCAT, "{h:?}: {message}");
        let drive = h.joints[j].drive;
        assert!(
            message.contains(&format!(
                "joints[{j}] is on drive {drive} but the bus has 6"
            )),
            "{message}"
        );
        return;
    }
    assert_eq!(status, TpjStatus::TPJ_OK, "{h:?}: {message}");
    if config.n_joints == 0 || config.n_joints == DOF {
        return;
    }
    let mut report = report_init();
    let (status, message) = execute(&executor, &c_trajectory(), &mut report);
    assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT, "{message}");
    assert!(message.contains("argument `joints`"), "{message}");
}

proptest! {
    #![proptest_config(config(60))]

    /// Hostile numbers in every field of `TpjExecutorConfig` and `TpjJointDrive`.
    #[test]
    fn executor_configs_are_checked(h in hostile_config()) {
        let _turn = turn();
        check_config(&h);
    }
}

/// NULL arguments of `tpj_executor_open` and of the default functions are named.
#[test]
fn null_arguments_are_named() {
    let mut out = garbage();
    let status = ffi("tpj_executor_open", || {
        // SAFETY: NULL is allowed and rejected.
        unsafe { tpj_executor_open(ptr::null(), ptr::null(), &mut out) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    assert!(last_error().contains("`interface`"), "{}", last_error());
    check_handle("tpj_executor_open", status, out);
    let status = ffi("tpj_executor_open", || {
        // SAFETY: NULL is allowed and rejected.
        unsafe { tpj_executor_open(c"sim:1".as_ptr(), ptr::null(), ptr::null_mut()) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    assert!(last_error().contains("`executor`"), "{}", last_error());
    let status = ffi("tpj_executor_config_init", || {
        // SAFETY: NULL is allowed and rejected.
        unsafe {
            tpj_executor_config_init(ptr::null_mut(), std::mem::size_of::<TpjExecutorConfig>())
        }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    let status = ffi("tpj_joint_drive_default", || {
        // SAFETY: NULL is allowed and rejected.
        unsafe { tpj_joint_drive_default(3, ptr::null_mut()) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    let status = ffi("tpj_exec_report_init", || {
        // SAFETY: NULL is allowed and rejected.
        unsafe { tpj_exec_report_init(ptr::null_mut(), std::mem::size_of::<TpjExecReport>()) }
    });
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    let t = c_trajectory();
    let mut report = report_init();
    for (executor, trajectory, report, name) in [
        (
            ptr::null(),
            ptr::from_ref(&t),
            &raw mut report,
            "`executor`",
        ),
        (
            ptr::dangling(),
            ptr::null(),
            &raw mut report,
            "`trajectory`",
        ),
        (
            ptr::dangling(),
            ptr::from_ref(&t),
            ptr::null_mut(),
            "`report`",
        ),
    ] {
        // The dangling executor is never read: the NULL argument after it is found first.
        let executor: *const TpjExecutor = if name == "`executor`" {
            executor
        } else {
            let _turn = turn();
            let (status, e, message) = open(c"sim:6", Some(&run_config()));
            assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
            let status = ffi("tpj_execute", || {
                // SAFETY: live handles, one NULL argument.
                unsafe { tpj_execute(e.0, trajectory, report) }
            });
            assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
            assert!(last_error().contains(name), "{}", last_error());
            continue;
        };
        let status = ffi("tpj_execute", || {
            // SAFETY: NULL executor, rejected first.
            unsafe { tpj_execute(executor, trajectory, report) }
        });
        assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
        assert!(last_error().contains(name), "{}", last_error());
    }
}

// ---------------------------------------------------------------------------------------
// 3. Hostile reports
// ---------------------------------------------------------------------------------------

/// How a case sets up its report and bus.
#[derive(Debug, Clone)]
struct HostileReport {
    struct_size: Option<u32>,
    record_capacity: usize,
    /// Which of the seven record buffers are given (only for a capacity that fits).
    buffers: [bool; 7],
    /// Open `sim:5` for the 6-axis trajectory.
    wrong_dof: bool,
}

/// Largest record capacity whose buffers a case allocates.
const MAX_ALLOCATED: usize = 4000;

fn hostile_report() -> impl Strategy<Value = HostileReport> {
    (
        prop_oneof![
            3 => Just(None),
            // Refused sizes only: a larger one would claim memory the report does not have.
            1 => prop_oneof![
                Just(0u32),
                Just(8),
                Just(std::mem::size_of::<TpjExecReport>() as u32 - 8)
            ]
            .prop_map(Some),
        ],
        prop_oneof![
            1 => Just(0usize),
            // The short trajectory runs about 450 cycles.
            3 => 1usize..400,
            1 => 600usize..MAX_ALLOCATED,
            1 => prop_oneof![Just(usize::MAX), Just(usize::MAX / 7), Just(1usize << 40)],
        ],
        any::<[bool; 7]>(),
        prop::bool::weighted(0.25),
    )
        .prop_map(
            |(struct_size, record_capacity, buffers, wrong_dof)| HostileReport {
                struct_size,
                record_capacity,
                buffers,
                wrong_dof,
            },
        )
}

/// Executes the short trajectory with a hostile report: a wrong size or a wrong dof is
/// refused naming it; otherwise the execution completes and records
/// min(capacity, cycles) cycles into the buffers given (none when NULL).
fn check_report(h: &HostileReport) {
    let drives = if h.wrong_dof { DOF - 1 } else { DOF };
    let interface = CString::new(sim_at_start(drives, &[])).unwrap();
    let (status, executor, message) = open(&interface, Some(&run_config()));
    assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
    let allocate = h.record_capacity <= MAX_ALLOCATED;
    let mut buffers: Vec<Option<Vec<f64>>> = h
        .buffers
        .iter()
        .enumerate()
        .map(|(i, &given)| {
            let per_cycle = if i == 0 { 1 } else { DOF };
            (given && allocate).then(|| vec![f64::NAN; h.record_capacity * per_cycle])
        })
        .collect();
    let mut report = report_init();
    report.record_capacity = h.record_capacity;
    let mut pointer = |i: usize| {
        buffers[i]
            .as_mut()
            .map_or(ptr::null_mut(), |b| b.as_mut_ptr())
    };
    report.time = pointer(0);
    report.commanded_position = pointer(1);
    report.commanded_velocity = pointer(2);
    report.commanded_torque = pointer(3);
    report.actual_position = pointer(4);
    report.actual_velocity = pointer(5);
    report.actual_torque = pointer(6);
    if let Some(size) = h.struct_size {
        report.struct_size = size;
    }
    let before = report;
    let (status, message) = execute(&executor, &c_trajectory(), &mut report);
    if h.struct_size.is_some() {
        assert_eq!(status, TpjStatus::TPJ_ERR_INVALID_ARGUMENT, "{message}");
        assert!(message.contains("`report->struct_size`"), "{message}");
        assert_eq!(report.recorded_cycles, before.recorded_cycles);
        return;
    }
    if h.wrong_dof {
        assert_eq!(status, TpjStatus::TPJ_ERR_ETHERCAT, "{message}");
        assert!(
            message.contains("5 CiA-402 drives") && message.contains("6 joints"),
            "{message}"
        );
        return;
    }
    assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
    assert_eq!(report.stop_status, TpjStatus::TPJ_OK as i32);
    assert!(report.cycles > 0);
    let recording = allocate && h.record_capacity > 0 && h.buffers.iter().any(|&b| b);
    let expected = if recording {
        h.record_capacity.min(report.cycles as usize)
    } else {
        0
    };
    assert_eq!(report.recorded_cycles, expected, "{} cycles", report.cycles);
    for (i, buffer) in buffers.iter().enumerate() {
        let Some(buffer) = buffer else { continue };
        let per_cycle = if i == 0 { 1 } else { DOF };
        let (filled, rest) = buffer.split_at(expected * per_cycle);
        // Actual velocity and torque are NaN where a drive does not map them.
        if i < 5 {
            // Commanded torque is NaN in the last cycles, while the drives are disabled.
            let finite = if i == 3 {
                let n = filled.iter().take_while(|v| v.is_finite()).count();
                assert!(filled[n..].iter().all(|v| v.is_nan()), "buffer {i}");
                n
            } else {
                filled.len()
            };
            assert!(filled[..finite].iter().all(|v| v.is_finite()), "buffer {i}");
        }
        assert!(
            rest.iter().all(|v| v.is_nan()),
            "buffer {i} written past the record"
        );
    }
}

proptest! {
    #![proptest_config(config(8))]

    /// Hostile report structs: wrong sizes, huge capacities with NULL buffers, small
    /// capacities, and a trajectory whose dof the bus does not have.
    #[test]
    fn execution_reports_are_checked(h in hostile_report()) {
        let _turn = turn();
        check_report(&h);
    }
}

// ---------------------------------------------------------------------------------------
// 4. Fault combinations
// ---------------------------------------------------------------------------------------

/// Random injected faults on a short execution on `sim:6`, drives at the start.
fn faults() -> impl Strategy<Value = Vec<String>> {
    let drive = || 0usize..DOF;
    vec(
        prop_oneof![
            (drive(), 0u64..450, proptest::option::of(any::<u16>())).prop_map(|(d, c, code)| {
                match code {
                    Some(code) => format!("fault={d}@{c}:{code:#x}"),
                    None => format!("fault={d}@{c}"),
                }
            }),
            (1u64..8, 0u64..450).prop_map(|(k, c)| format!("drop={k}@{c}")),
            (0u64..450).prop_map(|c| format!("linkloss={c}")),
            drive().prop_map(|d| format!("stuck={d}")),
            drive().prop_map(|d| format!("fixedmap={d}")),
            drive().prop_map(|d| format!("notorque={d}")),
            drive().prop_map(|d| format!("noerrorcode={d}")),
        ],
        1..4,
    )
}

/// Record capacity of a fault case: more than any of its executions runs.
const FAULT_RECORD: usize = 20_000;

/// Link-loss window of a fault case: short, since a lost frame is waited for half of it
/// (a stop for dropped frames then ends sooner).
const FAULT_LINK_LOSS: u32 = 20;

/// The statuses `tpj_execute` documents for an execution that started.
const STOP_STATUSES: [TpjStatus; 9] = [
    TpjStatus::TPJ_OK,
    TpjStatus::TPJ_ERR_SAFETY,
    TpjStatus::TPJ_ERR_STOPPED,
    TpjStatus::TPJ_ERR_DRIVE_FAULT,
    TpjStatus::TPJ_ERR_LINK_LOST,
    TpjStatus::TPJ_ERR_LOST_FRAMES,
    TpjStatus::TPJ_ERR_FOLLOWING_ERROR,
    TpjStatus::TPJ_ERR_OVERRUN,
    TpjStatus::TPJ_ERR_DRIVE_STATE,
];

/// Runs the faults through the C functions (status, report) and through
/// `tpj_ethercat::Executor` (the drives' final statuswords, which the C report does not
/// carry).
fn check_faults(faults: &[String]) {
    let interface = sim_at_start(DOF, faults);
    let no_error_code = |d: i32| faults.contains(&format!("noerrorcode={d}"));
    {
        let c_interface = CString::new(interface.clone()).unwrap();
        let config = TpjExecutorConfig {
            link_loss_cycles: FAULT_LINK_LOSS,
            ..run_config()
        };
        let (status, executor, message) = open(&c_interface, Some(&config));
        assert_eq!(status, TpjStatus::TPJ_OK, "{interface}: {message}");
        let mut time = vec![f64::NAN; FAULT_RECORD];
        let mut report = TpjExecReport {
            record_capacity: time.len(),
            time: time.as_mut_ptr(),
            ..report_init()
        };
        let (status, message) = execute(&executor, &c_trajectory(), &mut report);
        assert!(
            STOP_STATUSES.contains(&status),
            "{interface}: {status:?} {message}"
        );
        assert_eq!(report.stop_status, status as i32, "{interface}: {message}");
        assert!(report.recorded_cycles as u64 <= report.cycles, "{report:?}");
        // KNOWN BUG (see `regression_a_stop_under_heavy_frame_loss_is_recorded`): a stop
        // for lost frames can outlast the record tpj allocates.
        if status != TpjStatus::TPJ_ERR_LOST_FRAMES {
            assert_eq!(report.recorded_cycles as u64, report.cycles, "{interface}");
        }
        if status == TpjStatus::TPJ_ERR_DRIVE_FAULT {
            assert!((0..DOF as i32).contains(&report.fault_drive), "{report:?}");
            assert_ne!(report.fault_statusword & (1 << 3), 0, "{report:?}");
            if no_error_code(report.fault_drive) {
                assert_eq!(report.fault_error_code, -1, "{report:?}");
            } else {
                assert!(
                    (0..=0xFFFF).contains(&report.fault_error_code),
                    "{report:?}"
                );
            }
        }
        if report.fault_drive == -1 {
            assert_eq!((report.fault_statusword, report.fault_error_code), (0, -1));
        }
    }
    let config = ExecutorConfig {
        link_loss_cycles: FAULT_LINK_LOSS,
        ..run_config_rust()
    };
    let executor =
        industrial6::open_sim(&interface, &config).unwrap_or_else(|e| panic!("{interface}: {e}"));
    let report = executor
        .execute(trajectory(), 0)
        .unwrap_or_else(|e| panic!("{interface}: {e}"));
    executor.close();
    assert!(STOP_STATUSES.contains(&TpjStatus::from(report.stop_reason)));
    if report.stop_reason != StopReason::LinkLost {
        assert_eq!(report.final_statuswords.len(), DOF);
        for (d, &sw) in report.final_statuswords.iter().enumerate() {
            let state = State::from_statusword(sw);
            assert!(
                matches!(state, State::SwitchOnDisabled | State::Fault),
                "{interface}: drive {d} ended in {state:?} ({sw:#06x}): {}",
                report.detail
            );
        }
    }
}

proptest! {
    #![proptest_config(config(8))]

    /// Random combinations of injected faults end in a documented status, repeated in
    /// the report, with every drive disabled.
    #[test]
    fn fault_combinations_end_safely(faults in faults()) {
        let _turn = turn();
        check_faults(&faults);
    }
}

/// `tpj_joint_drive_default` gives the Rust defaults.
#[test]
fn the_c_joint_default_is_the_rust_one() {
    let c = default_joint(4);
    let rust = JointDrive {
        drive: 4,
        ..JointDrive::default()
    };
    assert_eq!(c.drive as usize, rust.drive);
    assert_eq!(c.direction, i32::from(rust.direction));
    assert_eq!(c.counts_per_unit, rust.counts_per_unit);
    assert_eq!(c.offset_counts, rust.offset_counts);
    assert_eq!(c.following_error_limit, rust.following_error_limit);
    assert_eq!(c.torque_per_unit, rust.torque_per_unit);
}

/// Regression: the record was sized for the trajectory, the settle time, the stop ramp
/// time in cycles and two state timeouts, but the stop ramp advances per command sent,
/// and while frames are lost no command goes out. On `sim:6` (drives at the start) with
/// `drop=4@71`, `link_loss_cycles` 100 and `state_timeout` 0.5 s, the execution stopped
/// for lost frames after 2874 cycles of which 1664 were recorded although the caller
/// gave room for 20000. The record now holds as many cycles as the caller asks for.
/// (One frame in four is 25 per 100 ms window: above a budget of 20 per window.)
#[test]
fn regression_a_stop_under_heavy_frame_loss_is_recorded() {
    let _turn = turn();
    let interface = CString::new(sim_at_start(DOF, &["drop=4@71".to_string()])).unwrap();
    let config = TpjExecutorConfig {
        lost_frame_budget: 20,
        ..run_config()
    };
    let (status, executor, message) = open(&interface, Some(&config));
    assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
    let mut time = vec![f64::NAN; FAULT_RECORD];
    let mut report = TpjExecReport {
        record_capacity: time.len(),
        time: time.as_mut_ptr(),
        ..report_init()
    };
    let (status, message) = execute(&executor, &c_trajectory(), &mut report);
    assert_eq!(status, TpjStatus::TPJ_ERR_LOST_FRAMES, "{message}");
    assert!(report.cycles < FAULT_RECORD as u64, "{report:?}");
    assert_eq!(report.recorded_cycles as u64, report.cycles, "{report:?}");
}

/// Regression: with a valid but long `settle_time` (1e9 s) and ten cycles of recording
/// asked for, `tpj_execute` sized the record by the whole run and refused with
/// "invalid argument `record`" (no argument of the C API). It now records what
/// `record_capacity` asks for.
#[test]
fn regression_a_long_settle_time_with_a_small_record_is_named() {
    let _turn = turn();
    let interface = CString::new(sim_at_start(DOF, &[])).unwrap();
    let config = TpjExecutorConfig {
        settle_time: 1e9,
        ..run_config()
    };
    let (status, executor, message) = open(&interface, Some(&config));
    assert_eq!(status, TpjStatus::TPJ_OK, "{message}");
    let mut time = vec![f64::NAN; 10];
    let mut report = TpjExecReport {
        record_capacity: time.len(),
        time: time.as_mut_ptr(),
        ..report_init()
    };
    // Accepted, it holds the end for 1e9 s: stopped after a second.
    let handle = executor.0 as usize;
    let stopper = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_secs(1));
        // SAFETY: the executor outlives this thread (joined below); stop may be called
        // from any thread.
        unsafe { tpj_executor_stop(handle as *const TpjExecutor) }
    });
    let (status, message) = execute(&executor, &c_trajectory(), &mut report);
    assert_eq!(stopper.join().unwrap(), TpjStatus::TPJ_OK);
    match status {
        TpjStatus::TPJ_ERR_INVALID_ARGUMENT => assert!(
            message.contains("`settle_time`") || message.contains("`report->record_capacity`"),
            "{message}"
        ),
        _ => {
            assert_eq!(status, TpjStatus::TPJ_ERR_STOPPED, "{message}");
            assert_eq!(report.recorded_cycles, 10);
        }
    }
}
