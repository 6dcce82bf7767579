//! Library error type. Every variant names what the user gave that is wrong
//! (field, file, line), so the binary can print it once and exit with code 2.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A spec field is out of its accepted range or inconsistent.
    #[error("{field}: {message}")]
    Spec { field: String, message: String },

    /// TOML that does not parse or names an unknown field.
    #[error("{file}: {message}")]
    Parse { file: String, message: String },

    #[error("unknown preset `{name}`; run `shellprint presets` to list them")]
    UnknownPreset { name: String },

    /// The OS error is part of the message, not a separate cause: a chain
    /// printer (`{:#}`) would otherwise say it twice.
    #[error("{path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },

    /// The input is valid but the computation cannot produce a sound result
    /// (e.g. a surface that degenerates everywhere).
    #[error("{0}")]
    Geometry(String),
}

impl Error {
    pub fn spec(field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Spec {
            field: field.into(),
            message: message.into(),
        }
    }

    pub fn io(path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            error,
        }
    }

    /// Whether this error is the user's input (exit code 2) rather than a
    /// failed computation.
    pub fn is_user_input(&self) -> bool {
        !matches!(self, Error::Geometry(_))
    }
}

pub type Result<T> = std::result::Result<T, Error>;
