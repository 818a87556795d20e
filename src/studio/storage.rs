//! Where the studio keeps things: its per-user settings (recent files, the profile in use), the paths a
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
pub(crate) fn preflight(cutscene: &Cutscene, path: &Path) -> Result<(), String> {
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
