//! The per-frame form of a [`FaceRig`]: dense target indices, sparse pose deltas, and an
//! allocation-free evaluation of a [`FacePose`].

use std::collections::HashMap;
use std::ops::Range;

use crate::face::{Expression, FacePose, FaceRegion, MouthShape};

use super::{FaceRig, TargetPose};

/// One region's share of the blend: its neutral values and each pose's offset from them.
#[derive(Clone, Debug, Default)]
struct RegionBlend {
    /// `(target, N)` for every target this region touches.
    neutral: Vec<(u32, f32)>,
    /// `(target, B_i - N)` for every pose of the region, pose after pose.
    deltas: Vec<(u32, f32)>,
    /// Slice of `deltas` for each expression (the neutral one is empty).
    expressions: [Range<usize>; Expression::COUNT],
    /// Slice of `deltas` for each speech shape (mouth only).
    shapes: [Range<usize>; MouthShape::COUNT],
}

/// A [`FaceRig`] compiled against a character's target list.
///
/// Target indices are positions in [`CompiledRig::target_names`], the character's distinct
/// target names in first-seen order.
#[derive(Clone, Debug, Default)]
pub struct CompiledRig {
    names: Vec<String>,
    index: HashMap<String, u32>,
    regions: [RegionBlend; FaceRegion::COUNT],
    /// Targets used by at least one region, with the bit set of regions using them.
    used: Vec<(u32, u8)>,
}

/// Reusable buffers for [`CompiledRig::evaluate`]: make one per character, keep it.
#[derive(Clone, Debug, Default)]
pub struct EvalScratch {
    region_values: Vec<f32>,
}

impl CompiledRig {
    /// Compiles `rig` for a character whose distinct target names are `names`. Poses naming
    /// targets the character lacks simply skip them (the [`RigReport`](super::RigReport) lists them).
    pub fn compile<S: AsRef<str>>(rig: &FaceRig, names: &[S]) -> CompiledRig {
        let mut compiled = CompiledRig::default();
        for name in names {
            let name = name.as_ref();
            if !compiled.index.contains_key(name) {
                compiled.index.insert(name.to_string(), compiled.names.len() as u32);
                compiled.names.push(name.to_string());
            }
        }
        let mut masks = vec![0u8; compiled.names.len()];
        for region in FaceRegion::ALL {
            let r = region.index();
            let poses = &rig.regions[r];
            let neutral_pose = &poses[Expression::Neutral.index()];
            // The region touches every target any of its poses names.
            let mut touched: Vec<u32> = poses
                .iter()
                .chain(if region == FaceRegion::Mouth { rig.mouth_shapes.iter() } else { [].iter() })
                .flat_map(|p| p.keys())
                .filter_map(|n| compiled.index.get(n).copied())
                .collect();
            touched.sort_unstable();
            touched.dedup();
            let neutral_of = |t: u32| neutral_pose.get(&compiled.names[t as usize]).copied().unwrap_or(0.0);
            let blend = &mut compiled.regions[r];
            blend.neutral = touched.iter().map(|&t| (t, neutral_of(t))).collect();
            for &t in &touched {
                masks[t as usize] |= 1 << r;
            }
            let push = |blend: &mut RegionBlend, pose: &TargetPose, index: &HashMap<String, u32>| {
                let start = blend.deltas.len();
                for (name, &weight) in pose {
                    if let Some(&t) = index.get(name) {
                        let delta = weight - neutral_pose.get(name).copied().unwrap_or(0.0);
                        if delta != 0.0 {
                            blend.deltas.push((t, delta));
                        }
                    }
                }
                start..blend.deltas.len()
            };
            for e in Expression::ALL.into_iter().skip(1) {
                let range = push(blend, &poses[e.index()], &compiled.index);
                blend.expressions[e.index()] = range;
            }
            if region == FaceRegion::Mouth {
                for s in MouthShape::ALL {
                    let range = push(blend, &rig.mouth_shapes[s.index()], &compiled.index);
                    blend.shapes[s.index()] = range;
                }
            }
        }
        compiled.used = masks
            .iter()
            .enumerate()
            .filter(|(_, m)| **m != 0)
            .map(|(t, &m)| (t as u32, m))
            .collect();
        compiled
    }

    /// The character's distinct target names; output index `i` is `target_names()[i]`.
    pub fn target_names(&self) -> &[String] {
        &self.names
    }

    /// Number of targets (length of the output of [`CompiledRig::evaluate`]).
    pub fn target_count(&self) -> usize {
        self.names.len()
    }

    /// Index of a target by name.
    pub fn target_index(&self, name: &str) -> Option<usize> {
        self.index.get(name).map(|&i| i as usize)
    }

    /// Evaluates `pose` into `out` (resized to [`CompiledRig::target_count`] on first use):
    /// the blend of the module docs, clamped to `[0, 1]`, overrides applied. Targets no region
    /// uses and no override names are exactly `0.0`. Non-finite pose weights count as `0`.
    /// Allocates only when `scratch` or `out` are new or too small.
    pub fn evaluate(&self, pose: &FacePose, scratch: &mut EvalScratch, out: &mut Vec<f32>) {
        let count = self.names.len();
        out.clear();
        out.resize(count, 0.0);
        scratch.region_values.resize(count * FaceRegion::COUNT, 0.0);

        for region in FaceRegion::ALL {
            let r = region.index();
            let blend = &self.regions[r];
            let values = &mut scratch.region_values[r * count..(r + 1) * count];
            for &(t, n) in &blend.neutral {
                values[t as usize] = n;
            }
            let weights = &pose.expressions[r];
            for e in 1..Expression::COUNT {
                accumulate(values, &blend.deltas[blend.expressions[e].clone()], weights[e]);
            }
            if region == FaceRegion::Mouth {
                for s in 0..MouthShape::COUNT {
                    accumulate(values, &blend.deltas[blend.shapes[s].clone()], pose.mouth_shapes[s]);
                }
            }
        }

        for &(t, mask) in &self.used {
            let t = t as usize;
            let mut value = f32::NEG_INFINITY;
            for r in 0..FaceRegion::COUNT {
                if mask & (1 << r) != 0 {
                    value = value.max(scratch.region_values[r * count + t]);
                }
            }
            out[t] = clamp_weight(value);
        }

        for (name, weight) in &pose.overrides {
            if let Some(&t) = self.index.get(name.as_str()) {
                out[t as usize] = clamp_weight(*weight);
            }
        }
    }
}

fn accumulate(values: &mut [f32], deltas: &[(u32, f32)], weight: f32) {
    let weight = sanitize(weight);
    if weight == 0.0 {
        return;
    }
    for &(t, d) in deltas {
        values[t as usize] += weight * d;
    }
}

/// Pose weights live in `[0, 1]`; NaN and infinities (from a broken input) count as zero.
fn sanitize(weight: f32) -> f32 {
    if weight.is_finite() { weight.clamp(0.0, 1.0) } else { 0.0 }
}

/// Clamps a target weight to `[0, 1]`, mapping NaN and `-0.0` to an exact `+0.0` so Bevy's
/// shader skips the target.
fn clamp_weight(value: f32) -> f32 {
    if value.is_nan() { 0.0 } else { value.clamp(0.0, 1.0) + 0.0 }
}
