//! Where the `tpj` command finds the shipped robots (`industrial6.urdf`, `paths/...`)
//! when `--urdf` or `--waypoints` is not given. The first of these that exists:
//!
//! 1. `--robots-dir DIR`;
//! 2. the environment variable `TPJ_ROBOTS_DIR`;
//! 3. `share/tpj/robots` of the install prefix, beside the binary's `bin/`
//!    (`scripts/install PREFIX` puts them there);
//! 4. the directory a packager gave at build time in `TPJ_DEFAULT_ROBOTS_DIR`;
//! 5. `robots/` in the working directory (a source checkout, as the README runs it).
//!
//! Nothing points into the build tree, so a copied or installed binary works alike.

use std::path::{Path, PathBuf};

use tpj_core::Error;

/// The robots directory (see the module documentation); `flag` is `--robots-dir`.
pub(crate) fn robots_dir(flag: Option<&Path>) -> Result<PathBuf, Error> {
    let candidates = candidates(flag);
    candidates
        .iter()
        .find(|dir| dir.join("industrial6.urdf").is_file())
        .cloned()
        .ok_or_else(|| {
            let tried: Vec<String> = candidates.iter().map(|d| d.display().to_string()).collect();
            Error::invalid(
                "--robots-dir",
                format!(
                    "no robots directory found (tried {}); give --robots-dir, set \
                     TPJ_ROBOTS_DIR, or give --urdf and --waypoints",
                    if tried.is_empty() {
                        "nothing".to_string()
                    } else {
                        tried.join(", ")
                    }
                ),
            )
        })
}

fn candidates(flag: Option<&Path>) -> Vec<PathBuf> {
    if let Some(dir) = flag {
        // Given explicitly: that one, or an error naming it.
        return vec![dir.to_path_buf()];
    }
    let mut dirs = Vec::new();
    if let Some(dir) = std::env::var_os("TPJ_ROBOTS_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    if let Some(prefix) = std::env::current_exe()
        .ok()
        .and_then(|exe| exe.canonicalize().ok())
        .and_then(|exe| exe.parent()?.parent().map(Path::to_path_buf))
    {
        dirs.push(prefix.join("share/tpj/robots"));
    }
    if let Some(dir) = option_env!("TPJ_DEFAULT_ROBOTS_DIR") {
        dirs.push(PathBuf::from(dir));
    }
    dirs.push(PathBuf::from("robots"));
    dirs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_explicit_directory_without_robots_is_named() {
        let err = robots_dir(Some(Path::new("/nonexistent/robots")))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("--robots-dir") && err.contains("/nonexistent/robots"),
            "{err}"
        );
    }

    #[test]
    fn an_explicit_directory_with_robots_is_taken() {
        let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        assert_eq!(robots_dir(Some(&shipped)).unwrap(), shipped);
    }
}
