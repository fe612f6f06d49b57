//! libtpj: the C ABI of tpj, every `extern "C"` function of `include/tpj.h`, over the
//! planner of `tpj-core` and (feature `ethercat`) the executor of `tpj-ethercat`.
//!
//! Conventions (docs/c-api.md): every function returns a [`TpjStatus`] and writes its
//! results through out-pointers; every pointer is checked; no panic crosses the boundary
//! (`boundary::call` turns it into `TPJ_ERR_PANIC`); the message of the last error of
//! the calling thread is kept for [`last_error::tpj_last_error`]. Handles are opaque and
//! freeing NULL is a no-op. This layer only converts and checks: the work is done by the
//! Rust API.

pub mod boundary;
pub mod exec;
pub mod last_error;
pub mod path;
pub mod plan;
pub mod plan_report;
pub mod robot;
pub mod stats;
pub mod status;
mod struct_size;
pub mod time_law;
pub mod trajectory;
pub mod version;

pub use status::TpjStatus;
