//! Kiko plays the bundled demo cutscene (`assets/cutscenes/hello.cutscene.ron`): key expressions
//! sketched with the default profile, learned interpolation between them, lip-sync of the
//! bundled line and blinks, looping, in sync with the audio.
//!
//! ```text
//! cargo run --features egui --example cutscene
//! cargo run --features egui --example cutscene -- --screenshot docs/cutscene.png   # save a frame and quit
//! ```
//!
//! Space pauses and resumes, Left / Right seek by a second, Up / Down change the speed. Without an
//! audio device the cutscene runs on `Time` alone.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy::render::view::screenshot::{Screenshot, save_to_disk};
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_sketch_face::cutscene::{CutsceneAsset, CutsceneKeyReached, CutscenePlayer};
use bevy_sketch_face::prelude::*;

#[derive(clap::Parser)]
struct Args {
    /// Save a screenshot after 3.2 s of the cutscene to this file, then quit.
    #[arg(long)]
    screenshot: Option<PathBuf>,
}

#[derive(Resource)]
struct Demo {
    cutscene: Handle<CutsceneAsset>,
    last_key: Option<usize>,
    screenshot: Option<PathBuf>,
    shot_taken: bool,
}

fn main() -> AppExit {
    let args = <Args as clap::Parser>::parse();
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window { title: "bevy_sketch_face: cutscene".into(), resolution: (1280, 720).into(), ..default() }),
            ..default()
        }))
        .add_plugins((EguiPlugin::default(), SketchFacePlugin::default()))
        .insert_resource(ClearColor(Color::srgb(0.16, 0.17, 0.2)))
        .insert_resource(Screenshooting(args.screenshot))
        .add_systems(Startup, setup)
        .add_systems(Update, (keyboard, screenshot))
        .add_systems(EguiPrimaryContextPass, panel)
        .run()
}

#[derive(Resource)]
struct Screenshooting(Option<PathBuf>);

fn setup(mut commands: Commands, assets: Res<AssetServer>, shooting: Res<Screenshooting>) {
    let cutscene: Handle<CutsceneAsset> = assets.load(bevy_sketch_face::bundled::DEMO_CUTSCENE);
    let kiko = commands
        .spawn((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(bevy_sketch_face::bundled::KIKO))),
            FaceCharacter::default(),
            CutscenePlayer::new(cutscene.clone()).looped(),
        ))
        .observe(|key: On<CutsceneKeyReached>, mut demo: ResMut<Demo>| demo.last_key = Some(key.index))
        .id();
    commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, 0.0, 2.0), FrameFace::new(kiko)));
    commands.spawn((
        DirectionalLight { illuminance: 6000.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 400.0, ..default() });
    commands.insert_resource(Demo { cutscene, last_key: None, screenshot: shooting.0.clone(), shot_taken: false });
}

fn keyboard(keys: Res<ButtonInput<KeyCode>>, mut players: Query<&mut CutscenePlayer>) {
    for mut player in &mut players {
        if keys.just_pressed(KeyCode::Space) {
            if player.is_playing() { player.pause() } else { player.play() }
        }
        if keys.just_pressed(KeyCode::ArrowRight) {
            let t = player.time() + 1.0;
            player.seek(t);
        }
        if keys.just_pressed(KeyCode::ArrowLeft) {
            let t = (player.time() - 1.0).max(0.0);
            player.seek(t);
        }
        if keys.just_pressed(KeyCode::ArrowUp) {
            let s = (player.speed * 2.0).min(4.0);
            player.set_speed(s);
        }
        if keys.just_pressed(KeyCode::ArrowDown) {
            let s = (player.speed / 2.0).max(0.125);
            player.set_speed(s);
        }
    }
}

/// With `--screenshot`, seeks to a mixed moment, saves the window and quits.
fn screenshot(mut commands: Commands, mut demo: ResMut<Demo>, mut players: Query<&mut CutscenePlayer>, mut frames: Local<u32>, mut exit: MessageWriter<AppExit>) {
    let Some(path) = demo.screenshot.clone() else { return };
    *frames += 1;
    if *frames == 2 {
        for mut player in &mut players {
            player.seek(3.2);
            player.pause();
        }
    }
    // lavapipe needs a few frames for the scene and the first render
    if *frames == 90 && !demo.shot_taken {
        demo.shot_taken = true;
        commands.spawn(Screenshot::primary_window()).observe(save_to_disk(path));
    }
    if *frames == 120 {
        exit.write(AppExit::Success);
    }
}

fn panel(
    mut contexts: EguiContexts,
    demo: Res<Demo>,
    cutscenes: Res<Assets<CutsceneAsset>>,
    faces: Query<(&CutscenePlayer, &ComposedFacePose)>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Cutscene").default_pos([12.0, 12.0]).resizable(false).show(ctx, |ui| {
        let Some(asset) = cutscenes.get(&demo.cutscene) else {
            ui.label("loading and analysing the line...");
            return;
        };
        let prepared = &asset.prepared;
        ui.label(format!("\"{}\": {} keys, {:.2} s", prepared.cutscene().name, prepared.key_times().len(), prepared.duration()));
        ui.label("Space: pause / play   Left / Right: seek   Up / Down: speed");
        ui.separator();
        for (player, pose) in &faces {
            ui.label(format!(
                "{:.2} s  x{}  {}",
                player.time(),
                player.speed,
                if player.is_playing() { "playing" } else { "paused" }
            ));
            ui.add(egui::ProgressBar::new((player.time() / prepared.duration()) as f32).desired_width(240.0));
            if let Some(k) = demo.last_key {
                ui.label(format!("last key reached: {} at {:.2} s", k + 1, prepared.key_times()[k]));
            }
            for region in FaceRegion::ALL {
                let e = pose.dominant_expression(region);
                ui.label(format!("{:<10} {} {:.2}", region.name(), e.name(), pose.expression_weight(region, e)));
            }
            ui.add(egui::ProgressBar::new(pose.jaw).desired_width(240.0).text(format!("jaw {:.2}", pose.jaw)));
            ui.add(egui::ProgressBar::new(pose.speech).desired_width(240.0).text(format!("speech {:.2}", pose.speech)));
            ui.add(egui::ProgressBar::new(pose.blink[0]).desired_width(240.0).text(format!("blink {:.2}", pose.blink[0])));
        }
    });
    Ok(())
}
