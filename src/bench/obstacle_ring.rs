//! The obstacle scene of the QP tick benchmarks, shared by `reachlab bench` and the
//! criterion bench `controllers`.

use crate::controllers::{ControlInput, ObstacleDistance};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::model::{Geometry, LinkPoses};
use crate::scene::{Goal, Obstacle};
use nalgebra::{Isometry3, Vector3};

/// `count` fixed 2 cm spheres around the hand, each 4–12 cm from the nearest link: all
/// within the QP's 15 cm influence distance, none inside its 3 cm safety distance, so
/// every one is a damper row and q̇ = 0 is feasible. Candidates lie on a golden-angle
/// spiral of shells 6–20 cm from the hand.
pub fn clear_obstacles(
    model: &RobotModel,
    q: &[f64],
    poses: &LinkPoses,
    goal: &Goal,
    count: usize,
) -> Result<Vec<Obstacle>> {
    let hand = poses.get(model.roles().hand).translation.vector;
    let qd = vec![0.0; q.len()];
    let mut gauge = ObstacleDistance::new(model, 0.15, 16);
    let mut chosen = Vec::new();
    for k in 0..2000 {
        let (z, a) = (1.0 - 2.0 * ((k % 200) as f64 + 0.5) / 200.0, k as f64 * 2.399_963);
        let r = 0.06 + 0.02 * (k / 200) as f64;
        let c = hand + r * Vector3::new((1.0 - z * z).sqrt() * a.cos(), (1.0 - z * z).sqrt() * a.sin(), z);
        let sphere = Obstacle::fixed(Geometry::Sphere { radius: 0.02 }, Isometry3::translation(c.x, c.y, c.z));
        let probe = Goal { obstacles: vec![sphere.clone()].into(), ..goal.clone() };
        let input = ControlInput::kinematic(model, q, &qd, poses, &probe, 0.02);
        let closest = gauge.rows(&input).iter().map(|row| row.distance).fold(f64::INFINITY, f64::min);
        if (0.04..0.12).contains(&closest) {
            chosen.push(sphere);
            if chosen.len() == count {
                return Ok(chosen);
            }
        }
    }
    Err(Error::Sim(format!("found only {} of {count} clear obstacle spots around the hand", chosen.len())))
}
