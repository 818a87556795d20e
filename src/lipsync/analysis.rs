//! [`LipSync`]: the one entry point of the analysis. A builder holds the options (the model, a
//! speaker calibration, the line's script, the alignment's constants, the line's language) and
//! analyses a source ([`SpeechSource`]: a file, bytes in memory, a reader, 16 kHz samples, or an
//! opened [`MonoStream`]) to a [`LipSyncTrack`], from which a [`MouthCurve`] and mouth cues
//! come. Where only the curve or the cues are wanted and there is no script,
//! [`LipSync::curve`] and [`LipSync::cues`] stream the audio in bounded memory instead of
//! holding the whole track.
//!
//! Imports the readers, the model, the track, the curve and the alignment; nothing imports it
//! but the callers (batch, player, cutscene sources, export, the CLI).

use std::borrow::Cow;
use std::io::{Cursor, Read};
use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use super::align::{AlignParams, AlignmentReport};
use super::audio::{MonoStream, Sniffed};
use super::calibration::SpeakerCalibration;
use super::coded::AudioError;
use super::cues::CueTrack;
use super::curve::MouthCurve;
use super::features::HOP;
use super::language::{Language, LanguageError};
use super::model::{FrameOutput, ModelParams};
use super::track::{AudioAnalysis, LipSyncTrack, StreamingCues, analyze_samples_with};
use super::transcript::{Transcript, TranscriptError};

/// Where the audio of an analysis comes from. Every variant but [`SpeechSource::Samples`] is
/// decoded by content (WAV, Ogg Vorbis, FLAC or MP3) and resampled to 16 kHz as it streams.
pub enum SpeechSource<'a> {
    /// An audio file on disk.
    File(PathBuf),
    /// A whole audio file held in memory (embedded in a binary, read through an asset reader).
    Bytes(Arc<[u8]>),
    /// A reader of an audio file's bytes.
    Reader(Box<dyn Read + Send + Sync>),
    /// Mono samples at 16 kHz (the model's rate), already decoded.
    Samples(Cow<'a, [f32]>),
}

impl std::fmt::Debug for SpeechSource<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SpeechSource::File(path) => f.debug_tuple("File").field(path).finish(),
            SpeechSource::Bytes(bytes) => write!(f, "Bytes({} bytes)", bytes.len()),
            SpeechSource::Reader(_) => f.write_str("Reader(..)"),
            SpeechSource::Samples(samples) => write!(f, "Samples({} samples)", samples.len()),
        }
    }
}

impl From<PathBuf> for SpeechSource<'_> {
    fn from(path: PathBuf) -> Self {
        SpeechSource::File(path)
    }
}

impl From<&Path> for SpeechSource<'_> {
    fn from(path: &Path) -> Self {
        SpeechSource::File(path.to_path_buf())
    }
}

impl From<&PathBuf> for SpeechSource<'_> {
    fn from(path: &PathBuf) -> Self {
        SpeechSource::File(path.clone())
    }
}

impl From<Arc<[u8]>> for SpeechSource<'_> {
    fn from(bytes: Arc<[u8]>) -> Self {
        SpeechSource::Bytes(bytes)
    }
}

impl From<Vec<u8>> for SpeechSource<'_> {
    fn from(bytes: Vec<u8>) -> Self {
        SpeechSource::Bytes(bytes.into())
    }
}

impl<'a> From<&'a [f32]> for SpeechSource<'a> {
    fn from(samples: &'a [f32]) -> Self {
        SpeechSource::Samples(Cow::Borrowed(samples))
    }
}

impl<'a> From<&'a Vec<f32>> for SpeechSource<'a> {
    fn from(samples: &'a Vec<f32>) -> Self {
        SpeechSource::Samples(Cow::Borrowed(samples))
    }
}

impl From<Vec<f32>> for SpeechSource<'_> {
    fn from(samples: Vec<f32>) -> Self {
        SpeechSource::Samples(Cow::Owned(samples))
    }
}

/// What an analysis made, and with a script how the alignment went.
#[derive(Clone, Debug, PartialEq)]
pub struct LipSyncOutput<T = LipSyncTrack> {
    /// The analysis: a [`LipSyncTrack`] from [`LipSync::analyze`], a [`MouthCurve`] from
    /// [`LipSync::curve`], a [`CueTrack`] from [`LipSync::cues`].
    pub output: T,
    /// With a script: where it was followed and where, and why, the analysis without it stayed.
    pub alignment: Option<AlignmentReport>,
}

impl<T> LipSyncOutput<T> {
    /// The same alignment with the output converted.
    pub fn map<U>(self, f: impl FnOnce(T) -> U) -> LipSyncOutput<U> {
        LipSyncOutput { output: f(self.output), alignment: self.alignment }
    }
}

/// The lip-sync analysis of one voice line: options, then one of the `analyze`/`curve`/`cues`
/// calls on a source.
///
/// ```
/// use bevy_sketch_face::lipsync::{LipSync, Transcript};
/// # let samples = vec![0.0f32; 16_000];
/// let line = LipSync::new().with_transcript(Transcript::parse("Hello there.").unwrap());
/// let result = line.analyze(&samples).unwrap();
/// let cues = result.output.to_cues(30.0);
/// assert!(result.alignment.is_some() && !cues.cues.is_empty());
/// ```
#[derive(Clone, Debug)]
pub struct LipSync {
    /// A model given instead of the shipped one for the line's language.
    model: Option<Arc<ModelParams>>,
    calibration: Option<SpeakerCalibration>,
    /// Set per line by the batch.
    pub(super) transcript: Option<Transcript>,
    /// Constants given instead of the line's language's defaults.
    align: Option<AlignParams>,
    language: Language,
}

impl Default for LipSync {
    fn default() -> Self {
        LipSync::new()
    }
}

/// The shipped model for `language` ([`ModelParams::builtin_for`]), decoded once per process.
fn builtin_model(language: Language) -> Arc<ModelParams> {
    static ENGLISH: OnceLock<Arc<ModelParams>> = OnceLock::new();
    static OTHERS: OnceLock<Arc<ModelParams>> = OnceLock::new();
    let cell = if language == Language::English { &ENGLISH } else { &OTHERS };
    cell.get_or_init(|| Arc::new(ModelParams::builtin_for(language))).clone()
}

impl LipSync {
    /// The shipped model, no calibration, no script, English.
    pub fn new() -> LipSync {
        LipSync { model: None, calibration: None, transcript: None, align: None, language: Language::default() }
    }

    /// Analyses with `model` instead of the shipped one for the line's language (a retrained
    /// model, see `train`).
    pub fn with_model(mut self, model: impl Into<Arc<ModelParams>>) -> LipSync {
        self.model = Some(model.into());
        self
    }

    /// Adapts the model to one speaker (see [`SpeakerCalibration`]).
    pub fn with_calibration(mut self, calibration: SpeakerCalibration) -> LipSync {
        self.calibration = Some(calibration);
        self
    }

    /// Aligns the line's script to the audio (see [`AlignParams`](super::AlignParams)): where it fits, shapes and
    /// jaw follow its phones and every P, B and M closes the lips; where it does not, the
    /// analysis without it stays, and [`LipSyncOutput::alignment`] says where and why.
    pub fn with_transcript(mut self, transcript: Transcript) -> LipSync {
        self.transcript = Some(transcript);
        self
    }

    /// The alignment's constants instead of the line's language's defaults
    /// ([`AlignParams::for_language`]; they are tuned, see [`AlignParams`]).
    pub fn with_align_params(mut self, params: AlignParams) -> LipSync {
        self.align = Some(params);
        self
    }

    /// The alignment's constants: the given ones, or the line's language's defaults.
    pub fn align_params(&self) -> AlignParams {
        self.align.unwrap_or_else(|| AlignParams::for_language(self.language))
    }

    /// Aligns the script `text`, read in the line's language (so set [`LipSync::with_language`]
    /// first): [`Transcript::parse_in`] and [`LipSync::with_transcript`] in one call.
    pub fn with_script(self, text: &str) -> Result<LipSync, TranscriptError> {
        let transcript = Transcript::parse_in(text, self.language)?;
        Ok(self.with_transcript(transcript))
    }

    /// The language of the line, as a BCP-47 tag (`"en"`, `"fr-CA"`): its script is read with
    /// that language's lexicon and spelling ([`LipSync::with_script`],
    /// [`Transcript::parse_in`]), and it picks the shipped model ([`ModelParams::builtin_for`])
    /// and the alignment's defaults ([`AlignParams::for_language`]) unless others are given.
    /// An unsupported tag is an error naming the supported ones ([`Language::SUPPORTED`]).
    pub fn with_language(mut self, tag: &str) -> Result<LipSync, LanguageError> {
        self.language = Language::from_tag(tag)?;
        Ok(self)
    }

    /// The language of the line.
    pub fn language(&self) -> Language {
        self.language
    }

    /// The script, when one was given.
    pub fn transcript(&self) -> Option<&Transcript> {
        self.transcript.as_ref()
    }

    /// The model the analysis runs: the given one, or the shipped one for the line's language
    /// ([`ModelParams::builtin_for`]), with the calibration applied. A calibration is fitted
    /// against one model, so fit it against this one ([`SpeakerCalibration::fit`]).
    pub fn model(&self) -> Arc<ModelParams> {
        let model = self.model.clone().unwrap_or_else(|| builtin_model(self.language));
        match &self.calibration {
            Some(calibration) => Arc::new(calibration.apply(&model)),
            None => model,
        }
    }

    /// Analyses `source` to a whole [`LipSyncTrack`] (140 bytes per 10 ms), aligned to the
    /// script when there is one.
    pub fn analyze<'a>(&self, source: impl Into<SpeechSource<'a>>) -> Result<LipSyncOutput, AudioError> {
        let mut frames = Vec::new();
        let duration = stream_frames(&self.model(), source.into(), &mut frames)?;
        Ok(self.aligned(LipSyncTrack { frames, duration }))
    }

    /// [`LipSync::analyze`] of 16 kHz mono samples (nothing to decode, so nothing can fail).
    pub fn analyze_samples(&self, samples: &[f32]) -> LipSyncOutput {
        self.aligned(LipSyncTrack::from_samples(&self.model(), samples))
    }

    /// [`LipSync::analyze`] of an opened stream (for example a WAV-only [`MonoStream::new`] over
    /// a reader that is not `Send`).
    pub fn analyze_stream<R: Read>(&self, stream: MonoStream<R>) -> Result<LipSyncOutput, AudioError> {
        let mut frames = Vec::new();
        let duration = stream_into(&self.model(), stream, &mut frames)?;
        Ok(self.aligned(LipSyncTrack { frames, duration }))
    }

    /// Analyses `source` to the [`MouthCurve`] playback keeps (20 bytes per 10 ms). Without a
    /// script the audio streams into the curve and the whole track is never held; with one the
    /// alignment needs it, until this returns.
    pub fn curve<'a>(&self, source: impl Into<SpeechSource<'a>>) -> Result<LipSyncOutput<MouthCurve>, AudioError> {
        let source = source.into();
        if self.transcript.is_some() {
            return Ok(self.analyze(source)?.map(|track| MouthCurve::from(&track)));
        }
        let mut curve = MouthCurve::with_duration(0.0);
        let duration = stream_frames(&self.model(), source, &mut curve)?;
        curve.set_duration(duration);
        Ok(LipSyncOutput { output: curve, alignment: None })
    }

    /// Analyses `source` to mouth cues at `fps`. Without a script in bounded memory whatever the
    /// length (a 2-hour file holds a few frames and the cues), equal to
    /// [`LipSyncTrack::to_cues`] of the whole track.
    pub fn cues<'a>(&self, source: impl Into<SpeechSource<'a>>, fps: f64) -> Result<LipSyncOutput<CueTrack>, AudioError> {
        let source = source.into();
        if self.transcript.is_some() {
            return Ok(self.analyze(source)?.map(|track| track.to_cues(fps)));
        }
        let mut cues = StreamingCues::new(fps);
        let duration = stream_frames(&self.model(), source, &mut cues)?;
        Ok(LipSyncOutput { output: cues.finish(duration), alignment: None })
    }

    /// The track with the script aligned to it, when there is one.
    fn aligned(&self, mut track: LipSyncTrack) -> LipSyncOutput {
        let alignment = self.transcript.as_ref().map(|t| track.apply_transcript(t, &self.align_params()));
        LipSyncOutput { output: track, alignment }
    }
}

/// Where analysed frames go: the whole track's frames, or (streaming) a curve or cues.
trait FrameSink {
    /// Room for `frames` frames, as the header announces.
    fn reserve(&mut self, frames: usize);
    /// The next 10 ms frame.
    fn push(&mut self, frame: &FrameOutput);
}

impl FrameSink for Vec<FrameOutput> {
    fn reserve(&mut self, frames: usize) {
        Vec::reserve(self, frames);
    }
    fn push(&mut self, frame: &FrameOutput) {
        Vec::push(self, *frame);
    }
}

impl FrameSink for MouthCurve {
    fn reserve(&mut self, frames: usize) {
        MouthCurve::reserve(self, frames);
    }
    fn push(&mut self, frame: &FrameOutput) {
        MouthCurve::push(self, frame);
    }
}

impl FrameSink for StreamingCues {
    fn reserve(&mut self, _frames: usize) {}
    fn push(&mut self, frame: &FrameOutput) {
        StreamingCues::push(self, frame);
    }
}

/// Runs `model` over an opened `stream` into `sink`; returns the audio's length.
fn stream_into<R: Read>(model: &ModelParams, stream: MonoStream<R>, sink: &mut impl FrameSink) -> Result<f64, AudioError> {
    let analysis = AudioAnalysis::new(model, stream);
    sink.reserve(analysis.frames_to_reserve());
    analysis.run(|f| sink.push(f))
}

/// Opens `source` (decoding by content) and runs `model` over it into `sink`; returns the
/// audio's length. The one place a source is opened.
fn stream_frames(model: &ModelParams, source: SpeechSource<'_>, sink: &mut impl FrameSink) -> Result<f64, AudioError> {
    match source {
        SpeechSource::File(path) => stream_into(model, MonoStream::open(path)?, sink),
        SpeechSource::Bytes(bytes) => stream_into(model, MonoStream::<Sniffed<_>>::any_format(Cursor::new(bytes))?, sink),
        SpeechSource::Reader(reader) => stream_into(model, MonoStream::<Sniffed<_>>::any_format(reader)?, sink),
        SpeechSource::Samples(samples) => {
            sink.reserve(samples.len() / HOP + 1);
            Ok(analyze_samples_with(model, &samples, |f| sink.push(f)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lipsync::align::{FallbackReason, StretchSource};
    use crate::lipsync::model::test_signals;

    fn wav_bytes(samples: &[f32]) -> Vec<u8> {
        let mut bytes = Cursor::new(Vec::new());
        let spec = hound::WavSpec { channels: 1, sample_rate: 16_000, bits_per_sample: 16, sample_format: hound::SampleFormat::Int };
        let mut w = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for s in samples {
            w.write_sample((s * 32767.0) as i16).unwrap();
        }
        w.finalize().unwrap();
        bytes.into_inner()
    }

    #[test]
    fn every_source_gives_the_same_track_curve_and_cues() {
        let samples = test_signals::vowel(0.8, 0.3, test_signals::AA);
        let bytes = wav_bytes(&samples);
        let line = LipSync::new();
        let from_samples = line.analyze(&samples).unwrap().output;
        let from_bytes = line.analyze(bytes.clone()).unwrap().output;
        let from_reader = line.analyze(SpeechSource::Reader(Box::new(Cursor::new(bytes.clone())))).unwrap().output;
        let from_stream = line.analyze_stream(MonoStream::new(Cursor::new(bytes.clone())).unwrap()).unwrap().output;
        // 16-bit WAV quantises the samples, so decoded sources agree with one another exactly
        assert_eq!(from_bytes, from_reader);
        assert_eq!(from_bytes, from_stream);
        assert_eq!(from_samples.frames.len(), from_bytes.frames.len());
        let curve = line.curve(bytes.clone()).unwrap().output;
        assert_eq!(curve, MouthCurve::from(&from_bytes));
        let cues = line.cues(bytes.clone(), 30.0).unwrap();
        assert_eq!(cues.output, from_bytes.to_cues(30.0));
        assert!(cues.alignment.is_none());
        assert!(line.analyze(b"not audio".to_vec()).is_err());
    }

    #[test]
    fn a_script_aligns_and_reports_in_every_output() {
        let samples = test_signals::vowel(0.8, 0.3, test_signals::AA);
        let line = LipSync::new().with_transcript(Transcript::parse("ah").unwrap());
        let track = line.analyze(&samples).unwrap();
        let report = track.alignment.clone().expect("a script gives a report");
        assert!((report.duration - track.output.duration).abs() < 1e-12);
        let curve = line.curve(&samples).unwrap();
        assert_eq!(curve.output, MouthCurve::from(&track.output));
        assert_eq!(curve.alignment, Some(report.clone()));
        let cues = line.cues(&samples, 24.0).unwrap();
        assert_eq!(cues.output, track.output.to_cues(24.0));
        assert_eq!(cues.alignment, Some(report));
    }

    #[test]
    fn a_calibration_changes_the_model_and_a_neutral_one_does_not() {
        let samples = test_signals::vowel(0.8, 0.3, test_signals::AA);
        let plain = LipSync::new().analyze(&samples).unwrap().output;
        let neutral = SpeakerCalibration::neutral(&ModelParams::builtin());
        assert_eq!(LipSync::new().with_calibration(neutral.clone()).analyze(&samples).unwrap().output, plain);
        let mut shifted = neutral;
        shifted.jaw_bias = 3.0;
        let calibrated = LipSync::new().with_calibration(shifted).analyze(&samples).unwrap().output;
        assert_ne!(calibrated, plain);
    }

    /// A line whose first 3 seconds are silence aligns as the line itself does, 3 s later (the
    /// leading pause takes any length).
    #[test]
    fn three_seconds_of_leading_silence_align() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/audio/kiko_hello.wav");
        let samples = crate::lipsync::audio::read_wav_16k(&path).unwrap();
        let script = "Hello! I'm Kiko. Draw my eyes and my mouth with three quick strokes, and give me your voice.";
        let line = LipSync::new().with_transcript(Transcript::parse(script).unwrap());
        let plain = line.analyze(&samples).unwrap().alignment.unwrap();
        let mut padded = vec![0.0f32; 3 * 16_000];
        padded.extend_from_slice(&samples);
        let late = line.analyze(&padded).unwrap().alignment.unwrap();
        println!("as recorded: {}; 3 s later: {}", plain.summary(), late.summary());
        // the per-line group prior sees 3 s more silence, which moves a few word fits (0.4 s of
        // fallback becomes 0.6 s on this line)
        assert!(late.fallback_seconds() <= plain.fallback_seconds() + 0.3, "{}", late.summary());
        assert_eq!(late.words.len(), plain.words.len());
        for (a, b) in plain.words.iter().zip(&late.words) {
            assert!((b.start - a.start - 3.0).abs() <= 0.03, "{a:?} vs {b:?}");
        }
        // the report counts speech, not audio: the 3 s of silence add audio but no speech, so
        // the share of the speech from the script stays while the share of the audio rises
        let ((speech, followed), (late_speech, late_followed)) = (plain.speech_seconds(), late.speech_seconds());
        assert!(speech > 3.0 && speech < plain.duration, "{speech} s of speech in {} s", plain.duration);
        // (the per-line prior moves a few frames' silence probability: 5.64 s and 5.77 s measured)
        assert!((late_speech - speech).abs() <= 0.2, "{late_speech} against {speech}");
        assert!(followed <= speech && late_followed <= late_speech);
        assert!((late_followed / late_speech - followed / speech).abs() <= 0.1);
        assert!(late.summary().contains("% of the"), "{}", late.summary());
    }

    /// A two-minute line (the demo line 17 times, 0.3 s apart, with its script 17 times) aligns
    /// whole (once more than 20 M frame x phone pairs fell back as `TooLongToAlign`), and every
    /// copy aligns as the line alone does. (`align`'s unit tests check the search in blocks.)
    #[test]
    fn a_two_minute_line_aligns() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/audio/kiko_hello.wav");
        let samples = crate::lipsync::audio::read_wav_16k(&path).unwrap();
        let script = "Hello! I'm Kiko. Draw my eyes and my mouth with three quick strokes, and give me your voice.";
        let plain = LipSync::new().with_transcript(Transcript::parse(script).unwrap()).analyze(&samples).unwrap().alignment.unwrap();
        const COPIES: usize = 17;
        let gap = 0.3 * 16_000.0;
        let mut long = Vec::new();
        for _ in 0..COPIES {
            long.extend_from_slice(&samples);
            long.extend(std::iter::repeat_n(0.0f32, gap as usize));
        }
        let seconds = long.len() as f64 / 16_000.0;
        assert!(seconds >= 120.0, "{seconds} s");
        let line = LipSync::new().with_transcript(Transcript::parse(&[script; COPIES].join(" ")).unwrap());
        let report = line.analyze(&long).unwrap().alignment.unwrap();
        println!("one line: {}; {COPIES} copies ({seconds:.1} s): {}", plain.summary(), report.summary());
        assert!(
            !report.stretches.iter().any(|s| matches!(s.source, StretchSource::Fallback(FallbackReason::TooLongToAlign | FallbackReason::ScriptTooLong))),
            "{}",
            report.summary()
        );
        // the script's words (a disfluency placed between them may differ from copy to copy)
        let scripted = |r: &AlignmentReport| r.words.iter().filter(|w| w.inserted.is_none()).copied().collect::<Vec<_>>();
        let (one, all) = (scripted(&plain), scripted(&report));
        assert_eq!(all.len(), COPIES * one.len());
        let period = (samples.len() as f64 + gap) / 16_000.0;
        for (i, b) in all.iter().enumerate() {
            let a = &one[i % one.len()];
            let offset = (i / one.len()) as f64 * period;
            assert!((b.start - a.start - offset).abs() <= 0.03, "word {i}: {a:?} vs {b:?}");
        }
        // the per-line prior differs a little from the line alone's; the copies fit as it does
        assert!(report.fallback_seconds() <= COPIES as f64 * (plain.fallback_seconds() + 0.3), "{}", report.summary());
    }

    #[test]
    fn languages_are_checked() {
        assert_eq!(LipSync::new().with_language("en-GB").unwrap().language(), Language::English);
        assert_eq!(LipSync::new().with_language("fr-CA").unwrap().language(), Language::French);
        let error = LipSync::new().with_language("nl").unwrap_err();
        assert!(matches!(error, LanguageError::Unsupported { ref tag } if tag == "nl"), "{error}");
        // the script is read in the line's language: French spelling, not English
        let line = LipSync::new().with_language("fr").unwrap().with_script("Bonjour, l'Arnaudière.").unwrap();
        let words: Vec<&str> = line.transcript().unwrap().words.iter().map(|w| w.text.as_str()).collect();
        assert_eq!(words, ["bonjour", "l'", "arnaudière"]);
    }

    #[test]
    fn the_language_picks_the_model_and_the_constants_unless_given() {
        let english = LipSync::new();
        let french = LipSync::new().with_language("fr").unwrap();
        assert_eq!(*english.model(), ModelParams::builtin());
        assert_eq!(*french.model(), ModelParams::builtin_for(Language::French));
        assert_eq!(english.align_params(), AlignParams::default());
        assert_eq!(french.align_params(), AlignParams::for_language(Language::French));
        assert_eq!(french.align_params().heard_closure_reach, 1);
        // given ones win, whatever the language
        let given = AlignParams { poor_fit: -1.0, ..AlignParams::default() };
        let custom = LipSync::new().with_model(ModelParams::builtin()).with_align_params(given).with_language("fr").unwrap();
        assert_eq!(*custom.model(), ModelParams::builtin());
        assert_eq!(custom.align_params(), given);
    }
}
