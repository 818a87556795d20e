//! The thin Bevy layer of cutscenes: [`CutsceneAsset`] (a `*.cutscene.ron` file loaded with
//! everything it names, prepared), and [`CutscenePlayer`], which plays one on a character by
//! writing its [`CutsceneLayer`] every frame.
//!
//! ```no_run
//! use bevy::prelude::*;
//! use bevy_sketch_face::cutscene::{CutscenePlayer, CutsceneFinished};
//! use bevy_sketch_face::prelude::*;
//!
//! fn setup(mut commands: Commands, assets: Res<AssetServer>) {
//!     commands
//!         .spawn((
//!             WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset("characters/kiko.glb"))),
//!             FaceCharacter::default(),
//!             CutscenePlayer::new(assets.load("cutscenes/hello.cutscene.ron")),
//!         ))
//!         .observe(|done: On<CutsceneFinished>| info!("{} finished", done.entity));
//! }
//! # fn main() { App::new().add_plugins((DefaultPlugins, SketchFacePlugin::default())).add_systems(Startup, setup).run(); }
//! ```
//!
//! The clock advances with [`Time`] times the player's speed. When the entity has an
//! `AudioSink` (feature `audio`, the player starts the cutscene's audio itself), the clock follows
//! the sink's position whenever they drift apart by more than
//! [`SINK_DRIFT_SECONDS`](crate::lipsync::SINK_DRIFT_SECONDS), as lip-sync playback does;
//! a machine without an audio device has no sink, and `Time` alone drives it.
//!
//! Events, triggered on the character entity in this order, each exactly once per play-through:
//! [`CutsceneStarted`] when the clock first moves (or a loop begins again), [`CutsceneKeyReached`]
//! for every key as the playhead reaches it (a key at 0 s right after the start), and
//! [`CutsceneFinished`] at the end (before the next loop's start). [`CutscenePlayer::seek`] moves
//! the playhead without events for the keys it skips; [`CutscenePlayer::restart`] begins a new
//! play-through.

use std::sync::Arc;

use bevy::asset::{AssetLoader, LoadContext, io::Reader};
use bevy::prelude::*;

use super::document::{Cutscene, CutsceneError};
use super::prepared::PreparedCutscene;
use super::sources::{CutsceneInputs, InputKind};
use super::document::Look;
use super::gaze_lane::GazeClaim;
use crate::io::RonDocument;
use crate::gaze::{AutoGaze, CutsceneLookAt, LookAt};
use crate::runtime::{CutsceneLayer, FaceSystems};

/// A loaded cutscene: prepared (lip-sync analysed, intervals planned) and with its audio's
/// bytes, so a player can start the sound without another file read.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct CutsceneAsset {
    /// The cutscene, ready to sample (shared between every character that plays it).
    pub prepared: Arc<PreparedCutscene>,
    /// The voice line's bytes (a WAV), when the cutscene has audio.
    pub audio: Option<Arc<[u8]>>,
}

impl CutsceneAsset {
    /// An asset from a cutscene prepared elsewhere (a tool, the studio).
    pub fn new(prepared: PreparedCutscene, audio: Option<Arc<[u8]>>) -> CutsceneAsset {
        CutsceneAsset { prepared: Arc::new(prepared), audio }
    }
}

/// Loads `*.cutscene.ron` files: reads the document and every file it names (relative to the
/// cutscene's own folder), analyses the audio unless a valid cache or a cue file gives the
/// curve, and prepares it. Errors are [`CutsceneError`]s (RON errors with line and column).
#[derive(Default, TypePath)]
pub struct CutsceneLoader;

impl AssetLoader for CutsceneLoader {
    type Asset = CutsceneAsset;
    type Settings = ();
    type Error = CutsceneError;

    async fn load(
        &self,
        reader: &mut dyn Reader,
        _settings: &(),
        load_context: &mut LoadContext<'_>,
    ) -> Result<CutsceneAsset, CutsceneError> {
        let own_path = std::path::PathBuf::from(load_context.path().to_string());
        let text = crate::io::read_asset_text(reader).await.map_err(|source| CutsceneError::Io { path: own_path.clone(), source })?;
        let cutscene = Cutscene::from_ron(&text, &own_path)?;
        let mut inputs = CutsceneInputs::default();
        for (kind, written) in cutscene.inputs() {
            let resolved = load_context.path().resolve_embed_str(&written).map_err(|e| CutsceneError::Io {
                path: written.clone().into(),
                source: std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()),
            })?;
            let bytes = match load_context.read_asset_bytes(resolved.clone()).await {
                Ok(bytes) => Some(bytes),
                // a cache that is not there yet only means: analyse
                Err(_) if kind == InputKind::Cache => None,
                Err(e) => {
                    return Err(CutsceneError::Io {
                        path: resolved.to_string().into(),
                        source: std::io::Error::new(std::io::ErrorKind::NotFound, e.to_string()),
                    });
                }
            };
            inputs.set(kind, bytes);
        }
        let audio = inputs.audio.clone().map(Arc::from);
        let (prepared, _) = PreparedCutscene::from_inputs(cutscene, &inputs)?;
        Ok(CutsceneAsset { prepared: Arc::new(prepared), audio })
    }

    fn extensions(&self) -> &[&str] {
        &["cutscene.ron"]
    }
}

/// Plays a [`CutsceneAsset`] on a character, writing its [`CutsceneLayer`]. Starts playing as
/// soon as the asset is loaded unless made with [`CutscenePlayer::paused`].
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Clone, Debug)]
#[require(CutsceneLayer)]
pub struct CutscenePlayer {
    /// The cutscene.
    pub cutscene: Handle<CutsceneAsset>,
    /// Playback speed (1 = real time; 0 holds; negative speeds count as 0).
    pub speed: f32,
    /// Start again at the end.
    pub looping: bool,
    /// Start and follow the cutscene's audio on this entity (feature `audio`).
    pub play_audio: bool,
    time: f64,
    playing: bool,
    started: bool,
    finished: bool,
    next_key: usize,
    /// Seconds to move the audio to at the next sync (a seek or a loop).
    audio_seek: Option<f64>,
    /// The time the layer shows (to write it only when it changes).
    sampled: Option<f64>,
    /// The gaze key whose live target was resolved last (`usize::MAX`: none yet).
    live_key: usize,
}

impl CutscenePlayer {
    /// Plays `cutscene` from the start once loaded, at real-time speed, once, with its audio.
    pub fn new(cutscene: Handle<CutsceneAsset>) -> CutscenePlayer {
        CutscenePlayer {
            cutscene,
            speed: 1.0,
            looping: false,
            play_audio: true,
            time: 0.0,
            playing: true,
            started: false,
            finished: false,
            next_key: 0,
            audio_seek: None,
            sampled: None,
            live_key: usize::MAX,
        }
    }

    /// The same player, waiting for [`CutscenePlayer::play`].
    pub fn paused(mut self) -> CutscenePlayer {
        self.playing = false;
        self
    }

    /// The same player, looping.
    pub fn looped(mut self) -> CutscenePlayer {
        self.looping = true;
        self
    }

    /// The same player without sound (the clock runs on `Time`).
    pub fn without_audio(mut self) -> CutscenePlayer {
        self.play_audio = false;
        self
    }

    /// Starts or resumes; after the end of a non-looping cutscene, begins a new play-through.
    pub fn play(&mut self) {
        if self.finished {
            self.restart();
        }
        self.playing = true;
    }

    /// Pauses (the face holds).
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Whether the clock advances.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// Whether a non-looping play-through reached the end.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The playhead, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Moves the playhead to `seconds` (clamped to the timeline when it is known; NaN is 0).
    /// Keys between the old and new time fire no events; the next key after it will.
    pub fn seek(&mut self, seconds: f64) {
        self.time = if seconds.is_finite() { seconds.max(0.0) } else { 0.0 };
        self.next_key = usize::MAX; // recomputed against the keys at the next update
        self.finished = false;
        self.audio_seek = Some(self.time);
    }

    /// Begins a new play-through from 0: [`CutsceneStarted`] and every key fire again.
    pub fn restart(&mut self) {
        self.time = 0.0;
        self.started = false;
        self.finished = false;
        self.next_key = 0;
        self.audio_seek = Some(0.0);
    }

    /// Sets the speed (negative and NaN count as 0).
    pub fn set_speed(&mut self, speed: f32) {
        self.speed = if speed.is_finite() { speed.max(0.0) } else { 0.0 };
    }

    /// Samples the cutscene again at the next update even if the playhead did not move: for an
    /// editor that replaced the cutscene asset in place (the layer only follows the playhead).
    pub fn refresh(&mut self) {
        self.sampled = None;
        // the keys may have moved under the playhead: find the next one again
        self.next_key = usize::MAX;
        self.live_key = usize::MAX;
    }
}

/// Triggered on the character when a play-through starts.
#[derive(EntityEvent, Clone, Debug, PartialEq)]
pub struct CutsceneStarted {
    /// The character.
    pub entity: Entity,
}

/// Triggered on the character when the playhead reaches a key.
#[derive(EntityEvent, Clone, Debug, PartialEq)]
pub struct CutsceneKeyReached {
    /// The character.
    pub entity: Entity,
    /// Index of the key (keys are sorted by time).
    pub index: usize,
    /// The key's time, seconds.
    pub time: f64,
}

/// Triggered on the character when a play-through reaches the end.
#[derive(EntityEvent, Clone, Debug, PartialEq)]
pub struct CutsceneFinished {
    /// The character.
    pub entity: Entity,
}

/// System sets of cutscene playback, in `PostUpdate`, inside [`FaceSystems::Layers`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CutsceneSystems {
    /// Clocks follow audio sinks, advance, and fire events.
    Advance,
    /// Each playing cutscene is sampled into its character's [`CutsceneLayer`].
    Sample,
}

/// The cutscene asset, its loader and playback.
pub struct CutscenePlugin;

impl Plugin for CutscenePlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<CutsceneAsset>()
            .init_asset_loader::<CutsceneLoader>()
            .init_asset::<crate::timeline::library::TransitionLibrary>()
            .init_asset_loader::<crate::timeline::library::TransitionLibraryLoader>()
            .register_type::<CutscenePlayer>()
            .configure_sets(PostUpdate, (CutsceneSystems::Advance, CutsceneSystems::Sample).chain().in_set(FaceSystems::Layers))
            .add_systems(PostUpdate, advance_cutscene_players.in_set(CutsceneSystems::Advance))
            .add_systems(PostUpdate, (sample_cutscenes, direct_live_gaze).in_set(CutsceneSystems::Sample));
        #[cfg(feature = "audio")]
        app.add_systems(
            PostUpdate,
            (start_cutscene_audio, sync_cutscenes_to_audio_sinks)
                .chain()
                .in_set(CutsceneSystems::Advance)
                .before(advance_cutscene_players),
        );
    }
}

/// Advances every player whose cutscene is loaded and fires its events in order.
pub fn advance_cutscene_players(
    time: Res<Time>,
    assets: Res<Assets<CutsceneAsset>>,
    mut players: Query<(Entity, &mut CutscenePlayer)>,
    mut commands: Commands,
) {
    for (entity, mut player) in &mut players {
        let Some(asset) = assets.get(&player.cutscene) else { continue };
        let prepared = &asset.prepared;
        let duration = prepared.duration();
        let keys = prepared.key_times();
        let player = &mut *player;
        if player.next_key == usize::MAX {
            player.time = player.time.min(duration);
            player.next_key = keys.partition_point(|&k| k <= player.time);
        }
        if !player.playing {
            continue;
        }
        if !player.started {
            player.started = true;
            commands.trigger(CutsceneStarted { entity });
        }
        let speed = if player.speed.is_finite() { player.speed.max(0.0) } else { 0.0 };
        let mut now = player.time + time.delta_secs_f64() * speed as f64;
        // Loops: each wrap finishes one play-through and starts the next.
        loop {
            while player.next_key < keys.len() && keys[player.next_key] <= now.min(duration) {
                let index = player.next_key;
                commands.trigger(CutsceneKeyReached { entity, index, time: keys[index] });
                player.next_key += 1;
            }
            if now < duration {
                break;
            }
            commands.trigger(CutsceneFinished { entity });
            if player.looping && duration > 0.0 {
                now -= duration;
                player.next_key = 0;
                player.audio_seek = Some(now);
                commands.trigger(CutsceneStarted { entity });
            } else {
                now = duration;
                player.playing = false;
                player.finished = true;
                break;
            }
        }
        player.time = now;
    }
}

/// Writes each player's cutscene at its playhead into the character's [`CutsceneLayer`], only when
/// the playhead moved (a paused or finished cutscene marks nothing changed). Players are sampled
/// in parallel on Bevy's compute task pool (see
/// [`FaceRuntimeSettings::parallel`](crate::runtime::FaceRuntimeSettings::parallel)); sampling
/// is a pure function of the cutscene and the time, so the result is the serial one exactly.
pub fn sample_cutscenes(
    assets: Res<Assets<CutsceneAsset>>,
    mut players: Query<(&mut CutscenePlayer, &mut CutsceneLayer)>,
    settings: Option<Res<crate::runtime::FaceRuntimeSettings>>,
    mut last_count: Local<usize>,
) {
    let sample = |(mut player, mut layer): (Mut<CutscenePlayer>, Mut<CutsceneLayer>)| {
        let Some(asset) = assets.get(&player.cutscene) else { return };
        if player.sampled == Some(player.time) {
            return;
        }
        player.sampled = Some(player.time);
        let layer = &mut layer.0;
        asset.prepared.sample_into(player.time, &mut layer.pose);
        // a gaze lane claims the eyes where it owns them; without one the weight is the user's
        if !asset.prepared.cutscene().gaze.is_empty() {
            layer.weights.gaze = if asset.prepared.gaze_claim(player.time) == GazeClaim::Lane { 1.0 } else { 0.0 };
        }
    };
    // Parallel where the crowd is large enough to be worth waking the other threads.
    if crate::runtime::FaceRuntimeSettings::parallel_for(settings.as_deref(), *last_count) {
        players.par_iter_mut().for_each(sample);
    } else {
        players.iter_mut().for_each(sample);
    }
    *last_count = players.iter().len();
}

/// Points each character's [`CutsceneLookAt`] at the live target of its cutscene's gaze key
/// (the active camera with the lowest order, or the entity with the key's `Name`) and clears it
/// when the key is not live; a character without an [`AutoGaze`] gets one, since live targets
/// are followed by the character's own look-at. A name no entity has leaves the eyes on the
/// camera. Resolved once per key. The inserted `AutoGaze` places the eyes from the face's bounds
/// ([`crate::runtime::estimated_eyes_center`]).
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn direct_live_gaze(
    assets: Res<Assets<CutsceneAsset>>,
    mut players: Query<(Entity, &mut CutscenePlayer, Option<&CutsceneLookAt>, Has<AutoGaze>, Option<&GlobalTransform>)>,
    cameras: Query<(Entity, &Camera)>,
    names: Query<(Entity, &Name)>,
    bindings: Query<&crate::runtime::FaceBinding>,
    children: Query<&Children>,
    meshes: Query<(&bevy::camera::primitives::Aabb, &GlobalTransform)>,
    mut commands: Commands,
) {
    for (entity, mut player, current, has_gaze, place) in &mut players {
        let Some(asset) = assets.get(&player.cutscene) else { continue };
        let lane = &asset.prepared.cutscene().gaze;
        if lane.is_empty() {
            continue;
        }
        let key = lane.keys.partition_point(|k| k.time <= player.time);
        if key == player.live_key {
            continue;
        }
        player.live_key = key;
        let camera = || cameras.iter().filter(|(_, c)| c.is_active).min_by_key(|(_, c)| c.order).map(|(e, _)| LookAt::Entity(e));
        let target = match key.checked_sub(1).map(|i| &lane.keys[i].look) {
            Some(Look::Camera) => camera(),
            Some(Look::Entity(name)) => {
                names.iter().find(|(_, n)| n.as_str() == name).map(|(e, _)| LookAt::Entity(e)).or_else(camera)
            }
            _ => None,
        };
        if current.map(|c| c.0) != Some(target) {
            commands.entity(entity).insert(CutsceneLookAt(target));
        }
        if target.is_some() && !has_gaze {
            let mut gaze = AutoGaze::new(lane.seed);
            if let Some((min, max)) = crate::runtime::face_bounds(entity, &bindings, &children, &meshes) {
                let center = crate::runtime::estimated_eyes_center(min, max);
                gaze.eyes_center = place.map_or(center, |p| p.affine().inverse().transform_point3(center));
            }
            commands.entity(entity).insert(gaze);
        }
    }
}

/// Inserts the cutscene's audio on the character when a play-through starts.
#[cfg(feature = "audio")]
fn start_cutscene_audio(
    assets: Res<Assets<CutsceneAsset>>,
    sources: Option<ResMut<Assets<AudioSource>>>,
    mut players: Query<(Entity, &mut CutscenePlayer, Has<AudioPlayer>)>,
    mut commands: Commands,
    mut cache: Local<Vec<(AssetId<CutsceneAsset>, Handle<AudioSource>)>>,
) {
    // Without `AudioPlugin` (a headless app) there is no audio to start.
    let Some(mut sources) = sources else { return };
    for (entity, mut player, has_audio) in &mut players {
        if !player.play_audio || !player.playing || has_audio {
            continue;
        }
        let Some(asset) = assets.get(&player.cutscene) else { continue };
        let Some(bytes) = &asset.audio else { continue };
        let id = player.cutscene.id();
        let handle = match cache.iter().find(|(a, _)| *a == id) {
            Some((_, h)) => h.clone(),
            None => {
                let h = sources.add(AudioSource { bytes: bytes.clone() });
                cache.push((id, h.clone()));
                h
            }
        };
        let start = player.audio_seek.take().unwrap_or(player.time);
        if start >= asset.prepared.duration() {
            continue;
        }
        commands.entity(entity).insert((
            AudioPlayer::new(handle),
            PlaybackSettings {
                mode: bevy::audio::PlaybackMode::Remove,
                speed: player.speed.max(0.01),
                start_position: Some(std::time::Duration::from_secs_f64(start)),
                ..PlaybackSettings::ONCE
            },
        ));
    }
}

/// Keeps each sink in step with its player: pause and speed follow the player, a seek or a loop
/// moves the sink, and otherwise the player's clock follows the sink when they drift apart.
#[cfg(feature = "audio")]
fn sync_cutscenes_to_audio_sinks(mut players: Query<(&mut CutscenePlayer, &bevy::audio::AudioSink)>) {
    use bevy::audio::AudioSinkPlayback;
    for (mut player, sink) in &mut players {
        if player.playing && sink.is_paused() {
            sink.play();
        } else if !player.playing && !sink.is_paused() {
            sink.pause();
        }
        if (sink.speed() - player.speed).abs() > 1e-6 && player.speed > 0.0 {
            sink.set_speed(player.speed);
        }
        if let Some(target) = player.audio_seek.take() {
            let _ = sink.try_seek(std::time::Duration::from_secs_f64(target));
            continue;
        }
        let position = sink.position().as_secs_f64();
        if player.playing && (position - player.time).abs() > crate::lipsync::player::SINK_DRIFT_SECONDS {
            player.time = position;
        }
    }
}
