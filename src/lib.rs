#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod controllers;
pub mod env;
pub mod episode;
pub mod error;
pub mod eval;
mod files;
pub mod ik;
pub mod model;
pub mod picture;
pub mod record;
pub mod tasks;

pub use env::gym::make;

pub use error::{Error, Result};
pub use model::{JointId, LinkId, RobotModel};
