//! `reachlab recover FILE.mcap`: rewrite what a killed writer left as a valid file.

use clap::Args;
use reachlab::Result;
use reachlab::record::{recover, recovered_path};
use std::path::PathBuf;

#[derive(Args)]
pub struct RecoverArgs {
    /// The damaged or unfinished recording (left untouched).
    file: PathBuf,
    /// Where to write the recovered file [default: FILE.recovered.mcap].
    #[arg(long, value_name = "FIXED.mcap")]
    out: Option<PathBuf>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: RecoverArgs) -> Result<()> {
    let out = args.out.unwrap_or_else(|| recovered_path(&args.file));
    let r = recover(&args.file, &out)?;
    if args.json {
        out!("{}", serde_json::to_string_pretty(&r).unwrap_or_default());
        return Ok(());
    }
    match (&r.damage, r.readable_until_s) {
        (None, _) => out!("{} was complete: nothing lost", r.source.display()),
        (Some(d), Some(t)) => out!(
            "{}: {d}\nreadable until t = {t:.3} s; at most {:.1} s of simulated time after that was lost",
            r.source.display(),
            r.lost_at_most_s
        ),
        (Some(d), None) => out!("{}: {d}\nno message was readable", r.source.display()),
    }
    out!("wrote {} messages to {} (complete, indexed)", r.messages, r.out.display());
    Ok(())
}
