//! Output files: the folder an output file goes in is made when it is missing, and an
//! output is never the input it was made from.

use crate::error::{Error, Result};
use std::path::Path;

/// Creates the folder `path` goes in (and its parents) if it is missing.
pub fn create_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            action: "cannot create folder",
            path: dir.to_path_buf(),
            source,
        }),
        None => Ok(()),
    }
}

/// Refuses to write `out` when it is the file `input` (the same file however it is
/// named: `./X.mcap`, an absolute path, a hard link), so no tool of ours writes over
/// its own input. `what` names the output in the error.
pub fn check_not_input(input: &Path, out: &Path, what: &str) -> Result<()> {
    if same_file(input, out) {
        return Err(Error::InvalidValue {
            what: what.to_string(),
            why: format!("{} is the input {} itself; write it elsewhere", out.display(), input.display()),
        });
    }
    Ok(())
}

/// Whether two paths name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else { return false };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
    }
}
