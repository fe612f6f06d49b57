//! The emulated EtherCAT bus driven by ethercrab's MainDevice: discovery and EEPROM,
//! SDOs and aborts, AL states up to OP, process data and working counters, distributed
//! clocks, injected bus faults, and the raw-socket server on a veth pair (root only).

use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::{self, JoinHandle};
use std::time::Duration;

use ethercrab::error::{CoeAbortCode, Error as EcError, MailboxError, TimeoutError};
use ethercrab::std::ethercat_now;
use ethercrab::subdevice_group::DcConfiguration;
use ethercrab::{
    DcSupport, DcSync, MainDevice, MainDeviceConfig, PduStorage, RetryBehaviour, SubDeviceState,
    Timeouts,
};
use futures_lite::future::block_on;
use tpj_emulator::application::Application;
use tpj_emulator::bus::HOP_DELAY_NS;
use tpj_emulator::io_device::IoDevice;
use tpj_emulator::{BusFaults, EmulatedBus, SimSpec, in_process, raw_socket};

const MAX_SUBDEVICES: usize = 8;
const MAX_PDI: usize = 128;
type Storage = PduStorage<16, { PduStorage::element_size(1100) }>;

/// Generous timeouts; `pdu` is what a lost frame costs.
fn timeouts(pdu: Duration) -> Timeouts {
    Timeouts {
        state_transition: Duration::from_secs(5),
        pdu,
        eeprom: Duration::from_secs(1),
        wait_loop_delay: Duration::from_millis(1),
        mailbox_echo: Duration::from_secs(1),
        mailbox_response: Duration::from_secs(2),
    }
}

fn config() -> MainDeviceConfig {
    MainDeviceConfig {
        dc_static_sync_iterations: 200,
        ..MainDeviceConfig::default()
    }
}

/// `n` I/O devices named "Emulated IO <position>".
fn io_bus(n: usize, faults: BusFaults) -> EmulatedBus {
    let devices = (0..n)
        .map(|i| {
            let device = IoDevice::new(i as u32).named(format!("Emulated IO {i}"));
            Box::new(device) as Box<dyn Application>
        })
        .collect();
    EmulatedBus::new(devices, faults)
}

/// A MainDevice whose network is `bus`, run by the in-process link on its own thread.
fn connect(
    bus: EmulatedBus,
    pdu_timeout: Duration,
) -> (MainDevice<'static>, JoinHandle<EmulatedBus>) {
    let storage: &'static Storage = Box::leak(Box::new(Storage::new()));
    let (tx, rx, pdu_loop) = storage.try_split().expect("fresh storage");
    let link = thread::spawn(move || {
        let mut bus = bus;
        in_process::run(&mut bus, tx, rx);
        bus
    });
    (
        MainDevice::new(pdu_loop, timeouts(pdu_timeout), config()),
        link,
    )
}

/// Stops the link and hands the bus back.
fn disconnect(maindevice: MainDevice<'static>, link: JoinHandle<EmulatedBus>) -> EmulatedBus {
    // SAFETY: no frame is in flight and no group of this MainDevice is used afterwards.
    unsafe { maindevice.release_all() };
    link.join().expect("link thread")
}

fn abort_code(result: Result<impl std::fmt::Debug, EcError>) -> CoeAbortCode {
    match result {
        Err(EcError::Mailbox(MailboxError::Aborted { code, .. })) => code,
        other => panic!("expected an SDO abort, got {other:?}"),
    }
}

/// Discovery, EEPROM identity and name, SDOs, SAFE-OP and OP with process data.
fn discover_and_exchange(n: usize) {
    let (md, link) = connect(io_bus(n, BusFaults::default()), Duration::from_millis(200));
    block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init");
        assert_eq!(group.len(), n);
        for (i, sd) in group.iter(&md).enumerate() {
            let name = format!("Emulated IO {i}");
            assert_eq!(sd.name(), name);
            assert_eq!(sd.configured_address(), 0x1000 + i as u16);
            let id = sd.identity();
            assert_eq!(
                (id.vendor_id, id.product_id, id.revision, id.serial),
                (0x0ECA, 0x0406, 1, i as u32)
            );
            assert_eq!(sd.dc_support(), DcSupport::Bits64);
            // Expedited downloads and uploads of 1, 2 and 4 bytes.
            sd.sdo_write(0x2000, 1, 0x5Au8 + i as u8).await.unwrap();
            sd.sdo_write(0x2000, 2, 0xBEEFu16 ^ i as u16).await.unwrap();
            sd.sdo_write(0x2000, 3, 0xDEAD_0000u32 + i as u32)
                .await
                .unwrap();
            assert_eq!(sd.sdo_read::<u8>(0x2000, 1).await.unwrap(), 0x5A + i as u8);
            assert_eq!(
                sd.sdo_read::<u16>(0x2000, 2).await.unwrap(),
                0xBEEF ^ i as u16
            );
            assert_eq!(
                sd.sdo_read::<u32>(0x2000, 3).await.unwrap(),
                0xDEAD_0000 + i as u32
            );
            assert_eq!(sd.sdo_read::<u32>(0x1018, 4).await.unwrap(), i as u32);
            // A 13-byte string: normal upload.
            let text: [u8; 13] = sd.sdo_read(0x1008, 0).await.unwrap();
            assert_eq!(&text, name.as_bytes());
            // Aborts.
            assert_eq!(
                abort_code(sd.sdo_read::<u32>(0x1234, 0).await),
                CoeAbortCode::NotFound
            );
            assert_eq!(
                abort_code(sd.sdo_read::<u8>(0x2000, 9).await),
                CoeAbortCode::SubIndexNotFound
            );
            assert_eq!(
                abort_code(sd.sdo_write(0x1C12, 1, 0x1601u16).await),
                CoeAbortCode::ReadOnlyWrite
            );
            assert_eq!(
                abort_code(sd.sdo_write(0x2000, 2, 1u8).await),
                CoeAbortCode::DataLengthMismatch
            );
        }

        let group = group.into_safe_op(&md).await.expect("SAFE-OP");
        for round in 0..3u16 {
            let response = group.tx_rx(&md).await.expect("tx_rx in SAFE-OP");
            // The outputs SyncManager is off in SAFE-OP: each device counts its read only.
            assert_eq!(usize::from(response.working_counter), n);
            for sd in group.iter(&md) {
                assert_eq!(sd.outputs_raw().len(), 4);
                let inputs = sd.inputs_raw();
                assert_eq!(inputs.len(), 6);
                assert_eq!(&inputs[..4], &[0; 4], "SAFE-OP outputs are not applied");
                // The inputs of round r come from exchange r - 1 (none before round 1).
                let cycle = u16::from_le_bytes([inputs[4], inputs[5]]);
                assert_eq!(cycle, round.saturating_sub(1));
                // The PDI lock is not reentrant: release the inputs before writing.
                drop(inputs);
                sd.outputs_raw_mut().copy_from_slice(&[1, 2, 3, 4]);
            }
        }

        let group = group.into_op(&md).await.expect("OP");
        for round in 0..4u32 {
            for (i, sd) in group.iter(&md).enumerate() {
                let value = 0xA000_0000 + (round << 8) + i as u32;
                sd.outputs_raw_mut().copy_from_slice(&value.to_le_bytes());
            }
            let response = group.tx_rx(&md).await.expect("tx_rx in OP");
            assert_eq!(usize::from(response.working_counter), 3 * n);
            assert!(
                response
                    .subdevice_states
                    .iter()
                    .all(|s| *s == SubDeviceState::Op)
            );
            for (i, sd) in group.iter(&md).enumerate() {
                let echo = u32::from_le_bytes(sd.inputs_raw()[..4].try_into().unwrap());
                // Feedback lags one cycle: the inputs carry the previous round's outputs.
                let expected = match round {
                    0 => 0,
                    r => 0xA000_0000 + ((r - 1) << 8) + i as u32,
                };
                assert_eq!(echo, expected, "device {i}, round {round}");
            }
        }
        // Back down: OP -> SAFE-OP -> PRE-OP -> INIT.
        let group = group.into_safe_op(&md).await.expect("SAFE-OP again");
        let group = group.into_pre_op(&md).await.expect("PRE-OP again");
        group.into_init(&md).await.expect("INIT");
    });
    let bus = disconnect(md, link);
    assert_eq!(bus.len(), n);
    assert_eq!(bus.process_data_cycles(), 4);
}

#[test]
fn one_device() {
    discover_and_exchange(1);
}

#[test]
fn six_devices() {
    discover_and_exchange(6);
}

#[test]
fn distributed_clocks() {
    let n = 6;
    let (md, link) = connect(io_bus(n, BusFaults::default()), Duration::from_millis(200));
    block_on(async {
        let mut group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init");
        for (i, mut sd) in group.iter_mut(&md).enumerate() {
            assert_eq!(sd.dc_support(), DcSupport::Bits64);
            // Each hop adds one emulated propagation delay.
            assert_eq!(u64::from(sd.propagation_delay()), i as u64 * HOP_DELAY_NS);
            sd.set_dc_sync(DcSync::Sync0);
        }
        for sd in group.iter(&md).skip(1) {
            // The static drift compensation left every clock on the reference's (the
            // first device's) time.
            let difference = sd.register_read::<u32>(0x092Cu16).await.unwrap();
            assert_eq!(
                difference & 0x7FFF_FFFF,
                0,
                "{:#06x}",
                sd.configured_address()
            );
        }
        let period = Duration::from_millis(1);
        let group = group
            .into_pre_op_pdi(&md)
            .await
            .expect("PRE-OP with PDI")
            .configure_dc_sync(
                &md,
                DcConfiguration {
                    start_delay: Duration::from_millis(10),
                    sync0_period: period,
                    sync0_shift: Duration::ZERO,
                },
            )
            .await
            .expect("DC sync")
            .into_safe_op(&md)
            .await
            .expect("SAFE-OP")
            .into_op(&md)
            .await
            .expect("OP");
        for sd in group.iter(&md) {
            assert_eq!(sd.register_read::<u8>(0x0981u16).await.unwrap(), 0x03);
            assert_eq!(sd.register_read::<u32>(0x09A0u16).await.unwrap(), 1_000_000);
        }
        let mut previous = 0;
        for _ in 0..5 {
            let before = ethercat_now();
            let response = group.tx_rx_dc(&md).await.expect("tx_rx_dc");
            let after = ethercat_now();
            assert_eq!(usize::from(response.working_counter), 3 * n);
            let time = response.extra.dc_system_time;
            // The DC system time runs on the master's clock: ethercrab sets each offset
            // to its `now` minus the latched receive time, so the DC time leads by the
            // time that passed between latching and `now` (a few frames; 50 ms of slack
            // for a loaded machine).
            assert!(
                time + 1_000_000 >= before && time <= after + 50_000_000,
                "DC time {time} outside [{before} - 1 ms, {after} + 50 ms]"
            );
            assert!(time > previous);
            previous = time;
            assert!(response.extra.next_cycle_wait <= period);
            assert_eq!(
                response.extra.cycle_start_offset.as_nanos() as u64,
                time % 1_000_000
            );
            thread::sleep(Duration::from_micros(300));
        }
    });
    disconnect(md, link);
}

#[test]
fn devices_without_distributed_clocks() {
    let n = 3;
    let faults = BusFaults {
        no_dc: true,
        ..BusFaults::default()
    };
    let (md, link) = connect(io_bus(n, faults), Duration::from_millis(200));
    block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init");
        for sd in group.iter(&md) {
            assert_eq!(sd.dc_support(), DcSupport::None);
            assert_eq!(sd.propagation_delay(), 0);
            // DC registers do not exist: the read is not answered.
            assert!(matches!(
                sd.register_read::<u64>(0x0910u16).await,
                Err(EcError::WorkingCounter { .. })
            ));
        }
        let group = group.into_op(&md).await.expect("OP");
        let response = group.tx_rx(&md).await.expect("tx_rx");
        assert_eq!(usize::from(response.working_counter), 3 * n);
        let error = group
            .into_safe_op(&md)
            .await
            .expect("SAFE-OP")
            .into_pre_op(&md)
            .await
            .expect("PRE-OP")
            .configure_dc_sync(&md, DcConfiguration::default())
            .await
            .err();
        assert!(
            matches!(error, Some(EcError::DistributedClock(_))),
            "{error:?}"
        );
    });
    disconnect(md, link);
}

/// Runs `cycles` process-data cycles in OP on a bus with `faults`; the cycles whose
/// `tx_rx` failed with a PDU timeout.
fn lost_cycles(faults: BusFaults, cycles: u64) -> (Vec<u64>, EmulatedBus) {
    let (md, link) = connect(io_bus(2, faults), Duration::from_millis(20));
    let lost = block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init")
            .into_op(&md)
            .await
            .expect("OP");
        let mut lost = Vec::new();
        for cycle in 0..cycles {
            match group.tx_rx(&md).await {
                Ok(response) => assert_eq!(response.working_counter, 6),
                Err(EcError::Timeout(TimeoutError::Pdu)) => lost.push(cycle),
                Err(e) => panic!("cycle {cycle}: {e}"),
            }
        }
        lost
    });
    (lost, disconnect(md, link))
}

#[test]
fn drop_every_loses_exactly_those_cycles() {
    let faults = BusFaults {
        drop_every: 5,
        drop_from: 3,
        ..BusFaults::default()
    };
    let (lost, bus) = lost_cycles(faults, 20);
    assert_eq!(lost, [3, 8, 13, 18]);
    assert_eq!(bus.process_data_cycles(), 20);
}

#[test]
fn link_loss_loses_everything_from_its_cycle() {
    let spec = SimSpec::parse("sim:2?linkloss=7").unwrap();
    let (lost, bus) = lost_cycles(spec.bus, 12);
    assert_eq!(lost, [7, 8, 9, 10, 11]);
    assert_eq!(bus.process_data_cycles(), 12);
}

#[test]
fn link_loss_also_stops_mailbox_traffic() {
    let faults = BusFaults {
        link_loss_at: Some(0),
        ..BusFaults::default()
    };
    let (md, link) = connect(io_bus(1, faults), Duration::from_millis(20));
    block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init")
            .into_op(&md)
            .await
            .expect("OP");
        assert!(group.tx_rx(&md).await.is_err());
        let sd = group.subdevice(&md, 0).unwrap();
        assert!(sd.sdo_read::<u8>(0x2000, 1).await.is_err());
    });
    disconnect(md, link);
}

#[test]
fn six_servos_reach_op() {
    let spec = SimSpec::parse("sim:6").unwrap();
    let (md, link) = connect(EmulatedBus::from_spec(&spec), Duration::from_millis(200));
    block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, 256>(ethercat_now)
            .await
            .expect("init");
        assert_eq!(group.len(), 6);
        let group = group.into_op(&md).await.expect("OP");
        for _ in 0..3 {
            let response = group.tx_rx(&md).await.expect("tx_rx");
            assert_eq!(response.working_counter, 18);
            assert!(
                response
                    .subdevice_states
                    .iter()
                    .all(|s| *s == SubDeviceState::Op)
            );
        }
        for sd in group.iter(&md) {
            assert!(!sd.inputs_raw().is_empty());
            assert!(!sd.outputs_raw().is_empty());
        }
    });
    let bus = disconnect(md, link);
    assert!((0..6).all(|i| bus.al_state(i) == Some(tpj_emulator::application::AlState::Op)));
}

/// Runs `ip` with `args`; whether it succeeded.
fn ip(args: &[&str]) -> bool {
    Command::new("ip")
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|status| status.success())
}

/// Deletes the veth pair when dropped, also when the test fails.
struct VethPair;

impl Drop for VethPair {
    fn drop(&mut self) {
        ip(&["link", "del", "tpjemu0"]);
    }
}

#[test]
fn raw_socket_serves_ethercrab_over_veth() {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        println!("skipped: serving on a veth pair needs root");
        return;
    }
    ip(&["link", "del", "tpjemu0"]);
    if !ip(&[
        "link", "add", "tpjemu0", "type", "veth", "peer", "name", "tpjemu1",
    ]) {
        println!("skipped: `ip link add tpjemu0 type veth peer name tpjemu1` failed");
        return;
    }
    let _pair = VethPair;
    assert!(ip(&["link", "set", "tpjemu0", "up"]) && ip(&["link", "set", "tpjemu1", "up"]));

    let stop = Arc::new(AtomicBool::new(false));
    let server = {
        let stop = stop.clone();
        thread::spawn(move || {
            let mut bus = io_bus(3, BusFaults::default());
            raw_socket::serve("tpjemu1", &mut bus, &stop).map(|()| bus)
        })
    };
    let storage: &'static Storage = Box::leak(Box::new(Storage::new()));
    let (tx, rx, pdu_loop) = storage.try_split().expect("fresh storage");
    let task = ethercrab::std::tx_rx_task("tpjemu0", tx, rx).expect("open tpjemu0");
    let master_link = thread::spawn(move || block_on(task));
    // The server may not have bound its socket yet when the first frame goes out.
    let config = MainDeviceConfig {
        retry_behaviour: RetryBehaviour::Count(5),
        ..config()
    };
    let md = MainDevice::new(pdu_loop, timeouts(Duration::from_millis(200)), config);
    block_on(async {
        let group = md
            .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercat_now)
            .await
            .expect("init over veth");
        assert_eq!(group.len(), 3);
        assert_eq!(group.subdevice(&md, 2).unwrap().name(), "Emulated IO 2");
        let group = group.into_op(&md).await.expect("OP over veth");
        let response = group.tx_rx(&md).await.expect("tx_rx over veth");
        assert_eq!(response.working_counter, 9);
    });
    // SAFETY: no frame is in flight and no group is used afterwards.
    unsafe { md.release_all() };
    master_link
        .join()
        .expect("master link")
        .expect("master link result");
    stop.store(true, Ordering::Relaxed);
    let bus = server.join().expect("server thread").expect("serve");
    assert!(bus.process_data_cycles() >= 1);
    assert!(
        raw_socket::serve("tpjemu-none", &mut io_bus(1, BusFaults::default()), &stop)
            .unwrap_err()
            .to_string()
            .contains("tpjemu-none")
    );
}
