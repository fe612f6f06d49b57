//! Joint-space paths q(s): a piecewise polynomial with analytic derivatives, built from
//! joint waypoints (interpolating quintic spline, C^4) or given directly in scipy `PPoly`
//! layout. CONTRACT signatures below are used by the rest of the crate.

/// A joint path q(s), s in [s_start, s_end]. Immutable, `Send + Sync`.
#[derive(Debug, Clone)]
pub struct Path {
    // internals owned by src/path/
}

impl Path {
    /// Interpolating spline through `waypoints` (row-major, `n_waypoints x dof`),
    /// q'(s) = q''(s) = 0 at both ends.
    pub fn from_waypoints(waypoints: &[f64], n_waypoints: usize, dof: usize) -> crate::Result<Path> {
        todo!()
    }

    /// A given piecewise polynomial, scipy `PPoly` layout: `breaks` s_0 < ... < s_K,
    /// `coeffs` of shape (degree+1) x K x dof flattened in C order, highest power first,
    /// in powers of (s - s_k).
    pub fn from_ppoly(breaks: &[f64], coeffs: &[f64], degree: usize, dof: usize) -> crate::Result<Path> {
        todo!()
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        todo!()
    }

    /// First path coordinate s_0.
    pub fn s_start(&self) -> f64 {
        todo!()
    }

    /// Last path coordinate s_K.
    pub fn s_end(&self) -> f64 {
        todo!()
    }

    /// Breakpoints s_0 < ... < s_K.
    pub fn breaks(&self) -> &[f64] {
        todo!()
    }

    /// q(s), q'(s), q''(s), q'''(s) into the slices given (each `dof` long). s outside the
    /// domain is clamped to it. Never allocates.
    pub fn eval(
        &self,
        s: f64,
        q: Option<&mut [f64]>,
        dq: Option<&mut [f64]>,
        ddq: Option<&mut [f64]>,
        dddq: Option<&mut [f64]>,
    ) {
        todo!()
    }
}
