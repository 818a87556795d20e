//! The transition library: everything the data-driven interpolators and the blink layer read at
//! run time — transition curves cut from capture, their statistics, the learned progress models
//! and blink timing. A RON file (`*.transitions.ron`), a Bevy asset with a loader, and compiled
//! into the crate as [`TransitionLibrary::bundled`] (parsed once, shared).
//!
//! [`crate::capture`] builds libraries from capture takes; this module only reads, writes and
//! serves them, so the run-time side never depends on the capture readers.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

#[cfg(feature = "bevy")]
use bevy::asset::Asset;
#[cfg(feature = "bevy")]
use bevy::reflect::TypePath;
use serde::{Deserialize, Serialize};

use crate::io::RonDocument;

use super::blink::BlinkTiming;
use super::progress::{IntervalShape, ProgressModel, direction_of};
use super::regions::{TransitionDirection, TransitionRegion};

/// Version of the RON layout written by this code.
pub const FORMAT_VERSION: u32 = 1;

/// One transition cut from capture: a flat leading part, then a quick movement; values run from 0
/// at the start to 1 at the end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TransitionCurve {
    /// Region of the signal it was cut from.
    pub region: TransitionRegion,
    /// Whether the signal rose (into an expression) or fell (out of it).
    pub direction: TransitionDirection,
    /// Length of the flat leading part, seconds.
    pub lead: f32,
    /// Length of the movement itself, seconds.
    pub duration: f32,
    /// Change of the signal over the segment (millimetres for markers, weight units in weight space).
    pub magnitude: f32,
    /// Samples per second of `samples`.
    pub sample_rate: f32,
    /// Normalised values from the start of the lead to the end of the movement.
    pub samples: Vec<f32>,
    /// The take it was cut from.
    pub take: String,
}

impl TransitionCurve {
    /// The curve's value `t` seconds after its start (linear between samples, clamped to the ends).
    pub fn sample(&self, t: f32) -> f32 {
        let n = self.samples.len();
        if n == 0 {
            return 0.0;
        }
        let x = (t * self.sample_rate).max(0.0);
        let i = x.floor() as usize;
        if i + 1 >= n {
            return self.samples[n - 1];
        }
        let f = x - i as f32;
        self.samples[i] + f * (self.samples[i + 1] - self.samples[i])
    }
}

/// Summary of the curves of one region and direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveStatistics {
    /// Region.
    pub region: TransitionRegion,
    /// Direction.
    pub direction: TransitionDirection,
    /// Number of curves.
    pub count: usize,
    /// Movement duration quantiles (10, 25, 50, 75, 90 %), seconds.
    pub duration_quantiles: [f32; 5],
    /// Share of movements shorter than one second (the paper: "less than a second").
    pub share_under_one_second: f32,
    /// Median flat leading part, seconds.
    pub median_lead: f32,
    /// Median magnitude.
    pub median_magnitude: f32,
}

/// The transition library asset.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Asset, TypePath))]
pub struct TransitionLibrary {
    /// Layout version (`FORMAT_VERSION`).
    pub format_version: u32,
    /// Where the capture came from and its licence (kept with the derived data).
    pub source: String,
    /// How the transition information was computed (virtual markers or weight space).
    pub marker_source: String,
    /// Names of the takes the library was built from.
    pub takes: Vec<String>,
    /// Transition curves for the paper's interpolation.
    pub curves: Vec<TransitionCurve>,
    /// Statistics per region and direction.
    pub statistics: Vec<CurveStatistics>,
    /// Expected-progress models, one per performer and region.
    pub progress_models: Vec<ProgressModel>,
    /// Blink timing for the procedural blink layer.
    pub blink: Option<BlinkTiming>,
}

/// Why a transition library cannot be read or written. Each message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LibraryError {
    /// The file cannot be read or written.
    #[error("transition library {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not a transition library (damaged, or another kind of RON file).
    #[error("{path}:{line}:{column}: not a transition library: {message} (rebuild it with `sketch-face transitions`)")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// Written in another layout version.
    #[error("{path}: format version {found} but this build reads {FORMAT_VERSION} (rebuild it with `sketch-face transitions`)")]
    Version {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
    },
    /// Serialising failed (not expected for valid data).
    #[error("cannot serialise the transition library: {0}")]
    Serialize(String),
}

/// Three decimals keep the asset small; `+ 0.0` turns -0.0 into 0.0.
pub(crate) fn round3(x: f32) -> f32 {
    (x * 1000.0).round() / 1000.0 + 0.0
}

fn quantile(sorted: &[f32], q: f32) -> f32 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f32 * q).round() as usize]
}

impl TransitionLibrary {
    /// Statistics per region and direction of the current curves.
    pub fn compute_statistics(&self) -> Vec<CurveStatistics> {
        let mut out = Vec::new();
        for region in TransitionRegion::ALL {
            for direction in [TransitionDirection::Rise, TransitionDirection::Fall] {
                let set: Vec<&TransitionCurve> =
                    self.curves.iter().filter(|c| c.region == region && c.direction == direction).collect();
                if set.is_empty() {
                    continue;
                }
                let sorted = |f: &dyn Fn(&TransitionCurve) -> f32| {
                    let mut v: Vec<f32> = set.iter().map(|c| f(c)).collect();
                    v.sort_by(|a, b| a.total_cmp(b));
                    v
                };
                let durations = sorted(&|c| c.duration);
                out.push(CurveStatistics {
                    region,
                    direction,
                    count: set.len(),
                    duration_quantiles: [0.1, 0.25, 0.5, 0.75, 0.9].map(|q| round3(quantile(&durations, q))),
                    share_under_one_second: round3(
                        durations.iter().filter(|d| **d < 1.0).count() as f32 / durations.len() as f32,
                    ),
                    median_lead: round3(quantile(&sorted(&|c| c.lead), 0.5)),
                    median_magnitude: round3(quantile(&sorted(&|c| c.magnitude), 0.5)),
                });
            }
        }
        out
    }

    /// The library shipped in `assets/transitions/default.transitions.ron` (built by
    /// `sketch-face transitions` from the MIT Live Link Face takes), compiled into the crate so
    /// the data-driven interpolators work without any file. Parsed on first use, then shared.
    pub fn bundled() -> Arc<TransitionLibrary> {
        static BUNDLED: OnceLock<Arc<TransitionLibrary>> = OnceLock::new();
        BUNDLED
            .get_or_init(|| {
                const TEXT: &str = include_str!("../../assets/transitions/default.transitions.ron");
                // A test checks that the shipped text parses; a build with a broken asset would
                // fail that test, so an error here is a packaging bug, not a user error.
                Arc::new(
                    TransitionLibrary::from_ron(TEXT, Path::new("assets/transitions/default.transitions.ron"))
                        .unwrap_or_else(|e| panic!("the bundled transition library is broken: {e}")),
                )
            })
            .clone()
    }

    /// Parses a library from a file's bytes, sharing one parse between every caller that passes
    /// the same bytes (cutscenes that name the same library file hold one copy).
    pub fn shared_from_bytes(bytes: &[u8], path: &Path) -> Result<Arc<TransitionLibrary>, LibraryError> {
        static SHARED: OnceLock<std::sync::Mutex<Vec<([u8; 32], std::sync::Weak<TransitionLibrary>)>>> = OnceLock::new();
        let hash = *blake3::hash(bytes).as_bytes();
        let shared = SHARED.get_or_init(Default::default);
        // A poisoned lock only means another thread panicked mid-lookup; the list is still valid.
        let mut cache = shared.lock().unwrap_or_else(|e| e.into_inner());
        cache.retain(|(_, weak)| weak.strong_count() > 0);
        if let Some(library) = cache.iter().find(|(h, _)| *h == hash).and_then(|(_, weak)| weak.upgrade()) {
            return Ok(library);
        }
        let text = std::str::from_utf8(bytes).map_err(|e| LibraryError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
        })?;
        let library = Arc::new(TransitionLibrary::from_ron(text, path)?);
        cache.push((hash, Arc::downgrade(&library)));
        Ok(library)
    }

    /// The paper method's curve for an interval: among the curves of the interval's region (the
    /// region itself, else whole-face curves) and direction (else any direction), the one whose
    /// own length (lead + duration) is closest to the interval's, so that it needs the least
    /// stretching.
    pub fn select_curve(&self, shape: &IntervalShape) -> Option<&TransitionCurve> {
        self.select_curve_index(shape).map(|i| &self.curves[i])
    }

    /// Index in [`TransitionLibrary::curves`] of [`TransitionLibrary::select_curve`]'s choice.
    pub fn select_curve_index(&self, shape: &IntervalShape) -> Option<usize> {
        let region = TransitionRegion::from(shape.region);
        let direction = direction_of(shape);
        let closest = |filter: &dyn Fn(&TransitionCurve) -> bool| {
            self.curves
                .iter()
                .enumerate()
                .filter(|(_, c)| filter(c))
                .min_by(|(_, a), (_, b)| {
                    let da = (a.lead + a.duration - shape.seconds).abs();
                    let db = (b.lead + b.duration - shape.seconds).abs();
                    da.total_cmp(&db)
                })
                .map(|(i, _)| i)
        };
        closest(&|c| c.region == region && c.direction == direction)
            .or_else(|| closest(&|c| c.region == region))
            .or_else(|| closest(&|c| c.region == TransitionRegion::Whole))
    }
}

/// Transition libraries are RON documents (`*.transitions.ron`; see [`RonDocument`]).
impl RonDocument for TransitionLibrary {
    type Error = LibraryError;
    const EXTENSION: &'static str = "transitions.ron";

    /// Reads a library from RON text; `path` names the file in errors.
    fn from_ron(text: &str, path: &Path) -> Result<TransitionLibrary, LibraryError> {
        let library: TransitionLibrary = ron::from_str(text).map_err(|e| LibraryError::Parse {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        if library.format_version != FORMAT_VERSION {
            return Err(LibraryError::Version { path: path.to_path_buf(), found: library.format_version });
        }
        Ok(library)
    }

    /// RON text of the library.
    fn to_ron(&self) -> Result<String, LibraryError> {
        let config = ron::ser::PrettyConfig::new().depth_limit(3).indentor("  ".to_string());
        ron::ser::to_string_pretty(self, config).map_err(|e| LibraryError::Serialize(e.to_string()))
    }

    fn io_error(path: &Path, source: std::io::Error) -> LibraryError {
        LibraryError::Io { path: path.to_path_buf(), source }
    }
}

/// Loads `*.transitions.ron` files as [`TransitionLibrary`] assets, so a game can ship its own
/// library (built from its own capture) and share one copy between every cutscene.
#[cfg(feature = "bevy")]
pub type TransitionLibraryLoader = crate::io::RonDocumentLoader<TransitionLibrary>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bundled_library_curves_run_from_zero_to_one_and_parse_once() {
        let library = TransitionLibrary::bundled();
        assert!(Arc::ptr_eq(&library, &TransitionLibrary::bundled()), "parsed once, then shared");
        assert!(library.curves.len() > 100, "{} curves", library.curves.len());
        for c in &library.curves {
            assert!(c.samples.iter().all(|v| v.is_finite()), "{}", c.take);
            let (first, last) = (c.samples[0], *c.samples.last().unwrap());
            assert!(first.abs() < 1e-3 && (last - 1.0).abs() < 1e-3, "{}: {first} .. {last}", c.take);
        }
        assert_eq!(library.statistics, library.compute_statistics());
    }

    #[test]
    fn libraries_from_the_same_bytes_are_parsed_once() {
        let text = TransitionLibrary { format_version: FORMAT_VERSION, source: "x".into(), ..Default::default() }.to_ron().unwrap();
        let a = TransitionLibrary::shared_from_bytes(text.as_bytes(), Path::new("a.transitions.ron")).unwrap();
        let b = TransitionLibrary::shared_from_bytes(text.as_bytes(), Path::new("b.transitions.ron")).unwrap();
        assert!(Arc::ptr_eq(&a, &b));
        assert!(TransitionLibrary::shared_from_bytes(&[0xff, 0xfe], Path::new("c")).is_err());
    }

    #[test]
    fn bad_ron_and_wrong_version_are_typed_errors_with_positions() {
        match TransitionLibrary::from_ron("(\n  curves: [nonsense", Path::new("x.ron")) {
            Err(LibraryError::Parse { line, .. }) => assert_eq!(line, 2),
            other => panic!("{other:?}"),
        }
        let old = TransitionLibrary { format_version: 0, ..TransitionLibrary::default() };
        let text = old.to_ron().unwrap();
        assert!(matches!(TransitionLibrary::from_ron(&text, Path::new("x.ron")), Err(LibraryError::Version { found: 0, .. })));
    }
}
