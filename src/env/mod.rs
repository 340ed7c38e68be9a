//! The simulated world: Rapier physics for the robot and the scene.

pub mod accuracy;
mod config;
pub mod gym;
mod rapier_robot;
mod scene;
mod sim;
mod world;

pub use config::SimConfig;
pub(crate) use rapier_robot::pose32;
pub use scene::{Body, SceneObject};
pub use sim::{ContactSummary, Sim};
