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
        println!("{}", serde_json::to_string_pretty(&info).unwrap_or_default());
        return Ok(());
    }
    println!(
        "{}  ({} bytes, {})",
        info.path.display(),
        info.bytes,
        if info.complete { "complete" } else { "INCOMPLETE" }
    );
    if let Some(d) = &info.damage {
        println!("damage: {d}");
    }
    if let Some([a, b]) = info.time_range_s {
        println!("log time {a:.3} – {b:.3} s");
    }
    println!("channels:");
    for c in &info.channels {
        println!("  {:<20} {:>7} msgs  {} ({})", c.topic, c.messages, c.schema, c.encoding);
    }
    for (name, record) in &info.metadata {
        println!("metadata '{name}':");
        for (k, v) in record {
            println!("  {k} = {v}");
        }
    }
    for (name, size) in &info.attachments {
        println!("attachment '{name}' ({size} bytes)");
    }
    Ok(())
}
