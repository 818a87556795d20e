//! A crowd: many copies of Kiko (and of the shared robot when `SKETCH_FACE_DATA` is set) talking
//! and emoting, each playing the bundled demo cutscene from its own offset, and what the plugin
//! costs per frame apart from rendering.
//!
//! ```text
//! cargo run --release --example crowd [-- --kikos 100 --robots 20]
//! # a picture once every face is bound, then quit (the README's)
//! cargo run --release --example crowd -- --screenshot docs/crowd.png
//! ```
//!
//! Every 60 frames it prints the wall time of the plugin's per-frame systems (from before
//! `FaceSystems::Layers` to after `FaceSystems::Apply`: cutscene advance and sampling, blinks,
//! binding, composing, evaluating and writing `MorphWeights`) beside the whole frame's. So that
//! nothing of Bevy's interleaves with that window, this example orders the plugin's sets after
//! Bevy's transform and visibility systems (the plugin itself only needs to follow animation).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use bevy::camera::visibility::VisibilitySystems;
use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy::transform::TransformSystems;
use bevy_sketch_face::bundled;
use bevy_sketch_face::cutscene::{CutsceneAsset, CutscenePlayer};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::runtime::{FaceRuntimeSettings, register_character_source};

#[derive(clap::Parser)]
struct Args {
    /// Copies of Kiko.
    #[arg(long, default_value_t = 100)]
    kikos: usize,
    /// Copies of the shared robot (with its bundled rig file), when `SKETCH_FACE_DATA` is set.
    #[arg(long, default_value_t = 20)]
    robots: usize,
    /// Save a screenshot 90 frames after every face is bound to this file, then quit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
    /// Quit after this many frames.
    #[arg(long)]
    frames: Option<u32>,
}

/// The plugin's time this frame and the totals of the current report.
#[derive(Resource, Default)]
struct Costs {
    start: Option<Instant>,
    plugin: Duration,
    frames: u32,
    frame_start: Option<Instant>,
    frame_total: Duration,
    total_frames: u32,
}

#[derive(Resource)]
struct Run {
    screenshot: Option<PathBuf>,
    frames: Option<u32>,
    faces: usize,
}

/// A robot's asset path, when the shared data is there.
#[derive(Resource)]
struct RobotPath(Option<String>);

fn main() -> AppExit {
    let args = <Args as clap::Parser>::parse();
    let mut app = App::new();
    let robot = std::env::var_os("SKETCH_FACE_DATA")
        .map(|d| PathBuf::from(d).join("characters/robot_expressive/RobotExpressive.glb"))
        .filter(|p| p.is_file() && args.robots > 0)
        .map(|p| register_character_source(&mut app, &p));
    let robots = if robot.is_some() { args.robots } else { 0 };
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window { title: "bevy_sketch_face: crowd".into(), resolution: (1280, 720).into(), ..default() }),
        ..default()
    }))
    .add_plugins(SketchFacePlugin { runtime: FaceRuntimeSettings { log_reports: false, ..default() }, ..default() })
    .configure_sets(
        PostUpdate,
        FaceSystems::Layers.after(TransformSystems::Propagate).after(VisibilitySystems::MarkNewlyHiddenEntitiesInvisible),
    )
    .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.2)))
    .insert_resource(RobotPath(robot))
    .insert_resource(Run { screenshot: args.screenshot.clone(), frames: args.frames, faces: args.kikos + robots })
    .insert_resource(Counts { kikos: args.kikos, robots })
    .init_resource::<Costs>()
    .add_systems(Startup, setup)
    .add_systems(First, frame_start)
    .add_systems(PostUpdate, plugin_start.before(FaceSystems::Layers))
    .add_systems(PostUpdate, plugin_end.after(FaceSystems::Apply))
    .add_systems(Update, (robot_moods, report));
    app.run()
}

#[derive(Resource)]
struct Counts {
    kikos: usize,
    robots: usize,
}

#[derive(Component)]
struct Robot(usize);

fn setup(mut commands: Commands, assets: Res<AssetServer>, counts: Res<Counts>, robot: Res<RobotPath>) {
    let cutscene: Handle<CutsceneAsset> = assets.load(bundled::DEMO_CUTSCENE);
    let kiko = assets.load(GltfAssetLabel::Scene(0).from_asset(bundled::KIKO));
    let columns = (counts.kikos as f32).sqrt().ceil().max(1.0) as usize;
    let spacing = 0.3;
    for i in 0..counts.kikos {
        let (row, column) = (i / columns, i % columns);
        let x = (column as f32 - (columns - 1) as f32 / 2.0) * spacing;
        let mut player = CutscenePlayer::new(cutscene.clone()).looped();
        // each its own moment of the line: a crowd, not a chorus
        player.seek((i as f64 * 0.37) % 7.0);
        commands.spawn((
            WorldAssetRoot(kiko.clone()),
            FaceCharacter::default(),
            player,
            Transform::from_xyz(x, row as f32 * 0.36, -(row as f32) * 0.12),
        ));
    }
    if let Some(path) = &robot.0 {
        let scene = assets.load(GltfAssetLabel::Scene(0).from_asset(path.clone()));
        let rig = assets.load(bundled::ROBOT_EXPRESSIVE_RIG);
        let width = (columns as f32) * spacing;
        for i in 0..counts.robots {
            let x = (i as f32 / counts.robots.max(1) as f32 - 0.5) * width * 1.6;
            commands.spawn((
                WorldAssetRoot(scene.clone()),
                FaceCharacter::with_rig_file(rig.clone()),
                Robot(i),
                Transform::from_xyz(x, -0.9, 0.6).with_scale(Vec3::splat(0.18)),
            ));
        }
    }
    let rows = counts.kikos.div_ceil(columns) as f32;
    let centre = Vec3::new(0.0, rows * 0.36 / 2.0 - 0.1, 0.0);
    let distance = (columns as f32 * spacing).max(rows * 0.36) * 1.1 + 0.8;
    commands.spawn((Camera3d::default(), Transform::from_translation(centre + Vec3::new(0.0, 0.2, distance)).looking_at(centre, Vec3::Y)));
    commands.spawn((
        DirectionalLight { illuminance: 7000.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 400.0, ..default() });
}

/// The robots have three face targets (angry, surprised, sad): each cycles through them.
fn robot_moods(time: Res<Time>, mut robots: Query<(&Robot, &mut FacePose)>) {
    let moods = [Expression::Angry, Expression::Surprised, Expression::Sad, Expression::Neutral];
    for (robot, mut pose) in &mut robots {
        let phase = time.elapsed_secs() * 0.5 + robot.0 as f32 * 0.7;
        let mood = moods[phase as usize % moods.len()];
        let weight = (phase.fract() * std::f32::consts::PI).sin();
        let mut next = FacePose::NEUTRAL;
        for region in FaceRegion::ALL {
            next.expressions[region.index()] = [0.0; Expression::COUNT];
            next.expressions[region.index()][mood.index()] = weight;
        }
        if *pose != next {
            *pose = next;
        }
    }
}

fn frame_start(mut costs: ResMut<Costs>) {
    let now = Instant::now();
    if let Some(start) = costs.frame_start {
        costs.frame_total += now - start;
        costs.total_frames += 1;
    }
    costs.frame_start = Some(now);
}

fn plugin_start(mut costs: ResMut<Costs>) {
    costs.start = Some(Instant::now());
}

fn plugin_end(mut costs: ResMut<Costs>) {
    if let Some(start) = costs.start.take() {
        costs.plugin += start.elapsed();
        costs.frames += 1;
    }
}

fn report(
    mut costs: ResMut<Costs>,
    run: Res<Run>,
    bindings: Query<(), With<FaceBinding>>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
    mut shot: Local<bool>,
    mut frame: Local<u32>,
    mut bound_frames: Local<u32>,
) {
    *frame += 1;
    let all_bound = bindings.iter().count() == run.faces;
    if all_bound {
        *bound_frames += 1;
    }
    if costs.frames >= 60 && costs.total_frames > 0 {
        println!(
            "crowd: {} of {} faces bound; the plugin's systems {:.1} us per frame, the whole frame {:.1} ms (rendering on this machine's GPU or CPU)",
            bindings.iter().count(),
            run.faces,
            costs.plugin.as_secs_f64() * 1e6 / costs.frames as f64,
            costs.frame_total.as_secs_f64() * 1e3 / costs.total_frames as f64,
        );
        *costs = Costs { start: costs.start, frame_start: costs.frame_start, ..default() };
    }
    if let Some(path) = &run.screenshot {
        // a few seconds of the line once every face is bound: mouths open, moods mixed
        if !*shot && *bound_frames >= 90 {
            commands.spawn(Screenshot::primary_window()).observe(save_to_disk(path.clone()));
            *shot = true;
        }
        if *shot && *bound_frames >= 110 {
            exit.write(AppExit::Success);
        }
    }
    if run.frames.is_some_and(|n| *frame >= n) {
        exit.write(AppExit::Success);
    }
}
