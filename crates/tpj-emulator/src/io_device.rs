//! A minimal CoE I/O device: a fixed 4-byte RxPDO and 6-byte TxPDO, for buses (and
//! tests) that need a SubDevice that is not a drive.
//!
//! Object dictionary:
//! - 0x1000 device type, 0x1008 device name, 0x1018 identity (1..=4);
//! - 0x1600 RxPDO mapping: 0x7000:01 (UNSIGNED32, the outputs);
//! - 0x1A00 TxPDO mapping: 0x6000:01 (UNSIGNED32, the last valid outputs echoed back),
//!   0x6000:02 (UNSIGNED16, the exchange cycle, low 16 bits);
//! - 0x1C12 assigns 0x1600, 0x1C13 assigns 0x1A00 (fixed mapping, read-only);
//! - 0x2000:01..=03 parameters (UNSIGNED8, UNSIGNED16, UNSIGNED32), read-write, 0.
//!
//! Complete access is supported for uploads. SAFE-OP is refused unless SM2 is 4 and
//! SM3 6 bytes long.

use super::application::{AlState, Application, Identity, SdoAbort, al_status_code};

/// Bytes of the RxPDO (outputs) and TxPDO (inputs) images.
pub const OUTPUTS_LEN: usize = 4;
pub const INPUTS_LEN: usize = 6;

/// The I/O device.
#[derive(Debug, Clone)]
pub struct IoDevice {
    serial: u32,
    name: String,
    /// 0x2000:01..=03.
    parameters: (u8, u16, u32),
    /// The last outputs received in OP (0x6000:01).
    echo: u32,
    /// The last exchange cycle (0x6000:02).
    cycle: u16,
}

impl IoDevice {
    /// A device with serial number `serial`, named "Emulated IO 4/6".
    pub fn new(serial: u32) -> IoDevice {
        IoDevice {
            serial,
            name: "Emulated IO 4/6".into(),
            parameters: (0, 0, 0),
            echo: 0,
            cycle: 0,
        }
    }

    /// The same device under another name (SII string and 0x1008).
    pub fn named(self, name: impl Into<String>) -> IoDevice {
        IoDevice {
            name: name.into(),
            ..self
        }
    }

    /// Number of subindices 1.. of a record, `None` for a variable or no object.
    fn entries(index: u16) -> Option<u8> {
        Some(match index {
            0x1018 => 4,
            0x1600 | 0x1C12 | 0x1C13 | 0x7000 => 1,
            0x1A00 | 0x6000 => 2,
            0x2000 => 3,
            _ => return None,
        })
    }

    /// The value of `index:sub_index`, little-endian.
    fn value(&self, index: u16, sub_index: u8) -> Result<Vec<u8>, SdoAbort> {
        let identity = self.identity();
        let u32_value = |v: u32| Ok(v.to_le_bytes().to_vec());
        match (index, sub_index) {
            (0x1000, 0) => u32_value(0x0001_0191),
            (0x1008, 0) => Ok(self.name.clone().into_bytes()),
            (0x1000 | 0x1008, _) => Err(SdoAbort::NO_SUBINDEX),
            (_, 0) => Self::entries(index)
                .map(|n| vec![n])
                .ok_or(SdoAbort::NO_OBJECT),
            (0x1018, 1) => u32_value(identity.vendor_id),
            (0x1018, 2) => u32_value(identity.product_code),
            (0x1018, 3) => u32_value(identity.revision),
            (0x1018, 4) => u32_value(identity.serial),
            (0x1600, 1) => u32_value(0x7000_0120),
            (0x1A00, 1) => u32_value(0x6000_0120),
            (0x1A00, 2) => u32_value(0x6000_0210),
            (0x1C12, 1) => Ok(0x1600u16.to_le_bytes().to_vec()),
            (0x1C13, 1) => Ok(0x1A00u16.to_le_bytes().to_vec()),
            (0x2000, 1) => Ok(vec![self.parameters.0]),
            (0x2000, 2) => Ok(self.parameters.1.to_le_bytes().to_vec()),
            (0x2000, 3) => u32_value(self.parameters.2),
            (0x6000, 1) => u32_value(self.echo),
            (0x6000, 2) => Ok(self.cycle.to_le_bytes().to_vec()),
            (0x7000, 1) => u32_value(0),
            _ if Self::entries(index).is_some() => Err(SdoAbort::NO_SUBINDEX),
            _ => Err(SdoAbort::NO_OBJECT),
        }
    }
}

impl Application for IoDevice {
    fn identity(&self) -> Identity {
        Identity {
            vendor_id: 0x0000_0ECA,
            product_code: 0x0000_0406,
            revision: 1,
            serial: self.serial,
            name: self.name.clone(),
        }
    }

    fn sdo_upload(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
    ) -> Result<Vec<u8>, SdoAbort> {
        if !complete_access {
            return self.value(index, sub_index);
        }
        let entries = Self::entries(index).ok_or(SdoAbort::NO_COMPLETE_ACCESS)?;
        // Subindex 0 travels as UNSIGNED8 padded to 16 bits.
        let mut data = if sub_index == 0 {
            vec![entries, 0]
        } else {
            Vec::new()
        };
        for sub in 1..=entries {
            data.extend(self.value(index, sub)?);
        }
        Ok(data)
    }

    fn sdo_download(
        &mut self,
        index: u16,
        sub_index: u8,
        complete_access: bool,
        data: &[u8],
        _al_state: AlState,
    ) -> Result<(), SdoAbort> {
        if complete_access {
            return Err(SdoAbort::NO_COMPLETE_ACCESS);
        }
        let current = self.value(index, sub_index)?;
        if index != 0x2000 || sub_index == 0 {
            return Err(SdoAbort::READ_ONLY);
        }
        if data.len() != current.len() {
            return Err(SdoAbort::LENGTH_MISMATCH);
        }
        let mut word = [0u8; 4];
        word[..data.len()].copy_from_slice(data);
        match sub_index {
            1 => self.parameters.0 = word[0],
            2 => self.parameters.1 = u16::from_le_bytes([word[0], word[1]]),
            _ => self.parameters.2 = u32::from_le_bytes(word),
        }
        Ok(())
    }

    fn process_data_len(&self) -> (usize, usize) {
        (OUTPUTS_LEN, INPUTS_LEN)
    }

    fn request_state(
        &mut self,
        _from: AlState,
        to: AlState,
        sm2_len: usize,
        sm3_len: usize,
    ) -> Result<(), u16> {
        if matches!(to, AlState::SafeOp | AlState::Op) {
            if sm2_len != OUTPUTS_LEN {
                return Err(al_status_code::INVALID_OUTPUT_CONFIGURATION);
            }
            if sm3_len != INPUTS_LEN {
                return Err(al_status_code::INVALID_INPUT_CONFIGURATION);
            }
        }
        Ok(())
    }

    fn exchange(&mut self, outputs: &[u8], outputs_valid: bool, inputs: &mut [u8], cycle: u64) {
        if let (true, Some(value)) = (outputs_valid, outputs.first_chunk::<4>()) {
            self.echo = u32::from_le_bytes(*value);
        }
        self.cycle = cycle as u16;
        let mut image = [0u8; INPUTS_LEN];
        image[..4].copy_from_slice(&self.echo.to_le_bytes());
        image[4..].copy_from_slice(&self.cycle.to_le_bytes());
        let len = inputs.len().min(INPUTS_LEN);
        inputs[..len].copy_from_slice(&image[..len]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dictionary() {
        let mut d = IoDevice::new(7);
        assert_eq!(d.sdo_upload(0x1018, 4, false), Ok(vec![7, 0, 0, 0]));
        assert_eq!(d.sdo_upload(0x1C12, 0, false), Ok(vec![1]));
        assert_eq!(d.sdo_upload(0x1C13, 1, true), Ok(vec![0x00, 0x1A]));
        assert_eq!(d.sdo_upload(0x1C13, 0, true), Ok(vec![1, 0, 0x00, 0x1A]));
        assert_eq!(d.sdo_upload(0x1C13, 2, false), Err(SdoAbort::NO_SUBINDEX));
        assert_eq!(d.sdo_upload(0x1234, 0, false), Err(SdoAbort::NO_OBJECT));
        assert_eq!(
            d.sdo_upload(0x1008, 0, true),
            Err(SdoAbort::NO_COMPLETE_ACCESS)
        );
        let pre_op = AlState::PreOp;
        assert_eq!(
            d.sdo_download(0x2000, 3, false, &[1, 2, 3, 4], pre_op),
            Ok(())
        );
        assert_eq!(d.sdo_upload(0x2000, 3, false), Ok(vec![1, 2, 3, 4]));
        assert_eq!(
            d.sdo_download(0x2000, 1, false, &[1, 2], pre_op),
            Err(SdoAbort::LENGTH_MISMATCH)
        );
        assert_eq!(
            d.sdo_download(0x1C12, 1, false, &[0, 0x16], pre_op),
            Err(SdoAbort::READ_ONLY)
        );
        assert_eq!(
            d.sdo_download(0x2001, 1, false, &[0], pre_op),
            Err(SdoAbort::NO_OBJECT)
        );
    }

    #[test]
    fn exchange_echoes_valid_outputs() {
        let mut d = IoDevice::new(0);
        let mut inputs = [0xFFu8; INPUTS_LEN];
        d.exchange(&[1, 2, 3, 4], false, &mut inputs, 5);
        assert_eq!(inputs, [0, 0, 0, 0, 5, 0], "SAFE-OP outputs are ignored");
        d.exchange(&[1, 2, 3, 4], true, &mut inputs, 6);
        assert_eq!(inputs, [1, 2, 3, 4, 6, 0]);
        assert_eq!(
            d.request_state(AlState::PreOp, AlState::SafeOp, 4, 6),
            Ok(())
        );
        assert_eq!(
            d.request_state(AlState::PreOp, AlState::SafeOp, 2, 6),
            Err(0x001D)
        );
        assert_eq!(
            d.request_state(AlState::PreOp, AlState::SafeOp, 4, 0),
            Err(0x001E)
        );
    }
}
