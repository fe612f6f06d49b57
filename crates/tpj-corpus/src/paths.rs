//! The path kinds of the corpus and how each is drawn: what users hand a TOPP stage.
//!
//! Waypoints are drawn in a box around the middle of each joint's range (the range
//! clipped to [-pi, pi], its central `BOX_FRACTION`), so that splines through them stay
//! within the URDF's position limits; a drawn path that still leaves them is drawn again
//! with the next seed.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use tpj_core::Robot;
use tpj_core::path::cubic::{CubicEnds, cubic_spline};

/// Fraction of each joint's clipped range that waypoints are drawn in.
const BOX_FRACTION: f64 = 0.6;

/// What kind of path a case is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PathKind {
    /// A cubic spline through 3-7 random waypoints with q' = 0 at both ends (scipy
    /// `bc_type="clamped"`): the joints rest at the ends whatever sdot is.
    CubicClamped,
    /// The same with scipy's default not-a-knot ends.
    CubicNotAKnot,
    /// The same with natural ends (q'' = 0).
    CubicNatural,
    /// tpj's own quintic spline through 3-7 random waypoints.
    Quintic,
    /// 100-300 waypoints along the straight segments between 4-6 random corners (what a
    /// sampling planner hands over), through tpj's quintic spline.
    DensePolyline,
    /// Approach, pick, retreat, transfer, place, retreat: the lift joints reverse at every
    /// pick and place (quintic through the waypoints).
    PickPlace,
    /// Two random waypoints.
    TwoWaypoint,
    /// Two waypoints 0.005-0.03 rad apart on one to three joints: well under 0.3 s.
    Short,
    /// 30 random waypoints: well over 10 s.
    Long,
}

impl PathKind {
    /// Every kind, in report order.
    pub const ALL: [PathKind; 9] = [
        PathKind::CubicClamped,
        PathKind::CubicNotAKnot,
        PathKind::CubicNatural,
        PathKind::Quintic,
        PathKind::DensePolyline,
        PathKind::PickPlace,
        PathKind::TwoWaypoint,
        PathKind::Short,
        PathKind::Long,
    ];

    /// Short name used in reports.
    pub fn name(self) -> &'static str {
        match self {
            PathKind::CubicClamped => "cubic-clamped",
            PathKind::CubicNotAKnot => "cubic-not-a-knot",
            PathKind::CubicNatural => "cubic-natural",
            PathKind::Quintic => "quintic",
            PathKind::DensePolyline => "dense-polyline",
            PathKind::PickPlace => "pick-place",
            PathKind::TwoWaypoint => "two-waypoint",
            PathKind::Short => "short",
            PathKind::Long => "long",
        }
    }

    /// The cubic end conditions of the cubic kinds (`None`: tpj's quintic).
    pub fn cubic_ends(self) -> Option<CubicEnds> {
        match self {
            PathKind::CubicClamped => Some(CubicEnds::Clamped),
            PathKind::CubicNotAKnot => Some(CubicEnds::NotAKnot),
            PathKind::CubicNatural => Some(CubicEnds::Natural),
            _ => None,
        }
    }
}

/// The joint path a case hands the planner.
#[derive(Debug, Clone, PartialEq)]
pub enum PathSpec {
    /// Waypoints (n x dof, row-major) for `Path::from_waypoints`.
    Waypoints { values: Vec<f64>, n: usize },
    /// A piecewise polynomial in scipy's `PPoly` layout for `Path::from_ppoly`.
    Ppoly {
        breaks: Vec<f64>,
        coeffs: Vec<f64>,
        degree: usize,
    },
}

impl PathSpec {
    /// The path of `dof` joints.
    pub fn build(&self, dof: usize) -> tpj_core::Result<tpj_core::Path> {
        match self {
            PathSpec::Waypoints { values, n } => tpj_core::Path::from_waypoints(values, *n, dof),
            PathSpec::Ppoly {
                breaks,
                coeffs,
                degree,
            } => tpj_core::Path::from_ppoly(breaks, coeffs, *degree, dof),
        }
    }

    /// Number of waypoints (breakpoints of a piecewise polynomial).
    pub fn waypoints(&self) -> usize {
        match self {
            PathSpec::Waypoints { n, .. } => *n,
            PathSpec::Ppoly { breaks, .. } => breaks.len(),
        }
    }

    /// The sparse path a dense polyline was drawn from: tpj's quintic through the
    /// waypoints where it turns (its first and last, and every one where the directions of
    /// the steps before and after it differ), `dof` joints. `None` for a piecewise
    /// polynomial.
    pub fn corners(&self, dof: usize) -> Option<PathSpec> {
        let PathSpec::Waypoints { values, n } = self else {
            return None;
        };
        let point = |i: usize| &values[i * dof..(i + 1) * dof];
        let step = |i: usize| -> Vec<f64> {
            point(i + 1)
                .iter()
                .zip(point(i))
                .map(|(b, a)| b - a)
                .collect()
        };
        let turns = |i: usize| {
            let (a, b) = (step(i - 1), step(i));
            let dot: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
            dot < (1.0 - 1e-9) * norm(&a) * norm(&b)
        };
        let kept: Vec<usize> = (0..*n)
            .filter(|&i| i == 0 || i == n - 1 || turns(i))
            .collect();
        Some(PathSpec::Waypoints {
            values: kept.iter().flat_map(|&i| point(i).to_vec()).collect(),
            n: kept.len(),
        })
    }
}

/// The box waypoints are drawn in: per joint (centre, half-width), rad (m).
fn waypoint_box(robot: &Robot) -> Vec<(f64, f64)> {
    robot
        .limits()
        .iter()
        .map(|l| {
            let (lo, hi) = (
                l.lower.max(-std::f64::consts::PI),
                l.upper.min(std::f64::consts::PI),
            );
            (0.5 * (lo + hi), 0.5 * BOX_FRACTION * (hi - lo))
        })
        .collect()
}

fn random_point(rng: &mut ChaCha8Rng, bounds: &[(f64, f64)]) -> Vec<f64> {
    bounds
        .iter()
        .map(|&(c, r)| c + r * rng.random_range(-1.0..=1.0))
        .collect()
}

fn random_points(rng: &mut ChaCha8Rng, bounds: &[(f64, f64)], n: usize) -> Vec<f64> {
    (0..n).flat_map(|_| random_point(rng, bounds)).collect()
}

/// Draws one path of `kind` for `robot`.
pub fn draw(kind: PathKind, robot: &Robot, rng: &mut ChaCha8Rng) -> PathSpec {
    let bounds = waypoint_box(robot);
    let dof = bounds.len();
    let waypoints = |values: Vec<f64>| PathSpec::Waypoints {
        n: values.len() / dof,
        values,
    };
    match kind {
        PathKind::CubicClamped | PathKind::CubicNotAKnot | PathKind::CubicNatural => {
            let n = rng.random_range(3..=7);
            let values = random_points(rng, &bounds, n);
            let ends = kind.cubic_ends().expect("a cubic kind");
            let (breaks, coeffs) =
                cubic_spline(&values, n, dof, ends).expect("distinct random waypoints");
            PathSpec::Ppoly {
                breaks,
                coeffs,
                degree: 3,
            }
        }
        PathKind::Quintic => {
            let n = rng.random_range(3..=7);
            waypoints(random_points(rng, &bounds, n))
        }
        PathKind::TwoWaypoint => waypoints(random_points(rng, &bounds, 2)),
        PathKind::Long => waypoints(random_points(rng, &bounds, 30)),
        PathKind::Short => {
            let start = random_point(rng, &bounds);
            let mut end = start.clone();
            let moved = rng.random_range(1..=3.min(dof));
            for _ in 0..moved {
                let j = rng.random_range(0..dof);
                end[j] +=
                    rng.random_range(0.005..=0.03) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            }
            if end == start {
                end[0] += 0.01;
            }
            waypoints([start, end].concat())
        }
        PathKind::DensePolyline => {
            let corners = rng.random_range(4..=6);
            let total = rng.random_range(100..=300);
            waypoints(polyline(&random_points(rng, &bounds, corners), dof, total))
        }
        PathKind::PickPlace => waypoints(pick_and_place(rng, &bounds)),
    }
}

/// About `total` points along the straight segments between `corners` (row-major), each
/// segment getting points in proportion to its length, every corner included.
fn polyline(corners: &[f64], dof: usize, total: usize) -> Vec<f64> {
    let n = corners.len() / dof;
    let corner = |i: usize| &corners[i * dof..(i + 1) * dof];
    let lengths: Vec<f64> = (1..n)
        .map(|i| {
            corner(i)
                .iter()
                .zip(corner(i - 1))
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let sum: f64 = lengths.iter().sum();
    let mut out = corner(0).to_vec();
    for (i, len) in lengths.iter().enumerate() {
        let pieces = ((len / sum) * (total - 1) as f64).round().max(1.0) as usize;
        for p in 1..=pieces {
            let f = p as f64 / pieces as f64;
            out.extend(
                corner(i)
                    .iter()
                    .zip(corner(i + 1))
                    .map(|(a, b)| a + f * (b - a)),
            );
        }
    }
    out
}

/// Above the pick, the pick, above it, above the place, the place, above it: "above"
/// lifts the second and third joints (shoulder and elbow on these arms) by 0.2-0.4 rad,
/// so both reverse at every pick and place.
fn pick_and_place(rng: &mut ChaCha8Rng, bounds: &[(f64, f64)]) -> Vec<f64> {
    let inner: Vec<(f64, f64)> = bounds.iter().map(|&(c, r)| (c, 0.5 * r)).collect();
    let (pick, place) = (random_point(rng, &inner), random_point(rng, &inner));
    let lift: Vec<f64> = (0..bounds.len())
        .map(|j| {
            if (1..=2).contains(&j) {
                rng.random_range(0.2..=0.4) * if j == 1 { -1.0 } else { 1.0 }
            } else {
                0.0
            }
        })
        .collect();
    let above = |q: &[f64]| -> Vec<f64> { q.iter().zip(&lift).map(|(a, b)| a + b).collect() };
    [
        above(&pick),
        pick.clone(),
        above(&pick),
        above(&place),
        place.clone(),
        above(&place),
    ]
    .concat()
}
