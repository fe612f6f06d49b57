//! The torque coefficients a = M q', b = M q'' + C q', c = g (Eq. 3-4) tabulated along
//! the path and interpolated, so that an integrator that evaluates the limits at
//! thousands of arbitrary s pays one path evaluation per point instead of an RNEA pass.
//!
//! The nodes are uniform within each piece of the path (between consecutive
//! breakpoints, which are nodes themselves) and each value is interpolated by the cubic
//! through the four nearest nodes *of the same piece*: a cubic spline path's q''' jumps at
//! its breakpoints, so b has a kink there, and a stencil across one would smear it. On a
//! smooth piece the error falls as h^4; `NODES_PER_UNIT` and `MIN_NODES` keep it
//! below 1e-6 of the coefficients' scale on the shipped robots and paths (1.2e-7 at most,
//! measured by the unit test), a hundredth of the planner's limit margin (1e-4). The path
//! derivatives q', q'', q''' and the sign of the Coulomb friction F sign(q') are
//! evaluated exactly at every point; only the configuration-dependent dynamics are
//! interpolated. The planner's margins absorb the remaining error and the trajectory is
//! verified with exact RNEA afterwards ([`crate::jerk::verify`]).

use super::point::PointData;
use crate::robot::{MAX_DOF, sign};
use crate::{Path, Robot};

/// Nodes per unit of s (the path coordinate of a waypoint path runs about one unit per
/// waypoint interval) ...
const NODES_PER_UNIT: f64 = 100.0;
/// ... and at least this many intervals over the whole path, and 3 per piece (a cubic
/// stencil).
const MIN_NODES: usize = 1000;
const MIN_PIECE_INTERVALS: usize = 3;

/// a, b, c (without friction) at the nodes, and how to find a node.
#[derive(Debug, Clone)]
pub struct CoefficientTable {
    dof: usize,
    /// Coulomb friction magnitude per joint.
    friction: [f64; MAX_DOF],
    /// Piece k spans nodes `first[k] ..= first[k + 1]` (shared at the breakpoint), from
    /// s = `start[k]` with spacing `spacing[k]`.
    first: Vec<usize>,
    start: Vec<f64>,
    spacing: Vec<f64>,
    /// Interior breakpoints, for the piece lookup.
    breaks: Vec<f64>,
    /// Per node: a (dof values), b, c, contiguous.
    values: Vec<f64>,
}

impl CoefficientTable {
    /// Evaluates the dynamics of `robot` along `path` at the nodes (about
    /// max(`MIN_NODES`, 400 per unit of s) RNEA passes).
    pub fn new(robot: &Robot, path: &Path) -> CoefficientTable {
        let dof = path.dof();
        let breaks = path.breaks();
        let length = path.s_end() - path.s_start();
        let per_unit = NODES_PER_UNIT.max(MIN_NODES as f64 / length);
        let mut friction = [0.0; MAX_DOF];
        for (f, l) in friction.iter_mut().zip(robot.limits()) {
            *f = l.friction;
        }
        let pieces = breaks.len() - 1;
        let (mut first, mut start, mut spacing) = (
            Vec::with_capacity(pieces + 1),
            Vec::with_capacity(pieces),
            Vec::with_capacity(pieces),
        );
        let mut nodes = Vec::new();
        for k in 0..pieces {
            let (b0, b1) = (breaks[k], breaks[k + 1]);
            let intervals = (((b1 - b0) * per_unit).ceil() as usize).max(MIN_PIECE_INTERVALS);
            let h = (b1 - b0) / intervals as f64;
            first.push(nodes.len());
            start.push(b0);
            spacing.push(h);
            // The breakpoint ending this piece is the first node of the next one.
            let last = if k + 1 == pieces {
                intervals
            } else {
                intervals - 1
            };
            nodes.extend((0..=last).map(|i| {
                if i == intervals {
                    b1
                } else {
                    b0 + h * i as f64
                }
            }));
        }
        first.push(nodes.len() - 1);
        let mut values = vec![0.0; nodes.len() * 3 * dof];
        let (mut q, mut dq, mut ddq) = ([0.0; MAX_DOF], [0.0; MAX_DOF], [0.0; MAX_DOF]);
        for (&s, out) in nodes.iter().zip(values.chunks_exact_mut(3 * dof)) {
            path.eval(
                s,
                Some(&mut q[..dof]),
                Some(&mut dq[..dof]),
                Some(&mut ddq[..dof]),
                None,
            );
            let (a, rest) = out.split_at_mut(dof);
            let (b, c) = rest.split_at_mut(dof);
            robot.path_dynamics(&q[..dof], &dq[..dof], &ddq[..dof], a, b, c);
            for j in 0..dof {
                c[j] -= friction[j] * sign(dq[j]);
            }
        }
        CoefficientTable {
            dof,
            friction,
            first,
            start,
            spacing,
            breaks: breaks[1..breaks.len() - 1].to_vec(),
            values,
        }
    }

    /// The path and its dynamics at `s` (clamped to the path): q', q'', q''' exact, a, b,
    /// c interpolated (c with the friction of the exact sign of q'). At a breakpoint the
    /// piece to its right is used, as [`Path::eval`] does. Never allocates.
    pub fn point(&self, path: &Path, s: f64) -> PointData {
        let mut p = PointData::zeroed(s, self.dof);
        self.fill(path, s, &mut p);
        p
    }

    /// [`Self::point`] written into `p`, whose entries beyond the first `dof` are left as
    /// they are: the integrator's hot path, which keeps its point data in place rather
    /// than moving a struct sized for [`crate::robot::MAX_DOF`] joints.
    pub fn fill(&self, path: &Path, s: f64, p: &mut PointData) {
        let n = self.dof;
        p.s = s;
        p.dof = n;
        path.eval(
            s,
            None,
            Some(&mut p.dq[..n]),
            Some(&mut p.ddq[..n]),
            Some(&mut p.dddq[..n]),
        );
        let k = self.breaks.partition_point(|&b| b <= s);
        let (n0, n1) = (self.first[k], self.first[k + 1]);
        let r = ((s - self.start[k]) / self.spacing[k]).clamp(0.0, (n1 - n0) as f64);
        // Stencil nodes i0 .. i0 + 3 within the piece, r measured from i0.
        let i0 = ((r.floor() as usize).saturating_sub(1)).min(n1 - n0 - 3);
        let t = r - i0 as f64;
        let w = [
            -(t - 1.0) * (t - 2.0) * (t - 3.0) / 6.0,
            t * (t - 2.0) * (t - 3.0) / 2.0,
            -t * (t - 1.0) * (t - 3.0) / 2.0,
            t * (t - 1.0) * (t - 2.0) / 6.0,
        ];
        let stride = 3 * n;
        let at = |m: usize| &self.values[(n0 + i0 + m) * stride..(n0 + i0 + m + 1) * stride];
        let (v0, v1, v2, v3) = (at(0), at(1), at(2), at(3));
        for (k, out) in [&mut p.a, &mut p.b, &mut p.c].into_iter().enumerate() {
            for (j, o) in out[..n].iter_mut().enumerate() {
                let l = k * n + j;
                *o = w[0] * v0[l] + w[1] * v1[l] + w[2] * v2[l] + w[3] * v3[l];
            }
        }
        for j in 0..n {
            p.c[j] += self.friction[j] * sign(p.dq[j]);
        }
        p.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path as FsPath;

    fn shipped() -> Vec<(String, Robot, Path)> {
        let root = FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots");
        let mut out = vec![];
        for stem in [
            "industrial6_fig6",
            "industrial6_pick",
            "panda_pick",
            "ur5e_pick",
        ] {
            let robot_name = stem.split('_').next().unwrap();
            let urdf = root.join(format!("{robot_name}.urdf"));
            let robot = Robot::from_urdf_file(&urdf, None, None).unwrap();
            let csv = root.join(format!("paths/{stem}.csv"));
            let w = crate::io::read_waypoints_csv(&csv).unwrap();
            let quintic = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
            let json = root.join(format!("paths/cubic/{stem}.json"));
            let p = crate::io::read_ppoly_json(&json).unwrap();
            let cubic = Path::from_ppoly(&p.breaks, &p.coeffs, p.degree, p.dof).unwrap();
            out.push((format!("{stem} quintic"), robot.clone(), quintic));
            out.push((format!("{stem} cubic"), robot, cubic));
        }
        out
    }

    /// Against the exact evaluation at 5000 points per path, next to every breakpoint
    /// included: q', q'', q''' identical, a, b, c within 1e-6 of each coefficient's
    /// largest magnitude along the path.
    #[test]
    fn interpolation_matches_rnea() {
        for (name, robot, path) in shipped() {
            let table = CoefficientTable::new(&robot, &path);
            let n = path.dof();
            let (s0, s1) = (path.s_start(), path.s_end());
            let mut points: Vec<f64> = (0..=5000)
                .map(|i| s0 + (s1 - s0) * (i as f64 + 0.37) / 5000.0)
                .filter(|&s| s <= s1)
                .collect();
            for &b in path.breaks() {
                points.extend(
                    [b - 1e-9, b, b + 1e-9]
                        .iter()
                        .filter(|s| (s0..=s1).contains(*s)),
                );
            }
            let exact: Vec<PointData> = points
                .iter()
                .map(|&s| PointData::new(&robot, &path, s))
                .collect();
            let scale = |f: fn(&PointData) -> &[f64; MAX_DOF]| -> Vec<f64> {
                (0..n)
                    .map(|j| exact.iter().map(|p| f(p)[j].abs()).fold(1e-9, f64::max))
                    .collect()
            };
            let scales = [scale(|p| &p.a), scale(|p| &p.b), scale(|p| &p.c)];
            let mut worst = 0.0f64;
            for (&s, e) in points.iter().zip(&exact) {
                let t = table.point(&path, s);
                assert_eq!(t.dq[..n], e.dq[..n], "{name}: q' at s = {s}");
                assert_eq!(t.dddq[..n], e.dddq[..n], "{name}: q''' at s = {s}");
                for (table, exact, scale) in [
                    (&t.a, &e.a, &scales[0]),
                    (&t.b, &e.b, &scales[1]),
                    (&t.c, &e.c, &scales[2]),
                ] {
                    for ((x, y), scale) in table[..n].iter().zip(&exact[..n]).zip(scale) {
                        worst = worst.max((x - y).abs() / scale);
                    }
                }
            }
            println!("{name}: worst relative coefficient error {worst:.2e}");
            assert!(worst < 1e-6, "{name}: coefficient error {worst:e}");
        }
    }
}
