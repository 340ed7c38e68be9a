//! The subcommands of the `reachlab` binary.

pub mod bench;
pub mod eval;
pub mod ik;
pub mod inspect;
pub mod kin;
pub mod list;
pub mod plot;
pub mod recover;
pub mod replay;
pub mod run;
pub mod settings;
pub mod snapshot;
