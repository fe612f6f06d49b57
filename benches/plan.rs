//! Planning-time benchmark: `tpj_plan` (torque method) through the C ABI on the 6-axis
//! industrial arm along the Fig. 6-like path, at N = 100 ... 20000 grid points, with the
//! time split into path/dynamics coefficients and the TOPP passes.
//!
//!     cargo bench --bench plan
//!
//! Each figure is the median of repeated runs (at least 20, or 0.5 s per figure); the
//! last column, time per grid point, shows whether the growth is linear in N.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use tpj::constraints::PathConstraints;
use tpj::ffi::path::TpjPath;
use tpj::ffi::plan::{TpjPlanOptions, tpj_plan, tpj_plan_options_default};
use tpj::ffi::robot::TpjRobot;
use tpj::ffi::trajectory::{TpjTrajectory, tpj_trajectory_free};
use tpj::ffi::{TpjStatus, path::tpj_path_from_waypoints, robot::tpj_robot_load_urdf};
use tpj::{Path, PlanOptions, Robot, topp};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Median wall time of `f` in seconds.
fn median_seconds(mut f: impl FnMut()) -> f64 {
    f(); // warm-up
    let mut times = Vec::new();
    let started = Instant::now();
    while times.len() < 20 || (started.elapsed().as_secs_f64() < 0.5 && times.len() < 10_000) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

fn main() {
    let urdf = format!("{ROOT}/robots/industrial6.urdf");
    let csv = format!("{ROOT}/robots/paths/industrial6_fig6.csv");
    let robot =
        Arc::new(Robot::from_urdf_file(std::path::Path::new(&urdf), None, None).expect("robot"));
    let w = tpj::io::read_waypoints_csv(std::path::Path::new(&csv)).expect("waypoints");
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

    println!(
        "tpj_plan, torque method, industrial6 ({} joints), industrial6_fig6 ({} waypoints)",
        robot.dof(),
        w.n
    );
    println!();
    println!("| N | tpj_plan | coefficients | TOPP passes | per grid point | duration T |");
    println!("|---:|---:|---:|---:|---:|---:|");
    for n in [100usize, 500, 1000, 5000, 20000] {
        let coefficients = median_seconds(|| {
            black_box(PathConstraints::build(&robot, &path, &limits, n).expect("constraints"));
        });
        let pc = PathConstraints::build(&robot, &path, &limits, n).expect("constraints");
        let passes = median_seconds(|| {
            black_box(topp::reachability(&pc, 0.0, 0.0).expect("profile"));
        });
        let duration = topp::reachability(&pc, 0.0, 0.0)
            .expect("profile")
            .duration();
        let mut options = std::mem::MaybeUninit::<TpjPlanOptions>::uninit();
        // SAFETY: the default function fills the struct.
        let mut options = unsafe {
            tpj_plan_options_default(options.as_mut_ptr());
            options.assume_init()
        };
        options.grid_points = n as u32;
        let total = median_seconds(|| {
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
    // SAFETY: handles made above, freed once.
    unsafe {
        tpj::ffi::robot::tpj_robot_free(c_robot);
        tpj::ffi::path::tpj_path_free(c_path);
    }
}
