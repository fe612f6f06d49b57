//! The planners on the robustness corpus (`tpj_corpus`): for every case the torque-only
//! plan, the jerk-limited plan and (with `--reference`) the converged convex reference,
//! each timed in the same run; every jerk-limited result sampled at 1 kHz (torque by RNEA,
//! analytic joint jerk) against its limits. Reports distributions per half (median, p95,
//! max), per path kind, the fallbacks taken (a uniform slow-down; guides beyond the
//! first, the coarse convex guide among them) and the worst cases, the dense polylines'
//! planning time against that of the sparse path through their corners, what RNEA at
//! every 1 kHz sample of the jerk-limited result costs against the torque-only plan (the
//! floor of any planner that verifies that way), and writes one CSV row per case.
//!
//!     cargo bench -p tpj-corpus --bench corpus                        # jerk vs torque
//!     cargo bench -p tpj-corpus --bench corpus -- --reference         # and the reference
//!     cargo bench -p tpj-corpus --bench corpus -- --half tuning --kind cubic-clamped
//!     cargo bench -p tpj-corpus --bench corpus -- --grid 500 --csv out.csv
//!     cargo bench -p tpj-corpus --bench corpus -- --half tuning --tune kappa=0.6 \
//!         --reference-csv full.csv    # one constant changed, against a saved reference
//!
//! `--tune NAME=VALUE` (repeatable) changes one field of the jerk method's
//! `tpj_core::jerk::Tuning`; `--reference-csv` takes the reference's results from the CSV
//! of an earlier `--reference` run instead of solving it again (the yardstick of a
//! study of the constants: the reference of the shipped ones).
//!
//! Timing: the torque-only plan is the median of 5 calls, the jerk-limited plan the
//! lower of 2 (1 above 2 s), the reference one call, RNEA at the jerk plan's samples the
//! median of 3, single-threaded, one case after the other.
//! Duration ratios are against the reference where it was run and converged, and against
//! the torque-only plan (the lower bound of every jerk-limited plan) always.

use std::sync::Arc;
use std::time::Instant;

use clap::Parser;
use tpj_core::Method;
use tpj_core::jerk::{GuideOutcome, Tuning};
use tpj_core::plan::plan_details;
use tpj_corpus::{Case, Corpus, Half, PathKind};

/// Relative excess over a limit that still counts as within it (rounding).
const LIMIT_TOL: f64 = 1e-6;
/// Sampling period of the limit checks, s.
const SERVO: f64 = 1e-3;

#[derive(Parser)]
struct Args {
    /// Also plan the convex reference (`TPJ_METHOD_JERK_CONVEX`); slow.
    #[arg(long)]
    reference: bool,
    /// Only this half: tuning or held-out.
    #[arg(long)]
    half: Option<String>,
    /// Only this path kind (e.g. cubic-clamped, dense-polyline).
    #[arg(long)]
    kind: Option<String>,
    /// Only this robot (e.g. ur5e, erd-xarm7).
    #[arg(long)]
    robot: Option<String>,
    /// Only cases on this many grid points.
    #[arg(long)]
    grid: Option<usize>,
    /// At most this many cases (after the filters).
    #[arg(long)]
    limit: Option<usize>,
    /// Where the per-case CSV goes (default: `corpus/results.csv` in the build's
    /// scratch directory under the workspace's target directory).
    #[arg(long, default_value = concat!(env!("CARGO_TARGET_TMPDIR"), "/corpus/results.csv"))]
    csv: std::path::PathBuf,
    /// Change one constant of the jerk method (`tpj_core::jerk::Tuning`), NAME=VALUE;
    /// repeatable.
    #[arg(long, value_name = "NAME=VALUE")]
    tune: Vec<String>,
    /// Take the reference's results from this CSV of an earlier `--reference` run.
    #[arg(long, conflicts_with = "reference")]
    reference_csv: Option<std::path::PathBuf>,
    /// `cargo bench` passes this; ignored.
    #[arg(long, hide = true)]
    bench: bool,
}

/// One method's result on one case.
#[derive(Debug, Clone, Default)]
struct Run {
    ok: bool,
    error: String,
    seconds: f64,
    duration: f64,
    /// Largest fraction of any limit (torque, velocity, jerk) at the 1 kHz samples.
    worst_fraction: f64,
}

/// The jerk-limited run with what the refinement did.
#[derive(Debug, Clone, Default)]
struct JerkRun {
    run: Run,
    guide: String,
    scale: f64,
    dents: usize,
    rounds: usize,
    /// Guides planned, the coarse convex guide's subproblems and its time (s).
    guides_tried: usize,
    /// Whether the first guide (the baseline) failed at full scale, and every guide
    /// planned with its outcome (`Guide=outcome`, `;`-separated).
    first_failed: bool,
    outcomes: String,
    convex_iterations: usize,
    convex_seconds: f64,
    /// Jerk chatter of the plan at 1 kHz ([`tpj_core::metrics::jerk_swings`]) per second
    /// of its duration.
    swings_per_second: f64,
    /// Wall time of RNEA alone at every 1 kHz sample of the plan, s (median of 3): what
    /// its verification cannot do without.
    rnea_seconds: f64,
}

struct Row<'a> {
    case: &'a Case,
    torque: Run,
    jerk: JerkRun,
    reference: Option<Run>,
    /// A dense polyline's jerk-limited plan of the sparse path through its corners
    /// ([`tpj_corpus::PathSpec::corners`]), timed as the dense one.
    sparse: Option<Run>,
}

/// Wall time of `f` and its result: the (lower) median of `runs` calls; a call over 2 s
/// runs once.
fn timed<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let started = Instant::now();
    let mut out = f();
    let first = started.elapsed().as_secs_f64();
    if first > 2.0 || runs <= 1 {
        return (first, out);
    }
    let mut times = vec![first];
    for _ in 1..runs {
        let t = Instant::now();
        out = f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    (times[(times.len() - 1) / 2], out)
}

/// Where a case's reference result comes from.
enum ReferenceSource {
    None,
    Solve,
    Saved(std::collections::HashMap<String, Run>),
}

/// The reference results of an earlier run's CSV, by case id.
fn saved_references(
    file: &std::path::Path,
) -> Result<std::collections::HashMap<String, Run>, String> {
    let mut reader =
        csv::Reader::from_path(file).map_err(|e| format!("{}: {e}", file.display()))?;
    let headers = reader.headers().map_err(|e| e.to_string())?.clone();
    let column = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("{}: no column {name}", file.display()))
    };
    let (id, ok, seconds, duration, worst) = (
        column("id")?,
        column("reference_ok")?,
        column("reference_s")?,
        column("reference_T")?,
        column("reference_worst")?,
    );
    let mut saved = std::collections::HashMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| e.to_string())?;
        let number = |i: usize| record[i].parse::<f64>().unwrap_or(f64::NAN);
        saved.insert(
            record[id].to_string(),
            Run {
                ok: &record[ok] == "true",
                error: String::new(),
                seconds: number(seconds),
                duration: number(duration),
                worst_fraction: number(worst),
            },
        );
    }
    Ok(saved)
}

fn run_case<'a>(
    corpus: &Corpus,
    case: &'a Case,
    reference: &ReferenceSource,
    tuning: &Tuning,
) -> Row<'a> {
    let robot = corpus.robot(case);
    let path = match case.path.build(robot.dof()) {
        Ok(p) => Arc::new(p),
        Err(e) => panic!("{}: the corpus path does not build: {e}", case.id),
    };
    let plan_on = |path: &Arc<tpj_core::Path>, method: Method, runs: usize| {
        let options = tpj_core::PlanOptions {
            jerk_tuning: tuning.clone(),
            ..case.options(method, robot.dof())
        };
        timed(runs, || plan_details(robot, path, &options))
    };
    let plan = |method: Method, runs: usize| plan_on(&path, method, runs);
    let finish =
        |seconds: f64, result: &tpj_core::Result<tpj_core::plan::PlanDetails>, jerk: bool| {
            match result {
                Ok(d) => {
                    let worst = case.worst_fraction(&d.trajectory, jerk, SERVO);
                    Run {
                        ok: true,
                        error: worst.clone().err().unwrap_or_default(),
                        seconds,
                        duration: d.trajectory.duration(),
                        worst_fraction: worst.unwrap_or(f64::NAN),
                    }
                }
                Err(e) => Run {
                    error: e.to_string(),
                    seconds,
                    ..Run::default()
                },
            }
        };
    let (t, r) = plan(Method::Torque, 5);
    let torque = finish(t, &r, false);
    let (t, r) = plan(Method::Jerk, 2);
    let mut jerk = JerkRun {
        run: finish(t, &r, true),
        ..JerkRun::default()
    };
    if let Ok(Some(stats)) = r.as_ref().map(|d| d.refinement.as_ref()) {
        jerk.guide = format!("{:?}", stats.guide);
        jerk.scale = stats.scale;
        jerk.dents = stats.dents.len();
        jerk.rounds = stats.rounds;
        jerk.guides_tried = stats.guide_runs.len();
        let failed = |o: &GuideOutcome| matches!(o, GuideOutcome::Failed { .. });
        jerk.first_failed = stats.guide_runs.first().is_some_and(|g| failed(&g.outcome));
        jerk.outcomes = stats
            .guide_runs
            .iter()
            .map(|g| {
                let outcome = match g.outcome {
                    GuideOutcome::Planned { .. } => "planned",
                    GuideOutcome::Behind => "behind",
                    GuideOutcome::Failed { .. } => "failed",
                };
                format!("{:?}@{}={outcome}", g.guide, g.scale)
            })
            .collect::<Vec<_>>()
            .join(";");
        jerk.convex_iterations = stats.convex_iterations;
        jerk.convex_seconds = stats.convex_seconds;
    }
    jerk.rnea_seconds = r
        .as_ref()
        .map_or(f64::NAN, |d| rnea_at_servo_rate(robot, &d.trajectory));
    jerk.swings_per_second = r.as_ref().map_or(f64::NAN, |d| {
        let jerk_max = vec![tpj_corpus::JERK_MAX; robot.dof()];
        tpj_core::metrics::jerk_swings(&d.trajectory, &jerk_max, SERVO)
            .map_or(f64::NAN, |swings| swings as f64)
            / d.trajectory.duration()
    });
    let reference = match reference {
        ReferenceSource::None => None,
        ReferenceSource::Solve => {
            let (t, r) = plan(Method::JerkConvex, 1);
            Some(finish(t, &r, true))
        }
        ReferenceSource::Saved(saved) => saved.get(&case.id).cloned(),
    };
    let sparse = (case.kind == PathKind::DensePolyline)
        .then(|| case.path.corners(robot.dof()))
        .flatten()
        .map(|corners| {
            let corners = match corners.build(robot.dof()) {
                Ok(p) => Arc::new(p),
                Err(e) => panic!("{}: the path of its corners does not build: {e}", case.id),
            };
            let (t, r) = plan_on(&corners, Method::Jerk, 2);
            finish(t, &r, true)
        });
    Row {
        case,
        torque,
        jerk,
        reference,
        sparse,
    }
}

/// Wall time of RNEA (gravity and friction included, as the verification computes it) at
/// every 1 kHz sample of `trajectory`, s: the median of 3 timings over states sampled
/// beforehand.
fn rnea_at_servo_rate(robot: &tpj_core::Robot, trajectory: &tpj_core::Trajectory) -> f64 {
    let dof = robot.dof();
    let samples = (trajectory.duration() / SERVO).floor() as usize + 1;
    let mut states = vec![0.0; 3 * dof * samples];
    for (k, state) in states.chunks_exact_mut(3 * dof).enumerate() {
        let (q, rest) = state.split_at_mut(dof);
        let (qd, qdd) = rest.split_at_mut(dof);
        trajectory.sample(k as f64 * SERVO, Some(q), Some(qd), Some(qdd), None);
    }
    let mut tau = vec![0.0; dof];
    timed(3, || {
        for state in states.chunks_exact(3 * dof) {
            let (q, rest) = state.split_at(dof);
            let (qd, qdd) = rest.split_at(dof);
            robot.inverse_dynamics(q, qd, qdd, &mut tau);
            std::hint::black_box(&tau);
        }
    })
    .0
}

/// (median, p95, max) of `v` (NaN for none).
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.95), v[v.len() - 1])
}

fn fmt3((m, p, x): (f64, f64, f64), digits: usize) -> String {
    format!("{m:.digits$} / {p:.digits$} / {x:.digits$}")
}

/// Duration of the jerk-limited plan over the converged reference's (NaN where either
/// failed or the reference was not run).
fn over_reference(r: &Row) -> f64 {
    match &r.reference {
        Some(c) if c.ok && r.jerk.run.ok => r.jerk.run.duration / c.duration,
        _ => f64::NAN,
    }
}

fn summary(title: &str, rows: &[&Row]) {
    let planned: Vec<&&Row> = rows
        .iter()
        .filter(|r| r.jerk.run.ok && r.torque.ok)
        .collect();
    let failed = rows.len() - planned.len();
    let violations = planned
        .iter()
        .filter(|r| {
            r.jerk.run.worst_fraction.is_nan() || r.jerk.run.worst_fraction > 1.0 + LIMIT_TOL
        })
        .count();
    let slowed = planned.iter().filter(|r| r.jerk.scale < 1.0).count();
    // The portfolio reached: plans that needed guides beyond the first, and the coarse
    // convex guide among them.
    let more_guides = planned.iter().filter(|r| r.jerk.guides_tried > 1).count();
    let first_failed = planned.iter().filter(|r| r.jerk.first_failed).count();
    let convex_guide = planned
        .iter()
        .filter(|r| r.jerk.convex_iterations > 0)
        .count();
    let time_ratio = spread(
        planned
            .iter()
            .map(|r| r.jerk.run.seconds / r.torque.seconds)
            .collect(),
    );
    let over_torque = spread(
        planned
            .iter()
            .map(|r| r.jerk.run.duration / r.torque.duration)
            .collect(),
    );
    let over_ref = spread(planned.iter().map(|r| over_reference(r)).collect());
    let jerk_ms = spread(planned.iter().map(|r| r.jerk.run.seconds * 1e3).collect());
    let swings = spread(planned.iter().map(|r| r.jerk.swings_per_second).collect());
    // A reference slower than the jerk-limited plan has not converged to the optimum.
    let reference_behind = planned
        .iter()
        .filter(|r| over_reference(r) < 1.0 - 1e-4)
        .count();
    println!(
        "| {title} | {} | {failed} | {violations} | {slowed} | {first_failed} | {more_guides} | {convex_guide} | {reference_behind} | {} | {} | {} | {} | {} |",
        rows.len(),
        fmt3(jerk_ms, 1),
        fmt3(time_ratio, 1),
        fmt3(over_torque, 3),
        fmt3(over_ref, 4),
        fmt3(swings, 1),
    );
}

fn table_header(first: &str) {
    println!(
        "| {first} | cases | failed | over a limit | slowed down | baseline failed | more guides | \
         coarse convex | reference behind | jerk plan, ms | time / torque-only | T / torque-only T | \
         T / reference T | jerk swings / s |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
}

fn write_csv(path: &std::path::Path, rows: &[Row]) -> Result<(), csv::Error> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut f = csv::Writer::from_path(path)?;
    f.write_record([
        "id",
        "half",
        "kind",
        "robot",
        "grid",
        "torque_ok",
        "torque_s",
        "torque_T",
        "jerk_ok",
        "jerk_s",
        "jerk_T",
        "jerk_worst",
        "jerk_swings_per_s",
        "guide",
        "scale",
        "dents",
        "rounds",
        "guides_tried",
        "baseline_failed",
        "guide_outcomes",
        "convex_iterations",
        "convex_s",
        "jerk_rnea_s",
        "reference_ok",
        "reference_s",
        "reference_T",
        "reference_worst",
        "sparse_s",
        "sparse_T",
        "error",
    ])?;
    for r in rows {
        let c = r.case;
        let reference = r.reference.clone().unwrap_or_default();
        let robot = c.id.split('/').next().unwrap_or("");
        let errors = [&r.torque.error, &r.jerk.run.error, &reference.error]
            .iter()
            .filter(|e| !e.is_empty())
            .map(|e| e.as_str())
            .collect::<Vec<_>>()
            .join("; ");
        f.write_record([
            c.id.clone(),
            c.half.name().to_string(),
            c.kind.name().to_string(),
            robot.to_string(),
            c.grid_points.to_string(),
            r.torque.ok.to_string(),
            format!("{:.6e}", r.torque.seconds),
            format!("{:.6}", r.torque.duration),
            r.jerk.run.ok.to_string(),
            format!("{:.6e}", r.jerk.run.seconds),
            format!("{:.6}", r.jerk.run.duration),
            format!("{:.7}", r.jerk.run.worst_fraction),
            format!("{:.3}", r.jerk.swings_per_second),
            r.jerk.guide.clone(),
            r.jerk.scale.to_string(),
            r.jerk.dents.to_string(),
            r.jerk.rounds.to_string(),
            r.jerk.guides_tried.to_string(),
            r.jerk.first_failed.to_string(),
            r.jerk.outcomes.clone(),
            r.jerk.convex_iterations.to_string(),
            format!("{:.6e}", r.jerk.convex_seconds),
            format!("{:.6e}", r.jerk.rnea_seconds),
            reference.ok.to_string(),
            format!("{:.6e}", reference.seconds),
            format!("{:.6}", reference.duration),
            format!("{:.7}", reference.worst_fraction),
            r.sparse
                .as_ref()
                .map_or(String::new(), |s| format!("{:.6e}", s.seconds)),
            r.sparse
                .as_ref()
                .map_or(String::new(), |s| format!("{:.6}", s.duration)),
            errors,
        ])?;
    }
    f.flush()?;
    Ok(())
}

/// One line per case on stderr while the bench runs.
fn progress(i: usize, n: usize, row: &Row) {
    let case = row.case;
    eprintln!(
        "[{}/{}] {} N={}: torque {:.2} ms, jerk {:.1} ms (T {:.4} s / {:.4} s, worst {:.6}, {}{}){}",
        i + 1,
        n,
        case.id,
        case.grid_points,
        row.torque.seconds * 1e3,
        row.jerk.run.seconds * 1e3,
        row.jerk.run.duration,
        row.torque.duration,
        row.jerk.run.worst_fraction,
        row.jerk.guide,
        if row.jerk.scale < 1.0 {
            format!(", SLOWED DOWN x{}", row.jerk.scale)
        } else {
            String::new()
        },
        match &row.reference {
            Some(r) => format!(
                ", reference {:.1} ms T {:.4} s",
                r.seconds * 1e3,
                r.duration
            ),
            None => String::new(),
        }
    );
    if !row.jerk.run.error.is_empty() {
        eprintln!("    {}", row.jerk.run.error);
    }
}

fn main() {
    let args = Args::parse();
    let corpus = Corpus::generate().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let chosen: Vec<&Case> = corpus
        .cases
        .iter()
        .filter(|c| args.half.as_deref().is_none_or(|h| h == c.half.name()))
        .filter(|c| args.kind.as_deref().is_none_or(|k| k == c.kind.name()))
        .filter(|c| {
            args.robot
                .as_deref()
                .is_none_or(|r| r == corpus.robots[c.robot].0.name)
        })
        .filter(|c| args.grid.is_none_or(|g| g == c.grid_points))
        .take(args.limit.unwrap_or(usize::MAX))
        .collect();
    let mut tuning = Tuning::DEFAULT;
    for setting in &args.tune {
        let applied = setting
            .split_once('=')
            .ok_or_else(|| format!("--tune {setting}: expected NAME=VALUE"))
            .and_then(|(name, value)| tuning.set(name, value));
        if let Err(e) = applied {
            eprintln!("{e}");
            std::process::exit(2)
        }
    }
    let reference = match (&args.reference_csv, args.reference) {
        (Some(file), _) => ReferenceSource::Saved(saved_references(file).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        })),
        (None, true) => ReferenceSource::Solve,
        (None, false) => ReferenceSource::None,
    };
    let started = Instant::now();
    let mut rows = Vec::new();
    for (i, case) in chosen.iter().enumerate() {
        let row = run_case(&corpus, case, &reference, &tuning);
        progress(i, chosen.len(), &row);
        rows.push(row);
    }
    if let Err(e) = write_csv(&args.csv, &rows) {
        eprintln!("{}: {e}", args.csv.display());
    }

    report(&rows, started.elapsed().as_secs_f64(), &args.tune);
}

/// Per half, the dense polylines' jerk-limited planning time over that of the sparse
/// path through their corners (same robot, grid and limits), and their durations'
/// ratio.
fn dense_against_sparse(rows: &[Row]) {
    let pairs: Vec<(&Row, &Run)> = rows
        .iter()
        .filter_map(|r| r.sparse.as_ref().map(|s| (r, s)))
        .filter(|(r, s)| r.jerk.run.ok && s.ok)
        .collect();
    if pairs.is_empty() {
        return;
    }
    println!("\ndense polylines against the path through their corners (jerk method):\n");
    println!(
        "| half | cases | dense, ms | corners, ms | time dense / corners | T dense / T corners |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    for half in [Half::Tuning, Half::HeldOut] {
        let of: Vec<&(&Row, &Run)> = pairs.iter().filter(|(r, _)| r.case.half == half).collect();
        if of.is_empty() {
            continue;
        }
        let column =
            |f: &dyn Fn(&Row, &Run) -> f64| spread(of.iter().map(|(r, s)| f(r, s)).collect());
        println!(
            "| {} | {} | {} | {} | {} | {} |",
            half.name(),
            of.len(),
            fmt3(column(&|r, _| r.jerk.run.seconds * 1e3), 1),
            fmt3(column(&|_, s| s.seconds * 1e3), 1),
            fmt3(column(&|r, s| r.jerk.run.seconds / s.seconds), 1),
            fmt3(column(&|r, s| r.jerk.run.duration / s.duration), 3),
        );
    }
}

/// The largest planning time over the torque-only plan that the jerk method aims at.
const MAX_TIME_RATIO: f64 = 20.0;

/// Per half, RNEA at every 1 kHz sample of the jerk-limited plan over the torque-only
/// plan, and the cases where that alone is above [`MAX_TIME_RATIO`].
fn verification_floor(rows: &[Row]) {
    println!(
        "\nRNEA at every 1 kHz sample of the jerk-limited plan (what its verification cannot do \
         without) against the torque-only plan:\n"
    );
    println!(
        "| half | cases | RNEA at 1 kHz, ms | over the torque-only plan | above {MAX_TIME_RATIO}x |"
    );
    println!("|---|---:|---:|---:|---:|");
    for half in [Half::Tuning, Half::HeldOut] {
        let of: Vec<&Row> = rows
            .iter()
            .filter(|r| r.case.half == half && r.jerk.run.ok && r.torque.ok)
            .collect();
        if of.is_empty() {
            continue;
        }
        let ratio = |r: &Row| r.jerk.rnea_seconds / r.torque.seconds;
        println!(
            "| {} | {} | {} | {} | {} |",
            half.name(),
            of.len(),
            fmt3(
                spread(of.iter().map(|r| r.jerk.rnea_seconds * 1e3).collect()),
                2
            ),
            fmt3(spread(of.iter().map(|r| ratio(r)).collect()), 1),
            of.iter().filter(|r| ratio(r) > MAX_TIME_RATIO).count(),
        );
    }
}

/// The tables on stdout: per half, per path kind, per grid size, and the worst cases.
fn report(rows: &[Row], seconds: f64, tune: &[String]) {
    let (today, machine) = tpj_corpus::run_stamp();
    let tuned = if tune.is_empty() {
        String::new()
    } else {
        format!("; tuning changed: {}", tune.join(" "))
    };
    println!(
        "corpus: {} cases in {:.0} s on {today}, {machine}{tuned}",
        rows.len(),
        seconds,
    );
    println!("median / p95 / max over the cases; times in one run, single-threaded\n");
    table_header("half");
    for half in [Half::Tuning, Half::HeldOut] {
        let of: Vec<&Row> = rows.iter().filter(|r| r.case.half == half).collect();
        if !of.is_empty() {
            summary(half.name(), &of);
        }
    }
    println!();
    table_header("path kind (both halves)");
    for kind in PathKind::ALL {
        let of: Vec<&Row> = rows.iter().filter(|r| r.case.kind == kind).collect();
        if !of.is_empty() {
            summary(kind.name(), &of);
        }
    }
    println!();
    table_header("grid points (both halves)");
    for grid in [100, 500, 2000] {
        let of: Vec<&Row> = rows.iter().filter(|r| r.case.grid_points == grid).collect();
        if !of.is_empty() {
            summary(&grid.to_string(), &of);
        }
    }
    dense_against_sparse(rows);
    verification_floor(rows);
    let mut worst: Vec<&Row> = rows.iter().collect();
    worst.sort_by(|a, b| {
        let key = |r: &Row| {
            let over = over_reference(r);
            if over.is_finite() {
                over
            } else {
                r.jerk.run.duration / r.torque.duration
            }
        };
        key(b).total_cmp(&key(a))
    });
    println!("\nworst 10 by T / reference T (else T / torque-only T):\n");
    println!(
        "| case | N | jerk plan, ms | T, s | torque-only T, s | reference T, s | guide | dents |"
    );
    println!("|---|---:|---:|---:|---:|---:|---|---:|");
    for r in worst.iter().take(10) {
        println!(
            "| {} | {} | {:.1} | {:.4} | {:.4} | {} | {} | {} |",
            r.case.id,
            r.case.grid_points,
            r.jerk.run.seconds * 1e3,
            r.jerk.run.duration,
            r.torque.duration,
            r.reference
                .as_ref()
                .map_or("-".to_owned(), |c| format!("{:.4}", c.duration)),
            r.jerk.guide,
            r.jerk.dents
        );
    }
}
