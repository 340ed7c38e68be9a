//! The simulated world: Rapier physics for the robot and the scene. Knows the robot
//! and the scene's objects, nothing of tasks or controllers.

pub mod accuracy;
mod config;
mod rapier_robot;
mod simulator;
mod world;

pub use config::SimConfig;
pub use simulator::Sim;
