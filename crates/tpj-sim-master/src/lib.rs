//! `libtpj_sim_master.so`: the master interface of `examples-c/06_own_master.c`
//! (`examples-c/master.h`) on emulated drives, so that the example runs in the tests
//! without root, a network or hardware. A SOEM application implements the same interface
//! with SOEM; here it is [`tpj_ethercat::Master`] on a `sim:N...` bus of
//! [`tpj_emulator::SimLink`]: ethercrab brings the emulated drives to SAFE-OP with tpj's
//! CSP mapping and requests OP, and every send exchanges one frame.
//!
//! The process image of `sim:N`: two byte arrays, each drive's block back to back in bus
//! order, little-endian as EtherCAT carries it. Outputs (RxPDO 0x1600), 12 bytes per
//! drive: controlword 0x6040 (u16) at 0, target position 0x607A (i32) at 2, velocity
//! offset 0x60B1 (i32) at 6, torque offset 0x60B2 (i16) at 10. Inputs (TxPDO 0x1A00),
//! 14 bytes per drive: statusword 0x6041 (u16) at 0, position actual 0x6064 (i32) at 2,
//! velocity actual 0x606C (i32) at 6, torque actual 0x6077 (i16) at 10, error code
//! 0x603F (u16) at 12. `master_drive_image` reports these offsets (a drive whose options
//! leave an object out reports -1 for it). Positions in counts: 2^20 per revolution of
//! the emulated motor.
//!
//! Not part of libtpj or its header. Every function catches panics at the boundary and
//! answers NULL or bad arguments with an error return.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Duration;

use tpj_emulator::SimLink;
use tpj_ethercat::{ExecutorConfig, Master};

/// The handle of `master.h`: an open emulated bus and the frame timeout of its sends.
pub struct SimMaster {
    master: Master,
    /// How long a send waits for its frame: one servo period.
    frame_timeout: Duration,
}

/// Where one drive's objects lie, bytes (`MasterDriveImage` of `master.h`): `outputs`
/// and `inputs` are the offsets of the drive's blocks in the output and input images,
/// each object's offset is from the start of its block, -1 when it is not mapped.
#[repr(C)]
pub struct MasterDriveImage {
    pub outputs: usize,
    pub output_bytes: usize,
    pub inputs: usize,
    pub input_bytes: usize,
    pub controlword: i32,
    pub target_position: i32,
    pub velocity_offset: i32,
    pub torque_offset: i32,
    pub statusword: i32,
    pub position_actual: i32,
    pub velocity_actual: i32,
    pub torque_actual: i32,
    pub error_code: i32,
}

/// `f()`, or `failed` when it panics: no unwinding crosses into C.
fn guard<T>(failed: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(failed)
}

/// Copies `message` into `error` (`len` bytes, NUL-terminated, truncated) when `error`
/// is not NULL.
///
/// # Safety
/// `error` is NULL or `len` writable bytes.
unsafe fn report(error: *mut c_char, len: usize, message: &str) {
    if error.is_null() || len == 0 {
        return;
    }
    let n = message.len().min(len - 1);
    // SAFETY: `error` holds `len > n` bytes by the caller's contract.
    unsafe {
        std::ptr::copy_nonoverlapping(message.as_ptr().cast::<c_char>(), error, n);
        *error.add(n) = 0;
    }
}

/// Opens the emulated bus `interface` (`sim:N[?options]`, the syntax of tpj's `sim:`
/// interfaces) for a servo period of `period_ns` (> 0): discovery, tpj's CSP mapping on
/// every drive, distributed clocks, SAFE-OP and the request for OP, which the drives
/// reach once process data flows (`master_all_op`). Returns 0 and `*master`, or -1 with
/// the reason in `error` (`error_len` bytes, may be NULL) and `*master` NULL.
///
/// # Safety
/// `interface` is NULL or a NUL-terminated string; `master` is NULL or writable; `error`
/// is NULL or `error_len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_open(
    interface: *const c_char,
    period_ns: u64,
    master: *mut *mut SimMaster,
    error: *mut c_char,
    error_len: usize,
) -> i32 {
    let opened = guard(Err("internal error (a panic)".to_string()), || {
        if master.is_null() {
            return Err("master is NULL".to_string());
        }
        // SAFETY: writable by the caller's contract.
        unsafe { *master = std::ptr::null_mut() };
        if interface.is_null() {
            return Err("interface is NULL".to_string());
        }
        if period_ns == 0 {
            return Err("period_ns is 0".to_string());
        }
        // SAFETY: NUL-terminated by the caller's contract.
        let name = unsafe { CStr::from_ptr(interface) }
            .to_str()
            .map_err(|_| "interface is not UTF-8".to_string())?;
        let link = SimLink::parse(name).map_err(|e| e.to_string())?;
        let config = ExecutorConfig {
            cycle_period_ns: period_ns,
            ..ExecutorConfig::default()
        };
        let opened = Master::open_on(Box::new(link), &config).map_err(|e| e.to_string())?;
        let handle = Box::new(SimMaster {
            master: opened,
            frame_timeout: Duration::from_nanos(period_ns),
        });
        // SAFETY: checked non-NULL above.
        unsafe { *master = Box::into_raw(handle) };
        Ok(())
    });
    match opened {
        Ok(()) => 0,
        Err(message) => {
            // SAFETY: forwarded to the caller.
            unsafe { report(error, error_len, &message) };
            -1
        }
    }
}

/// The handle behind `master`, or `None` for NULL.
///
/// # Safety
/// `master` is NULL or a live handle of `master_open` that no other thread uses.
unsafe fn handle<'a>(master: *mut SimMaster) -> Option<&'a mut SimMaster> {
    // SAFETY: as documented.
    unsafe { master.as_mut() }
}

/// The number of CiA-402 drives on the bus (0 for NULL).
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_drive_count(master: *mut SimMaster) -> usize {
    guard(0, || {
        // SAFETY: forwarded to the caller.
        unsafe { handle(master) }.map_or(0, |m| m.master.drives().len())
    })
}

/// Writes where drive `drive`'s objects lie to `*image`. Returns 0, or -1 for NULL
/// arguments or no such drive.
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses; `image` is NULL or
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_drive_image(
    master: *mut SimMaster,
    drive: usize,
    image: *mut MasterDriveImage,
) -> i32 {
    guard(-1, || {
        // SAFETY: forwarded to the caller.
        let (Some(m), Some(out)) = (unsafe { handle(master) }, unsafe { image.as_mut() }) else {
            return -1;
        };
        let Some(d) = m.master.image(drive) else {
            return -1;
        };
        let at = |offset: usize| i32::try_from(offset).unwrap_or(-1);
        let maybe = |offset: Option<usize>| offset.map_or(-1, at);
        *out = MasterDriveImage {
            outputs: d.outputs,
            output_bytes: d.output_bytes,
            inputs: d.inputs,
            input_bytes: d.input_bytes,
            controlword: at(d.controlword),
            target_position: at(d.target_position),
            velocity_offset: maybe(d.velocity_offset),
            torque_offset: maybe(d.torque_offset),
            statusword: at(d.statusword),
            position_actual: at(d.position_actual),
            velocity_actual: maybe(d.velocity_actual),
            torque_actual: maybe(d.torque_actual),
            error_code: maybe(d.error_code),
        };
        0
    })
}

/// The output image (`*len` bytes, `len` may be NULL), written by the caller before each
/// `master_send_processdata`; NULL (and `*len` 0) for a NULL `master`. Valid until
/// `master_close`.
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses; `len` is NULL or
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_outputs(master: *mut SimMaster, len: *mut usize) -> *mut u8 {
    guard(std::ptr::null_mut(), || {
        // SAFETY: forwarded to the caller.
        let (image, n) = match unsafe { handle(master) } {
            Some(m) => {
                let outputs = m.master.outputs();
                (outputs.as_mut_ptr(), outputs.len())
            }
            None => (std::ptr::null_mut(), 0),
        };
        // SAFETY: NULL or writable by the caller's contract.
        if let Some(len) = unsafe { len.as_mut() } {
            *len = n;
        }
        image
    })
}

/// The input image (`*len` bytes, `len` may be NULL) as the last
/// `master_receive_processdata` left it; NULL (and `*len` 0) for a NULL `master`. Valid
/// until `master_close`.
///
/// # Safety
/// As `master_outputs`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_inputs(master: *mut SimMaster, len: *mut usize) -> *const u8 {
    guard(std::ptr::null(), || {
        // SAFETY: forwarded to the caller.
        let (image, n) = match unsafe { handle(master) } {
            Some(m) => (m.master.inputs().as_ptr(), m.master.inputs().len()),
            None => (std::ptr::null(), 0),
        };
        // SAFETY: NULL or writable by the caller's contract.
        if let Some(len) = unsafe { len.as_mut() } {
            *len = n;
        }
        image
    })
}

/// Sends the output image in one process-data frame and waits for its reply, at most one
/// servo period (then the frame counts as lost). Returns 0 when the reply came, 1 when
/// it did not, -1 for a NULL `master`.
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_send_processdata(master: *mut SimMaster) -> i32 {
    guard(-1, || {
        // SAFETY: forwarded to the caller.
        unsafe { handle(master) }.map_or(-1, |m| i32::from(!m.master.send(m.frame_timeout)))
    })
}

/// Copies the inputs of the last frame's reply into the input image and returns its
/// working counter; -1 when the last send got no reply (the image unchanged) or for a
/// NULL `master`.
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_receive_processdata(master: *mut SimMaster) -> i32 {
    guard(-1, || {
        // SAFETY: forwarded to the caller.
        unsafe { handle(master) }
            .and_then(|m| m.master.receive())
            .map_or(-1, i32::from)
    })
}

/// The working counter of a frame every SubDevice answered with its inputs and outputs
/// (-1 for a NULL `master`).
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_expected_wkc(master: *mut SimMaster) -> i32 {
    guard(-1, || {
        // SAFETY: forwarded to the caller.
        unsafe { handle(master) }.map_or(-1, |m| i32::from(m.master.expected_working_counter()))
    })
}

/// 1 when the last frame came back with every SubDevice in OP, 0 otherwise or for a NULL
/// `master`.
///
/// # Safety
/// `master` is NULL or a live handle that no other thread uses.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_all_op(master: *mut SimMaster) -> i32 {
    guard(0, || {
        // SAFETY: forwarded to the caller.
        unsafe { handle(master) }.map_or(0, |m| i32::from(m.master.all_op()))
    })
}

/// Takes the bus to INIT and frees the handle; NULL is a no-op.
///
/// # Safety
/// `master` is NULL or a live handle that no thread uses after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn master_close(master: *mut SimMaster) {
    if master.is_null() {
        return;
    }
    // SAFETY: from `Box::into_raw` in `master_open`, by the caller's contract; a panic
    // while dropping is caught (the handle is then leaked, not freed twice).
    let handle = unsafe { Box::from_raw(master) };
    guard((), move || drop(handle));
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ptr::{null, null_mut};

    /// `master_open` of `name`: the status, the handle and the message.
    fn open(name: &CStr) -> (i32, *mut SimMaster, String) {
        let mut master = std::ptr::dangling_mut::<SimMaster>();
        let mut error = [0 as c_char; 256];
        // SAFETY: a NUL-terminated name, a writable handle and buffer.
        let status = unsafe {
            master_open(
                name.as_ptr(),
                1_000_000,
                &mut master,
                error.as_mut_ptr(),
                256,
            )
        };
        // SAFETY: NUL-terminated by `report` (or still all zero).
        let message = unsafe { CStr::from_ptr(error.as_ptr()) };
        (status, master, message.to_string_lossy().into_owned())
    }

    #[test]
    fn bad_arguments_get_an_error_return() {
        let (status, master, message) = open(c"sim:0");
        assert_eq!((status, master), (-1, null_mut()));
        assert!(message.contains("sim:0"), "{message}");
        let (status, _, message) = open(c"eth0");
        assert_eq!(status, -1);
        assert!(message.contains("sim:N"), "{message}");
        let mut handle = null_mut();
        // SAFETY: NULL arguments are part of each function's contract.
        unsafe {
            assert_eq!(master_open(null(), 1, &mut handle, null_mut(), 0), -1);
            assert_eq!(
                master_open(c"sim:1".as_ptr(), 0, &mut handle, null_mut(), 0),
                -1
            );
            assert_eq!(
                master_open(c"sim:1".as_ptr(), 1, null_mut(), null_mut(), 0),
                -1
            );
            assert!(handle.is_null());
            assert_eq!(master_drive_count(null_mut()), 0);
            assert_eq!(master_drive_image(null_mut(), 0, null_mut()), -1);
            let mut len = 7;
            assert!(master_outputs(null_mut(), &mut len).is_null());
            assert_eq!(len, 0);
            assert!(master_inputs(null_mut(), null_mut()).is_null());
            assert_eq!(master_send_processdata(null_mut()), -1);
            assert_eq!(master_receive_processdata(null_mut()), -1);
            assert_eq!(master_expected_wkc(null_mut()), -1);
            assert_eq!(master_all_op(null_mut()), 0);
            master_close(null_mut());
        }
    }

    #[test]
    fn an_open_bus_describes_its_drives_and_refuses_a_drive_it_lacks() {
        let (status, master, message) = open(c"sim:2");
        assert_eq!(status, 0, "{message}");
        let mut image = MasterDriveImage {
            outputs: 0,
            output_bytes: 0,
            inputs: 0,
            input_bytes: 0,
            controlword: 0,
            target_position: 0,
            velocity_offset: 0,
            torque_offset: 0,
            statusword: 0,
            position_actual: 0,
            velocity_actual: 0,
            torque_actual: 0,
            error_code: 0,
        };
        // SAFETY: a live handle, writable arguments; closed last.
        unsafe {
            assert_eq!(master_drive_count(master), 2);
            assert_eq!(master_drive_image(master, 1, &mut image), 0);
            assert_eq!(
                (image.outputs, image.inputs, image.error_code),
                (12, 14, 12)
            );
            assert_eq!(master_drive_image(master, 2, &mut image), -1);
            assert_eq!(master_drive_image(master, 0, null_mut()), -1);
            let mut len = 0;
            assert!(!master_outputs(master, &mut len).is_null());
            assert_eq!(len, 24);
            assert!(!master_inputs(master, &mut len).is_null());
            assert_eq!(len, 28);
            assert_eq!(master_expected_wkc(master), 6);
            assert_eq!(master_receive_processdata(master), -1, "nothing sent yet");
            // A frame goes around within the period (a loaded machine may lose one).
            assert!((0..100).any(|_| master_send_processdata(master) == 0));
            assert_eq!(master_receive_processdata(master), 6);
            master_close(master);
        }
    }
}
