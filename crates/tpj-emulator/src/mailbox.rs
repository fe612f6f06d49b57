//! The mailbox (ETG.1000.4 §5.6, ETG.1000.6 §5.3): requests the master writes into the
//! receive mailbox (SM0), responses the device puts into the send mailbox (SM1).
//!
//! Every mailbox message starts with a 6-byte header: length of the data after the
//! header (UNSIGNED16), station address (UNSIGNED16, 0 from the master), channel (bits
//! 0..5) and priority (bits 6..7), type (bits 0..3 of byte 5: 0 error, 3 CoE) and
//! counter (bits 4..6 of byte 5: 1..=7, 0 = not counted). A request whose counter equals
//! the previous request's is a repetition and is not executed again.

use super::application::{AlState, Application};
use super::coe::{CoeError, SdoServer};

/// Bytes of the mailbox header.
pub const HEADER_LEN: usize = 6;
/// Mailbox types (header byte 5, bits 0..3).
const TYPE_ERROR: u8 = 0x00;
const TYPE_COE: u8 = 0x03;
/// Mailbox error reply service type (ETG.1000.4 Table 29).
const ERROR_SERVICE: u16 = 0x0001;
/// Mailbox error detail codes.
const ERROR_SYNTAX: u16 = 0x0001;
const ERROR_UNSUPPORTED_PROTOCOL: u16 = 0x0002;
const ERROR_SERVICE_NOT_SUPPORTED: u16 = 0x0004;
const ERROR_SIZE_TOO_SHORT: u16 = 0x0006;

/// The mailbox protocol side of one device.
#[derive(Debug, Default)]
pub struct Mailbox {
    sdo: SdoServer,
    /// Counter of the last executed request (0: none since the mailbox was set up).
    last_request: u8,
    /// Counter of the last response sent, 1..=7.
    last_response: u8,
}

impl Mailbox {
    /// Forgets the request counter and any transfer: the mailbox was (re)configured on
    /// the way from INIT to PRE-OP.
    pub fn reset(&mut self) {
        *self = Mailbox {
            last_response: self.last_response,
            ..Mailbox::default()
        };
    }

    /// Serves one request (the receive mailbox's contents); the response, if any, is at
    /// most `send_size` bytes (the send mailbox's size).
    pub fn request(
        &mut self,
        request: &[u8],
        app: &mut dyn Application,
        al_state: AlState,
        send_size: usize,
    ) -> Option<Vec<u8>> {
        let Some(header) = request.get(..HEADER_LEN) else {
            return Some(self.error(ERROR_SIZE_TOO_SHORT));
        };
        let length = usize::from(u16::from_le_bytes([header[0], header[1]]));
        let kind = header[5] & 0x0F;
        let counter = (header[5] >> 4) & 0x07;
        let Some(data) = request.get(HEADER_LEN..HEADER_LEN + length) else {
            return Some(self.error(ERROR_SYNTAX));
        };
        if counter != 0 && counter == self.last_request {
            return None;
        }
        self.last_request = counter;
        if kind != TYPE_COE {
            return Some(self.error(ERROR_UNSUPPORTED_PROTOCOL));
        }
        let capacity = send_size.saturating_sub(HEADER_LEN);
        match self.sdo.request(data, app, al_state, capacity) {
            Ok(Some(coe)) => Some(self.message(TYPE_COE, &coe)),
            Ok(None) => None,
            Err(CoeError::ServiceNotSupported) => Some(self.error(ERROR_SERVICE_NOT_SUPPORTED)),
            Err(CoeError::SizeTooShort) => Some(self.error(ERROR_SIZE_TOO_SHORT)),
        }
    }

    /// A mailbox error reply with `detail`.
    fn error(&mut self, detail: u16) -> Vec<u8> {
        let mut data = [0u8; 4];
        data[..2].copy_from_slice(&ERROR_SERVICE.to_le_bytes());
        data[2..].copy_from_slice(&detail.to_le_bytes());
        self.message(TYPE_ERROR, &data)
    }

    /// A response message of `kind` carrying `data`, with the next response counter.
    fn message(&mut self, kind: u8, data: &[u8]) -> Vec<u8> {
        self.last_response = self.last_response % 7 + 1;
        let mut message = Vec::with_capacity(HEADER_LEN + data.len());
        message.extend_from_slice(&(data.len() as u16).to_le_bytes());
        message.extend_from_slice(&[0, 0, 0, kind | (self.last_response << 4)]);
        message.extend_from_slice(data);
        message
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io_device::IoDevice;

    fn upload(counter: u8, index: u16) -> Vec<u8> {
        let mut r = vec![10, 0, 0, 0, 0, TYPE_COE | (counter << 4), 0x00, 0x20, 0x40];
        r.extend_from_slice(&index.to_le_bytes());
        r.extend_from_slice(&[0, 0, 0, 0, 0]);
        r
    }

    #[test]
    fn counters_repetitions_and_errors() {
        let (mut mailbox, mut app) = (Mailbox::default(), IoDevice::new(0));
        let r = mailbox
            .request(&upload(1, 0x1C12), &mut app, AlState::PreOp, 128)
            .unwrap();
        assert_eq!(&r[..6], &[10, 0, 0, 0, 0, 0x13]);
        assert_eq!(&r[6..9], &[0x00, 0x30, 0x4F]);
        // The same counter again: a repetition, not executed.
        assert_eq!(
            mailbox.request(&upload(1, 0x1C12), &mut app, AlState::PreOp, 128),
            None
        );
        let r = mailbox
            .request(&upload(2, 0x1C12), &mut app, AlState::PreOp, 128)
            .unwrap();
        assert_eq!(r[5], 0x23, "second response, counter 2");
        // After a reset the same counter is new again.
        mailbox.reset();
        assert!(
            mailbox
                .request(&upload(2, 0x1C12), &mut app, AlState::PreOp, 128)
                .is_some()
        );

        // Not CoE: unsupported protocol; length beyond the message: syntax error.
        let mut eoe = upload(3, 0x1C12);
        eoe[5] = 0x02 | (3 << 4);
        let r = mailbox
            .request(&eoe, &mut app, AlState::PreOp, 128)
            .unwrap();
        assert_eq!(&r[..4], &[4, 0, 0, 0]);
        assert_eq!(r[5] & 0x0F, TYPE_ERROR);
        assert_eq!(&r[6..], &[1, 0, 2, 0]);
        let mut long = upload(4, 0x1C12);
        long[0] = 200;
        let r = mailbox
            .request(&long, &mut app, AlState::PreOp, 128)
            .unwrap();
        assert_eq!(&r[6..], &[1, 0, 1, 0]);
        let r = mailbox
            .request(&[1, 2], &mut app, AlState::PreOp, 128)
            .unwrap();
        assert_eq!(&r[6..], &[1, 0, 6, 0]);
    }
}
