//! The thin Bevy layer of lip-sync: analyse audio with a [`LipSync`] on the async compute pool, off the
//! main thread, into a [`MouthCurve`], then drive the entity's [`LipSyncLayer`] (mouth shapes, jaw
//! and speech strength) from it in step with the audio clock. The layer composes with the
//! character's expression (see [`crate::runtime::layers`]): while a line is spoken, speech takes
//! over the jaw and lips, and in its pauses the expression's mouth comes back.
//!
//! For live voice or text-to-speech, give the entity a [`LiveVoiceMouth`] and write
//! [`VoiceSamples`] messages as audio arrives (then [`VoiceEnded`]); the mouth follows with the
//! fixed latency of [`LiveLipSync`] (under 100 ms).
//!
//! When an analysis ends, [`LipSyncReady`] or [`LipSyncAnalysisFailed`] is triggered on the
//! entity (observe it to start the audio, show a message, queue the next line). The clock advances
//! with [`Time`]; when the entity also has a playing `AudioSink` (feature `audio`), the clock is
//! corrected to the sink's position whenever they drift apart by more than
//! [`SINK_DRIFT_SECONDS`] (with no audio device there is never a sink, and `Time` alone drives it).
//!
//! ```no_run
//! use std::path::PathBuf;
//!
//! use bevy::prelude::*;
//! use bevy_sketch_face::lipsync::LipSync;
//! use bevy_sketch_face::prelude::*;
//!
//! fn setup(mut commands: Commands, assets: Res<AssetServer>) {
//!     commands
//!         .spawn((
//!             WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset("characters/kiko.glb"))),
//!             FaceCharacter::default(),
//!             FacePose::mixed(Expression::Happy, Expression::Happy, Expression::Neutral),
//!             // analysed on the async compute pool; paused until the audio starts
//!             LipSyncAnalysis::new(PathBuf::from("assets/audio/kiko_hello.wav"), LipSync::new()).paused(),
//!         ))
//!         .observe(start_talking);
//! }
//!
//! fn start_talking(
//!     ready: On<LipSyncReady>,
//!     mut commands: Commands,
//!     assets: Res<AssetServer>,
//!     mut playbacks: Query<&mut LipSyncPlayback>,
//! ) {
//!     if let Ok(mut playback) = playbacks.get_mut(ready.entity) {
//!         playback.playing = true;
//!         // with an AudioSink on the same entity, the mouth follows the audio clock
//!         commands.entity(ready.entity).insert(AudioPlayer::new(assets.load("audio/kiko_hello.wav")));
//!     }
//! }
//! # fn main() { App::new().add_plugins((DefaultPlugins, SketchFacePlugin::default())).add_systems(Startup, setup).run(); }
//! ```

use std::path::PathBuf;
use std::sync::Arc;

use bevy::prelude::*;
use bevy::tasks::{AsyncComputeTaskPool, Task, block_on, poll_once};

use crate::runtime::LipSyncLayer;

use super::analysis::{SpeechSource, LipSync};
use super::coded::AudioError;
use super::cues::{CueError, CueTrack};
use super::curve::MouthCurve;
use super::model::{FrameOutput, ModelParams};
use super::stream::LiveLipSync;
use super::transcript::{Transcript, TranscriptError};

/// Largest tolerated gap between the lip-sync clock and the audio sink's position.
pub const SINK_DRIFT_SECONDS: f64 = 0.05;

/// System sets of lip-sync playback, in `Update`, in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LipSyncSystems {
    /// Finished analyses become playbacks (or failures).
    Analyze,
    /// Clocks advance (and follow audio sinks) and write the mouth shapes.
    Drive,
}

/// Registers the analysis polling, the mouth drivers, the live-voice messages and, when the app
/// has an `AssetServer` (it does with `DefaultPlugins`), the speaker calibration asset. Without
/// one (a bare `MinimalPlugins` server) lip-sync works from files and samples alone.
pub struct LipSyncPlugin;

impl Plugin for LipSyncPlugin {
    fn build(&self, app: &mut App) {
        if app.world().contains_resource::<AssetServer>() {
            app.init_asset::<super::calibration::SpeakerCalibration>()
                .init_asset_loader::<super::calibration::SpeakerCalibrationLoader>();
        }
        app.register_type::<LipSyncPlayback>()
            .register_type::<LipSyncFailed>()
            .configure_sets(Update, (LipSyncSystems::Analyze, LipSyncSystems::Drive).chain())
            .add_systems(Update, poll_lip_sync_analyses.in_set(LipSyncSystems::Analyze))
            .add_message::<VoiceSamples>()
            .add_message::<VoiceEnded>()
            .add_systems(Update, (drive_mouth_from_lip_sync, drive_mouth_from_live_voice).in_set(LipSyncSystems::Drive));
        #[cfg(feature = "audio")]
        app.add_systems(Update, sync_lip_sync_to_audio_sink.in_set(LipSyncSystems::Drive).before(drive_mouth_from_lip_sync));
    }
}

/// Why a [`LipSyncAnalysis`] produced no curve.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LipSyncSourceError {
    /// The audio could not be read.
    #[error(transparent)]
    Audio(#[from] AudioError),
    /// The cue file could not be read or played.
    #[error(transparent)]
    Cues(#[from] CueError),
    /// The script given with [`LipSyncAnalysis::with_transcript`] cannot be read.
    #[error("the line's script: {0}")]
    Transcript(#[from] TranscriptError),
}

/// What an analysis made: the curve, and with a script how the alignment went.
type AnalysisOutput = (MouthCurve, Option<String>);

/// What to analyse, kept until the first update starts it (so builder calls such as
/// [`LipSyncAnalysis::with_transcript`] can still change it).
#[expect(clippy::large_enum_variant, reason = "one per analysis, moved once; boxing buys nothing")]
enum AnalysisSource {
    Audio { source: SpeechSource<'static>, options: LipSync, transcript: Option<String> },
    Cues(PathBuf),
}

impl AnalysisSource {
    fn run(self) -> Result<AnalysisOutput, LipSyncSourceError> {
        match self {
            AnalysisSource::Audio { source, mut options, transcript } => {
                if let Some(text) = transcript {
                    let language = options.language();
                    options = options.with_transcript(Transcript::parse_in(&text, language)?);
                }
                let result = options.curve(source)?;
                Ok((result.output, result.alignment.map(|a| a.summary())))
            }
            AnalysisSource::Cues(path) => Ok((MouthCurve::from_cues(&CueTrack::load(&path)?)?, None)),
        }
    }
}

#[expect(clippy::large_enum_variant, reason = "one per analysis, moved once; boxing buys nothing")]
enum AnalysisJob {
    Pending(AnalysisSource),
    Running(Task<Result<AnalysisOutput, LipSyncSourceError>>),
    Taken,
}

/// An analysis on the async compute pool (started at the first update after it is inserted).
/// When it finishes it is replaced by a [`LipSyncPlayback`] (playing from 0 if `autoplay`) or
/// by a [`LipSyncFailed`].
#[derive(Component)]
pub struct LipSyncAnalysis {
    job: AnalysisJob,
    /// Start playing as soon as the curve is ready.
    pub autoplay: bool,
}

impl LipSyncAnalysis {
    /// Analyses `source` with `options` (see [`LipSync`]): a file (WAV, Ogg Vorbis, FLAC or
    /// MP3, by content), a file held in memory (embedded in the game's binary, such as the
    /// bundled [`DEMO_VOICE_LINE_BYTES`](crate::bundled::DEMO_VOICE_LINE_BYTES), or read through
    /// the `AssetServer`'s readers), a reader, or 16 kHz samples. Without a script the audio
    /// streams into the curve (memory: 20 bytes per 10 ms); with one, the whole analysis.
    pub fn new(source: impl Into<SpeechSource<'static>>, options: LipSync) -> LipSyncAnalysis {
        let source = AnalysisSource::Audio { source: source.into(), options, transcript: None };
        LipSyncAnalysis { job: AnalysisJob::Pending(source), autoplay: true }
    }

    /// Plays a cue file made elsewhere (Rhubarb's TSV, JSON or XML, by extension) instead of
    /// analysing audio: each cue's shape is shown fully until the next cue.
    pub fn cue_file(path: impl Into<PathBuf>) -> LipSyncAnalysis {
        LipSyncAnalysis { job: AnalysisJob::Pending(AnalysisSource::Cues(path.into())), autoplay: true }
    }

    /// Aligns the line's script to the audio (see [`AlignParams`](crate::lipsync::AlignParams)): where it fits, every
    /// P, B and M of the words closes the lips; where it does not (an ad-lib, another line), the
    /// analysis without it stays. [`LipSyncReady::alignment`] says how it went. The text is
    /// parsed on the task pool (a script that cannot be read fails the analysis with
    /// [`LipSyncSourceError::Transcript`]); a cue file ignores it.
    pub fn with_transcript(mut self, text: impl Into<String>) -> LipSyncAnalysis {
        if let AnalysisJob::Pending(AnalysisSource::Audio { transcript, .. }) = &mut self.job {
            *transcript = Some(text.into());
        }
        self
    }

    /// The same analysis, waiting for an explicit `playing = true` (e.g. when the audio starts).
    pub fn paused(mut self) -> LipSyncAnalysis {
        self.autoplay = false;
        self
    }
}

/// Why an analysis failed (the entity keeps its pose).
#[derive(Component, Debug, Clone, Reflect)]
pub struct LipSyncFailed(pub String);

/// Triggered on the entity when its analysis is ready and a [`LipSyncPlayback`] was inserted.
#[derive(EntityEvent, Clone, Debug)]
pub struct LipSyncReady {
    /// The entity.
    pub entity: Entity,
    /// Length of the analysed audio, seconds.
    pub duration: f64,
    /// With a script: how much of the line followed it and where the analysis fell back.
    pub alignment: Option<String>,
}

/// Triggered on the entity when its analysis failed (it also gets a [`LipSyncFailed`]).
#[derive(EntityEvent, Clone, Debug)]
pub struct LipSyncAnalysisFailed {
    /// The entity.
    pub entity: Entity,
    /// What went wrong and what to do, from the typed error.
    pub message: String,
}

/// A curve being played on an entity's [`LipSyncLayer`].
#[derive(Component, Debug, Clone, Reflect)]
#[require(LipSyncLayer)]
pub struct LipSyncPlayback {
    /// The analysis (shared: many characters may say the same line).
    #[reflect(ignore)]
    pub curve: Arc<MouthCurve>,
    /// Playback position, seconds.
    pub time: f64,
    /// Whether the clock advances.
    pub playing: bool,
    /// How far speech takes over the mouth while the line is spoken (`FacePose::speech`): the
    /// strength is this times how much the mouth is away from rest at that instant.
    pub speech_strength: f32,
}

impl LipSyncPlayback {
    /// Playback of `curve` from the start, with full speech strength.
    pub fn new(curve: Arc<MouthCurve>, playing: bool) -> LipSyncPlayback {
        LipSyncPlayback { curve, time: 0.0, playing, speech_strength: 1.0 }
    }

    /// Whether the position has passed the end of the curve.
    pub fn finished(&self) -> bool {
        self.time >= self.curve.duration()
    }
}

/// Starts pending [`LipSyncAnalysis`] jobs, and replaces finished ones by their playback or
/// failure, triggering [`LipSyncReady`] / [`LipSyncAnalysisFailed`].
pub fn poll_lip_sync_analyses(mut commands: Commands, mut analyses: Query<(Entity, &mut LipSyncAnalysis)>) {
    for (entity, mut analysis) in &mut analyses {
        if matches!(analysis.job, AnalysisJob::Pending(_)) {
            let AnalysisJob::Pending(source) = std::mem::replace(&mut analysis.job, AnalysisJob::Taken) else { continue };
            analysis.job = AnalysisJob::Running(AsyncComputeTaskPool::get().spawn(async move { source.run() }));
        }
        let AnalysisJob::Running(task) = &mut analysis.job else { continue };
        let Some(result) = block_on(poll_once(task)) else { continue };
        commands.entity(entity).remove::<LipSyncAnalysis>();
        match result {
            Ok((curve, alignment)) => {
                let duration = curve.duration();
                commands.entity(entity).insert(LipSyncPlayback::new(Arc::new(curve), analysis.autoplay));
                commands.trigger(LipSyncReady { entity, duration, alignment });
            }
            Err(error) => {
                let message = error.to_string();
                commands.entity(entity).insert(LipSyncFailed(message.clone()));
                commands.trigger(LipSyncAnalysisFailed { entity, message });
            }
        }
    }
}

/// Writes speech into a layer, marking it changed only when a value changes (a finished or paused
/// line costs nothing downstream).
fn set_layer_speech(layer: &mut Mut<LipSyncLayer>, weights: &super::MouthWeights, strength: f32) {
    let mut next = layer.pose.clone();
    next.set_speech(&weights.shapes, weights.jaw, strength);
    if next != layer.pose {
        layer.pose = next;
    }
}

/// Advances each playback with [`Time`] and writes the curve's weights into its [`LipSyncLayer`]
/// (rest once the curve has ended; nothing is marked changed while the values stay the same).
/// In parallel on Bevy's compute task pool, like the face systems
/// ([`FaceRuntimeSettings::parallel`](crate::runtime::FaceRuntimeSettings::parallel)).
pub fn drive_mouth_from_lip_sync(
    time: Res<Time>,
    mut players: Query<(&mut LipSyncPlayback, &mut LipSyncLayer)>,
    settings: Option<Res<crate::runtime::FaceRuntimeSettings>>,
) {
    let delta = time.delta_secs_f64();
    let drive = |(mut playback, mut layer): (Mut<LipSyncPlayback>, Mut<LipSyncLayer>)| {
        if playback.playing {
            playback.time += delta;
        }
        let weights = if playback.finished() {
            if playback.playing {
                playback.playing = false;
            }
            super::MouthWeights::default()
        } else {
            playback.curve.weights_at(playback.time)
        };
        set_layer_speech(&mut layer, &weights, playback.speech_strength);
    };
    if crate::runtime::FaceRuntimeSettings::parallel(settings.as_deref()) {
        players.par_iter_mut().for_each(drive);
    } else {
        players.iter_mut().for_each(drive);
    }
}

/// Live lip-sync on an entity, written into its [`LipSyncLayer`]: fed by [`VoiceSamples`]
/// messages.
#[derive(Component)]
#[require(LipSyncLayer)]
pub struct LiveVoiceMouth {
    analyser: LiveLipSync,
    /// Frames that became ready this update (kept to reuse its allocation).
    ready: Vec<FrameOutput>,
}

impl LiveVoiceMouth {
    /// Live analysis of mono audio at `rate` Hz with `model`; fails on a rate the resampler
    /// cannot take (zero, or absurdly high).
    pub fn new(model: Arc<ModelParams>, rate: u32) -> Result<LiveVoiceMouth, AudioError> {
        Ok(LiveVoiceMouth { analyser: LiveLipSync::new((*model).clone(), rate)?, ready: Vec::with_capacity(64) })
    }

    /// Delay between a sound arriving and the mouth showing it, seconds.
    pub fn latency_seconds(&self) -> f64 {
        self.analyser.latency_seconds()
    }
}

/// Mono samples of live voice for `entity`'s [`LiveVoiceMouth`], at the rate it was made with.
#[derive(Message, Clone, Debug)]
pub struct VoiceSamples {
    /// The speaking entity.
    pub entity: Entity,
    /// The next samples, any length.
    pub samples: Vec<f32>,
}

/// The live voice of `entity` stopped: the last frames are flushed and the mouth rests.
#[derive(Message, Clone, Copy, Debug)]
pub struct VoiceEnded {
    /// The entity that stopped speaking.
    pub entity: Entity,
}

/// Feeds [`VoiceSamples`] to each [`LiveVoiceMouth`] and shows the newest analysed frame.
pub fn drive_mouth_from_live_voice(
    mut samples: MessageReader<VoiceSamples>,
    mut ended: MessageReader<VoiceEnded>,
    mut mouths: Query<(&mut LiveVoiceMouth, &mut LipSyncLayer)>,
) {
    for message in samples.read() {
        let Ok((mut mouth, mut layer)) = mouths.get_mut(message.entity) else { continue };
        let mouth = &mut *mouth;
        mouth.ready.clear();
        mouth.analyser.push(&message.samples, &mut mouth.ready);
        if let Some(frame) = mouth.ready.last() {
            let weights = super::MouthWeights { shapes: frame.shapes, jaw: frame.jaw };
            set_layer_speech(&mut layer, &weights, 1.0);
        }
    }
    for message in ended.read() {
        let Ok((mut mouth, mut layer)) = mouths.get_mut(message.entity) else { continue };
        let mouth = &mut *mouth;
        mouth.ready.clear();
        mouth.analyser.finish(&mut mouth.ready);
        mouth.analyser.restart();
        set_layer_speech(&mut layer, &super::MouthWeights::default(), 1.0);
    }
}

/// Snaps the lip-sync clock to the audio sink's position when they drift apart.
#[cfg(feature = "audio")]
pub fn sync_lip_sync_to_audio_sink(mut players: Query<(&mut LipSyncPlayback, &bevy::audio::AudioSink)>) {
    use bevy::audio::AudioSinkPlayback;
    for (mut playback, sink) in &mut players {
        playback.playing = !sink.is_paused();
        let position = sink.position().as_secs_f64();
        if (position - playback.time).abs() > SINK_DRIFT_SECONDS {
            playback.time = position;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::FacePose;
    use crate::lipsync::model::test_signals;
    use bevy::time::TimeUpdateStrategy;
    use std::time::Duration;

    #[test]
    fn an_analysed_vowel_opens_the_mouth_in_time() {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, LipSyncPlugin));
        app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(50)));
        let samples = test_signals::vowel(1.0, 0.5, test_signals::AA);
        let face = app
            .world_mut()
            .spawn((FacePose::default(), LipSyncAnalysis::new(samples, LipSync::new())))
            .id();
        app.init_resource::<ReadyDurations>();
        app.world_mut().entity_mut(face).observe(|ready: On<LipSyncReady>, mut seen: ResMut<ReadyDurations>| {
            seen.0.push(ready.duration);
        });
        app.finish();
        app.cleanup();
        let mut ready = false;
        for _ in 0..400 {
            app.update();
            if app.world().get::<LipSyncPlayback>(face).is_some() {
                ready = true;
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(ready, "the analysis never finished");
        let durations = &app.world().resource::<ReadyDurations>().0;
        assert!(durations.len() == 1 && (durations[0] - 2.0).abs() < 0.01, "ready events: {durations:?}");
        assert!(app.world().get::<LipSyncAnalysis>(face).is_none());
        // restart the clock at 0, then play to the middle of the vowel
        app.world_mut().get_mut::<LipSyncPlayback>(face).unwrap().time = 0.0;
        let mut open_seen = false;
        let mut jaw_seen = false;
        for _ in 0..20 {
            app.update();
            let playback = app.world().get::<LipSyncPlayback>(face).unwrap().clone();
            let pose = &app.world().get::<LipSyncLayer>(face).unwrap().pose;
            if (0.7..1.3).contains(&playback.time) {
                let open: f32 = [crate::face::MouthShape::C, crate::face::MouthShape::D]
                    .iter()
                    .map(|s| pose.mouth_shapes[s.index()])
                    .sum();
                open_seen |= open > 0.5;
                // the jaw channel follows, and speech takes over the mouth while it is open
                jaw_seen |= pose.jaw > 0.3 && pose.speech > 0.5;
            }
        }
        assert!(open_seen, "the mouth never opened during the vowel");
        assert!(jaw_seen, "the jaw channel and speech strength never followed the vowel");
        // past the end the mouth rests, and the layer stops changing
        for _ in 0..30 {
            app.update();
        }
        let pose = &app.world().get::<LipSyncLayer>(face).unwrap().pose;
        assert!(pose.mouth_shapes.iter().all(|w| *w == 0.0));
        assert_eq!((pose.jaw, pose.speech), (0.0, 0.0));
        let tick = app.world().entity(face).get_change_ticks::<LipSyncLayer>().unwrap().changed;
        for _ in 0..5 {
            app.update();
        }
        assert_eq!(
            app.world().entity(face).get_change_ticks::<LipSyncLayer>().unwrap().changed,
            tick,
            "a finished line must not mark the layer changed every frame"
        );
    }

    #[test]
    fn live_voice_opens_the_mouth_within_the_latency_and_rests_when_it_ends() {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, LipSyncPlugin));
        let rate = 48_000;
        let mouth = LiveVoiceMouth::new(Arc::new(ModelParams::builtin()), rate).unwrap();
        assert!(mouth.latency_seconds() < 0.1, "latency {}", mouth.latency_seconds());
        let face = app.world_mut().spawn(mouth).id();
        assert!(app.world().get::<LipSyncLayer>(face).is_some(), "LiveVoiceMouth requires a LipSyncLayer");
        let vowel = crate::lipsync::audio::resample(&test_signals::vowel(1.0, 0.3, test_signals::AA), 16_000, rate).unwrap();
        let open = |app: &App| {
            let pose = &app.world().get::<LipSyncLayer>(face).unwrap().pose;
            [crate::face::MouthShape::C, crate::face::MouthShape::D].iter().map(|s| pose.mouth_shapes[s.index()]).sum::<f32>()
        };
        // 20 ms chunks, one per update, as a microphone callback would deliver them
        let chunk = rate as usize / 50;
        let mut first_open = None;
        for (k, samples) in vowel.chunks(chunk).enumerate() {
            app.world_mut().write_message(VoiceSamples { entity: face, samples: samples.to_vec() });
            app.update();
            if first_open.is_none() && open(&app) > 0.5 {
                first_open = Some(k);
            }
        }
        // the vowel starts after 0.3 s of silence, i.e. at chunk 15; the mouth may lag by the latency
        let first_open = first_open.expect("the mouth never opened during the vowel");
        assert!((15..=15 + 6).contains(&first_open), "opened at chunk {first_open}");
        app.world_mut().write_message(VoiceEnded { entity: face });
        app.update();
        assert!(&app.world().get::<LipSyncLayer>(face).unwrap().pose.mouth_shapes.iter().all(|w| *w == 0.0));
        // messages for an entity without a live mouth are ignored
        let other = app.world_mut().spawn(FacePose::default()).id();
        app.world_mut().write_message(VoiceSamples { entity: other, samples: vec![0.5; 480] });
        app.update();
        assert!(LiveVoiceMouth::new(Arc::new(ModelParams::builtin()), 0).is_err());
    }

    #[derive(Resource, Default)]
    struct ReadyDurations(Vec<f64>);

    #[derive(Resource, Default)]
    struct Alignments(Vec<Option<String>>);

    #[test]
    fn a_script_is_aligned_to_the_line_and_a_bad_script_is_a_typed_failure() {
        let line = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/voice/line.ogg");
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, LipSyncPlugin));
        app.init_resource::<Alignments>();
        app.init_resource::<FailureMessages>();
        app.add_observer(|ready: On<LipSyncReady>, mut seen: ResMut<Alignments>| seen.0.push(ready.alignment.clone()));
        app.add_observer(|failed: On<LipSyncAnalysisFailed>, mut seen: ResMut<FailureMessages>| {
            seen.0.push((failed.entity, failed.message.clone()))
        });
        let scripted = app
            .world_mut()
            .spawn(LipSyncAnalysis::new(line.clone(), LipSync::new()).with_transcript("Maybe we should meet for food."))
            .id();
        let broken = app.world_mut().spawn(LipSyncAnalysis::new(line.clone(), LipSync::new()).with_transcript("   ...  ")).id();
        for _ in 0..2000 {
            app.update();
            if app.world().get::<LipSyncPlayback>(scripted).is_some() && app.world().get::<LipSyncFailed>(broken).is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let alignments = &app.world().resource::<Alignments>().0;
        assert_eq!(alignments.len(), 1, "{alignments:?}");
        let summary = alignments[0].as_deref().expect("a scripted analysis reports its alignment");
        assert!(summary.contains("script"), "{summary}");
        let failures = &app.world().resource::<FailureMessages>().0;
        assert_eq!(failures.len(), 1);
        assert!(failures[0].1.contains("script"), "{}", failures[0].1);
        // the scripted line (an Ogg Vorbis file) plays: its M and F close and bite the lips somewhere
        let curve = app.world().get::<LipSyncPlayback>(scripted).unwrap().curve.clone();
        let closed = (0..(curve.duration() * 100.0) as usize)
            .filter(|k| curve.weights_at(*k as f64 / 100.0).shapes[crate::face::MouthShape::A.index()] > 0.5)
            .count();
        assert!(closed > 3, "the script's M closes the lips ({closed} frames)");
    }

    #[derive(Resource, Default)]
    struct FailureMessages(Vec<(Entity, String)>);

    #[test]
    fn a_rhubarb_cue_file_plays_on_the_face() {
        let dir = std::env::temp_dir().join(format!("bsf_cues_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("line.tsv");
        std::fs::write(&path, "0.00\tX\n0.40\tD\n0.70\tF\n1.00\tX\n").unwrap();
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, LipSyncPlugin));
        let face = app.world_mut().spawn((FacePose::default(), LipSyncAnalysis::cue_file(&path).paused())).id();
        let broken = app.world_mut().spawn((FacePose::default(), LipSyncAnalysis::cue_file(dir.join("missing.json")))).id();
        let mut ready = false;
        for _ in 0..400 {
            app.update();
            ready = app.world().get::<LipSyncPlayback>(face).is_some() && app.world().get::<LipSyncFailed>(broken).is_some();
            if ready {
                break;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(ready, "the cue file never loaded, or the missing one never failed");
        for (t, shape) in [(0.5, crate::face::MouthShape::D), (0.85, crate::face::MouthShape::F)] {
            app.world_mut().get_mut::<LipSyncPlayback>(face).unwrap().time = t;
            app.update();
            assert_eq!(app.world().get::<LipSyncLayer>(face).unwrap().pose.mouth_shapes[shape.index()], 1.0, "{shape:?} at {t}");
        }
        assert!(app.world().get::<LipSyncFailed>(broken).unwrap().0.contains("cue file"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_bad_file_reports_a_failure() {
        let mut app = App::new();
        app.add_plugins((MinimalPlugins, LipSyncPlugin));
        let face = app
            .world_mut()
            .spawn((FacePose::default(), LipSyncAnalysis::new(std::path::PathBuf::from("/nonexistent/speech.wav"), LipSync::new())))
            .id();
        app.init_resource::<FailureMessages>();
        app.add_observer(|failed: On<LipSyncAnalysisFailed>, mut messages: ResMut<FailureMessages>| {
            messages.0.push((failed.entity, failed.message.clone()));
        });
        app.finish();
        app.cleanup();
        for _ in 0..400 {
            app.update();
            if let Some(failed) = app.world().get::<LipSyncFailed>(face) {
                let messages = &app.world().resource::<FailureMessages>().0;
                assert_eq!(messages.len(), 1);
                assert_eq!(messages[0].0, face);
                assert_eq!(messages[0].1, failed.0);
                assert!(!failed.0.is_empty());
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        panic!("no failure reported");
    }
}
