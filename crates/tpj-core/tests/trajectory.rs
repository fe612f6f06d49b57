//! Trajectory: the time law s(t) from a profile or from constant-jerk knots (closed forms,
//! continuity, clamping, validation), the chain rule to joint derivatives against finite
//! differences, real-time safety (no allocation), and robot-based sampling and torques.

use std::sync::Arc;

use tpj_core::Error;
use tpj_core::topp::Profile;
use tpj_core::trajectory::{Knot, PathState, PlanTiming, TimeLaw, joint_state};
use tpj_core::{Path, Robot, Trajectory};

#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations;

/// Constant path acceleration `u` from rest over [0, len] on an n-point uniform grid:
/// x = 2 u s exactly.
fn constant_u_profile(len: f64, u: f64, n: usize) -> Profile {
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    Profile {
        x: s.iter().map(|&s| 2.0 * u * s).collect(),
        u: vec![u; n - 1],
        s,
    }
}

/// Rest to rest: +u on the first half, -u on the second (n odd puts a grid point at the
/// switch).
fn bang_bang_profile(len: f64, u: f64, n: usize) -> Profile {
    let s: Vec<f64> = (0..n).map(|i| len * i as f64 / (n - 1) as f64).collect();
    let x: Vec<f64> = s
        .iter()
        .map(|&s| 2.0 * u * s.min(len - s).max(0.0))
        .collect();
    let u = (0..n - 1)
        .map(|i| (x[i + 1] - x[i]) / (2.0 * (s[i + 1] - s[i])))
        .collect();
    Profile { s, x, u }
}

#[test]
fn constant_acceleration_has_the_closed_form() {
    let (len, u) = (2.5, 3.0);
    let profile = constant_u_profile(len, u, 101);
    let law = TimeLaw::from_profile(&profile).unwrap();
    let t_end = (2.0 * len / u).sqrt();
    assert!((law.duration() - t_end).abs() < 1e-12 * t_end);
    for i in 0..=997 {
        let t = t_end * i as f64 / 997.0;
        let (st, clamped) = law.state(t);
        assert!(!clamped);
        assert!((st.s - 0.5 * u * t * t).abs() < 1e-12, "s at t={t}");
        assert!((st.sd - u * t).abs() < 1e-12, "sd at t={t}");
        // At t = 0 the start is held (sdd = 0); after it the law accelerates.
        let sdd = if i == 0 { 0.0 } else { u };
        assert!((st.sdd - sdd).abs() < 1e-9, "sdd at t={t}: {}", st.sdd);
        assert_eq!(st.sddd, 0.0);
    }
    // The end is met exactly.
    let (end, clamped) = law.state(t_end.max(law.duration()));
    assert!(!clamped);
    assert_eq!(end.s, len);
    assert_eq!(end.sd, profile.x[100].sqrt());
}

#[test]
fn bang_bang_rest_to_rest_has_the_closed_form() {
    let (len, u) = (1.2, 0.8);
    let law = TimeLaw::from_profile(&bang_bang_profile(len, u, 201)).unwrap();
    let half = (len / u).sqrt();
    assert!((law.duration() - 2.0 * half).abs() < 1e-12);
    for i in 0..=500 {
        let t = law.duration() * i as f64 / 500.0;
        let (st, _) = law.state(t);
        let (s, sd) = if t <= half {
            (0.5 * u * t * t, u * t)
        } else {
            let r = 2.0 * half - t;
            (len - 0.5 * u * r * r, u * r)
        };
        assert!(
            (st.s - s).abs() < 1e-12 && (st.sd - sd).abs() < 1e-12,
            "t={t}"
        );
    }
    // At T the end is held at rest; just before it the law still brakes.
    let (end, _) = law.state(law.duration());
    assert_eq!((end.s, end.sd, end.sdd, end.sddd), (len, 0.0, 0.0, 0.0));
    let (before, _) = law.state(law.duration() - 1e-9);
    assert!(
        (before.sdd + u).abs() < 1e-9,
        "sdd before T is -u: {}",
        before.sdd
    );
}

#[test]
fn s_and_sd_are_continuous_at_knots() {
    let mut profile = bang_bang_profile(3.0, 2.0, 60);
    // An uneven grid, and a profile whose velocity varies more.
    for (i, s) in profile.s.iter_mut().enumerate() {
        *s = 3.0 * (i as f64 / 59.0).powf(1.3);
    }
    profile.x = profile
        .s
        .iter()
        .map(|&s| (4.0 * s * (3.0 - s)) * (1.0 + 0.3 * (5.0 * s).sin()))
        .collect();
    profile.u = (0..59)
        .map(|i| (profile.x[i + 1] - profile.x[i]) / (2.0 * (profile.s[i + 1] - profile.s[i])))
        .collect();
    let law = TimeLaw::from_profile(&profile).unwrap();
    let knots = law.knots();
    assert_eq!(knots.len(), 60);
    for (k, kn) in knots.iter().enumerate() {
        assert_eq!(kn.s, profile.s[k], "knot {k} sits on grid point {k}");
        assert!((kn.sd - profile.x[k].sqrt()).abs() < 1e-15);
    }
    for (k, knot) in knots.iter().enumerate().take(knots.len() - 1).skip(1) {
        let t = knot.t;
        let eps = 1e-9 * law.duration();
        let (l, _) = law.state(t - eps);
        let (r, _) = law.state(t);
        assert!((l.s - r.s).abs() < 1e-8, "s jumps at knot {k}");
        assert!((l.sd - r.sd).abs() < 1e-6, "sd jumps at knot {k}");
        // sdd is u of the segment: the derived one equals the profile's u.
        assert!((r.sdd - profile.u[k]).abs() < 1e-9 * profile.u[k].abs().max(1.0));
    }
}

#[test]
fn clamping_outside_the_duration() {
    let law = TimeLaw::from_profile(&bang_bang_profile(1.0, 1.0, 11)).unwrap();
    let t_end = law.duration();
    // At and outside the ends: held at rest, although this bang-bang law accelerates
    // (sdd = +1) from its start and brakes (sdd = -1) into its end.
    let rest = |s: f64| PathState {
        s,
        sd: 0.0,
        sdd: 0.0,
        sddd: 0.0,
    };
    let (start, clamped) = law.state(-0.5);
    assert!(clamped);
    assert_eq!(start, rest(0.0));
    let (at0, clamped) = law.state(0.0);
    assert!(!clamped);
    assert_eq!(at0, rest(0.0));
    assert!((law.state(1e-9).0.sdd - 1.0).abs() < 1e-12);
    let (end, clamped) = law.state(t_end + 10.0);
    assert!(clamped);
    let (at_end, clamped) = law.state(t_end);
    assert!(!clamped);
    assert_eq!(end, at_end);
    assert_eq!(end, rest(1.0));
    assert!((law.state(t_end - 1e-9).0.sdd + 1.0).abs() < 1e-12);
    assert!(law.state(f64::INFINITY).1 && law.state(f64::NEG_INFINITY).1);
    let (nan, clamped) = law.state(f64::NAN);
    assert!(clamped);
    assert_eq!(nan.s, 0.0);
}

#[test]
fn tiny_negative_x_is_clamped_and_nonzero_ends_are_kept() {
    let mut profile = bang_bang_profile(1.0, 1.0, 11);
    profile.x[0] = -1e-15;
    profile.x[10] = -1e-14;
    let law = TimeLaw::from_profile(&profile).unwrap();
    assert_eq!(law.state(0.0).0.sd, 0.0);
    assert_eq!(law.state(law.duration()).0.sd, 0.0);
    // Moving start and end (sdot_start, sdot_end > 0).
    let profile = Profile {
        s: vec![0.0, 0.5, 1.0],
        x: vec![1.0, 1.0, 1.0],
        u: vec![0.0, 0.0],
    };
    let law = TimeLaw::from_profile(&profile).unwrap();
    assert!((law.duration() - 1.0).abs() < 1e-15);
    assert!((law.state(0.3).0.s - 0.3).abs() < 1e-15);
}

#[test]
fn profile_errors_name_the_problem() {
    let ok = bang_bang_profile(1.0, 1.0, 5);
    // Each broken copy of `ok` is rejected with a message naming `needle`.
    let rejected = |edit: &dyn Fn(&mut Profile), needle: &str| {
        let mut p = ok.clone();
        edit(&mut p);
        let e = TimeLaw::from_profile(&p).unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    };
    rejected(&|p| p.x.truncate(p.x.len() - 1), "profile.x");
    rejected(&|p| p.u.push(0.0), "profile.u");
    rejected(&|p| p.x[2] = f64::NAN, "profile.x[2]");
    rejected(&|p| p.x[2] = -0.5, "profile.x[2]");
    rejected(&|p| p.s[3] = p.s[2], "profile.s[3]");
    let p = Profile {
        s: vec![0.0],
        x: vec![0.0],
        u: vec![],
    };
    assert!(TimeLaw::from_profile(&p).is_err());
    // A segment at rest at both ends stalls.
    let p = Profile {
        s: vec![0.0, 0.5, 1.0],
        x: vec![0.0, 0.0, 0.0],
        u: vec![0.0, 0.0],
    };
    let e = TimeLaw::from_profile(&p).unwrap_err();
    assert!(matches!(e, Error::Infeasible { grid_point: 0, .. }), "{e}");
}

/// An S-curve in s from rest: jerk +j for tj, 0 for ta, -j for tj (sdd back to 0), then
/// cruise for tc, with knots at every change (phases of zero duration are left out).
fn s_curve_knots(j: f64, tj: f64, ta: f64, tc: f64) -> Vec<Knot> {
    let mut knots = vec![Knot {
        t: 0.0,
        s: 0.0,
        sd: 0.0,
        sdd: 0.0,
        sddd: j,
    }];
    for (dt, next_jerk) in [(tj, 0.0), (ta, -j), (tj, 0.0), (tc, 0.0)] {
        let k = *knots.last().unwrap();
        if dt == 0.0 {
            knots.last_mut().unwrap().sddd = next_jerk;
            continue;
        }
        knots.push(Knot {
            t: k.t + dt,
            s: k.s + k.sd * dt + k.sdd * dt * dt / 2.0 + k.sddd * dt.powi(3) / 6.0,
            sd: k.sd + k.sdd * dt + k.sddd * dt * dt / 2.0,
            sdd: k.sdd + k.sddd * dt,
            sddd: next_jerk,
        });
    }
    knots
}

#[test]
fn constant_jerk_knots_give_a_smooth_s_curve() {
    let (j, tj, ta, tc) = (4.0, 0.25, 0.3, 0.2);
    let law = TimeLaw::from_knots(s_curve_knots(j, tj, ta, tc)).unwrap();
    assert!((law.duration() - (2.0 * tj + ta + tc)).abs() < 1e-15);
    // Closed form on the first segment, sdd continuous everywhere, cruise at the end.
    let (st, _) = law.state(0.1);
    assert!((st.s - j * 0.001 / 6.0).abs() < 1e-15 && (st.sdd - 0.4).abs() < 1e-15);
    assert_eq!(st.sddd, j);
    for k in &law.knots()[1..] {
        let (l, _) = law.state(k.t - 1e-9);
        let (r, _) = law.state(k.t);
        assert!((l.sdd - r.sdd).abs() < 1e-7, "sdd jumps at t={}", k.t);
    }
    let v = j * tj * (tj + ta);
    let (end, _) = law.state(law.duration());
    assert!((end.sd - v).abs() < 1e-12 && end.sdd.abs() < 1e-12);
}

#[test]
fn knot_errors_name_the_problem() {
    let good = s_curve_knots(4.0, 0.25, 0.3, 0.2);
    let e = TimeLaw::from_knots(good[..1].to_vec()).unwrap_err();
    assert!(e.to_string().contains("knots"), "{e}");
    let mut k = good.clone();
    k[0].t = 0.1;
    assert!(
        TimeLaw::from_knots(k)
            .unwrap_err()
            .to_string()
            .contains("knots[0].t")
    );
    let mut k = good.clone();
    k[2].t = k[1].t;
    assert!(
        TimeLaw::from_knots(k)
            .unwrap_err()
            .to_string()
            .contains("knots[2].t")
    );
    let mut k = good.clone();
    k[3].s += 1e-3;
    let e = TimeLaw::from_knots(k).unwrap_err();
    assert!(e.to_string().contains("knots[3].s"), "{e}");
    let mut k = good.clone();
    k[3].sd += 1e-3;
    assert!(
        TimeLaw::from_knots(k)
            .unwrap_err()
            .to_string()
            .contains("knots[3].sd")
    );
    let mut k = good.clone();
    k[2].sddd = f64::INFINITY;
    assert!(
        TimeLaw::from_knots(k)
            .unwrap_err()
            .to_string()
            .contains("knots[2].sddd")
    );
    let k = vec![
        Knot {
            t: 0.0,
            s: 0.0,
            sd: -1.0,
            sdd: 1.0,
            sddd: 0.0,
        },
        Knot {
            t: 1.0,
            s: -0.5,
            sd: 0.0,
            sdd: 1.0,
            sddd: 0.0,
        },
    ];
    assert!(
        TimeLaw::from_knots(k)
            .unwrap_err()
            .to_string()
            .contains("knots[0].sd")
    );
}

/// A 6-joint test path with curvature everywhere.
fn test_path() -> Path {
    let n = 7;
    let w: Vec<f64> = (0..n)
        .flat_map(|i| {
            (0..6).map(move |j| (0.7 * i as f64 + 0.4 * j as f64).sin() * (0.5 + 0.1 * j as f64))
        })
        .collect();
    Path::from_waypoints(&w, n, 6).unwrap()
}

fn joint(path: &Path, st: &PathState) -> [Vec<f64>; 4] {
    let n = path.dof();
    let mut out = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let [q, qd, qdd, qddd] = &mut out;
    joint_state(path, st, Some(q), Some(qd), Some(qdd), Some(qddd));
    out
}

/// Checks each joint derivative against the central difference of the one below it, at
/// times away from knots.
fn check_chain_rule(path: &Path, law: &TimeLaw, tol: f64) {
    let h = 1e-6 * law.duration();
    let knots: Vec<f64> = law.knots().iter().map(|k| k.t).collect();
    let mut checked = 0;
    for i in 1..400 {
        let t = law.duration() * (i as f64 + 0.37) / 400.0;
        if knots.iter().any(|&tk| (tk - t).abs() < 3.0 * h) || t > law.duration() - 3.0 * h {
            continue;
        }
        let at = |t: f64| joint(path, &law.state(t).0);
        let (up, dn, mid) = (at(t + h), at(t - h), at(t));
        for order in 1..4 {
            for j in 0..path.dof() {
                let fd = (up[order - 1][j] - dn[order - 1][j]) / (2.0 * h);
                let scale = mid[order][j].abs().max(1.0);
                assert!(
                    (fd - mid[order][j]).abs() < tol * scale,
                    "order {order} joint {j} t={t}: fd {fd} vs {}",
                    mid[order][j]
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 100);
}

#[test]
fn joint_derivatives_match_finite_differences_over_time() {
    let path = test_path();
    let len = path.s_end();
    // Constant jerk segments (sddd != 0 exercises the q' sddd term).
    let knots = s_curve_knots(6.0, 0.4, 0.3, 0.0);
    let knots = stretched(knots, len);
    check_chain_rule(&path, &TimeLaw::from_knots(knots).unwrap(), 1e-6);
    // A bang-bang profile over the path: sdd constant on each segment.
    let law = TimeLaw::from_profile(&bang_bang_profile(len, 2.0, 41)).unwrap();
    check_chain_rule(&path, &law, 1e-6);
}

#[test]
fn joint_state_writes_only_requested_outputs() {
    let path = test_path();
    let st = PathState {
        s: 1.0,
        sd: 0.5,
        sdd: -0.2,
        sddd: 3.0,
    };
    let all = joint(&path, &st);
    let mut qddd = [0.0; 6];
    joint_state(&path, &st, None, None, None, Some(&mut qddd));
    assert_eq!(qddd.to_vec(), all[3]);
    let mut qd = [0.0; 6];
    joint_state(&path, &st, None, Some(&mut qd), None, None);
    assert_eq!(qd.to_vec(), all[1]);
    // Eq. 9 by hand for joint 2.
    let (mut d1, mut d2, mut d3) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    path.eval(1.0, None, Some(&mut d1), Some(&mut d2), Some(&mut d3));
    let jerk = d3[2] * 0.125 + 3.0 * d2[2] * 0.5 * -0.2 + d1[2] * 3.0;
    assert!((all[3][2] - jerk).abs() < 1e-14);
}

#[test]
fn time_law_and_trajectory_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<TimeLaw>();
    check::<Trajectory>();
}

// ---- with a robot ----

fn manifest(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../..")).join(rel)
}

fn load_path(name: &str) -> Path {
    let text = std::fs::read_to_string(manifest(&format!("robots/paths/{name}.csv"))).unwrap();
    let mut lines = text.lines();
    let dof = lines.next().unwrap().split(',').count();
    let w: Vec<f64> = lines
        .filter(|l| !l.trim().is_empty())
        .flat_map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect();
    Path::from_waypoints(&w, w.len() / dof, dof).unwrap()
}

fn ur5e() -> Arc<Robot> {
    Arc::new(Robot::from_urdf_file(&manifest("robots/ur5e.urdf"), None, None).unwrap())
}

#[test]
fn trajectory_samples_the_path_and_its_torques() {
    let robot = ur5e();
    let path = Arc::new(load_path("ur5e_pick"));
    let profile = bang_bang_profile(path.s_end(), 1.5, 301);
    let traj = Trajectory::from_profile(robot.clone(), path.clone(), &profile).unwrap();
    assert_eq!(traj.dof(), 6);
    assert_eq!(traj.timing(), PlanTiming::default());
    let law = TimeLaw::from_profile(&profile).unwrap();
    assert_eq!(traj.duration(), law.duration());
    for i in 0..=100 {
        let t = traj.duration() * i as f64 / 100.0;
        let (mut q, mut qd, mut qdd, mut qddd) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
        assert!(!traj.sample(
            t,
            Some(&mut q),
            Some(&mut qd),
            Some(&mut qdd),
            Some(&mut qddd)
        ));
        let expect = joint(&path, &law.state(t).0);
        assert_eq!(q.to_vec(), expect[0]);
        assert_eq!(qddd.to_vec(), expect[3]);
        let mut tau = [0.0; 6];
        assert!(!traj.torque(t, &mut tau));
        let mut tau_ref = [0.0; 6];
        robot.inverse_dynamics(&q, &qd, &qdd, &mut tau_ref);
        assert_eq!(tau, tau_ref);
        assert!(tau.iter().all(|v| v.is_finite()));
    }
    // Start and end on the waypoints, at rest.
    let (mut q, mut qd) = ([0.0; 6], [0.0; 6]);
    traj.sample(
        traj.duration() + 1.0,
        Some(&mut q),
        Some(&mut qd),
        None,
        None,
    );
    let mut last = [0.0; 6];
    path.eval(path.s_end(), Some(&mut last), None, None, None);
    assert_eq!(q, last);
    assert!(qd.iter().all(|v| v.abs() < 1e-12));
    assert!(traj.sample(-1.0, Some(&mut q), None, None, None));
    let mut tau = [0.0; 6];
    assert!(traj.torque(-1.0, &mut tau));
    let timing = PlanTiming {
        coefficients: 1.0,
        passes: 2.0,
        reference: 0.25,
        refinement: 0.125,
        total: 3.5,
    };
    assert_eq!(traj.clone().with_timing(timing).timing(), timing);
}

#[test]
fn sampling_does_not_allocate() {
    let traj = Trajectory::from_profile(
        ur5e(),
        Arc::new(load_path("ur5e_short")),
        &bang_bang_profile(load_path("ur5e_short").s_end(), 1.0, 101),
    )
    .unwrap();
    let (mut q, mut qd, mut qdd, mut qddd, mut tau) =
        ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
    let before = allocations();
    for i in 0..1000 {
        let t = traj.duration() * i as f64 / 999.0;
        traj.sample(
            t,
            Some(&mut q),
            Some(&mut qd),
            Some(&mut qdd),
            Some(&mut qddd),
        );
        traj.torque(t, &mut tau);
        let _ = traj.path_state(t);
    }
    assert_eq!(
        allocations() - before,
        0,
        "sample/torque/path_state allocated"
    );
}

#[test]
fn trajectory_checks_its_inputs() {
    let robot = ur5e();
    // dof mismatch: a 7-joint path on a 6-joint robot.
    let panda_path = Arc::new(load_path("panda_short"));
    let profile = bang_bang_profile(panda_path.s_end(), 1.0, 11);
    let e = Trajectory::from_profile(robot.clone(), panda_path, &profile).unwrap_err();
    assert!(e.to_string().contains("joints"), "{e}");
    // Knots beyond the path domain.
    let path = Arc::new(load_path("ur5e_short"));
    let profile = bang_bang_profile(path.s_end() * 1.5, 1.0, 11);
    let e = Trajectory::from_profile(robot.clone(), path.clone(), &profile).unwrap_err();
    assert!(e.to_string().contains("outside the path domain"), "{e}");
    // from_segments with valid constant-jerk knots scaled to the path.
    let knots = s_curve_knots(2.0, 0.5, 0.5, 0.0);
    let knots = stretched(knots, path.s_end());
    let traj = Trajectory::from_segments(robot.clone(), path.clone(), knots.clone()).unwrap();
    assert_eq!(traj.time_law().knots(), &knots[..]);
    assert_eq!(traj.duration(), 1.5);
    let mut bad = knots;
    bad[2].s *= 1.01;
    assert!(Trajectory::from_segments(robot, path, bad).is_err());
}

#[test]
fn from_profile_rejects_a_stalling_profile() {
    let path = Arc::new(load_path("ur5e_short"));
    let p = Profile {
        s: vec![0.0, path.s_end() / 2.0, path.s_end()],
        x: vec![0.0, 0.0, 0.0],
        u: vec![0.0, 0.0],
    };
    let e = Trajectory::from_profile(ur5e(), path, &p).unwrap_err();
    assert!(matches!(e, Error::Infeasible { grid_point: 0, .. }), "{e}");
}

#[test]
fn trajectory_is_shared_across_threads() {
    let path = Arc::new(load_path("ur5e_pick"));
    let traj = Arc::new(
        Trajectory::from_profile(
            ur5e(),
            path.clone(),
            &bang_bang_profile(path.s_end(), 1.0, 51),
        )
        .unwrap(),
    );
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let traj = traj.clone();
            std::thread::spawn(move || {
                let mut q = [0.0; 6];
                traj.sample(0.1 * k as f64, Some(&mut q), None, None, None);
                q
            })
        })
        .collect();
    for (k, h) in handles.into_iter().enumerate() {
        let mut q = [0.0; 6];
        traj.sample(0.1 * k as f64, Some(&mut q), None, None, None);
        assert_eq!(h.join().unwrap(), q);
    }
}

#[test]
fn planned_trajectory_meets_torque_limits_at_its_knots() {
    let robot = ur5e();
    let path = Arc::new(load_path("ur5e_pick"));
    let traj = tpj_core::plan(&robot, &path, &tpj_core::PlanOptions::default()).unwrap();
    assert!(traj.duration() > 0.0 && traj.timing().total > 0.0);
    let effort: Vec<f64> = robot.limits().iter().map(|l| l.effort).collect();
    let mut tau = [0.0; 6];
    let mut saturated = 0;
    // At a knot the state is (s_i, sqrt(x_i), u_i), exactly what the planner constrained.
    for k in traj.time_law().knots() {
        traj.torque(k.t, &mut tau);
        for j in 0..6 {
            assert!(
                tau[j].abs() <= effort[j] * (1.0 + 1e-6),
                "joint {j} at t={}: {}",
                k.t,
                tau[j]
            );
            if tau[j].abs() > 0.99 * effort[j] {
                saturated += 1;
            }
        }
    }
    assert!(saturated > 0, "a time-optimal plan saturates some torque");
    // Starts and ends on the first and last waypoints, at rest.
    let (mut q0, mut q1, mut qd) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    traj.sample(0.0, Some(&mut q0), None, None, None);
    traj.sample(traj.duration(), Some(&mut q1), Some(&mut qd), None, None);
    let (mut w0, mut w1) = ([0.0; 6], [0.0; 6]);
    path.eval(path.s_start(), Some(&mut w0), None, None, None);
    path.eval(path.s_end(), Some(&mut w1), None, None, None);
    assert_eq!((q0, q1), (w0, w1));
    assert!(qd.iter().all(|v| v.abs() < 1e-9));
}

/// `knots` with s and its time derivatives scaled so that the law ends at `s_end`.
fn stretched(knots: Vec<Knot>, s_end: f64) -> Vec<Knot> {
    let scale = s_end / knots.last().unwrap().s;
    knots
        .into_iter()
        .map(|k| Knot {
            s: k.s * scale,
            sd: k.sd * scale,
            sdd: k.sdd * scale,
            sddd: k.sddd * scale,
            ..k
        })
        .collect()
}

/// `time_at` inverts s(t): the closed form sqrt(2 s / u) under constant acceleration, and
/// t(s(t)) = t on a bang-bang law (both halves, across the knots); outside the domain it
/// clamps, and on a segment where the path rests the earliest time is taken.
#[test]
fn time_at_is_the_inverse_of_s_of_t() {
    let (len, u) = (2.5, 3.0);
    let law = TimeLaw::from_profile(&constant_u_profile(len, u, 101)).unwrap();
    for i in 0..=400 {
        let s = len * i as f64 / 400.0;
        let (t, clamped) = law.time_at(s);
        assert!(!clamped);
        let exact = (2.0 * s / u).sqrt();
        assert!((t - exact).abs() < 1e-12, "s = {s}: t = {t}, exact {exact}");
    }
    let law = TimeLaw::from_profile(&bang_bang_profile(1.2, 0.8, 201)).unwrap();
    for i in 0..=997 {
        let t = law.duration() * i as f64 / 997.0;
        let s = law.state(t).0.s;
        let (back, clamped) = law.time_at(s);
        assert!(!clamped);
        assert!(
            (law.state(back).0.s - s).abs() < 1e-12,
            "t = {t}: s(t(s)) off"
        );
        // Where sd > 0 the time itself comes back.
        if law.state(t).0.sd > 1e-3 {
            assert!((back - t).abs() < 1e-9, "t = {t}: back {back}");
        }
    }
    assert_eq!(law.time_at(-1.0), (0.0, true));
    assert_eq!(law.time_at(f64::NAN), (0.0, true));
    assert_eq!(law.time_at(5.0), (law.duration(), true));
    // The path reaches its end within rounding of T (s(t) is flat there: sd -> 0).
    let (t_end, clamped) = law.time_at(1.2);
    assert!(!clamped && (t_end - law.duration()).abs() < 1e-6, "{t_end}");
    // A rest in the middle: s stays 1 on [1, 2]; the earliest time is 1.
    let knot = |t, s, sd, sdd, sddd| Knot {
        t,
        s,
        sd,
        sdd,
        sddd,
    };
    let knots = vec![
        knot(0.0, 0.0, 1.5, 0.0, -3.0),
        knot(1.0, 1.0, 0.0, 0.0, 0.0),
        knot(2.0, 1.0, 0.0, 0.0, 6.0),
        knot(3.0, 2.0, 3.0, 6.0, 0.0),
    ];
    let law = TimeLaw::from_knots(knots).unwrap();
    let (t, clamped) = law.time_at(1.0);
    assert!(!clamped && (t - 1.0).abs() < 1e-6, "{t}");
    let (t, _) = law.time_at(1.0 + 1e-6);
    assert!(t > 2.0 && t < 2.02, "{t}");
}
