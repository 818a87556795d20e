//! The acoustic front end: 16 kHz mono samples in, one [`FrameFeatures`] per 10 ms out.
//!
//! Each frame is a 25 ms Hamming window (pre-emphasised) centred on the frame's centre, so frame
//! `i` covers `[i * 10 ms, (i + 1) * 10 ms)` and is centred at `(i + 0.5) * 10 ms`. Features: 13
//! MFCCs over a 26-band mel filter bank (via `realfft`), log energy, zero-crossing rate and a
//! voicing strength (normalised autocorrelation peak in the 60-400 Hz pitch range, computed from
//! the power spectrum). Deltas and normalisation live in [`super::model`], which stacks frames.
//!
//! The front end is streaming: [`FrontEnd::push`] accepts any chunk size and emits every frame
//! whose window is complete; [`FrontEnd::finish`] zero-pads the tail so the last partial frame
//! is emitted too. The output does not depend on how the input was chunked.

use std::sync::Arc;

use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use super::audio::INTERNAL_RATE;

/// Samples between frames (10 ms at 16 kHz).
pub const HOP: usize = 160;
/// Analysis window length in samples (25 ms).
pub const WINDOW: usize = 400;
/// FFT length (next power of two above the window).
pub const FFT_LEN: usize = 512;
/// Mel bands of the filter bank.
pub const MEL_BANDS: usize = 26;
/// Cepstral coefficients kept, `c0` included.
pub const MFCC_COUNT: usize = 13;
/// Seconds per feature frame.
pub const FRAME_SECONDS: f64 = HOP as f64 / INTERNAL_RATE as f64;
/// Samples of look-ahead a frame needs past its own end (the window is centred).
pub const WINDOW_LOOKAHEAD: usize = WINDOW / 2 - HOP / 2;

/// Floor added to band energies before the logarithm: about -100 dB re full scale, so digital
/// silence gives finite features.
const ENERGY_FLOOR: f32 = 1e-10;
const PRE_EMPHASIS: f32 = 0.97;

/// Features of one 10 ms frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameFeatures {
    /// Mel-frequency cepstral coefficients `c0..c12` (natural-log mel energies, orthonormal DCT-II).
    pub mfcc: [f32; MFCC_COUNT],
    /// Natural log of the window's mean square (pre-emphasised signal).
    pub log_energy: f32,
    /// Share of adjacent sample pairs with a sign change, `0..1`.
    pub zero_crossing: f32,
    /// Normalised autocorrelation peak over 60-400 Hz lags, `0..1` (high for voiced speech).
    pub voicing: f32,
}

/// Streaming feature extractor (see the module doc).
pub struct FrontEnd {
    /// Samples not yet consumed; `buffer[0]` is sample `buffer_start` of the (padded) signal.
    buffer: Vec<f32>,
    previous_raw: f32,
    window: Vec<f32>,
    mel: Vec<(usize, Vec<f32>)>,
    dct: Vec<[f32; MEL_BANDS]>,
    forward: Arc<dyn RealToComplex<f32>>,
    inverse: Arc<dyn ComplexToReal<f32>>,
    time: Vec<f32>,
    spectrum: Vec<Complex<f32>>,
    power: Vec<f32>,
    autocorr: Vec<f32>,
    scratch_fwd: Vec<Complex<f32>>,
    scratch_inv: Vec<Complex<f32>>,
    raw_window: Vec<f32>,
    frames_out: u64,
    samples_in: u64,
}

impl Default for FrontEnd {
    fn default() -> Self {
        FrontEnd::new()
    }
}

fn hz_to_mel(hz: f32) -> f32 {
    2595.0 * (1.0 + hz / 700.0).log10()
}

fn mel_to_hz(mel: f32) -> f32 {
    700.0 * (10f32.powf(mel / 2595.0) - 1.0)
}

impl FrontEnd {
    /// A front end at [`INTERNAL_RATE`].
    pub fn new() -> FrontEnd {
        FrontEnd::with_warp(1.0)
    }

    /// A front end whose filter bank is scaled in frequency by `warp` (vocal-tract length
    /// perturbation: training uses 0.85-1.18 to mimic shorter and longer vocal tracts).
    pub fn with_warp(warp: f32) -> FrontEnd {
        let mut planner = RealFftPlanner::<f32>::new();
        let forward = planner.plan_fft_forward(FFT_LEN);
        let inverse = planner.plan_fft_inverse(FFT_LEN);
        let window = (0..WINDOW)
            .map(|n| 0.54 - 0.46 * (2.0 * std::f32::consts::PI * n as f32 / (WINDOW - 1) as f32).cos())
            .collect();
        // Triangular mel filters from 60 Hz to 7600 Hz, stored sparsely (first bin, weights).
        let bins = FFT_LEN / 2 + 1;
        let (lo, hi) = (hz_to_mel(60.0), hz_to_mel(7600.0));
        let edges: Vec<f32> = (0..MEL_BANDS + 2)
            .map(|k| mel_to_hz(lo + (hi - lo) * k as f32 / (MEL_BANDS + 1) as f32))
            .map(|hz| (hz * warp).min(INTERNAL_RATE as f32 / 2.0 - 1.0) * FFT_LEN as f32 / INTERNAL_RATE as f32)
            .collect();
        let mel = (0..MEL_BANDS)
            .map(|b| {
                let (left, centre, right) = (edges[b], edges[b + 1], edges[b + 2]);
                let first = left.ceil() as usize;
                let last = (right.floor() as usize).min(bins - 1);
                let last = last.max(first);
                let weights = (first..=last)
                    .map(|k| {
                        let f = k as f32;
                        if f <= centre { (f - left) / (centre - left) } else { (right - f) / (right - centre) }
                    })
                    .map(|w| w.max(0.0))
                    .collect();
                (first, weights)
            })
            .collect();
        let dct = (0..MFCC_COUNT)
            .map(|c| {
                let scale = if c == 0 { (1.0 / MEL_BANDS as f32).sqrt() } else { (2.0 / MEL_BANDS as f32).sqrt() };
                let mut row = [0.0; MEL_BANDS];
                for (b, r) in row.iter_mut().enumerate() {
                    *r = scale
                        * (std::f32::consts::PI * c as f32 * (b as f32 + 0.5) / MEL_BANDS as f32).cos();
                }
                row
            })
            .collect();
        let scratch_fwd = forward.make_scratch_vec();
        let scratch_inv = inverse.make_scratch_vec();
        FrontEnd {
            // the first window starts before sample 0: pad with silence
            buffer: vec![0.0; WINDOW_LOOKAHEAD],
            previous_raw: 0.0,
            window,
            mel,
            dct,
            time: forward.make_input_vec(),
            spectrum: forward.make_output_vec(),
            power: vec![0.0; bins],
            autocorr: inverse.make_output_vec(),
            forward,
            inverse,
            scratch_fwd,
            scratch_inv,
            raw_window: vec![0.0; WINDOW],
            frames_out: 0,
            samples_in: 0,
        }
    }

    /// Frames emitted so far.
    pub fn frames_emitted(&self) -> u64 {
        self.frames_out
    }

    /// Feeds samples (mono, [`INTERNAL_RATE`]); calls `emit` for every completed frame.
    pub fn push(&mut self, samples: &[f32], mut emit: impl FnMut(&FrameFeatures)) {
        self.samples_in += samples.len() as u64;
        // Samples handed in directly (not from a file) get the same cleaning as decoded ones.
        let mut non_finite = 0;
        self.buffer.extend(samples.iter().map(|&s| super::samples::clean_sample(s, &mut non_finite)));
        self.drain(&mut emit);
    }

    /// Ends the stream: zero-pads so that every frame that starts before the end of the input
    /// (`ceil(samples / HOP)` frames in all) is emitted.
    pub fn finish(&mut self, mut emit: impl FnMut(&FrameFeatures)) {
        let total = self.samples_in.div_ceil(HOP as u64);
        while self.frames_out < total {
            let need = WINDOW.saturating_sub(self.buffer.len());
            self.buffer.extend(std::iter::repeat_n(0.0, need.max(HOP)));
            self.drain_limited(&mut emit, total);
        }
    }

    fn drain(&mut self, emit: &mut impl FnMut(&FrameFeatures)) {
        self.drain_limited(emit, u64::MAX);
    }

    fn drain_limited(&mut self, emit: &mut impl FnMut(&FrameFeatures), limit: u64) {
        let mut start = 0;
        while self.buffer.len() - start >= WINDOW && self.frames_out < limit {
            let features = self.analyse(start);
            emit(&features);
            self.frames_out += 1;
            start += HOP;
        }
        if start > 0 {
            // the pre-emphasis filter needs the sample before the next window
            self.previous_raw = self.buffer[start - 1];
            self.buffer.drain(..start);
        }
    }

    fn analyse(&mut self, start: usize) -> FrameFeatures {
        let raw = &self.buffer[start..start + WINDOW];
        self.raw_window.copy_from_slice(raw);
        let mut previous = if start > 0 { self.buffer[start - 1] } else { self.previous_raw };
        let mut energy = 0.0f32;
        let mut crossings = 0u32;
        for n in 0..WINDOW {
            let x = self.raw_window[n];
            let emphasised = x - PRE_EMPHASIS * previous;
            if n > 0 && (x >= 0.0) != (self.raw_window[n - 1] >= 0.0) {
                crossings += 1;
            }
            previous = x;
            energy += emphasised * emphasised;
            self.time[n] = emphasised * self.window[n];
        }
        for v in &mut self.time[WINDOW..] {
            *v = 0.0;
        }
        // realfft only fails on wrong buffer lengths, which are fixed at construction
        let _ = self.forward.process_with_scratch(&mut self.time, &mut self.spectrum, &mut self.scratch_fwd);
        for (p, c) in self.power.iter_mut().zip(&self.spectrum) {
            *p = c.norm_sqr();
        }
        let mut log_mel = [0.0f32; MEL_BANDS];
        for (band, (first, weights)) in self.mel.iter().enumerate() {
            let e: f32 = weights.iter().zip(&self.power[*first..]).map(|(w, p)| w * p).sum();
            log_mel[band] = (e + ENERGY_FLOOR).ln();
        }
        let mut mfcc = [0.0f32; MFCC_COUNT];
        for (c, row) in self.dct.iter().enumerate() {
            mfcc[c] = row.iter().zip(&log_mel).map(|(a, b)| a * b).sum();
        }
        let voicing = self.voicing();
        FrameFeatures {
            mfcc,
            log_energy: (energy / WINDOW as f32 + ENERGY_FLOOR).ln(),
            zero_crossing: crossings as f32 / (WINDOW - 1) as f32,
            voicing,
        }
    }

    /// Autocorrelation from the power spectrum (Wiener-Khinchin), peak over pitch lags.
    fn voicing(&mut self) -> f32 {
        for (s, p) in self.spectrum.iter_mut().zip(&self.power) {
            *s = Complex::new(*p, 0.0);
        }
        let _ = self.inverse.process_with_scratch(&mut self.spectrum, &mut self.autocorr, &mut self.scratch_inv);
        let r0 = self.autocorr[0];
        if r0 <= 1e-9 {
            return 0.0;
        }
        let min_lag = (INTERNAL_RATE / 400) as usize;
        let max_lag = (INTERNAL_RATE / 60) as usize;
        let mut best = 0.0f32;
        for lag in min_lag..=max_lag.min(WINDOW - 1) {
            // the windowed signal's autocorrelation shrinks with lag; undo that bias
            let bias = 1.0 - lag as f32 / WINDOW as f32;
            best = best.max(self.autocorr[lag] / (r0 * bias));
        }
        best.clamp(0.0, 1.0)
    }
}

/// Features of a whole signal (mono, [`INTERNAL_RATE`]), `ceil(len / HOP)` frames.
pub fn extract(samples: &[f32]) -> Vec<FrameFeatures> {
    let mut front = FrontEnd::new();
    let mut out = Vec::with_capacity(samples.len() / HOP + 1);
    front.push(samples, |f| out.push(*f));
    front.finish(|f| out.push(*f));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_count_covers_the_signal() {
        for n in [0usize, 1, 159, 160, 161, 1600, 12345] {
            assert_eq!(extract(&vec![0.0; n]).len(), n.div_ceil(HOP), "{n} samples");
        }
    }

    #[test]
    fn chunking_does_not_change_the_features() {
        let x: Vec<f32> = (0..9000).map(|i| ((i as f32 * 0.07).sin() + (i as f32 * 0.31).cos()) * 0.3).collect();
        let whole = extract(&x);
        let mut front = FrontEnd::new();
        let mut pieces = Vec::new();
        let mut start = 0;
        for size in [1usize, 7, 160, 333, 1000, 4096].iter().cycle() {
            if start >= x.len() {
                break;
            }
            let end = (start + size).min(x.len());
            front.push(&x[start..end], |f| pieces.push(*f));
            start = end;
        }
        front.finish(|f| pieces.push(*f));
        assert_eq!(whole, pieces);
    }

    #[test]
    fn silence_is_finite_and_unvoiced() {
        for f in extract(&vec![0.0; 1600]) {
            assert!(f.mfcc.iter().all(|v| v.is_finite()) && f.log_energy.is_finite());
            assert_eq!(f.voicing, 0.0);
        }
    }

    #[test]
    fn a_harmonic_tone_is_voiced_and_noise_is_not() {
        let rate = INTERNAL_RATE as f32;
        let tone: Vec<f32> = (0..4800)
            .map(|i| (1..8).map(|k| (2.0 * std::f32::consts::PI * 150.0 * k as f32 * i as f32 / rate).sin() / k as f32).sum::<f32>() * 0.2)
            .collect();
        let mut state = 12345u32;
        let noise: Vec<f32> = (0..4800)
            .map(|_| {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (state >> 8) as f32 / (1u32 << 24) as f32 - 0.5
            })
            .collect();
        let voiced = extract(&tone)[10].voicing;
        let unvoiced = extract(&noise)[10].voicing;
        assert!(voiced > 0.7 && unvoiced < 0.4, "tone {voiced}, noise {unvoiced}");
        assert!(extract(&noise)[10].zero_crossing > extract(&tone)[10].zero_crossing);
    }
}
