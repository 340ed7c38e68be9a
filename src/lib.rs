#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod bench;
pub mod controllers;
pub mod engine;
pub mod error;
pub mod eval;
mod files;
pub mod gym;
pub mod ik;
pub mod model;
pub mod picture;
pub mod record;
pub mod scene;
pub mod sim;
mod stop;
pub mod tasks;

pub use gym::make;

pub use error::{Error, Result};
pub use model::{JointId, LinkId, RobotModel, RobotProfile};
