//! Headless Bevy apps shared by the integration tests (each test file is its own binary and
//! includes this module).

use std::path::Path;

use bevy::prelude::*;
use bevy_sketch_face::prelude::*;

/// An app with assets from `asset_root`, glTF loading and the crate's plugins, no window.
pub fn headless_app(asset_root: &Path) -> App {
    let mut app = App::new();
    app.add_plugins((
        MinimalPlugins,
        AssetPlugin { file_path: asset_root.display().to_string(), ..default() },
        TransformPlugin,
        bevy::mesh::MeshPlugin,
        ImagePlugin::default(),
        bevy::animation::AnimationPlugin,
        bevy::world_serialization::WorldSerializationPlugin,
        bevy::gltf::GltfPlugin::default(),
        SketchFacePlugin::default(),
    ));
    app.finish();
    app.cleanup();
    app
}

/// Updates until `done` holds; fails after a bounded number of frames.
pub fn update_until(app: &mut App, what: &str, mut done: impl FnMut(&mut World) -> bool) {
    for _ in 0..2000 {
        app.update();
        if done(app.world_mut()) {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    panic!("timed out waiting for {what}");
}
