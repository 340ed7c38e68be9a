//! `reachlab inspect FILE.mcap`: channels, counts, metadata, episode summary.

use clap::Args;
use reachlab::Result;
use reachlab::record::inspect;
use std::path::PathBuf;

#[derive(Args)]
pub struct InspectArgs {
    /// The recording.
    file: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

pub fn run(args: InspectArgs) -> Result<()> {
    let info = inspect(&args.file)?;
    if args.json {
        out!("{}", serde_json::to_string_pretty(&info).unwrap_or_default());
        return Ok(());
    }
    out!("{}  ({} bytes, {})", info.path.display(), info.bytes, if info.complete { "complete" } else { "INCOMPLETE" });
    if let Some(d) = &info.damage {
        out!("damage: {d}");
    }
    if let Some([a, b]) = info.time_range_s {
        out!("log time {a:.3} – {b:.3} s");
    }
    out!("channels:");
    for c in &info.channels {
        out!("  {:<20} {:>7} msgs  {} ({})", c.topic, c.messages, c.schema, c.encoding);
    }
    for (name, record) in &info.metadata {
        out!("metadata '{name}':");
        for (k, v) in record {
            out!("  {k} = {v}");
        }
    }
    for (name, size) in &info.attachments {
        out!("attachment '{name}' ({size} bytes)");
    }
    Ok(())
}
