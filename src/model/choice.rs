//! Which robot to run: a shipped name, a URDF with its roles named on the command line,
//! or a robot profile file. What `--robot` and the gym's `robot` setting take.

use super::{Base, GazeRole, RobotModel, RobotProfile, UrdfOptions, package};
use crate::error::{Error, Result, join_names};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The robots compiled into reachlab: `humanoid` (the default), and primitive-geometry
/// models of the Franka Panda and the UR5 (`assets/`).
pub const SHIPPED_ROBOTS: [&str; 3] = ["humanoid", "panda", "ur5"];

/// A robot to load, as the command line and the gym name it. A robot profile file
/// (`robot = "arm.toml"`) names the URDF and the roles of its frames and joints:
///
/// ```toml
/// urdf = "package://example-robot-data/robots/panda_description/urdf/panda.urdf"
/// hand = "panda_hand"                 # the end-effector frame
/// base_link = "panda_link0"           # optional: where the arm starts (default the root)
/// shoulder = "panda_link1"            # optional: what reach targets are drawn about
/// package_path = ["../share"]         # optional: searched for package:// (relative to this file)
/// positioning_joints = ["panda_joint1", "panda_joint2", "panda_joint4"]  # optional
/// gaze = { frame = "camera", joints = ["pan", "tilt"] }   # optional
/// base = { xyz = [0, 0, 0], rpy = [0, 0, 0] }             # optional: the robot's world pose
/// [rest]                              # by joint, rad or m; others 0; without [rest]: inferred
/// panda_joint4 = -2.356
/// [acceleration_limits]               # rad/s² or m/s² by joint (others DEFAULT_ACCELERATION)
/// panda_joint2 = 7.5
/// [controllers.dls]                   # the robot's own controller parameters (--param over them)
/// lambda = 0.06
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotChoice {
    /// A shipped name ([`SHIPPED_ROBOTS`]), a URDF file (`.urdf`), an MJCF file (`.xml`,
    /// `.mjcf`), or a robot profile (`.toml`, see [`RobotChoice::load`]). Empty means
    /// `humanoid`.
    pub robot: String,
    /// For a URDF: the hand frame (default: the end of its longest chain, above any fingers).
    pub hand: Option<String>,
    /// For a URDF: the link the arm starts from; the arm is the joints between it and
    /// the hand (default: the root).
    pub base_link: Option<String>,
    /// For a URDF: the gaze frame (its +x the line of sight), aimed by the joints on its
    /// chain that are not the arm's. Default none.
    pub gaze: Option<String>,
    /// Directories searched first for `package://` packages.
    pub package_path: Vec<PathBuf>,
    /// Refuse a URDF that needs repairs ([`UrdfOptions::strict`]).
    pub strict: bool,
}

/// A robot profile file (TOML): the URDF and the roles of its frames and joints (see
/// [`RobotChoice`]).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProfileFile {
    /// The robot's URDF or MJCF file (`mjcf = ` reads the same).
    #[serde(alias = "mjcf")]
    urdf: String,
    /// MJCF files attached below its bodies (`[[attach]]`: `mjcf`, `body`, `prefix`).
    #[serde(default)]
    attach: Vec<super::Attachment>,
    /// The robot's own gravity along z (m/s²), replacing the simulator's.
    gravity_z: Option<f64>,
    hand: Option<String>,
    base_link: Option<String>,
    arm_joints: Option<Vec<String>>,
    shoulder: Option<String>,
    gaze: Option<GazeRole>,
    #[serde(default)]
    rest: BTreeMap<String, f64>,
    #[serde(default)]
    postures: BTreeMap<String, BTreeMap<String, f64>>,
    #[serde(default)]
    positioning_joints: Vec<String>,
    #[serde(default)]
    base: Base,
    #[serde(default)]
    acceleration_limits: BTreeMap<String, f64>,
    tcp: Option<[f64; 3]>,
    /// `[controllers.NAME]`: the robot's own parameters of controller NAME.
    #[serde(default)]
    controllers: BTreeMap<String, BTreeMap<String, toml::Value>>,
    #[serde(default)]
    package_path: Vec<PathBuf>,
    #[serde(default)]
    strict: bool,
}

impl RobotChoice {
    /// The choice of a robot by name, file or profile, with everything else default.
    pub fn named(robot: &str) -> Self {
        Self { robot: robot.to_string(), ..Self::default() }
    }

    /// `over` given over this choice, as command-line flags over a run file: each name
    /// `over` gives replaces this one, its package path comes after this one's, and
    /// `strict` holds if either says so.
    pub fn overlay(&mut self, over: RobotChoice) {
        if !over.robot.is_empty() {
            self.robot = over.robot;
        }
        for (value, slot) in
            [(over.hand, &mut self.hand), (over.base_link, &mut self.base_link), (over.gaze, &mut self.gaze)]
        {
            if value.is_some() {
                *slot = value;
            }
        }
        self.package_path.extend(over.package_path);
        self.strict |= over.strict;
    }

    /// Loads the robot with its roles:
    ///
    /// - `humanoid`, `panda`, `ur5`: the shipped models and their profiles (the Panda's
    ///   hand is `panda_hand`, its rest the "ready" posture; the UR5's hand is `ee_link`,
    ///   its rest elbow-up with the tool pointing down);
    /// - a `.urdf` file: its meshes found next to it and on the package path, its roles
    ///   from `hand`, `base_link` and `gaze`, or [`RobotProfile::inferred`], a TCP inferred
    ///   from the hand's collision geometry (`model/tcp.rs`) and an inferred rest posture
    ///   ([`RobotModel::with_profile_and_inferred_rest`]);
    /// - a `.toml` robot profile (see [`RobotChoice`]): the URDF it names (a path
    ///   relative to the file, or `package://`), its roles, rest posture and base pose.
    ///
    /// Every name is checked against the URDF: an unknown link or joint is an error that
    /// lists the valid ones.
    pub fn load(&self) -> Result<RobotModel> {
        let options =
            UrdfOptions { strict: self.strict, package_path: self.package_path.clone(), ..UrdfOptions::default() };
        let robot = if self.robot.is_empty() { "humanoid" } else { self.robot.as_str() };
        let arm: Option<ShippedArm> = match robot {
            "panda" => Some((PANDA_URDF, panda_profile)),
            "ur5" => Some((UR5_URDF, ur5_profile)),
            _ => None,
        };
        if robot == "humanoid" || arm.is_some() {
            self.refuse_role_flags(robot)?;
        }
        if robot == "humanoid" {
            return RobotModel::humanoid();
        }
        if let Some((urdf, profile)) = arm {
            let model = RobotModel::from_urdf_str_with(urdf, &options)?;
            let profile = profile(&model);
            return model.with_profile(profile);
        }
        let path = Path::new(robot);
        match path.extension().and_then(|e| e.to_str()) {
            Some("urdf" | "xml" | "mjcf") => {
                let model = RobotModel::load(path, &options)?;
                let profile = match &self.hand {
                    Some(hand) => RobotProfile::for_hand(&model, hand, self.base_link.as_deref())?,
                    None if self.base_link.is_some() => {
                        return Err(self.flag_error("--base", "needs --hand: the arm runs from the base to the hand"));
                    }
                    None => RobotProfile::inferred(&model),
                };
                let mut profile = match &self.gaze {
                    Some(frame) => profile.with_gaze(&model, frame)?,
                    None => profile,
                };
                profile.tcp = super::tcp::infer(&model, model.link_id(&profile.hand)?)?;
                model.with_profile_and_inferred_rest(profile)
            }
            Some("toml") => {
                self.refuse_role_flags(robot)?;
                load_profile(path, &self.package_path, self.strict)
            }
            _ => Err(Error::UnknownName {
                kind: "robot",
                name: robot.to_string(),
                valid: format!(
                    "{}, a URDF file (.urdf), an MJCF file (.xml, .mjcf), a robot profile (.toml)",
                    join_names(SHIPPED_ROBOTS.into_iter())
                ),
            }),
        }
    }

    /// Role flags apply to a bare URDF only: a shipped robot or a profile names its own.
    fn refuse_role_flags(&self, robot: &str) -> Result<()> {
        for (flag, given) in [("--hand", &self.hand), ("--base", &self.base_link), ("--gaze", &self.gaze)] {
            if given.is_some() {
                return Err(self.flag_error(
                    flag,
                    &format!("applies to a URDF file; '{robot}' names its own roles (write a profile to change them)"),
                ));
            }
        }
        Ok(())
    }

    fn flag_error(&self, flag: &str, why: &str) -> Error {
        Error::InvalidValue { what: format!("{flag} for robot '{}'", self.robot), why: why.to_string() }
    }
}

/// Reads a robot profile file and the URDF it names.
fn load_profile(path: &Path, package_path: &[PathBuf], strict: bool) -> Result<RobotModel> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        action: "cannot read robot profile",
        path: path.to_path_buf(),
        source,
    })?;
    let invalid = |why: String| Error::InvalidValue { what: format!("robot profile '{}'", path.display()), why };
    let file: ProfileFile = toml::from_str(&text).map_err(|e| invalid(e.to_string().trim_end().to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let search: Vec<PathBuf> =
        package_path.iter().cloned().chain(file.package_path.iter().map(|p| dir.join(p))).collect();
    // A path relative to the profile, or a `package://` one.
    let resolve = |p: &str, what: &str| -> Result<PathBuf> {
        if p.starts_with("package://") { package::resolve(p, what, Some(dir), &search) } else { Ok(dir.join(p)) }
    };
    let urdf = resolve(&file.urdf, "(the profile's urdf)")?;
    let attach = file
        .attach
        .iter()
        .map(|a| {
            Ok(super::Attachment { mjcf: resolve(&a.mjcf.to_string_lossy(), "(the profile's attach)")?, ..a.clone() })
        })
        .collect::<Result<Vec<_>>>()?;
    let options =
        UrdfOptions { strict: strict || file.strict, package_path: search.clone(), attach, ..UrdfOptions::default() };
    let model = RobotModel::load(&urdf, &options)?;
    let mut profile = match &file.hand {
        Some(hand) => RobotProfile::for_hand(&model, hand, file.base_link.as_deref())?,
        None => RobotProfile::inferred(&model),
    };
    if let Some(arm) = file.arm_joints {
        profile.arm_joints = arm;
    }
    if let Some(shoulder) = file.shoulder {
        profile.shoulder = shoulder;
    }
    profile.gaze = file.gaze;
    profile.rest = file.rest.into_iter().collect();
    profile.postures = file.postures.into_iter().map(|(name, p)| (name, p.into_iter().collect())).collect();
    profile.positioning_joints = file.positioning_joints;
    profile.base = file.base;
    profile.acceleration_limits = file.acceleration_limits.into_iter().collect();
    profile.gravity_z = file.gravity_z;
    profile.controllers = file
        .controllers
        .into_iter()
        .map(|(name, params)| (name, params.into_iter().map(|(p, v)| (p, v.to_string())).collect()))
        .collect();
    // A profile's TCP, else an MJCF grip or pinch site fixed below its hand.
    profile.tcp = match file.tcp {
        Some(tcp) => Some(tcp),
        None => super::tcp::site(&model, model.link_id(&profile.hand)?)?,
    };
    model.with_profile_and_inferred_rest(profile)
}

/// A shipped arm: its URDF and its roles.
type ShippedArm = (&'static str, fn(&RobotModel) -> RobotProfile);

/// The shipped Panda (`assets/panda.urdf`).
pub const PANDA_URDF: &str = include_str!("../../assets/panda.urdf");
/// The shipped UR5 (`assets/ur5.urdf`).
pub const UR5_URDF: &str = include_str!("../../assets/ur5.urdf");

/// The Panda's roles: hand `panda_hand`, rest Franka's "ready" posture
/// (0, −π/4, 0, −3π/4, 0, π/2, π/4), positioning joints 1, 2 and 4.
fn panda_profile(model: &RobotModel) -> RobotProfile {
    let pi = std::f64::consts::PI;
    let mut profile = RobotProfile::inferred(model);
    profile.hand = "panda_hand".into();
    profile.rest = [
        ("panda_joint2", -pi / 4.0),
        ("panda_joint4", -3.0 * pi / 4.0),
        ("panda_joint6", pi / 2.0),
        ("panda_joint7", pi / 4.0),
    ]
    .map(|(n, v)| (n.to_string(), v))
    .to_vec();
    profile.positioning_joints = ["panda_joint1", "panda_joint2", "panda_joint4"].map(String::from).to_vec();
    profile.acceleration_limits =
        PANDA_ACCELERATION.iter().enumerate().map(|(i, a)| (format!("panda_joint{}", i + 1), *a)).collect();
    profile
}

/// The Panda's joint acceleration limits (rad/s², joints 1–7): Franka's published
/// limits (Franka Control Interface, "Limits for Panda").
pub const PANDA_ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];

/// The UR arms' joint acceleration limit (rad/s²): Universal Robots publish none (the
/// arm limits torques); their MoveIt configuration uses 5 rad/s² on every joint.
pub const UR_ACCELERATION: f64 = 5.0;

/// The UR5's roles: hand `ee_link`, rest elbow up with the tool pointing down
/// (0, −π/2, π/2, −π/2, −π/2, 0), positioning joints pan, lift and elbow.
fn ur5_profile(model: &RobotModel) -> RobotProfile {
    let half = std::f64::consts::FRAC_PI_2;
    let mut profile = RobotProfile::inferred(model);
    profile.hand = "ee_link".into();
    profile.rest =
        [("shoulder_lift_joint", -half), ("elbow_joint", half), ("wrist_1_joint", -half), ("wrist_2_joint", -half)]
            .map(|(n, v)| (n.to_string(), v))
            .to_vec();
    profile.positioning_joints =
        ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint"].map(String::from).to_vec();
    profile.acceleration_limits = model.joint_names().map(|j| (j.to_string(), UR_ACCELERATION)).collect();
    profile
}
