//! `reachlab plot FILE.mcap --out episode.png`: the episode's time series.

use clap::Args;
use reachlab::Result;
use reachlab::picture::plot;
use reachlab::record::RecordedEpisode;
use std::path::PathBuf;

#[derive(Args)]
pub struct PlotArgs {
    /// The recording.
    file: PathBuf,
    /// The PNG to write.
    #[arg(long, value_name = "PNG", default_value = "episode.png")]
    out: PathBuf,
    /// Image width (pixels, 200–8000).
    #[arg(long, default_value_t = 1600)]
    width: u32,
    /// Image height (pixels, 200–8000).
    #[arg(long, default_value_t = 1000)]
    height: u32,
}

pub fn run(args: PlotArgs) -> Result<()> {
    reachlab::files::check_not_input(&args.file, &args.out, "plot --out")?;
    let episode = RecordedEpisode::load(&args.file)?;
    plot(&episode, &args.out, (args.width, args.height))?;
    out!("wrote {} ({}×{})", args.out.display(), args.width, args.height);
    Ok(())
}
