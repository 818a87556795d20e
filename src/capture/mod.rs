//! Facial capture: readers, repair, resampling, and the paper's "transition information".
//!
//! This module owns everything between a capture file and the data the interpolators learn from:
//!
//! - readers for Live Link Face CSV (`livelinkface`), optical marker CSV/TRC (`markers`) and the
//!   morph-weight animations of any glTF file (`gltf_anim`), all returning [`WeightCapture`] or
//!   [`markers::MarkerCapture`] with tracking losses marked and repaired (see [`WeightCapture::repair_gaps`]);
//! - resampling any capture rate to the animation rate ([`resample`]);
//! - virtual markers: landmark vertices of a character mesh moved by captured weights
//!   (`virtual_markers`), so that the paper's marker computation runs on blendshape capture;
//! - transition information (per-marker distance from neutral, region means, w(t)), neutral frame
//!   detection, segmentation and normalisation (`transition`);
//! - building the [`TransitionLibrary`](crate::timeline::TransitionLibrary) (the run-time
//!   asset, which lives with the timeline that reads it) from takes (`library`), and fitting its
//!   progress models (`progress_fit`);
//! - the keyframe-interpolation scoring protocol of the shared benchmark protocol (README, Benchmarks), section 3 (`protocol`) and the
//!   whole leave-one-take-out benchmark built on it (`evaluation`, feature `training`: research code);
//! - blink timing learned from capture (`blink`).
//!
//! Nothing here uses ECS types: it is plain data in, plain data out. Dependencies point one way:
//! this module builds the timeline's data model ([`crate::timeline`]) and never the reverse.
//! May import `rig` and `timeline`.

pub(crate) mod blink;
pub(crate) mod error;
#[cfg(feature = "training")]
pub mod evaluation;
pub(crate) mod gltf_anim;
pub(crate) mod library;
pub(crate) mod livelinkface;
pub(crate) mod markers;
pub(crate) mod progress_fit;
pub(crate) mod protocol;
pub(crate) mod resample;
pub(crate) mod transition;
pub(crate) mod virtual_markers;

pub use error::CaptureError;
pub use blink::MeasuredBlink;
pub use gltf_anim::{MorphAnimation, MorphInterpolation, parse_gltf_morph_animations, read_gltf_morph_animations};
pub use library::{BuildOptions, MarkerSource, TakeContribution, attribution_licence, build_from_live_link_face, build_take, take_transition_info};
pub use livelinkface::{LiveLinkFaceOptions, parse_live_link_face, read_live_link_face};
pub use markers::{MarkerCapture, parse_marker_csv, parse_trc, read_markers};
pub use protocol::{Episode, ErrorSums, IntervalQuery, ObservedInterval, PoseMethod, ProgressMethod, ProtocolConfig, RegionTrack, StraightLine, movement_episodes, score_track, settle_keys};
pub use resample::resample;
pub use transition::{MarkerTrajectories, Segment, SegmentConfig, TransitionInfo, segment_transitions};
pub use virtual_markers::VirtualMarkerRig;

/// A multichannel weight capture (blendshape weights, head angles …), one row per frame.
///
/// Frames whose tracking was lost are kept in place (so time stays aligned) with `valid[i] == false`;
/// their values are filled by [`WeightCapture::repair_gaps`] so every analysis can run on all frames,
/// and error measures skip them.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightCapture {
    /// Channel names, in column order (for Live Link Face: `EyeBlinkLeft`, …, `RightEyeRoll`).
    pub channel_names: Vec<String>,
    /// Time of each frame in seconds from the first frame, strictly increasing.
    pub times: Vec<f64>,
    /// Row-major weights: frame `i` is `weights[i * channels .. (i + 1) * channels]`.
    pub weights: Vec<f32>,
    /// Whether frame `i` holds tracked data (false: tracking lost, values repaired).
    pub valid: Vec<bool>,
}

impl WeightCapture {
    /// Number of channels per frame.
    pub fn channel_count(&self) -> usize {
        self.channel_names.len()
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.times.len()
    }

    /// The weights of frame `i`.
    pub fn frame(&self, i: usize) -> &[f32] {
        let c = self.channel_count();
        &self.weights[i * c..(i + 1) * c]
    }

    /// Column index of a channel by exact name.
    pub fn channel(&self, name: &str) -> Option<usize> {
        self.channel_names.iter().position(|n| n == name)
    }

    /// One channel over all frames.
    pub fn channel_series(&self, channel: usize) -> Vec<f32> {
        let c = self.channel_count();
        (0..self.frame_count()).map(|i| self.weights[i * c + channel]).collect()
    }

    /// Median frame interval turned into a rate (frames per second); robust to dropped frames.
    pub fn nominal_frame_rate(&self) -> f64 {
        let mut dts: Vec<f64> = self.times.windows(2).map(|w| w[1] - w[0]).collect();
        if dts.is_empty() {
            return 0.0;
        }
        dts.sort_by(|a, b| a.total_cmp(b));
        1.0 / dts[dts.len() / 2]
    }

    /// Number of frames marked as tracking losses.
    pub fn lost_frame_count(&self) -> usize {
        self.valid.iter().filter(|v| !**v).count()
    }

    /// The documented repair of tracking losses: every invalid frame gets, per channel, the linear
    /// interpolation (in time) between the nearest valid frames before and after it; invalid frames
    /// before the first or after the last valid frame copy that frame. `valid` is left unchanged
    /// so error measures can still skip the repaired frames. Returns false if no frame is valid.
    pub fn repair_gaps(&mut self) -> bool {
        let n = self.frame_count();
        let c = self.channel_count();
        let Some(first) = self.valid.iter().position(|v| *v) else {
            return false;
        };
        let last = self.valid.iter().rposition(|v| *v).unwrap_or(first);
        for i in 0..first {
            self.weights.copy_within(first * c..(first + 1) * c, i * c);
        }
        for i in last + 1..n {
            self.weights.copy_within(last * c..(last + 1) * c, i * c);
        }
        let mut prev = first;
        let mut i = first + 1;
        while i <= last {
            if self.valid[i] {
                prev = i;
                i += 1;
                continue;
            }
            let next = (i..=last).find(|&j| self.valid[j]).unwrap_or(last);
            let (t0, t1) = (self.times[prev], self.times[next]);
            for j in i..next {
                let s = ((self.times[j] - t0) / (t1 - t0)) as f32;
                for k in 0..c {
                    let a = self.weights[prev * c + k];
                    let b = self.weights[next * c + k];
                    self.weights[j * c + k] = a + s * (b - a);
                }
            }
            i = next;
        }
        true
    }

    /// A copy holding only the named channels' columns (in the order given). Unknown names are
    /// skipped; the result's `channel_names` says which were kept.
    pub fn select_channels(&self, names: &[&str]) -> WeightCapture {
        let idx: Vec<usize> = names.iter().filter_map(|n| self.channel(n)).collect();
        let c = self.channel_count();
        let mut weights = Vec::with_capacity(idx.len() * self.frame_count());
        for i in 0..self.frame_count() {
            weights.extend(idx.iter().map(|&k| self.weights[i * c + k]));
        }
        WeightCapture {
            channel_names: idx.iter().map(|&k| self.channel_names[k].clone()).collect(),
            times: self.times.clone(),
            weights,
            valid: self.valid.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repair_interpolates_between_valid_neighbours_and_holds_edges() {
        let mut cap = WeightCapture {
            channel_names: vec!["a".into()],
            times: vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            weights: vec![9.0, 1.0, 9.0, 9.0, 4.0, 9.0],
            valid: vec![false, true, false, false, true, false],
        };
        assert!(cap.repair_gaps());
        assert_eq!(cap.weights, vec![1.0, 1.0, 2.0, 3.0, 4.0, 4.0]);
        assert_eq!(cap.lost_frame_count(), 4);
    }

    #[test]
    fn repair_reports_all_invalid() {
        let mut cap = WeightCapture {
            channel_names: vec!["a".into()],
            times: vec![0.0, 1.0],
            weights: vec![0.0, 0.0],
            valid: vec![false, false],
        };
        assert!(!cap.repair_gaps());
    }
}
