//! The gaze model learned from capture ([`GazeModel`], serialisable as an asset) and its
//! per-frame stepper [`GazeGenerator`].
//!
//! Learned from the detected saccades of a set of takes (see [`super::detect`]):
//! - fixation duration and saccade amplitude: empirical quantile tables (optionally kernel
//!   smoothed, always dequantised by one frame) or log-normal fits, pooled or per mode;
//! - direction: a 16-bin histogram; the landing point is then chosen among `candidates` draws
//!   in proportion to the learned density of fixation positions, which keeps the eyes near
//!   where real eyes rest (a model that only samples directions drifts off);
//! - main sequence: duration = a + b · amplitude, least squares on the detected saccades, each
//!   duration taken as the minimum-jerk duration whose peak frame-to-frame speed, sampled at the
//!   take's frame rate (averaged over phases), equals the observed one;
//! - fixation drift: an Ornstein-Uhlenbeck process with the spread and lag-one correlation of
//!   the positions inside real fixations;
//! - vergence (right yaw − left yaw): linear in the cyclopean position plus a per-fixation offset;
//! - blink coincidence: P(blink | amplitude) with a blink = `EyeBlink` > 0.5 within two frames;
//! - eye-in-head limits (1st/99th percentiles per eye) and an angle → ARKit look-weight fit for
//!   the runtime.
//!
//! The generator emits inter-saccade intervals = saccade duration + fixation duration; both the
//! learned model and the references share [`super::min_jerk`] as velocity profile.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::detect::{DetectorParams, GazeEvents};
use super::stats::{Distribution, least_squares, mean_sd, percentile};
use super::{
    DEG, EyeAngles, EyeTrack, GazeBox, GazeError, GazeMode, GazeSource, eyes_from_cyclopean, min_jerk,
};
use crate::rng::SplitMix64;

/// Distribution family for fixation duration and amplitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Family {
    /// Empirical quantiles; `smoothing` scales Silverman's kernel bandwidth (0 = none).
    Empirical {
        /// Bandwidth factor.
        smoothing: f32,
    },
    /// Log-normal fit.
    LogNormal,
}

/// Hyperparameters of learning (chosen by inner cross-validation in [`super::bench`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LearnOptions {
    /// Detector used on the takes (and, in the benchmark, on every generated track).
    pub detector: DetectorParams,
    /// Family of the fixation and amplitude distributions.
    pub family: Family,
    /// Learn talking and listening separately (falls back to pooled below `MIN_MODE_EVENTS`).
    pub per_mode: bool,
    /// Landing-point candidates weighed by the fixation-position density (1 = none, just clamp).
    pub candidates: usize,
}

impl Default for LearnOptions {
    fn default() -> Self {
        LearnOptions {
            detector: DetectorParams::default(),
            family: Family::Empirical { smoothing: 0.5 },
            per_mode: false,
            candidates: 8,
        }
    }
}

impl LearnOptions {
    /// The grid of variants the benchmark's inner cross-validation chooses from.
    pub fn grid(detector: DetectorParams) -> Vec<LearnOptions> {
        let mut v = Vec::new();
        for family in [Family::Empirical { smoothing: 0.0 }, Family::Empirical { smoothing: 1.0 }, Family::LogNormal] {
            for per_mode in [false, true] {
                for candidates in [1, 8] {
                    v.push(LearnOptions { detector, family, per_mode, candidates });
                }
            }
        }
        v
    }

    /// Short name for reports, e.g. `emp0.0/pooled/c8`.
    pub fn name(&self) -> String {
        let f = match self.family {
            Family::Empirical { smoothing } => format!("emp{smoothing:.1}"),
            Family::LogNormal => "lognormal".to_string(),
        };
        format!("{f}/{}/c{}", if self.per_mode { "per-mode" } else { "pooled" }, self.candidates)
    }
}

/// Fewest events a mode needs for its own distributions.
pub const MIN_MODE_EVENTS: usize = 20;
/// Fewest saccades (and fixations) the training takes must yield.
pub const MIN_EVENTS: usize = 10;
/// Direction histogram bins.
pub const DIRECTION_BINS: usize = 16;
/// Largest `candidates` value honoured (fixed-size scratch keeps stepping allocation-free).
pub const MAX_CANDIDATES: usize = 16;

/// Distributions of one mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeStats {
    /// Fixation duration, seconds.
    pub fixation_s: Distribution,
    /// Saccade amplitude, degrees.
    pub amplitude_deg: Distribution,
    /// Cumulative direction histogram over `DIRECTION_BINS` bins from −π (ends at 1).
    pub direction_cdf: Vec<f32>,
    /// Saccades behind these statistics.
    pub saccades: usize,
    /// Fixations behind these statistics.
    pub fixations: usize,
}

/// Eye-in-head limits per eye, radians (robust 1st/99th percentiles of the valid frames).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EyeLimits {
    /// Left eye yaw `[lo, hi]`.
    pub left_yaw: [f32; 2],
    /// Left eye pitch `[lo, hi]` (pitch > 0 looks down).
    pub left_pitch: [f32; 2],
    /// Right eye yaw `[lo, hi]`.
    pub right_yaw: [f32; 2],
    /// Right eye pitch `[lo, hi]`.
    pub right_pitch: [f32; 2],
}

/// Main sequence: duration = `intercept_s` + `slope_s_per_deg` · amplitude.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MainSequence {
    /// Duration at zero amplitude, seconds.
    pub intercept_s: f32,
    /// Seconds per degree.
    pub slope_s_per_deg: f32,
    /// Residual standard deviation of the fit, seconds.
    pub residual_sd_s: f32,
}

impl MainSequence {
    /// Duration of a saccade of `amplitude_deg`, at least 10 ms.
    #[inline]
    pub fn duration(&self, amplitude_deg: f32) -> f32 {
        (self.intercept_s + self.slope_s_per_deg * amplitude_deg).max(0.01)
    }
}

/// Fixation drift as an Ornstein-Uhlenbeck process around the fixation point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drift {
    /// Stationary standard deviation per axis, degrees.
    pub sd_deg: f32,
    /// Correlation time, seconds.
    pub tau_s: f32,
}

/// Vergence (right yaw − left yaw, degrees) = c0 + c1·yaw + c2·pitch (cyclopean, degrees),
/// plus a per-fixation Gaussian offset.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Vergence {
    /// `[c0, c1, c2]`.
    pub coef: [f32; 3],
    /// Standard deviation of the per-fixation offset, degrees.
    pub fixation_sd_deg: f32,
}

impl Vergence {
    /// Mean vergence at a cyclopean position.
    #[inline]
    pub fn at(&self, pos_deg: [f32; 2]) -> f32 {
        self.coef[0] + self.coef[1] * pos_deg[0] + self.coef[2] * pos_deg[1]
    }
}

/// How blinks coincide with saccades of a given amplitude.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlinkCoincidence {
    /// Blink weight above which a saccade counts as accompanied by a blink.
    pub blink_threshold: f32,
    /// Amplitude bin edges, degrees (bin k is `edges[k]..edges[k+1]`, the last is open).
    pub edges_deg: Vec<f32>,
    /// P(blink | amplitude in bin), Laplace-smoothed.
    pub probability: Vec<f32>,
    /// Saccades per bin.
    pub counts: Vec<u32>,
    /// `(X, P(blink | amplitude > X), saccades above X)` for a few thresholds X.
    pub above: Vec<(f32, f32, u32)>,
}

impl BlinkCoincidence {
    /// P(blink | amplitude) from the bins.
    #[inline]
    pub fn probability_at(&self, amplitude_deg: f32) -> f32 {
        let mut k = 0;
        while k + 1 < self.edges_deg.len() && amplitude_deg >= self.edges_deg[k + 1] {
            k += 1;
        }
        self.probability.get(k).copied().unwrap_or(0.0)
    }

    /// P(blink | amplitude > `x_deg`) as tabulated (nearest lower tabulated threshold).
    pub fn probability_above(&self, x_deg: f32) -> f32 {
        self.above.iter().rfind(|a| a.0 <= x_deg).map_or(0.0, |a| a.1)
    }
}

/// Linear fit from one eye's `(yaw, pitch)` in radians to its four ARKit look weights (Down, In,
/// Out, Up), on rectified features `[1, yaw⁺, yaw⁻, pitch⁺, pitch⁻]` (still linear in the
/// parameters; the weights are one-sided, so a plain `[1, yaw, pitch]` fit is much worse, see
/// `rmse_plain`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LookWeightFit {
    /// Coefficients per weight in [`LOOK_WEIGHT_NAMES`](crate::rig::LOOK_WEIGHT_NAMES) order.
    pub coef: Vec<[f32; 5]>,
    /// Root-mean-square error per weight (weight units, 0..1) on the training frames.
    pub rmse: Vec<f32>,
    /// RMSE of the plain `[1, yaw, pitch]` fit, for comparison.
    pub rmse_plain: Vec<f32>,
    /// Coefficient of determination per weight.
    pub r2: Vec<f32>,
}

impl LookWeightFit {
    #[inline]
    fn features(a: [f32; 2]) -> [f32; 5] {
        [1.0, a[0].max(0.0), (-a[0]).max(0.0), a[1].max(0.0), (-a[1]).max(0.0)]
    }

    /// The eight look weights (clamped to 0..1) for per-eye `[yaw, pitch]` in radians.
    pub fn weights(&self, left: [f32; 2], right: [f32; 2]) -> [f32; 8] {
        let mut out = [0.0; 8];
        for (k, o) in out.iter_mut().enumerate() {
            let f = Self::features(if k < 4 { left } else { right });
            let c = self.coef.get(k).copied().unwrap_or([0.0; 5]);
            *o = (0..5).map(|j| c[j] * f[j]).sum::<f32>().clamp(0.0, 1.0);
        }
        out
    }
}

/// Density of cyclopean fixation positions on a grid over a box (max 1), for landing choice.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PositionMap {
    /// Box covered, degrees.
    pub area: GazeBox,
    /// Cells along yaw.
    pub nx: usize,
    /// Cells along pitch.
    pub ny: usize,
    /// Row-major density (pitch rows), smoothed, max 1, floor 0.01.
    pub density: Vec<f32>,
}

impl PositionMap {
    /// Density at a position, 0 outside the box.
    #[inline]
    pub fn at(&self, p: [f32; 2]) -> f32 {
        if !self.area.contains(p) || self.nx == 0 || self.ny == 0 {
            return 0.0;
        }
        let fx = (p[0] - self.area.lo[0]) / (self.area.hi[0] - self.area.lo[0]).max(1e-6);
        let fy = (p[1] - self.area.lo[1]) / (self.area.hi[1] - self.area.lo[1]).max(1e-6);
        let ix = ((fx * self.nx as f32) as usize).min(self.nx - 1);
        let iy = ((fy * self.ny as f32) as usize).min(self.ny - 1);
        self.density.get(iy * self.nx + ix).copied().unwrap_or(0.0)
    }
}

/// The learned gaze model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GazeModel {
    /// Options it was learned with (detector included).
    pub options: LearnOptions,
    /// Per-mode statistics, indexed by [`GazeMode::index`] (talking, listening, idle = pooled).
    pub modes: Vec<ModeStats>,
    /// Main sequence.
    pub main_sequence: MainSequence,
    /// Fixation drift.
    pub drift: Drift,
    /// Vergence.
    pub vergence: Vergence,
    /// Eye-in-head limits per eye (radians).
    pub limits: EyeLimits,
    /// Cyclopean range the generator stays in (degrees; 1st/99th percentiles).
    pub gaze_box: GazeBox,
    /// Where fixations rest.
    pub positions: PositionMap,
    /// Blink coincidence with saccades.
    pub blink: BlinkCoincidence,
    /// Angle → look-weight fit, when the takes carry look weights.
    pub look_weights: Option<LookWeightFit>,
    /// Frame period of the training takes, seconds (the dequantisation width).
    pub frame_period_s: f32,
    /// Takes learned from.
    pub takes: usize,
    /// Saccades learned from.
    pub saccades: usize,
}

fn mode_at(track: &EyeTrack, frame: usize) -> GazeMode {
    track.modes.as_ref().and_then(|m| m.get(frame).copied()).unwrap_or(GazeMode::Idle)
}

fn build_stats(fix: &[f32], amp: &[f32], dirs: &[f32], family: Family, quantum: f32) -> Result<ModeStats, GazeError> {
    let (fixation_s, amplitude_deg) = match family {
        Family::Empirical { smoothing } => (
            Distribution::empirical(fix, smoothing, quantum, 0.0)?,
            Distribution::empirical(amp, smoothing, 0.0, 0.5)?,
        ),
        Family::LogNormal => {
            // Fit the dequantised sample: fixations are whole frames, a log of k/30 is lumpy.
            let deq: Vec<f32> = fix.iter().map(|&f| f.max(0.5 * quantum)).collect();
            (Distribution::log_normal(&deq, 0.0, 30.0)?, Distribution::log_normal(amp, 0.5, 60.0)?)
        }
    };
    let mut hist = [1.0f32; DIRECTION_BINS]; // Laplace prior: no direction impossible
    for &d in dirs {
        let f = (d + std::f32::consts::PI) / std::f32::consts::TAU;
        let k = ((f * DIRECTION_BINS as f32) as usize).min(DIRECTION_BINS - 1);
        hist[k] += 1.0;
    }
    let total: f32 = hist.iter().sum();
    let mut acc = 0.0;
    let direction_cdf = hist
        .iter()
        .map(|h| {
            acc += h / total;
            acc
        })
        .collect();
    Ok(ModeStats { fixation_s, amplitude_deg, direction_cdf, saccades: amp.len(), fixations: fix.len() })
}

/// Learns a [`GazeModel`] from takes; errors on malformed tracks or too few events.
pub fn learn(tracks: &[EyeTrack], options: &LearnOptions) -> Result<GazeModel, GazeError> {
    if tracks.is_empty() {
        return Err(GazeError::TooFewFrames { frames: 0, needed: super::MIN_FRAMES });
    }
    let det = options.detector;
    let mut events: Vec<GazeEvents> = Vec::with_capacity(tracks.len());
    for t in tracks {
        // A take without saccades still contributes limits and positions.
        events.push(super::detect::detect_or_empty(t, &det)?);
    }
    let period = {
        let mut p: Vec<f32> = tracks.iter().filter_map(|t| t.frame_period()).map(|p| p as f32).collect();
        p.sort_by(f32::total_cmp);
        p.get(p.len() / 2).copied().unwrap_or(1.0 / 30.0)
    };
    // Per-mode samples: [talking, listening, all].
    let mut fix: [Vec<f32>; 3] = Default::default();
    let mut amp: [Vec<f32>; 3] = Default::default();
    let mut dir: [Vec<f32>; 3] = Default::default();
    let (mut ms_x, mut ms_y) = (Vec::new(), Vec::new());
    let mut blink_pairs: Vec<(f32, bool)> = Vec::new();
    for (t, ev) in tracks.iter().zip(&events) {
        for (k, s) in ev.saccades.iter().enumerate() {
            let m = mode_at(t, s.onset).index();
            if m < 2 {
                amp[m].push(s.amplitude_deg);
                dir[m].push(s.direction_rad);
            }
            amp[2].push(s.amplitude_deg);
            dir[2].push(s.direction_rad);
            ms_x.extend_from_slice(&[1.0, s.amplitude_deg as f64]);
            // Duration implied by the peak frame speed under the shared minimum-jerk profile.
            // The detected run length is inflated by ARKit smoothing and the hysteresis, and
            // generating with it makes small saccades too slow to detect.
            ms_y.push(duration_from_peak(s.amplitude_deg, s.peak_speed_deg_s, period) as f64);
            blink_pairs.push((s.amplitude_deg, s.blink_max > 0.5));
            if let Some(next) = ev.saccades.get(k + 1)
                && next.segment == s.segment
            {
                let f = (next.onset_time - s.offset_time) as f32;
                let fm = mode_at(t, s.offset).index();
                if fm < 2 {
                    fix[fm].push(f);
                }
                fix[2].push(f);
            }
        }
    }
    let n_sacc = amp[2].len();
    if n_sacc == 0 {
        return Err(GazeError::NoSaccades);
    }
    if n_sacc < MIN_EVENTS || fix[2].len() < MIN_EVENTS {
        return Err(GazeError::TooFewEvents { what: "saccade", found: n_sacc.min(fix[2].len()), needed: MIN_EVENTS });
    }
    let pooled = build_stats(&fix[2], &amp[2], &dir[2], options.family, period)?;
    let mut modes = Vec::with_capacity(3);
    for m in 0..2 {
        if options.per_mode && amp[m].len() >= MIN_MODE_EVENTS && fix[m].len() >= MIN_MODE_EVENTS {
            modes.push(build_stats(&fix[m], &amp[m], &dir[m], options.family, period)?);
        } else {
            modes.push(pooled.clone());
        }
    }
    modes.push(pooled);

    // Main sequence.
    let ms = least_squares(&ms_x, &ms_y, 2).unwrap_or_else(|_| vec![0.05, 0.002]);
    let resid: Vec<f32> =
        ms_y.iter().enumerate().map(|(i, &y)| (y - ms[0] - ms[1] * ms_x[2 * i + 1]) as f32).collect();
    let main_sequence =
        MainSequence { intercept_s: ms[0] as f32, slope_s_per_deg: ms[1] as f32, residual_sd_s: mean_sd(&resid).1 };

    // Limits and positions from all valid frames.
    let mut ly = Vec::new();
    let mut lp = Vec::new();
    let mut ry = Vec::new();
    let mut rp = Vec::new();
    let mut cy = Vec::new();
    let mut cp = Vec::new();
    for t in tracks {
        for i in 0..t.len() {
            if t.valid[i] {
                ly.push(t.left[i][0]);
                lp.push(t.left[i][1]);
                ry.push(t.right[i][0]);
                rp.push(t.right[i][1]);
                let c = t.cyclopean_deg(i);
                cy.push(c[0]);
                cp.push(c[1]);
            }
        }
    }
    let pr = |v: &[f32]| [percentile(v, 0.01).unwrap_or(0.0), percentile(v, 0.99).unwrap_or(0.0)];
    let limits = EyeLimits { left_yaw: pr(&ly), left_pitch: pr(&lp), right_yaw: pr(&ry), right_pitch: pr(&rp) };
    let (by, bp) = (pr(&cy), pr(&cp));
    let gaze_box = GazeBox { lo: [by[0], bp[0]], hi: [by[1], bp[1]] };
    let positions = position_map(&cy, &cp, gaze_box);

    // Drift and vergence from fixation interiors (one frame margin off each saccade).
    let (mut dev, mut lag) = (Vec::<f32>::new(), (0.0f64, 0.0f64));
    let (mut vx, mut vy) = (Vec::new(), Vec::new());
    let mut fix_vres: Vec<(usize, usize)> = Vec::new(); // ranges into vy per fixation
    for (t, ev) in tracks.iter().zip(&events) {
        for w in ev.saccades.windows(2) {
            if w[0].segment != w[1].segment || w[1].onset < w[0].offset + 3 {
                continue;
            }
            let (a, b) = (w[0].offset + 1, w[1].onset - 1);
            let pts: Vec<[f32; 2]> = (a..=b).map(|i| t.cyclopean_deg(i)).collect();
            let n = pts.len() as f32;
            let mean = [pts.iter().map(|p| p[0]).sum::<f32>() / n, pts.iter().map(|p| p[1]).sum::<f32>() / n];
            for (k, p) in pts.iter().enumerate() {
                let d = [p[0] - mean[0], p[1] - mean[1]];
                dev.push(d[0]);
                dev.push(d[1]);
                if k > 0 {
                    let q = [pts[k - 1][0] - mean[0], pts[k - 1][1] - mean[1]];
                    lag.0 += (d[0] * q[0] + d[1] * q[1]) as f64;
                    lag.1 += (q[0] * q[0] + q[1] * q[1]) as f64;
                }
            }
            let start = vy.len();
            for i in a..=b {
                let c = t.cyclopean_deg(i);
                vx.extend_from_slice(&[1.0, c[0] as f64, c[1] as f64]);
                vy.push(((t.right[i][0] - t.left[i][0]) * DEG) as f64);
            }
            fix_vres.push((start, vy.len()));
        }
    }
    let drift_sd = (dev.iter().map(|d| d * d).sum::<f32>() / dev.len().max(1) as f32).sqrt();
    let rho = if lag.1 > 0.0 { (lag.0 / lag.1).clamp(0.01, 0.99) } else { 0.5 };
    let drift = Drift { sd_deg: drift_sd, tau_s: (-(period as f64) / rho.ln()).clamp(0.02, 5.0) as f32 };
    let vc = least_squares(&vx, &vy, 3).unwrap_or_else(|_| vec![0.0, 0.0, 0.0]);
    let offsets: Vec<f32> = fix_vres
        .iter()
        .map(|&(s, e)| {
            let r: f64 = (s..e).map(|i| vy[i] - vc[0] - vc[1] * vx[3 * i + 1] - vc[2] * vx[3 * i + 2]).sum();
            (r / (e - s).max(1) as f64) as f32
        })
        .collect();
    let vergence = Vergence { coef: [vc[0] as f32, vc[1] as f32, vc[2] as f32], fixation_sd_deg: mean_sd(&offsets).1 };

    let blink = blink_coincidence(&blink_pairs);
    let look_weights = fit_look_weights(tracks);
    Ok(GazeModel {
        options: *options,
        modes,
        main_sequence,
        drift,
        vergence,
        limits,
        gaze_box,
        positions,
        blink,
        look_weights,
        frame_period_s: period,
        takes: tracks.len(),
        saccades: n_sacc,
    })
}

/// Mean over sampling phases of the largest frame-to-frame speed of a minimum-jerk saccade of
/// `amp` degrees lasting `dur` seconds, sampled every `period` seconds.
fn frame_peak(amp: f32, dur: f32, period: f32) -> f32 {
    const PHASES: usize = 8;
    let mut acc = 0.0;
    for k in 0..PHASES {
        let t0 = -period * (k as f32 + 0.5) / PHASES as f32;
        let mut best = 0.0f32;
        let mut t = t0;
        while t < dur {
            let a = min_jerk(t / dur);
            let b = min_jerk((t + period) / dur);
            best = best.max(b - a);
            t += period;
        }
        acc += best * amp / period;
    }
    acc / PHASES as f32
}

/// The minimum-jerk duration (10..300 ms) whose [`frame_peak`] matches an observed peak speed
/// (bisection; the frame peak falls as the duration grows).
fn duration_from_peak(amp: f32, peak: f32, period: f32) -> f32 {
    let (mut lo, mut hi) = (0.01f32, 0.3f32);
    if frame_peak(amp, lo, period) <= peak {
        return lo;
    }
    if frame_peak(amp, hi, period) >= peak {
        return hi;
    }
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if frame_peak(amp, mid, period) > peak { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

fn position_map(cy: &[f32], cp: &[f32], b: GazeBox) -> PositionMap {
    const N: usize = 16;
    let mut h = vec![0.0f32; N * N];
    let area = b;
    for (&x, &y) in cy.iter().zip(cp) {
        let p = [x, y];
        if !area.contains(p) {
            continue;
        }
        let fx = (x - area.lo[0]) / (area.hi[0] - area.lo[0]).max(1e-6);
        let fy = (y - area.lo[1]) / (area.hi[1] - area.lo[1]).max(1e-6);
        let ix = ((fx * N as f32) as usize).min(N - 1);
        let iy = ((fy * N as f32) as usize).min(N - 1);
        h[iy * N + ix] += 1.0;
    }
    // One-cell binomial smoothing so unseen neighbours of visited cells are not forbidden.
    let mut s = vec![0.0f32; N * N];
    for iy in 0..N {
        for ix in 0..N {
            let mut acc = 0.0;
            for dy in -1i32..=1 {
                for dx in -1i32..=1 {
                    let (x, y) = (ix as i32 + dx, iy as i32 + dy);
                    if (0..N as i32).contains(&x) && (0..N as i32).contains(&y) {
                        let w = [1.0, 2.0, 1.0][(dx + 1) as usize] * [1.0, 2.0, 1.0][(dy + 1) as usize];
                        acc += w * h[y as usize * N + x as usize];
                    }
                }
            }
            s[iy * N + ix] = acc;
        }
    }
    let mx = s.iter().copied().fold(0.0f32, f32::max).max(1e-6);
    let density = s.iter().map(|v| (v / mx).max(0.01)).collect();
    PositionMap { area, nx: N, ny: N, density }
}

fn blink_coincidence(pairs: &[(f32, bool)]) -> BlinkCoincidence {
    let edges_deg = vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 15.0, 20.0, 30.0];
    let mut counts = vec![0u32; edges_deg.len()];
    let mut hits = vec![0u32; edges_deg.len()];
    for &(a, b) in pairs {
        let mut k = 0;
        while k + 1 < edges_deg.len() && a >= edges_deg[k + 1] {
            k += 1;
        }
        counts[k] += 1;
        hits[k] += b as u32;
    }
    let probability = counts.iter().zip(&hits).map(|(&c, &h)| (h as f32 + 0.5) / (c as f32 + 1.0)).collect();
    let above = [0.0f32, 5.0, 10.0, 15.0, 20.0]
        .iter()
        .map(|&x| {
            let sel: Vec<bool> = pairs.iter().filter(|p| p.0 > x).map(|p| p.1).collect();
            let n = sel.len() as u32;
            let p = if n > 0 { sel.iter().filter(|b| **b).count() as f32 / n as f32 } else { 0.0 };
            (x, p, n)
        })
        .collect();
    BlinkCoincidence { blink_threshold: 0.5, edges_deg, probability, counts, above }
}

/// Fits [`LookWeightFit`] on the valid frames of the takes that carry look weights.
#[allow(clippy::needless_range_loop)] // indexes parallel per-weight arrays
pub fn fit_look_weights(tracks: &[EyeTrack]) -> Option<LookWeightFit> {
    let mut rows: [Vec<f64>; 2] = Default::default(); // rectified features per eye
    let mut plain: [Vec<f64>; 2] = Default::default();
    let mut ys: [Vec<f64>; 8] = Default::default();
    for t in tracks {
        let Some(w) = &t.look_weights else { continue };
        for i in 0..t.len() {
            if !t.valid[i] || !w[i].iter().all(|v| v.is_finite()) {
                continue;
            }
            for (e, a) in [t.left[i], t.right[i]].into_iter().enumerate() {
                rows[e].extend(LookWeightFit::features(a).iter().map(|&v| v as f64));
                plain[e].extend_from_slice(&[1.0, a[0] as f64, a[1] as f64]);
            }
            for k in 0..8 {
                ys[k].push(w[i][k] as f64);
            }
        }
    }
    if ys[0].len() < 10 {
        return None;
    }
    let (mut coef, mut rmse, mut rmse_plain, mut r2) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..8 {
        let e = k / 4;
        let y = &ys[k];
        let b = least_squares(&rows[e], y, 5).ok()?;
        let bp = least_squares(&plain[e], y, 3).ok()?;
        let n = y.len() as f64;
        let mean = y.iter().sum::<f64>() / n;
        let (mut se, mut sep, mut st) = (0.0, 0.0, 0.0);
        for r in 0..y.len() {
            let f = &rows[e][r * 5..r * 5 + 5];
            let p = (0..5).map(|j| b[j] * f[j]).sum::<f64>().clamp(0.0, 1.0);
            let fp = &plain[e][r * 3..r * 3 + 3];
            let pp = (0..3).map(|j| bp[j] * fp[j]).sum::<f64>().clamp(0.0, 1.0);
            se += (p - y[r]).powi(2);
            sep += (pp - y[r]).powi(2);
            st += (y[r] - mean).powi(2);
        }
        coef.push([b[0] as f32, b[1] as f32, b[2] as f32, b[3] as f32, b[4] as f32]);
        rmse.push((se / n).sqrt() as f32);
        rmse_plain.push((sep / n).sqrt() as f32);
        r2.push(if st > 0.0 { (1.0 - se / st) as f32 } else { 1.0 });
    }
    Some(LookWeightFit { coef, rmse, rmse_plain, r2 })
}

/// Per-frame stepper of a [`GazeModel`]: O(1), allocation-free, deterministic for a seed.
#[derive(Clone, Debug)]
pub struct GazeGenerator {
    model: Arc<GazeModel>,
    rng: SplitMix64,
    mode: GazeMode,
    from: [f32; 2],
    to: [f32; 2],
    verg_from: f32,
    verg_to: f32,
    drift: [f32; 2],
    drift_dt: f32,
    drift_decay: [f32; 2],
    /// Time into the current phase and its length, seconds.
    t: f32,
    len: f32,
    saccading: bool,
}

impl GazeGenerator {
    /// A generator starting in a fixation at the centre of the learned gaze box.
    pub fn new(model: Arc<GazeModel>, seed: u64) -> GazeGenerator {
        let mut rng = SplitMix64::new(seed);
        let c = model.gaze_box.centre();
        let v = model.vergence.at(c);
        let first = model.modes[GazeMode::Idle.index()].fixation_s.sample(&mut rng);
        // Start part-way into the first fixation so many characters started together do not
        // saccade in lock-step.
        let t = rng.uniform() * first;
        GazeGenerator {
            model,
            rng,
            mode: GazeMode::Idle,
            from: c,
            to: c,
            verg_from: v,
            verg_to: v,
            drift: [0.0; 2],
            drift_dt: -1.0,
            drift_decay: [0.0; 2],
            t,
            len: first,
            saccading: false,
        }
    }

    /// The model stepped.
    pub fn model(&self) -> &GazeModel {
        &self.model
    }

    /// Current fixation target (cyclopean, degrees).
    pub fn target_deg(&self) -> [f32; 2] {
        self.to
    }

    fn choose_target(&mut self) -> [f32; 2] {
        let m = &self.model;
        let stats = &m.modes[self.mode.index()];
        let k = m.options.candidates.clamp(1, MAX_CANDIDATES);
        let mut cand = [[0.0f32; 2]; MAX_CANDIDATES];
        let mut wsum = [0.0f32; MAX_CANDIDATES];
        let mut total = 0.0;
        for c in 0..k {
            let a = stats.amplitude_deg.sample(&mut self.rng);
            let u = self.rng.uniform();
            let bin = stats.direction_cdf.iter().position(|&q| u < q).unwrap_or(DIRECTION_BINS - 1);
            let theta = -std::f32::consts::PI
                + (bin as f32 + self.rng.uniform()) * std::f32::consts::TAU / DIRECTION_BINS as f32;
            let p = [self.to[0] + a * theta.cos(), self.to[1] - a * theta.sin()];
            cand[c] = p;
            total += if k == 1 { 1.0 } else { m.positions.at(p) };
            wsum[c] = total;
        }
        let pick = if total > 0.0 {
            let u = self.rng.uniform() * total;
            wsum[..k].iter().position(|&w| u < w).unwrap_or(k - 1)
        } else {
            0
        };
        m.gaze_box.clamp(cand[pick])
    }
}

impl GazeSource for GazeGenerator {
    fn set_mode(&mut self, mode: GazeMode) {
        self.mode = mode;
    }

    fn step(&mut self, dt: f32) -> EyeAngles {
        let dt = if dt.is_finite() && dt > 0.0 { dt } else { 0.0 };
        let mut out = EyeAngles::default();
        self.t += dt;
        // Bounded loop keeps a step O(1) even after a long pause (it then resumes mid-phase).
        for _ in 0..4 {
            if self.t < self.len {
                break;
            }
            self.t -= self.len;
            if self.saccading {
                self.saccading = false;
                self.from = self.to;
                self.verg_from = self.verg_to;
                self.len = self.model.modes[self.mode.index()].fixation_s.sample(&mut self.rng);
            } else {
                self.from = self.to;
                self.to = self.choose_target();
                let (dy, dp) = (self.to[0] - self.from[0], self.to[1] - self.from[1]);
                let amp = (dy * dy + dp * dp).sqrt();
                let v = &self.model.vergence;
                self.verg_from = self.verg_to;
                self.verg_to = v.at(self.to) + v.fixation_sd_deg * self.rng.normal();
                self.len = self.model.main_sequence.duration(amp);
                self.saccading = true;
                out.saccade_onset_deg = amp;
                out.blink_cue = self.rng.uniform() < self.model.blink.probability_at(amp);
            }
        }
        if self.t >= self.len {
            self.t = self.len * 0.999;
        }
        let (pos, verg) = if self.saccading {
            let s = min_jerk(self.t / self.len);
            (
                [self.from[0] + (self.to[0] - self.from[0]) * s, self.from[1] + (self.to[1] - self.from[1]) * s],
                self.verg_from + (self.verg_to - self.verg_from) * s,
            )
        } else {
            (self.to, self.verg_to)
        };
        let d = self.model.drift;
        if dt > 0.0 && d.sd_deg > 0.0 {
            // Exact OU update: keeps the drift spread independent of the frame rate. The decay
            // is cached for a repeated dt (the usual case) to save an exp and a sqrt per frame.
            if dt != self.drift_dt {
                let a = (-dt / d.tau_s.max(1e-3)).exp();
                self.drift_dt = dt;
                self.drift_decay = [a, d.sd_deg * (1.0 - a * a).sqrt()];
            }
            let [a, s] = self.drift_decay;
            // Both Box-Muller outputs of one pair of uniforms: one ln/sqrt for two normals.
            let u = self.rng.uniform().max(1e-7);
            let (sn, cs) = (std::f32::consts::TAU * self.rng.uniform()).sin_cos();
            let r = (-2.0 * u.ln()).sqrt();
            self.drift[0] = a * self.drift[0] + s * r * cs;
            self.drift[1] = a * self.drift[1] + s * r * sn;
        }
        let p = self.model.gaze_box.clamp([pos[0] + self.drift[0], pos[1] + self.drift[1]]);
        let (l, r) = eyes_from_cyclopean(p, verg);
        out.left = l;
        out.right = r;
        out
    }
}
