//! The robots of the corpus: the three shipped URDFs and six arms whose URDFs other tools
//! wrote, from the `example-robot-data` package of the Python package registry (installed
//! by `scripts/python-env`), loaded as their files are.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use tpj_core::Robot;

/// Where a corpus robot's URDF comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `robots/` of this repository.
    Shipped,
    /// `robots/` of the installed `example-robot-data` package.
    ExampleRobotData,
}

/// One robot of the corpus: a URDF file and the chain planned on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CorpusRobot {
    /// Short name used in reports.
    pub name: &'static str,
    pub source: Source,
    /// The file, relative to its source's directory.
    pub file: &'static str,
    /// The chain's tip link where the URDF has several leaves (`None`: the single leaf).
    pub tip: Option<&'static str>,
}

/// Every robot of the corpus, in report order.
pub const ROBOTS: [CorpusRobot; 9] = [
    CorpusRobot {
        name: "industrial6",
        source: Source::Shipped,
        file: "industrial6.urdf",
        tip: None,
    },
    CorpusRobot {
        name: "ur5e",
        source: Source::Shipped,
        file: "ur5e.urdf",
        tip: None,
    },
    CorpusRobot {
        name: "panda",
        source: Source::Shipped,
        file: "panda.urdf",
        tip: None,
    },
    CorpusRobot {
        name: "erd-ur3",
        source: Source::ExampleRobotData,
        file: "ur_description/urdf/ur3_robot.urdf",
        tip: Some("tool0"),
    },
    CorpusRobot {
        name: "erd-ur10",
        source: Source::ExampleRobotData,
        file: "ur_description/urdf/ur10_robot.urdf",
        tip: Some("tool0"),
    },
    CorpusRobot {
        name: "erd-panda",
        source: Source::ExampleRobotData,
        file: "panda_description/urdf/panda.urdf",
        tip: Some("panda_hand"),
    },
    CorpusRobot {
        name: "erd-kinova",
        source: Source::ExampleRobotData,
        file: "kinova_description/robots/kinova.urdf",
        tip: Some("j2s6s200_end_effector"),
    },
    CorpusRobot {
        name: "erd-xarm7",
        source: Source::ExampleRobotData,
        file: "xarm_description/urdf/xarm7.urdf",
        tip: Some("link_eef"),
    },
    CorpusRobot {
        name: "erd-z1",
        source: Source::ExampleRobotData,
        file: "z1_description/urdf/z1.urdf",
        tip: Some("link06"),
    },
];

/// The `robots/` directory of the installed `example-robot-data` package:
/// `$TPJ_EXAMPLE_ROBOT_DATA`, else where `scripts/python-env` installs it
/// (`$CARGO_TARGET_DIR` or the workspace's `target/`, then
/// `python/lib/python3.*/site-packages/cmeel.prefix/share/example-robot-data/robots`).
pub fn example_robot_data_dir() -> Result<PathBuf, String> {
    if let Some(dir) = std::env::var_os("TPJ_EXAMPLE_ROBOT_DATA") {
        return Ok(PathBuf::from(dir));
    }
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
        PathBuf::from,
    );
    let lib = target.join("python/lib");
    let found = std::fs::read_dir(&lib).ok().and_then(|entries| {
        entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .map(|p| p.join("site-packages/cmeel.prefix/share/example-robot-data/robots"))
            .find(|p| p.is_dir())
    });
    found.ok_or_else(|| {
        format!(
            "example-robot-data is not installed under {}: run scripts/python-env (or set \
             TPJ_EXAMPLE_ROBOT_DATA to its robots/ directory)",
            lib.display()
        )
    })
}

impl CorpusRobot {
    /// The URDF file of this robot.
    pub fn urdf(&self) -> Result<PathBuf, String> {
        Ok(match self.source {
            Source::Shipped => Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../robots")
                .join(self.file),
            Source::ExampleRobotData => example_robot_data_dir()?.join(self.file),
        })
    }

    /// Loads the robot; an error names the file.
    pub fn load(&self) -> Result<Arc<Robot>, String> {
        let file = self.urdf()?;
        Robot::from_urdf_file(&file, None, self.tip)
            .map(Arc::new)
            .map_err(|e| format!("{}: {e}", file.display()))
    }
}
