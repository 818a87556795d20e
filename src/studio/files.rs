//! The studio's files: its per-user settings (recent files, the profile in use), the paths a
//! document names, crash recovery (autosave) and exports. Every write goes through
//! [`crate::io::write_atomic`], so a crash never leaves a torn file.
//!
//! # Where things are
//! Everything per user lives in [`StudioSettings::data_dir`](super::StudioSettings::data_dir):
//! `settings.ron` (this module's [`StudioConfig`]), `profiles/*.sketch.ron` ([`super::profiles`])
//! and `recovery.ron` (the autosave, [`Recovery`]), which exists only while there are unsaved
//! edits: saving, opening another document or quitting cleanly removes it, so a recovery file
//! found at start-up means the last session ended without saving.
//!
//! # Paths
//! In memory a document's paths are absolute ([`absolutize`]), so undo, recovery and save-as
//! never depend on which folder the document came from; on saving they are written relative to
//! the cutscene's folder where they share a prefix with it ([`relativize`]), as the bundled demo is.

use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::cutscene::{Cutscene, CutsceneInputs, LipSyncSource, PreparedCutscene};
use crate::export;
use crate::io::RonDocument;
use crate::rig::FaceRigFile;
use crate::sketch::RecognitionMode;

/// Version of `settings.ron` and `recovery.ron`.
pub const STUDIO_FILE_VERSION: u32 = 1;
/// Recent files kept.
pub const RECENT_LIMIT: usize = 10;

/// The studio's per-user settings file (`settings.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StudioConfig {
    /// File version.
    pub version: u32,
    /// Recently opened or saved files (cutscenes, characters, audio), newest first.
    pub recent: Vec<PathBuf>,
    /// The sketch profile in use.
    pub profile: String,
    /// The recognition mode.
    pub mode: RecognitionMode,
}

impl Default for StudioConfig {
    fn default() -> Self {
        StudioConfig {
            version: STUDIO_FILE_VERSION,
            recent: Vec::new(),
            profile: super::profiles::DEFAULT_PROFILE.to_string(),
            mode: RecognitionMode::Best,
        }
    }
}

impl StudioConfig {
    /// Where it is stored.
    pub fn path(data_dir: &Path) -> PathBuf {
        data_dir.join("settings.ron")
    }

    /// Reads it; a missing file is the default, a damaged one the default plus a message.
    pub fn load(data_dir: &Path) -> (StudioConfig, Option<String>) {
        let path = StudioConfig::path(data_dir);
        match std::fs::read_to_string(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => (StudioConfig::default(), None),
            Err(e) => (StudioConfig::default(), Some(format!("{}: {e}; using default settings", path.display()))),
            Ok(text) => match ron::from_str::<StudioConfig>(&text) {
                Ok(config) if config.version <= STUDIO_FILE_VERSION => (config, None),
                Ok(config) => (
                    StudioConfig::default(),
                    Some(format!("{} is version {}, newer than this studio reads; using default settings", path.display(), config.version)),
                ),
                Err(e) => (StudioConfig::default(), Some(format!("{} is damaged ({e}); using default settings", path.display()))),
            },
        }
    }

    /// Saves it atomically (creating the data folder).
    pub fn save(&self, data_dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(data_dir)?;
        let text = ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::new()).map_err(std::io::Error::other)?;
        crate::io::write_atomic(&StudioConfig::path(data_dir), text.as_bytes())
    }

    /// Puts `path` first in the recent files.
    pub fn remember(&mut self, path: &Path) {
        self.recent.retain(|p| p != path);
        self.recent.insert(0, path.to_path_buf());
        self.recent.truncate(RECENT_LIMIT);
    }
}

/// `path` with `.` and `..` components resolved lexically (no file system access).
pub fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for component in path.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

/// `path` relative to the folder `base` when both are absolute and share at least their first
/// folder (`../characters/kiko.glb`); otherwise `path` itself.
pub fn relative_to(path: &Path, base: &Path) -> PathBuf {
    let (path, base) = (normalize(path), normalize(base));
    if !(path.is_absolute() && base.is_absolute()) {
        return path;
    }
    let p: Vec<Component> = path.components().collect();
    let b: Vec<Component> = base.components().collect();
    let common = p.iter().zip(&b).take_while(|(x, y)| x == y).count();
    // the root alone in common: an absolute path reads better than a trail of `..`
    if common < 2 {
        return path;
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &p[common..] {
        out.push(c.as_os_str());
    }
    out
}

/// Applies `f` to every path a cutscene names.
fn map_paths(cutscene: &mut Cutscene, f: impl Fn(&str) -> String) {
    if !cutscene.character.is_empty() {
        cutscene.character = f(&cutscene.character);
    }
    for path in [&mut cutscene.rig, &mut cutscene.audio, &mut cutscene.transitions].into_iter().flatten() {
        *path = f(path);
    }
    match &mut cutscene.lip_sync {
        LipSyncSource::None => {}
        LipSyncSource::Analyze { calibration, cache } => {
            for path in [calibration, cache].into_iter().flatten() {
                *path = f(path);
            }
        }
        LipSyncSource::Cues { file } => *file = f(file),
    }
}

/// Makes every path of `cutscene` absolute, resolving relative ones against `base_dir`.
pub fn absolutize(cutscene: &mut Cutscene, base_dir: &Path) {
    map_paths(cutscene, |p| {
        let path = Path::new(p);
        let full = if path.is_absolute() { path.to_path_buf() } else { base_dir.join(path) };
        normalize(&full).to_string_lossy().into_owned()
    });
}

/// `cutscene` with its paths written relative to `base_dir` where they share a prefix with it.
pub fn relativize(cutscene: &Cutscene, base_dir: &Path) -> Cutscene {
    let mut out = cutscene.clone();
    map_paths(&mut out, |p| relative_to(Path::new(p), base_dir).to_string_lossy().into_owned());
    out
}

/// The folder of a file (`.` for a bare name).
pub fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// An absolute form of `path` (against the current folder), normalized.
pub fn absolute(path: &Path) -> PathBuf {
    let full = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")).join(path)
    };
    normalize(&full)
}

/// The autosave of unsaved work (`recovery.ron`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recovery {
    /// File version.
    pub version: u32,
    /// The file the work belongs to (`None`: never saved).
    pub document: Option<PathBuf>,
    /// When it was written, seconds since the Unix epoch.
    pub saved_unix: u64,
    /// The document, with absolute paths.
    pub cutscene: Cutscene,
}

impl Recovery {
    /// Where it is stored.
    pub fn path(data_dir: &Path) -> PathBuf {
        data_dir.join("recovery.ron")
    }

    /// Writes it atomically.
    pub fn write(&self, data_dir: &Path) -> std::io::Result<()> {
        std::fs::create_dir_all(data_dir)?;
        let config = ron::ser::PrettyConfig::new().depth_limit(6);
        let text = ron::ser::to_string_pretty(self, config).map_err(std::io::Error::other)?;
        crate::io::write_atomic(&Recovery::path(data_dir), text.as_bytes())
    }

    /// Reads it, if there is one. A damaged file is an error (and is left where it is).
    pub fn read(data_dir: &Path) -> Result<Option<Recovery>, String> {
        let path = Recovery::path(data_dir);
        match std::fs::read_to_string(&path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(format!("{}: {e}", path.display())),
            Ok(text) => match ron::from_str::<Recovery>(&text) {
                Ok(r) if r.version == STUDIO_FILE_VERSION => Ok(Some(r)),
                Ok(r) => Err(format!("{} is version {}; this studio reads {STUDIO_FILE_VERSION}", path.display(), r.version)),
                Err(e) => Err(format!("{} is damaged: {e}", path.display())),
            },
        }
    }

    /// Removes it (nothing unsaved any more).
    pub fn remove(data_dir: &Path) {
        let _ = std::fs::remove_file(Recovery::path(data_dir));
    }
}

/// Seconds since the Unix epoch.
pub fn unix_now() -> u64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs())
}

/// What File > Export writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ExportKind {
    /// The character's glTF with the cutscene baked in as an animation (`.glb`).
    Glb,
    /// The mouth cues as Rhubarb TSV.
    RhubarbTsv,
    /// The mouth cues as Rhubarb JSON.
    RhubarbJson,
    /// Per-frame ARKit weights as Live Link Face CSV.
    LiveLinkCsv,
}

impl ExportKind {
    /// Every export.
    pub const ALL: [ExportKind; 4] = [ExportKind::Glb, ExportKind::RhubarbTsv, ExportKind::RhubarbJson, ExportKind::LiveLinkCsv];

    /// The file name ending it writes.
    pub fn extension(self) -> &'static str {
        match self {
            ExportKind::Glb => "glb",
            ExportKind::RhubarbTsv => "tsv",
            ExportKind::RhubarbJson => "json",
            ExportKind::LiveLinkCsv => "csv",
        }
    }

    /// Menu text.
    pub fn label(self) -> &'static str {
        match self {
            ExportKind::Glb => "Baked glTF animation (.glb)",
            ExportKind::RhubarbTsv => "Mouth cues, Rhubarb TSV (.tsv)",
            ExportKind::RhubarbJson => "Mouth cues, Rhubarb JSON (.json)",
            ExportKind::LiveLinkCsv => "Live Link Face CSV (.csv)",
        }
    }
}

/// Frames per second of exported mouth cues (Rhubarb's own resolution).
pub const CUE_FPS: f64 = 100.0;

/// Writes `kind` of `prepared` (a document with absolute paths) to `out`, atomically. Returns
/// what was written, for the status line.
pub fn export(kind: ExportKind, prepared: &PreparedCutscene, out: &Path) -> Result<String, String> {
    let cutscene = prepared.cutscene();
    // Absolute paths resolve against any folder; the name is only used in errors.
    let doc_path = Path::new("/studio.cutscene.ron");
    let write = |bytes: &[u8]| crate::io::write_atomic(out, bytes).map_err(|e| format!("{}: {e}", out.display()));
    match kind {
        ExportKind::Glb | ExportKind::LiveLinkCsv => {
            if cutscene.character.is_empty() {
                return Err("the document has no character; open one first".into());
            }
            let character_path = cutscene.resolve(doc_path, &cutscene.character);
            let bytes = std::fs::read(&character_path).map_err(|e| format!("{}: {e}", character_path.display()))?;
            let rig = match &cutscene.rig {
                Some(r) => {
                    let path = cutscene.resolve(doc_path, r);
                    Some(FaceRigFile::load(&path).map_err(|e| format!("rig file {}: {e}", path.display()))?)
                }
                None => None,
            };
            let frames = export::sample_frames(prepared, &bytes, rig.as_ref(), cutscene.frame_rate).map_err(|e| e.to_string())?;
            if kind == ExportKind::Glb {
                let name = if cutscene.name.is_empty() { "cutscene" } else { cutscene.name.as_str() };
                let base = character_path.parent().map(Path::to_path_buf);
                let (glb, report) = export::bake_glb(&bytes, base.as_deref(), &frames, name).map_err(|e| e.to_string())?;
                write(&glb)?;
                Ok(format!(
                    "baked {} frames on {} morph node(s) into {} ({} kB)",
                    report.frames,
                    report.morph_nodes,
                    out.display(),
                    report.bytes / 1024
                ))
            } else {
                let csv = export::live_link_face_csv(&frames).map_err(|e| e.to_string())?;
                write(csv.as_bytes())?;
                Ok(format!("wrote {} frames of Live Link Face CSV to {}", frames.times.len(), out.display()))
            }
        }
        ExportKind::RhubarbTsv | ExportKind::RhubarbJson => {
            let inputs = CutsceneInputs::read_from_disk(cutscene, doc_path).map_err(|e| e.to_string())?;
            let cues = export::cutscene_cues(prepared, &inputs, CUE_FPS).map_err(|e| e.to_string())?;
            let text = if kind == ExportKind::RhubarbTsv {
                cues.to_tsv()
            } else {
                let sound = cutscene.audio.as_deref().map(|a| Path::new(a).file_name().map_or(a.into(), |n| n.to_string_lossy())).unwrap_or_default();
                cues.to_json(&sound)
            };
            write(text.as_bytes())?;
            Ok(format!("wrote {} mouth cues to {}", cues.cues.len(), out.display()))
        }
    }
}


/// Checks that a document read from `path` can be opened: every file it names is there and
/// readable, its audio is a WAV, and its keys fit the audio and can be planned. Fast: the
/// lip-sync analysis is left to the media reader.
fn preflight(cutscene: &Cutscene, path: &Path) -> Result<(), String> {
    if cutscene.character.is_empty() {
        return Err("it names no character".into());
    }
    let character = cutscene.resolve(path, &cutscene.character);
    crate::rig::inspect_gltf(&character).map_err(|e| format!("its character {}: {e}", character.display()))?;
    if let Some(rig) = &cutscene.rig {
        let rig = cutscene.resolve(path, rig);
        FaceRigFile::load(&rig).map_err(|e| format!("its rig file {}: {e}", rig.display()))?;
    }
    let mut quick = cutscene.clone();
    quick.lip_sync = LipSyncSource::None;
    let inputs = CutsceneInputs::read_from_disk(&quick, path).map_err(|e| e.to_string())?;
    PreparedCutscene::from_inputs(quick, &inputs).map_err(|e| e.to_string())?;
    Ok(())
}

/// `path` with `.cutscene.ron` at the end (added when missing).
pub fn with_cutscene_extension(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    if name.ends_with(".cutscene.ron") {
        path.to_path_buf()
    } else {
        path.with_file_name(format!("{}.cutscene.ron", name.strip_suffix(".ron").unwrap_or(&name)))
    }
}

use super::dialog::{DialogPurpose, FileDialog};
use super::state::{PendingAction, StudioState};

impl StudioState {
    /// Saves the per-user settings (a failure is a warning: nothing the user made is in them).
    pub(crate) fn save_config(&mut self) {
        if let Err(e) = self.config.save(&self.data_dir) {
            self.warn(format!("the studio's settings could not be saved: {e}"));
        }
    }

    fn remember(&mut self, path: &Path) {
        self.config.remember(path);
        self.save_config();
    }

    /// Opens a cutscene file. A file that cannot be read or used is an error on screen, and the
    /// current document stays as it is.
    pub fn open_cutscene(&mut self, path: &Path) -> bool {
        let path = absolute(path);
        let mut cutscene = match Cutscene::load(&path) {
            Ok(c) => c,
            Err(e) => {
                self.error(format!("cannot open {}: {e}", path.display()));
                return false;
            }
        };
        absolutize(&mut cutscene, &folder_of(&path));
        if let Err(e) = preflight(&cutscene, &path) {
            self.error(format!("cannot open {}: {e}", path.display()));
            return false;
        }
        if self.game_character {
            // in-game the character stays the game's; the document keeps naming its own file
            self.warn("in-game authoring: the cutscene plays on the game's character");
        }
        self.replace_document(cutscene, Some(path.clone()));
        if self.recovery.is_none() {
            Recovery::remove(&self.data_dir);
        }
        self.remember(&path);
        self.info(format!("opened {}", path.display()));
        true
    }

    /// The folder the bundled files are written to for the studio, which works on files:
    /// `bundled/` in the data folder (see [`crate::bundled::extract_to`]).
    pub fn bundled_dir(&self) -> PathBuf {
        self.data_dir.join("bundled")
    }

    /// A bundled file (`characters/kiko.glb`) as a file the studio can open, written out first
    /// when it is missing or changed. None, with the error on screen, when it cannot be written.
    pub fn bundled_file(&mut self, path: &str) -> Option<PathBuf> {
        match crate::bundled::extract_to(&self.bundled_dir()) {
            Ok(dir) => Some(dir.join(path)),
            Err(e) => {
                self.error(format!("cannot write the bundled files to {}: {e}", self.bundled_dir().display()));
                None
            }
        }
    }

    /// Opens the bundled demo cutscene (Kiko saying its voice line) as a new, untitled document:
    /// its character and voice line are the bundled files, and saving asks where, so the demo
    /// itself is never overwritten.
    pub fn open_demo(&mut self) -> bool {
        let Some(path) = self.bundled_file("cutscenes/hello.cutscene.ron") else { return false };
        let mut cutscene = match Cutscene::load(&path) {
            Ok(c) => c,
            Err(e) => {
                self.error(format!("cannot open the demo {}: {e}", path.display()));
                return false;
            }
        };
        absolutize(&mut cutscene, &folder_of(&path));
        if let Err(e) = preflight(&cutscene, &path) {
            self.error(format!("cannot open the demo {}: {e}", path.display()));
            return false;
        }
        self.replace_document(cutscene, None);
        if self.recovery.is_none() {
            Recovery::remove(&self.data_dir);
        }
        self.info("opened the demo cutscene (untitled: Save asks where)");
        true
    }

    /// A new, empty document for the current character.
    pub fn new_document(&mut self) {
        let doc = StudioState::empty_document(self.cutscene.character.clone(), self.cutscene.rig.clone());
        self.replace_document(doc, None);
        if self.recovery.is_none() {
            Recovery::remove(&self.data_dir);
        }
    }

    /// A new document for a character file (and rig file), as the example's `--character` and
    /// in-game authoring start.
    pub fn new_document_for(&mut self, character: Option<&Path>, rig: Option<&Path>) {
        let name = |p: Option<&Path>| p.map(|p| absolute(p).to_string_lossy().into_owned());
        let doc = StudioState::empty_document(name(character).unwrap_or_default(), name(rig));
        self.replace_document(doc, None);
    }

    /// Opens a character (a glTF file) for the document, or a rig file (`*.facerig.ron`) for
    /// its character. A file that cannot be read is an error and changes nothing.
    pub fn open_character(&mut self, path: &Path) -> bool {
        let path = absolute(path);
        let text = path.to_string_lossy().into_owned();
        if text.to_ascii_lowercase().ends_with(".facerig.ron") {
            if let Err(e) = FaceRigFile::load(&path) {
                self.error(format!("cannot use the rig file {}: {e}", path.display()));
                return false;
            }
            let changed = self.edit("open rig file", |c| {
                c.rig = Some(text.clone());
                Ok(())
            });
            if changed {
                self.remember(&path);
            }
            return changed;
        }
        if self.game_character {
            self.error("in-game authoring works on the game's own character; open characters in the studio example");
            return false;
        }
        let targets = match crate::rig::inspect_gltf(&path) {
            Ok(t) => t,
            Err(e) => {
                self.error(format!("cannot open the character {}: {e}", path.display()));
                return false;
            }
        };
        let (_, report) = crate::rig::FaceRig::build(&targets.all_names(), None);
        let changed = self.edit("open character", |c| {
            c.character = text.clone();
            c.rig = None;
            Ok(())
        });
        if changed {
            self.remember(&path);
            if !report.has_face_targets() {
                self.warn(format!(
                    "no face targets detected on {}: open its rig file (*.facerig.ron) with Open character",
                    path.display()
                ));
            }
        }
        changed
    }

    /// Opens a voice line (WAV) for the document: the timeline takes its length and the mouth
    /// its lip-sync. Refused (with a message) when keys lie past its end.
    pub fn open_audio(&mut self, path: &Path) -> bool {
        let path = absolute(path);
        let stream = match crate::lipsync::MonoStream::open(&path) {
            Ok(s) => s,
            Err(e) => {
                self.error(format!("cannot open the voice line {}: {e}", path.display()));
                return false;
            }
        };
        if stream.info().format != crate::lipsync::AudioFormat::Wav {
            self.error(format!("{}: {:?} is not played here; convert the voice line to WAV", path.display(), stream.info().format));
            return false;
        }
        let duration = stream.info().duration_seconds();
        if let Some(late) = self.cutscene.keys.iter().rev().find(|k| k.time > duration) {
            self.error(format!(
                "{} is {duration:.2} s long, and a key lies at {:.2} s: move or delete the keys after its end first",
                path.display(),
                late.time
            ));
            return false;
        }
        let text = path.to_string_lossy().into_owned();
        let changed = self.edit("open audio", |c| {
            c.audio = Some(text);
            c.duration = None;
            if c.lip_sync == LipSyncSource::None {
                c.lip_sync = LipSyncSource::Analyze { calibration: None, cache: None };
            }
            Ok(())
        });
        if changed {
            self.remember(&path);
        }
        changed
    }

    /// Saves to the document's file; a document never saved opens Save as.
    pub fn save(&mut self) -> bool {
        match self.path.clone() {
            Some(path) => self.save_as(&path),
            None => {
                self.open_dialog(DialogPurpose::SaveAs);
                false
            }
        }
    }

    /// Saves to `path` (`.cutscene.ron` added when missing), atomically, with paths relative to
    /// its folder where possible; the document then belongs to that file.
    pub fn save_as(&mut self, path: &Path) -> bool {
        let path = with_cutscene_extension(&absolute(path));
        let written = relativize(&self.cutscene, &folder_of(&path));
        if let Err(e) = written.save(&path) {
            self.error(format!("cannot save: {e}"));
            return false;
        }
        self.path = Some(path.clone());
        self.dirty = false;
        self.autosave_pending = false;
        if self.recovery.is_none() {
            Recovery::remove(&self.data_dir);
        }
        self.remember(&path);
        self.info(format!("saved {}", path.display()));
        true
    }

    /// Writes the unsaved document to the recovery file now.
    pub fn autosave(&mut self) {
        self.last_autosave = self.clock;
        let recovery = Recovery {
            version: STUDIO_FILE_VERSION,
            document: self.path.clone(),
            saved_unix: unix_now(),
            cutscene: self.cutscene.clone(),
        };
        match recovery.write(&self.data_dir) {
            Ok(()) => self.autosave_pending = false,
            Err(e) => {
                // retried at the next interval; said once
                if self.autosave_pending {
                    self.error(format!("autosave failed ({}): {e}", Recovery::path(&self.data_dir).display()));
                }
                self.autosave_pending = false;
            }
        }
    }

    /// Unsaved work found from a session that ended without saving, if any.
    pub fn pending_recovery(&self) -> Option<&Recovery> {
        self.recovery.as_ref()
    }

    /// Restores the unsaved work of the last session (it stays unsaved until saved).
    pub fn recover(&mut self) -> bool {
        let Some(recovery) = self.recovery.take() else { return false };
        let when = recovery.saved_unix;
        self.replace_document(recovery.cutscene, recovery.document);
        self.dirty = true;
        self.autosave_pending = true;
        self.info(format!("recovered the unsaved work autosaved {} s ago; save it to keep it", unix_now().saturating_sub(when)));
        true
    }

    /// Throws the unsaved work of the last session away.
    pub fn discard_recovery(&mut self) {
        if self.recovery.take().is_some() {
            Recovery::remove(&self.data_dir);
        }
    }

    /// A clean exit: unsaved work is autosaved (and offered at the next start), otherwise the
    /// recovery file is removed.
    pub fn shutdown(&mut self) {
        if self.recovery.is_some() {
            return;
        }
        if self.dirty {
            self.autosave();
        } else {
            Recovery::remove(&self.data_dir);
        }
    }

    /// Exports the document (on a thread; the result is a message).
    pub fn export(&mut self, kind: ExportKind, path: &Path) {
        let Some(prepared) = self.prepared().cloned() else {
            self.error("the document is not ready to export yet (its voice line is being read, or it has an error)");
            return;
        };
        let path = absolute(path);
        self.info(format!("exporting {}...", path.display()));
        self.spawn_export(move || export(kind, &prepared, &path));
    }

    /// Runs `action`, or asks first when there are unsaved edits.
    pub fn ask(&mut self, action: PendingAction) {
        if self.dirty {
            self.ui.confirm_discard = Some(action);
        } else {
            self.run_action(action);
        }
    }

    /// Runs `action` without asking.
    pub fn run_action(&mut self, action: PendingAction) {
        match action {
            PendingAction::New => self.new_document(),
            PendingAction::Open(Some(path)) => {
                self.open_cutscene(&path);
            }
            PendingAction::Open(None) => self.open_dialog(DialogPurpose::OpenCutscene),
            PendingAction::Quit => {
                self.shutdown();
                self.request(super::state::StudioRequest::Quit);
            }
        }
    }

    /// Opens the file browser for `purpose`, in the folder it most likely wants.
    pub fn open_dialog(&mut self, purpose: DialogPurpose) {
        let doc_dir = self.path.as_deref().map(folder_of);
        let near = |written: Option<&str>| written.filter(|w| !w.is_empty()).map(|w| folder_of(Path::new(w)));
        let dir = match purpose {
            DialogPurpose::OpenCharacter => near(Some(&self.cutscene.character)),
            DialogPurpose::OpenAudio => near(self.cutscene.audio.as_deref()),
            _ => None,
        }
        .or(doc_dir)
        .filter(|d| d.is_dir())
        .unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")));
        let stem = self
            .path
            .as_deref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().trim_end_matches(".cutscene.ron").to_string())
            .unwrap_or_else(|| if self.cutscene.name.is_empty() { "untitled".into() } else { self.cutscene.name.clone() });
        let name = match purpose {
            DialogPurpose::SaveAs => format!("{stem}.cutscene.ron"),
            DialogPurpose::Export(kind) => format!("{stem}.{}", kind.extension()),
            _ => String::new(),
        };
        self.ui.dialog = Some(FileDialog::new(purpose, dir, name));
    }

    /// The file browser chose `path` for `purpose`.
    pub fn dialog_chose(&mut self, purpose: DialogPurpose, path: &Path) {
        match purpose {
            DialogPurpose::OpenCutscene => {
                self.open_cutscene(path);
            }
            DialogPurpose::OpenCharacter => {
                self.open_character(path);
            }
            DialogPurpose::OpenAudio => {
                self.open_audio(path);
            }
            DialogPurpose::SaveAs => {
                self.save_as(path);
            }
            DialogPurpose::Export(kind) => self.export(kind, path),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_round_trip_between_absolute_and_relative() {
        assert_eq!(normalize(Path::new("/a/b/../c/./d.glb")), PathBuf::from("/a/c/d.glb"));
        assert_eq!(relative_to(Path::new("/w/assets/characters/kiko.glb"), Path::new("/w/assets/cutscenes")), PathBuf::from("../characters/kiko.glb"));
        assert_eq!(relative_to(Path::new("/w/x/line.wav"), Path::new("/w/x")), PathBuf::from("line.wav"));
        assert_eq!(relative_to(Path::new("/data/ict.glb"), Path::new("/tmp/out")), PathBuf::from("/data/ict.glb"));
        let mut c = Cutscene::new("../characters/kiko.glb");
        c.audio = Some("../audio/kiko_hello.wav".into());
        c.lip_sync = LipSyncSource::Analyze { calibration: Some("/abs/me.calibration.ron".into()), cache: Some("line.mouth".into()) };
        let original = c.clone();
        absolutize(&mut c, Path::new("/w/assets/cutscenes"));
        assert_eq!(c.character, "/w/assets/characters/kiko.glb");
        assert_eq!(c.audio.as_deref(), Some("/w/assets/audio/kiko_hello.wav"));
        let back = relativize(&c, Path::new("/w/assets/cutscenes"));
        assert_eq!(back.character, original.character);
        assert_eq!(back.audio, original.audio);
        assert_eq!(
            back.lip_sync,
            LipSyncSource::Analyze { calibration: Some("/abs/me.calibration.ron".into()), cache: Some("line.mouth".into()) }
        );
    }

    #[test]
    fn settings_survive_damage_and_remember_recent_files() {
        let dir = std::env::temp_dir().join(format!("bsf_studio_config_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(StudioConfig::load(&dir), (StudioConfig::default(), None));
        let mut config = StudioConfig::default();
        for i in 0..12 {
            config.remember(Path::new(&format!("/f{i}")));
        }
        config.remember(Path::new("/f5"));
        assert_eq!(config.recent.len(), RECENT_LIMIT);
        assert_eq!(config.recent[0], PathBuf::from("/f5"));
        config.save(&dir).unwrap();
        assert_eq!(StudioConfig::load(&dir).0, config);
        std::fs::write(StudioConfig::path(&dir), "(version: 1, recent: [").unwrap();
        let (fallback, message) = StudioConfig::load(&dir);
        assert_eq!(fallback, StudioConfig::default());
        assert!(message.unwrap().contains("damaged"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
