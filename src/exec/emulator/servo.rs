//! Placeholder: the emulated CiA-402 servo drive.

use super::application::{AlState, Application, Identity, SdoAbort};
use super::faults::ServoFaults;

/// An emulated CiA-402 servo drive in CSP mode.
pub struct Servo {
    index: usize,
    faults: ServoFaults,
}

impl Servo {
    /// Drive number `index` (0-based, bus order) with the given injected faults.
    pub fn new(index: usize, faults: ServoFaults) -> Servo {
        Servo { index, faults }
    }
}

impl Application for Servo {
    fn identity(&self) -> Identity {
        let _ = &self.faults;
        Identity {
            vendor_id: 0,
            product_code: 0,
            revision: 0,
            serial: self.index as u32,
            name: String::new(),
        }
    }
    fn sdo_upload(&mut self, _: u16, _: u8, _: bool) -> Result<Vec<u8>, SdoAbort> {
        Err(SdoAbort::NO_OBJECT)
    }
    fn sdo_download(
        &mut self,
        _: u16,
        _: u8,
        _: bool,
        _: &[u8],
        _: AlState,
    ) -> Result<(), SdoAbort> {
        Err(SdoAbort::NO_OBJECT)
    }
    fn process_data_len(&self) -> (usize, usize) {
        (0, 0)
    }
    fn request_state(&mut self, _: AlState, _: AlState, _: usize, _: usize) -> Result<(), u16> {
        Ok(())
    }
    fn exchange(&mut self, _: &[u8], _: bool, _: &mut [u8], _: u64) {}
}
