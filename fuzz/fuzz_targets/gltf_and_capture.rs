//! Any bytes as a character or a capture: glTF / GLB inspection (the rig report's input), glTF
//! morph animations, `gltf_tools::decompress`, Live Link Face CSV and marker CSV / TRC. Each must
//! parse or return its typed error, never panic (nor abort inside meshoptimizer); parsed
//! animations must sample and resample, and a decompressed file must be a GLB the inspector reads.
#![no_main]

use std::path::Path;
use std::sync::Once;

use bevy_sketch_face::capture::parse_gltf_morph_animations;
use bevy_sketch_face::capture::{LiveLinkFaceOptions, parse_live_link_face};
use bevy_sketch_face::capture::{parse_marker_csv, parse_trc};
use bevy_sketch_face::gltf_tools::decompress_gltf;
use bevy_sketch_face::rig::inspect_gltf_bytes;
use libfuzzer_sys::fuzz_target;

/// `gltf` 1.4 panics on some malformed files (unchecked indices, `Checked::unwrap`,
/// `unreachable!`), and the crate's glTF readers catch those panics and return a typed error.
/// libFuzzer's panic hook aborts on any panic, caught or not; this target replaces it with a
/// silent one, so a crash here means a panic that escaped the crate's API (libfuzzer-sys still
/// aborts on those).
fn count_only_escaping_panics() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| std::panic::set_hook(Box::new(|info| eprintln!("panic (a crash only if it escapes): {info}"))));
}

fuzz_target!(|data: &[u8]| {
    count_only_escaping_panics();
    let path = Path::new("fuzz");
    let _ = inspect_gltf_bytes(data);
    if let Ok(animations) = parse_gltf_morph_animations(data, path) {
        for animation in animations.iter().take(4) {
            let mut out = vec![0.0; animation.target_count().min(1024)];
            if out.len() == animation.target_count() {
                animation.sample(animation.duration() * 0.5, &mut out);
            }
            if animation.duration() < 60.0 {
                let _ = animation.to_capture(30.0);
            }
        }
    }
    if let Ok(decompressed) = decompress_gltf(data, None) {
        assert!(decompressed.glb.starts_with(b"glTF"));
        assert!(
            !matches!(inspect_gltf_bytes(&decompressed.glb), Err(bevy_sketch_face::rig::GltfInspectError::Truncated { .. })),
            "decompress writes a whole GLB"
        );
    }
    let Ok(text) = std::str::from_utf8(data) else { return };
    let _ = parse_live_link_face(text, path, LiveLinkFaceOptions::default());
    if let Ok(markers) = parse_marker_csv(text, path) {
        let _ = markers.to_channels();
    }
    if let Ok(markers) = parse_trc(text, path) {
        let _ = markers.to_channels();
    }
});
