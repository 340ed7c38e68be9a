//! Settings of `reachlab run`: defaults, then a TOML file (`--config`), then flags.

use clap::Args;
use reachlab::model::RobotChoice;
use reachlab::record::RecordingFormat;
use reachlab::sim::SimConfig;
use reachlab::{Error, Result, RobotModel};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Everything a run needs; each default lives in [`RunSettings::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct RunSettings {
    pub task: String,
    pub controller: String,
    pub params: BTreeMap<String, String>,
    /// Task settings by name, each a JSON value (`tasks::make_task_with`).
    pub task_params: BTreeMap<String, String>,
    pub episodes: u64,
    pub seed: u64,
    pub out: PathBuf,
    pub record: bool,
    /// How episodes are recorded: Foxglove's MCAP or a ROS 2 bag.
    pub format: RecordingFormat,
    /// Wrap the controller in a minimum-jerk reference of this duration (s).
    pub min_jerk: Option<f64>,
    /// Physics settings (`dt`, `substeps`, `solver_iterations`, `split_branches`,
    /// `contact_prediction` and `contact_recycling` can be set).
    pub sim: SimConfig,
    /// The robot.
    pub robot: RobotChoice,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self {
            task: "reach".into(),
            controller: "transpose".into(),
            params: BTreeMap::new(),
            task_params: BTreeMap::new(),
            episodes: 5,
            seed: 0,
            out: PathBuf::from("logs"),
            record: true,
            format: RecordingFormat::Foxglove,
            min_jerk: None,
            sim: SimConfig::default(),
            robot: RobotChoice::default(),
        }
    }
}

/// The TOML file: any subset of the settings, and any `SimConfig` field by name (the
/// same parser as the flags and a recording's header), for example
///
/// ```toml
/// task = "reach"
/// controller = "dls"
/// episodes = 20
/// seed = 100
/// out = "logs/dls"
/// record = true
/// format = "ros2"     # optional: ROS 2 bags instead of Foxglove MCAP files
/// min_jerk = 1.0      # optional: follow a minimum-jerk reference of 1 s
/// robot = "panda"     # optional: as --robot (with hand, base_link, gaze, package_path, strict)
/// dt = 0.05              # optional: physics step (s)
/// substeps = 1           # optional: physics steps per control step
/// solver_iterations = 2  # optional: Rapier's substeps per physics step
/// split_branches = true  # optional: the head as a multibody of its own
/// contact_prediction = 0.01  # optional: speculative-contact distance (m)
/// contact_recycling = true   # optional: let Rapier reuse contact points
/// pgs_iterations = 8     # optional: any other SimConfig field too
/// [params]
/// lambda = 0.05
/// gain = 5.0
/// [task_params]       # optional: the task's settings (`--task-param`)
/// time_limit = 8.0
/// ```
#[derive(Debug, Default, Deserialize)]
pub struct RunFile {
    task: Option<String>,
    controller: Option<String>,
    #[serde(default)]
    params: BTreeMap<String, toml::Value>,
    #[serde(default)]
    task_params: BTreeMap<String, toml::Value>,
    episodes: Option<u64>,
    seed: Option<u64>,
    out: Option<PathBuf>,
    record: Option<bool>,
    format: Option<RecordingFormat>,
    min_jerk: Option<f64>,
    robot: Option<String>,
    hand: Option<String>,
    base_link: Option<String>,
    gaze: Option<String>,
    #[serde(default)]
    package_path: Vec<PathBuf>,
    strict: Option<bool>,
    /// Every other key is a simulator setting (`SimConfig`'s fields), checked by
    /// [`SimConfig::with_settings`].
    #[serde(flatten)]
    sim: BTreeMap<String, toml::Value>,
}

/// The run file's own keys (the simulator's come from `SimConfig`).
const RUN_KEYS: &str = "task, controller, episodes, seed, out, record, format, min_jerk, robot, hand, base_link, gaze, package_path, strict, [params], [task_params]";

impl RunFile {
    /// Reads and parses a run file; errors name the file and the bad key or value.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            action: "cannot read config",
            path: path.to_path_buf(),
            source,
        })?;
        let invalid = |why: String| Error::InvalidValue {
            what: format!("config '{}'", path.display()),
            why: format!("{why}; valid keys: {RUN_KEYS}, and the simulator settings of `SimConfig`"),
        };
        let file: Self = toml::from_str(&text).map_err(|e| invalid(e.to_string().trim_end().to_string()))?;
        // Unknown keys land among the simulator settings: check them here, by name.
        let sim = file.sim_settings();
        SimConfig::default().with_settings(&sim).map_err(|e| invalid(e.to_string()))?;
        Ok(file)
    }

    /// The simulator settings of the file, as JSON text by name.
    fn sim_settings(&self) -> BTreeMap<String, String> {
        as_json(&self.sim)
    }

    /// Applies the file's values over `settings`.
    pub fn apply(self, settings: &mut RunSettings) -> Result<()> {
        settings.sim = settings.sim.with_settings(&self.sim_settings())?;
        if let Some(v) = self.task {
            settings.task = v;
        }
        if let Some(v) = self.controller {
            settings.controller = v;
        }
        settings.params.extend(as_json(&self.params));
        settings.task_params.extend(as_json(&self.task_params));
        if let Some(v) = self.episodes {
            settings.episodes = v;
        }
        if let Some(v) = self.seed {
            settings.seed = v;
        }
        if let Some(v) = self.out {
            settings.out = v;
        }
        if let Some(v) = self.record {
            settings.record = v;
        }
        if let Some(v) = self.format {
            settings.format = v;
        }
        if self.min_jerk.is_some() {
            settings.min_jerk = self.min_jerk;
        }
        settings.robot.overlay(RobotChoice {
            robot: self.robot.unwrap_or_default(),
            hand: self.hand,
            base_link: self.base_link,
            gaze: self.gaze,
            package_path: self.package_path,
            strict: self.strict.unwrap_or(false),
        });
        Ok(())
    }
}

/// The physics flags `reachlab run` and `reachlab eval` share.
#[derive(Args, Debug, Clone, Default)]
pub struct PhysicsArgs {
    /// Physics step (s) [default: 0.02].
    #[arg(long)]
    dt: Option<f64>,
    /// Physics steps per control step; the control period is dt × substeps [default: 1].
    #[arg(long)]
    substeps: Option<u32>,
    /// Rapier solver iterations per physics step, each a substep that re-linearises the
    /// contacts (`SimConfig::solver_iterations`) [default: 1].
    #[arg(long)]
    solver_iterations: Option<u32>,
    /// Simulate each side branch of the robot (the humanoid's head) as a multibody of
    /// its own (`SimConfig::split_branches`; the default).
    #[arg(long)]
    split_branches: bool,
    /// Keep every branch on the trunk's multibody (how older recordings ran).
    #[arg(long, conflicts_with = "split_branches")]
    no_split_branches: bool,
    /// Distance (m) within which Rapier keeps speculative contacts, in [0, 0.1]
    /// (`SimConfig::contact_prediction`) [default: 0.02].
    #[arg(long)]
    contact_prediction: Option<f64>,
    /// Let Rapier keep a contact pair's old points while the pair moves less than 5 cm,
    /// as Rapier does by default (`SimConfig::contact_recycling`; off unless given).
    #[arg(long)]
    contact_recycling: bool,
    /// Collide each collision mesh as its convex decomposition (VHACD) instead of its
    /// convex hull (`SimConfig::convex_decomposition`).
    #[arg(long)]
    convex_decomposition: bool,
    /// Most vertices of a collision mesh's convex hull, 8 to 4096, or 0 for exact hulls
    /// (`SimConfig::hull_vertices`) [default: 64].
    #[arg(long, value_name = "N")]
    hull_vertices: Option<u32>,
    /// Check every pair of links a joint does not join for self-collision, including
    /// the pairs sampling shows always touch or never come near
    /// (`SimConfig::sampled_collision_pairs` off).
    #[arg(long)]
    no_sampled_collision_pairs: bool,
    /// Without Rapier's continuous collision detection (`SimConfig::continuous_collision`
    /// off).
    #[arg(long)]
    no_continuous_collision: bool,
    /// Bound every joint's command change per tick by its acceleration limit (the robot
    /// profile's), with braking room before each stop (`SimConfig::acceleration_limits`;
    /// the default).
    #[arg(long)]
    acceleration_limits: bool,
    /// Let commands change as fast as the controller asks (how older recordings ran).
    #[arg(long, conflicts_with = "acceleration_limits")]
    no_acceleration_limits: bool,
    /// End an episode in a protective stop at the first command that would reverse a
    /// joint's command more than 3 times within one second (`SimConfig::chatter_stop`; the
    /// default).
    #[arg(long)]
    chatter_stop: bool,
    /// Execute every command however it chatters (how older recordings ran).
    #[arg(long, conflicts_with = "chatter_stop")]
    no_chatter_stop: bool,
}

impl PhysicsArgs {
    /// Sets the given flags in `sim` ([`SimConfig::with_settings`]), leaving the rest.
    pub fn apply(&self, sim: &mut SimConfig) -> Result<()> {
        let mut given = BTreeMap::new();
        let mut set = |key: &str, value: Option<String>| {
            if let Some(v) = value {
                given.insert(key.to_string(), v);
            }
        };
        set("dt", self.dt.map(|v| v.to_string()));
        set("substeps", self.substeps.map(|v| v.to_string()));
        set("solver_iterations", self.solver_iterations.map(|v| v.to_string()));
        set("split_branches", self.split_branches.then(|| "true".into()));
        set("split_branches", self.no_split_branches.then(|| "false".into()));
        set("contact_prediction", self.contact_prediction.map(|v| v.to_string()));
        set("contact_recycling", self.contact_recycling.then(|| "true".into()));
        set("convex_decomposition", self.convex_decomposition.then(|| "true".into()));
        set("hull_vertices", self.hull_vertices.map(|v| v.to_string()));
        set("sampled_collision_pairs", self.no_sampled_collision_pairs.then(|| "false".into()));
        set("continuous_collision", self.no_continuous_collision.then(|| "false".into()));
        set("acceleration_limits", self.acceleration_limits.then(|| "true".into()));
        set("acceleration_limits", self.no_acceleration_limits.then(|| "false".into()));
        set("chatter_stop", self.chatter_stop.then(|| "true".into()));
        set("chatter_stop", self.no_chatter_stop.then(|| "false".into()));
        *sim = sim.with_settings(&given)?;
        Ok(())
    }
}

/// Most episodes one `run` or one eval cell takes: a million (about 14 hours of the
/// humanoid's `reach` on one core); more is a typo, and an eval keeps a seed per episode.
pub const MAX_EPISODES: u64 = 1_000_000;

/// `episodes` if it is 1 to [`MAX_EPISODES`], else the error saying so.
pub fn checked_episodes(episodes: u64) -> reachlab::Result<u64> {
    if (1..=MAX_EPISODES).contains(&episodes) {
        Ok(episodes)
    } else {
        Err(reachlab::Error::InvalidValue {
            what: format!("--episodes {episodes}"),
            why: format!("give 1 to {MAX_EPISODES} episodes"),
        })
    }
}

/// The robot flags `run`, `eval` and `bench` share ([`RobotChoice`]).
#[derive(Args, Debug, Clone, Default)]
pub struct RobotArgs {
    /// The robot: humanoid (default), panda, ur5, a URDF file, an MJCF file (.xml), or a robot profile (.toml).
    #[arg(long)]
    robot: Option<String>,
    /// For a URDF: the hand frame [default: the end of its longest chain, above any fingers].
    #[arg(long, value_name = "LINK")]
    hand: Option<String>,
    /// For a URDF: the link the arm starts from [default: the root].
    #[arg(long = "base", value_name = "LINK")]
    base_link: Option<String>,
    /// For a URDF: the gaze frame (its +x the line of sight).
    #[arg(long, value_name = "LINK")]
    gaze: Option<String>,
    /// A directory searched for `package://` packages (repeatable; before
    /// $REACHLAB_PACKAGE_PATH and $ROS_PACKAGE_PATH).
    #[arg(long = "package-path", value_name = "DIR")]
    package_path: Vec<PathBuf>,
    /// Refuse a URDF that needs repairs instead of repairing it.
    #[arg(long)]
    strict: bool,
}

impl RobotArgs {
    /// The flags over `choice` (a run file's).
    pub fn apply(&self, choice: &mut RobotChoice) {
        choice.overlay(RobotChoice {
            robot: self.robot.clone().unwrap_or_default(),
            hand: self.hand.clone(),
            base_link: self.base_link.clone(),
            gaze: self.gaze.clone(),
            package_path: self.package_path.clone(),
            strict: self.strict,
        });
    }

    /// The robot the flags name, loaded; says on stderr what was repaired and which
    /// hand frame was chosen for it.
    /// The robot named `robot` (as `--robot` takes it) with these flags' other settings
    /// (package path, strict).
    pub fn load_named(&self, robot: &str) -> Result<RobotModel> {
        let mut choice = RobotChoice::named(robot);
        self.apply(&mut choice);
        load_robot(&choice)
    }

    /// Whether a robot was named (`--robot`).
    pub fn given(&self) -> bool {
        self.robot.is_some()
    }

    pub fn load(&self) -> Result<RobotModel> {
        let mut choice = RobotChoice::default();
        self.apply(&mut choice);
        load_robot(&choice)
    }
}

/// Loads a robot, saying on stderr what was repaired and, for a bare URDF, which hand
/// frame was chosen.
pub fn load_robot(choice: &RobotChoice) -> Result<RobotModel> {
    let model = choice.load()?;
    for repair in model.repairs() {
        eprintln!("warning: {} repaired: {repair} (--strict refuses)", model.name());
    }
    if choice.robot.ends_with(".urdf") && choice.hand.is_none() {
        eprintln!(
            "note: robot '{}': hand frame '{}', the end of its longest chain above any fingers ({} joints); choose another with --hand",
            model.name(),
            model.profile().hand,
            model.profile().arm_joints.len()
        );
    }
    Ok(model)
}

/// The `NAME=VALUE` arguments given to `flag` (`--param`, `--task-param`, `--sim`), by
/// name, each value as text (JSON for parameters and settings: `10`, `true`,
/// `[0.4,0.1,0.3]`), which the controller, task or `SimConfig` checks; `example` shows
/// the form in the error for an argument without `=`.
pub fn assignments(flag: &str, example: &str, given: &[String]) -> Result<BTreeMap<String, String>> {
    given
        .iter()
        .map(|text| {
            let (name, value) = text.split_once('=').ok_or_else(|| Error::InvalidValue {
                what: format!("{flag} '{text}'"),
                why: format!("expected NAME=VALUE, for example {example}"),
            })?;
            Ok((name.trim().to_string(), value.trim().to_string()))
        })
        .collect()
}

/// TOML values by name as JSON text, as the settings parsers take them.
fn as_json(values: &BTreeMap<String, toml::Value>) -> BTreeMap<String, String> {
    values.iter().map(|(k, v)| (k.clone(), serde_json::to_string(v).unwrap_or_default())).collect()
}
