//! `reachlab snapshot FILE.mcap --t SECONDS --out arm.png`: the arm at one moment.

use clap::Args;
use reachlab::Result;
use reachlab::picture::snapshot;
use reachlab::record::RecordedEpisode;
use std::path::PathBuf;

#[derive(Args)]
pub struct SnapshotArgs {
    /// The recording.
    file: PathBuf,
    /// Simulated time to show (s); the last recorded state at or before it. Default:
    /// the end of the episode.
    #[arg(long)]
    t: Option<f64>,
    /// The PNG to write.
    #[arg(long, value_name = "PNG", default_value = "arm.png")]
    out: PathBuf,
    /// Image width (pixels, 200–8000).
    #[arg(long, default_value_t = 1500)]
    width: u32,
    /// Image height (pixels, 200–8000).
    #[arg(long, default_value_t = 600)]
    height: u32,
}

pub fn run(args: SnapshotArgs) -> Result<()> {
    reachlab::files::check_not_input(&args.file, &args.out, "snapshot --out")?;
    let episode = RecordedEpisode::load(&args.file)?;
    let t = args.t.unwrap_or_else(|| episode.duration_s());
    snapshot(&episode, t, &args.out, (args.width, args.height))?;
    out!("wrote {} ({}×{}, t = {t:.3} s)", args.out.display(), args.width, args.height);
    Ok(())
}
