//! The panic boundary and pointer checks shared by every C function.
//!
//! Every `extern "C"` body runs inside `call`, which catches panics, records the error
//! message of the thread and returns the status. Raw pointers become references only
//! through the checked helpers of this file, so the NULL and length rules live in one
//! place.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::TpjStatus;
use crate::last_error;
use tpj_core::Error;

/// Why a C call failed: a NULL argument, or an error of the Rust API as the C caller
/// sees it (its status and its message).
pub(crate) enum Failure {
    Null(&'static str),
    Error { status: TpjStatus, message: String },
}

impl Failure {
    /// The failure `error` is, with the status [`TpjStatus`]'s mapping gives it.
    fn of<E>(error: &E) -> Failure
    where
        E: std::fmt::Display,
        for<'a> TpjStatus: From<&'a E>,
    {
        Failure::Error {
            status: TpjStatus::from(error),
            message: error.to_string(),
        }
    }
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::of(&e)
    }
}

#[cfg(feature = "ethercat")]
impl From<tpj_ethercat::Error> for Failure {
    fn from(e: tpj_ethercat::Error) -> Self {
        Failure::of(&e)
    }
}

#[cfg(feature = "sim")]
impl From<tpj_emulator::SpecError> for Failure {
    fn from(e: tpj_emulator::SpecError) -> Self {
        Failure::Error {
            status: TpjStatus::TPJ_ERR_INVALID_ARGUMENT,
            message: e.to_string(),
        }
    }
}

/// Runs `body` for the C function `function`: returns its status, or records the error
/// (prefixed with the function name) and returns its status; a panic becomes
/// `TPJ_ERR_PANIC` with the panic message.
pub(crate) fn call(function: &str, body: impl FnOnce() -> Result<TpjStatus, Failure>) -> TpjStatus {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(status)) => status,
        Ok(Err(Failure::Null(argument))) => {
            last_error::set(format!("{function}: argument `{argument}` is NULL"));
            TpjStatus::TPJ_ERR_NULL_POINTER
        }
        Ok(Err(Failure::Error { status, message })) => {
            last_error::set(format!("{function}: {message}"));
            status
        }
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic payload".into());
            last_error::set(format!("{function}: internal error (panic): {message}"));
            TpjStatus::TPJ_ERR_PANIC
        }
    }
}

/// A shared reference to a handle or input struct; NULL is an error naming `name`.
///
/// # Safety
/// `ptr` is NULL or points to a live `T` for the duration of the call.
pub(crate) unsafe fn reference<'a, T>(ptr: *const T, name: &'static str) -> Result<&'a T, Failure> {
    // SAFETY: forwarded to the caller.
    unsafe { ptr.as_ref() }.ok_or(Failure::Null(name))
}

/// A mutable reference to a handle or output value; NULL is an error naming `name`.
///
/// # Safety
/// `ptr` is NULL or points to a live, writable `T` for the duration of the call.
pub(crate) unsafe fn reference_mut<'a, T>(
    ptr: *mut T,
    name: &'static str,
) -> Result<&'a mut T, Failure> {
    // SAFETY: forwarded to the caller.
    unsafe { ptr.as_mut() }.ok_or(Failure::Null(name))
}

/// An input array of `len` doubles; NULL is an error naming `name` (even when `len` is 0).
///
/// # Safety
/// `ptr` is NULL or points to `len` readable doubles.
pub(crate) unsafe fn input<'a>(
    ptr: *const f64,
    len: usize,
    name: &'static str,
) -> Result<&'a [f64], Failure> {
    if ptr.is_null() {
        return Err(Failure::Null(name));
    }
    // SAFETY: non-NULL and, by the caller's contract, `len` readable doubles.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// An optional input array: NULL gives `None`.
///
/// # Safety
/// `ptr` is NULL or points to `len` readable doubles.
pub(crate) unsafe fn optional_input<'a>(ptr: *const f64, len: usize) -> Option<&'a [f64]> {
    // SAFETY: forwarded to the caller.
    (!ptr.is_null()).then(|| unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// An output array of `len` doubles; NULL is an error naming `name`.
///
/// # Safety
/// `ptr` is NULL or points to `len` writable doubles not aliased by any other argument.
pub(crate) unsafe fn output<'a>(
    ptr: *mut f64,
    len: usize,
    name: &'static str,
) -> Result<&'a mut [f64], Failure> {
    if ptr.is_null() {
        return Err(Failure::Null(name));
    }
    // SAFETY: non-NULL and, by the caller's contract, `len` writable doubles.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// An optional output array: NULL gives `None`.
///
/// # Safety
/// `ptr` is NULL or points to `len` writable doubles not aliased by any other argument.
pub(crate) unsafe fn optional_output<'a>(ptr: *mut f64, len: usize) -> Option<&'a mut [f64]> {
    // SAFETY: forwarded to the caller.
    (!ptr.is_null()).then(|| unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// An optional NUL-terminated UTF-8 string argument: NULL gives `None`.
///
/// # Safety
/// `ptr` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn optional_str<'a>(
    ptr: *const c_char,
    name: &'static str,
) -> Result<Option<&'a str>, Failure> {
    if ptr.is_null() {
        return Ok(None);
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    let s = unsafe { CStr::from_ptr(ptr) };
    s.to_str()
        .map(Some)
        .map_err(|_| Error::invalid(name, "is not valid UTF-8").into())
}

/// Copies `text` (`what` names it in errors) NUL-terminated into `buffer` of `len` bytes
/// and its length in bytes, without the NUL, to `*length` (when not NULL, also on a too
/// small buffer). `buffer = NULL, len = 0` only asks for the length. A buffer too small
/// for text and NUL is an error naming `len` and the size needed; the buffer then holds
/// the empty string.
///
/// # Safety
/// `buffer` is NULL or points to `len` writable bytes; `length` is NULL or writable.
pub(crate) unsafe fn write_text(
    text: &str,
    what: &str,
    buffer: *mut c_char,
    len: usize,
    length: *mut usize,
) -> Result<TpjStatus, Failure> {
    // SAFETY: NULL or writable by the caller's contract.
    if let Some(length) = unsafe { length.as_mut() } {
        *length = text.len();
    }
    if buffer.is_null() {
        return if len == 0 {
            Ok(TpjStatus::TPJ_OK)
        } else {
            Err(Failure::Null("buffer"))
        };
    }
    if len <= text.len() {
        if len > 0 {
            // SAFETY: `len` >= 1 writable bytes by the caller's contract.
            unsafe { *buffer = 0 };
        }
        return Err(Error::invalid(
            "len",
            format!(
                "{what} `{text}` needs {} bytes with its NUL, the buffer has {len}",
                text.len() + 1
            ),
        )
        .into());
    }
    // SAFETY: `len` > text.len() writable bytes by the caller's contract.
    unsafe {
        std::ptr::copy_nonoverlapping(text.as_ptr().cast::<c_char>(), buffer, text.len());
        *buffer.add(text.len()) = 0;
    }
    Ok(TpjStatus::TPJ_OK)
}

/// Sets the out-handle `*out` to NULL unless `out` itself is NULL: the first thing every
/// constructor does, so that `*out` is NULL after any failure, also one found before
/// [`create`] runs.
///
/// # Safety
/// `out` is NULL or writable.
pub(crate) unsafe fn clear_out<T>(out: *mut *mut T) {
    // SAFETY: forwarded to the caller.
    if let Some(out) = unsafe { out.as_mut() } {
        *out = std::ptr::null_mut();
    }
}

/// Writes a new handle holding what `build` makes to `*out` (the out-argument `name`, which
/// must not be NULL); `*out` is NULL whenever `build` fails.
///
/// # Safety
/// `out` is NULL or writable.
pub(crate) unsafe fn create<T>(
    out: *mut *mut T,
    name: &'static str,
    build: impl FnOnce() -> Result<T, Failure>,
) -> Result<TpjStatus, Failure> {
    // SAFETY: forwarded to the caller.
    let out = unsafe { reference_mut(out, name) }?;
    *out = std::ptr::null_mut();
    *out = Box::into_raw(Box::new(build()?));
    Ok(TpjStatus::TPJ_OK)
}

/// Frees a handle made by [`create`]; NULL is a no-op.
///
/// # Safety
/// `ptr` is NULL or a handle made by [`create`] that has not been freed.
pub(crate) unsafe fn free_handle<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: made by Box::into_raw in create and not freed before.
        drop(unsafe { Box::from_raw(ptr) });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let status = call("tpj_test", || -> Result<TpjStatus, Failure> {
            panic!("grid point 7 went wrong")
        });
        assert_eq!(status, TpjStatus::TPJ_ERR_PANIC);
        let mut buf = [0 as c_char; 128];
        // SAFETY: 128 writable bytes.
        let n = unsafe { last_error::tpj_last_error(buf.as_mut_ptr(), buf.len()) };
        // SAFETY: tpj_last_error NUL-terminates.
        let text = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
        assert_eq!(n, text.len());
        assert!(
            text.contains("tpj_test") && text.contains("grid point 7 went wrong"),
            "{text}"
        );
    }

    #[test]
    fn null_and_errors_name_the_argument() {
        let status = call("tpj_test", || {
            // SAFETY: NULL is allowed by the contract.
            unsafe { input(std::ptr::null(), 3, "q") }.map(|_| TpjStatus::TPJ_OK)
        });
        assert_eq!(status, TpjStatus::TPJ_ERR_NULL_POINTER);
        let mut buf = [0 as c_char; 8];
        // SAFETY: 8 writable bytes; truncation is part of the contract under test.
        let n = unsafe { last_error::tpj_last_error(buf.as_mut_ptr(), buf.len()) };
        let full = "tpj_test: argument `q` is NULL";
        assert_eq!(n, full.len());
        // SAFETY: NUL-terminated within the buffer.
        let truncated = unsafe { CStr::from_ptr(buf.as_ptr()) };
        assert_eq!(truncated.to_str().unwrap(), &full[..7]);
    }
}
