//! Framing a character's face with a camera, from the character's own bounds, whatever its
//! scale and placement (metres or centimetres, centred on the origin or standing on it).

use bevy::camera::primitives::Aabb;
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

/// Where a camera with vertical field of view `fov_y` (radians) and aspect `aspect` must stand,
/// on the face's +Z side (glTF faces +Z), to fit a box of `size` at `center` with `margin`
/// (1.0 = tight).
pub fn framing_transform(center: Vec3, size: Vec3, fov_y: f32, aspect: f32, margin: f32) -> Transform {
    let half_h = size.y / 2.0 * margin;
    let half_w = size.x / 2.0 * margin;
    let tan = (fov_y / 2.0).tan().max(1e-3);
    let distance = (half_h / tan).max(half_w / (tan * aspect.max(1e-3))) + size.z / 2.0;
    Transform::from_translation(center + Vec3::Z * distance.max(1e-3)).looking_at(center, Vec3::Y)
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
}

impl FrameFace {
    /// Frames `character` with a comfortable margin.
    pub fn new(character: Entity) -> Self {
        FrameFace { character, margin: 1.35, framed: false }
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
    meshes: Query<(&Aabb, &GlobalTransform)>,
) {
    for (mut frame, mut transform, projection) in &mut cameras {
        if frame.framed || bindings.get(frame.character).is_err() {
            continue;
        }
        let Some((min, max)) = face_bounds(frame.character, &bindings, &children, &meshes) else { continue };
        let (center, size) = face_focus(min, max);
        let (fov, aspect) = match projection {
            Projection::Perspective(p) => (p.fov, p.aspect_ratio),
            _ => (std::f32::consts::FRAC_PI_4, 1.0),
        };
        *transform = framing_transform(center, size, fov, aspect, frame.margin);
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
    }
}
