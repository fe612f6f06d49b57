//! The robustness corpus: many robots, every path kind a user hands a TOPP stage, three
//! grid sizes, split once into a tuning half and a held-out half. The planners are
//! measured on it (`cargo bench -p tpj-corpus --bench corpus`); nothing is tuned on the
//! held-out half, nor on the shipped paths alone.
//!
//! The corpus is a pure function of the code: every path is drawn from a ChaCha8 stream
//! seeded by its robot, kind and index, so every run (and every machine) sees the same
//! 324 cases: 9 robots x 9 path kinds x 4 paths. Of the 4 paths of each robot and kind,
//! the 1st and 3rd are the tuning half, the 2nd and 4th the held-out half; the 1st and
//! 2nd are planned on 500 grid points, the 3rd and 4th on 100 and 2000 (2000 and 100 for
//! every other robot-kind pair), so each half holds every robot, kind and grid size.

pub mod paths;
pub mod robots;

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tpj_core::metrics::Stats;
use tpj_core::{Method, PlanOptions, Robot, Trajectory};

pub use paths::{PathKind, PathSpec};
pub use robots::{CorpusRobot, ROBOTS, Source};

/// Paths per robot and kind.
pub const PATHS_PER_KIND: usize = 4;
/// Joint jerk limit of every case, rad/s^3 (the paper's).
pub const JERK_MAX: f64 = 250.0;
/// Draws of a path that leaves the position limits before the case is dropped (none is).
const MAX_DRAWS: u64 = 50;

/// Which half of the corpus a case belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Half {
    /// What constants may be chosen on.
    Tuning,
    /// What results are reported on and nothing is chosen on.
    HeldOut,
}

impl Half {
    pub fn name(self) -> &'static str {
        match self {
            Half::Tuning => "tuning",
            Half::HeldOut => "held-out",
        }
    }
}

/// One path of one robot, with its grid and half.
#[derive(Debug, Clone)]
pub struct Case {
    /// `robot/kind/index`, e.g. `ur5e/cubic-clamped/2`.
    pub id: String,
    /// Index into [`Corpus::robots`].
    pub robot: usize,
    pub kind: PathKind,
    pub index: usize,
    pub grid_points: usize,
    pub half: Half,
    pub path: PathSpec,
}

/// The robots, loaded, and every case.
pub struct Corpus {
    pub robots: Vec<(CorpusRobot, Arc<Robot>)>,
    pub cases: Vec<Case>,
}

impl Corpus {
    /// Loads the robots (the shipped ones and those of `example-robot-data`, see
    /// [`robots::example_robot_data_dir`]) and draws every case. Errors name the robot
    /// file that did not load.
    pub fn generate() -> Result<Corpus, String> {
        let mut robots = Vec::new();
        for r in ROBOTS {
            robots.push((r, r.load()?));
        }
        let mut cases = Vec::new();
        for (ri, (meta, robot)) in robots.iter().enumerate() {
            for (ki, kind) in PathKind::ALL.into_iter().enumerate() {
                for index in 0..PATHS_PER_KIND {
                    let Some(path) = draw_within_limits(robot, kind, seed(ri, ki, index)) else {
                        continue;
                    };
                    let odd_pair = (ri + ki) % 2 == 1;
                    let grid_points = match (index, odd_pair) {
                        (0 | 1, _) => 500,
                        (2, false) | (3, true) => 100,
                        _ => 2000,
                    };
                    cases.push(Case {
                        id: format!("{}/{}/{index}", meta.name, kind.name()),
                        robot: ri,
                        kind,
                        index,
                        grid_points,
                        half: if index % 2 == 0 {
                            Half::Tuning
                        } else {
                            Half::HeldOut
                        },
                        path,
                    });
                }
            }
        }
        Ok(Corpus { robots, cases })
    }

    /// The robot of `case`.
    pub fn robot(&self, case: &Case) -> &Arc<Robot> {
        &self.robots[case.robot].1
    }
}

impl Case {
    /// The planner options of this case: `method`, its grid, the URDF's torque and
    /// velocity limits, [`JERK_MAX`] on every joint, rest to rest.
    pub fn options(&self, method: Method, dof: usize) -> PlanOptions {
        PlanOptions {
            method,
            grid_points: self.grid_points,
            jerk_max: Some(vec![JERK_MAX; dof]),
            ..PlanOptions::default()
        }
    }

    /// The largest fraction of any limit of this case (torque by RNEA, joint velocity,
    /// and with `jerk` the joint jerk against [`JERK_MAX`], both the analytic one and the
    /// servo-rate one a drive sees, (qdd(t_k+1) - qdd(t_k)) / dt) that `trajectory`
    /// reaches at its samples `servo_period` (s) apart; errors name what could not be
    /// measured.
    pub fn worst_fraction(
        &self,
        trajectory: &Trajectory,
        jerk: bool,
        servo_period: f64,
    ) -> Result<f64, String> {
        let robot = trajectory.robot();
        let options = self.options(Method::Torque, robot.dof());
        let limits = options.limits(robot).map_err(|e| e.to_string())?;
        let jerk_max = vec![JERK_MAX; robot.dof()];
        let stats = Stats::measure(
            trajectory,
            &limits,
            jerk.then_some(&jerk_max[..]),
            servo_period,
        )
        .map_err(|e| e.to_string())?;
        let p = &stats.peaks;
        let mut worst = p
            .tau_fraction
            .iter()
            .chain(&p.qd_fraction)
            .fold(0.0_f64, |a, &b| a.max(b));
        if let Some(j) = &stats.jerk_fraction {
            worst = j.iter().fold(worst, |a, &b| a.max(b));
            worst = p.jerk_abs.iter().fold(worst, |a, &b| a.max(b / JERK_MAX));
        }
        Ok(worst)
    }
}

/// The seed of path `index` of kind `ki` on robot `ri` (first draw).
fn seed(ri: usize, ki: usize, index: usize) -> u64 {
    ((ri as u64) << 32) | ((ki as u64) << 16) | index as u64
}

/// The first draw of `kind` from `seed` on whose path `robot` stays within its position
/// limits (`None` after [`MAX_DRAWS`] draws, which the tests check never happens).
fn draw_within_limits(robot: &Robot, kind: PathKind, seed: u64) -> Option<PathSpec> {
    let (lower, upper): (Vec<f64>, Vec<f64>) =
        robot.limits().iter().map(|l| (l.lower, l.upper)).unzip();
    (0..MAX_DRAWS).find_map(|draw| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (draw << 56));
        let spec = paths::draw(kind, robot, &mut rng);
        let path = spec.build(robot.dof()).ok()?;
        tpj_core::position_limits::check(&path, &lower, &upper)
            .is_ok()
            .then_some(spec)
    })
}

/// The date (UTC, from `date`) and a machine description (architecture and cores) that
/// the benches print above their tables.
pub fn run_stamp() -> (String, String) {
    let today = std::process::Command::new("date")
        .args(["-u", "+%F"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_default();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (today, format!("{} ({cores} cores)", std::env::consts::ARCH))
}
