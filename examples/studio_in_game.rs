//! In-game authoring: a small game scene of its own (a floor, its own camera and lights, a
//! character) with the studio added, shown and hidden with F2. The studio authors on the game's
//! character in the game's scene and leaves the game's camera and lights alone: it shows the face
//! through a camera of its own while open, and gives the character back when closed.
//!
//! The character is the robot of the shared data with its rig file when `SKETCH_FACE_DATA` is
//! set (`characters/robot_expressive/RobotExpressive.glb` and the bundled robot rig file), else
//! the bundled Kiko. The studio works on files, so the bundled ones are written out to its data
//! folder first (`bundled::extract_to`).
//!
//! ```text
//! SKETCH_FACE_DATA=path/to/shared/data cargo run --features studio --example studio_in_game
//! # a picture of the game, then of the studio opened over it (as F2 does), then quit
//! cargo run --features studio --example studio_in_game -- --screenshots docs/
//! ```

use std::path::PathBuf;

use bevy::prelude::*;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::bundled;
use bevy_sketch_face::studio::file_asset_path;

/// The game's character: its file, its rig file, and its asset path.
struct GameCharacter {
    file: PathBuf,
    rig: Option<PathBuf>,
}

fn game_character() -> GameCharacter {
    let folder = StudioSettings::default_data_dir().join("bundled");
    let bundled = bundled::extract_to(&folder).unwrap_or_else(|e| {
        eprintln!("error: cannot write the bundled files to {}: {e}", folder.display());
        std::process::exit(1)
    });
    if let Some(data) = std::env::var_os("SKETCH_FACE_DATA") {
        let robot = PathBuf::from(data).join("characters/robot_expressive/RobotExpressive.glb");
        if robot.is_file() {
            return GameCharacter { file: robot, rig: Some(bundled.join("rigs/robot_expressive.facerig.ron")) };
        }
        eprintln!("{} is missing: using Kiko", robot.display());
    }
    GameCharacter { file: bundled.join("characters/kiko.glb"), rig: None }
}

#[derive(clap::Parser)]
struct Args {
    /// Save `in_game.png` (the game) and `in_game_studio.png` (the studio opened over it) into
    /// this folder, then quit.
    #[arg(long)]
    screenshots: Option<PathBuf>,
}

/// The scripted pictures of `--screenshots`: frames are counted, not seconds, so a slow software
/// renderer only takes longer.
#[derive(Resource)]
struct Pictures {
    dir: PathBuf,
    frame: u32,
}

fn take_pictures(
    mut pictures: ResMut<Pictures>,
    mut open: ResMut<StudioOpen>,
    mut commands: Commands,
    mut exit: MessageWriter<AppExit>,
) {
    use bevy::render::view::screenshot::{Screenshot, save_to_disk};
    pictures.frame += 1;
    match pictures.frame {
        90 => {
            commands.spawn(Screenshot::primary_window()).observe(save_to_disk(pictures.dir.join("in_game.png")));
        }
        // the studio's key (F2) sets this same resource
        100 => open.0 = true,
        190 => {
            commands.spawn(Screenshot::primary_window()).observe(save_to_disk(pictures.dir.join("in_game_studio.png")));
        }
        210 => {
            exit.write(AppExit::Success);
        }
        _ => {}
    }
}

fn main() -> AppExit {
    let args = <Args as clap::Parser>::parse();
    let mut app = App::new();
    register_studio_file_source(&mut app);
    app.add_plugins(DefaultPlugins.set(WindowPlugin {
        primary_window: Some(Window { title: "a game, with the studio on F2".into(), ..default() }),
        ..default()
    }))
    .add_plugins(SketchFacePlugin::default())
    .add_plugins(StudioPlugin {
        settings: StudioSettings { toggle_key: Some(KeyCode::F2), start_open: false, ..default() },
    })
    .insert_resource(ClearColor(Color::srgb(0.45, 0.62, 0.8)))
    .add_systems(Startup, game_scene)
    .add_systems(Update, spin_light);
    if let Some(dir) = args.screenshots {
        app.insert_resource(Pictures { dir, frame: 0 }).add_systems(Update, take_pictures);
    }
    app.run()
}

#[derive(Component)]
struct GameLight;

/// The game's own scene: its camera, its sun and fill, a floor, and its character.
fn game_scene(
    mut commands: Commands,
    assets: Res<AssetServer>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<StandardMaterial>>,
) {
    let character = game_character();
    let scene = assets.load(GltfAssetLabel::Scene(0).from_asset(file_asset_path(&character.file)));
    let face = match &character.rig {
        Some(rig) => FaceCharacter::with_rig_file(assets.load(file_asset_path(rig))),
        None => FaceCharacter::default(),
    };
    let is_robot = character.rig.is_some();
    commands.spawn((
        WorldAssetRoot(scene),
        face,
        AutoBlink::new(3),
        // the studio authors on this character
        StudioCharacter { file: Some(character.file), rig_file: character.rig },
        if is_robot { Transform::from_scale(Vec3::splat(0.5)) } else { Transform::from_xyz(0.0, 1.5, 0.0) },
    ));
    commands.spawn((
        Mesh3d(meshes.add(Plane3d::default().mesh().size(12.0, 12.0))),
        MeshMaterial3d(materials.add(Color::srgb(0.35, 0.5, 0.3))),
    ));
    commands.spawn((Camera3d::default(), Transform::from_xyz(2.5, 2.2, 4.5).looking_at(Vec3::new(0.0, 1.2, 0.0), Vec3::Y)));
    commands.spawn((
        GameLight,
        DirectionalLight { illuminance: 9000.0, shadow_maps_enabled: true, color: Color::srgb(1.0, 0.93, 0.82), ..default() },
        Transform::from_xyz(3.0, 6.0, 2.0).looking_at(Vec3::ZERO, Vec3::Y),
    ));
    commands.insert_resource(GlobalAmbientLight { brightness: 300.0, ..default() });
}

/// The game goes on while the studio is open (its sun moves).
fn spin_light(time: Res<Time>, mut lights: Query<&mut Transform, With<GameLight>>) {
    for mut t in &mut lights {
        let a = time.elapsed_secs() * 0.2;
        *t = Transform::from_xyz(6.0 * a.cos(), 6.0, 6.0 * a.sin()).looking_at(Vec3::ZERO, Vec3::Y);
    }
}
