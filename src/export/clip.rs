//! A cutscene as a Bevy `AnimationClip`, built at run time, for games that prefer Bevy's
//! animation graph to a [`CutscenePlayer`](crate::cutscene::CutscenePlayer): one
//! `WeightsCurve` per morph node, keyed at the frames of [`FaceFrames`].
//!
//! The clip drives `MorphWeights` directly, so play it on a character *without*
//! [`FaceCharacter`](crate::runtime::FaceCharacter): the face runtime writes its own pose after
//! Bevy's animation systems and would overwrite the clip.

use bevy::animation::animation_curves::WeightsCurve;
use bevy::animation::gltf_curves::WideLinearKeyframeCurve;
use bevy::animation::{AnimationClip, AnimationTargetId};

use super::{ExportError, FaceFrames};

/// Builds the clip: `targets[i]` names the animation target of `frames.nodes[i]` (the node
/// entity then needs that `AnimationTargetId` and `AnimatedBy` its `AnimationPlayer`).
pub fn animation_clip(frames: &FaceFrames, targets: &[AnimationTargetId]) -> Result<AnimationClip, ExportError> {
    if targets.len() != frames.nodes.len() {
        return Err(ExportError::Unsupported(format!(
            "{} animation targets for {} morph nodes; give one target per node",
            targets.len(),
            frames.nodes.len()
        )));
    }
    let mut clip = AnimationClip::default();
    for (node, target) in frames.nodes.iter().zip(targets) {
        let curve = WideLinearKeyframeCurve::new(frames.times.iter().copied(), node.weights.iter().copied())
            .map_err(|e| ExportError::Unsupported(format!("cannot build a weights curve: {e}")))?;
        clip.add_curve_to_target(*target, WeightsCurve(curve));
    }
    clip.set_duration(frames.times.last().copied().unwrap_or(0.0));
    Ok(clip)
}
