//! What the benchmarks share.

use bevy_sketch_face::rig::{ArkitSpelling, presets::ARKIT_52};

/// ICT-FaceKit's 53 names: ARKit with `_L/_R`, `browInnerUp` and `cheekPuff` split, no tongue.
pub fn ict_names() -> Vec<String> {
    let mut names: Vec<String> = ARKIT_52
        .iter()
        .map(|n| ArkitSpelling::UnderscoreLR.spell(n))
        .filter(|n| !matches!(n.as_str(), "browInnerUp" | "cheekPuff" | "tongueOut"))
        .collect();
    names.extend(["browInnerUp_L", "browInnerUp_R", "cheekPuff_L", "cheekPuff_R"].map(String::from));
    names
}
