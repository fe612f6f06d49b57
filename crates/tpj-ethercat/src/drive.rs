//! The drives on the bus as the executor knows them: how errors and reports name a drive
//! ([`DriveId`]) and one of its CoE objects ([`ObjectAddress`]), and what bring-up found
//! out about each drive ([`DriveInfo`]). A leaf: it imports nothing of the executor.

/// Names a CiA-402 drive: `drive k (name at 0xaddr)`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriveId {
    /// Index among the CiA-402 drives, in bus order (the drive of `JointDrive::drive`).
    pub index: usize,
    /// Name from the SubDevice's SII.
    pub name: String,
    /// Configured station address.
    pub address: u16,
}

impl std::fmt::Display for DriveId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "drive {} ({} at {:#06x})",
            self.index, self.name, self.address
        )
    }
}

/// A CoE object entry: `0xINDEX:sub`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ObjectAddress {
    /// Object index, e.g. 0x6060.
    pub index: u16,
    /// Subindex.
    pub subindex: u8,
}

impl std::fmt::Display for ObjectAddress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:#06x}:{}", self.index, self.subindex)
    }
}

/// A CiA-402 drive the executor found on the bus, as configured.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriveInfo {
    /// Name from the SubDevice's SII.
    pub name: String,
    /// Position among all SubDevices on the bus (0 = first after the MainDevice).
    pub subdevice: usize,
    /// Configured station address.
    pub address: u16,
    /// Identity (0x1018 / SII).
    pub vendor_id: u32,
    pub product_code: u32,
    pub revision: u32,
    pub serial: u32,
    /// False when the drive refused tpj's PDO mapping and kept its own (fixed) one.
    pub remapped: bool,
    /// Which optional objects its process image carries: 0x60B1, 0x60B2 (outputs),
    /// 0x606C, 0x6077, 0x603F (inputs).
    pub velocity_offset: bool,
    pub torque_offset: bool,
    pub velocity_actual: bool,
    pub torque_actual: bool,
    pub error_code: bool,
    /// Synchronised by DC SYNC0 at the cycle period.
    pub distributed_clocks: bool,
}

impl DriveInfo {
    /// Drive `d` of a host's own bus (the per-cycle API): no identity, every CSP object
    /// mapped, no distributed clocks.
    pub(crate) fn of_host(d: usize) -> DriveInfo {
        DriveInfo {
            name: format!("drive {d}"),
            subdevice: d,
            address: 0,
            vendor_id: 0,
            product_code: 0,
            revision: 0,
            serial: 0,
            remapped: true,
            velocity_offset: true,
            torque_offset: true,
            velocity_actual: true,
            torque_actual: true,
            error_code: true,
            distributed_clocks: false,
        }
    }

    /// How errors and reports name drive `k` (its index among the drives, bus order).
    pub fn id(&self, k: usize) -> DriveId {
        DriveId {
            index: k,
            name: self.name.clone(),
            address: self.address,
        }
    }
}

impl std::fmt::Display for DriveInfo {
    /// One line: name, address, identity, mapping, optional objects, DC.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let optional: Vec<&str> = [
            (self.velocity_offset, "0x60B1"),
            (self.torque_offset, "0x60B2"),
            (self.velocity_actual, "0x606C"),
            (self.torque_actual, "0x6077"),
            (self.error_code, "0x603F"),
        ]
        .iter()
        .filter_map(|&(mapped, name)| mapped.then_some(name))
        .collect();
        write!(
            f,
            "{} at {:#06x} (SubDevice {}, vendor {:#010x}, product {:#010x}, revision {}, \
             serial {}): {} mapping, optional objects [{}], {}",
            self.name,
            self.address,
            self.subdevice,
            self.vendor_id,
            self.product_code,
            self.revision,
            self.serial,
            if self.remapped {
                "tpj's"
            } else {
                "its own (fixed)"
            },
            optional.join(", "),
            if self.distributed_clocks {
                "DC SYNC0"
            } else {
                "free run"
            }
        )
    }
}
