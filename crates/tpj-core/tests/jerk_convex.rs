//! The convex jerk-limited reference (`tpj_core::jerk::convex`, sequential convex programming)
//! on a shipped robot: it converges, is never faster than the torque-limited optimum, is
//! unaffected by a jerk limit out of reach, and its result keeps the discrete joint jerk
//! and the torque rows within the limits. Also an ignored report of the yardstick
//! durations on the shipped short paths and `industrial6_fig6`.

use std::path::{Path as FsPath, PathBuf};
use std::time::Instant;

use tpj_core::LimitKind;
use tpj_core::constraints::PathConstraints;
use tpj_core::jerk::Tuning;
use tpj_core::jerk::convex::{self, ConvexJerk, ConvexJerkOptions, JerkPoints};
use tpj_core::{Path, PlanOptions, Robot, topp};

fn root() -> PathBuf {
    FsPath::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join("robots")
}

fn robot(name: &str) -> Robot {
    Robot::from_urdf_file(&root().join(format!("{name}.urdf")), None, None).unwrap()
}

fn waypoints(name: &str) -> tpj_core::io::Waypoints {
    tpj_core::io::read_waypoints_csv(&root().join("paths").join(format!("{name}.csv"))).unwrap()
}

fn constraints(robot: &Robot, path: &Path, n: usize) -> PathConstraints {
    let limits = PlanOptions::default().limits(robot).unwrap();
    PathConstraints::build(robot, path, &limits, n).unwrap()
}

fn setup(robot_name: &str, path_name: &str, n: usize) -> (PathConstraints, Path) {
    let robot = robot(robot_name);
    let w = waypoints(path_name);
    let path = Path::from_waypoints(&w.values, w.n, w.dof).unwrap();
    (constraints(&robot, &path, n), path)
}

/// The quintic smoothstep from the first to the last waypoint of `industrial6_short`
/// (q' = q'' = 0 at both ends: a stationary path end), as a piecewise polynomial.
fn stationary_ends_setup(n: usize) -> (PathConstraints, Path) {
    let robot = robot("industrial6");
    let w = waypoints("industrial6_short");
    let dof = w.dof;
    let (first, last) = (&w.values[..dof], &w.values[(w.n - 1) * dof..]);
    let len = first
        .iter()
        .zip(last)
        .map(|(a, b)| (b - a).powi(2))
        .sum::<f64>()
        .sqrt();
    // q = w0 + D (10 r^3 - 15 r^4 + 6 r^5), r = s / len; powers 5..0 of s.
    let mut coeffs = vec![0.0; 6 * dof];
    for j in 0..dof {
        let d = last[j] - first[j];
        coeffs[j] = 6.0 * d / len.powi(5);
        coeffs[dof + j] = -15.0 * d / len.powi(4);
        coeffs[2 * dof + j] = 10.0 * d / len.powi(3);
        coeffs[5 * dof + j] = first[j];
    }
    let path = Path::from_ppoly(&[0.0, len], &coeffs, 5, dof).unwrap();
    (constraints(&robot, &path, n), path)
}

/// Whether segment `i` is a cubic rest-end segment of `r` (the default where the path
/// moves at a rest end): u_1 = x_1 / (3/2 Δ) (or the mirror image at the end).
fn cubic_segment(pc: &PathConstraints, r: &ConvexJerk, i: usize) -> bool {
    let n = pc.num_points();
    let d = pc.grid()[i + 1] - pc.grid()[i];
    let (x, u) = (&r.profile.x, &r.u_grid);
    let scale = x.iter().fold(0.0_f64, |m, &v| m.max(v));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-6 * scale;
    (i == 0 && x[0] == 0.0 && u[0] == 0.0 && close(x[1], 1.5 * d * u[1]) && x[1] > 0.0)
        || (i == n - 2
            && x[n - 1] == 0.0
            && u[n - 1] == 0.0
            && close(x[n - 2], -1.5 * d * u[n - 2])
            && x[n - 2] > 0.0)
}

/// Largest |qddd_j| / J_j of the result, qddd_j = sd (q''' x + 3 q'' u + q' du/ds), at the
/// samples of `scheme`: for [`JerkPoints::Midpoints`] at every grid point (du/ds the mean
/// of the slopes on both sides) and segment midpoint (x, u of the linear-u model, du/ds of
/// the segment); for [`JerkPoints::SegmentEnds`] at both grid points of every segment with
/// the segment's du/ds; for [`JerkPoints::Segments`] at both, and on both sides of every
/// path breakpoint inside a segment. On a cubic end segment (u ~ s^(1/3) from rest) du/ds
/// at its moving end is u / (3 Δ) and the path jerk sd du/ds is constant, also at its rest
/// end.
fn worst_jerk_ratio(
    pc: &PathConstraints,
    path: &Path,
    r: &ConvexJerk,
    jerk: &[f64],
    scheme: JerkPoints,
) -> f64 {
    let n = pc.num_points();
    let dof = pc.dof();
    let g = pc.grid();
    let (x, u) = (&r.profile.x, &r.u_grid);
    let cubic: Vec<bool> = (0..n - 1).map(|i| cubic_segment(pc, r, i)).collect();
    // du/ds on segment i next to its grid point i + side.
    let end_slope = |i: usize, _side: usize| {
        let d = g[i + 1] - g[i];
        if cubic[i] && i == 0 {
            u[1] / (3.0 * d)
        } else if cubic[i] {
            -u[i] / (3.0 * d)
        } else {
            (u[i + 1] - u[i]) / d
        }
    };
    let (mut d1, mut d2, mut d3) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let mut worst: f64 = 0.0;
    let mut check = |s: f64, x: f64, u: f64, slope: f64, only_path_jerk: bool| {
        path.eval(s, None, Some(&mut d1), Some(&mut d2), Some(&mut d3));
        for j in 0..dof {
            let state = if only_path_jerk {
                0.0
            } else {
                d3[j] * x + 3.0 * d2[j] * u
            };
            let qddd = x.max(0.0).sqrt() * (state + d1[j] * slope);
            worst = worst.max(qddd.abs() / jerk[j]);
        }
    };
    for i in 0..n - 1 {
        if cubic[i] {
            let (rest, moving) = if i == 0 { (0, 1) } else { (n - 1, n - 2) };
            let slope = end_slope(i, 0);
            check(g[rest], x[moving], 0.0, slope, true);
            check(g[moving], x[moving], u[moving], slope, false);
            continue;
        }
        if scheme != JerkPoints::Midpoints {
            for p in [i, i + 1] {
                check(g[p], x[p], u[p], end_slope(i, p - i), false);
            }
        }
        if scheme == JerkPoints::SegmentEnds {
            continue;
        }
        // At fraction w of the segment (x exact for linear u).
        let d = g[i + 1] - g[i];
        let at = |w: f64| {
            (
                x[i] + d * ((2.0 * w - w * w) * u[i] + w * w * u[i + 1]),
                (1.0 - w) * u[i] + w * u[i + 1],
            )
        };
        let (xm, um) = at(0.5);
        check(0.5 * (g[i] + g[i + 1]), xm, um, end_slope(i, 0), false);
        if scheme == JerkPoints::Segments {
            let nudge = 1e-12 * (g[n - 1] - g[0]);
            for &b in path.breaks().iter().filter(|&&b| b > g[i] && b < g[i + 1]) {
                for s in [b - nudge, b] {
                    let (xb, ub) = at((s - g[i]) / d);
                    check(s, xb, ub, end_slope(i, 0), false);
                }
            }
        }
    }
    if scheme == JerkPoints::Midpoints {
        for p in 0..n {
            let mut sides = vec![];
            if p > 0 {
                sides.push(end_slope(p - 1, 1));
            }
            if p + 1 < n {
                sides.push(end_slope(p, 0));
            }
            let slope = sides.iter().sum::<f64>() / sides.len() as f64;
            check(g[p], x[p], u[p], slope, false);
        }
    }
    worst
}

/// Largest violation of a torque or acceleration row at a grid point, relative to its
/// largest finite bound, and of x <= x_max (negative: all rows hold with that margin).
fn worst_row_violation(pc: &PathConstraints, r: &ConvexJerk) -> f64 {
    let mut worst: f64 = f64::NEG_INFINITY;
    for i in 0..pc.num_points() {
        let (x, u) = (r.profile.x[i], r.u_grid[i]);
        for (k, row) in pc.rows().iter().enumerate() {
            if row.kind == LimitKind::Velocity {
                continue;
            }
            let [a, b, c] = pc.abc(i, k);
            let v = a * u + b * x + c;
            let scale = [row.lo, row.hi]
                .iter()
                .filter(|b| b.is_finite())
                .fold(0.0_f64, |m, b| m.max(b.abs()));
            worst = worst.max((v - row.hi).max(row.lo - v) / scale);
        }
        worst = worst.max((x - pc.x_max(i)) / pc.x_max(i));
    }
    worst
}

/// The trapezoid rule x_{i+1} = x_i + Δ_i (u_i + u_{i+1}) (x_1 = 3/2 Δ u_1 and its mirror
/// image on cubic end segments, when `cubic`), the boundary values, and u per segment =
/// the average of the grid values (x_{i+1} = x_i + 2 Δ u_i on cubic end segments).
fn check_structure(pc: &PathConstraints, r: &ConvexJerk, zero_end_u: bool, cubic: bool) {
    let n = pc.num_points();
    let grid = pc.grid();
    assert_eq!(
        (r.profile.x.len(), r.profile.u.len(), r.u_grid.len()),
        (n, n - 1, n)
    );
    assert_eq!((r.profile.x[0], r.profile.x[n - 1]), (0.0, 0.0));
    let u_scale = r.u_grid.iter().fold(0.0_f64, |m, &v| m.max(v.abs()));
    if zero_end_u {
        for u in [r.u_grid[0], r.u_grid[n - 1]] {
            assert!(u.abs() <= 1e-8 * u_scale, "u at an end: {u}");
        }
    }
    let x_scale = r.profile.x.iter().fold(0.0_f64, |m, &v| m.max(v));
    for i in 0..n - 1 {
        let d = grid[i + 1] - grid[i];
        let end_segment = i == 0 || i == n - 2;
        assert_eq!(cubic_segment(pc, r, i), cubic && end_segment, "segment {i}");
        if cubic && end_segment {
            let seg_u = (r.profile.x[i + 1] - r.profile.x[i]) / (2.0 * d);
            assert!((r.profile.u[i] - seg_u).abs() <= 1e-12 * (1.0 + seg_u.abs()));
            continue;
        }
        let next = r.profile.x[i] + d * (r.u_grid[i] + r.u_grid[i + 1]);
        assert!(
            (next - r.profile.x[i + 1]).abs() <= 1e-6 * x_scale,
            "trapezoid at {i}: {next} vs {}",
            r.profile.x[i + 1]
        );
        let avg = 0.5 * (r.u_grid[i] + r.u_grid[i + 1]);
        assert!((r.profile.u[i] - avg).abs() <= 1e-12 * (1.0 + avg.abs()));
    }
}

/// Relative change of the duration over the last iteration (`None` with one iterate).
fn last_change(r: &ConvexJerk) -> Option<f64> {
    let d = &r.durations;
    (d.len() >= 2).then(|| (d[d.len() - 1] - d[d.len() - 2]).abs() / d[d.len() - 1])
}

/// Converged: either the last subproblem showed that it could not shorten the last
/// iterate by more than the default tolerance (one subproblem more than iterates) or two
/// iterates differ by less than it; no iterate is slower than the one before.
fn check_converged(r: &ConvexJerk) {
    assert!(r.converged, "not converged: {:?}", r.durations);
    match r.iterations - r.durations.len() {
        0 => assert!(
            last_change(r).is_some_and(|c| c < 1e-4),
            "{:?}",
            r.durations
        ),
        1 => {}
        _ => panic!("{} subproblems for {:?}", r.iterations, r.durations),
    }
    assert_eq!(r.iterations, r.newton_iterations.len());
    assert!(r.iterations <= 30);
    assert_eq!(r.duration(), r.durations[r.durations.len() - 1]);
    // Inner approximation: no iterate is slower than the one before.
    for w in r.durations.windows(2) {
        assert!(
            w[1] <= w[0] * (1.0 + 1e-6),
            "durations increase: {:?}",
            r.durations
        );
    }
}

/// Where a subproblem stops at the certificate that it cannot shorten the last iterate by
/// more than the tolerance (1e-4), the result is within that of the limit of the
/// sequence: at most 1e-4 above (and not below) a run to a tolerance of 1e-7 with every
/// subproblem solved to a gap of 1e-10, on the shipped short paths of three robots,
/// Fig. 6 and the pick path (at least one of them, Fig. 6, ending at a certificate).
#[test]
fn a_certified_result_is_within_the_tolerance_of_the_limit() {
    let mut certified = 0;
    for (robot_name, path_name, n) in [
        ("industrial6", "industrial6_short", 150),
        ("industrial6", "industrial6_fig6", 200),
        ("industrial6", "industrial6_pick", 200),
        ("panda", "panda_short", 150),
        ("ur5e", "ur5e_short", 150),
    ] {
        let (pc, path) = setup(robot_name, path_name, n);
        let jerk = vec![250.0; pc.dof()];
        let r = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
        let tight = ConvexJerkOptions {
            tolerance: 1e-7,
            gap: 1e-10,
            first_gap: 1e-10,
            max_iterations: 100,
            ..Default::default()
        };
        let limit = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &tight).unwrap();
        println!(
            "{path_name}: {:.9} s {:?} ({} iterates), limit {:.9} s {:?}",
            r.duration(),
            r.newton_iterations,
            r.durations.len(),
            limit.duration(),
            limit.newton_iterations
        );
        check_converged(&r);
        assert!(limit.converged);
        let rel = r.duration() / limit.duration() - 1.0;
        assert!((-1e-6..=1e-4).contains(&rel), "{path_name}: {rel:e}");
        if r.iterations > r.durations.len() {
            certified += 1;
        }
    }
    assert!(certified >= 1, "{certified} certified");
}

#[test]
fn industrial6_short_jerk_limited() {
    let (pc, path) = setup("industrial6", "industrial6_short", 150);
    let jerk = vec![250.0; pc.dof()];
    let r = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    println!(
        "T = {:.6} s (torque-only {:.6} s), {} iterations: {:?}",
        r.duration(),
        r.torque_duration,
        r.iterations,
        r.durations
    );
    check_converged(&r);
    check_structure(&pc, &r, true, true);

    // Jerk limits can only slow the motion down; 250 rad/s^3 binds on this path.
    let torque_only = topp::convex_min_time(&pc, 0.0, 0.0).unwrap().duration();
    assert!(
        r.duration() >= torque_only,
        "{} < {torque_only}",
        r.duration()
    );
    assert!(r.duration() >= r.torque_duration);
    assert!(
        r.duration() > 1.1 * torque_only,
        "the jerk limit should bind"
    );

    let ratio = worst_jerk_ratio(&pc, &path, &r, &jerk, JerkPoints::Segments);
    println!("worst |qddd| / J = {ratio:.6}");
    assert!(ratio <= 1.0 + 1e-3, "jerk {ratio}");
    assert!(ratio >= 0.99, "some jerk limit is active: {ratio}");
    let viol = worst_row_violation(&pc, &r);
    assert!(viol <= 1e-6, "row violation {viol:e}");
}

/// Largest |qddd_j| / J_j of the result's own motion (u linear in s on every segment, x
/// exact for it) sampled `per_segment` times inside every segment that is not a cubic
/// rest-end segment, and the fraction of samples more than 1% over.
fn fine_jerk_ratio(path: &Path, r: &ConvexJerk, jerk: &[f64], per_segment: usize) -> (f64, f64) {
    let (s, x, u) = (&r.profile.s, &r.profile.x, &r.u_grid);
    let dof = path.dof();
    let (mut d1, mut d2, mut d3) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
    let (mut worst, mut over, mut total) = (0.0f64, 0usize, 0usize);
    for i in 1..s.len() - 2 {
        let d = s[i + 1] - s[i];
        let slope = (u[i + 1] - u[i]) / d;
        for m in 0..per_segment {
            let w = (m as f64 + 0.5) / per_segment as f64;
            let xs = x[i] + d * ((2.0 * w - w * w) * u[i] + w * w * u[i + 1]);
            let us = (1.0 - w) * u[i] + w * u[i + 1];
            path.eval(
                s[i] + w * d,
                None,
                Some(&mut d1),
                Some(&mut d2),
                Some(&mut d3),
            );
            let sd = xs.max(0.0).sqrt();
            let ratio = (0..dof)
                .map(|j| (sd * (d3[j] * xs + 3.0 * d2[j] * us + d1[j] * slope)).abs() / jerk[j])
                .fold(0.0, f64::max);
            worst = worst.max(ratio);
            over += usize::from(ratio > 1.01);
            total += 1;
        }
    }
    (worst, over as f64 / total as f64)
}

/// The default samples keep the reference's own motion within the jerk limit between
/// them, on the cubic spline of the Fig. 6 path (q''' jumps at every waypoint, between
/// grid points); the midpoint samples do not (they see neither the jump of du/ds at a
/// grid point nor the breakpoints).
#[test]
fn the_reference_motion_keeps_the_jerk_limit_between_its_samples() {
    let robot = robot("industrial6");
    let p =
        tpj_core::io::read_ppoly_json(&root().join("paths/cubic/industrial6_fig6.json")).unwrap();
    let path = Path::from_ppoly(&p.breaks, &p.coeffs, p.degree, p.dof).unwrap();
    let pc = constraints(&robot, &path, 300);
    let jerk = vec![250.0; pc.dof()];
    let r = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    let midpoints = ConvexJerkOptions {
        jerk_points: JerkPoints::Midpoints,
        ..Default::default()
    };
    let m = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &midpoints).unwrap();
    let (fine, over) = fine_jerk_ratio(&path, &r, &jerk, 20);
    let (fine_m, over_m) = fine_jerk_ratio(&path, &m, &jerk, 20);
    println!(
        "segments: T = {:.4} s, peak {fine:.4}, {:.1}% over; midpoints: T = {:.4} s, peak \
         {fine_m:.4}, {:.1}% over",
        r.duration(),
        100.0 * over,
        m.duration(),
        100.0 * over_m
    );
    check_converged(&r);
    assert!(
        fine <= 1.0 + 1e-2,
        "the reference exceeds its jerk limit: {fine}"
    );
    assert!(
        fine_m > 1.1,
        "the midpoint samples hold this path: {fine_m}"
    );
    assert!(r.duration() > m.duration());
}

#[test]
fn segment_ends_scheme_keeps_its_jerk_samples() {
    let (pc, path) = setup("industrial6", "industrial6_short", 100);
    let jerk = vec![250.0; pc.dof()];
    let options = ConvexJerkOptions {
        jerk_points: JerkPoints::SegmentEnds,
        ..Default::default()
    };
    let r = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &options).unwrap();
    let mid = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    println!(
        "segment ends T = {:.6} s {:?}, midpoints T = {:.6} s",
        r.duration(),
        r.durations,
        mid.duration()
    );
    check_converged(&r);
    check_structure(&pc, &r, true, true);
    let ratio = worst_jerk_ratio(&pc, &path, &r, &jerk, JerkPoints::SegmentEnds);
    assert!((0.99..=1.0 + 1e-3).contains(&ratio), "jerk {ratio}");
    assert!(worst_row_violation(&pc, &r) <= 1e-6);
    assert!(r.duration() > r.torque_duration);
}

/// On a path whose ends are stationary (q' = 0) u is free there, and with the jerk limit
/// out of reach the result is the torque-limited optimum.
#[test]
fn huge_jerk_limit_matches_torque_only() {
    let (pc, path) = stationary_ends_setup(150);
    let jerk = vec![1e9; pc.dof()];
    let r = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    let torque_only = topp::convex_min_time(&pc, 0.0, 0.0).unwrap().duration();
    let reach = topp::reachability(&pc, 0.0, 0.0).unwrap().duration();
    println!(
        "T = {:.6} s, torque-only convex {torque_only:.6} s, reachability {reach:.6} s, {:?}",
        r.duration(),
        r.durations
    );
    check_converged(&r);
    check_structure(&pc, &r, false, false);
    assert_eq!(
        r.rest_jerk_ratio,
        [None, None],
        "stationary ends are linear"
    );
    for t in [torque_only, reach] {
        let gap = (r.duration() - t) / t;
        assert!(gap.abs() < 0.01, "{} vs {t}: {gap:e}", r.duration());
    }
    assert!(worst_jerk_ratio(&pc, &path, &r, &jerk, JerkPoints::Segments) <= 1.0 + 1e-3);
    // Torque, not jerk, is what binds: a torque row is at its limit.
    let viol = worst_row_violation(&pc, &r);
    assert!((-1e-4..=1e-6).contains(&viol), "{viol:e}");

    // A binding jerk limit on the same path.
    let slow = convex::solve(&pc, &path, &vec![250.0; pc.dof()], 0.0, 0.0).unwrap();
    check_converged(&slow);
    assert!(slow.duration() > 1.05 * r.duration());
}

/// Where q' != 0 at a rest end (the default waypoint splines) u_0 = 0 is kept and the end
/// segments are the cubic start: with a binding jerk limit the duration is then grid
/// independent, and the jerk limit binds right at rest.
#[test]
fn grid_independent_when_the_jerk_limit_binds_at_rest() {
    let mut t = vec![];
    for n in [250, 500] {
        let (pc, path) = setup("industrial6", "industrial6_short", n);
        let jerk = vec![250.0; pc.dof()];
        let r = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
        check_converged(&r);
        check_structure(&pc, &r, true, true);
        for ratio in r.rest_jerk_ratio {
            let ratio = ratio.expect("cubic rest ends");
            assert!((0.99..=1.0 + 1e-6).contains(&ratio), "{ratio}");
        }
        assert!(worst_jerk_ratio(&pc, &path, &r, &jerk, JerkPoints::Segments) <= 1.0 + 1e-3);
        t.push(r.duration());
    }
    println!("T(N = 250) = {:.6} s, T(N = 500) = {:.6} s", t[0], t[1]);
    // The samples at both ends of every segment are first order in the grid spacing
    // (1.5e-3 between N = 100 and 500, 4e-5 between N = 500 and 1000).
    assert!((t[0] - t[1]).abs() <= 1e-3 * t[1], "{t:?}");

    // Linear u at the rest ends: slower, and still drifting with N.
    let (pc, path) = setup("industrial6", "industrial6_short", 250);
    let options = ConvexJerkOptions {
        cubic_rest_ends: false,
        ..Default::default()
    };
    let linear =
        convex::solve_with(&pc, &path, &vec![250.0; pc.dof()], 0.0, 0.0, &options).unwrap();
    check_converged(&linear);
    check_structure(&pc, &linear, true, false);
    assert_eq!(linear.rest_jerk_ratio, [None, None]);
    assert!(
        linear.duration() > t[0] * 1.01,
        "{} vs {}",
        linear.duration(),
        t[0]
    );
}

/// A jerk limit out of reach on a path that moves at its rest ends: the same as no jerk
/// limit at all, and, as [`ConvexJerk::rest_jerk_ratio`] says, the cubic end segments are
/// then slower than the torque-limited optimum by a gap that shrinks with N.
#[test]
fn huge_jerk_limit_on_moving_ends() {
    let mut gaps = vec![];
    for n in [100, 300] {
        let (pc, path) = setup("industrial6", "industrial6_short", n);
        let r = convex::solve(&pc, &path, &vec![1e9; pc.dof()], 0.0, 0.0).unwrap();
        let free = convex::solve(&pc, &path, &vec![f64::INFINITY; pc.dof()], 0.0, 0.0).unwrap();
        check_converged(&r);
        check_structure(&pc, &r, true, true);
        let same = (r.duration() - free.duration()).abs() / free.duration();
        assert!(same < 1e-4, "{} vs {}", r.duration(), free.duration());
        for ratio in r.rest_jerk_ratio {
            assert!(ratio.unwrap() < 1e-3, "{ratio:?}");
        }
        let torque_only = topp::convex_min_time(&pc, 0.0, 0.0).unwrap().duration();
        let gap = (r.duration() - torque_only) / torque_only;
        println!(
            "N = {n}: T = {:.6} s, torque-only {torque_only:.6} s, gap {gap:.4}",
            r.duration()
        );
        assert!(gap > 0.0 && gap < 0.1, "gap {gap}");
        gaps.push(gap);
    }
    assert!(gaps[1] < 0.8 * gaps[0], "{gaps:?}");
}

#[test]
fn lower_jerk_limit_is_slower() {
    let (pc, path) = setup("industrial6", "industrial6_short", 100);
    let t = |j: f64| {
        let r = convex::solve(&pc, &path, &vec![j; pc.dof()], 0.0, 0.0).unwrap();
        check_converged(&r);
        r.duration()
    };
    let (t100, t250, t1000) = (t(100.0), t(250.0), t(1000.0));
    println!("T(100) = {t100:.6}, T(250) = {t250:.6}, T(1000) = {t1000:.6}");
    assert!(t100 > t250 && t250 > t1000, "{t100} {t250} {t1000}");
}

#[test]
fn rejects_bad_arguments() {
    let (pc, path) = setup("industrial6", "industrial6_short", 20);
    let n = pc.dof();
    for jerk in [vec![250.0; n - 1], vec![0.0; n], vec![f64::NAN; n]] {
        let e = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap_err();
        assert!(matches!(e, tpj_core::Error::InvalidArgument { .. }), "{e}");
    }
    let e = convex::solve(&pc, &path, &vec![250.0; n], -1.0, 0.0).unwrap_err();
    assert!(e.to_string().contains("x_start"), "{e}");
    let options = ConvexJerkOptions {
        max_iterations: 0,
        ..Default::default()
    };
    let e = convex::solve_with(&pc, &path, &vec![250.0; n], 0.0, 0.0, &options).unwrap_err();
    assert!(matches!(e, tpj_core::Error::InvalidArgument { .. }), "{e}");
    for bad in [0.0, -1e-7, f64::NAN, f64::INFINITY] {
        for options in [
            ConvexJerkOptions {
                gap: bad,
                ..Default::default()
            },
            ConvexJerkOptions {
                first_gap: bad,
                ..Default::default()
            },
        ] {
            let e =
                convex::solve_with(&pc, &path, &vec![250.0; n], 0.0, 0.0, &options).unwrap_err();
            assert!(e.to_string().contains("first_gap finite"), "{e}");
        }
    }
    let (other, _) = setup("panda", "panda_short", 20);
    assert!(convex::solve(&other, &path, &vec![250.0; n], 0.0, 0.0).is_err());
}

/// The subproblems solved to the duality gap of the planner's coarse convex guide
/// ([`Tuning::convex_guide_gap`]) give the duration of the 1e-10 solves to 1e-6.
#[test]
fn a_loose_solve_gives_the_tight_duration() {
    let (pc, path) = setup("industrial6", "industrial6_pick", 200);
    let jerk = vec![250.0; pc.dof()];
    let gap = |gap| ConvexJerkOptions {
        gap,
        first_gap: gap,
        ..Default::default()
    };
    let loose = Tuning::default().convex_guide_gap;
    let t_loose = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &gap(loose)).unwrap();
    let t_tight = convex::solve_with(&pc, &path, &jerk, 0.0, 0.0, &gap(1e-10)).unwrap();
    check_converged(&t_loose);
    let rel = (t_loose.duration() / t_tight.duration() - 1.0).abs();
    println!(
        "loose (gap {loose:e}) {:.9} s, tight {:.9} s",
        t_loose.duration(),
        t_tight.duration()
    );
    assert!(
        rel <= 1e-6,
        "{} against {}",
        t_loose.duration(),
        t_tight.duration()
    );
}

/// The yardstick: durations and solve times with J = 250 rad/s^3 on every joint, in the
/// default model and in the two alternatives (`cargo test --release --test jerk_convex
/// report -- --ignored --nocapture`; grid sizes from `TPJ_REPORT_N`, default "200,500").
#[test]
#[ignore]
fn report() {
    let sizes: Vec<usize> = std::env::var("TPJ_REPORT_N")
        .unwrap_or_else(|_| "200,500".into())
        .split(',')
        .map(|v| v.trim().parse().unwrap())
        .collect();
    let variants = [
        ("default", JerkPoints::Segments, true),
        ("midpoints", JerkPoints::Midpoints, true),
        ("segment-ends", JerkPoints::SegmentEnds, true),
        ("linear-rest", JerkPoints::Segments, false),
    ];
    for (robot, path) in [
        ("industrial6", "industrial6_fig6"),
        ("industrial6", "industrial6_short"),
        ("panda", "panda_short"),
        ("ur5e", "ur5e_short"),
    ] {
        for &n in &sizes {
            let (pc, p) = setup(robot, path, n);
            let jerk = vec![250.0; pc.dof()];
            let cv = topp::convex_min_time(&pc, 0.0, 0.0).map(|p| p.duration());
            for (name, scheme, cubic) in variants {
                let options = ConvexJerkOptions {
                    jerk_points: scheme,
                    cubic_rest_ends: cubic,
                    ..Default::default()
                };
                let t0 = Instant::now();
                let r = convex::solve_with(&pc, &p, &jerk, 0.0, 0.0, &options).unwrap();
                let dt = t0.elapsed().as_secs_f64();
                let durations: Vec<String> =
                    r.durations.iter().map(|d| format!("{d:.6}")).collect();
                println!(
                    "{path} N={n} {name}: T = {:.6} s (torque-only reachability {:.6}, convex \
                     {cv:.6?}), {} iterations ({:?} Newton), converged {}, last change {:.1e}, \
                     solve {dt:.3} s, jerk ratio {:.6} (segment-end samples {:.4}), rest jerk ratio {:?}, \
                     row violation {:.1e}, durations [{}]",
                    r.duration(),
                    r.torque_duration,
                    r.iterations,
                    r.newton_iterations,
                    r.converged,
                    last_change(&r).unwrap_or(f64::NAN),
                    worst_jerk_ratio(&pc, &p, &r, &jerk, scheme),
                    worst_jerk_ratio(&pc, &p, &r, &jerk, JerkPoints::SegmentEnds),
                    r.rest_jerk_ratio
                        .map(|v| v.map(|v| (v * 1e4).round() / 1e4)),
                    worst_row_violation(&pc, &r),
                    durations.join(", ")
                );
            }
        }
    }
}

/// Moving ends (x_start, x_end > 0): u = 0 there, linear end segments, x kept.
#[test]
fn moving_ends() {
    let (pc, path) = setup("industrial6", "industrial6_short", 100);
    let jerk = vec![250.0; pc.dof()];
    let rest = convex::solve(&pc, &path, &jerk, 0.0, 0.0).unwrap();
    let r = convex::solve(&pc, &path, &jerk, 0.5, 0.5).unwrap();
    println!(
        "T = {:.6} s (rest to rest {:.6} s) {:?}",
        r.duration(),
        rest.duration(),
        r.durations
    );
    check_converged(&r);
    let n = pc.num_points();
    assert_eq!((r.profile.x[0], r.profile.x[n - 1]), (0.5, 0.5));
    assert_eq!((r.u_grid[0], r.u_grid[n - 1]), (0.0, 0.0));
    assert_eq!(r.rest_jerk_ratio, [None, None]);
    assert!(r.duration() < rest.duration());
    assert!(worst_jerk_ratio(&pc, &path, &r, &jerk, JerkPoints::Segments) <= 1.0 + 1e-3);
    assert!(worst_row_violation(&pc, &r) <= 1e-6);
}
