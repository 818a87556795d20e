//! The studio's Bevy types, which the plugin, the viewport and scripted runs share: its settings,
//! whether it is open, the character markers, its system sets, what the Bevy side tracks
//! ([`StudioStage`]), and the asset source for files opened from anywhere. Imports no other file
//! of the studio.

use std::path::{Path, PathBuf};

use bevy::asset::io::AssetSourceBuilder;
use bevy::prelude::*;

use crate::cutscene::{CutsceneAsset, CutscenePlayer};
use crate::runtime::SketchLayer;

/// Name of the asset source rooted at the file system's root.
pub const FILE_SOURCE: &str = "studio_fs";

/// Registers the asset source the studio loads files opened from any folder through. Call it
/// before adding `DefaultPlugins`.
pub fn register_studio_file_source(app: &mut App) {
    app.register_asset_source(FILE_SOURCE, AssetSourceBuilder::platform_default("/", None));
}

/// The asset path of a file anywhere on disk, through `FILE_SOURCE`.
pub fn file_asset_path(path: &Path) -> String {
    format!("{FILE_SOURCE}://{}", path.to_string_lossy().trim_start_matches('/'))
}

/// The studio's settings.
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct StudioSettings {
    /// Per-user data: `settings.ron` (recent files, the profile in use), `profiles/`, and the
    /// autosave `recovery.ron`. Tests point it at a temporary folder.
    pub data_dir: PathBuf,
    /// A cutscene to open at start.
    pub open: Option<PathBuf>,
    /// A character to start a new document with (instead of `open`).
    pub character: Option<PathBuf>,
    /// A voice line for the new document.
    pub audio: Option<PathBuf>,
    /// Open the bundled demo cutscene (untitled) when nothing else is named.
    pub open_demo: bool,
    /// The key that shows and hides the studio (in a game); `None`: always shown.
    pub toggle_key: Option<KeyCode>,
    /// Whether the studio is shown at start.
    pub start_open: bool,
    /// Seconds between autosaves of unsaved edits.
    pub autosave_seconds: f32,
    /// The 3D view's background.
    pub background: Color,
    /// Play the voice line's sound (off for measurements).
    pub play_audio: bool,
}

impl Default for StudioSettings {
    fn default() -> Self {
        StudioSettings {
            data_dir: StudioSettings::default_data_dir(),
            open: None,
            character: None,
            audio: None,
            open_demo: false,
            toggle_key: None,
            start_open: true,
            autosave_seconds: 5.0,
            background: Color::srgb(0.23, 0.24, 0.27),
            play_audio: true,
        }
    }
}

impl StudioSettings {
    /// `$SKETCH_FACE_STUDIO_DIR`, else `$XDG_DATA_HOME/bevy_sketch_face/studio`, else
    /// `~/.local/share/bevy_sketch_face/studio`, else `./.sketch_face_studio`.
    pub fn default_data_dir() -> PathBuf {
        if let Some(dir) = std::env::var_os("SKETCH_FACE_STUDIO_DIR") {
            return PathBuf::from(dir);
        }
        if let Some(dir) = std::env::var_os("XDG_DATA_HOME").filter(|d| !d.is_empty()) {
            return PathBuf::from(dir).join("bevy_sketch_face/studio");
        }
        if let Some(home) = std::env::var_os("HOME").filter(|d| !d.is_empty()) {
            return PathBuf::from(home).join(".local/share/bevy_sketch_face/studio");
        }
        PathBuf::from(".sketch_face_studio")
    }
}

/// Whether the studio is shown.
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq, Reflect)]
#[reflect(Resource)]
pub struct StudioOpen(pub bool);

/// The character the studio authors on. A game puts it on its own character (with the files it
/// was made from, for export); the studio puts it on the characters it spawns.
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default)]
pub struct StudioCharacter {
    /// The character's glTF file.
    pub file: Option<PathBuf>,
    /// Its rig file, if it needs one.
    pub rig_file: Option<PathBuf>,
}

/// A character the studio spawned (replaced when another is opened).
#[derive(Component, Clone, Copy, Debug, Default)]
pub struct StudioOwned;

/// System sets of the studio, in order (see the module docs).
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StudioSystems {
    /// The show/hide key and the state's clock.
    Input,
    /// Requests, the document and the transport to the character.
    Apply,
    /// The 3D camera.
    View,
    /// The panels (in `EguiPrimaryContextPass`).
    Ui,
}

/// What the Bevy side of the studio tracks.
#[derive(Resource, Default)]
pub struct StudioStage {
    /// The character authored on.
    pub character: Option<Entity>,
    /// Whether the studio spawned it.
    pub owned: bool,
    pub(crate) scene: Option<Handle<bevy::world_serialization::WorldAsset>>,
    pub(crate) cutscene: Option<Handle<CutsceneAsset>>,
    pub(crate) synced_revision: Option<u64>,
    pub(crate) synced_media: Option<u64>,
    /// The game's own player and sketch layer on its character, given back on close.
    pub(crate) saved_player: Option<CutscenePlayer>,
    pub(crate) saved_sketch: Option<SketchLayer>,
    pub(crate) installed: bool,
    pub(crate) sketch_claimed: bool,
    pub(crate) load_failed_reported: bool,
    /// A framing is wanted once the viewport has its size.
    pub frame_pending: bool,
    /// Frames the viewport has been applied for.
    pub viewport_frames: u32,
}

