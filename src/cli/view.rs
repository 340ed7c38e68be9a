//! `reachlab export FILE.mcap --rrd OUT.rrd` and `reachlab view FILE`: recordings in
//! Rerun.

use clap::Args;
use reachlab::{Error, Result};
use std::path::{Path, PathBuf};

/// How to get the Rerun viewer, and the other way to look at a recording.
const INSTALL_RERUN: &str = "install the Rerun viewer with `pip install rerun-sdk==0.46.1` \
(or `cargo install rerun-cli --locked`), or name it with --viewer or $REACHLAB_RERUN; \
or open the .mcap in Foxglove or Lichtblick (Open local file, then import the layout \
assets/foxglove-layout.json)";

#[derive(Args)]
pub struct ExportArgs {
    /// The recording (left untouched).
    file: PathBuf,
    /// The Rerun file to write [default: FILE with the extension .rrd].
    #[arg(long, value_name = "OUT.rrd")]
    rrd: Option<PathBuf>,
    /// Stop at this simulated time (s): the file ends, and a viewer opens, on the state
    /// then [default: the whole episode].
    #[arg(long, value_name = "SECONDS")]
    until: Option<f64>,
}

#[derive(Args)]
pub struct ViewArgs {
    /// A recording (.mcap, exported to .rrd beside it first) or a Rerun file (.rrd).
    file: PathBuf,
    /// The Rerun viewer to run [default: $REACHLAB_RERUN, else `rerun` on the PATH].
    #[arg(long, value_name = "PROGRAM")]
    viewer: Option<PathBuf>,
    /// Show the episode up to this simulated time (s) only.
    #[arg(long, value_name = "SECONDS")]
    until: Option<f64>,
    /// Do not open a window: save what the viewer shows to this PNG and quit.
    #[arg(long, value_name = "PNG")]
    screenshot: Option<PathBuf>,
    /// The viewer's window size, in logical points (WIDTHxHEIGHT).
    #[arg(long, value_name = "WxH", default_value = "1600x900")]
    window_size: String,
}

pub fn export(args: ExportArgs) -> Result<()> {
    let out = args.rrd.unwrap_or_else(|| args.file.with_extension("rrd"));
    let s = write_rrd(&args.file, &out, args.until)?;
    out!(
        "wrote {} ({} states, {:.2} s simulated, {} solids, {:.1} MB)",
        s.display(),
        s.steps,
        s.duration_s,
        s.geometry,
        s.bytes as f64 / 1e6
    );
    Ok(())
}

pub fn view(args: ViewArgs) -> Result<()> {
    check_window_size(&args.window_size)?;
    if let Some(png) = &args.screenshot {
        reachlab::files::check_not_input(&args.file, png, "view --screenshot")?;
    }
    let is_rrd = args.file.extension().is_some_and(|e| e == "rrd");
    let shown = if is_rrd {
        if args.until.is_some() {
            return Err(Error::InvalidValue {
                what: "view --until".into(),
                why: format!("{} is already a Rerun file; --until applies to an .mcap recording", args.file.display()),
            });
        }
        args.file.clone()
    } else if cfg!(feature = "rerun") {
        let rrd = args.file.with_extension("rrd");
        let s = write_rrd(&args.file, &rrd, args.until)?;
        eprintln!("exported {} ({} states, {} solids)", s.display(), s.steps, s.geometry);
        rrd
    } else {
        if args.until.is_some() {
            return Err(export_unavailable(&args.file));
        }
        eprintln!(
            "warning: this reachlab has no Rerun export (build it with `--features rerun`): \
             Rerun opens the .mcap itself, but shows only the robot from it"
        );
        args.file.clone()
    };
    let viewer = args
        .viewer
        .or_else(|| std::env::var_os("REACHLAB_RERUN").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("rerun"));
    let mut command = std::process::Command::new(&viewer);
    command.arg(&shown).arg("--window-size").arg(&args.window_size);
    if let Some(png) = &args.screenshot {
        reachlab::files::create_parent(png)?;
        command.arg("--screenshot-to").arg(png);
    }
    let status = command.status().map_err(|e| Error::InvalidValue {
        what: "the Rerun viewer".into(),
        why: format!("cannot run {} ({e}); {INSTALL_RERUN}. The file to open is {}", viewer.display(), shown.display()),
    })?;
    if !status.success() {
        return Err(Error::InvalidValue {
            what: "the Rerun viewer".into(),
            why: format!("{} {} ended with {status}", viewer.display(), shown.display()),
        });
    }
    if let Some(png) = &args.screenshot {
        out!("wrote {} (the viewer's picture of {})", png.display(), shown.display());
    }
    Ok(())
}

/// `WIDTHxHEIGHT`, each 100–8000 points.
fn check_window_size(size: &str) -> Result<()> {
    let ok = size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .is_some_and(|(w, h)| (100..=8000).contains(&w) && (100..=8000).contains(&h));
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            what: "--window-size".into(),
            why: format!("'{size}' is not WIDTHxHEIGHT with each 100–8000, e.g. 1600x900"),
        })
    }
}

/// What an export wrote.
struct Written {
    path: PathBuf,
    steps: usize,
    duration_s: f64,
    geometry: usize,
    bytes: u64,
}

impl Written {
    fn display(&self) -> std::path::Display<'_> {
        self.path.display()
    }
}

#[cfg(feature = "rerun")]
fn write_rrd(recording: &Path, out: &Path, until_s: Option<f64>) -> Result<Written> {
    if let Some(t) = until_s.filter(|t| !t.is_finite() || *t < 0.0) {
        return Err(Error::InvalidValue { what: "--until".into(), why: format!("{t} s: give a time ≥ 0") });
    }
    let s = reachlab::record::export_rrd(recording, out, &reachlab::record::RrdOptions { until_s })?;
    Ok(Written {
        path: s.path,
        steps: s.steps,
        duration_s: s.duration_s,
        geometry: s.geometry_entities,
        bytes: s.bytes,
    })
}

#[cfg(not(feature = "rerun"))]
fn write_rrd(recording: &Path, _out: &Path, _until_s: Option<f64>) -> Result<Written> {
    Err(export_unavailable(recording))
}

/// The error of a build without the `rerun` feature, saying how to get one.
#[cfg_attr(feature = "rerun", allow(dead_code))]
fn export_unavailable(recording: &Path) -> Error {
    Error::InvalidValue {
        what: "Rerun export".into(),
        why: format!(
            "this reachlab was built without it: rebuild with `--features rerun` \
             (`cargo run --release --features rerun -- view {}`). Rerun also opens the .mcap \
             itself (`rerun {0}`), but shows only the robot from it",
            recording.display()
        ),
    }
}
