//! Live lip-sync: push audio chunks of any size at any sample rate, get 10 ms frames of mouth
//! weights back with a fixed latency ([`LiveLipSync::latency_seconds`]: 87.5 ms at 16 kHz, under
//! 100 ms at 44.1 and 48 kHz; unusual rates such as 44 101 Hz need a long resampling filter and
//! add up to half a second).
//!
//! The live path is the offline path: the same resampler (fixed internal chunking) and the same
//! [`Analyzer`], so once a frame is emitted it equals the frame an offline analysis of the whole
//! recording produces, however the input was chunked. Input samples are cleaned as files are
//! ([`super::samples::clean_sample`]: non-finite ones become silence, huge ones are clipped).

use super::audio::{INTERNAL_RATE, StreamResampler};
use super::coded::AudioError;
use super::model::{Analyzer, FrameOutput, ModelParams};

/// Streaming analyser for live voice or text-to-speech output.
pub struct LiveLipSync {
    resampler: StreamResampler,
    analyzer: Analyzer,
    input_rate: u32,
    clean: Vec<f32>,
    resampled: Vec<f32>,
}

impl LiveLipSync {
    /// A live analyser for mono input at `input_rate` Hz.
    pub fn new(model: ModelParams, input_rate: u32) -> Result<LiveLipSync, AudioError> {
        Ok(LiveLipSync {
            resampler: StreamResampler::new(input_rate, INTERNAL_RATE)?,
            analyzer: Analyzer::new(model),
            input_rate,
            clean: Vec::with_capacity(4096),
            resampled: Vec::with_capacity(4096),
        })
    }

    /// Worst-case delay between a sound entering [`LiveLipSync::push`] and its frame coming out.
    pub fn latency_seconds(&self) -> f64 {
        Analyzer::latency_seconds() + self.resampler.latency_frames() as f64 / self.input_rate as f64
    }

    /// Pushes mono samples; appends every frame that became ready to `out`.
    pub fn push(&mut self, samples: &[f32], out: &mut Vec<FrameOutput>) {
        self.clean.clear();
        let mut non_finite = 0;
        self.clean.extend(samples.iter().map(|&s| super::samples::clean_sample(s, &mut non_finite)));
        self.resampled.clear();
        self.resampler.push(&self.clean, &mut self.resampled);
        self.analyzer.push(&self.resampled, |f| out.push(*f));
    }

    /// Starts a new stream (the next utterance) at the same rate, as if just made.
    pub fn restart(&mut self) {
        self.resampler.reset();
        self.analyzer.reset();
    }

    /// Ends the stream; appends the remaining frames.
    pub fn finish(&mut self, out: &mut Vec<FrameOutput>) {
        self.resampled.clear();
        self.resampler.finish(&mut self.resampled);
        self.analyzer.push(&self.resampled, |f| out.push(*f));
        self.analyzer.finish(|f| out.push(*f));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::model::test_signals;

    fn wav_bytes(samples: &[f32], rate: u32) -> Vec<u8> {
        let spec = hound::WavSpec { channels: 1, sample_rate: rate, bits_per_sample: 32, sample_format: hound::SampleFormat::Float };
        let mut bytes = std::io::Cursor::new(Vec::new());
        let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for &s in samples {
            writer.write_sample(s).unwrap();
        }
        writer.finalize().unwrap();
        bytes.into_inner()
    }

    #[test]
    fn a_restarted_stream_equals_a_new_one() {
        let model = ModelParams::builtin();
        let first = crate::lipsync::audio::resample(&test_signals::vowel(0.4, 0.1, test_signals::IY), 16_000, 44_100).unwrap();
        let second = crate::lipsync::audio::resample(&test_signals::vowel(0.5, 0.2, test_signals::AA), 16_000, 44_100).unwrap();
        let run = |live: &mut LiveLipSync, samples: &[f32]| {
            let mut out = Vec::new();
            for chunk in samples.chunks(777) {
                live.push(chunk, &mut out);
            }
            live.finish(&mut out);
            out
        };
        let mut reused = LiveLipSync::new(model.clone(), 44_100).unwrap();
        let before = run(&mut reused, &first);
        reused.restart();
        let after = run(&mut reused, &second);
        let fresh = run(&mut LiveLipSync::new(model, 44_100).unwrap(), &second);
        assert!(!before.is_empty());
        assert_eq!(after, fresh);
    }

    #[test]
    fn streaming_equals_offline_after_the_latency() {
        let model = ModelParams::builtin();
        let speechlike = test_signals::vowel(0.6, 0.25, test_signals::AA);
        for rate in [16_000u32, 44_100, 48_000] {
            let input = crate::lipsync::audio::resample(&speechlike, 16_000, rate).unwrap();
            let offline = crate::lipsync::LipSync::new().analyze(wav_bytes(&input, rate)).unwrap().output;
            let mut live = LiveLipSync::new(model.clone(), rate).unwrap();
            let latency = live.latency_seconds();
            assert!(latency <= 0.1, "{rate} Hz: latency {latency}");
            let mut frames = Vec::new();
            let mut pushed = 0usize;
            for size in [17usize, 441, 1000, 3, 256, 4096].iter().cycle() {
                if pushed >= input.len() {
                    break;
                }
                let end = (pushed + size).min(input.len());
                live.push(&input[pushed..end], &mut frames);
                pushed = end;
                // every frame whose centre is at least `latency` old has been emitted
                let heard = pushed as f64 / rate as f64;
                let due = ((heard - latency) / 0.01 - 0.5).floor().max(0.0) as usize;
                assert!(frames.len() >= due.min(offline.frames.len()), "{rate} Hz: {} frames after {heard} s, due {due}", frames.len());
            }
            live.finish(&mut frames);
            assert_eq!(frames.len(), offline.frames.len(), "{rate} Hz");
            assert_eq!(frames, offline.frames, "{rate} Hz");
        }
    }

    #[test]
    fn non_finite_input_is_silenced() {
        let mut live = LiveLipSync::new(ModelParams::builtin(), 16_000).unwrap();
        let mut frames = Vec::new();
        live.push(&[f32::NAN; 4000], &mut frames);
        live.push(&[f32::INFINITY; 4000], &mut frames);
        live.finish(&mut frames);
        assert_eq!(frames.len(), 50);
        assert!(frames.iter().all(|f| f.jaw.is_finite() && f.shapes.iter().all(|w| w.is_finite())));
    }

    /// Two hours of live input (generated chunk by chunk, never held): every frame comes out and
    /// the analyser's buffers stay the same size. Slow in debug builds, hence ignored there; run
    /// with `cargo test --release -- --ignored`.
    #[test]
    #[cfg_attr(debug_assertions, ignore)]
    fn two_hours_of_live_input_analyse_in_bounded_memory() {
        let mut live = LiveLipSync::new(ModelParams::builtin(), 8_000).unwrap();
        let vowel = crate::lipsync::audio::resample(&test_signals::vowel(0.5, 0.25, test_signals::AA), 16_000, 8_000).unwrap();
        let mut frames = Vec::with_capacity(1024);
        let mut count = 0u64;
        let mut largest = 0;
        let seconds = 2 * 3600;
        for _ in 0..seconds {
            live.push(&vowel, &mut frames);
            count += frames.len() as u64;
            largest = largest.max(frames.capacity());
            frames.clear();
        }
        live.finish(&mut frames);
        count += frames.len() as u64;
        assert_eq!(count, seconds as u64 * 100);
        assert!(largest <= 1024, "the output buffer grew to {largest}");
    }

    #[test]
    fn a_zero_rate_is_a_typed_error() {
        assert!(LiveLipSync::new(ModelParams::builtin(), 0).is_err());
    }
}
