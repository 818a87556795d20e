//! Exporting a cutscene for any engine or tool: the per-frame morph weights of a character
//! ([`FaceFrames`], sampled from a [`PreparedCutscene`] through the character's own rig, with
//! the gaze lane's eye angles), baked into the character's glTF as an animation (morph weights,
//! and rotations of the eye joints; `glb`), written as Live Link Face CSV for ARKit
//! rigs (`csv`), and the mouth cues as Rhubarb TSV / JSON ([`cutscene_cues`]). The Bevy side
//! (an `AnimationClip` built at run time) is `clip` (feature `bevy`).
//!
//! Free of ECS types except `clip`. May import `capture`, `cutscene`, `face`, `lipsync` and `rig`.

#[cfg(feature = "bevy")]
pub(crate) mod clip;
pub(crate) mod csv;
pub(crate) mod glb;

use std::path::PathBuf;

use serde_json::Value;

use crate::cutscene::{CutsceneInputs, LipSyncSource, PreparedCutscene};
use crate::face::FacePose;
use crate::lipsync::CueTrack;
use crate::rig::{CompiledRig, EvalScratch, FaceRig, FaceRigFile, RigReport, inspect_gltf_bytes};

pub use glb::{BakeReport, bake_glb};
#[cfg(feature = "bevy")]
pub use clip::animation_clip;
pub use csv::live_link_face_csv;

/// Why an export failed. Each message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExportError {
    /// The character file cannot be used.
    #[error("character: {0}")]
    Gltf(String),
    /// A file cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The character has no morph targets the rig can drive.
    #[error("the character has no face targets the cutscene can drive:\n{0}")]
    NoFaceTargets(String),
    /// The export needs something the rig or the cutscene lacks.
    #[error("{0}")]
    Unsupported(String),
}

/// One morph node of a character and its weights over the frames.
#[derive(Clone, Debug, PartialEq)]
pub struct NodeFrames {
    /// Index of the node in the glTF file.
    pub node: usize,
    /// Index of its mesh.
    pub mesh: usize,
    /// Its targets, in its own order.
    pub names: Vec<String>,
    /// Number of targets.
    pub targets: usize,
    /// `weights[frame * targets + target]`.
    pub weights: Vec<f32>,
}

/// A cutscene's morph weights on one character, frame by frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceFrames {
    /// Frame times, seconds: `k / frame_rate`, and the last frame at the cutscene's end.
    pub times: Vec<f32>,
    /// The rig's targets (the union over the nodes), in the order of `weights`.
    pub target_names: Vec<String>,
    /// `weights[frame * target_names.len() + target]`.
    pub weights: Vec<f32>,
    /// Every morph node, with its own weights.
    pub nodes: Vec<NodeFrames>,
    /// Both eyes' `[yaw, pitch]` per frame (radians; the cutscene's gaze lane, straight ahead
    /// without one): for eye joints and the Live Link Face eye columns.
    pub gaze: Vec<crate::face::EyeGaze>,
    /// What the rig can do on the character.
    pub report: RigReport,
}

impl FaceFrames {
    /// The weights of one frame, indexed like [`FaceFrames::target_names`].
    pub fn frame(&self, k: usize) -> &[f32] {
        let n = self.target_names.len();
        &self.weights[k * n..(k + 1) * n]
    }
}

/// Every node with a morph mesh: `(node, mesh, target names)`, names as the rig reads them.
fn morph_nodes(character: &[u8]) -> Result<Vec<(usize, usize, Vec<String>)>, ExportError> {
    let targets = inspect_gltf_bytes(character).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let json = crate::rig::inspect::json_chunk(character).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let root: Value = serde_json::from_slice(json).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let nodes = root.get("nodes").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    let mut out = Vec::new();
    for (index, node) in nodes.iter().enumerate() {
        let Some(mesh) = node.get("mesh").and_then(Value::as_u64) else { continue };
        if let Some(m) = targets.meshes.iter().find(|m| m.mesh_index == mesh as usize) {
            out.push((index, m.mesh_index, m.names.clone()));
        }
    }
    Ok(out)
}

/// Samples `prepared` at `frame_rate` (frames at `k / frame_rate` and one at the end) on the
/// character in `character` (glTF or GLB bytes), through the rig its target names and
/// `rig_file` give — the same weights the runtime writes into `MorphWeights`.
pub fn sample_frames(
    prepared: &PreparedCutscene,
    character: &[u8],
    rig_file: Option<&FaceRigFile>,
    frame_rate: f32,
) -> Result<FaceFrames, ExportError> {
    let nodes = morph_nodes(character)?;
    sample_frames_for_nodes(prepared, &nodes, rig_file, frame_rate)
}

/// The frame times of a bake: `k / frame_rate` up to the end, and the end itself.
pub fn frame_times(duration: f64, frame_rate: f32) -> Vec<f32> {
    let end = duration as f32;
    let mut times: Vec<f32> = (0..)
        .map(|k| (k as f64 / frame_rate as f64) as f32)
        // Stop a little short of the end so that the end frame never repeats a grid time.
        .take_while(|&t| t < end - 1e-4)
        .collect();
    times.push(end);
    times
}

/// [`sample_frames`] for morph nodes known by their target names: `(node, mesh, names)` per
/// node (the node and mesh indices are only carried through, for writers that need them).
pub fn sample_frames_for_nodes(
    prepared: &PreparedCutscene,
    nodes: &[(usize, usize, Vec<String>)],
    rig_file: Option<&FaceRigFile>,
    frame_rate: f32,
) -> Result<FaceFrames, ExportError> {
    if !(frame_rate.is_finite() && (1.0..=1000.0).contains(&frame_rate)) {
        return Err(ExportError::Unsupported(format!("frame rate {frame_rate} must be between 1 and 1000 frames per second")));
    }
    let mut names: Vec<String> = Vec::new();
    for (_, _, node_names) in nodes {
        for name in node_names {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    let (rig, report) = FaceRig::build(&names, rig_file);
    if !report.has_face_targets() {
        return Err(ExportError::NoFaceTargets(report.to_string()));
    }
    let compiled = CompiledRig::compile(&rig, &names);
    let times = frame_times(prepared.duration(), frame_rate);
    let mut node_frames: Vec<NodeFrames> = nodes
        .iter()
        .map(|(node, mesh, node_names)| NodeFrames {
            node: *node,
            mesh: *mesh,
            names: node_names.clone(),
            targets: node_names.len(),
            weights: Vec::with_capacity(node_names.len() * times.len()),
        })
        .collect();
    let locals: Vec<Vec<usize>> = node_frames
        .iter()
        .map(|n| n.names.iter().map(|name| compiled.target_index(name).unwrap_or(usize::MAX)).collect())
        .collect();
    let mut weights = Vec::with_capacity(names.len() * times.len());
    let mut pose = FacePose::NEUTRAL;
    let mut scratch = EvalScratch::default();
    let mut out = Vec::new();
    let mut gaze = Vec::with_capacity(times.len());
    for &t in &times {
        prepared.sample_into(t as f64, &mut pose);
        gaze.push(pose.gaze);
        compiled.evaluate(&pose, &mut scratch, &mut out);
        weights.extend_from_slice(&out);
        for (node, map) in node_frames.iter_mut().zip(&locals) {
            node.weights.extend(map.iter().map(|&i| out.get(i).copied().unwrap_or(0.0)));
        }
    }
    Ok(FaceFrames { times, target_names: compiled.target_names().to_vec(), weights, nodes: node_frames, gaze, report })
}

/// The cutscene's mouth cues at `fps`, as this crate's lip-sync writes them: for an analysed line
/// the cues of the analysis itself (with the cutscene's transcript aligned and its speaker
/// calibration applied, as [`crate::cutscene::lip_sync_options`] sets them), for a cue file its cues. `inputs` holds the files the cutscene
/// names ([`CutsceneInputs::read_from_disk`]).
pub fn cutscene_cues(prepared: &PreparedCutscene, inputs: &CutsceneInputs, fps: f64) -> Result<CueTrack, ExportError> {
    let cutscene = prepared.cutscene();
    match &cutscene.lip_sync {
        LipSyncSource::None => Err(ExportError::Unsupported("the cutscene has no lip-sync (`lip_sync: None`), so no mouth cues".into())),
        LipSyncSource::Cues { file } => {
            let bytes = inputs.cues.as_deref().ok_or_else(|| ExportError::Unsupported(format!("the cue file {file} was not read")))?;
            let text = String::from_utf8_lossy(bytes);
            let parsed = match std::path::Path::new(file).extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
                Some("json") => CueTrack::from_json(&text),
                Some("xml") => CueTrack::from_xml(&text),
                _ => CueTrack::from_tsv(&text),
            };
            parsed.map_err(|e| ExportError::Unsupported(format!("cue file {file}: {e}")))
        }
        LipSyncSource::Analyze { .. } => {
            let audio = inputs.audio.as_deref().ok_or_else(|| ExportError::Unsupported("the cutscene's audio was not read".into()))?;
            let options = crate::cutscene::lip_sync_options(cutscene, inputs).map_err(|e| ExportError::Unsupported(e.to_string()))?;
            let result = options.cues(audio.to_vec(), fps).map_err(|e| ExportError::Unsupported(format!("the cutscene's audio: {e}")))?;
            Ok(result.output)
        }
    }
}
