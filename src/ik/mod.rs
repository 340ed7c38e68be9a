//! Batch numerical inverse kinematics: a configuration q for a target pose of a frame
//! on a serial chain of a [`RobotModel`](crate::RobotModel).
//!
//! Error e = [t* − t(q); angle-axis of R* R(q)ᵀ] in the base frame's axes, E = ½ eᵀWe;
//! success when E < tol (default 1e-6). A solve runs up to `searches` searches, each
//! at most `iters` steps of a [`Method`] (E evaluated before the first and after each) (Newton–Raphson, Gauss–Newton,
//! Levenberg–Marquardt with Wampler, Chan or Sugihara damping, and reachlab's
//! LM-restart), search s starting from a given q0\[s\] or a seeded random valid q.
//! Haviland & Corke (2023), Part I, §4, Table 1 is the protocol this reproduces.
//! [`SrsArm`] is the closed form for the humanoid's S-R-S arm, [`hand_position_ik`] the
//! position-only solve on the whole robot that tasks use to place reachable targets, and
//! [`DampedInverse`] the damped least-squares inverse the controllers share.

mod chain;
mod damped;
pub(crate) mod dense;
mod method;
mod position;
mod solver;
mod srs;

pub use chain::Chain;
pub use damped::DampedInverse;
pub use dense::MAX_DOF;
pub use method::{METHODS, Method};
pub use position::hand_position_ik;
pub use solver::{IkOptions, IkResult, IkSolver, IkStatus, MAX_TARGET_DISTANCE, pose_error, pose_from_rows};
pub use srs::SrsArm;
