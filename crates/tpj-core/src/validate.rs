//! Argument checks shared by every entry point, each producing an
//! [`Error::InvalidArgument`] that names the offending element.

use crate::error::{Error, Result};

/// Every element of `values` is finite; the error names `name[i]`.
pub fn finite(name: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("must be finite, got {}", values[i]),
        )),
        None => Ok(()),
    }
}

/// Every element of `values` is finite and strictly positive; the error names `name[i]`.
pub fn positive(name: &str, values: &[f64]) -> Result<()> {
    finite(name, values)?;
    match values.iter().position(|&v| v <= 0.0) {
        Some(i) => Err(Error::invalid(
            format!("{name}[{i}]"),
            format!("must be > 0, got {}", values[i]),
        )),
        None => Ok(()),
    }
}

/// `values` has exactly `expected` elements.
pub fn length(name: &str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(Error::invalid(
            name,
            format!("expected {expected} values, got {}", values.len()),
        ))
    }
}

/// The path has as many joints as the robot; the error names the `path` argument.
pub fn same_joints(path: &crate::Path, robot: &crate::Robot) -> Result<()> {
    if path.dof() == robot.dof() {
        Ok(())
    } else {
        Err(Error::invalid(
            "path",
            format!(
                "has {} joints but the robot has {}",
                path.dof(),
                robot.dof()
            ),
        ))
    }
}
