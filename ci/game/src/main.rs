//! The CI game: opens the bundled character Kiko from the embedded asset source twice, poses one
//! (left eye happy, right eye sad, mouth surprised) and plays the bundled demo cutscene on the
//! other for a few frames, with no window, then exits by itself: with success when both faces
//! were bound, the posed one's `MorphWeights` equal what its rig makes of the pose, and the
//! cutscene started and moved the other face; with an error (and why) otherwise.

use std::time::Duration;

use bevy::app::ScheduleRunnerPlugin;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy::window::ExitCondition;
use bevy::winit::WinitPlugin;
use bevy_sketch_face::bundled;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::EvalScratch;

/// Frames to wait for the character to load and bind before failing (at 60 frames a second: a
/// minute, for a busy CI machine; loading Kiko takes a few seconds).
const MAX_FRAMES: u32 = 3600;
/// Frames the cutscene plays after both faces are bound (1.5 s of the demo).
const PLAY_FRAMES: u32 = 90;

#[derive(Component)]
struct Posed;

#[derive(Component)]
struct Acting;

#[derive(Resource, Default)]
struct Progress {
    frames: u32,
    bound: u32,
    started: bool,
    played_frames: u32,
    /// Distinct weight vectors the acting face showed while playing.
    acting_changes: u32,
    last_acting: Vec<f32>,
}

fn main() -> AppExit {
    App::new()
        .add_plugins(
            DefaultPlugins
                .set(WindowPlugin { primary_window: None, exit_condition: ExitCondition::DontExit, ..default() })
                .disable::<WinitPlugin>(),
        )
        // without winit something must drive the frames
        .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::from_secs_f64(1.0 / 60.0)))
        .add_plugins(SketchFacePlugin::default())
        .init_resource::<Progress>()
        .add_systems(Startup, setup)
        .add_systems(Last, check)
        .run()
}

fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    let kiko = || WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(bundled::KIKO)));
    let posed = commands
        .spawn((
            kiko(),
            FaceCharacter::default(),
            FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised),
            Posed,
        ))
        .observe(on_bound)
        .id();
    commands
        .spawn((
            kiko(),
            FaceCharacter::default(),
            CutscenePlayer::new(assets.load::<CutsceneAsset>(bundled::DEMO_CUTSCENE)),
            Transform::from_xyz(1.0, 0.0, 0.0),
            Acting,
        ))
        .observe(on_bound)
        .observe(|_: On<CutsceneStarted>, mut progress: ResMut<Progress>| progress.started = true);
    commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, 0.0, 2.0), FrameFace::new(posed)));
    commands.spawn((DirectionalLight::default(), Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y)));
}

fn on_bound(bound: On<FaceRigBound>, mut progress: ResMut<Progress>) {
    if !bound.report.has_face_targets() {
        fail(&format!("Kiko was bound without face targets: {:?}", bound.report));
    }
    progress.bound += 1;
}

fn fail(why: &str) -> ! {
    eprintln!("ci game: FAILED: {why}");
    std::process::exit(1);
}

/// The weights of every bound node of a character, in binding order.
fn weights_of(binding: &FaceBinding, weights: &Query<&MorphWeights>) -> Vec<f32> {
    let mut out = Vec::new();
    for node in &binding.nodes {
        match weights.get(node.entity) {
            Ok(w) => out.extend_from_slice(w.weights()),
            Err(_) => fail("a bound node lost its MorphWeights"),
        }
    }
    out
}

fn check(
    mut progress: ResMut<Progress>,
    posed: Query<(&FaceBinding, &ComposedFacePose), With<Posed>>,
    acting: Query<&FaceBinding, With<Acting>>,
    weights: Query<&MorphWeights>,
    mut exit: MessageWriter<AppExit>,
) {
    progress.frames += 1;
    if progress.bound < 2 {
        if progress.frames > MAX_FRAMES {
            fail(&format!("after {MAX_FRAMES} frames only {} of 2 faces were bound", progress.bound));
        }
        return;
    }
    let Ok(acting) = acting.single() else { fail("the acting character has no FaceBinding") };
    let now = weights_of(acting, &weights);
    if now != progress.last_acting {
        progress.acting_changes += 1;
        progress.last_acting = now;
    }
    progress.played_frames += 1;
    if progress.played_frames < PLAY_FRAMES {
        return;
    }
    // The posed face: every bound weight is what the rig makes of its pose.
    let Ok((binding, composed)) = posed.single() else { fail("the posed character has no FaceBinding") };
    let mut expected = Vec::new();
    binding.rig.evaluate(composed.pose(), &mut EvalScratch::default(), &mut expected);
    let mut written = 0;
    for node in &binding.nodes {
        let Ok(w) = weights.get(node.entity) else { fail("a bound node lost its MorphWeights") };
        for &(at, target) in node.map.iter() {
            let (got, want) = (w.weights()[at as usize], expected[target as usize]);
            if (got - want).abs() > 1e-6 {
                fail(&format!("{} is {got}, the rig says {want}", binding.rig.target_names()[target as usize]));
            }
            written += usize::from(want > 0.05);
        }
    }
    if written < 5 {
        fail(&format!("the posed face shows only {written} targets above 0.05"));
    }
    if !progress.started {
        fail("the demo cutscene never started");
    }
    if progress.acting_changes < 3 {
        fail(&format!("the cutscene moved the face only {} times in {PLAY_FRAMES} frames", progress.acting_changes));
    }
    println!(
        "ci game: ok: 2 faces bound after {} frames, {written} targets posed exactly, the demo cutscene moved the face {} times in {PLAY_FRAMES} frames",
        progress.frames - PLAY_FRAMES,
        progress.acting_changes
    );
    exit.write(AppExit::Success);
}
