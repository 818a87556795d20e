//! The shape of an interval between two keys and the learned expected-progress model: what both
//! the interpolators ([`super::interpolate`]) and the transition library ([`super::library`])
//! read, kept apart so that neither imports the other's module for it.
//!
//! May import: [`super::regions`] only.

use serde::{Deserialize, Serialize};

use super::regions::{ScoredRegion, TransitionDirection};

/// What an interpolator may know about an interval: its region, its length, and the change.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalShape {
    /// Face region (upper: brows/eyes; lower: mouth/cheeks).
    pub region: ScoredRegion,
    /// Length in seconds.
    pub seconds: f32,
    /// |B - A| in ARKit-style weight units of the region's channels.
    pub magnitude: f32,
    /// (|B| - |A|) / |B - A| in -1..1: away from rest (+) or back to rest (-).
    pub outwardness: f32,
}

impl IntervalShape {
    /// The shape of an interval between two poses (weights, rest = all zeros).
    pub fn between(region: ScoredRegion, seconds: f32, pose_a: &[f32], pose_b: &[f32]) -> IntervalShape {
        IntervalShape {
            region,
            seconds,
            magnitude: pose_a.iter().zip(pose_b).map(|(a, b)| (b - a) * (b - a)).sum::<f32>().sqrt(),
            outwardness: outwardness(pose_a, pose_b),
        }
    }
}

/// (|b| - |a|) / |b - a|: +1 when the change moves straight away from the rest pose (all weights 0),
/// -1 straight back to it, 0 when the poses coincide.
pub fn outwardness(a: &[f32], b: &[f32]) -> f32 {
    let d = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt();
    if d < 1e-6 {
        return 0.0;
    }
    let norm = |p: &[f32]| p.iter().map(|x| x * x).sum::<f32>().sqrt();
    (norm(b) - norm(a)) / d
}

/// Cubic ease-in-out, 3s² - 2s³.
pub fn smoothstep(s: f32) -> f32 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// One progress model's expected ramp for one interval: its eight movement durations and its
/// linear share, computed once (the per-sample cost is eight smoothsteps, no `exp`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LearnedRamp {
    pub(crate) durations: [f32; DURATION_QUANTILES.len()],
    pub(crate) linear: f32,
}

/// Standard-normal quantiles at (k + 0.5) / 8, k = 0..8: the duration distribution is averaged
/// over these eight equally likely durations.
pub(crate) const DURATION_QUANTILES: [f32; 8] = [-1.534, -0.887, -0.489, -0.157, 0.157, 0.489, 0.887, 1.534];

/// Shortest movement the model considers (one frame at 30 fps), seconds.
pub(crate) const MIN_DURATION: f32 = 1.0 / 30.0;

/// The learned expected-progress model of one performer and region.
///
/// A movement of duration D that ends at the key gives a smoothstep ramp over the last D seconds.
/// D is log-normal: ln D = `log_duration[0]` + `log_duration[1]` ln|Δ| + `log_duration[2]` ln L +
/// `log_duration[3]` outwardness, spread `duration_spread`; a share λ = `linear_share[0]` +
/// `linear_share[1]` outwardness (clamped to 0..1) of the change is slow drift over the whole
/// interval. The progress is the expectation of that mixture.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ProgressModel {
    /// Region the model was fitted on.
    pub region: ScoredRegion,
    /// Which capture (performer/take) it was fitted on.
    pub performer: String,
    /// Coefficients of ln D (seconds): constant, ln magnitude, ln interval seconds, outwardness.
    pub log_duration: [f32; 4],
    /// Standard deviation of ln D.
    pub duration_spread: f32,
    /// Linear-drift share: constant, outwardness.
    pub linear_share: [f32; 2],
    /// Number of intervals it was fitted on.
    pub intervals: usize,
}

impl ProgressModel {
    /// Progress at `fraction` (0..1) of an interval of the given shape.
    pub fn progress(&self, shape: &IntervalShape, fraction: f32) -> f32 {
        self.progress_with(&self.parameters(), shape, fraction)
    }

    /// This model's expected ramp for one interval, with its durations computed once (the same
    /// arithmetic as [`ProgressModel::progress_with`], so the two agree exactly).
    pub(crate) fn ramp(&self, shape: &IntervalShape) -> LearnedRamp {
        let p = self.parameters();
        let length = shape.seconds.max(MIN_DURATION);
        let mu = p[0] + p[1] * shape.magnitude.max(1e-3).ln() + p[2] * length.ln() + p[3] * shape.outwardness;
        let linear = (p[4] + p[5] * shape.outwardness).clamp(0.0, 1.0);
        let spread = p[6].abs();
        LearnedRamp { durations: DURATION_QUANTILES.map(|z| (mu + spread * z).exp().clamp(MIN_DURATION, length)), linear }
    }

    /// The seven parameters in the order [`ProgressModel::progress_with`] takes them.
    pub fn parameters(&self) -> [f32; 7] {
        let d = self.log_duration;
        [d[0], d[1], d[2], d[3], self.linear_share[0], self.linear_share[1], self.duration_spread]
    }

    /// Progress with explicit parameters (the fitter tries candidates this way).
    pub fn progress_with(&self, p: &[f32; 7], shape: &IntervalShape, fraction: f32) -> f32 {
        let length = shape.seconds.max(MIN_DURATION);
        let mu = p[0] + p[1] * shape.magnitude.max(1e-3).ln() + p[2] * length.ln() + p[3] * shape.outwardness;
        let linear = (p[4] + p[5] * shape.outwardness).clamp(0.0, 1.0);
        let spread = p[6].abs();
        let t = fraction * length;
        let mut ramp = 0.0;
        for z in DURATION_QUANTILES {
            let d = (mu + spread * z).exp().clamp(MIN_DURATION, length);
            ramp += smoothstep((t - (length - d)) / d);
        }
        ramp /= DURATION_QUANTILES.len() as f32;
        (1.0 - linear) * ramp + linear * fraction
    }
}

/// The direction of a transition of the region signal implied by a key change: away from rest
/// raises the distance from neutral.
pub fn direction_of(shape: &IntervalShape) -> TransitionDirection {
    if shape.outwardness >= 0.0 { TransitionDirection::Rise } else { TransitionDirection::Fall }
}
