//! Lip-sync: from a speech recording (or a live voice) to weights of the nine mouth shapes
//! ([`crate::face::MouthShape`], Rhubarb's A-H and X) plus a jaw-openness channel, from the audio
//! alone or helped by the line's script. Free of ECS types; the Bevy layer drives a `FacePose` from a [`LipSyncTrack`].
//!
//! - `audio`: WAV decoding (PCM 8-32 bit, float 32, any channels and rate) and resampling to
//!   16 kHz, streamed in bounded memory, with typed errors; the format chosen by content.
//! - `coded`: Ogg Vorbis, FLAC and MP3 decoding (`symphonia`), format detection, and
//!   [`AudioError`], every reader's error.
//! - `samples`: the one rule for raw samples (non-finite ones silenced, huge ones clipped).
//!
//!   Readers import one way: `samples` <- `coded` <- `audio`.
//! - `analysis`: [`LipSync`], the one entry point: options (model, calibration, script,
//!   language) and a source ([`SpeechSource`]) to a [`LipSyncTrack`], a [`MouthCurve`] or cues.
//! - `language`: [`Language`], a line's language from its BCP-47 tag.
//! - `batch`: many files to cues on several threads (the `sketch-face lipsync` command).
//! - `features`: 10 ms frames of MFCCs, energy, zero-crossing rate and voicing.
//! - `model`: a small perceptron over stacked frames -> phone-group probabilities and jaw,
//!   co-articulation smoothing, shape weights and decision scores.
//! - `pauses`: WebRTC's voice-activity detector, level-normalised; frames inside a pause it
//!   hears show rest (real pauses hold breaths and noise the model hears as speech).
//! - `track`: [`LipSyncTrack`], readable at any frame rate and as mouth cues.
//! - `lexicon`: words to phones (CMUdict for English, gruut's Wiktionary lexicons in IPA for
//!   French, Spanish, German, Italian and Portuguese, and letter-to-sound rules learned from each).
//! - `ipa`: the phone inventory over IPA and each phone's mouth (ARPAbet mouth phones).
//! - `transcript`: a line's script (numbers, punctuation, disfluencies, non-speech, inline
//!   pronunciations) as words with phones, in its language; `spelling`: every language's number
//!   words, elisions and filled pauses.
//! - `align`: the script's phones placed on the audio, with a per-stretch fallback to the
//!   no-transcript analysis where they do not fit.
//! - `curve`: [`MouthCurve`], the compact form playback keeps (shape weights and jaw, 16-bit).
//! - `cues`: Rhubarb TSV / JSON / XML cue files.
//! - `calibration`: adapting the model to one speaker from a few labelled seconds (RON).
//! - `stream`: live analysis of pushed audio chunks with a fixed latency under 100 ms.
//! - [`score`] (feature `training`): the benchmark metrics of the shared benchmark protocol (README, Benchmarks), section 2.
//! - [`train`] (feature `training`): fitting the model (used by `tools/research/train_lipsync.rs`).
//! - `player`: the Bevy layer (the only file here that uses ECS types): analysis on the async
//!   compute pool, events when it ends, and a component driving `FacePose::mouth_shapes` in step
//!   with the audio clock.
//!
//! The shipped models were trained only on synthetic speech: `assets/lipsync/lipsync_model.bin`,
//! for English lines, on espeak-ng, Flite and Festival English (`tools/gen_espeak_corpus.py`,
//! `tools/gen_festival_corpus.py`); `assets/lipsync/lipsync_model_multilingual.bin`, for the
//! other languages' lines, on the same plus espeak-ng in five languages
//! (`tools/gen_espeak_multilingual.py`). The line's language picks one (`ModelParams::builtin_for`).
//!
//! May import `face`, `io` and `rng`; `player` also `runtime`, whose `LipSyncLayer` it writes.

pub(crate) mod align;
pub(crate) mod analysis;
pub(crate) mod audio;
pub(crate) mod batch;
pub(crate) mod calibration;
pub(crate) mod coded;
pub(crate) mod cues;
pub(crate) mod curve;
pub(crate) mod features;
pub(crate) mod ipa;
pub(crate) mod language;
pub(crate) mod lexicon;
pub(crate) mod model;
pub(crate) mod pauses;
pub(crate) mod phones;
pub(crate) mod samples;
mod spelling;
#[cfg(feature = "bevy")]
pub(crate) mod player;
#[cfg(feature = "training")]
pub mod score;
pub(crate) mod stream;
pub(crate) mod transcript;
pub(crate) mod track;
#[cfg(feature = "training")]
pub mod train;

pub use align::{AlignParams, AlignmentReport, FallbackReason, Insertion, Stretch, StretchSource};
pub use analysis::{SpeechSource, LipSync, LipSyncOutput};
pub use language::{Language, LanguageError};
pub use audio::MonoStream;
pub use coded::{AudioError, AudioFormat, SUPPORTED_FORMATS};
pub use calibration::SpeakerCalibration;
#[cfg(feature = "bevy")]
pub use calibration::SpeakerCalibrationLoader;
pub use cues::{CueError, CueTrack, MouthCue};
pub use curve::{CurveFile, CurveFileError, MouthCurve};
pub use model::{FrameOutput, ModelParams};
#[cfg(feature = "bevy")]
pub use player::{
    LipSyncAnalysis, LipSyncAnalysisFailed, LipSyncFailed, LipSyncPlayback, LipSyncPlugin, LipSyncReady, LipSyncSourceError,
    LipSyncSystems, LiveVoiceMouth, VoiceEnded, VoiceSamples,
};
pub use stream::LiveLipSync;
pub use track::{LipSyncTrack, MouthWeights, StreamingCues};
pub use transcript::{Transcript, TranscriptError};
pub use lexicon::Lexicon;
pub use align::{AlignedPhone, AlignedWord, apply_transcript};
pub use audio::{AudioInfo, INTERNAL_RATE, Sniffed, StreamResampler, WavInfo, decode_mono_16k, decode_mono_native, read_wav_16k, resample};
pub use batch::{LineError, LineResult, ListError, analyze_lines, default_jobs, find_audio_files, script_beside};
pub use calibration::CalibrationError;
pub use cues::{shape_at, write_atomic};
pub use features::{FrameFeatures, FrontEnd};
pub use ipa::{IpaPhone, inventory, parse, phone};
pub use lexicon::{LexiconError, PhoneSource, held_back};
pub use model::{Analyzer, DecisionParams, ModelError, Normalizer, dot};
pub use phones::{ARPABET, Phone, PhoneGroup, PhoneInterval, PhoneParseError, is_closed, is_vowel, parse_phones, phone_at, phone_openness, shape_openness};
pub use transcript::{PauseHint, ScriptWord, WordKind};
pub use track::DEFAULT_FPS;
