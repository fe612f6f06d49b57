//! `TpjPath`: a joint path q(s).

use std::sync::Arc;

use crate::TpjStatus;
use crate::boundary::{
    Failure, call, clear_out, create, free_handle, input, optional_output, reference, reference_mut,
};
use tpj_core::Error;
use tpj_core::Path;

/// Opaque path handle: q(s) for s in [s_start, s_end] with analytic derivatives.
pub struct TpjPath {
    pub(crate) path: Arc<Path>,
}

/// A new path handle in `*out` from what `build` makes.
///
/// # Safety
/// `out` is NULL or writable.
unsafe fn make(
    out: *mut *mut TpjPath,
    build: impl FnOnce() -> tpj_core::Result<Path>,
) -> Result<TpjStatus, Failure> {
    // SAFETY: forwarded to the caller.
    unsafe {
        create(out, "path", || {
            Ok(TpjPath {
                path: Arc::new(build()?),
            })
        })
    }
}

/// `a * b` doubles, as long as that many can exist in memory.
fn count(name: &str, a: usize, b: usize) -> Result<usize, Failure> {
    a.checked_mul(b)
        .filter(|&n| n <= isize::MAX as usize / std::mem::size_of::<f64>())
        .ok_or_else(|| Error::invalid(name, "size overflows").into())
}

/// A quintic spline (C^4) through `n_waypoints` joint waypoints, row-major
/// (`waypoints[i * dof + j]` is joint j at waypoint i, rad or m); at each end q' is the
/// direction of the end chord and q'' = 0 (the joints are at rest there since plans start
/// and stop with sdot = sddot = 0). s runs from 0 to the total Euclidean chord length between consecutive
/// waypoints in joint space. Repeated waypoints are rejected with their index.
///
/// # Safety
/// `waypoints` is NULL or points to `n_waypoints * dof` readable doubles; `path` is NULL or
/// writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_from_waypoints(
    waypoints: *const f64,
    n_waypoints: usize,
    dof: usize,
    path: *mut *mut TpjPath,
) -> TpjStatus {
    call("tpj_path_from_waypoints", || {
        // SAFETY: `path` is NULL or writable by the caller's contract.
        unsafe { clear_out(path) };
        let len = count("n_waypoints * dof", n_waypoints, dof)?;
        // SAFETY: checked for NULL; `len` readable doubles by the caller's contract.
        let w = unsafe { input(waypoints, len, "waypoints") }?;
        // SAFETY: `path` is NULL or writable by the caller's contract.
        unsafe { make(path, || Path::from_waypoints(w, n_waypoints, dof)) }
    })
}

/// A given piecewise polynomial, planned on exactly. `breaks` holds s_0 < ... < s_K
/// (`n_breaks = K + 1`); `coeffs` holds `(degree + 1) * K * dof` doubles in the layout of
/// scipy's `PPoly.c` for a vector-valued spline: `coeffs[(m * K + k) * dof + j]` is the
/// coefficient of `(s - s_k)^(degree - m)` of joint j on segment k (highest power first).
/// `degree` is at most 7. The path must be C^2: q, q' and q'' continuous at every
/// breakpoint (any cubic or higher spline is; the third derivative may jump). A corner or a
/// curvature step is rejected with `TPJ_ERR_PATH` naming the breakpoint and joint.
///
/// # Safety
/// `breaks` is NULL or `n_breaks` readable doubles; `coeffs` is NULL or
/// `(degree + 1) * (n_breaks - 1) * dof` readable doubles; `path` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_from_ppoly(
    breaks: *const f64,
    n_breaks: usize,
    coeffs: *const f64,
    degree: usize,
    dof: usize,
    path: *mut *mut TpjPath,
) -> TpjStatus {
    call("tpj_path_from_ppoly", || {
        // SAFETY: `path` is NULL or writable by the caller's contract.
        unsafe { clear_out(path) };
        // A count no array can have is named before a slice of it is made.
        count("n_breaks", n_breaks, 1)?;
        // SAFETY: checked for NULL; `n_breaks` readable doubles by the caller's contract.
        let b = unsafe { input(breaks, n_breaks, "breaks") }?;
        if n_breaks < 2 {
            return Err(Error::invalid("n_breaks", format!("must be >= 2, got {n_breaks}")).into());
        }
        // Checked before `coeffs` is read: its length follows from them.
        if degree > tpj_core::path::MAX_DEGREE {
            return Err(Error::invalid(
                "degree",
                format!("must be <= {}, got {degree}", tpj_core::path::MAX_DEGREE),
            )
            .into());
        }
        if dof == 0 || dof > tpj_core::robot::MAX_DOF {
            return Err(Error::invalid(
                "dof",
                format!("must be in [1, {}], got {dof}", tpj_core::robot::MAX_DOF),
            )
            .into());
        }
        let len = count(
            "coeffs",
            count("coeffs", degree.saturating_add(1), n_breaks - 1)?,
            dof,
        )?;
        // SAFETY: checked for NULL; `len` readable doubles by the caller's contract.
        let c = unsafe { input(coeffs, len, "coeffs") }?;
        // SAFETY: `path` is NULL or writable by the caller's contract.
        unsafe { make(path, || Path::from_ppoly(b, c, degree, dof)) }
    })
}

/// Writes the number of joints of the path to `*dof`.
///
/// # Safety
/// `path` is NULL or a live handle; `dof` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_dof(path: *const TpjPath, dof: *mut usize) -> TpjStatus {
    call("tpj_path_dof", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let (path, dof) = unsafe { (reference(path, "path")?, reference_mut(dof, "dof")?) };
        *dof = path.path.dof();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Writes the domain [s_start, s_end] of the path parameter.
///
/// # Safety
/// `path` is NULL or a live handle; `s_start`, `s_end` are NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_domain(
    path: *const TpjPath,
    s_start: *mut f64,
    s_end: *mut f64,
) -> TpjStatus {
    call("tpj_path_domain", || {
        // SAFETY: checked for NULL; live and writable by the caller's contract.
        let (path, a, b) = unsafe {
            (
                reference(path, "path")?,
                reference_mut(s_start, "s_start")?,
                reference_mut(s_end, "s_end")?,
            )
        };
        *a = path.path.s_start();
        *b = path.path.s_end();
        Ok(TpjStatus::TPJ_OK)
    })
}

/// Evaluates q(s), q'(s), q''(s), q'''(s) (arrays of `dof` doubles; any may be NULL).
/// s outside the domain is clamped to it and `TPJ_CLAMPED` is returned.
///
/// # Safety
/// `path` is NULL or a live handle; each non-NULL array has `dof` writable doubles.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_eval(
    path: *const TpjPath,
    s: f64,
    q: *mut f64,
    dq: *mut f64,
    ddq: *mut f64,
    dddq: *mut f64,
) -> TpjStatus {
    call("tpj_path_eval", || {
        // SAFETY: checked for NULL; live by the caller's contract.
        let path = unsafe { reference(path, "path") }?;
        let p = &path.path;
        if s.is_nan() {
            return Err(Error::invalid("s", "is NaN").into());
        }
        let n = p.dof();
        // SAFETY: NULL or `dof` writable doubles by the caller's contract.
        let outs = unsafe {
            (
                optional_output(q, n),
                optional_output(dq, n),
                optional_output(ddq, n),
                optional_output(dddq, n),
            )
        };
        p.eval(s, outs.0, outs.1, outs.2, outs.3);
        Ok(if s < p.s_start() || s > p.s_end() {
            TpjStatus::TPJ_CLAMPED
        } else {
            TpjStatus::TPJ_OK
        })
    })
}

/// Frees a path handle; NULL is a no-op. Trajectories planned on it stay valid.
///
/// # Safety
/// `path` is NULL or a live handle, not used after this call.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn tpj_path_free(path: *mut TpjPath) {
    // SAFETY: forwarded to the caller.
    unsafe { free_handle(path) }
}
