//! Kiko says a line: the WAV is analysed off the main thread (no transcript), then the audio and
//! the mouth start together, and the mouth follows the audio clock.
//!
//! ```text
//! cargo run --example talk                   # the bundled line (compiled in: bundled::DEMO_VOICE_LINE_BYTES)
//! cargo run --example talk -- speech.wav     # any WAV: PCM 8-32 bit or float, any rate
//! cargo run --example talk -- --live [speech.wav]
//! cargo run --example talk -- speech.wav --cues speech.tsv   # play Rhubarb's cues (TSV/JSON/XML)
//! ```
//!
//! With `--live` nothing is analysed ahead: the samples are streamed to a `LiveVoiceMouth` as the
//! audio plays, as a microphone or a text-to-speech engine would deliver them, and the mouth
//! follows with the live latency (under 100 ms). Space says it again; 0-6 set the eyes' expression while Kiko talks (neutral, happy, sad,
//! angry, surprised, afraid, disgusted). Without an audio device the mouth runs on `Time` alone.

use std::path::PathBuf;
use std::sync::Arc;

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_sketch_face::lipsync::ModelParams;
use bevy_sketch_face::lipsync::{INTERNAL_RATE, decode_mono_16k};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::runtime::FrameFace;

/// Kiko says a line, analysed ahead or streamed live.
#[derive(clap::Parser)]
struct Args {
    /// Any WAV (PCM 8-32 bit or float, any rate); the bundled line when absent.
    wav: Option<PathBuf>,
    /// Stream the samples to a live mouth as the audio plays instead of analysing ahead.
    #[arg(long, conflicts_with = "cues")]
    live: bool,
    /// Show this cue file (Rhubarb's TSV, JSON or XML) with the audio instead of analysing it.
    #[arg(long)]
    cues: Option<PathBuf>,
}

fn main() -> AppExit {
    let args = <Args as clap::Parser>::parse();
    // The bundled line is compiled into the binary (`bundled::DEMO_VOICE_LINE_BYTES`).
    let path = args.wav.clone().unwrap_or_else(|| PathBuf::from("kiko_hello.wav (bundled)"));
    let bytes = match &args.wav {
        None => bevy_sketch_face::bundled::DEMO_VOICE_LINE_BYTES.to_vec(),
        Some(wav) => match std::fs::read(wav) {
            Ok(bytes) => bytes,
            Err(err) => {
                eprintln!("error: {}: {err}", wav.display());
                return AppExit::error();
            }
        },
    };
    // The live mode streams decoded samples; decoding first also checks the file for it.
    let feed = if args.live {
        match decode_mono_16k(std::io::Cursor::new(&bytes)) {
            Ok(samples) => Some(LiveFeed { samples, sent: 0, started: None }),
            Err(err) => {
                eprintln!("error: {}: {err}", path.display());
                return AppExit::error();
            }
        }
    } else {
        None
    };
    let cues = args.cues;
    let mut app = App::new();
    if let Some(feed) = feed {
        app.insert_resource(feed).add_systems(Update, feed_live_voice);
    }
    app
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window { title: "bevy_sketch_face: talk".into(), ..default() }),
            ..default()
        }))
        .add_plugins((EguiPlugin::default(), SketchFacePlugin::default()))
        .insert_resource(Line { path, cues, bytes: bytes.into(), status: Status::Analysing })
        .add_systems(Startup, setup)
        .add_systems(Update, keyboard)
        .add_systems(EguiPrimaryContextPass, panel)
        .add_observer(start_speaking)
        .add_observer(report_failure)
        .run()
}

/// The live mode's audio, streamed to the mouth as it plays.
#[derive(Resource)]
struct LiveFeed {
    /// The whole line at 16 kHz (a microphone would deliver it bit by bit).
    samples: Vec<f32>,
    /// Samples sent so far.
    sent: usize,
    /// When the line started, in `Time` seconds.
    started: Option<f64>,
}

/// The line to say, and how far along it is.
#[derive(Resource)]
struct Line {
    path: PathBuf,
    /// A cue file to show instead of analysing the audio.
    cues: Option<PathBuf>,
    /// The file's bytes, checked by the analysis before they are played.
    bytes: Arc<[u8]>,
    status: Status,
}

enum Status {
    Live,
    Analysing,
    Ready,
    Failed(String),
}

fn setup(
    mut commands: Commands,
    assets: Res<AssetServer>,
    mut line: ResMut<Line>,
    feed: Option<Res<LiveFeed>>,
    mut sources: ResMut<Assets<AudioSource>>,
) {
    let model = Arc::new(ModelParams::builtin());
    let kiko = commands
        .spawn((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(bevy_sketch_face::bundled::KIKO))),
            FaceCharacter::default(),
            FacePose::mixed(Expression::Happy, Expression::Happy, Expression::Neutral),
        ))
        .id();
    if feed.is_some() {
        let mouth = LiveVoiceMouth::new(model, INTERNAL_RATE).expect("16 kHz is the analyser's own rate");
        commands.entity(kiko).insert(mouth);
        line.status = Status::Live;
        play_audio(&mut commands, kiko, &line, &mut sources);
    } else {
        // paused: the mouth starts with the audio, in `start_speaking`
        let analysis = match &line.cues {
            Some(cues) => LipSyncAnalysis::cue_file(cues.clone()),
            None => LipSyncAnalysis::new(line.bytes.clone(), LipSync::new()),
        };
        commands.entity(kiko).insert(analysis.paused());
    }
    commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, 0.0, 2.0), FrameFace::new(kiko)));
    commands.spawn((
        DirectionalLight { illuminance: 6000.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 400.0, ..default() });
}

fn play_audio(commands: &mut Commands, entity: Entity, line: &Line, sources: &mut Assets<AudioSource>) {
    commands.entity(entity).insert((
        AudioPlayer::new(sources.add(AudioSource { bytes: line.bytes.clone() })),
        PlaybackSettings::REMOVE,
    ));
}

/// Starts (or restarts) the audio and the mouth together.
fn say(commands: &mut Commands, entity: Entity, playback: &mut LipSyncPlayback, line: &Line, sources: &mut Assets<AudioSource>) {
    playback.time = 0.0;
    playback.playing = true;
    play_audio(commands, entity, line, sources);
}

/// Sends the samples due by now, as a live source would; the mouth lags by the live latency.
fn feed_live_voice(
    time: Res<Time>,
    mut feed: ResMut<LiveFeed>,
    mouths: Query<Entity, With<LiveVoiceMouth>>,
    mut samples: MessageWriter<VoiceSamples>,
    mut ended: MessageWriter<VoiceEnded>,
) {
    let now = time.elapsed_secs_f64();
    let started = *feed.started.get_or_insert(now);
    let due = (((now - started) * INTERNAL_RATE as f64) as usize).min(feed.samples.len());
    if due <= feed.sent {
        return;
    }
    for entity in &mouths {
        samples.write(VoiceSamples { entity, samples: feed.samples[feed.sent..due].to_vec() });
        if due == feed.samples.len() {
            ended.write(VoiceEnded { entity });
        }
    }
    feed.sent = due;
}

fn start_speaking(
    ready: On<LipSyncReady>,
    mut commands: Commands,
    mut line: ResMut<Line>,
    mut playbacks: Query<&mut LipSyncPlayback>,
    mut sources: ResMut<Assets<AudioSource>>,
) {
    line.status = Status::Ready;
    if let Ok(mut playback) = playbacks.get_mut(ready.entity) {
        say(&mut commands, ready.entity, &mut playback, &line, &mut sources);
    }
}

fn report_failure(failed: On<LipSyncAnalysisFailed>, mut line: ResMut<Line>) {
    line.status = Status::Failed(failed.message.clone());
}

fn keyboard(
    keys: Res<ButtonInput<KeyCode>>,
    mut commands: Commands,
    line: Res<Line>,
    feed: Option<ResMut<LiveFeed>>,
    mut sources: ResMut<Assets<AudioSource>>,
    mut faces: Query<(Entity, &mut FacePose, Option<&mut LipSyncPlayback>)>,
) {
    if let Some(mut feed) = feed
        && keys.just_pressed(KeyCode::Space)
    {
        feed.sent = 0;
        feed.started = None;
        for (entity, _, _) in &faces {
            play_audio(&mut commands, entity, &line, &mut sources);
        }
    }
    let digits = [
        KeyCode::Digit0, KeyCode::Digit1, KeyCode::Digit2, KeyCode::Digit3, KeyCode::Digit4, KeyCode::Digit5,
        KeyCode::Digit6,
    ];
    for (entity, mut pose, playback) in &mut faces {
        for (digit, expression) in digits.iter().zip(Expression::ALL) {
            if keys.just_pressed(*digit) {
                pose.set_expression(FaceRegion::LeftEye, expression);
                pose.set_expression(FaceRegion::RightEye, expression);
            }
        }
        if let Some(mut playback) = playback
            && keys.just_pressed(KeyCode::Space)
        {
            say(&mut commands, entity, &mut playback, &line, &mut sources);
        }
    }
}

fn panel(
    mut contexts: EguiContexts,
    line: Res<Line>,
    faces: Query<(&ComposedFacePose, Option<&LipSyncPlayback>, Option<&LiveVoiceMouth>)>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Talk").default_pos([12.0, 12.0]).resizable(false).show(ctx, |ui| {
        let name = |p: &PathBuf| p.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        ui.label(format!("line: {}", name(&line.path)));
        if let Some(cues) = &line.cues {
            ui.label(format!("cues: {} (not analysed)", name(cues)));
        }
        ui.label("Space: say it again,  0-6: the eyes' expression");
        ui.separator();
        match &line.status {
            Status::Analysing => {
                ui.label("analysing the speech...");
            }
            Status::Failed(message) => {
                ui.colored_label(egui::Color32::LIGHT_RED, message);
            }
            Status::Live | Status::Ready => {
                for (pose, playback, live) in &faces {
                    if let Some(live) = live {
                        ui.label(format!("live: the mouth lags the voice by {:.0} ms", live.latency_seconds() * 1000.0));
                    }
                    if let Some(playback) = playback {
                        ui.label(format!("{:.2} s of {:.2} s", playback.time.min(playback.curve.duration()), playback.curve.duration()));
                        let jaw = playback.curve.weights_at(playback.time).jaw;
                        ui.add(egui::ProgressBar::new(jaw).text(format!("jaw {jaw:.2}")));
                    }
                    for shape in MouthShape::ALL {
                        let w = pose.mouth_shapes[shape.index()];
                        ui.add(egui::ProgressBar::new(w).desired_width(160.0).text(format!("{} {w:.2}", shape.letter())));
                    }
                }
            }
        }
    });
    Ok(())
}
