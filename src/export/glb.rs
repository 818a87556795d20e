//! Baking a cutscene into a character's own glTF file: the file is kept as it is (meshes,
//! skins, materials, its own animations, extensions) and gets one more animation whose channels
//! drive each morph node's `weights` at the cutscene's frame rate, so any engine that plays glTF
//! plays the face. Written with the `gltf` crate's JSON and GLB types.
//!
//! The gaze lane turns eye joints too, as the runtime does ([`crate::rig::GazeJointRole`], found
//! by name), unless the rig turns the eyes by morph targets: each gets a `rotation` channel, its
//! rest rotation turned about the character's own axes (+Y for yaw, +X for pitch, the character
//! facing +Z). The lane holds the head still, so head and neck joints get none; eyes the lane
//! never turns (no gaze lane) get none either, and a joint given by a `matrix` cannot be
//! animated in glTF, so it is left as it is.
//!
//! The output is always a `.glb`: a `.gltf` input's buffers (data URIs or files beside it) and
//! external images are gathered into the one binary chunk, so the result is self-contained.
//! Unnamed nodes get a name (`node<index>`), since engines address animated nodes by name.

use std::path::Path;

use gltf::json::validation::Checked::Valid;
use gltf::json::{self, Index};

use super::{ExportError, FaceFrames};

/// What [`bake_glb`] did.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeReport {
    /// Keyframes written (one per frame, the last at the cutscene's end).
    pub frames: usize,
    /// Morph nodes animated.
    pub morph_nodes: usize,
    /// Weights per frame over all animated nodes.
    pub weights_per_frame: usize,
    /// Eye joints given a rotation channel by the gaze lane.
    pub joints: usize,
    /// Size of the written file, bytes.
    pub bytes: usize,
}

/// For every eye joint the gaze turns, its node and per-frame local rotations (`[x, y, z, w]`).
fn gaze_joint_rotations(root: &json::Root, frames: &FaceFrames) -> Vec<(usize, Vec<f32>)> {
    use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
    use crate::rig::{GazeDrive, GazeJointRole};
    let nodes = &root.nodes;
    let mut parent = vec![None; nodes.len()];
    for (i, node) in nodes.iter().enumerate() {
        for child in node.children.iter().flatten() {
            if let Some(slot) = parent.get_mut(child.value()) {
                *slot = Some(i);
            }
        }
    }
    let local = |i: usize| -> UnitQuaternion<f32> {
        let node = &nodes[i];
        if let Some(m) = node.matrix {
            let m3 = Matrix3::new(m[0], m[4], m[8], m[1], m[5], m[9], m[2], m[6], m[10]);
            // strip scale from the columns before taking the rotation
            let cols: Vec<Vector3<f32>> = (0..3).map(|c| m3.column(c).normalize()).collect();
            return UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&Matrix3::from_columns(&cols)));
        }
        node.rotation.map_or(UnitQuaternion::identity(), |r| {
            let [x, y, z, w] = r.0;
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z))
        })
    };
    // the rotation of a node's parent in the scene's (the character's) frame
    let parent_global = |mut i: usize| {
        let mut q = UnitQuaternion::identity();
        let mut guard = 0;
        while let Some(p) = parent[i] {
            q = local(p) * q;
            i = p;
            guard += 1;
            if guard > nodes.len() {
                break; // a cycle in a broken file: stop climbing
            }
        }
        q
    };
    if matches!(frames.report.gaze, GazeDrive::MorphTargets(_)) {
        return Vec::new(); // the rig's look targets turn the eyes; turning joints too would double it
    }
    let mut found: [Option<usize>; 2] = [None; 2];
    for (i, node) in nodes.iter().enumerate() {
        match node.name.as_deref().and_then(GazeJointRole::of) {
            Some(GazeJointRole::LeftEye) => _ = found[0].get_or_insert(i),
            Some(GazeJointRole::RightEye) => _ = found[1].get_or_insert(i),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for (side, node) in found.into_iter().enumerate() {
        let Some(node) = node else { continue };
        if nodes[node].matrix.is_some() {
            continue;
        }
        let angles: Vec<[f32; 2]> = (0..frames.times.len())
            .map(|k| frames.gaze.get(k).map_or([0.0; 2], |g| if side == 0 { g.left } else { g.right }))
            .collect();
        if angles.iter().all(|a| *a == [0.0; 2]) {
            continue;
        }
        let (rest, p) = (local(node), parent_global(node));
        let mut values = Vec::with_capacity(angles.len() * 4);
        for [yaw, pitch] in angles {
            // yaw > 0 turns toward the character's right (-X), pitch > 0 down
            let turn = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -yaw) * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), pitch);
            let q = p.inverse() * turn * p * rest;
            let q = q.quaternion();
            values.extend_from_slice(&[q.i, q.j, q.k, q.w]);
        }
        out.push((node, values));
    }
    out
}

/// Aligns `data` to `alignment` bytes with zeros.
fn pad_to(data: &mut Vec<u8>, alignment: usize) {
    while !data.len().is_multiple_of(alignment) {
        data.push(0);
    }
}

/// Writes `frames` (see [`FaceFrames`]) into a copy of `character` (glTF or GLB bytes; `base` is
/// the folder of a `.gltf`'s external files) as an animation named `name`, and returns the GLB.
pub fn bake_glb(character: &[u8], base: Option<&Path>, frames: &FaceFrames, name: &str) -> Result<(Vec<u8>, BakeReport), ExportError> {
    let path = Path::new("character");
    let (document, buffers) =
        crate::capture::gltf_anim::import(character, base, path).map_err(|e| ExportError::Gltf(e.to_string()))?;
    let mut root: json::Root = document.into_json();
    // Engines find animated nodes by the names on their path (Bevy ignores a channel whose
    // hierarchy has an unnamed node), so unnamed nodes get one.
    for (i, node) in root.nodes.iter_mut().enumerate() {
        if node.name.is_none() {
            node.name = Some(format!("node{i}"));
        }
    }

    // One binary chunk: every buffer in turn, each aligned so the views' own alignment holds.
    let mut bin: Vec<u8> = Vec::new();
    let mut starts = Vec::with_capacity(buffers.len());
    for data in &buffers {
        pad_to(&mut bin, 16);
        starts.push(bin.len());
        bin.extend_from_slice(&data.0);
    }
    for view in &mut root.buffer_views {
        let start = starts.get(view.buffer.value()).copied().ok_or_else(|| {
            ExportError::Gltf(format!("a buffer view names buffer {}, which the file lacks", view.buffer.value()))
        })?;
        view.buffer = Index::new(0);
        view.byte_offset = Some(json::validation::USize64(view.byte_offset.map_or(0, |o| o.0) + start as u64));
    }
    // External images move into the binary chunk too (data URIs are kept: they are self-contained).
    for image in &mut root.images {
        let Some(uri) = image.uri.clone() else { continue };
        if uri.starts_with("data:") {
            continue;
        }
        let decoded = urlencoding::decode(&uri).map_err(|e| ExportError::Gltf(format!("image URI {uri}: {e}")))?;
        let file = base.map(|b| b.join(decoded.as_ref())).ok_or_else(|| {
            ExportError::Gltf(format!("image {uri} is an external file, but the character was given as bytes without its folder"))
        })?;
        let bytes = std::fs::read(&file).map_err(|source| ExportError::Io { path: file.clone(), source })?;
        pad_to(&mut bin, 4);
        let view = json::buffer::View {
            buffer: Index::new(0),
            byte_length: json::validation::USize64(bytes.len() as u64),
            byte_offset: Some(json::validation::USize64(bin.len() as u64)),
            byte_stride: None,
            name: None,
            target: None,
            extensions: None,
            extras: Default::default(),
        };
        bin.extend_from_slice(&bytes);
        root.buffer_views.push(view);
        image.buffer_view = Some(Index::new(root.buffer_views.len() as u32 - 1));
        image.uri = None;
        if image.mime_type.is_none() {
            let mime = if uri.to_ascii_lowercase().ends_with(".png") { "image/png" } else { "image/jpeg" };
            image.mime_type = Some(json::image::MimeType(mime.to_string()));
        }
    }

    // The animation: one input (times), one output per morph node.
    let push_floats = |bin: &mut Vec<u8>,
                       root: &mut json::Root,
                       values: &[f32],
                       count: usize,
                       kind: json::accessor::Type,
                       bounds: Option<(f32, f32)>| {
        pad_to(bin, 4);
        let offset = bin.len();
        for v in values {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        let view = root.push(json::buffer::View {
            buffer: Index::new(0),
            byte_length: json::validation::USize64((values.len() * 4) as u64),
            byte_offset: Some(json::validation::USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: None,
            extensions: None,
            extras: Default::default(),
        });
        root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: json::validation::USize64(count as u64),
            component_type: Valid(json::accessor::GenericComponentType(json::accessor::ComponentType::F32)),
            extensions: None,
            extras: Default::default(),
            type_: Valid(kind),
            min: bounds.map(|(lo, _)| json::Value::from(vec![lo])),
            max: bounds.map(|(_, hi)| json::Value::from(vec![hi])),
            name: None,
            normalized: false,
            sparse: None,
        })
    };
    let times = &frames.times;
    let scalar = json::accessor::Type::Scalar;
    let input = push_floats(&mut bin, &mut root, times, times.len(), scalar, Some((times[0], *times.last().unwrap_or(&0.0))));
    let mut animation = json::Animation {
        extensions: None,
        extras: Default::default(),
        channels: Vec::new(),
        name: Some(name.to_string()),
        samplers: Vec::new(),
    };
    // One linear sampler over the shared times and one channel per animated node property.
    let add_channel = |animation: &mut json::Animation, output, node: usize, path| {
        animation.samplers.push(json::animation::Sampler {
            extensions: None,
            extras: Default::default(),
            input,
            interpolation: Valid(json::animation::Interpolation::Linear),
            output,
        });
        animation.channels.push(json::animation::Channel {
            sampler: Index::new(animation.samplers.len() as u32 - 1),
            target: json::animation::Target { extensions: None, extras: Default::default(), node: Index::new(node as u32), path: Valid(path) },
            extensions: None,
            extras: Default::default(),
        });
    };
    for node in &frames.nodes {
        if root.nodes.get(node.node).is_none() {
            return Err(ExportError::Gltf(format!("node {} is not in the file", node.node)));
        }
        let output = push_floats(&mut bin, &mut root, &node.weights, node.weights.len(), scalar, None);
        add_channel(&mut animation, output, node.node, json::animation::Property::MorphTargetWeights);
    }
    let joints = gaze_joint_rotations(&root, frames);
    for (node, rotations) in &joints {
        let output = push_floats(&mut bin, &mut root, rotations, rotations.len() / 4, json::accessor::Type::Vec4, None);
        add_channel(&mut animation, output, *node, json::animation::Property::Rotation);
    }
    root.animations.push(animation);

    pad_to(&mut bin, 4);
    root.buffers = vec![json::Buffer {
        byte_length: json::validation::USize64(bin.len() as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: Default::default(),
    }];
    let json_bytes = root.to_vec().map_err(|e| ExportError::Gltf(format!("cannot serialise the glTF JSON: {e}")))?;
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
        json: std::borrow::Cow::Owned(json_bytes),
        bin: Some(std::borrow::Cow::Owned(bin)),
    };
    let out = glb.to_vec().map_err(|e| ExportError::Gltf(format!("cannot write the GLB: {e}")))?;
    let report = BakeReport {
        frames: times.len(),
        morph_nodes: frames.nodes.len(),
        weights_per_frame: frames.nodes.iter().map(|n| n.targets).sum(),
        joints: joints.len(),
        bytes: out.len(),
    };
    Ok((out, report))
}
