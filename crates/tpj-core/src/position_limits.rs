//! The path against the joints' position limits. A spline through waypoints within the
//! limits can still overshoot one between them; planning it would hand the drives a
//! position they must refuse (or cannot reach), so a plan checks the path first: over the
//! whole domain, at every segment end and every extremum of q_j(s) between them
//! ([`Path::joint_extremes`]). Continuous joints (infinite limits) are exempt.

use crate::error::{Error, Result};
use crate::path::Path;

/// Checks `path` against `lower[j] <= q_j(s) <= upper[j]` for every joint; the error
/// names the joint, the s, the position and the amount beyond the limit.
pub fn check(path: &Path, lower: &[f64], upper: &[f64]) -> Result<()> {
    for (j, e) in path.joint_extremes().into_iter().enumerate() {
        let (lo, hi) = (lower[j], upper[j]);
        if e.min.0 < lo {
            return Err(Error::PositionLimit {
                joint: j,
                s: e.min.1,
                position: e.min.0,
                limit: lo,
            });
        }
        if e.max.0 > hi {
            return Err(Error::PositionLimit {
                joint: j,
                s: e.max.1,
                position: e.max.0,
                limit: hi,
            });
        }
    }
    Ok(())
}
