//! Growth in N: the torque-only plan, the jerk-limited plan and the convex reference's
//! sequential programme alone, timed on the same corpus paths at N = 100 ... 100000 grid
//! points (the first tuning-half path of each of four kinds, on the UR5e), with the time
//! per grid point and the exponent of the growth between the first and the last size.
//!
//!     cargo bench -p tpj-corpus --bench growth
//!     cargo bench -p tpj-corpus --bench growth -- --kind dense-polyline --max-n 10000
//!
//! Each time is the lower median of 3 calls (1 above 2 s), single-threaded, in one run, so
//! the ratios between the methods and between the sizes are measured on the same machine
//! state. The reference stops at `--reference-max-n` (default 10000): it is the yardstick,
//! not a planner, and the 1e5-point programme takes minutes.

use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use tpj_core::Method;
use tpj_core::constraints::PathConstraints;
use tpj_core::jerk::convex;
use tpj_core::plan::plan_details;
use tpj_corpus::{Corpus, Half, JERK_MAX, PathKind};

#[derive(Parser)]
struct Args {
    /// Only this path kind.
    #[arg(long)]
    kind: Option<String>,
    /// Largest grid.
    #[arg(long, default_value_t = 100_000)]
    max_n: usize,
    /// Largest grid of the convex reference.
    #[arg(long, default_value_t = 10_000)]
    reference_max_n: usize,
    /// `cargo bench` passes this; ignored.
    #[arg(long, hide = true)]
    bench: bool,
}

const ROBOT: &str = "ur5e";
const KINDS: [PathKind; 4] = [
    PathKind::TwoWaypoint,
    PathKind::CubicClamped,
    PathKind::PickPlace,
    PathKind::DensePolyline,
];
const SIZES: [usize; 4] = [100, 1_000, 10_000, 100_000];

/// Seconds per call of `f` (lower median of 3; one call above 2 s) and its last result.
fn timed<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::new();
    let mut out;
    loop {
        let t = Instant::now();
        out = f();
        times.push(t.elapsed().as_secs_f64());
        if times.len() == 3 || times[0] > 2.0 {
            break;
        }
    }
    times.sort_by(f64::total_cmp);
    (times[(times.len() - 1) / 2], out)
}

fn main() {
    let args = Args::parse();
    let corpus = Corpus::generate().unwrap_or_else(|e| panic!("{e}"));
    let (date, machine) = tpj_corpus::run_stamp();
    println!(
        "growth in N on {date}, {machine}; {ROBOT}, {JERK_MAX} rad/s^3, times single-threaded in one run"
    );
    println!();
    println!(
        "| path | N | torque-only | jerk | jerk / torque-only | jerk per grid point | reference SCP | jerk T, s |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for kind in KINDS {
        if args.kind.as_deref().is_some_and(|k| k != kind.name()) {
            continue;
        }
        let case = corpus
            .cases
            .iter()
            .find(|c| {
                c.kind == kind && c.half == Half::Tuning && corpus.robots[c.robot].0.name == ROBOT
            })
            .expect("every robot has every kind in the tuning half");
        let robot = corpus.robot(case);
        let path = Arc::new(case.path.build(robot.dof()).expect("corpus paths build"));
        let mut first: Option<(usize, f64, f64)> = None;
        let mut last = (0, 0.0, 0.0);
        for n in SIZES.into_iter().filter(|&n| n <= args.max_n) {
            let mut options = case.options(Method::Torque, robot.dof());
            options.grid_points = n;
            let (torque, _) = timed(|| plan_details(robot, &path, &options).expect("torque plan"));
            options.method = Method::Jerk;
            let (jerk, result) = timed(|| plan_details(robot, &path, &options));
            let reference = (n <= args.reference_max_n).then(|| {
                let limits = options.limits(robot).expect("limits");
                let pc = PathConstraints::build(robot, &path, &limits, n).expect("constraints");
                let jerk_max = vec![JERK_MAX; robot.dof()];
                timed(|| convex::solve(&pc, &path, &jerk_max, 0.0, 0.0)).0
            });
            let ms = |s: f64| format!("{:.1} ms", s * 1e3);
            let t = result.as_ref().map_or_else(
                |e| format!("failed: {e}"),
                |d| format!("{:.4}", d.trajectory.duration()),
            );
            println!(
                "| {} | {n} | {} | {} | {:.1} | {:.2} µs | {} | {t} |",
                kind.name(),
                ms(torque),
                ms(jerk),
                jerk / torque,
                jerk / n as f64 * 1e6,
                reference.map_or("-".into(), ms),
            );
            first.get_or_insert((n, torque, jerk));
            last = (n, torque, jerk);
        }
        if let Some((n0, t0, j0)) = first
            && last.0 > n0
        {
            let decades = (last.0 as f64 / n0 as f64).log10();
            println!(
                "| {} | growth exponent {n0}..{} | {:.2} | {:.2} | | | | |",
                kind.name(),
                last.0,
                (last.1 / t0).log10() / decades,
                (last.2 / j0).log10() / decades,
            );
        }
    }
}
