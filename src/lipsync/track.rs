//! [`LipSyncTrack`]: the analysis of one recording, 10 ms frames of shape weights and jaw
//! openness, readable at any frame rate (default 30 fps) and convertible to mouth cues.

use std::io::Read;
use std::path::Path;

use crate::face::MouthShape;

use super::audio::{AudioError, MonoStream};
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
    /// Analyses 16 kHz mono samples with `model`.
    pub fn analyze_samples(model: &ModelParams, samples: &[f32]) -> LipSyncTrack {
        let mut analyzer = Analyzer::new(model.clone());
        let mut frames = Vec::with_capacity(samples.len() / super::features::HOP + 1);
        analyzer.push(samples, |f| frames.push(*f));
        analyzer.finish(|f| frames.push(*f));
        LipSyncTrack { frames, duration: samples.len() as f64 / super::audio::INTERNAL_RATE as f64 }
    }

    /// Analyses a WAV stream, decoding and resampling it chunk by chunk.
    pub fn analyze_wav_reader<R: Read>(model: &ModelParams, reader: R) -> Result<LipSyncTrack, AudioError> {
        let mut stream = MonoStream::new(reader)?;
        let duration = stream.info().duration_seconds();
        let mut analyzer = Analyzer::new(model.clone());
        let mut frames = Vec::with_capacity((duration / FRAME_SECONDS) as usize + 2);
        let mut chunk = Vec::new();
        while stream.read_chunk(&mut chunk)? {
            analyzer.push(&chunk, |f| frames.push(*f));
        }
        analyzer.finish(|f| frames.push(*f));
        Ok(LipSyncTrack { frames, duration })
    }

    /// Analyses a WAV file.
    pub fn analyze_wav(model: &ModelParams, path: impl AsRef<Path>) -> Result<LipSyncTrack, AudioError> {
        let file = std::fs::File::open(path)?;
        LipSyncTrack::analyze_wav_reader(model, std::io::BufReader::new(file))
    }

    /// Weights at `t` seconds, interpolated linearly between frame centres.
    pub fn weights_at(&self, t: f64) -> MouthWeights {
        let Some(first) = self.frames.first() else { return MouthWeights::default() };
        let position = t / FRAME_SECONDS - 0.5;
        if position <= 0.0 {
            return MouthWeights { shapes: first.shapes, jaw: first.jaw };
        }
        let i = position.floor() as usize;
        if i + 1 >= self.frames.len() {
            let last = self.frames[self.frames.len() - 1];
            return MouthWeights { shapes: last.shapes, jaw: last.jaw };
        }
        let a = (position - i as f64) as f32;
        let (p, q) = (&self.frames[i], &self.frames[i + 1]);
        let mut shapes = [0.0; MouthShape::COUNT];
        for (k, s) in shapes.iter_mut().enumerate() {
            *s = p.shapes[k] * (1.0 - a) + q.shapes[k] * a;
        }
        MouthWeights { shapes, jaw: p.jaw * (1.0 - a) + q.jaw * a }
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
        let lo = ((k as f64 / fps) / FRAME_SECONDS - 0.5).ceil().max(0.0) as usize;
        let hi = (((k + 1) as f64 / fps) / FRAME_SECONDS - 0.5).ceil().max(0.0) as usize;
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
        // weight the 10 ms frames by closeness to the output frame's centre, where the shape is
        // seen (and sampled by the metrics)
        let centre = (k as f64 + 0.5) / fps;
        let mut scores = [0.0f32; MouthShape::COUNT];
        for (i, f) in self.frames[lo..hi].iter().enumerate() {
            let t = ((lo + i) as f64 + 0.5) * FRAME_SECONDS;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::model::test_signals;

    #[test]
    fn any_frame_rate_covers_the_audio() {
        let model = ModelParams::builtin();
        let track = LipSyncTrack::analyze_samples(&model, &test_signals::vowel(0.8, 0.3, test_signals::AA));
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
    fn weights_interpolate_between_frames() {
        let model = ModelParams::builtin();
        let track = LipSyncTrack::analyze_samples(&model, &test_signals::vowel(0.5, 0.2, test_signals::AA));
        let (a, b) = (track.frames[40], track.frames[41]);
        let mid = track.weights_at(0.41);
        assert!((mid.jaw - (a.jaw + b.jaw) / 2.0).abs() < 1e-5);
        assert_eq!(track.weights_at(-1.0).jaw, track.frames[0].jaw);
        assert_eq!(track.weights_at(99.0).jaw, track.frames[track.frames.len() - 1].jaw);
    }
}
