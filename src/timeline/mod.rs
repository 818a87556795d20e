//! Timeline: what happens between keys, and the run-time data it reads.
//!
//! This module owns the pure (ECS-free) parts of animating a face between key poses:
//! `interpolate` computes the progress from one key pose to the next with a method chosen per key
//! (linear, smoothstep, the paper's data-driven curve, or the learned expected progress),
//! `blink` is a procedural blink layer whose timing is learned from capture, `library` is the
//! transition library asset they read (curves, progress models, blink timing), `progress` the
//! shape of an interval and the learned progress model both read, and `regions` the face regions
//! whose timing is learned. Inside, imports point one way: `regions` <- `progress` <- `library`
//! (with `blink`) <- `interpolate`. [`crate::capture`] builds the library from capture and
//! depends on this module, never the reverse; [`crate::cutscene`] builds keyed animations on it.
//! May import `face` and `io`; `auto_blink` (blinks' Bevy side) also `runtime`, whose
//! `BlinkLayer` it writes.

#[cfg(feature = "bevy")]
pub(crate) mod auto_blink;
pub(crate) mod blink;
pub(crate) mod interpolate;
pub(crate) mod library;
pub(crate) mod progress;
pub(crate) mod regions;
#[cfg(feature = "bevy")]
pub use auto_blink::{AutoBlink, AutoBlinkPlugin, drive_auto_blinks};
pub use blink::{BlinkGenerator, BlinkTiming, Quantiles, ScheduledBlink};
pub use interpolate::{FittedCurve, InterpolateError, Interpolation, IntervalPlan, PreparedInterval, blend};
pub use library::{CurveStatistics, LibraryError, TransitionCurve, TransitionLibrary};
#[cfg(feature = "bevy")]
pub use library::TransitionLibraryLoader;
pub use progress::{IntervalShape, ProgressModel, smoothstep};
pub use regions::{ScoredRegion, TransitionDirection, TransitionRegion};
