//! Which pairs of a robot's collision bodies are checked for self-collision: the
//! sampled part of the allowed-collision matrix, computed once per robot as MoveIt's
//! setup assistant computes it.
//!
//! [`rapier_robot`](super::rapier_robot) already ignores the pairs a joint joins and
//! the pairs that touch in the reference configuration. With
//! [`SimConfig::sampled_collision_pairs`](super::SimConfig::sampled_collision_pairs),
//! [`SAMPLES`] configurations drawn uniformly within the joint limits (one turn for a
//! continuous joint, a fixed seed) sort every other pair into
//! - [`PairClass::Always`]: within [`TOUCH_DISTANCE`] in at least [`ALWAYS_SHARE`] of
//!   the samples, so touching by design wherever the arm is (a gripper's jaw on its
//!   palm);
//! - [`PairClass::Never`]: never within [`NEVER_DISTANCE`] in any sample, so the
//!   kinematics keep them apart (a base and a wrist three links away);
//! - [`PairClass::Checked`]: the rest, which Rapier checks.
//!
//! Left checked, both classes would cost Rapier narrow-phase tests and, for `Always`,
//! contact constraints every step. The result is cached ([`crate::cache`], kind `pairs`) under
//! a hash of every shape, pose and joint it was computed from.

use crate::cache::{self, Fnv};
use crate::model::{JointKind, LinkId, RobotModel, pose32};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::prelude::{Pose, SharedShape};

/// Configurations sampled per robot (MoveIt's setup assistant's default density).
pub const SAMPLES: usize = 10_000;
/// The sampler's seed, fixed so that every process classifies a robot alike.
const SEED: u64 = 0x5eed_a11c;
/// Bodies this close count as touching (m); the reference configuration's threshold.
pub const TOUCH_DISTANCE: f32 = 2e-3;
/// Share of the samples in which an [`PairClass::Always`] pair touches.
pub const ALWAYS_SHARE: f64 = 0.95;
/// A [`PairClass::Never`] pair never comes this close in any sample (m): a margin over
/// MoveIt's "never in collision", since a contact prediction distance or a motion
/// between samples brings bodies closer than any sample did.
pub const NEVER_DISTANCE: f32 = 0.01;

/// How the allowed-collision matrix treats a pair of collision bodies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairClass {
    /// Checked for contact.
    Checked,
    /// Joined by a joint (one body is the other's parent).
    Adjacent,
    /// Within [`TOUCH_DISTANCE`] in the reference configuration (q = 0 within the limits).
    Reference,
    /// Touching in at least [`ALWAYS_SHARE`] of the samples.
    Always,
    /// Never within [`NEVER_DISTANCE`] in [`SAMPLES`] samples.
    Never,
}

impl PairClass {
    /// Whether Rapier skips the pair.
    pub fn ignored(self) -> bool {
        self != PairClass::Checked
    }

    /// A short name for listings.
    pub fn name(self) -> &'static str {
        match self {
            PairClass::Checked => "checked",
            PairClass::Adjacent => "adjacent",
            PairClass::Reference => "touching at the reference",
            PairClass::Always => "always touching",
            PairClass::Never => "never touching",
        }
    }

    fn code(self) -> u8 {
        self as u8
    }

    fn from_code(code: u8) -> Option<Self> {
        [PairClass::Checked, PairClass::Adjacent, PairClass::Reference, PairClass::Always, PairClass::Never]
            .get(usize::from(code))
            .copied()
    }
}

/// One collision shape of a colliding body: the body's index among the colliding
/// bodies, its pose in the frame of the body's link, and the shape.
pub(crate) struct BodyShape<'a> {
    pub body: usize,
    pub local: Pose,
    pub shape: &'a SharedShape,
}

/// Sorts the pairs `classes` still has as [`PairClass::Checked`] (an `n × n` matrix over
/// the colliding bodies, whose link frames are `body_links`) into `Always`, `Never` and
/// `Checked` by sampling, or takes the sort from the cache.
pub(crate) fn sample(model: &RobotModel, body_links: &[usize], shapes: &[BodyShape<'_>], classes: &mut [PairClass]) {
    let n = body_links.len();
    let key = key(model, body_links, shapes, classes);
    if let Some(cached) = key.and_then(|k| cache::read("pairs", k)).and_then(|b| decode(&b, classes)) {
        classes.copy_from_slice(&cached);
        return;
    }
    let candidates: Vec<(usize, usize)> =
        (0..n).flat_map(|i| (i + 1..n).map(move |k| (i, k))).filter(|&(i, k)| !classes[i * n + k].ignored()).collect();
    let mut touches = vec![0usize; candidates.len()];
    let mut near = vec![false; candidates.len()];
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut q = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    let mut placed: Vec<(Pose, Aabb)> = Vec::with_capacity(shapes.len());
    for _ in 0..SAMPLES {
        for (qi, limits) in q.iter_mut().zip(model.limits()) {
            *qi = rng.random_range(limits.one_turn());
        }
        if model.forward_kinematics(&q, &mut poses).is_err() {
            return;
        }
        placed.clear();
        placed.extend(shapes.iter().map(|s| {
            let pose = pose32(poses.get(LinkId(body_links[s.body]))) * s.local;
            (pose, s.shape.compute_aabb(&pose).loosened(NEVER_DISTANCE))
        }));
        for (c, &(a, b)) in candidates.iter().enumerate() {
            let mut closest = f32::INFINITY;
            for (sa, pa) in shapes.iter().zip(&placed).filter(|(s, _)| s.body == a) {
                for (sb, pb) in shapes.iter().zip(&placed).filter(|(s, _)| s.body == b) {
                    if pa.1.intersects(&pb.1) {
                        let d = rapier3d::parry::query::distance(&pa.0, sa.shape.as_ref(), &pb.0, sb.shape.as_ref());
                        closest = closest.min(d.map_or(0.0, |d| d.distance));
                    }
                }
            }
            touches[c] += usize::from(closest < TOUCH_DISTANCE);
            near[c] |= closest < NEVER_DISTANCE;
        }
    }
    for (c, &(a, b)) in candidates.iter().enumerate() {
        let class = if touches[c] as f64 >= ALWAYS_SHARE * SAMPLES as f64 {
            PairClass::Always
        } else if !near[c] {
            PairClass::Never
        } else {
            PairClass::Checked
        };
        classes[a * n + b] = class;
        classes[b * n + a] = class;
    }
    if let Some(k) = key {
        cache::write("pairs", k, &classes.iter().map(|c| c.code()).collect::<Vec<u8>>());
    }
}

/// The cached matrix, if it has the size of `classes` and keeps every pair `classes`
/// already ignores (the cache refuses anything else).
fn decode(bytes: &[u8], classes: &[PairClass]) -> Option<Vec<PairClass>> {
    if bytes.len() != classes.len() {
        return None;
    }
    let decoded: Option<Vec<PairClass>> = bytes.iter().map(|&b| PairClass::from_code(b)).collect();
    decoded.filter(|d| d.iter().zip(classes).all(|(new, old)| !old.ignored() || new == old))
}

/// The cache key: a hash of the sampler's constants, the joints, the body links, every
/// shape and its pose, and the classes given. `None` for a shape it cannot hash.
fn key(model: &RobotModel, body_links: &[usize], shapes: &[BodyShape<'_>], classes: &[PairClass]) -> Option<u64> {
    let mut h = Fnv::default().str("pairs v1").u64(SAMPLES as u64).u64(SEED);
    h = h.f32s(&[TOUCH_DISTANCE, NEVER_DISTANCE]).f64s(&[ALWAYS_SHARE]);
    for joint in model.joints() {
        let kind =
            [JointKind::Revolute, JointKind::Continuous, JointKind::Prismatic].iter().position(|k| *k == joint.kind);
        h = h.u64(kind.map_or(9, |k| k as u64)).u64(joint.parent.0 as u64).u64(joint.child.0 as u64);
        let (o, a, l) = (&joint.origin, &joint.axis, &joint.limits);
        h = h.f64s(o.translation.vector.as_slice()).f64s(o.rotation.coords.as_slice());
        h = h.f64s(a.as_slice()).f64s(&[l.lower, l.upper]);
    }
    h = body_links.iter().fold(h, |h, &l| h.u64(l as u64));
    for s in shapes {
        h = h.u64(s.body as u64).f32s(&s.local.translation.to_array()).f32s(&s.local.rotation.to_array());
        h = shape_hash(h, s.shape)?;
    }
    Some(classes.iter().fold(h, |h, c| h.u64(u64::from(c.code()))).finish())
}

fn shape_hash(h: Fnv, shape: &SharedShape) -> Option<Fnv> {
    if let Some(b) = shape.as_ball() {
        Some(h.str("ball").f32s(&[b.radius]))
    } else if let Some(c) = shape.as_cuboid() {
        Some(h.str("cuboid").f32s(&c.half_extents.to_array()))
    } else if let Some(c) = shape.as_capsule() {
        Some(h.str("capsule").f32s(&c.segment.a.to_array()).f32s(&c.segment.b.to_array()).f32s(&[c.radius]))
    } else if let Some(c) = shape.as_cylinder() {
        Some(h.str("cylinder").f32s(&[c.half_height, c.radius]))
    } else if let Some(p) = shape.as_convex_polyhedron() {
        Some(p.points().iter().fold(h.str("hull"), |h, v| h.f32s(&v.to_array())))
    } else if let Some(c) = shape.as_compound() {
        c.shapes().iter().try_fold(h.str("compound"), |h, (pose, part)| {
            shape_hash(h.f32s(&pose.translation.to_array()).f32s(&pose.rotation.to_array()), part)
        })
    } else {
        None
    }
}
