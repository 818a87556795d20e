//! The studio (feature `studio`): the paper's whole system in one bevy_egui app. Open a character
//! and a voice line, register your own strokes once, sketch key expressions on a timeline as long
//! as the audio, see and hear the result at once, and save or export it.
//!
//! The studio edits a [`Cutscene`](crate::cutscene::Cutscene) document and reuses the crate for
//! everything it shows: strokes are recognized by [`SketchRecognizer`](crate::sketch::SketchRecognizer)
//! and sent on as [`StrokeFinished`](crate::sketch::StrokeFinished) messages, the face follows a
//! [`CutscenePlayer`](crate::cutscene::CutscenePlayer) (which plays the audio in step) plus the
//! [`SketchLayer`](crate::runtime::SketchLayer) for previews and registration, the waveform comes
//! from [`MonoStream`](crate::lipsync::MonoStream), the curves from
//! [`IntervalPlan`](crate::timeline::IntervalPlan), exports from [`crate::export`],
//! and every save goes through [`crate::io::write_atomic`].
//!
//! # Layout of the module
//! Everything but `plugin` and `viewport` is free of ECS queries: [`StudioState`] is plain
//! data with methods (the same ones the UI, the scripts and the tests call), and each panel is a
//! function `fn(&mut egui::Ui, &mut StudioState)`, so tests drive the UI headless with
//! `egui_kittest`. Side effects that need Bevy (spawning the character, seeking the audio,
//! screenshots) are queued in the state as [`StudioRequest`]s that a system drains.
//!
//! The files, from those that import nothing of the studio up (no two import each other):
//! - `history` (undo and redo, snapshots of the document), `document` (the cutscene, its file,
//!   its unsaved state and history; imports `history`), `media` (the voice line's length,
//!   lip-sync curve and waveform peaks), `jobs` (media reading and exports on threads; imports
//!   `media`), `registration` (the guided per-user pass, plain data), `resources` (the Bevy types the plugin, viewport and scripts share),
//!   `memory` (widget state in egui's memory), `frame_costs` (feature `studio_profiling`);
//! - `profiles` (per-user sketch profiles, switching, recognition mode), `storage` (settings,
//!   the recovery file, document paths, export formats), `dialog` (the built-in file browser);
//! - `state`: [`StudioState`], the document and its edits (each one undoable), transport, sketch
//!   slots, its jobs, messages and requests;
//! - `files` (open, save, autosave and recovery, export: methods of the state),
//!   `registration_panel` (running the registration pass, its panel and the classification
//!   table), `actions` (the one action table: label, menu, shortcut, when enabled, what it runs);
//! - `canvas`, `timeline`, `curves`, `panels`: the UI; each widget keeps its own state (a stroke
//!   being drawn, a gesture, a draft script, cached curves) in egui's memory;
//! - `viewport` (the 3D view: cameras, orbit, the free central rectangle), `script` (scripted
//!   runs: the smoke test; with `studio_profiling` a cost measurement), `plugin`
//!   ([`StudioPlugin`]).

pub(crate) mod actions;
pub(crate) mod canvas;
pub(crate) mod curves;
pub(crate) mod dialog;
pub(crate) mod document;
pub(crate) mod files;
#[cfg(feature = "studio_profiling")]
pub(crate) mod frame_costs;
pub(crate) mod history;
pub(crate) mod jobs;
pub(crate) mod media;
pub(crate) mod memory;
pub(crate) mod panels;
pub(crate) mod plugin;
pub(crate) mod profiles;
pub(crate) mod registration;
pub(crate) mod registration_panel;
pub(crate) mod resources;
pub(crate) mod script;
pub(crate) mod state;
pub(crate) mod storage;
pub(crate) mod timeline;
pub(crate) mod viewport;

pub use actions::{ACTIONS, ActionEntry, Menu, StudioAction};
pub use plugin::StudioPlugin;
pub use resources::{StudioCharacter, StudioOpen, StudioOwned, StudioSettings, StudioStage, StudioSystems, file_asset_path, register_studio_file_source};
#[cfg(feature = "studio_profiling")]
pub use frame_costs::{FrameCost, StudioFrameCosts};
pub use script::StudioScript;
pub use state::{MessageLevel, SketchMode, StudioMessage, StudioRequest, StudioState};
pub use viewport::StudioCamera;
pub use canvas::{CanvasTarget, StrokeInProgress, stroke_in_progress};
pub use curves::{CurvesCache, RegionCurves};
pub use dialog::{DialogOutcome, DialogPurpose, FileDialog};
pub use document::Document;
pub use storage::{ExportKind, Recovery, StudioConfig, absolute, export, normalize};
pub use history::{History, ProfileState};
pub use media::{Media, MediaKey, Peaks};
pub use panels::{script_draft, studio_ui};
pub use profiles::Profiles;
pub use registration::{Registration, StepOutcome};
pub use registration_panel::TableCache;
pub use script::{Step, stroke_in_slot};
pub use state::{CharacterStatus, PendingAction, SketchSlot, Transport, UiState, snap_time};
pub use timeline::{Gesture, TimelineGeometry, describe_stretch, script_strip, timeline_geometry, timeline_gesture};
pub use viewport::{OrbitCamera, StudioOwnedCamera, StudioUiCamera, orbit_camera};
