#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod bench;
mod cache;
pub mod controllers;
pub mod engine;
pub mod error;
pub mod eval;
mod fields;
pub mod files;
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

/// The manual's pages (`docs/`), so the Rust examples they show compile and run as doc
/// tests, as the README's do.
#[cfg(doctest)]
mod manual {
    macro_rules! pages {
        ($($name:ident = $file:literal),* $(,)?) => {$(
            #[doc = include_str!($file)]
            struct $name;
        )*};
    }
    pages!(
        Bench = "../docs/bench.md",
        Cli = "../docs/cli.md",
        Controllers = "../docs/controllers.md",
        Eval = "../docs/eval.md",
        Gym = "../docs/gym.md",
        Ik = "../docs/ik.md",
        Physics = "../docs/physics.md",
        Recordings = "../docs/recordings.md",
        Robots = "../docs/robots.md",
        Speed = "../docs/speed.md",
        Tasks = "../docs/tasks.md",
        Verification = "../docs/verification.md",
    );
}
