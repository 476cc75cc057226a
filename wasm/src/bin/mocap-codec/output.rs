//! Standard output for the commands. Rust ignores SIGPIPE, so `println!` panics when the
//! reader has gone (`mocap-codec codecs | head`); [`line`] returns an error instead, and
//! `main` ends quietly on it, as a Unix tool ends when its pipe closes.

use mocap_codec::{Error, Result};
use std::io::{ErrorKind, Write};

const CLOSED: &str = "closed by its reader";

/// Writes one line (what the `say!` macro formats).
pub fn line(args: std::fmt::Arguments) -> Result<()> {
    writeln!(std::io::stdout().lock(), "{args}").map_err(|e| Error::Io {
        path: "standard output".into(),
        message: if e.kind() == ErrorKind::BrokenPipe { CLOSED.into() } else { e.to_string() },
    })
}

/// Whether `error` is [`line`]'s report of a reader that went away (nothing to tell anyone).
pub fn is_closed(error: &Error) -> bool {
    matches!(error, Error::Io { message, .. } if message == CLOSED)
}
