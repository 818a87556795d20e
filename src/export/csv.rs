//! Per-frame weights as Live Link Face CSV (Epic's iPhone capture app; Unreal's Live Link Face
//! importer reads it), for characters with an ARKit rig: `Timecode,BlendShapeCount,` then the 52
//! ARKit weights in the app's order and its nine head and eye rotations: the eyes' yaw and pitch
//! from the cutscene's gaze (radians, the app's signs: yaw > 0 toward the subject's right,
//! pitch > 0 down), the rolls and the head's rotation as 0 (a gaze lane holds the head still). The
//! timecode is `HH:MM:SS:FF.fff` with `FF` at 60 per second, as the app writes it, from 00:00:00.
//!
//! A character whose rig splits an ARKit shape in halves (ICT-FaceKit's `browInnerUp_L/_R`)
//! writes the larger half, as the rig combines shared targets.

use std::fmt::Write as _;

use super::{ExportError, FaceFrames};
use crate::rig::presets::ArkitSpelling;

/// The columns after `Timecode,BlendShapeCount`, in Live Link Face's order.
pub const LIVE_LINK_FACE_CHANNELS: [&str; 61] = [
    "EyeBlinkLeft", "EyeLookDownLeft", "EyeLookInLeft", "EyeLookOutLeft", "EyeLookUpLeft", "EyeSquintLeft",
    "EyeWideLeft", "EyeBlinkRight", "EyeLookDownRight", "EyeLookInRight", "EyeLookOutRight", "EyeLookUpRight",
    "EyeSquintRight", "EyeWideRight", "JawForward", "JawRight", "JawLeft", "JawOpen", "MouthClose", "MouthFunnel",
    "MouthPucker", "MouthRight", "MouthLeft", "MouthSmileLeft", "MouthSmileRight", "MouthFrownLeft",
    "MouthFrownRight", "MouthDimpleLeft", "MouthDimpleRight", "MouthStretchLeft", "MouthStretchRight",
    "MouthRollLower", "MouthRollUpper", "MouthShrugLower", "MouthShrugUpper", "MouthPressLeft", "MouthPressRight",
    "MouthLowerDownLeft", "MouthLowerDownRight", "MouthUpperUpLeft", "MouthUpperUpRight", "BrowDownLeft",
    "BrowDownRight", "BrowInnerUp", "BrowOuterUpLeft", "BrowOuterUpRight", "CheekPuff", "CheekSquintLeft",
    "CheekSquintRight", "NoseSneerLeft", "NoseSneerRight", "TongueOut", "HeadYaw", "HeadPitch", "HeadRoll",
    "LeftEyeYaw", "LeftEyePitch", "LeftEyeRoll", "RightEyeYaw", "RightEyePitch", "RightEyeRoll",
];

/// Number of blend shape columns (the rest are rotations).
const BLEND_SHAPES: usize = 52;

/// `HH:MM:SS:FF.fff` for `seconds` from 00:00:00, frames at 60 per second.
pub fn timecode(seconds: f64) -> String {
    let whole = seconds.max(0.0).floor();
    let total = whole as u64;
    let (h, m, s) = (total / 3600, (total / 60) % 60, total % 60);
    let frames = (seconds - whole) * 60.0;
    format!("{h:02}:{m:02}:{s:02}:{frames:06.3}")
}

/// For every Live Link Face channel, the rig targets (indices into `frames.target_names`) that
/// carry it: its own name in any ARKit spelling, or both halves of a split shape.
fn channel_targets(frames: &FaceFrames) -> Vec<Vec<usize>> {
    let find = |name: &str| frames.target_names.iter().position(|n| n == name);
    LIVE_LINK_FACE_CHANNELS[..BLEND_SHAPES]
        .iter()
        .map(|channel| {
            let mut canonical = channel.to_string();
            canonical[..1].make_ascii_lowercase();
            for spelling in ArkitSpelling::ALL {
                if let Some(i) = find(&spelling.spell(&canonical)) {
                    return vec![i];
                }
                let halves: Vec<usize> = ["Left", "Right"]
                    .iter()
                    .filter_map(|side| find(&spelling.spell(&format!("{canonical}{side}"))))
                    .collect();
                if halves.len() == 2 && !canonical.ends_with("Left") && !canonical.ends_with("Right") {
                    return halves;
                }
            }
            Vec::new()
        })
        .collect()
}

/// The frames as Live Link Face CSV. Fails for a rig with no ARKit targets (the format has no
/// columns for other names).
pub fn live_link_face_csv(frames: &FaceFrames) -> Result<String, ExportError> {
    let columns = channel_targets(frames);
    let found = columns.iter().filter(|c| !c.is_empty()).count();
    if found == 0 {
        return Err(ExportError::Unsupported(
            "Live Link Face CSV holds ARKit weights, and this character has no ARKit-named targets; bake a .glb instead".into(),
        ));
    }
    let mut out = String::with_capacity(64 + frames.times.len() * (16 + 13 * LIVE_LINK_FACE_CHANNELS.len()));
    out.push_str("Timecode,BlendShapeCount");
    for name in LIVE_LINK_FACE_CHANNELS {
        out.push(',');
        out.push_str(name);
    }
    out.push('\n');
    for (k, &t) in frames.times.iter().enumerate() {
        let weights = frames.frame(k);
        let _ = write!(out, "{},{}", timecode(t as f64), LIVE_LINK_FACE_CHANNELS.len());
        for targets in &columns {
            let value = targets.iter().map(|&i| weights[i]).fold(0.0f32, f32::max);
            let _ = write!(out, ",{value:.10}");
        }
        let eyes = frames.gaze.get(k).copied().unwrap_or_default();
        // HeadYaw, HeadPitch, HeadRoll, then each eye's yaw, pitch, roll
        let rotations = [0.0, 0.0, 0.0, eyes.left[0], eyes.left[1], 0.0, eyes.right[0], eyes.right[1], 0.0];
        for value in rotations {
            let _ = write!(out, ",{value:.10}");
        }
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timecodes_count_sixtieths() {
        assert_eq!(timecode(0.0), "00:00:00:00.000");
        assert_eq!(timecode(1.5), "00:00:01:30.000");
        assert_eq!(timecode(3725.25), "01:02:05:15.000");
        assert_eq!(timecode(1.0 / 30.0), "00:00:00:02.000");
    }
}
