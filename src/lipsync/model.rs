//! The model: per-frame features -> probabilities of 14 [`PhoneGroup`]s and a jaw-openness value
//! -> weights of the nine mouth shapes, with temporal smoothing, all streaming with a fixed
//! look-ahead of [`LOOKAHEAD_FRAMES`] frames.
//!
//! Pipeline per 10 ms frame `i`:
//! 1. [`Normalizer`] (causal): MFCC `c1..c12` minus a running speech mean (cepstral mean
//!    normalisation, removes the channel), log energy relative to a tracked speech level and
//!    noise floor, zero-crossing rate, voicing -> a [`STATIC_DIM`] vector.
//! 2. Deltas over +-2 frames, then a context stack of frames `i + CONTEXT[k]` ->
//!    [`INPUT_DIM`] inputs.
//! 3. A one-hidden-layer perceptron (ReLU), trained by [`super::train`] on synthetic speech:
//!    softmax over the groups plus a sigmoid jaw channel.
//! 4. Co-articulation: a short symmetric kernel over +-[`SMOOTH_RADIUS`] frames blends each frame
//!    with its neighbours (the mouth anticipates the next sound and lingers on the last).
//! 5. Shapes: blend weights `sum_g P(g) * PRIMARY[g]`, and per-shape decision scores (expected
//!    agreement with the shapes each phone allows, plus closed-lips and jaw terms) from which a
//!    cue track picks one shape per frame.
//!
//! Indices past either end of the signal are clamped to the first / last frame, both when
//! streaming and offline, so the two give identical results.

use std::collections::VecDeque;

use crate::face::MouthShape;

use super::features::{FrameFeatures, FrontEnd, MFCC_COUNT};
use super::language::Language;
use super::pauses::PauseDetector;
use super::phones::{PhoneGroup, allowed_shapes, shape_openness};

/// Values per frame after normalisation: 12 MFCCs, 3 energy values, zero-crossing, voicing.
pub const STATIC_DIM: usize = 17;
/// Leading static values that also get deltas (MFCCs and energies).
pub const DELTA_DIM: usize = 15;
/// Index in the statics of the log energy relative to the tracked speech level
/// ([`FrameOutput::level`]).
const LEVEL_INDEX: usize = 12;
/// Values per frame in the context stack (statics then deltas).
pub const FRAME_DIM: usize = STATIC_DIM + DELTA_DIM;
/// Frame offsets stacked into one classifier input: a long past (syllable rhythm, free of
/// latency) and a short future (bounded by the latency budget).
pub const CONTEXT: [isize; 8] = [-8, -4, -2, -1, 0, 1, 2, 4];
/// Classifier inputs.
pub const INPUT_DIM: usize = FRAME_DIM * CONTEXT.len();
/// Classifier outputs: group logits, then the jaw logit.
pub const OUTPUT_DIM: usize = PhoneGroup::COUNT + 1;
/// Half-width of the co-articulation kernel, frames.
pub const SMOOTH_RADIUS: usize = 1;
const DELTA_RADIUS: usize = 2;
const MAX_PAST: usize = CONTEXT[0].unsigned_abs() + DELTA_RADIUS;
const MAX_FUTURE: usize = CONTEXT[CONTEXT.len() - 1].unsigned_abs() + DELTA_RADIUS;
/// Frames of look-ahead the whole pipeline needs before it can emit a frame.
pub const LOOKAHEAD_FRAMES: usize = MAX_FUTURE + SMOOTH_RADIUS;

/// Running trackers' rates, per frame (natural-log power units; 1 dB = 0.23).
const FLOOR_RISE: f32 = 0.01;
const LEVEL_ATTACK: f32 = 0.3;
const LEVEL_DECAY: f32 = 0.005;
const CMN_RATE: f32 = 0.02;
/// A frame counts as speech for the cepstral mean when this far above the floor (10 dB).
const SPEECH_MARGIN: f32 = 2.3;

/// Causal per-frame normalisation (see the module doc).
#[derive(Clone, Debug)]
pub struct Normalizer {
    floor: f32,
    level: f32,
    cepstral_mean: [f32; MFCC_COUNT - 1],
    cepstral_var: [f32; MFCC_COUNT - 1],
    started: bool,
}

impl Normalizer {
    /// Starts from a prior cepstral mean and variance (the training set's, or a speaker
    /// calibration's).
    pub fn new(cepstral_mean: [f32; MFCC_COUNT - 1], cepstral_var: [f32; MFCC_COUNT - 1]) -> Normalizer {
        Normalizer { floor: 0.0, level: 0.0, cepstral_mean, cepstral_var, started: false }
    }

    /// Normalises one frame.
    pub fn step(&mut self, f: &FrameFeatures) -> [f32; STATIC_DIM] {
        let e = f.log_energy;
        if !self.started {
            self.floor = e;
            self.level = e + 4.6;
            self.started = true;
        }
        if e < self.floor { self.floor = e } else { self.floor += FLOOR_RISE }
        if e > self.level { self.level += LEVEL_ATTACK * (e - self.level) } else { self.level -= LEVEL_DECAY }
        self.level = self.level.max(self.floor + SPEECH_MARGIN);
        if e > self.floor + SPEECH_MARGIN {
            for k in 0..MFCC_COUNT - 1 {
                let d = f.mfcc[k + 1] - self.cepstral_mean[k];
                self.cepstral_mean[k] += CMN_RATE * d;
                self.cepstral_var[k] += CMN_RATE * (d * d - self.cepstral_var[k]);
            }
        }
        let mut s = [0.0; STATIC_DIM];
        for k in 0..MFCC_COUNT - 1 {
            s[k] = (f.mfcc[k + 1] - self.cepstral_mean[k]) / self.cepstral_var[k].max(1e-4).sqrt();
        }
        s[LEVEL_INDEX] = e - self.level;
        s[13] = e - self.floor;
        s[14] = self.level - self.floor;
        s[15] = f.zero_crossing;
        s[16] = f.voicing;
        s
    }
}

/// Normalised static features of every frame of a signal (the classifier's raw material).
pub fn statics_of(samples: &[f32], cepstral_mean: [f32; MFCC_COUNT - 1], cepstral_var: [f32; MFCC_COUNT - 1]) -> Vec<[f32; STATIC_DIM]> {
    statics_warped(samples, cepstral_mean, cepstral_var, 1.0)
}

/// [`statics_of`] with a frequency-warped filter bank (see [`FrontEnd::with_warp`]).
pub fn statics_warped(
    samples: &[f32],
    cepstral_mean: [f32; MFCC_COUNT - 1],
    cepstral_var: [f32; MFCC_COUNT - 1],
    warp: f32,
) -> Vec<[f32; STATIC_DIM]> {
    let mut front = FrontEnd::with_warp(warp);
    let mut normalizer = Normalizer::new(cepstral_mean, cepstral_var);
    let mut out = Vec::with_capacity(samples.len() / super::features::HOP + 1);
    front.push(samples, |f| out.push(normalizer.step(f)));
    front.finish(|f| out.push(normalizer.step(f)));
    out
}

/// Builds frame `i`'s classifier input from statics `get(j)`, `j` clamped to `0..=last`.
pub fn assemble_input<'a>(i: usize, last: usize, get: impl Fn(usize) -> &'a [f32; STATIC_DIM], out: &mut [f32]) {
    let clamp = |j: isize| j.clamp(0, last as isize) as usize;
    for (k, &offset) in CONTEXT.iter().enumerate() {
        let j = i as isize + offset;
        let base = k * FRAME_DIM;
        let centre = get(clamp(j));
        out[base..base + STATIC_DIM].copy_from_slice(centre);
        let (p1, p2, n1, n2) = (get(clamp(j - 1)), get(clamp(j - 2)), get(clamp(j + 1)), get(clamp(j + 2)));
        for d in 0..DELTA_DIM {
            out[base + STATIC_DIM + d] = ((n1[d] - p1[d]) + 2.0 * (n2[d] - p2[d])) / 10.0;
        }
    }
}

/// Constants of the shape decision (chosen by [`super::train`] on held-out synthetic speech).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DecisionParams {
    /// Score for showing closed lips when the lips are closed (and open when open).
    pub closed_bonus: f32,
    /// Extra score for A on P/B/M.
    pub bilabial_bonus: f32,
    /// Weight of the squared distance between a shape's openness and the jaw channel.
    pub jaw_weight: f32,
    /// Extra score for X over A in silence.
    pub rest_bonus: f32,
}

impl Default for DecisionParams {
    fn default() -> Self {
        DecisionParams { closed_bonus: 0.5, bilabial_bonus: 0.5, jaw_weight: 1.0, rest_bonus: 0.05 }
    }
}

/// Everything the model needs at run time; see [`ModelParams::from_bytes`] for the file format.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelParams {
    /// Prior cepstral mean (`c1..c12`).
    pub cepstral_mean: [f32; MFCC_COUNT - 1],
    /// Prior cepstral variance (`c1..c12`).
    pub cepstral_var: [f32; MFCC_COUNT - 1],
    /// Input standardisation: `(x - mean) * scale`.
    pub input_mean: Vec<f32>,
    /// Input standardisation scale (1 / std).
    pub input_scale: Vec<f32>,
    /// Hidden layer weights, `hidden x INPUT_DIM`, row-major.
    pub w1: Vec<f32>,
    /// Hidden layer biases.
    pub b1: Vec<f32>,
    /// Output weights, `OUTPUT_DIM x hidden`, row-major.
    pub w2: Vec<f32>,
    /// Output biases.
    pub b2: Vec<f32>,
    /// Co-articulation kernel, `2 * SMOOTH_RADIUS + 1` weights.
    pub kernel: [f32; 2 * SMOOTH_RADIUS + 1],
    /// Shape decision constants.
    pub decision: DecisionParams,
}

/// A model file that cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// Not a lip-sync model file.
    #[error("not a lip-sync model file (bad magic); expected a file written by ModelParams::to_bytes")]
    BadMagic,
    /// The file ends early.
    #[error("lip-sync model file is truncated")]
    Truncated,
    /// A required array is missing.
    #[error("lip-sync model file lacks the array {0:?}")]
    Missing(&'static str),
    /// An array has the wrong length.
    #[error("lip-sync model array {name:?} has {found} values, expected {expected}")]
    Shape {
        /// Array name.
        name: &'static str,
        /// Expected length.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// An array holds NaN or infinity.
    #[error("lip-sync model array {0:?} holds non-finite values")]
    NonFinite(&'static str),
}

const MAGIC: &[u8; 8] = b"LSYNMDL1";
const BUILTIN_MODEL: &[u8] = include_bytes!("../../assets/lipsync/lipsync_model.bin");
const BUILTIN_MULTILINGUAL_MODEL: &[u8] = include_bytes!("../../assets/lipsync/lipsync_model_multilingual.bin");

impl ModelParams {
    /// The shipped model (trained on espeak-ng, Flite and Festival speech by
    /// `tools/research/train_lipsync.rs`).
    pub fn builtin() -> ModelParams {
        // The shipped bytes are checked by a unit test; failing here would be a build defect.
        ModelParams::from_bytes(BUILTIN_MODEL).expect("the built-in lip-sync model is valid")
    }

    /// The shipped model for lines in `language`: English lines get [`ModelParams::builtin`];
    /// the other languages' lines get the model trained on the same speech plus espeak-ng
    /// speech in French, Spanish, German, Italian and Portuguese, which hears their sounds
    /// better but English dev a little worse (README, "The no-script model across languages").
    pub fn builtin_for(language: Language) -> ModelParams {
        // both shipped byte strings are checked by a unit test
        ModelParams::from_bytes(ModelParams::builtin_bytes_for(language)).expect("the built-in lip-sync models are valid")
    }

    /// The bytes of [`ModelParams::builtin_for`]`(language)`, for caches that must know which
    /// model made them.
    pub(crate) fn builtin_bytes_for(language: Language) -> &'static [u8] {
        match language {
            Language::English => BUILTIN_MODEL,
            _ => BUILTIN_MULTILINGUAL_MODEL,
        }
    }

    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.b1.len()
    }

    /// Serialises to the model file format: magic `LSYNMDL1`, a u32 array count, then per array
    /// a u8 name length, the name, a u32 value count and little-endian f32 values.
    pub fn to_bytes(&self) -> Vec<u8> {
        let d = self.decision;
        let arrays: [(&str, &[f32]); 10] = [
            ("cepstral_mean", &self.cepstral_mean),
            ("cepstral_var", &self.cepstral_var),
            ("input_mean", &self.input_mean),
            ("input_scale", &self.input_scale),
            ("w1", &self.w1),
            ("b1", &self.b1),
            ("w2", &self.w2),
            ("b2", &self.b2),
            ("kernel", &self.kernel),
            ("decision", &[d.closed_bonus, d.bilabial_bonus, d.jaw_weight, d.rest_bonus]),
        ];
        let mut out = MAGIC.to_vec();
        out.extend_from_slice(&(arrays.len() as u32).to_le_bytes());
        for (name, values) in arrays {
            out.push(name.len() as u8);
            out.extend_from_slice(name.as_bytes());
            out.extend_from_slice(&(values.len() as u32).to_le_bytes());
            for v in values {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Parses the model file format (see [`ModelParams::to_bytes`]).
    pub fn from_bytes(bytes: &[u8]) -> Result<ModelParams, ModelError> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(ModelError::BadMagic);
        }
        let mut pos = 8;
        let take = |pos: &mut usize, n: usize| -> Result<&[u8], ModelError> {
            let slice = bytes.get(*pos..*pos + n).ok_or(ModelError::Truncated)?;
            *pos += n;
            Ok(slice)
        };
        let count = u32::from_le_bytes(take(&mut pos, 4)?.try_into().map_err(|_| ModelError::Truncated)?);
        let mut arrays: Vec<(String, Vec<f32>)> = Vec::new();
        for _ in 0..count.min(64) {
            let name_len = take(&mut pos, 1)?[0] as usize;
            let name = String::from_utf8_lossy(take(&mut pos, name_len)?).into_owned();
            let len = u32::from_le_bytes(take(&mut pos, 4)?.try_into().map_err(|_| ModelError::Truncated)?) as usize;
            if len > bytes.len() / 4 {
                return Err(ModelError::Truncated);
            }
            let raw = take(&mut pos, len * 4)?;
            let values = raw.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
            arrays.push((name, values));
        }
        let get = |name: &'static str| -> Result<Vec<f32>, ModelError> {
            let values = arrays.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone()).ok_or(ModelError::Missing(name))?;
            if values.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::NonFinite(name));
            }
            Ok(values)
        };
        let sized = |name: &'static str, expected: usize| -> Result<Vec<f32>, ModelError> {
            let v = get(name)?;
            if v.len() != expected {
                return Err(ModelError::Shape { name, expected, found: v.len() });
            }
            Ok(v)
        };
        let b1 = get("b1")?;
        let hidden = b1.len();
        let cepstral = sized("cepstral_mean", MFCC_COUNT - 1)?;
        let cepstral_var = sized("cepstral_var", MFCC_COUNT - 1)?;
        let kernel = sized("kernel", 2 * SMOOTH_RADIUS + 1)?;
        let decision = sized("decision", 4)?;
        Ok(ModelParams {
            cepstral_mean: cepstral.try_into().map_err(|_| ModelError::Truncated)?,
            cepstral_var: cepstral_var.try_into().map_err(|_| ModelError::Truncated)?,
            input_mean: sized("input_mean", INPUT_DIM)?,
            input_scale: sized("input_scale", INPUT_DIM)?,
            w1: sized("w1", hidden * INPUT_DIM)?,
            b1,
            w2: sized("w2", OUTPUT_DIM * hidden)?,
            b2: sized("b2", OUTPUT_DIM)?,
            kernel: kernel.try_into().map_err(|_| ModelError::Truncated)?,
            decision: DecisionParams {
                closed_bonus: decision[0],
                bilabial_bonus: decision[1],
                jaw_weight: decision[2],
                rest_bonus: decision[3],
            },
        })
    }

    /// Runs the classifier on one standardised-or-raw input; writes group probabilities and
    /// returns the jaw value. `hidden` is scratch space of [`ModelParams::hidden`] values.
    pub fn classify(&self, input: &mut [f32], hidden: &mut [f32], groups: &mut [f32; PhoneGroup::COUNT]) -> f32 {
        for ((x, m), s) in input.iter_mut().zip(&self.input_mean).zip(&self.input_scale) {
            *x = (*x - m) * s;
        }
        for (h, (row, b)) in hidden.iter_mut().zip(self.w1.chunks_exact(INPUT_DIM).zip(&self.b1)) {
            *h = (dot(row, input) + b).max(0.0);
        }
        let mut logits = [0.0f32; OUTPUT_DIM];
        for (o, (row, b)) in logits.iter_mut().zip(self.w2.chunks_exact(hidden.len()).zip(&self.b2)) {
            *o = dot(row, hidden) + b;
        }
        softmax_into(&logits[..PhoneGroup::COUNT], groups);
        sigmoid(logits[PhoneGroup::COUNT])
    }
}

/// Dot product with eight independent partial sums, so the compiler can vectorise it (a single
/// running f32 sum must be evaluated in order).
#[inline]
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (a8, b8) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (a8.remainder(), b8.remainder());
    for (x, y) in a8.zip(b8) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut sum = ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (x, y) in ra.iter().zip(rb) {
        sum += x * y;
    }
    sum
}

/// Logistic function.
pub fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Softmax of `logits` into `out`.
pub fn softmax_into(logits: &[f32], out: &mut [f32]) {
    let max = logits.iter().cloned().fold(f32::NEG_INFINITY, f32::max);
    let mut sum = 0.0;
    for (o, l) in out.iter_mut().zip(logits) {
        *o = (l - max).exp();
        sum += *o;
    }
    for o in out.iter_mut() {
        *o /= sum;
    }
}

/// The shape a group is drawn with (blend weights), from `viseme_map.tsv`'s primary shapes of
/// its phones.
fn primary_mix(group: PhoneGroup) -> [f32; MouthShape::COUNT] {
    let mut mix = [0.0; MouthShape::COUNT];
    let primaries: &[MouthShape] = match group {
        PhoneGroup::Silence => &[MouthShape::X],
        PhoneGroup::Bilabial => &[MouthShape::A],
        PhoneGroup::Labiodental => &[MouthShape::G],
        PhoneGroup::Sibilant | PhoneGroup::Alveolar | PhoneGroup::Nasal | PhoneGroup::CloseFront => &[MouthShape::B],
        PhoneGroup::Velar | PhoneGroup::Mid => &[MouthShape::C],
        PhoneGroup::Lateral => &[MouthShape::H],
        PhoneGroup::Rhotic => &[MouthShape::B, MouthShape::E],
        PhoneGroup::Rounded => &[MouthShape::F],
        PhoneGroup::Open => &[MouthShape::D, MouthShape::D, MouthShape::D, MouthShape::C],
        PhoneGroup::Back => &[MouthShape::E],
    };
    for s in primaries {
        mix[s.index()] += 1.0 / primaries.len() as f32;
    }
    mix
}

/// Decision score table `[group][shape]` for the given constants (see the module doc).
pub fn decision_table(d: &DecisionParams) -> [[f32; MouthShape::COUNT]; PhoneGroup::COUNT] {
    let mut table = [[0.0; MouthShape::COUNT]; PhoneGroup::COUNT];
    for g in PhoneGroup::ALL {
        let phones = g.phones();
        for s in MouthShape::ALL {
            let mut allowed = 0.0;
            for phone in phones {
                let set = allowed_shapes(phone).unwrap_or("");
                let has = |c: char| set.contains(c);
                let letter = s.letter();
                // the scorer's basic-shape fallback: G or X allowed -> A allowed, H -> C
                let ok = has(letter)
                    || (s == MouthShape::A && (has('G') || has('X')))
                    || (s == MouthShape::C && has('H'));
                allowed += ok as u8 as f32;
            }
            let closed_group = matches!(g, PhoneGroup::Silence | PhoneGroup::Bilabial);
            let closed_shape = super::phones::is_closed(s);
            let mut score = allowed / phones.len() as f32;
            if closed_group == closed_shape {
                score += d.closed_bonus;
            }
            if g == PhoneGroup::Bilabial && s == MouthShape::A {
                score += d.bilabial_bonus;
            }
            if g == PhoneGroup::Silence && s == MouthShape::X {
                score += d.rest_bonus;
            }
            table[g.index()][s.index()] = score;
        }
    }
    table
}

/// Decision scores of the shapes for one frame: expected [`decision_table`] score under the
/// group probabilities, minus `jaw_weight` times the squared gap between each shape's openness
/// and the jaw channel. Between the two closed shapes, rest (X) is preferred while silence is
/// likelier than a bilabial and A otherwise: lips pressed together belong inside speech.
pub fn shape_scores(
    groups: &[f32; PhoneGroup::COUNT],
    jaw: f32,
    table: &[[f32; MouthShape::COUNT]; PhoneGroup::COUNT],
    jaw_weight: f32,
) -> [f32; MouthShape::COUNT] {
    let mut scores = [0.0f32; MouthShape::COUNT];
    for (g, p) in groups.iter().enumerate() {
        for (s, score) in scores.iter_mut().enumerate() {
            *score += p * table[g][s];
        }
    }
    for s in MouthShape::ALL {
        let d = shape_openness(s) - jaw;
        scores[s.index()] -= jaw_weight * d * d;
    }
    let (a, x) = (MouthShape::A.index(), MouthShape::X.index());
    let closed = scores[a].max(scores[x]);
    let (winner, loser) = if groups[PhoneGroup::Silence.index()] >= groups[PhoneGroup::Bilabial.index()] { (x, a) } else { (a, x) };
    scores[winner] = closed;
    scores[loser] = closed - 1e-3;
    scores
}

/// One analysed 10 ms frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameOutput {
    /// Frame index (centre at `(index + 0.5) * 10 ms`).
    pub index: u64,
    /// Smoothed group probabilities: what the model hears, also in a pause.
    pub groups: [f32; PhoneGroup::COUNT],
    /// Blend weights of the shapes (sum to 1), indexed by [`MouthShape::index`].
    pub shapes: [f32; MouthShape::COUNT],
    /// Jaw openness, `0..1`.
    pub jaw: f32,
    /// Decision score of each shape; a cue track shows the highest.
    pub scores: [f32; MouthShape::COUNT],
    /// Inside a pause the voice-activity detector heard (`super::pauses`): `shapes`, `jaw` and
    /// `scores` show rest whatever `groups` say, and keep showing it after a script is aligned.
    pub pause: bool,
    /// Log energy relative to the tracked speech level, nats (0 at the level, about -16 in
    /// digital silence).
    pub level: f32,
}

/// Raw classifier output of one frame, before smoothing.
#[derive(Clone, Copy, Debug, Default)]
struct Posterior {
    groups: [f32; PhoneGroup::COUNT],
    jaw: f32,
    level: f32,
}

/// Streaming analysis from 16 kHz samples to [`FrameOutput`]s (see the module doc).
pub struct Analyzer {
    model: ModelParams,
    table: [[f32; MouthShape::COUNT]; PhoneGroup::COUNT],
    mixes: [[f32; MouthShape::COUNT]; PhoneGroup::COUNT],
    front: FrontEnd,
    /// `None` only for the trainer's choice of decision constants, made on the model alone.
    pauses: Option<PauseDetector>,
    normalizer: Normalizer,
    statics: VecDeque<[f32; STATIC_DIM]>,
    statics_base: usize,
    statics_count: usize,
    next_input: usize,
    posteriors: VecDeque<Posterior>,
    posteriors_base: usize,
    next_output: usize,
    input: Vec<f32>,
    hidden: Vec<f32>,
    features: Vec<FrameFeatures>,
}

impl Analyzer {
    /// An analyser running `model`.
    pub fn new(model: ModelParams) -> Analyzer {
        let table = decision_table(&model.decision);
        let mixes = PhoneGroup::ALL.map(primary_mix);
        let hidden = vec![0.0; model.hidden()];
        let normalizer = Normalizer::new(model.cepstral_mean, model.cepstral_var);
        Analyzer {
            model,
            table,
            mixes,
            front: FrontEnd::new(),
            pauses: Some(PauseDetector::new()),
            normalizer,
            statics: VecDeque::with_capacity(MAX_PAST + MAX_FUTURE + 4),
            statics_base: 0,
            statics_count: 0,
            next_input: 0,
            posteriors: VecDeque::with_capacity(2 * SMOOTH_RADIUS + 4),
            posteriors_base: 0,
            next_output: 0,
            input: vec![0.0; INPUT_DIM],
            hidden,
            features: Vec::with_capacity(64),
        }
    }

    /// An analyser of the model alone: no pause detection (the trainer chooses the model's
    /// decision constants so, independent of what follows the model).
    #[cfg(feature = "training")]
    pub(crate) fn without_pause_detection(model: ModelParams) -> Analyzer {
        Analyzer { pauses: None, ..Analyzer::new(model) }
    }

    /// Forgets all input, as if just made with the same model (scratch buffers are kept).
    pub fn reset(&mut self) {
        self.front = FrontEnd::new();
        if let Some(p) = &mut self.pauses {
            p.reset();
        }
        self.normalizer = Normalizer::new(self.model.cepstral_mean, self.model.cepstral_var);
        self.statics.clear();
        self.statics_base = 0;
        self.statics_count = 0;
        self.next_input = 0;
        self.posteriors.clear();
        self.posteriors_base = 0;
        self.next_output = 0;
    }

    /// The model in use.
    pub fn model(&self) -> &ModelParams {
        &self.model
    }

    /// Look-ahead in seconds: audio that must follow a frame's centre before it is emitted.
    pub fn latency_seconds() -> f64 {
        let window = super::features::WINDOW_LOOKAHEAD as f64 / super::audio::INTERNAL_RATE as f64;
        // frame i is emitted once frame i + LOOKAHEAD_FRAMES is complete: its end plus the window
        (LOOKAHEAD_FRAMES as f64 + 0.5) * super::features::FRAME_SECONDS + window
    }

    /// Feeds 16 kHz mono samples; emits every frame whose look-ahead is complete.
    pub fn push(&mut self, samples: &[f32], mut emit: impl FnMut(&FrameOutput)) {
        let mut features = std::mem::take(&mut self.features);
        features.clear();
        if let Some(p) = &mut self.pauses {
            p.push(samples);
        }
        self.front.push(samples, |f| features.push(*f));
        for f in &features {
            self.add_static(f);
            self.run(false, &mut emit);
        }
        self.features = features;
    }

    /// Ends the stream and emits the remaining frames (their look-ahead clamped to the end).
    pub fn finish(&mut self, mut emit: impl FnMut(&FrameOutput)) {
        let mut features = std::mem::take(&mut self.features);
        features.clear();
        if let Some(p) = &mut self.pauses {
            p.finish();
        }
        self.front.finish(|f| features.push(*f));
        for f in &features {
            self.add_static(f);
            self.run(false, &mut emit);
        }
        self.features = features;
        self.run(true, &mut emit);
    }

    fn add_static(&mut self, f: &FrameFeatures) {
        let s = self.normalizer.step(f);
        self.statics.push_back(s);
        self.statics_count += 1;
    }

    fn run(&mut self, at_end: bool, emit: &mut impl FnMut(&FrameOutput)) {
        if self.statics_count == 0 {
            return;
        }
        let last = self.statics_count - 1;
        while self.next_input < self.statics_count && (at_end || self.next_input + MAX_FUTURE <= last) {
            let i = self.next_input;
            let (statics, base) = (&self.statics, self.statics_base);
            assemble_input(i, last, |j| &statics[j - base], &mut self.input);
            let mut groups = [0.0; PhoneGroup::COUNT];
            let jaw = self.model.classify(&mut self.input, &mut self.hidden, &mut groups);
            let level = statics[i - base][LEVEL_INDEX];
            self.posteriors.push_back(Posterior { groups, jaw, level });
            self.next_input += 1;
            // keep only the statics later inputs can reach
            while self.statics_base + MAX_PAST < self.next_input && self.statics.len() > 1 {
                self.statics.pop_front();
                self.statics_base += 1;
            }
        }
        let known = self.next_input;
        while self.next_output < known && (at_end && known == self.statics_count || self.next_output + SMOOTH_RADIUS < known) {
            let pause = self.pauses.as_mut().is_some_and(|p| p.is_pause(self.next_output, LOOKAHEAD_FRAMES, at_end));
            let out = self.smoothed(self.next_output, known - 1, pause);
            emit(&out);
            self.next_output += 1;
            while self.posteriors_base + SMOOTH_RADIUS < self.next_output && self.posteriors.len() > 1 {
                self.posteriors.pop_front();
                self.posteriors_base += 1;
            }
        }
    }

    /// Frame `i` smoothed over its neighbours; in a `pause` the detector heard, rest.
    fn smoothed(&self, i: usize, last: usize, pause: bool) -> FrameOutput {
        let mut groups = [0.0f32; PhoneGroup::COUNT];
        let mut jaw = 0.0;
        let mut total = 0.0;
        for (k, w) in self.model.kernel.iter().enumerate() {
            let j = (i as isize + k as isize - SMOOTH_RADIUS as isize).clamp(0, last as isize) as usize;
            let p = &self.posteriors[j - self.posteriors_base];
            for (g, v) in groups.iter_mut().zip(&p.groups) {
                *g += w * v;
            }
            jaw += w * p.jaw;
            total += w;
        }
        for g in &mut groups {
            *g /= total;
        }
        jaw /= total;
        // in a pause the face shows silence; the groups stay what the model heard, which is
        // what an aligned script is placed by
        let (shown, shown_jaw) = if pause { (PhoneGroup::Silence.one_hot(), 0.0) } else { (groups, jaw) };
        let mut shapes = [0.0f32; MouthShape::COUNT];
        for (g, p) in shown.iter().enumerate() {
            for s in 0..MouthShape::COUNT {
                shapes[s] += p * self.mixes[g][s];
            }
        }
        let scores = shape_scores(&shown, shown_jaw, &self.table, self.model.decision.jaw_weight);
        let level = self.posteriors[i - self.posteriors_base].level;
        FrameOutput { index: i as u64, groups, shapes, jaw: shown_jaw, scores, pause, level }
    }
}

/// Test signals shared by the module's tests.
#[cfg(test)]
pub(crate) mod test_signals {
    use super::super::audio::INTERNAL_RATE;

    /// A sustained vowel: a 110 Hz harmonic source through three formant resonators (an /a/ with
    /// F1 730 Hz, F2 1090 Hz, F3 2440 Hz), `seconds` long, between `pad` seconds of silence.
    pub fn vowel(seconds: f32, pad: f32, formants: [(f32, f32); 3]) -> Vec<f32> {
        let rate = INTERNAL_RATE as f32;
        let n = (seconds * rate) as usize;
        let pad = (pad * rate) as usize;
        let mut source: Vec<f32> = (0..n)
            .map(|i| {
                let t = i as f32 / rate;
                let vibrato = 110.0 * (1.0 + 0.01 * (2.0 * std::f32::consts::PI * 5.0 * t).sin());
                (1..36).map(|k| (2.0 * std::f32::consts::PI * vibrato * k as f32 * t).sin() / k as f32).sum::<f32>()
            })
            .collect();
        for (f, bw) in formants {
            let r = (-std::f32::consts::PI * bw / rate).exp();
            let c = 2.0 * r * (2.0 * std::f32::consts::PI * f / rate).cos();
            let (mut y1, mut y2) = (0.0f32, 0.0f32);
            for v in source.iter_mut() {
                let y = (1.0 - r) * *v + c * y1 - r * r * y2;
                y2 = y1;
                y1 = y;
                *v = y;
            }
        }
        let peak = source.iter().fold(0.0f32, |m, v| m.max(v.abs())).max(1e-9);
        let fade = (0.03 * rate) as usize;
        for (i, v) in source.iter_mut().enumerate() {
            let ramp = (i.min(n - 1 - i) as f32 / fade as f32).min(1.0);
            *v *= 0.3 / peak * ramp;
        }
        let mut out = vec![0.0; pad];
        out.extend(source);
        out.extend(std::iter::repeat_n(0.0, pad));
        out
    }

    /// The vowel /a/ of [`vowel`].
    pub const AA: [(f32, f32); 3] = [(730.0, 90.0), (1090.0, 110.0), (2440.0, 170.0)];
    /// The vowel /i/ (Peterson and Barney's averages for men).
    pub const IY: [(f32, f32); 3] = [(270.0, 60.0), (2290.0, 100.0), (3010.0, 170.0)];
    /// The vowel /u/.
    pub const UW: [(f32, f32); 3] = [(300.0, 60.0), (870.0, 80.0), (2240.0, 150.0)];
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::track::LipSyncTrack;

    #[test]
    fn the_builtin_model_loads_and_round_trips() {
        let model = ModelParams::builtin();
        assert_eq!(ModelParams::from_bytes(&model.to_bytes()).unwrap(), model);
        assert!(model.hidden() > 0);
        // English lines keep the English model; the other languages share the multilingual one
        assert_eq!(ModelParams::builtin_for(Language::English), model);
        let multilingual = ModelParams::builtin_for(Language::French);
        assert_ne!(multilingual, model);
        assert_eq!(ModelParams::from_bytes(&multilingual.to_bytes()).unwrap(), multilingual);
        for language in [Language::Spanish, Language::German, Language::Italian, Language::Portuguese] {
            assert_eq!(ModelParams::builtin_for(language), multilingual, "{language:?}");
        }
    }

    #[test]
    fn bad_model_files_are_typed_errors() {
        let bytes = ModelParams::builtin().to_bytes();
        assert!(matches!(ModelParams::from_bytes(b"nonsense bytes"), Err(ModelError::BadMagic)));
        assert!(matches!(ModelParams::from_bytes(&bytes[..bytes.len() / 2]), Err(ModelError::Truncated)));
        let mut nan = bytes.clone();
        let at = nan.len() - 4;
        nan[at..].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(matches!(ModelParams::from_bytes(&nan), Err(ModelError::NonFinite(_))));
    }

    #[test]
    fn silence_gives_rest() {
        let model = ModelParams::builtin();
        let mut noise_state = 1u32;
        let quiet_noise: Vec<f32> = (0..32000)
            .map(|_| {
                noise_state = noise_state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                ((noise_state >> 8) as f32 / (1u32 << 24) as f32 - 0.5) * 1e-4
            })
            .collect();
        for signal in [vec![0.0; 32000], quiet_noise] {
            let cues = LipSyncTrack::from_samples(&model, &signal).to_cues(30.0);
            assert!(cues.cues.iter().all(|c| c.shape == MouthShape::X), "{:?}", cues.cues);
        }
    }

    #[test]
    fn a_sustained_vowel_gives_an_open_shape() {
        let model = ModelParams::builtin();
        let signal = test_signals::vowel(1.2, 0.4, test_signals::AA);
        let track = LipSyncTrack::from_samples(&model, &signal);
        let middle: Vec<MouthShape> = (21..45).map(|k| track.shape_at_frame(k, 30.0)).collect();
        let open = middle.iter().filter(|s| matches!(s, MouthShape::C | MouthShape::D)).count();
        assert!(open * 10 >= middle.len() * 8, "{middle:?}");
        let jaw: f32 = track.frames[70..150].iter().map(|f| f.jaw).sum::<f32>() / 80.0;
        assert!(jaw > 0.4, "jaw {jaw}");
        // and the silence around it is at rest
        assert_eq!(track.shape_at_frame(3, 30.0), MouthShape::X);
    }

    #[test]
    fn a_pause_the_detector_hears_shows_rest_and_keeps_the_models_groups() {
        // a vowel, 0.8 s of quiet noise (40 dB under the vowel), a vowel: once the detector has
        // adapted to the noise (about 0.2 s) the pause's frames are a pause, shown as rest (X,
        // jaw closed), while the groups stay what the model heard; the vowels are no pause
        let model = ModelParams::builtin();
        let vowel = test_signals::vowel(0.5, 0.0, test_signals::AA);
        let mut state = 9u32;
        let noise: Vec<f32> = (0..12800)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 17;
                state ^= state << 5;
                (state as f32 / u32::MAX as f32 - 0.5) * 0.006
            })
            .collect();
        let signal: Vec<f32> = vowel.iter().chain(&noise).chain(&vowel).copied().collect();
        let track = LipSyncTrack::from_samples(&model, &signal);
        let (start, end) = (50, 130);
        assert!(track.frames[start + 30..end - 5].iter().all(|f| f.pause), "the adapted pause is a pause");
        for f in track.frames.iter().filter(|f| f.pause) {
            assert!(f.shapes[MouthShape::X.index()] > 0.99 && f.jaw == 0.0, "{f:?}");
            assert!(f.groups.iter().all(|&g| g < 1.0), "the model's groups, not a one-hot: {f:?}");
        }
        assert!(track.frames[5..45].iter().chain(&track.frames[end + 5..end + 45]).all(|f| !f.pause), "the vowels are not");
    }

    #[test]
    fn weights_are_a_distribution() {
        let model = ModelParams::builtin();
        let track = LipSyncTrack::from_samples(&model, &test_signals::vowel(0.5, 0.2, test_signals::AA));
        for f in &track.frames {
            let sum: f32 = f.shapes.iter().sum();
            assert!((sum - 1.0).abs() < 1e-4 && f.shapes.iter().all(|w| *w >= 0.0));
            assert!((0.0..=1.0).contains(&f.jaw));
        }
    }
}
