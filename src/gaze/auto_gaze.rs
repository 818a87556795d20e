//! The Bevy side of gaze (feature `bevy`), living eyes for characters: [`AutoGaze`] steps the look-at gaze (idle
//! wandering learned from capture, or a [`LookAt`] target held with saccades, fixations and face
//! scanning) and writes the eyes' angles into a [`GazeLayer`]; the rig turns them into the
//! character's look targets (ARKit `eyeLook*`).
//!
//! Characters whose eyes or head are joints are turned through them: [`GazeJoints`] is found
//! by name under the character once its hierarchy is there (eyes: `LeftEye`/`RightEye` as Ready
//! Player Me and Mixamo name them, VRoid's `J_Adj_L_FaceEye`, `eye_L`/`Eye_L`; head and neck:
//! `Head`/`Neck`, Mixamo's and VRoid's spellings). Eye joints turn by the eyes' angles unless
//! the rig already turns the eyes by morph targets; the head (and the neck, which takes 40 %)
//! turns by the head turn the look-at asks for beyond the eyes' reach ([`AutoGaze::head`]), on
//! top of whatever an animation gave the joint this frame.

use bevy::prelude::*;

use super::look_at::{LookAtGaze, LookAtParams, LookTarget};
use super::GazeMode;
use crate::face::EyeGaze;
use crate::rig::{GazeDrive, GazeJointRole, HEAD_SHARE_WITH_NECK};
use crate::runtime::{ComposedFacePose, CutsceneLayer, FaceBinding, FaceSystems, GazeLayer, LipSyncLayer};

/// Living eyes: registers [`AutoGaze`], [`LookAt`], [`CutsceneLookAt`] and [`GazeJoints`], steps
/// the gaze in [`FaceSystems::Layers`] and turns eye and head joints in [`FaceSystems::Apply`].
/// Part of [`SketchFacePlugin`](crate::SketchFacePlugin).
#[derive(Default)]
pub struct AutoGazePlugin;

impl Plugin for AutoGazePlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<AutoGaze>()
            .register_type::<CutsceneLookAt>()
            .register_type::<LookAt>()
            .register_type::<GazeJoints>()
            .add_systems(PostUpdate, (find_gaze_joints, drive_gaze).chain().in_set(FaceSystems::Layers))
            .add_systems(PostUpdate, turn_gaze_joints.in_set(FaceSystems::Apply));
    }
}

/// What a character looks at. Without it (or with [`LookAt::Idle`]) an [`AutoGaze`] wanders.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component, Clone, Debug)]
pub enum LookAt {
    /// An entity's position (its `GlobalTransform`), e.g. the player's camera.
    Entity(Entity),
    /// A point in world space.
    Point(Vec3),
    /// A face: the point between its eyes, in world space, and the distance between its eyes;
    /// the gaze scans its eyes and mouth.
    Face {
        /// Between the eyes.
        center: Vec3,
        /// Distance between the eyes, metres.
        eye_separation: f32,
    },
    /// No target: the eyes wander.
    Idle,
}

/// A look target that takes precedence over [`LookAt`] while it holds one: the cutscene player
/// sets it for gaze keys a game follows live (the camera, a named entity) and clears it after.
#[derive(Component, Clone, Copy, Debug, Default, PartialEq, Reflect)]
#[reflect(Component, Clone, Debug, Default)]
pub struct CutsceneLookAt(pub Option<LookAt>);

/// Moves a character's eyes every frame: the learned idle gaze, or toward its [`LookAt`]
/// target. Talking or listening comes from its [`LipSyncLayer`] or [`CutsceneLayer`] (speech
/// above 0 is talking). Requires a [`GazeLayer`]; deterministic for a seed.
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Clone, Debug)]
#[require(GazeLayer)]
pub struct AutoGaze {
    /// The point between the eyes in the character's own space (its root entity's), in metres;
    /// the character faces +Z, as glTF characters do.
    pub eyes_center: Vec3,
    /// Whether the eyes move.
    pub playing: bool,
    /// The head turn `[yaw, pitch]` the gaze asks for (radians), for a game that turns a head
    /// joint itself.
    pub head: [f32; 2],
    #[reflect(ignore)]
    stepper: Option<Box<LookAtGaze>>,
    seed: u64,
    /// The stepper was made for a character that cannot turn its eyes (the head takes the whole
    /// gaze shift).
    eyeless: bool,
}

impl AutoGaze {
    /// Eyes driven by the bundled gaze model; the same seed moves them the same way.
    pub fn new(seed: u64) -> AutoGaze {
        AutoGaze { eyes_center: Vec3::new(0.0, 1.6, 0.08), playing: true, head: [0.0; 2], stepper: None, seed, eyeless: false }
    }

    /// With the point between the eyes at `center` (character space).
    pub fn with_eyes_center(mut self, center: Vec3) -> AutoGaze {
        self.eyes_center = center;
        self
    }
}

impl Default for AutoGaze {
    fn default() -> Self {
        AutoGaze::new(0)
    }
}

/// The joints a character's gaze turns (see the module docs), found by [`find_gaze_joints`].
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Clone, Debug, Default)]
pub struct GazeJoints {
    /// Left and right eye joints.
    pub eyes: [Option<Entity>; 2],
    /// The head joint.
    pub head: Option<Entity>,
    /// The neck joint.
    pub neck: Option<Entity>,
    /// Per joint (left eye, right eye, head, neck): the rotation turned from and the one written
    /// last, so an animation's new rotation is seen and ours is not compounded.
    #[reflect(ignore)]
    turned: [Option<(Quat, Quat)>; 4],
}

/// Finds the [`GazeJoints`] of each [`AutoGaze`] character once its hierarchy exists, and again
/// when its children change (a scene spawns all at once under the character).
#[allow(clippy::type_complexity)]
pub fn find_gaze_joints(
    faces: Query<Entity, (With<AutoGaze>, With<Children>, Or<(Without<GazeJoints>, Changed<Children>)>)>,
    children: Query<&Children>,
    names: Query<&Name>,
    mut commands: Commands,
) {
    for root in &faces {
        let mut joints = GazeJoints::default();
        for entity in children.iter_descendants(root) {
            let Ok(name) = names.get(entity) else { continue };
            let slot = match GazeJointRole::of(name.as_str()) {
                Some(GazeJointRole::LeftEye) => &mut joints.eyes[0],
                Some(GazeJointRole::RightEye) => &mut joints.eyes[1],
                Some(GazeJointRole::Head) => &mut joints.head,
                Some(GazeJointRole::Neck) => &mut joints.neck,
                None => continue,
            };
            slot.get_or_insert(entity);
        }
        commands.entity(root).insert(joints);
    }
}

/// Turns each character's [`GazeJoints`] by its composed gaze and its head turn.
#[allow(clippy::type_complexity)]
pub fn turn_gaze_joints(
    mut faces: Query<(&AutoGaze, &mut GazeJoints, &GazeLayer, Option<&ComposedFacePose>, Option<&FaceBinding>, Option<&GlobalTransform>)>,
    mut joints: Query<(&mut Transform, Option<&ChildOf>)>,
    places: Query<&GlobalTransform>,
) {
    for (gaze, mut found, layer, composed, binding, place) in &mut faces {
        let found = &mut *found;
        let eyes = composed.map_or(layer.pose.gaze, |c| c.gaze);
        let character = place.map_or(Quat::IDENTITY, |p| p.rotation());
        // eyes the rig turns by morph targets are not turned twice
        let morph_eyes = binding.is_some_and(|b| matches!(b.report.gaze, GazeDrive::MorphTargets(_)));
        let [yaw, pitch] = gaze.head;
        let turns = [
            (found.eyes[0], (!morph_eyes).then_some(eyes.left)),
            (found.eyes[1], (!morph_eyes).then_some(eyes.right)),
            (found.head, Some(if found.neck.is_some() { [HEAD_SHARE_WITH_NECK * yaw, HEAD_SHARE_WITH_NECK * pitch] } else { [yaw, pitch] })),
            (found.neck, Some([(1.0 - HEAD_SHARE_WITH_NECK) * yaw, (1.0 - HEAD_SHARE_WITH_NECK) * pitch])),
        ];
        for (k, (joint, angles)) in turns.into_iter().enumerate() {
            let (Some(joint), Some([yaw, pitch])) = (joint, angles) else { continue };
            let Ok((mut transform, parent)) = joints.get_mut(joint) else { continue };
            // the character faces +Z: yaw > 0 turns toward -X (its right), pitch > 0 down
            let turn = character * Quat::from_rotation_y(-yaw) * Quat::from_rotation_x(pitch) * character.inverse();
            let parent = parent.and_then(|p| places.get(p.parent()).ok()).map_or(Quat::IDENTITY, |p| p.rotation());
            let (from, written) = found.turned[k].unwrap_or((transform.rotation, transform.rotation));
            // a rotation we did not write is an animation's (or the rest pose): turn from it
            let from = if transform.rotation != written { transform.rotation } else { from };
            let rotation = (parent.inverse() * turn * parent * from).normalize();
            if transform.rotation != rotation {
                transform.rotation = rotation;
            }
            found.turned[k] = Some((from, rotation));
        }
    }
}

/// Steps every [`AutoGaze`] and writes its eyes into its [`GazeLayer`] (marked changed only
/// when the angles change).
#[allow(clippy::type_complexity)]
pub fn drive_gaze(
    time: Res<Time>,
    mut faces: Query<(
        &mut AutoGaze,
        (Option<&LookAt>, Option<&CutsceneLookAt>),
        Option<&GlobalTransform>,
        (Option<&LipSyncLayer>, Option<&CutsceneLayer>),
        (Option<&GazeJoints>, Option<&FaceBinding>),
        &mut GazeLayer,
    )>,
    places: Query<&GlobalTransform>,
) {
    let dt = time.delta_secs();
    for (mut gaze, (look_at, scripted), place, (lipsync, cutscene), (joints, binding), mut layer) in &mut faces {
        if !gaze.playing {
            continue;
        }
        let gaze = &mut *gaze;
        // A character with neither eye joints nor look targets (the shared robot) looks with its
        // head alone: the head takes the whole gaze shift, not only what eyes cannot reach.
        let eyeless = joints.is_some_and(|j| j.eyes == [None, None]) && binding.is_some_and(|b| b.report.gaze == GazeDrive::None);
        if eyeless != gaze.eyeless {
            gaze.eyeless = eyeless;
            gaze.stepper = None;
        }
        let stepper = gaze.stepper.get_or_insert_with(|| {
            let mut params = LookAtParams::default();
            if eyeless {
                params.head.share = 1.0;
            }
            Box::new(LookAtGaze::new(super::bundled_model(), params, gaze.seed).expect("the default look-at parameters are valid"))
        });
        let speaking = |l: &crate::face::LayerPose| l.weights.speech > 0.0 && l.pose.speech > 0.0;
        let talking = lipsync.is_some_and(|l| speaking(&l.0)) || cutscene.is_some_and(|c| speaking(&c.0));
        stepper.set_mode(if talking { GazeMode::Talking } else { GazeMode::Listening });
        // The target in the head's rest frame: the character's space, from the eyes' centre.
        // The head's rest frame: the character's orientation, at the head joint where there is
        // one, else at `eyes_center`.
        let character = place.copied().unwrap_or_default();
        let head_joint = joints.and_then(|j| j.head).and_then(|h| places.get(h).ok());
        let head = match head_joint {
            Some(joint) => bevy::math::Affine3A::from_rotation_translation(character.rotation(), joint.translation()),
            None => character.affine() * bevy::math::Affine3A::from_translation(gaze.eyes_center),
        };
        let to_head = head.inverse();
        let local = |p: Vec3| to_head.transform_point3(p).to_array();
        let look = scripted.and_then(|s| s.0).or(look_at.copied()).unwrap_or(LookAt::Idle);
        let target = match look {
            LookAt::Entity(entity) => places.get(entity).ok().map(|p| LookTarget::Point(local(p.translation()))),
            LookAt::Point(p) => Some(LookTarget::Point(local(p))),
            LookAt::Face { center, eye_separation } => Some(LookTarget::Face { center: local(center), eye_separation }),
            LookAt::Idle => None,
        };
        // a target the stepper refuses (NaN) leaves the previous one in place
        let _ = stepper.set_look_target(target);
        // While a cutscene's gaze lane owns the eyes the head stays still, as the lane has it.
        let out = if cutscene.is_some_and(|c| c.0.weights.gaze > 0.0) { stepper.step_with_head(dt, [0.0; 2]) } else { stepper.step(dt) };
        gaze.head = out.head;
        let eyes = EyeGaze { left: out.eyes.left, right: out.eyes.right };
        if layer.pose.gaze != eyes {
            layer.pose.gaze = eyes;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bundled_gaze_model_parses_and_drives_a_look_at() {
        let model = crate::gaze::bundled_model();
        assert_eq!(model.modes.len(), 3);
        let mut gaze = LookAtGaze::new(model, LookAtParams::default(), 1).unwrap();
        let out = (0..120).map(|_| gaze.step(1.0 / 60.0)).last().unwrap();
        assert!(out.eyes.left.iter().chain(&out.eyes.right).all(|a| a.is_finite() && a.abs() < 0.7), "{out:?}");
    }
}
