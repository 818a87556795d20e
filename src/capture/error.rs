//! Typed errors of the capture readers and of the analyses built on them.

use std::path::PathBuf;

/// What went wrong while reading or analysing a capture. Every variant says where (file, line,
/// column) and what to do about it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CaptureError {
    /// The file could not be opened or read.
    #[error("cannot read {path}: {source} (check the path and its permissions)")]
    Io {
        /// The file that failed.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file has no header line, or no data rows at all.
    #[error("{path}: the file is empty or has no data rows (expected a header line and one row per frame)")]
    Empty {
        /// The empty file.
        path: PathBuf,
    },
    /// A column the format requires is not in the header.
    #[error("{path}: the header has no `{column}` column (is this a {format} file? found columns: {found})")]
    MissingColumn {
        /// The file.
        path: PathBuf,
        /// The column that is required.
        column: String,
        /// The format being read.
        format: &'static str,
        /// The first header names actually found (shortened).
        found: String,
    },
    /// A row is malformed (too many fields, or a field of the wrong kind).
    #[error("{path}:{line}: {reason}")]
    BadRow {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong and what was expected.
        reason: String,
    },
    /// A field is not a number.
    #[error("{path}:{line}: column `{column}` is `{text}`, not a number")]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Header name of the column.
        column: String,
        /// The offending text (shortened).
        text: String,
    },
    /// A field parsed as NaN or infinity. Captures never hold such values legitimately, so this is
    /// refused rather than propagated into every average computed from the take.
    #[error("{path}:{line}: column `{column}` is {value}, not a finite number (remove or repair the row)")]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Header name of the column.
        column: String,
        /// The value read.
        value: f64,
    },
    /// A timecode or time field that cannot be parsed.
    #[error("{path}:{line}: time `{text}` is not of the form {expected}")]
    BadTime {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// The offending text.
        text: String,
        /// A description of the expected form.
        expected: &'static str,
    },
    /// Time does not increase from one row to the next.
    #[error(
        "{path}:{line}: time {time:.4} s is not after the previous row's {previous:.4} s \
         (rows must be in recording order without duplicates; sort the file or split the take)"
    )]
    NonMonotonicTime {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Time of the previous row, seconds from the first row.
        previous: f64,
        /// Time of this row, seconds from the first row.
        time: f64,
    },
    /// Every frame of the take is a tracking loss, so there is nothing to repair from.
    #[error("{path}: no frame of the take has valid tracking data")]
    NoValidFrames {
        /// The file.
        path: PathBuf,
    },
    /// A glTF file could not be loaded or lacks what was asked for.
    #[error("{path}: {reason}")]
    Gltf {
        /// The file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// A landmark/marker description (JSON) is malformed.
    #[error("{path}: {reason}")]
    Landmarks {
        /// The file.
        path: PathBuf,
        /// What failed.
        reason: String,
    },
    /// An argument to an analysis is unusable (for example a frame rate of zero).
    #[error("invalid input: {0}")]
    Invalid(String),
    /// A RON transition library could not be parsed or written.
    #[error(transparent)]
    Library(#[from] crate::timeline::library::LibraryError),
}

impl CaptureError {
    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> CaptureError {
        CaptureError::Io { path: path.to_path_buf(), source }
    }
}

/// Shortens a piece of user text for an error message.
pub(crate) fn shorten(text: &str) -> String {
    const MAX: usize = 40;
    if text.chars().count() <= MAX {
        text.to_string()
    } else {
        let cut: String = text.chars().take(MAX).collect();
        format!("{cut}…")
    }
}
