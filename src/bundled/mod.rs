//! The assets this crate ships, compiled into the binary (feature `bundled_assets`, on by
//! default): the character Kiko, the demo cutscene and its voice line, the transition library
//! and the rig files of the shared test characters. A game's `AssetServer` never sees this
//! crate's `assets/` folder, and a shipped game has no source tree, so nothing here is read from
//! disk at run time.
//!
//! - In Bevy, [`BundledAssetsPlugin`] (part of `SketchFacePlugin`) registers every file with
//!   Bevy's `embedded://` asset source under `bevy_sketch_face/`, so a game loads the character
//!   with `asset_server.load(GltfAssetLabel::Scene(0).from_asset(bundled::KIKO))`. The demo
//!   cutscene's relative paths (`../characters/kiko.glb`, `../audio/kiko_hello.wav`) resolve
//!   inside the same source.
//! - Tools that work on files (the studio opens and saves documents by path) write the files out
//!   with [`extract_to`], once per folder, atomically.
//!
//! Games that do not want the 3 MB in their binary turn the feature off
//! (`default-features = false, features = ["bevy", "audio"]`); the studio needs it.
//!
//! Owns: the list of bundled files and their `embedded://` paths. May import: [`crate::io`].

use std::path::{Path, PathBuf};

/// The asset path of the bundled character Kiko (52 ARKit targets), for
/// `GltfAssetLabel::Scene(0).from_asset(KIKO)`.
pub const KIKO: &str = "embedded://bevy_sketch_face/characters/kiko.glb";
/// The asset path of the bundled demo cutscene (keys over [`DEMO_VOICE_LINE`] on [`KIKO`]), for
/// `asset_server.load::<CutsceneAsset>(DEMO_CUTSCENE)`.
pub const DEMO_CUTSCENE: &str = "embedded://bevy_sketch_face/cutscenes/hello.cutscene.ron";
/// The asset path of the demo cutscene's voice line (a WAV made with espeak-ng).
pub const DEMO_VOICE_LINE: &str = "embedded://bevy_sketch_face/audio/kiko_hello.wav";
/// The asset path of the transition library learned from capture (`*.transitions.ron`).
pub const TRANSITIONS: &str = "embedded://bevy_sketch_face/transitions/default.transitions.ron";
/// The asset path of the rig file of the shared RobotExpressive character.
pub const ROBOT_EXPRESSIVE_RIG: &str = "embedded://bevy_sketch_face/rigs/robot_expressive.facerig.ron";
/// The asset path of the rig file of Khronos' MorphStressTest cube.
pub const MORPH_STRESS_TEST_RIG: &str = "embedded://bevy_sketch_face/rigs/morph_stress_test.facerig.ron";

/// The demo voice line's bytes (WAV), for analyses that read audio themselves
/// (`LipSyncAnalysis::new(DEMO_VOICE_LINE_BYTES.to_vec(), LipSync::new())`).
pub const DEMO_VOICE_LINE_BYTES: &[u8] = include_bytes!("../../assets/audio/kiko_hello.wav");

/// The name of this crate's folder inside the `embedded://` source.
pub const EMBEDDED_ROOT: &str = "bevy_sketch_face";

/// One bundled file.
#[derive(Clone, Copy, Debug)]
pub struct BundledFile {
    /// Its path relative to the bundle's root (`characters/kiko.glb`); the same layout as this
    /// crate's `assets/` folder.
    pub path: &'static str,
    /// Its contents.
    pub bytes: &'static [u8],
}

impl BundledFile {
    /// Its `embedded://` asset path.
    pub fn asset_path(&self) -> String {
        format!("embedded://{EMBEDDED_ROOT}/{}", self.path)
    }
}

/// Every bundled file.
pub const FILES: &[BundledFile] = &[
    BundledFile { path: "characters/kiko.glb", bytes: include_bytes!("../../assets/characters/kiko.glb") },
    BundledFile { path: "cutscenes/hello.cutscene.ron", bytes: include_bytes!("../../assets/cutscenes/hello.cutscene.ron") },
    BundledFile { path: "audio/kiko_hello.wav", bytes: DEMO_VOICE_LINE_BYTES },
    BundledFile {
        path: "transitions/default.transitions.ron",
        bytes: include_bytes!("../../assets/transitions/default.transitions.ron"),
    },
    BundledFile {
        path: "rigs/robot_expressive.facerig.ron",
        bytes: include_bytes!("../../assets/rigs/robot_expressive.facerig.ron"),
    },
    BundledFile {
        path: "rigs/morph_stress_test.facerig.ron",
        bytes: include_bytes!("../../assets/rigs/morph_stress_test.facerig.ron"),
    },
];

/// The bundled file at `path` (relative, as in [`BundledFile::path`]).
pub fn file(path: &str) -> Option<&'static BundledFile> {
    FILES.iter().find(|f| f.path == path)
}

/// Writes every bundled file under `dir` (same layout as [`BundledFile::path`]) and returns
/// `dir`. A file already there with the same contents is left alone, so calling this at every
/// start costs a read; a changed or missing one is written atomically (temporary file, then
/// rename), so a crash never leaves half a character. User files elsewhere in `dir` are never
/// touched.
pub fn extract_to(dir: &Path) -> std::io::Result<PathBuf> {
    for file in FILES {
        let target = dir.join(file.path);
        let same = std::fs::read(&target).is_ok_and(|existing| existing == file.bytes);
        if same {
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent)?;
        }
        crate::io::write_atomic(&target, file.bytes)?;
    }
    Ok(dir.to_path_buf())
}

#[cfg(feature = "bevy")]
mod plugin {
    use bevy::asset::io::embedded::EmbeddedAssetRegistry;
    use bevy::prelude::*;
    use std::path::{Path, PathBuf};

    /// Registers every bundled file with Bevy's `embedded://` asset source (see the module docs).
    /// Part of `SketchFacePlugin`; does nothing in an app without `AssetPlugin`.
    pub struct BundledAssetsPlugin;

    impl Plugin for BundledAssetsPlugin {
        fn build(&self, app: &mut App) {
            let Some(registry) = app.world().get_resource::<EmbeddedAssetRegistry>() else {
                return;
            };
            for file in super::FILES {
                let asset_path = Path::new(super::EMBEDDED_ROOT).join(file.path);
                // The first argument is for Bevy's file watcher of embedded sources, which has
                // no source file to watch in a shipped binary.
                registry.insert_asset(PathBuf::new(), &asset_path, file.bytes);
            }
        }
    }
}

#[cfg(feature = "bevy")]
pub use plugin::BundledAssetsPlugin;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_constant_names_a_bundled_file() {
        for constant in [KIKO, DEMO_CUTSCENE, DEMO_VOICE_LINE, TRANSITIONS, ROBOT_EXPRESSIVE_RIG, MORPH_STRESS_TEST_RIG] {
            let relative = constant.strip_prefix("embedded://bevy_sketch_face/").expect("an embedded path of this crate");
            let file = file(relative).unwrap_or_else(|| panic!("{constant} is not bundled"));
            assert_eq!(file.asset_path(), constant);
            assert!(!file.bytes.is_empty());
        }
        assert_eq!(file("audio/kiko_hello.wav").map(|f| f.bytes.len()), Some(DEMO_VOICE_LINE_BYTES.len()));
    }

    #[test]
    fn the_demo_cutscene_names_bundled_files() {
        let text = std::str::from_utf8(file("cutscenes/hello.cutscene.ron").unwrap().bytes).unwrap();
        assert!(text.contains("character: \"../characters/kiko.glb\""));
        assert!(text.contains("audio: Some(\"../audio/kiko_hello.wav\")"));
    }

    #[test]
    fn extraction_writes_every_file_once_and_repairs_a_changed_one() {
        let dir = std::env::temp_dir().join(format!("bundled_extract_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(extract_to(&dir).unwrap(), dir);
        for f in FILES {
            assert_eq!(std::fs::read(dir.join(f.path)).unwrap(), f.bytes, "{}", f.path);
        }
        let cutscene = dir.join("cutscenes/hello.cutscene.ron");
        let before = std::fs::metadata(&cutscene).unwrap().modified().unwrap();
        std::fs::write(dir.join("rigs/robot_expressive.facerig.ron"), b"damaged").unwrap();
        std::fs::write(dir.join("mine.cutscene.ron"), b"user work").unwrap();
        extract_to(&dir).unwrap();
        assert_eq!(std::fs::metadata(&cutscene).unwrap().modified().unwrap(), before, "an identical file is not rewritten");
        assert_eq!(std::fs::read(dir.join("rigs/robot_expressive.facerig.ron")).unwrap(), file("rigs/robot_expressive.facerig.ron").unwrap().bytes);
        assert_eq!(std::fs::read(dir.join("mine.cutscene.ron")).unwrap(), b"user work");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
