//! Pictures of a recorded episode, as PNG files drawn with plotters (no system
//! libraries; the DejaVu Sans font is compiled in): [`plot`] draws the episode's time
//! series, [`snapshot`] the arm and scene at one moment.

mod plot;
mod silhouette;
mod snapshot;

pub use plot::plot;
pub use snapshot::{View, snapshot};

use crate::error::{Error, Result};
use std::path::Path;

/// Smallest and largest accepted image side (pixels).
pub const SIDE_RANGE: [u32; 2] = [200, 8000];

/// Checks an image size against [`SIDE_RANGE`].
fn check_size(out: &Path, (w, h): (u32, u32)) -> Result<()> {
    let [lo, hi] = SIDE_RANGE;
    if !(lo..=hi).contains(&w) || !(lo..=hi).contains(&h) {
        return Err(Error::InvalidValue {
            what: format!("size of {}", out.display()),
            why: format!("{w}×{h} pixels; each side must be {lo}–{hi}"),
        });
    }
    Ok(())
}

/// Makes the font plotters draws text with available (once per process).
fn register_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ =
            plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, dejavu::sans::regular());
    });
}

/// A plotters error as ours.
fn drawing_error(out: &Path, e: impl std::fmt::Display) -> Error {
    Error::Picture { path: out.to_path_buf(), why: e.to_string() }
}

/// Creates the folder `out` goes in.
fn create_parent(out: &Path) -> Result<()> {
    match out.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            action: "cannot create folder",
            path: dir.to_path_buf(),
            source,
        }),
        None => Ok(()),
    }
}
