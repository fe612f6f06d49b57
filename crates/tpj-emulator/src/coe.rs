//! The CoE SDO server (ETG.1000.6 §5.6.2): SDO requests from the master, answered from
//! the [`Application`]'s object dictionary. Supports initiate upload (expedited up to 4
//! bytes, otherwise normal), upload segments for data longer than the send mailbox,
//! initiate download (expedited and normal), download segments, complete access (subindex
//! 0 or 1), master aborts, and abort responses for every refusal.
//!
//! The data handled here is the mailbox payload: CoE header (2 bytes: bits 12..15 the
//! service), then the SDO command byte, index, subindex and data.

use super::application::{AlState, Application, SdoAbort};

/// CoE services (CoE header bits 12..15).
const SERVICE_SDO_REQUEST: u16 = 2;
const SERVICE_SDO_RESPONSE: u16 = 3;

/// Client (master) command specifiers, SDO command byte bits 5..7.
const CCS_DOWNLOAD_SEGMENT: u8 = 0;
const CCS_INITIATE_DOWNLOAD: u8 = 1;
const CCS_INITIATE_UPLOAD: u8 = 2;
const CCS_UPLOAD_SEGMENT: u8 = 3;
const CCS_ABORT: u8 = 4;

/// Server (device) command specifiers.
const SCS_UPLOAD_SEGMENT: u8 = 0;
const SCS_DOWNLOAD_SEGMENT: u8 = 1;
const SCS_INITIATE_UPLOAD: u8 = 2;
const SCS_INITIATE_DOWNLOAD: u8 = 3;
const SCS_ABORT: u8 = 4;

/// SDO command byte flags of the initiate services.
const SIZE_INDICATED: u8 = 0x01;
const EXPEDITED: u8 = 0x02;
const COMPLETE_ACCESS: u8 = 0x10;
/// Segment command byte: bit 0 last segment, bits 1..3 unused bytes of 7, bit 4 toggle.
const LAST_SEGMENT: u8 = 0x01;
const TOGGLE: u8 = 0x10;

/// Bytes before the data: CoE header (2), command (1), index (2), subindex (1).
const SDO_HEADER: usize = 6;
/// Bytes before the data of a segment: CoE header (2), command (1).
const SEGMENT_HEADER: usize = 3;
/// The data field of a segment is at least 7 bytes.
const MIN_SEGMENT_DATA: usize = 7;
/// Largest complete size a download may announce, bytes.
const MAX_DOWNLOAD: u32 = 0x1_0000;

/// 0x0503_0000: toggle bit not alternated.
const ABORT_TOGGLE: SdoAbort = SdoAbort(0x0503_0000);
/// 0x0504_0001: client/server command specifier not valid or unknown.
const ABORT_COMMAND: SdoAbort = SdoAbort(0x0504_0001);
/// 0x0504_0005: out of memory.
const ABORT_OUT_OF_MEMORY: SdoAbort = SdoAbort(0x0504_0005);

/// Why a CoE request got no SDO answer but a mailbox error (ETG.1000.4 Table 29 codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoeError {
    /// 0x0004: the CoE service is not supported (only SDO requests are).
    ServiceNotSupported,
    /// 0x0006: the request is shorter than its service needs.
    SizeTooShort,
}

/// A segmented transfer in progress.
#[derive(Debug, Default)]
enum Transfer {
    #[default]
    Idle,
    /// Upload of `data`, `sent` bytes of it already sent; `toggle` expected next.
    Upload {
        index: u16,
        sub_index: u8,
        data: Vec<u8>,
        sent: usize,
        toggle: bool,
    },
    /// Download of `size` bytes into `data`; `toggle` expected next.
    Download {
        index: u16,
        sub_index: u8,
        complete_access: bool,
        size: usize,
        data: Vec<u8>,
        toggle: bool,
    },
}

/// The SDO server of one device.
#[derive(Debug, Default)]
pub struct SdoServer {
    transfer: Transfer,
}

impl SdoServer {
    /// Serves one CoE request; `capacity` is the largest CoE payload the send mailbox
    /// takes (its size minus the 6-byte mailbox header). `Ok(None)`: no answer (a master
    /// abort).
    pub fn request(
        &mut self,
        request: &[u8],
        app: &mut dyn Application,
        al_state: AlState,
        capacity: usize,
    ) -> Result<Option<Vec<u8>>, CoeError> {
        let header = u16::from_le_bytes([
            *request.first().ok_or(CoeError::SizeTooShort)?,
            *request.get(1).ok_or(CoeError::SizeTooShort)?,
        ]);
        if header >> 12 != SERVICE_SDO_REQUEST {
            return Err(CoeError::ServiceNotSupported);
        }
        let command = *request.get(2).ok_or(CoeError::SizeTooShort)?;
        let response = match command >> 5 {
            CCS_UPLOAD_SEGMENT => self.upload_segment(command, capacity),
            CCS_DOWNLOAD_SEGMENT => self.download_segment(request, app, al_state),
            specifier => {
                let address = request.get(3..SDO_HEADER).ok_or(CoeError::SizeTooShort)?;
                let index = u16::from_le_bytes([address[0], address[1]]);
                let sub_index = address[2];
                // A new initiate (or an abort) ends whatever transfer was running.
                self.transfer = Transfer::Idle;
                let initiated = match specifier {
                    CCS_INITIATE_UPLOAD => {
                        self.initiate_upload(command, index, sub_index, app, capacity)
                    }
                    CCS_INITIATE_DOWNLOAD => {
                        self.initiate_download(request, index, sub_index, app, al_state)?
                    }
                    CCS_ABORT => return Ok(None),
                    _ => Err(ABORT_COMMAND),
                };
                initiated.unwrap_or_else(|abort| abort_response(index, sub_index, abort))
            }
        };
        Ok(Some(response))
    }

    fn initiate_upload(
        &mut self,
        command: u8,
        index: u16,
        sub_index: u8,
        app: &mut dyn Application,
        capacity: usize,
    ) -> Result<Vec<u8>, SdoAbort> {
        let complete_access = command & COMPLETE_ACCESS != 0;
        if complete_access && sub_index > 1 {
            return Err(SdoAbort::NO_COMPLETE_ACCESS);
        }
        let data = app.sdo_upload(index, sub_index, complete_access)?;
        let access = command & COMPLETE_ACCESS;
        if (1..=4).contains(&data.len()) {
            let unused = (4 - data.len()) as u8;
            let mut payload = [0u8; 4];
            payload[..data.len()].copy_from_slice(&data);
            let command =
                (SCS_INITIATE_UPLOAD << 5) | access | (unused << 2) | EXPEDITED | SIZE_INDICATED;
            return Ok(sdo_response(command, index, sub_index, &payload));
        }
        let room = capacity.saturating_sub(SDO_HEADER + 4);
        let first = data.len().min(room);
        let mut payload = Vec::with_capacity(4 + first);
        payload.extend_from_slice(&(data.len() as u32).to_le_bytes());
        payload.extend_from_slice(&data[..first]);
        if first < data.len() {
            self.transfer = Transfer::Upload {
                index,
                sub_index,
                data,
                sent: first,
                toggle: false,
            };
        }
        let command = (SCS_INITIATE_UPLOAD << 5) | access | SIZE_INDICATED;
        Ok(sdo_response(command, index, sub_index, &payload))
    }

    fn upload_segment(&mut self, command: u8, capacity: usize) -> Vec<u8> {
        let Transfer::Upload {
            index,
            sub_index,
            data,
            sent,
            toggle,
        } = &mut self.transfer
        else {
            return abort_response(0, 0, ABORT_COMMAND);
        };
        let (index, sub_index) = (*index, *sub_index);
        let requested_toggle = command & TOGGLE != 0;
        if requested_toggle != *toggle {
            self.transfer = Transfer::Idle;
            return abort_response(index, sub_index, ABORT_TOGGLE);
        }
        let room = capacity
            .saturating_sub(SEGMENT_HEADER)
            .max(MIN_SEGMENT_DATA);
        let chunk = &data[*sent..(*sent + room).min(data.len())];
        *sent += chunk.len();
        *toggle = !*toggle;
        let last = *sent == data.len();
        let unused = MIN_SEGMENT_DATA.saturating_sub(chunk.len()) as u8;
        let mut response = Vec::with_capacity(SEGMENT_HEADER + chunk.len().max(MIN_SEGMENT_DATA));
        response.extend_from_slice(&(SERVICE_SDO_RESPONSE << 12).to_le_bytes());
        response.push(
            (SCS_UPLOAD_SEGMENT << 5)
                | if requested_toggle { TOGGLE } else { 0 }
                | (unused << 1)
                | if last { LAST_SEGMENT } else { 0 },
        );
        response.extend_from_slice(chunk);
        response.resize(SEGMENT_HEADER + chunk.len().max(MIN_SEGMENT_DATA), 0);
        if last {
            self.transfer = Transfer::Idle;
        }
        response
    }

    fn initiate_download(
        &mut self,
        request: &[u8],
        index: u16,
        sub_index: u8,
        app: &mut dyn Application,
        al_state: AlState,
    ) -> Result<Result<Vec<u8>, SdoAbort>, CoeError> {
        let command = request[2];
        let complete_access = command & COMPLETE_ACCESS != 0;
        let data = request.get(SDO_HEADER..).ok_or(CoeError::SizeTooShort)?;
        if complete_access && sub_index > 1 {
            return Ok(Err(SdoAbort::NO_COMPLETE_ACCESS));
        }
        let done = sdo_response(SCS_INITIATE_DOWNLOAD << 5, index, sub_index, &[0; 4]);
        if command & EXPEDITED != 0 {
            let len = if command & SIZE_INDICATED != 0 {
                4 - usize::from((command >> 2) & 0x03)
            } else {
                4
            };
            let value = data.get(..len).ok_or(CoeError::SizeTooShort)?;
            return Ok(app
                .sdo_download(index, sub_index, complete_access, value, al_state)
                .map(|()| done));
        }
        let size_field = data.get(..4).ok_or(CoeError::SizeTooShort)?;
        let available = &data[4..];
        let size = if command & SIZE_INDICATED != 0 {
            u32::from_le_bytes([size_field[0], size_field[1], size_field[2], size_field[3]])
        } else {
            available.len() as u32
        };
        if size > MAX_DOWNLOAD {
            return Ok(Err(ABORT_OUT_OF_MEMORY));
        }
        let size = size as usize;
        if available.len() >= size {
            return Ok(app
                .sdo_download(
                    index,
                    sub_index,
                    complete_access,
                    &available[..size],
                    al_state,
                )
                .map(|()| done));
        }
        let mut buffer = Vec::with_capacity(size);
        buffer.extend_from_slice(available);
        self.transfer = Transfer::Download {
            index,
            sub_index,
            complete_access,
            size,
            data: buffer,
            toggle: false,
        };
        Ok(Ok(done))
    }

    fn download_segment(
        &mut self,
        request: &[u8],
        app: &mut dyn Application,
        al_state: AlState,
    ) -> Vec<u8> {
        let Transfer::Download {
            index,
            sub_index,
            complete_access,
            size,
            data,
            toggle,
        } = &mut self.transfer
        else {
            return abort_response(0, 0, ABORT_COMMAND);
        };
        let (index, sub_index) = (*index, *sub_index);
        let command = request[2];
        let requested_toggle = command & TOGGLE != 0;
        if requested_toggle != *toggle {
            self.transfer = Transfer::Idle;
            return abort_response(index, sub_index, ABORT_TOGGLE);
        }
        let segment = request.get(SEGMENT_HEADER..).unwrap_or(&[]);
        let len = if segment.len() > MIN_SEGMENT_DATA {
            segment.len()
        } else {
            MIN_SEGMENT_DATA.saturating_sub(usize::from((command >> 1) & 0x07))
        };
        let Some(segment) = segment.get(..len) else {
            self.transfer = Transfer::Idle;
            return abort_response(index, sub_index, SdoAbort::LENGTH_MISMATCH);
        };
        if data.len() + segment.len() > *size {
            self.transfer = Transfer::Idle;
            return abort_response(index, sub_index, SdoAbort::LENGTH_MISMATCH);
        }
        data.extend_from_slice(segment);
        *toggle = !*toggle;
        let mut response = Vec::with_capacity(SEGMENT_HEADER + MIN_SEGMENT_DATA);
        response.extend_from_slice(&(SERVICE_SDO_RESPONSE << 12).to_le_bytes());
        response.push((SCS_DOWNLOAD_SEGMENT << 5) | if requested_toggle { TOGGLE } else { 0 });
        response.resize(SEGMENT_HEADER + MIN_SEGMENT_DATA, 0);
        if command & LAST_SEGMENT == 0 {
            return response;
        }
        let complete = data.len() == *size;
        let access = *complete_access;
        let data = std::mem::take(data);
        self.transfer = Transfer::Idle;
        let result = if complete {
            app.sdo_download(index, sub_index, access, &data, al_state)
        } else {
            Err(SdoAbort::LENGTH_MISMATCH)
        };
        match result {
            Ok(()) => response,
            Err(abort) => abort_response(index, sub_index, abort),
        }
    }
}

/// An SDO response: CoE header, `command`, index, subindex, `payload`.
fn sdo_response(command: u8, index: u16, sub_index: u8, payload: &[u8]) -> Vec<u8> {
    sdo_service(SERVICE_SDO_RESPONSE, command, index, sub_index, payload)
}

/// One SDO service frame: the CoE header of `service`, then `command`, index,
/// subindex and `payload`.
fn sdo_service(service: u16, command: u8, index: u16, sub_index: u8, payload: &[u8]) -> Vec<u8> {
    let mut response = Vec::with_capacity(SDO_HEADER + payload.len());
    response.extend_from_slice(&(service << 12).to_le_bytes());
    response.push(command);
    response.extend_from_slice(&index.to_le_bytes());
    response.push(sub_index);
    response.extend_from_slice(payload);
    response
}

/// An abort SDO transfer carrying `abort`'s code. ETG.1000.6 sends the abort with the
/// CoE service "SDO request" (2), not "SDO response" (3): a master such as SOEM takes a
/// reply with service 3 and a matching index for an upload and reads the abort code as
/// data.
fn abort_response(index: u16, sub_index: u8, abort: SdoAbort) -> Vec<u8> {
    sdo_service(
        SERVICE_SDO_REQUEST,
        SCS_ABORT << 5,
        index,
        sub_index,
        &abort.0.to_le_bytes(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io_device::IoDevice;

    const CAPACITY: usize = 32;

    fn request(service: &[u8]) -> Vec<u8> {
        let mut r = (SERVICE_SDO_REQUEST << 12).to_le_bytes().to_vec();
        r.extend_from_slice(service);
        r
    }

    fn serve(server: &mut SdoServer, app: &mut IoDevice, service: &[u8]) -> Vec<u8> {
        server
            .request(&request(service), app, AlState::PreOp, CAPACITY)
            .unwrap()
            .unwrap()
    }

    #[test]
    fn expedited_upload_and_download() {
        let (mut server, mut app) = (SdoServer::default(), IoDevice::new(0));
        // Upload 0x1C12:00 (UNSIGNED8 = 1): expedited, 3 bytes unused.
        let r = serve(&mut server, &mut app, &[0x40, 0x12, 0x1C, 0x00, 0, 0, 0, 0]);
        assert_eq!(r, [0x00, 0x30, 0x4F, 0x12, 0x1C, 0x00, 1, 0, 0, 0]);
        // Download 0x2000:02 (UNSIGNED16) = 0xBEEF, then read it back.
        let r = serve(
            &mut server,
            &mut app,
            &[0x2B, 0x00, 0x20, 0x02, 0xEF, 0xBE, 0, 0],
        );
        assert_eq!(r, [0x00, 0x30, 0x60, 0x00, 0x20, 0x02, 0, 0, 0, 0]);
        let r = serve(&mut server, &mut app, &[0x40, 0x00, 0x20, 0x02, 0, 0, 0, 0]);
        assert_eq!(&r[2..8], &[0x4B, 0x00, 0x20, 0x02, 0xEF, 0xBE]);
    }

    #[test]
    fn aborts() {
        let (mut server, mut app) = (SdoServer::default(), IoDevice::new(0));
        let r = serve(&mut server, &mut app, &[0x40, 0x34, 0x12, 0x00, 0, 0, 0, 0]);
        // CoE service 2 (SDO request), command 0x80, 0x1234:00, code 0x0602_0000.
        assert_eq!(
            r,
            [0x00, 0x20, 0x80, 0x34, 0x12, 0x00, 0x00, 0x00, 0x02, 0x06]
        );
        // Wrong length for an UNSIGNED16.
        let r = serve(&mut server, &mut app, &[0x2F, 0x00, 0x20, 0x02, 1, 0, 0, 0]);
        assert_eq!(&r[2..], &[0x80, 0x00, 0x20, 0x02, 0x10, 0x00, 0x07, 0x06]);
        // Segment without a transfer; unknown command specifier.
        let r = serve(&mut server, &mut app, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
        assert_eq!(&r[6..], &0x0504_0001u32.to_le_bytes());
        let r = serve(&mut server, &mut app, &[0xE0, 0, 0x20, 1, 0, 0, 0, 0]);
        assert_eq!(&r[6..], &0x0504_0001u32.to_le_bytes());
        // Complete access from subindex 2.
        let r = serve(&mut server, &mut app, &[0x50, 0x18, 0x10, 2, 0, 0, 0, 0]);
        assert_eq!(&r[6..], &SdoAbort::NO_COMPLETE_ACCESS.0.to_le_bytes());
        // A master abort gets no answer; other services and short requests are errors.
        let abort = request(&[0x80, 0, 0x20, 1, 0, 0, 0, 0]);
        assert_eq!(
            server.request(&abort, &mut app, AlState::PreOp, CAPACITY),
            Ok(None)
        );
        let info = [0x00, 0x80, 0x01, 0x00, 0x00, 0x00];
        assert_eq!(
            server.request(&info, &mut app, AlState::PreOp, CAPACITY),
            Err(CoeError::ServiceNotSupported)
        );
        assert_eq!(
            server.request(&request(&[0x40, 0x00]), &mut app, AlState::PreOp, CAPACITY),
            Err(CoeError::SizeTooShort)
        );
    }

    #[test]
    fn normal_and_segmented_upload() {
        let (mut server, mut app) = (SdoServer::default(), IoDevice::new(0));
        let name = app.identity().name.into_bytes();
        assert!(name.len() > 4);
        // A large capacity: one normal upload with the complete size.
        let r = server
            .request(
                &request(&[0x40, 0x08, 0x10, 0, 0, 0, 0, 0]),
                &mut app,
                AlState::PreOp,
                100,
            )
            .unwrap()
            .unwrap();
        assert_eq!(r[2], 0x41);
        assert_eq!(&r[6..10], &(name.len() as u32).to_le_bytes());
        assert_eq!(&r[10..], &name[..]);

        // A 16-byte capacity: 6 bytes in the initiate response, then segments of 13 and
        // the rest, toggling.
        let expected: Vec<u8> = (0..30).map(|b| b'A' + b).collect();
        let mut app = IoDevice::new(0).named(String::from_utf8(expected.clone()).unwrap());
        let mut got = Vec::new();
        let r = server
            .request(
                &request(&[0x40, 0x08, 0x10, 0, 0, 0, 0, 0]),
                &mut app,
                AlState::PreOp,
                16,
            )
            .unwrap()
            .unwrap();
        assert_eq!(&r[6..10], &30u32.to_le_bytes());
        got.extend_from_slice(&r[10..]);
        let mut toggle = 0u8;
        loop {
            let r = server
                .request(
                    &request(&[0x60 | toggle, 0, 0, 0, 0, 0, 0, 0]),
                    &mut app,
                    AlState::PreOp,
                    16,
                )
                .unwrap()
                .unwrap();
            assert_eq!(r[2] >> 5, 0, "upload segment response");
            assert_eq!(r[2] & TOGGLE, toggle);
            let len = if r.len() == 10 {
                7 - usize::from((r[2] >> 1) & 7)
            } else {
                r.len() - 3
            };
            got.extend_from_slice(&r[3..3 + len]);
            if r[2] & LAST_SEGMENT != 0 {
                break;
            }
            toggle ^= TOGGLE;
        }
        assert_eq!(got, expected);
        // A wrong toggle aborts the transfer.
        server
            .request(
                &request(&[0x40, 0x08, 0x10, 0, 0, 0, 0, 0]),
                &mut app,
                AlState::PreOp,
                16,
            )
            .unwrap();
        let r = server
            .request(
                &request(&[0x70, 0, 0, 0, 0, 0, 0, 0]),
                &mut app,
                AlState::PreOp,
                16,
            )
            .unwrap()
            .unwrap();
        assert_eq!(&r[6..], &0x0503_0000u32.to_le_bytes());
    }

    #[test]
    fn normal_and_segmented_download() {
        let (mut server, mut app) = (SdoServer::default(), IoDevice::new(0));
        // Normal download of a UNSIGNED32 with the size indicated.
        let r = serve(
            &mut server,
            &mut app,
            &[0x21, 0x00, 0x20, 0x03, 4, 0, 0, 0, 1, 2, 3, 4],
        );
        assert_eq!(r[2], 0x60);
        let r = serve(&mut server, &mut app, &[0x40, 0x00, 0x20, 0x03, 0, 0, 0, 0]);
        assert_eq!(&r[6..10], &[1, 2, 3, 4]);
        // Segmented: announce 4 bytes, send 1 in the initiate, then 2 + 1 in segments.
        let r = serve(
            &mut server,
            &mut app,
            &[0x21, 0x00, 0x20, 0x03, 4, 0, 0, 0, 9],
        );
        assert_eq!(r[2], 0x60);
        let r = serve(&mut server, &mut app, &[0x0A, 8, 7, 0, 0, 0, 0, 0]);
        assert_eq!(r[2], 0x20);
        let r = serve(&mut server, &mut app, &[0x1D, 6, 0, 0, 0, 0, 0, 0]);
        assert_eq!(r[2], 0x30);
        let r = serve(&mut server, &mut app, &[0x40, 0x00, 0x20, 0x03, 0, 0, 0, 0]);
        assert_eq!(&r[6..10], &[9, 8, 7, 6]);
        // A last segment that leaves the data short aborts with a length mismatch.
        serve(&mut server, &mut app, &[0x21, 0x00, 0x20, 0x03, 4, 0, 0, 0]);
        let r = serve(&mut server, &mut app, &[0x0B, 1, 2, 0, 0, 0, 0, 0]);
        assert_eq!(&r[6..], &SdoAbort::LENGTH_MISMATCH.0.to_le_bytes());
    }
}
