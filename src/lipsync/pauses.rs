//! Pauses heard by a voice-activity detector: [`PauseDetector`] marks 10 ms frames that belong
//! to a pause of at least [`MIN_PAUSE_FRAMES`], and the analysis shows rest there.
//!
//! Why a second opinion on silence: the acoustic model was trained on synthetic speech, whose
//! pauses are digital silence. Real pauses hold breaths, room noise and coughs, which it hears as
//! speech and leaves the mouth open through (on a real hoarse speaker half of the long pauses
//! were open). WebRTC's detector (the `webrtc-vad` crate, Google's GMM detector from WebRTC
//! through libfvad) models speech and noise spectra from real recordings; Rhubarb Lip Sync uses
//! the same detector for the same reason.
//!
//! The detector is level dependent (a quiet recording's speech reads as noise), so its input is
//! brought to a fixed speech level first by a causal gain that tracks the loud frames.
//!
//! A frame is decided with the look-ahead the model already has ([`super::model::LOOKAHEAD_FRAMES`]),
//! so live and offline analysis stay equal and no latency is added: frame `i` is a pause when
//! it is not speech and the run of non-speech frames through it, counted from the run's start
//! up to frame `i + lookahead`, is at least [`MIN_PAUSE_FRAMES`] long. The first frames of a
//! long pause therefore keep the model's shape and the rest of it closes.
//!
//! May import `samples` and `features` (the frame size).

use std::collections::VecDeque;

use webrtc_vad::{SampleRate, Vad, VadMode};

use super::features::HOP;
use super::samples::clean_sample;

/// Shortest pause shown as rest, in 10 ms frames (chosen on a real hoarse speaker's recordings
/// and synthetic speech, see README, Benchmarks).
pub const MIN_PAUSE_FRAMES: usize = 15;
/// Frames before the voice resumes that are never rest (40 ms, within the model's look-ahead).
pub const ONSET_FRAMES: usize = 4;
/// Speech level the detector's input is brought to, dBFS (of the loud-frame tracker below).
const TARGET_LEVEL_DB: f32 = -15.0;
/// Gain limits, dB: never more than this (noise-only input stays noise), nor less.
const MAX_GAIN_DB: f32 = 40.0;
const MIN_GAIN_DB: f32 = -20.0;
/// Loud-frame tracker: rises by this share of the gap toward a louder frame, falls by
/// [`LEVEL_DECAY_DB`] per frame (0.5 dB/s) otherwise.
const LEVEL_ATTACK: f32 = 0.3;
const LEVEL_DECAY_DB: f32 = 0.005;

/// libfvad's detector instance.
struct Detector(Vad);

// SAFETY: `Vad` holds a pointer to a heap block that libfvad allocates for this instance alone
// and frees in `Drop`; the C code keeps no global or thread-local state and every call that
// touches the block takes `&mut self`, so moving it to another thread or sharing `&Detector`
// (through which nothing can be called) is sound.
unsafe impl Send for Detector {}
unsafe impl Sync for Detector {}

impl Detector {
    fn new() -> Detector {
        Detector(Vad::new_with_rate_and_mode(SampleRate::Rate16kHz, VadMode::Quality))
    }
}

/// Voice-activity decisions per 10 ms frame of 16 kHz audio, and the pause rule over them.
pub struct PauseDetector {
    detector: Detector,
    /// The loud-frame level, dBFS (`None` before the first frame).
    level_db: Option<f32>,
    /// Samples of the frame not yet complete.
    pending: Vec<f32>,
    frame: [i16; HOP],
    /// Per decided frame from `base`: the length of the non-speech run ending there (0 = speech).
    runs: VecDeque<u32>,
    base: usize,
    /// The run length of the last decided frame (kept when `runs` has been emptied).
    last_run: u32,
    decided: usize,
}

impl Default for PauseDetector {
    fn default() -> Self {
        PauseDetector::new()
    }
}

impl PauseDetector {
    /// A detector at the start of a stream.
    pub fn new() -> PauseDetector {
        PauseDetector {
            detector: Detector::new(),
            level_db: None,
            pending: Vec::with_capacity(HOP),
            frame: [0; HOP],
            runs: VecDeque::with_capacity(64),
            base: 0,
            last_run: 0,
            decided: 0,
        }
    }

    /// Forgets all input.
    pub fn reset(&mut self) {
        self.detector = Detector::new();
        self.level_db = None;
        self.pending.clear();
        self.runs.clear();
        self.base = 0;
        self.last_run = 0;
        self.decided = 0;
    }

    /// Feeds 16 kHz samples (cleaned as the front end cleans them) and decides every completed
    /// frame.
    pub fn push(&mut self, samples: &[f32]) {
        let mut non_finite = 0;
        for &s in samples {
            self.pending.push(clean_sample(s, &mut non_finite));
            if self.pending.len() == HOP {
                self.decide_pending();
            }
        }
    }

    /// Ends the stream: the last partial frame is zero-padded, so that frames are decided for
    /// `ceil(samples / HOP)` frames, as the front end emits.
    pub fn finish(&mut self) {
        if !self.pending.is_empty() {
            self.pending.resize(HOP, 0.0);
            self.decide_pending();
        }
    }

    /// Frames decided so far.
    #[cfg(test)]
    pub fn frames_decided(&self) -> usize {
        self.decided
    }

    fn decide_pending(&mut self) {
        let power = self.pending.iter().map(|s| s * s).sum::<f32>() / HOP as f32;
        let db = 10.0 * (power + 1e-12).log10();
        let level = match self.level_db {
            None => db,
            Some(l) if db > l => l + LEVEL_ATTACK * (db - l),
            Some(l) => l - LEVEL_DECAY_DB,
        };
        self.level_db = Some(level);
        let gain = 10f32.powf((TARGET_LEVEL_DB - level).clamp(MIN_GAIN_DB, MAX_GAIN_DB) / 20.0);
        for (out, s) in self.frame.iter_mut().zip(&self.pending) {
            *out = (s * gain * 32767.0).clamp(-32768.0, 32767.0) as i16;
        }
        self.pending.clear();
        // a 160-sample frame at 16 kHz is always a valid length; treat a refusal as speech
        // (the safe side: the model's shape is kept)
        let speech = self.detector.0.is_voice_segment(&self.frame).unwrap_or(true);
        self.last_run = if speech { 0 } else { self.last_run + 1 };
        self.runs.push_back(self.last_run);
        self.decided += 1;
    }

    /// Whether frame `i` is inside a pause, seeing decisions up to frame `i + lookahead` (or to
    /// the last decided frame when `at_end`). Frames before `i` are forgotten: call in order.
    pub fn is_pause(&mut self, i: usize, lookahead: usize, at_end: bool) -> bool {
        while self.base < i && !self.runs.is_empty() {
            self.runs.pop_front();
            self.base += 1;
        }
        let Some(&before) = i.checked_sub(self.base).and_then(|k| self.runs.get(k)) else { return false };
        if before == 0 {
            return false;
        }
        let final_frame = self.decided.saturating_sub(1);
        let last = if at_end { final_frame } else { (i + lookahead).min(final_frame) };
        let mut ahead = 0;
        for j in i + 1..=last {
            if self.runs[j - self.base] == 0 {
                break;
            }
            ahead += 1;
        }
        // the lips open before the voice does (and the detector hears an onset late): the last
        // frames before speech resumes keep the model's shape
        let clear_of_onset = ahead >= ONSET_FRAMES || (at_end && i + ahead == final_frame);
        clear_of_onset && before as usize + ahead >= MIN_PAUSE_FRAMES
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(seconds: f32, amplitude: f32, seed: u32) -> Vec<f32> {
        let mut state = seed.max(1);
        (0..(seconds * 16000.0) as usize)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state as f32 / u32::MAX as f32 * 2.0 - 1.0) * amplitude
            })
            .collect()
    }

    fn pauses(samples: &[f32], chunk: usize) -> Vec<bool> {
        let mut d = PauseDetector::new();
        for c in samples.chunks(chunk) {
            d.push(c);
        }
        d.finish();
        (0..d.frames_decided()).map(|i| d.is_pause(i, 7, true)).collect()
    }

    #[test]
    fn silence_is_a_pause_and_short_runs_are_not() {
        let p = pauses(&vec![0.0; 16000], 1000);
        assert_eq!(p.len(), 100);
        assert!(p.iter().all(|&x| x), "a second of silence is one pause");
        // under MIN_PAUSE_FRAMES of silence is no pause
        let p = pauses(&vec![0.0; HOP * (MIN_PAUSE_FRAMES - 1)], 1000);
        assert!(p.iter().all(|&x| !x));
    }

    #[test]
    fn frames_count_like_the_front_end_and_chunking_does_not_matter() {
        let mut signal = noise(0.5, 0.3, 7);
        signal.extend(vec![0.0; 8000 + 37]);
        let a = pauses(&signal, 160);
        let b = pauses(&signal, 1234);
        assert_eq!(a, b);
        assert_eq!(a.len(), signal.len().div_ceil(HOP));
        assert!(a[a.len() - 10], "the trailing silence is a pause");
    }

    #[test]
    fn the_rule_sees_only_its_lookahead_and_spares_the_onset() {
        // a run of MIN_PAUSE_FRAMES frames at the end: with full sight every frame of it is a
        // pause; with a look-ahead of 7 its first frames are not
        let mut d = PauseDetector::new();
        d.push(&vec![0.0; HOP * MIN_PAUSE_FRAMES]);
        d.finish();
        assert!(d.is_pause(0, 7, true));
        let mut d = PauseDetector::new();
        d.push(&vec![0.0; HOP * MIN_PAUSE_FRAMES]);
        d.finish();
        assert!(!d.is_pause(0, 7, false));
        assert!(d.is_pause(MIN_PAUSE_FRAMES - 8, 7, false));
        // silence then a loud tone: the frames just before the tone are not rest
        let mut signal = vec![0.0; HOP * 40];
        signal.extend((0..HOP * 40).map(|n| 0.5 * (n as f32 * 0.06).sin() * (1.0 + 0.5 * (n as f32 * 0.011).sin())));
        let p = pauses(&signal, 512);
        let onset = p.iter().rposition(|&x| x).expect("the silence is a pause") + 1;
        assert!(onset <= 40 - ONSET_FRAMES, "rest ends {ONSET_FRAMES} frames before the tone at 40, not at {onset}");
        assert!(p[..20].iter().all(|&x| x));
    }
}
