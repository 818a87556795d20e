//! Gaze (eye motion) core, free of ECS types: plain eye tracks in, saccade events and a learned
//! statistical gaze model out, plus the two references it is scored against.
//!
//! What this module owns:
//! - [`EyeTrack`]: eye-in-head angles of both eyes per frame (plus blink and look weights), built
//!   from plain slices ([`EyeTrack::from_channels`] takes the columns of a capture by name).
//! - `detect`: velocity-threshold saccade detection ([`detect::DetectorParams`], default onset
//!   threshold 60 deg/s on the cyclopean eye), fixations and inter-saccade intervals.
//! - `model`: the learned [`model::GazeModel`] (empirical or log-normal distributions of
//!   fixation duration and amplitude, direction histogram with a pull toward the learned fixation
//!   positions, main sequence, fixation drift, vergence, blink coincidence, eye-in-head limits,
//!   angle → ARKit look-weight fit) and its per-frame stepper [`model::GazeGenerator`].
//! - `eyes_alive`: the statistical model of Lee, Badler & Badler, *Eyes Alive* (2002), the
//!   anchor to beat; `random`: a uniform random-interval baseline.
//! - `stats`: two-sample Kolmogorov-Smirnov distance and small fitting helpers.
//! - `bench` (feature `training`): leave-one-take-out scoring shared by the `gaze_benchmark`
//!   example and the data tests.
//! - `look_at`: eye direction maths (head-frame direction ↔ yaw/pitch, per-eye vergence,
//!   smooth clamping to the learned [`model::EyeLimits`]) and the look-at stepper
//!   [`look_at::LookAtGaze`] (saccade to a point or face, pursuit, fixation drift, face
//!   scanning, head turn with speed and acceleration limits and the vestibulo-ocular reflex).
//! - `arkit`: [`arkit::ArkitLookMap`], eye angles → the eight ARKit `EyeLook*` weights,
//!   learned from the takes (the default holds the map learned from the four shared takes).
//!
//! Units: capture eye angles (Live Link Face `LeftEyeYaw` ...) are **radians** (ranges about
//! ±0.6 rad ≈ ±35°), and [`EyeTrack`] / [`EyeAngles`] keep them in radians with the capture's
//! signs: pitch > 0 looks down; yaw > 0 turns toward the subject's (character's) right, so
//! yaw < 0 goes with `EyeLookOutLeft` / `EyeLookInRight` (re-checked on the shared takes:
//! `LeftEyeYaw` correlates +0.6..0.8 with `EyeLookInLeft`, `RightEyeYaw` −0.8..−0.99 with
//! `EyeLookInRight`, pitch +0.8..0.94 with `EyeLookDown*`). In the glTF head frame of
//! `look_at` (+Z forward, +Y up, +X the character's left) yaw > 0 is toward −X. Every
//! statistic (amplitude, velocity, threshold) is in degrees and seconds.
//!
//! May import `face`, `rig` (the ARKit look targets' learned gains) and `rng`; the Bevy side,
//! `auto_gaze`, also `runtime`, whose layer it writes.

pub(crate) mod arkit;
#[cfg(feature = "bevy")]
pub(crate) mod auto_gaze;
#[cfg(feature = "training")]
pub mod bench;
pub(crate) mod detect;
pub(crate) mod eyes_alive;
pub(crate) mod look_at;
pub(crate) mod model;
pub(crate) mod random;
pub(crate) mod stats;

#[cfg(feature = "bevy")]
pub use auto_gaze::{AutoGaze, AutoGazePlugin, CutsceneLookAt, GazeJoints, LookAt, drive_gaze, find_gaze_joints, turn_gaze_joints};
pub use arkit::{ArkitLookMap, LOOK_WEIGHTS};
pub use detect::{DetectorParams, GazeEvents, Saccade, detect_or_empty, detect_saccades, segments};
pub use eyes_alive::{EyesAliveGenerator, EyesAliveParams};
pub use look_at::{HeadParams, LookAtGaze, LookAtParams, LookOutput, LookTarget, dir_from_yaw_pitch, fast_atan2, rotate_by, soft_clamp, soft_clamp_eyes, unrotate_by, vergence_angles, yaw_pitch_from_dir};
pub use model::{learn, BlinkCoincidence, Drift, EyeLimits, Family, GazeGenerator, GazeModel, LearnOptions, LookWeightFit, MainSequence, ModeStats, PositionMap, Vergence};
pub use random::{RandomGazeGenerator, RandomGazeParams};
pub use stats::{Distribution, ks_distance, mean_sd, percentile};



use std::sync::{Arc, OnceLock};

use serde::{Deserialize, Serialize};

use crate::rig::LOOK_WEIGHT_NAMES;

/// The gaze model shipped with the crate, learned from the shared Live Link Face takes by
/// `gaze_benchmark --write-model` (statistics only; see `assets/gaze/ATTRIBUTION.md`). One
/// shared `Arc` for every character.
pub fn bundled_model() -> Arc<model::GazeModel> {
    static BUNDLED: OnceLock<Arc<model::GazeModel>> = OnceLock::new();
    BUNDLED
        .get_or_init(|| {
            const TEXT: &str = include_str!("../../assets/gaze/default.gaze.ron");
            // A test parses the shipped text; a broken asset here is a packaging bug.
            Arc::new(ron::from_str(TEXT).unwrap_or_else(|e| panic!("the bundled gaze model is broken: {e}")))
        })
        .clone()
}

/// Degrees per radian.
pub const DEG: f32 = 180.0 / std::f32::consts::PI;

/// Fewest frames a track must have to be analysed (below this no saccade statistics exist).
pub const MIN_FRAMES: usize = 10;

/// Everything that can go wrong in the gaze core; nothing here panics on bad input.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum GazeError {
    /// The track has fewer frames than the operation needs.
    TooFewFrames {
        /// Frames given.
        frames: usize,
        /// Frames needed.
        needed: usize,
    },
    /// Two per-frame arrays disagree in length.
    LengthMismatch {
        /// Which array.
        field: &'static str,
        /// Length expected (the number of frames).
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// A NaN or infinity where a number is needed (only valid frames are checked for angles).
    NonFinite {
        /// Which array.
        field: &'static str,
        /// First offending frame (or sample index).
        index: usize,
    },
    /// Frame times do not strictly increase.
    TimeNotIncreasing {
        /// Frame whose time is not after the previous one.
        frame: usize,
    },
    /// A required channel is not among the capture's channel names.
    MissingChannel {
        /// The channel name looked for.
        name: String,
    },
    /// The detector found no saccades at all (threshold too high, or a still track).
    NoSaccades,
    /// Too few saccade events to learn or score a distribution.
    TooFewEvents {
        /// Which distribution.
        what: &'static str,
        /// Events found.
        found: usize,
        /// Events needed.
        needed: usize,
    },
    /// A parameter is out of its range (non-positive rate, empty sample, ...).
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
}

impl std::fmt::Display for GazeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GazeError::TooFewFrames { frames, needed } => {
                write!(f, "eye track has {frames} frames, at least {needed} needed")
            }
            GazeError::LengthMismatch { field, expected, found } => {
                write!(f, "`{field}` has {found} entries, expected {expected} (one per frame)")
            }
            GazeError::NonFinite { field, index } => {
                write!(f, "`{field}` is not finite at index {index}")
            }
            GazeError::TimeNotIncreasing { frame } => {
                write!(f, "frame times do not strictly increase at frame {frame}")
            }
            GazeError::MissingChannel { name } => write!(f, "capture has no channel `{name}`"),
            GazeError::NoSaccades => write!(f, "no saccades detected"),
            GazeError::TooFewEvents { what, found, needed } => {
                write!(f, "only {found} {what} events, at least {needed} needed")
            }
            GazeError::InvalidParameter { name, reason } => {
                write!(f, "invalid parameter `{name}`: {reason}")
            }
        }
    }
}

impl std::error::Error for GazeError {}

/// Conversational mode driving the gaze statistics (Eyes Alive distinguishes talking and
/// listening; idle is what a character does with nobody to talk to).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GazeMode {
    /// The character is speaking.
    Talking,
    /// The character is listening to someone.
    Listening,
    /// No conversation.
    #[default]
    Idle,
}

impl GazeMode {
    /// Index into per-mode tables (talking, listening, idle).
    pub fn index(self) -> usize {
        match self {
            GazeMode::Talking => 0,
            GazeMode::Listening => 1,
            GazeMode::Idle => 2,
        }
    }
}

/// Eye-in-head motion of both eyes, one entry per frame; the core's only input format.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EyeTrack {
    /// Frame times in seconds, strictly increasing.
    pub times: Vec<f64>,
    /// Left eye `[yaw, pitch]` in radians (capture signs, pitch > 0 looks down).
    pub left: Vec<[f32; 2]>,
    /// Right eye `[yaw, pitch]` in radians.
    pub right: Vec<[f32; 2]>,
    /// `[EyeBlinkLeft, EyeBlinkRight]` weights in 0..1 (zeros when the source has none).
    pub blink: Vec<[f32; 2]>,
    /// The eight ARKit look weights in [`LOOK_WEIGHT_NAMES`] order, when the source has them.
    pub look_weights: Option<Vec<[f32; 8]>>,
    /// `false` on tracking losses: such frames are never used, and no saccade spans them.
    pub valid: Vec<bool>,
    /// Conversational mode per frame, when known (see [`infer_modes_from_jaw`]).
    pub modes: Option<Vec<GazeMode>>,
}

/// Window (seconds, centred) and jaw-open range above which a frame counts as talking in
/// [`infer_modes_from_jaw`]; fixed a priori (speech moves the jaw by >0.1 within a second,
/// a listening face rarely does), not tuned on the benchmark.
pub const TALK_WINDOW_S: f64 = 1.0;
/// See [`TALK_WINDOW_S`].
pub const TALK_JAW_RANGE: f32 = 0.1;

/// Labels each frame talking when `JawOpen` moves by more than [`TALK_JAW_RANGE`] within a
/// centred [`TALK_WINDOW_S`] window, listening otherwise: a stand-in for a voice-activity track
/// when the capture has no audio. Invalid frames do not count.
pub fn infer_modes_from_jaw(times: &[f64], jaw_open: &[f32], valid: &[bool]) -> Vec<GazeMode> {
    let n = times.len().min(jaw_open.len()).min(valid.len());
    let mut out = vec![GazeMode::Listening; n];
    let (mut lo, mut hi) = (0usize, 0usize);
    for i in 0..n {
        // Two pointers keep the window [lo, hi) around frame i; O(n * window) min/max is fine
        // at capture sizes and keeps this simple.
        while lo < i && times[i] - times[lo] > TALK_WINDOW_S / 2.0 {
            lo += 1;
        }
        while hi < n && times[hi] - times[i] <= TALK_WINDOW_S / 2.0 {
            hi += 1;
        }
        let (mut mn, mut mx) = (f32::INFINITY, f32::NEG_INFINITY);
        for k in lo..hi {
            if valid[k] && jaw_open[k].is_finite() {
                mn = mn.min(jaw_open[k]);
                mx = mx.max(jaw_open[k]);
            }
        }
        if mx - mn > TALK_JAW_RANGE {
            out[i] = GazeMode::Talking;
        }
    }
    out
}

impl EyeTrack {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when the track has no frames.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// Checks lengths, time order and finiteness (angles only on valid frames, because capture
    /// readers may leave tracking losses unfilled).
    pub fn validate(&self) -> Result<(), GazeError> {
        let n = self.times.len();
        if n < MIN_FRAMES {
            return Err(GazeError::TooFewFrames { frames: n, needed: MIN_FRAMES });
        }
        let check = |field: &'static str, found: usize| {
            if found == n { Ok(()) } else { Err(GazeError::LengthMismatch { field, expected: n, found }) }
        };
        check("left", self.left.len())?;
        check("right", self.right.len())?;
        check("blink", self.blink.len())?;
        check("valid", self.valid.len())?;
        if let Some(w) = &self.look_weights {
            check("look_weights", w.len())?;
        }
        if let Some(m) = &self.modes {
            check("modes", m.len())?;
        }
        for (i, t) in self.times.iter().enumerate() {
            if !t.is_finite() {
                return Err(GazeError::NonFinite { field: "times", index: i });
            }
            if i > 0 && *t <= self.times[i - 1] {
                return Err(GazeError::TimeNotIncreasing { frame: i });
            }
        }
        for i in 0..n {
            if !self.valid[i] {
                continue;
            }
            if !self.left[i].iter().all(|v| v.is_finite()) {
                return Err(GazeError::NonFinite { field: "left", index: i });
            }
            if !self.right[i].iter().all(|v| v.is_finite()) {
                return Err(GazeError::NonFinite { field: "right", index: i });
            }
        }
        Ok(())
    }

    /// Median frame period in seconds (robust to dropped frames); `None` below two frames.
    pub fn frame_period(&self) -> Option<f64> {
        if self.times.len() < 2 {
            return None;
        }
        let mut d: Vec<f64> = self.times.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        Some(d[d.len() / 2])
    }

    /// Duration from first to last frame in seconds (0 when empty).
    pub fn duration(&self) -> f64 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Builds a track from a capture's columns picked by name: `LeftEyeYaw`, `LeftEyePitch`,
    /// `RightEyeYaw`, `RightEyePitch` are required; `EyeBlinkLeft/Right` (zeros when absent),
    /// the eight look weights (all or none) and `JawOpen` (for [`infer_modes_from_jaw`]) are
    /// optional. `weights` is row-major, `channel_names.len()` values per frame, as in the
    /// crate's `WeightCapture`.
    pub fn from_channels(
        channel_names: &[String],
        times: &[f64],
        weights: &[f32],
        valid: &[bool],
    ) -> Result<EyeTrack, GazeError> {
        let c = channel_names.len();
        let n = times.len();
        if c == 0 {
            return Err(GazeError::MissingChannel { name: "LeftEyeYaw".into() });
        }
        if weights.len() != n * c {
            return Err(GazeError::LengthMismatch { field: "weights", expected: n * c, found: weights.len() });
        }
        if valid.len() != n {
            return Err(GazeError::LengthMismatch { field: "valid", expected: n, found: valid.len() });
        }
        let find = |name: &str| channel_names.iter().position(|s| s == name);
        let need = |name: &str| find(name).ok_or_else(|| GazeError::MissingChannel { name: name.into() });
        let (ly, lp, ry, rp) =
            (need("LeftEyeYaw")?, need("LeftEyePitch")?, need("RightEyeYaw")?, need("RightEyePitch")?);
        let (bl, br) = (find("EyeBlinkLeft"), find("EyeBlinkRight"));
        let look: Option<Vec<usize>> = LOOK_WEIGHT_NAMES.iter().map(|n| find(n)).collect();
        let at = |row: usize, col: usize| weights[row * c + col];
        let mut track = EyeTrack {
            times: times.to_vec(),
            left: (0..n).map(|i| [at(i, ly), at(i, lp)]).collect(),
            right: (0..n).map(|i| [at(i, ry), at(i, rp)]).collect(),
            blink: (0..n)
                .map(|i| [bl.map_or(0.0, |k| at(i, k)), br.map_or(0.0, |k| at(i, k))])
                .collect(),
            look_weights: look.map(|cols| {
                (0..n)
                    .map(|i| {
                        let mut w = [0.0; 8];
                        for (k, &col) in cols.iter().enumerate() {
                            w[k] = at(i, col);
                        }
                        w
                    })
                    .collect()
            }),
            valid: valid.to_vec(),
            modes: None,
        };
        if let Some(j) = find("JawOpen") {
            let jaw: Vec<f32> = (0..n).map(|i| at(i, j)).collect();
            track.modes = Some(infer_modes_from_jaw(times, &jaw, valid));
        }
        track.validate()?;
        Ok(track)
    }

    /// Cyclopean (mean of both eyes) `[yaw, pitch]` of frame `i` in degrees.
    pub fn cyclopean_deg(&self, i: usize) -> [f32; 2] {
        [
            0.5 * (self.left[i][0] + self.right[i][0]) * DEG,
            0.5 * (self.left[i][1] + self.right[i][1]) * DEG,
        ]
    }
}

/// One frame of generated gaze.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EyeAngles {
    /// Left eye `[yaw, pitch]`, radians, capture signs.
    pub left: [f32; 2],
    /// Right eye `[yaw, pitch]`, radians.
    pub right: [f32; 2],
    /// Amplitude in degrees of a saccade that started during this step (0 when none), so a
    /// runtime blink model can react to large saccades.
    pub saccade_onset_deg: f32,
    /// True when the generator suggests a blink with the saccade that started this step
    /// (drawn from the learned blink coincidence; the references never suggest one).
    pub blink_cue: bool,
}

/// A per-frame gaze stepper: O(1) and allocation-free per step.
pub trait GazeSource {
    /// Switches the conversational mode; takes effect from the next fixation.
    fn set_mode(&mut self, mode: GazeMode);
    /// Advances by `dt` seconds (non-finite or negative `dt` counts as 0) and returns the eyes.
    fn step(&mut self, dt: f32) -> EyeAngles;
}

/// Runs `source` at the given frame times (the first frame is at `times[0]`, the source is stepped
/// by the frame differences), copying `valid` (all valid when `None`) and switching modes per
/// frame when `modes` is given, so a generated track can be put through the detector exactly like
/// a real take.
pub fn generate_track<G: GazeSource + ?Sized>(
    source: &mut G,
    times: &[f64],
    valid: Option<&[bool]>,
    modes: Option<&[GazeMode]>,
) -> EyeTrack {
    let n = times.len();
    let mut track = EyeTrack {
        times: times.to_vec(),
        left: Vec::with_capacity(n),
        right: Vec::with_capacity(n),
        blink: Vec::with_capacity(n),
        look_weights: None,
        valid: match valid {
            Some(v) if v.len() == n => v.to_vec(),
            _ => vec![true; n],
        },
        modes: modes.filter(|m| m.len() == n).map(<[GazeMode]>::to_vec),
    };
    let mut prev = times.first().copied().unwrap_or(0.0);
    for (i, &t) in times.iter().enumerate() {
        if let Some(m) = modes.and_then(|m| m.get(i)) {
            source.set_mode(*m);
        }
        let a = source.step((t - prev) as f32);
        prev = t;
        track.left.push(a.left);
        track.right.push(a.right);
        track.blink.push(if a.blink_cue { [1.0, 1.0] } else { [0.0, 0.0] });
    }
    track
}

/// Convenience: `frames` frames at `fps` (times from 0) in one mode.
pub fn generate_track_at_rate<G: GazeSource + ?Sized>(
    source: &mut G,
    fps: f64,
    frames: usize,
    mode: GazeMode,
) -> Result<EyeTrack, GazeError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(GazeError::InvalidParameter { name: "fps", reason: "must be finite and positive" });
    }
    source.set_mode(mode);
    let times: Vec<f64> = (0..frames).map(|i| i as f64 / fps).collect();
    Ok(generate_track(source, &times, None, None))
}

/// Minimum-jerk position profile 0..1 for normalised time `s` in 0..1: the smooth bell-shaped
/// velocity every generator here uses for saccades, so the references differ from the learned
/// model only in their statistics.
#[inline]
pub fn min_jerk(s: f32) -> f32 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

/// Where a saccade from `from` to `to` is after `progress` (`0..1` of its duration), on the
/// minimum-jerk profile; the one interpolation every generator here shares.
#[inline]
pub fn saccade_position(from: [f32; 2], to: [f32; 2], progress: f32) -> [f32; 2] {
    let s = min_jerk(progress);
    [from[0] + (to[0] - from[0]) * s, from[1] + (to[1] - from[1]) * s]
}

/// A box of cyclopean eye-in-head positions in degrees, `[yaw, pitch]` lower and upper corners.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GazeBox {
    /// Lower corner `[yaw, pitch]`, degrees.
    pub lo: [f32; 2],
    /// Upper corner `[yaw, pitch]`, degrees.
    pub hi: [f32; 2],
}

impl GazeBox {
    /// Clamps a position into the box.
    #[inline]
    pub fn clamp(&self, p: [f32; 2]) -> [f32; 2] {
        [p[0].clamp(self.lo[0], self.hi[0]), p[1].clamp(self.lo[1], self.hi[1])]
    }

    /// True when the position is inside (inclusive).
    pub fn contains(&self, p: [f32; 2]) -> bool {
        (self.lo[0]..=self.hi[0]).contains(&p[0]) && (self.lo[1]..=self.hi[1]).contains(&p[1])
    }

    /// Centre of the box.
    pub fn centre(&self) -> [f32; 2] {
        [0.5 * (self.lo[0] + self.hi[0]), 0.5 * (self.lo[1] + self.hi[1])]
    }
}

impl Default for GazeBox {
    /// ±25° yaw, ±15° pitch: a generic comfortable eye-in-head range.
    fn default() -> Self {
        GazeBox { lo: [-25.0, -15.0], hi: [25.0, 15.0] }
    }
}

/// Turns a cyclopean position (degrees) and a vergence (right yaw minus left yaw, degrees) into
/// per-eye angles in radians, both eyes sharing the pitch (the capture's two pitches are equal).
#[inline]
pub fn eyes_from_cyclopean(pos_deg: [f32; 2], vergence_deg: f32) -> ([f32; 2], [f32; 2]) {
    let (y, p, h) = (pos_deg[0] / DEG, pos_deg[1] / DEG, 0.5 * vergence_deg / DEG);
    ([y - h, p], [y + h, p])
}

#[cfg(test)]
mod tests;
