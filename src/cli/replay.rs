//! `reachlab replay`: re-simulate a recording from the file alone.

use clap::Args;
use reachlab::engine::replay::{Verdict, rerecord, verify};
use reachlab::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct ReplayArgs {
    /// The recording.
    file: PathBuf,
    /// Re-simulate and compare every recorded state bit for bit (the default).
    #[arg(long)]
    verify: bool,
    /// Re-run the episode and record it again to this file instead.
    #[arg(long, value_name = "NEW.mcap")]
    out: Option<PathBuf>,
    /// Print the verdict as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: ReplayArgs) -> Result<()> {
    if let Some(out) = &args.out {
        let m = rerecord(&args.file, out)?;
        out!("re-recorded {} steps to {}", m.steps, out.display());
        if !args.verify {
            return Ok(());
        }
    }
    let verdict = verify(&args.file)?;
    if args.json {
        out!("{}", serde_json::json!({ "file": args.file, "verdict": verdict }));
    }
    match verdict {
        Verdict::Identical { steps } => {
            if !args.json {
                out!("identical: {steps} steps");
            }
            Ok(())
        }
        Verdict::Diverged(d) => Err(Error::Recording {
            path: args.file.clone(),
            why: format!(
                "re-simulation diverges at step {} (t = {:.3} s) on {} {}: recorded {:e}, replayed {:e}",
                d.step, d.time_s, d.channel, d.field, d.recorded, d.replayed
            ),
        }),
    }
}
