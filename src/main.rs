//! `reachlab`: run episodes, inspect recordings, query kinematics.

mod cli;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "reachlab", version, about = "IK-driven reaching with a humanoid arm in Rapier")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run seeded episodes of a task under a controller and record each to MCAP.
    Run(cli::run::RunArgs),
    /// Every controller on every task over the same seeds: success, time, error, contacts.
    Eval(cli::eval::EvalArgs),
    /// Re-simulate a recording from the file alone and compare every state bit for bit.
    Replay(cli::replay::ReplayArgs),
    /// Show channels, message counts, metadata and the episode summary of a recording.
    Inspect(cli::inspect::InspectArgs),
    /// Rewrite what a killed writer left (every completed chunk) as a valid, indexed file.
    Recover(cli::recover::RecoverArgs),
    /// Plot a recording: task error against tolerance, joints against limits,
    /// commanded and achieved velocity, reward terms (PNG).
    Plot(cli::plot::PlotArgs),
    /// Write a recording as a Rerun file (.rrd): robot, scene, contacts, gaze, plots.
    Export(cli::view::ExportArgs),
    /// Open a recording in the Rerun viewer (exporting it first), or save its picture.
    View(cli::view::ViewArgs),
    /// Draw the arm, target and obstacles at one moment of a recording (PNG).
    Snapshot(cli::snapshot::SnapshotArgs),
    /// Batch inverse kinematics for a file of target poses (NR, GN, LM; restarts).
    Ik(cli::ik::IkArgs),
    /// Speed figures of this machine: env steps/s, physics step, control ticks, VecEnv.
    Bench(cli::bench::BenchArgs),
    /// Forward kinematics and Jacobian of a frame for a list of configurations (JSON).
    Kin(cli::kin::KinArgs),
    /// List the tasks and controllers with their parameters, defaults and units; with
    /// --robot, that robot's profile, collision hulls and self-collision pairs.
    List(cli::list::ListArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // SIGINT and SIGTERM end the running episode at its next step, close its recording
    // properly and exit 130; a second signal exits at once.
    static SIGNALS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let _ = ctrlc::set_handler(|| {
        if SIGNALS.fetch_add(1, std::sync::atomic::Ordering::Relaxed) > 0 {
            std::process::exit(130);
        }
        reachlab::engine::request_stop();
    });
    let result = match cli.command {
        Command::Run(args) => cli::run::run(args),
        Command::Eval(args) => cli::eval::run(args),
        Command::Inspect(args) => cli::inspect::run(args),
        Command::Replay(args) => cli::replay::run(args),
        Command::Recover(args) => cli::recover::run(args),
        Command::Plot(args) => cli::plot::run(args),
        Command::Snapshot(args) => cli::snapshot::run(args),
        Command::Export(args) => cli::view::export(args),
        Command::View(args) => cli::view::view(args),
        Command::Ik(args) => cli::ik::run(args),
        Command::Bench(args) => cli::bench::run(args),
        Command::Kin(args) => cli::kin::run(args),
        Command::List(args) => cli::list::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader went away (`reachlab list | head -1`): stop quietly, with the
        // status a process killed by SIGPIPE has, as Unix tools do.
        Err(reachlab::Error::OutputClosed) => ExitCode::from(141),
        Err(e @ reachlab::Error::Stopped { .. }) => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e @ reachlab::Error::Interrupted { .. }) => {
            eprintln!("stopped: {e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
