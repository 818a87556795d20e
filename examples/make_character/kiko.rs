//! Kiko, the character bundled with bevy_sketch_face: builds every part, its blend shapes and
//! the `.glb` bytes. Called by `main.rs` (the `make_character` example) and by
//! `tests/character.rs` (which checks that the committed asset is up to date).

#[path = "glb.rs"]
pub mod glb;
#[path = "head.rs"]
pub mod head;
#[path = "layout.rs"]
pub mod layout;
#[path = "math.rs"]
pub mod math;
#[path = "mesh.rs"]
pub mod mesh;
#[path = "parts.rs"]
pub mod parts;
#[path = "sdf.rs"]
pub mod sdf;
#[path = "targets.rs"]
pub mod targets;

use glb::{MaterialDef, Part, Target};

/// The character's name (root node and scene name).
pub const NAME: &str = "Kiko";

/// The materials, indexed by [`mesh::Mat`].
pub fn materials() -> Vec<MaterialDef> {
    vec![
        MaterialDef { name: "Skin", base_color: [1.0, 1.0, 1.0, 1.0], metallic: 0.0, roughness: 0.55, unlit: false },
        MaterialDef { name: "InnerMouth", base_color: [0.45, 0.09, 0.11, 1.0], metallic: 0.0, roughness: 0.6, unlit: false },
        MaterialDef { name: "Sclera", base_color: [0.90, 0.90, 0.88, 1.0], metallic: 0.0, roughness: 0.2, unlit: false },
        MaterialDef { name: "Iris", base_color: [0.04, 0.30, 0.42, 1.0], metallic: 0.0, roughness: 0.15, unlit: false },
        MaterialDef { name: "Pupil", base_color: [0.01, 0.01, 0.015, 1.0], metallic: 0.0, roughness: 0.15, unlit: false },
        MaterialDef { name: "Teeth", base_color: [0.93, 0.92, 0.86, 1.0], metallic: 0.0, roughness: 0.35, unlit: false },
        MaterialDef { name: "Tongue", base_color: [0.80, 0.30, 0.33, 1.0], metallic: 0.0, roughness: 0.5, unlit: false },
        MaterialDef { name: "Hair", base_color: [0.34, 0.13, 0.05, 1.0], metallic: 0.0, roughness: 0.72, unlit: false },
        MaterialDef { name: "Brow", base_color: [0.085, 0.034, 0.018, 1.0], metallic: 0.0, roughness: 0.7, unlit: false },
        MaterialDef { name: "Highlight", base_color: [1.0, 1.0, 1.0, 1.0], metallic: 0.0, roughness: 1.0, unlit: true },
    ]
}

/// Builds every part of the character with its blend shapes.
pub fn build_parts() -> Vec<Part> {
    let skin = head::build();
    let mut parts = Vec::new();

    // Head skin: every shape except tongueOut.
    let head_targets = targets::ARKIT_NAMES
        .iter()
        .filter_map(|&name| targets::skin_shape(&skin, name).map(|p| (name, p)))
        .collect::<Vec<_>>();
    parts.push(part_with_shapes("Head", skin.mesh.clone(), head_targets));

    // Eyeballs: analytic sphere normals, rotated by the eyeLook shapes.
    let (eye, eye_normals) = parts::eyeball();
    for (index, name, center) in [(0, "EyeLeft", layout::EYE_LEFT), (1, "EyeRight", layout::EYE_LEFT.mirror_x())] {
        let mut m = eye.clone();
        for p in &mut m.positions {
            *p += center;
        }
        let mut shapes = Vec::new();
        for &shape in targets::ARKIT_NAMES.iter() {
            let Some((axis, angle)) = targets::eye_shape(index, shape) else { continue };
            let positions = m
                .positions
                .iter()
                .map(|&p| math::rotate_about(p, center, axis, angle) - p)
                .collect();
            let normals = eye_normals
                .iter()
                .map(|&n| math::rotate_dir(n, axis, angle) - n)
                .collect();
            shapes.push(Target { name: shape, positions, normals });
        }
        parts.push(Part { name, mesh: m, normals: eye_normals.clone(), targets: shapes });
    }

    // Jaw-carried parts.
    let jaw_shapes = |m: &mesh::MeshData| {
        targets::ARKIT_NAMES
            .iter()
            .filter_map(|&name| {
                targets::jaw_pose(name).map(|pose| (name, m.positions.iter().map(|&p| pose.apply(p)).collect()))
            })
            .collect::<Vec<_>>()
    };
    parts.push(part_with_shapes("TeethUpper", parts::teeth(&skin, true), Vec::new()));
    let lower = parts::teeth(&skin, false);
    let shapes = jaw_shapes(&lower);
    parts.push(part_with_shapes("TeethLower", lower, shapes));
    let tongue = parts::tongue(&skin, 0.0);
    let mut shapes = jaw_shapes(&tongue);
    shapes.push(("tongueOut", parts::tongue(&skin, 1.0).positions));
    shapes.sort_by_key(|(name, _)| targets::ARKIT_NAMES.iter().position(|n| n == name));
    parts.push(part_with_shapes("Tongue", tongue, shapes));

    // Brows.
    let line = parts::brow_line();
    let shapes = targets::ARKIT_NAMES
        .iter()
        .filter_map(|&name| targets::brow_lines(name).map(|(l, r)| (name, parts::brows(&l, &r).positions)))
        .collect();
    parts.push(part_with_shapes("Brows", parts::brows(&line, &line), shapes));

    // Static parts.
    parts.push(part_with_shapes("Hair", parts::hair(), Vec::new()));
    parts.push(part_with_shapes("Ears", parts::ears(), Vec::new()));
    parts
}

/// Builds the whole character and returns the `.glb` bytes.
pub fn build_glb() -> Vec<u8> {
    glb::write(NAME, &build_parts(), &materials())
}

/// A part whose normals come from its mesh, with shapes given as deformed positions. Normal
/// deltas are kept only where a shape moves the vertex, so a shape never touches vertices
/// outside the region it moves.
fn part_with_shapes(name: &'static str, m: mesh::MeshData, shapes: Vec<(&'static str, Vec<math::V3>)>) -> Part {
    let normals = m.normals();
    let targets = shapes
        .into_iter()
        .map(|(shape, deformed)| {
            let positions: Vec<math::V3> = deformed.iter().zip(&m.positions).map(|(&a, &b)| a - b).collect();
            let moved_normals = mesh::smooth_normals(&deformed, m.all_triangles());
            let normals = moved_normals
                .iter()
                .zip(&normals)
                .zip(&positions)
                .map(|((&a, &b), d)| {
                    let moved = d.x.abs().max(d.y.abs()).max(d.z.abs()) > glb::POSITION_EPSILON as f64;
                    if moved { a - b } else { math::V3::ZERO }
                })
                .collect();
            Target { name: shape, positions, normals }
        })
        .collect();
    Part { name, mesh: m, normals, targets }
}
