//! `reachlab run`: seeded episodes, a table, a summary, one MCAP file per episode.

use super::progress::Progress;
use super::settings::{PhysicsArgs, RobotArgs, RunFile, RunSettings, assignments, load_robot};
use clap::Args;
use reachlab::controllers::{Controller, MinJerk, make_controller};
use reachlab::engine::{Engine, EpisodeMetrics, Recorder};
use reachlab::record::{LiveServer, RecordingFormat};
use reachlab::tasks::make_task_with;
use reachlab::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct RunArgs {
    /// A TOML file with any of the settings below (flags given here win over it).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Task name (see `reachlab list`) [default: reach].
    #[arg(long)]
    task: Option<String>,
    /// Controller name (see `reachlab list`) [default: transpose].
    #[arg(long)]
    controller: Option<String>,
    /// Controller parameter, repeatable: `--param gain=10`.
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
    /// Task setting, repeatable, the value as JSON: `--task-param time_limit=8` (a wrong
    /// name is an error listing the task's settings; the recording's header keeps them).
    #[arg(long = "task-param", value_name = "NAME=VALUE")]
    task_params: Vec<String>,
    /// Number of episodes; episode i uses seed S + i [default: 5].
    #[arg(long)]
    episodes: Option<u64>,
    /// Seed of the first episode [default: 0].
    #[arg(long)]
    seed: Option<u64>,
    /// Folder for the recordings [default: logs].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Do not write recordings.
    #[arg(long)]
    no_record: bool,
    /// How to record each episode: `foxglove` (FILE.mcap, Foxglove's schemas) or `ros2`
    /// (a rosbag2 directory FILE/ for `ros2 bag play`, RViz and rosbags) [default: foxglove].
    #[arg(long, value_name = "FORMAT")]
    format: Option<String>,
    /// Make the controller follow a minimum-jerk reference of at least this duration (s)
    /// to the hand target instead of the target itself (longer for a long movement, so
    /// that its peak hand speed stays within minjerk's `max_speed`).
    #[arg(long, value_name = "SECONDS")]
    min_jerk: Option<f64>,
    #[command(flatten)]
    physics: PhysicsArgs,
    #[command(flatten)]
    robot: RobotArgs,
    /// Print JSON on stdout instead of the table.
    #[arg(long)]
    json: bool,
    /// Serve the episodes to the Foxglove app over its WebSocket protocol while they
    /// run (in real time, after the first client connects), with the channels of the
    /// recording.
    #[arg(long)]
    live: bool,
    /// Address for `--live`: HOST:PORT (port 0 picks a free one).
    #[arg(long, value_name = "HOST:PORT", default_value = "127.0.0.1:8765")]
    live_address: String,
}

impl RunArgs {
    /// Defaults, then the config file, then the flags.
    fn settings(&self) -> Result<RunSettings> {
        let mut s = RunSettings::default();
        if let Some(path) = &self.config {
            RunFile::load(path)?.apply(&mut s)?;
        }
        if let Some(v) = &self.task {
            s.task = v.clone();
        }
        if let Some(v) = &self.controller {
            s.controller = v.clone();
        }
        s.params.extend(assignments("--param", "gain=10", &self.params)?);
        s.task_params.extend(assignments("--task-param", "time_limit=8", &self.task_params)?);
        s.episodes = super::settings::checked_episodes(self.episodes.unwrap_or(s.episodes))?;
        s.seed = self.seed.unwrap_or(s.seed);
        if let Some(v) = &self.out {
            s.out = v.clone();
        }
        if let Some(v) = &self.format {
            s.format = RecordingFormat::named(v)?;
        }
        s.record &= !self.no_record;
        if self.min_jerk.is_some() {
            s.min_jerk = self.min_jerk;
        }
        self.physics.apply(&mut s.sim)?;
        self.robot.apply(&mut s.robot);
        Ok(s)
    }
}

pub fn run(args: RunArgs) -> Result<()> {
    let s = args.settings()?;
    let model = load_robot(&s.robot)?;
    let mut controller = make_controller(&s.controller, &model)?;
    if let Some(duration) = s.min_jerk {
        let mut wrapped = MinJerk::new(controller, &model)?;
        wrapped.set_param("duration", duration)?;
        controller = Box::new(wrapped);
    }
    // After wrapping, so that `--param` reaches the reference's own (`max_speed`) too.
    controller.set_params(&s.params)?;
    let mut engine = Engine::new(&model, make_task_with(&s.task, &model, &s.task_params)?, s.sim)?;
    let live = if args.live { Some(start_live(&args.live_address, s.record)?) } else { None };
    let mut progress = Progress::new(s.episodes, "episodes");
    let mut all = Vec::new();
    let mut stopped = None;
    let generation = reachlab::engine::stop_generation();
    // One recorder for the run: each file closes on its own thread while the next
    // episode runs.
    let mut recorder: Option<Recorder> = None;
    for i in 0..s.episodes {
        // A stop between two episodes ends the run too.
        if reachlab::engine::stopped_since(generation) {
            stopped = Some(Error::Interrupted { time_s: 0.0 });
            break;
        }
        let seed = s.seed.wrapping_add(i);
        let file = s.record.then(|| s.out.join(format!("{}_{}_seed{seed}.mcap", s.task, s.controller)));
        if let Some(f) = file.as_deref() {
            Recorder::next_file(&mut recorder, f, live.as_ref(), s.format);
        }
        match engine.run_episode(controller.as_mut(), seed, &mut recorder) {
            Ok(mut metrics) => {
                metrics.file = file.map(|f| s.format.output(&f));
                all.push(metrics);
            }
            // Ctrl-C: the table of the episodes done, then the stop.
            Err(e @ Error::Interrupted { .. }) => {
                stopped = Some(e);
                break;
            }
            Err(e) => return Err(e),
        }
        progress.inc();
    }
    drop(progress);
    // Every file complete before the table names it.
    Recorder::close_slot(&mut recorder)?;
    if args.json {
        print_json(&all)?
    } else {
        print_table(&s, &all)?
    }
    stopped.map_or(Ok(()), Err)
}

/// Starts the live server and waits for the first client.
fn start_live(address: &str, record: bool) -> Result<LiveServer> {
    if !record {
        return Err(Error::InvalidValue {
            what: "--live".into(),
            why: "it serves the channels of the recording: drop --no-record (or `record = false`)".into(),
        });
    }
    let invalid = || Error::InvalidValue {
        what: "--live-address".into(),
        why: format!("'{address}' is not HOST:PORT (for example 127.0.0.1:8765; port 0 picks a free one)"),
    };
    let (host, port) = address.rsplit_once(':').ok_or_else(invalid)?;
    let port: u16 = port.parse().map_err(|_| invalid())?;
    let live = LiveServer::start(host, port)?;
    eprintln!(
        "live view on ws://{host}:{}: in Foxglove, Open connection → Foxglove WebSocket; waiting for a client…",
        live.port()
    );
    live.wait_for_client()?;
    eprintln!("client connected: running in real time");
    Ok(live)
}

fn success_rate(all: &[EpisodeMetrics]) -> f64 {
    all.iter().filter(|m| m.success).count() as f64 / all.len().max(1) as f64
}

fn print_json(all: &[EpisodeMetrics]) -> Result<()> {
    let episodes: Vec<_> = all
        .iter()
        .map(|m| {
            serde_json::json!({
                "seed": m.seed,
                "success": m.success,
                "final_error": m.final_error,
                "error_unit": m.error_unit,
                "steps": m.steps,
                "file": m.file,
                "time_to_success_s": m.time_to_success_s,
                "min_error": m.min_error,
                "contact_steps": m.contact_steps,
                "path_length_m": m.path_length_m,
                "max_limit_violation_rad": m.max_limit_violation_rad,
                "max_stop_correction_rad": m.max_stop_correction_rad,
                "rms_velocity_error": m.rms_velocity_error,
                "peak_command_acceleration": m.peak_command_acceleration,
                "peak_command_acceleration_ratio": m.peak_command_acceleration_ratio,
                "chatter_per_s": m.chatter_per_s,
                "chatter_stop_s": m.chatter_stop_s,
                "chatter_stop_joint": m.chatter_stop_joint,
                "acceleration_limited_fraction": m.acceleration_limited_fraction,
                "wall_time_s": m.wall_time_s,
            })
        })
        .collect();
    let out = serde_json::json!({ "episodes": episodes, "success_rate": success_rate(all) });
    out!("{out}");
    Ok(())
}

fn print_table(s: &RunSettings, all: &[EpisodeMetrics]) -> Result<()> {
    out!("task {} · controller {} · {} episodes from seed {}", s.task, s.controller, all.len(), s.seed);
    out!(
        "{:>6} {:>8} {:>6} {:>8} {:>10} {:>10} {:>7} {:>8} {:>9} {:>8}  file",
        "seed",
        "success",
        "steps",
        "t_s",
        "final_err",
        "min_err",
        "path_m",
        "contacts",
        "limit_mr",
        "qd_err"
    );
    for m in all {
        out!(
            "{:>6} {:>8} {:>6} {:>8.2} {:>10} {:>10} {:>7.3} {:>8} {:>9.2} {:>8.4}  {}",
            m.seed,
            match (m.success, m.chatter_stop_s) {
                (true, _) => "yes",
                (false, None) => "no",
                (false, Some(_)) => "stopped",
            },
            m.steps,
            m.sim_time_s,
            format!("{:.4} {}", m.final_error, m.error_unit),
            format!("{:.4} {}", m.min_error, m.error_unit),
            m.path_length_m,
            m.contact_steps,
            m.max_limit_violation_rad * 1e3,
            m.rms_velocity_error,
            m.file.as_ref().map_or("-".into(), |f| f.display().to_string())
        );
    }
    for m in all {
        if let Some(why) = m.chatter_stop_reason() {
            out!("seed {}: {why} (`--no-chatter-stop` executes it)", m.seed);
        }
    }
    let mut times: Vec<f64> = all.iter().filter_map(|m| m.time_to_success_s).collect();
    let median = reachlab::eval::median(&mut times).map_or("-".into(), |t| format!("{t:.2} s"));
    let wall: f64 = all.iter().map(|m| m.wall_time_s).sum();
    let sim: f64 = all.iter().map(|m| m.sim_time_s).sum();
    out!(
        "success {}/{} ({:.0} %) · median time to success {median} · mean final error {:.4} {} · {:.2} s simulated in {:.2} s wall",
        all.iter().filter(|m| m.success).count(),
        all.len(),
        100.0 * success_rate(all),
        all.iter().map(|m| m.final_error).sum::<f64>() / all.len().max(1) as f64,
        all.first().map_or("", |m| m.error_unit),
        sim,
        wall
    );
    Ok(())
}
