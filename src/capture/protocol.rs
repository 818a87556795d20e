//! The keyframe-interpolation scoring protocol of the shared benchmark protocol (README, Benchmarks), section 3: keys at the settle points
//! of real capture, errors of the filled-in frames against the capture.
//!
//! Per take and face region: the region's channels form w(t); tracking-loss frames are repaired by
//! linear interpolation and left out of every error; the smoothed speed finds movement episodes; the
//! settle frame of each kept episode (plus the first and last frame) is a key; a method fills every
//! frame between two keys from the key poses and the interval length alone; pose and progress
//! errors are pooled over frames. Every constant is in [`ProtocolConfig`].

use super::WeightCapture;

use crate::timeline::regions::ScoredRegion;

/// Every constant of the protocol (the defaults are the shared benchmark protocol's values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProtocolConfig {
    /// A frame moves when its smoothed speed exceeds this (weight units per frame).
    pub speed_threshold: f32,
    /// Width of the centred moving average of the speed, frames (zero padding).
    pub smoothing_frames: usize,
    /// A run that starts fewer than this many frames after the previous run ends is merged into it.
    pub merge_gap: usize,
    /// Episodes whose displacement |w(end) - w(start)| is below this are dropped.
    pub min_displacement: f32,
    /// Intervals with |w(b) - w(a)|^2 below this are skipped by the progress error.
    pub min_change_sq: f32,
}

impl Default for ProtocolConfig {
    fn default() -> Self {
        ProtocolConfig {
            speed_threshold: 0.02,
            smoothing_frames: 5,
            merge_gap: 3,
            min_displacement: 0.1,
            min_change_sq: 1e-6,
        }
    }
}

/// One region of one take: w(t) for every frame plus the validity mask.
#[derive(Clone, Debug)]
pub struct RegionTrack {
    /// The region.
    pub region: ScoredRegion,
    /// Channels per frame.
    pub dims: usize,
    /// Row-major w(t) (repaired on tracking losses).
    pub frames: Vec<f32>,
    /// False on tracking-loss frames.
    pub valid: Vec<bool>,
    /// Nominal frame rate of the take (frames per second).
    pub frame_rate: f64,
}

impl RegionTrack {
    /// Extracts a region's channels from a (repaired) capture.
    pub fn from_capture(capture: &WeightCapture, region: ScoredRegion) -> RegionTrack {
        let cols: Vec<usize> = (0..capture.channel_count())
            .filter(|&k| region.includes(&capture.channel_names[k]))
            .collect();
        let mut frames = Vec::with_capacity(cols.len() * capture.frame_count());
        for i in 0..capture.frame_count() {
            let row = capture.frame(i);
            frames.extend(cols.iter().map(|&k| row[k]));
        }
        RegionTrack {
            region,
            dims: cols.len(),
            frames,
            valid: capture.valid.clone(),
            frame_rate: capture.nominal_frame_rate(),
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.valid.len()
    }

    /// True when the track has no frames.
    pub fn is_empty(&self) -> bool {
        self.valid.is_empty()
    }

    /// w at frame `i`.
    pub fn pose(&self, i: usize) -> &[f32] {
        &self.frames[i * self.dims..(i + 1) * self.dims]
    }
}

fn distance(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt()
}

use crate::timeline::progress::outwardness;

/// Smoothed speed: v(t) = |w(t+1) - w(t-1)| / 2 (0 at both ends), then a centred moving average
/// over `smoothing_frames` with zero padding.
pub fn smoothed_speed(track: &RegionTrack, config: &ProtocolConfig) -> Vec<f32> {
    let n = track.len();
    let mut raw = vec![0.0f32; n];
    for (t, v) in raw.iter_mut().enumerate().take(n.saturating_sub(1)).skip(1) {
        *v = distance(track.pose(t + 1), track.pose(t - 1)) / 2.0;
    }
    let width = config.smoothing_frames.max(1);
    let half = width / 2;
    (0..n)
        .map(|t| {
            let lo = t.saturating_sub(half);
            let hi = (t + width - half).min(n);
            raw[lo..hi].iter().sum::<f32>() / width as f32
        })
        .collect()
}

/// A movement episode: frames `start..run_end` moved; `end` is the settle frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Episode {
    /// First moving frame.
    pub start: usize,
    /// One past the last moving frame of the (merged) run.
    pub run_end: usize,
    /// The settle frame: `run_end` clamped to the last frame.
    pub end: usize,
}

impl Episode {
    /// Length in frames from first movement to settle.
    pub fn frames(&self) -> usize {
        self.end - self.start
    }
}

/// Movement episodes of a track (runs of fast frames, merged across short pauses, small ones
/// dropped).
pub fn movement_episodes(track: &RegionTrack, config: &ProtocolConfig) -> Vec<Episode> {
    let speed = smoothed_speed(track, config);
    let n = speed.len();
    fast_runs(&speed, config.speed_threshold, config.merge_gap)
        .into_iter()
        .map(|(start, run_end)| Episode { start, run_end, end: run_end.min(n - 1) })
        .filter(|e| distance(track.pose(e.end), track.pose(e.start)) >= config.min_displacement)
        .collect()
}

/// Maximal runs `[start, end)` of frames whose speed exceeds `threshold`; a run starting less
/// than `merge_gap` frames after the previous one ends is merged into it.
pub fn fast_runs(speed: &[f32], threshold: f32, merge_gap: usize) -> Vec<(usize, usize)> {
    let n = speed.len();
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut t = 0;
    while t < n {
        if speed[t] > threshold {
            let start = t;
            while t < n && speed[t] > threshold {
                t += 1;
            }
            match runs.last_mut() {
                Some(last) if start - last.1 < merge_gap => last.1 = t,
                _ => runs.push((start, t)),
            }
        } else {
            t += 1;
        }
    }
    runs
}

/// Key frames: the first frame, the last frame and every kept episode's settle frame (sorted, unique).
pub fn settle_keys(track: &RegionTrack, episodes: &[Episode]) -> Vec<usize> {
    let mut keys = vec![0];
    keys.extend(episodes.iter().map(|e| e.end));
    keys.push(track.len().saturating_sub(1));
    keys.sort_unstable();
    keys.dedup();
    keys
}

/// What an interpolation method may see of an interval: the two key poses and its length.
#[derive(Clone, Copy, Debug)]
pub struct IntervalQuery<'a> {
    /// The region being filled.
    pub region: ScoredRegion,
    /// Interval length in frames (b - a).
    pub frames: usize,
    /// Frames per second (so that a method can think in seconds).
    pub frame_rate: f64,
    /// w(a).
    pub pose_a: &'a [f32],
    /// w(b).
    pub pose_b: &'a [f32],
}

impl IntervalQuery<'_> {
    /// |w(b) - w(a)|.
    pub fn magnitude(&self) -> f32 {
        distance(self.pose_a, self.pose_b)
    }

    /// See `outwardness`.
    pub fn outwardness(&self) -> f32 {
        outwardness(self.pose_a, self.pose_b)
    }

    /// Interval length in seconds.
    pub fn seconds(&self) -> f64 {
        self.frames as f64 / self.frame_rate
    }
}

/// An interpolation method under test: it fills progress u for frames a..=b (so `progress.len() ==
/// frames + 1`), 0 at a and 1 at b; the filled pose is w(a) + u (w(b) - w(a)).
pub trait ProgressMethod {
    /// Fills `progress` (length `query.frames + 1`).
    fn fill(&self, query: &IntervalQuery, progress: &mut [f32]);
}

impl<F: Fn(&IntervalQuery, &mut [f32])> ProgressMethod for F {
    fn fill(&self, query: &IntervalQuery, progress: &mut [f32]) {
        self(query, progress)
    }
}

/// Running sums of the two errors, to pool over takes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorSums {
    /// Sum of squared pose errors over frames and channels.
    pub pose_sq: f64,
    /// Number of (frame, channel) terms.
    pub pose_terms: u64,
    /// Sum of |Δ|² (u - u*)².
    pub progress_weighted_sq: f64,
    /// Sum of |Δ|² over the scored frames.
    pub progress_weight: f64,
    /// Number of scored (valid, non-key) frames.
    pub frames: u64,
}

impl ErrorSums {
    /// Adds another set of sums (pooling).
    pub fn add(&mut self, other: &ErrorSums) {
        self.pose_sq += other.pose_sq;
        self.pose_terms += other.pose_terms;
        self.progress_weighted_sq += other.progress_weighted_sq;
        self.progress_weight += other.progress_weight;
        self.frames += other.frames;
    }

    /// RMSE over frames and channels.
    pub fn pose_rmse(&self) -> f64 {
        if self.pose_terms == 0 { 0.0 } else { (self.pose_sq / self.pose_terms as f64).sqrt() }
    }

    /// |Δ|²-weighted RMSE of the progress.
    pub fn progress_rmse(&self) -> f64 {
        if self.progress_weight == 0.0 { 0.0 } else { (self.progress_weighted_sq / self.progress_weight).sqrt() }
    }
}

/// An interval between two consecutive keys as it really happened: the ground truth a method is
/// scored against and that a data-driven method learns from.
#[derive(Clone, Debug)]
pub struct ObservedInterval {
    /// Region.
    pub region: ScoredRegion,
    /// First key frame (index in the take).
    pub a: usize,
    /// Second key frame.
    pub b: usize,
    /// Frames per second.
    pub frame_rate: f64,
    /// |w(b) - w(a)|.
    pub magnitude: f32,
    /// (|w(b)| - |w(a)|) / |w(b) - w(a)|: +1 moving straight away from the rest pose (all weights
    /// 0), -1 straight back to it; 0 when the poses coincide.
    pub outwardness: f32,
    /// True progress u*(t) for t = a..=b (0 at a and 1 at b when the poses differ).
    pub progress: Vec<f32>,
    /// Validity of frames a..=b.
    pub valid: Vec<bool>,
}

impl ObservedInterval {
    /// Interval length in frames.
    pub fn frames(&self) -> usize {
        self.b - self.a
    }
}

/// True progress u*(t) = <w(t) - w(a), w(b) - w(a)> / |w(b) - w(a)|² for t = a..=b (all zero when the
/// poses coincide).
pub fn true_progress(track: &RegionTrack, a: usize, b: usize) -> Vec<f32> {
    let (pa, pb) = (track.pose(a), track.pose(b));
    let d2: f32 = pa.iter().zip(pb).map(|(x, y)| (y - x) * (y - x)).sum();
    (a..=b)
        .map(|t| {
            if d2 <= 0.0 {
                return 0.0;
            }
            let w = track.pose(t);
            let dot: f32 = (0..track.dims).map(|k| (w[k] - pa[k]) * (pb[k] - pa[k])).sum();
            dot / d2
        })
        .collect()
}

/// The intervals between consecutive keys of a track, with their true progress.
pub fn observed_intervals(track: &RegionTrack, keys: &[usize]) -> Vec<ObservedInterval> {
    keys.windows(2)
        .map(|k| {
            let (a, b) = (k[0], k[1]);
            ObservedInterval {
                region: track.region,
                a,
                b,
                frame_rate: track.frame_rate,
                magnitude: distance(track.pose(a), track.pose(b)),
                outwardness: outwardness(track.pose(a), track.pose(b)),
                progress: true_progress(track, a, b),
                valid: track.valid[a..=b].to_vec(),
            }
        })
        .collect()
}

/// An interpolation method that may leave the straight line: it fills whole poses for frames a..=b
/// (`poses.len() == (query.frames + 1) * dims`, row-major). Its progress, for the progress error, is
/// the projection <ŵ(t) - w(a), w(b) - w(a)> / |w(b) - w(a)|².
pub trait PoseMethod {
    /// Fills `poses`.
    fn fill_poses(&self, query: &IntervalQuery, poses: &mut [f32]);
}

/// Adapts a [`ProgressMethod`] to a [`PoseMethod`] (w(a) + u (w(b) - w(a))).
pub struct StraightLine<'a>(pub &'a dyn ProgressMethod);

impl PoseMethod for StraightLine<'_> {
    fn fill_poses(&self, query: &IntervalQuery, poses: &mut [f32]) {
        let dims = query.pose_a.len();
        let mut progress = vec![0.0; query.frames + 1];
        self.0.fill(query, &mut progress);
        for (t, u) in progress.iter().enumerate() {
            for c in 0..dims {
                poses[t * dims + c] = query.pose_a[c] + u * (query.pose_b[c] - query.pose_a[c]);
            }
        }
    }
}

/// Scores one straight-line method on one track with the given keys (errors over valid frames that
/// are not keys).
pub fn score_track(
    track: &RegionTrack,
    keys: &[usize],
    config: &ProtocolConfig,
    method: &dyn ProgressMethod,
) -> ErrorSums {
    score_track_poses(track, keys, config, &StraightLine(method))
}

/// Scores any pose method on one track with the given keys.
pub fn score_track_poses(
    track: &RegionTrack,
    keys: &[usize],
    config: &ProtocolConfig,
    method: &dyn PoseMethod,
) -> ErrorSums {
    let mut sums = ErrorSums::default();
    let mut poses = Vec::new();
    let dims = track.dims;
    for k in keys.windows(2) {
        let (a, b) = (k[0], k[1]);
        let (pa, pb) = (track.pose(a), track.pose(b));
        let query = IntervalQuery { region: track.region, frames: b - a, frame_rate: track.frame_rate, pose_a: pa, pose_b: pb };
        poses.clear();
        poses.resize((b - a + 1) * dims, 0.0);
        method.fill_poses(&query, &mut poses);
        let d2: f32 = pa.iter().zip(pb).map(|(x, y)| (y - x) * (y - x)).sum();
        let truth = true_progress(track, a, b);
        for t in a + 1..b {
            if !track.valid[t] {
                continue;
            }
            let predicted = &poses[(t - a) * dims..(t - a + 1) * dims];
            let w = track.pose(t);
            let mut dot = 0.0f32;
            for c in 0..dims {
                sums.pose_sq += ((predicted[c] - w[c]) as f64).powi(2);
                dot += (predicted[c] - pa[c]) * (pb[c] - pa[c]);
            }
            sums.pose_terms += dims as u64;
            sums.frames += 1;
            if d2 >= config.min_change_sq {
                let e = (dot / d2 - truth[t - a]) as f64;
                sums.progress_weighted_sq += d2 as f64 * e * e;
                sums.progress_weight += d2 as f64;
            }
        }
    }
    sums
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step_track(hold: usize, ramp: usize) -> RegionTrack {
        // 1-D: hold at 0, ramp to 1 over `ramp` frames, hold at 1.
        let mut frames = vec![0.0; hold];
        frames.extend((1..=ramp).map(|i| i as f32 / ramp as f32));
        frames.extend(std::iter::repeat_n(1.0, hold));
        RegionTrack { region: ScoredRegion::Upper, dims: 1, valid: vec![true; frames.len()], frames, frame_rate: 30.0 }
    }

    #[test]
    fn region_membership_follows_the_prefixes() {
        assert!(ScoredRegion::Upper.includes("BrowInnerUp"));
        assert!(ScoredRegion::Upper.includes("CheekSquintLeft"));
        assert!(!ScoredRegion::Upper.includes("EyeBlinkLeft"));
        assert!(ScoredRegion::Lower.includes("CheekPuff"));
        assert!(!ScoredRegion::Lower.includes("JawOpen"));
    }

    #[test]
    fn a_step_gives_one_episode_and_a_key_at_its_settle_point() {
        let track = step_track(30, 6);
        let eps = movement_episodes(&track, &ProtocolConfig::default());
        assert_eq!(eps.len(), 1);
        assert!(eps[0].start >= 26 && eps[0].start <= 30, "{eps:?}");
        assert!(eps[0].end >= 36 && eps[0].end <= 40, "{eps:?}");
        let keys = settle_keys(&track, &eps);
        assert_eq!(keys, vec![0, eps[0].end, track.len() - 1]);
    }

    #[test]
    fn linear_on_a_linear_ramp_is_exact() {
        let frames: Vec<f32> = (0..=20).map(|i| i as f32 / 20.0).collect();
        let track = RegionTrack { region: ScoredRegion::Lower, dims: 1, valid: vec![true; 21], frames, frame_rate: 30.0 };
        let linear = |q: &IntervalQuery, u: &mut [f32]| {
            for (i, x) in u.iter_mut().enumerate() {
                *x = i as f32 / q.frames as f32;
            }
        };
        let sums = score_track(&track, &[0, 20], &ProtocolConfig::default(), &linear);
        assert_eq!(sums.frames, 19);
        assert!(sums.pose_rmse() < 1e-6 && sums.progress_rmse() < 1e-6);
    }
}
