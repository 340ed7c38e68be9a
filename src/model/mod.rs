//! The robot as data: links, joints, limits and frames read from a URDF, plus its
//! kinematics (forward kinematics and geometric Jacobians, f64).
//!
//! Units: metres, radians, kilograms, kg·m², N·m, rad/s. Frames follow the URDF: each
//! link's frame is the frame of the joint that carries it.

pub mod acceleration;
mod ascent;
mod choice;
mod generated;
mod geometry;
mod hull;
mod kinematics;
mod mesh;
mod mjcf;
mod package;
mod profile;
mod repair;
mod rest;
mod stretched;
mod tcp;
mod urdf;
mod workspace;

pub use choice::{PANDA_ACCELERATION, PANDA_URDF, RobotChoice, SHIPPED_ROBOTS, UR_ACCELERATION, UR5_URDF};
pub use geometry::{Geometry, Inertial, Visual, pose32};
pub use hull::{DEFAULT_HULL_VERTICES, HULL_TOLERANCE, Hull};
pub use kinematics::{LinkPoses, manipulability};
pub use mesh::{MAX_MESH_TRIANGLES, TriangleMesh};
pub use mjcf::Attachment;
pub use package::{PACKAGE_PATH_VARS, resolve as resolve_mesh_path};
pub use profile::{Base, DEFAULT_ACCELERATION, GazeRole, RobotProfile, Roles, TCP_FRAME};
pub use repair::{DEFAULT_EFFORT, DEFAULT_VELOCITY, MIN_GYRATION, MIN_MASS, Repair};
pub use urdf::{UrdfOptions, mesh_key};
pub use workspace::{MAX_PACE, TABLE_TOP, Workspace};

use crate::error::{Error, Result, join_names};
use nalgebra::{Isometry3, Unit, Vector3};

/// Index of a link (equivalently, of its frame) in [`RobotModel::links`]. Resolve it from a
/// name once with [`RobotModel::link_id`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub usize);

/// Index of a moving joint (one degree of freedom) in model order: `q[id.0]` is its
/// position. Resolve it from a name once with [`RobotModel::joint_id`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointId(pub usize);

/// How a joint moves its child link relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (rad), within `[lower, upper]`.
    Revolute,
    /// Rotation about the axis (rad), unbounded.
    Continuous,
    /// Translation along the axis (m), within `[lower, upper]`.
    Prismatic,
    /// No motion: the child is rigidly attached.
    Fixed,
}

impl JointKind {
    /// Whether the joint has one degree of freedom.
    pub fn is_moving(self) -> bool {
        self != JointKind::Fixed
    }
}

/// Position, velocity and effort limits of one joint (from the URDF `<limit>`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (rad or m); `-inf` for a continuous joint.
    pub lower: f64,
    /// Highest position (rad or m); `+inf` for a continuous joint.
    pub upper: f64,
    /// Largest speed magnitude (rad/s or m/s).
    pub velocity: f64,
    /// Largest torque or force magnitude (N·m or N).
    pub effort: f64,
}

impl JointLimits {
    /// The limits of a fixed joint: all zero.
    pub const FIXED: Self = Self { lower: 0.0, upper: 0.0, velocity: 0.0, effort: 0.0 };

    /// `q` moved inside `[lower, upper]`.
    pub fn clamp_position(&self, q: f64) -> f64 {
        q.clamp(self.lower, self.upper)
    }

    /// The velocities (rad/s or m/s) that keep `q` within `[lower, upper]` if held for
    /// `horizon` seconds: `[(lower − q)/horizon, (upper − q)/horizon]`, widened to include
    /// 0 so a joint past a limit may always stop or return.
    pub fn velocity_bounds(&self, q: f64, horizon: f64) -> (f64, f64) {
        (((self.lower - q) / horizon).min(0.0), ((self.upper - q) / horizon).max(0.0))
    }

    /// The range random configurations are drawn from: `[lower, upper]` cut to one turn,
    /// `[−π, π]` (so a continuous joint draws from one turn), in rad or m.
    pub fn one_turn(&self) -> std::ops::RangeInclusive<f64> {
        self.lower.max(-std::f64::consts::PI)..=self.upper.min(std::f64::consts::PI)
    }

    /// How far `q` lies outside `[lower, upper]` (0 inside), in rad or m.
    pub fn violation(&self, q: f64) -> f64 {
        (self.lower - q).max(q - self.upper).max(0.0)
    }
}

/// One URDF joint (moving or fixed).
#[derive(Debug, Clone)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Motion type.
    pub kind: JointKind,
    /// Parent link.
    pub parent: LinkId,
    /// Child link.
    pub child: LinkId,
    /// Pose of the joint frame in the parent link frame at q = 0 (URDF `<origin>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame (URDF `<axis>`).
    pub axis: Unit<Vector3<f64>>,
    /// Limits (all zero for a fixed joint).
    pub limits: JointLimits,
    /// Viscous damping (N·m·s/rad or N·s/m), from URDF `<dynamics damping>`.
    pub damping: f64,
    /// The degree of freedom this joint drives, `None` for a fixed joint.
    pub dof: Option<JointId>,
}

/// One URDF link: a rigid body and its frame.
#[derive(Debug, Clone)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Mass properties (mass 0 means none were given).
    pub inertial: Inertial,
    /// Collision shapes, each with its pose in the link frame.
    pub collisions: Vec<(Isometry3<f64>, Geometry)>,
    /// Visual shapes with colours.
    pub visuals: Vec<Visual>,
}

/// A robot read from a URDF and validated: a tree of links joined by joints, with
/// ids resolved once. Links are stored parents-before-children (root first); moving
/// joints are numbered in that same depth-first order, which is the order of `q`.
#[derive(Debug, Clone)]
pub struct RobotModel {
    name: String,
    urdf: String,
    links: Vec<Link>,
    joints: Vec<Joint>,
    /// `dofs[i]` = index in `joints` of the joint driving degree of freedom i.
    dofs: Vec<usize>,
    /// What tasks and controllers need from the robot, by name ([`RobotProfile`]).
    profile: RobotProfile,
    /// The profile resolved to ids.
    roles: Roles,
    /// What was changed so the robot can be simulated.
    repairs: Vec<Repair>,
    /// The rest posture its file declares (an MJCF keyframe), by joint name; empty
    /// when it declares none. A profile without a rest posture takes it.
    keyframe: Vec<(String, f64)>,
    /// The gravity along world z its file declares (an MJCF `<option gravity>`, when the
    /// file writes one), m/s²; a profile without its own takes it.
    gravity_z: Option<f64>,
}

impl RobotModel {
    /// Reads and validates a URDF file and its meshes, with [`UrdfOptions::default`]
    /// (repairs allowed, meshes read). See [`RobotModel::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self> {
        Self::load(path, &UrdfOptions::default())
    }

    /// Reads and validates a URDF file, or an MJCF file (`.xml`, `.mjcf`: compiled to
    /// the URDF the model is built from, see `model/mjcf`): meshes with relative paths
    /// are found next to it, `package://` meshes in the packages around it and on the
    /// search path ([`resolve_mesh_path`]).
    pub fn load(path: impl AsRef<std::path::Path>, options: &UrdfOptions) -> Result<Self> {
        let path = path.as_ref();
        if is_mjcf(path) {
            return Self::load_mjcf(path, options);
        }
        if let Some(a) = options.attach.first() {
            return Err(Error::InvalidValue {
                what: format!("attach {}", a.mjcf.display()),
                why: format!("applies only to an MJCF model, and {} is a URDF", path.display()),
            });
        }
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            action: "cannot read URDF",
            path: path.to_path_buf(),
            source,
        })?;
        urdf::parse(&text, path.parent(), options)
    }

    /// Parses and validates URDF text (meshes only from `package://` search paths,
    /// absolute paths and [`UrdfOptions::embedded`]): unique link and joint names,
    /// exactly one root, a tree, unit-normalisable axes, `lower ≤ upper`, and only
    /// revolute, continuous, prismatic or fixed joints. What a simulator needs and real
    /// URDFs often lack (masses, valid inertias, velocity and effort limits) is repaired
    /// and listed in [`RobotModel::repairs`], or refused with [`UrdfOptions::strict`].
    /// Its roles are [`RobotProfile::inferred`] until [`RobotModel::with_profile`] gives others.
    pub fn from_urdf_str_with(text: &str, options: &UrdfOptions) -> Result<Self> {
        urdf::parse(text, None, options)
    }

    /// An MJCF file: its URDF (written by `model/mjcf`) read with its meshes, what the
    /// compilation changed listed among the repairs, its keyframe kept as the rest.
    fn load_mjcf(path: &std::path::Path, options: &UrdfOptions) -> Result<Self> {
        let compiled = mjcf::compile(path, options)?;
        let mut with_meshes = options.clone();
        with_meshes.embedded.extend(compiled.meshes);
        let mut model = urdf::parse(&compiled.urdf, path.parent(), &with_meshes)?;
        let mut repairs = compiled.repairs;
        repairs.append(&mut model.repairs);
        model.repairs = repairs;
        model.keyframe = compiled.keyframe;
        model.gravity_z = compiled.gravity_z;
        Ok(model)
    }

    /// [`RobotModel::from_urdf_str_with`] with [`UrdfOptions::default`].
    pub fn from_urdf_str(text: &str) -> Result<Self> {
        Self::from_urdf_str_with(text, &UrdfOptions::default())
    }

    /// What was changed, while reading the URDF, so the robot can be simulated (empty
    /// for a well-kept URDF); each a warning to show the user.
    pub fn repairs(&self) -> &[Repair] {
        &self.repairs
    }

    /// The model without collision geometry (visuals and mass properties kept): what a
    /// physics step costs without contact detection, for benchmarks.
    pub fn without_collisions(mut self) -> Self {
        self.links.iter_mut().for_each(|l| l.collisions.clear());
        self
    }

    /// Every mesh the model's links use, by [`mesh_key`], each once.
    pub fn meshes(&self) -> std::collections::BTreeMap<String, &std::sync::Arc<TriangleMesh>> {
        let shapes = self
            .links
            .iter()
            .flat_map(|l| l.collisions.iter().map(|c| &c.1).chain(l.visuals.iter().map(|v| &v.geometry)));
        shapes
            .filter_map(|g| match g {
                Geometry::Mesh { filename, scale, mesh: Some(mesh) } => Some((mesh_key(filename, scale), mesh)),
                _ => None,
            })
            .collect()
    }

    /// The built-in humanoid (`assets/humanoid.urdf`, compiled into the crate): torso
    /// yaw/pitch, a 7-DoF right arm, neck pan/tilt, eyes tilt/version; 13 DoF.
    /// Its roles are [`RobotProfile::humanoid`].
    pub fn humanoid() -> Result<Self> {
        Self::from_urdf_str(HUMANOID_URDF)?.with_profile(RobotProfile::humanoid())
    }

    /// The built-in humanoid's robot name (`reachlab_humanoid`).
    pub fn humanoid_name() -> &'static str {
        "reachlab_humanoid"
    }

    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF text this model was read from (recorded with every episode).
    pub fn urdf(&self) -> &str {
        &self.urdf
    }

    /// Number of degrees of freedom n (length of q).
    pub fn dof(&self) -> usize {
        self.dofs.len()
    }

    /// All links, root first, parents before children.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// One link (`None` for an id from another model).
    pub fn link(&self, id: LinkId) -> Option<&Link> {
        self.links.get(id.0)
    }

    /// All joints, moving and fixed, in the order their child links are stored.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The joint driving degree of freedom `id` (`None` for an id from another model).
    pub fn joint(&self, id: JointId) -> Option<&Joint> {
        self.dofs.get(id.0).map(|&j| &self.joints[j])
    }

    /// Names of the moving joints in model order (the order of q).
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.dofs.iter().map(|&j| self.joints[j].name.as_str())
    }

    /// Limits of every moving joint in model order.
    pub fn limits(&self) -> impl Iterator<Item = &JointLimits> {
        self.dofs.iter().map(|&j| &self.joints[j].limits)
    }

    /// Resolves a link (frame) name, or says which names exist.
    pub fn link_id(&self, name: &str) -> Result<LinkId> {
        self.links.iter().position(|l| l.name == name).map(LinkId).ok_or_else(|| Error::UnknownFrame {
            name: name.to_string(),
            valid: join_names(self.links.iter().map(|l| l.name.as_str())),
        })
    }

    /// Resolves a moving-joint name, or says which names exist.
    pub fn joint_id(&self, name: &str) -> Result<JointId> {
        self.joint_names()
            .position(|n| n == name)
            .map(JointId)
            .ok_or_else(|| Error::UnknownJoint { name: name.to_string(), valid: join_names(self.joint_names()) })
    }

    /// Checks that a joint-space vector has n finite entries.
    pub fn check_joint_vector(&self, what: &str, v: &[f64]) -> Result<()> {
        if v.len() != self.dof() {
            return Err(Error::Dimension { what: what.to_string(), got: v.len(), expected: self.dof() });
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(Error::InvalidValue {
                what: format!("{what}[{i}] ({})", self.joints[self.dofs[i]].name),
                why: format!("{} is not a finite number", v[i]),
            });
        }
        Ok(())
    }

    /// q = 0 moved into the joint limits (rad or m, model order): the reference
    /// configuration collision checks and inferences start from.
    pub fn zero_configuration(&self) -> Vec<f64> {
        self.limits().map(|l| l.clamp_position(0.0)).collect()
    }

    /// `link` and the links above it, up to the root.
    pub fn ancestors(&self, link: LinkId) -> impl Iterator<Item = LinkId> + '_ {
        std::iter::successors(Some(link), |l| self.links[l.0].parent_joint.map(|j| self.joints[j].parent))
    }

    /// The middle of every joint's range, clamped to 0 for unbounded joints (rad or m).
    pub fn mid_configuration(&self) -> Vec<f64> {
        self.limits()
            .map(|l| if l.lower.is_finite() && l.upper.is_finite() { 0.5 * (l.lower + l.upper) } else { 0.0 })
            .collect()
    }
}

/// Whether `path` names an MJCF file (`.xml` or `.mjcf`), not a URDF.
pub fn is_mjcf(path: &std::path::Path) -> bool {
    path.extension().is_some_and(|e| e == "xml" || e == "mjcf")
}

/// The humanoid URDF shipped in `assets/`, compiled in so the binary runs from anywhere.
pub const HUMANOID_URDF: &str = include_str!("../../assets/humanoid.urdf");
