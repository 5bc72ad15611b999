//! Writing to stdout and stderr without panicking (`println!` panics when a write fails).
//!
//! - A closed stdout (the reader went away, as with `cell kin … | head -c 10`) is not an error:
//!   the output stops, the command finishes its work and keeps its exit code, as Unix filters
//!   that handle EPIPE do.
//! - Any other failure to write stdout (a full disk: `> /dev/full`) is an error, exit 1.
//! - stderr (progress, messages) is best effort: where would its own failure be reported?

use crate::error::CliError;
use std::io::{ErrorKind, Write};

/// Writes `text` to stdout and flushes it (see the module docs for what a failure is).
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Ok(()),
        r => r.map_err(CliError::Stdout),
    }
}

/// Writes `line` and a newline to stderr, ignoring failure.
pub fn warn(line: &str) {
    let _ = writeln!(std::io::stderr(), "{line}");
}
