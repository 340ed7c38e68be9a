//! Pictures of a recorded episode, as PNG files drawn with plotters (no system
//! libraries; the DejaVu Sans font is compiled in): [`plot`] draws the episode's time
//! series, [`snapshot`] the arm and scene at one moment, [`render`] the same views of a
//! live state into memory.

mod plot;
mod silhouette;
mod snapshot;

pub use plot::plot;
pub use snapshot::{RgbImage, render, snapshot};

use crate::error::{Error, Result};
use crate::record::RecordedEpisode;
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, WHITE};
use std::path::Path;

/// Smallest and largest accepted image side (pixels).
pub const SIDE_RANGE: [u32; 2] = [200, 8000];

/// A white PNG canvas of `size` pixels at `out` (its folder created) with `title` on
/// top: the drawing area below the title.
fn canvas<'a>(out: &'a Path, size: (u32, u32), title: &str) -> Result<DrawingArea<BitMapBackend<'a>, Shift>> {
    check_size(out, size)?;
    let png = out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if out.is_dir() || !png {
        let what = if out.is_dir() { "is a folder" } else { "does not end in .png" };
        return Err(Error::Picture {
            path: out.to_path_buf(),
            why: format!("{what}: pictures are PNG files, give a name such as episode.png"),
        });
    }
    crate::files::create_parent(out)?;
    register_font();
    let root = BitMapBackend::new(out, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| drawing_error(out, e))?;
    root.titled(title, ("sans-serif", 26)).map_err(|e| drawing_error(out, e))
}

/// "task · controller · seed N" from a recording's header.
fn episode_title(episode: &RecordedEpisode) -> String {
    let get = |key: &str| episode.header().get(key).map_or("?", String::as_str);
    format!("{} · {} · seed {}", get("task"), get("controller"), get("seed"))
}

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
