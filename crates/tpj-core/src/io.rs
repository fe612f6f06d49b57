//! Reading paths from files: joint waypoints as CSV, piecewise polynomials as JSON in the
//! layout of scipy's `PPoly`.

use crate::error::{Error, Result};
use crate::validate;

/// Joint waypoints read from a CSV file: `n` rows of `dof` values (rad or m), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct Waypoints {
    pub values: Vec<f64>,
    pub n: usize,
    pub dof: usize,
}

fn read(path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Parses waypoints CSV text: one waypoint per row, comma-separated; an optional first
/// row of column names (any row that is not all numbers); blank lines and lines starting
/// with `#` are skipped. Every row must have the same number of values. `origin` names
/// the source in errors.
pub fn parse_waypoints_csv(text: &str, origin: &str) -> Result<Waypoints> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut values = Vec::new();
    let mut dof = 0;
    let mut n = 0;
    for (row, record) in reader.records().enumerate() {
        let record =
            record.map_err(|e| Error::invalid(origin, format!("CSV row {}: {e}", row + 1)))?;
        let parsed: std::result::Result<Vec<f64>, _> =
            record.iter().map(str::parse::<f64>).collect();
        let Ok(parsed) = parsed else {
            if row == 0 {
                continue; // header row
            }
            return Err(Error::invalid(
                origin,
                format!(
                    "CSV row {} is not a row of numbers: {:?}",
                    row + 1,
                    record.as_slice()
                ),
            ));
        };
        if n == 0 {
            dof = parsed.len();
        } else if parsed.len() != dof {
            return Err(Error::invalid(
                origin,
                format!(
                    "CSV row {} has {} values, the first waypoint has {dof}",
                    row + 1,
                    parsed.len()
                ),
            ));
        }
        validate::finite(&format!("{origin}: waypoint {n}"), &parsed)?;
        values.extend(parsed);
        n += 1;
    }
    if n == 0 {
        return Err(Error::invalid(origin, "contains no waypoints"));
    }
    Ok(Waypoints { values, n, dof })
}

/// Reads a waypoints CSV file (see [`parse_waypoints_csv`]).
pub fn read_waypoints_csv(path: &std::path::Path) -> Result<Waypoints> {
    parse_waypoints_csv(&read(path)?, &path.display().to_string())
}

/// A piecewise polynomial in the flat layout of [`crate::Path::from_ppoly`].
#[derive(Debug, Clone, PartialEq)]
pub struct PiecewisePolynomial {
    pub breaks: Vec<f64>,
    /// (degree + 1) x K x dof, C order, highest power first.
    pub coeffs: Vec<f64>,
    pub degree: usize,
    pub dof: usize,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PpolyJson {
    breaks: Vec<f64>,
    c: Vec<Vec<Vec<f64>>>,
}

/// Parses JSON `{"breaks": [s_0, ..., s_K], "c": [...]}` where `c` has exactly the shape
/// and order of scipy's `PPoly.c` for a vector-valued spline: (degree + 1) x K x dof,
/// highest power first, powers of (s - s_k). `origin` names the source in errors.
pub fn parse_ppoly_json(text: &str, origin: &str) -> Result<PiecewisePolynomial> {
    let parsed: PpolyJson = serde_json::from_str(text)
        .map_err(|e| Error::invalid(origin, format!("not a PPoly JSON object: {e}")))?;
    let k = parsed.breaks.len().saturating_sub(1);
    let degree = parsed
        .c
        .len()
        .checked_sub(1)
        .ok_or_else(|| Error::invalid(format!("{origin}: c"), "is empty"))?;
    let dof = parsed.c[0].first().map_or(0, Vec::len);
    let mut coeffs = Vec::with_capacity((degree + 1) * k * dof);
    for (m, power) in parsed.c.iter().enumerate() {
        if power.len() != k {
            return Err(Error::invalid(
                format!("{origin}: c[{m}]"),
                format!("has {} segments, but breaks define {k}", power.len()),
            ));
        }
        for (seg, joints) in power.iter().enumerate() {
            if joints.len() != dof {
                return Err(Error::invalid(
                    format!("{origin}: c[{m}][{seg}]"),
                    format!("has {} joints, c[0][0] has {dof}", joints.len()),
                ));
            }
            coeffs.extend_from_slice(joints);
        }
    }
    Ok(PiecewisePolynomial {
        breaks: parsed.breaks,
        coeffs,
        degree,
        dof,
    })
}

/// Reads a PPoly JSON file (see [`parse_ppoly_json`]).
pub fn read_ppoly_json(path: &std::path::Path) -> Result<PiecewisePolynomial> {
    parse_ppoly_json(&read(path)?, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn waypoints_with_header_comments_and_blank_lines() {
        let w = parse_waypoints_csv("# a path\nq0,q1\n0, 1\n\n2,3.5\n", "t.csv").unwrap();
        assert_eq!(
            w,
            Waypoints {
                values: vec![0.0, 1.0, 2.0, 3.5],
                n: 2,
                dof: 2
            }
        );
    }

    #[test]
    fn ragged_and_non_numeric_rows_name_the_row() {
        let e = parse_waypoints_csv("0,1\n2\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2") && e.contains("1 values"), "{e}");
        let e = parse_waypoints_csv("0,1\n2,x\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("row 2"), "{e}");
        let e = parse_waypoints_csv("0,1\n2,nan\n", "t.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("waypoint 1[1]"), "{e}");
    }

    #[test]
    fn ppoly_keeps_scipy_order() {
        // degree 1, K = 2, dof = 2: c[m][k][j]
        let p = parse_ppoly_json(
            r#"{"breaks":[0,1,3],"c":[[[1,2],[3,4]],[[5,6],[7,8]]]}"#,
            "p.json",
        )
        .unwrap();
        assert_eq!((p.degree, p.dof), (1, 2));
        assert_eq!(p.coeffs, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        let e = parse_ppoly_json(r#"{"breaks":[0,1,3],"c":[[[1,2],[3]]]}"#, "p.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("c[0][1]"), "{e}");
    }
}
