//! A serial chain between two frames of a robot: the moving joints on the path from
//! a base link down to a tip link, with the fixed transforms between them.

use super::dense::MAX_DOF;
use crate::error::{Error, Result};
use crate::model::{JointKind, JointLimits, RobotModel};
use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};

/// The fixed transform before a joint and the joint's axis.
pub(crate) type JointFrame = (Isometry3<f64>, Vector3<f64>);

/// One moving joint of a chain.
#[derive(Debug, Clone)]
struct Segment {
    /// Fixed transform from the previous joint's moving frame (or the base) to this
    /// joint's frame (m).
    before: Isometry3<f64>,
    /// Joint axis in its own frame.
    axis: Unit<Vector3<f64>>,
    prismatic: bool,
}

/// The kinematics of the path base → tip: T(q) = B₀ M₀(q₀) B₁ M₁(q₁) … M_{n−1} B_n,
/// with Bᵢ fixed and Mᵢ a rotation about (or translation along) joint i's axis.
#[derive(Debug, Clone)]
pub struct Chain {
    segments: Vec<Segment>,
    tip_offset: Isometry3<f64>,
    names: Vec<String>,
    limits: Vec<JointLimits>,
    continuous: Vec<bool>,
    base: String,
    tip: String,
}

impl Chain {
    /// The chain from link `base` down to link `tip` of `model`. Fails if either link is
    /// unknown, if `tip` is not below `base`, or if the path has no moving joint or more
    /// than [`MAX_DOF`].
    pub fn new(model: &RobotModel, base: &str, tip: &str) -> Result<Self> {
        let base_id = model.link_id(base)?;
        let tip_id = model.link_id(tip)?;
        // Walk up from the tip to the base, collecting joints.
        let mut path = Vec::new();
        let mut link = tip_id;
        while link != base_id {
            let Some(j) = model.link(link).and_then(|l| l.parent_joint) else {
                return Err(Error::InvalidValue {
                    what: format!("chain {base} → {tip}"),
                    why: format!("'{tip}' is not below '{base}' in the kinematic tree"),
                });
            };
            path.push(j);
            link = model.joints()[j].parent;
        }
        path.reverse();
        let mut segments = Vec::new();
        let (mut names, mut limits, mut continuous) = (Vec::new(), Vec::new(), Vec::new());
        let mut pending = Isometry3::identity();
        for &j in &path {
            let joint = &model.joints()[j];
            pending *= joint.origin;
            if joint.kind.is_moving() {
                segments.push(Segment {
                    before: pending,
                    axis: joint.axis,
                    prismatic: joint.kind == JointKind::Prismatic,
                });
                names.push(joint.name.clone());
                limits.push(joint.limits);
                continuous.push(joint.kind == JointKind::Continuous);
                pending = Isometry3::identity();
            }
        }
        if segments.is_empty() || segments.len() > MAX_DOF {
            return Err(Error::InvalidValue {
                what: format!("chain {base} → {tip}"),
                why: format!("it has {} moving joints; the solver takes 1–{MAX_DOF}", segments.len()),
            });
        }
        Ok(Self { segments, tip_offset: pending, names, limits, continuous, base: base.into(), tip: tip.into() })
    }

    /// Number of moving joints n.
    pub fn dof(&self) -> usize {
        self.segments.len()
    }

    /// Joint names, base to tip.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Joint limits, base to tip (continuous joints: ±∞ in the URDF; see
    /// [`Chain::sampling_range`]).
    pub fn limits(&self) -> &[JointLimits] {
        &self.limits
    }

    /// The range random starts are drawn from for joint i: its limits, or [−π, π] for a
    /// continuous joint.
    pub fn sampling_range(&self, i: usize) -> (f64, f64) {
        let l = &self.limits[i];
        if self.continuous[i] || !(l.lower.is_finite() && l.upper.is_finite()) {
            (-std::f64::consts::PI, std::f64::consts::PI)
        } else {
            (l.lower, l.upper)
        }
    }

    /// Whether joint i is continuous (no position limits).
    pub fn is_continuous(&self, i: usize) -> bool {
        self.continuous[i]
    }

    /// Base and tip link names.
    pub fn ends(&self) -> (&str, &str) {
        (&self.base, &self.tip)
    }

    /// For each moving joint, the fixed transform before it and its axis; then the fixed
    /// transform after the last joint (what a closed-form solver checks its layout on).
    pub(crate) fn layout(&self) -> (Vec<JointFrame>, Isometry3<f64>) {
        (self.segments.iter().map(|s| (s.before, s.axis.into_inner())).collect(), self.tip_offset)
    }

    fn motion(s: &Segment, q: f64) -> Isometry3<f64> {
        if s.prismatic {
            Isometry3::from_parts(Translation3::from(s.axis.into_inner() * q), UnitQuaternion::identity())
        } else {
            Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&s.axis, q))
        }
    }

    /// T_base←tip(q) (m). `q` has [`Chain::dof`] entries (not checked here: the solver
    /// checks at its edge).
    pub fn pose(&self, q: &[f64]) -> Isometry3<f64> {
        let mut t = Isometry3::identity();
        for (s, &qi) in self.segments.iter().zip(q) {
            t = t * s.before * Self::motion(s, qi);
        }
        t * self.tip_offset
    }

    /// The pose and the 6×n geometric Jacobian in base axes, row-major into `j`
    /// (rows vx, vy, vz, ωx, ωy, ωz; column i: [zᵢ × (p − pᵢ); zᵢ] for a revolute joint,
    /// [zᵢ; 0] for a prismatic one).
    pub fn pose_and_jacobian(&self, q: &[f64], j: &mut [f64]) -> Isometry3<f64> {
        let n = self.dof();
        let mut axes = [Vector3::zeros(); MAX_DOF];
        let mut origins = [Vector3::zeros(); MAX_DOF];
        let mut t = Isometry3::identity();
        for (i, (s, &qi)) in self.segments.iter().zip(q).enumerate() {
            t *= s.before;
            axes[i] = t.rotation * s.axis.into_inner();
            origins[i] = t.translation.vector;
            t *= Self::motion(s, qi);
        }
        let t = t * self.tip_offset;
        let p = t.translation.vector;
        for i in 0..n {
            let (lin, ang) = if self.segments[i].prismatic {
                (axes[i], Vector3::zeros())
            } else {
                (axes[i].cross(&(p - origins[i])), axes[i])
            };
            for r in 0..3 {
                j[r * n + i] = lin[r];
                j[(r + 3) * n + i] = ang[r];
            }
        }
        t
    }
}
