//! Where a URDF's mesh `filename` lives on disk: `package://NAME/...` resolved the ROS
//! way (a package's directory found by name), `file://` and plain paths.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Environment variables whose `:`-separated directories are searched for packages,
/// after the search path a caller gives: reachlab's own, then ROS's.
pub const PACKAGE_PATH_VARS: [&str; 2] = ["REACHLAB_PACKAGE_PATH", "ROS_PACKAGE_PATH"];

/// The file a mesh `filename` names, resolved against the URDF's directory and a
/// package search path (`link` names whose geometry it is, for errors).
///
/// - `package://NAME/REST` (also `package:///NAME/REST`): for each directory `D` of
///   `search`, then of [`PACKAGE_PATH_VARS`], `D/NAME/REST`, or `D/REST` when `D` is
///   itself named `NAME`; then, walking up from the URDF's directory, every ancestor
///   named `NAME` (the URDF sits inside its package) and every ancestor's `NAME/`
///   subdirectory. The first file that exists wins.
/// - `file://PATH` and an absolute path: that path.
/// - A relative path: relative to the URDF's directory.
///
/// The error says every place that was tried.
pub fn resolve(filename: &str, link: &str, urdf_dir: Option<&Path>, search: &[PathBuf]) -> Result<PathBuf> {
    let not_found = |tried: Vec<PathBuf>, hint: &str| {
        let places: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
        Error::Mesh {
            filename: filename.to_string(),
            link: link.to_string(),
            why: format!("no such file; looked in [{}]{hint}", places.join(", ")),
        }
    };
    let found = |tried: Vec<PathBuf>, hint: &str| {
        tried.iter().find(|p| p.is_file()).cloned().ok_or_else(|| not_found(tried, hint))
    };
    if let Some(rest) = filename.strip_prefix("package://") {
        let rest = rest.trim_start_matches('/');
        let (name, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let mut tried = Vec::new();
        let env: Vec<PathBuf> = PACKAGE_PATH_VARS
            .iter()
            .filter_map(std::env::var_os)
            .flat_map(|v| std::env::split_paths(&v).collect::<Vec<_>>())
            .filter(|d| !d.as_os_str().is_empty())
            .collect();
        for dir in search.iter().chain(&env) {
            if dir.file_name().is_some_and(|f| f == name) {
                tried.push(dir.join(inner));
            }
            tried.push(dir.join(name).join(inner));
        }
        for dir in urdf_dir.into_iter().flat_map(Path::ancestors) {
            if dir.file_name().is_some_and(|f| f == name) {
                tried.push(dir.join(inner));
            }
            tried.push(dir.join(name).join(inner));
        }
        let hint =
            format!("; add the directory that holds package '{name}' with --package-path or {}", PACKAGE_PATH_VARS[0]);
        return found(tried, &hint);
    }
    let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
    if path.is_absolute() {
        return found(vec![path.to_path_buf()], "");
    }
    match urdf_dir {
        Some(dir) => found(vec![dir.join(path)], ""),
        None => Err(Error::Mesh {
            filename: filename.to_string(),
            link: link.to_string(),
            why: "a relative mesh path needs the URDF's directory: load the URDF from its file".into(),
        }),
    }
}
