//! The Bevy side of face layers ([`crate::face::layers`]): one component per source, merged by
//! one system, so no writer of a face overwrites another by system order.
//!
//! | component | written by | claims |
//! |---|---|---|
//! | [`FacePose`] | user code (the base) | everything, under all layers |
//! | [`CutsceneLayer`] | the cutscene player | expressions, speech, blinks |
//! | [`LipSyncLayer`] | lip-sync playback and live voice | speech |
//! | [`SketchLayer`] | sketch input (per sketched region) | expressions |
//! | [`BlinkLayer`] | [`AutoBlink`](crate::runtime::AutoBlink) | blinks |
//!
//! Sources write their layer in `Update`, or in `PostUpdate` in [`FaceSystems::Layers`]
//! (`FaceSystems` is in the runtime module); [`compose_face_layers`] then merges the base and every
//! layer in [`LAYER_ORDER`](crate::face::layers::LAYER_ORDER) into [`ComposedFacePose`] in
//! [`FaceSystems::Compose`], and only when one of them changed; [`FaceSystems::Apply`] writes the
//! composed pose into `MorphWeights`.
//!
//! [`FaceSystems::Layers`]: super::FaceSystems::Layers
//! [`FaceSystems::Compose`]: super::FaceSystems::Compose
//! [`FaceSystems::Apply`]: super::FaceSystems::Apply

use bevy::prelude::*;

use crate::face::{FacePose, LayerPose, LayerWeights, compose};

use super::FaceRuntimeSettings;

macro_rules! layer_component {
    ($(#[$doc:meta])* $name:ident, $weights:expr) => {
        $(#[$doc])*
        #[derive(Component, Clone, Debug, PartialEq, Reflect, Deref, DerefMut)]
        #[reflect(Component, Default, Clone, Debug)]
        pub struct $name(pub LayerPose);

        impl Default for $name {
            fn default() -> Self {
                $name(LayerPose::claiming($weights))
            }
        }
    };
}

layer_component!(
    /// A playing cutscene's contribution (keys, its lip-sync and its blinks), written by the
    /// cutscene player. Claims every channel by default.
    CutsceneLayer,
    LayerWeights::ALL
);
layer_component!(
    /// Lip-sync's contribution (mouth shapes, jaw and speech strength), written by lip-sync
    /// playback and live voice. Claims the speech channels by default.
    LipSyncLayer,
    LayerWeights::SPEECH
);
layer_component!(
    /// Sketch input's contribution: each region claimed once a stroke was recognized for it.
    /// Claims nothing until then.
    SketchLayer,
    LayerWeights::NONE
);
layer_component!(
    /// Procedural blinks' contribution, written by `AutoBlink`. Claims the blinks by default.
    BlinkLayer,
    LayerWeights::BLINK
);

/// What the face shows: the base [`FacePose`] with every layer composed over it. Written by
/// [`compose_face_layers`] only; read it to see the face as shown (a UI, a test).
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default, Clone, Debug)]
pub struct ComposedFacePose {
    pose: FacePose,
    /// Which layers were present at the last composition (a removed layer recomposes).
    layers: u8,
    /// The next composition, kept to reuse its storage.
    #[reflect(ignore)]
    next: FacePose,
}

impl ComposedFacePose {
    /// The composed pose.
    pub fn pose(&self) -> &FacePose {
        &self.pose
    }
}

impl std::ops::Deref for ComposedFacePose {
    type Target = FacePose;
    fn deref(&self) -> &FacePose {
        &self.pose
    }
}

/// The layers of one face, as a query item.
pub type FaceLayersQuery<'a> = (
    Option<Ref<'a, CutsceneLayer>>,
    Option<Ref<'a, LipSyncLayer>>,
    Option<Ref<'a, SketchLayer>>,
    Option<Ref<'a, BlinkLayer>>,
);

/// Faces with no layer component: their composed pose is their base pose.
type PlainFaces<'w, 's> = Query<
    'w,
    's,
    (Ref<'static, FacePose>, &'static mut ComposedFacePose),
    (Without<CutsceneLayer>, Without<LipSyncLayer>, Without<SketchLayer>, Without<BlinkLayer>),
>;

/// Faces with at least one layer component.
type LayeredFaces<'w, 's> = Query<
    'w,
    's,
    (Ref<'static, FacePose>, FaceLayersQuery<'static>, &'static mut ComposedFacePose),
    Or<(With<CutsceneLayer>, With<LipSyncLayer>, With<SketchLayer>, With<BlinkLayer>)>,
>;

/// Merges each face's base pose and layers into its [`ComposedFacePose`] when any of them
/// changed, was added or was removed; marks the composed pose changed only when it differs.
/// Allocation-free after the first frames. Faces without layers (most of a crowd) go through a
/// query of their own that fetches no layer at all. Faces are composed in parallel on Bevy's
/// compute task pool (see [`FaceRuntimeSettings::parallel`]); each face is computed alone, so
/// the result is the serial one exactly.
pub fn compose_face_layers(mut faces: ParamSet<(PlainFaces, LayeredFaces)>, settings: Option<Res<FaceRuntimeSettings>>) {
    let parallel = FaceRuntimeSettings::parallel(settings.as_deref());
    let plain = |(base, mut composed): (Ref<FacePose>, Mut<ComposedFacePose>)| {
        // A layer removed since the last composition leaves `layers` set: recompose then too.
        if !(base.is_changed() || composed.layers != 0 || composed.is_added()) {
            return;
        }
        let state = composed.bypass_change_detection();
        state.layers = 0;
        if state.pose != *base {
            state.pose.copy_from(&base);
            composed.set_changed();
        }
    };
    if parallel {
        faces.p0().par_iter_mut().for_each(plain);
    } else {
        faces.p0().iter_mut().for_each(plain);
    }
    let layered = |(base, (cutscene, lipsync, sketch, blink), mut composed): LayeredItem| {
        let present = [cutscene.is_some(), lipsync.is_some(), sketch.is_some(), blink.is_some()]
            .iter()
            .enumerate()
            .fold(0u8, |mask, (i, p)| mask | ((*p as u8) << i));
        let changed = base.is_changed()
            || cutscene.as_ref().is_some_and(|l| l.is_changed())
            || lipsync.as_ref().is_some_and(|l| l.is_changed())
            || sketch.as_ref().is_some_and(|l| l.is_changed())
            || blink.as_ref().is_some_and(|l| l.is_changed())
            || present != composed.layers
            || composed.is_added();
        if !changed {
            return;
        }
        let state = composed.bypass_change_detection();
        state.layers = present;
        let layers = [
            cutscene.as_deref().map(|l| &l.0),
            lipsync.as_deref().map(|l| &l.0),
            sketch.as_deref().map(|l| &l.0),
            blink.as_deref().map(|l| &l.0),
        ];
        compose(&base, layers.into_iter().flatten(), &mut state.next);
        if state.next != state.pose {
            std::mem::swap(&mut state.next, &mut state.pose);
            composed.set_changed();
        }
    };
    if parallel {
        faces.p1().par_iter_mut().for_each(layered);
    } else {
        faces.p1().iter_mut().for_each(layered);
    }
}

/// One item of [`LayeredFaces`].
type LayeredItem<'w> = (Ref<'w, FacePose>, FaceLayersQuery<'w>, Mut<'w, ComposedFacePose>);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::face::{Expression, FaceRegion, LayerWeights};
    use bevy::ecs::schedule::Schedule;

    fn composed(world: &World, face: Entity) -> FacePose {
        world.get::<ComposedFacePose>(face).unwrap().pose().clone()
    }

    #[test]
    fn adding_changing_and_removing_a_layer_recomposes_the_face() {
        let mut world = World::new();
        let mut schedule = Schedule::default();
        schedule.add_systems(compose_face_layers);
        let base = FacePose::uniform(Expression::Sad);
        let face = world.spawn((base.clone(), ComposedFacePose::default())).id();
        schedule.run(&mut world);
        assert_eq!(composed(&world, face), base, "no layers: the base pose itself");

        let mut sketch = LayerPose::claiming(LayerWeights::NONE);
        sketch.set_region(FaceRegion::LeftEye, FacePose::uniform(Expression::Happy).expressions[0]);
        world.entity_mut(face).insert(SketchLayer(sketch.clone()));
        schedule.run(&mut world);
        let shown = composed(&world, face);
        assert_eq!(shown.expressions[0], FacePose::uniform(Expression::Happy).expressions[0]);
        assert_eq!(shown.expressions[1], base.expressions[1], "the layer claims only the left eye");

        sketch.set_region(FaceRegion::LeftEye, FacePose::uniform(Expression::Angry).expressions[0]);
        world.entity_mut(face).insert(SketchLayer(sketch));
        schedule.run(&mut world);
        assert_eq!(composed(&world, face).expressions[0], FacePose::uniform(Expression::Angry).expressions[0]);

        // Removing the last layer moves the face to the plain query: it must still recompose.
        world.entity_mut(face).remove::<SketchLayer>();
        schedule.run(&mut world);
        assert_eq!(composed(&world, face), base, "the removed layer no longer shows");
    }
}
