//! Turning a cutscene document and the files it names into a [`PreparedCutscene`]: the audio's
//! length, the lip-sync curve (analysed, from a cue file, or from a cache that is valid while the
//! audio's content hash matches), the speaker calibration and the transition library.
//!
//! The files are read by the caller into [`CutsceneInputs`] (from disk with
//! [`CutsceneInputs::read_from_disk`], or through Bevy's asset reader by the asset loader), so
//! this step is the same everywhere and needs no file system.

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::io::RonDocument;
use crate::lipsync::align::summary_of;
use crate::lipsync::{CueTrack, Language, LipSync, ModelParams, MonoStream, MouthCurve, SpeakerCalibration, Stretch, Transcript};
use crate::timeline::library::TransitionLibrary;

use super::document::{Cutscene, CutsceneError, LipSyncSource};
use super::prepared::PreparedCutscene;

/// The bytes of every file a cutscene names (each `None` when the cutscene names none).
#[derive(Clone, Debug, Default)]
pub struct CutsceneInputs {
    /// The voice line.
    pub audio: Option<Vec<u8>>,
    /// The speaker calibration (`LipSyncSource::Analyze`).
    pub calibration: Option<Vec<u8>>,
    /// The analysis cache, when it exists (`LipSyncSource::Analyze`): a missing cache is no error.
    pub cache: Option<Vec<u8>>,
    /// The cue file (`LipSyncSource::Cues`).
    pub cues: Option<Vec<u8>>,
    /// The transition library.
    pub transitions: Option<Vec<u8>>,
}

/// A path a cutscene names, and what it is for (for loaders that read the files themselves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// The voice line (required when named).
    Audio,
    /// A speaker calibration (required when named).
    Calibration,
    /// The analysis cache (optional: absent means "analyse").
    Cache,
    /// A cue file (required when named).
    Cues,
    /// A transition library (required when named).
    Transitions,
}

/// What preparing produced besides the cutscene.
#[derive(Clone, Debug, Default)]
pub struct PrepareReport {
    /// The audio's content hash (BLAKE3), when there is audio.
    pub audio_hash: Option<[u8; 32]>,
    /// With a transcript: how much of the line followed the script (the alignment's summary).
    pub alignment: Option<String>,
    /// With a transcript: the stretches of the line that followed it and those that fell back
    /// to the analysis without it, and why (from the analysis or its cache).
    pub stretches: Vec<Stretch>,
    /// Whether the lip-sync came from a valid cache (no analysis ran).
    pub cache_hit: bool,
    /// A fresh cache to write (its path as written in the cutscene, and its bytes) when the
    /// cutscene names a cache that was missing or stale. Tools write it; the asset loader cannot.
    pub cache_update: Option<(String, Vec<u8>)>,
}

impl Cutscene {
    /// Every file this cutscene names, as written, with what it is for.
    pub fn inputs(&self) -> Vec<(InputKind, String)> {
        let mut out = Vec::new();
        if let Some(audio) = &self.audio {
            out.push((InputKind::Audio, audio.clone()));
        }
        match &self.lip_sync {
            LipSyncSource::None => {}
            LipSyncSource::Analyze { calibration, cache } => {
                if let Some(c) = calibration {
                    out.push((InputKind::Calibration, c.clone()));
                }
                if let Some(c) = cache {
                    out.push((InputKind::Cache, c.clone()));
                }
            }
            LipSyncSource::Cues { file } => out.push((InputKind::Cues, file.clone())),
        }
        if let Some(t) = &self.transitions {
            out.push((InputKind::Transitions, t.clone()));
        }
        out
    }
}

impl CutsceneInputs {
    /// Reads every file `cutscene` names, relative to `cutscene_path`'s folder. A missing
    /// required file is an error naming it; a missing cache is not.
    pub fn read_from_disk(cutscene: &Cutscene, cutscene_path: &Path) -> Result<CutsceneInputs, CutsceneError> {
        let mut inputs = CutsceneInputs::default();
        for (kind, written) in cutscene.inputs() {
            let path = cutscene.resolve(cutscene_path, &written);
            let bytes = match std::fs::read(&path) {
                Ok(bytes) => Some(bytes),
                Err(e) if kind == InputKind::Cache && e.kind() == std::io::ErrorKind::NotFound => None,
                Err(source) => return Err(CutsceneError::Io { path, source }),
            };
            inputs.set(kind, bytes);
        }
        Ok(inputs)
    }

    /// Stores the bytes of one input.
    pub fn set(&mut self, kind: InputKind, bytes: Option<Vec<u8>>) {
        match kind {
            InputKind::Audio => self.audio = bytes,
            InputKind::Calibration => self.calibration = bytes,
            InputKind::Cache => self.cache = bytes,
            InputKind::Cues => self.cues = bytes,
            InputKind::Transitions => self.transitions = bytes,
        }
    }
}

fn text(bytes: &[u8], what: &str, path: &str) -> Result<String, CutsceneError> {
    String::from_utf8(bytes.to_vec())
        .map_err(|_| CutsceneError::LipSync(format!("{what} {path} is not UTF-8 text")))
}

/// The lip-sync analysis a cutscene asks for: the shipped model, its speaker calibration (read
/// from `inputs`) and its transcript. What preparing, the bake's cues and the studio all run, so
/// a line is analysed the same way wherever it is played or exported.
pub fn lip_sync_options(cutscene: &Cutscene, inputs: &CutsceneInputs) -> Result<LipSync, CutsceneError> {
    let mut options = LipSync::new();
    if let LipSyncSource::Analyze { calibration: Some(path), .. } = &cutscene.lip_sync {
        let bytes = inputs
            .calibration
            .as_deref()
            .ok_or_else(|| CutsceneError::LipSync(format!("the speaker calibration {path} was not read")))?;
        let calibration = SpeakerCalibration::from_ron(&text(bytes, "speaker calibration", path)?, std::path::Path::new(path))
            .map_err(|e| CutsceneError::LipSync(format!("speaker calibration {path}: {e}")))?;
        options = options.with_calibration(calibration);
    }
    if let Some(tag) = &cutscene.language {
        options = options.with_language(tag)?;
    }
    if let Some(text) = &cutscene.transcript {
        let transcript = Transcript::parse_in(text, options.language())
            .map_err(|e| CutsceneError::LipSync(format!("the cutscene's transcript: {e}")))?;
        options = options.with_transcript(transcript);
    }
    Ok(options)
}

/// The revision of how lines in languages other than English are read and aligned (their
/// pronunciations and alignment constants), which joins their lip-sync cache's hash: when it
/// changes, such caches go stale and are analysed again. English lines' caches do not hold it.
/// 2: two-frame closure trim, Portuguese stressed /a/ and European vowels.
/// 3: closure edges mix in the no-transcript decision.
/// 4: placed filled pauses show the no-transcript analysis.
/// 5: Portuguese nasal vowels closed by a spelled m or n end in a nasal consonant; Brazilian
/// /a/ before the stress is open.
/// 6: closure trims per side, three frames to the vowel before a P/B/M and one to the vowel after;
/// a vowel's quiet end before a pause goes to the pause.
/// 7: a T, K, CH or JH may take silent frames (its closure).
/// 8: the tap is its own phone (DX, heard as a brief R); a pause between words may take quiet
/// frames heard as closed lips; French closure trims (4, 2).
const OTHER_LANGUAGES_REVISION: u8 = 8;

/// The revision of the analysis every line goes through, which joins every lip-sync cache's
/// hash (caches made before it was added hash without it and go stale).
/// 1: pauses the voice-activity detector hears show rest.
const ANALYSIS_REVISION: u8 = 1;

impl PreparedCutscene {
    /// Prepares `cutscene` from the bytes of the files it names (see [`CutsceneInputs`]),
    /// analysing the audio unless a valid cache or a cue file provides the curve.
    pub fn from_inputs(cutscene: Cutscene, inputs: &CutsceneInputs) -> Result<(PreparedCutscene, PrepareReport), CutsceneError> {
        let mut report = PrepareReport::default();
        let audio_path = || PathBuf::from(cutscene.audio.clone().unwrap_or_default());
        // One shared copy of the audio for every reader below (any format: WAV, Ogg, FLAC, MP3).
        let audio: Option<Arc<[u8]>> = inputs.audio.as_deref().map(Arc::from);
        let duration = match (&cutscene.audio, &audio) {
            (Some(_), Some(bytes)) => {
                report.audio_hash = Some(*blake3::hash(bytes).as_bytes());
                MonoStream::any_format(Cursor::new(bytes.clone()))
                    .map_err(|e| CutsceneError::Audio { path: audio_path(), message: e.to_string() })?
                    .info()
                    .duration_seconds()
            }
            (Some(_), None) => {
                return Err(CutsceneError::Audio { path: audio_path(), message: "the file was not read (missing)".into() });
            }
            (None, _) => cutscene.duration.ok_or(CutsceneError::NoDuration)?,
        };
        let library = match (&cutscene.transitions, &inputs.transitions) {
            (Some(path), Some(bytes)) => TransitionLibrary::shared_from_bytes(bytes, Path::new(path))?,
            (Some(path), None) => return Err(CutsceneError::LipSync(format!("the transition library {path} was not read"))),
            (None, _) => TransitionLibrary::bundled(),
        };
        let mouth = match &cutscene.lip_sync {
            LipSyncSource::None => None,
            LipSyncSource::Cues { file } => {
                let bytes = inputs.cues.as_deref().ok_or_else(|| CutsceneError::LipSync(format!("the cue file {file} was not read")))?;
                let body = text(bytes, "cue file", file)?;
                let cues = match Path::new(file).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
                    Some("json") => CueTrack::from_json(&body),
                    Some("xml") => CueTrack::from_xml(&body),
                    _ => CueTrack::from_tsv(&body),
                }
                .map_err(|e| CutsceneError::LipSync(format!("cue file {file}: {e}")))?;
                let curve = MouthCurve::from_cues(&cues).map_err(|e| CutsceneError::LipSync(format!("cue file {file}: {e}")))?;
                Some(Arc::new(curve))
            }
            LipSyncSource::Analyze { cache, .. } => {
                let Some(audio) = &audio else {
                    return Err(CutsceneError::LipSync("lip-sync analysis needs audio; set `audio` or `lip_sync: None`".into()));
                };
                // The cache holds an analysis of this audio with this script and calibration:
                // a change to any of them makes it stale.
                let mut hasher = blake3::Hasher::new();
                hasher.update(audio);
                for part in [cutscene.transcript.as_deref().map(str::as_bytes), inputs.calibration.as_deref()] {
                    hasher.update(&[0xff]);
                    hasher.update(part.unwrap_or_default());
                }
                // only a named language joins the hash, so that the caches of older files hold
                if let Some(tag) = &cutscene.language {
                    hasher.update(&[0xfe]);
                    hasher.update(tag.as_bytes());
                    // the other languages' lines were analysed with the English model before
                    // they had their own: the model joins their hash, so those caches go stale
                    if let Some(language) = Language::from_tag(tag).ok().filter(|&l| l != Language::English) {
                        hasher.update(&[0xfd]);
                        hasher.update(ModelParams::builtin_bytes_for(language));
                        hasher.update(&[0xfc, OTHER_LANGUAGES_REVISION]);
                    }
                }
                hasher.update(&[0xfb, ANALYSIS_REVISION]);
                let hash = *hasher.finalize().as_bytes();
                // A scripted line's cache must also say where the script was followed (version 1
                // files do not): without that it is rebuilt.
                let scripted = cutscene.transcript.is_some();
                let cached = inputs
                    .cache
                    .as_deref()
                    .and_then(|bytes| MouthCurve::from_bytes(bytes).ok())
                    .filter(|file| file.source_hash == hash && file.stretches.is_empty() != scripted);
                match cached {
                    Some(file) => {
                        report.cache_hit = true;
                        if scripted {
                            report.alignment = Some(summary_of(&file.stretches, file.curve.duration()));
                            report.stretches = file.stretches;
                        }
                        Some(Arc::new(file.curve))
                    }
                    None => {
                        let result = lip_sync_options(&cutscene, inputs)?
                            .curve(audio.clone())
                            .map_err(|e| CutsceneError::Audio { path: audio_path(), message: e.to_string() })?;
                        if let Some(alignment) = result.alignment {
                            report.alignment = Some(alignment.summary());
                            report.stretches = alignment.stretches;
                        }
                        let curve = result.output;
                        if let Some(cache) = cache {
                            report.cache_update = Some((cache.clone(), curve.to_bytes(&hash, &report.stretches)));
                        }
                        Some(Arc::new(curve))
                    }
                }
            }
        };
        let prepared = PreparedCutscene::new(cutscene, duration, mouth, library)?;
        Ok((prepared, report))
    }

    /// Loads a cutscene file and everything it names from disk, and prepares it. A stale or
    /// missing analysis cache is rewritten (atomically) when the cutscene names one.
    pub fn load(path: &Path) -> Result<(PreparedCutscene, PrepareReport), CutsceneError> {
        let cutscene = Cutscene::load(path)?;
        let inputs = CutsceneInputs::read_from_disk(&cutscene, path)?;
        let cutscene_for_paths = cutscene.clone();
        let (prepared, report) = PreparedCutscene::from_inputs(cutscene, &inputs)?;
        if let Some((written, bytes)) = &report.cache_update {
            let cache = cutscene_for_paths.resolve(path, written);
            crate::io::write_atomic(&cache, bytes).map_err(|source| CutsceneError::Io { path: cache, source })?;
        }
        Ok((prepared, report))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cutscene::CutsceneKey;
    use crate::face::{Expression, FacePose};

    /// A WAV of `seconds` of a vowel, 16 kHz float.
    fn wav(seconds: f32) -> Vec<u8> {
        let samples = crate::lipsync::model::test_signals::vowel(seconds, 0.2, crate::lipsync::model::test_signals::AA);
        let mut bytes = Cursor::new(Vec::new());
        let spec = hound::WavSpec { channels: 1, sample_rate: 16_000, bits_per_sample: 32, sample_format: hound::SampleFormat::Float };
        let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for s in samples {
            writer.write_sample(s).unwrap();
        }
        writer.finalize().unwrap();
        bytes.into_inner()
    }

    fn dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("bsf_cutscene_src_{name}_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A cache hash of the audio at `path` with no script and no calibration, before any
    /// language or revision joins it (what older caches were hashed as).
    fn unrevised_hash(path: &std::path::Path) -> blake3::Hasher {
        let mut hash = blake3::Hasher::new();
        hash.update(&std::fs::read(path).unwrap());
        hash.update(&[0xff]);
        hash.update(&[0xff]);
        hash
    }

    #[test]
    fn audio_sets_the_length_and_a_cache_follows_the_audios_content() {
        let dir = dir("cache");
        std::fs::write(dir.join("line.wav"), wav(1.0)).unwrap();
        let mut c = Cutscene::new("c.glb");
        c.audio = Some("line.wav".into());
        c.lip_sync = LipSyncSource::Analyze { calibration: None, cache: Some("line.mouth".into()) };
        c.keys.push(CutsceneKey::from_pose(0.5, &FacePose::uniform(Expression::Happy)));
        let path = dir.join("a.cutscene.ron");
        c.save(&path).unwrap();
        let (first, report) = PreparedCutscene::load(&path).unwrap();
        assert!((first.duration() - 1.4).abs() < 1e-3, "{}", first.duration());
        assert!(!report.cache_hit && dir.join("line.mouth").is_file(), "the first load analyses and writes the cache");
        let (second, report) = PreparedCutscene::load(&path).unwrap();
        assert!(report.cache_hit && report.cache_update.is_none(), "the second load uses the cache");
        assert_eq!(**second.mouth().unwrap(), **first.mouth().unwrap());
        // the audio changes: the cache is stale, analysed again and rewritten
        std::fs::write(dir.join("line.wav"), wav(2.0)).unwrap();
        let (third, report) = PreparedCutscene::load(&path).unwrap();
        assert!(!report.cache_hit && report.cache_update.is_some());
        assert!((third.duration() - 2.4).abs() < 1e-3);
        let (_, report) = PreparedCutscene::load(&path).unwrap();
        assert!(report.cache_hit);
        // a cache hashed before the analysis had a revision goes stale; with it, it holds
        let old = unrevised_hash(&dir.join("line.wav"));
        let mut current = old.clone();
        std::fs::write(dir.join("line.mouth"), third.mouth().unwrap().to_bytes(old.finalize().as_bytes(), &[])).unwrap();
        assert!(!PreparedCutscene::load(&path).unwrap().1.cache_hit, "a cache of the previous revision is analysed again");
        current.update(&[0xfb, ANALYSIS_REVISION]);
        std::fs::write(dir.join("line.mouth"), third.mouth().unwrap().to_bytes(current.finalize().as_bytes(), &[])).unwrap();
        assert!(PreparedCutscene::load(&path).unwrap().1.cache_hit);
        // a damaged cache is rebuilt, not an error
        std::fs::write(dir.join("line.mouth"), b"junk").unwrap();
        let (_, report) = PreparedCutscene::load(&path).unwrap();
        assert!(!report.cache_hit);
        // a key past the audio's end
        c.keys.push(CutsceneKey::from_pose(3.0, &FacePose::NEUTRAL));
        c.save(&path).unwrap();
        assert!(matches!(PreparedCutscene::load(&path), Err(CutsceneError::KeyOutside { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_french_lines_cache_holds_and_knows_its_language() {
        let dir = dir("cache_fr");
        std::fs::write(dir.join("line.wav"), wav(1.0)).unwrap();
        let mut c = Cutscene::new("c.glb");
        c.audio = Some("line.wav".into());
        c.language = Some("fr".into());
        c.lip_sync = LipSyncSource::Analyze { calibration: None, cache: Some("line.mouth".into()) };
        let path = dir.join("a.cutscene.ron");
        c.save(&path).unwrap();
        let (first, report) = PreparedCutscene::load(&path).unwrap();
        assert!(!report.cache_hit);
        let (second, report) = PreparedCutscene::load(&path).unwrap();
        assert!(report.cache_hit, "the model's bytes hash the same each time");
        assert_eq!(**second.mouth().unwrap(), **first.mouth().unwrap());
        // a cache of the previous revision (hashed without it) goes stale
        let mut old = unrevised_hash(&dir.join("line.wav"));
        old.update(&[0xfe]);
        old.update(b"fr");
        old.update(&[0xfd]);
        old.update(ModelParams::builtin_bytes_for(Language::French));
        let mut current = old.clone();
        old.update(&[0xfb, ANALYSIS_REVISION]);
        std::fs::write(dir.join("line.mouth"), first.mouth().unwrap().to_bytes(old.finalize().as_bytes(), &[])).unwrap();
        let (_, report) = PreparedCutscene::load(&path).unwrap();
        assert!(!report.cache_hit, "a cache of the previous revision is analysed again");
        // (the same bytes with the revision are this revision's hash, so the one above is exact)
        current.update(&[0xfc, OTHER_LANGUAGES_REVISION]);
        current.update(&[0xfb, ANALYSIS_REVISION]);
        std::fs::write(dir.join("line.mouth"), first.mouth().unwrap().to_bytes(current.finalize().as_bytes(), &[])).unwrap();
        assert!(PreparedCutscene::load(&path).unwrap().1.cache_hit);
        // the same audio as an English line: another model, so not this cache
        c.language = Some("en".into());
        c.save(&path).unwrap();
        let (_, report) = PreparedCutscene::load(&path).unwrap();
        assert!(!report.cache_hit);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn missing_and_broken_files_are_typed_errors() {
        let dir = dir("missing");
        let mut c = Cutscene::new("c.glb");
        c.audio = Some("nowhere.wav".into());
        let path = dir.join("a.cutscene.ron");
        c.save(&path).unwrap();
        match PreparedCutscene::load(&path) {
            Err(CutsceneError::Io { path, .. }) => assert!(path.ends_with("nowhere.wav")),
            other => panic!("{other:?}"),
        }
        std::fs::write(dir.join("nowhere.wav"), b"RIFF garbage").unwrap();
        assert!(matches!(PreparedCutscene::load(&path), Err(CutsceneError::Audio { .. })));
        // no audio and no duration
        let mut silent = Cutscene::new("c.glb");
        silent.lip_sync = LipSyncSource::None;
        assert!(matches!(PreparedCutscene::from_inputs(silent.clone(), &CutsceneInputs::default()), Err(CutsceneError::NoDuration)));
        silent.duration = Some(3.0);
        assert_eq!(PreparedCutscene::from_inputs(silent, &CutsceneInputs::default()).unwrap().0.duration(), 3.0);
        // a cue file instead of analysis
        let mut cues = Cutscene::new("c.glb");
        cues.duration = Some(2.0);
        cues.lip_sync = LipSyncSource::Cues { file: "line.tsv".into() };
        let inputs = CutsceneInputs { cues: Some(b"0.00\tX\n0.50\tD\n1.00\tX\n".to_vec()), ..Default::default() };
        let (prepared, _) = PreparedCutscene::from_inputs(cues.clone(), &inputs).unwrap();
        assert_eq!(prepared.sample(0.7).mouth_shapes[crate::face::MouthShape::D.index()], 1.0);
        let broken = CutsceneInputs { cues: Some(b"zero\tQ\n".to_vec()), ..Default::default() };
        assert!(matches!(PreparedCutscene::from_inputs(cues, &broken), Err(CutsceneError::LipSync(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
