//! `decompress`: a .glb / .gltf that Bevy 0.19's glTF loader rejects for its compression becomes
//! a plain GLB it loads. Three extensions are decoded and removed from `extensionsUsed` /
//! `extensionsRequired`:
//!
//! - `EXT_meshopt_compression` (and its ratified twin `KHR_meshopt_compression`): every
//!   compressed buffer view is decoded (ATTRIBUTES, TRIANGLES and INDICES modes; OCTAHEDRAL,
//!   QUATERNION, EXPONENTIAL and, for KHR, COLOR filters) and the fallback buffers dropped;
//! - `KHR_mesh_quantization`: integer POSITION, NORMAL, TANGENT and TEXCOORD attributes, integer
//!   morph target deltas and integer animation samplers become float32 (normalized per the glTF
//!   spec); node transforms are kept, so the geometry is what the quantized file showed;
//! - `EXT_texture_webp`: WebP images become PNG and textures point at them.
//!
//! Everything else is kept as the `gltf` crate's JSON types read it: nodes, skins, animations,
//! materials, extras (`targetNames`), other extensions. Images and buffers given as data URIs or
//! files beside a .gltf are embedded, so the GLB stands alone. The output is written with
//! `gltf::json::Root` and `gltf::binary::Glb`. Every malformed input is a [`DecompressError`]
//! (the `gltf` crate's panics on malformed files are caught), never a panic or an abort.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use base64::Engine;
use gltf::json::accessor::{ComponentType, GenericComponentType};
use gltf::json::image::MimeType;
use gltf::json::mesh::Semantic;
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, Index};
use serde::Serialize;
use serde_json::Value;

use super::dequantize;
use super::meshopt_views::{self, MeshoptView};
use super::webp;

/// The meshopt extensions, EXT first (what exporters write today).
const MESHOPT_EXTENSIONS: [&str; 2] = ["EXT_meshopt_compression", "KHR_meshopt_compression"];
const WEBP_EXTENSION: &str = "EXT_texture_webp";

/// The extensions [`decompress_gltf`] decodes and removes.
pub const DECODED_EXTENSIONS: [&str; 4] =
    ["EXT_meshopt_compression", "KHR_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp"];

/// Extensions known not to refer to buffer views by index: with only these in the file, buffer
/// views no longer used (the quantized originals) are dropped from the output.
const VIEW_FREE_EXTENSIONS: [&str; 20] = [
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_mesh_quantization",
    "EXT_texture_webp",
    "KHR_texture_transform",
    "KHR_lights_punctual",
    "KHR_materials_unlit",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_specular",
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_materials_iridescence",
    "KHR_materials_anisotropy",
    "KHR_materials_dispersion",
    "KHR_materials_variants",
    "KHR_materials_pbrSpecularGlossiness",
    "EXT_mesh_gpu_instancing",
];

/// Most bytes the decoded buffers may take: a GLB's length field is 32-bit, and a small
/// compressed file must not be able to claim gigabytes of memory unchecked.
pub const MAX_DECODED_BYTES: u64 = u32::MAX as u64 - 1024 * 1024;

/// Why a file could not be decompressed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DecompressError {
    /// The input could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The output could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Neither GLB nor glTF JSON.
    #[error("not a glTF file (it starts with neither the GLB magic `glTF` nor a JSON object); pass a .glb or .gltf")]
    NotGltf,
    /// The GLB container does not parse (truncated, bad chunk).
    #[error("the GLB container is malformed ({0}); the file is truncated or damaged, get it again")]
    Glb(String),
    /// The JSON does not parse as glTF.
    #[error("the glTF JSON is invalid ({0}); re-export the file or check it with the Khronos glTF validator")]
    Json(String),
    /// An index into one of the file's lists that the list does not have.
    #[error("{what} refers to {kind} {index}, but the file has {len}; the file is malformed, re-export it")]
    BadIndex {
        /// Where the reference is.
        what: String,
        /// The list (`buffer`, `bufferView`, `accessor`, `image`).
        kind: &'static str,
        /// The index.
        index: usize,
        /// The list's length.
        len: usize,
    },
    /// A buffer whose bytes are not in the file.
    #[error("buffer {index} has no data: {reason}")]
    MissingBuffer {
        /// The buffer.
        index: usize,
        /// Why.
        reason: String,
    },
    /// An external file or data URI that could not be read.
    #[error("{uri}: {reason}")]
    Resource {
        /// The URI (data URIs shortened).
        uri: String,
        /// Why.
        reason: String,
    },
    /// A range that lies outside the data it points into.
    #[error("{what} lies outside its data ({detail}); the file is truncated or malformed")]
    OutOfBounds {
        /// What was read.
        what: String,
        /// The range and the data's length.
        detail: String,
    },
    /// A meshopt-compressed buffer view that does not decode.
    #[error("bufferView {view}: {detail}; the meshopt data is damaged, re-export the file")]
    Meshopt {
        /// The buffer view.
        view: usize,
        /// What the decoder found.
        detail: String,
    },
    /// An accessor that cannot be converted to float.
    #[error("accessor {accessor}: {detail}; the file is malformed, re-export it")]
    Accessor {
        /// The accessor.
        accessor: usize,
        /// Why.
        detail: String,
    },
    /// An image that cannot be converted.
    #[error("image {image}: {detail}")]
    Image {
        /// The image.
        image: usize,
        /// Why.
        detail: String,
    },
    /// The decoded data would exceed `MAX_DECODED_BYTES`.
    #[error("the decoded data would take over {bytes} bytes, more than a GLB holds ({limit} bytes); the file claims more than it can hold, or split it")]
    TooLarge {
        /// Bytes claimed so far.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The rewritten document does not serialize (it held an invalid enum value).
    #[error("the rewritten glTF does not serialize ({0}); the input holds an invalid value, check it with the Khronos glTF validator")]
    Serialize(String),
}

/// What [`decompress_gltf`] decoded.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct DecompressReport {
    /// Meshopt-compressed buffer views decoded.
    pub meshopt_views: usize,
    /// Of those, how many per mode (`ATTRIBUTES`, `TRIANGLES`, `INDICES`).
    pub meshopt_modes: BTreeMap<String, usize>,
    /// Of those, how many per filter (`NONE`, `OCTAHEDRAL`, ...).
    pub meshopt_filters: BTreeMap<String, usize>,
    /// Integer accessors turned into float32.
    pub dequantized_accessors: usize,
    /// WebP images converted to PNG.
    pub webp_images: usize,
    /// Images read from data URIs or files and embedded.
    pub embedded_images: usize,
    /// Extensions removed from `extensionsUsed` / `extensionsRequired`.
    pub removed_extensions: Vec<String>,
    /// Extensions the output still requires (this tool decodes none of them; Bevy may not either).
    pub still_required: Vec<String>,
    /// Size of the input, bytes.
    pub input_bytes: usize,
    /// Size of the GLB written, bytes.
    pub output_bytes: usize,
}

/// A decompressed file: the GLB and what was done.
#[derive(Clone, Debug)]
pub struct DecompressedGltf {
    /// The GLB bytes.
    pub glb: Vec<u8>,
    /// What was decoded.
    pub report: DecompressReport,
}

/// Decompresses `input` (GLB or glTF JSON) into a GLB. `base_dir` is where a .gltf's external
/// files are (its folder); without it, only embedded data and data URIs can be read.
pub fn decompress_gltf(input: &[u8], base_dir: Option<&Path>) -> Result<DecompressedGltf, DecompressError> {
    let (json_bytes, bin) = split_container(input)?;
    let mut root = guarded(|| json::Root::from_slice(json_bytes).map_err(|e| DecompressError::Json(e.to_string())))?;
    let mut report = DecompressReport { input_bytes: input.len(), ..DecompressReport::default() };
    let buffers = load_buffers(&root, bin, base_dir)?;
    let mut budget = Budget::default();
    let mut views = Vec::with_capacity(root.buffer_views.len());
    for index in 0..root.buffer_views.len() {
        views.push(view_bytes(&root, &buffers, index, &mut report, &mut budget)?);
    }
    drop(buffers);
    dequantize_accessors(&mut root, &mut views, &mut report, &mut budget)?;
    convert_images(&mut root, &mut views, base_dir, &mut report, &mut budget)?;
    point_textures_at_converted_images(&mut root)?;
    let bin = lay_out_buffer(&mut root, views);
    for list in [&mut root.extensions_used, &mut root.extensions_required] {
        for name in list.iter().filter(|e| DECODED_EXTENSIONS.contains(&e.as_str())) {
            if !report.removed_extensions.contains(name) {
                report.removed_extensions.push(name.clone());
            }
        }
        list.retain(|e| !DECODED_EXTENSIONS.contains(&e.as_str()));
    }
    report.still_required = root.extensions_required.clone();
    let json = root.to_vec().map_err(|e| DecompressError::Serialize(e.to_string()))?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
        json: Cow::Owned(json),
        bin: (!bin.is_empty()).then_some(Cow::Owned(bin)),
    }
    .to_vec()
    .map_err(|e| DecompressError::Serialize(e.to_string()))?;
    report.output_bytes = glb.len();
    Ok(DecompressedGltf { glb, report })
}

/// Decompresses the file at `input` and writes the GLB to `output` atomically.
pub fn decompress_gltf_file(input: &Path, output: &Path) -> Result<DecompressReport, DecompressError> {
    let bytes = std::fs::read(input).map_err(|source| DecompressError::Read { path: input.to_path_buf(), source })?;
    let decompressed = decompress_gltf(&bytes, input.parent())?;
    crate::io::write_atomic(output, &decompressed.glb)
        .map_err(|source| DecompressError::Write { path: output.to_path_buf(), source })?;
    Ok(decompressed.report)
}

/// Runs `gltf` code, turning a panic into [`DecompressError::Json`] (the crate panics on some
/// malformed files; see `src/capture/gltf_anim.rs`).
fn guarded<T>(run: impl FnOnce() -> Result<T, DecompressError>) -> Result<T, DecompressError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|panic| {
        let detail = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_else(|| "no detail".into());
        Err(DecompressError::Json(format!("the glTF reader stopped: {detail}")))
    })
}

/// The JSON and the BIN chunk of a GLB, or the JSON of a .gltf.
fn split_container(input: &[u8]) -> Result<(&[u8], Option<&[u8]>), DecompressError> {
    if input.starts_with(b"glTF") {
        let glb = guarded(|| gltf::binary::Glb::from_slice(input).map_err(|e| DecompressError::Glb(e.to_string())))?;
        // `from_slice` borrows from `input`; keep the borrow instead of the Cow.
        let json = match glb.json {
            Cow::Borrowed(json) => json,
            Cow::Owned(_) => return Err(DecompressError::Glb("unexpected copy of the JSON chunk".into())),
        };
        let bin = match glb.bin {
            Some(Cow::Borrowed(bin)) => Some(bin),
            None => None,
            Some(Cow::Owned(_)) => return Err(DecompressError::Glb("unexpected copy of the BIN chunk".into())),
        };
        return Ok((json, bin));
    }
    let body = input.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(input);
    match body.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Ok((body, None)),
        _ => Err(DecompressError::NotGltf),
    }
}

/// Bytes decoded so far, against [`MAX_DECODED_BYTES`].
#[derive(Default)]
struct Budget(u64);

impl Budget {
    fn take(&mut self, bytes: u64) -> Result<(), DecompressError> {
        self.0 = self.0.saturating_add(bytes);
        if self.0 > MAX_DECODED_BYTES {
            return Err(DecompressError::TooLarge { bytes: self.0, limit: MAX_DECODED_BYTES });
        }
        Ok(())
    }
}

/// `len` bytes at `offset` in `data`.
fn slice(data: &[u8], offset: u64, len: u64, what: impl Fn() -> String) -> Result<&[u8], DecompressError> {
    let end = offset.checked_add(len);
    match end {
        Some(end) if end <= data.len() as u64 => Ok(&data[offset as usize..end as usize]),
        _ => Err(DecompressError::OutOfBounds {
            what: what(),
            detail: format!("bytes {offset}..{} of {}", offset.saturating_add(len), data.len()),
        }),
    }
}

/// A meshopt extension object, if `others` (an extensions map) has one: its name and value.
fn meshopt_extension(others: Option<&serde_json::Map<String, Value>>) -> Option<(&'static str, &Value)> {
    MESHOPT_EXTENSIONS.iter().find_map(|&name| others.and_then(|o| o.get(name)).map(|v| (name, v)))
}

/// Percent-decodes a relative URI into a file path.
fn uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok()).and_then(|h| u8::from_str_radix(h, 16).ok());
            out.push(hex.ok_or("a malformed %-escape")?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let text = String::from_utf8(out).map_err(|_| "not UTF-8 after %-decoding")?;
    if text.contains("://") {
        return Err("only files beside the glTF and data URIs can be read, not network URIs".into());
    }
    Ok(PathBuf::from(text))
}

/// The bytes a URI names: a base64 data URI, or a file relative to `base_dir`. Returns the
/// bytes and, for a data URI, its media type.
fn read_uri(uri: &str, base_dir: Option<&Path>) -> Result<(Vec<u8>, Option<String>), DecompressError> {
    let shown = if uri.len() > 60 { format!("{}...", &uri[..uri.char_indices().nth(60).map_or(uri.len(), |(i, _)| i)]) } else { uri.to_string() };
    let failed = |reason: String| DecompressError::Resource { uri: shown.clone(), reason };
    if let Some(rest) = uri.strip_prefix("data:") {
        let (header, payload) = rest.split_once(',').ok_or_else(|| failed("a data URI without a comma".into()))?;
        let Some(mime) = header.strip_suffix(";base64") else {
            return Err(failed("a data URI that is not base64".into()));
        };
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| failed(format!("the base64 data does not decode ({e})")))?;
        return Ok((bytes, (!mime.is_empty()).then(|| mime.to_string())));
    }
    let relative = uri_to_path(uri).map_err(|e| failed(e.to_string()))?;
    let Some(base) = base_dir else {
        return Err(failed("an external file, but no folder was given to find it in (pass the .gltf's path)".into()));
    };
    let path = base.join(relative);
    let bytes = std::fs::read(&path).map_err(|e| failed(format!("cannot read {}: {e}", path.display())))?;
    Ok((bytes, None))
}

/// Every buffer's bytes; `None` for meshopt fallback buffers, whose data is not in the file.
fn load_buffers(root: &json::Root, bin: Option<&[u8]>, base_dir: Option<&Path>) -> Result<Vec<Option<Vec<u8>>>, DecompressError> {
    let mut out = Vec::with_capacity(root.buffers.len());
    for (index, buffer) in root.buffers.iter().enumerate() {
        let others = buffer.extensions.as_ref().map(|e| &e.others);
        let fallback = meshopt_extension(others).is_some_and(|(_, v)| v.get("fallback").and_then(Value::as_bool) == Some(true));
        let data = match (&buffer.uri, bin) {
            // a fallback's bytes are never needed: every view into it is compressed elsewhere
            _ if fallback => None,
            (None, Some(bin)) if index == 0 => Some(bin.to_vec()),
            (None, _) => {
                return Err(DecompressError::MissingBuffer {
                    index,
                    reason: "it has no uri and is not the GLB's binary chunk".into(),
                });
            }
            (Some(uri), _) => Some(read_uri(uri, base_dir)?.0),
        };
        if let Some(data) = &data
            && (data.len() as u64) < buffer.byte_length.0
        {
            return Err(DecompressError::OutOfBounds {
                what: format!("buffer {index}"),
                detail: format!("it declares {} bytes but holds {}", buffer.byte_length.0, data.len()),
            });
        }
        out.push(data);
    }
    Ok(out)
}

/// A buffer view's bytes: decoded when meshopt-compressed, copied otherwise.
fn view_bytes(
    root: &json::Root,
    buffers: &[Option<Vec<u8>>],
    index: usize,
    report: &mut DecompressReport,
    budget: &mut Budget,
) -> Result<Vec<u8>, DecompressError> {
    let view = &root.buffer_views[index];
    let declared = view.byte_length.0;
    let buffer_of = |b: usize| -> Result<&Option<Vec<u8>>, DecompressError> {
        buffers.get(b).ok_or(DecompressError::BadIndex { what: format!("bufferView {index}"), kind: "buffer", index: b, len: buffers.len() })
    };
    if let Some((name, value)) = meshopt_extension(view.extensions.as_ref().map(|e| &e.others)) {
        let meshopt: MeshoptView = serde_json::from_value(value.clone())
            .map_err(|e| DecompressError::Meshopt { view: index, detail: format!("the {name} object is malformed ({e})") })?;
        budget.take(meshopt.decoded_len())?;
        let Some(source) = buffer_of(meshopt.buffer)? else {
            return Err(DecompressError::Meshopt {
                view: index,
                detail: format!("its compressed bytes are in buffer {}, a fallback buffer without data", meshopt.buffer),
            });
        };
        let compressed = slice(source, meshopt.byte_offset, meshopt.byte_length, || format!("bufferView {index}'s compressed data"))?;
        let mut decoded = meshopt_views::decode(&meshopt, compressed, name.starts_with("KHR"))
            .map_err(|detail| DecompressError::Meshopt { view: index, detail })?;
        if (decoded.len() as u64) < declared {
            return Err(DecompressError::Meshopt {
                view: index,
                detail: format!("it decodes to {} bytes, but the bufferView declares {declared}", decoded.len()),
            });
        }
        decoded.truncate(declared as usize);
        report.meshopt_views += 1;
        *report.meshopt_modes.entry(meshopt.mode.clone()).or_default() += 1;
        *report.meshopt_filters.entry(meshopt.filter_name().to_string()).or_default() += 1;
        return Ok(decoded);
    }
    budget.take(declared)?;
    let Some(data) = buffer_of(view.buffer.value())? else {
        return Err(DecompressError::MissingBuffer {
            index: view.buffer.value(),
            reason: format!("bufferView {index} points into this meshopt fallback buffer but is not compressed itself"),
        });
    };
    Ok(slice(data, view.byte_offset.map_or(0, |o| o.0), declared, || format!("bufferView {index}"))?.to_vec())
}

/// A new, tightly packed buffer view holding `data`; returns its index.
fn push_view(root: &mut json::Root, views: &mut Vec<Vec<u8>>, data: Vec<u8>, target: Option<Checked<json::buffer::Target>>) -> Index<json::buffer::View> {
    root.buffer_views.push(json::buffer::View {
        buffer: Index::new(0),
        byte_length: USize64(data.len() as u64),
        byte_offset: None,
        byte_stride: None,
        name: None,
        target,
        extensions: None,
        extras: Default::default(),
    });
    views.push(data);
    Index::new((root.buffer_views.len() - 1) as u32)
}

/// The accessors whose integer data Bevy's loader does not take: vertex positions, normals,
/// tangents and texture coordinates, morph target deltas, animation samplers.
fn accessors_to_convert(root: &json::Root) -> Vec<usize> {
    let mut out = Vec::new();
    for mesh in &root.meshes {
        for primitive in &mesh.primitives {
            for (semantic, accessor) in &primitive.attributes {
                if matches!(
                    semantic,
                    Checked::Valid(Semantic::Positions | Semantic::Normals | Semantic::Tangents | Semantic::TexCoords(_))
                ) {
                    out.push(accessor.value());
                }
            }
            for target in primitive.targets.iter().flatten() {
                out.extend([target.positions, target.normals, target.tangents].iter().flatten().map(|a| a.value()));
            }
        }
    }
    for animation in &root.animations {
        for sampler in &animation.samplers {
            out.extend([sampler.input.value(), sampler.output.value()]);
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

fn dequantize_accessors(
    root: &mut json::Root,
    views: &mut Vec<Vec<u8>>,
    report: &mut DecompressReport,
    budget: &mut Budget,
) -> Result<(), DecompressError> {
    for index in accessors_to_convert(root) {
        let len = root.accessors.len();
        let accessor = root.accessors.get(index).ok_or(DecompressError::BadIndex {
            what: "a mesh or animation".into(),
            kind: "accessor",
            index,
            len,
        })?;
        let bad = |detail: String| DecompressError::Accessor { accessor: index, detail };
        let component = match accessor.component_type {
            Checked::Valid(GenericComponentType(c)) => c,
            Checked::Invalid => return Err(bad("its componentType is not a glTF component type".into())),
        };
        if component == ComponentType::F32 {
            continue;
        }
        let Checked::Valid(ty) = accessor.type_ else { return Err(bad("its type is not a glTF accessor type".into())) };
        let (normalized, count) = (accessor.normalized, accessor.count.0 as usize);
        let floats_of = |view: usize, offset: u64, stride: Option<usize>, count: usize| -> Result<Vec<u8>, DecompressError> {
            let data = views.get(view).ok_or(DecompressError::BadIndex {
                what: format!("accessor {index}"),
                kind: "bufferView",
                index: view,
                len: views.len(),
            })?;
            dequantize::to_f32_elements(data, offset as usize, stride, count, component, ty, normalized).map_err(bad)
        };
        let base = match accessor.buffer_view {
            Some(view) if count > 0 => {
                let stride = root.buffer_views.get(view.value()).and_then(|v| v.byte_stride).map(|s| s.0);
                let target = root.buffer_views.get(view.value()).and_then(|v| v.target);
                Some((floats_of(view.value(), accessor.byte_offset.map_or(0, |o| o.0), stride, count)?, target))
            }
            _ => None,
        };
        let sparse_values = match &accessor.sparse {
            Some(sparse) if sparse.count.0 > 0 => {
                Some(floats_of(sparse.values.buffer_view.value(), sparse.values.byte_offset.0, None, sparse.count.0 as usize)?)
            }
            _ => None,
        };
        let (min, max) = (accessor.min.clone(), accessor.max.clone());
        if let Some((data, target)) = base {
            budget.take(data.len() as u64)?;
            let view = push_view(root, views, data, target);
            let accessor = &mut root.accessors[index];
            accessor.buffer_view = Some(view);
            accessor.byte_offset = None;
        }
        if let Some(data) = sparse_values {
            budget.take(data.len() as u64)?;
            let view = push_view(root, views, data, None);
            if let Some(sparse) = root.accessors[index].sparse.as_mut() {
                sparse.values.buffer_view = view;
                sparse.values.byte_offset = USize64(0);
            }
        }
        let accessor = &mut root.accessors[index];
        accessor.component_type = Checked::Valid(GenericComponentType(ComponentType::F32));
        accessor.normalized = false;
        accessor.min = min.map(|b| dequantize::convert_bound(&b, component, normalized));
        accessor.max = max.map(|b| dequantize::convert_bound(&b, component, normalized));
        report.dequantized_accessors += 1;
    }
    Ok(())
}

/// The media type of image bytes, from their magic.
fn image_mime(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        Some("image/png")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("image/jpeg")
    } else if bytes.starts_with(b"\xABKTX 20\xBB") {
        Some("image/ktx2")
    } else if webp::is_webp(bytes) {
        Some("image/webp")
    } else {
        None
    }
}

/// WebP images to PNG; images from URIs embedded.
fn convert_images(
    root: &mut json::Root,
    views: &mut Vec<Vec<u8>>,
    base_dir: Option<&Path>,
    report: &mut DecompressReport,
    budget: &mut Budget,
) -> Result<(), DecompressError> {
    for index in 0..root.images.len() {
        let (from_uri, bytes, uri_mime) = match (&root.images[index].buffer_view, &root.images[index].uri) {
            (Some(view), _) => {
                let data = views.get(view.value()).ok_or(DecompressError::BadIndex {
                    what: format!("image {index}"),
                    kind: "bufferView",
                    index: view.value(),
                    len: views.len(),
                })?;
                (false, data.clone(), None)
            }
            (None, Some(uri)) => {
                let (bytes, mime) = read_uri(uri, base_dir)?;
                (true, bytes, mime)
            }
            (None, None) => continue,
        };
        let (bytes, mime) = if webp::is_webp(&bytes) {
            let png = webp::webp_to_png(&bytes).map_err(|detail| DecompressError::Image { image: index, detail })?;
            report.webp_images += 1;
            (png, "image/png".to_string())
        } else if from_uri {
            let mime = image_mime(&bytes)
                .map(str::to_string)
                .or(uri_mime)
                .or_else(|| root.images[index].mime_type.as_ref().map(|m| m.0.clone()))
                .ok_or_else(|| DecompressError::Image { image: index, detail: "an image of unknown type (not PNG, JPEG, KTX2 or WebP)".into() })?;
            report.embedded_images += 1;
            (bytes, mime)
        } else {
            continue;
        };
        budget.take(bytes.len() as u64)?;
        let view = push_view(root, views, bytes, None);
        let image = &mut root.images[index];
        image.buffer_view = Some(view);
        image.uri = None;
        image.mime_type = Some(MimeType(mime));
    }
    Ok(())
}

/// Textures with `EXT_texture_webp` now use its image (converted to PNG) as their source.
fn point_textures_at_converted_images(root: &mut json::Root) -> Result<(), DecompressError> {
    let images = root.images.len();
    for (index, texture) in root.textures.iter_mut().enumerate() {
        let Some(extensions) = texture.extensions.as_mut() else { continue };
        let Some(webp) = extensions.others.remove(WEBP_EXTENSION) else { continue };
        let source = webp.get("source").and_then(Value::as_u64).ok_or_else(|| DecompressError::Json(format!(
            "texture {index}: the {WEBP_EXTENSION} object has no source image"
        )))? as usize;
        if source >= images {
            return Err(DecompressError::BadIndex { what: format!("texture {index}'s {WEBP_EXTENSION}"), kind: "image", index: source, len: images });
        }
        texture.source = Index::new(source as u32);
        if extensions.others.is_empty() {
            texture.extensions = None;
        }
    }
    Ok(())
}

/// Replaces the buffers with one (the GLB's binary chunk) holding every buffer view still used,
/// each aligned to 4 bytes, and renumbers the views. Returns the chunk.
fn lay_out_buffer(root: &mut json::Root, views: Vec<Vec<u8>>) -> Vec<u8> {
    let compact = root.extensions_used.iter().all(|e| VIEW_FREE_EXTENSIONS.contains(&e.as_str()));
    let mut used = vec![!compact; views.len()];
    let mut mark = |view: usize| {
        if let Some(u) = used.get_mut(view) {
            *u = true;
        }
    };
    for accessor in &root.accessors {
        accessor.buffer_view.iter().for_each(|v| mark(v.value()));
        if let Some(sparse) = &accessor.sparse {
            mark(sparse.indices.buffer_view.value());
            mark(sparse.values.buffer_view.value());
        }
    }
    root.images.iter().filter_map(|i| i.buffer_view).for_each(|v| mark(v.value()));
    let mut renumbered = vec![None; views.len()];
    let mut kept = Vec::new();
    let mut bin = Vec::new();
    let old_views = std::mem::take(&mut root.buffer_views);
    for (index, (mut view, data)) in old_views.into_iter().zip(views).enumerate() {
        if !used[index] {
            continue;
        }
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        view.buffer = Index::new(0);
        view.byte_offset = (!bin.is_empty()).then_some(USize64(bin.len() as u64));
        view.byte_length = USize64(data.len() as u64);
        if let Some(extensions) = view.extensions.as_mut() {
            for name in MESHOPT_EXTENSIONS {
                extensions.others.remove(name);
            }
            if extensions.others.is_empty() {
                view.extensions = None;
            }
        }
        bin.extend_from_slice(&data);
        renumbered[index] = Some(kept.len() as u32);
        kept.push(view);
    }
    root.buffer_views = kept;
    // Every reference was marked used above, so each has a new number.
    let renumber = |view: &mut Index<json::buffer::View>| {
        if let Some(Some(new)) = renumbered.get(view.value()) {
            *view = Index::new(*new);
        }
    };
    for accessor in &mut root.accessors {
        accessor.buffer_view.iter_mut().for_each(renumber);
        if let Some(sparse) = accessor.sparse.as_mut() {
            renumber(&mut sparse.indices.buffer_view);
            renumber(&mut sparse.values.buffer_view);
        }
    }
    root.images.iter_mut().filter_map(|i| i.buffer_view.as_mut()).for_each(renumber);
    let first = root.buffers.first().cloned();
    root.buffers = if root.buffer_views.is_empty() {
        Vec::new()
    } else {
        vec![json::Buffer {
            byte_length: USize64(bin.len() as u64),
            name: first.and_then(|b| b.name),
            uri: None,
            extensions: None,
            extras: Default::default(),
        }]
    };
    bin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn junk_and_truncated_containers_are_typed_errors() {
        assert!(matches!(decompress_gltf(b"", None), Err(DecompressError::NotGltf)));
        assert!(matches!(decompress_gltf(b"RIFF....", None), Err(DecompressError::NotGltf)));
        assert!(matches!(decompress_gltf(b"{ nope", None), Err(DecompressError::Json(_))));
        assert!(matches!(decompress_gltf(b"glTF\x02\0\0\0\xff\0\0\0", None), Err(DecompressError::Glb(_))));
        let err = decompress_gltf(br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"x.bin"}]}"#, None).unwrap_err();
        assert!(matches!(err, DecompressError::Resource { .. }), "{err}");
        let err = decompress_gltf(br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAA"}]}"#, None)
            .unwrap_err();
        assert!(matches!(err, DecompressError::Resource { .. } | DecompressError::OutOfBounds { .. }), "{err}");
    }

    #[test]
    fn bad_references_are_typed_errors() {
        let cases = [
            // a view past its buffer
            r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}],
               "bufferViews":[{"buffer":0,"byteLength":8}]}"#,
            // a view into a buffer that does not exist
            r#"{"asset":{"version":"2.0"},"bufferViews":[{"buffer":3,"byteLength":8}]}"#,
            // a meshopt view whose stride the codec cannot take
            r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},
               {"byteLength":12,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}],
               "bufferViews":[{"buffer":1,"byteLength":12,"extensions":{"EXT_meshopt_compression":
               {"buffer":0,"byteLength":4,"byteStride":6,"count":2,"mode":"ATTRIBUTES"}}}]}"#,
            // triangles whose count is not a multiple of 3 (meshoptimizer would abort on it)
            r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},
               {"byteLength":8,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}],
               "bufferViews":[{"buffer":1,"byteLength":8,"extensions":{"EXT_meshopt_compression":
               {"buffer":0,"byteLength":4,"byteStride":2,"count":4,"mode":"TRIANGLES"}}}]}"#,
            // a claim of gigabytes in a few bytes
            r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="},
               {"byteLength":8,"extensions":{"EXT_meshopt_compression":{"fallback":true}}}],
               "bufferViews":[{"buffer":1,"byteLength":8,"extensions":{"EXT_meshopt_compression":
               {"buffer":0,"byteLength":4,"byteStride":256,"count":4000000000,"mode":"ATTRIBUTES"}}}]}"#,
            // a quantized accessor past its view
            r#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":4,"uri":"data:application/octet-stream;base64,AAAAAA=="}],
               "bufferViews":[{"buffer":0,"byteLength":4}],
               "accessors":[{"bufferView":0,"componentType":5122,"count":4,"type":"VEC3"}],
               "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}]}"#,
            // an attribute naming a missing accessor
            r#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":7}}]}]}"#,
        ];
        for (i, json) in cases.iter().enumerate() {
            match decompress_gltf(json.as_bytes(), None) {
                Err(e) => println!("case {i}: {e}"),
                Ok(_) => panic!("case {i} decompressed"),
            }
        }
    }
}
