//! Reaching past obstacles, in four layouts: `obstacle_wall`, `obstacle_pole`,
//! `obstacle_window` and `obstacle_moving`. The obstacles are Rapier colliders: touching
//! one is a contact the simulator resolves, and a failure of the task.

use super::common::{self, Hold, OBSTACLE_RGBA, Start, TARGET_RGBA, marker, non_negative, positive};
use super::{Outcome, Task, TaskRng, TaskView, Workspace};
use crate::error::Result;
use crate::model::{Geometry, LinkId, RobotModel};
use crate::scene::{Body, SceneObject};
use crate::scene::{Goal, LinkDistances, Obstacle};
use crate::sim::Sim;
use nalgebra::{Isometry3, Vector3};
use rand::{RngExt, SeedableRng};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Where the obstacles stand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Layout {
    /// The hand crosses in front of the body from right to left; a wall 0.4 m deep and
    /// 0.16 m tall stands across the straight path at its middle, its top 3 cm above the
    /// path. The way around is over it (under or behind, the arm cannot follow).
    Wall,
    /// A crossing 0.16 m further left, with a vertical pole (radius 3 cm) from the table
    /// to 1.45 m standing 3–7 cm beyond the middle of the straight path (away from the body).
    Pole,
    /// A forward reach through a 0.2 × 0.2 m opening in a wall 0.45 m ahead; the target is
    /// 0.08–0.16 m behind the opening and the hand starts below and beside it.
    Window,
    /// The crossing of `Wall`, with a ball (radius 5 cm) falling through the middle of
    /// the path at 0.5 m/s, timed to meet a hand that goes straight (0.25–0.45 s after the start).
    Moving,
}

/// Settings of an obstacle task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObstacleConfig {
    /// Registry name of the preset (not read back from a recording: the preset gives it).
    #[serde(skip_deserializing)]
    pub name: &'static str,
    /// Where the obstacles stand.
    pub layout: Layout,
    /// Success radius around the target (m). Default 0.02.
    pub tolerance: f64,
    /// How long the hand must stay inside (s). Default 0.25.
    pub hold_time: f64,
    /// Episode time limit (s). Default 6.
    pub time_limit: f64,
    /// Whether `time_limit` is in the humanoid's seconds, stretched on a slower robot by
    /// its pace ([`Workspace::pace`](crate::model::Workspace::pace)). Default true.
    pub paced: bool,
    /// Uniform jitter of the start, target and obstacle positions (m). Default 0.04.
    pub jitter: f64,
    /// Weight of the control-effort term (s²/rad²). Default 0.001.
    pub effort_weight: f64,
    /// IK starts tried for each start point once 100 draws (`HOME_ONLY_DRAWS`) from the rest
    /// posture alone found no start posture clear of the scene: the rest posture and
    /// `start_searches − 1` postures drawn once per task from a fixed seed, so an arm
    /// whose rest-seeded solution always runs a link into an obstacle (the Kinova's
    /// wrist beside the wall) finds another. 1 to 64. Default 8; recordings made before
    /// it ran with 1.
    pub start_searches: usize,
    /// Window: whether the 0.2 m hole is widened on each side by how much farther the
    /// robot's wrist geometry (what its last three joints move: wrist links, hand,
    /// fingers) lies from the approach axis than the humanoid's, in the humanoid's scale
    /// and by at most 6 cm, so a wrist that cannot pass the humanoid's hole (the Panda's
    /// gripper, the UR's offset wrist) gets one it can thread. 0 on the humanoid. Default
    /// true; recordings made before it ran without.
    pub fit_window: bool,
    /// Moving: whether a draw is refused when the ball, falling to the path's height,
    /// would pass within 3 cm of the arm standing at its start posture, so that the ball
    /// falls through the hand's way and not onto the arm before it has moved (it met the
    /// Kinova's wrist 0.1 s after the start). Default true; recordings made before it
    /// ran without.
    pub clear_fall: bool,
}

/// Draws of the start point that try the rest posture alone as the IK start before
/// [`ObstacleConfig::start_searches`] starts are tried: more than any humanoid episode
/// needs, so its episodes are what they were.
pub const HOME_ONLY_DRAWS: usize = 100;
/// The seed of the extra IK starts of [`ObstacleConfig::start_searches`].
const START_SEED: u64 = 0x0b57_ac1e;

impl ObstacleConfig {
    /// The preset for a layout, with the default settings.
    pub fn new(layout: Layout) -> Self {
        let name = match layout {
            Layout::Wall => "obstacle_wall",
            Layout::Pole => "obstacle_pole",
            Layout::Window => "obstacle_window",
            Layout::Moving => "obstacle_moving",
        };
        Self {
            name,
            layout,
            tolerance: 0.02,
            hold_time: 0.25,
            time_limit: 6.0,
            paced: true,
            jitter: 0.04,
            effort_weight: 0.001,
            start_searches: 8,
            fit_window: true,
            clear_fall: true,
        }
    }
}

/// Speed of the falling ball of [`Layout::Moving`] (m/s).
const FALL_SPEED: f64 = 0.5;
/// Radius of the falling ball (m).
const BALL_RADIUS: f64 = 0.05;

/// Reach past obstacles: the hand must come within `tolerance` of the target and stay
/// for `hold_time` without any robot link ever touching a scene object (obstacle, table
/// or ground); the first contact ends the episode as a failure. The start posture is solved by IK for a seeded start point of the hand and
/// rejected unless every link starts at least 3 cm from every obstacle.
///
/// Rewards: `distance` = −‖p_hand − p*‖ (m), `collision` = −1 on every step with a
/// robot–scene contact, `control_effort` = −w Σ q̇ᵢ², `success`. Outcome: `Terminated
/// { success: true }` when the hold completes, `Terminated { success: false }` at the
/// first contact, `Truncated` at the time limit. Goal: hand position and gaze point = target, obstacles = the
/// obstacles and the table (with the ball's velocity for `obstacle_moving`).
/// Observation: target − hand (m), signed distance from the hand frame's origin to the
/// nearest obstacle (m), that obstacle's centre − hand (m).
#[derive(Debug, Clone)]
pub struct ObstacleReach {
    config: ObstacleConfig,
    hand: LinkId,
    /// The IK starts of a start point: the rest posture, then the fixed extra ones.
    starts: Vec<Vec<f64>>,
    /// How much wider the window's hole is on each side than the humanoid's (m, in the
    /// humanoid's scale; [`ObstacleConfig::fit_window`]).
    hole_widening: f64,
    goal: Goal,
    target: Vector3<f64>,
    /// Ball of `Moving`: centre at t = 0 (m).
    ball_start: Vector3<f64>,
    hold: Hold,
    collided: bool,
    error: f64,
    observation: [f64; 7],
    /// The humanoid's scene on this robot.
    workspace: Workspace,
}

impl ObstacleReach {
    /// An obstacle task for a model with a `hand` frame.
    pub fn new(model: &RobotModel, config: ObstacleConfig) -> Result<Self> {
        common::validate(
            config.name,
            &[
                ("tolerance", positive(config.tolerance), "a distance > 0 m"),
                ("hold_time", non_negative(config.hold_time), "a time ≥ 0 s"),
                ("time_limit", positive(config.time_limit), "a time > 0 s"),
                ("jitter", non_negative(config.jitter) && config.jitter <= 0.1, "a distance in [0, 0.1] m"),
                ("effort_weight", non_negative(config.effort_weight), "a weight ≥ 0"),
                ("start_searches", (1..=64).contains(&config.start_searches), "a count from 1 to 64"),
            ],
            &config,
        )?;
        let mut rng = TaskRng::seed_from_u64(START_SEED);
        let mut starts = vec![Start::home(model).home];
        starts.extend(
            (1..config.start_searches).map(|_| model.limits().map(|l| rng.random_range(l.one_turn())).collect()),
        );
        let workspace = Workspace::of(model)?;
        let hole_widening = if config.fit_window && config.layout == Layout::Window {
            (wrist_radius(model)? / workspace.scale - humanoid_wrist_radius()?).clamp(0.0, MAX_HOLE_WIDENING)
        } else {
            0.0
        };
        Ok(Self {
            hand: model.roles().hand,
            starts,
            hole_widening,
            config,
            goal: Goal::default(),
            target: Vector3::zeros(),
            ball_start: Vector3::zeros(),
            hold: Hold::default(),
            collided: false,
            error: f64::INFINITY,
            observation: [0.0; 7],
            workspace,
        })
    }

    /// Start point, target and obstacles (as scene objects) for one draw, placed for
    /// the robot.
    fn layout(&self, rng: &mut TaskRng) -> (Vector3<f64>, Vector3<f64>, Vec<SceneObject>) {
        let (start, target, objects) = self.humanoid_layout(rng);
        let ws = &self.workspace;
        (ws.point(start), ws.point(target), objects.into_iter().map(|o| common::placed(ws, o)).collect())
    }

    /// [`ObstacleReach::layout`] in the humanoid's frame.
    fn humanoid_layout(&self, rng: &mut TaskRng) -> (Vector3<f64>, Vector3<f64>, Vec<SceneObject>) {
        let j = self.config.jitter;
        let mut jitter = |v: Vector3<f64>| v + Vector3::from_fn(|_, _| common::uniform(rng, [-j, j]));
        let solid = |id: &str, geometry: Geometry, at: Vector3<f64>, body: Body| SceneObject {
            id: id.into(),
            geometry,
            pose: Isometry3::translation(at.x, at.y, at.z),
            rgba: OBSTACLE_RGBA,
            body,
        };
        let slab = |x: f64, y: f64, z: f64| Geometry::Box { half_extents: Vector3::new(x, y, z) };
        match self.config.layout {
            Layout::Window => {
                let opening = jitter(Vector3::new(0.45, -0.2, 1.2));
                let start = jitter(Vector3::new(0.28, -0.42, 0.92));
                let target = jitter(opening + Vector3::new(0.12, 0.0, 0.0));
                // The wall spans y ∈ [−0.65, 0.25], z ∈ [0.8, 1.55] around a 0.2 × 0.2 m hole
                // (wider for a wrist wider than the humanoid's).
                let (x, half_hole, t) = (opening.x, 0.1 + self.hole_widening, 0.01);
                let (y0, y1, z0, z1) = (-0.65, 0.25, 0.8, 1.55);
                let (ylo, yhi) = (opening.y - half_hole, opening.y + half_hole);
                let (zlo, zhi) = (opening.z - half_hole, opening.z + half_hole);
                let objects = vec![
                    solid(
                        "window_left",
                        slab(t, 0.5 * (y1 - yhi), 0.5 * (z1 - z0)),
                        Vector3::new(x, 0.5 * (yhi + y1), 0.5 * (z0 + z1)),
                        Body::Fixed,
                    ),
                    solid(
                        "window_right",
                        slab(t, 0.5 * (ylo - y0), 0.5 * (z1 - z0)),
                        Vector3::new(x, 0.5 * (y0 + ylo), 0.5 * (z0 + z1)),
                        Body::Fixed,
                    ),
                    solid(
                        "window_top",
                        slab(t, half_hole, 0.5 * (z1 - zhi)),
                        Vector3::new(x, opening.y, 0.5 * (zhi + z1)),
                        Body::Fixed,
                    ),
                    solid(
                        "window_bottom",
                        slab(t, half_hole, 0.5 * (zlo - z0)),
                        Vector3::new(x, opening.y, 0.5 * (z0 + zlo)),
                        Body::Fixed,
                    ),
                ];
                (start, target, objects)
            }
            layout => {
                // The pole stands left of the shoulder so the arm starts on one side of it.
                let shift = if layout == Layout::Pole { Vector3::new(0.0, 0.16, 0.0) } else { Vector3::zeros() };
                let start = jitter(Vector3::new(0.40, -0.46, 1.08) + shift);
                let target = jitter(Vector3::new(0.40, -0.06, 1.08) + shift);
                let middle = 0.5 * (start + target);
                let object = match layout {
                    Layout::Wall => {
                        // Jittered sideways only, so its top is always 3 cm above the path.
                        let mut at = jitter(middle);
                        at.z = middle.z - 0.05;
                        solid("wall", slab(0.2, 0.01, 0.08), at, Body::Fixed)
                    }
                    Layout::Pole => {
                        // 3–7 cm beyond the path: the hand (4.5 cm half-width) hits it going
                        // straight, and the way round on the body's side (where the arm is)
                        // is the shorter.
                        let at = middle + Vector3::new(common::uniform(rng, [0.03, 0.07]), 0.0, 0.0);
                        let length = 1.45 - common::TABLE_TOP;
                        let base = Vector3::new(at.x, at.y, common::TABLE_TOP + 0.5 * length);
                        solid("pole", Geometry::Cylinder { radius: 0.03, length }, base, Body::Fixed)
                    }
                    _ => {
                        // Falls through the middle of the path 0.25–0.45 s after the start.
                        let meet = jitter(middle);
                        let delay = 0.35 + common::uniform(rng, [-0.1, 0.1]);
                        let at = meet + Vector3::new(0.0, 0.0, FALL_SPEED * delay);
                        solid("ball", Geometry::Sphere { radius: BALL_RADIUS }, at, Body::Kinematic)
                    }
                };
                (start, target, vec![object])
            }
        }
    }

    fn obstacle_goal(objects: &[SceneObject], ball_velocity: Vector3<f64>) -> Arc<[Obstacle]> {
        objects
            .iter()
            .filter(|o| o.body.collides())
            .map(|o| Obstacle {
                geometry: o.geometry.clone(),
                pose: o.pose,
                velocity: if o.body == Body::Kinematic { ball_velocity } else { Vector3::zeros() },
            })
            .collect()
    }

    /// The space the ball (the scene's last object) sweeps falling from its start down
    /// to `height`: a vertical capsule of the ball's radius.
    fn fall(scene: &[SceneObject], height: f64) -> Arc<[Obstacle]> {
        let Some(ball) = scene.last() else { return Arc::from([]) };
        let Geometry::Sphere { radius } = ball.geometry else { return Arc::from([]) };
        let top = ball.pose.translation.vector;
        let length = (top.z - height).max(0.0);
        let swept = Obstacle {
            geometry: Geometry::Capsule { radius, length },
            pose: Isometry3::translation(top.x, top.y, top.z - 0.5 * length),
            velocity: Vector3::zeros(),
        };
        Arc::from([swept])
    }

    fn ball_at(&self, t: f64) -> Vector3<f64> {
        self.ball_start - Vector3::new(0.0, 0.0, self.workspace.length(FALL_SPEED) * t)
    }

    fn measure(&mut self, hand: Vector3<f64>) {
        let to_target = self.target - hand;
        self.error = to_target.norm();
        let nearest = self
            .goal
            .obstacles
            .iter()
            .skip(1) // the table
            .map(|o| (o.distance(&hand), o.pose.translation.vector - hand))
            .fold((f64::INFINITY, Vector3::zeros()), |a, b| if b.0 < a.0 { b } else { a });
        let o = &mut self.observation;
        o[..3].copy_from_slice(to_target.as_slice());
        o[3] = nearest.0;
        o[4..].copy_from_slice(nearest.1.as_slice());
    }
}

impl Task for ObstacleReach {
    fn name(&self) -> &'static str {
        self.config.name
    }

    fn description(&self) -> &'static str {
        match self.config.layout {
            Layout::Wall => "reach around a wall across the straight path: within 2 cm for 0.25 s, no contact",
            Layout::Pole => "reach past a pole in the straight path: within 2 cm for 0.25 s, no contact",
            Layout::Window => "reach through a 0.2 m opening in a wall: within 2 cm for 0.25 s, no contact",
            Layout::Moving => "reach while a ball falls through the path: within 2 cm for 0.25 s, no contact",
        }
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        common::deadline(&self.workspace, self.config.paced, self.config.time_limit)
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["distance", "collision", "control_effort", "success"]
    }

    fn observation_names(&self) -> &'static [&'static str] {
        &[
            "target_minus_hand_x_m",
            "target_minus_hand_y_m",
            "target_minus_hand_z_m",
            "nearest_obstacle_distance_m",
            "nearest_obstacle_minus_hand_x_m",
            "nearest_obstacle_minus_hand_y_m",
            "nearest_obstacle_minus_hand_z_m",
        ]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        let mut poses = model.new_link_poses();
        let mut distances = LinkDistances::new(&model, self.workspace.length(0.03), 1);
        let ball_velocity = Vector3::new(0.0, 0.0, -self.workspace.length(FALL_SPEED));
        for draw in 0..common::MAX_DRAWS {
            let (start, target, objects) = self.layout(rng);
            let mut scene = vec![common::placed(&self.workspace, common::table())];
            scene.extend(objects);
            let goal = Goal {
                hand_position: Some(target),
                gaze_point: Some(target),
                obstacles: Self::obstacle_goal(&scene, ball_velocity),
                ..Goal::default()
            };
            let fall = (self.config.layout == Layout::Moving && self.config.clear_fall)
                .then(|| Self::fall(&scene, 0.5 * (start.z + target.z)));
            // The first IK start whose solution reaches the start point with every link
            // 3 cm off the scene.
            let searches = if draw < HOME_ONLY_DRAWS { 1 } else { self.starts.len() };
            let mut found = None;
            for seed in &self.starts[..searches] {
                let (miss, q) =
                    crate::ik::hand_position_ik(&model, self.hand, &start, std::slice::from_ref(seed), 200)?;
                if miss > 1e-3 {
                    continue;
                }
                model.forward_kinematics(&q, &mut poses)?;
                let mut clear = |obstacles: &[Obstacle]| distances.rows(&model, &poses, obstacles).is_empty();
                if clear(&goal.obstacles) && fall.as_deref().is_none_or(&mut clear) {
                    found = Some(q);
                    break;
                }
            }
            let Some(q) = found else { continue };
            if q0.len() != q.len() {
                return Err(crate::Error::Dimension {
                    what: "initial configuration buffer".into(),
                    got: q0.len(),
                    expected: q.len(),
                });
            }
            q0.copy_from_slice(&q);
            self.target = target;
            self.goal = goal;
            if self.config.layout == Layout::Moving {
                self.ball_start = scene.last().map_or(Vector3::zeros(), |o| o.pose.translation.vector);
            }
            self.hold = Hold::default();
            self.collided = false;
            self.measure(start);
            sim.clear_scene()?;
            sim.add_object(common::placed(&self.workspace, common::ground()))?;
            for object in scene {
                sim.add_object(object)?;
            }
            return sim.add_object(marker("target", target, self.config.tolerance, TARGET_RGBA));
        }
        Err(common::unsatisfiable(self.config.name, "collision-free start", &self.config))
    }

    fn update(&mut self, time: f64, sim: &mut Sim) -> Result<()> {
        if self.config.layout != Layout::Moving {
            return Ok(());
        }
        // The ball is where it will be at the end of the coming step; the goal says where
        // it is now and how fast it falls.
        let now = self.ball_at(time);
        let next = self.ball_at(time + sim.config().control_dt());
        // Copies the obstacle list only if a controller still holds the previous one.
        let obstacles = Arc::make_mut(&mut self.goal.obstacles);
        if let Some(ball) = obstacles.iter_mut().find(|o| o.velocity != Vector3::zeros()) {
            ball.pose = Isometry3::translation(now.x, now.y, now.z);
        }
        sim.set_object_pose("ball", Isometry3::translation(next.x, next.y, next.z))
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        self.measure(common::position(view.poses, self.hand));
        let touching = view.contacts.robot_scene_pairs > 0;
        self.collided |= touching;
        let c = &self.config;
        let success = !self.collided && self.hold.update(view.time, self.error <= c.tolerance, c.hold_time);
        common::write(
            rewards,
            &[
                -self.error,
                -f64::from(u8::from(touching)),
                common::effort(c.effort_weight, view.command),
                f64::from(u8::from(success)),
            ],
        );
        if touching {
            Outcome::Terminated { success: false }
        } else {
            common::reach_outcome(success, view.time, self.time_limit())
        }
    }

    fn error(&self) -> f64 {
        self.error
    }

    fn success(&self) -> bool {
        !self.collided && self.hold.done()
    }

    fn observe(&self, out: &mut [f64]) {
        common::write(out, &self.observation);
    }
}

/// The most the window's hole widens on each side (m, humanoid scale): a hole of at
/// most 0.32 m keeps the wall in the way of every link but the wrist's.
const MAX_HOLE_WIDENING: f64 = 0.06;

/// Joints from the hand that make the wrist, whose links must pass the window's hole.
const WRIST_JOINTS: usize = 3;

/// The radius of the cross-section that must pass the window's hole behind the hand
/// (m): the largest distance from the approach axis (from the wrist's origin to the
/// hand's) of any collision geometry the wrist's [`WRIST_JOINTS`] joints move (the
/// wrist links, the hand, a gripper's fingers, a tool), at rest. A box or cylinder
/// counts its corners, a sphere or capsule its centre or ends plus the radius, a mesh
/// its vertices.
fn wrist_radius(model: &RobotModel) -> Result<f64> {
    let hand = model.roles().hand;
    let poses = model.link_poses(&model.roles().rest)?;
    // The link the third moving joint from the hand moves (the wrist): its subtree is
    // what threads the hole behind the hand.
    let mut top = hand;
    let mut at = hand;
    let mut moving = 0;
    while let Some(ji) = model.links()[at.0].parent_joint {
        let joint = &model.joints()[ji];
        if joint.kind.is_moving() {
            top = joint.child;
            moving += 1;
            if moving == WRIST_JOINTS {
                break;
            }
        }
        at = joint.parent;
    }
    let mut below = vec![false; model.links().len()];
    below[top.0] = true;
    for joint in model.joints() {
        below[joint.child.0] |= below[joint.parent.0];
    }
    // The approach axis: from the wrist's origin to the hand's, in the hand frame.
    let frame = poses.get(hand).inverse();
    let wrist = (frame * poses.get(top)).translation.vector;
    let axis = if wrist.norm() > 1e-9 { -wrist.normalize() } else { Vector3::z() };
    let off_axis = |p: Vector3<f64>| (p - axis * p.dot(&axis)).norm();
    let mut radius: f64 = 0.0;
    for (li, link) in model.links().iter().enumerate().filter(|(li, _)| below[*li]) {
        let to_hand = frame * poses.get(crate::model::LinkId(li));
        for (pose, geometry) in &link.collisions {
            let place = to_hand * pose;
            let far = |p: Vector3<f64>, pad: f64| off_axis((place * nalgebra::Point3::from(p)).coords) + pad;
            let corners = |h: Vector3<f64>| {
                (0..8).map(move |i| Vector3::new(h.x * sign(i & 1), h.y * sign(i & 2), h.z * sign(i & 4)))
            };
            let reach = match geometry {
                Geometry::Box { half_extents } => corners(*half_extents).map(|c| far(c, 0.0)).fold(0.0, f64::max),
                Geometry::Sphere { radius } => far(Vector3::zeros(), *radius),
                Geometry::Cylinder { radius, length } => {
                    corners(Vector3::new(*radius, *radius, 0.5 * length)).map(|c| far(c, 0.0)).fold(0.0, f64::max)
                }
                Geometry::Capsule { radius, length } => far(Vector3::new(0.0, 0.0, 0.5 * length), *radius)
                    .max(far(Vector3::new(0.0, 0.0, -0.5 * length), *radius)),
                Geometry::Mesh { mesh: Some(mesh), .. } => mesh
                    .vertices
                    .iter()
                    .map(|v| far(Vector3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2])), 0.0))
                    .fold(0.0, f64::max),
                Geometry::Mesh { mesh: None, .. } => 0.0,
            };
            radius = radius.max(reach);
        }
    }
    Ok(radius)
}

/// The humanoid's [`wrist_radius`], computed once.
fn humanoid_wrist_radius() -> Result<f64> {
    static RADIUS: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    if let Some(r) = RADIUS.get() {
        return Ok(*r);
    }
    let radius = wrist_radius(&crate::model::RobotModel::humanoid()?)?;
    Ok(*RADIUS.get_or_init(|| radius))
}

/// −1 where `bit` is 0, +1 where it is set.
fn sign(bit: usize) -> f64 {
    if bit == 0 { -1.0 } else { 1.0 }
}
