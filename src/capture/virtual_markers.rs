//! Virtual markers: landmark vertices of a character mesh moved by captured blendshape weights.
//!
//! Landmark i sits at P_i + Σ_k w_k δ_k,i, where δ_k,i is target k's displacement of that vertex.
//! This turns a blendshape capture (Live Link Face) into marker trajectories like an optical facial
//! capture, so the paper's marker computation ([`super::transition`]) runs unchanged.
//!
//! The rig is read from a landmark description (JSON: the landmark vertex indices and named index
//! sets, as in `characters/ict_face/ict_face_landmarks.json`) plus the character's glTF file (rest
//! positions and the 3-D morph-target deltas of those vertices).

use std::collections::BTreeMap;
use std::path::Path;

use super::transition::MarkerTrajectories;
use super::{CaptureError, WeightCapture};

/// Landmarks of a character and their per-target displacements.
#[derive(Clone, Debug)]
pub struct VirtualMarkerRig {
    /// Vertex index (in the mesh primitive) of every landmark.
    pub vertices: Vec<u32>,
    /// Rest position of every landmark, millimetres.
    pub rest: Vec<[f32; 3]>,
    /// Morph target names, in the mesh's order.
    pub target_names: Vec<String>,
    /// `deltas[target][landmark]`, millimetres.
    pub deltas: Vec<Vec<[f32; 3]>>,
    /// Named landmark sets (for Multi-PIE 68: `jaw`, `brow_right`, …, `mouth_inner`).
    pub regions: BTreeMap<String, Vec<usize>>,
}

#[derive(serde::Deserialize)]
struct LandmarkFile {
    #[serde(default)]
    primitive: usize,
    landmark_vertex_in_primitive0: Vec<u32>,
    #[serde(default)]
    multipie68_regions: BTreeMap<String, Vec<usize>>,
}

impl VirtualMarkerRig {
    /// Loads the rig from a landmark JSON and the character's glTF/GLB (first mesh that has morph targets).
    pub fn load(landmarks_json: &Path, gltf_path: &Path) -> Result<VirtualMarkerRig, CaptureError> {
        let text = std::fs::read_to_string(landmarks_json).map_err(|e| CaptureError::io(landmarks_json, e))?;
        let file: LandmarkFile = serde_json::from_str(&text).map_err(|e| CaptureError::Landmarks {
            path: landmarks_json.to_path_buf(),
            reason: format!("not a landmark description: {e}"),
        })?;
        let gltf_err = |reason: String| CaptureError::Gltf { path: gltf_path.to_path_buf(), reason };
        let (document, buffers, _) =
            gltf::import(gltf_path).map_err(|e| gltf_err(format!("cannot load glTF: {e}")))?;
        let mesh = document
            .meshes()
            .find(|m| m.primitives().any(|p| p.morph_targets().len() > 0))
            .ok_or_else(|| gltf_err("no mesh with morph targets".into()))?;
        let primitive = mesh
            .primitives()
            .nth(file.primitive)
            .ok_or_else(|| gltf_err(format!("mesh has no primitive {}", file.primitive)))?;
        let reader = primitive.reader(|b| Some(&buffers[b.index()].0[..]));
        let positions: Vec<[f32; 3]> =
            reader.read_positions().ok_or_else(|| gltf_err("primitive has no POSITION".into()))?.collect();
        let pick = |all: &[[f32; 3]]| -> Result<Vec<[f32; 3]>, CaptureError> {
            file.landmark_vertex_in_primitive0
                .iter()
                .map(|&v| {
                    all.get(v as usize).map(|p| [p[0] * 1000.0, p[1] * 1000.0, p[2] * 1000.0]).ok_or_else(|| {
                        gltf_err(format!("landmark vertex {v} is past the primitive's {} vertices", all.len()))
                    })
                })
                .collect()
        };
        let rest = pick(&positions)?;
        let mut deltas = Vec::new();
        for (target_positions, _, _) in reader.read_morph_targets() {
            let all: Vec<[f32; 3]> = match target_positions {
                Some(iter) => iter.collect(),
                None => vec![[0.0; 3]; positions.len()],
            };
            deltas.push(pick(&all)?);
        }
        let target_names = super::gltf_anim::target_names(&mesh, deltas.len());
        let landmarks = file.landmark_vertex_in_primitive0.len();
        if let Some((name, bad)) = file
            .multipie68_regions
            .iter()
            .find_map(|(n, set)| set.iter().find(|&&i| i >= landmarks).map(|&i| (n.clone(), i)))
        {
            return Err(CaptureError::Landmarks {
                path: landmarks_json.to_path_buf(),
                reason: format!("region `{name}` names landmark {bad}, but there are only {landmarks}"),
            });
        }
        Ok(VirtualMarkerRig {
            vertices: file.landmark_vertex_in_primitive0,
            rest,
            target_names,
            deltas,
            regions: file.multipie68_regions,
        })
    }

    /// Number of landmarks.
    pub fn landmark_count(&self) -> usize {
        self.rest.len()
    }

    /// The landmarks of the named sets, concatenated (unknown names are skipped).
    pub fn landmarks_of(&self, sets: &[&str]) -> Vec<usize> {
        sets.iter().filter_map(|s| self.regions.get(*s)).flatten().copied().collect()
    }

    /// The default upper-face marker set: brows and eyes (the paper's markers above the eyes).
    pub fn upper_markers(&self) -> Vec<usize> {
        self.landmarks_of(&["brow_right", "brow_left", "eye_right", "eye_left"])
    }

    /// The default lower-face marker set: the outer lip contour (12 markers, as in the paper).
    pub fn lower_markers(&self) -> Vec<usize> {
        self.landmarks_of(&["mouth_outer"])
    }

    /// For every capture channel, the rig targets it drives (empty if none): ARKit PascalCase names
    /// (`BrowDownLeft`) are matched to camelCase with `_L`/`_R` (`browDown_L`); a channel the rig
    /// splits in two (`BrowInnerUp` → `browInnerUp_L` + `browInnerUp_R`) drives both halves.
    pub fn channel_targets(&self, channel_names: &[String]) -> Vec<Vec<usize>> {
        channel_names.iter().map(|name| self.targets_for(name)).collect()
    }

    fn targets_for(&self, name: &str) -> Vec<usize> {
        let find = |n: &str| self.target_names.iter().position(|t| t.eq_ignore_ascii_case(n));
        let camel = lower_first(name);
        if let Some(k) = find(&camel) {
            return vec![k];
        }
        for (suffix, tag) in [("Left", "_L"), ("Right", "_R")] {
            if let Some(stem) = camel.strip_suffix(suffix)
                && let Some(k) = find(&format!("{stem}{tag}"))
            {
                return vec![k];
            }
        }
        [format!("{camel}_L"), format!("{camel}_R")].iter().filter_map(|n| find(n)).collect()
    }

    /// Moves the landmarks by the capture's weights, using only the channels for which `drive`
    /// returns true (for example expression channels, leaving blinks and jaw to other layers).
    pub fn drive(&self, capture: &WeightCapture, drive: impl Fn(&str) -> bool) -> MarkerTrajectories {
        let mapping = self.channel_targets(&capture.channel_names);
        let active: Vec<(usize, &Vec<usize>)> = mapping
            .iter()
            .enumerate()
            .filter(|(k, t)| !t.is_empty() && drive(&capture.channel_names[*k]))
            .collect();
        let m = self.landmark_count();
        let mut positions = Vec::with_capacity(capture.frame_count() * m * 3);
        let mut frame = vec![[0.0f32; 3]; m];
        for i in 0..capture.frame_count() {
            frame.copy_from_slice(&self.rest);
            let row = capture.frame(i);
            for &(k, targets) in &active {
                let w = row[k];
                if w == 0.0 {
                    continue;
                }
                for &target in targets {
                    for (p, d) in frame.iter_mut().zip(&self.deltas[target]) {
                        p[0] += w * d[0];
                        p[1] += w * d[1];
                        p[2] += w * d[2];
                    }
                }
            }
            positions.extend(frame.iter().flatten());
        }
        MarkerTrajectories {
            names: (0..m).map(|i| format!("landmark{i:02}")).collect(),
            times: capture.times.clone(),
            dims: 3,
            positions,
        }
    }
}

fn lower_first(name: &str) -> String {
    let mut chars = name.chars();
    match chars.next() {
        Some(c) => c.to_lowercase().chain(chars).collect(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rig() -> VirtualMarkerRig {
        VirtualMarkerRig {
            vertices: vec![0, 1],
            rest: vec![[0.0; 3], [10.0, 0.0, 0.0]],
            target_names: vec!["browInnerUp_L".into(), "browInnerUp_R".into(), "browDown_L".into(), "jawLeft".into()],
            deltas: vec![
                vec![[0.0, 1.0, 0.0], [0.0; 3]],
                vec![[0.0; 3], [0.0, 1.0, 0.0]],
                vec![[0.0, -2.0, 0.0], [0.0; 3]],
                vec![[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
            ],
            regions: BTreeMap::new(),
        }
    }

    #[test]
    fn arkit_names_map_to_rig_targets() {
        let names: Vec<String> = ["BrowInnerUp", "BrowDownLeft", "JawLeft", "TongueOut"].iter().map(|s| s.to_string()).collect();
        assert_eq!(rig().channel_targets(&names), vec![vec![0, 1], vec![2], vec![3], vec![]]);
    }

    #[test]
    fn markers_move_by_weights_times_deltas() {
        let cap = WeightCapture {
            channel_names: vec!["BrowInnerUp".into(), "BrowDownLeft".into(), "JawLeft".into()],
            times: vec![0.0],
            weights: vec![0.5, 0.25, 1.0],
            valid: vec![true],
        };
        let m = rig().drive(&cap, |n| n != "JawLeft");
        assert_eq!(m.point(0, 0), &[0.0, 0.0, 0.0]); // +0.5 - 0.5
        assert_eq!(m.point(0, 1), &[10.0, 0.5, 0.0]);
    }
}
