//! URDF → [`RobotModel`]: parsing with urdf-rs, then every check a simulator needs,
//! each failing with a message that names the element and says what is valid, the
//! repairs of what real URDFs get wrong ([`Repairs`]), and the meshes read.

use super::mjcf::Attachment;
use super::repair::{DEFAULT_EFFORT, DEFAULT_VELOCITY, Repairs};
use super::{
    Geometry, Joint, JointId, JointKind, JointLimits, Link, LinkId, RobotModel, RobotProfile, Roles, TriangleMesh,
    Visual, mesh, package,
};
use crate::error::{Error, Result, join_names};
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How a URDF is read: repairs or refusals, and where its meshes come from.
#[derive(Debug, Clone)]
pub struct UrdfOptions {
    /// Refuse what would otherwise be repaired ([`Repair`](super::Repair)). Default false.
    pub strict: bool,
    /// Read the mesh files (needed to simulate a robot with mesh collisions and to draw
    /// its meshes; kinematics need none). Default true.
    pub meshes: bool,
    /// Directories searched first for `package://` packages (see [`package::resolve`]).
    pub package_path: Vec<PathBuf>,
    /// Meshes already read, by [`mesh_key`]: a recording's embedded meshes, used instead
    /// of files.
    pub embedded: HashMap<String, Arc<TriangleMesh>>,
    /// For an MJCF model: files attached below its bodies (a gripper on an arm's flange).
    pub attach: Vec<Attachment>,
}

impl Default for UrdfOptions {
    fn default() -> Self {
        Self { strict: false, meshes: true, package_path: vec![], embedded: HashMap::new(), attach: vec![] }
    }
}

impl UrdfOptions {
    /// What kinematics need: no meshes (and no mass properties, which are read but
    /// unused), so a URDF whose mesh files are elsewhere still gives FK and Jacobians.
    pub fn kinematics() -> Self {
        Self { meshes: false, ..Self::default() }
    }
}

/// The key a mesh is embedded under: its URDF filename and scale.
pub fn mesh_key(filename: &str, scale: &[f64; 3]) -> String {
    format!("{filename} {} {} {}", scale[0], scale[1], scale[2])
}

/// `<texture/>` elements without a `filename`, which urdfdom ignores and urdf-rs
/// refuses: the text without them (textures play no part here).
fn without_bare_textures(text: &str) -> Cow<'_, str> {
    let mut out = String::new();
    let mut copied = 0; // text[..copied] is in `out`, or left out
    for (i, _) in text.match_indices("<texture") {
        let Some(end) = text[i..].find('>').map(|e| i + e + 1) else { break };
        let tag = &text[i..end];
        if tag.ends_with("/>") && !tag.contains("filename") {
            out.push_str(&text[copied..i]);
            copied = end;
        }
    }
    if copied == 0 {
        return Cow::Borrowed(text);
    }
    out.push_str(&text[copied..]);
    Cow::Owned(out)
}

/// Default colour of a visual without a material (grey).
const DEFAULT_RGBA: [f32; 4] = [0.7, 0.7, 0.7, 1.0];

fn invalid(msg: String) -> Error {
    Error::InvalidUrdf(msg)
}

/// Deepest element nesting a URDF may have. A URDF is at most about six levels deep
/// (robot, link, visual, geometry, mesh); the XML parser recurses per level, and 20,000
/// levels overflow its stack.
const MAX_NESTING: usize = 100;

/// Largest URDF text accepted (bytes): real robots are well under 1 MB.
pub(super) const MAX_URDF_BYTES: usize = 64 << 20;

/// Refuses XML text a parser could not survive: larger than [`MAX_URDF_BYTES`], or
/// nested deeper than `max_nesting` (counted from the tags alone, before any parsing,
/// since XML parsers recurse per level). The reason, for the caller's error.
pub(super) fn check_shape(text: &str, max_nesting: usize) -> std::result::Result<(), String> {
    if text.len() > MAX_URDF_BYTES {
        return Err(format!("the text is {} MB; at most {} MB are read", text.len() >> 20, MAX_URDF_BYTES >> 20));
    }
    let (mut depth, mut deepest) = (0usize, 0usize);
    let bytes = text.as_bytes();
    for (i, _) in text.match_indices('<') {
        match bytes.get(i + 1) {
            Some(b'/') => depth = depth.saturating_sub(1),
            Some(b'?' | b'!') => {}
            _ => {
                let end = text[i..].find('>').map_or(text.len(), |e| i + e);
                if !text[i..end].ends_with('/') {
                    depth += 1;
                    deepest = deepest.max(depth);
                }
            }
        }
        if deepest > max_nesting {
            return Err(format!("elements are nested more than {max_nesting} deep (near byte {i})"));
        }
    }
    Ok(())
}

/// The URDF attributes that hold numbers, by element (a list of them where several).
const NUMERIC: &[(&str, &[&str])] = &[
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("origin", &["xyz", "rpy"]),
    ("axis", &["xyz"]),
    ("limit", &["lower", "upper", "effort", "velocity"]),
    ("dynamics", &["damping", "friction"]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("capsule", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("color", &["rgba"]),
    ("mesh", &["scale"]),
];

/// The first numeric attribute whose value is not a list of numbers: (element,
/// attribute, value, byte offset). What the XML parser's "invalid float literal" means.
fn first_bad_number(text: &str) -> Option<(&str, &str, &str, usize)> {
    for (i, _) in text.match_indices('<') {
        let tag = &text[i + 1..text[i..].find('>').map_or(text.len(), |e| i + e)];
        let name = tag.split(|c: char| c.is_whitespace() || c == '/').next().unwrap_or("");
        let Some((_, attributes)) = NUMERIC.iter().find(|(element, _)| *element == name) else { continue };
        for attribute in *attributes {
            let Some(at) = tag.find(&format!(" {attribute}=\"")).or_else(|| tag.find(&format!("\t{attribute}=\"")))
            else {
                continue;
            };
            let start = at + attribute.len() + 3;
            let value = &tag[start..tag[start..].find('"').map_or(tag.len(), |e| start + e)];
            if value.split_whitespace().any(|v| v.parse::<f64>().is_err()) {
                return Some((name, attribute, value, i));
            }
        }
    }
    None
}

/// Reads URDF text; `urdf_dir` is the directory of its file, where relative mesh paths
/// and the packages around it are found.
pub(super) fn parse(text: &str, urdf_dir: Option<&Path>, options: &UrdfOptions) -> Result<RobotModel> {
    check_shape(text, MAX_NESTING).map_err(|why| Error::UrdfParse(format!("{why}; a URDF needs about six levels")))?;
    let mut repairs = Repairs { strict: options.strict, list: vec![], refusal: Error::InvalidUrdf };
    let robot = urdf_rs::read_from_string(&without_bare_textures(text)).map_err(|e| match first_bad_number(text) {
        Some((element, attribute, value, at)) => Error::UrdfParse(format!(
            "<{element} {attribute}=\"{value}\"> (near byte {at}) is not a number; {attribute} takes decimal numbers"
        )),
        None => Error::UrdfParse(e.to_string()),
    })?;
    if robot.links.is_empty() {
        return Err(invalid("the robot has no <link>".into()));
    }
    let link_index = unique_names("link", robot.links.iter().map(|l| l.name.as_str()))?;
    unique_names("joint", robot.joints.iter().map(|j| j.name.as_str()))?;
    let valid_links = || join_names(robot.links.iter().map(|l| l.name.as_str()));

    // Parent/child links exist; each link has at most one parent joint.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let find = |name: &str, role: &str| {
            link_index.get(name).copied().ok_or_else(|| {
                invalid(format!(
                    "joint '{}' has {role} link '{name}', which does not exist; links: [{}]",
                    j.name,
                    valid_links()
                ))
            })
        };
        let parent = find(&j.parent.link, "parent")?;
        let child = find(&j.child.link, "child")?;
        if parent == child {
            return Err(invalid(format!("joint '{}' connects link '{}' to itself", j.name, j.parent.link)));
        }
        if let Some(other) = parent_joint[child] {
            return Err(invalid(format!(
                "link '{}' is the child of two joints ('{}' and '{}'); a URDF must be a tree",
                j.child.link, robot.joints[other].name, j.name
            )));
        }
        parent_joint[child] = Some(ji);
        children[parent].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(invalid("no root link: every link is a child of a joint, so the joints form a cycle".into()));
        }
        many => {
            return Err(invalid(format!(
                "{} root links [{}]; exactly one link may have no parent joint (connect the others with joints)",
                many.len(),
                join_names(many.iter().map(|&l| robot.links[l].name.as_str()))
            )));
        }
    };

    // Depth-first order from the root: parents before children.
    let mut order = Vec::with_capacity(robot.links.len());
    let mut stack = vec![root];
    while let Some(l) = stack.pop() {
        order.push(l);
        for &ji in children[l].iter().rev() {
            stack.push(link_index[robot.joints[ji].child.link.as_str()]);
        }
    }
    if order.len() != robot.links.len() {
        let mut reached = vec![false; robot.links.len()];
        order.iter().for_each(|&l| reached[l] = true);
        let cut = (0..robot.links.len()).filter(|&l| !reached[l]).map(|l| robot.links[l].name.as_str());
        return Err(invalid(format!(
            "links [{}] are not connected to the root '{}': their joints form a cycle",
            join_names(cut),
            robot.links[root].name
        )));
    }
    let new_index: HashMap<usize, usize> = order.iter().enumerate().map(|(new, &old)| (old, new)).collect();

    let mut links = Vec::with_capacity(order.len());
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut dofs = Vec::new();
    for &old in &order {
        let src = &robot.links[old];
        let parent = match parent_joint[old] {
            None => None,
            Some(ji) => {
                let j = &robot.joints[ji];
                let kind = joint_kind(j)?;
                let dof = kind.is_moving().then(|| {
                    dofs.push(joints.len());
                    JointId(dofs.len() - 1)
                });
                joints.push(Joint {
                    name: j.name.clone(),
                    kind,
                    parent: LinkId(new_index[&link_index[j.parent.link.as_str()]]),
                    child: LinkId(links.len()),
                    origin: pose(&j.origin, &format!("joint '{}' <origin>", j.name))?,
                    axis: axis(j, kind)?,
                    limits: limits(j, kind, &mut repairs)?,
                    damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
                    dof,
                });
                Some(joints.len() - 1)
            }
        };
        let moving = parent.is_some_and(|j| joints[j].kind.is_moving());
        links.push(Link {
            name: src.name.clone(),
            parent_joint: parent,
            inertial: {
                let i = &src.inertial.inertia;
                let frame = pose(&src.inertial.origin, &format!("link '{}' <inertial><origin>", src.name))?;
                let tensor = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
                repairs.inertial(&src.name, src.inertial.mass.value, tensor, frame, moving)?
            },
            collisions: src
                .collision
                .iter()
                .map(|c| {
                    Ok((
                        pose(&c.origin, &format!("link '{}' <collision>", src.name))?,
                        geometry(&c.geometry, &src.name, urdf_dir, options)?,
                    ))
                })
                .collect::<Result<_>>()?,
            visuals: src
                .visual
                .iter()
                .map(|v| {
                    Ok(Visual {
                        origin: pose(&v.origin, &format!("link '{}' <visual>", src.name))?,
                        geometry: geometry(&v.geometry, &src.name, urdf_dir, options)?,
                        rgba: colour(v.material.as_ref(), &robot.materials),
                    })
                })
                .collect::<Result<_>>()?,
        });
    }
    let roles = Roles::none(dofs.len());
    let placeholder = RobotProfile {
        hand: String::new(),
        arm_joints: vec![],
        gaze: None,
        rest: vec![],
        postures: vec![],
        shoulder: String::new(),
        positioning_joints: vec![],
        base: Default::default(),
        acceleration_limits: vec![],
        tcp: None,
        gravity_z: None,
        controllers: vec![],
    };
    let model = RobotModel {
        name: robot.name,
        urdf: text.to_string(),
        links,
        joints,
        dofs,
        profile: placeholder,
        roles,
        repairs: repairs.list,
        keyframe: vec![],
        gravity_z: None,
    };
    let inferred = RobotProfile::inferred(&model);
    model.with_profile(inferred)
}

fn unique_names<'a>(what: &str, names: impl Iterator<Item = &'a str>) -> Result<HashMap<&'a str, usize>> {
    let mut index = HashMap::new();
    for (i, name) in names.enumerate() {
        if name.is_empty() {
            return Err(invalid(format!("{what} #{i} has an empty name")));
        }
        if index.insert(name, i).is_some() {
            return Err(invalid(format!("two {what}s are named '{name}'; {what} names must be unique")));
        }
    }
    Ok(index)
}

fn joint_kind(j: &urdf_rs::Joint) -> Result<JointKind> {
    use urdf_rs::JointType as T;
    Ok(match j.joint_type {
        T::Revolute => JointKind::Revolute,
        T::Continuous => JointKind::Continuous,
        T::Prismatic => JointKind::Prismatic,
        T::Fixed => JointKind::Fixed,
        T::Floating => return Err(unsupported(j, "floating")),
        T::Planar => return Err(unsupported(j, "planar")),
        T::Spherical => return Err(unsupported(j, "spherical")),
    })
}

fn unsupported(j: &urdf_rs::Joint, kind: &str) -> Error {
    invalid(format!(
        "joint '{}' has type '{kind}', which is not supported; supported: revolute, continuous, prismatic, fixed",
        j.name
    ))
}

fn finite3(v: &[f64; 3], what: &str) -> Result<Vector3<f64>> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(*v))
    } else {
        Err(invalid(format!("{what} has a non-finite value {v:?}")))
    }
}

fn pose(p: &urdf_rs::Pose, what: &str) -> Result<Isometry3<f64>> {
    let xyz = finite3(&p.xyz.0, &format!("{what} xyz"))?;
    let rpy = finite3(&p.rpy.0, &format!("{what} rpy"))?;
    // URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z,
    // R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's from_euler_angles.
    Ok(Isometry3::from_parts(Translation3::from(xyz), UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z)))
}

fn axis(j: &urdf_rs::Joint, kind: JointKind) -> Result<Unit<Vector3<f64>>> {
    let a = finite3(&j.axis.xyz.0, &format!("joint '{}' <axis>", j.name))?;
    if !kind.is_moving() {
        return Ok(Unit::try_new(a, 1e-12).unwrap_or(Vector3::x_axis()));
    }
    Unit::try_new(a, 1e-9).ok_or_else(|| {
        invalid(format!(
            "joint '{}' has axis {:?}, which has zero length; give a non-zero direction such as \"0 0 1\"",
            j.name, j.axis.xyz.0
        ))
    })
}

fn limits(j: &urdf_rs::Joint, kind: JointKind, repairs: &mut Repairs) -> Result<JointLimits> {
    let l = &j.limit;
    let (lower, upper) = match kind {
        JointKind::Fixed => {
            return Ok(JointLimits::FIXED);
        }
        JointKind::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
        JointKind::Revolute | JointKind::Prismatic => {
            if !l.lower.is_finite() || !l.upper.is_finite() {
                return Err(invalid(format!(
                    "joint '{}' needs finite <limit lower upper>, got lower={} upper={}; use type=\"continuous\" for an unbounded revolute joint",
                    j.name, l.lower, l.upper
                )));
            }
            if l.lower > l.upper {
                return Err(invalid(format!(
                    "joint '{}' has lower limit {} above upper limit {}; need lower <= upper",
                    j.name, l.lower, l.upper
                )));
            }
            (l.lower, l.upper)
        }
    };
    let (velocity_unit, effort_unit, default_velocity) = match kind {
        JointKind::Prismatic => ("m/s", "N", DEFAULT_VELOCITY[1]),
        _ => ("rad/s", "N·m", DEFAULT_VELOCITY[0]),
    };
    let velocity = repairs.limit(&j.name, "velocity", l.velocity, default_velocity, velocity_unit)?;
    let effort = repairs.limit(&j.name, "effort", l.effort, DEFAULT_EFFORT, effort_unit)?;
    Ok(JointLimits { lower, upper, velocity, effort })
}

fn geometry(g: &urdf_rs::Geometry, link: &str, urdf_dir: Option<&Path>, options: &UrdfOptions) -> Result<Geometry> {
    let positive = |v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(invalid(format!("link '{link}' has a {what} of {v}; sizes must be positive")))
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Geometry::Box {
            half_extents: Vector3::new(
                positive(size.0[0], "box size x")?,
                positive(size.0[1], "box size y")?,
                positive(size.0[2], "box size z")?,
            ) * 0.5,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: positive(*radius, "sphere radius")? },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: positive(*radius, "cylinder radius")?,
            length: positive(*length, "cylinder length")?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
            radius: positive(*radius, "capsule radius")?,
            length: positive(*length, "capsule length")?,
        },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            if let Some(v) = scale.iter().find(|v| !(v.is_finite() && **v != 0.0)) {
                return Err(invalid(format!(
                    "link '{link}' has mesh '{filename}' with scale {v}; a scale is finite and not 0"
                )));
            }
            let mesh = match options.embedded.get(&mesh_key(filename, &scale)) {
                Some(mesh) => Some(mesh.clone()),
                None if options.meshes => {
                    let path = package::resolve(filename, link, urdf_dir, &options.package_path)?;
                    Some(mesh::read(filename, link, &path, scale)?)
                }
                None => None,
            };
            Geometry::Mesh { filename: filename.clone(), scale, mesh }
        }
    })
}

fn colour(material: Option<&urdf_rs::Material>, named: &[urdf_rs::Material]) -> [f32; 4] {
    let Some(m) = material else {
        return DEFAULT_RGBA;
    };
    let c = m.color.as_ref().or_else(|| named.iter().find(|n| n.name == m.name).and_then(|n| n.color.as_ref()));
    c.map_or(DEFAULT_RGBA, |c| c.rgba.0.map(|x| x as f32))
}
