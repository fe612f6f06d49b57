//! Structs that cross the ABI begin with `uint32_t struct_size` so that they can grow at
//! their end without breaking callers, the rule of openat2(2) and clone3(2):
//!
//! - an init function takes the caller's `sizeof`: it writes the defaults of the fields
//!   it knows, zeroes any bytes beyond them (fields of a newer tpj.h this library does not
//!   know) and sets `struct_size`; it never writes past the caller's struct;
//! - a struct read from the caller is read only up to its `struct_size`; the fields of a
//!   smaller, older struct take their defaults, and the settings of a larger, newer one
//!   beyond this library's fields must be zero (a newer setting this library cannot
//!   honour is refused, naming its byte, not ignored);
//! - a struct written back (a report, statistics) is written only up to its
//!   `struct_size`.
//!
//! A size below the first release's, or between two released sizes, is refused.

use crate::boundary::Failure;
use tpj_core::Error;

/// A C struct that begins with `uint32_t struct_size`.
///
/// # Safety
/// The implementor is `#[repr(C)]`, begins with a `u32` (its `struct_size`), and every bit
/// pattern of each of its fields is a valid value (integers, floats, raw pointers and
/// arrays of them): its bytes may be copied from whatever a C caller wrote.
pub(crate) unsafe trait Versioned: Copy {
    /// Its size in each release of the ABI, oldest first; the last is this library's.
    const RELEASED_SIZES: &'static [usize];
    /// How messages name a pointer to it (`options`, `report`).
    const ARGUMENT: &'static str;
    /// The init function that fills it.
    const INIT: &'static str;
    /// Whether bytes beyond this library's fields are inputs a newer caller may set, so
    /// must be zero when read (settings), or may be the caller's own outputs (a report).
    const TAIL_IS_INPUT: bool = true;
}

fn size_error<T: Versioned>(size: usize, why: String) -> Failure {
    Error::invalid(
        format!("{}->struct_size", T::ARGUMENT),
        format!(
            "is {size}, {why}: fill it with {}({}, sizeof *{}) from a tpj.h",
            T::INIT,
            T::ARGUMENT,
            T::ARGUMENT
        ),
    )
    .into()
}

/// `size` as a caller's struct size: a released size, or larger than this library's.
fn check_size<T: Versioned>(size: usize) -> Result<usize, Failure> {
    let ours = std::mem::size_of::<T>();
    let first = T::RELEASED_SIZES[0];
    if size < first {
        return Err(size_error::<T>(
            size,
            format!("smaller than the first release's {first} bytes"),
        ));
    }
    if size < ours && !T::RELEASED_SIZES.contains(&size) {
        return Err(size_error::<T>(
            size,
            format!(
                "not the size of any release of this struct ({:?})",
                T::RELEASED_SIZES
            ),
        ));
    }
    if u32::try_from(size).is_err() {
        return Err(size_error::<T>(size, "more than a u32 holds".to_string()));
    }
    Ok(size)
}

/// The caller's `struct_size`, checked (a struct to be written later is checked first, so
/// that a refusal leaves it as it was).
///
/// # Safety
/// `ptr` is non-NULL and points to a readable struct that starts with a `u32`.
pub(crate) unsafe fn caller_size<T: Versioned>(ptr: *const T) -> Result<usize, Failure> {
    // SAFETY: the caller's contract.
    let size = unsafe { std::ptr::read(ptr.cast::<u32>()) };
    check_size::<T>(size as usize)
}

/// Fills the caller's struct of `size` bytes at `ptr` with `defaults` (the prefix it
/// knows), zeroes the bytes beyond this library's fields and sets `struct_size = size`.
///
/// # Safety
/// `ptr` is non-NULL and points to `size` writable bytes, aligned for `T`.
pub(crate) unsafe fn init<T: Versioned>(
    ptr: *mut T,
    size: usize,
    defaults: &T,
) -> Result<(), Failure> {
    let size = check_size::<T>(size)?;
    let ours = std::mem::size_of::<T>();
    let bytes = ptr.cast::<u8>();
    // SAFETY: `size` writable bytes at `ptr` by the caller's contract; `defaults` is a
    // live `T`, of which at most `ours` bytes are read.
    unsafe {
        std::ptr::copy_nonoverlapping((defaults as *const T).cast::<u8>(), bytes, size.min(ours));
        if size > ours {
            std::ptr::write_bytes(bytes.add(ours), 0, size - ours);
        }
        std::ptr::write(ptr.cast::<u32>(), size as u32);
    }
    Ok(())
}

/// The caller's struct at `ptr` as this library's `T`: the fields it holds, `defaults`
/// for those of a newer release it lacks. Bytes beyond this library's fields must be zero
/// where they are settings ([`Versioned::TAIL_IS_INPUT`]).
///
/// # Safety
/// `ptr` is non-NULL and points to a readable struct of at least its `struct_size` bytes.
pub(crate) unsafe fn read<T: Versioned>(ptr: *const T, defaults: T) -> Result<T, Failure> {
    // SAFETY: the caller's contract.
    let size = unsafe { caller_size(ptr) }?;
    let ours = std::mem::size_of::<T>();
    let bytes = ptr.cast::<u8>();
    if size > ours && T::TAIL_IS_INPUT {
        // SAFETY: `size` readable bytes by the caller's contract.
        let tail = unsafe { std::slice::from_raw_parts(bytes.add(ours), size - ours) };
        if let Some(k) = tail.iter().position(|&b| b != 0) {
            return Err(Error::invalid(
                T::ARGUMENT,
                format!(
                    "byte {} is set, in a field this libtpj does not know (it knows the first \
                     {ours} of the struct's {size} bytes): a newer tpj.h's field this library \
                     cannot honour; leave it 0",
                    ours + k
                ),
            )
            .into());
        }
    }
    let mut value = defaults;
    // SAFETY: at least `size.min(ours)` readable bytes at `ptr`; `value` is a `T` whose
    // fields take any bit pattern (the trait's contract).
    unsafe {
        std::ptr::copy_nonoverlapping(bytes, (&raw mut value).cast::<u8>(), size.min(ours));
    }
    Ok(value)
}

/// Writes `value` into the caller's struct at `ptr`, no further than its `struct_size`
/// (which stays as the caller set it).
///
/// # Safety
/// `ptr` is non-NULL and points to a writable struct of at least its `struct_size` bytes.
pub(crate) unsafe fn write<T: Versioned>(ptr: *mut T, value: &T) -> Result<(), Failure> {
    // SAFETY: the caller's contract.
    let size = unsafe { caller_size(ptr) }?;
    let ours = std::mem::size_of::<T>();
    // SAFETY: `size.min(ours)` bytes: readable from `value`, writable at `ptr`; the first
    // four bytes written back are the caller's own `struct_size`.
    unsafe {
        std::ptr::copy_nonoverlapping(
            (value as *const T).cast::<u8>().add(4),
            ptr.cast::<u8>().add(4),
            size.min(ours) - 4,
        );
    }
    Ok(())
}
