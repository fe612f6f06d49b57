//! The plots of `tpj compare --out DIR`, each written as `DIR/<name>.svg` and
//! `DIR/<name>.png`:
//!
//! - `path_velocity`: sdot over s, the maximum velocity curves, the torque-only baseline
//!   by alpha and beta arcs, the jerk-limited profile and its dented windows (Figs. 1, 3);
//! - `torque_jerk`: tau / tau_max and servo-rate jerk / jerk_max per joint over time,
//!   one row per method (Fig. 8);
//! - `velocity_acceleration`: joint velocity and acceleration over time (Fig. 7).
//!
//! Each line keeps at most [`figure::MAX_POINTS`] points. The copies under `docs/compare/`
//! come from `cargo run --release -- compare --out docs/compare`.

mod decimate;
mod figure;
mod font;
mod over_time;
mod phase;
mod sampled;

use std::path::{Path, PathBuf};

use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};
use tpj_core::Error;
use tpj_core::constraints::Limits;
use tpj_core::plan::PlanDetails;

use figure::Figure;
use sampled::Sampled;

/// The three plans of one comparison (same robot, path and limits) and how to sample
/// them.
pub struct Inputs<'a> {
    pub torque: &'a PlanDetails,
    pub jerk: &'a PlanDetails,
    pub convex: &'a PlanDetails,
    pub limits: &'a Limits,
    /// Joint jerk limits, rad/s^3.
    pub jerk_max: &'a [f64],
    /// Sampling period of the plots over time, s.
    pub dt: f64,
}

/// The figures of a comparison, the methods in the order of the paper's Fig. 8.
fn figures(inputs: &Inputs) -> Vec<Figure> {
    let plans = [
        ("torque-only (TOPP-RA)", inputs.torque),
        ("convex reference", inputs.convex),
        ("jerk-limited", inputs.jerk),
    ];
    let sampled: Vec<(&str, Sampled)> = plans
        .iter()
        .map(|&(name, plan)| {
            let s = Sampled::new(&plan.trajectory, inputs.limits, inputs.jerk_max, inputs.dt);
            (name, s)
        })
        .collect();
    let methods: Vec<(&str, &Sampled)> = sampled.iter().map(|(n, s)| (*n, s)).collect();
    let duration = plans
        .iter()
        .map(|(_, p)| p.trajectory.duration())
        .fold(0.0, f64::max);
    vec![
        phase::figure(inputs.torque, inputs.jerk, inputs.convex),
        over_time::torque_jerk(&methods, duration),
        over_time::velocity_acceleration(&methods, duration),
    ]
}

/// An error of drawing or writing `file`.
fn plot_error(file: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: file.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Writes every figure into `dir` (created if missing) as SVG and PNG; returns the files.
pub fn write(dir: &Path, inputs: &Inputs) -> Result<Vec<PathBuf>, Error> {
    font::register();
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.display().to_string(),
        source,
    })?;
    let mut files = Vec::new();
    for figure in figures(inputs) {
        let svg = dir.join(format!("{}.svg", figure.name));
        figure
            .draw(&SVGBackend::new(&svg, figure.size).into_drawing_area())
            .map_err(|e| plot_error(&svg, e))?;
        let png = dir.join(format!("{}.png", figure.name));
        figure
            .draw(&BitMapBackend::new(&png, figure.size).into_drawing_area())
            .map_err(|e| plot_error(&png, e))?;
        files.extend([svg, png]);
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use tpj_core::{Method, Path as JointPath, PlanOptions, Robot};

    use super::{Inputs, figures, write};

    const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

    /// Width and height from the IHDR chunk of a PNG, or `None` if `bytes` is no PNG.
    fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
        let signature = b"\x89PNG\r\n\x1a\n";
        let ihdr = bytes.get(8..24)?;
        if !bytes.starts_with(signature) || &ihdr[4..8] != b"IHDR" {
            return None;
        }
        let word = |k: usize| u32::from_be_bytes(ihdr[k..k + 4].try_into().unwrap());
        Some((word(8), word(12)))
    }

    #[test]
    fn compare_plots_are_written_as_svg_and_png() {
        let urdf = std::path::Path::new(ROOT).join("robots/industrial6.urdf");
        let robot = Arc::new(Robot::from_urdf_file(&urdf, None, None).unwrap());
        let csv = std::path::Path::new(ROOT).join("robots/paths/industrial6_short.csv");
        let w = tpj_core::io::read_waypoints_csv(&csv).unwrap();
        let path = Arc::new(JointPath::from_waypoints(&w.values, w.n, w.dof).unwrap());
        let jerk_max = vec![250.0; robot.dof()];
        let plan = |method| {
            let options = PlanOptions {
                method,
                grid_points: 100,
                jerk_max: Some(jerk_max.clone()),
                ..PlanOptions::default()
            };
            tpj_core::plan::plan_details(&robot, &path, &options).unwrap()
        };
        let (torque, jerk, convex) = (
            plan(Method::Torque),
            plan(Method::Jerk),
            plan(Method::JerkConvex),
        );
        let limits = PlanOptions::default().limits(&robot).unwrap();
        let inputs = Inputs {
            torque: &torque,
            jerk: &jerk,
            convex: &convex,
            limits: &limits,
            jerk_max: &jerk_max,
            dt: 1e-3,
        };
        let dir = std::env::temp_dir().join(format!("tpj-plots-{}", std::process::id()));
        let files = write(&dir, &inputs).unwrap();
        let expected = figures(&inputs);
        assert_eq!(files.len(), 2 * expected.len());
        for figure in &expected {
            let svg = std::fs::read_to_string(dir.join(format!("{}.svg", figure.name))).unwrap();
            let doc = roxmltree::Document::parse(&svg).unwrap();
            let root = doc.root_element();
            assert_eq!(root.tag_name().name(), "svg");
            let (w, h) = figure.size;
            assert_eq!(root.attribute("width"), Some(w.to_string().as_str()));
            assert_eq!(root.attribute("height"), Some(h.to_string().as_str()));
            // Data lines have more than two points (grid, axes, legend keys and limit lines
            // have two), and none has more than MAX_POINTS.
            let point_counts: Vec<usize> = root
                .descendants()
                .filter(|n| n.has_tag_name("polyline"))
                .map(|n| n.attribute("points").unwrap().split_whitespace().count())
                .filter(|&k| k > 2)
                .collect();
            let lines = figure.panels.iter().flat_map(|p| &p.lines);
            let data_lines = lines.clone().filter(|l| l.points.len() > 2).count();
            assert_eq!(point_counts.len(), data_lines, "{}", figure.name);
            assert!(point_counts.iter().all(|&k| k <= super::figure::MAX_POINTS));
            let texts: Vec<&str> = root
                .descendants()
                .filter_map(|n| n.text())
                .map(str::trim)
                .collect();
            for label in lines.filter_map(|l| l.label.as_deref()) {
                assert!(
                    texts.contains(&label),
                    "{}: no legend entry {label}",
                    figure.name
                );
            }
            for panel in &figure.panels {
                assert!(texts.contains(&panel.title.as_str()), "{}", panel.title);
            }
            let png = std::fs::read(dir.join(format!("{}.png", figure.name))).unwrap();
            assert_eq!(png_size(&png), Some(figure.size), "{}", figure.name);
            assert!(png.len() > 20_000, "{}: {} bytes", figure.name, png.len());
        }
        let [speed, torque_jerk, velocity] = &expected[..] else {
            panic!("three figures")
        };
        // Every joint of every method in every panel over time; at least the two maximum
        // velocity curves, the baseline, the convex and the jerk-limited profile over s.
        for figure in [torque_jerk, velocity] {
            assert_eq!(figure.panels.len(), 3 * 2);
            for panel in &figure.panels {
                let joints = panel.lines.iter().filter(|l| l.points.len() > 2).count();
                assert_eq!(joints, robot.dof(), "{}", panel.title);
            }
        }
        assert!(speed.panels[0].lines.len() >= 5);
        let dents = jerk.refinement.as_ref().unwrap().dents.len();
        assert_eq!(speed.panels[0].markers.len(), dents);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
