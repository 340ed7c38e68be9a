//! The subcommands of the `reachlab` binary.

/// `println!` that returns an error instead of panicking when standard output cannot
/// be written ([`output::line`]); use it in functions returning `Result`.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::output::line(format_args!($($arg)*))?
    };
}

pub mod bench;
pub mod eval;
pub mod ik;
pub mod inspect;
pub mod kin;
pub mod list;
pub mod output;
pub mod plot;
pub mod progress;
pub mod recover;
pub mod replay;
pub mod run;
pub mod settings;
pub mod snapshot;
pub mod view;
