//! The studio: sketch, register, time and play facial animation, on the bundled scene (Kiko, a
//! camera and a light) with the bundled demo cutscene.
//!
//! ```text
//! cargo run --features studio --example studio
//! cargo run --features studio --example studio -- --character X.glb --audio Y.wav
//! cargo run --features studio --example studio -- path/to/other.cutscene.ron
//! # scripted smoke run: open, a stroke on each slot, play a second, save, screenshot, quit
//! cargo run --features studio --example studio -- --script smoke --screenshot docs/studio.png --save /tmp/x.cutscene.ron
//! # the studio's per-frame CPU cost over 300 frames of playback
//! cargo run --features studio,studio_profiling --example studio -- --measure-frames 300 --character ict_face_arkit53.glb --audio line.wav
//! ```

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::window::WindowResolution;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::studio::StudioScript;

#[derive(clap::Parser)]
struct Args {
    /// A cutscene to open (default: the bundled demo).
    cutscene: Option<PathBuf>,
    /// Start a new document for this character (glTF).
    #[arg(long)]
    character: Option<PathBuf>,
    /// ... with this voice line (WAV).
    #[arg(long)]
    audio: Option<PathBuf>,
    /// Per-user data folder (settings, profiles, autosave).
    #[arg(long)]
    data_dir: Option<PathBuf>,
    /// Run a script: `smoke`.
    #[arg(long)]
    script: Option<String>,
    /// Where the smoke script saves the cutscene.
    #[arg(long)]
    save: Option<PathBuf>,
    /// Where the smoke script saves a screenshot.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Measure the studio's CPU cost over this many frames of playback, print it and quit.
    #[arg(long)]
    measure_frames: Option<usize>,
    /// No sound.
    #[arg(long)]
    mute: bool,
}

fn main() -> AppExit {
    let args = <Args as clap::Parser>::parse();
    let mut settings = StudioSettings {
        open: args.cutscene.clone(),
        // the demo is compiled into the binary: a copy of it moved anywhere still opens it
        open_demo: args.cutscene.is_none(),
        character: args.character.clone(),
        audio: args.audio.clone(),
        play_audio: !args.mute,
        ..default()
    };
    if let Some(dir) = &args.data_dir {
        settings.data_dir = dir.clone();
    }
    let script = match (args.script.as_deref(), args.measure_frames) {
        (Some("smoke"), _) => {
            let save = args.save.clone().unwrap_or_else(|| std::env::temp_dir().join("studio_smoke.cutscene.ron"));
            Some(StudioScript::smoke(save, args.screenshot.clone()))
        }
        (Some(other), _) => {
            eprintln!("error: unknown script {other:?} (known: smoke)");
            return AppExit::error();
        }
        #[cfg(feature = "studio_profiling")]
        (None, Some(frames)) => Some(StudioScript::measure(frames)),
        #[cfg(not(feature = "studio_profiling"))]
        (None, Some(_)) => {
            eprintln!("error: --measure-frames needs the studio's timers: run with --features studio,studio_profiling");
            return AppExit::error();
        }
        (None, None) => None,
    };
    let mut app = App::new();
    // Characters and voice lines opened from any folder load through the studio's file source.
    register_studio_file_source(&mut app);
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window {
            title: "bevy_sketch_face studio".into(),
            resolution: WindowResolution::new(1280, 720),
            ..default()
        }),
        ..default()
    }))
    .add_plugins(SketchFacePlugin::default())
    .add_plugins(StudioPlugin { settings })
    .insert_resource(ClearColor(Color::srgb(0.23, 0.24, 0.27)))
    .add_systems(Startup, scene);
    if let Some(script) = script {
        app.insert_resource(script);
    }
    app.run()
}

/// The bundled scene: a camera for the studio to drive and a neutral light. The character comes
/// from the cutscene.
fn scene(mut commands: Commands) {
    commands.spawn((StudioCamera, Camera3d::default(), Transform::from_xyz(0.0, 0.0, 2.0)));
    commands.spawn((
        DirectionalLight { illuminance: 5500.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(0.6, 1.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.spawn((
        DirectionalLight { illuminance: 1500.0, shadow_maps_enabled: false, color: Color::srgb(0.85, 0.9, 1.0), ..default() },
        Transform::from_xyz(-1.5, 0.5, 1.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 450.0, ..default() });
}
