//! What the benchmarks share.

use bevy_sketch_face::face::{Expression, FacePose, FaceRegion, MouthShape};
use bevy_sketch_face::rig::{ARKIT_52, ArkitSpelling};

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

/// A varied pose per face and frame: three expressions and a speech shape, all changing.
// Not every bench that includes this module poses faces.
#[allow(dead_code)]
pub fn pose_for(i: usize, frame: usize) -> FacePose {
    let e = |k: usize| Expression::ALL[(i + frame + k) % Expression::COUNT];
    let mut pose = FacePose::mixed(e(0), e(3), e(5));
    pose.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 0.3;
    pose.mouth_shapes[(i + frame) % MouthShape::COUNT] = 0.7;
    pose
}
