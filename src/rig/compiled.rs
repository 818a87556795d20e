//! The per-frame form of a [`FaceRig`]: dense target indices, sparse pose deltas, and an
//! allocation-free evaluation of a [`FacePose`] (the combination rules are in the module docs of
//! [`crate::rig`]).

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
    /// `(target, J - N)` of the jaw pose (mouth only).
    jaw: Vec<(u32, f32)>,
    /// `(target, N, B_blink - N)` of the eye's blink pose (eyes only).
    blink: Vec<(u32, f32, f32)>,
    /// Per entry of `neutral`: 1 when speech moves the target (it yields to speech), else 0.
    yields: Vec<f32>,
}

/// A [`FaceRig`] compiled against a character's target list.
///
/// Target indices are positions in [`CompiledRig::target_names`], the character's distinct
/// target names in first-seen order.
#[derive(Clone, Debug, Default)]
pub struct CompiledRig {
    /// Unique per compilation (clones share it, and their target lists).
    id: u64,
    names: Vec<String>,
    index: HashMap<String, u32>,
    regions: [RegionBlend; FaceRegion::COUNT],
    /// Where evaluation starts: one slot per target (a target used by one region holds that
    /// region's neutral value, an unused one 0), then [`FaceRegion::COUNT`] slots per shared
    /// target (each region's own neutral value). Every index in `regions` is a slot.
    init: Vec<f32>,
    /// Targets used by several regions, with the bit set of regions using them (they take the
    /// largest region value): `(target, mask)`, the `k`-th owning slots `names.len() + k * 3 + r`.
    used_shared: Vec<(u32, u8)>,
    /// `(slot, eye, gains)` of every look target the gaze drives (see [`super::GazeTarget`]).
    gaze: Vec<(u32, u8, [f32; 4])>,
}

/// Reusable buffers for [`CompiledRig::evaluate`]: make one per character or per thread, keep
/// it (one scratch serves any rig). It also caches which target each override name resolves
/// to, so names are looked up once, not each frame.
#[derive(Clone, Debug, Default)]
pub struct EvalScratch {
    /// The regions' values, slot by slot (see `CompiledRig::init`).
    values: Vec<f32>,
    speech_values: Vec<f32>,
    overrides: Vec<(String, Option<u32>)>,
    /// The [`CompiledRig`] (its id) the override names were resolved against.
    overrides_rig: u64,
}

impl CompiledRig {
    /// Compiles `rig` for a character whose distinct target names are `names`. Poses naming
    /// targets the character lacks simply skip them (the [`RigReport`](super::RigReport) lists them).
    pub fn compile<S: AsRef<str>>(rig: &FaceRig, names: &[S]) -> CompiledRig {
        static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
        let mut compiled = CompiledRig { id: NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed), ..CompiledRig::default() };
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
            let speech_poses: Vec<&TargetPose> = match region {
                FaceRegion::Mouth => rig.mouth_shapes.iter().chain(std::iter::once(&rig.jaw)).collect(),
                _ => Vec::new(),
            };
            let blink_pose = match region {
                FaceRegion::LeftEye => Some(&rig.blink[0]),
                FaceRegion::RightEye => Some(&rig.blink[1]),
                FaceRegion::Mouth => None,
            };
            let mut touched: Vec<u32> = poses
                .iter()
                .chain(speech_poses.iter().copied())
                .chain(blink_pose)
                .flat_map(|p| p.keys())
                .filter_map(|n| compiled.index.get(n).copied())
                .collect();
            touched.sort_unstable();
            touched.dedup();
            let neutral_of = |t: u32| neutral_pose.get(&compiled.names[t as usize]).copied().unwrap_or(0.0);
            let blend = &mut compiled.regions[r];
            blend.neutral = touched.iter().map(|&t| (t, neutral_of(t))).collect();
            let moved_by_speech = |t: u32| speech_poses.iter().any(|p| p.contains_key(&compiled.names[t as usize]));
            blend.yields = touched.iter().map(|&t| if moved_by_speech(t) { 1.0 } else { 0.0 }).collect();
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
                let range = push(blend, &rig.jaw, &compiled.index);
                blend.jaw = blend.deltas.drain(range).collect();
            }
            if let Some(pose) = blink_pose {
                let range = push(blend, pose, &compiled.index);
                let deltas: Vec<(u32, f32)> = blend.deltas.drain(range).collect();
                blend.blink = deltas.into_iter().map(|(t, d)| (t, neutral_of(t), d)).collect();
            }
        }
        // Slots: a target one region uses is its own slot, so that region's values land in the
        // output directly; a shared target gets one slot per region, merged by the largest.
        let count = compiled.names.len();
        let mut shared_index = vec![u32::MAX; count];
        for (t, &mask) in masks.iter().enumerate() {
            if mask.count_ones() > 1 {
                shared_index[t] = compiled.used_shared.len() as u32;
                compiled.used_shared.push((t as u32, mask));
            }
        }
        let slot = |r: usize, t: u32| match shared_index[t as usize] {
            u32::MAX => t,
            k => (count + k as usize * FaceRegion::COUNT + r) as u32,
        };
        compiled.init = vec![0.0; count + compiled.used_shared.len() * FaceRegion::COUNT];
        for (r, blend) in compiled.regions.iter_mut().enumerate() {
            for entry in blend.neutral.iter_mut() {
                entry.0 = slot(r, entry.0);
                compiled.init[entry.0 as usize] = entry.1;
            }
            for entry in blend.deltas.iter_mut().chain(blend.jaw.iter_mut()) {
                entry.0 = slot(r, entry.0);
            }
            for entry in blend.blink.iter_mut() {
                entry.0 = slot(r, entry.0);
            }
        }
        for look in &rig.gaze {
            if let Some(&t) = compiled.index.get(&look.target) {
                // a look target some region also uses adds to the first such region's value
                let r = masks[t as usize].trailing_zeros().min(FaceRegion::COUNT as u32 - 1) as usize;
                compiled.gaze.push((slot(r, t), look.eye.min(1) as u8, look.gains));
            }
        }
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
    /// the combination of the module docs of [`crate::rig`], clamped to `[0, 1]`, overrides
    /// applied. Targets no region uses and no override names are exactly `0.0`. Non-finite pose
    /// weights count as `0`. Allocates only when `scratch` or `out` are new or too small, or when
    /// an override name is seen for the first time.
    pub fn evaluate(&self, pose: &FacePose, scratch: &mut EvalScratch, out: &mut Vec<f32>) {
        let count = self.names.len();
        // Every region starts at its neutral values, in one copy (the slots are disjoint).
        scratch.values.clear();
        scratch.values.extend_from_slice(&self.init);
        scratch.speech_values.resize(self.init.len(), 0.0);
        let values = &mut scratch.values[..];

        for region in FaceRegion::ALL {
            let r = region.index();
            let blend = &self.regions[r];
            let weights = &pose.expressions[r];
            for e in 1..Expression::COUNT {
                accumulate(values, &blend.deltas[blend.expressions[e].clone()], weights[e]);
            }
            match region {
                FaceRegion::Mouth if sanitize(pose.speech) == 0.0 && sanitize(pose.jaw) == 0.0 => {
                    // No speech strength and no jaw: the expression keeps everything and the shapes
                    // add to it, so they go straight into the region's values (the rule below with
                    // `strength = 0` and no jaw, without its second buffer and pass).
                    for s in 0..MouthShape::COUNT {
                        accumulate(values, &blend.deltas[blend.shapes[s].clone()], pose.mouth_shapes[s]);
                    }
                }
                FaceRegion::Mouth => {
                    let speech = &mut scratch.speech_values;
                    for &(t, _) in &blend.neutral {
                        speech[t as usize] = 0.0;
                    }
                    for s in 0..MouthShape::COUNT {
                        accumulate(speech, &blend.deltas[blend.shapes[s].clone()], pose.mouth_shapes[s]);
                    }
                    let jaw = sanitize(pose.jaw);
                    if jaw > 0.0 {
                        for &(t, d) in &blend.jaw {
                            let slot = &mut speech[t as usize];
                            *slot = slot.max(jaw * d);
                        }
                    }
                    let strength = sanitize(pose.speech);
                    for (&(t, n), &y) in blend.neutral.iter().zip(&blend.yields) {
                        let t = t as usize;
                        values[t] = n + (1.0 - strength * y) * (values[t] - n) + speech[t];
                    }
                }
                FaceRegion::LeftEye | FaceRegion::RightEye => {
                    let blink = sanitize(pose.blink[r]);
                    if blink > 0.0 {
                        for &(t, n, d) in &blend.blink {
                            let slot = &mut values[t as usize];
                            *slot = slot.max(n + blink * d);
                        }
                    }
                }
            }
        }

        let gaze = [pose.gaze.left, pose.gaze.right];
        if !self.gaze.is_empty() && gaze != [[0.0; 2]; 2] {
            let features = gaze.map(|[yaw, pitch]| {
                let (yaw, pitch) = (finite(yaw), finite(pitch));
                [yaw.max(0.0), (-yaw).max(0.0), pitch.max(0.0), (-pitch).max(0.0)]
            });
            for &(slot, eye, gains) in &self.gaze {
                let f = &features[eye as usize];
                values[slot as usize] += gains[0] * f[0] + gains[1] * f[1] + gains[2] * f[2] + gains[3] * f[3];
            }
        }

        // A target of one region is its slot; an unused one stays at its 0.
        out.resize(count, 0.0);
        // one pass over two slices of the same length, which the compiler vectorises
        for (o, &v) in out.iter_mut().zip(&values[..count]) {
            *o = clamp_weight(v);
        }
        for (k, &(t, mask)) in self.used_shared.iter().enumerate() {
            let slots = &values[count + k * FaceRegion::COUNT..count + (k + 1) * FaceRegion::COUNT];
            let mut value = f32::NEG_INFINITY;
            for (r, &v) in slots.iter().enumerate() {
                if mask & (1 << r) != 0 {
                    value = value.max(v);
                }
            }
            out[t as usize] = clamp_weight(value);
        }

        if scratch.overrides_rig != self.id {
            // resolved against another rig (a scratch shared by the characters of a thread)
            scratch.overrides.clear();
            scratch.overrides_rig = self.id;
        }
        if scratch.overrides.len() > pose.overrides.len() {
            scratch.overrides.truncate(pose.overrides.len());
        }
        for (i, (name, weight)) in pose.overrides.iter().enumerate() {
            if i == scratch.overrides.len() {
                scratch.overrides.push((String::new(), None));
            }
            let cached = &mut scratch.overrides[i];
            if cached.0 != *name {
                cached.0.clone_from(name);
                cached.1 = self.index.get(name.as_str()).copied();
            }
            if let Some(t) = cached.1 {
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

/// An angle from a broken input (NaN, infinite) counts as straight ahead.
fn finite(angle: f32) -> f32 {
    if angle.is_finite() { angle } else { 0.0 }
}

/// Pose weights live in `[0, 1]`; NaN and infinities (from a broken input) count as zero.
fn sanitize(weight: f32) -> f32 {
    if weight.is_finite() { weight.clamp(0.0, 1.0) } else { 0.0 }
}

/// Clamps a target weight to `[0, 1]`, mapping NaN and `-0.0` to an exact `+0.0` so Bevy's
/// shader skips the target.
#[expect(clippy::manual_clamp, reason = "f32::clamp keeps a NaN, which must become 0")]
fn clamp_weight(value: f32) -> f32 {
    // `max` returns the other operand for NaN, so NaN becomes 0 without a branch; `+ 0.0` turns
    // a `-0.0` into `+0.0`
    value.max(0.0).min(1.0) + 0.0
}
