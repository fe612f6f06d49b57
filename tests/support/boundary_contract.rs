//! The contract of the C boundary, checked on every call a test or fuzz target makes
//! (shared by `tests/hostile.rs` and the targets of `fuzz/`): each call returns a status
//! and never `TPJ_ERR_PANIC`; an error comes with a message of its own, prefixed with the
//! function name, that names the argument for an invalid or NULL one; an out-handle is
//! NULL after a failure.

use std::ffi::{CStr, c_char};
use std::ptr;

use tpj::TpjStatus;
use tpj::last_error::tpj_last_error;
use tpj::path::tpj_path_dof;

/// The calling thread's last error message.
pub fn last_error() -> String {
    // SAFETY: NULL buffer with length 0 asks for the size only.
    let n = unsafe { tpj_last_error(ptr::null_mut(), 0) };
    let mut buf = vec![0 as c_char; n + 1];
    // SAFETY: `buf` has n + 1 writable bytes.
    let m = unsafe { tpj_last_error(buf.as_mut_ptr(), buf.len()) };
    assert_eq!(m, n, "tpj_last_error changed its length between two calls");
    // SAFETY: tpj_last_error NUL-terminates within the buffer.
    let text = unsafe { CStr::from_ptr(buf.as_ptr()) };
    text.to_str()
        .expect("tpj_last_error gives UTF-8")
        .to_owned()
}

/// The message a failing `tpj_path_dof(NULL, NULL)` leaves: planted before every call
/// under test, so that an error status whose call sets no message of its own is caught.
fn plant_sentinel() -> String {
    // SAFETY: NULL arguments are allowed and rejected.
    let status = unsafe { tpj_path_dof(ptr::null(), ptr::null_mut()) };
    assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
    last_error()
}

/// Runs one C call of the function `function` and checks the boundary contract on its
/// status: never `TPJ_ERR_PANIC`; an error leaves a message of its own that starts with
/// the function name and, for an invalid or NULL argument, names it in backquotes.
pub fn ffi(function: &str, call: impl FnOnce() -> TpjStatus) -> TpjStatus {
    let sentinel = plant_sentinel();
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
    if matches!(
        status,
        TpjStatus::TPJ_ERR_INVALID_ARGUMENT | TpjStatus::TPJ_ERR_NULL_POINTER
    ) {
        assert!(
            message.contains("argument `"),
            "{function} returned {status:?} without naming the argument: {message}"
        );
    }
    status
}

/// Success, or success with a clamped time or path parameter.
pub fn succeeded(status: TpjStatus) -> bool {
    matches!(status, TpjStatus::TPJ_OK | TpjStatus::TPJ_CLAMPED)
}

/// A non-NULL garbage value for out-handles, so that a call that fails without setting
/// `*out = NULL` is caught.
pub fn garbage<T>() -> *mut T {
    ptr::NonNull::dangling().as_ptr()
}

/// Checks the out-handle contract after a constructor returned `status`: a live handle on
/// success, NULL on failure.
pub fn check_handle<T>(function: &str, status: TpjStatus, handle: *mut T) {
    if succeeded(status) {
        assert!(!handle.is_null(), "{function} succeeded with a NULL handle");
    } else {
        assert!(
            handle.is_null(),
            "{function} failed with {status:?} but left its out-handle non-NULL"
        );
    }
}
