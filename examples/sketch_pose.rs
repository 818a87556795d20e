//! Sketch the face: three strokes over the character set its eyes and mouth.
//!
//! ```text
//! cargo run --example sketch_pose                 # the bundled character, default profile
//! cargo run --example sketch_pose -- me.sketch.ron  # a user's sketch profile
//! ```
//!
//! Draw with the left mouse button, a finger or a pen (several fingers may draw at once): a
//! stroke that starts in the upper-left quarter is the character's right eye, upper-right its
//! left eye, lower half its mouth. Try an arc bowed upward for a happy eye, a line slanting
//! down towards the nose for an angry one, a smile or a frown, a circle for surprise.
//! P switches between the paper's features and the best mode; Backspace resets the face.

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_egui::{EguiContexts, EguiPlugin, EguiPrimaryContextPass, egui};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::sketch::SketchInputState;
use bevy_sketch_face::sketch::{Recognition, SketchInputSettings, StrokeRecognized};

const BUNDLED: &str = bevy_sketch_face::bundled::KIKO;

fn main() -> AppExit {
    let profile = match std::env::args().nth(1) {
        None => SketchProfile::default_profile(),
        Some(arg) => match SketchProfile::load(PathBuf::from(&arg)) {
            Ok(profile) => profile,
            Err(err) => {
                eprintln!("error: {err}");
                return AppExit::error();
            }
        },
    };
    let active = match ActiveSketchProfile::new(profile, RecognitionMode::Best) {
        Ok(active) => active,
        Err(err) => {
            eprintln!("error: {err}");
            return AppExit::error();
        }
    };
    App::new()
        .add_plugins(DefaultPlugins.set(WindowPlugin {
            primary_window: Some(Window {
                title: "bevy_sketch_face: sketch".into(),
                ..default()
            }),
            ..default()
        }))
        .add_plugins((
            EguiPlugin::default(),
            SketchFacePlugin::default(),
        ))
        .insert_resource(active)
        .init_resource::<LastStrokes>()
        .add_systems(Startup, setup)
        .add_systems(Update, (remember_strokes, keyboard))
        .add_systems(EguiPrimaryContextPass, overlay)
        .run()
}

/// The last stroke and ranking of each region, for the overlay.
#[derive(Resource, Default)]
struct LastStrokes {
    strokes: [Option<Stroke>; FaceRegion::COUNT],
    recognitions: [Option<Recognition>; FaceRegion::COUNT],
}

fn setup(mut commands: Commands, assets: Res<AssetServer>) {
    let character = commands
        .spawn((
            WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset(BUNDLED))),
            FaceCharacter::default(),
            FacePose::default(),
            SketchTarget,
        ))
        .id();
    commands.spawn((
        Camera3d::default(),
        Transform::from_xyz(0.0, 0.0, 2.0),
        bevy_sketch_face::runtime::FrameFace::new(character),
    ));
    commands.spawn((
        DirectionalLight {
            illuminance: 6000.0,
            shadow_maps_enabled: false,
            ..default()
        },
        Transform::from_xyz(1.0, 2.0, 3.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight {
        brightness: 400.0,
        ..default()
    });
}

/// Keeps what the overlay shows (an ordinary system: egui passes may run twice a frame).
fn remember_strokes(
    mut finished: MessageReader<StrokeFinished>,
    mut recognized: MessageReader<StrokeRecognized>,
    mut last: ResMut<LastStrokes>,
) {
    for message in finished.read() {
        last.strokes[message.region.index()] = Some(message.stroke.clone());
    }
    for message in recognized.read() {
        last.recognitions[message.recognition.region.index()] = Some(message.recognition.clone());
    }
}

fn keyboard(
    keys: Res<ButtonInput<KeyCode>>,
    mut active: ResMut<ActiveSketchProfile>,
    mut last: ResMut<LastStrokes>,
    mut layers: Query<&mut SketchLayer, With<SketchTarget>>,
) {
    if keys.just_pressed(KeyCode::KeyP) {
        let mode = match active.recognizer().settings().mode {
            RecognitionMode::Best => RecognitionMode::Paper,
            RecognitionMode::Paper => RecognitionMode::Best,
        };
        let profile = active.profile().clone();
        match ActiveSketchProfile::new(profile, mode) {
            Ok(next) => *active = next,
            Err(err) => warn!("cannot switch mode: {err}"),
        }
    }
    if keys.just_pressed(KeyCode::Backspace) {
        *last = LastStrokes::default();
        for mut layer in &mut layers {
            *layer = SketchLayer::default();
        }
    }
}

fn overlay(
    mut contexts: EguiContexts,
    settings: Res<SketchInputSettings>,
    state: Res<SketchInputState>,
    last: Res<LastStrokes>,
    active: Res<ActiveSketchProfile>,
) -> Result {
    let ctx = contexts.ctx_mut()?;
    let screen = ctx.content_rect();
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Foreground,
        egui::Id::new("sketch"),
    ));
    let to_screen = |x: f32, y: f32| egui::pos2(screen.min.x + x, screen.min.y + y);
    let faint = egui::Stroke::new(1.0, egui::Color32::from_white_alpha(40));
    for region in FaceRegion::ALL {
        let area = settings.areas[region.index()];
        let rect = egui::Rect::from_min_max(
            to_screen(area.min.x * screen.width(), area.min.y * screen.height()),
            to_screen(area.max.x * screen.width(), area.max.y * screen.height()),
        );
        painter.rect_stroke(rect.shrink(4.0), 6.0, faint, egui::StrokeKind::Inside);
        painter.text(
            rect.min + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            region.name(),
            egui::FontId::proportional(14.0),
            egui::Color32::from_white_alpha(90),
        );
    }
    let line = |stroke: &Stroke, color: egui::Color32| {
        let points: Vec<egui::Pos2> = stroke.points.iter().map(|p| to_screen(p.x, p.y)).collect();
        egui::Shape::line(points, egui::Stroke::new(3.0, color))
    };
    for stroke in last.strokes.iter().flatten() {
        painter.add(line(stroke, egui::Color32::from_rgb(120, 190, 255)));
    }
    for (_, stroke) in state.in_progress() {
        painter.add(line(stroke, egui::Color32::from_rgb(255, 210, 90)));
    }
    egui::Window::new("Sketch")
        .default_pos([12.0, 12.0])
        .resizable(false)
        .show(ctx, |ui| {
            ui.label(format!(
                "mode: {:?} (P to switch), Backspace: reset",
                active.recognizer().settings().mode
            ));
            for region in FaceRegion::ALL {
                let text = match &last.recognitions[region.index()] {
                    Some(r) => r
                        .ranking
                        .iter()
                        .take(3)
                        .map(|s| format!("{} {:.0}%", s.label.name(), 100.0 * s.weight))
                        .collect::<Vec<_>>()
                        .join(", "),
                    None => "draw a stroke".to_string(),
                };
                ui.label(format!("{:<10} {text}", region.name()));
            }
        });
    Ok(())
}
