//! Framing a character's face with a camera, from the character's own bounds, whatever its
//! scale and placement (metres or centimetres, centred on the origin or standing on it) and
//! whichever way it faces.
//!
//! The face is the bounds of the character's morph meshes (a head, or the top of a tall body
//! whose face targets live on the body mesh). Its front is found from the face itself: the
//! vertices the morph targets move (eyes, brows, mouth) lie on the front of the head, so the
//! horizontal direction from the face's centre to their centroid, weighted by how far the targets
//! move them, points out of the face. That holds for files that face +Z (the glTF convention),
//! for VRM 0.x avatars that face -Z, and for exports rotated by their converter. When the mesh
//! data is not on the CPU (a renderer that keeps meshes in the render world only) the glTF
//! convention, +Z, is used.

use bevy::camera::primitives::Aabb;
use bevy::ecs::system::SystemParam;
use bevy::mesh::morph::MeshMorphWeights;
use bevy::mesh::skinning::{SkinnedMesh, SkinnedMeshInverseBindposes};
use bevy::mesh::{Mesh, Mesh3d, VertexAttributeValues};
use bevy::prelude::*;

use super::FaceBinding;

/// The box to frame for a face, given the world-space bounds of the character's face meshes
/// (its morph meshes): the bounds themselves for a head, or the top of a tall single mesh (a
/// full body whose face targets live on the body mesh), as wide as it is deep.
pub fn face_focus(min: Vec3, max: Vec3) -> (Vec3, Vec3) {
    let size = max - min;
    let width = size.x.max(size.z).max(f32::EPSILON);
    if size.y > 2.5 * width {
        // A full body: the head is roughly the top `width` of it.
        let head = 1.2 * width;
        let center = Vec3::new((min.x + max.x) / 2.0, max.y - head / 2.0, (min.z + max.z) / 2.0);
        (center, Vec3::new(size.x, head, size.z))
    } else {
        ((min + max) / 2.0, size)
    }
}

/// Roughly where the point between the eyes of a face with these world-space bounds is (for
/// gaze when nothing better is known): a little above the middle of the framed head and near
/// its front (glTF faces +Z).
pub fn estimated_eyes_center(min: Vec3, max: Vec3) -> Vec3 {
    let (center, size) = face_focus(min, max);
    center + Vec3::new(0.0, 0.1 * size.y, 0.35 * size.z)
}

/// Where a camera with vertical field of view `fov_y` (radians) and aspect `aspect` must stand,
/// on the face's +Z side (glTF faces +Z), to fit a box of `size` at `center` with `margin`
/// (1.0 = tight).
pub fn framing_transform(center: Vec3, size: Vec3, fov_y: f32, aspect: f32, margin: f32) -> Transform {
    framing_transform_from(center, size, Vec3::Z, fov_y, aspect, margin)
}

/// [`framing_transform`] for a face looking along `front` (a horizontal direction; anything
/// degenerate counts as +Z): the camera stands in front of the face and looks back at it.
pub fn framing_transform_from(center: Vec3, size: Vec3, front: Vec3, fov_y: f32, aspect: f32, margin: f32) -> Transform {
    let front = Vec3::new(front.x, 0.0, front.z).try_normalize().unwrap_or(Vec3::Z);
    // The box's extent across and along the view.
    let across = (size.x * front.z).abs() + (size.z * front.x).abs();
    let along = (size.x * front.x).abs() + (size.z * front.z).abs();
    let half_h = size.y / 2.0 * margin;
    let half_w = across / 2.0 * margin;
    let tan = (fov_y / 2.0).tan().max(1e-3);
    let distance = (half_h / tan).max(half_w / (tan * aspect.max(1e-3))) + along / 2.0;
    Transform::from_translation(center + front * distance.max(1e-3)).looking_at(center, Vec3::Y)
}

/// What [`face_front`] reads: the morph meshes, their skins and the meshes' CPU data.
#[derive(SystemParam)]
pub struct FaceMeshes<'w, 's> {
    children: Query<'w, 's, &'static Children>,
    meshes: Query<'w, 's, (&'static Mesh3d, &'static GlobalTransform, Option<&'static SkinnedMesh>), With<MeshMorphWeights>>,
    transforms: Query<'w, 's, &'static GlobalTransform>,
    mesh_assets: Res<'w, Assets<Mesh>>,
    bindposes: Res<'w, Assets<SkinnedMeshInverseBindposes>>,
}

/// The horizontal direction the face looks along, from where its morph targets move vertices
/// (see the module docs), with skinned meshes in their skinned pose: `None` when the meshes'
/// data is not on the CPU or nothing moves.
pub fn face_front(binding: &FaceBinding, inputs: &FaceMeshes) -> Option<Vec3> {
    let mut moved = Vec3::ZERO;
    let mut moved_weight = 0.0f32;
    let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for node in &binding.nodes {
        for entity in std::iter::once(node.entity).chain(inputs.children.iter_descendants(node.entity)) {
            let Ok((mesh3d, transform, skin)) = inputs.meshes.get(entity) else { continue };
            let Some(mesh) = inputs.mesh_assets.get(&mesh3d.0) else { continue };
            let Ok(VertexAttributeValues::Float32x3(positions)) = mesh.try_attribute(Mesh::ATTRIBUTE_POSITION) else { continue };
            let Ok(targets) = mesh.try_morph_targets() else { continue };
            let vertices = positions.len();
            if vertices == 0 || targets.len() % vertices != 0 {
                continue;
            }
            let place = skinning(mesh, skin, inputs);
            // Bevy stores the displacements target after target.
            for (v, p) in positions.iter().enumerate() {
                let world = match &place {
                    Some((joints, indices, weights)) => {
                        let mut m = Mat4::ZERO;
                        for k in 0..4 {
                            if let Some(joint) = joints.get(indices[v][k] as usize) {
                                m += *joint * weights[v][k];
                            }
                        }
                        m.transform_point3(Vec3::from(*p))
                    }
                    None => transform.transform_point(Vec3::from(*p)),
                };
                if !world.is_finite() {
                    continue;
                }
                min = min.min(world);
                max = max.max(world);
                let w: f32 = targets.iter().skip(v).step_by(vertices).map(|d| d.position.length()).sum();
                if w.is_finite() && w > 0.0 {
                    moved += world * w;
                    moved_weight += w;
                }
            }
        }
    }
    if moved_weight <= 0.0 || !min.is_finite() {
        return None;
    }
    let offset = moved / moved_weight - (min + max) / 2.0;
    Vec3::new(offset.x, 0.0, offset.z).try_normalize()
}

/// Joint matrices (world from mesh, per joint), joint indices and weights of a skinned mesh.
type Skinning<'m> = (Vec<Mat4>, &'m [[u16; 4]], &'m [[f32; 4]]);

fn skinning<'m>(mesh: &'m Mesh, skin: Option<&SkinnedMesh>, inputs: &FaceMeshes) -> Option<Skinning<'m>> {
    let skin = skin?;
    let bindposes = inputs.bindposes.get(&skin.inverse_bindposes)?;
    let Ok(VertexAttributeValues::Uint16x4(indices)) = mesh.try_attribute(Mesh::ATTRIBUTE_JOINT_INDEX) else { return None };
    let Ok(VertexAttributeValues::Float32x4(weights)) = mesh.try_attribute(Mesh::ATTRIBUTE_JOINT_WEIGHT) else { return None };
    let joints = skin
        .joints
        .iter()
        .zip(bindposes.iter())
        .map(|(joint, inverse_bind)| inputs.transforms.get(*joint).map_or(Mat4::IDENTITY, |g| g.to_matrix()) * *inverse_bind)
        .collect();
    Some((joints, indices, weights))
}

/// Put on a camera to have it frame a character's face once the character is bound and its
/// bounds are known; the component stays, with `framed` set, so a new character (or a
/// `framed = false`) frames again.
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component)]
pub struct FrameFace {
    /// The [`FaceCharacter`](super::FaceCharacter) to frame.
    pub character: Entity,
    /// Space around the face: 1.0 is tight, 1.4 leaves room.
    pub margin: f32,
    /// Set once framed.
    pub framed: bool,
    /// The direction the face looks along, found when framed (world space, horizontal).
    pub front: Vec3,
}

impl FrameFace {
    /// Frames `character` with a comfortable margin.
    pub fn new(character: Entity) -> Self {
        FrameFace { character, margin: 1.35, framed: false, front: Vec3::Z }
    }
}

/// World-space bounds of every mesh below the character's bound morph nodes (or below the
/// character, when it has none), once their `Aabb`s exist.
pub fn face_bounds(
    character: Entity,
    bindings: &Query<&FaceBinding>,
    children: &Query<&Children>,
    meshes: &Query<(&Aabb, &GlobalTransform)>,
) -> Option<(Vec3, Vec3)> {
    let roots: Vec<Entity> = match bindings.get(character) {
        Ok(b) if !b.nodes.is_empty() => b.nodes.iter().map(|n| n.entity).collect(),
        _ => vec![character],
    };
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    for root in roots {
        for entity in std::iter::once(root).chain(children.iter_descendants(root)) {
            let Ok((aabb, transform)) = meshes.get(entity) else { continue };
            let c = Vec3::from(aabb.center);
            let h = Vec3::from(aabb.half_extents);
            for corner in 0..8 {
                let sign = Vec3::new(
                    if corner & 1 == 0 { -1.0 } else { 1.0 },
                    if corner & 2 == 0 { -1.0 } else { 1.0 },
                    if corner & 4 == 0 { -1.0 } else { 1.0 },
                );
                let p = transform.transform_point(c + h * sign);
                min = min.min(p);
                max = max.max(p);
            }
        }
    }
    min.is_finite().then_some((min, max))
}

/// Moves each [`FrameFace`] camera in front of its character's face once the bounds are known.
pub fn frame_faces(
    mut cameras: Query<(&mut FrameFace, &mut Transform, &Projection)>,
    bindings: Query<&FaceBinding>,
    children: Query<&Children>,
    bounds: Query<(&Aabb, &GlobalTransform)>,
    face_meshes: FaceMeshes,
) {
    for (mut frame, mut transform, projection) in &mut cameras {
        if frame.framed || bindings.get(frame.character).is_err() {
            continue;
        }
        let Some((min, max)) = face_bounds(frame.character, &bindings, &children, &bounds) else { continue };
        let (center, size) = face_focus(min, max);
        let (fov, aspect) = match projection {
            Projection::Perspective(p) => (p.fov, p.aspect_ratio),
            _ => (std::f32::consts::FRAC_PI_4, 1.0),
        };
        let front = bindings.get(frame.character).ok().and_then(|b| face_front(b, &face_meshes)).unwrap_or(Vec3::Z);
        *transform = framing_transform_from(center, size, front, fov, aspect, frame.margin);
        frame.front = front;
        frame.framed = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_is_framed_whole_and_body_by_its_top() {
        let (c, s) = face_focus(Vec3::new(-0.1, 1.5, -0.1), Vec3::new(0.1, 1.8, 0.12));
        assert!((c - Vec3::new(0.0, 1.65, 0.01)).length() < 1e-5);
        assert!((s - Vec3::new(0.2, 0.3, 0.22)).length() < 1e-5);
        // A 1.8 m body, 0.4 m wide: frame its top 0.48 m.
        let (c, s) = face_focus(Vec3::new(-0.2, 0.0, -0.2), Vec3::new(0.2, 1.8, 0.2));
        assert!((c.y - (1.8 - 0.24)).abs() < 1e-5);
        assert!((s.y - 0.48).abs() < 1e-5);
    }

    #[test]
    fn framing_scales_with_the_character() {
        let metres = framing_transform(Vec3::ZERO, Vec3::splat(0.3), 0.8, 1.5, 1.3);
        let centimetres = framing_transform(Vec3::ZERO, Vec3::splat(30.0), 0.8, 1.5, 1.3);
        assert!((centimetres.translation.z / metres.translation.z - 100.0).abs() < 1e-3);
        // Looks at the face from +Z.
        assert!(metres.forward().dot(Vec3::NEG_Z) > 0.999);
        // a face looking along -X is seen from -X, its depth (x) now along the view
        let side = framing_transform_from(Vec3::ZERO, Vec3::new(0.3, 0.3, 0.1), Vec3::NEG_X, 0.8, 1.5, 1.3);
        assert!(side.translation.x < -0.1 && side.translation.z.abs() < 1e-5);
        assert!(side.forward().dot(Vec3::X) > 0.999);
        // a degenerate front falls back to +Z
        assert_eq!(framing_transform_from(Vec3::ZERO, Vec3::ONE, Vec3::Y, 0.8, 1.0, 1.0), framing_transform(Vec3::ZERO, Vec3::ONE, 0.8, 1.0, 1.0));
    }
}
