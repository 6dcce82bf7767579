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

    /// An input that cannot be read (missing, unreadable): the user's.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// An output that could not be written (disk full, file-size limit,
    /// permissions): a failure of the machine, not of the input.
    #[error("writing {path}: {source}")]
    Write {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// The mesh at this tolerance would be larger than allowed.
    #[error(
        "mesh.chord_tol_mm: {chord_tol_mm} mm would need about {estimate} triangles, more than mesh.max_triangles = {max_triangles}; raise the tolerance (--tolerance) or max_triangles (--max-triangles)"
    )]
    TriangleBudget {
        chord_tol_mm: f64,
        estimate: u64,
        max_triangles: u64,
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

    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Write {
            path: path.into(),
            source,
        }
    }

    /// What kind of failure this is, for the exit code.
    pub fn class(&self) -> ErrorClass {
        match self {
            Error::Geometry(_) => ErrorClass::Printability,
            Error::Write { .. } => ErrorClass::Runtime,
            _ => ErrorClass::BadInput,
        }
    }

    /// Whether this error is the user's input (exit code 2).
    pub fn is_user_input(&self) -> bool {
        self.class() == ErrorClass::BadInput
    }
}

/// The three ways a run can fail, as the command line reports them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorClass {
    /// The input is wrong: a field, a file, a line (exit code 2).
    BadInput,
    /// The input is valid but the shape or job cannot be made (exit code 1).
    Printability,
    /// The disk or the device failed (exit code 3).
    Runtime,
}

pub type Result<T> = std::result::Result<T, Error>;
