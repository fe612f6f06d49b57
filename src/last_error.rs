//! The thread-local message of the last error, and `tpj_last_error`.

use std::cell::RefCell;
use std::ffi::c_char;

thread_local! {
    static LAST_ERROR: RefCell<String> = const { RefCell::new(String::new()) };
}

/// Records `message` as the calling thread's last error.
pub(crate) fn set(message: String) {
    LAST_ERROR.with(|m| *m.borrow_mut() = message);
}

/// Copies the calling thread's last error message into `buffer` (at most `len` bytes
/// including the terminating NUL; truncated if needed, always NUL-terminated when
/// `len > 0`) and returns the full message length in bytes, excluding the NUL. Call with
/// `buffer = NULL, len = 0` to learn the size. The message is kept until the next failing
/// call on the same thread; successful calls leave it alone.
///
/// # Safety
/// `buffer` is NULL or points to `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_last_error(buffer: *mut c_char, len: usize) -> usize {
    LAST_ERROR.with(|m| {
        let m = m.borrow();
        if !buffer.is_null() && len > 0 {
            let n = m.len().min(len - 1);
            // SAFETY: the caller gives `len` writable bytes; n + 1 <= len.
            unsafe {
                std::ptr::copy_nonoverlapping(m.as_ptr().cast::<c_char>(), buffer, n);
                *buffer.add(n) = 0;
            }
        }
        m.len()
    })
}
