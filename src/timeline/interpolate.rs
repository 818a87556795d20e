//! Interpolation between two key poses over an interval: the progress u(s) in 0..1 that blends
//! pose A into pose B (pose = A + u (B - A)), for each selectable [`Interpolation`] method.
//!
//! - [`Interpolation::Linear`] and [`Interpolation::Smoothstep`] need nothing else.
//! - [`Interpolation::Paper`] is Ju, Ahn & Lee's data-driven interpolation: a transition curve taken
//!   from capture (a [`TransitionCurve`]: flat leading part, then the quick movement, normalised
//!   to 0..1) is fitted to the interval by stretching or shrinking its flat leading part, so the
//!   movement keeps its own duration and ends on the key ([`fit_curve`]).
//! - [`Interpolation::Learned`] is this project's improvement: the *expected* progress given the
//!   interval's length, the size of the change and whether it moves away from or back to rest,
//!   learned from capture ([`ProgressModel`](super::progress::ProgressModel)). Real movements end at the key but start at an
//!   uncertain time, so the model averages smooth ramps over a learned log-normal distribution of
//!   movement durations, plus a learned share of slow drift (linear); one model is fitted per
//!   performer and the models are averaged, so no single performer's style dominates.
//!
//! Every method returns exactly 0 at the first key and exactly 1 at the second.

use serde::{Deserialize, Serialize};

use super::library::{TransitionCurve, TransitionLibrary};
use super::progress::{DURATION_QUANTILES, IntervalShape, LearnedRamp, MIN_DURATION, smoothstep};

/// How to interpolate from a key to the next one (selectable per key).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Interpolation {
    /// Constant speed over the whole interval.
    Linear,
    /// Cubic ease-in-out over the whole interval.
    Smoothstep,
    /// The paper's method: a library curve fitted by stretching its flat leading part.
    Paper,
    /// Expected progress learned from capture (the default: it is the most accurate; the
    /// shipped library is [`TransitionLibrary::bundled`]).
    #[default]
    Learned,
}

impl Interpolation {
    /// All methods.
    pub const ALL: [Interpolation; 4] =
        [Interpolation::Linear, Interpolation::Smoothstep, Interpolation::Paper, Interpolation::Learned];

    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Interpolation::Linear => "linear",
            Interpolation::Smoothstep => "smoothstep",
            Interpolation::Paper => "paper",
            Interpolation::Learned => "learned",
        }
    }

    /// Whether the method needs a [`TransitionLibrary`].
    pub fn needs_library(self) -> bool {
        matches!(self, Interpolation::Paper | Interpolation::Learned)
    }
}

/// Why an interval cannot be prepared.
#[derive(Debug, thiserror::Error, PartialEq)]
#[non_exhaustive]
pub enum InterpolateError {
    /// A data-driven method was asked for without a library.
    #[error("interpolation `{0}` needs a transition library (load assets/transitions/default.transitions.ron)")]
    NoLibrary(&'static str),
    /// The library has nothing for this region.
    #[error("the transition library has no {what} for the {region} face (rebuild it with `sketch-face transitions`)")]
    NothingForRegion {
        /// What is missing (curves, progress models).
        what: &'static str,
        /// The region.
        region: &'static str,
    },
    /// The interval has no length, or is not a finite number.
    #[error("interval length {0} s must be positive and finite")]
    BadLength(f32),
}

/// An interval's method with everything it needs chosen once, owning its data (no borrow of
/// the library): what a cutscene keeps per pair of keys. Evaluate it against the library it was
/// planned with ([`IntervalPlan::progress`]); [`PreparedInterval`] pairs the two.
#[derive(Clone, Debug, PartialEq)]
pub struct IntervalPlan {
    seconds: f32,
    kind: PlanKind,
}

#[derive(Clone, Debug, PartialEq)]
enum PlanKind {
    Linear,
    Smoothstep,
    /// A library curve (by index) fitted to the interval.
    Paper { curve: usize, lead: f32, transition_scale: f32 },
    /// One expected ramp per progress model of the region, averaged.
    Learned { length: f32, ramps: Vec<LearnedRamp> },
}


impl IntervalPlan {
    /// Plans `method` for an interval of the given shape.
    pub fn new(
        method: Interpolation,
        shape: &IntervalShape,
        library: Option<&TransitionLibrary>,
    ) -> Result<IntervalPlan, InterpolateError> {
        if !(shape.seconds.is_finite() && shape.seconds > 0.0) {
            return Err(InterpolateError::BadLength(shape.seconds));
        }
        let library = || library.ok_or(InterpolateError::NoLibrary(method.name()));
        let kind = match method {
            Interpolation::Linear => PlanKind::Linear,
            Interpolation::Smoothstep => PlanKind::Smoothstep,
            Interpolation::Paper => {
                let library = library()?;
                let index = library.select_curve_index(shape).ok_or(InterpolateError::NothingForRegion {
                    what: "transition curves",
                    region: shape.region.name(),
                })?;
                let fitted = fit_curve(&library.curves[index], shape.seconds);
                PlanKind::Paper { curve: index, lead: fitted.lead, transition_scale: fitted.transition_scale }
            }
            Interpolation::Learned => {
                let length = shape.seconds.max(MIN_DURATION);
                let ramps: Vec<LearnedRamp> = library()?
                    .progress_models
                    .iter()
                    .filter(|m| m.region == shape.region)
                    .map(|m| m.ramp(shape))
                    .collect();
                if ramps.is_empty() {
                    return Err(InterpolateError::NothingForRegion { what: "progress models", region: shape.region.name() });
                }
                PlanKind::Learned { length, ramps }
            }
        };
        Ok(IntervalPlan { seconds: shape.seconds, kind })
    }

    /// The interval's length, seconds.
    pub fn seconds(&self) -> f32 {
        self.seconds
    }

    /// Progress at `fraction` of the interval (0..1, clamped; NaN reads as 0): exactly 0 at 0 and
    /// exactly 1 at 1. `library` must be the one the plan was made with (a paper curve that it
    /// lacks falls back to linear rather than panicking).
    pub fn progress(&self, fraction: f32, library: Option<&TransitionLibrary>) -> f32 {
        let s = if fraction.is_nan() { 0.0 } else { fraction.clamp(0.0, 1.0) };
        if s == 0.0 {
            return 0.0;
        }
        if s == 1.0 {
            return 1.0;
        }
        match &self.kind {
            PlanKind::Linear => s,
            PlanKind::Smoothstep => smoothstep(s),
            PlanKind::Paper { curve, lead, transition_scale } => {
                match library.and_then(|l| l.curves.get(*curve)) {
                    Some(curve) => FittedCurve { curve, seconds: self.seconds, lead: *lead, transition_scale: *transition_scale }
                        .value_at(s * self.seconds),
                    None => s,
                }
            }
            PlanKind::Learned { length, ramps } => {
                let t = s * length;
                let mut sum = 0.0;
                for ramp in ramps {
                    let mut r = 0.0;
                    for d in ramp.durations {
                        r += smoothstep((t - (length - d)) / d);
                    }
                    r /= DURATION_QUANTILES.len() as f32;
                    sum += (1.0 - ramp.linear) * r + ramp.linear * s;
                }
                sum / ramps.len() as f32
            }
        }
    }
}

/// An interval ready to be evaluated: a plan and the library it reads.
#[derive(Clone, Debug)]
pub struct PreparedInterval<'l> {
    plan: IntervalPlan,
    library: Option<&'l TransitionLibrary>,
}

impl<'l> PreparedInterval<'l> {
    /// Prepares `method` for an interval of the given shape.
    pub fn new(
        method: Interpolation,
        shape: &IntervalShape,
        library: Option<&'l TransitionLibrary>,
    ) -> Result<PreparedInterval<'l>, InterpolateError> {
        Ok(PreparedInterval { plan: IntervalPlan::new(method, shape, library)?, library })
    }

    /// Progress at `fraction` of the interval (0..1, clamped): exactly 0 at 0 and exactly 1 at 1.
    pub fn progress(&self, fraction: f32) -> f32 {
        self.plan.progress(fraction, self.library)
    }

    /// Fills `out[i]` with the progress at fraction `i / (out.len() - 1)` (one value per frame).
    pub fn fill(&self, out: &mut [f32]) {
        let last = out.len().saturating_sub(1).max(1) as f32;
        for (i, u) in out.iter_mut().enumerate() {
            *u = self.progress(i as f32 / last);
        }
    }
}

/// Blends two poses channel by channel: `out = a + u (b - a)`, written as `(1 - u) a + u b` so
/// that u = 0 gives exactly `a` and u = 1 exactly `b`.
pub fn blend(a: &[f32], b: &[f32], u: f32, out: &mut [f32]) {
    for ((o, x), y) in out.iter_mut().zip(a).zip(b) {
        *o = (1.0 - u) * x + u * y;
    }
}

/// A library curve fitted to an interval length (the paper's rule).
#[derive(Clone, Copy, Debug)]
pub struct FittedCurve<'l> {
    /// The curve.
    pub curve: &'l TransitionCurve,
    /// The interval length, seconds.
    pub seconds: f32,
    /// The flat leading part after fitting, seconds (interval minus the transition's duration, or 0).
    pub lead: f32,
    /// Time scale of the transition part (1 unless the interval is shorter than the transition).
    pub transition_scale: f32,
}

/// Fits a curve to an interval: the flat leading part is stretched or shrunk to `seconds -
/// duration` so the transition keeps its own duration and ends at the interval's end; an interval
/// shorter than the transition gets the transition alone, compressed to fit.
pub fn fit_curve(curve: &TransitionCurve, seconds: f32) -> FittedCurve<'_> {
    let duration = curve.duration;
    if seconds >= duration {
        FittedCurve { curve, seconds, lead: seconds - duration, transition_scale: 1.0 }
    } else {
        FittedCurve { curve, seconds, lead: 0.0, transition_scale: seconds / duration.max(f32::EPSILON) }
    }
}

impl FittedCurve<'_> {
    /// The fitted curve's value `t` seconds into the interval.
    pub fn value_at(&self, t: f32) -> f32 {
        let c = self.curve;
        let curve_time = if t < self.lead {
            // Stretched flat part: the curve's own lead, mapped proportionally.
            if self.lead > 0.0 { t / self.lead * c.lead } else { c.lead }
        } else {
            c.lead + (t - self.lead) / self.transition_scale
        };
        c.sample(curve_time)
    }
}

/// The face's key poses on this crate's vocabulary ([`FacePose`](crate::face::FacePose)): which timing region a face
/// region uses, interval shapes and pose blending.
pub(crate) mod face_pose {
    use super::IntervalShape;
    use crate::timeline::regions::ScoredRegion;
    use crate::face::{FacePose, FaceRegion};

    /// The capture region whose timing a face region's keys follow: eyes and brows move like the
    /// upper face, the mouth like the lower face.
    pub fn timing_region(region: FaceRegion) -> ScoredRegion {
        match region {
            FaceRegion::LeftEye | FaceRegion::RightEye => ScoredRegion::Upper,
            FaceRegion::Mouth => ScoredRegion::Lower,
        }
    }

    /// The shape of an interval for one face region: the change of that region's expression
    /// weights (the neutral column, the origin, is left out), plus the mouth shapes for the mouth.
    /// Expression weights stand in for the capture's ARKit weights, both being 0..1 offsets from rest.
    pub fn interval_shape(region: FaceRegion, seconds: f32, a: &FacePose, b: &FacePose) -> IntervalShape {
        let weights = |p: &FacePose| -> Vec<f32> {
            let mut w: Vec<f32> = p.expressions[region.index()][1..].to_vec();
            if region == FaceRegion::Mouth {
                w.extend_from_slice(&p.mouth_shapes);
            }
            w
        };
        IntervalShape::between(timing_region(region), seconds, &weights(a), &weights(b))
    }

    #[cfg(test)]
    mod tests {
        use super::*;
        use crate::face::Expression;

        #[test]
        fn a_mouth_interval_follows_the_lower_face() {
            let a = FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised);
            let b = FacePose::uniform(Expression::Angry);
            let shape = interval_shape(FaceRegion::Mouth, 1.0, &a, &b);
            assert_eq!(shape.region, ScoredRegion::Lower);
            assert!((shape.magnitude - 2f32.sqrt()).abs() < 1e-6);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeline::progress::ProgressModel;
    use crate::timeline::regions::{ScoredRegion, TransitionDirection, TransitionRegion};

    fn curve() -> TransitionCurve {
        // 0.5 s flat (at 0), then a 0.2 s linear rise, sampled at 10 Hz: 8 samples over 0.7 s.
        TransitionCurve {
            region: TransitionRegion::Upper,
            direction: TransitionDirection::Rise,
            lead: 0.5,
            duration: 0.2,
            magnitude: 1.0,
            sample_rate: 10.0,
            samples: vec![0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.5, 1.0],
            take: "test".into(),
        }
    }

    fn library() -> TransitionLibrary {
        TransitionLibrary {
            curves: vec![curve()],
            progress_models: vec![ProgressModel {
                region: ScoredRegion::Upper,
                performer: "p".into(),
                log_duration: [-1.0, 0.2, 0.3, 0.1],
                duration_spread: 0.5,
                linear_share: [0.3, 0.1],
                intervals: 1,
            }],
            ..TransitionLibrary::default()
        }
    }

    fn shape(seconds: f32) -> IntervalShape {
        IntervalShape { region: ScoredRegion::Upper, seconds, magnitude: 0.4, outwardness: 0.5 }
    }

    #[test]
    fn every_interpolator_hits_both_key_poses_exactly() {
        let lib = library();
        for method in Interpolation::ALL {
            for seconds in [0.05, 0.3, 0.7, 2.5] {
                let p = PreparedInterval::new(method, &shape(seconds), Some(&lib)).unwrap();
                assert_eq!(p.progress(0.0), 0.0, "{method:?}");
                assert_eq!(p.progress(1.0), 1.0, "{method:?}");
                let a = [0.2, 0.9, 0.0];
                let b = [0.7, 0.1, 0.3];
                let mut out = [0.0; 3];
                blend(&a, &b, p.progress(0.0), &mut out);
                assert_eq!(out, a);
                blend(&a, &b, p.progress(1.0), &mut out);
                assert_eq!(out, b);
            }
        }
    }

    #[test]
    fn stretching_the_flat_part_keeps_the_transitions_own_duration() {
        let c = curve();
        for seconds in [0.4f32, 0.7, 2.0, 10.0] {
            let fitted = fit_curve(&c, seconds);
            assert!((fitted.lead - (seconds - 0.2)).abs() < 1e-6);
            assert_eq!(fitted.transition_scale, 1.0);
            // the rise is 0.2 s long wherever the interval puts it: half-way 0.1 s after the lead
            assert!(fitted.value_at(fitted.lead - 1e-3).abs() < 1e-6);
            assert!((fitted.value_at(fitted.lead + 0.1) - 0.5).abs() < 1e-5);
            assert!((fitted.value_at(seconds) - 1.0).abs() < 1e-6);
        }
        // shorter than the transition: the transition alone, compressed
        let short = fit_curve(&c, 0.1);
        assert_eq!(short.lead, 0.0);
        assert!((short.value_at(0.05) - 0.5).abs() < 1e-5);
    }

    #[test]
    fn data_driven_methods_without_a_library_are_an_error() {
        assert_eq!(
            PreparedInterval::new(Interpolation::Paper, &shape(1.0), None).unwrap_err(),
            InterpolateError::NoLibrary("paper")
        );
        assert!(PreparedInterval::new(Interpolation::Linear, &shape(0.0), None).is_err());
        let lower = IntervalShape { region: ScoredRegion::Lower, ..shape(1.0) };
        assert!(matches!(
            PreparedInterval::new(Interpolation::Learned, &lower, Some(&library())),
            Err(InterpolateError::NothingForRegion { .. })
        ));
    }

    #[test]
    fn plans_agree_exactly_with_the_models_and_the_fitted_curves() {
        let lib = library();
        for seconds in [0.02f32, 0.3, 1.7, 6.0] {
            let shape = shape(seconds);
            let learned = IntervalPlan::new(Interpolation::Learned, &shape, Some(&lib)).unwrap();
            let paper = IntervalPlan::new(Interpolation::Paper, &shape, Some(&lib)).unwrap();
            let fitted = fit_curve(&lib.curves[0], seconds);
            for k in 1..40 {
                let f = k as f32 / 40.0;
                assert_eq!(learned.progress(f, Some(&lib)), lib.progress_models[0].progress(&shape, f));
                assert_eq!(paper.progress(f, Some(&lib)), fitted.value_at(f * seconds));
            }
            // a library without the planned curve reads linear instead of panicking
            assert_eq!(paper.progress(0.5, None), 0.5);
            assert_eq!(learned.progress(f32::NAN, Some(&lib)), 0.0);
        }
    }

    #[test]
    fn learned_progress_is_monotone_and_late_for_long_intervals() {
        let lib = library();
        let p = PreparedInterval::new(Interpolation::Learned, &shape(3.0), Some(&lib)).unwrap();
        let mut u = [0.0f32; 31];
        p.fill(&mut u);
        assert!(u.windows(2).all(|w| w[1] >= w[0] - 1e-6));
        assert!(u[15] < 0.5, "a long interval's movement is concentrated at its end: {}", u[15]);
    }
}
