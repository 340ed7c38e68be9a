//! Closed-form IK of the humanoid's 7-DoF S-R-S arm, parameterised by the elbow's
//! swivel angle (Tolani, Goswami & Badler 2000).

use super::chain::Chain;
use crate::error::{Error, Result};
use crate::model::{JointId, RobotModel};
use nalgebra::{Isometry3, Matrix3, Rotation3, Vector3};
use std::f64::consts::PI;

/// The right arm of the built-in humanoid as a spherical–revolute–spherical chain:
/// shoulder pitch (−y), roll (−x) and yaw (z) axes meet at the shoulder point S; the
/// elbow (−y) sits L₁ below it along the upper arm; wrist pronation (z), pitch (x) and
/// yaw (y) meet at the wrist point W, L₂ further along the forearm; the `hand` frame is
/// d beyond W along the hand's −z.
///
/// For a target hand pose, W is fixed, so the elbow angle follows from the triangle
/// S–E–W (cos q₄ = (|W − S|² − L₁² − L₂²) / (2 L₁ L₂)) and the elbow E can only lie on a
/// circle about the S–W axis: the swivel angle φ picks the point (φ = 0 is the lowest
/// point, positive φ turns it by the right-hand rule about S→W). Given φ, the shoulder
/// angles follow from the upper arm's direction and the forearm's plane, the wrist
/// angles from the remaining rotation (a z-x-y Euler decomposition). Each of the
/// elbow, shoulder and wrist has two branches: up to 8 solutions per φ.
#[derive(Debug, Clone)]
pub struct SrsArm {
    chain: Chain,
    shoulder: Vector3<f64>,
    upper: f64,
    fore: f64,
    hand: f64,
}

/// The arm's axes, base to tip, in their own frames.
const AXES: [[f64; 3]; 7] = [
    [0.0, -1.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
];

fn rx(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::x_axis(), a).matrix()
}
fn ry(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::y_axis(), a).matrix()
}
fn rz(a: f64) -> Matrix3<f64> {
    *Rotation3::from_axis_angle(&Vector3::z_axis(), a).matrix()
}

/// An angle wrapped into (−π, π].
fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w == -PI { PI } else { w }
}

impl SrsArm {
    /// The arm of `model`'s profile (the built-in humanoid's right arm, or a URDF with
    /// the same layout): the chain of its last seven arm joints, from the link above the
    /// first of them to the hand. Fails, saying which part differs, if the chain is not
    /// that S-R-S layout.
    pub fn right_arm(model: &RobotModel) -> Result<Self> {
        let arm: Vec<usize> = (0..model.dof()).filter(|&i| model.roles().arm[i]).collect();
        let hand = model.profile().hand.clone();
        let not_srs = |why: String| Error::InvalidValue { what: format!("S-R-S arm to {hand}"), why };
        let Some(&shoulder) = arm.len().checked_sub(7).and_then(|first| arm.get(first)) else {
            return Err(not_srs(format!("the profile's arm has {} joints, not at least 7", arm.len())));
        };
        let joint = model.joints().iter().find(|j| j.dof == Some(JointId(shoulder)));
        let Some(joint) = joint else { return Err(not_srs("its first joint is not in the model".into())) };
        let base = model.links()[joint.parent.0].name.clone();
        let chain = Chain::new(model, &base, &hand)?;
        let (segments, tip) = chain.layout();
        if segments.len() != 7 {
            return Err(not_srs(format!("{} joints, not 7", segments.len())));
        }
        let small = |v: &Vector3<f64>| v.norm() < 1e-12;
        for (i, ((before, axis), expected)) in segments.iter().zip(AXES).enumerate() {
            if (axis - Vector3::from(expected)).norm() > 1e-12 || before.rotation.angle() > 1e-12 {
                return Err(not_srs(format!("joint {i} has axis {axis:?} or a rotated origin")));
            }
        }
        let offset = |i: usize| segments[i].0.translation.vector;
        let along_z = |v: Vector3<f64>| (v.x.abs() < 1e-12 && v.y.abs() < 1e-12 && v.z < 0.0).then_some(-v.z);
        let (Some(upper), Some(fore), Some(hand)) =
            (along_z(offset(3)), along_z(offset(4)), along_z(tip.translation.vector))
        else {
            return Err(not_srs("upper arm, forearm or hand is not along −z".into()));
        };
        if ![1, 2, 5, 6].iter().all(|&i| small(&offset(i))) || tip.rotation.angle() > 1e-12 {
            return Err(not_srs("shoulder or wrist axes do not meet in one point".into()));
        }
        Ok(Self { shoulder: offset(0), chain, upper, fore, hand })
    }

    /// The chain the solutions are for (7 joints, base = the shoulder's parent link).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// Upper arm, forearm and hand lengths L₁, L₂, d (m).
    pub fn lengths(&self) -> [f64; 3] {
        [self.upper, self.fore, self.hand]
    }

    /// Wrist point, S–W axis n̂, and the circle's reference directions û (towards −z,
    /// "elbow down") and v̂ = n̂ × û, for a hand target.
    fn frame(&self, target: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let wrist = target.translation.vector + target.rotation * Vector3::new(0.0, 0.0, self.hand);
        let n = (wrist - self.shoulder).normalize();
        let down = -Vector3::z();
        let mut u = down - n * n.dot(&down);
        if u.norm() < 1e-9 {
            u = Vector3::x() - n * n.x;
        }
        let u = u.normalize();
        (wrist, n, u, n.cross(&u))
    }

    /// The swivel angle φ (rad) of an arm configuration `q` (7 values): where its elbow
    /// lies on the circle about S→W.
    pub fn swivel(&self, q: &[f64]) -> f64 {
        let target = self.chain.pose(q);
        let (_, n, u, v) = self.frame(&target);
        let dir = Vector3::new(q[0].sin() * q[1].cos(), -q[1].sin(), -q[0].cos() * q[1].cos());
        let elbow = dir * self.upper; // relative to S
        let radial = elbow - n * n.dot(&elbow);
        radial.dot(&v).atan2(radial.dot(&u))
    }

    /// Every solution for the hand pose `target` (in the chain's base frame) at swivel
    /// angle `swivel` (rad) within the joint limits, each checked by forward kinematics
    /// (pose error < 1e-9). Empty when the wrist point is out of reach or no branch is
    /// within limits.
    pub fn solve(&self, target: &Isometry3<f64>, swivel: f64) -> Vec<[f64; 7]> {
        let (l1, l2) = (self.upper, self.fore);
        let (wrist, n, u, v) = self.frame(target);
        let dist = (wrist - self.shoulder).norm();
        let cos4 = (dist * dist - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&cos4) || !swivel.is_finite() {
            return Vec::new();
        }
        let a = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist);
        let r = (l1 * l1 - a * a).max(0.0).sqrt();
        let elbow = self.shoulder + n * a + (u * swivel.cos() + v * swivel.sin()) * r;
        let up = (elbow - self.shoulder) / l1;
        let fore = (wrist - elbow) / l2;
        let r_target = target.rotation.to_rotation_matrix().into_inner();
        let mut out = Vec::new();
        for q4 in [cos4.acos(), -cos4.acos()] {
            let s4 = q4.sin();
            let q2a = (-up.y).clamp(-1.0, 1.0).asin();
            for q2 in [q2a, wrap(PI - q2a)] {
                let c2 = q2.cos();
                let q1 = if c2.abs() < 1e-12 { 0.0 } else { (up.x / c2).atan2(-up.z / c2) };
                let r12 = ry(-q1) * rx(-q2);
                let f = r12.transpose() * fore;
                let q3 = if s4.abs() < 1e-12 { 0.0 } else { (f.y / s4).atan2(f.x / s4) };
                let m = (r12 * rz(q3) * ry(-q4)).transpose() * r_target;
                let q6a = m[(2, 1)].clamp(-1.0, 1.0).asin();
                for q6 in [q6a, wrap(PI - q6a)] {
                    let c6 = q6.cos();
                    let (q5, q7) = if c6.abs() < 1e-12 {
                        (0.0, m[(0, 2)].atan2(m[(0, 0)]))
                    } else {
                        ((-m[(0, 1)] / c6).atan2(m[(1, 1)] / c6), (-m[(2, 0)] / c6).atan2(m[(2, 2)] / c6))
                    };
                    let q = [q1, q2, q3, q4, q5, q6, q7].map(wrap);
                    if self.within_limits(&q) && self.reaches(&q, target) && !out.iter().any(|o: &[f64; 7]| same(o, &q))
                    {
                        out.push(q);
                    }
                }
            }
        }
        out
    }

    fn within_limits(&self, q: &[f64; 7]) -> bool {
        q.iter().zip(self.chain.limits()).all(|(x, l)| *x >= l.lower - 1e-12 && *x <= l.upper + 1e-12)
    }

    fn reaches(&self, q: &[f64; 7], target: &Isometry3<f64>) -> bool {
        super::pose_error(&self.chain.pose(q), target).iter().all(|e| e.abs() < 1e-9)
    }
}

fn same(a: &[f64; 7], b: &[f64; 7]) -> bool {
    a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
}
