//! [`LipSyncTrack`]: the analysis of one recording, 10 ms frames of shape weights and jaw
//! openness, readable at any frame rate (default 30 fps) and convertible to mouth cues.

use std::collections::VecDeque;
use std::io::Read;

use crate::face::MouthShape;

use super::audio::{MonoStream, PREALLOCATE_LIMIT};
use super::coded::AudioError;
use super::features::HOP;
use super::align::{AlignParams, AlignmentReport};
use super::transcript::Transcript;
use super::cues::{CueTrack, MouthCue};
use super::features::FRAME_SECONDS;
use super::model::{Analyzer, FrameOutput, ModelParams};

/// Default output rate of [`LipSyncTrack::resampled`] and [`LipSyncTrack::to_cues`].
pub const DEFAULT_FPS: f64 = 30.0;

/// Mouth weights at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MouthWeights {
    /// Blend weights of the nine shapes, indexed by [`MouthShape::index`] (sum to 1).
    pub shapes: [f32; MouthShape::COUNT],
    /// Jaw openness, `0..1`.
    pub jaw: f32,
}

/// A whole recording's lip-sync analysis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LipSyncTrack {
    /// One entry per 10 ms frame, frame `i` centred at `(i + 0.5) * 10 ms`.
    pub frames: Vec<FrameOutput>,
    /// Length of the audio, seconds.
    pub duration: f64,
}

impl LipSyncTrack {
    /// The analysis of 16 kHz mono `samples` with `model` (what [`super::LipSync::analyze_samples`]
    /// runs once the options have made the model).
    pub(crate) fn from_samples(model: &ModelParams, samples: &[f32]) -> LipSyncTrack {
        LipSyncTrack::from_analyzer(Analyzer::new(model.clone()), samples)
    }

    /// The analysis of 16 kHz mono `samples` by a fresh `analyzer`.
    pub(crate) fn from_analyzer(analyzer: Analyzer, samples: &[f32]) -> LipSyncTrack {
        let mut frames = Vec::with_capacity(samples.len() / HOP + 1);
        let duration = run_analyzer(analyzer, samples, |f| frames.push(*f));
        LipSyncTrack { frames, duration }
    }

    /// Aligns `transcript` to this analysis with constants `params` and rewrites the frames
    /// where it fits (see [`super::align::apply_transcript`]).
    pub fn apply_transcript(&mut self, transcript: &Transcript, params: &AlignParams) -> AlignmentReport {
        let mut report = super::align::apply_transcript(&mut self.frames, transcript, params);
        report.duration = self.duration;
        if let Some(last) = report.stretches.last_mut() {
            last.end = last.end.max(self.duration);
        }
        report
    }

    /// Weights at `t` seconds, interpolated linearly between frame centres.
    pub fn weights_at(&self, t: f64) -> MouthWeights {
        weights_between_frames(self.frames.len(), t, |i| MouthWeights { shapes: self.frames[i].shapes, jaw: self.frames[i].jaw })
    }

    /// Number of output frames at `fps` covering the audio.
    pub fn frame_count(&self, fps: f64) -> usize {
        (self.duration * fps).ceil() as usize
    }

    /// Weights at `fps` (e.g. [`DEFAULT_FPS`]): output frame `k` averages the 10 ms frames whose
    /// centres fall in `[k / fps, (k + 1) / fps)`, or interpolates when none does.
    pub fn resampled(&self, fps: f64) -> Vec<MouthWeights> {
        (0..self.frame_count(fps))
            .map(|k| {
                let (lo, hi) = self.span(k, fps);
                if lo >= hi {
                    return self.weights_at((k as f64 + 0.5) / fps);
                }
                let mut w = MouthWeights::default();
                for f in &self.frames[lo..hi] {
                    for (s, v) in w.shapes.iter_mut().zip(&f.shapes) {
                        *s += v;
                    }
                    w.jaw += f.jaw;
                }
                let n = (hi - lo) as f32;
                w.shapes.iter_mut().for_each(|s| *s /= n);
                w.jaw /= n;
                w
            })
            .collect()
    }

    fn span(&self, k: usize, fps: f64) -> (usize, usize) {
        let (lo, hi, _) = frame_span(k, fps);
        (lo.min(self.frames.len()), hi.min(self.frames.len()))
    }

    /// The shape shown in output frame `k` at `fps`: the best decision score, averaged over the
    /// frame weighted towards its centre.
    pub fn shape_at_frame(&self, k: usize, fps: f64) -> MouthShape {
        let (mut lo, mut hi) = self.span(k, fps);
        if lo >= hi {
            let nearest = (((k as f64 + 0.5) / fps) / FRAME_SECONDS) as usize;
            lo = nearest.min(self.frames.len().saturating_sub(1));
            hi = (lo + 1).min(self.frames.len());
        }
        decide_shape(self.frames[lo..hi].iter().enumerate().map(|(i, f)| (lo + i, f)), k, fps)
    }

    /// Mouth cues at `fps` (one decision per output frame, runs merged), first cue at 0.
    pub fn to_cues(&self, fps: f64) -> CueTrack {
        let mut cues: Vec<MouthCue> = Vec::new();
        for k in 0..self.frame_count(fps) {
            let shape = self.shape_at_frame(k, fps);
            if cues.last().is_none_or(|c| c.shape != shape) {
                cues.push(MouthCue { start: k as f64 / fps, shape });
            }
        }
        if cues.is_empty() {
            cues.push(MouthCue { start: 0.0, shape: MouthShape::X });
        }
        CueTrack { cues, duration: self.duration }
    }
}

/// Weights at `t` seconds from `len` 10 ms frames read by `frame`, interpolated linearly between
/// frame centres and held before the first and after the last (a NaN time reads as the start).
/// Shared by [`LipSyncTrack::weights_at`] and [`super::curve::MouthCurve::weights_at`].
pub(crate) fn weights_between_frames(len: usize, t: f64, frame: impl Fn(usize) -> MouthWeights) -> MouthWeights {
    if len == 0 {
        return MouthWeights::default();
    }
    let position = t / FRAME_SECONDS - 0.5;
    if position.is_nan() || position <= 0.0 {
        return frame(0);
    }
    let i = position.floor() as usize;
    if i + 1 >= len {
        return frame(len - 1);
    }
    let a = (position - i as f64) as f32;
    let (p, q) = (frame(i), frame(i + 1));
    let mut shapes = [0.0; MouthShape::COUNT];
    for (k, s) in shapes.iter_mut().enumerate() {
        *s = p.shapes[k] * (1.0 - a) + q.shapes[k] * a;
    }
    MouthWeights { shapes, jaw: p.jaw * (1.0 - a) + q.jaw * a }
}

/// An audio stream under analysis: decoded, resampled and analysed chunk by chunk. The one loop
/// behind every audio entry point (whole tracks, streamed cues, playback curves).
pub(crate) struct AudioAnalysis<R: Read> {
    stream: MonoStream<R>,
    analyzer: Analyzer,
}

impl<R: Read> AudioAnalysis<R> {
    /// Analysis of an opened stream with `model`.
    pub(crate) fn new(model: &ModelParams, stream: MonoStream<R>) -> Self {
        AudioAnalysis { stream, analyzer: Analyzer::new(model.clone()) }
    }

    /// Frames worth reserving up front: the header's claim (none for a compressed file that
    /// declares no length), capped because a header may lie (see [`PREALLOCATE_LIMIT`]).
    pub(crate) fn frames_to_reserve(&self) -> usize {
        ((self.stream.info().duration_seconds() / FRAME_SECONDS) as usize + 2).min(PREALLOCATE_LIMIT / HOP)
    }

    /// Analyses to the end of the stream, calling `emit` for every 10 ms frame in order;
    /// returns the audio's length in seconds.
    pub(crate) fn run(mut self, mut emit: impl FnMut(&FrameOutput)) -> Result<f64, AudioError> {
        let mut chunk = Vec::new();
        while self.stream.read_chunk(&mut chunk)? {
            self.analyzer.push(&chunk, &mut emit);
        }
        self.analyzer.finish(&mut emit);
        Ok(self.stream.duration_seconds())
    }
}

/// Analyses 16 kHz mono samples, calling `emit` for every 10 ms frame; returns their duration.
pub(crate) fn analyze_samples_with(model: &ModelParams, samples: &[f32], emit: impl FnMut(&FrameOutput)) -> f64 {
    run_analyzer(Analyzer::new(model.clone()), samples, emit)
}

/// Runs a fresh `analyzer` over 16 kHz mono samples, calling `emit` for every 10 ms frame;
/// returns their duration.
fn run_analyzer(mut analyzer: Analyzer, samples: &[f32], mut emit: impl FnMut(&FrameOutput)) -> f64 {
    analyzer.push(samples, &mut emit);
    analyzer.finish(&mut emit);
    samples.len() as f64 / super::audio::INTERNAL_RATE as f64
}

/// The 10 ms frames whose centres fall in output frame `k` at `fps`, as unclamped indices
/// `lo..hi` (empty when frames are sparser than the output, fps > 100), and the frame nearest to
/// its centre.
fn frame_span(k: usize, fps: f64) -> (usize, usize, usize) {
    let lo = ((k as f64 / fps) / FRAME_SECONDS - 0.5).ceil().max(0.0) as usize;
    let hi = (((k + 1) as f64 / fps) / FRAME_SECONDS - 0.5).ceil().max(0.0) as usize;
    let nearest = (((k as f64 + 0.5) / fps) / FRAME_SECONDS) as usize;
    (lo, hi, nearest)
}

/// The shape with the best decision score over `frames` (absolute index, frame), each weighted
/// by closeness to the output frame's centre, where the shape is seen (and sampled by the
/// metrics).
fn decide_shape<'a>(frames: impl Iterator<Item = (usize, &'a FrameOutput)>, k: usize, fps: f64) -> MouthShape {
    let centre = (k as f64 + 0.5) / fps;
    let mut scores = [0.0f32; MouthShape::COUNT];
    for (i, f) in frames {
        let t = (i as f64 + 0.5) * FRAME_SECONDS;
        let w = (1.0 - (t - centre).abs() * fps).max(0.05) as f32;
        for (s, v) in scores.iter_mut().zip(&f.scores) {
            *s += w * v;
        }
    }
    let mut best = MouthShape::X;
    let mut best_score = f32::NEG_INFINITY;
    for shape in MouthShape::ALL {
        if scores[shape.index()] > best_score {
            best_score = scores[shape.index()];
            best = shape;
        }
    }
    best
}

/// Mouth cues decided while frames arrive ([`LipSyncTrack::to_cues`] without the whole track):
/// keeps only the frames that the next output frame needs.
#[derive(Clone, Debug)]
pub struct StreamingCues {
    fps: f64,
    window: VecDeque<FrameOutput>,
    /// Absolute index of `window[0]`.
    base: usize,
    /// Frames pushed so far.
    received: usize,
    /// Next output frame to decide.
    next: usize,
    cues: Vec<MouthCue>,
}

impl StreamingCues {
    /// Cues at `fps` output frames per second.
    pub fn new(fps: f64) -> StreamingCues {
        StreamingCues { fps, window: VecDeque::new(), base: 0, received: 0, next: 0, cues: Vec::new() }
    }

    /// Adds the next analysed frame and decides every output frame it completes.
    pub fn push(&mut self, frame: &FrameOutput) {
        self.window.push_back(*frame);
        self.received += 1;
        loop {
            let (lo, hi, nearest) = frame_span(self.next, self.fps);
            let ready = if lo < hi { hi <= self.received } else { nearest < self.received };
            if !ready {
                break;
            }
            self.decide(self.received);
        }
    }

    /// Decides output frame `self.next` as [`LipSyncTrack::shape_at_frame`] does on a track of
    /// `len` frames, then forgets the frames no later output frame needs.
    fn decide(&mut self, len: usize) {
        let k = self.next;
        let (mut lo, mut hi, nearest) = frame_span(k, self.fps);
        (lo, hi) = (lo.min(len), hi.min(len));
        if lo >= hi {
            lo = nearest.min(len.saturating_sub(1));
            hi = (lo + 1).min(len);
        }
        let base = self.base;
        let frames = (lo..hi).filter_map(|i| i.checked_sub(base).and_then(|j| self.window.get(j)).map(|f| (i, f)));
        let shape = decide_shape(frames, k, self.fps);
        if self.cues.last().is_none_or(|c| c.shape != shape) {
            self.cues.push(MouthCue { start: k as f64 / self.fps, shape });
        }
        self.next += 1;
        let (lo, _, nearest) = frame_span(self.next, self.fps);
        // The last frame stays: output frames past the end fall back to it.
        while self.window.len() > 1 && self.base < lo.min(nearest) {
            self.window.pop_front();
            self.base += 1;
        }
    }

    /// Decides the output frames left up to `duration` seconds and returns the cues.
    pub fn finish(mut self, duration: f64) -> CueTrack {
        let count = (duration * self.fps).ceil() as usize;
        while self.next < count {
            self.decide(self.received);
        }
        // Frames decided before the end was known may lie past it (a header longer than the data).
        self.cues.retain(|c| c.start < duration || c.start == 0.0);
        if self.cues.is_empty() {
            self.cues.push(MouthCue { start: 0.0, shape: MouthShape::X });
        }
        CueTrack { cues: self.cues, duration }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::model::test_signals;

    #[test]
    fn any_frame_rate_covers_the_audio() {
        let model = ModelParams::builtin();
        let track = LipSyncTrack::from_samples(&model, &test_signals::vowel(0.8, 0.3, test_signals::AA));
        assert!((track.duration - 1.4).abs() < 1e-9);
        assert_eq!(track.frames.len(), 140);
        for fps in [24.0, 30.0, 60.0, 120.0] {
            let weights = track.resampled(fps);
            assert_eq!(weights.len(), (1.4f64 * fps).ceil() as usize);
            for w in &weights {
                assert!((w.shapes.iter().sum::<f32>() - 1.0).abs() < 1e-4);
            }
        }
        let cues = track.to_cues(DEFAULT_FPS);
        assert_eq!(cues.cues[0].start, 0.0);
        assert_eq!(cues.duration, track.duration);
        assert!(cues.cues.windows(2).all(|w| w[0].shape != w[1].shape && w[0].start < w[1].start));
    }

    #[test]
    fn streamed_cues_equal_the_whole_track_cues_at_any_frame_rate() {
        let model = ModelParams::builtin();
        // Speech-like: vowels of different openness with pauses, so the cues change often.
        let mut signal = test_signals::vowel(0.4, 0.15, test_signals::AA);
        signal.extend(test_signals::vowel(0.3, 0.1, test_signals::IY));
        signal.extend(test_signals::vowel(0.25, 0.2, test_signals::UW));
        signal.extend(vec![0.0; 1234]);
        let track = LipSyncTrack::from_samples(&model, &signal);
        for fps in [12.0, 24.0, 29.97, 30.0, 60.0, 100.0, 120.0, 240.0] {
            let mut streaming = StreamingCues::new(fps);
            let mut most_held = 0;
            for frame in &track.frames {
                streaming.push(frame);
                most_held = most_held.max(streaming.window.len());
            }
            let streamed = streaming.finish(track.duration);
            let whole = track.to_cues(fps);
            assert!(whole.cues.len() > 3, "{fps} fps: the signal should change shapes: {whole:?}");
            assert_eq!(streamed, whole, "{fps} fps");
            assert!(most_held <= (100.0 / fps).ceil() as usize + 2, "{fps} fps: held {most_held} frames");
        }
    }

    #[test]
    fn transcripts_on_silence_and_in_other_scripts_fall_back_to_the_plain_analysis() {
        use crate::lipsync::align::{FallbackReason, StretchSource};
        use crate::lipsync::transcript::Transcript;
        let model = ModelParams::builtin();
        let silence = vec![0.0f32; 32_000];
        let plain = LipSyncTrack::from_samples(&model, &silence);
        for text in ["Hello there, my friend, how are you today?", "Привет, как дела?", "[laughs]"] {
            let transcript = Transcript::parse(text).unwrap();
            let mut track = LipSyncTrack::from_samples(&model, &silence);
            let report = track.apply_transcript(&transcript, &crate::lipsync::AlignParams::default());
            assert!(track.to_cues(30.0).cues.iter().all(|c| c.shape == MouthShape::X), "{text}: {:?}", track.to_cues(30.0));
            assert_eq!(track.frames.len(), plain.frames.len());
            assert!((report.duration - 2.0).abs() < 1e-9);
            println!("{text}: {}", report.summary());
        }
        // a script of other letters over speech keeps the plain analysis there
        let speech = test_signals::vowel(0.6, 0.3, test_signals::AA);
        let plain = LipSyncTrack::from_samples(&model, &speech);
        let mut track = LipSyncTrack::from_samples(&model, &speech);
        let report = track.apply_transcript(&Transcript::parse("你好").unwrap(), &crate::lipsync::AlignParams::default());
        let foreign: Vec<_> = report.stretches.iter().filter(|s| s.source == StretchSource::Fallback(FallbackReason::Unpronounceable)).collect();
        assert_eq!(foreign.len(), 1, "{report:?}");
        // inside it the frames are the plain analysis' (the pauses around it are the script's rest)
        let (a, b) = ((foreign[0].start / 0.01).round() as usize, (foreign[0].end / 0.01).round() as usize);
        assert!(b - a > 30, "{report:?}");
        assert_eq!(track.frames[a..b], plain.frames[a..b]);
        // the right word on that vowel is aligned and opens the mouth
        let mut track = LipSyncTrack::from_samples(&model, &speech);
        let report = track.apply_transcript(&Transcript::parse("ah").unwrap(), &crate::lipsync::AlignParams::default());
        // (the vowel's faded edges may stay unscripted speech, shown from the plain analysis)
        assert!(report.words.len() == 1 && !report.words[0].fell_back, "{report:?}");
        assert!(report.words[0].end - report.words[0].start > 0.45, "{report:?}");
        assert!(track.to_cues(30.0).cues.iter().any(|c| matches!(c.shape, MouthShape::C | MouthShape::D)));
    }

    #[test]
    fn weights_interpolate_between_frames() {
        let model = ModelParams::builtin();
        let track = LipSyncTrack::from_samples(&model, &test_signals::vowel(0.5, 0.2, test_signals::AA));
        let (a, b) = (track.frames[40], track.frames[41]);
        let mid = track.weights_at(0.41);
        assert!((mid.jaw - (a.jaw + b.jaw) / 2.0).abs() < 1e-5);
        assert_eq!(track.weights_at(-1.0).jaw, track.frames[0].jaw);
        assert_eq!(track.weights_at(99.0).jaw, track.frames[track.frames.len() - 1].jaw);
    }
}
