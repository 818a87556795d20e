//! Tests of the bundled character, `assets/characters/kiko.glb`, read back with the `gltf` crate
//! only (no Bevy app): the file validates and loads, carries the 52 ARKit blend shapes, each
//! shape moves only its own part of the face, the geometry is within budget, closed where it
//! must be and facing outward, and the committed file is exactly what the generator
//! (`examples/make_character`) produces.
//!
//! # Regions
//!
//! A vertex's region is decided from its neutral position and the node it belongs to. Kiko
//! faces +Z with +Y up; +X is the character's own left. The numbers below are the
//! character's layout (they are checked against the generator's `layout.rs`):
//!
//! - `Head` skin vertices are *upper face* when `y >= SPLIT_Y` (eyes, lids, brows, forehead,
//!   skull) and *lower face* below (nose tip, cheeks, mouth, jaw, neck). The upper face is split
//!   into *left* (`x >= MID`), *right* (`x <= -MID`) and the *median strip* between.
//! - `EyeLeft` / `EyeRight` are the eyeballs; `Brows` vertices with `x > 0` are the left brow.
//! - `TeethLower` and `Tongue` belong to the lower face.
//!
//! The rules:
//! - a left-eye shape (`eye*Left`, `browDownLeft`, `browOuterUpLeft`, `cheekSquintLeft`) moves
//!   only left upper-face skin, the left brow and the left eyeball;
//! - a right-eye shape likewise on the right;
//! - `browInnerUp` moves only upper-face skin (both sides and the strip between) and the brows;
//! - every other shape (mouth, jaw, cheek puff, nose, tongue) moves only lower-face skin, the
//!   lower teeth and the tongue; never an eye, a brow, or upper-face skin;
//! - one-sided lower-face shapes (`mouthSmileLeft`, ...) stay on their side (nothing beyond
//!   `SIDE_SLACK` across the middle, and most of the motion on their side).

use std::collections::{BTreeMap, BTreeSet};

#[allow(dead_code)]
#[path = "../examples/make_character/kiko.rs"]
mod kiko;

const ASSET: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/characters/kiko.glb");

/// Height separating the upper face from the lower face (metres).
const SPLIT_Y: f32 = 0.168;
/// Half-width of the median strip of the upper face (metres).
const MID: f32 = 0.003;
/// How far a one-sided lower-face shape may reach across the middle (metres).
const SIDE_SLACK: f32 = 0.012;
/// A vertex counts as moved by a shape when its delta is longer than this (metres).
const MOVED: f32 = 1e-6;
/// Eyeball centre (left eye; the right one is mirrored) and radius, metres.
const EYE_LEFT: [f32; 3] = [0.037, 0.196, 0.0745];
const EYE_RADIUS: f32 = 0.0215;

/// Apple's 52 names (ARFaceAnchor.BlendShapeLocation), written out independently of the
/// generator.
const ARKIT: [&str; 52] = [
    "browDownLeft", "browDownRight", "browInnerUp", "browOuterUpLeft", "browOuterUpRight",
    "cheekPuff", "cheekSquintLeft", "cheekSquintRight", "eyeBlinkLeft", "eyeBlinkRight",
    "eyeLookDownLeft", "eyeLookDownRight", "eyeLookInLeft", "eyeLookInRight", "eyeLookOutLeft",
    "eyeLookOutRight", "eyeLookUpLeft", "eyeLookUpRight", "eyeSquintLeft", "eyeSquintRight",
    "eyeWideLeft", "eyeWideRight", "jawForward", "jawLeft", "jawOpen", "jawRight", "mouthClose",
    "mouthDimpleLeft", "mouthDimpleRight", "mouthFrownLeft", "mouthFrownRight", "mouthFunnel",
    "mouthLeft", "mouthLowerDownLeft", "mouthLowerDownRight", "mouthPressLeft", "mouthPressRight",
    "mouthPucker", "mouthRight", "mouthRollLower", "mouthRollUpper", "mouthShrugLower",
    "mouthShrugUpper", "mouthSmileLeft", "mouthSmileRight", "mouthStretchLeft",
    "mouthStretchRight", "mouthUpperUpLeft", "mouthUpperUpRight", "noseSneerLeft",
    "noseSneerRight", "tongueOut",
];

type V = [f32; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: V, b: V) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: V, b: V) -> V {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn len(a: V) -> f32 {
    dot(a, a).sqrt()
}

struct Prim {
    material: String,
    positions: Vec<V>,
    normals: Vec<V>,
    triangles: Vec<[u32; 3]>,
    /// Per target: (position deltas, normal deltas).
    targets: Vec<(Vec<V>, Vec<V>)>,
}

struct MeshNode {
    name: String,
    target_names: Vec<String>,
    prims: Vec<Prim>,
}

fn load() -> Vec<MeshNode> {
    let (doc, buffers, _) = gltf::import(ASSET).expect("kiko.glb imports with the gltf crate");
    let mut nodes = Vec::new();
    for node in doc.nodes() {
        let Some(mesh) = node.mesh() else { continue };
        assert!(
            node.transform().matrix() == gltf::scene::Transform::Decomposed {
                translation: [0.0; 3],
                rotation: [0.0, 0.0, 0.0, 1.0],
                scale: [1.0; 3]
            }
            .matrix(),
            "mesh nodes carry no transform (vertices are in character space)"
        );
        let target_names: Vec<String> = mesh
            .extras()
            .as_ref()
            .map(|e| {
                let v: serde_json::Value = serde_json::from_str(e.get()).expect("mesh extras are JSON");
                v["targetNames"]
                    .as_array()
                    .expect("targetNames is an array")
                    .iter()
                    .map(|s| s.as_str().expect("names are strings").to_string())
                    .collect()
            })
            .unwrap_or_default();
        let mut prims = Vec::new();
        for p in mesh.primitives() {
            let r = p.reader(|b| Some(&buffers[b.index()]));
            let positions: Vec<V> = r.read_positions().expect("POSITION").collect();
            let normals: Vec<V> = r.read_normals().expect("NORMAL").collect();
            let idx: Vec<u32> = r.read_indices().expect("indexed").into_u32().collect();
            let triangles = idx.chunks(3).map(|c| [c[0], c[1], c[2]]).collect();
            let targets = r
                .read_morph_targets()
                .map(|(tp, tn, _)| {
                    let tp: Vec<V> = tp.expect("every target has POSITION deltas").collect();
                    let tn: Vec<V> = tn.expect("every target has NORMAL deltas").collect();
                    assert_eq!(tp.len(), positions.len());
                    assert_eq!(tn.len(), positions.len());
                    (tp, tn)
                })
                .collect::<Vec<_>>();
            assert_eq!(
                targets.len(),
                target_names.len(),
                "{}: every primitive has one target per name",
                mesh.name().unwrap_or("?")
            );
            prims.push(Prim {
                material: p.material().name().unwrap_or("").to_string(),
                positions,
                normals,
                triangles,
                targets,
            });
        }
        nodes.push(MeshNode { name: node.name().unwrap_or("").to_string(), target_names, prims });
    }
    nodes
}

fn node<'a>(nodes: &'a [MeshNode], name: &str) -> &'a MeshNode {
    nodes.iter().find(|n| n.name == name).unwrap_or_else(|| panic!("node {name} exists"))
}

#[test]
fn asset_validates_and_loads() {
    let bytes = std::fs::read(ASSET).expect("assets/characters/kiko.glb exists");
    let gltf = gltf::Gltf::from_slice(&bytes).expect("kiko.glb passes the gltf crate's validation");
    let scene = gltf.default_scene().expect("a default scene");
    let roots: Vec<_> = scene.nodes().collect();
    assert_eq!(roots.len(), 1);
    assert_eq!(roots[0].name(), Some("Kiko"));
    for a in gltf.accessors() {
        assert!(a.count() > 0);
    }
    for m in gltf.meshes() {
        for p in m.primitives() {
            let pos = p.get(&gltf::Semantic::Positions).expect("POSITION");
            assert!(pos.min().is_some() && pos.max().is_some(), "POSITION has min/max");
            for t in p.morph_targets() {
                let tp = t.positions().expect("target POSITION");
                assert!(tp.min().is_some() && tp.max().is_some(), "target POSITION has min/max");
            }
            assert_eq!(p.mode(), gltf::mesh::Mode::Triangles);
            assert!(p.material().index().is_some(), "every primitive has a material");
        }
    }
    let nodes = load();
    for n in &nodes {
        for p in &n.prims {
            for (i, (v, nrm)) in p.positions.iter().zip(&p.normals).enumerate() {
                assert!(v.iter().all(|c| c.is_finite()), "{} vertex {i} finite", n.name);
                assert!((len(*nrm) - 1.0).abs() < 1e-3, "{} normal {i} is unit length", n.name);
            }
            for t in &p.triangles {
                assert!(t.iter().all(|&i| (i as usize) < p.positions.len()));
            }
        }
    }
}

#[test]
fn all_52_arkit_names_are_present() {
    let nodes = load();
    let mut union = BTreeSet::new();
    for n in &nodes {
        let own: BTreeSet<&str> = n.target_names.iter().map(String::as_str).collect();
        assert_eq!(own.len(), n.target_names.len(), "{}: no duplicate names", n.name);
        for name in &n.target_names {
            assert!(ARKIT.contains(&name.as_str()), "{}: {name} is an ARKit name", n.name);
            union.insert(name.clone());
        }
    }
    let expected: BTreeSet<String> = ARKIT.iter().map(|s| s.to_string()).collect();
    assert_eq!(union, expected);
    // Parts moving together carry their own subsets.
    assert_eq!(node(&nodes, "Head").target_names.len(), 51, "the skin has all but tongueOut");
    assert!(node(&nodes, "Tongue").target_names.contains(&"tongueOut".to_string()));
    assert_eq!(node(&nodes, "EyeLeft").target_names.len(), 4);
    assert!(node(&nodes, "EyeLeft").target_names.iter().all(|n| n.starts_with("eyeLook") && n.ends_with("Left")));
}

#[test]
fn budget_and_size() {
    let bytes = std::fs::metadata(ASSET).expect("asset exists").len();
    assert!(bytes < 3_000_000, "kiko.glb is {bytes} bytes, budget is 3 MB");
    let nodes = load();
    let vertices: usize = nodes.iter().flat_map(|n| &n.prims).map(|p| p.positions.len()).sum();
    assert!((5_000..=30_000).contains(&vertices), "{vertices} vertices, budget 5k-30k");
    // Metres, Y up, neck base at the origin, head about a quarter metre tall.
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in nodes.iter().flat_map(|n| &n.prims).flat_map(|p| &p.positions) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    assert!(lo[1].abs() < 0.002, "neck base at y = 0 (got {})", lo[1]);
    assert!((0.30..0.36).contains(&hi[1]), "top of the hair at {}", hi[1]);
    assert!(hi[2] > 0.1 && hi[2] < 0.13, "the face looks down +Z (front at z = {})", hi[2]);
    let head = node(&nodes, "Head");
    let (hx0, hx1) = head.prims.iter().flat_map(|p| &p.positions).fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    assert!((hx0 + hx1).abs() < 1e-5, "the face is symmetric about x = 0");
    let chin = head.prims[0]
        .positions
        .iter()
        .filter(|p| p[2] > 0.05 && p[0].abs() < 0.005)
        .map(|p| p[1])
        .fold(f32::MAX, f32::min);
    assert!((hi[1] - chin) > 0.22 && (hi[1] - chin) < 0.28, "chin to crown {} m", hi[1] - chin);
}

/// Region of a skin vertex (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Zone {
    UpperLeft,
    UpperRight,
    UpperMid,
    Lower,
}

fn zone(p: V) -> Zone {
    if p[1] < SPLIT_Y {
        Zone::Lower
    } else if p[0] >= MID {
        Zone::UpperLeft
    } else if p[0] <= -MID {
        Zone::UpperRight
    } else {
        Zone::UpperMid
    }
}

/// Which family a shape belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Family {
    LeftEye,
    RightEye,
    BothBrows,
    Lower,
}

fn family(name: &str) -> Family {
    let eye_like = name.starts_with("eye") || name.starts_with("brow") || name.starts_with("cheekSquint");
    if name == "browInnerUp" {
        Family::BothBrows
    } else if eye_like && name.ends_with("Left") {
        Family::LeftEye
    } else if eye_like && name.ends_with("Right") {
        Family::RightEye
    } else {
        Family::Lower
    }
}

/// Whether family `f` may move a vertex at neutral position `p` of node `node`.
fn allowed(f: Family, node: &str, p: V) -> bool {
    match (f, node) {
        (Family::LeftEye, "Head") => zone(p) == Zone::UpperLeft,
        (Family::LeftEye, "Brows") => p[0] > 0.0,
        (Family::LeftEye, "EyeLeft") => true,
        (Family::RightEye, "Head") => zone(p) == Zone::UpperRight,
        (Family::RightEye, "Brows") => p[0] < 0.0,
        (Family::RightEye, "EyeRight") => true,
        (Family::BothBrows, "Head") => zone(p) != Zone::Lower,
        (Family::BothBrows, "Brows") => true,
        (Family::Lower, "Head") => zone(p) == Zone::Lower,
        (Family::Lower, "TeethLower" | "Tongue") => true,
        _ => false,
    }
}

/// For each shape: every (node, neutral position, delta) it moves.
fn moved_vertices(nodes: &[MeshNode]) -> BTreeMap<String, Vec<(String, V, V)>> {
    let mut out: BTreeMap<String, Vec<(String, V, V)>> = BTreeMap::new();
    for n in nodes {
        for p in &n.prims {
            for (t, (dp, _)) in p.targets.iter().enumerate() {
                let entry = out.entry(n.target_names[t].clone()).or_default();
                for (v, d) in p.positions.iter().zip(dp) {
                    if len(*d) > MOVED {
                        entry.push((n.name.clone(), *v, *d));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn every_shape_moves_only_its_part_of_the_face() {
    let nodes = load();
    let moved = moved_vertices(&nodes);
    for name in ARKIT {
        let f = family(name);
        let verts = &moved[name];
        let biggest = verts.iter().map(|(_, _, d)| len(*d)).fold(0.0, f32::max);
        assert!(biggest > 0.0005, "{name} moves something visibly (max {biggest} m)");
        let mut bad = BTreeMap::new();
        for (node, p, _) in verts {
            if !allowed(f, node, *p) {
                *bad.entry(node.clone()).or_insert(0) += 1;
            }
        }
        assert!(bad.is_empty(), "{name} ({f:?}) moves vertices outside its region: {bad:?}");
        // Normal deltas obey the same rule.
        for n in &nodes {
            let Some(t) = n.target_names.iter().position(|s| s == name) else { continue };
            for p in &n.prims {
                for (v, dn) in p.positions.iter().zip(&p.targets[t].1) {
                    if len(*dn) > 0.0 {
                        assert!(allowed(f, &n.name, *v), "{name} turns a normal of {} outside its region at {v:?}", n.name);
                    }
                }
            }
        }
        // One-sided lower-face shapes stay on their side.
        let one_sided = f == Family::Lower
            && (name.ends_with("Left") || name.ends_with("Right"))
            && !matches!(name, "mouthLeft" | "mouthRight" | "jawLeft" | "jawRight");
        if one_sided {
            let sign = if name.ends_with("Left") { 1.0 } else { -1.0 };
            let (mut weighted, mut total) = (0.0, 0.0);
            for (node, p, d) in verts {
                if node == "Head" {
                    assert!(p[0] * sign > -SIDE_SLACK, "{name} reaches across the face at {p:?}");
                    weighted += p[0] * sign * len(*d);
                    total += len(*d);
                }
            }
            assert!(weighted / total > 0.005, "{name} moves mostly its own side");
        }
    }
}

/// Mean delta of a shape over the vertices of `node` (optionally one material) that it moves
/// by at least a quarter of its largest motion there.
fn mean_delta(nodes: &[MeshNode], node_name: &str, material: Option<&str>, shape: &str) -> V {
    let n = node(nodes, node_name);
    let t = n.target_names.iter().position(|s| s == shape).unwrap_or_else(|| panic!("{node_name} has {shape}"));
    let prims: Vec<&Prim> = n.prims.iter().filter(|p| material.is_none_or(|m| p.material == m)).collect();
    let biggest = prims.iter().flat_map(|p| &p.targets[t].0).map(|d| len(*d)).fold(0.0, f32::max);
    assert!(biggest > MOVED, "{shape} moves {node_name}");
    let (mut acc, mut count) = ([0.0f32; 3], 0);
    for d in prims.iter().flat_map(|p| &p.targets[t].0) {
        if len(*d) >= 0.25 * biggest {
            for k in 0..3 {
                acc[k] += d[k];
            }
            count += 1;
        }
    }
    acc.map(|c| c / count as f32)
}

#[test]
fn shapes_move_the_way_apple_describes() {
    let nodes = load();
    // Gaze: the pupil follows. The left eye looks "in" toward the nose (-X).
    for (eye, s) in [("Left", 1.0), ("Right", -1.0)] {
        let node_name = format!("Eye{eye}");
        let d = |shape: &str| mean_delta(&nodes, &node_name, Some("Pupil"), &format!("{shape}{eye}"));
        assert!(d("eyeLookUp")[1] > 0.004);
        assert!(d("eyeLookDown")[1] < -0.004);
        assert!(d("eyeLookIn")[0] * s < -0.004);
        assert!(d("eyeLookOut")[0] * s > 0.004);
    }
    // Blinks close the upper lid downward (several millimetres).
    for shape in ["eyeBlinkLeft", "eyeBlinkRight"] {
        let n = node(&nodes, "Head");
        let t = n.target_names.iter().position(|s| s == shape).unwrap();
        let down = n.prims[0].targets[t].0.iter().map(|d| d[1]).fold(0.0, f32::min);
        assert!(down < -0.008, "{shape} lowers the upper lid ({down})");
    }
    // Brows.
    assert!(mean_delta(&nodes, "Brows", None, "browInnerUp")[1] > 0.001);
    assert!(mean_delta(&nodes, "Brows", None, "browOuterUpLeft")[1] > 0.001);
    assert!(mean_delta(&nodes, "Brows", None, "browDownLeft")[1] < -0.001);
    // Jaw and tongue.
    assert!(mean_delta(&nodes, "TeethLower", None, "jawOpen")[1] < -0.01);
    assert!(mean_delta(&nodes, "TeethLower", None, "jawLeft")[0] > 0.004);
    assert!(mean_delta(&nodes, "TeethLower", None, "jawRight")[0] < -0.004);
    assert!(mean_delta(&nodes, "TeethLower", None, "jawForward")[2] > 0.003);
    assert!(mean_delta(&nodes, "Tongue", None, "tongueOut")[2] > 0.01);
    // Mouth corners.
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthSmileLeft")[1] > 0.0005);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthFrownLeft")[1] < -0.0005);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthLeft")[0] > 0.001);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthPucker")[2] > 0.001);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthFunnel")[2] > 0.001);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthUpperUpLeft")[1] > 0.001);
    assert!(mean_delta(&nodes, "Head", Some("Skin"), "mouthLowerDownLeft")[1] < -0.001);
    // Cheek puff pushes the skin outward.
    let head = node(&nodes, "Head");
    let t = head.target_names.iter().position(|s| s == "cheekPuff").unwrap();
    let out: f32 = head.prims[0].targets[t].0.iter().zip(&head.prims[0].normals).map(|(d, n)| dot(*d, *n)).sum();
    assert!(out > 0.0);
    // jawOpen + mouthClose brings the lips back together (the lip line closes).
    let close = head.target_names.iter().position(|s| s == "mouthClose").unwrap();
    let open = head.target_names.iter().position(|s| s == "jawOpen").unwrap();
    let skin = &head.prims[0];
    let mut gap = 0.0f32;
    // Pairs of vertices at the same neutral position on the lip line are the two lips.
    let mut by_pos: BTreeMap<[i64; 3], Vec<usize>> = BTreeMap::new();
    for (i, p) in skin.positions.iter().enumerate() {
        by_pos.entry(p.map(|c| (c * 1e6).round() as i64)).or_default().push(i);
    }
    let mut pairs = 0;
    for ids in by_pos.values().filter(|v| v.len() == 2) {
        let (a, b) = (ids[0], ids[1]);
        let p = skin.positions[a];
        if (p[1] - 0.128).abs() > 0.006 || p[2] < 0.08 {
            continue; // only the lips' pair (the eye cuts are higher up)
        }
        pairs += 1;
        let pose = |i: usize, with_close: bool| {
            let c = if with_close { 1.0 } else { 0.0 };
            let (p, o, m) = (skin.positions[i], skin.targets[open].0[i], skin.targets[close].0[i]);
            [p[0] + o[0] + c * m[0], p[1] + o[1] + c * m[1], p[2] + o[2] + c * m[2]]
        };
        assert!(len(sub(pose(a, false), pose(b, false))) > 0.0 || p[0].abs() > 0.015);
        gap = gap.max(len(sub(pose(a, true), pose(b, true))));
    }
    assert!(pairs > 10, "the lip line has {pairs} vertex pairs");
    assert!(gap < 0.0015, "jawOpen + mouthClose leaves the lips {gap} m apart");
}

#[test]
fn eyeballs_rotate_about_their_centres() {
    let nodes = load();
    for (name, sign) in [("EyeLeft", 1.0), ("EyeRight", -1.0)] {
        let c = [EYE_LEFT[0] * sign, EYE_LEFT[1], EYE_LEFT[2]];
        let n = node(&nodes, name);
        for p in &n.prims {
            // The eyeball is a sphere about its centre; the catch-light sits just above it.
            let (lo, hi) = if p.material == "Highlight" { (EYE_RADIUS, EYE_RADIUS + 5e-4) } else { (EYE_RADIUS - 1e-4, EYE_RADIUS + 1e-4) };
            for v in &p.positions {
                let r = len(sub(*v, c));
                assert!(r > lo && r < hi, "{name} {} vertex at {r} m from the eye centre", p.material);
            }
            for (t, (dp, dn)) in p.targets.iter().enumerate() {
                for ((v, d), (nrm, dnr)) in p.positions.iter().zip(dp).zip(p.normals.iter().zip(dn)) {
                    let moved = [v[0] + d[0], v[1] + d[1], v[2] + d[2]];
                    assert!(
                        (len(sub(moved, c)) - len(sub(*v, c))).abs() < 1e-4,
                        "{name} {} turns the eye about its centre",
                        n.target_names[t]
                    );
                    // Normals turn with the eye: the turned normal is the turned vertex's radial
                    // direction.
                    let turned = [nrm[0] + dnr[0], nrm[1] + dnr[1], nrm[2] + dnr[2]];
                    let radial = sub(moved, c);
                    let radial = radial.map(|x| x / len(radial));
                    assert!(len(sub(turned, radial)) < 2e-3, "{name} normals turn with the eye");
                }
            }
        }
    }
}

/// Welds a node's primitives by position and returns its boundary edges (as position pairs).
fn boundary_edges(n: &MeshNode) -> Vec<(V, V)> {
    let mut ids: BTreeMap<[i64; 3], usize> = BTreeMap::new();
    let mut pos = Vec::new();
    let mut edges: BTreeMap<(usize, usize), i32> = BTreeMap::new();
    for p in &n.prims {
        let local: Vec<usize> = p
            .positions
            .iter()
            .map(|v| {
                let key = v.map(|c| (c * 1e6).round() as i64);
                let next = ids.len();
                *ids.entry(key).or_insert_with(|| {
                    pos.push(*v);
                    next
                })
            })
            .collect();
        for t in &p.triangles {
            for k in 0..3 {
                let (a, b) = (local[t[k] as usize], local[t[(k + 1) % 3] as usize]);
                // +1 for a -> b, -1 for b -> a: a closed, consistently wound surface sums to 0.
                let key = (a.min(b), a.max(b));
                *edges.entry(key).or_insert(0) += if a < b { 1 } else { -1 };
            }
        }
    }
    edges.into_iter().filter(|(_, c)| *c != 0).map(|((a, b), _)| (pos[a], pos[b])).collect()
}

#[test]
fn surfaces_are_closed_where_they_must_be() {
    let nodes = load();
    // Closed, consistently wound parts.
    for name in ["TeethUpper", "TeethLower", "Tongue", "Brows", "Ears"] {
        let open = boundary_edges(node(&nodes, name));
        assert!(open.is_empty(), "{name} has {} open edges", open.len());
    }
    // The skin (with the inner mouth) is open only at the two eye holes, and the eyeballs fill
    // them: every open edge lies inside an eyeball.
    let open = boundary_edges(node(&nodes, "Head"));
    assert!(!open.is_empty());
    for (a, b) in &open {
        for v in [a, b] {
            let c = [EYE_LEFT[0] * v[0].signum(), EYE_LEFT[1], EYE_LEFT[2]];
            assert!(len(sub(*v, c)) < EYE_RADIUS, "skin hole at {v:?} is not behind an eyeball");
        }
    }
    // The eyeballs are open only at the back, inside the head (the catch-light is a decal
    // floating just above the eye).
    for name in ["EyeLeft", "EyeRight"] {
        let c = [EYE_LEFT[0] * if name == "EyeLeft" { 1.0 } else { -1.0 }, EYE_LEFT[1], EYE_LEFT[2]];
        for (a, _) in boundary_edges(node(&nodes, name)) {
            let decal = len(sub(a, c)) > EYE_RADIUS + 1e-4;
            assert!(decal || a[2] < EYE_LEFT[2], "{name} is open only at the back");
        }
    }
}

#[test]
fn skin_normals_point_outward_and_match_the_winding() {
    let nodes = load();
    for n in &nodes {
        for p in &n.prims {
            // Winding agrees with the normals (counter-clockwise front faces).
            let agree = p
                .triangles
                .iter()
                .filter(|t| {
                    let [a, b, c] = t.map(|i| p.positions[i as usize]);
                    let face = cross(sub(b, a), sub(c, a));
                    let avg = [0, 1, 2].iter().fold([0.0; 3], |acc, &k| {
                        let nn = p.normals[t[k] as usize];
                        [acc[0] + nn[0], acc[1] + nn[1], acc[2] + nn[2]]
                    });
                    dot(face, avg) > 0.0
                })
                .count();
            let share = agree as f32 / p.triangles.len() as f32;
            assert!(share > 0.995, "{} {}: {:.2}% of triangles wound like their normals", n.name, p.material, share * 100.0);
        }
    }
    // The head skin faces outward: normals point away from the head's axis (the segment from
    // the neck base to the skull's centre; a single centroid would sit in front of the neck).
    let skin = node(&nodes, "Head").prims.iter().find(|p| p.material == "Skin").expect("skin primitive");
    let (a, b) = ([0.0, 0.0, -0.012], [0.0, 0.2, 0.0]);
    let ab = sub(b, a);
    let outward = skin
        .positions
        .iter()
        .zip(&skin.normals)
        .filter(|(v, n)| {
            let t = (dot(sub(**v, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
            let on_axis = [a[0] + ab[0] * t, a[1] + ab[1] * t, a[2] + ab[2] * t];
            dot(**n, sub(**v, on_axis)) > 0.0
        })
        .count();
    let share = outward as f32 / skin.positions.len() as f32;
    // The few exceptions are the lid rims and the lips' inner edge, which face the openings.
    assert!(share > 0.99, "{:.2}% of skin normals point outward", share * 100.0);
}

#[test]
fn generator_is_deterministic_and_the_asset_is_up_to_date() {
    // The test's own copy of the layout constants must match the generator's.
    assert_eq!(SPLIT_Y, kiko::layout::REGION_SPLIT_Y as f32);
    assert_eq!(MID, kiko::layout::REGION_MID_HALF_WIDTH as f32);
    assert_eq!(EYE_LEFT, kiko::layout::EYE_LEFT.to_f32());
    assert_eq!(EYE_RADIUS, kiko::layout::EYE_RADIUS as f32);
    assert_eq!(ARKIT, kiko::targets::ARKIT_NAMES);
    let first = kiko::build_glb();
    let second = kiko::build_glb();
    assert!(first == second, "two runs of the generator give different bytes");
    let committed = std::fs::read(ASSET).expect("asset exists");
    assert!(
        committed == first,
        "assets/characters/kiko.glb is stale: run `cargo run --example make_character`"
    );
}
