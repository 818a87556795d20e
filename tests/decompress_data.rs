//! `gltf_tools::decompress` on the shared characters (`$SKETCH_FACE_DATA/characters`): each test
//! compresses a copy in memory the way gltfpack would (quantized attributes and morph deltas
//! with a dequantizing node transform, octahedral normals, quaternion rotations, exponential
//! floats, meshopt-encoded buffer views with a fallback buffer, lossless WebP textures), checks
//! that Bevy's loader would refuse it, decompresses it and compares what the `gltf` crate reads
//! from the result with the original, within each quantization step.
//!
//! Without `SKETCH_FACE_DATA` every test prints "skipped: SKETCH_FACE_DATA not set" and returns;
//! with it set, a missing file is a failure.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::PathBuf;

use base64::Engine;
use bevy_sketch_face::gltf_tools::{DecompressError, decompress_gltf};
use bevy_sketch_face::rig::{GltfInspectError, inspect_gltf_bytes};
use gltf::json::accessor::{ComponentType, GenericComponentType, Type};
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, Index};
use serde_json::{Value, json};

mod common;

/// Loads `glb` with Bevy's own glTF loader in a headless app, binds it as a face character and
/// returns, per bound morph node, how many weights its `MorphWeights` holds (every target must
/// reach Bevy) — the check that the decompressed file is one Bevy 0.19 accepts.
fn loads_in_bevy(glb: &[u8], name: &str) -> Vec<usize> {
    use bevy::prelude::*;
    let dir = std::env::temp_dir().join(format!("bsf_decompressed_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("decompressed.glb"), glb).unwrap();
    let mut app = common::headless_app(&dir);
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset("decompressed.glb"));
    let character = app.world_mut().spawn((WorldAssetRoot(scene), bevy_sketch_face::runtime::FaceCharacter::default())).id();
    common::update_until(&mut app, "Bevy to load and bind the decompressed file", |world| {
        world.get::<bevy_sketch_face::runtime::FaceBinding>(character).is_some()
    });
    let binding = app.world().get::<bevy_sketch_face::runtime::FaceBinding>(character).unwrap();
    let counts = binding
        .nodes
        .iter()
        .map(|n| app.world().get::<bevy::mesh::morph::MorphWeights>(n.entity).unwrap().weights().len())
        .collect();
    std::fs::remove_dir_all(&dir).unwrap();
    counts
}

fn character(relative: &str) -> Option<PathBuf> {
    match std::env::var_os("SKETCH_FACE_DATA") {
        Some(root) => {
            let path = PathBuf::from(root).join("characters").join(relative);
            assert!(path.is_file(), "SKETCH_FACE_DATA is set but {} is missing", path.display());
            Some(path)
        }
        None => {
            println!("skipped: SKETCH_FACE_DATA not set");
            None
        }
    }
}

/// A glTF document and each buffer view's bytes, edited by the tests.
struct Asset {
    root: json::Root,
    views: Vec<Vec<u8>>,
    /// Per view: the meshopt encoding to apply (mode, stride, filter), if any.
    meshopt: BTreeMap<usize, (&'static str, usize, &'static str)>,
}

impl Asset {
    fn load(path: &PathBuf) -> Asset {
        let bytes = std::fs::read(path).unwrap();
        let (root, bin) = if bytes.starts_with(b"glTF") {
            let glb = gltf::binary::Glb::from_slice(&bytes).unwrap();
            (json::Root::from_slice(&glb.json).unwrap(), glb.bin.map(|b| b.into_owned()))
        } else {
            (json::Root::from_slice(&bytes).unwrap(), None)
        };
        assert_eq!(root.buffers.len(), 1, "the shared characters have one buffer");
        let buffer = match &root.buffers[0].uri {
            Some(uri) => base64::engine::general_purpose::STANDARD.decode(uri.split_once(',').unwrap().1).unwrap(),
            None => bin.unwrap(),
        };
        let views = root
            .buffer_views
            .iter()
            .map(|v| {
                let start = v.byte_offset.map_or(0, |o| o.0) as usize;
                buffer[start..start + v.byte_length.0 as usize].to_vec()
            })
            .collect();
        Asset { root, views, meshopt: BTreeMap::new() }
    }

    fn push_view(&mut self, data: Vec<u8>, stride: Option<usize>, target: Option<json::buffer::Target>) -> usize {
        self.root.buffer_views.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: USize64(data.len() as u64),
            byte_offset: None,
            byte_stride: stride.map(json::buffer::Stride),
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: Default::default(),
        });
        self.views.push(data);
        self.views.len() - 1
    }

    /// The float32 components of a dense, tightly packed accessor.
    fn floats(&self, accessor: usize) -> Vec<f32> {
        let a = &self.root.accessors[accessor];
        assert!(matches!(a.component_type, Checked::Valid(GenericComponentType(ComponentType::F32))));
        let view = &self.views[a.buffer_view.unwrap().value()];
        let start = a.byte_offset.map_or(0, |o| o.0) as usize;
        let n = a.count.0 as usize * multiplicity(a.type_.unwrap());
        view[start..start + 4 * n].chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
    }

    /// Replaces a float accessor's data (dense or sparse values) by integers from `quantize`
    /// (component type `ct`, `width` bytes, elements padded to `stride`).
    fn quantize(&mut self, accessor: usize, ct: ComponentType, normalized: bool, stride: usize, quantize: impl Fn(f32) -> i64) {
        let a = self.root.accessors[accessor].clone();
        let n = multiplicity(a.type_.unwrap());
        let width = match ct {
            ComponentType::I8 | ComponentType::U8 => 1,
            _ => 2,
        };
        let encode = |values: &[f32], stride: usize| -> Vec<u8> {
            let mut out = Vec::new();
            for element in values.chunks_exact(n) {
                let start = out.len();
                for &v in element {
                    let q = quantize(v);
                    match ct {
                        ComponentType::I8 => out.push(i8::try_from(q).expect("fits i8") as u8),
                        ComponentType::U8 => out.push(u8::try_from(q).expect("fits u8")),
                        ComponentType::I16 => out.extend(i16::try_from(q).expect("fits i16").to_le_bytes()),
                        ComponentType::U16 => out.extend(u16::try_from(q).expect("fits u16").to_le_bytes()),
                        _ => unreachable!(),
                    }
                }
                out.resize(start + stride.max(n * width), 0);
            }
            out
        };
        let convert_bound = |b: &Option<Value>| b.as_ref().map(|v| json!(v.as_array().unwrap().iter().map(|x| quantize(x.as_f64().unwrap() as f32)).collect::<Vec<_>>()));
        if let Some(sparse) = &a.sparse {
            let view = sparse.values.buffer_view.value();
            let start = sparse.values.byte_offset.0 as usize;
            let values: Vec<f32> = self.views[view][start..start + 4 * n * sparse.count.0 as usize]
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect();
            let new = self.push_view(encode(&values, n * width), None, None);
            let s = self.root.accessors[accessor].sparse.as_mut().unwrap();
            s.values.buffer_view = Index::new(new as u32);
            s.values.byte_offset = USize64(0);
        }
        if let Some(view) = a.buffer_view {
            let values = self.floats(accessor);
            let target = self.root.buffer_views[view.value()].target.map(|t| t.unwrap());
            let new = self.push_view(encode(&values, stride), Some(stride), target);
            self.root.accessors[accessor].buffer_view = Some(Index::new(new as u32));
            self.root.accessors[accessor].byte_offset = None;
        }
        let a = &mut self.root.accessors[accessor];
        a.component_type = Checked::Valid(GenericComponentType(ct));
        a.normalized = normalized;
        a.min = convert_bound(&a.min);
        a.max = convert_bound(&a.max);
    }

    /// Marks a view for meshopt encoding.
    fn compress_view(&mut self, view: usize, mode: &'static str, stride: usize, filter: &'static str) {
        self.meshopt.insert(view, (mode, stride, filter));
    }

    /// Marks every float or index view the codec can take: views of float accessors with a
    /// 4-byte-multiple element (ATTRIBUTES), primitive indices (TRIANGLES), sparse indices
    /// (INDICES). Views already marked keep their encoding.
    fn compress_the_rest(&mut self) {
        let mut element = BTreeMap::new();
        for a in &self.root.accessors {
            let size = component_size(a.component_type.unwrap().0) * multiplicity(a.type_.unwrap());
            if let Some(v) = a.buffer_view {
                element.entry(v.value()).or_insert(size);
            }
            if let Some(sparse) = &a.sparse {
                element.entry(sparse.values.buffer_view.value()).or_insert(size);
            }
        }
        let mut triangles = Vec::new();
        for mesh in &self.root.meshes {
            for p in &mesh.primitives {
                if let Some(i) = p.indices {
                    triangles.push(self.root.accessors[i.value()].clone());
                }
            }
        }
        for a in triangles {
            let stride = component_size(a.component_type.unwrap().0);
            let view = a.buffer_view.unwrap().value();
            // only views that hold exactly one accessor from their start
            if a.byte_offset.map_or(0, |o| o.0) == 0 && self.views[view].len() == a.count.0 as usize * stride {
                self.meshopt.entry(view).or_insert(("TRIANGLES", stride, "NONE"));
            }
            element.remove(&view);
        }
        let sparse_indices: Vec<(usize, usize)> = self
            .root
            .accessors
            .iter()
            .filter_map(|a| a.sparse.as_ref())
            .map(|s| (s.indices.buffer_view.value(), component_size(s.indices.component_type.unwrap().0)))
            .collect();
        for (view, stride) in sparse_indices {
            if stride >= 2 {
                self.meshopt.entry(view).or_insert(("INDICES", stride, "NONE"));
            }
        }
        for (view, size) in element {
            let stride = self.root.buffer_views[view].byte_stride.map_or(size, |s| s.0);
            if stride.is_multiple_of(4) && self.views[view].len().is_multiple_of(stride) {
                self.meshopt.entry(view).or_insert(("ATTRIBUTES", stride, "NONE"));
            }
        }
    }

    /// The GLB: compressed bytes, images and uncompressed views in buffer 0, the meshopt views
    /// in the fallback buffer 1 (no data).
    fn into_glb(mut self, extensions: &[&str]) -> (Vec<u8>, usize) {
        let mut bin = Vec::new();
        let mut fallback_len = 0u64;
        let mut compressed_views = 0;
        for (index, data) in self.views.iter().enumerate() {
            while bin.len() % 4 != 0 {
                bin.push(0);
            }
            let view = &mut self.root.buffer_views[index];
            if let Some(&(mode, stride, filter)) = self.meshopt.get(&index) {
                let count = data.len() / stride;
                let encoded = match mode {
                    "ATTRIBUTES" => encode_attributes(data, stride),
                    "TRIANGLES" => meshopt::encode_index_buffer(&indices(data, stride), usize::MAX >> 1).unwrap(),
                    "INDICES" => meshopt::encode_index_sequence(&indices(data, stride), usize::MAX >> 1).unwrap(),
                    _ => unreachable!(),
                };
                fallback_len = fallback_len.div_ceil(4) * 4;
                let mut ext = json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": encoded.len(), "byteStride": stride, "count": count, "mode": mode});
                if filter != "NONE" {
                    ext["filter"] = json!(filter);
                }
                view.buffer = Index::new(1);
                view.byte_offset = Some(USize64(fallback_len));
                view.extensions = Some(serde_json::from_value(json!({"EXT_meshopt_compression": ext})).unwrap());
                fallback_len += data.len() as u64;
                bin.extend_from_slice(&encoded);
                compressed_views += 1;
            } else {
                view.buffer = Index::new(0);
                view.byte_offset = Some(USize64(bin.len() as u64));
                bin.extend_from_slice(data);
            }
        }
        self.root.buffers = vec![json::Buffer {
            byte_length: USize64(bin.len() as u64),
            name: None,
            uri: None,
            extensions: None,
            extras: Default::default(),
        }];
        if fallback_len > 0 {
            self.root.buffers.push(json::Buffer {
                byte_length: USize64(fallback_len),
                name: None,
                uri: None,
                extensions: Some(serde_json::from_value(json!({"EXT_meshopt_compression": {"fallback": true}})).unwrap()),
                extras: Default::default(),
            });
        }
        for e in extensions {
            self.root.extensions_used.push(e.to_string());
            self.root.extensions_required.push(e.to_string());
        }
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
            json: Cow::Owned(self.root.to_vec().unwrap()),
            bin: Some(Cow::Owned(bin)),
        };
        (glb.to_vec().unwrap(), compressed_views)
    }
}

fn component_size(ct: ComponentType) -> usize {
    match ct {
        ComponentType::I8 | ComponentType::U8 => 1,
        ComponentType::I16 | ComponentType::U16 => 2,
        _ => 4,
    }
}

fn multiplicity(ty: Type) -> usize {
    match ty {
        Type::Scalar => 1,
        Type::Vec2 => 2,
        Type::Vec3 => 3,
        Type::Vec4 | Type::Mat2 => 4,
        Type::Mat3 => 9,
        Type::Mat4 => 16,
    }
}

fn indices(data: &[u8], stride: usize) -> Vec<u32> {
    data.chunks_exact(stride)
        .map(|b| if stride == 2 { u16::from_le_bytes([b[0], b[1]]) as u32 } else { u32::from_le_bytes([b[0], b[1], b[2], b[3]]) })
        .collect()
}

/// meshopt-encodes elements of `stride` bytes (as u32 words, which keeps the byte layout).
fn encode_attributes(data: &[u8], stride: usize) -> Vec<u8> {
    macro_rules! by_stride {
        ($($n:literal)*) => {
            match stride / 4 {
                $($n => {
                    let elements: Vec<[u32; $n]> = data
                        .chunks_exact(stride)
                        .map(|e| std::array::from_fn(|k| u32::from_le_bytes([e[4 * k], e[4 * k + 1], e[4 * k + 2], e[4 * k + 3]])))
                        .collect();
                    meshopt::encode_vertex_buffer(&elements).unwrap()
                })*
                other => panic!("test stride {other} words"),
            }
        };
    }
    by_stride!(1 2 3 4 5 6 7 8 16)
}

/// What the `gltf` crate (Bevy's glTF reader) reads from a GLB: per primitive the positions,
/// normals, first texture coordinates, triangles (each as its smallest rotation: the meshopt
/// index codec may rotate a triangle, keeping its winding) and morph deltas.
#[derive(Debug, Default)]
struct Read {
    positions: Vec<Vec<[f32; 3]>>,
    normals: Vec<Vec<[f32; 3]>>,
    uvs: Vec<Vec<[f32; 2]>>,
    triangles: Vec<Vec<[u32; 3]>>,
    morph_positions: Vec<Vec<Vec<[f32; 3]>>>,
    morph_normals: Vec<Vec<Vec<[f32; 3]>>>,
    rotations: Vec<[f32; 4]>,
    weights: Vec<f32>,
}

fn read(glb: &[u8]) -> (gltf::Document, Read) {
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(glb).expect("the gltf crate reads the file");
    let buffers = gltf::import_buffers(&document, None, blob).expect("buffers");
    let mut out = Read::default();
    for mesh in document.meshes() {
        for p in mesh.primitives() {
            let r = p.reader(|b| Some(&buffers[b.index()]));
            out.positions.push(r.read_positions().map(|i| i.collect()).unwrap_or_default());
            out.normals.push(r.read_normals().map(|i| i.collect()).unwrap_or_default());
            out.uvs.push(r.read_tex_coords(0).map(|i| i.into_f32().collect()).unwrap_or_default());
            let t: Vec<u32> = r.read_indices().map(|i| i.into_u32().collect()).unwrap_or_default();
            out.triangles.push(
                t.chunks_exact(3)
                    .map(|t| (0..3).map(|k| [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]).min().unwrap())
                    .collect(),
            );
            let (mut mp, mut mn) = (Vec::new(), Vec::new());
            for (p, n, _) in r.read_morph_targets() {
                mp.push(p.map(|i| i.collect()).unwrap_or_default());
                mn.push(n.map(|i| i.collect()).unwrap_or_default());
            }
            out.morph_positions.push(mp);
            out.morph_normals.push(mn);
        }
    }
    for animation in document.animations() {
        for channel in animation.channels() {
            let r = channel.reader(|b| Some(&buffers[b.index()]));
            match r.read_outputs().unwrap() {
                gltf::animation::util::ReadOutputs::Rotations(q) => out.rotations.extend(q.into_f32()),
                gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => out.weights.extend(w.into_f32()),
                _ => {}
            }
        }
    }
    (document, out)
}

fn worst3(a: &[Vec<[f32; 3]>], b: &[Vec<[f32; 3]>], map: impl Fn([f32; 3]) -> [f32; 3]) -> f32 {
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f32;
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.len(), y.len());
        for (p, q) in x.iter().zip(y) {
            let q = map(*q);
            for k in 0..3 {
                worst = worst.max((p[k] - q[k]).abs());
            }
        }
    }
    worst
}

fn decoded_extensions_are_gone(glb: &[u8]) {
    let glb = gltf::binary::Glb::from_slice(glb).unwrap();
    let root: Value = serde_json::from_slice(&glb.json).unwrap();
    for list in ["extensionsUsed", "extensionsRequired"] {
        for e in root.get(list).and_then(Value::as_array).into_iter().flatten() {
            let e = e.as_str().unwrap();
            assert!(!["EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp"].contains(&e), "{list} still has {e}");
        }
    }
    let text = String::from_utf8_lossy(&glb.json);
    assert!(!text.contains("EXT_meshopt_compression") && !text.contains("EXT_texture_webp"), "no extension object is left");
}

fn pixels_rgba(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf.chunks_exact(3).flat_map(|p| [p[0], p[1], p[2], 255]).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).flat_map(|p| [p[0], p[0], p[0], p[1]]).collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g, 255]).collect(),
        other => panic!("{other:?}"),
    };
    (info.width, info.height, rgba)
}

/// MorphStressTest: quantized positions (int16 on a grid, dequantized by the node's scale and
/// translation), octahedral int8 normals, uint16 texture coordinates, int16 morph deltas,
/// exponential-filtered animation weights, meshopt on every view, three WebP textures.
#[test]
fn morph_stress_test_decompresses_to_its_geometry_and_textures() {
    let Some(path) = character("morph_stress_test/MorphStressTest.gltf") else { return };
    let original_glb = {
        let a = Asset::load(&path);
        let (glb, _) = Asset { meshopt: BTreeMap::new(), ..a }.into_glb(&[]);
        glb
    };
    let (_, original) = read(&original_glb);
    let mut asset = Asset::load(&path);
    let node = &asset.root.nodes[0];
    assert!(node.translation.is_none() && node.scale.is_none() && node.matrix.is_none(), "the node starts untransformed");
    // One grid for positions and deltas: the largest magnitude over both maps to 32000.
    let primitives: Vec<json::mesh::Primitive> = asset.root.meshes[0].primitives.clone();
    let mut largest = 0.0f32;
    for p in &primitives {
        largest = largest.max(asset.floats(p.attributes[&Checked::Valid(json::mesh::Semantic::Positions)].value()).iter().fold(0.0, |m, v| m.max(v.abs())));
        for t in p.targets.iter().flatten() {
            largest = largest.max(asset.floats(t.positions.unwrap().value()).iter().fold(0.0, |m, v| m.max(v.abs())));
        }
    }
    let step = largest / 32000.0;
    asset.root.nodes[0].scale = Some([step; 3]);
    let mut quantized = 0;
    let mut first_uv_steps = Vec::new();
    for p in &primitives {
        use json::mesh::Semantic::*;
        let position = p.attributes[&Checked::Valid(Positions)].value();
        asset.quantize(position, ComponentType::I16, false, 8, |v| (v / step).round() as i64);
        let pos_view = asset.root.accessors[position].buffer_view.unwrap().value();
        asset.compress_view(pos_view, "ATTRIBUTES", 8, "NONE");
        // normals: octahedral, int8 (the filter writes x, y, 1 and keeps w)
        let normal = p.attributes[&Checked::Valid(Normals)].value();
        let n = asset.floats(normal);
        let unit: Vec<[f32; 4]> = n.chunks_exact(3).map(|v| [v[0], v[1], v[2], 0.0]).collect();
        let oct: Vec<[i8; 4]> = meshopt::encode_filter_oct(&unit, 8);
        let view = asset.push_view(oct.iter().flatten().map(|&x| x as u8).collect(), Some(4), Some(json::buffer::Target::ArrayBuffer));
        asset.compress_view(view, "ATTRIBUTES", 4, "OCTAHEDRAL");
        let a = &mut asset.root.accessors[normal];
        a.buffer_view = Some(Index::new(view as u32));
        a.component_type = Checked::Valid(GenericComponentType(ComponentType::I8));
        a.normalized = true;
        // Texture coordinates in 0..1 as normalized uint16; tiled ones (primitive 0's first set
        // spans -6..7) as int16 on their own grid (a quantizer would add KHR_texture_transform
        // to the materials, which decompress keeps as they are).
        let mut uv_steps = Vec::new();
        for uv in [TexCoords(0), TexCoords(1)] {
            let accessor = p.attributes[&Checked::Valid(uv)].value();
            let values = asset.floats(accessor);
            if values.iter().all(|v| (0.0..=1.0).contains(v)) {
                asset.quantize(accessor, ComponentType::U16, true, 4, |v| (v * 65535.0).round() as i64);
                uv_steps.push(None);
            } else {
                let uv_step = values.iter().fold(0.0f32, |m, v| m.max(v.abs())) / 32000.0;
                asset.quantize(accessor, ComponentType::I16, false, 4, |v| (v / uv_step).round() as i64);
                uv_steps.push(Some(uv_step));
            }
        }
        first_uv_steps.push(uv_steps[0]);
        for t in p.targets.iter().flatten() {
            asset.quantize(t.positions.unwrap().value(), ComponentType::I16, false, 8, |v| (v / step).round() as i64);
            asset.quantize(t.normals.unwrap().value(), ComponentType::I16, true, 8, |v| (v * 32767.0).round() as i64);
            quantized += 2;
        }
        quantized += 4;
    }
    // Animation weights: floats through the exponential filter (mantissa of 15 bits).
    let weight_outputs: Vec<usize> = asset.root.animations.iter().flat_map(|a| a.samplers.iter().map(|s| s.output.value())).collect();
    for output in weight_outputs {
        let values = asset.floats(output);
        let encoded = meshopt::encode_filter_exp::<1>(&values.iter().map(|&v| [v]).collect::<Vec<_>>(), 15, meshopt::EncodeExpMode::Separate);
        let view = asset.push_view(encoded.iter().flat_map(|e| e[0].to_le_bytes()).collect(), None, None);
        asset.compress_view(view, "ATTRIBUTES", 4, "EXPONENTIAL");
        asset.root.accessors[output].buffer_view = Some(Index::new(view as u32));
        asset.root.accessors[output].byte_offset = None;
    }
    // Textures: the PNGs as lossless WebP, with no fallback image.
    let mut originals = Vec::new();
    for i in 0..asset.root.images.len() {
        let view = asset.root.images[i].buffer_view.unwrap().value();
        let (w, h, rgba) = pixels_rgba(&asset.views[view]);
        let mut webp = Vec::new();
        image_webp::WebPEncoder::new(&mut webp).encode(&rgba, w, h, image_webp::ColorType::Rgba8).unwrap();
        asset.views[view] = webp;
        asset.root.images[i].mime_type = Some(json::image::MimeType("image/webp".into()));
        originals.push((w, h, rgba));
    }
    for t in &mut asset.root.textures {
        let source = t.source.value();
        t.source = Index::new(u32::MAX); // absent: WebP only
        t.extensions = Some(serde_json::from_value(json!({"EXT_texture_webp": {"source": source}})).unwrap());
    }
    asset.compress_the_rest();
    let (compressed, compressed_views) = asset.into_glb(&["EXT_meshopt_compression", "KHR_mesh_quantization", "EXT_texture_webp"]);
    assert!(
        matches!(inspect_gltf_bytes(&compressed), Err(GltfInspectError::UnsupportedExtension { .. })),
        "Bevy's loader would refuse the compressed file"
    );

    let out = decompress_gltf(&compressed, None).expect("decompresses");
    let report = &out.report;
    println!("{report:?}");
    assert_eq!(report.meshopt_views, compressed_views);
    assert!(report.meshopt_filters["OCTAHEDRAL"] >= 2 && report.meshopt_filters["EXPONENTIAL"] == 3, "{report:?}");
    assert!(report.meshopt_modes.contains_key("TRIANGLES"), "{report:?}");
    assert_eq!(report.dequantized_accessors, quantized);
    assert_eq!(report.webp_images, 3);
    assert!(report.still_required.is_empty());
    decoded_extensions_are_gone(&out.glb);
    let targets = inspect_gltf_bytes(&out.glb).expect("loadable: no required extension left");
    assert_eq!(targets.meshes[0].names, (1..=8).map(|k| format!("Key {k}")).collect::<Vec<_>>(), "targetNames kept");

    let (document, decoded) = read(&out.glb);
    assert_eq!(document.nodes().next().unwrap().transform().decomposed().2, [step; 3], "the dequantizing node scale is kept");
    assert_eq!(document.animations().count(), 3);
    let scale = |q: [f32; 3]| q.map(|c| c * step);
    let position_error = worst3(&original.positions, &decoded.positions, scale);
    assert!(position_error <= step * 0.5 + 1e-6, "positions within half a step ({step}): {position_error}");
    let normal_error = worst3(&original.normals, &decoded.normals, |n| n);
    // 8-bit octahedral: about 1/127 of the octahedron's side, under 0.02 per component
    assert!(normal_error < 0.02, "normals: {normal_error}");
    for ((a, b), uv_step) in original.uvs.iter().zip(&decoded.uvs).zip(&first_uv_steps) {
        assert_eq!(a.len(), b.len());
        let (scale, tolerance) = uv_step.map_or((1.0, 0.5 / 65535.0), |s| (s, s * 0.5));
        let uv_error = a.iter().zip(b).map(|(a, b)| (a[0] - b[0] * scale).abs().max((a[1] - b[1] * scale).abs())).fold(0.0, f32::max);
        assert!(uv_error <= tolerance + 1e-6, "texture coordinates: {uv_error} (step {uv_step:?})");
    }
    assert_eq!(original.triangles, decoded.triangles, "indices (up to the codec's rotation of each triangle)");
    for (p, (a, b)) in original.morph_positions.iter().zip(&decoded.morph_positions).enumerate() {
        assert_eq!(a.len(), 8, "primitive {p}: every morph target");
        let delta_error = worst3(a, b, scale);
        assert!(delta_error <= step * 0.5 + 1e-6, "primitive {p} morph positions: {delta_error}");
        let normal_delta_error = worst3(&original.morph_normals[p], &decoded.morph_normals[p], |n| n);
        assert!(normal_delta_error <= 0.5 / 32767.0 + 1e-7, "primitive {p} morph normals: {normal_delta_error}");
    }
    let weight_error = original.weights.iter().zip(&decoded.weights).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert_eq!(original.weights.len(), decoded.weights.len());
    assert!(weight_error <= 1.0 / (1 << 14) as f32, "animation weights (15-bit mantissa): {weight_error}");
    // Textures: PNG again, pixel for pixel.
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(&out.glb).unwrap();
    let blob = blob.unwrap();
    for (image, (w, h, rgba)) in document.images().zip(&originals) {
        let gltf::image::Source::View { view, mime_type } = image.source() else { panic!("embedded") };
        assert_eq!(mime_type, "image/png");
        let png_bytes = &blob[view.offset()..view.offset() + view.length()];
        assert_eq!(&pixels_rgba(png_bytes), &(*w, *h, rgba.clone()), "image {}", image.index());
    }
    assert!(document.textures().all(|t| t.source().index() < 3));
    assert_eq!(loads_in_bevy(&out.glb, "morph"), vec![8], "Bevy loads it with every morph target");
}

/// The ICT head (14,062 vertices, 53 sparse morph targets): int16 positions under the face
/// node's scale, 16-bit octahedral normals, the sparse morph position deltas as normalized int16
/// (they stay sparse; the normal deltas reach 1.97, outside what a normalized integer holds, and
/// stay float), meshopt TRIANGLES for the faces and INDICES for the sparse indices.
#[test]
fn ict_head_decompresses_with_every_morph_target() {
    let Some(path) = character("ict_face/ict_face_arkit53.glb") else { return };
    let original_bytes = std::fs::read(&path).unwrap();
    let (_, original) = read(&original_bytes);
    let mut asset = Asset::load(&path);
    let face_node = asset.root.nodes.iter().position(|n| n.mesh.is_some_and(|m| m.value() == 0)).unwrap();
    assert!(asset.root.nodes[face_node].translation.is_none() && asset.root.nodes[face_node].scale.is_none());
    let p = asset.root.meshes[0].primitives[0].clone();
    let position = p.attributes[&Checked::Valid(json::mesh::Semantic::Positions)].value();
    let largest = asset.floats(position).iter().fold(0.0f32, |m, v| m.max(v.abs()));
    let step = largest / 32000.0;
    asset.root.nodes[face_node].scale = Some([step; 3]);
    asset.quantize(position, ComponentType::I16, false, 8, |v| (v / step).round() as i64);
    let normal = p.attributes[&Checked::Valid(json::mesh::Semantic::Normals)].value();
    let n = asset.floats(normal);
    let unit: Vec<[f32; 4]> = n.chunks_exact(3).map(|v| [v[0], v[1], v[2], 0.0]).collect();
    let oct: Vec<[i16; 4]> = meshopt::encode_filter_oct(&unit, 16);
    let view = asset.push_view(oct.iter().flatten().flat_map(|x| x.to_le_bytes()).collect(), Some(8), Some(json::buffer::Target::ArrayBuffer));
    asset.compress_view(view, "ATTRIBUTES", 8, "OCTAHEDRAL");
    let a = &mut asset.root.accessors[normal];
    a.buffer_view = Some(Index::new(view as u32));
    a.component_type = Checked::Valid(GenericComponentType(ComponentType::I16));
    a.normalized = true;
    for t in p.targets.iter().flatten() {
        let accessor = t.positions.unwrap().value();
        let s = asset.root.accessors[accessor].sparse.clone().expect("ICT's morph targets are sparse");
        let start = s.values.byte_offset.0 as usize;
        let values = &asset.views[s.values.buffer_view.value()][start..start + 12 * s.count.0 as usize];
        let largest = values.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]).abs()).fold(0.0, f32::max);
        assert!(largest <= 1.0, "normalized deltas need |delta| <= 1, found {largest}");
        asset.quantize(accessor, ComponentType::I16, true, 6, |v| (v * 32767.0).round() as i64);
    }
    asset.compress_the_rest();
    let (compressed, compressed_views) = asset.into_glb(&["EXT_meshopt_compression", "KHR_mesh_quantization"]);
    println!("ICT: {} bytes compressed from {}", compressed.len(), original_bytes.len());

    let out = decompress_gltf(&compressed, None).expect("decompresses");
    println!("{:?}", out.report);
    assert_eq!(out.report.meshopt_views, compressed_views);
    assert!(out.report.meshopt_modes["INDICES"] >= 53 && out.report.meshopt_modes["TRIANGLES"] >= 1, "{:?}", out.report);
    assert_eq!(out.report.dequantized_accessors, 2 + 53);
    decoded_extensions_are_gone(&out.glb);
    let names = inspect_gltf_bytes(&out.glb).unwrap().all_names();
    assert_eq!(names, inspect_gltf_bytes(&original_bytes).unwrap().all_names());
    assert_eq!(names.len(), 53);
    let (document, decoded) = read(&out.glb);
    assert!(document.accessors().filter(|a| a.sparse().is_some()).count() >= 2 * 53, "morph targets stay sparse");
    let scale = |q: [f32; 3]| q.map(|c| c * step);
    let face = |r: &Read| (r.positions[..1].to_vec(), r.normals[..1].to_vec());
    let ((op, on), (dp, dn)) = (face(&original), face(&decoded));
    let position_error = worst3(&op, &dp, scale);
    assert!(position_error <= step * 0.5 + 1e-7, "positions within half a step ({step} m): {position_error}");
    let normal_error = worst3(&on, &dn, |n| n);
    assert!(normal_error < 2e-4, "16-bit octahedral normals: {normal_error}");
    // the eyes stayed float and meshopt-lossless
    assert_eq!(original.positions[1..], decoded.positions[1..]);
    assert_eq!(original.triangles, decoded.triangles);
    assert_eq!(decoded.morph_positions[0].len(), 53);
    let delta_error = worst3(&original.morph_positions[0], &decoded.morph_positions[0], |d| d);
    assert!(delta_error <= 0.5 / 32767.0 + 1e-7, "morph position deltas: {delta_error}");
    assert_eq!(original.morph_normals, decoded.morph_normals, "float normal deltas: meshopt is lossless");
    assert_eq!(loads_in_bevy(&out.glb, "ict"), vec![53], "Bevy loads it with every morph target");
}

/// RobotExpressive (skinned, 14 animations): rotations as 16-bit quaternions through the
/// QUATERNION filter, everything else meshopt-coded; skins, joints and animations survive.
#[test]
fn robot_expressive_keeps_its_skins_and_animations() {
    let Some(path) = character("robot_expressive/RobotExpressive.glb") else { return };
    let original_bytes = std::fs::read(&path).unwrap();
    let (original_document, original) = read(&original_bytes);
    let mut asset = Asset::load(&path);
    let rotation_outputs: Vec<usize> = asset
        .root
        .animations
        .iter()
        .flat_map(|a| a.channels.iter().filter(|c| c.target.path == Checked::Valid(json::animation::Property::Rotation)).map(|c| a.samplers[c.sampler.value()].output.value()))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    assert!(!rotation_outputs.is_empty());
    for output in &rotation_outputs {
        let q: Vec<[f32; 4]> = asset.floats(*output).chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        let encoded = meshopt::encode_filter_quat(&q, 16);
        let view = asset.push_view(encoded.iter().flatten().flat_map(|x| x.to_le_bytes()).collect(), None, None);
        asset.compress_view(view, "ATTRIBUTES", 8, "QUATERNION");
        let a = &mut asset.root.accessors[*output];
        a.buffer_view = Some(Index::new(view as u32));
        a.byte_offset = None;
        a.component_type = Checked::Valid(GenericComponentType(ComponentType::I16));
        a.normalized = true;
    }
    asset.compress_the_rest();
    let (compressed, _) = asset.into_glb(&["EXT_meshopt_compression", "KHR_mesh_quantization"]);
    let out = decompress_gltf(&compressed, None).expect("decompresses");
    println!("{:?}", out.report);
    assert_eq!(out.report.meshopt_filters["QUATERNION"], rotation_outputs.len());
    assert_eq!(out.report.dequantized_accessors, rotation_outputs.len());
    let (document, decoded) = read(&out.glb);
    assert_eq!(document.skins().count(), original_document.skins().count());
    assert_eq!(document.animations().count(), 14);
    let names = |d: &gltf::Document| d.animations().map(|a| a.name().unwrap_or("").to_string()).collect::<Vec<_>>();
    assert_eq!(names(&document), names(&original_document));
    assert_eq!(original.positions, decoded.positions, "meshopt is lossless on float attributes");
    assert_eq!(original.triangles, decoded.triangles);
    assert_eq!(original.rotations.len(), decoded.rotations.len());
    // 16-bit quaternion components; q and -q are the same rotation
    let mut worst = 0.0f32;
    for (a, b) in original.rotations.iter().zip(&decoded.rotations) {
        let sign = if a.iter().zip(b).map(|(x, y)| x * y).sum::<f32>() < 0.0 { -1.0 } else { 1.0 };
        for k in 0..4 {
            worst = worst.max((a[k] - sign * b[k]).abs());
        }
    }
    assert!(worst < 1e-3, "rotations: {worst}");
    let joints = |d: &gltf::Document| d.skins().map(|s| s.joints().map(|j| j.index()).collect::<Vec<_>>()).collect::<Vec<_>>();
    assert_eq!(joints(&document), joints(&original_document));
    assert_eq!(loads_in_bevy(&out.glb, "robot"), vec![3, 3, 3], "Bevy loads it with every morph target");
}

/// Damaged compressed files (cut, or with the compressed bytes overwritten) are typed errors.
#[test]
fn damaged_compressed_files_are_typed_errors() {
    let Some(path) = character("morph_stress_test/MorphStressTest.gltf") else { return };
    let mut asset = Asset::load(&path);
    asset.compress_the_rest();
    let (compressed, _) = asset.into_glb(&["EXT_meshopt_compression"]);
    assert!(decompress_gltf(&compressed, None).is_ok());
    for cut in [compressed.len() / 2, compressed.len() - 7, 30] {
        let err = decompress_gltf(&compressed[..cut], None).unwrap_err();
        println!("cut at {cut}: {err}");
        assert!(matches!(err, DecompressError::Glb(_) | DecompressError::Json(_)), "{err}");
    }
    // Overwrite the BIN chunk's compressed bytes: every meshopt stream header becomes 0xFF.
    let glb = gltf::binary::Glb::from_slice(&compressed).unwrap();
    let json_len = glb.json.len();
    let bin_start = 12 + 8 + json_len.div_ceil(4) * 4 + 8;
    let mut damaged = compressed.clone();
    for b in &mut damaged[bin_start..] {
        *b = 0xFF;
    }
    let err = decompress_gltf(&damaged, None).unwrap_err();
    println!("{err}");
    assert!(matches!(err, DecompressError::Meshopt { .. } | DecompressError::Image { .. }), "{err}");
}
