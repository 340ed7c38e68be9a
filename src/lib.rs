#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod error;
pub mod controllers;
pub mod env;
pub mod model;

pub use error::{Error, Result};
pub use model::{JointId, LinkId, RobotModel};
