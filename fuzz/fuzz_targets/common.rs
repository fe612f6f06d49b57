//! What both fuzz targets share: the boundary contract on every status, and hostile
//! numbers decoded from the fuzz input.
//!
//! A broken contract aborts the process (a panic, which libFuzzer reports as a crash with
//! the input that caused it): `TPJ_ERR_PANIC` (a bug inside tpj caught at the C boundary;
//! the panic hook of libfuzzer-sys already aborts at the panic itself), an error status
//! without a message of its own, an out-handle left non-NULL after a failure.

use std::ffi::{CStr, c_char};
use std::ptr;

use libfuzzer_sys::arbitrary::{Result, Unstructured};
use tpj::ffi::TpjStatus;
use tpj::ffi::last_error::tpj_last_error;
use tpj::ffi::path::tpj_path_dof;

/// The calling thread's last error message.
pub fn last_error() -> String {
    // SAFETY: NULL buffer with length 0 asks for the size only.
    let n = unsafe { tpj_last_error(ptr::null_mut(), 0) };
    let mut buf = vec![0 as c_char; n + 1];
    // SAFETY: `buf` has n + 1 writable bytes.
    unsafe { tpj_last_error(buf.as_mut_ptr(), buf.len()) };
    // SAFETY: tpj_last_error NUL-terminates within the buffer.
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) };
    text.to_string_lossy().into_owned()
}

/// Success or clamped.
pub fn succeeded(status: TpjStatus) -> bool {
    matches!(status, TpjStatus::TPJ_OK | TpjStatus::TPJ_CLAMPED)
}

/// Runs one C call of `function` and checks its status: never `TPJ_ERR_PANIC`, and an
/// error leaves a message of its own that starts with the function name (a message left
/// by an earlier call is replaced first by a known one, which must not survive).
pub fn ffi(function: &str, call: impl FnOnce() -> TpjStatus) -> TpjStatus {
    // SAFETY: NULL arguments are allowed and rejected.
    let planted = unsafe { tpj_path_dof(ptr::null(), ptr::null_mut()) };
    assert_eq!(planted, TpjStatus::TPJ_ERR_NULL_POINTER);
    let sentinel = last_error();
    let status = call();
    if succeeded(status) {
        return status;
    }
    let message = last_error();
    assert_ne!(
        status,
        TpjStatus::TPJ_ERR_PANIC,
        "{function} panicked inside tpj: {message}"
    );
    assert!(
        message != sentinel && message.starts_with(&format!("{function}: ")),
        "{function} returned {status:?} without a message of its own (last error: {message:?})"
    );
    status
}

/// Checks the out-handle of a constructor that returned `status`: non-NULL on success,
/// NULL on failure.
pub fn check_handle<T>(function: &str, status: TpjStatus, handle: *mut T) {
    assert_eq!(
        handle.is_null(),
        !succeeded(status),
        "{function} returned {status:?} with the out-handle {handle:?}"
    );
}

/// A non-NULL garbage value for out-handles, so that a failure that leaves them alone is
/// caught.
pub fn garbage<T>() -> *mut T {
    ptr::NonNull::dangling().as_ptr()
}

/// The special values hostile numbers are drawn from.
const SPECIALS: [f64; 14] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    1e300,
    -1e300,
    1e155,
    1e-300,
    5e-324,
    f64::MIN_POSITIVE,
    0.0,
    -0.0,
    1e-13,
    1e10,
    -1e10,
];

/// A number: mostly in [lo, hi], sometimes a special value or any bit pattern.
pub fn number(u: &mut Unstructured, lo: f64, hi: f64) -> Result<f64> {
    Ok(match u.int_in_range(0u8..=15)? {
        0 => *u.choose(&SPECIALS)?,
        1 => f64::from_bits(u.arbitrary()?),
        _ => lo + (hi - lo) * f64::from(u.arbitrary::<u16>()?) / f64::from(u16::MAX),
    })
}

/// `n` numbers of [`number`].
pub fn numbers(u: &mut Unstructured, n: usize, lo: f64, hi: f64) -> Result<Vec<f64>> {
    (0..n).map(|_| number(u, lo, hi)).collect()
}
