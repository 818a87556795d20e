//! The File menu's operations on [`StudioState`]: new, open, save, save as, autosave and
//! recovery, recent files, export (on a thread), and the unsaved-changes question. What they
//! read and write (settings, recovery file, paths, export formats) is in `storage`.

use std::path::{Path, PathBuf};

use crate::cutscene::{Cutscene, LipSyncSource};
use crate::rig::FaceRigFile;
use crate::io::RonDocument;

use super::storage::*;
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
        let doc = StudioState::empty_document(self.document.cutscene().character.clone(), self.document.cutscene().rig.clone());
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
        if let Some(late) = self.document.cutscene().keys.iter().rev().find(|k| k.time > duration) {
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
        match self.document.path().map(Path::to_path_buf) {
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
        let written = relativize(self.document.cutscene(), &folder_of(&path));
        if let Err(e) = written.save(&path) {
            self.error(format!("cannot save: {e}"));
            return false;
        }
        self.document.saved_as(path.clone());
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
            document: self.document.path().map(Path::to_path_buf),
            saved_unix: unix_now(),
            cutscene: self.document.cutscene().clone(),
        };
        match recovery.write(&self.data_dir) {
            Ok(()) => self.document.autosaved(),
            Err(e) => {
                // retried at the next interval; said once
                if self.document.autosave_pending() {
                    self.error(format!("autosave failed ({}): {e}", Recovery::path(&self.data_dir).display()));
                }
                self.document.autosaved();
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
        self.document.mark_dirty();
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
        if self.document.is_dirty() {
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
        if self.document.is_dirty() {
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
        let doc_dir = self.document.path().map(folder_of);
        let near = |written: Option<&str>| written.filter(|w| !w.is_empty()).map(|w| folder_of(Path::new(w)));
        let dir = match purpose {
            DialogPurpose::OpenCharacter => near(Some(&self.document.cutscene().character)),
            DialogPurpose::OpenAudio => near(self.document.cutscene().audio.as_deref()),
            _ => None,
        }
        .or(doc_dir)
        .filter(|d| d.is_dir())
        .unwrap_or_else(|| std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/")));
        let stem = self
            .document
            .path()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().trim_end_matches(".cutscene.ron").to_string())
            .unwrap_or_else(|| if self.document.cutscene().name.is_empty() { "untitled".into() } else { self.document.cutscene().name.clone() });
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
