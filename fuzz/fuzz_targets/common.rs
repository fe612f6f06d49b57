//! What both fuzz targets share: the boundary contract on every status, and hostile
//! numbers decoded from the fuzz input.
//!
//! A broken contract aborts the process (a panic, which libFuzzer reports as a crash with
//! the input that caused it): `TPJ_ERR_PANIC` (a bug inside tpj caught at the C boundary;
//! the panic hook of libfuzzer-sys already aborts at the panic itself), an error status
//! without a message of its own, an out-handle left non-NULL after a failure.

use libfuzzer_sys::arbitrary::{Result, Unstructured};

#[path = "../../tests/support/boundary_contract.rs"]
pub mod boundary_contract;
pub use boundary_contract::{check_handle, ffi, garbage, succeeded};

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
