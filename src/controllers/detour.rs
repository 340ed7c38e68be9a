//! Planning around obstacles for the hand: A* on a grid, then a local controller along
//! the waypoints. Pushing toward the goal stalls behind a wall (the task gradient points
//! into it); a path does not.

use super::params::{self, ParamSet, param_set};
use super::{ControlInput, ControlReport, Controller, Param};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::{Goal, Obstacle, SmoothPoint};
use nalgebra::Vector3;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

param_set! {
    /// The parameters of [`Detour`]'s planner (the wrapped controller has its own).
    pub struct DetourParams {
        /// Clearance of the hand path from obstacles.
        pub margin: f64, "m", Positive;
        /// A* grid cell size.
        pub cell: f64, "m", Positive;
        /// ω: the inner controller's target follows the waypoints critically damped
        /// (0 = in steps).
        pub aim_frequency: f64, "1/s", NonNegative;
    }
}

/// Largest grid side (cells); the cell grows if the search box needs more.
const MAX_SIDE: usize = 40;
/// How far the search box extends beyond the hand and target (m).
const BOX_MARGIN: f64 = 0.3;
/// Largest number of waypoints kept.
const MAX_WAYPOINTS: usize = 64;

/// Wraps a controller (`reachlab run --controller detour` wraps `qp`, whose velocity
/// dampers keep every link clear). When the straight segment from the hand to the target
/// passes within `margin` of an obstacle of the goal, it plans a path for the hand point:
/// A* over a grid of `cell`-sized cells (26-neighbour moves, Euclidean cost and
/// heuristic) in the box spanned by hand and target grown by 0.3 m, with cells closer
/// than `margin` to an obstacle blocked, shortened to the waypoints that see each other
/// in a straight line. The inner controller then gets the next waypoint as its hand
/// target, skipping ahead as soon as a later one is in clear view. It replans when the
/// target moves by more than a cell or the way to the next waypoint gets blocked (a
/// moving obstacle); a search that found no path is not repeated until the target moves
/// (the hand then heads straight for the target). The point handed to the inner
/// controller follows the next waypoint (the target, at the last) smoothly from where
/// the hand was when obstacles appeared, critically damped at `aim_frequency` ω
/// ([`SmoothPoint`]), so moving on to the next waypoint is not a step in its reference.
/// Cells as close to an obstacle as the hand or the target already are stay open, so a
/// hand the dampers let closer than `margin` can still leave. The grid is allocated at
/// construction; only the search's open list may grow. Without obstacles, or without a
/// hand target, it is the inner controller.
#[derive(Debug)]
pub struct Detour<C> {
    inner: C,
    /// The planner's parameters.
    pub params: DetourParams,
    hand: LinkId,
    grid: Grid,
    waypoints: Vec<Vector3<f64>>,
    next: usize,
    planned_for: Option<Vector3<f64>>,
    /// Whether the last search found no path (it is not repeated for the same target).
    failed: bool,
    /// The smoothed point, from the hand at the first command of an episode.
    aim: Option<SmoothPoint>,
}

impl<C: Controller> Detour<C> {
    /// Default ω of the smoothed point (1/s): 95 % of a step in 0.3 s. With it the planner
    /// moves on from waypoint to waypoint without a jump of the command (≤ 2 reversals of
    /// a joint in a second on the obstacle tasks, was 4–5) for 0.2–0.3 s more to reach;
    /// 8 gives ≤ 1 for 0.6 s more (docs/physics.md, "Chatter").
    pub const DEFAULT_AIM_FREQUENCY: f64 = 16.0;

    /// Wraps `inner` for the `hand` frame of `model`: margin 0.08 m, cell 0.03 m, ω
    /// [`Detour::DEFAULT_AIM_FREQUENCY`].
    pub fn new(inner: C, model: &RobotModel) -> Result<Self> {
        Ok(Self {
            inner,
            params: DetourParams { margin: 0.08, cell: 0.03, aim_frequency: Self::DEFAULT_AIM_FREQUENCY },
            hand: model.roles().hand,
            grid: Grid::new(),
            waypoints: Vec::with_capacity(MAX_WAYPOINTS),
            next: 0,
            planned_for: None,
            failed: false,
            aim: None,
        })
    }

    /// The current waypoints (m, world), the last one the target.
    pub fn waypoints(&self) -> &[Vector3<f64>] {
        &self.waypoints
    }

    fn plan(&mut self, from: Vector3<f64>, target: Vector3<f64>, obstacles: &[Obstacle]) {
        self.waypoints.clear();
        self.next = 0;
        self.planned_for = Some(target);
        self.failed = false;
        if clear(&from, &target, obstacles, self.params.margin, self.params.cell) {
            self.waypoints.push(target);
            return;
        }
        // Cells as close as the hand or the target already are stay open.
        let margin = self.params.margin.min(clearance(&from, obstacles)).min(clearance(&target, obstacles));
        self.failed = !self.grid.search(from, target, obstacles, margin, self.params.cell);
        if !self.failed {
            // String pulling: from each kept point, jump to the farthest path point in view.
            let path = &self.grid.path;
            let mut at = from;
            let mut i = 0;
            while i + 1 < path.len() && self.waypoints.len() + 1 < MAX_WAYPOINTS {
                let mut j = path.len() - 1;
                while j > i + 1 && !clear(&at, &path[j], obstacles, self.params.margin, self.params.cell) {
                    j -= 1;
                }
                if j == path.len() - 1 {
                    break;
                }
                self.waypoints.push(path[j]);
                at = path[j];
                i = j;
            }
        }
        self.waypoints.push(target);
    }
}

/// Whether the segment a→b keeps `margin` from every obstacle, sampled every half cell.
/// Points may come as close as a or b already are (leaving a tight spot is allowed).
fn clear(a: &Vector3<f64>, b: &Vector3<f64>, obstacles: &[Obstacle], margin: f64, cell: f64) -> bool {
    let needed = margin.min(clearance(a, obstacles)).min(clearance(b, obstacles)) - 1e-9;
    let steps = ((b - a).norm() / (0.5 * cell)).ceil().max(1.0) as usize;
    (1..steps).all(|k| clearance(&a.lerp(b, k as f64 / steps as f64), obstacles) >= needed)
}

/// Distance from a point to the nearest obstacle (m; +∞ without obstacles).
fn clearance(p: &Vector3<f64>, obstacles: &[Obstacle]) -> f64 {
    obstacles.iter().map(|o| o.distance(p)).fold(f64::INFINITY, f64::min)
}

/// The A* grid, allocated once.
#[derive(Debug)]
struct Grid {
    origin: Vector3<f64>,
    side: [usize; 3],
    cell: f64,
    /// Per cell: 0 unknown, 1 free, 2 blocked.
    occupancy: Vec<u8>,
    cost: Vec<f64>,
    parent: Vec<u32>,
    open: BinaryHeap<Reverse<(u64, u32)>>,
    path: Vec<Vector3<f64>>,
}

impl Grid {
    fn new() -> Self {
        let cells = MAX_SIDE.pow(3);
        Self {
            origin: Vector3::zeros(),
            side: [0; 3],
            cell: 0.0,
            occupancy: vec![0; cells],
            cost: vec![f64::INFINITY; cells],
            parent: vec![u32::MAX; cells],
            open: BinaryHeap::with_capacity(cells),
            path: Vec::with_capacity(3 * MAX_SIDE),
        }
    }

    fn centre(&self, i: usize) -> Vector3<f64> {
        let (x, y, z) = (i % self.side[0], (i / self.side[0]) % self.side[1], i / (self.side[0] * self.side[1]));
        self.origin + Vector3::new(x as f64, y as f64, z as f64) * self.cell
    }

    fn index(&self, p: &Vector3<f64>) -> usize {
        let c = (p - self.origin) / self.cell;
        let at = |v: f64, s: usize| (v.round().max(0.0) as usize).min(s - 1);
        at(c.x, self.side[0]) + self.side[0] * (at(c.y, self.side[1]) + self.side[1] * at(c.z, self.side[2]))
    }

    /// A* from `from` to `to`; on success `path` holds the cell centres from start to goal.
    fn search(&mut self, from: Vector3<f64>, to: Vector3<f64>, obstacles: &[Obstacle], margin: f64, cell: f64) -> bool {
        let lo = from.inf(&to).add_scalar(-BOX_MARGIN);
        let hi = from.sup(&to).add_scalar(BOX_MARGIN);
        let extent = hi - lo;
        self.cell = cell.max(extent.max() / (MAX_SIDE - 1) as f64);
        self.origin = lo;
        self.side = [0, 1, 2].map(|a| ((extent[a] / self.cell).ceil() as usize + 1).min(MAX_SIDE));
        let cells = self.side.iter().product::<usize>();
        self.occupancy[..cells].fill(0);
        self.cost[..cells].fill(f64::INFINITY);
        self.parent[..cells].fill(u32::MAX);
        self.open.clear();
        self.path.clear();
        let (start, goal) = (self.index(&from), self.index(&to));
        let goal_point = self.centre(goal);
        let key = |f: f64| (f * 1e6) as u64;
        self.cost[start] = 0.0;
        self.open.push(Reverse((key((self.centre(start) - goal_point).norm()), start as u32)));
        while let Some(Reverse((_, current))) = self.open.pop() {
            let current = current as usize;
            if current == goal {
                let mut i = goal;
                while i != start {
                    self.path.push(self.centre(i));
                    i = self.parent[i] as usize;
                }
                self.path.push(from);
                self.path.reverse();
                return true;
            }
            let here = self.centre(current);
            let (x, y, z) = (
                (current % self.side[0]) as isize,
                ((current / self.side[0]) % self.side[1]) as isize,
                (current / (self.side[0] * self.side[1])) as isize,
            );
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny, nz) = (x + dx, y + dy, z + dz);
                        let inside = |v: isize, s: usize| v >= 0 && (v as usize) < s;
                        if (dx, dy, dz) == (0, 0, 0)
                            || !inside(nx, self.side[0])
                            || !inside(ny, self.side[1])
                            || !inside(nz, self.side[2])
                        {
                            continue;
                        }
                        let next = nx as usize + self.side[0] * (ny as usize + self.side[1] * nz as usize);
                        let there = self.centre(next);
                        if self.occupancy[next] == 0 {
                            let free = clearance(&there, obstacles) >= margin;
                            self.occupancy[next] = if free || next == goal { 1 } else { 2 };
                        }
                        if self.occupancy[next] == 2 {
                            continue;
                        }
                        let cost = self.cost[current] + (there - here).norm();
                        if cost < self.cost[next] {
                            self.cost[next] = cost;
                            self.parent[next] = current as u32;
                            self.open.push(Reverse((key(cost + (there - goal_point).norm()), next as u32)));
                        }
                    }
                }
            }
        }
        false
    }
}

impl<C: Controller> Controller for Detour<C> {
    fn name(&self) -> &'static str {
        "detour"
    }

    fn params(&self) -> Vec<Param> {
        let mut p = self.params.list();
        p.extend(self.inner.params());
        p
    }

    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()> {
        params::set_wrapped(self.name(), &mut self.params, &mut self.inner, fields)
    }

    fn validate(&self) -> Result<()> {
        self.inner.validate()
    }

    fn wrapped(&self) -> Option<&dyn Controller> {
        Some(&self.inner)
    }

    fn reset(&mut self) {
        self.waypoints.clear();
        self.next = 0;
        self.planned_for = None;
        self.failed = false;
        self.aim = None;
        self.inner.reset();
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let obstacles = &input.goal.obstacles;
        let Some(target) = input.goal.hand_position.filter(|_| !obstacles.is_empty()) else {
            self.aim = None;
            return self.inner.command(input, qdot);
        };
        let hand = input.poses.get(self.hand).translation.vector;
        let stale = self.planned_for.is_none_or(|p| (p - target).norm() > self.params.cell);
        let blocked = || {
            !self.failed && !clear(&hand, &self.waypoints[self.next], obstacles, self.params.margin, self.params.cell)
        };
        if stale || self.waypoints.is_empty() || blocked() {
            self.plan(hand, target, obstacles);
        }
        let last = self.waypoints.len() - 1;
        while self.next < last
            && ((self.waypoints[self.next] - hand).norm() < 1.5 * self.params.cell
                || clear(&hand, &self.waypoints[self.next + 1], obstacles, self.params.margin, self.params.cell))
        {
            self.next += 1;
        }
        let waypoint = if self.next == last { target } else { self.waypoints[self.next] };
        let aim = self.aim.get_or_insert(SmoothPoint::at_rest(hand));
        let waypoint = aim.follow(waypoint, self.params.aim_frequency, input.dt);
        let velocity = if self.next == last { input.goal.hand_velocity } else { None };
        let goal = Goal { hand_position: Some(waypoint), hand_velocity: velocity, ..input.goal.clone() };
        let mut report = self.inner.command(&ControlInput { goal: &goal, ..*input }, qdot);
        report.error_norm = (target - hand).norm();
        report
    }
}
