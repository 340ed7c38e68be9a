//! Forward kinematics and geometric Jacobians (f64, allocation-free once buffers exist).
//!
//! The root link's frame is the world frame. A link's pose is
//! `T_child = T_parent · origin · motion(q)` where `motion` is a rotation of q rad about
//! the joint axis (revolute, continuous) or a translation of q m along it (prismatic).

use super::{Joint, JointKind, LinkId, RobotModel};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// World poses of every link (indexed by [`LinkId`]) at one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPoses {
    poses: Vec<Isometry3<f64>>,
}

impl LinkPoses {
    /// Pose of a link frame in the world.
    pub fn get(&self, link: LinkId) -> &Isometry3<f64> {
        &self.poses[link.0]
    }

    /// World position of a point given in a link's frame (m).
    pub fn point(&self, link: LinkId, local: &Vector3<f64>) -> Vector3<f64> {
        self.poses[link.0].transform_point(&Point3::from(*local)).coords
    }

    /// All poses, in link order.
    pub fn as_slice(&self) -> &[Isometry3<f64>] {
        &self.poses
    }
}

impl Joint {
    /// Pose of the child link frame in the parent link frame at configuration `q` (the
    /// full n-vector, checked by the caller): `origin · motion(q[dof])`.
    pub(crate) fn transform(&self, q: &[f64]) -> Isometry3<f64> {
        let motion = match (self.kind, self.dof) {
            (JointKind::Revolute | JointKind::Continuous, Some(d)) => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&self.axis, q[d.0]))
            }
            (JointKind::Prismatic, Some(d)) => {
                Isometry3::from_parts(Translation3::from(self.axis.into_inner() * q[d.0]), UnitQuaternion::identity())
            }
            _ => return self.origin,
        };
        self.origin * motion
    }
}

impl RobotModel {
    /// A pose buffer for [`RobotModel::forward_kinematics`] (all identity).
    pub fn new_link_poses(&self) -> LinkPoses {
        LinkPoses { poses: vec![Isometry3::identity(); self.links.len()] }
    }

    /// A 6×n zero matrix for [`RobotModel::jacobian_into`].
    pub fn new_jacobian(&self) -> DMatrix<f64> {
        DMatrix::zeros(6, self.dof())
    }

    /// World pose of every link at `q` (n values in model order, rad or m), written into
    /// `out`, the root at the profile's base pose ([`Roles::base`](super::Roles::base)).
    /// Fails only if `q` has the wrong length.
    pub fn forward_kinematics(&self, q: &[f64], out: &mut LinkPoses) -> Result<()> {
        if q.len() != self.dof() {
            return Err(Error::Dimension { what: "configuration q".into(), got: q.len(), expected: self.dof() });
        }
        out.poses.resize(self.links.len(), Isometry3::identity());
        out.poses[0] = self.roles().base;
        for joint in &self.joints {
            out.poses[joint.child.0] = out.poses[joint.parent.0] * joint.transform(q);
        }
        Ok(())
    }

    /// World poses of every link at `q` (convenience; allocates the buffer).
    pub fn link_poses(&self, q: &[f64]) -> Result<LinkPoses> {
        let mut poses = self.new_link_poses();
        self.forward_kinematics(q, &mut poses)?;
        Ok(poses)
    }

    /// World pose of one link frame at `q` (convenience; allocates a pose buffer).
    pub fn frame_pose(&self, q: &[f64], link: LinkId) -> Result<Isometry3<f64>> {
        Ok(*self.link_poses(q)?.get(link))
    }

    /// Geometric Jacobian of a point fixed on `link` (`local`: its coordinates in the link
    /// frame, m) at the configuration whose poses are `poses`, written into `j` (6×n).
    ///
    /// World-aligned: rows 0–2 map q̇ to the point's linear velocity (m/s), rows 3–5 to
    /// the link's angular velocity (rad/s), both in world axes. Column i is
    /// `[aᵢ × (p − oᵢ); aᵢ]` for a revolute joint with world axis aᵢ through oᵢ,
    /// `[aᵢ; 0]` for a prismatic one, and zero for joints that do not move the link.
    pub fn jacobian_into(
        &self,
        poses: &LinkPoses,
        link: LinkId,
        local: &Vector3<f64>,
        j: &mut DMatrix<f64>,
    ) -> Result<()> {
        if j.nrows() != 6 || j.ncols() != self.dof() {
            return Err(Error::InvalidValue {
                what: "Jacobian buffer".into(),
                why: format!(
                    "it is {}×{}; expected 6×{} (use RobotModel::new_jacobian)",
                    j.nrows(),
                    j.ncols(),
                    self.dof()
                ),
            });
        }
        if poses.poses.len() != self.links.len() {
            return Err(Error::InvalidValue {
                what: "link poses".into(),
                why: format!(
                    "{} poses for {} links: fill them with forward_kinematics of this model",
                    poses.poses.len(),
                    self.links.len()
                ),
            });
        }
        if link.0 >= self.links.len() {
            return Err(Error::InvalidValue {
                what: "link id".into(),
                why: format!("{} is out of range; the model has {} links", link.0, self.links.len()),
            });
        }
        j.fill(0.0);
        let p = poses.point(link, local);
        let mut at = link;
        while let Some(ji) = self.links[at.0].parent_joint {
            let joint = &self.joints[ji];
            if let Some(d) = joint.dof {
                let frame = poses.get(joint.child);
                let axis = frame.rotation * joint.axis.into_inner();
                let (linear, angular) = match joint.kind {
                    JointKind::Prismatic => (axis, Vector3::zeros()),
                    _ => (axis.cross(&(p - frame.translation.vector)), axis),
                };
                j.fixed_view_mut::<3, 1>(0, d.0).copy_from(&linear);
                j.fixed_view_mut::<3, 1>(3, d.0).copy_from(&angular);
            }
            at = joint.parent;
        }
        Ok(())
    }

    /// The 6×n Jacobian of a link-fixed point at `q` (convenience; allocates).
    pub fn jacobian(&self, q: &[f64], link: LinkId, local: &Vector3<f64>) -> Result<DMatrix<f64>> {
        let mut poses = self.new_link_poses();
        self.forward_kinematics(q, &mut poses)?;
        let mut j = self.new_jacobian();
        self.jacobian_into(&poses, link, local, &mut j)?;
        Ok(j)
    }
}

/// Yoshikawa manipulability √det(J Jᵀ) of the rows `rows` of a Jacobian (for example
/// `0..3` for the linear part of a 6×n Jacobian). Zero at a singularity; units are the
/// product of the rows' units. Allocation-free. Returns NaN if `rows` is empty, longer
/// than 6 or outside the matrix.
pub fn manipulability(j: &DMatrix<f64>, rows: std::ops::Range<usize>) -> f64 {
    let k = rows.len();
    if k == 0 || k > 6 || rows.end > j.nrows() {
        return f64::NAN;
    }
    let mut m = nalgebra::Matrix6::<f64>::identity();
    for a in 0..k {
        for b in 0..k {
            m[(a, b)] = j.row(rows.start + a).dot(&j.row(rows.start + b));
        }
    }
    m.determinant().max(0.0).sqrt()
}
