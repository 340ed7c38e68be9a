//! Standard output that cannot panic: a reader that went away (`reachlab list | head -1`)
//! ends the command quietly, and a device that cannot take the text (`> /dev/full`) is
//! an error that says so.

use reachlab::{Error, Result};
use std::io::Write;

/// Writes `args` and a newline to standard output. A closed pipe is
/// [`Error::OutputClosed`] (the command stops without a message, as Unix tools do); any
/// other failure is an I/O error naming standard output.
pub fn line(args: std::fmt::Arguments) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args).and_then(|()| out.write_all(b"\n")).map_err(|source| {
        if source.kind() == std::io::ErrorKind::BrokenPipe {
            Error::OutputClosed
        } else {
            Error::Io { action: "cannot write to", path: "standard output".into(), source }
        }
    })
}
