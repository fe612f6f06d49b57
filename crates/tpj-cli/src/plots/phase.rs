//! Path velocity over the path (the paper's Figs. 1 and 3): the maximum velocity curves,
//! the torque-only baseline split into its alpha and beta arcs, and the jerk-limited
//! profile with the windows where its target was dented.

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;
use tpj_core::LimitKind;
use tpj_core::jerk::Dent;
use tpj_core::jerk::Guide;
use tpj_core::plan::PlanDetails;
use tpj_core::topp::{accel_bounds, max_velocity_curve};

use super::figure::{Figure, Panel};

/// Which bound the baseline follows on a grid segment (its alpha or beta arcs).
#[derive(Clone, Copy, PartialEq)]
enum Follows {
    /// The largest admissible acceleration.
    Alpha,
    /// The least admissible acceleration (largest deceleration).
    Beta,
    /// The joint velocity limit (within [`ON_LIMIT`]), at both ends of the segment.
    Velocity,
}

impl Follows {
    fn style(self) -> (RGBColor, &'static str) {
        match self {
            Follows::Alpha => (
                RGBColor(31, 119, 180),
                "torque-only: α arcs (max. acceleration)",
            ),
            Follows::Beta => (
                RGBColor(148, 103, 189),
                "torque-only: β arcs (max. deceleration)",
            ),
            Follows::Velocity => (RGBColor(44, 160, 44), "torque-only: on the velocity limit"),
        }
    }
}

/// Relative distance in x = sdot^2 below the velocity limit that counts as on it (the
/// passes keep the baseline slightly below it, by the limits between grid points).
const ON_LIMIT: f64 = 1e-2;

/// The arc of each grid segment of the torque-only plan's baseline: on the velocity limit
/// where both ends are, else alpha or beta, whichever of the two bounds at the segment's
/// start its acceleration is nearer.
fn follows(torque: &PlanDetails) -> Vec<Follows> {
    let (pc, profile) = (&torque.constraints, &torque.baseline);
    let on_limit = |i: usize| profile.x[i] >= (1.0 - ON_LIMIT) * pc.x_max(i);
    (0..profile.u.len())
        .map(|i| {
            if on_limit(i) && on_limit(i + 1) {
                return Follows::Velocity;
            }
            let (beta, alpha) = accel_bounds(pc, i, profile.x[i]);
            let u = profile.u[i];
            if alpha - u <= u - beta {
                Follows::Alpha
            } else {
                Follows::Beta
            }
        })
        .collect()
}

/// (s, sdot) at the knots of a plan's trajectory.
fn profile_of(plan: &PlanDetails) -> Vec<(f64, f64)> {
    let knots = plan.trajectory.time_law().knots();
    knots.iter().map(|k| (k.s, k.sd)).collect()
}

/// sdot of `profile` (points sorted by s) at `s`, linear between its points.
fn at(profile: &[(f64, f64)], s: f64) -> f64 {
    let k = profile
        .partition_point(|p| p.0 < s)
        .clamp(1, profile.len() - 1);
    let ((s0, v0), (s1, v1)) = (profile[k - 1], profile[k]);
    if s1 > s0 {
        v0 + (s - s0) / (s1 - s0) * (v1 - v0)
    } else {
        v1
    }
}

/// The union of the dent windows [center - width, center + width], sorted.
fn dent_windows(dents: &[Dent], s_range: (f64, f64)) -> Vec<(f64, f64)> {
    let mut windows: Vec<(f64, f64)> = dents
        .iter()
        .map(|d| {
            let lo = (d.center - d.width).max(s_range.0);
            (lo, (d.center + d.width).min(s_range.1))
        })
        .collect();
    windows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut union: Vec<(f64, f64)> = Vec::new();
    for (lo, hi) in windows {
        match union.last_mut() {
            Some(last) if lo <= last.1 => last.1 = last.1.max(hi),
            _ => union.push((lo, hi)),
        }
    }
    union
}

/// The figure `path_velocity` of the three plans (the same path and limits).
#[expect(
    clippy::too_many_lines,
    reason = "one figure's series, axes and legend"
)]
pub fn figure(torque: &PlanDetails, jerk: &PlanDetails, convex: &PlanDetails) -> Figure {
    let pc = &torque.constraints;
    let s = pc.grid();
    let sqrt = |x: f64| x.max(0.0).sqrt();
    let baseline: Vec<(f64, f64)> = s
        .iter()
        .zip(&torque.baseline.x)
        .map(|(&s, &x)| (s, sqrt(x)))
        .collect();
    let (jerk_profile, convex_profile) = (profile_of(jerk), profile_of(convex));
    let top = baseline
        .iter()
        .chain(&jerk_profile)
        .chain(&convex_profile)
        .fold(0.0_f64, |m, p| m.max(p.1));
    let s_range = (s[0], s[s.len() - 1]);
    let dents = jerk.refinement.as_ref().map_or(&[][..], |r| &r.dents[..]);
    let guide = match jerk
        .refinement
        .as_ref()
        .map_or(Guide::Baseline, |r| r.guide)
    {
        Guide::Baseline => "the baseline itself".to_string(),
        Guide::CoarseConvex { .. } => "the convex reference on a coarse grid".to_string(),
    };
    let mut panel = Panel::new(
        format!(
            "T: torque-only {:.4} s, jerk-limited {:.4} s ({} dents, guide: {guide}), \
             convex reference {:.4} s",
            torque.trajectory.duration(),
            jerk.trajectory.duration(),
            dents.len(),
            convex.trajectory.duration()
        ),
        "path position s (path units)",
        "path velocity ṡ (path units/s)",
        s_range,
        (0.0, 1.2 * top),
    );
    panel.legend = Some(SeriesLabelPosition::LowerMiddle);
    panel.bands = dent_windows(dents, s_range);
    panel.band_label = "jerk-limited: where its target is dented".into();
    panel.markers = dents
        .iter()
        .map(|d| (d.center, at(&jerk_profile, d.center)))
        .collect();
    panel.marker_label = "jerk-limited: dent centers".into();
    let curve =
        |x: &[f64]| -> Vec<(f64, f64)> { s.iter().zip(x).map(|(&s, &x)| (s, sqrt(x))).collect() };
    let velocity_limit: Vec<f64> = (0..s.len()).map(|i| pc.x_max(i)).collect();
    panel.add(
        &curve(&velocity_limit),
        RGBColor(60, 60, 60),
        2,
        Some("MVC: joint velocity limits"),
    );
    let accelerations = pc.rows().iter().any(|r| r.kind == LimitKind::Acceleration);
    let mvc_label = if accelerations {
        "MVC: torque and acceleration limits"
    } else {
        "MVC: torque limits"
    };
    panel.add(
        &curve(&max_velocity_curve(pc)),
        RGBColor(214, 39, 40),
        2,
        Some(mvc_label),
    );
    // One line per run of segments that follow the same bound.
    let follows = follows(torque);
    let mut labelled = Vec::new();
    let mut start = 0;
    for i in 1..=follows.len() {
        if i < follows.len() && follows[i] == follows[start] {
            continue;
        }
        let bound = follows[start];
        let (color, label) = bound.style();
        let label = (!labelled.contains(&bound)).then_some(label);
        labelled.push(bound);
        panel.add(&baseline[start..=i], color, 2, label);
        start = i;
    }
    panel.add(
        &convex_profile,
        RGBColor(150, 150, 150),
        2,
        Some("convex reference (tracked)"),
    );
    panel.add(
        &jerk_profile,
        RGBColor(255, 127, 14),
        2,
        Some("jerk-limited"),
    );
    Figure {
        name: "path_velocity",
        title:
            "Path velocity along the path: maximum velocity curves, torque-only and jerk-limited"
                .into(),
        size: (1600, 800),
        rows: 1,
        cols: 1,
        panels: vec![panel],
    }
}
