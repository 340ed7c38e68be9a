//! `/contacts`: where the robot touches, and the force it receives there.

use super::convert::{self, nanos, timestamp};
use super::topic::Topic;
use crate::scene::ContactPoint;
use foxglove::Context;
use foxglove::messages::{ArrowPrimitive, SceneEntity, SceneUpdate, SpherePrimitive};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};

/// Display scale of a contact force (m per N): 10 N is drawn 5 cm long.
pub const FORCE_SCALE: f64 = 0.005;
/// Diameter of a contact point's marker (m).
const POINT_DIAMETER: f64 = 0.012;
/// Contact with the scene: red. Self-contact: orange.
pub(crate) const SCENE_CONTACT_RGBA: [f32; 4] = [0.95, 0.1, 0.1, 1.0];
pub(crate) const SELF_CONTACT_RGBA: [f32; 4] = [1.0, 0.55, 0.0, 1.0];

/// `/contacts` (foxglove.SceneUpdate, entity `contacts` in `world`): a sphere at each
/// contact point and an arrow from it along the force the robot receives, |F| ×
/// [`FORCE_SCALE`] long. Published at every step with a contact, and once, empty, when
/// the last contact ends, so that a viewer seeking to any time shows the contacts then.
pub(crate) struct ContactChannel {
    channel: Topic<SceneUpdate>,
    message: SceneUpdate,
    touching: bool,
}

impl ContactChannel {
    pub fn new(context: &std::sync::Arc<Context>) -> Self {
        let entity = SceneEntity { frame_id: "world".into(), id: "contacts".into(), ..Default::default() };
        Self {
            channel: Topic::new(context, super::format::CONTACTS_TOPIC),
            message: SceneUpdate { deletions: vec![], entities: vec![entity] },
            touching: false,
        }
    }

    /// Records the contacts after the step that ended at time `t` (s).
    pub fn step(&mut self, t: f64, contacts: &[ContactPoint]) {
        if contacts.is_empty() && !self.touching {
            return;
        }
        self.touching = !contacts.is_empty();
        let e = &mut self.message.entities[0];
        e.timestamp = Some(timestamp(t));
        e.spheres.clear();
        e.arrows.clear();
        for c in contacts {
            let rgba = if c.self_contact { SELF_CONTACT_RGBA } else { SCENE_CONTACT_RGBA };
            let color = Some(convert::color(rgba));
            let d = POINT_DIAMETER;
            e.spheres.push(SpherePrimitive {
                pose: Some(convert::pose(&Isometry3::translation(c.point.x, c.point.y, c.point.z))),
                size: Some(foxglove::messages::Vector3 { x: d, y: d, z: d }),
                color,
            });
            // One arrow per point, zero-length without a force, so that the points and
            // the arrows pair up (see `decode_contacts`).
            let length = c.force.norm() * FORCE_SCALE;
            let rotation = UnitQuaternion::rotation_between(&Vector3::x(), &c.force)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI));
            e.arrows.push(ArrowPrimitive {
                pose: Some(convert::pose(&Isometry3::from_parts(c.point.into(), rotation))),
                shaft_length: 0.75 * length,
                shaft_diameter: 0.004,
                head_length: 0.25 * length,
                head_diameter: 0.01,
                color,
            });
        }
        self.channel.log(&self.message, nanos(t));
    }
}

/// The contact points of a `/contacts` message (see [`ContactChannel`]): the spheres'
/// centres, the arrows' length over [`FORCE_SCALE`] along their +x axis, self-contact
/// from the colour. `None` if spheres and arrows do not pair up.
pub(crate) fn decode_contacts(update: &SceneUpdate) -> Option<Vec<ContactPoint>> {
    let Some(e) = update.entities.first() else { return Some(Vec::new()) };
    if e.spheres.len() != e.arrows.len() {
        return None;
    }
    let pose = |p: Option<&foxglove::messages::Pose>| super::recorded::isometry(p);
    Some(
        e.spheres
            .iter()
            .zip(&e.arrows)
            .map(|(s, a)| {
                let arrow = pose(a.pose.as_ref());
                let length = (a.shaft_length + a.head_length) / FORCE_SCALE;
                ContactPoint {
                    point: pose(s.pose.as_ref()).translation.vector,
                    force: arrow.rotation * Vector3::x() * length,
                    self_contact: s.color.as_ref().is_some_and(|c| c.g as f32 == SELF_CONTACT_RGBA[1]),
                }
            })
            .collect(),
    )
}
