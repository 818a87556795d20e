//! Pose a character's face from the keyboard, region by region.
//!
//! ```text
//! cargo run --example pose                     # the bundled character (Kiko)
//! cargo run --example pose -- path/to/any.glb  # any glTF character with morph targets
//! ```
//!
//! Q / W / E pick the left eye, right eye or mouth (R: all three); 0-6 set that region's
//! expression (neutral, happy, sad, angry, surprised, afraid, disgusted); A-H and X set the
//! mouth's speech shape. The camera frames the face from the character's own bounds.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::inspect_gltf;
use bevy_sketch_face::runtime::{FrameFace, register_character_source};

const BUNDLED: &str = bevy_sketch_face::bundled::KIKO;

fn main() -> AppExit {
    let mut app = App::new();
    let asset_path = match std::env::args().nth(1) {
        None => BUNDLED.to_string(),
        Some(arg) => {
            let path = PathBuf::from(arg);
            // Say clearly why a file cannot be used before Bevy tries.
            if let Err(err) = inspect_gltf(&path) {
                eprintln!("error: {}: {err}", path.display());
                return AppExit::error();
            }
            register_character_source(&mut app, &path)
        }
    };
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window { title: "bevy_sketch_face: pose".into(), ..default() }),
        ..default()
    }))
    .add_plugins((EguiPlugin::default(), SketchFacePlugin::default()))
    .insert_resource(CharacterPath(asset_path))
    .init_resource::<Selection>()
    .add_systems(Startup, setup)
    .add_systems(Update, keyboard)
    .add_systems(EguiPrimaryContextPass, help)
    .add_observer(remember_report)
    .run()
}

#[derive(Resource)]
struct CharacterPath(String);

/// Which regions the keys act on, and the last report.
#[derive(Resource, Default)]
struct Selection {
    regions: Vec<FaceRegion>,
    report: Option<String>,
}

fn setup(mut commands: Commands, assets: Res<AssetServer>, path: Res<CharacterPath>, mut selection: ResMut<Selection>) {
    selection.regions = FaceRegion::ALL.to_vec();
    let character = commands
        .spawn((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(path.0.clone()))),
            FaceCharacter::default(),
            FacePose::default(),
        ))
        .id();
    commands.spawn((Camera3d::default(), Transform::from_xyz(0.0, 0.0, 2.0), FrameFace::new(character)));
    commands.spawn((
        DirectionalLight { illuminance: 6000.0, shadow_maps_enabled: false, ..default() },
        Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 400.0, ..default() });
}

fn remember_report(bound: On<FaceRigBound>, mut selection: ResMut<Selection>) {
    selection.report = Some(bound.report.to_string());
}

fn keyboard(keys: Res<ButtonInput<KeyCode>>, mut selection: ResMut<Selection>, mut poses: Query<&mut FacePose>) {
    let regions = [
        (KeyCode::KeyQ, vec![FaceRegion::LeftEye]),
        (KeyCode::KeyW, vec![FaceRegion::RightEye]),
        (KeyCode::KeyE, vec![FaceRegion::Mouth]),
        (KeyCode::KeyR, FaceRegion::ALL.to_vec()),
    ];
    for (key, set) in regions {
        if keys.just_pressed(key) {
            selection.regions = set;
        }
    }
    let digits = [
        KeyCode::Digit0, KeyCode::Digit1, KeyCode::Digit2, KeyCode::Digit3, KeyCode::Digit4, KeyCode::Digit5,
        KeyCode::Digit6,
    ];
    let shapes = [
        (KeyCode::KeyA, MouthShape::A), (KeyCode::KeyB, MouthShape::B), (KeyCode::KeyC, MouthShape::C),
        (KeyCode::KeyD, MouthShape::D), (KeyCode::KeyF, MouthShape::F), (KeyCode::KeyG, MouthShape::G),
        (KeyCode::KeyH, MouthShape::H), (KeyCode::KeyX, MouthShape::X),
    ];
    for mut pose in &mut poses {
        for (digit, expression) in digits.iter().zip(Expression::ALL) {
            if keys.just_pressed(*digit) {
                for &region in &selection.regions {
                    pose.set_expression(region, expression);
                }
            }
        }
        for (key, shape) in shapes {
            if keys.just_pressed(key) {
                pose.set_mouth_shape(shape);
            }
        }
        // E picks the mouth region, so shape E is on Shift+E.
        if keys.just_pressed(KeyCode::KeyE) && keys.pressed(KeyCode::ShiftLeft) {
            pose.set_mouth_shape(MouthShape::E);
        }
    }
}

fn help(mut contexts: EguiContexts, selection: Res<Selection>, poses: Query<&FacePose>) -> Result {
    let ctx = contexts.ctx_mut()?;
    egui::Window::new("Pose").default_pos([12.0, 12.0]).resizable(false).show(ctx, |ui| {
        ui.label("Q / W / E: left eye / right eye / mouth,  R: all");
        ui.label("0-6: neutral happy sad angry surprised afraid disgusted");
        ui.label("A B C D Shift+E F G H X: mouth shapes");
        ui.separator();
        let names: Vec<&str> = selection.regions.iter().map(|r| r.name()).collect();
        ui.label(format!("acting on: {}", names.join(", ")));
        for pose in &poses {
            for region in FaceRegion::ALL {
                ui.label(format!("{:<10} {}", region.name(), pose.dominant_expression(region).name()));
            }
            let shape = MouthShape::ALL
                .into_iter()
                .filter(|s| pose.mouth_shapes[s.index()] > 0.0)
                .map(|s| s.letter().to_string())
                .collect::<Vec<_>>();
            ui.label(format!("mouth shape: {}", if shape.is_empty() { "X".to_string() } else { shape.join("+") }));
        }
        ui.separator();
        match &selection.report {
            Some(report) => {
                ui.label(egui::RichText::new(report).monospace().size(10.0));
            }
            None => {
                ui.label("loading the character...");
            }
        }
    });
    Ok(())
}
