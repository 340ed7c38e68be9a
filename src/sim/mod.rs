//! The simulated world: Rapier physics for the robot and the scene. Knows the robot
//! and the scene's objects, nothing of tasks or controllers.

pub mod accuracy;
mod collision_pairs;
mod config;
mod rapier_robot;
mod simulator;
mod world;

pub use collision_pairs::{ALWAYS_SHARE, NEVER_DISTANCE, PairClass, SAMPLES as PAIR_SAMPLES, TOUCH_DISTANCE};
pub use config::SimConfig;
pub use simulator::Sim;
