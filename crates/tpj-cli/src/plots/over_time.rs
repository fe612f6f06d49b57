//! Joint quantities over time, one row of panels per method: normalized torque and jerk
//! (the paper's Fig. 8) and velocity and acceleration (Fig. 7, here per joint).

use plotters::chart::SeriesLabelPosition;
use plotters::style::RGBColor;

use super::figure::{Figure, Panel};
use super::sampled::{Sampled, Series};

/// Joint colors, base to tip (repeated beyond seven joints).
const JOINT_COLORS: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];

/// One quantity of a column: its axis description, its series, whether it is a fraction
/// of a limit (then drawn with the limits +-1 and scaled per panel) or in physical units
/// (one scale for the whole column, so that the methods compare).
struct Column {
    name: &'static str,
    y_desc: &'static str,
    series: fn(&Sampled) -> &[Series],
    normalized: bool,
}

/// The largest |value| of every series of every method in a column.
fn peak(methods: &[(&str, &Sampled)], column: &Column) -> f64 {
    let all = methods.iter().flat_map(|(_, m)| (column.series)(m));
    all.flatten().fold(0.0_f64, |p, &(_, v)| p.max(v.abs()))
}

/// One row of panels per method, one column per quantity, all over `duration` s.
fn grid(
    name: &'static str,
    title: &str,
    methods: &[(&str, &Sampled)],
    duration: f64,
    columns: [Column; 2],
) -> Figure {
    let mut panels = Vec::new();
    for (row, (method, sampled)) in methods.iter().enumerate() {
        for column in &columns {
            let scale = if column.normalized {
                peak(&[(method, sampled)], column).max(1.0)
            } else {
                peak(methods, column)
            };
            let half = 1.08 * scale.max(f64::MIN_POSITIVE);
            let mut panel = Panel::new(
                format!("{method}: {}", column.name),
                "t (s)",
                column.y_desc,
                (0.0, duration),
                (-half, half),
            );
            panel.legend = (row == 0).then_some(SeriesLabelPosition::UpperRight);
            for (j, points) in (column.series)(sampled).iter().enumerate() {
                let label = (row == 0).then(|| format!("J{}", j + 1));
                let color = JOINT_COLORS[j % JOINT_COLORS.len()];
                panel.add(points, color, 1, label.as_deref());
            }
            if column.normalized {
                for limit in [1.0, -1.0] {
                    let label = (row == 0 && limit > 0.0).then_some("limit ±1");
                    panel.add(
                        &[(0.0, limit), (duration, limit)],
                        RGBColor(0, 0, 0),
                        1,
                        label,
                    );
                }
            }
            panels.push(panel);
        }
    }
    Figure {
        name,
        title: title.into(),
        size: (1600, 360 * methods.len() as u32 + 60),
        rows: methods.len(),
        cols: 2,
        panels,
    }
}

/// The figure `torque_jerk`: tau / tau_max and servo-rate jerk / jerk_max per joint.
pub fn torque_jerk(methods: &[(&str, &Sampled)], duration: f64) -> Figure {
    grid(
        "torque_jerk",
        "Normalized joint torque and jerk, sampled at the servo rate",
        methods,
        duration,
        [
            Column {
                name: "torque",
                y_desc: "τ / τ_max",
                series: |s| &s.torque,
                normalized: true,
            },
            Column {
                name: "servo-rate jerk",
                y_desc: "jerk / jerk_max",
                series: |s| &s.jerk,
                normalized: true,
            },
        ],
    )
}

/// The figure `velocity_acceleration`: joint velocity and acceleration per joint.
pub fn velocity_acceleration(methods: &[(&str, &Sampled)], duration: f64) -> Figure {
    grid(
        "velocity_acceleration",
        "Joint velocity and acceleration, sampled at the servo rate",
        methods,
        duration,
        [
            Column {
                name: "velocity",
                y_desc: "joint velocity (rad/s)",
                series: |s| &s.velocity,
                normalized: false,
            },
            Column {
                name: "acceleration",
                y_desc: "joint acceleration (rad/s²)",
                series: |s| &s.acceleration,
                normalized: false,
            },
        ],
    )
}
