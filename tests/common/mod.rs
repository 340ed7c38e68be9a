//! What several test files share.

use std::path::PathBuf;

/// The `example-robot-data` robots folder: `$REACHLAB_ROBOT_DATA`, else the one `.ci/run`
/// installs into `target/ci-venv`. `None` when neither exists; on CI (`$CI` set) that
/// fails the test instead, since `.ci/run` installs it.
pub fn robot_data() -> Option<PathBuf> {
    let found = std::env::var_os("REACHLAB_ROBOT_DATA").map(PathBuf::from).or_else(|| {
        let lib = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/ci-venv/lib");
        std::fs::read_dir(lib)
            .ok()?
            .flatten()
            .map(|python| python.path().join("site-packages/cmeel.prefix/share/example-robot-data/robots"))
            .find(|d| d.is_dir())
    });
    if found.is_none() {
        assert!(std::env::var_os("CI").is_none(), "CI must install example-robot-data (see .ci/run)");
        eprintln!("skipped: example-robot-data is not installed (set REACHLAB_ROBOT_DATA)");
    }
    found
}
