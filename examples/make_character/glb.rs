//! Writes the character as a binary glTF (`.glb`) with the `gltf` crate's JSON types.
//!
//! Each [`Part`] becomes one node with one mesh; each material group of the part becomes one
//! primitive with its own compacted vertex arrays. Blend shapes are stored as sparse accessors
//! (only the vertices a target moves), POSITION and NORMAL deltas sharing one index list, and
//! their names go into `mesh.extras.targetNames` (the convention Bevy and most tools read).
//! Everything is emitted in a fixed order, so the bytes only depend on the input.

use gltf::json::{
    self, Accessor, Index, Mesh, Node, Root, Scene, Value,
    accessor::{ComponentType, GenericComponentType, Type, sparse},
    buffer::{Target as ViewTarget, View},
    mesh::{Mode, MorphTarget, Primitive, Semantic},
    validation::{Checked, USize64},
};
use std::collections::BTreeMap;

use super::math::V3;
use super::mesh::MeshData;

/// A glTF metallic-roughness material.
pub struct MaterialDef {
    pub name: &'static str,
    /// Linear RGBA.
    pub base_color: [f32; 4],
    pub metallic: f32,
    pub roughness: f32,
    /// Drawn without lighting (`KHR_materials_unlit`); viewers without the extension light it.
    pub unlit: bool,
}

/// One blend shape of a part: per-vertex deltas over the part's whole vertex set.
pub struct Target {
    pub name: &'static str,
    pub positions: Vec<V3>,
    pub normals: Vec<V3>,
}

/// One node of the character.
pub struct Part {
    pub name: &'static str,
    pub mesh: MeshData,
    pub normals: Vec<V3>,
    pub targets: Vec<Target>,
}

/// Deltas below these sizes are treated as zero (and left out of the sparse lists).
pub const POSITION_EPSILON: f32 = 1e-6;
pub const NORMAL_EPSILON: f32 = 2e-3;

struct Bin {
    data: Vec<u8>,
}

impl Bin {
    fn view(&mut self, root: &mut Root, bytes: &[u8], target: Option<ViewTarget>) -> Index<View> {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let offset = self.data.len();
        self.data.extend_from_slice(bytes);
        root.push(View {
            buffer: Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: None,
        })
    }
}

fn f32_bytes(values: impl Iterator<Item = [f32; 3]>) -> Vec<u8> {
    let mut out = Vec::new();
    for v in values {
        for c in v {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    out
}

fn min_max(values: &[[f32; 3]]) -> (Value, Value) {
    let mut lo = [f32::INFINITY; 3];
    let mut hi = [f32::NEG_INFINITY; 3];
    for v in values {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    (Value::from(lo.to_vec()), Value::from(hi.to_vec()))
}

fn accessor(
    view: Option<Index<View>>,
    count: usize,
    component: ComponentType,
    type_: Type,
    min_max: Option<(Value, Value)>,
    sparse: Option<sparse::Sparse>,
) -> Accessor {
    let (min, max) = match min_max {
        Some((a, b)) => (Some(a), Some(b)),
        None => (None, None),
    };
    Accessor {
        buffer_view: view,
        byte_offset: view.map(|_| USize64(0)),
        count: USize64(count as u64),
        component_type: Checked::Valid(GenericComponentType(component)),
        extensions: None,
        extras: None,
        type_: Checked::Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse,
    }
}

/// A VEC3 float accessor of `count` elements, zero except for `entries` (sorted by index).
fn sparse_accessor(
    root: &mut Root,
    bin: &mut Bin,
    count: usize,
    wide: bool,
    entries: &[(u32, [f32; 3])],
    with_bounds: bool,
) -> Index<Accessor> {
    // glTF requires at least one sparse entry: an all-zero shape stores one explicit zero.
    let zero = [(0u32, [0.0f32; 3])];
    let entries = if entries.is_empty() { &zero[..] } else { entries };
    let mut index_bytes = Vec::new();
    for &(k, _) in entries {
        if wide {
            index_bytes.extend_from_slice(&k.to_le_bytes());
        } else {
            index_bytes.extend_from_slice(&(k as u16).to_le_bytes());
        }
    }
    let index_view = bin.view(root, &index_bytes, None);
    let values: Vec<[f32; 3]> = entries.iter().map(|e| e.1).collect();
    let value_view = bin.view(root, &f32_bytes(values.iter().copied()), None);
    let bounds = with_bounds.then(|| {
        // The bounds cover the implicit zeros as well as the stored values.
        let mut all = values.clone();
        if entries.len() < count {
            all.push([0.0; 3]);
        }
        min_max(&all)
    });
    let index_type = if wide { ComponentType::U32 } else { ComponentType::U16 };
    root.push(accessor(
        None,
        count,
        ComponentType::F32,
        Type::Vec3,
        bounds,
        Some(sparse::Sparse {
            count: USize64(entries.len() as u64),
            indices: sparse::Indices {
                buffer_view: index_view,
                byte_offset: USize64(0),
                component_type: Checked::Valid(json::accessor::IndexComponentType(index_type)),
                extensions: None,
                extras: None,
            },
            values: sparse::Values { buffer_view: value_view, byte_offset: USize64(0), extensions: None, extras: None },
            extensions: None,
            extras: None,
        }),
    ))
}

/// Serialises the parts (children of one root node named `root_name`) into `.glb` bytes.
pub fn write(root_name: &str, parts: &[Part], materials: &[MaterialDef]) -> Vec<u8> {
    let mut root = Root {
        asset: json::Asset {
            generator: Some("bevy_sketch_face examples/make_character".into()),
            version: "2.0".into(),
            ..Default::default()
        },
        ..Default::default()
    };
    let mut bin = Bin { data: Vec::new() };

    if materials.iter().any(|m| m.unlit) {
        root.extensions_used.push("KHR_materials_unlit".into());
    }
    for m in materials {
        // Other gltf-json features (Bevy enables several) add fields to this struct.
        #[allow(clippy::needless_update)]
        let extensions = m.unlit.then(|| json::extensions::material::Material {
            unlit: Some(json::extensions::material::Unlit {}),
            ..Default::default()
        });
        root.push(json::Material {
            extensions,
            name: Some(m.name.into()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor(m.base_color),
                metallic_factor: json::material::StrengthFactor(m.metallic),
                roughness_factor: json::material::StrengthFactor(m.roughness),
                ..Default::default()
            },
            ..Default::default()
        });
    }

    let mut children = Vec::new();
    for part in parts {
        let mut primitives = Vec::new();
        for group in &part.mesh.groups {
            if group.triangles.is_empty() {
                continue;
            }
            // Compact vertex subset of this primitive, in ascending original order.
            let mut used: Vec<u32> = group.triangles.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            let mut local = BTreeMap::new();
            for (k, &v) in used.iter().enumerate() {
                local.insert(v, k as u32);
            }
            let n = used.len();
            let positions: Vec<[f32; 3]> = used.iter().map(|&v| part.mesh.positions[v as usize].to_f32()).collect();
            let normals: Vec<[f32; 3]> = used
                .iter()
                .map(|&v| part.normals[v as usize].normalize().to_f32())
                .collect();
            let mut attributes = BTreeMap::new();
            let pv = bin.view(&mut root, &f32_bytes(positions.iter().copied()), Some(ViewTarget::ArrayBuffer));
            let pa = root.push(accessor(Some(pv), n, ComponentType::F32, Type::Vec3, Some(min_max(&positions)), None));
            attributes.insert(Checked::Valid(Semantic::Positions), pa);
            let nv = bin.view(&mut root, &f32_bytes(normals.iter().copied()), Some(ViewTarget::ArrayBuffer));
            let na = root.push(accessor(Some(nv), n, ComponentType::F32, Type::Vec3, None, None));
            attributes.insert(Checked::Valid(Semantic::Normals), na);
            if part.mesh.has_colors {
                // Normalised RGBA8 (linear): a quarter of the size of float colours.
                let mut bytes = Vec::with_capacity(n * 4);
                for &v in &used {
                    let c = part.mesh.colors[v as usize];
                    for x in [c.x, c.y, c.z, 1.0] {
                        bytes.push((x.clamp(0.0, 1.0) * 255.0).round() as u8);
                    }
                }
                let cv = bin.view(&mut root, &bytes, Some(ViewTarget::ArrayBuffer));
                let mut ca = accessor(Some(cv), n, ComponentType::U8, Type::Vec4, None, None);
                ca.normalized = true;
                let ca = root.push(ca);
                attributes.insert(Checked::Valid(Semantic::Colors(0)), ca);
            }
            // Indices.
            let wide = n > u16::MAX as usize;
            let mut ib = Vec::new();
            for t in &group.triangles {
                for v in t {
                    let l = local[v];
                    if wide {
                        ib.extend_from_slice(&l.to_le_bytes());
                    } else {
                        ib.extend_from_slice(&(l as u16).to_le_bytes());
                    }
                }
            }
            let iv = bin.view(&mut root, &ib, Some(ViewTarget::ElementArrayBuffer));
            let ia = root.push(accessor(
                Some(iv),
                group.triangles.len() * 3,
                if wide { ComponentType::U32 } else { ComponentType::U16 },
                Type::Scalar,
                None,
                None,
            ));
            // Morph targets as sparse accessors.
            let mut targets = Vec::new();
            for t in &part.targets {
                // Positions and normals get their own index lists: many moved vertices barely
                // turn their normal.
                let mut pos_entries = Vec::new();
                let mut nrm_entries = Vec::new();
                for (k, &v) in used.iter().enumerate() {
                    let p = t.positions[v as usize].to_f32();
                    let q = t.normals[v as usize].to_f32();
                    if p.iter().any(|c| c.abs() > POSITION_EPSILON) {
                        pos_entries.push((k as u32, p));
                    }
                    if q.iter().any(|c| c.abs() > NORMAL_EPSILON) {
                        nrm_entries.push((k as u32, q));
                    }
                }
                let pos_acc = sparse_accessor(&mut root, &mut bin, n, wide, &pos_entries, true);
                let nrm_acc = sparse_accessor(&mut root, &mut bin, n, wide, &nrm_entries, false);
                targets.push(MorphTarget { positions: Some(pos_acc), normals: Some(nrm_acc), tangents: None });
            }
            primitives.push(Primitive {
                attributes,
                extensions: None,
                extras: None,
                indices: Some(ia),
                material: Some(Index::new(group.material as u32)),
                mode: Checked::Valid(Mode::Triangles),
                targets: (!targets.is_empty()).then_some(targets),
            });
        }
        let extras = (!part.targets.is_empty()).then(|| {
            let names: Vec<&str> = part.targets.iter().map(|t| t.name).collect();
            let text = serde_json::json!({ "targetNames": names }).to_string();
            serde_json::value::RawValue::from_string(text).expect("valid JSON")
        });
        let mesh = root.push(Mesh {
            extensions: None,
            extras,
            name: Some(part.name.into()),
            primitives,
            weights: (!part.targets.is_empty()).then(|| vec![0.0; part.targets.len()]),
        });
        children.push(root.push(Node { mesh: Some(mesh), name: Some(part.name.into()), ..Default::default() }));
    }
    let top = root.push(Node { children: Some(children), name: Some(root_name.into()), ..Default::default() });
    let scene = root.push(Scene { extensions: None, extras: None, name: Some(root_name.into()), nodes: vec![top] });
    root.scene = Some(scene);
    while !bin.data.len().is_multiple_of(4) {
        bin.data.push(0);
    }
    root.push(json::Buffer {
        byte_length: USize64(bin.data.len() as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });

    let mut json_bytes = json::serialize::to_vec(&root).expect("glTF JSON serialises");
    while !json_bytes.len().is_multiple_of(4) {
        json_bytes.push(b' ');
    }
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: (12 + 8 + json_bytes.len() + 8 + bin.data.len()) as u32,
        },
        json: json_bytes.into(),
        bin: Some(bin.data.into()),
    };
    glb.to_vec().expect("GLB assembles")
}
