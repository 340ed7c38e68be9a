//! Robot roles as data: what tasks and controllers need from a robot, named once per
//! robot, so no task, controller, recorder or gym code names a link of one.

use super::{JointId, LinkId, RobotModel};
use crate::error::{Error, Result, join_names};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// The roles of a robot's frames and joints, by URDF name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotProfile {
    /// The end-effector frame: its origin is what reaching tasks place and hand
    /// objectives drive (the humanoid's `hand`).
    pub hand: String,
    /// The joints that carry the hand (arm and any torso joints): tasks perturb these
    /// at the start of an episode.
    pub arm_joints: Vec<String>,
    /// The frame that looks and the joints that aim it, if the robot has them.
    pub gaze: Option<GazeRole>,
    /// The rest posture by joint name (rad or m): where episodes start and posture
    /// objectives return. Joints it does not name rest at 0, moved into their limits.
    pub rest: Vec<(String, f64)>,
    /// Other named postures, each by joint name over the rest posture (rad or m): the
    /// humanoid's `stretched` (arm straight forward and down, elbow at its limit) is
    /// where `singular_start` begins.
    pub postures: Vec<(String, Vec<(String, f64)>)>,
    /// The frame reaching targets are drawn about (the humanoid's right shoulder,
    /// `r_upper_arm`).
    pub shoulder: String,
    /// Three arm joints that position the hand (the humanoid's shoulder pitch and roll
    /// and elbow), where a method needs a square 3×3 block of the hand's Jacobian (the
    /// extended-Jacobian controller); empty to let the method choose.
    pub positioning_joints: Vec<String>,
    /// Where the robot stands: the world pose of its root link, as a URDF `<origin>`
    /// (position m, then roll, pitch, yaw rad, fixed axes x, y, z). Forward kinematics,
    /// the simulator and the recordings' `world` frame all start there; tasks place
    /// their targets about the robot's own frames. Default zero (the humanoid's).
    #[serde(default)]
    pub base: Base,
    /// Acceleration limits by joint name (rad/s² or m/s²): how fast each joint's
    /// commanded velocity may change ([`SimConfig::acceleration_limits`](crate::sim::SimConfig::acceleration_limits)).
    /// URDF has none; joints not named get [`DEFAULT_ACCELERATION`].
    #[serde(default)]
    pub acceleration_limits: Vec<(String, f64)>,
    /// The tool centre point as an offset from the `hand` frame, in that frame (m): a
    /// gripper's fingertips rather than its flange. When given, the model gets a fixed
    /// frame [`TCP_FRAME`] there, and it is the hand every task places and every
    /// controller drives (contact tasks press with it, reach tolerances hold at it); the
    /// recordings' `/tf` and the viewers show it. `None`: the hand frame's origin.
    #[serde(default)]
    pub tcp: Option<[f64; 3]>,
    /// The robot's own gravity along world z (m/s²), which replaces the simulator's
    /// [`SimConfig::gravity_z`](crate::sim::SimConfig::gravity_z): an MJCF model's
    /// `<option gravity>` (Gymnasium's Pusher arm has none), or a profile's `gravity_z`.
    /// `None`: the simulator's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_z: Option<f64>,
    /// The robot's own controller parameters, by controller name, each a list of
    /// (parameter, value) over that controller's defaults, as `--param` gives them: a
    /// profile's `[controllers.NAME]` tables (MoveIt's per-robot `kinematics.yaml`).
    /// Every front end's controller of that name starts from them; `--param` and a
    /// recording's own parameters go over them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<(String, Vec<(String, String)>)>,
}

/// Most moving joints a finger has: a longer chain below a branching link is an arm.
pub const MAX_FINGER_JOINTS: usize = 4;

/// Name of the frame a profile's [`RobotProfile::tcp`] adds to the model.
pub const TCP_FRAME: &str = "tcp";
/// Name of the fixed joint that holds [`TCP_FRAME`] on the hand.
const TCP_JOINT: &str = "tcp_joint";

/// Acceleration limit of a joint its robot's profile does not name (rad/s² or m/s²):
/// the order of the slower joints of the Panda (7.5–20) and of what Universal Robots'
/// MoveIt configuration uses for the UR arms (5).
pub const DEFAULT_ACCELERATION: f64 = 10.0;

/// A world pose as a URDF `<origin>`: `xyz` (m) and `rpy` (rad: roll about x, pitch
/// about y, yaw about z, fixed axes, R = Rz(yaw) Ry(pitch) Rx(roll)).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Base {
    /// Position (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

impl Base {
    /// The pose as an isometry, or an error if a value is not finite.
    fn isometry(&self) -> Result<Isometry3<f64>> {
        if let Some(v) = self.xyz.iter().chain(&self.rpy).find(|v| !v.is_finite()) {
            return Err(Error::InvalidValue {
                what: "base pose of the robot profile".into(),
                why: format!("{v} is not finite; give xyz (m) and rpy (rad)"),
            });
        }
        let [x, y, z] = self.xyz;
        let [roll, pitch, yaw] = self.rpy;
        Ok(Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(roll, pitch, yaw)))
    }
}

/// A frame whose +x axis is a line of sight, and the joints that aim it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GazeRole {
    /// The camera frame (line of sight = its +x axis).
    pub frame: String,
    /// The joints a gaze controller moves (the humanoid's neck and eyes).
    pub joints: Vec<String>,
}

impl RobotProfile {
    /// The profile as the body of a robot profile file (TOML, every key but `urdf`), so
    /// an inferred profile can be frozen: `reachlab list --robot X` prints it.
    pub fn to_toml(&self) -> String {
        let names = |list: &[String]| list.iter().map(|n| format!("{n:?}")).collect::<Vec<_>>().join(", ");
        let table = |out: &mut String, title: &str, values: &[(String, f64)]| {
            if !values.is_empty() {
                out.push_str(&format!("\n[{title}]\n"));
                for (name, value) in values {
                    out.push_str(&format!("{name:?} = {value}\n"));
                }
            }
        };
        let mut out = format!(
            "hand = {:?}\nshoulder = {:?}\narm_joints = [{}]\n",
            self.hand,
            self.shoulder,
            names(&self.arm_joints)
        );
        if !self.positioning_joints.is_empty() {
            out.push_str(&format!("positioning_joints = [{}]\n", names(&self.positioning_joints)));
        }
        if self.base != Base::default() {
            out.push_str(&format!("base = {{ xyz = {:?}, rpy = {:?} }}\n", self.base.xyz, self.base.rpy));
        }
        if let Some(gaze) = &self.gaze {
            out.push_str(&format!("gaze = {{ frame = {:?}, joints = [{}] }}\n", gaze.frame, names(&gaze.joints)));
        }
        if let Some([x, y, z]) = self.tcp {
            out.push_str(&format!("tcp = [{x}, {y}, {z}]\n"));
        }
        table(&mut out, "rest", &self.rest);
        for (name, posture) in &self.postures {
            table(&mut out, &format!("postures.{name}"), posture);
        }
        table(&mut out, "acceleration_limits", &self.acceleration_limits);
        for (name, params) in &self.controllers {
            out.push_str(&format!("\n[controllers.{name}]\n"));
            for (param, value) in params {
                out.push_str(&format!("{param} = {value}\n"));
            }
        }
        out
    }

    /// This robot's own parameters of controller `name` (empty if it has none).
    pub fn controller_params(&self, name: &str) -> std::collections::BTreeMap<String, String> {
        let own = self.controllers.iter().find(|(c, _)| c == name);
        own.map(|(_, params)| params.iter().cloned().collect()).unwrap_or_default()
    }

    /// The built-in humanoid's roles: hand `hand`; arm = the torso and right-arm joints;
    /// gaze frame `gaze` aimed by the neck and eyes; rest with the forearm forward at
    /// waist height and the head tilted down toward the table. Acceleration limits are
    /// those of fast human movements by the minimum-jerk model (Flash & Hogan 1985: a
    /// move of amplitude A in time T peaks at 5.77 A/T²): the torso 10 rad/s² (1 rad in
    /// 0.75 s), the shoulder 30 (1 rad in 0.45 s), the elbow 40 (1.5 rad in 0.45 s), the
    /// neck 30, wrists and eyes 50, the ceiling for a human-like arm.
    pub fn humanoid() -> Self {
        let names = |list: &[&str]| list.iter().map(|s| s.to_string()).collect();
        Self {
            hand: "hand".into(),
            arm_joints: names(&[
                "torso_yaw",
                "torso_pitch",
                "r_shoulder_pitch",
                "r_shoulder_roll",
                "r_shoulder_yaw",
                "r_elbow",
                "r_wrist_pronation",
                "r_wrist_pitch",
                "r_wrist_yaw",
            ]),
            gaze: Some(GazeRole {
                frame: "gaze".into(),
                joints: names(&["neck_pan", "neck_tilt", "eyes_tilt", "eyes_version"]),
            }),
            rest: posture(&[
                ("torso_pitch", 0.1),
                ("r_shoulder_pitch", 0.2),
                ("r_shoulder_roll", 0.15),
                ("r_elbow", 1.3),
                ("neck_tilt", 0.5),
            ]),
            postures: vec![(
                "stretched".into(),
                posture(&[("r_shoulder_pitch", 0.9), ("r_shoulder_roll", 0.1), ("r_elbow", 0.0)]),
            )],
            shoulder: "r_upper_arm".into(),
            positioning_joints: names(&["r_shoulder_pitch", "r_shoulder_roll", "r_elbow"]),
            base: Base::default(),
            acceleration_limits: posture(&[
                ("torso_yaw", 10.0),
                ("torso_pitch", 10.0),
                ("r_shoulder_pitch", 30.0),
                ("r_shoulder_roll", 30.0),
                ("r_shoulder_yaw", 30.0),
                ("r_elbow", 40.0),
                ("r_wrist_pronation", 50.0),
                ("r_wrist_pitch", 50.0),
                ("r_wrist_yaw", 50.0),
                ("neck_pan", 30.0),
                ("neck_tilt", 30.0),
                ("eyes_tilt", 50.0),
                ("eyes_version", 50.0),
            ]),
            tcp: None,
            gravity_z: None,
            controllers: vec![],
        }
    }

    /// The roles read off a model that comes without a profile: the hand is the tip of
    /// the chain with the most moving joints (the first such leaf in model order), or,
    /// where that chain ends in a finger, the palm the fingers branch from: the lowest
    /// link above the tip with more than one child, if 1 to 4 (`MAX_FINGER_JOINTS`) moving
    /// joints lie between it and the tip and at least three above it (the Panda's
    /// `panda_hand`, Talos's `gripper_left_base_link`). The rest as
    /// [`RobotProfile::for_hand`] makes them.
    pub fn inferred(model: &RobotModel) -> Self {
        let children = |l: usize| model.joints().iter().filter(|j| j.parent.0 == l).count();
        let (tip, joints) = (0..model.links().len())
            .filter(|&l| children(l) == 0)
            .map(|l| (l, chain(model, LinkId(l), None).len()))
            .fold((0, 0), |best, (l, n)| if n > best.1 { (l, n) } else { best });
        let palm = model.ancestors(LinkId(tip)).skip(1).find(|l| children(l.0) > 1);
        let hand = palm
            .filter(|&palm| {
                let above = chain(model, palm, None).len();
                (1..=MAX_FINGER_JOINTS).contains(&(joints - above)) && above >= 3
            })
            .unwrap_or(LinkId(tip));
        Self::with_hand(model, hand, None)
    }

    /// The roles of an arm that ends at the frame `hand`: the arm is every moving joint
    /// on the way to it from `base_link` (default the root), the shoulder the link the
    /// arm's first joint moves, no gaze role, rest at 0, no other postures. An unknown
    /// frame, or a base that is not on the hand's chain, is an error naming the valid ones.
    pub fn for_hand(model: &RobotModel, hand: &str, base_link: Option<&str>) -> Result<Self> {
        let hand = model.link_id(hand)?;
        let base = base_link.map(|b| model.link_id(b)).transpose()?;
        if let Some(b) = base
            && !model.ancestors(hand).any(|l| l == b)
        {
            return Err(Error::InvalidValue {
                what: format!("base link '{}'", model.links()[b.0].name),
                why: format!(
                    "it is not on the chain from the root to the hand '{}'; links on it: [{}]",
                    model.links()[hand.0].name,
                    join_names(model.ancestors(hand).map(|l| model.links()[l.0].name.as_str()))
                ),
            });
        }
        Ok(Self::with_hand(model, hand, base))
    }

    fn with_hand(model: &RobotModel, hand: LinkId, base: Option<LinkId>) -> Self {
        let arm = chain(model, hand, base);
        let shoulder = arm
            .first()
            .and_then(|first| model.joints().iter().find(|j| &j.name == first))
            .map_or(model.links()[base.map_or(0, |b| b.0)].name.clone(), |j| model.links()[j.child.0].name.clone());
        Self {
            hand: model.links()[hand.0].name.clone(),
            arm_joints: arm,
            gaze: None,
            rest: vec![],
            postures: vec![],
            shoulder,
            positioning_joints: vec![],
            base: Base::default(),
            acceleration_limits: vec![],
            tcp: None,
            gravity_z: None,
            controllers: vec![],
        }
    }

    /// These roles with a gaze frame, aimed by the joints on its chain that are not the
    /// arm's (an unknown frame is an error listing the frames).
    pub fn with_gaze(mut self, model: &RobotModel, frame: &str) -> Result<Self> {
        let id = model.link_id(frame)?;
        let joints = chain(model, id, None).into_iter().filter(|j| !self.arm_joints.contains(j)).collect();
        self.gaze = Some(GazeRole { frame: frame.to_string(), joints });
        Ok(self)
    }
}

/// The moving joints from `base` (default the root) down to `link`, root side first.
fn chain(model: &RobotModel, link: LinkId, base: Option<LinkId>) -> Vec<String> {
    let mut joints: Vec<String> = model
        .ancestors(link)
        .take_while(|l| Some(*l) != base)
        .filter_map(|l| model.links()[l.0].parent_joint.map(|j| &model.joints()[j]))
        .filter(|j| j.dof.is_some())
        .map(|j| j.name.clone())
        .collect();
    joints.reverse();
    joints
}

/// A posture by joint name, from a literal.
fn posture(values: &[(&str, f64)]) -> Vec<(String, f64)> {
    values.iter().map(|(n, v)| (n.to_string(), *v)).collect()
}

/// A profile resolved against its model: ids and per-joint vectors, computed once.
#[derive(Debug, Clone, PartialEq)]
pub struct Roles {
    /// The hand frame.
    pub hand: LinkId,
    /// The gaze frame, if the robot has one.
    pub gaze: Option<LinkId>,
    /// Per joint (model order): whether it carries the hand.
    pub arm: Vec<bool>,
    /// Per joint (model order): whether it aims the gaze (all false without a gaze role).
    pub gaze_joints: Vec<bool>,
    /// The rest posture (rad or m, model order), inside the limits.
    pub rest: Vec<f64>,
    /// The frame reaching targets are drawn about.
    pub shoulder: LinkId,
    /// The three positioning joints (model indices), if the profile names them.
    pub positioning: Option<[usize; 3]>,
    /// World pose of the root link ([`RobotProfile::base`]).
    pub base: Isometry3<f64>,
    /// Acceleration limit of every joint (rad/s² or m/s², model order).
    pub acceleration: Vec<f64>,
}

impl Roles {
    /// Roles that name nothing yet (the hand at the root), for a model being built.
    pub(super) fn none(dof: usize) -> Self {
        let none = vec![false; dof];
        Self {
            hand: LinkId(0),
            gaze: None,
            arm: none.clone(),
            gaze_joints: none,
            rest: vec![0.0; dof],
            shoulder: LinkId(0),
            positioning: None,
            base: Isometry3::identity(),
            acceleration: vec![DEFAULT_ACCELERATION; dof],
        }
    }

    /// Resolves every name of `profile` on `model`; an unknown frame or joint is an error
    /// that lists the valid names, as is a rest value that is not finite.
    pub(super) fn resolve(model: &RobotModel, profile: &RobotProfile) -> Result<Self> {
        let mask = |names: &[String]| -> Result<Vec<bool>> {
            let mut mask = vec![false; model.dof()];
            for name in names {
                let JointId(i) = model.joint_id(name)?;
                mask[i] = true;
            }
            Ok(mask)
        };
        let zero = model.zero_configuration();
        let rest = overlay(model, &zero, "rest", &profile.rest)?;
        for (name, values) in &profile.postures {
            overlay(model, &rest, name, values)?;
        }
        if !matches!(profile.positioning_joints.len(), 0 | 3) {
            return Err(Error::InvalidValue {
                what: "positioning joints of the robot profile".into(),
                why: format!("{} joints given; give three, or none", profile.positioning_joints.len()),
            });
        }
        let mut acceleration = vec![DEFAULT_ACCELERATION; model.dof()];
        for (name, a) in &profile.acceleration_limits {
            if !(a.is_finite() && *a > 0.0) {
                return Err(Error::InvalidValue {
                    what: format!("acceleration limit of joint '{name}'"),
                    why: format!("{a} is not a positive finite acceleration (rad/s² or m/s²)"),
                });
            }
            acceleration[model.joint_id(name)?.0] = *a;
        }
        Ok(Self {
            acceleration,
            shoulder: model.link_id(&profile.shoulder)?,
            base: profile.base.isometry()?,
            positioning: match profile.positioning_joints.as_slice() {
                [a, b, c] => Some([model.joint_id(a)?.0, model.joint_id(b)?.0, model.joint_id(c)?.0]),
                _ => None,
            },
            hand: model.link_id(&profile.hand)?,
            gaze: profile.gaze.as_ref().map(|g| model.link_id(&g.frame)).transpose()?,
            arm: mask(&profile.arm_joints)?,
            gaze_joints: profile.gaze.as_ref().map_or_else(|| Ok(vec![false; model.dof()]), |g| mask(&g.joints))?,
            rest,
        })
    }
}

/// `base` with the joints `values` names set to their values, moved into the limits; an
/// unknown joint or a value that is not finite is an error naming the posture.
fn overlay(model: &RobotModel, base: &[f64], posture: &str, values: &[(String, f64)]) -> Result<Vec<f64>> {
    let mut q = base.to_vec();
    for (name, value) in values {
        if !value.is_finite() {
            return Err(Error::InvalidValue {
                what: format!("posture '{posture}', joint '{name}'"),
                why: format!("{value} is not finite"),
            });
        }
        let JointId(i) = model.joint_id(name)?;
        q[i] = model.limits().nth(i).map_or(*value, |lim| lim.clamp_position(*value));
    }
    Ok(q)
}

impl RobotModel {
    /// The model with `profile`'s roles, checked against its frames and joints. A
    /// profile with no `stretched` posture gets one inferred from the kinematics (the
    /// arm as straight as its limits allow, pointing up; `model/stretched.rs`),
    /// so `singular_start` runs on any arm.
    pub fn with_profile(mut self, profile: RobotProfile) -> Result<Self> {
        self.set_roles(profile)?;
        if !self.profile.postures.iter().any(|(name, _)| name == "stretched") {
            let values = super::stretched::infer(&self)?;
            if !values.is_empty() {
                self.profile.postures.push(("stretched".into(), values));
            }
        }
        Ok(self)
    }

    /// The model with `profile`'s roles, as [`RobotModel::with_profile`] gives them, and,
    /// if the profile names no rest posture, one inferred from the kinematics: the hand
    /// where the humanoid's rests in proportion, the arm well-conditioned, away from its
    /// limits and above the table (`model/rest.rs`). What a URDF or a profile file
    /// without `[rest]` loads with; a recording's profile replays as it was written.
    pub fn with_profile_and_inferred_rest(mut self, mut profile: RobotProfile) -> Result<Self> {
        if profile.rest.is_empty() && !self.keyframe.is_empty() {
            profile.rest = self.keyframe.clone();
        }
        if profile.gravity_z.is_none() {
            profile.gravity_z = self.gravity_z;
        }
        if profile.rest.is_empty() {
            self.set_roles(profile.clone())?;
            profile.rest = super::rest::infer(&self)?;
        }
        self.with_profile(profile)
    }

    /// Resolves `profile`'s roles on the model (adding its TCP frame) and keeps it.
    fn set_roles(&mut self, profile: RobotProfile) -> Result<()> {
        let mut resolved = profile.clone();
        if let Some(offset) = profile.tcp {
            self.put_tcp(&profile.hand, offset)?;
            resolved.hand = TCP_FRAME.to_string();
        }
        self.roles = Roles::resolve(self, &resolved)?;
        self.profile = profile;
        Ok(())
    }

    /// Puts the [`TCP_FRAME`] at `offset` (m) in the frame `hand`: a new fixed link, or
    /// the one an earlier profile put there moved. A URDF link of that name elsewhere is
    /// an error.
    fn put_tcp(&mut self, hand: &str, offset: [f64; 3]) -> Result<()> {
        let invalid = |why: String| Error::InvalidValue { what: "the profile's tcp".into(), why };
        if let Some(v) = offset.iter().find(|v| !v.is_finite()) {
            return Err(invalid(format!("{v} is not finite; give the offset from the hand frame as [x, y, z] m")));
        }
        let parent = self.link_id(hand)?;
        let origin = Isometry3::translation(offset[0], offset[1], offset[2]);
        if let Ok(existing) = self.link_id(TCP_FRAME) {
            let joint = self.links[existing.0].parent_joint.map(|j| &mut self.joints[j]);
            return match joint {
                Some(j) if j.kind == super::JointKind::Fixed && j.name == TCP_JOINT => {
                    (j.parent, j.origin) = (parent, origin);
                    Ok(())
                }
                _ => Err(invalid(format!(
                    "the URDF has a link '{TCP_FRAME}' of its own; name that frame as the hand instead"
                ))),
            };
        }
        let child = LinkId(self.links.len());
        self.links.push(super::Link {
            name: TCP_FRAME.into(),
            parent_joint: Some(self.joints.len()),
            inertial: super::Inertial::default(),
            collisions: vec![],
            visuals: vec![],
        });
        self.joints.push(super::Joint {
            name: TCP_JOINT.into(),
            kind: super::JointKind::Fixed,
            parent,
            child,
            origin,
            axis: nalgebra::Vector3::x_axis(),
            limits: super::JointLimits::FIXED,
            damping: 0.0,
            dof: None,
        });
        Ok(())
    }

    /// The name of the frame that is the hand: the profile's `hand`, or [`TCP_FRAME`]
    /// when the profile gives a `tcp`.
    pub fn hand_frame(&self) -> &str {
        &self.links[self.roles.hand.0].name
    }

    /// The roles by name.
    pub fn profile(&self) -> &RobotProfile {
        &self.profile
    }

    /// The roles resolved to ids.
    pub fn roles(&self) -> &Roles {
        &self.roles
    }

    /// The named posture of the profile over the rest posture (rad or m, model order),
    /// and which joints it sets; an error listing the postures there are.
    pub fn posture(&self, name: &str) -> Result<(Vec<f64>, Vec<bool>)> {
        let values = self.profile.postures.iter().find(|(n, _)| n == name).map(|(_, v)| v).ok_or_else(|| {
            Error::UnknownName {
                kind: "posture",
                name: name.to_string(),
                valid: join_names(self.profile.postures.iter().map(|(n, _)| n.as_str())),
            }
        })?;
        let mut set = vec![false; self.dof()];
        for (joint, _) in values {
            set[self.joint_id(joint)?.0] = true;
        }
        Ok((overlay(self, &self.roles.rest, name, values)?, set))
    }

    /// The gaze frame's name, or an error naming `needed_by` when the robot has no gaze
    /// role.
    pub fn gaze_frame(&self, needed_by: &str) -> Result<&str> {
        self.profile.gaze.as_ref().map(|g| g.frame.as_str()).ok_or_else(|| Error::MissingRole {
            robot: self.name.clone(),
            role: "gaze",
            needed_by: needed_by.to_string(),
            frames: join_names(self.links.iter().map(|l| l.name.as_str())),
        })
    }
}
