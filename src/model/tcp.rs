//! The tool centre point of a bare URDF's hand, inferred from its collision geometry:
//! the farthest point of the hand (and of the fingers below it) along its approach axis.
//!
//! The approach axis is the hand frame's axis (±x, ±y or ±z) nearest the direction from
//! the last moving joint above the hand to the hand's origin, the way the wrist points
//! (Panda's `panda_hand`: +z; a UR's `ee_link`: +x). The TCP lies on that axis, as far
//! out as the geometry of the hand and its descendants reaches along it at q = 0
//! (within the limits), taken from each shape's support point. No TCP when no joint
//! above the hand moves or the hand's origin sits on the last one (no direction), when
//! no geometry reaches [`MIN_TCP_OFFSET`] past the origin, or when neither the hand nor
//! any link below it has collision geometry.

use super::{LinkId, LinkPoses, RobotModel, pose32};
use crate::error::Result;
use nalgebra::Vector3;
use rapier3d::glamx::Vec3;

/// Shortest offset worth a TCP frame (m).
pub const MIN_TCP_OFFSET: f64 = 0.005;

impl RobotModel {
    /// How far the hand's collision geometry reaches below the hand frame at `q` (m,
    /// world −z, ≥ 0 when any of it hangs lower than the frame's origin): the body the
    /// hand frame is fixed to, and every link below that body (fingers included), each
    /// shape's lowest point taken from its support map. `None` when none of them has
    /// collision geometry.
    pub fn hand_depth(&self, q: &[f64]) -> Result<Option<f64>> {
        let hand = self.roles().hand;
        let poses = self.link_poses(q)?;
        let links = self.links();
        // The hand's body: from the hand frame up to the child of the first moving joint.
        let body = self
            .ancestors(hand)
            .find(|l| links[l.0].parent_joint.is_none_or(|j| self.joints()[j].dof.is_some()))
            .unwrap_or(hand);
        let lowest = -extent(self, &poses, body, &-Vector3::z());
        let depth = poses.get(hand).translation.z - lowest;
        Ok(depth.is_finite().then_some(depth))
    }

    /// The approach axis of `frame` (a unit ±x, ±y or ±z of that frame): the frame's axis
    /// nearest the direction from the last moving joint above it to its origin, the way
    /// the wrist points. `None` when the frame's origin sits on that joint or no joint
    /// moves above it. Read at q = 0 (within the limits); the axis is fixed in the frame,
    /// since the frame moves rigidly with that joint's child.
    pub fn approach_axis(&self, frame: LinkId) -> Result<Option<Vector3<f64>>> {
        let links = self.links();
        let poses = self.link_poses(&self.zero_configuration())?;
        let Some(joint) = self
            .ancestors(frame)
            .filter_map(|l| links[l.0].parent_joint.map(|j| &self.joints()[j]))
            .find(|j| j.dof.is_some())
        else {
            return Ok(None);
        };
        let wrist = poses.get(frame).inverse_transform_point(&poses.get(joint.child).translation.vector.into()).coords;
        if wrist.norm() < 1e-3 {
            return Ok(None);
        }
        let k = (0..3).max_by(|&a, &b| wrist[a].abs().total_cmp(&wrist[b].abs())).unwrap_or(2);
        let mut axis = Vector3::zeros();
        axis[k] = -wrist[k].signum(); // the wrist lies behind the frame
        Ok(Some(axis))
    }
}

/// The farthest any collision shape of `root` or of a link below it reaches along the
/// world direction `along` (a unit vector) at `poses`: max over shapes of p · `along`,
/// p the shape's support point (m); −∞ when none of them has a support map.
fn extent(model: &RobotModel, poses: &LinkPoses, root: LinkId, along: &Vector3<f64>) -> f64 {
    let a = Vec3::new(along.x as f32, along.y as f32, along.z as f32);
    let mut reach = f64::NEG_INFINITY;
    let below = |l: usize| model.ancestors(LinkId(l)).any(|a| a == root);
    for (l, link) in model.links().iter().enumerate().filter(|(l, _)| below(*l)) {
        for (pose, geometry) in &link.collisions {
            let Some((shape, frame)) = geometry.shape(super::DEFAULT_HULL_VERTICES) else { continue };
            let Some(support) = shape.as_support_map() else { continue };
            let world = pose32(&(poses.get(LinkId(l)) * pose)) * frame;
            let p = world.transform_point(support.local_support_point(world.inverse_transform_vector(a)));
            reach = reach.max(f64::from(p.dot(a)));
        }
    }
    reach
}

/// MJCF sites that mark a tool centre point, by the end of their name (robosuite's
/// `grip_site`, MuJoCo Menagerie's `pinch_site`): a site fixed below the hand is its TCP.
pub const TCP_SITES: [&str; 2] = ["grip_site", "pinch_site"];

/// The offset in the frame `hand` (m) of a [`TCP_SITES`] frame fixed below it, if one is.
pub(crate) fn site(model: &RobotModel, hand: LinkId) -> Result<Option<[f64; 3]>> {
    Ok(site_at(model, hand, &model.link_poses(&model.zero_configuration())?))
}

/// [`site`] with the links' poses at q = 0 given.
fn site_at(model: &RobotModel, hand: LinkId, poses: &LinkPoses) -> Option<[f64; 3]> {
    let links = model.links();
    let hand_pose = poses.get(hand);
    // Fixed below the hand: every joint from it up to the hand is fixed.
    let fixed_below = |l: LinkId| {
        let mut chain = model.ancestors(l).take_while(|&a| a != hand).filter_map(|a| links[a.0].parent_joint);
        model.ancestors(l).any(|a| a == hand) && chain.all(|j| model.joints()[j].dof.is_none())
    };
    for site in TCP_SITES {
        if let Some(l) = (0..links.len()).map(LinkId).find(|&l| links[l.0].name.ends_with(site) && fixed_below(l)) {
            let offset = hand_pose.inverse_transform_point(&poses.get(l).translation.vector.into());
            // Rounded to 1 nm: the rotations on the way leave 1e-17 m where the file says 0.
            return Some([offset.x, offset.y, offset.z].map(|x| (x * 1e9).round() / 1e9));
        }
    }
    None
}

/// The TCP offset in the frame `hand` (m): a [`TCP_SITES`] frame fixed below it, else
/// what the geometry gives, if it gives one.
pub(crate) fn infer(model: &RobotModel, hand: LinkId) -> Result<Option<[f64; 3]>> {
    let poses = model.link_poses(&model.zero_configuration())?;
    if let Some(offset) = site_at(model, hand, &poses) {
        return Ok(Some(offset));
    }
    let Some(axis) = model.approach_axis(hand)? else { return Ok(None) };
    let hand_pose = poses.get(hand);
    let along = hand_pose.rotation * axis;
    let reach = extent(model, &poses, hand, &along) - hand_pose.translation.vector.dot(&along);
    if reach < MIN_TCP_OFFSET {
        return Ok(None);
    }
    // Rounded to 0.1 mm, so a profile printed with it reads well.
    let offset = axis * ((reach * 1e4).round() / 1e4);
    Ok(Some([offset.x, offset.y, offset.z]))
}
