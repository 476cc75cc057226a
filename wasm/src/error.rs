//! The one error type of the crate.
//!
//! Every fallible function returns [`Result`]. Variants say *why* something failed so that a
//! caller (the CLI, the web page, a test) can show a message that names the problem; nothing in
//! this crate panics on bad input, because a panic inside WebAssembly kills the page's codec.

use std::fmt;

/// Why an operation failed.
#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    /// Text or bytes that do not follow their format. `source` names the file (or "bitstream"),
    /// `line` is 1-based where the format has lines.
    Malformed { source: String, line: Option<usize>, message: String },
    /// Valid input that uses a feature this crate does not implement.
    Unsupported { what: String },
    /// A size or count above the guard that protects against hostile input; checked before
    /// anything is allocated.
    Limit { field: String, value: u64, max: u64 },
    /// A bitstream whose checksum or structure does not hold.
    Corrupt { what: String },
    /// A bitstream that ends before `needed` bytes of `what` could be read.
    Truncated { what: String, needed: u64, available: u64 },
    /// A bitstream written by a newer format version than this decoder knows.
    FutureVersion { found: u32, supported: u32 },
    /// A codec or tool parameter with a value outside its range, or an unknown name.
    InvalidParameter { name: String, message: String },
    /// Reading or writing a file failed.
    Io { path: String, message: String },
    /// An answer that could not be written as JSON (`what` names it): a bug in a `Serialize`
    /// impl, never the caller's input.
    Serialise { what: String, message: String },
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// A [`Error::Malformed`] at a given line of a named source.
    pub fn malformed(source: &str, line: usize, message: impl Into<String>) -> Self {
        Error::Malformed { source: source.to_string(), line: Some(line), message: message.into() }
    }

    /// A [`Error::Malformed`] without a line (binary input).
    pub fn malformed_bytes(source: &str, message: impl Into<String>) -> Self {
        Error::Malformed { source: source.to_string(), line: None, message: message.into() }
    }

    /// A [`Error::InvalidParameter`].
    pub fn parameter(name: &str, message: impl Into<String>) -> Self {
        Error::InvalidParameter { name: name.to_string(), message: message.into() }
    }

    /// Fails with [`Error::Limit`] when `value > max`.
    pub fn check_limit(field: &str, value: u64, max: u64) -> Result<()> {
        if value > max {
            Err(Error::Limit { field: field.to_string(), value, max })
        } else {
            Ok(())
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Malformed { source, line: Some(line), message } => {
                write!(f, "{source}:{line}: {message}")
            }
            Error::Malformed { source, line: None, message } => write!(f, "{source}: {message}"),
            Error::Unsupported { what } => write!(f, "unsupported: {what}"),
            Error::Limit { field, value, max } => {
                write!(f, "limit exceeded: {field} is {value}, at most {max} is accepted")
            }
            Error::Corrupt { what } => write!(f, "corrupt bitstream: {what}"),
            Error::Truncated { what, needed, available } => write!(
                f,
                "truncated bitstream: {what} needs {needed} bytes but only {available} remain"
            ),
            Error::FutureVersion { found, supported } => write!(
                f,
                "bitstream format version {found} is newer than this decoder (supports up to {supported})"
            ),
            Error::InvalidParameter { name, message } => write!(f, "parameter `{name}`: {message}"),
            Error::Io { path, message } => write!(f, "{path}: {message}"),
            Error::Serialise { what, message } => write!(f, "{what} cannot be written as JSON: {message}"),
        }
    }
}

impl std::error::Error for Error {}
