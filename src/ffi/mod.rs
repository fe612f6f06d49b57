//! C ABI (filled in by src/ffi/).
