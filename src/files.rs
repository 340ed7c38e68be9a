//! Output files: the folder an output file goes in is made when it is missing.

use crate::error::{Error, Result};
use std::path::Path;

/// Creates the folder `path` goes in (and its parents) if it is missing.
pub(crate) fn create_parent(path: &Path) -> Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            action: "cannot create folder",
            path: dir.to_path_buf(),
            source,
        }),
        None => Ok(()),
    }
}
