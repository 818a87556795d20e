//! The paper's "transition information" and its segmentation into transition curves.
//!
//! For marker trajectories x_j(t) (3-D optical or virtual markers, or 1-D weight channels in the
//! direct weight-space variant) and a neutral frame n: D_j(t) = |x_j(t) - x_j(n)|; each region's
//! mean over its markers; and w(t) = the mean of the region means (the paper uses 16 markers above
//! the eyes and 12 below). Segmentation cuts a scalar signal where it changes abruptly: every
//! segment runs from the previous settle point through a flat leading part to the end of one quick
//! movement, and is normalised to run from 0 to 1.

use super::{CaptureError, WeightCapture};

use crate::timeline::regions::TransitionRegion;

/// Marker trajectories: `dims`-dimensional points (3 for positions, 1 for weight channels), frame-major.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerTrajectories {
    /// Marker names.
    pub names: Vec<String>,
    /// Seconds from the first frame.
    pub times: Vec<f64>,
    /// Coordinates per marker (1 or 3).
    pub dims: usize,
    /// `positions[(frame * markers + marker) * dims + d]`.
    pub positions: Vec<f32>,
}

impl MarkerTrajectories {
    /// Number of markers.
    pub fn marker_count(&self) -> usize {
        self.names.len()
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.times.len()
    }

    /// The point of marker `j` at frame `i`.
    pub fn point(&self, i: usize, j: usize) -> &[f32] {
        let start = (i * self.marker_count() + j) * self.dims;
        &self.positions[start..start + self.dims]
    }

    /// The direct weight-space variant: every listed channel of a capture is a 1-D "marker".
    pub fn from_weight_channels(capture: &WeightCapture, channels: &[usize]) -> MarkerTrajectories {
        let mut positions = Vec::with_capacity(channels.len() * capture.frame_count());
        for i in 0..capture.frame_count() {
            let row = capture.frame(i);
            positions.extend(channels.iter().map(|&k| row[k]));
        }
        MarkerTrajectories {
            names: channels.iter().map(|&k| capture.channel_names[k].clone()).collect(),
            times: capture.times.clone(),
            dims: 1,
            positions,
        }
    }
}

/// Transition information of one take.
#[derive(Clone, Debug)]
pub struct TransitionInfo {
    /// Seconds from the first frame.
    pub times: Vec<f64>,
    /// The neutral frame the distances are measured from.
    pub neutral_frame: usize,
    /// D_j(t): `distances[j][t]`, in the markers' units.
    pub distances: Vec<Vec<f32>>,
    /// Marker indices of the upper region.
    pub upper_markers: Vec<usize>,
    /// Marker indices of the lower region.
    pub lower_markers: Vec<usize>,
    /// Mean of D_j over the upper markers.
    pub upper: Vec<f32>,
    /// Mean of D_j over the lower markers.
    pub lower: Vec<f32>,
    /// w(t): the mean of the two region means.
    pub whole: Vec<f32>,
}

impl TransitionInfo {
    /// The scalar signal of a region.
    pub fn signal(&self, region: TransitionRegion) -> &[f32] {
        match region {
            TransitionRegion::Upper => &self.upper,
            TransitionRegion::Lower => &self.lower,
            TransitionRegion::Whole => &self.whole,
        }
    }
}

/// Computes D_j, the region means and w(t) (the paper's section 5) for the given marker sets.
pub fn transition_information(
    markers: &MarkerTrajectories,
    upper_markers: &[usize],
    lower_markers: &[usize],
    neutral_frame: usize,
) -> Result<TransitionInfo, CaptureError> {
    let n = markers.frame_count();
    let m = markers.marker_count();
    if neutral_frame >= n {
        return Err(CaptureError::Invalid(format!("neutral frame {neutral_frame} is past the take's {n} frames")));
    }
    if upper_markers.is_empty() || lower_markers.is_empty() {
        return Err(CaptureError::Invalid("both regions need at least one marker".into()));
    }
    if let Some(&bad) = upper_markers.iter().chain(lower_markers).find(|&&j| j >= m) {
        return Err(CaptureError::Invalid(format!("marker index {bad} out of range (take has {m} markers)")));
    }
    let distances: Vec<Vec<f32>> = (0..m)
        .map(|j| {
            let rest = markers.point(neutral_frame, j).to_vec();
            (0..n)
                .map(|i| {
                    let p = markers.point(i, j);
                    p.iter().zip(&rest).map(|(a, b)| (a - b) * (a - b)).sum::<f32>().sqrt()
                })
                .collect()
        })
        .collect();
    let mean_of = |set: &[usize]| -> Vec<f32> {
        (0..n).map(|i| set.iter().map(|&j| distances[j][i]).sum::<f32>() / set.len() as f32).collect()
    };
    let upper = mean_of(upper_markers);
    let lower = mean_of(lower_markers);
    let whole = upper.iter().zip(&lower).map(|(u, l)| 0.5 * (u + l)).collect();
    Ok(TransitionInfo {
        times: markers.times.clone(),
        neutral_frame,
        distances,
        upper_markers: upper_markers.to_vec(),
        lower_markers: lower_markers.to_vec(),
        upper,
        lower,
        whole,
    })
}

/// Neutral frame detection: among the valid frames where the face is still (smoothed speed of the
/// listed channels in the lowest quarter of the take), the one whose listed channels have the
/// smallest sum (ARKit weights are 0 at rest, so the most relaxed still frame). Channels should be
/// expression channels (no blinks, gaze or head angles).
pub fn detect_neutral_frame(capture: &WeightCapture, channels: &[usize]) -> Result<usize, CaptureError> {
    let n = capture.frame_count();
    if n == 0 || channels.is_empty() {
        return Err(CaptureError::Invalid("neutral detection needs frames and channels".into()));
    }
    let activation: Vec<f32> =
        (0..n).map(|i| channels.iter().map(|&k| capture.frame(i)[k].abs()).sum()).collect();
    let speed: Vec<f32> = (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(2), (i + 2).min(n - 1));
            channels.iter().map(|&k| (capture.frame(b)[k] - capture.frame(a)[k]).abs()).sum()
        })
        .collect();
    let mut sorted: Vec<f32> = (0..n).filter(|&i| capture.valid[i]).map(|i| speed[i]).collect();
    if sorted.is_empty() {
        return Err(CaptureError::Invalid("no valid frame to take as neutral".into()));
    }
    sorted.sort_by(|a, b| a.total_cmp(b));
    let still = sorted[sorted.len() / 4];
    (0..n)
        .filter(|&i| capture.valid[i] && speed[i] <= still)
        .min_by(|&a, &b| activation[a].total_cmp(&activation[b]))
        .ok_or_else(|| CaptureError::Invalid("no still valid frame".into()))
}

/// Constants of the segmentation. Thresholds are relative to the signal's own range (its 98th
/// minus 2nd percentile), so marker millimetres and weights segment alike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentConfig {
    /// Frames per second of the signal.
    pub frame_rate: f64,
    /// Centred moving-average width for the speed, frames.
    pub smoothing_frames: usize,
    /// A movement is faster than this many signal ranges per second.
    pub speed_ranges_per_second: f32,
    /// Runs separated by fewer frames than this are one movement.
    pub merge_gap: usize,
    /// A movement changes the signal by at least this share of its range.
    pub min_change_ranges: f32,
    /// A transition lasts at least this many frames.
    pub min_transition_frames: usize,
    /// The flat leading part stays within this share of the movement's change of its value at the
    /// onset (it starts at the earliest such frame after the previous settle point).
    pub flat_tolerance: f32,
    /// Segments whose normalised values leave -overshoot..1+overshoot are not clean transitions
    /// (an excursion, or a second movement folded in) and are dropped.
    pub max_overshoot: f32,
}

impl Default for SegmentConfig {
    fn default() -> Self {
        SegmentConfig {
            frame_rate: 30.0,
            smoothing_frames: 5,
            speed_ranges_per_second: 1.0,
            merge_gap: 3,
            min_change_ranges: 0.1,
            min_transition_frames: 2,
            flat_tolerance: 0.1,
            max_overshoot: 0.25,
        }
    }
}

/// One segment of a scalar signal: a flat leading part `start..onset` (it begins after the previous
/// settle point), then the transition `onset..=end` (frame indices into the signal).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// The previous settle point (or the first frame).
    pub start: usize,
    /// The first frame of the quick movement.
    pub onset: usize,
    /// The settle point, where the movement ends.
    pub end: usize,
}

impl Segment {
    /// Frames of the flat leading part.
    pub fn lead_frames(&self) -> usize {
        self.onset - self.start
    }

    /// Frames of the transition itself.
    pub fn transition_frames(&self) -> usize {
        self.end - self.onset
    }
}

fn percentile(values: &[f32], q: f32) -> f32 {
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    v[((v.len() - 1) as f32 * q).round() as usize]
}

/// Cuts a scalar signal where it changes abruptly (see [`SegmentConfig`]).
pub fn segment_transitions(signal: &[f32], config: &SegmentConfig) -> Vec<Segment> {
    let n = signal.len();
    if n < 3 {
        return Vec::new();
    }
    let range = percentile(signal, 0.98) - percentile(signal, 0.02);
    if range <= 0.0 {
        return Vec::new();
    }
    let mut raw = vec![0.0f32; n];
    for t in 1..n - 1 {
        raw[t] = (signal[t + 1] - signal[t - 1]).abs() / 2.0;
    }
    let width = config.smoothing_frames.max(1);
    let half = width / 2;
    let speed: Vec<f32> = (0..n)
        .map(|t| raw[t.saturating_sub(half)..(t + width - half).min(n)].iter().sum::<f32>() / width as f32)
        .collect();
    let threshold = config.speed_ranges_per_second * range / config.frame_rate as f32;
    let runs = super::protocol::fast_runs(&speed, threshold, config.merge_gap);
    let mut segments = Vec::new();
    let mut previous_settle = 0;
    for (onset, run_end) in runs {
        let end = run_end.min(n - 1);
        let onset = onset.max(previous_settle);
        let change = signal[end] - signal[onset];
        if change.abs() < config.min_change_ranges * range || end.saturating_sub(onset) < config.min_transition_frames {
            continue;
        }
        // The flat leading part: back from the onset while the signal stays near its onset value.
        let tolerance = config.flat_tolerance * change.abs();
        let mut start = onset;
        while start > previous_settle && (signal[start - 1] - signal[onset]).abs() <= tolerance {
            start -= 1;
        }
        let segment = Segment { start, onset, end };
        // Settle here whether or not the segment is kept: the next lead starts after this movement.
        previous_settle = end;
        let clean = normalise_segment(signal, &segment).is_some_and(|u| {
            u.iter().all(|x| (-config.max_overshoot..=1.0 + config.max_overshoot).contains(x))
        });
        if clean {
            segments.push(segment);
        }
    }
    segments
}

/// The segment of a signal normalised to run from 0 (at `start`) to 1 (at `end`); `None` when the
/// signal does not change over it.
pub fn normalise_segment(signal: &[f32], segment: &Segment) -> Option<Vec<f32>> {
    let (a, b) = (signal[segment.start], signal[segment.end]);
    let span = b - a;
    if span.abs() < f32::EPSILON * a.abs().max(1.0) * 16.0 {
        return None;
    }
    Some(signal[segment.start..=segment.end].iter().map(|x| (x - a) / span).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step_signal() -> Vec<f32> {
        // hold at 0 for 40 frames, rise to 2 over 6 frames, hold for 40 frames
        let mut s = vec![0.0; 40];
        s.extend((1..=6).map(|i| 2.0 * i as f32 / 6.0));
        s.extend(std::iter::repeat_n(2.0, 40));
        s
    }

    #[test]
    fn a_step_between_two_holds_is_segmented_at_the_step() {
        let signal = step_signal();
        let segments = segment_transitions(&signal, &SegmentConfig::default());
        assert_eq!(segments.len(), 1, "{segments:?}");
        let s = segments[0];
        assert_eq!(s.start, 0, "the whole hold before the step is the flat lead");
        assert!((36..=40).contains(&s.onset), "onset {s:?}");
        assert!((46..=50).contains(&s.end), "end {s:?}");
    }

    #[test]
    fn a_segment_is_normalised_to_run_from_zero_to_one() {
        let signal: Vec<f32> = step_signal().iter().map(|x| 3.0 - 0.5 * x).collect(); // falling, offset
        let s = segment_transitions(&signal, &SegmentConfig::default())[0];
        let curve = normalise_segment(&signal, &s).unwrap();
        assert!(curve[0].abs() < 1e-6);
        assert!((curve.last().unwrap() - 1.0).abs() < 1e-6);
        assert!(curve.iter().all(|u| (-1e-6..=1.0 + 1e-6).contains(u)));
        assert_eq!(curve.len(), s.end - s.start + 1);
    }

    #[test]
    fn an_excursion_is_not_a_clean_transition() {
        // up by 2 then back down to 0.5 within one movement run: the normalised curve overshoots
        let mut s = vec![0.0; 40];
        s.extend([0.7, 1.4, 2.0, 1.5, 1.0, 0.5]);
        s.extend(std::iter::repeat_n(0.5, 40));
        let segments = segment_transitions(&s, &SegmentConfig::default());
        assert!(segments.is_empty(), "{segments:?}");
    }

    #[test]
    fn flat_signal_has_no_segments() {
        assert!(segment_transitions(&[1.0; 100], &SegmentConfig::default()).is_empty());
    }

    #[test]
    fn distances_and_region_means() {
        // two 1-D markers: 0 moves 0 -> 3, 1 moves 0 -> -1
        let markers = MarkerTrajectories {
            names: vec!["a".into(), "b".into()],
            times: vec![0.0, 1.0],
            dims: 1,
            positions: vec![0.0, 0.0, 3.0, -1.0],
        };
        let info = transition_information(&markers, &[0], &[1], 0).unwrap();
        assert_eq!(info.distances[0], vec![0.0, 3.0]);
        assert_eq!(info.lower, vec![0.0, 1.0]);
        assert_eq!(info.whole, vec![0.0, 2.0]);
        assert!(transition_information(&markers, &[0], &[5], 0).is_err());
    }

    #[test]
    fn neutral_is_the_most_relaxed_still_frame() {
        let mut weights = Vec::new();
        for i in 0..60 {
            let x = if (20..40).contains(&i) { 0.05 } else { 0.5 };
            weights.push(x);
        }
        let cap = WeightCapture {
            channel_names: vec!["MouthSmileLeft".into()],
            times: (0..60).map(|i| i as f64 / 30.0).collect(),
            weights,
            valid: vec![true; 60],
        };
        let n = detect_neutral_frame(&cap, &[0]).unwrap();
        assert!((22..38).contains(&n), "{n}");
    }
}
