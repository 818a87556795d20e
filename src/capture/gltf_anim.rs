//! Reader for the morph-target-weight animations of any glTF/GLB file.
//!
//! Every animation channel whose target path is `weights` becomes a [`MorphAnimation`]: the node's
//! mesh's target names (from `mesh.extras.targetNames`, the common exporter convention, else
//! `target<k>`), the key times and values, and the interpolation (`LINEAR`, `STEP`, or
//! `CUBICSPLINE` with its tangents). [`MorphAnimation::sample`] evaluates it at any time as glTF
//! specifies, and [`MorphAnimation::to_capture`] samples it at an animation rate, so glTF
//! animations feed the same analyses as facial capture.

use std::path::Path;

use gltf::accessor::{DataType, Dimensions};
use gltf::animation::{Interpolation, Property, util::ReadOutputs};

use super::{CaptureError, WeightCapture};

/// How a morph animation interpolates between its keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MorphInterpolation {
    /// Linear between keys.
    Linear,
    /// Holds each key until the next.
    Step,
    /// Cubic Hermite with per-key in/out tangents.
    CubicSpline,
}

/// One morph-weight animation channel.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphAnimation {
    /// Animation name (or `animation<k>`).
    pub animation: String,
    /// Animated node's name (or `node<k>`).
    pub node: String,
    /// Morph target names of the node's mesh.
    pub target_names: Vec<String>,
    /// Key times, seconds, increasing.
    pub times: Vec<f32>,
    /// Key values, key-major: `targets` values per key; for cubic splines each key holds
    /// in-tangents, values and out-tangents (3 × `targets`), as stored in glTF.
    pub values: Vec<f32>,
    /// Interpolation.
    pub interpolation: MorphInterpolation,
}

impl MorphAnimation {
    /// Number of morph targets.
    pub fn target_count(&self) -> usize {
        self.target_names.len()
    }

    /// Duration from the first to the last key, seconds.
    pub fn duration(&self) -> f32 {
        match (self.times.first(), self.times.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    fn key(&self, k: usize, part: usize) -> &[f32] {
        let n = self.target_count();
        let stride = if self.interpolation == MorphInterpolation::CubicSpline { 3 * n } else { n };
        let offset = if self.interpolation == MorphInterpolation::CubicSpline { part * n } else { 0 };
        &self.values[k * stride + offset..k * stride + offset + n]
    }

    /// Weights at time `t` (clamped to the key range) into `out` (length = target count).
    pub fn sample(&self, t: f32, out: &mut [f32]) {
        let keys = self.times.len();
        if keys == 0 {
            out.iter_mut().for_each(|w| *w = 0.0);
            return;
        }
        let value_part = 1; // the value inside a cubic-spline key triple
        if t <= self.times[0] || keys == 1 {
            out.copy_from_slice(self.key(0, value_part));
            return;
        }
        if t >= self.times[keys - 1] {
            out.copy_from_slice(self.key(keys - 1, value_part));
            return;
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let dt = t1 - t0;
        let s = (t - t0) / dt;
        match self.interpolation {
            MorphInterpolation::Step => out.copy_from_slice(self.key(k, value_part)),
            MorphInterpolation::Linear => {
                let (a, b) = (self.key(k, 0), self.key(k + 1, 0));
                for (o, (x, y)) in out.iter_mut().zip(a.iter().zip(b)) {
                    *o = x + s * (y - x);
                }
            }
            MorphInterpolation::CubicSpline => {
                let (p0, m0) = (self.key(k, 1), self.key(k, 2));
                let (p1, m1) = (self.key(k + 1, 1), self.key(k + 1, 0));
                let (s2, s3) = (s * s, s * s * s);
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                for i in 0..out.len() {
                    out[i] = h00 * p0[i] + h10 * dt * m0[i] + h01 * p1[i] + h11 * dt * m1[i];
                }
            }
        }
    }

    /// Samples the animation at `frame_rate` from its first to its last key (all frames valid).
    pub fn to_capture(&self, frame_rate: f64) -> Result<WeightCapture, CaptureError> {
        if !(frame_rate.is_finite() && frame_rate > 0.0) {
            return Err(CaptureError::Invalid(format!("frame rate {frame_rate} must be positive")));
        }
        let frames = (self.duration() as f64 * frame_rate + 1e-6).floor() as usize + 1;
        let n = self.target_count();
        let start = self.times.first().copied().unwrap_or(0.0);
        let mut weights = vec![0.0; frames * n];
        for i in 0..frames {
            let t = start + (i as f64 / frame_rate) as f32;
            self.sample(t, &mut weights[i * n..(i + 1) * n]);
        }
        Ok(WeightCapture {
            channel_names: self.target_names.clone(),
            times: (0..frames).map(|i| i as f64 / frame_rate).collect(),
            weights,
            valid: vec![true; frames],
        })
    }
}

/// Reads every morph-weight animation channel of a glTF or GLB file (external buffers are
/// found next to it).
pub fn read_gltf_morph_animations(path: &Path) -> Result<Vec<MorphAnimation>, CaptureError> {
    let bytes = std::fs::read(path)
        .map_err(|e| CaptureError::Gltf { path: path.to_path_buf(), reason: format!("cannot read: {e}") })?;
    let (document, buffers) = import(&bytes, path.parent(), path)?;
    morph_animations(&document, &buffers, path)
}

/// Reads the morph-weight animations of glTF/GLB bytes (`path` only names them in errors).
pub fn parse_gltf_morph_animations(bytes: &[u8], path: &Path) -> Result<Vec<MorphAnimation>, CaptureError> {
    let (document, buffers) = import(bytes, None, path)?;
    morph_animations(&document, &buffers, path)
}

/// Parses the document and loads its buffers (not its images: animations need none), from
/// bytes read once, with every `gltf` panic the fuzz targets found turned into a typed error.
/// `base` is the folder of external buffer files, if any. Shared with [`crate::export`].
pub(crate) fn import(
    bytes: &[u8],
    base: Option<&Path>,
    path: &Path,
) -> Result<(gltf::Document, Vec<gltf::buffer::Data>), CaptureError> {
    reject_what_gltf_panics_on(bytes, path)?;
    guarded(path, || {
        let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes)?;
        let buffers = gltf::import_buffers(&document, base, blob)?;
        Ok((document, buffers))
    })
}

/// Rejects what `gltf` 1.4 would panic on: a mesh whose vertex attributes or morph targets name an
/// accessor the file lacks (its validator indexes them unchecked), and unknown animation paths or
/// interpolations. Found by the `gltf_and_capture` fuzz target; an app built with
/// `panic = "abort"` could not even catch those panics.
fn reject_what_gltf_panics_on(bytes: &[u8], path: &Path) -> Result<(), CaptureError> {
    use serde_json::Value;
    let failed = |reason: String| CaptureError::Gltf { path: path.to_path_buf(), reason };
    // Anything that is not glTF JSON is left to `gltf`, whose errors for it are typed.
    let Ok(json) = crate::rig::inspect::json_chunk(bytes) else { return Ok(()) };
    let Ok(root) = serde_json::from_slice::<Value>(json) else { return Ok(()) };
    let accessors = root.get("accessors").and_then(Value::as_array).map_or(0, Vec::len);
    let meshes = root.get("meshes").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    for (m, mesh) in meshes.iter().enumerate() {
        let primitives = mesh.get("primitives").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
        for (p, primitive) in primitives.iter().enumerate() {
            let targets = primitive.get("targets").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
            for semantics in primitive.get("attributes").into_iter().chain(targets) {
                for (name, index) in semantics.as_object().into_iter().flatten() {
                    if let Some(index) = index.as_u64()
                        && index as usize >= accessors
                    {
                        return Err(failed(format!(
                            "mesh {m} primitive {p}: attribute {name} names accessor {index}, but the file has \
                             {accessors} accessors; re-export the file or check it with the Khronos glTF validator"
                        )));
                    }
                }
            }
        }
    }
    // `gltf` keeps an unknown animation path or interpolation as `Checked::Invalid` and panics
    // when asked for it (found by the fuzz target too).
    let animations = root.get("animations").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    let nodes = root.get("nodes").and_then(Value::as_array).map_or(0, Vec::len);
    for (a, animation) in animations.iter().enumerate() {
        let channels = animation.get("channels").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
        for (c, channel) in channels.iter().enumerate() {
            let path_name = channel.get("target").and_then(|t| t.get("path"));
            if let Some(name) = path_name
                && !matches!(name.as_str(), Some("translation" | "rotation" | "scale" | "weights"))
            {
                return Err(failed(format!(
                    "animation {a} channel {c}: target path {name} is not translation, rotation, scale or weights; \
                     re-export the file"
                )));
            }
            // A channel aiming at a node the file lacks makes `gltf` unwrap `None` (found by the
            // fuzz target after `decompress` joined it; the panic escaped the reader).
            if let Some(node) = channel.get("target").and_then(|t| t.get("node")).and_then(Value::as_u64)
                && node as usize >= nodes
            {
                return Err(failed(format!(
                    "animation {a} channel {c} animates node {node}, but the file has {nodes} nodes; re-export the file"
                )));
            }
        }
        let samplers = animation.get("samplers").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
        for (k, sampler) in samplers.iter().enumerate() {
            if let Some(name) = sampler.get("interpolation")
                && !matches!(name.as_str(), Some("LINEAR" | "STEP" | "CUBICSPLINE"))
            {
                return Err(failed(format!(
                    "animation {a} sampler {k}: interpolation {name} is not LINEAR, STEP or CUBICSPLINE; re-export the file"
                )));
            }
        }
    }
    Ok(())
}

/// Runs `gltf` code, turning its errors and its panics into [`CaptureError::Gltf`]: the backstop
/// for `gltf` panics that [`reject_what_gltf_panics_on`] does not foresee (the fuzz target still
/// meets some inside `Gltf::from_slice`).
fn guarded<T>(path: &Path, run: impl FnOnce() -> gltf::Result<T>) -> Result<T, CaptureError> {
    let failed = |reason: String| CaptureError::Gltf { path: path.to_path_buf(), reason };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)) {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(e)) => Err(failed(format!("cannot load glTF: {e}"))),
        Err(panic) => {
            let detail = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("no detail");
            Err(failed(format!(
                "the glTF is malformed (the glTF reader stopped: {detail}); \
                 re-export the file or check it with the Khronos glTF validator"
            )))
        }
    }
}

fn morph_animations(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    path: &Path,
) -> Result<Vec<MorphAnimation>, CaptureError> {
    let err = |reason: String| CaptureError::Gltf { path: path.to_path_buf(), reason };
    let mut out = Vec::new();
    for animation in document.animations() {
        let animation_name =
            animation.name().map(str::to_string).unwrap_or_else(|| format!("animation{}", animation.index()));
        for channel in animation.channels() {
            let target = channel.target();
            if target.property() != Property::MorphTargetWeights {
                continue;
            }
            let node = target.node();
            let node_name = node.name().map(str::to_string).unwrap_or_else(|| format!("node{}", node.index()));
            let mesh = node.mesh().ok_or_else(|| {
                err(format!("animation `{animation_name}` animates the weights of node `{node_name}`, which has no mesh"))
            })?;
            let targets = mesh.primitives().map(|p| p.morph_targets().len()).max().unwrap_or(0);
            if targets == 0 {
                return Err(err(format!("mesh of node `{node_name}` has no morph targets")));
            }
            let reader = channel.reader(|b| Some(&buffers[b.index()].0[..]));
            let times: Vec<f32> = reader
                .read_inputs()
                .ok_or_else(|| err(format!("animation `{animation_name}`: key times are unreadable")))?
                .collect();
            // `gltf` 1.4 reaches `unreachable!()` for weights stored as u32 (or any type but
            // the five the spec allows): found by the `gltf_and_capture` fuzz target.
            let output = channel.sampler().output();
            if !matches!(
                output.data_type(),
                DataType::I8 | DataType::U8 | DataType::I16 | DataType::U16 | DataType::F32
            ) || output.dimensions() != Dimensions::Scalar
            {
                return Err(err(format!(
                    "animation `{animation_name}`: morph weights must be scalar float, byte or short values, \
                     found {:?} {:?}; re-export the file",
                    output.dimensions(),
                    output.data_type()
                )));
            }
            let values: Vec<f32> = match reader.read_outputs() {
                Some(ReadOutputs::MorphTargetWeights(w)) => w.into_f32().collect(),
                _ => return Err(err(format!("animation `{animation_name}`: weights are unreadable"))),
            };
            let interpolation = match channel.sampler().interpolation() {
                Interpolation::Linear => MorphInterpolation::Linear,
                Interpolation::Step => MorphInterpolation::Step,
                Interpolation::CubicSpline => MorphInterpolation::CubicSpline,
            };
            let per_key = if interpolation == MorphInterpolation::CubicSpline { 3 * targets } else { targets };
            if values.len() != times.len() * per_key {
                return Err(err(format!(
                    "animation `{animation_name}`: {} weights for {} keys of {targets} targets",
                    values.len(),
                    times.len()
                )));
            }
            if let Some(k) = times.windows(2).position(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater)) {
                return Err(err(format!("animation `{animation_name}`: key time {} does not increase", k + 1)));
            }
            if let Some(v) = times.iter().chain(&values).find(|v| !v.is_finite()) {
                return Err(err(format!("animation `{animation_name}`: value {v} is not finite")));
            }
            out.push(MorphAnimation {
                animation: animation_name.clone(),
                node: node_name,
                target_names: target_names(&mesh, targets),
                times,
                values,
                interpolation,
            });
        }
    }
    Ok(out)
}

/// Target names from `mesh.extras.targetNames` (the common exporter convention), else
/// `target_<k>`, the same fallback as [`crate::rig::inspect_gltf`] and the runtime binding.
pub(crate) fn target_names(mesh: &gltf::Mesh, count: usize) -> Vec<String> {
    let from_extras = mesh.extras().as_ref().and_then(|raw| {
        let value: serde_json::Value = serde_json::from_str(raw.get()).ok()?;
        let names = value.get("targetNames")?.as_array()?;
        Some(names.iter().map(|n| n.as_str().unwrap_or_default().to_string()).collect::<Vec<_>>())
    });
    match from_extras {
        Some(names) if names.len() == count => names,
        _ => (0..count).map(|k| format!("target_{k}")).collect(),
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn an_unknown_animation_path_is_an_error_not_a_panic() {
        let json = br#"{"asset":{"version":"2.0"},"animations":[{"channels":[{"sampler":0,"target":{"node":0,"path":"we1ghts"}}],"samplers":[{"input":0,"output":0}]}]}"#;
        match parse_gltf_morph_animations(json, Path::new("broken.gltf")) {
            Err(CaptureError::Gltf { reason, .. }) => assert!(reason.contains("we1ghts"), "{reason}"),
            other => panic!("expected a glTF error, got {other:?}"),
        }
    }

    #[test]
    fn a_channel_animating_a_missing_node_is_an_error_not_a_panic() {
        // Found by the fuzzer (gltf_and_capture, reduced): a weights channel on node 5 of one.
        let json = br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":16,"uri":"data:application/octet-stream;base64,AAAAAAAAgD8AAAAAAACAPw=="}],
            "bufferViews":[{"buffer":0,"byteLength":8},{"buffer":0,"byteOffset":8,"byteLength":8}],
            "accessors":[{"bufferView":0,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[1]},
                         {"bufferView":1,"componentType":5126,"count":2,"type":"SCALAR"}],
            "nodes":[{}],"animations":[{"channels":[{"sampler":0,"target":{"node":5,"path":"weights"}}],"samplers":[{"input":0,"output":1}]}]}"#;
        match parse_gltf_morph_animations(json, Path::new("broken.gltf")) {
            Err(CaptureError::Gltf { reason, .. }) => assert!(reason.contains("node 5"), "{reason}"),
            other => panic!("expected a glTF error, got {other:?}"),
        }
    }

    #[test]
    fn a_mesh_naming_a_missing_accessor_is_an_error_not_a_panic() {
        // Found by the fuzzer: the mesh's POSITION points at accessor 0, and there is none.
        let json = br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#;
        match parse_gltf_morph_animations(json, Path::new("broken.gltf")) {
            Err(CaptureError::Gltf { reason, .. }) => assert!(reason.contains("names accessor 0"), "{reason}"),
            other => panic!("expected a glTF error, got {other:?}"),
        }
    }

    use super::*;

    fn base64(bytes: &[u8]) -> String {
        const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut s = String::new();
        for chunk in bytes.chunks(3) {
            let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
            let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
            for k in 0..4 {
                if k <= chunk.len() {
                    s.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    s.push('=');
                }
            }
        }
        s
    }

    /// A triangle with two morph targets and a 2-key weight animation.
    fn gltf_json(interpolation: &str, times: &[f32], weights: &[f32]) -> Vec<u8> {
        let mut bin: Vec<u8> = Vec::new();
        let floats = |v: &[f32], bin: &mut Vec<u8>| v.iter().for_each(|f| bin.extend(f.to_le_bytes()));
        floats(&[0., 0., 0., 1., 0., 0., 0., 1., 0.], &mut bin); // 0..36 positions
        floats(&[0.; 9], &mut bin); // 36..72 target 0
        floats(&[0.; 9], &mut bin); // 72..108 target 1
        let times_offset = bin.len();
        floats(times, &mut bin);
        let weights_offset = bin.len();
        floats(weights, &mut bin);
        let json = format!(
            r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"name":"Face","mesh":0}}],
"meshes":[{{"extras":{{"targetNames":["smile","frown"]}},"primitives":[{{"attributes":{{"POSITION":0}},"targets":[{{"POSITION":1}},{{"POSITION":2}}]}}]}}],
"animations":[{{"name":"talk","channels":[{{"sampler":0,"target":{{"node":0,"path":"weights"}}}}],"samplers":[{{"input":3,"output":4,"interpolation":"{interpolation}"}}]}}],
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{b64}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":108}},{{"buffer":0,"byteOffset":{to},"byteLength":{tl}}},{{"buffer":0,"byteOffset":{wo},"byteLength":{wl}}}],
"accessors":[
{{"bufferView":0,"byteOffset":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":0,"byteOffset":36,"componentType":5126,"count":3,"type":"VEC3"}},
{{"bufferView":0,"byteOffset":72,"componentType":5126,"count":3,"type":"VEC3"}},
{{"bufferView":1,"componentType":5126,"count":{nt},"type":"SCALAR","min":[{tmin}],"max":[{tmax}]}},
{{"bufferView":2,"componentType":5126,"count":{nw},"type":"SCALAR"}}]}}"#,
            len = bin.len(),
            b64 = base64(&bin),
            to = times_offset,
            tl = times.len() * 4,
            wo = weights_offset,
            wl = weights.len() * 4,
            nt = times.len(),
            nw = weights.len(),
            tmin = times[0],
            tmax = times[times.len() - 1],
        );
        json.into_bytes()
    }

    #[test]
    fn a_file_with_an_external_buffer_reads_like_the_same_bytes_embedded() {
        let embedded = gltf_json("LINEAR", &[0.0, 1.0], &[0.0, 0.0, 1.0, 0.5]);
        let text = String::from_utf8(embedded.clone()).unwrap();
        let (head, rest) = text.split_once("data:application/octet-stream;base64,").unwrap();
        let (b64, tail) = rest.split_once('"').unwrap();
        let dir = std::env::temp_dir().join(format!("gltf_anim_external_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bin = decode_base64(b64);
        std::fs::write(dir.join("face.bin"), &bin).unwrap();
        std::fs::write(dir.join("face.gltf"), format!("{head}face.bin\"{tail}")).unwrap();
        let from_file = read_gltf_morph_animations(&dir.join("face.gltf"));
        let missing = {
            std::fs::remove_file(dir.join("face.bin")).unwrap();
            read_gltf_morph_animations(&dir.join("face.gltf"))
        };
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(from_file.unwrap(), parse_gltf_morph_animations(&embedded, Path::new("t.gltf")).unwrap());
        assert!(matches!(missing, Err(CaptureError::Gltf { .. })), "{missing:?}");
    }

    fn decode_base64(text: &str) -> Vec<u8> {
        const ABC: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let values: Vec<u32> =
            text.bytes().filter(|&c| c != b'=').map(|c| ABC.iter().position(|&a| a == c).unwrap() as u32).collect();
        let mut out = Vec::new();
        for chunk in values.chunks(4) {
            let n = chunk.iter().enumerate().fold(0u32, |n, (k, v)| n | v << (18 - 6 * k));
            out.extend(&n.to_be_bytes()[1..chunk.len()]);
        }
        out
    }

    #[test]
    fn reads_and_samples_a_linear_weight_animation() {
        let bytes = gltf_json("LINEAR", &[0.0, 1.0], &[0.0, 0.0, 1.0, 0.5]);
        let anims = parse_gltf_morph_animations(&bytes, Path::new("t.gltf")).unwrap();
        assert_eq!(anims.len(), 1);
        let a = &anims[0];
        assert_eq!((a.animation.as_str(), a.node.as_str()), ("talk", "Face"));
        assert_eq!(a.target_names, vec!["smile", "frown"]);
        let mut w = [0.0; 2];
        a.sample(0.5, &mut w);
        assert_eq!(w, [0.5, 0.25]);
        let cap = a.to_capture(10.0).unwrap();
        assert_eq!(cap.frame_count(), 11);
        assert!((cap.frame(3)[0] - 0.3).abs() < 1e-6);
    }

    #[test]
    fn step_and_cubic_spline_follow_the_gltf_rules() {
        let bytes = gltf_json("STEP", &[0.0, 1.0], &[0.0, 0.0, 1.0, 0.5]);
        let a = &parse_gltf_morph_animations(&bytes, Path::new("t.gltf")).unwrap()[0];
        let mut w = [0.0; 2];
        a.sample(0.9, &mut w);
        assert_eq!(w, [0.0, 0.0]);
        // cubic: keys hold (in-tangent, value, out-tangent) x 2 targets; zero tangents = smoothstep
        let cubic = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0];
        let bytes = gltf_json("CUBICSPLINE", &[0.0, 2.0], &cubic);
        let a = &parse_gltf_morph_animations(&bytes, Path::new("t.gltf")).unwrap()[0];
        a.sample(0.5, &mut w);
        assert!((w[0] - 0.15625).abs() < 1e-6, "{w:?}");
    }

    #[test]
    fn bad_gltf_is_an_error() {
        assert!(parse_gltf_morph_animations(b"{not json", Path::new("t.gltf")).is_err());
        let bytes = gltf_json("LINEAR", &[0.0, 1.0], &[0.0, 0.0, 1.0]); // a weight short
        assert!(parse_gltf_morph_animations(&bytes, Path::new("t.gltf")).is_err());
    }
}
