//! Planning-time benchmark: `tpj_plan` through the C ABI on the 6-axis industrial arm
//! along the Fig. 6-like path, at N = 100 ... 20000 grid points: the torque method, with
//! the time split into path/dynamics coefficients and the TOPP passes, then the jerk
//! method (250 rad/s^3 on every joint) and its overhead over the torque method, measured
//! in the same run, beside the floor that its required parts set: the torque-limited
//! baseline it starts from (constraints and passes) plus what the verification computes
//! at every 1 kHz sample of its result at least (q, qd, qdd from the path, torque by
//! RNEA).
//!
//!     cargo bench --bench plan            # both tables
//!     cargo bench --bench plan -- torque  # only the torque method
//!     cargo bench --bench plan -- jerk    # only the jerk method
//!
//! Each figure is a median of repeated runs (at least 20 for the torque method, 5 for
//! the jerk method, or 0.1 s), the lowest of five such batches; time per grid point shows
//! whether the growth is linear in N.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use tpj::path::TpjPath;
use tpj::plan::{TpjPlanOptions, tpj_plan, tpj_plan_options_init};
use tpj::robot::TpjRobot;
use tpj::trajectory::{TpjTrajectory, tpj_trajectory_free};
use tpj::{TpjStatus, path::tpj_path_from_waypoints, robot::tpj_robot_load_urdf};
use tpj_core::constraints::PathConstraints;
use tpj_core::{Path, PlanOptions, Robot, topp};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Wall time of `f` in seconds: the median of at least `runs` runs (and 0.1 s), taken in
/// five batches, the lowest batch median reported. The machines this runs on are shared:
/// a batch that overlaps another job's burst reads high, and the quietest one is the
/// best estimate of what the code costs.
fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let mut times = Vec::new();
        let started = Instant::now();
        while times.len() < runs || (started.elapsed().as_secs_f64() < 0.1 && times.len() < 10_000)
        {
            let t = Instant::now();
            f();
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        best = best.min(times[times.len() / 2]);
    }
    best
}

fn main() {
    let only: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let run = |table: &str| only.as_deref().is_none_or(|o| o == table);
    let urdf = format!("{ROOT}/robots/industrial6.urdf");
    let csv = format!("{ROOT}/robots/paths/industrial6_fig6.csv");
    let robot =
        Arc::new(Robot::from_urdf_file(std::path::Path::new(&urdf), None, None).expect("robot"));
    let w = tpj_core::io::read_waypoints_csv(std::path::Path::new(&csv)).expect("waypoints");
    let path = Arc::new(Path::from_waypoints(&w.values, w.n, w.dof).expect("path"));
    let limits = PlanOptions::default().limits(&robot).expect("limits");

    // The same robot and path as C handles, for timing tpj_plan itself.
    let c_urdf = std::ffi::CString::new(urdf.clone()).unwrap();
    let mut c_robot: *mut TpjRobot = std::ptr::null_mut();
    let mut c_path: *mut TpjPath = std::ptr::null_mut();
    // SAFETY: valid strings, arrays and out-pointers.
    unsafe {
        assert_eq!(
            tpj_robot_load_urdf(
                c_urdf.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                &mut c_robot
            ),
            TpjStatus::TPJ_OK
        );
        assert_eq!(
            tpj_path_from_waypoints(w.values.as_ptr(), w.n, w.dof, &mut c_path),
            TpjStatus::TPJ_OK
        );
    }

    if run("torque") {
        torque_table(&robot, &path, &limits, c_robot, c_path, w.n);
    }
    if run("jerk") {
        jerk_table(&robot, &path, &limits, c_robot, c_path);
    }
    // SAFETY: handles made above, freed once.
    unsafe {
        tpj::robot::tpj_robot_free(c_robot);
        tpj::path::tpj_path_free(c_path);
    }
}

/// The torque-method table: tpj_plan, its coefficient and pass parts, per grid point.
fn torque_table(
    robot: &Robot,
    path: &Path,
    limits: &tpj_core::constraints::Limits,
    c_robot: *mut TpjRobot,
    c_path: *mut TpjPath,
    waypoints: usize,
) {
    println!(
        "tpj_plan, torque method, industrial6 ({} joints), industrial6_fig6 ({waypoints} waypoints)",
        robot.dof(),
    );
    println!();
    println!("| N | tpj_plan | coefficients | TOPP passes | per grid point | duration T |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for n in [100usize, 500, 1000, 5000, 20000] {
        let coefficients = median_seconds(20, || {
            black_box(PathConstraints::build(robot, path, limits, n).expect("constraints"));
        });
        let pc = PathConstraints::build(robot, path, limits, n).expect("constraints");
        let passes = median_seconds(20, || {
            black_box(topp::reachability(&pc, 0.0, 0.0).expect("profile"));
        });
        let duration = topp::reachability(&pc, 0.0, 0.0)
            .expect("profile")
            .duration();
        let mut options = std::mem::MaybeUninit::<TpjPlanOptions>::uninit();
        // SAFETY: the default function fills the struct.
        let mut options = unsafe {
            tpj_plan_options_init(options.as_mut_ptr(), std::mem::size_of::<TpjPlanOptions>());
            options.assume_init()
        };
        options.grid_points = n as u32;
        let total = median_seconds(20, || {
            let mut traj: *mut TpjTrajectory = std::ptr::null_mut();
            // SAFETY: live handles, filled options, writable out-pointer.
            unsafe {
                assert_eq!(
                    tpj_plan(c_robot, c_path, &options, &mut traj),
                    TpjStatus::TPJ_OK
                );
                tpj_trajectory_free(black_box(traj));
            }
        });
        let ms = |s: f64| format!("{:.3} ms", s * 1e3);
        println!(
            "| {n} | {} | {} | {} | {:.2} µs | {duration:.4} s |",
            ms(total),
            ms(coefficients),
            ms(passes),
            total / n as f64 * 1e6
        );
    }
    println!();
}

/// The jerk-method table: tpj_plan with 250 rad/s^3 per joint and its ratio to the
/// torque method, both measured here.
fn jerk_table(
    robot: &Arc<Robot>,
    path: &Arc<Path>,
    limits: &tpj_core::constraints::Limits,
    c_robot: *mut TpjRobot,
    c_path: *mut TpjPath,
) {
    let dof = robot.dof();
    println!("tpj_plan, jerk method (250 rad/s^3 per joint), same robot and path");
    println!();
    println!(
        "| N | tpj_plan | per grid point | over torque method | baseline | path + RNEA at every 1 kHz sample | floor | duration T |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
    let jerk = vec![250.0; dof];
    for n in [100usize, 500, 1000, 5000, 20000] {
        let mut options = std::mem::MaybeUninit::<TpjPlanOptions>::uninit();
        // SAFETY: the default function fills the struct.
        let mut options = unsafe {
            tpj_plan_options_init(options.as_mut_ptr(), std::mem::size_of::<TpjPlanOptions>());
            options.assume_init()
        };
        options.grid_points = n as u32;
        let plan_once = |options: &TpjPlanOptions| -> Result<f64, String> {
            let mut traj: *mut TpjTrajectory = std::ptr::null_mut();
            let mut duration = 0.0;
            // SAFETY: live handles, filled options, writable out-pointers and buffer.
            unsafe {
                if tpj_plan(c_robot, c_path, options, &mut traj) != TpjStatus::TPJ_OK {
                    let mut buffer = [0 as std::ffi::c_char; 512];
                    tpj::last_error::tpj_last_error(buffer.as_mut_ptr(), buffer.len());
                    let message = std::ffi::CStr::from_ptr(buffer.as_ptr());
                    return Err(message.to_string_lossy().into_owned());
                }
                tpj::trajectory::tpj_trajectory_duration(traj, &mut duration);
                tpj_trajectory_free(black_box(traj));
            }
            Ok(duration)
        };
        let torque = median_seconds(20, || {
            plan_once(&options).expect("torque plan");
        });
        options.method = tpj::plan::TPJ_METHOD_JERK;
        options.jerk_max = jerk.as_ptr();
        let duration = match plan_once(&options) {
            Ok(d) => d,
            Err(message) => {
                println!("| {n} | failed: {message} | | | | | | |");
                continue;
            }
        };
        let total = median_seconds(5, || {
            plan_once(&options).expect("jerk plan");
        });
        let baseline = median_seconds(20, || {
            let pc = PathConstraints::build(robot, path, limits, n).expect("constraints");
            black_box(topp::reachability(&pc, 0.0, 0.0).expect("profile"));
        });
        let (samples, rust_duration) = path_and_rnea_at_servo_samples(robot, path, n);
        assert_eq!(
            rust_duration, duration,
            "the Rust API plans what tpj_plan does"
        );
        println!(
            "| {n} | {:.1} ms | {:.2} µs | {:.0}x | {:.3} ms | {:.3} ms | {:.3} ms | {duration:.4} s |",
            total * 1e3,
            total / n as f64 * 1e6,
            total / torque,
            baseline * 1e3,
            samples * 1e3,
            (baseline + samples) * 1e3
        );
    }
}

/// What the verification of the jerk-limited trajectory on `n` grid points must compute at
/// every 1 kHz sample at least, timed with the path states (s, sdot, sddot) taken
/// beforehand: q, qd, qdd from the path, and the joint torque from them by RNEA, s. Also
/// returns the trajectory's duration.
fn path_and_rnea_at_servo_samples(robot: &Arc<Robot>, path: &Arc<Path>, n: usize) -> (f64, f64) {
    let options = PlanOptions {
        method: tpj_core::Method::Jerk,
        grid_points: n,
        jerk_max: Some(vec![250.0; robot.dof()]),
        ..Default::default()
    };
    let trajectory = tpj_core::plan(robot, path, &options).expect("jerk plan");
    let states: Vec<_> = tpj_core::metrics::servo_times(trajectory.duration(), 1e-3)
        .map(|t| trajectory.path_state(t).0)
        .collect();
    let dof = robot.dof();
    let (mut q, mut qd, mut qdd, mut tau) = (
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
        vec![0.0; dof],
    );
    let seconds = median_seconds(20, || {
        for state in &states {
            tpj_core::trajectory::joint_state(
                path,
                state,
                Some(&mut q),
                Some(&mut qd),
                Some(&mut qdd),
                None,
            );
            robot.inverse_dynamics(&q, &qd, &qdd, &mut tau);
            black_box(&tau);
        }
    });
    (seconds, trajectory.duration())
}
