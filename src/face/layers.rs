//! Layers: how several sources of one face (user code, a cutscene, lip-sync, sketch input,
//! blinks) compose into the one [`FacePose`] the rig shows, whatever order their systems run in.
//!
//! Each source writes its own [`LayerPose`]: the values it wants and, per channel group, how
//! strongly it wants them ([`LayerWeights`]). [`compose`] starts from the base pose (the
//! `FacePose` user code writes) and lays the layers over it bottom to top, in the order given
//! (the Bevy layer's order, with the components, is `runtime::layers::LAYER_ORDER`):
//!
//! - **expressions**, per region: `E = E_below + w (E_layer - E_below)`, so a layer of weight 1
//!   replaces what is below it in that region, 0 leaves it, and a sketch over one eye leaves the
//!   other eye to the cutscene;
//! - **speech** (mouth shapes, jaw, speech strength): the same, with the layer's `speech` weight;
//! - **blink**, per eye: the largest of every layer's `blink * w` (a blink from any source
//!   closes the eye);
//! - **gaze** (both eyes' look angles): the same, with the layer's `gaze` weight;
//! - **overrides**: a layer's named overrides replace those of the same name below it.
//!
//! The order only matters between layers that claim the same channel with nonzero weight.

use serde::{Deserialize, Serialize};

#[cfg(feature = "bevy")]
use bevy::prelude::*;

use super::{FacePose, FaceRegion, MouthShape};

/// How strongly one layer claims each group of channels (`0..1`; 0 = not at all).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub struct LayerWeights {
    /// Per region ([`FaceRegion::index`]): how far this layer's expression weights replace the
    /// ones below.
    pub expressions: [f32; FaceRegion::COUNT],
    /// How far this layer's mouth shapes, jaw and speech strength replace the ones below.
    pub speech: f32,
    /// Scales this layer's blinks (blinks combine by taking the largest).
    pub blink: f32,
    /// How far this layer's gaze replaces the one below.
    #[serde(default)]
    pub gaze: f32,
}

impl LayerWeights {
    /// Claims nothing.
    pub const NONE: LayerWeights = LayerWeights { expressions: [0.0; FaceRegion::COUNT], speech: 0.0, blink: 0.0, gaze: 0.0 };
    /// Claims every channel fully.
    pub const ALL: LayerWeights = LayerWeights { expressions: [1.0; FaceRegion::COUNT], speech: 1.0, blink: 1.0, gaze: 1.0 };
    /// Claims only the gaze (a gaze source: look-at, idle eyes).
    pub const GAZE: LayerWeights = LayerWeights { gaze: 1.0, ..LayerWeights::NONE };
    /// Claims only the speech channels (a lip-sync source).
    pub const SPEECH: LayerWeights = LayerWeights { speech: 1.0, ..LayerWeights::NONE };
    /// Claims only the blinks (a blink source).
    pub const BLINK: LayerWeights = LayerWeights { blink: 1.0, ..LayerWeights::NONE };
}

impl Default for LayerWeights {
    fn default() -> Self {
        LayerWeights::NONE
    }
}

/// One source's contribution: the values it wants and how strongly.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub struct LayerPose {
    /// The values (channels the weights leave at 0 are ignored).
    pub pose: FacePose,
    /// How strongly each group of channels is claimed.
    pub weights: LayerWeights,
}

impl LayerPose {
    /// A layer claiming `weights` with neutral values.
    pub const fn claiming(weights: LayerWeights) -> LayerPose {
        LayerPose { pose: FacePose::NEUTRAL, weights }
    }

    /// Claims one region's expressions fully and sets them to `row`.
    pub fn set_region(&mut self, region: FaceRegion, row: [f32; super::Expression::COUNT]) {
        self.pose.expressions[region.index()] = row;
        self.weights.expressions[region.index()] = 1.0;
    }

    /// Stops claiming one region's expressions.
    pub fn clear_region(&mut self, region: FaceRegion) {
        self.weights.expressions[region.index()] = 0.0;
    }
}

fn lerp(a: f32, b: f32, w: f32) -> f32 {
    // `(1 - w) a + w b` gives exactly `a` at 0 and exactly `b` at 1.
    (1.0 - w) * a + w * b
}

/// A weight in `0..1`; NaN and infinities (from a broken source) count as 0.
fn weight(w: f32) -> f32 {
    if w.is_finite() { w.clamp(0.0, 1.0) } else { 0.0 }
}

/// Composes `base` and `layers` (bottom to top) into `out`, by the rules of
/// the module docs. Reuses `out`'s override storage: allocation-free once the override names are
/// known.
pub fn compose<'a>(base: &FacePose, layers: impl IntoIterator<Item = &'a LayerPose>, out: &mut FacePose) {
    out.copy_from(base);
    for layer in layers {
        let w = &layer.weights;
        let pose = &layer.pose;
        for r in 0..FaceRegion::COUNT {
            let wr = weight(w.expressions[r]);
            if wr > 0.0 {
                for (o, v) in out.expressions[r].iter_mut().zip(&pose.expressions[r]) {
                    *o = lerp(*o, *v, wr);
                }
            }
        }
        let ws = weight(w.speech);
        if ws > 0.0 {
            for s in 0..MouthShape::COUNT {
                out.mouth_shapes[s] = lerp(out.mouth_shapes[s], pose.mouth_shapes[s], ws);
            }
            out.jaw = lerp(out.jaw, pose.jaw, ws);
            out.speech = lerp(out.speech, pose.speech, ws);
        }
        let wb = weight(w.blink);
        for e in 0..2 {
            out.blink[e] = out.blink[e].max(pose.blink[e] * wb);
        }
        let wg = weight(w.gaze);
        if wg > 0.0 {
            for (o, v) in out.gaze.left.iter_mut().chain(out.gaze.right.iter_mut()).zip(pose.gaze.left.iter().chain(&pose.gaze.right)) {
                *o = lerp(*o, *v, wg);
            }
        }
        for (name, value) in &pose.overrides {
            match out.overrides.iter_mut().find(|(n, _)| n == name) {
                Some(slot) => slot.1 = *value,
                None => out.overrides.push((name.clone(), *value)),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::Expression;

    #[test]
    fn layers_replace_by_their_weight_in_order() {
        let base = FacePose::uniform(Expression::Sad);
        let mut cutscene = LayerPose::claiming(LayerWeights::ALL);
        cutscene.pose = FacePose::uniform(Expression::Happy);
        cutscene.pose.blink = [0.2, 0.2];
        let mut sketch = LayerPose::default();
        sketch.set_region(FaceRegion::LeftEye, FacePose::uniform(Expression::Angry).expressions[0]);
        let mut lipsync = LayerPose::claiming(LayerWeights::SPEECH);
        lipsync.pose.set_mouth_shape(MouthShape::D);
        lipsync.pose.jaw = 0.8;
        lipsync.pose.speech = 1.0;
        let mut blinks = LayerPose::claiming(LayerWeights::BLINK);
        blinks.pose.blink = [1.0, 0.0];
        let mut out = FacePose::NEUTRAL;
        compose(&base, [&cutscene, &lipsync, &sketch, &blinks], &mut out);
        // the sketch owns the left eye, the cutscene the rest of the expressions
        assert_eq!(out.dominant_expression(FaceRegion::LeftEye), Expression::Angry);
        assert_eq!(out.dominant_expression(FaceRegion::RightEye), Expression::Happy);
        assert_eq!(out.dominant_expression(FaceRegion::Mouth), Expression::Happy);
        assert_eq!(out.expression_weight(FaceRegion::Mouth, Expression::Sad), 0.0);
        // lip-sync owns the speech channels
        assert_eq!((out.mouth_shapes[MouthShape::D.index()], out.jaw, out.speech), (1.0, 0.8, 1.0));
        // blinks: the largest of every source
        assert_eq!(out.blink, [1.0, 0.2]);
        // the same layers in any system order give the same face: compose alone fixes the order
        let mut again = FacePose::NEUTRAL;
        compose(&base, [&cutscene, &lipsync, &sketch, &blinks], &mut again);
        assert_eq!(again, out);
    }

    #[test]
    fn partial_weights_mix_and_broken_weights_count_as_zero() {
        let base = FacePose::uniform(Expression::Neutral);
        let mut layer = LayerPose { pose: FacePose::uniform(Expression::Happy), ..LayerPose::default() };
        layer.weights.expressions = [0.25, f32::NAN, 7.0];
        layer.pose.set_override("jawLeft", 0.5);
        let mut out = FacePose::NEUTRAL;
        out.set_override("old", 1.0);
        compose(&base, [&layer], &mut out);
        assert_eq!(out.expression_weight(FaceRegion::LeftEye, Expression::Happy), 0.25);
        assert_eq!(out.expression_weight(FaceRegion::RightEye, Expression::Happy), 0.0);
        assert_eq!(out.expression_weight(FaceRegion::Mouth, Expression::Happy), 1.0);
        // overrides: the base's (none) then the layer's; the stale "old" is gone
        assert_eq!(out.overrides, vec![("jawLeft".to_string(), 0.5)]);
        // a layer with zero weights changes nothing
        let mut none = FacePose::NEUTRAL;
        compose(&FacePose::uniform(Expression::Sad), [&LayerPose::claiming(LayerWeights::NONE)], &mut none);
        assert_eq!(none, FacePose::uniform(Expression::Sad));
    }
}
