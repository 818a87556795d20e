//! [`StudioPlugin`]: the studio in any Bevy app, the studio example's or a game's own.
//!
//! The plugin keeps a [`StudioState`] resource and, in [`StudioSystems`]:
//! - `Input` (in `Update`): the show/hide key, the state's clock (jobs, autosave);
//! - `Apply` (in `Update`): the state's requests (spawning the character, strokes as
//!   `StrokeFinished` messages, screenshots, quit), the document as a [`CutsceneAsset`] on the
//!   character's [`CutscenePlayer`] (which plays the voice line in step), the transport, and the
//!   sketch preview or registration expression on the character's [`SketchLayer`];
//! - `View` (in `Update`): the 3D camera, its viewport and orbit ([`super::viewport`]);
//! - `Ui` (in `EguiPrimaryContextPass`): the panels.
//!
//! The face is only ever changed through the layers of [`crate::runtime::layers`]: the cutscene
//! through the player's `CutsceneLayer`, previews through the `SketchLayer`.
//!
//! # In a game
//! Add the plugin after `DefaultPlugins` and [`SketchFacePlugin`](crate::SketchFacePlugin), mark the
//! character to author on with [`StudioCharacter`] (naming its glTF and rig files, for export),
//! and give [`StudioSettings::toggle_key`]. While the studio is open its own camera shows the face
//! in the free area, the game's cameras and lights are left as they are, the game's sketch input
//! is paused, and the character's `CutscenePlayer` and `SketchLayer` are the studio's; closing it
//! gives them back.
//!
//! # Opening files from anywhere
//! Bevy loads assets from its asset folder; call [`register_studio_file_source`] before
//! `DefaultPlugins` so characters opened from any folder load (the studio example does).

use std::path::Path;
use std::sync::Arc;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_egui::input::egui_wants_any_pointer_input;
use bevy_egui::{EguiContexts, EguiGlobalSettings, EguiPlugin, EguiPrimaryContextPass};

use crate::cutscene::{CutsceneAsset, CutscenePlayer};
use crate::runtime::{FaceCharacter, FaceRigBound, SketchLayer};
use crate::sketch::{ActiveSketchProfile, SketchSystems, StrokeFinished};

#[cfg(feature = "studio_profiling")]
use super::frame_costs::{StudioFrameCosts, time_egui_pass_end, time_egui_pass_start, time_output_end, time_output_start};
use super::script::run_script;
use super::state::{CharacterStatus, StudioRequest, StudioState};
use super::viewport;
use super::resources::{FILE_SOURCE, file_asset_path, StudioCharacter, StudioOpen, StudioOwned, StudioSettings, StudioStage, StudioSystems};

/// The studio (see the module docs).
#[derive(Default)]
pub struct StudioPlugin {
    /// Initial settings (also a resource).
    pub settings: StudioSettings,
}

impl Plugin for StudioPlugin {
    fn build(&self, app: &mut App) {
        if !app.is_plugin_added::<EguiPlugin>() {
            app.add_plugins(EguiPlugin::default());
        }
        // The studio's UI camera holds the primary context: the 3D camera's viewport must not
        // shrink the panels.
        app.world_mut().resource_mut::<EguiGlobalSettings>().auto_create_primary_context = false;
        let mut state = StudioState::new(self.settings.data_dir.clone());
        state.set_autosave_seconds(self.settings.autosave_seconds as f64);
        app.insert_resource(self.settings.clone())
            .insert_resource(StudioOpen(self.settings.start_open || self.settings.toggle_key.is_none()))
            .insert_resource(state)
            .init_resource::<StudioStage>()
            .register_type::<StudioSettings>()
            .register_type::<StudioOpen>()
            .register_type::<StudioCharacter>()
            .register_type::<viewport::StudioCamera>()
            .register_type::<viewport::OrbitCamera>()
            .configure_sets(Update, (StudioSystems::Input, StudioSystems::Apply, StudioSystems::View).chain())
            .configure_sets(EguiPrimaryContextPass, StudioSystems::Ui)
            // The studio's canvas draws while it is open; otherwise a game's own sketch input
            // ignores the pointer while egui wants it.
            .configure_sets(Update, SketchSystems::Input.run_if(studio_closed.and_then(not(egui_wants_any_pointer_input))))
            .add_systems(Startup, (viewport::spawn_ui_camera, open_start_files))
            .add_systems(Update, (run_script, toggle_studio, tick_state).chain().in_set(StudioSystems::Input))
            .add_systems(
                Update,
                (adopt_game_character, apply_requests, install_on_character, sync_cutscene, sync_sketch_layer, watch_character_load)
                    .chain()
                    .in_set(StudioSystems::Apply),
            )
            .add_systems(
                Update,
                (
                    viewport::ensure_studio_camera,
                    viewport::apply_viewport,
                    viewport::frame_when_ready,
                    viewport::orbit_from_framing,
                    viewport::orbit_camera.run_if(not(egui_wants_any_pointer_input)),
                    viewport::click_to_look.run_if(not(egui_wants_any_pointer_input)),
                )
                    .chain()
                    .in_set(StudioSystems::View),
            )
            .add_systems(EguiPrimaryContextPass, studio_ui_system.in_set(StudioSystems::Ui))
            .add_systems(Last, save_on_exit)
            .add_observer(on_rig_bound);
        #[cfg(feature = "studio_profiling")]
        app.init_resource::<StudioFrameCosts>()
            .add_systems(PostUpdate, time_egui_pass_start.before(bevy_egui::EguiPostUpdateSet::EndPass))
            .add_systems(
                PostUpdate,
                (time_egui_pass_end, time_output_start)
                    .chain()
                    .after(bevy_egui::EguiPostUpdateSet::EndPass)
                    .before(bevy_egui::EguiPostUpdateSet::ProcessOutput),
            )
            .add_systems(PostUpdate, time_output_end.after(bevy_egui::EguiPostUpdateSet::ProcessOutput));
    }
}

fn studio_closed(open: Res<StudioOpen>) -> bool {
    !open.0
}

/// Opens what the settings name.
fn open_start_files(settings: Res<StudioSettings>, mut state: ResMut<StudioState>) {
    if settings.character.is_some() || settings.audio.is_some() {
        let character = match &settings.character {
            Some(c) => Some(c.clone()),
            None => state.bundled_file("characters/kiko.glb"),
        };
        state.new_document_for(character.as_deref(), None);
        if let Some(audio) = &settings.audio {
            state.open_audio(audio);
        }
    } else if let Some(open) = &settings.open {
        state.open_cutscene(open);
    } else if settings.open_demo {
        state.open_demo();
    }
}

fn toggle_studio(settings: Res<StudioSettings>, keys: Res<ButtonInput<KeyCode>>, mut open: ResMut<StudioOpen>) {
    if let Some(key) = settings.toggle_key
        && keys.just_pressed(key)
    {
        open.0 = !open.0;
    }
}

fn tick_state(
    time: Res<Time<Real>>,
    mut state: ResMut<StudioState>,
    #[cfg(feature = "studio_profiling")] mut costs: ResMut<StudioFrameCosts>,
) {
    #[cfg(feature = "studio_profiling")]
    let start = std::time::Instant::now();
    state.tick(time.delta_secs_f64());
    #[cfg(feature = "studio_profiling")]
    costs.add_systems(start.elapsed());
}

/// A game's `StudioCharacter` becomes the character authored on (with a new document for it,
/// unless one was opened).
fn adopt_game_character(
    games: Query<(Entity, &StudioCharacter), Without<StudioOwned>>,
    mut stage: ResMut<StudioStage>,
    mut state: ResMut<StudioState>,
) {
    if stage.character.is_some_and(|c| !stage.owned && games.contains(c)) {
        return;
    }
    let Some((entity, character)) = games.iter().next() else {
        if !stage.owned && stage.character.is_some() {
            // the game's character went away
            stage.character = None;
            stage.installed = false;
        }
        return;
    };
    stage.character = Some(entity);
    stage.owned = false;
    stage.installed = false;
    stage.frame_pending = true;
    // the game's character is never replaced: the document only names its files
    state.set_game_character(true);
    if state.cutscene().character.is_empty() || state.document_path().is_none() {
        state.new_document_for(character.file.as_deref(), character.rig_file.as_deref());
    }
    state.character_status = CharacterStatus::Loading;
}

#[allow(clippy::too_many_arguments)]
fn apply_requests(
    mut state: ResMut<StudioState>,
    mut stage: ResMut<StudioStage>,
    settings: Res<StudioSettings>,
    assets: Res<AssetServer>,
    mut commands: Commands,
    mut strokes: MessageWriter<StrokeFinished>,
    mut exit: MessageWriter<AppExit>,
    #[cfg(feature = "studio_profiling")] mut costs: ResMut<StudioFrameCosts>,
) {
    #[cfg(feature = "studio_profiling")]
    let start = std::time::Instant::now();
    for request in state.take_requests() {
        match request {
            StudioRequest::LoadCharacter { path, rig } => {
                if stage.character.is_some() && !stage.owned {
                    continue;
                }
                if let Some(old) = stage.character.take() {
                    commands.entity(old).despawn();
                }
                stage.scene = None;
                stage.installed = false;
                stage.load_failed_reported = false;
                let Some(path) = path else { continue };
                let source_ok = assets.get_source(FILE_SOURCE).is_ok();
                let load = |p: &Path| if source_ok { file_asset_path(p) } else { p.to_string_lossy().into_owned() };
                if !source_ok {
                    warn!("studio: the `{FILE_SOURCE}` asset source is not registered (call register_studio_file_source before DefaultPlugins); loading {} through the default source", path.display());
                }
                let scene: Handle<bevy::world_serialization::WorldAsset> = assets.load(GltfAssetLabel::Scene(0).from_asset(load(&path)));
                let face = match &rig {
                    Some(r) => FaceCharacter::with_rig_file(assets.load(load(r))),
                    None => FaceCharacter::default(),
                };
                let mut player = CutscenePlayer::new(stage.cutscene.clone().unwrap_or_default()).paused();
                player.play_audio = settings.play_audio;
                let entity = commands
                    .spawn((
                        Name::new("studio character"),
                        WorldAssetRoot(scene.clone()),
                        face,
                        StudioCharacter { file: Some(path.clone()), rig_file: rig.clone() },
                        StudioOwned,
                        player,
                        SketchLayer::default(),
                        Transform::default(),
                    ))
                    .id();
                stage.character = Some(entity);
                stage.owned = true;
                stage.scene = Some(scene);
                stage.installed = true;
                stage.synced_revision = None;
                stage.frame_pending = true;
            }
            StudioRequest::StrokeFinished { region, stroke } => {
                strokes.write(StrokeFinished { region, stroke });
            }
            StudioRequest::FrameFace => stage.frame_pending = true,
            StudioRequest::Screenshot(path) => {
                commands.spawn(Screenshot::primary_window()).observe(save_to_disk(path));
            }
            StudioRequest::Quit => {
                exit.write(AppExit::Success);
            }
        }
    }
    #[cfg(feature = "studio_profiling")]
    costs.add_systems(start.elapsed());
}

/// Puts the studio's player and sketch layer on a game's character while the studio is open,
/// and gives the game's back when it closes.
fn install_on_character(
    open: Res<StudioOpen>,
    settings: Res<StudioSettings>,
    mut stage: ResMut<StudioStage>,
    mut characters: Query<(Option<&mut CutscenePlayer>, Option<&mut SketchLayer>)>,
    mut commands: Commands,
) {
    let Some(entity) = stage.character else { return };
    if stage.owned {
        return;
    }
    let Ok((player, sketch)) = characters.get_mut(entity) else { return };
    if open.0 && !stage.installed {
        stage.saved_player = player.map(|p| p.clone());
        stage.saved_sketch = sketch.map(|s| s.clone());
        let mut ours = CutscenePlayer::new(stage.cutscene.clone().unwrap_or_default()).paused();
        ours.play_audio = settings.play_audio;
        commands.entity(entity).insert((ours, SketchLayer::default()));
        stage.installed = true;
        stage.synced_revision = None;
        stage.frame_pending = true;
    } else if !open.0 && stage.installed {
        let mut entity_commands = commands.entity(entity);
        match stage.saved_player.take() {
            Some(p) => entity_commands.insert(p),
            None => entity_commands.remove::<CutscenePlayer>(),
        };
        entity_commands.insert(stage.saved_sketch.take().unwrap_or_default());
        entity_commands.remove::<(AudioPlayer, bevy::audio::AudioSink)>();
        stage.installed = false;
        stage.sketch_claimed = false;
    }
}

/// The document as the character's cutscene, the transport both ways.
#[allow(clippy::too_many_arguments)]
fn sync_cutscene(
    open: Res<StudioOpen>,
    time: Res<Time>,
    mut state: ResMut<StudioState>,
    mut stage: ResMut<StudioStage>,
    mut cutscenes: ResMut<Assets<CutsceneAsset>>,
    mut players: Query<&mut CutscenePlayer>,
    mut profile: ResMut<ActiveSketchProfile>,
    mut commands: Commands,
    #[cfg(feature = "studio_profiling")] mut costs: ResMut<StudioFrameCosts>,
) {
    #[cfg(feature = "studio_profiling")]
    let start = std::time::Instant::now();
    // the game's sketch input (and anything else reading the active profile) reads the same way
    if (profile.profile() != state.profiles().active() || profile.recognizer().settings().mode != state.profiles().mode())
        && let Ok(active) = ActiveSketchProfile::new(state.profiles().active().clone(), state.profiles().mode())
    {
        *profile = active;
    }
    if !open.0 || !stage.installed {
        #[cfg(feature = "studio_profiling")]
        costs.add_systems(start.elapsed());
        return;
    }
    let character = stage.character;
    let player = character.and_then(|c| players.get_mut(c).ok());
    let Some(mut player) = player else {
        // no character: the playhead still moves
        if state.transport.playing {
            let t = state.transport.playhead + time.delta_secs_f64();
            if t >= state.duration() {
                if state.transport.looping { state.seek(0.0) } else { state.pause() }
            } else {
                state.transport.playhead = t;
            }
        }
        #[cfg(feature = "studio_profiling")]
        costs.add_systems(start.elapsed());
        return;
    };
    if stage.synced_revision != Some(state.revision()) {
        if let Some(prepared) = state.prepared().cloned() {
            let audio = state.media().and_then(|m| m.audio.clone());
            let asset = CutsceneAsset { prepared: Arc::clone(&prepared), audio };
            let new_media = stage.synced_media != Some(state.media_revision());
            let handle = match (&stage.cutscene, new_media) {
                // same audio: replace in place, the player (and its sound) carry on
                (Some(h), false) => {
                    let _ = cutscenes.insert(h.id(), asset);
                    h.clone()
                }
                _ => cutscenes.add(asset),
            };
            if new_media && let Some(c) = character {
                // the new voice line starts from the playhead when played
                commands.entity(c).remove::<(AudioPlayer, bevy::audio::AudioSink)>();
            }
            if player.cutscene != handle {
                player.cutscene = handle.clone();
                let t = state.transport.playhead;
                player.seek(t);
            }
            player.refresh();
            stage.cutscene = Some(handle);
            stage.synced_media = Some(state.media_revision());
        }
        stage.synced_revision = Some(state.revision());
    }
    if let Some(t) = state.take_seek() {
        player.seek(t);
        player.refresh();
    }
    if state.transport.playing != player.is_playing() {
        if state.transport.playing { player.play() } else { player.pause() }
    }
    player.looping = state.transport.looping;
    let (t, playing) = (player.time(), player.is_playing());
    state.sync_from_player(t, playing);
    #[cfg(feature = "studio_profiling")]
    costs.add_systems(start.elapsed());
}

/// The state's preview or registration expression on the character's `SketchLayer`.
fn sync_sketch_layer(state: Res<StudioState>, mut stage: ResMut<StudioStage>, open: Res<StudioOpen>, mut layers: Query<&mut SketchLayer>) {
    let Some(entity) = stage.character else { return };
    if !open.0 || !stage.installed {
        return;
    }
    let Ok(mut layer) = layers.get_mut(entity) else { return };
    match state.sketch_layer() {
        Some(wanted) => {
            if layer.0 != wanted {
                layer.0 = wanted;
            }
            stage.sketch_claimed = true;
        }
        None if stage.sketch_claimed => {
            *layer = SketchLayer::default();
            stage.sketch_claimed = false;
        }
        None => {}
    }
}

/// A character that failed to load is an error on screen.
fn watch_character_load(assets: Res<AssetServer>, mut stage: ResMut<StudioStage>, mut state: ResMut<StudioState>) {
    let Some(scene) = &stage.scene else { return };
    if stage.load_failed_reported {
        return;
    }
    if let bevy::asset::LoadState::Failed(error) = assets.load_state(scene) {
        stage.load_failed_reported = true;
        let text = format!("the character could not be loaded: {error}");
        state.character_status = CharacterStatus::Failed(text.clone());
        state.error(text);
    }
}

fn on_rig_bound(bound: On<FaceRigBound>, stage: Res<StudioStage>, mut state: ResMut<StudioState>) {
    if stage.character != Some(bound.entity) {
        return;
    }
    let report = &bound.report;
    let detection = &report.detection;
    // One preset for both (the usual case) is named once, so the line fits over the 3D view.
    let source = match (detection.expressions, detection.speech) {
        (None, None) if report.from_rig_file => "its rig file".to_string(),
        (None, None) => "no face preset".to_string(),
        (e, s) if e == s => format!("{}{}", e.map_or("none", |p| p.label()), if report.from_rig_file { "; rig file" } else { "" }),
        (e, s) => format!(
            "expressions: {}; speech: {}{}",
            e.map_or("none", |p| p.label()),
            s.map_or("none", |p| p.label()),
            if report.from_rig_file { "; rig file" } else { "" }
        ),
    };
    let summary = format!("{} targets; {source}", report.target_count);
    if !bound.report.has_face_targets() {
        state.warn(format!("the character has no face targets the studio can drive: {summary}"));
    }
    state.character_status = CharacterStatus::Ready(summary);
}

/// The panels.
fn studio_ui_system(
    mut contexts: EguiContexts,
    open: Res<StudioOpen>,
    mut state: ResMut<StudioState>,
    mut styled: Local<bool>,
    #[cfg(feature = "studio_profiling")] mut costs: ResMut<StudioFrameCosts>,
) -> Result {
    #[cfg(feature = "studio_profiling")]
    let start = std::time::Instant::now();
    let ctx = contexts.ctx_mut()?;
    if !*styled {
        super::panels::apply_style(ctx);
        *styled = true;
    }
    if !open.0 {
        state.ui.viewport_rect = None;
        return Ok(());
    }
    let mut root = bevy_egui::egui::Ui::new(
        ctx.clone(),
        "studio_root".into(),
        bevy_egui::egui::UiBuilder::new().layer_id(bevy_egui::egui::LayerId::background()).max_rect(ctx.viewport_rect()),
    );
    super::panels::studio_ui(&mut root, &mut state);
    #[cfg(feature = "studio_profiling")]
    costs.add_ui(start.elapsed());
    Ok(())
}

/// On exit the unsaved work is autosaved (and offered next time), or the recovery file removed.
fn save_on_exit(mut exits: MessageReader<AppExit>, mut state: ResMut<StudioState>) {
    if exits.read().next().is_some() {
        state.shutdown();
    }
}
