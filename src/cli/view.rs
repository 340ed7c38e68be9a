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

/// How fast the file behind a screenshot plays (× real time): the viewer opens a file
/// playing from its start, and at this speed it is at the end of any episode within
/// milliseconds, when it takes the picture.
const PICTURE_PLAYBACK_SPEED: f64 = 1e4;

#[derive(Args)]
pub struct ExportArgs {
    /// The recording (left untouched).
    file: PathBuf,
    /// The Rerun file to write [default: FILE with the extension .rrd].
    #[arg(long, value_name = "OUT.rrd", conflicts_with = "ros2")]
    rrd: Option<PathBuf>,
    /// Instead: write a ROS 2 bag (a rosbag2 directory with Jazzy's message types) to
    /// this new directory, for `ros2 bag play`, RViz and rosbags.
    #[arg(long, value_name = "DIR", conflicts_with = "until")]
    ros2: Option<PathBuf>,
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
    if let Some(dir) = &args.ros2 {
        let bag = reachlab::record::export_ros2(&args.file, dir)?;
        out!("wrote {} ({} messages in {})", bag.dir.display(), bag.messages, bag.file.display());
        return Ok(());
    }
    let out = args.rrd.unwrap_or_else(|| args.file.with_extension("rrd"));
    out!("wrote {}", write_rrd(&args.file, &out, args.until, 1.0)?);
    Ok(())
}

pub fn view(args: ViewArgs) -> Result<()> {
    check_window_size(&args.window_size)?;
    if let Some(png) = &args.screenshot {
        reachlab::files::check_not_input(&args.file, png, "view --screenshot")?;
    }
    let is_rrd = args.file.extension().is_some_and(|e| e == "rrd");
    // What the viewer opens, and whether it is a file of ours to remove after.
    let (shown, temporary) = if is_rrd {
        if args.until.is_some() {
            return Err(Error::InvalidValue {
                what: "view --until".into(),
                why: format!("{} is already a Rerun file; --until applies to an .mcap recording", args.file.display()),
            });
        }
        (args.file.clone(), false)
    } else if cfg!(feature = "rerun") {
        // A picture gets a file of its own (removed after), see PICTURE_PLAYBACK_SPEED.
        let (rrd, speed) = match &args.screenshot {
            Some(_) => (picture_file(), PICTURE_PLAYBACK_SPEED),
            None => (args.file.with_extension("rrd"), 1.0),
        };
        eprintln!("exported {}", write_rrd(&args.file, &rrd, args.until, speed)?);
        (rrd, args.screenshot.is_some())
    } else {
        if args.until.is_some() {
            return Err(export_unavailable(&args.file));
        }
        eprintln!(
            "warning: this reachlab has no Rerun export (build it with `--features rerun`): \
             Rerun opens the .mcap itself, but shows only the robot from it"
        );
        (args.file.clone(), false)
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
    let status = command.status();
    if temporary {
        let _ = std::fs::remove_file(&shown);
    }
    let status = status.map_err(|e| Error::Unavailable {
        what: "the Rerun viewer".into(),
        why: format!("cannot run {} ({e}); {INSTALL_RERUN}. The file to open is {}", viewer.display(), shown.display()),
    })?;
    if !status.success() {
        return Err(Error::Unavailable {
            what: "the Rerun viewer".into(),
            why: format!("`{} {}` ended with {status}", viewer.display(), shown.display()),
        });
    }
    if let Some(png) = &args.screenshot {
        out!("wrote {} (the viewer's picture of {})", png.display(), shown.display());
    }
    Ok(())
}

/// Where `view --screenshot` exports the file it renders.
fn picture_file() -> PathBuf {
    std::env::temp_dir().join(format!("reachlab-view-{}.rrd", std::process::id()))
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

/// Exports `recording` to `out`; what it wrote, said in a line.
#[cfg(feature = "rerun")]
fn write_rrd(recording: &Path, out: &Path, until_s: Option<f64>, playback_speed: f64) -> Result<String> {
    let options = reachlab::record::RrdOptions { until_s, playback_speed };
    let s = reachlab::record::export_rrd(recording, out, &options)?;
    Ok(format!(
        "{} ({} states, {:.2} s simulated, {} solids, {:.1} MB)",
        s.path.display(),
        s.steps,
        s.duration_s,
        s.geometry_entities,
        s.bytes as f64 / 1e6
    ))
}

#[cfg(not(feature = "rerun"))]
fn write_rrd(recording: &Path, _out: &Path, _until_s: Option<f64>, _playback_speed: f64) -> Result<String> {
    Err(export_unavailable(recording))
}

/// The error of a build without the `rerun` feature, saying how to get one.
#[cfg_attr(feature = "rerun", allow(dead_code))]
fn export_unavailable(recording: &Path) -> Error {
    Error::Unavailable {
        what: "Rerun export".into(),
        why: format!(
            "this reachlab was built without it: rebuild with `--features rerun` \
             (`cargo run --release --features rerun -- view {}`). Rerun also opens the .mcap \
             itself (`rerun {0}`), but shows only the robot from it",
            recording.display()
        ),
    }
}
