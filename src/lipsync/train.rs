//! Fitting [`ModelParams`] from labelled speech (plain Rust, deterministic for a given seed):
//! corpus loading, augmentation, mini-batch Adam on the classifier, and the choice of the shape
//! decision constants on held-out utterances. Used by `tools/research/train_lipsync.rs` with the
//! espeak-ng corpus of `tools/gen_espeak_corpus.py` and the Flite/Festival corpus of
//! `tools/gen_festival_corpus.py`.

use std::path::{Path, PathBuf};

use super::audio::{INTERNAL_RATE, read_wav_16k};
use super::coded::AudioError;
use super::model::{
    DecisionParams, INPUT_DIM, ModelParams, OUTPUT_DIM, STATIC_DIM, assemble_input, dot, sigmoid, softmax_into,
    statics_warped,
};
use super::phones::PhoneGroup;
use super::phones::{PhoneInterval, labels_of, parse_phones};
use super::score::{ScoreAccumulator, Scores};
use crate::rng::SplitMix64 as Rng;

/// What can go wrong while training.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TrainError {
    /// The manifest could not be read or is malformed.
    #[error("manifest {path}: {detail}")]
    Manifest {
        /// Manifest path.
        path: PathBuf,
        /// What was wrong.
        detail: String,
    },
    /// An utterance's audio could not be read.
    #[error("audio {path}: {source}")]
    Audio {
        /// Audio path.
        path: PathBuf,
        /// The decoding error.
        source: AudioError,
    },
    /// An alignment could not be parsed.
    #[error("alignment {path}: {detail}")]
    Alignment {
        /// Alignment path.
        path: PathBuf,
        /// What was wrong.
        detail: String,
    },
    /// A voice asked to be held out does not occur in the corpus.
    #[error("held-out voice {0:?} is not in the corpus (check the manifests' fourth column)")]
    UnknownVoice(String),
    /// Too little data to fit anything.
    #[error("the corpus is too small: {0}")]
    TooSmall(String),
}

/// One labelled recording.
#[derive(Clone, Debug)]
pub struct Utterance {
    /// Manifest id.
    pub id: String,
    /// Mono samples at [`INTERNAL_RATE`].
    pub samples: Vec<f32>,
    /// Phone alignment.
    pub phones: Vec<PhoneInterval>,
    /// Speaker or voice (the manifest's optional fourth column; empty when absent).
    pub speaker: String,
}

/// A manifest line: id, alignment path, audio path (resolved against the manifest's folder).
#[derive(Clone, Debug)]
pub struct ManifestEntry {
    /// Id.
    pub id: String,
    /// Alignment file.
    pub phones: PathBuf,
    /// Audio file.
    pub audio: PathBuf,
    /// Optional speaker or voice name (fourth column).
    pub speaker: String,
}

/// Reads an `id<TAB>phones.tsv<TAB>audio.wav[<TAB>speaker]` manifest (`#` lines are comments).
pub fn read_manifest(path: &Path) -> Result<Vec<ManifestEntry>, TrainError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| TrainError::Manifest { path: path.into(), detail: e.to_string() })?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split('\t').collect();
        if fields.len() < 3 {
            return Err(TrainError::Manifest {
                path: path.into(),
                detail: format!("line {}: expected id<TAB>phones.tsv<TAB>audio.wav", i + 1),
            });
        }
        out.push(ManifestEntry {
            id: fields[0].into(),
            phones: base.join(fields[1]),
            audio: base.join(fields[2]),
            speaker: fields.get(3).map_or(String::new(), |s| s.trim().to_string()),
        });
    }
    Ok(out)
}

/// Loads every utterance of a manifest.
pub fn load_corpus(path: &Path) -> Result<Vec<Utterance>, TrainError> {
    read_manifest(path)?
        .into_iter()
        .map(|e| {
            let samples = read_wav_16k(&e.audio).map_err(|source| TrainError::Audio { path: e.audio.clone(), source })?;
            let text = std::fs::read_to_string(&e.phones)
                .map_err(|err| TrainError::Alignment { path: e.phones.clone(), detail: err.to_string() })?;
            let phones = parse_phones(&text).map_err(|err| TrainError::Alignment { path: e.phones.clone(), detail: err.to_string() })?;
            Ok(Utterance { id: e.id, samples, phones, speaker: e.speaker })
        })
        .collect()
}

/// Simulates recording conditions on a clean synthetic utterance: silence padding, level,
/// spectral tilt, band limit, a little room echo and background noise. Returns the new
/// utterance (alignment shifted by the padding).
pub fn augment(utt: &Utterance, rng: &mut Rng) -> Utterance {
    augment_with(utt, rng, false)
}

/// [`augment`]; `harsh` draws noisier, more reverberant conditions (used for the held-out
/// voices that choose the decision constants, so they are chosen where the classifier is unsure,
/// as it is on real recordings).
pub fn augment_with(utt: &Utterance, rng: &mut Rng, harsh: bool) -> Utterance {
    augment_full(utt, rng, harsh, 0.0)
}

/// [`augment_with`], and each pause of at least [`PAUSE_SOUND_MIN_SECONDS`] gets a non-speech
/// sound with probability `pause_sounds` ([`TrainConfig::pause_sounds`]); with 0 no random draw
/// is added, so models trained without it are reproduced exactly.
pub fn augment_full(utt: &Utterance, rng: &mut Rng, harsh: bool, pause_sounds: f32) -> Utterance {
    let rate = INTERNAL_RATE as f32;
    let lead = (rng.range(0.0, 1.2) * rate) as usize;
    let tail = (rng.range(0.05, 0.8) * rate) as usize;
    let peak = utt.samples.iter().fold(0.0f32, |m, x| m.max(x.abs())).max(1e-6);
    let gain = 10f32.powf(rng.range(-30.0, -3.0) / 20.0) / peak;
    let mut x: Vec<f32> = std::iter::repeat_n(0.0, lead)
        .chain(utt.samples.iter().map(|s| s * gain))
        .chain(std::iter::repeat_n(0.0, tail))
        .collect();
    if pause_sounds > 0.0 {
        add_pause_sounds(&mut x, &utt.phones, lead, utt.samples.len(), rng, pause_sounds);
    }
    // spectral tilt (first-order FIR) and an optional one-pole low-pass (band-limited microphones)
    let tilt = rng.range(-0.5, 0.5);
    let mut previous = 0.0;
    for v in x.iter_mut() {
        let current = *v;
        *v = current + tilt * previous;
        previous = current;
    }
    if rng.uniform() < 0.5 {
        let cutoff = rng.range(2500.0, 7500.0);
        let a = (-2.0 * std::f32::consts::PI * cutoff / rate).exp();
        let mut y = 0.0;
        for v in x.iter_mut() {
            y = (1.0 - a) * *v + a * y;
            *v = y;
        }
    }
    if rng.uniform() < if harsh { 0.8 } else { 0.4 } {
        // sparse early reflections
        let dry = x.clone();
        for _ in 0..6 {
            let delay = (rng.range(0.005, 0.06) * rate) as usize;
            let g = rng.range(0.05, 0.35);
            for n in delay..x.len() {
                x[n] += g * dry[n - delay];
            }
        }
    }
    let speech_rms = speech_rms(&x);
    let snr_db = if harsh {
        rng.range(5.0, 25.0)
    } else if rng.uniform() < 0.85 {
        rng.range(8.0, 45.0)
    } else {
        70.0
    };
    let noise_rms = speech_rms * 10f32.powf(-snr_db / 20.0);
    // noise colour: 0 = white, close to 1 = brown-ish (one-pole integrator)
    let colour = rng.range(0.0, 0.97);
    let norm = (1.0 - colour * colour).sqrt();
    let mut state = 0.0;
    for v in x.iter_mut() {
        state = colour * state + norm * rng.normal();
        *v += noise_rms * state;
    }
    let shift = lead as f64 / rate as f64;
    let mut phones: Vec<PhoneInterval> = utt
        .phones
        .iter()
        .map(|p| PhoneInterval { start: p.start + shift, end: p.end + shift, phone: p.phone.clone() })
        .collect();
    phones.insert(0, PhoneInterval { start: 0.0, end: shift, phone: "sil".into() });
    let end = x.len() as f64 / rate as f64;
    if let Some(last) = phones.last().map(|p| p.end)
        && last < end
    {
        phones.push(PhoneInterval { start: last, end, phone: "sil".into() });
    }
    Utterance { id: utt.id.clone(), samples: x, phones, speaker: utt.speaker.clone() }
}

/// RMS over the samples that are not digital silence (the speech's level, padding aside).
fn speech_rms(x: &[f32]) -> f32 {
    let (sum, count) = x.iter().filter(|v| v.abs() > 1e-5).fold((0.0f64, 0usize), |(s, c), v| (s + (*v as f64).powi(2), c + 1));
    ((sum / count.max(1) as f64).sqrt() as f32).max(1e-6)
}

/// Shortest pause (seconds, labelled silence) that [`augment_full`] may put a sound into.
pub const PAUSE_SOUND_MIN_SECONDS: f64 = 0.3;

/// Puts a non-speech sound into pauses, their label staying silence: real speakers breathe,
/// cough and smack their lips between phrases, and a model trained on clean synthetic pauses
/// hears those sounds as speech and opens the mouth there. A breath (half the sounds) is
/// band-limited noise swelling and fading over 0.2-0.7 s at -24 to -3 dB against the speech; a
/// cough (three in ten) one or two bursts of noise with a decaying buzz at 0 to +6 dB; lip
/// smacks (one in five) two to four clicks of a few ms. `lead` is the padding before the
/// utterance's `utterance_len` samples in `x`.
fn add_pause_sounds(x: &mut [f32], phones: &[PhoneInterval], lead: usize, utterance_len: usize, rng: &mut Rng, probability: f32) {
    let rate = INTERNAL_RATE as f32;
    let speech_rms = speech_rms(x);
    // the pauses in `x`'s samples: the padding before, the labelled ones, the padding after,
    // joined where they touch
    let at = |t: f64| lead + (t * rate as f64) as usize;
    let spoken_end = lead + utterance_len;
    let mut spans = vec![(0, lead)];
    spans.extend(phones.iter().filter(|p| p.phone == "sil").map(|p| (at(p.start), at(p.end).min(spoken_end))));
    spans.push((spoken_end, x.len()));
    let mut pauses: Vec<(usize, usize)> = Vec::new();
    for (start, end) in spans {
        match pauses.last_mut() {
            Some(last) if start <= last.1 + 1 => last.1 = last.1.max(end),
            _ => pauses.push((start, end)),
        }
    }
    let margin = (0.05 * rate) as usize;
    for (start, end) in pauses {
        let end = end.min(x.len());
        if end <= start || ((end - start) as f64) < PAUSE_SOUND_MIN_SECONDS * rate as f64 || rng.uniform() >= probability {
            continue;
        }
        let room = end - start - 2 * margin;
        let kind = rng.uniform();
        let mut sound = Vec::new();
        if kind < 0.5 {
            // breath: low-passed and high-passed noise under a swell
            let n = ((rng.range(0.2, 0.7) * rate) as usize).min(room);
            let level = 10f32.powf(rng.range(-24.0, -3.0) / 20.0);
            let a = (-2.0 * std::f32::consts::PI * rng.range(1500.0, 5000.0) / rate).exp();
            let (mut low, mut previous) = (0.0, 0.0);
            for i in 0..n {
                low = (1.0 - a) * rng.normal() + a * low;
                let high = low - 0.9 * previous;
                previous = low;
                let envelope = (std::f32::consts::PI * i as f32 / n as f32).sin().powf(1.5);
                sound.push(level * envelope * high);
            }
        } else if kind < 0.8 {
            // cough: a burst, then noise and a buzz decaying
            let level = 10f32.powf(rng.range(0.0, 6.0) / 20.0);
            for _ in 0..1 + usize::from(rng.uniform() < 0.5) {
                let burst = (rng.range(0.02, 0.04) * rate) as usize;
                let tail = (rng.range(0.08, 0.25) * rate) as usize;
                let period = (rate / rng.range(100.0, 250.0)) as usize;
                let decay = (-1.0 / (0.3 * tail as f32)).exp();
                let mut g = 1.0;
                let mut buzz = 0.0;
                for i in 0..burst + tail {
                    let noise = rng.normal();
                    let pulse = if i >= burst && (i - burst).is_multiple_of(period.max(1)) { 4.0 } else { 0.0 };
                    buzz = 0.8 * buzz + pulse;
                    let v = if i < burst { noise } else { g * (0.6 * noise + 0.4 * buzz) };
                    if i >= burst {
                        g *= decay;
                    }
                    sound.push(level * v);
                }
                sound.extend(std::iter::repeat_n(0.0, (rng.range(0.05, 0.15) * rate) as usize));
            }
            sound.truncate(room);
        } else {
            // lip smacks: a few short clicks
            let level = 10f32.powf(rng.range(-12.0, 0.0) / 20.0);
            for _ in 0..2 + (rng.uniform() * 3.0) as usize {
                let click = (rng.range(0.003, 0.008) * rate) as usize;
                for i in 0..click {
                    sound.push(level * rng.normal() * (1.0 - i as f32 / click as f32));
                }
                sound.extend(std::iter::repeat_n(0.0, (rng.range(0.03, 0.12) * rate) as usize));
            }
            sound.truncate(room);
        }
        let at = start + margin + (rng.uniform() * (room - sound.len()) as f32) as usize;
        for (v, s) in x[at..at + sound.len()].iter_mut().zip(&sound) {
            *v += speech_rms * s;
        }
    }
}

/// Settings of [`fit`].
#[derive(Clone, Debug)]
pub struct TrainConfig {
    /// Hidden units.
    pub hidden: usize,
    /// Passes over the training frames.
    pub epochs: usize,
    /// Initial Adam step size.
    pub learning_rate: f32,
    /// Step size factor per epoch.
    pub decay: f32,
    /// Frames per mini-batch.
    pub batch: usize,
    /// L2 weight decay.
    pub weight_decay: f32,
    /// Augmented copies of each training utterance.
    pub copies: usize,
    /// Share of utterances held out for validation and the decision constants.
    pub validation_share: f32,
    /// Seed of every random choice.
    pub seed: u64,
    /// Probability mass spread uniformly over all groups in the training targets.
    pub label_smoothing: f32,
    /// Range of the random filter-bank warp per training utterance (1.0 = none).
    pub warp_range: (f32, f32),
    /// Weight of the jaw channel's loss against the group cross-entropy.
    pub jaw_loss_weight: f32,
    /// Share of standardised inputs zeroed at random in each training step.
    pub input_dropout: f32,
    /// Probability that a training copy's pause of at least [`PAUSE_SOUND_MIN_SECONDS`] gets a
    /// breath, a cough or lip smacks, its label staying silence (0: none, as the shipped models).
    pub pause_sounds: f32,
    /// Voices (manifest fourth column) held out for validation and the decision constants in
    /// addition to the automatic choice, e.g. whole voices of another synthesizer, so the
    /// constants are chosen where the classifier meets an unseen kind of voice, as on real speech.
    pub hold_out: Vec<String>,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            hidden: 64,
            epochs: 8,
            learning_rate: 2e-3,
            decay: 0.75,
            batch: 128,
            weight_decay: 1e-5,
            copies: 2,
            validation_share: 0.1,
            seed: 1,
            label_smoothing: 0.1,
            warp_range: (0.85, 1.18),
            jaw_loss_weight: 3.0,
            input_dropout: 0.0,
            pause_sounds: 0.0,
            hold_out: Vec::new(),
        }
    }
}

/// Training report.
#[derive(Clone, Debug)]
pub struct TrainReport {
    /// Training frames.
    pub train_frames: usize,
    /// Validation frames.
    pub validation_frames: usize,
    /// Group accuracy on validation frames after each epoch.
    pub validation_accuracy: Vec<f32>,
    /// Validation scores with the chosen decision constants.
    pub validation_scores: Scores,
}

struct Prepared {
    statics: Vec<[f32; STATIC_DIM]>,
    groups: Vec<u8>,
    jaw: Vec<f32>,
}

fn prepare(utt: &Utterance, cepstral: ([f32; 12], [f32; 12]), warp: f32) -> Prepared {
    let statics = statics_warped(&utt.samples, cepstral.0, cepstral.1, warp);
    let (groups, jaw) = labels_of(&utt.phones, statics.len());
    Prepared { statics, groups, jaw }
}

struct Adam {
    m: Vec<f32>,
    v: Vec<f32>,
    t: i32,
}

impl Adam {
    fn new(n: usize) -> Adam {
        Adam { m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }
    fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f32, decay: f32) {
        self.t += 1;
        let (b1, b2) = (0.9f32, 0.999f32);
        let c1 = 1.0 - b1.powi(self.t);
        let c2 = 1.0 - b2.powi(self.t);
        for i in 0..params.len() {
            let g = grads[i] + decay * params[i];
            self.m[i] = b1 * self.m[i] + (1.0 - b1) * g;
            self.v[i] = b2 * self.v[i] + (1.0 - b2) * g * g;
            params[i] -= lr * (self.m[i] / c1) / ((self.v[i] / c2).sqrt() + 1e-8);
        }
    }
}

/// Mean and variance of the cepstrum (`c1..c12`) over the speech frames of a corpus: the
/// normaliser's prior.
fn corpus_cepstral_stats(utts: &[Utterance]) -> ([f32; 12], [f32; 12]) {
    let mut sum = [0.0f64; 12];
    let mut square = [0.0f64; 12];
    let mut count = 0usize;
    for utt in utts.iter().take(200) {
        let frames = super::features::extract(&utt.samples);
        let floor = frames.iter().map(|f| f.log_energy).fold(f32::INFINITY, f32::min);
        for f in frames.iter().filter(|f| f.log_energy > floor + 4.6) {
            for k in 0..12 {
                sum[k] += f.mfcc[k + 1] as f64;
                square[k] += (f.mfcc[k + 1] as f64).powi(2);
            }
            count += 1;
        }
    }
    let n = count.max(1) as f64;
    let mean = sum.map(|s| (s / n) as f32);
    let mut var = [0.0f32; 12];
    for k in 0..12 {
        var[k] = ((square[k] / n - (sum[k] / n).powi(2)).max(1e-4)) as f32;
    }
    (mean, var)
}

/// Fits a model on `corpus` (utterances in manifest order); `log` receives progress lines.
pub fn fit(corpus: &[Utterance], config: &TrainConfig, mut log: impl FnMut(&str)) -> Result<(ModelParams, TrainReport), TrainError> {
    if corpus.len() < 10 {
        return Err(TrainError::TooSmall(format!("{} utterances, need at least 10", corpus.len())));
    }
    let mut rng = Rng::new(config.seed);
    // Deterministic split: with speakers, every k-th speaker (sorted by name) is held out whole,
    // so validation measures generalisation to unseen voices; otherwise every k-th utterance.
    let stride = (1.0 / config.validation_share.clamp(0.01, 0.5)).round() as usize;
    let mut speakers: Vec<&str> = corpus.iter().map(|u| u.speaker.as_str()).collect();
    speakers.sort_unstable();
    speakers.dedup();
    let mut held_out: Vec<&str> = if speakers.len() >= 2 * stride {
        speakers
            .iter()
            .filter(|s| !config.hold_out.iter().any(|h| h == *s))
            .enumerate()
            .filter(|(i, _)| i % stride == stride / 2)
            .map(|(_, s)| *s)
            .collect()
    } else {
        Vec::new()
    };
    for voice in &config.hold_out {
        if !speakers.contains(&voice.as_str()) {
            return Err(TrainError::UnknownVoice(voice.clone()));
        }
        held_out.push(voice.as_str());
    }
    let (mut train_utts, mut val_utts) = (Vec::new(), Vec::new());
    for (i, u) in corpus.iter().enumerate() {
        let validation = if held_out.is_empty() { i % stride == stride - 1 } else { held_out.contains(&u.speaker.as_str()) };
        if validation { val_utts.push(u) } else { train_utts.push(u) }
    }
    if !held_out.is_empty() {
        log(&format!("held-out voices: {}", held_out.join(" ")));
    }
    let mut augmented_train = Vec::new();
    for u in &train_utts {
        for _ in 0..config.copies {
            augmented_train.push(augment_full(u, &mut rng, false, config.pause_sounds));
        }
    }
    let augmented_val: Vec<Utterance> = val_utts.iter().map(|u| augment_with(u, &mut rng, true)).collect();
    let cepstral = corpus_cepstral_stats(&augmented_train);
    log(&format!("augmented {} training and {} validation utterances", augmented_train.len(), augmented_val.len()));
    let (lo, hi) = config.warp_range;
    let train: Vec<Prepared> = augmented_train.iter().map(|u| prepare(u, cepstral, rng.range(lo, hi))).collect();
    let val: Vec<Prepared> = augmented_val.iter().map(|u| prepare(u, cepstral, 1.0)).collect();
    let index: Vec<(u32, u32)> = train
        .iter()
        .enumerate()
        .flat_map(|(u, p)| (0..p.statics.len() as u32).map(move |i| (u as u32, i)))
        .collect();
    let val_index: Vec<(u32, u32)> = val
        .iter()
        .enumerate()
        .flat_map(|(u, p)| (0..p.statics.len() as u32).map(move |i| (u as u32, i)))
        .collect();
    log(&format!("{} training frames, {} validation frames", index.len(), val_index.len()));
    let input_of = |data: &[Prepared], (u, i): (u32, u32), out: &mut [f32]| {
        let p = &data[u as usize];
        assemble_input(i as usize, p.statics.len() - 1, |j| &p.statics[j], out);
    };

    // Input standardisation from a sample of training frames.
    let mut mean = vec![0.0f64; INPUT_DIM];
    let mut square = vec![0.0f64; INPUT_DIM];
    let mut x = vec![0.0f32; INPUT_DIM];
    let samples = 20000.min(index.len());
    for _ in 0..samples {
        input_of(&train, index[rng.below(index.len())], &mut x);
        for k in 0..INPUT_DIM {
            mean[k] += x[k] as f64;
            square[k] += (x[k] as f64).powi(2);
        }
    }
    let input_mean: Vec<f32> = mean.iter().map(|m| (m / samples as f64) as f32).collect();
    let input_scale: Vec<f32> = (0..INPUT_DIM)
        .map(|k| {
            let m = mean[k] / samples as f64;
            let var = (square[k] / samples as f64 - m * m).max(1e-8);
            (1.0 / var.sqrt()) as f32
        })
        .collect();

    let h = config.hidden;
    let init = |rng: &mut Rng, n: usize, fan_in: usize| -> Vec<f32> {
        let s = (2.0 / fan_in as f32).sqrt();
        (0..n).map(|_| rng.normal() * s).collect()
    };
    let mut model = ModelParams {
        cepstral_mean: cepstral.0,
        cepstral_var: cepstral.1,
        input_mean,
        input_scale,
        w1: init(&mut rng, h * INPUT_DIM, INPUT_DIM),
        b1: vec![0.0; h],
        w2: init(&mut rng, OUTPUT_DIM * h, h).into_iter().map(|w| w * 0.5).collect(),
        b2: vec![0.0; OUTPUT_DIM],
        kernel: [0.25, 0.5, 0.25],
        decision: DecisionParams::default(),
    };
    let mut opt = [Adam::new(model.w1.len()), Adam::new(h), Adam::new(model.w2.len()), Adam::new(OUTPUT_DIM)];
    let mut grads = [vec![0.0f32; model.w1.len()], vec![0.0; h], vec![0.0; model.w2.len()], vec![0.0; OUTPUT_DIM]];
    let mut order = index.clone();
    let mut hidden = vec![0.0f32; h];
    let mut dh = vec![0.0f32; h];
    let mut logits = [0.0f32; OUTPUT_DIM];
    let mut probs = [0.0f32; PhoneGroup::COUNT];
    let mut accuracies = Vec::new();
    let mut lr = config.learning_rate;
    for epoch in 0..config.epochs {
        for i in (1..order.len()).rev() {
            order.swap(i, rng.below(i + 1));
        }
        let mut loss_sum = 0.0f64;
        for batch in order.chunks(config.batch) {
            grads.iter_mut().for_each(|g| g.iter_mut().for_each(|v| *v = 0.0));
            for &item in batch {
                input_of(&train, item, &mut x);
                for k in 0..INPUT_DIM {
                    x[k] = (x[k] - model.input_mean[k]) * model.input_scale[k];
                }
                if config.input_dropout > 0.0 {
                    // inverted dropout: no single feature can carry a decision alone
                    let keep = 1.0 / (1.0 - config.input_dropout);
                    for v in x.iter_mut() {
                        *v = if rng.uniform() < config.input_dropout { 0.0 } else { *v * keep };
                    }
                }
                for (j, hj) in hidden.iter_mut().enumerate() {
                    let row = &model.w1[j * INPUT_DIM..(j + 1) * INPUT_DIM];
                    *hj = (dot(row, &x) + model.b1[j]).max(0.0);
                }
                for (o, l) in logits.iter_mut().enumerate() {
                    let row = &model.w2[o * h..(o + 1) * h];
                    *l = dot(row, &hidden) + model.b2[o];
                }
                softmax_into(&logits[..PhoneGroup::COUNT], &mut probs);
                let p = &train[item.0 as usize];
                let target = p.groups[item.1 as usize] as usize;
                let jaw_target = p.jaw[item.1 as usize];
                loss_sum -= (probs[target].max(1e-9) as f64).ln();
                let mut dlogits = [0.0f32; OUTPUT_DIM];
                // label smoothing keeps the posteriors from being over-confident on clean
                // synthetic speech, so the decision constants chosen on it transfer
                let smooth = config.label_smoothing / PhoneGroup::COUNT as f32;
                for g in 0..PhoneGroup::COUNT {
                    let t = if g == target { 1.0 - config.label_smoothing } else { 0.0 } + smooth;
                    dlogits[g] = probs[g] - t;
                }
                dlogits[PhoneGroup::COUNT] = config.jaw_loss_weight * (sigmoid(logits[PhoneGroup::COUNT]) - jaw_target);
                dh.iter_mut().for_each(|v| *v = 0.0);
                for o in 0..OUTPUT_DIM {
                    let d = dlogits[o];
                    grads[3][o] += d;
                    let row = &mut grads[2][o * h..(o + 1) * h];
                    let wrow = &model.w2[o * h..(o + 1) * h];
                    for j in 0..h {
                        row[j] += d * hidden[j];
                        dh[j] += d * wrow[j];
                    }
                }
                for j in 0..h {
                    if hidden[j] <= 0.0 {
                        continue;
                    }
                    let d = dh[j];
                    grads[1][j] += d;
                    let row = &mut grads[0][j * INPUT_DIM..(j + 1) * INPUT_DIM];
                    for (g, v) in row.iter_mut().zip(&x) {
                        *g += d * v;
                    }
                }
            }
            let scale = 1.0 / batch.len() as f32;
            grads.iter_mut().for_each(|g| g.iter_mut().for_each(|v| *v *= scale));
            opt[0].step(&mut model.w1, &grads[0], lr, config.weight_decay);
            opt[1].step(&mut model.b1, &grads[1], lr, 0.0);
            opt[2].step(&mut model.w2, &grads[2], lr, config.weight_decay);
            opt[3].step(&mut model.b2, &grads[3], lr, 0.0);
        }
        lr *= config.decay;
        let mut correct = 0usize;
        let mut groups = [0.0f32; PhoneGroup::COUNT];
        for &item in &val_index {
            input_of(&val, item, &mut x);
            model.classify(&mut x, &mut hidden, &mut groups);
            let best = (0..PhoneGroup::COUNT).max_by(|a, b| groups[*a].total_cmp(&groups[*b])).unwrap_or(0);
            correct += (best == val[item.0 as usize].groups[item.1 as usize] as usize) as usize;
        }
        let accuracy = correct as f32 / val_index.len().max(1) as f32;
        accuracies.push(accuracy);
        log(&format!(
            "epoch {}: train loss {:.4}, validation group accuracy {:.3}",
            epoch + 1,
            loss_sum / order.len() as f64,
            accuracy
        ));
    }

    let (kernel, decision, scores) = choose_decision(&model, &augmented_val, &mut log);
    model.kernel = kernel;
    model.decision = decision;
    Ok((
        model,
        TrainReport {
            train_frames: index.len(),
            validation_frames: val_index.len(),
            validation_accuracy: accuracies,
            validation_scores: scores,
        },
    ))
}

/// The goal on real speech (issue 5): set_acc, closed_f1, pbm_rec, vow_closed (lower is better),
/// open_r; Rhubarb Lip Sync 1.14 without transcript scores 0.850 / 0.752 / 0.306 / 0.072 / 0.504
/// on the dev set, and the issue further asks for pbm_rec >= 0.6 and open_r >= 0.65.
pub const GOAL: [f64; 5] = [0.850, 0.752, 0.6, 0.072, 0.65];

/// The objective the decision constants maximise on held-out utterances: the worst relative
/// margin over [`GOAL`] among the five metrics (so no metric is given up for the
/// others), with the plain sum of the metrics as a tie-breaker.
pub fn objective(s: &Scores) -> f64 {
    let r = if s.open_r.is_finite() { s.open_r } else { 0.0 };
    let [set_acc, closed_f1, pbm_rec, vow_closed, open_r] = GOAL;
    let margins = [
        (s.set_acc - set_acc) / set_acc,
        (s.closed_f1 - closed_f1) / closed_f1,
        (s.pbm_rec - pbm_rec) / pbm_rec,
        (vow_closed - s.vow_closed) / vow_closed,
        (r - open_r) / open_r,
    ];
    let worst = margins.iter().cloned().fold(f64::INFINITY, f64::min);
    worst + 1e-3 * (s.set_acc + s.closed_f1 + s.pbm_rec - s.vow_closed + r)
}

/// Scores a model on labelled utterances (cues at 30 fps against their alignments).
pub fn evaluate(model: &ModelParams, utts: &[Utterance]) -> Scores {
    let mut acc = ScoreAccumulator::new(30.0, 1);
    for u in utts {
        let track = super::track::LipSyncTrack::from_samples(model, &u.samples);
        acc.add(&u.phones, &track.to_cues(30.0).cues);
    }
    acc.scores()
}

/// Candidate co-articulation kernels (wide to none), chosen on held-out utterances.
pub const KERNELS: [[f32; 3]; 3] = [[0.3, 0.4, 0.3], [0.25, 0.5, 0.25], [0.0, 1.0, 0.0]];

/// Grid search of the co-articulation kernel and the decision constants on held-out
/// utterances, maximising [`objective`]. Returns the kernel, the constants and their scores.
pub fn choose_decision(
    model: &ModelParams,
    val: &[Utterance],
    log: &mut impl FnMut(&str),
) -> ([f32; 3], DecisionParams, Scores) {
    // Analyse once without smoothing, then re-smooth and re-decide from the stored posteriors.
    let mut raw_model = model.clone();
    raw_model.kernel = KERNELS[2];
    // the model alone: pauses the voice-activity detector hears are not the model's to decide
    let raw: Vec<super::track::LipSyncTrack> = val
        .iter()
        .map(|u| super::track::LipSyncTrack::from_analyzer(super::model::Analyzer::without_pause_detection(raw_model.clone()), &u.samples))
        .collect();
    let mut best = (KERNELS[0], DecisionParams::default(), Scores::default(), f64::NEG_INFINITY);
    for kernel in KERNELS {
        let smoothed: Vec<super::track::LipSyncTrack> = raw
            .iter()
            .map(|source| {
                let mut t = source.clone();
                let last = t.frames.len().saturating_sub(1) as isize;
                let total: f32 = kernel.iter().sum();
                for i in 0..t.frames.len() {
                    let mut groups = [0.0f32; PhoneGroup::COUNT];
                    let mut jaw = 0.0;
                    for (k, w) in kernel.iter().enumerate() {
                        let j = (i as isize + k as isize - 1).clamp(0, last) as usize;
                        for g in 0..PhoneGroup::COUNT {
                            groups[g] += w * source.frames[j].groups[g];
                        }
                        jaw += w * source.frames[j].jaw;
                    }
                    groups.iter_mut().for_each(|g| *g /= total);
                    t.frames[i].groups = groups;
                    t.frames[i].jaw = jaw / total;
                }
                t
            })
            .collect();
        for closed in [0.0f32, 0.25, 0.5, 0.75, 1.0, 1.5] {
            for bilabial in [0.0f32, 0.25, 0.5, 1.0, 1.5, 2.0] {
                for jaw in [0.0f32, 0.5, 1.0, 2.0, 4.0, 8.0] {
                    let d = DecisionParams { closed_bonus: closed, bilabial_bonus: bilabial, jaw_weight: jaw, rest_bonus: 0.05 };
                    let table = super::model::decision_table(&d);
                    let mut acc = ScoreAccumulator::new(30.0, 1);
                    for (u, t) in val.iter().zip(&smoothed) {
                        let mut t = t.clone();
                        for f in &mut t.frames {
                            f.scores = super::model::shape_scores(&f.groups, f.jaw, &table, d.jaw_weight);
                        }
                        acc.add(&u.phones, &t.to_cues(30.0).cues);
                    }
                    let s = acc.scores();
                    let o = objective(&s);
                    if o > best.3 {
                        best = (kernel, d, s, o);
                    }
                }
            }
        }
    }
    log(&format!("kernel {:?}, decision constants {:?}: held-out {}", best.0, best.1, best.2));
    (best.0, best.1, best.2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn utterance() -> Utterance {
        // 0.5 s of tone, a 1 s pause, 0.5 s of tone, at the internal rate
        let rate = INTERNAL_RATE as usize;
        let tone = |n: usize| (0..n).map(|i| (i as f32 * 0.05).sin() * 0.5);
        let samples: Vec<f32> = tone(rate / 2).chain(std::iter::repeat_n(0.0, rate)).chain(tone(rate / 2)).collect();
        let phones = vec![
            PhoneInterval { start: 0.0, end: 0.5, phone: "AA".into() },
            PhoneInterval { start: 0.5, end: 1.5, phone: "sil".into() },
            PhoneInterval { start: 1.5, end: 2.0, phone: "AA".into() },
        ];
        Utterance { id: "u".into(), samples, phones, speaker: String::new() }
    }

    #[test]
    fn pause_sounds_fill_pauses_and_keep_their_labels() {
        let utt = utterance();
        // without them the augmentation draws exactly what it did before (the shipped models)
        let (a, b) = (augment_with(&utt, &mut Rng::new(7), false), augment_full(&utt, &mut Rng::new(7), false, 0.0));
        assert_eq!(a.samples, b.samples);
        // with them the labels stay and every pause gets a sound, only inside it
        let (a, b) = (augment_with(&utt, &mut Rng::new(7), false), augment_full(&utt, &mut Rng::new(7), false, 1.0));
        assert!(a.phones.iter().zip(&b.phones).all(|(p, q)| p.phone == q.phone && p.start == q.start && p.end == q.end));
        assert!(b.samples.iter().all(|v| v.is_finite()));
        for seed in 0..20 {
            let mut x = utt.samples.clone();
            add_pause_sounds(&mut x, &utt.phones, 0, utt.samples.len(), &mut Rng::new(seed), 1.0);
            let (pause, speech) = (8000..24000, 0..8000);
            assert!(x[pause.clone()].iter().any(|v| v.abs() > 1e-4), "seed {seed}: the pause stayed silent");
            assert_eq!(x[speech.clone()], utt.samples[speech], "seed {seed}: the speech changed");
            // 50 ms from the pause's edges stay clear of the sound
            assert!(x[8000..8800].iter().chain(&x[23200..24000]).all(|v| *v == 0.0), "seed {seed}");
        }
    }
}
