//! [`StudioState`]: everything the studio knows, and every action a user (or a script, or a test)
//! can take, as methods. The UI calls them, tests call them, and the Bevy systems read the state
//! and drain its [`StudioRequest`]s; nothing here needs a window or an `App`.
//!
//! # Edits
//! Every change to the document goes through [`StudioState::edit`]: the edit is applied to a copy,
//! the copy is validated and prepared (a [`PreparedCutscene`], so the face, the timeline and the
//! curves show it at once), and only then does it replace the document, with the old one on the
//! undo stack ([`super::history`]). An edit that would make the document invalid (a key past the
//! end of the audio, two keys at one time) is refused with a message, and the document stays as
//! it was.
//!
//! # Sketching
//! Strokes are recognized by the active profile's [`SketchRecognizer`](crate::sketch::SketchRecognizer).
//! In [`SketchMode::Keyframe`] (the default) each stroke sets its region of the key at the
//! playhead, adding the key if there is none (its other regions then hold what the timeline shows
//! there), so three strokes with the playhead at 1.0 s make a key at 1.0 s. In
//! [`SketchMode::Pose`] strokes only preview on the face (through its `SketchLayer`) until
//! [`StudioState::add_key_from_slots`] puts them on the timeline.
//!
//! Key times are kept to the millisecond ([`snap_time`]).

use std::path::PathBuf;
use std::sync::Arc;

use crate::cutscene::{Cutscene, CutsceneKey, LipSyncSource, PreparedCutscene, RegionKey};
use crate::face::{Expression, FaceRegion, LayerPose};
use crate::sketch::{PaperFeatures, Recognition, Stroke};
use crate::timeline::interpolate::Interpolation;

use super::storage::{Recovery, StudioConfig};
use super::document::Document;
use super::jobs::{JobResult, Jobs};
use super::media::{Media, MediaKey, Peaks};
use super::profiles::Profiles;
use super::registration::Registration;

/// How strokes on the canvas are used.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum SketchMode {
    /// Each stroke sets its region of the key at the playhead (adding the key if needed).
    #[default]
    Keyframe,
    /// Strokes preview on the face only, until "Add key".
    Pose,
}

/// What a canvas slot shows: a stroke and what it stands for.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SketchSlot {
    /// The stroke (canvas coordinates, logical pixels, y down), if one is drawn.
    pub stroke: Option<Stroke>,
    /// The region's expression weights: the stroke's soft weights, or the key's weights.
    pub weights: [f32; Expression::COUNT],
    /// The paper's features of the stroke (the classification cell), when analysed.
    pub features: Option<PaperFeatures>,
    /// Whether the slot shows a key of the timeline (`false`: a fresh pose-mode stroke).
    pub from_key: bool,
}

impl SketchSlot {
    /// The expressions by weight, largest first (zero weights left out).
    pub fn ranking(&self) -> Vec<(Expression, f32)> {
        let mut ranked: Vec<(Expression, f32)> =
            Expression::ALL.into_iter().map(|e| (e, self.weights[e.index()])).filter(|(_, w)| *w > 0.0).collect();
        ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
        ranked
    }
}

/// How loud a message is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MessageLevel {
    /// Done, for the status line (fades after a few seconds).
    Info,
    /// Worth knowing (fades too).
    Warning,
    /// Something failed: stays until dismissed.
    Error,
}

/// A message for the user.
#[derive(Clone, Debug, PartialEq)]
pub struct StudioMessage {
    /// How loud.
    pub level: MessageLevel,
    /// What to say.
    pub text: String,
    /// When, in seconds of the studio's clock.
    pub at: f64,
}

/// Seconds an info or warning stays on screen.
pub const MESSAGE_SECONDS: f64 = 6.0;

/// Work for the Bevy side of the studio (drained by [`StudioSystems::Apply`](super::StudioSystems)).
#[derive(Clone, Debug, PartialEq)]
pub enum StudioRequest {
    /// Show this character (a glTF file, with an optional rig file), replacing the studio's own;
    /// `None` removes it.
    LoadCharacter {
        /// The character file, absolute.
        path: Option<PathBuf>,
        /// Its rig file, absolute.
        rig: Option<PathBuf>,
    },
    /// A canvas stroke was finished (sent on as a `StrokeFinished` message).
    StrokeFinished {
        /// Its region.
        region: FaceRegion,
        /// The stroke, in window logical pixels.
        stroke: Stroke,
    },
    /// Frame the face again.
    FrameFace,
    /// Save a screenshot of the window.
    Screenshot(PathBuf),
    /// Quit the app.
    Quit,
}

/// The playhead and play state; the Bevy side applies it to the character's `CutscenePlayer`
/// and reads the playhead back from it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Transport {
    /// The playhead, seconds.
    pub playhead: f64,
    /// Whether playing.
    pub playing: bool,
    /// Whether playback loops.
    pub looping: bool,
    /// A seek for the player, pending.
    pub(crate) seek: Option<f64>,
}

/// A key being dragged on the timeline.
#[derive(Clone, Debug)]
struct KeyDrag {
    /// The document before the drag (recorded for undo when the drag ends).
    before: Cutscene,
    /// Where the key is now.
    current: f64,
}

/// What became of the character the studio asked for (set by the Bevy side).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum CharacterStatus {
    /// No character.
    #[default]
    None,
    /// Loading.
    Loading,
    /// Bound to its rig; the summary of the rig report.
    Ready(String),
    /// It could not be shown.
    Failed(String),
}

/// The studio's windows and its layout as far as the Bevy side and scripted runs need it: which
/// windows are open, the file browser and the unsaved-changes question (parts of the studio's
/// flow), and where the viewport and the canvases were laid out last frame. The widgets' own
/// state (a stroke being drawn, a gesture, a draft script, cached curves) is theirs, in egui's
/// memory (`memory.rs`).
#[derive(Clone, Debug, Default)]
pub struct UiState {
    /// The file browser, when open.
    pub dialog: Option<super::dialog::FileDialog>,
    /// The classification table window.
    pub show_table: bool,
    /// The curves panel.
    pub show_curves: bool,
    /// The keyboard shortcut window.
    pub show_shortcuts: bool,
    /// Asked before discarding unsaved edits: the action to run once confirmed.
    pub confirm_discard: Option<PendingAction>,
    /// The free rectangle between the panels (logical pixels), for the 3D viewport.
    pub viewport_rect: Option<bevy_egui::egui::Rect>,
    /// The canvas slots' rectangles, by region.
    pub slot_rects: [Option<bevy_egui::egui::Rect>; FaceRegion::COUNT],
    /// The registration canvas's rectangle.
    pub registration_rect: Option<bevy_egui::egui::Rect>,
}

/// An action waiting for "discard unsaved changes?".
#[derive(Clone, Debug, PartialEq)]
pub enum PendingAction {
    /// File > New.
    New,
    /// File > Open cutscene (the path, or the file browser when `None`).
    Open(Option<PathBuf>),
    /// Quit.
    Quit,
}

/// The studio's state (see the module docs). A Bevy resource.
#[derive(bevy::prelude::Resource)]
pub struct StudioState {
    pub(crate) data_dir: PathBuf,
    pub(crate) document: Document,
    pub(crate) media: Option<Media>,
    media_key: Option<MediaKey>,
    pub(crate) media_error: Option<String>,
    prepared: Option<Arc<PreparedCutscene>>,
    pub(crate) prepare_error: Option<String>,
    revision: u64,
    media_revision: u64,
    /// The playhead and play state.
    pub transport: Transport,
    selected: Option<f64>,
    drag: Option<KeyDrag>,
    pub(crate) sketch_mode: SketchMode,
    pub(crate) slots: [SketchSlot; FaceRegion::COUNT],
    slots_source: Option<(u64, Option<f64>)>,
    pub(crate) profiles: Profiles,
    pub(crate) registration: Option<Registration>,
    pub(crate) config: StudioConfig,
    pub(crate) recovery: Option<Recovery>,
    messages: Vec<StudioMessage>,
    requests: Vec<StudioRequest>,
    jobs: Jobs,
    pub(crate) clock: f64,
    pub(crate) last_autosave: f64,
    pub(crate) autosave_seconds: f64,
    /// Whether the character is the game's own (in-game authoring): it cannot be replaced.
    pub(crate) game_character: bool,
    /// What became of the character.
    pub character_status: CharacterStatus,
    /// UI-only state.
    pub ui: UiState,
}

/// A time kept to the millisecond (key times; NaN reads as 0).
pub fn snap_time(t: f64) -> f64 {
    if t.is_finite() { (t * 1000.0).round() / 1000.0 } else { 0.0 }
}

/// Length of a new document without audio, seconds.
pub const NEW_DOCUMENT_SECONDS: f64 = 5.0;

impl StudioState {
    /// A studio whose per-user data (settings, profiles, autosave) lives in `data_dir`, with an
    /// empty document. A recovery file left by a crash is offered ([`StudioState::pending_recovery`]).
    pub fn new(data_dir: PathBuf) -> StudioState {
        let (config, config_message) = StudioConfig::load(&data_dir);
        let profiles = Profiles::new(data_dir.join("profiles"), config.mode);
        let mut state = StudioState {
            data_dir: data_dir.clone(),
            document: Document::new(StudioState::empty_document(String::new(), None)),
            media: None,
            media_key: None,
            media_error: None,
            prepared: None,
            prepare_error: None,
            revision: 0,
            media_revision: 0,
            transport: Transport::default(),
            selected: None,
            drag: None,
            sketch_mode: SketchMode::Keyframe,
            slots: Default::default(),
            slots_source: None,
            profiles,
            registration: None,
            config,
            recovery: None,
            messages: Vec::new(),
            requests: Vec::new(),
            jobs: Jobs::default(),
            clock: 0.0,
            last_autosave: 0.0,
            autosave_seconds: 5.0,
            game_character: false,
            character_status: CharacterStatus::None,
            ui: UiState { show_curves: true, ..UiState::default() },
        };
        if let Some(message) = config_message {
            state.warn(message);
        }
        let profile = state.config.profile.clone();
        if let Err(e) = state.profiles.switch(&profile) {
            state.warn(format!("sketch profile {profile}: {e}; using the default profile"));
        }
        match Recovery::read(&data_dir) {
            Ok(found) => state.recovery = found,
            Err(e) => state.warn(format!("crash recovery: {e}")),
        }
        state.start_media();
        state
    }

    /// A document with no keys, `NEW_DOCUMENT_SECONDS` long, no speech.
    pub(crate) fn empty_document(character: String, rig: Option<String>) -> Cutscene {
        let mut c = Cutscene::new(character);
        c.rig = rig;
        c.name = "untitled".into();
        c.duration = Some(NEW_DOCUMENT_SECONDS);
        c.lip_sync = LipSyncSource::None;
        c
    }

    // ----- reading -----

    /// The document (paths absolute).
    pub fn cutscene(&self) -> &Cutscene {
        self.document.cutscene()
    }

    /// The file the document is saved to, if any.
    pub fn document_path(&self) -> Option<&std::path::Path> {
        self.document.path()
    }

    /// Whether there are unsaved edits.
    pub fn is_dirty(&self) -> bool {
        self.document.is_dirty()
    }

    /// The per-user data folder.
    pub fn data_dir(&self) -> &std::path::Path {
        &self.data_dir
    }

    /// The document ready to sample (`None` while its media load, or when it cannot be prepared).
    pub fn prepared(&self) -> Option<&Arc<PreparedCutscene>> {
        self.prepared.as_ref()
    }

    /// The media (length, lip-sync, waveform), once read.
    pub fn media(&self) -> Option<&Media> {
        self.media.as_ref()
    }

    /// Waveform peaks of the voice line.
    pub fn peaks(&self) -> Option<&Peaks> {
        self.media.as_ref().and_then(|m| m.peaks.as_ref())
    }

    /// Whether a background job (reading media, exporting) is running.
    pub fn busy(&self) -> bool {
        self.jobs.busy()
    }

    /// Whether the media are being read.
    pub fn loading_media(&self) -> bool {
        self.jobs.loading_media()
    }

    /// The timeline's length, seconds (the document's own until its audio is read).
    pub fn duration(&self) -> f64 {
        match &self.media {
            Some(m) => m.duration,
            None => self.document.cutscene().duration.unwrap_or(NEW_DOCUMENT_SECONDS),
        }
    }

    /// Increases with every change of the document or its preparation (the Bevy side replaces
    /// the cutscene asset when it changes).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// Increases when the media (the audio) change.
    pub fn media_revision(&self) -> u64 {
        self.media_revision
    }

    /// The selected key's time.
    pub fn selected_time(&self) -> Option<f64> {
        self.selected
    }

    /// The selected key's index.
    pub fn selected_key(&self) -> Option<usize> {
        self.selected.and_then(|t| self.document.cutscene().key_at(t))
    }

    /// The sketch mode.
    pub fn sketch_mode(&self) -> SketchMode {
        self.sketch_mode
    }

    /// The canvas slots, by region.
    pub fn slots(&self) -> &[SketchSlot; FaceRegion::COUNT] {
        &self.slots
    }

    /// The profiles.
    pub fn profiles(&self) -> &Profiles {
        &self.profiles
    }

    /// The registration pass, when one runs.
    pub fn registration(&self) -> Option<&Registration> {
        self.registration.as_ref()
    }

    /// The messages on screen, oldest first.
    pub fn messages(&self) -> &[StudioMessage] {
        &self.messages
    }

    /// The errors on screen.
    pub fn errors(&self) -> impl Iterator<Item = &str> {
        self.messages.iter().filter(|m| m.level == MessageLevel::Error).map(|m| m.text.as_str())
    }

    /// Recent files, newest first.
    pub fn recent_files(&self) -> &[PathBuf] {
        &self.config.recent
    }

    /// The name of the edit Undo would undo.
    pub fn undo_label(&self) -> Option<&str> {
        self.document.undo_label()
    }

    /// The name of the edit Redo would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.document.redo_label()
    }

    /// Whether the character is the game's own (in-game authoring).
    pub fn has_game_character(&self) -> bool {
        self.game_character
    }

    /// Marks the character as the game's own (it is then never replaced by File > Open).
    pub fn set_game_character(&mut self, game: bool) {
        self.game_character = game;
    }

    // ----- messages and requests -----

    fn push_message(&mut self, level: MessageLevel, text: String) {
        match level {
            MessageLevel::Error => bevy::log::error!("studio: {text}"),
            MessageLevel::Warning => bevy::log::warn!("studio: {text}"),
            MessageLevel::Info => bevy::log::info!("studio: {text}"),
        }
        self.messages.push(StudioMessage { level, text, at: self.clock });
        // a burst of failures must not grow without bound
        if self.messages.len() > 20 {
            self.messages.remove(0);
        }
    }

    /// Shows an info.
    pub fn info(&mut self, text: impl Into<String>) {
        self.push_message(MessageLevel::Info, text.into());
    }

    /// Shows a warning.
    pub fn warn(&mut self, text: impl Into<String>) {
        self.push_message(MessageLevel::Warning, text.into());
    }

    /// Shows an error (until dismissed).
    pub fn error(&mut self, text: impl Into<String>) {
        self.push_message(MessageLevel::Error, text.into());
    }

    /// Dismisses the message at `index` of [`StudioState::messages`].
    pub fn dismiss(&mut self, index: usize) {
        if index < self.messages.len() {
            self.messages.remove(index);
        }
    }

    /// Queues work for the Bevy side.
    pub fn request(&mut self, request: StudioRequest) {
        self.requests.push(request);
    }

    /// Takes the queued work (the Bevy side drains it every frame).
    pub fn take_requests(&mut self) -> Vec<StudioRequest> {
        std::mem::take(&mut self.requests)
    }

    // ----- time, jobs, autosave -----

    /// Advances the studio's clock by `dt` seconds: finished background jobs are taken in, old
    /// messages fade, and unsaved edits are autosaved every `autosave_seconds`.
    pub fn tick(&mut self, dt: f64) {
        self.clock += dt.max(0.0);
        self.poll_jobs();
        let now = self.clock;
        self.messages.retain(|m| m.level == MessageLevel::Error || now - m.at < MESSAGE_SECONDS);
        if self.document.autosave_pending() && self.recovery.is_none() && now - self.last_autosave >= self.autosave_seconds {
            self.autosave();
        }
        self.refresh_slots();
    }

    /// Sets the autosave interval, seconds.
    pub fn set_autosave_seconds(&mut self, seconds: f64) {
        self.autosave_seconds = if seconds.is_finite() { seconds.max(0.0) } else { 5.0 };
    }

    /// Takes in finished jobs without waiting.
    pub fn poll_jobs(&mut self) {
        while let Some(result) = self.jobs.poll() {
            self.finish_job(result);
        }
    }

    /// Waits for every background job (scripts and tests).
    pub fn wait_for_jobs(&mut self) {
        while let Some(result) = self.jobs.wait() {
            self.finish_job(result);
        }
    }

    fn finish_job(&mut self, result: JobResult) {
        match result {
            JobResult::Media { key, result } => {
                // the document changed while it ran: its own job is on the way
                if MediaKey::of(self.document.cutscene()) != key {
                    return;
                }
                match result {
                    Ok(media) => {
                        if let Some(mouth) = &media.mouth
                            && !media.cache_hit
                        {
                            let script = media.alignment.as_ref().map(|a| format!("; {a}")).unwrap_or_default();
                            self.info(format!("lip-sync analysed: {:.1} s, {} frames{script}", media.duration, mouth.len()));
                        }
                        self.media = Some(media);
                        self.media_error = None;
                        self.media_revision += 1;
                        self.transport.playhead = self.transport.playhead.min(self.duration());
                        self.reprepare();
                    }
                    Err(e) => {
                        self.media = None;
                        self.media_error = Some(e.clone());
                        self.prepared = None;
                        self.revision += 1;
                        self.error(e);
                    }
                }
            }
            JobResult::Export(result) => match result {
                Ok(text) => self.info(text),
                Err(e) => self.error(format!("export failed: {e}")),
            },
        }
    }

    /// Runs `work` on a thread as an export job.
    pub(crate) fn spawn_export(&mut self, work: impl FnOnce() -> Result<String, String> + Send + 'static) {
        self.jobs.spawn_export(work);
    }

    /// Starts reading the document's media when they are not the ones loaded.
    fn start_media(&mut self) {
        let key = MediaKey::of(self.document.cutscene());
        if self.media_key.as_ref() == Some(&key) {
            return;
        }
        self.media_key = Some(key.clone());
        self.media = None;
        self.media_error = None;
        self.prepared = None;
        let cutscene = self.document.cutscene().clone();
        let path = self.resolve_base();
        self.jobs.spawn_media(key, move || super::media::load_media(&cutscene, &path));
    }

    /// A path inside the document's folder (relative paths of the document resolve against it;
    /// in memory they are absolute, so this only matters for paths typed by hand).
    pub(crate) fn resolve_base(&self) -> PathBuf {
        match self.document.path() {
            Some(p) => p.to_path_buf(),
            None => std::env::current_dir().unwrap_or_default().join("untitled.cutscene.ron"),
        }
    }

    // ----- preparing and editing -----

    /// Validates `next` and prepares it against the loaded media (`Ok(None)` while the media it
    /// needs are still being read).
    fn check(&self, next: &Cutscene) -> Result<Option<Arc<PreparedCutscene>>, String> {
        let mut validated = next.clone();
        let media = self.media.as_ref().filter(|_| self.media_key.as_ref() == Some(&MediaKey::of(next)));
        let Some(media) = media else {
            validated.validate(None).map_err(|e| e.to_string())?;
            return Ok(None);
        };
        let prepared = PreparedCutscene::new(validated, media.duration, media.mouth.clone(), media.library.clone())
            .map_err(|e| e.to_string())?;
        Ok(Some(Arc::new(prepared)))
    }

    /// Prepares the current document again (after its media arrived).
    fn reprepare(&mut self) {
        match self.check(self.document.cutscene()) {
            Ok(prepared) => {
                if let Some(p) = &prepared {
                    // sorting happened in validation; keep the document in the prepared order
                    self.document.set_prepared_keys(p.cutscene().keys.clone());
                }
                self.prepared = prepared;
                self.prepare_error = None;
            }
            Err(e) => {
                self.prepared = None;
                self.error(format!("the document cannot be played: {e}"));
                self.prepare_error = Some(e);
            }
        }
        self.revision += 1;
    }

    /// After the document was replaced: media, character and selection follow it.
    fn document_replaced(&mut self, before: &Cutscene, prepared: Option<Arc<PreparedCutscene>>) {
        self.prepared = prepared;
        self.prepare_error = None;
        self.revision += 1;
        if before.character != self.document.cutscene().character || before.rig != self.document.cutscene().rig {
            self.request_character();
        }
        self.start_media();
        if self.selected.is_some_and(|t| self.document.cutscene().key_at(t).is_none()) {
            self.selected = None;
        }
        self.slots_source = None;
    }

    /// Asks the Bevy side to show the document's character.
    pub(crate) fn request_character(&mut self) {
        if self.game_character {
            return;
        }
        let path = (!self.document.cutscene().character.is_empty()).then(|| PathBuf::from(&self.document.cutscene().character));
        let rig = self.document.cutscene().rig.as_ref().map(PathBuf::from);
        self.character_status = if path.is_some() { CharacterStatus::Loading } else { CharacterStatus::None };
        self.requests.retain(|r| !matches!(r, StudioRequest::LoadCharacter { .. }));
        self.requests.push(StudioRequest::LoadCharacter { path, rig });
    }

    /// Applies an edit named `label` (see the module docs): refused, with a message, when `f`
    /// fails or the result is invalid. Returns whether the document changed.
    pub fn edit(&mut self, label: &str, f: impl FnOnce(&mut Cutscene) -> Result<(), String>) -> bool {
        self.end_key_drag();
        let mut next = self.document.cutscene().clone();
        if let Err(e) = f(&mut next) {
            self.error(format!("{label}: {e}"));
            return false;
        }
        if next == *self.document.cutscene() {
            return false;
        }
        match self.check(&next) {
            Err(e) => {
                self.error(format!("{label}: {e}"));
                false
            }
            Ok(prepared) => {
                if let Some(p) = &prepared {
                    next.keys = p.cutscene().keys.clone();
                } else {
                    next.keys.sort_by(|a, b| a.time.total_cmp(&b.time));
                }
                let before = self.document.commit(label, next);
                self.document_replaced(&before, prepared);
                true
            }
        }
    }

    /// Replaces the whole document (open, new, recover): not an edit, so the history starts over.
    pub(crate) fn replace_document(&mut self, cutscene: Cutscene, path: Option<PathBuf>) {
        self.end_key_drag();
        let before = self.document.replace(cutscene, path);
        self.selected = None;
        self.transport.playing = false;
        self.seek(0.0);
        // a document that validates may still fail against media not yet read: checked on arrival
        let prepared = self.check(self.document.cutscene()).ok().flatten();
        // the same file names do not mean the same media: read them again
        self.media_key = None;
        self.document_replaced(&before, prepared);
        self.request_character();
    }

    /// Undoes the last edit.
    pub fn undo(&mut self) {
        self.step_history(false);
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) {
        self.step_history(true);
    }

    /// One step back (`redo` false) or forward through the history; an edit that changed a
    /// sketch profile puts that profile back too.
    fn step_history(&mut self, redo: bool) {
        self.end_key_drag();
        let before = self.document.cutscene().clone();
        let (profiles, mut restored, mut failed) = (&mut self.profiles, false, None);
        let mut restore = |state: super::history::ProfileState| {
            restored = true;
            profiles.restore(state.clone()).unwrap_or_else(|e| {
                failed = Some(e);
                state
            })
        };
        let done = self.document.step(redo, &mut restore);
        if let Some(e) = failed {
            self.error(format!("the profile could not be restored: {e}"));
        }
        let (verb, nothing) = if redo { ("redid", "nothing to redo") } else { ("undid", "nothing to undo") };
        match done {
            Some(label) => {
                if restored {
                    self.after_profile_history();
                }
                self.after_history(&before);
                self.info(format!("{verb} {label}"));
            }
            None => self.info(nothing),
        }
    }

    /// After an undo or redo restored a sketch profile: the settings name the active one, and
    /// strokes shown outside keys are read with it.
    fn after_profile_history(&mut self) {
        self.config.profile = self.profiles.active_name().to_string();
        self.save_config();
        for region in FaceRegion::ALL {
            let slot = &self.slots[region.index()];
            if let (Some(stroke), false) = (slot.stroke.clone(), slot.from_key)
                && let Ok(r) = self.profiles.recognizer().recognize(region, &stroke)
            {
                self.slots[region.index()].weights = r.weights();
            }
        }
        self.slots_source = None;
    }

    fn after_history(&mut self, before: &Cutscene) {
        let prepared = match self.check(self.document.cutscene()) {
            Ok(p) => p,
            Err(e) => {
                self.error(format!("the restored document cannot be played: {e}"));
                None
            }
        };
        self.document_replaced(before, prepared);
    }

    // ----- transport -----

    /// Starts playing (from the start when at the end).
    pub fn play(&mut self) {
        if self.transport.playhead >= self.duration() - 1e-6 {
            self.seek(0.0);
        }
        self.transport.playing = true;
    }

    /// Pauses.
    pub fn pause(&mut self) {
        self.transport.playing = false;
    }

    /// Plays or pauses.
    pub fn toggle_play(&mut self) {
        if self.transport.playing { self.pause() } else { self.play() }
    }

    /// Moves the playhead (clamped to the timeline).
    pub fn seek(&mut self, seconds: f64) {
        let t = if seconds.is_finite() { seconds.clamp(0.0, self.duration()) } else { 0.0 };
        self.transport.playhead = t;
        self.transport.seek = Some(t);
    }

    /// Loops playback or not.
    pub fn set_looping(&mut self, looping: bool) {
        self.transport.looping = looping;
    }

    /// The Bevy side reports the player's clock.
    pub fn sync_from_player(&mut self, time: f64, playing: bool) {
        if self.transport.seek.is_none() {
            self.transport.playhead = time;
            self.transport.playing = playing;
        }
    }

    /// Takes a pending seek (for the player).
    pub fn take_seek(&mut self) -> Option<f64> {
        self.transport.seek.take()
    }

    // ----- keys -----

    /// Selects the key at `time` (or none).
    pub fn select_key(&mut self, time: Option<f64>) {
        self.selected = time.filter(|t| self.document.cutscene().key_at(*t).is_some());
    }

    /// Starts dragging the key at `time` (selecting it).
    pub fn begin_key_drag(&mut self, time: f64) {
        self.end_key_drag();
        if self.document.cutscene().key_at(time).is_some() {
            self.selected = Some(time);
            self.drag = Some(KeyDrag { before: self.document.cutscene().clone(), current: time });
        }
    }

    /// Whether a key is being dragged.
    pub fn dragging_key(&self) -> bool {
        self.drag.is_some()
    }

    /// Moves the dragged key to `to` seconds (clamped to the timeline, kept to the millisecond;
    /// a time taken by another key is skipped).
    pub fn drag_key(&mut self, to: f64) {
        let Some(current) = self.drag.as_ref().map(|d| d.current) else { return };
        let to = snap_time(to.clamp(0.0, self.duration()));
        if to == current || self.document.cutscene().key_at(to).is_some() {
            return;
        }
        let Some(index) = self.document.cutscene().key_at(current) else { return };
        let mut next = self.document.cutscene().clone();
        next.keys[index].time = to;
        next.keys.sort_by(|a, b| a.time.total_cmp(&b.time));
        if let Ok(prepared) = self.check(&next) {
            let before = self.document.replace_in_progress(next);
            if let Some(drag) = &mut self.drag {
                drag.current = to;
            }
            self.selected = Some(to);
            self.document_replaced(&before, prepared);
        }
    }

    /// Ends a drag: the whole move is one undoable edit.
    pub fn end_key_drag(&mut self) {
        if let Some(drag) = self.drag.take()
            && drag.before != *self.document.cutscene()
        {
            self.document.record("move key", drag.before);
        }
    }

    /// Moves the key at `from` to `to` in one edit.
    pub fn move_key(&mut self, from: f64, to: f64) -> bool {
        let before = self.document.cutscene().clone();
        self.begin_key_drag(from);
        self.drag_key(to);
        self.end_key_drag();
        *self.document.cutscene() != before
    }

    /// Deletes the selected key.
    pub fn delete_selected_key(&mut self) {
        let Some(time) = self.selected else { return };
        if self.edit("delete key", |c| {
            let i = c.key_at(time).ok_or("no key there")?;
            c.keys.remove(i);
            Ok(())
        }) {
            self.selected = None;
        }
    }

    /// Sets how `region` moves into the key at `time`.
    pub fn set_interpolation(&mut self, time: f64, region: FaceRegion, method: Interpolation) {
        self.edit(&format!("{} interpolation", region.name()), |c| {
            let i = c.key_at(time).ok_or("no key there")?;
            c.keys[i].region_mut(region).interpolation = method;
            Ok(())
        });
    }

    /// Turns the blink layer on or off.
    pub fn set_blinks(&mut self, enabled: bool) {
        self.edit(if enabled { "blinks on" } else { "blinks off" }, |c| {
            c.blinks.enabled = enabled;
            Ok(())
        });
    }

    // ----- gaze -----

    /// Sets what the eyes look at from `time` on (a new gaze key, or the one at that time
    /// replaced).
    pub fn set_gaze_key(&mut self, time: f64, look: crate::cutscene::Look) -> bool {
        let time = time.clamp(0.0, self.duration().max(0.0));
        let label = format!("look: {}", look.label());
        self.edit(&label, |c| {
            c.gaze.insert_key(crate::cutscene::GazeKey { time, look });
            Ok(())
        })
    }

    /// Removes the gaze key at `time`.
    pub fn remove_gaze_key(&mut self, time: f64) -> bool {
        self.edit("remove look", |c| {
            let before = c.gaze.keys.len();
            c.gaze.keys.retain(|k| k.time != time);
            if c.gaze.keys.len() == before { Err(format!("no gaze key at {time:.3} s")) } else { Ok(()) }
        })
    }

    /// Makes the eyes look at `point` (the character's head frame, metres) from the playhead on:
    /// what a click in the 3D view does.
    pub fn look_at_point(&mut self, point: [f32; 3]) -> bool {
        if !point.iter().all(|v| v.is_finite()) {
            self.error("look here: the clicked point is not a number".to_string());
            return false;
        }
        let rounded = point.map(|v| (v * 1000.0).round() / 1000.0);
        self.set_gaze_key(self.transport.playhead, crate::cutscene::Look::Point(rounded))
    }

    // ----- the line's script -----

    /// Sets the line's script (`None` or blank text: no script), which the lip-sync analysis
    /// aligns to the audio; an undoable edit, and the analysis runs again with it.
    pub fn set_transcript(&mut self, text: Option<String>) -> bool {
        let text = text.filter(|t| !t.trim().is_empty());
        if let Some(t) = &text
            && let Err(e) = crate::lipsync::Transcript::parse_in(t, self.document.cutscene().line_language().unwrap_or_default())
        {
            self.error(format!("the script cannot be used: {e}"));
            return false;
        }
        let label = if text.is_some() { "set the line's script" } else { "remove the line's script" };
        self.edit(label, |c| {
            c.transcript = text;
            Ok(())
        })
    }

    /// Sets the line's language (a BCP-47 tag; `None`: English, as a document without one), as
    /// an undoable edit; a tag this build does not support is refused with a message naming the
    /// supported ones.
    pub fn set_language(&mut self, tag: Option<String>) -> bool {
        let tag = tag.map(|t| t.trim().to_string()).filter(|t| !t.is_empty());
        if let Some(t) = &tag
            && let Err(e) = crate::lipsync::Language::from_tag(t)
        {
            self.error(format!("the line's language cannot be used: {e}"));
            return false;
        }
        if tag == self.document.cutscene().language {
            return true;
        }
        self.edit("set the line's language", |c| {
            c.language = tag;
            Ok(())
        })
    }

    /// Sets the script from the `.txt` beside the voice line (`line.wav` -> `line.txt`, the
    /// CLI's convention); a message says when there is none.
    pub fn load_script_beside_audio(&mut self) -> bool {
        let Some(audio) = self.document.cutscene().audio.clone() else {
            self.warn("the document has no voice line, so no script beside it");
            return false;
        };
        let audio = self.document.cutscene().resolve(&self.resolve_base(), &audio);
        let Some(path) = crate::lipsync::batch::script_beside(&audio) else {
            self.warn(format!("no script beside the voice line: {} does not exist", audio.with_extension("txt").display()));
            return false;
        };
        match std::fs::read_to_string(&path) {
            Ok(text) => self.set_transcript(Some(text.trim().to_string())),
            Err(e) => {
                self.error(format!("{}: {e}", path.display()));
                false
            }
        }
    }

    // ----- sketching -----

    /// Sets the sketch mode.
    pub fn set_sketch_mode(&mut self, mode: SketchMode) {
        if self.sketch_mode != mode {
            self.sketch_mode = mode;
            self.slots = Default::default();
            self.slots_source = None;
        }
    }

    /// The expressions the timeline shows at `t` (what a new key holds in the regions not sketched).
    fn timeline_expressions(&self, t: f64) -> [[f32; Expression::COUNT]; FaceRegion::COUNT] {
        let mut out = [[0.0; Expression::COUNT]; FaceRegion::COUNT];
        if let Some(p) = &self.prepared {
            p.expressions_into(t, &mut out);
        }
        out
    }

    /// A stroke drawn for `region` (canvas coordinates; `origin` is the canvas slot's top-left
    /// corner in the window, for the `StrokeFinished` message): recognized with the active
    /// profile, then used as the sketch mode says (see the module docs).
    pub fn sketch_stroke(&mut self, region: FaceRegion, stroke: Stroke, origin: (f32, f32)) -> Option<Recognition> {
        let recognition = match self.profiles.recognizer().recognize(region, &stroke) {
            Ok(r) => r,
            Err(e) => {
                self.error(e.to_string());
                return None;
            }
        };
        let mut in_window = stroke.clone();
        for p in &mut in_window.points {
            p.x += origin.0;
            p.y += origin.1;
        }
        self.request(StudioRequest::StrokeFinished { region, stroke: in_window });
        let weights = recognition.weights();
        let features = recognition.features.clone().or_else(|| crate::sketch::analyze(&stroke).ok().map(|a| a.features));
        self.slots[region.index()] = SketchSlot { stroke: Some(stroke.clone()), weights, features, from_key: false };
        if self.sketch_mode == SketchMode::Keyframe {
            let t = snap_time(self.transport.playhead);
            let held = self.timeline_expressions(t);
            let changed = self.edit(&format!("sketch {}", region.name().replace('_', " ")), |c| {
                let index = match c.key_at(t) {
                    Some(i) => i,
                    None => {
                        let mut key = CutsceneKey { time: t, ..CutsceneKey::default() };
                        for r in FaceRegion::ALL {
                            key.region_mut(r).set_row(&held[r.index()]);
                        }
                        c.insert_key(key)
                    }
                };
                let key = c.keys[index].region_mut(region);
                key.set_row(&weights);
                key.stroke = Some(stroke);
                Ok(())
            });
            if changed {
                self.selected = Some(t);
            }
        }
        Some(recognition)
    }

    /// Clears a slot: in keyframe mode the region of the key at the playhead goes back to neutral.
    pub fn clear_slot(&mut self, region: FaceRegion) {
        self.slots[region.index()] = SketchSlot::default();
        if self.sketch_mode == SketchMode::Keyframe {
            let t = snap_time(self.transport.playhead);
            if self.document.cutscene().key_at(t).is_some() {
                self.edit(&format!("clear {}", region.name().replace('_', " ")), |c| {
                    let i = c.key_at(t).ok_or("no key there")?;
                    let interpolation = c.keys[i].region(region).interpolation;
                    *c.keys[i].region_mut(region) = RegionKey { interpolation, ..RegionKey::default() };
                    Ok(())
                });
            }
        }
    }

    /// Puts the pose-mode slots on the timeline as a key at the playhead (regions without a
    /// stroke hold what the timeline shows there).
    pub fn add_key_from_slots(&mut self) {
        let t = snap_time(self.transport.playhead);
        let held = self.timeline_expressions(t);
        let slots = self.slots.clone();
        if self.edit("add key", |c| {
            let mut key = match c.key_at(t) {
                Some(i) => c.keys[i].clone(),
                None => {
                    let mut key = CutsceneKey { time: t, ..CutsceneKey::default() };
                    for r in FaceRegion::ALL {
                        key.region_mut(r).set_row(&held[r.index()]);
                    }
                    key
                }
            };
            for r in FaceRegion::ALL {
                if let Some(stroke) = &slots[r.index()].stroke {
                    key.region_mut(r).set_row(&slots[r.index()].weights);
                    key.region_mut(r).stroke = Some(stroke.clone());
                }
            }
            c.insert_key(key);
            Ok(())
        }) {
            self.selected = Some(t);
        }
    }

    /// In keyframe mode, the slots show the key at the playhead (re-read when it changes).
    pub fn refresh_slots(&mut self) {
        if self.sketch_mode != SketchMode::Keyframe {
            return;
        }
        let t = snap_time(self.transport.playhead);
        let key = self.document.cutscene().key_at(t);
        let source = (self.revision, key.map(|i| self.document.cutscene().keys[i].time));
        if self.slots_source == Some(source) {
            return;
        }
        self.slots_source = Some(source);
        for region in FaceRegion::ALL {
            self.slots[region.index()] = match key {
                None => SketchSlot::default(),
                Some(i) => {
                    let k = self.document.cutscene().keys[i].region(region);
                    let features = match (&self.slots[region.index()], &k.stroke) {
                        // the slot already analysed this very stroke
                        (slot, Some(s)) if slot.stroke.as_ref() == Some(s) && slot.features.is_some() => slot.features.clone(),
                        (_, Some(s)) => crate::sketch::analyze(s).ok().map(|a| a.features),
                        _ => None,
                    };
                    SketchSlot { stroke: k.stroke.clone(), weights: k.row(), features, from_key: true }
                }
            };
        }
    }

    /// What the studio's `SketchLayer` should show: the registration's expression, or the
    /// pose-mode slots; `None` claims nothing.
    pub fn sketch_layer(&self) -> Option<LayerPose> {
        if let Some(registration) = &self.registration
            && let Some((region, expression)) = registration.current()
        {
            let mut layer = LayerPose::default();
            for r in FaceRegion::ALL {
                let mut row = [0.0; Expression::COUNT];
                row[if r == region { expression } else { Expression::Neutral }.index()] = 1.0;
                layer.set_region(r, row);
            }
            return Some(layer);
        }
        if self.sketch_mode == SketchMode::Pose && self.slots.iter().any(|s| s.stroke.is_some()) {
            let mut layer = LayerPose::default();
            for r in FaceRegion::ALL {
                if self.slots[r.index()].stroke.is_some() {
                    layer.set_region(r, self.slots[r.index()].weights);
                }
            }
            return Some(layer);
        }
        None
    }
}
