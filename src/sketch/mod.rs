//! Sketch recognition (issue 4): the paper's stroke analysis (its section 4), per-user template
//! profiles, and recognition of the three face strokes into a [`crate::face::FacePose`].
//!
//! Pipeline, all free of ECS types except `plugin`:
//! [`Stroke`] (validated, resampled; `stroke`) -> `analysis` (cubic fit `bspline`, rules
//! `closed`, detail curve and histogram `detail`, cell of the `table`) -> `matcher`
//! (distances of the two modes, nearest-template ranking with soft weights) -> `recognize`
//! against a per-user `profile`, each expression's weight scaled by how far the stroke goes
//! toward it (`intensity`). `dollar_log` (feature `training`: research code) imports stroke sets in the $1 log format.
//! The thin Bevy layer is `plugin` (pointer input to strokes, strokes to `FacePose`).
//!
//! # Our reading of the paper's section 4
//! The paper text is not available to us; we implemented its stroke analysis from the issue's
//! description. Where the description leaves a choice, each module's doc says what we chose:
//! the B-spline is the clamped single cubic segment (Bézier form) fitted by least squares with
//! parameter correction (`bspline`); bends are runs of same-sign cross products turning at
//! least 15 degrees; closed shapes and corners are explicit geometric rules (`closed`); the
//! detail curve is the stroke unrolled along its coarse shape (arc length of the foot point plus
//! tangential offset, normal offset), and the neighbour-weighted histogram distance smooths the
//! bin differences with weights (1/2, 1, 1/2) before the L1 norm (`detail`).
//!
//! May import `face` and `io`; `plugin` also `runtime`, whose `SketchLayer` it writes.

pub(crate) mod analysis;
pub(crate) mod bspline;
pub(crate) mod closed;
pub(crate) mod detail;
#[cfg(feature = "training")]
pub mod dollar_log;
pub(crate) mod intensity;
pub(crate) mod matcher;
#[cfg(feature = "bevy")]
pub(crate) mod plugin;
pub(crate) mod profile;
pub(crate) mod recognize;
pub(crate) mod stroke;
pub(crate) mod table;

pub use analysis::{PaperFeatures, StrokeAnalysis, analyze};
pub use matcher::{BestSettings, ClosedMatch, MatchSettings, RecognitionMode};
#[cfg(feature = "bevy")]
pub use plugin::{
    ActiveSketchProfile, SketchInputPlugin, SketchInputSettings, SketchSystems, SketchTarget, StrokeFinished,
    StrokeRecognized,
};
pub use profile::{AddedTemplate, ProfileError, SketchProfile, TemplateStroke};
pub use recognize::{ExpressionScore, Recognition, RecognizeError, SketchRecognizer};
pub use stroke::{Stroke, StrokeError, StrokePoint};
pub use table::{CLASSIFICATION_TABLE, CoarseClass, TableCell, table_cell};

#[cfg(test)]
mod property_tests;
pub use bspline::{CubicCurve, CurveClass, CurveFit};
pub use closed::{ClosedShape, CornerClass, ShapeRules, is_closed, shape_rules};
pub use detail::{DetailClass, TurnHistogram, mirrored};
pub use intensity::stroke_intensity;
pub use matcher::{LabelScore, PointCue, StrokeDescriptor, TemplateMatcher};

/// The analysis's and matcher's tuning constants, in one place (the $1 benchmark prints them
/// beside its results).
pub mod constants {
    pub use super::analysis::ANALYSIS_POINTS;
    pub use super::bspline::{BEND_MIN_TURN, PARAMETER_CORRECTIONS};
    pub use super::closed::{
        CLOSE_GAP, CLOSED_CORNER_ANGLE, CLOSED_CORNER_WINDOW, CLOSED_SMOOTHING, CORNER_ANGLE, CORNER_WINDOW,
    };
    pub use super::detail::{HISTOGRAM_BINS, JAGGED_ANGLE, JAGGED_SHARE, NEIGHBOUR_WEIGHT, WAVY_ANGLE, WAVY_SHARE};
    pub use super::matcher::{COARSE_CLASS_PENALTY, CORNER_CLASS_PENALTY, DETAIL_CLASS_PENALTY, HISTOGRAM_WEIGHT};
}
#[cfg(feature = "bevy")]
pub use plugin::SketchInputState;
pub use profile::{DefaultVariant, canonical_stroke, default_variants};
pub use stroke::StrokeStats;
pub use table::example_stroke;
