//! Path: quintic spline through waypoints (interpolation, analytic derivatives, C^4,
//! chord and rest ends, conditioning), the scipy `PPoly` layout, argument errors, and the shipped
//! benchmark paths.

use tpj_core::path::SplineEnds;
use tpj_core::path::cubic::{CubicEnds, cubic_spline};
use tpj_core::{Error, Path};

/// A small deterministic generator (xorshift64*), uniform in [lo, hi).
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        lo + (hi - lo) * ((r >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Derivative `order` (0..=3) of the path at s.
fn d(path: &Path, s: f64, order: usize) -> Vec<f64> {
    let n = path.dof();
    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let [a, b, c, e] = &mut out;
    path.eval(s, Some(a), Some(b), Some(c), Some(e));
    out[order].clone()
}

fn random_waypoints(rng: &mut Rng, n: usize, dof: usize) -> Vec<f64> {
    (0..n * dof).map(|_| rng.uniform(-1.5, 1.5)).collect()
}

/// Largest |derivative `order`| over a fine sampling of the path.
fn scale(path: &Path, order: usize) -> f64 {
    let (a, b) = (path.s_start(), path.s_end());
    (0..=2000)
        .flat_map(|i| d(path, a + (b - a) * i as f64 / 2000.0, order))
        .fold(0.0, |m, v: f64| m.max(v.abs()))
}

#[test]
fn spline_interpolates_waypoints() {
    let mut rng = Rng(0x1234_5678);
    for (n, dof) in [(2, 1), (3, 6), (8, 6), (25, 7)] {
        let w = random_waypoints(&mut rng, n, dof);
        let path = Path::from_waypoints(&w, n, dof).unwrap();
        assert_eq!(path.dof(), dof);
        assert_eq!(path.degree(), 5);
        assert_eq!(path.breaks().len(), n);
        for (i, &s) in path.breaks().iter().enumerate() {
            let q = d(&path, s, 0);
            for j in 0..dof {
                assert!(
                    (q[j] - w[i * dof + j]).abs() < 1e-12,
                    "n={n} waypoint {i} joint {j}: {} vs {}",
                    q[j],
                    w[i * dof + j]
                );
            }
        }
    }
}

#[test]
fn parameter_is_cumulative_chord_length() {
    let w = [0.0, 0.0, 3.0, 4.0, 3.0, 5.0];
    let path = Path::from_waypoints(&w, 3, 2).unwrap();
    assert_eq!(path.s_start(), 0.0);
    assert_eq!(path.breaks(), &[0.0, 5.0, 6.0]);
    assert_eq!(path.s_end(), 6.0);
}

#[test]
fn derivatives_match_finite_differences() {
    let mut rng = Rng(42);
    let (n, dof) = (9, 6);
    let w = random_waypoints(&mut rng, n, dof);
    let path = Path::from_waypoints(&w, n, dof).unwrap();
    let h = 1e-5 * path.s_end();
    for order in 1..=3 {
        let sc = scale(&path, order);
        for _ in 0..200 {
            let s = rng.uniform(path.s_start() + h, path.s_end() - h);
            let exact = d(&path, s, order);
            let (up, dn) = (d(&path, s + h, order - 1), d(&path, s - h, order - 1));
            for j in 0..dof {
                let fd = (up[j] - dn[j]) / (2.0 * h);
                assert!(
                    (fd - exact[j]).abs() <= 1e-6 * sc,
                    "order {order} joint {j} at s={s}: fd {fd} vs {}",
                    exact[j]
                );
            }
        }
    }
}

/// q''' just left of a knot (q''' of a quintic is a quadratic: extrapolate exactly from
/// three points inside the left segment) and q'''' on each side (3-point one-sided
/// differences of the quadratic q''', also exact).
fn jumps_at_knot(path: &Path, k: usize) -> Vec<(f64, f64, f64, f64)> {
    let b = path.breaks();
    let h = 0.1 * (b[k] - b[k - 1]).min(b[k + 1] - b[k]);
    let f = |s: f64| d(path, s, 3);
    let (l1, l2, l3) = (f(b[k] - h), f(b[k] - 2.0 * h), f(b[k] - 3.0 * h));
    let (r0, r1, r2) = (f(b[k]), f(b[k] + h), f(b[k] + 2.0 * h));
    (0..path.dof())
        .map(|j| {
            let left3 = 3.0 * l1[j] - 3.0 * l2[j] + l3[j];
            let left4 = (3.0 * left3 - 4.0 * l1[j] + l2[j]) / (2.0 * h);
            let right4 = (-3.0 * r0[j] + 4.0 * r1[j] - r2[j]) / (2.0 * h);
            (left3, r0[j], left4, right4)
        })
        .collect()
}

fn assert_c4(path: &Path, rel: f64) {
    let sc3 = scale(path, 3);
    for k in 1..path.breaks().len() - 1 {
        for (j, (l3, r3, l4, r4)) in jumps_at_knot(path, k).into_iter().enumerate() {
            let tol3 = rel * (l3.abs().max(r3.abs()) + sc3);
            assert!(
                (l3 - r3).abs() <= tol3,
                "q''' jump at knot {k} joint {j}: {l3} vs {r3}"
            );
            let tol4 = rel * (l4.abs().max(r4.abs()) + 1e-300) + 1e-12 * sc3;
            assert!(
                (l4 - r4).abs() <= 1e3 * tol4,
                "q'''' jump at knot {k} joint {j}: {l4} vs {r4}"
            );
        }
    }
}

#[test]
fn spline_is_c4_at_interior_knots() {
    let mut rng = Rng(7);
    let (n, dof) = (12, 6);
    let w = random_waypoints(&mut rng, n, dof);
    let path = Path::from_waypoints(&w, n, dof).unwrap();
    assert_c4(&path, 1e-9);
    // q' and q'' are continuous too (the Hermite form makes them so).
    for &b in &path.breaks()[1..n - 1] {
        for order in 1..=2 {
            let eps = 1e-9;
            let (l, r) = (d(&path, b - eps, order), d(&path, b, order));
            for j in 0..dof {
                assert!((l[j] - r[j]).abs() < 1e-6 * scale(&path, order));
            }
        }
    }
}

#[test]
fn rest_ends_are_at_rest() {
    let mut rng = Rng(99);
    let (n, dof) = (6, 7);
    let w = random_waypoints(&mut rng, n, dof);
    let path = Path::from_waypoints_with(&w, n, dof, SplineEnds::Rest).unwrap();
    for s in [path.s_start(), path.s_end()] {
        for order in 1..=2 {
            let sc = scale(&path, order);
            for v in d(&path, s, order) {
                assert!(v.abs() <= 1e-12 * sc, "order {order} at s={s}: {v}");
            }
        }
    }
}

#[test]
fn chord_ends_follow_the_end_chords() {
    let mut rng = Rng(7);
    let (n, dof) = (6, 7);
    let w = random_waypoints(&mut rng, n, dof);
    let path = Path::from_waypoints(&w, n, dof).unwrap();
    assert_c4(&path, 1e-9);
    let b = path.breaks().to_vec();
    for (s, (i0, i1)) in [(b[0], (0, 1)), (b[n - 1], (n - 2, n - 1))] {
        let chord = b[i1] - b[i0];
        let dq = d(&path, s, 1);
        for j in 0..dof {
            let direction = (w[i1 * dof + j] - w[i0 * dof + j]) / chord;
            assert!(
                (dq[j] - direction).abs() < 1e-12,
                "q' of joint {j} at s={s}"
            );
        }
        let norm = dq.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "|q'| = {norm} at s={s}");
        let sc = scale(&path, 2);
        for v in d(&path, s, 2) {
            assert!(v.abs() <= 1e-12 * sc, "q'' at s={s}: {v}");
        }
    }
}

#[test]
fn chord_ends_reproduce_a_straight_line() {
    // Collinear waypoints at uneven spacing: the chord-length spline is the line itself.
    let (dir, ts) = ([0.6, -0.8, 0.0], [0.0, 0.1, 0.5, 0.55, 2.0]);
    let w: Vec<f64> = ts
        .iter()
        .flat_map(|&t| dir.iter().enumerate().map(move |(j, &c)| j as f64 + c * t))
        .collect();
    let path = Path::from_waypoints(&w, ts.len(), 3).unwrap();
    for i in 0..=200 {
        let s = 2.0 * i as f64 / 200.0;
        let (q, dq, ddq) = (d(&path, s, 0), d(&path, s, 1), d(&path, s, 2));
        for j in 0..3 {
            assert!((q[j] - (j as f64 + dir[j] * s)).abs() < 1e-12, "q at s={s}");
            assert!((dq[j] - dir[j]).abs() < 1e-11, "q' at s={s}");
            assert!(ddq[j].abs() < 1e-9, "q'' at s={s}");
        }
    }
}

#[test]
fn two_waypoints_give_the_smoothstep_quintic() {
    let w = [0.5, -1.0, 1.5, 1.0];
    let path = Path::from_waypoints_with(&w, 2, 2, SplineEnds::Rest).unwrap();
    let len = 5f64.sqrt();
    assert!((path.s_end() - len).abs() < 1e-15);
    for i in 0..=20 {
        let s = len * i as f64 / 20.0;
        let r = s / len;
        let blend = 10.0 * r.powi(3) - 15.0 * r.powi(4) + 6.0 * r.powi(5);
        let q = d(&path, s, 0);
        assert!((q[0] - (0.5 + 1.0 * blend)).abs() < 1e-14);
        assert!((q[1] - (-1.0 + 2.0 * blend)).abs() < 1e-14);
    }
}

/// Waypoints whose chord-length parameters are `s` and whose joint 1 samples
/// P(s) = amp * smoothstep(s / L), a quintic with rest ends: since P lies in the spline
/// space, the spline's joint 1 must be P itself, whatever the knots.
fn smoothstep_samples(s: &[f64], amp: f64) -> Vec<f64> {
    let len = s[s.len() - 1];
    let p = |x: f64| {
        let r = x / len;
        amp * (10.0 * r.powi(3) - 15.0 * r.powi(4) + 6.0 * r.powi(5))
    };
    let mut w = vec![0.0, 0.0];
    for i in 1..s.len() {
        let (ds, dp) = (s[i] - s[i - 1], p(s[i]) - p(s[i - 1]));
        let q0 = w[2 * (i - 1)] + (ds * ds - dp * dp).sqrt();
        w.extend([q0, p(s[i])]);
    }
    w
}

/// Builds the spline through [`smoothstep_samples`] at knots `s` and returns the largest
/// errors of q', q'', q''' of joint 1 against the exact smoothstep, relative to their
/// maxima; also checks interpolation and the C^3/C^4 residuals of joint 0.
fn uneven_case(s: &[f64]) -> [f64; 3] {
    let n = s.len();
    let (len, amp) = (s[n - 1], 2.0);
    let w = smoothstep_samples(s, amp);
    let path = Path::from_waypoints_with(&w, n, 2, SplineEnds::Rest).unwrap();
    for (i, &b) in path.breaks().iter().enumerate() {
        assert!((b - s[i]).abs() < 1e-14, "break {i}: {b}");
        let q = d(&path, b, 0);
        for j in 0..2 {
            assert!(
                (q[j] - w[i * 2 + j]).abs() < 1e-12,
                "waypoint {i} joint {j}"
            );
        }
    }
    // Joint 1 is the smoothstep quintic: derivatives 1..3 of amp * P(x / len).
    let exact = |x: f64| {
        let r = x / len;
        [
            amp * 30.0 * (r.powi(2) - 2.0 * r.powi(3) + r.powi(4)) / len,
            amp * 60.0 * (r - 3.0 * r.powi(2) + 2.0 * r.powi(3)) / len.powi(2),
            amp * 60.0 * (1.0 - 6.0 * r + 6.0 * r.powi(2)) / len.powi(3),
        ]
    };
    let scales = [
        amp * 30.0 / 16.0 / len,
        amp * 60.0 / len.powi(2),
        amp * 60.0 / len.powi(3),
    ];
    let mut worst = [0.0f64; 3];
    for i in 0..=7000 {
        let x = len * i as f64 / 7000.0;
        let e = exact(x);
        for order in 1..=3 {
            let got = d(&path, x, order)[1];
            let err = (got - e[order - 1]).abs() / scales[order - 1];
            worst[order - 1] = worst[order - 1].max(err);
        }
    }
    // Joint 0 is not a single polynomial; its C^3/C^4 residuals, relative to what rounding
    // allows on the shortest adjacent chord (coefficients ~ 1/h^3 and 1/h^4).
    for k in 1..n - 1 {
        let h = (s[k] - s[k - 1]).min(s[k + 1] - s[k]);
        let (l3, r3, l4, r4) = jumps_at_knot(&path, k)[0];
        let tol3 = 1e-8 * l3.abs().max(r3.abs()) + 1e3 * f64::EPSILON / (h * h);
        assert!((l3 - r3).abs() <= tol3, "q''' knot {k}: {l3} vs {r3}");
        let tol4 = 1e-6 * l4.abs().max(r4.abs()) + 1e3 * f64::EPSILON / h.powi(3);
        assert!((l4 - r4).abs() <= tol4, "q'''' knot {k}: {l4} vs {r4}");
    }
    eprintln!("knots {s:?}: relative errors of q', q'', q''' {worst:?}");
    worst
}

#[test]
fn uneven_chords_stay_accurate() {
    // Chords from 2e-3 rad to 2 rad next to each other.
    let worst = uneven_case(&[0.0, 2.0, 2.002, 2.004, 3.0, 3.01, 5.0, 5.002, 5.1, 7.0]);
    assert!(
        worst[0] < 1e-10 && worst[1] < 1e-9 && worst[2] < 1e-7,
        "{worst:?}"
    );
}

#[test]
fn very_uneven_chords_stay_as_accurate_as_the_data_allows() {
    // Chords from 1e-5 rad to 2 rad next to each other (ratio 2e5). Here the problem
    // itself is ill-conditioned: solving the spline system in exact rational arithmetic
    // for these (rounded) waypoints moves q'' at the knots by ~2e-6 from the smoothstep,
    // and the banded Cholesky stays within ~1.5e-7 of that exact solution.
    let worst = uneven_case(&[
        0.0, 2.0, 2.00001, 2.00002, 3.0, 3.0001, 5.0, 5.001, 5.0011, 7.0,
    ]);
    assert!(
        worst[0] < 1e-5 && worst[1] < 1e-4 && worst[2] < 1e-3,
        "{worst:?}"
    );
}

#[test]
fn many_waypoints_solve_in_linear_time() {
    let mut rng = Rng(5);
    let (n, dof) = (20_000, 6);
    let mut w = vec![0.0; n * dof];
    for i in 1..n {
        for j in 0..dof {
            w[i * dof + j] = w[(i - 1) * dof + j] + rng.uniform(0.001, 0.01);
        }
    }
    let started = std::time::Instant::now();
    let path = Path::from_waypoints(&w, n, dof).unwrap();
    // A dense solve of 40 000 unknowns would take minutes; O(K) is milliseconds.
    assert!(started.elapsed().as_secs_f64() < 5.0);
    let s = path.breaks()[n / 2];
    assert!((d(&path, s, 0)[3] - w[n / 2 * dof + 3]).abs() < 1e-12);
}

#[test]
fn ppoly_single_cubic_matches_scipy_convention() {
    // scipy: PPoly(c=[[1],[0],[0],[0]] reshaped to (4, 1, 1), x=[0, 2]) is s^3.
    let path = Path::from_ppoly(&[0.0, 2.0], &[1.0, 0.0, 0.0, 0.0], 3, 1).unwrap();
    let s: f64 = 1.5;
    assert_eq!(d(&path, s, 0)[0], s.powi(3));
    assert_eq!(d(&path, s, 1)[0], 3.0 * s * s);
    assert_eq!(d(&path, s, 2)[0], 6.0 * s);
    assert_eq!(d(&path, s, 3)[0], 6.0);
    // Clamping outside [0, 2].
    assert_eq!(d(&path, -1.0, 0)[0], 0.0);
    assert_eq!(d(&path, 5.0, 0)[0], 8.0);
    assert_eq!(d(&path, 5.0, 1)[0], 12.0);
}

#[test]
fn ppoly_two_segments_two_joints_explicit_indices() {
    // degree 3, K = 2, dof = 2; c[m][k][j] at ((m * 2) + k) * 2 + j, m = 0 the cubic term.
    // C^2 at the break (the third derivative jumps, as in a cubic spline).
    let breaks = [1.0, 2.0, 4.0];
    let mut c = vec![0.0; 4 * 2 * 2];
    let idx = |m: usize, k: usize, j: usize| (m * 2 + k) * 2 + j;
    // Segment 0: joint 0 = 2 (s-1)^2 + 3 (s-1) + 4, joint 1 = -(s-1) + 5.
    c[idx(1, 0, 0)] = 2.0;
    c[idx(2, 0, 0)] = 3.0;
    c[idx(3, 0, 0)] = 4.0;
    c[idx(2, 0, 1)] = -1.0;
    c[idx(3, 0, 1)] = 5.0;
    // Segment 1: joint 0 = 7 (s-2)^3 + 2 (s-2)^2 + 7 (s-2) + 9,
    // joint 1 = 0.5 (s-2)^3 - (s-2) + 4.
    c[idx(0, 1, 0)] = 7.0;
    c[idx(1, 1, 0)] = 2.0;
    c[idx(2, 1, 0)] = 7.0;
    c[idx(3, 1, 0)] = 9.0;
    c[idx(0, 1, 1)] = 0.5;
    c[idx(2, 1, 1)] = -1.0;
    c[idx(3, 1, 1)] = 4.0;
    let path = Path::from_ppoly(&breaks, &c, 3, 2).unwrap();
    assert_eq!((path.s_start(), path.s_end()), (1.0, 4.0));
    assert_eq!(path.breaks(), &breaks);
    assert_eq!(d(&path, 1.5, 0), vec![6.0, 4.5]);
    assert_eq!(d(&path, 1.5, 1), vec![5.0, -1.0]);
    assert_eq!(d(&path, 1.5, 2), vec![4.0, 0.0]);
    assert_eq!(d(&path, 1.5, 3), vec![0.0, 0.0]);
    assert_eq!(d(&path, 3.0, 0), vec![25.0, 3.5]);
    assert_eq!(d(&path, 3.0, 1), vec![32.0, 0.5]);
    // At the breakpoint s = 2 the right segment is used: third derivative [42, 3]
    // (left: [0, 0]).
    assert_eq!(d(&path, 2.0, 0), vec![9.0, 4.0]);
    assert_eq!(d(&path, 2.0, 3), vec![42.0, 3.0]);
    // At s_K the last segment.
    assert_eq!(d(&path, 4.0, 0), vec![87.0, 6.0]);
}

/// A corner (q' jumps), a step in q'' or a jump in q at a breakpoint is rejected, naming it.
#[test]
fn ppoly_discontinuities_are_rejected() {
    // Two linear pieces meeting at s = 1 with slopes 1 and 2 (a corner).
    let corner = [1.0, 2.0, 0.0, 1.0];
    let e = Path::from_ppoly(&[0.0, 1.0, 2.0], &corner, 1, 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("q' of joint 0") && e.contains("breaks[1]"),
        "{e}"
    );
    // Quadratics with q'' = 2 then q'' = 4, C^1 at s = 1.
    let step = [1.0, 2.0, 0.0, 2.0, 0.0, 1.0];
    let e = Path::from_ppoly(&[0.0, 1.0, 2.0], &step, 2, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("q'' of joint 0"), "{e}");
    // A jump in q itself.
    let jump = [1.0, 0.0, 0.0, 5.0];
    let e = Path::from_ppoly(&[0.0, 1.0, 2.0], &jump, 1, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("q of joint 0"), "{e}");
}

#[test]
fn ppoly_reproduces_a_degree_7_polynomial() {
    // q(s) = sum_p (p + 1) (s - 0.5)^p on one segment [0.5, 1.5]; highest first.
    let c: Vec<f64> = (0..8).rev().map(|p| (p + 1) as f64).collect();
    let path = Path::from_ppoly(&[0.5, 1.5], &c, 7, 1).unwrap();
    let t: f64 = 0.75;
    let q: f64 = (0..8).map(|p| (p + 1) as f64 * t.powi(p)).sum();
    let q3: f64 = (3..8)
        .map(|p| (p + 1) as f64 * (p * (p - 1) * (p - 2)) as f64 * t.powi(p - 3))
        .sum();
    assert!((d(&path, 1.25, 0)[0] - q).abs() < 1e-13 * q);
    assert!((d(&path, 1.25, 3)[0] - q3).abs() < 1e-13 * q3);
}

#[test]
fn eval_writes_only_requested_outputs() {
    let path = Path::from_ppoly(&[0.0, 1.0], &[1.0, 2.0, 3.0], 2, 1).unwrap();
    let mut dd = [f64::NAN];
    path.eval(0.5, None, None, Some(&mut dd), None);
    assert_eq!(dd[0], 2.0);
    let mut q = [0.0; 3];
    path.eval(0.0, Some(&mut q), None, None, None);
    assert_eq!(q, [3.0, 0.0, 0.0]);
}

fn message(e: Error) -> String {
    e.to_string()
}

#[test]
fn waypoint_errors_name_the_problem() {
    let e = Path::from_waypoints(&[0.0, 1.0], 1, 2).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "n_waypoints"),
        "{e}"
    );
    let e = Path::from_waypoints(&[], 0, 2).unwrap_err();
    assert!(message(e).contains("n_waypoints"));
    let e = Path::from_waypoints(&[0.0, 1.0, 2.0], 2, 2).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "waypoints"),
        "{e}"
    );
    let e = Path::from_waypoints(&[0.0, 1.0], 2, 0).unwrap_err();
    assert!(message(e).contains("dof"));

    let mut w = vec![0.0, 0.0, 1.0, 1.0, 2.0, 0.0];
    w[3] = f64::NAN;
    let e = Path::from_waypoints(&w, 3, 2).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "waypoints[1][1]"),
        "{e}"
    );
    w[3] = f64::INFINITY;
    let e = Path::from_waypoints(&w, 3, 2).unwrap_err();
    assert!(message(e).contains("waypoints[1][1]"));

    let w = [0.0, 0.0, 1.0, 1.0, 2.0, 0.0, 2.0, 0.0, 3.0, 1.0];
    let e = Path::from_waypoints(&w, 5, 2).unwrap_err();
    assert!(matches!(e, Error::Path { .. }), "{e}");
    assert!(message(e).contains("waypoint 3 repeats waypoint 2"));
    // A near repeat (below 1e-9 of the total length) is rejected too.
    let w = [0.0, 0.0, 1.0, 1.0, 1.0 + 1e-11, 1.0, 2.0, 0.0];
    let e = Path::from_waypoints(&w, 4, 2).unwrap_err();
    assert!(message(e).contains("waypoint 2 repeats waypoint 1"));
    // ... but a short chord that is a real move is not.
    let w = [0.0, 0.0, 1.0, 1.0, 1.0 + 1e-6, 1.0, 2.0, 0.0];
    assert!(Path::from_waypoints(&w, 4, 2).is_ok());
}

#[test]
fn ppoly_errors_name_the_problem() {
    let e = Path::from_ppoly(&[0.0, 1.0, 3.0, 3.0], &[0.0; 3], 0, 1).unwrap_err();
    assert!(matches!(e, Error::Path { .. }), "{e}");
    let m = message(e);
    assert!(
        m.contains("breaks[3] = 3 is not greater than breaks[2] = 3"),
        "{m}"
    );
    let e = Path::from_ppoly(&[0.0, 2.0, 1.0], &[0.0; 2], 0, 1).unwrap_err();
    assert!(message(e).contains("breaks[2]"));
    let e = Path::from_ppoly(&[0.0], &[], 0, 1).unwrap_err();
    assert!(message(e).contains("breaks"));
    let e = Path::from_ppoly(&[0.0, f64::NAN], &[0.0], 0, 1).unwrap_err();
    assert!(message(e).contains("breaks[1]"));
    let e = Path::from_ppoly(&[0.0, 1.0], &[0.0; 5], 3, 1).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "coeffs"),
        "{e}"
    );
    let e = Path::from_ppoly(&[0.0, 1.0], &[0.0, f64::INFINITY], 1, 1).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "coeffs[1]"),
        "{e}"
    );
    let e = Path::from_ppoly(&[0.0, 1.0], &[0.0; 9], 8, 1).unwrap_err();
    assert!(
        matches!(e, Error::InvalidArgument { ref name, .. } if name == "degree"),
        "{e}"
    );
    assert!(message(e).contains('8'));
    let e = Path::from_ppoly(&[0.0, 1.0], &[], 0, 0).unwrap_err();
    assert!(message(e).contains("dof"));
}

#[test]
fn path_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Path>();
}

/// Reads `robots/paths/<name>.csv`: header `q0,...`, one waypoint per row (rad).
fn load_csv(name: &str) -> (Vec<f64>, usize, usize) {
    let file = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .join(format!("robots/paths/{name}.csv"));
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines.next().unwrap().split(',').map(str::trim).collect();
    let dof = header.len();
    for (j, h) in header.iter().enumerate() {
        assert_eq!(*h, format!("q{j}"), "{name}: header");
    }
    let mut w = Vec::new();
    let mut n = 0;
    for line in lines {
        let row: Vec<f64> = line.split(',').map(|v| v.trim().parse().unwrap()).collect();
        assert_eq!(row.len(), dof, "{name}: row {n}");
        w.extend(row);
        n += 1;
    }
    (w, n, dof)
}

/// Number of sign changes of q_j'(s) along the spline (direction reversals of joint j).
fn reversals(path: &Path, j: usize) -> usize {
    let (a, b) = (path.s_start(), path.s_end());
    let mut last = 0.0;
    let mut count = 0;
    for i in 1..2000 {
        let v = d(path, a + (b - a) * i as f64 / 2000.0, 1)[j];
        if v.abs() > 1e-3 {
            if last * v < 0.0 {
                count += 1;
            }
            last = v;
        }
    }
    count
}

#[test]
fn benchmark_paths_are_valid_and_within_limits() {
    use std::f64::consts::PI;
    let cases: [(&str, usize, usize, usize); 7] = [
        ("ur5e_short", 6, 3, 4),
        ("ur5e_pick", 6, 6, 10),
        ("panda_short", 7, 3, 4),
        ("panda_pick", 7, 6, 10),
        ("industrial6_short", 6, 3, 4),
        ("industrial6_pick", 6, 6, 10),
        ("industrial6_fig6", 6, 15, 25),
    ];
    for (name, dof, min_n, max_n) in cases {
        let (w, n, got_dof) = load_csv(name);
        assert_eq!(got_dof, dof, "{name}");
        assert!((min_n..=max_n).contains(&n), "{name}: {n} waypoints");
        let robot_name = name.split('_').next().unwrap();
        let urdf = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
            .join(format!("robots/{robot_name}.urdf"));
        let robot = tpj_core::Robot::from_urdf_file(&urdf, None, None).unwrap();
        assert_eq!(robot.dof(), dof, "{name}");
        // The URDF limits with a 0.1 rad margin, and the ranges these paths are meant for:
        // UR5e elbow within ±pi and shoulder_lift within [-pi, 0] (above the table),
        // industrial6 within ±2.5.
        let range = |j: usize| {
            let l = &robot.limits()[j];
            let (mut lo, mut hi) = (l.lower + 0.1, l.upper - 0.1);
            match robot_name {
                "ur5e" if j == 1 => (lo, hi) = (lo.max(-PI), hi.min(0.0)),
                "ur5e" => (lo, hi) = (lo.max(-PI), hi.min(PI)),
                "industrial6" => (lo, hi) = (lo.max(-2.5), hi.min(2.5)),
                _ => {}
            }
            (lo, hi)
        };
        let path = Path::from_waypoints(&w, n, dof).unwrap();
        let (a, b) = (path.s_start(), path.s_end());
        for i in 0..=1000 {
            let q = d(&path, a + (b - a) * i as f64 / 1000.0, 0);
            for (j, &qj) in q.iter().enumerate() {
                let (lo, hi) = range(j);
                assert!(
                    qj >= lo && qj <= hi,
                    "{name}: joint {j} = {qj} at sample {i}, outside [{lo}, {hi}]"
                );
            }
        }
    }
    let (w, n, dof) = load_csv("industrial6_fig6");
    let path = Path::from_waypoints(&w, n, dof).unwrap();
    for j in 0..dof {
        let r = reversals(&path, j);
        assert!(r >= 3, "industrial6_fig6 joint {j} reverses only {r} times");
    }
}

/// Five 3-joint waypoints, and scipy 1.x `CubicSpline(s, w, bc_type=...)` on their chord
/// breakpoints: `c[:, :, 1].T` (joint 1, per segment, highest power first).
const SPLINE_WAYPOINTS: [f64; 15] = [
    0.0, 0.5, -0.3, 0.4, 0.9, 0.1, 1.1, 0.2, 0.6, 1.3, -0.4, 0.2, 0.7, -0.1, -0.5,
];
const SCIPY_JOINT1: [(CubicEnds, [[f64; 4]; 4]); 3] = [
    (
        CubicEnds::Natural,
        [
            [
                -0.47840234008564725,
                1.6653345369377348e-16,
                0.8069833924307364,
                0.5,
            ],
            [
                0.2874181267335875,
                -0.994340591385823,
                0.11808402270740437,
                0.9,
            ],
            [
                0.45284046914511894,
                -0.03805422324302593,
                -1.0268972153594973,
                0.2,
            ],
            [
                -0.33643933365501083,
                0.9785701086011805,
                -0.3230795733937822,
                -0.4,
            ],
        ],
    ),
    (
        CubicEnds::Clamped,
        [
            [
                -1.6007954342987738,
                1.9423969432252381,
                2.0021087780262737e-16,
                0.5,
            ],
            [
                0.42140100891879484,
                -1.3847938864504776,
                0.3863187299158396,
                0.9,
            ],
            [
                0.5636102749770949,
                0.017275095525017214,
                -1.1303329774801276,
                0.2,
            ],
            [
                -0.8260270933643844,
                1.282577024702861,
                -0.15761272000724535,
                -0.4,
            ],
        ],
    ),
    (
        CubicEnds::NotAKnot,
        [
            [
                0.22071039926680788,
                -1.221306161545996,
                1.3175550068993933,
                0.5,
            ],
            [
                0.22071039926680783,
                -0.7625682111992874,
                -0.05691347687207408,
                0.9,
            ],
            [
                0.2737344385576037,
                -0.028229189075468952,
                -0.9339502205641579,
                0.2,
            ],
            [
                0.27373443855760315,
                0.5863031013506161,
                -0.5163259453181301,
                -0.4,
            ],
        ],
    ),
];

#[test]
fn cubic_splines_match_scipy_and_their_end_conditions() {
    let (n, dof) = (5, 3);
    for (ends, reference) in SCIPY_JOINT1 {
        let (breaks, c) = cubic_spline(&SPLINE_WAYPOINTS, n, dof, ends).unwrap();
        let k = n - 1;
        for (seg, row) in reference.iter().enumerate() {
            for (m, want) in row.iter().enumerate() {
                let got = c[(m * k + seg) * dof + 1];
                assert!(
                    (got - want).abs() < 1e-12,
                    "{ends:?} segment {seg} power {}: {got} vs scipy {want}",
                    3 - m
                );
            }
        }
        // Every joint: through the waypoints, C^2 at the interior ones, and the ends.
        let path = Path::from_ppoly(&breaks, &c, 3, dof).unwrap();
        for (i, &s) in breaks.iter().enumerate() {
            for j in 0..dof {
                assert!((d(&path, s, 0)[j] - SPLINE_WAYPOINTS[i * dof + j]).abs() < 1e-12);
            }
        }
        let (s0, s1) = (breaks[0], breaks[k]);
        let q3 = |s: f64| d(&path, s, 3);
        for j in 0..dof {
            let (first, last) = match ends {
                CubicEnds::Natural => (d(&path, s0, 2)[j], d(&path, s1, 2)[j]),
                CubicEnds::Clamped => (d(&path, s0, 1)[j], d(&path, s1, 1)[j]),
                // q''' of the first two segments (and of the last two) agree.
                CubicEnds::NotAKnot => (
                    q3(0.5 * (breaks[0] + breaks[1]))[j] - q3(0.5 * (breaks[1] + breaks[2]))[j],
                    q3(0.5 * (breaks[k - 1] + breaks[k]))[j]
                        - q3(0.5 * (breaks[k - 2] + breaks[k - 1]))[j],
                ),
            };
            assert!(
                first.abs() < 1e-12 && last.abs() < 1e-12,
                "{ends:?} joint {j}: {first}, {last}"
            );
        }
    }
}

#[test]
fn short_not_a_knot_splines_are_the_parabola_and_the_line() {
    // scipy: three points give the parabola (c[0] = 0), two the straight line.
    let w3 = &SPLINE_WAYPOINTS[..9];
    let (_, c) = cubic_spline(w3, 3, 3, CubicEnds::NotAKnot).unwrap();
    let scipy_joint0 = [
        [0.0, 0.02986805729148945, 0.5566570720887302, 0.0],
        [0.0, 0.029868057291491276, 0.5980434662905216, 0.4],
    ];
    for (seg, row) in scipy_joint0.iter().enumerate() {
        for (m, want) in row.iter().enumerate() {
            assert!(
                (c[(m * 2 + seg) * 3] - want).abs() < 1e-12,
                "segment {seg} power {}",
                3 - m
            );
        }
    }
    let (breaks, c) = cubic_spline(&SPLINE_WAYPOINTS[..6], 2, 3, CubicEnds::NotAKnot).unwrap();
    for j in 0..3 {
        let slope = (SPLINE_WAYPOINTS[3 + j] - SPLINE_WAYPOINTS[j]) / breaks[1];
        assert!(c[j].abs() < 1e-15 && c[3 + j].abs() < 1e-15 && (c[6 + j] - slope).abs() < 1e-15);
    }
}
