//! EtherCAT frames (ETG.1000.4 §5.3/§5.4) and how one ESC processes them on the fly.
//!
//! Layout: Ethernet header (destination, source, EtherType 0x88A4), EtherCAT header
//! (UNSIGNED16: bits 0..10 length of the datagrams, bits 12..15 type, 1 = DLPDU), then
//! datagrams: command (1), index (1), address (4: ADP and ADO, or a 32-bit logical
//! address), length (bits 0..10), circulating (bit 14) and more-follows (bit 15) bits
//! (2), IRQ (2), data (length bytes), working counter (2). All little-endian.
//!
//! Every ESC of the ring processes every datagram as the frame passes:
//! - auto-increment commands (APxx, ARMW) and broadcasts (Bxx) increment ADP; APxx and
//!   ARMW address the ESC that sees ADP = 0;
//! - configured-address commands (FPxx, FRMW) address the ESC whose station address (or
//!   enabled alias) is ADP;
//! - logical commands (LRD, LWR, LRW) go through the ESC's FMMUs;
//! - ARMW/FRMW: the addressed ESC reads, every other ESC writes what it read.
//!
//! Working counter: +1 for a successful read, +1 for a successful write of a write
//! command, +2 for the write part of a read-write command (so +3 when both parts of
//! APRW/FPRW/BRW/LRW succeed); ARMW/FRMW count +1 per reading or writing ESC. The
//! circulating bit is passed through unchanged: every ESC's port 0 is connected, so none
//! marks or destroys a circulating frame.

use std::ops::Range;

use super::dc::FrameTiming;
use super::esc::{Access, Esc, PhysicalOp, ReadMode};

pub use tpj_fieldbus::ETHERTYPE;
/// Bytes of the Ethernet header (no VLAN tag).
pub const ETHERNET_HEADER: usize = 14;
/// Bytes of the EtherCAT header.
const ETHERCAT_HEADER: usize = 2;
/// Bytes of a datagram header.
const DATAGRAM_HEADER: usize = 10;
/// Bytes of the working counter after a datagram's data.
const WKC_LEN: usize = 2;
/// EtherCAT header type of DLPDU frames.
const TYPE_DLPDU: u16 = 1;
/// Datagram length field: length bits, more-follows bit.
const LEN_MASK: u16 = 0x07FF;
const MORE_FOLLOWS: u16 = 0x8000;
/// The most data bytes one datagram can carry (its 11-bit length field).
pub const MAX_DATAGRAM_DATA: usize = LEN_MASK as usize;

/// Physical accesses of the commands.
const READ: PhysicalOp = PhysicalOp {
    read: ReadMode::Replace,
    write: false,
};
const WRITE: PhysicalOp = PhysicalOp {
    read: ReadMode::None,
    write: true,
};
const READ_WRITE: PhysicalOp = PhysicalOp {
    read: ReadMode::Replace,
    write: true,
};
const BROADCAST_READ: PhysicalOp = PhysicalOp {
    read: ReadMode::Or,
    write: false,
};
const BROADCAST_READ_WRITE: PhysicalOp = PhysicalOp {
    read: ReadMode::Or,
    write: true,
};

/// EtherCAT command codes (ETG.1000.4 Table 12).
mod command {
    pub const APRD: u8 = 0x01;
    pub const APWR: u8 = 0x02;
    pub const APRW: u8 = 0x03;
    pub const FPRD: u8 = 0x04;
    pub const FPWR: u8 = 0x05;
    pub const FPRW: u8 = 0x06;
    pub const BRD: u8 = 0x07;
    pub const BWR: u8 = 0x08;
    pub const BRW: u8 = 0x09;
    pub const LRD: u8 = 0x0A;
    pub const LWR: u8 = 0x0B;
    pub const LRW: u8 = 0x0C;
    pub const ARMW: u8 = 0x0D;
    pub const FRMW: u8 = 0x0E;
}

/// The byte range of the datagrams in Ethernet `frame`, if it is a well-formed EtherCAT
/// DLPDU frame: EtherType 0x88A4, type 1, and a chain of datagrams (linked by the
/// more-follows bits) that fits exactly in the declared length.
pub fn datagrams(frame: &[u8]) -> Option<Range<usize>> {
    let ethertype = u16::from_be_bytes([*frame.get(12)?, *frame.get(13)?]);
    let header = u16::from_le_bytes([*frame.get(14)?, *frame.get(15)?]);
    if ethertype != ETHERTYPE || header >> 12 != TYPE_DLPDU {
        return None;
    }
    let start = ETHERNET_HEADER + ETHERCAT_HEADER;
    let range = start..start + usize::from(header & LEN_MASK);
    let payload = frame.get(range.clone())?;
    let mut offset = 0;
    loop {
        let (len, more) = datagram_len(payload.get(offset..)?)?;
        offset += len;
        if !more {
            return (offset == payload.len()).then_some(range);
        }
    }
}

/// Total length of the datagram at the start of `rest` and its more-follows bit.
fn datagram_len(rest: &[u8]) -> Option<(usize, bool)> {
    let flags = u16::from_le_bytes([*rest.get(6)?, *rest.get(7)?]);
    let len = DATAGRAM_HEADER + usize::from(flags & LEN_MASK) + WKC_LEN;
    (len <= rest.len()).then_some((len, flags & MORE_FOLLOWS != 0))
}

/// Offsets of the datagrams in a validated datagram area.
fn offsets(payload: &[u8]) -> impl Iterator<Item = usize> + '_ {
    let mut next = Some(0);
    std::iter::from_fn(move || {
        let offset = next?;
        let (len, more) = datagram_len(payload.get(offset..)?)?;
        next = more.then_some(offset + len);
        Some(offset)
    })
}

/// Whether the datagrams carry process data (a logical command).
pub fn has_logical(payload: &[u8]) -> bool {
    offsets(payload)
        .any(|offset| matches!(payload[offset], command::LRD | command::LWR | command::LRW))
}

/// Processes every datagram of a validated datagram area at `esc`, as the frame passes
/// it at `timing`.
pub fn process(esc: &mut Esc, payload: &mut [u8], timing: FrameTiming) {
    let mut offset = Some(0);
    while let Some(at) = offset {
        let Some((len, more)) = payload.get(at..).and_then(datagram_len) else {
            return;
        };
        datagram(esc, &mut payload[at..at + len], timing);
        offset = more.then_some(at + len);
    }
}

/// Processes one datagram (header, data, working counter) at `esc`.
fn datagram(esc: &mut Esc, datagram: &mut [u8], timing: FrameTiming) {
    let (header, rest) = datagram.split_at_mut(DATAGRAM_HEADER);
    let (data, wkc) = rest.split_at_mut(rest.len() - WKC_LEN);
    let code = header[0];
    let adp = u16::from_le_bytes([header[2], header[3]]);
    let ado = u16::from_le_bytes([header[4], header[5]]);
    let logical_address = u32::from_le_bytes([header[2], header[3], header[4], header[5]]);
    let auto_increment = matches!(
        code,
        command::APRD..=command::APRW | command::BRD..=command::BRW | command::ARMW
    );
    let addressed = match code {
        command::APRD..=command::APRW | command::ARMW => adp == 0,
        command::FPRD..=command::FPRW | command::FRMW => esc.station_matches(adp),
        _ => true,
    };
    // The working counter weight of the write part.
    let write_weight = match code {
        command::APRW | command::FPRW | command::BRW | command::LRW => 2,
        _ => 1,
    };
    let access = match code {
        command::APRD | command::FPRD if addressed => esc.physical(READ, ado, data, timing),
        command::APWR | command::FPWR if addressed => esc.physical(WRITE, ado, data, timing),
        command::APRW | command::FPRW if addressed => esc.physical(READ_WRITE, ado, data, timing),
        command::BRD => esc.physical(BROADCAST_READ, ado, data, timing),
        command::BWR => esc.physical(WRITE, ado, data, timing),
        command::BRW => esc.physical(BROADCAST_READ_WRITE, ado, data, timing),
        command::LRD => esc.logical(logical_address, data, true, false, timing),
        command::LWR => esc.logical(logical_address, data, false, true, timing),
        command::LRW => esc.logical(logical_address, data, true, true, timing),
        command::ARMW | command::FRMW if addressed => esc.physical(READ, ado, data, timing),
        command::ARMW | command::FRMW => esc.physical(WRITE, ado, data, timing),
        _ => Access::default(),
    };
    let increment = u16::from(access.read) + if access.written { write_weight } else { 0 };
    let counter = u16::from_le_bytes([wkc[0], wkc[1]]).wrapping_add(increment);
    wkc.copy_from_slice(&counter.to_le_bytes());
    if auto_increment {
        header[2..4].copy_from_slice(&adp.wrapping_add(1).to_le_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::application::Application;
    use crate::bus::EmulatedBus;
    use crate::faults::BusFaults;
    use crate::io_device::IoDevice;

    /// A ring of `n` I/O devices, station addresses 0x1000 + position assigned.
    fn bus(n: usize) -> EmulatedBus {
        let apps = (0..n)
            .map(|i| Box::new(IoDevice::new(i as u32)) as Box<dyn Application>)
            .collect();
        let mut bus = EmulatedBus::new(apps, BusFaults::default());
        for i in 0..n as u16 {
            let reply = run(
                &mut bus,
                &[(
                    command::APWR,
                    at(0u16.wrapping_sub(i), 0x0010),
                    (0x1000 + i).to_le_bytes().to_vec(),
                )],
            );
            assert_eq!(reply[0].2, 1);
        }
        bus
    }

    /// Address field of a physical datagram.
    fn at(adp: u16, ado: u16) -> u32 {
        u32::from(adp) | (u32::from(ado) << 16)
    }

    /// An EtherCAT frame with `datagrams` (command, address, data).
    fn frame(datagrams: &[(u8, u32, Vec<u8>)]) -> Vec<u8> {
        let mut f = vec![0xFF; 6];
        f.extend_from_slice(&[0x10; 6]);
        f.extend_from_slice(&ETHERTYPE.to_be_bytes());
        f.extend_from_slice(&[0, 0]);
        for (i, (code, address, data)) in datagrams.iter().enumerate() {
            let more = if i + 1 < datagrams.len() {
                MORE_FOLLOWS
            } else {
                0
            };
            f.extend_from_slice(&[*code, i as u8]);
            f.extend_from_slice(&address.to_le_bytes());
            f.extend_from_slice(&(data.len() as u16 | more).to_le_bytes());
            f.extend_from_slice(&[0, 0]);
            f.extend_from_slice(data);
            f.extend_from_slice(&[0, 0]);
        }
        let len = (f.len() - ETHERNET_HEADER - ETHERCAT_HEADER) as u16;
        f[14..16].copy_from_slice(&(len | (TYPE_DLPDU << 12)).to_le_bytes());
        f
    }

    /// The datagrams of a returned frame: (address, data, working counter).
    fn parse(frame: &[u8]) -> Vec<(u32, Vec<u8>, u16)> {
        let range = datagrams(frame).expect("well-formed");
        let payload = &frame[range];
        offsets(payload)
            .map(|o| {
                let len =
                    usize::from(u16::from_le_bytes([payload[o + 6], payload[o + 7]]) & LEN_MASK);
                let data = payload[o + 10..o + 10 + len].to_vec();
                let wkc = u16::from_le_bytes([payload[o + 10 + len], payload[o + 11 + len]]);
                let address = u32::from_le_bytes(payload[o + 2..o + 6].try_into().unwrap());
                (address, data, wkc)
            })
            .collect()
    }

    fn run(bus: &mut EmulatedBus, datagrams: &[(u8, u32, Vec<u8>)]) -> Vec<(u32, Vec<u8>, u16)> {
        let mut f = frame(datagrams);
        assert!(bus.process(&mut f), "frame lost");
        assert_eq!(f[6], 0x12, "the first SubDevice marks the source MAC");
        parse(&f)
    }

    #[test]
    fn broadcast_and_auto_increment() {
        let mut bus = bus(3);
        let r = run(&mut bus, &[(command::BRD, at(0, 0x0000), vec![0])]);
        assert_eq!(
            r[0],
            (at(3, 0), vec![0x11], 3),
            "every ESC counts and increments ADP"
        );
        // APRD addresses the ESC that sees ADP 0: position 2 for ADP -2.
        let r = run(&mut bus, &[(command::APRD, at(0xFFFE, 0x0010), vec![0, 0])]);
        assert_eq!(r[0], (at(1, 0x0010), vec![0x02, 0x10], 1));
        let r = run(&mut bus, &[(command::APRD, at(0xFFFB, 0x0010), vec![0, 0])]);
        assert_eq!(r[0].2, 0, "no ESC at position 5");
        let r = run(&mut bus, &[(command::FPRD, at(0x1001, 0x0010), vec![0, 0])]);
        assert_eq!(
            r[0],
            (at(0x1001, 0x0010), vec![0x01, 0x10], 1),
            "FPxx leaves ADP"
        );
        let r = run(&mut bus, &[(command::FPRD, at(0x2000, 0x0010), vec![0, 0])]);
        assert_eq!(r[0].2, 0);
    }

    #[test]
    fn working_counter_per_command() {
        let mut bus = bus(3);
        let ram = |adp| at(adp, 0x1400);
        let r = run(&mut bus, &[(command::FPWR, ram(0x1000), vec![1, 2])]);
        assert_eq!(r[0].2, 1);
        // Read-write: the old value comes back, the new one is stored; +3.
        let r = run(&mut bus, &[(command::FPRW, ram(0x1000), vec![3, 4])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![1, 2], 3));
        let r = run(&mut bus, &[(command::APRW, at(0, 0x1400), vec![5, 6])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![3, 4], 3));
        // Broadcast read ORs, broadcast write reaches all, BRW counts 3 per ESC.
        run(&mut bus, &[(command::FPWR, ram(0x1002), vec![0x80, 0])]);
        let r = run(&mut bus, &[(command::BRD, ram(0), vec![0, 0])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![0x85, 0x06], 3));
        let r = run(&mut bus, &[(command::BWR, ram(0), vec![9, 9])]);
        assert_eq!(r[0].2, 3);
        let r = run(&mut bus, &[(command::BRW, ram(0), vec![0x10, 0])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![0x19, 9], 9));
        // A read-only register counts but keeps its value; missing registers do not count.
        let r = run(&mut bus, &[(command::FPWR, at(0x1000, 0x0130), vec![8, 0])]);
        assert_eq!(r[0].2, 1);
        let r = run(&mut bus, &[(command::FPRD, at(0x1000, 0x0130), vec![0, 0])]);
        assert_eq!(r[0].1, vec![1, 0], "still INIT");
        let r = run(&mut bus, &[(command::BRD, at(0, 0x0A00), vec![0; 4])]);
        assert_eq!(r[0].2, 0);
        // NOP and unknown commands touch nothing.
        let r = run(
            &mut bus,
            &[(0x00, ram(0x1000), vec![7]), (0x0F, ram(0x1000), vec![7])],
        );
        assert_eq!((r[0].2, r[1].2), (0, 0));
        // BRW stored at each ESC what arrived there: ESC 0 the master's [0x10, 0], the
        // others ESC 0's result [0x19, 9]. FRMW: the addressed ESC reads, every other
        // ESC writes the data as it passes it (ESCs before the addressed one get the
        // master's): +1 each.
        let r = run(&mut bus, &[(command::FRMW, ram(0x1001), vec![0, 0])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![0x19, 9], 3));
        let r = run(&mut bus, &[(command::FPRD, ram(0x1000), vec![0xFF, 0xFF])]);
        assert_eq!(r[0].1, vec![0, 0]);
        let r = run(&mut bus, &[(command::FPRD, ram(0x1002), vec![0, 0])]);
        assert_eq!(r[0].1, vec![0x19, 9]);
        let r = run(&mut bus, &[(command::ARMW, at(0xFFFF, 0x0010), vec![0, 0])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![0x01, 0x10], 3));
        let r = run(&mut bus, &[(command::APRD, at(0xFFFE, 0x0010), vec![0, 0])]);
        assert_eq!(
            r[0].1,
            vec![0x01, 0x10],
            "ESC 2 got ESC 1's station address"
        );
    }

    /// FMMU register block: logical start, length, start/end bit, physical start/bit, type.
    fn fmmu(logical: u32, len: u16, bits: (u8, u8), physical: u16, bit: u8, kind: u8) -> Vec<u8> {
        let mut f = logical.to_le_bytes().to_vec();
        f.extend_from_slice(&len.to_le_bytes());
        f.extend_from_slice(&[bits.0, bits.1]);
        f.extend_from_slice(&physical.to_le_bytes());
        f.extend_from_slice(&[bit, kind, 1, 0, 0, 0]);
        f
    }

    #[test]
    fn logical_addressing_is_bit_exact() {
        let mut bus = bus(2);
        // ESC 0: logical bits 0x10000.3 ..= 0x10001.2 (8 bits) written to physical
        // 0x1400.1 ..= 0x1401.0; ESC 1: logical 0x10001.4 ..= 0x10002.7 (12 bits) read
        // from physical 0x1500.0 ..= 0x1501.3.
        run(
            &mut bus,
            &[
                (
                    command::FPWR,
                    at(0x1000, 0x0600),
                    fmmu(0x1_0000, 2, (3, 2), 0x1400, 1, 2),
                ),
                (
                    command::FPWR,
                    at(0x1001, 0x0600),
                    fmmu(0x1_0001, 2, (4, 7), 0x1500, 0, 1),
                ),
                (command::FPWR, at(0x1001, 0x1500), vec![0xAB, 0xCD]),
            ],
        );
        // LRW of 4 bytes from 0xFFFF: byte 1 = logical 0x10000.
        let r = run(
            &mut bus,
            &[(
                command::LRW,
                0xFFFF,
                vec![0x00, 0b1010_1000, 0b1111_1101, 0x00],
            )],
        );
        // ESC 0 wrote (+2); ESC 1 read 12 bits: logical 0x10001 bits 4..7 = 0xB (low
        // nibble of 0xAB), 0x10002 = 0xCA (bits 4..11 of 0xCDAB); +1.
        assert_eq!(r[0].2, 3);
        assert_eq!(r[0].1, vec![0x00, 0b1010_1000, 0xB0 | 0b1101, 0xDA]);
        // The 8 frame bits 0x10000.3..=0x10001.2 = 1,0,1,0,1 (bits 3..7 of 0xA8) and
        // 1,0,1 (bits 0..2 of 0xFD) land at 0x1400.1..=0x1401.0.
        let r = run(&mut bus, &[(command::FPRD, at(0x1000, 0x1400), vec![0, 0])]);
        assert_eq!(r[0].1, vec![0b0110_1010, 0b0000_0001]);
        // A write FMMU does not answer LRD, a read FMMU not LWR.
        let r = run(&mut bus, &[(command::LRD, 0x1_0000, vec![0; 3])]);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![0, 0xB0, 0xDA], 1));
        let r = run(&mut bus, &[(command::LWR, 0x1_0000, vec![0xFF; 3])]);
        assert_eq!(r[0].2, 1);
        let r = run(&mut bus, &[(command::FPRD, at(0x1000, 0x1400), vec![0, 0])]);
        assert_eq!(r[0].1, vec![0xFE, 0x01], "bits outside the FMMU stay");
        let r = run(&mut bus, &[(command::LRW, 0x2_0000, vec![0; 2])]);
        assert_eq!(r[0].2, 0, "no FMMU maps this range");
    }

    #[test]
    fn several_datagrams_and_malformed_frames() {
        let mut bus = bus(2);
        let r = run(
            &mut bus,
            &[
                (command::BRD, at(0, 0x0130), vec![0, 0]),
                (command::FPRD, at(0x1001, 0x0010), vec![0, 0]),
                (command::LRW, 0, vec![0; 4]),
                (command::APWR, at(0xFFFF, 0x1400), vec![1]),
            ],
        );
        assert_eq!(r.len(), 4);
        assert_eq!((r[0].1.clone(), r[0].2), (vec![1, 0], 2));
        assert_eq!((r[1].1.clone(), r[1].2), (vec![0x01, 0x10], 1));
        assert_eq!(r[2].2, 0);
        assert_eq!((r[3].0, r[3].2), (at(1, 0x1400), 1));

        // The circulating bit passes unchanged.
        let mut f = frame(&[(command::BRD, at(0, 0), vec![0])]);
        f[16 + 7] |= 0x40;
        assert!(bus.process(&mut f));
        assert_eq!(f[16 + 7] & 0x40, 0x40);
        assert_eq!(parse(&f)[0].2, 2);

        let good = frame(&[
            (command::BRD, at(0, 0), vec![0]),
            (command::BRD, at(0, 0), vec![0]),
        ]);
        let mut bad_frames = Vec::new();
        let mut truncated = good.clone();
        truncated.truncate(good.len() - 1);
        bad_frames.push(truncated);
        let mut long_header = good.clone();
        long_header[14] += 1;
        bad_frames.push(long_header);
        let mut short_header = good.clone();
        short_header[14] -= 13;
        bad_frames.push(short_header);
        let mut no_more = good.clone();
        no_more[16 + 7] &= !0x80;
        bad_frames.push(no_more);
        let mut datagram_too_long = good.clone();
        datagram_too_long[16 + 6] = 0xFF;
        bad_frames.push(datagram_too_long);
        let mut not_ethercat = good.clone();
        not_ethercat[12] = 0x08;
        bad_frames.push(not_ethercat);
        let mut not_dlpdu = good.clone();
        not_dlpdu[15] = 0x40;
        bad_frames.push(not_dlpdu);
        bad_frames.push(good[..15].to_vec());
        for mut f in bad_frames {
            let before = f.clone();
            assert!(!bus.process(&mut f), "{before:02x?}");
            assert_eq!(f, before, "a malformed frame is not touched");
        }
        // Arbitrary bytes never panic.
        let mut seed = 0x1234_5678u32;
        for len in 0..300 {
            let mut f: Vec<u8> = (0..len)
                .map(|_| {
                    seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12_345);
                    (seed >> 16) as u8
                })
                .collect();
            if len > 16 {
                f[12..14].copy_from_slice(&ETHERTYPE.to_be_bytes());
                f[15] = 0x10 | (f[15] & 0x07);
            }
            bus.process(&mut f);
        }
    }
}
