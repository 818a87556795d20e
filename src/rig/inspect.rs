//! Reads a glTF file's morph target names without loading it into Bevy, and says clearly why
//! Bevy would refuse a file (not glTF, truncated, a required extension it lacks).
//!
//! Used before spawning a user's character, by the examples and the studio, so that a broken
//! or optimised file gets a message naming its problem and its fix, and by tests and tools
//! that need a character's targets without an `App`.

use std::path::Path;

use serde_json::Value;
use thiserror::Error;

/// The morph targets of one glTF mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshTargets {
    /// Index of the mesh in the file.
    pub mesh_index: usize,
    /// Its name, if any.
    pub mesh_name: Option<String>,
    /// Number of morph targets of its first primitive.
    pub target_count: usize,
    /// Target names from `mesh.extras.targetNames`, or (for exporters that put them elsewhere)
    /// the first primitive's `extras.targetNames`; `target_<i>` where the file names none.
    pub names: Vec<String>,
    /// Whether the names came from the file (false: generated `target_<i>`).
    pub named_in_file: bool,
}

/// Every morph mesh of a glTF file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GltfTargets {
    /// Meshes with at least one morph target, in file order.
    pub meshes: Vec<MeshTargets>,
    /// Nodes the gaze turns ([`super::GazeJointRole`], found by name), the first of each role:
    /// `(role, node name)`.
    pub gaze_joints: Vec<(super::GazeJointRole, String)>,
}

impl GltfTargets {
    /// Distinct target names over all meshes, in first-seen order.
    pub fn all_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for mesh in &self.meshes {
            for name in &mesh.names {
                if !names.contains(name) {
                    names.push(name.clone());
                }
            }
        }
        names
    }
}

/// Why a glTF file cannot be used.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GltfInspectError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Neither a GLB container nor glTF JSON.
    #[error("not a glTF file (it starts with neither the GLB magic `glTF` nor a JSON object); export the character as .glb or .gltf")]
    NotGltf,
    /// A GLB whose declared length or chunks run past the end of the data.
    #[error("the GLB file is truncated: it declares {declared} bytes but has {actual}; the download or export was cut short, get the file again")]
    Truncated {
        /// Length in the header.
        declared: usize,
        /// Bytes present.
        actual: usize,
    },
    /// The JSON part does not parse.
    #[error("the glTF JSON is invalid: {0}; re-export the file")]
    Json(String),
    /// The file requires an extension this build's loader does not decode.
    #[error(
        "the file requires the glTF extension `{extension}`, which Bevy's glTF loader cannot \
         decode. {hint}"
    )]
    UnsupportedExtension {
        /// The extension.
        extension: String,
        /// How to get a file Bevy can load.
        hint: &'static str,
    },
}

/// Inspects a glTF or GLB file on disk.
pub fn inspect_gltf(path: impl AsRef<Path>) -> Result<GltfTargets, GltfInspectError> {
    let path = path.as_ref();
    let bytes = std::fs::read(path)
        .map_err(|source| GltfInspectError::Io { path: path.display().to_string(), source })?;
    inspect_gltf_bytes(&bytes)
}

/// Inspects glTF or GLB bytes.
pub fn inspect_gltf_bytes(bytes: &[u8]) -> Result<GltfTargets, GltfInspectError> {
    let json = json_chunk(bytes)?;
    let root: Value = serde_json::from_slice(json).map_err(|e| GltfInspectError::Json(e.to_string()))?;
    if !root.is_object() {
        return Err(GltfInspectError::Json("the top level is not an object".into()));
    }
    if let Some(required) = root.get("extensionsRequired").and_then(Value::as_array) {
        for ext in required.iter().filter_map(Value::as_str) {
            if !gltf::json::extensions::ENABLED_EXTENSIONS.contains(&ext) {
                return Err(GltfInspectError::UnsupportedExtension {
                    extension: ext.to_string(),
                    hint: extension_hint(ext),
                });
            }
        }
    }
    let mut out = GltfTargets::default();
    for node in root.get("nodes").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]) {
        let Some(name) = node.get("name").and_then(Value::as_str) else { continue };
        if let Some(role) = super::GazeJointRole::of(name)
            && !out.gaze_joints.iter().any(|(r, _)| *r == role)
        {
            out.gaze_joints.push((role, name.to_string()));
        }
    }
    let meshes = root.get("meshes").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    for (mesh_index, mesh) in meshes.iter().enumerate() {
        let first_primitive = mesh.get("primitives").and_then(|p| p.get(0));
        let target_count = first_primitive
            .and_then(|p| p.get("targets"))
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        if target_count == 0 {
            continue;
        }
        let names_in = |v: Option<&Value>| -> Option<Vec<String>> {
            let list = v?.get("extras")?.get("targetNames")?.as_array()?;
            let names: Vec<String> = list.iter().filter_map(|n| n.as_str().map(str::to_string)).collect();
            (names.len() == target_count).then_some(names)
        };
        let file_names = names_in(Some(mesh)).or_else(|| names_in(first_primitive));
        let named_in_file = file_names.is_some();
        let names = file_names.unwrap_or_else(|| (0..target_count).map(|i| format!("target_{i}")).collect());
        out.meshes.push(MeshTargets {
            mesh_index,
            mesh_name: mesh.get("name").and_then(Value::as_str).map(str::to_string),
            target_count,
            names,
            named_in_file,
        });
    }
    Ok(out)
}

/// The JSON of a `.gltf`, or the JSON chunk of a `.glb`.
/// The JSON part of glTF or GLB bytes.
pub(crate) fn json_chunk(bytes: &[u8]) -> Result<&[u8], GltfInspectError> {
    if bytes.starts_with(b"glTF") {
        let u32_at = |at: usize| -> Option<usize> {
            bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        };
        let truncated = |declared| GltfInspectError::Truncated { declared, actual: bytes.len() };
        let declared = u32_at(8).ok_or(truncated(12))?;
        if declared > bytes.len() {
            return Err(truncated(declared));
        }
        let chunk_len = u32_at(12).ok_or(truncated(20))?;
        let chunk_type = u32_at(16).ok_or(truncated(20))?;
        if chunk_type != 0x4E4F_534A {
            return Err(GltfInspectError::Json("the first GLB chunk is not JSON".into()));
        }
        return bytes.get(20..20 + chunk_len).ok_or(truncated(20 + chunk_len));
    }
    // A UTF-8 byte-order mark is allowed before JSON.
    let body = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match body.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Ok(body),
        _ => Err(GltfInspectError::NotGltf),
    }
}

fn extension_hint(extension: &str) -> &'static str {
    match extension {
        "EXT_meshopt_compression" | "KHR_meshopt_compression" => {
            "Decompress it first: `sketch-face decompress in.glb out.glb` (this crate's tool, or \
             `gltf_tools::decompress_gltf_file`), or `gltfpack -i in.glb -o out.glb -noq`."
        }
        "KHR_mesh_quantization" => {
            "Dequantize it first: `sketch-face decompress in.glb out.glb` (this crate's tool), or \
             `npx @gltf-transform/cli dequantize in.glb out.glb`."
        }
        "KHR_draco_mesh_compression" => {
            "Decompress it first, e.g. re-export from Blender with Draco compression off, or \
             `gltfpack -i in.glb -o out.glb -noq`."
        }
        "EXT_texture_webp" => {
            "Convert its textures to PNG: `sketch-face decompress in.glb out.glb` (this crate's \
             tool), or re-export with standard textures."
        }
        "KHR_texture_basisu" | "EXT_texture_avif" => {
            "Convert its textures to PNG or JPEG, e.g. re-export with standard textures."
        }
        _ => "Re-export the file without this extension.",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(json: &str) -> Vec<u8> {
        let mut json = json.as_bytes().to_vec();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len();
        let mut out = Vec::new();
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
        out.extend_from_slice(&json);
        out
    }

    const ONE_MESH: &str = r#"{"asset":{"version":"2.0"},"meshes":[{"name":"Face","extras":{"targetNames":["jawOpen","eyeBlinkLeft"]},"primitives":[{"attributes":{},"targets":[{},{}]}]}]}"#;

    #[test]
    fn reads_names_from_glb_and_json() {
        let from_glb = inspect_gltf_bytes(&glb(ONE_MESH)).unwrap();
        let from_json = inspect_gltf_bytes(ONE_MESH.as_bytes()).unwrap();
        assert_eq!(from_glb, from_json);
        assert_eq!(from_glb.all_names(), vec!["jawOpen", "eyeBlinkLeft"]);
        assert!(from_glb.meshes[0].named_in_file);
    }

    #[test]
    fn unnamed_targets_get_index_names() {
        let json = r#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{},"targets":[{},{},{}]}]}]}"#;
        let t = inspect_gltf_bytes(json.as_bytes()).unwrap();
        assert_eq!(t.all_names(), vec!["target_0", "target_1", "target_2"]);
        assert!(!t.meshes[0].named_in_file);
    }

    #[test]
    fn truncated_glb_is_reported() {
        let bytes = glb(ONE_MESH);
        for cut in [5, 13, 30, bytes.len() - 1] {
            let err = inspect_gltf_bytes(&bytes[..cut]).unwrap_err();
            assert!(matches!(err, GltfInspectError::Truncated { .. }), "cut {cut}: {err}");
        }
    }

    #[test]
    fn non_gltf_is_reported() {
        for junk in [&b""[..], b"RIFF....WAVE", b"\x00\x01\x02", b"[1,2,3]"] {
            assert!(matches!(inspect_gltf_bytes(junk), Err(GltfInspectError::NotGltf)));
        }
        assert!(matches!(inspect_gltf_bytes(b"{ not json"), Err(GltfInspectError::Json(_))));
    }

    #[test]
    fn required_compression_names_the_extension_and_the_fix() {
        for ext in ["EXT_meshopt_compression", "KHR_mesh_quantization", "KHR_draco_mesh_compression"] {
            let json = format!(r#"{{"asset":{{"version":"2.0"}},"extensionsRequired":["{ext}"]}}"#);
            let err = inspect_gltf_bytes(&glb(&json)).unwrap_err();
            let text = err.to_string();
            assert!(text.contains(ext), "{text}");
            assert!(text.contains("gltfpack") || text.contains("gltf-transform"), "{text}");
            if ext != "KHR_draco_mesh_compression" {
                assert!(text.contains("sketch-face decompress"), "{text}");
            }
        }
        // Used but not required: loadable.
        let json = r#"{"asset":{"version":"2.0"},"extensionsUsed":["KHR_mesh_quantization"]}"#;
        assert!(inspect_gltf_bytes(json.as_bytes()).is_ok());
    }
}
