//! Face layers in Bevy: one component per source, their order ([`LAYER_ORDER`], here beside the
//! components it orders), and one system merging them with [`crate::face::layers`]'s ECS-free
//! composition, so no writer of a face overwrites another by system order.
//!
//! | component | written by | claims |
//! |---|---|---|
//! | [`FacePose`] | user code (the base) | everything, under all layers |
//! | [`GazeLayer`] | [`AutoGaze`](crate::gaze::AutoGaze) (look-at, idle eyes) | gaze |
//! | [`CutsceneLayer`] | the cutscene player | expressions, speech, blinks |
//! | [`LipSyncLayer`] | lip-sync playback and live voice | speech |
//! | [`SketchLayer`] | sketch input (per sketched region) | expressions |
//! | [`BlinkLayer`] | [`AutoBlink`](crate::timeline::AutoBlink) | blinks |
//!
//! Sources write their layer in `Update`, or in `PostUpdate` in [`FaceSystems::Layers`]
//! (`FaceSystems` is in the runtime module); [`compose_face_layers`] then merges the base and every
//! layer in [`LAYER_ORDER`] into [`ComposedFacePose`] in
//! [`FaceSystems::Compose`], and only when one of them changed; [`FaceSystems::Apply`] writes the
//! composed pose into `MorphWeights`.
//!
//! [`FaceSystems::Layers`]: super::FaceSystems::Layers
//! [`FaceSystems::Compose`]: super::FaceSystems::Compose
//! [`FaceSystems::Apply`]: super::FaceSystems::Apply

use bevy::ecs::system::SystemParam;
use bevy::prelude::*;

use crate::face::{FacePose, LayerPose, LayerWeights, compose};

use super::FaceRuntimeSettings;

/// The sources of face layers, bottom to top: the order in which their layers are laid over
/// the base ([`LAYER_ORDER`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Reflect)]
pub enum LayerSource {
    /// Where the eyes look: look-at and idle eyes ([`crate::gaze`]), under everything that
    /// might key the eyes.
    Gaze,
    /// A playing cutscene (keys, its lip-sync and its blinks).
    Cutscene,
    /// Lip-sync playback of a line or live voice, outside a cutscene.
    LipSync,
    /// Strokes being sketched (the studio's and the in-game sketch input).
    Sketch,
    /// Procedural blinks outside a cutscene.
    Blink,
}

/// [`LayerSource`]s bottom to top. The base (user code's `FacePose`) lies under all of them;
/// [`compose_face_layers`] composes the components in this order (a unit test checks that the
/// components' sources read in it).
pub const LAYER_ORDER: [LayerSource; 5] = [LayerSource::Gaze, LayerSource::Cutscene, LayerSource::LipSync, LayerSource::Sketch, LayerSource::Blink];

/// A layer component: its source, whose place in [`LAYER_ORDER`] is its place in the face.
pub trait FaceLayer: Component {
    /// Which source writes it.
    const SOURCE: LayerSource;
}

macro_rules! layer_component {
    ($(#[$doc:meta])* $name:ident, $source:expr, $weights:expr) => {
        $(#[$doc])*
        #[derive(Component, Clone, Debug, PartialEq, Reflect, Deref, DerefMut)]
        #[reflect(Component, Default, Clone, Debug)]
        pub struct $name(pub LayerPose);

        impl Default for $name {
            fn default() -> Self {
                $name(LayerPose::claiming($weights))
            }
        }

        impl FaceLayer for $name {
            const SOURCE: LayerSource = $source;
        }
    };
}

layer_component!(
    /// Where the eyes look, written by `AutoGaze` (look-at and idle eyes). Claims the gaze by
    /// default.
    GazeLayer,
    LayerSource::Gaze,
    LayerWeights::GAZE
);
layer_component!(
    /// A playing cutscene's contribution (keys, its lip-sync and its blinks), written by the
    /// cutscene player. Claims every channel but the gaze by default; a cutscene with a gaze
    /// lane claims the gaze while its lane owns the eyes (see
    /// [`PreparedCutscene::gaze_claim`](crate::cutscene::PreparedCutscene::gaze_claim)), so
    /// without one the eyes below it keep moving.
    CutsceneLayer,
    LayerSource::Cutscene,
    LayerWeights { gaze: 0.0, ..LayerWeights::ALL }
);
layer_component!(
    /// Lip-sync's contribution (mouth shapes, jaw and speech strength), written by lip-sync
    /// playback and live voice. Claims the speech channels by default.
    LipSyncLayer,
    LayerSource::LipSync,
    LayerWeights::SPEECH
);
layer_component!(
    /// Sketch input's contribution: each region claimed once a stroke was recognized for it.
    /// Claims nothing until then.
    SketchLayer,
    LayerSource::Sketch,
    LayerWeights::NONE
);
layer_component!(
    /// Procedural blinks' contribution, written by `AutoBlink`. Claims the blinks by default.
    BlinkLayer,
    LayerSource::Blink,
    LayerWeights::BLINK
);

/// What the face shows: the base [`FacePose`] with every layer composed over it. Written by
/// [`compose_face_layers`] only; read it to see the face as shown (a UI, a test).
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default, Clone, Debug)]
pub struct ComposedFacePose {
    pose: FacePose,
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
    Option<Ref<'a, GazeLayer>>,
    Option<Ref<'a, CutsceneLayer>>,
    Option<Ref<'a, LipSyncLayer>>,
    Option<Ref<'a, SketchLayer>>,
    Option<Ref<'a, BlinkLayer>>,
);

/// No layer component.
type Plain = (Without<GazeLayer>, Without<CutsceneLayer>, Without<LipSyncLayer>, Without<SketchLayer>, Without<BlinkLayer>);
/// At least one layer component.
type Layered = Or<(With<GazeLayer>, With<CutsceneLayer>, With<LipSyncLayer>, With<SketchLayer>, With<BlinkLayer>)>;
/// The base or a layer changed or was added (a new face's base is new). The filters read only
/// change ticks, so a crowd in which nothing changed costs a pass over them.
type Recompose = Or<(Changed<FacePose>, Changed<GazeLayer>, Changed<CutsceneLayer>, Changed<LipSyncLayer>, Changed<SketchLayer>, Changed<BlinkLayer>)>;

/// Faces with no layer component whose base changed: their composed pose is their base pose.
type PlainFaces<'w, 's> = Query<'w, 's, (Ref<'static, FacePose>, &'static mut ComposedFacePose), (Plain, Changed<FacePose>)>;

/// Faces with at least one layer component, one of which (or the base) changed.
type LayeredFaces<'w, 's> = Query<'w, 's, (Ref<'static, FacePose>, FaceLayersQuery<'static>, &'static mut ComposedFacePose), (Layered, Recompose)>;

/// The same faces whatever changed, for those that lost a layer.
type AllPlainFaces<'w, 's> = Query<'w, 's, (Ref<'static, FacePose>, &'static mut ComposedFacePose), Plain>;
type AllLayeredFaces<'w, 's> = Query<'w, 's, (Ref<'static, FacePose>, FaceLayersQuery<'static>, &'static mut ComposedFacePose), Layered>;

/// Faces that lost a layer since the last composition.
#[derive(SystemParam)]
pub struct RemovedLayers<'w, 's> {
    gaze: RemovedComponents<'w, 's, GazeLayer>,
    cutscene: RemovedComponents<'w, 's, CutsceneLayer>,
    lipsync: RemovedComponents<'w, 's, LipSyncLayer>,
    sketch: RemovedComponents<'w, 's, SketchLayer>,
    blink: RemovedComponents<'w, 's, BlinkLayer>,
}

/// Merges each face's base pose and layers into its [`ComposedFacePose`] when any of them
/// changed, was added or was removed; marks the composed pose changed only when it differs.
/// Allocation-free after the first frames. Faces without layers (most of a crowd) go through a
/// query of their own that fetches no layer at all. Faces are composed in parallel on Bevy's
/// compute task pool (see [`FaceRuntimeSettings::parallel`]); each face is computed alone, so
/// the result is the serial one exactly.
pub fn compose_face_layers(
    mut faces: ParamSet<(PlainFaces, LayeredFaces, AllPlainFaces, AllLayeredFaces)>,
    mut removed: RemovedLayers,
    mut lost_layer: Local<Vec<Entity>>,
    mut counts: Local<(bevy::utils::Parallel<usize>, [usize; 2])>,
    settings: Option<Res<FaceRuntimeSettings>>,
) {
    // Each pass goes parallel when its previous frame had enough faces to be worth it.
    let (counters, processed) = &mut *counts;
    let wide = processed.map(|n| FaceRuntimeSettings::parallel_for(settings.as_deref(), n));
    let count = |counter: &mut usize| *counter += 1;
    if wide[0] {
        faces.p0().par_iter_mut().for_each_init(|| counters.borrow_local_mut(), |c, face| {
            count(c);
            compose_plain(face);
        });
    } else {
        let mut c = counters.borrow_local_mut();
        faces.p0().iter_mut().for_each(|face| {
            count(&mut c);
            compose_plain(face);
        });
    }
    processed[0] = counters.iter_mut().map(std::mem::take).sum();
    if wide[1] {
        faces.p1().par_iter_mut().for_each_init(|| counters.borrow_local_mut(), |c, face| {
            count(c);
            compose_layered(face);
        });
    } else {
        let mut c = counters.borrow_local_mut();
        faces.p1().iter_mut().for_each(|face| {
            count(&mut c);
            compose_layered(face);
        });
    }
    processed[1] = counters.iter_mut().map(std::mem::take).sum();
    // A face that lost a layer shows what is left (recomposing one that also changed this frame
    // gives the same pose again).
    lost_layer.clear();
    lost_layer.extend(removed.gaze.read().chain(removed.cutscene.read()).chain(removed.lipsync.read()).chain(removed.sketch.read()).chain(removed.blink.read()));
    lost_layer.sort_unstable();
    lost_layer.dedup();
    for &entity in lost_layer.iter() {
        if let Ok(face) = faces.p2().get_mut(entity) {
            compose_plain(face);
        } else if let Ok(face) = faces.p3().get_mut(entity) {
            compose_layered(face);
        }
    }
}

fn compose_plain((base, mut composed): (Ref<FacePose>, Mut<ComposedFacePose>)) {
    if composed.pose != *base {
        composed.pose.copy_from(&base);
    }
}

fn compose_layered((base, (gaze, cutscene, lipsync, sketch, blink), mut composed): LayeredItem) {
    let state = composed.bypass_change_detection();
    let layers = [
        gaze.as_deref().map(|l| &l.0),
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
    fn the_components_are_composed_in_the_layer_order() {
        // the order of FaceLayersQuery, and so of compose_layered's list
        let sources = [GazeLayer::SOURCE, CutsceneLayer::SOURCE, LipSyncLayer::SOURCE, SketchLayer::SOURCE, BlinkLayer::SOURCE];
        assert_eq!(sources, LAYER_ORDER);
        let mut sorted = LAYER_ORDER;
        sorted.sort();
        assert_eq!(sorted, LAYER_ORDER, "the enum's own order is the layer order");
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

        // Removing one of two layers recomposes from the one left.
        let mut blink = BlinkLayer::default();
        blink.pose.blink = [1.0, 1.0];
        world.entity_mut(face).insert(blink);
        schedule.run(&mut world);
        assert_eq!(composed(&world, face).blink, [1.0, 1.0]);
        world.entity_mut(face).remove::<BlinkLayer>();
        schedule.run(&mut world);
        assert_eq!(composed(&world, face).blink, base.blink, "the removed blink layer no longer shows");
        assert_eq!(composed(&world, face).expressions[0], FacePose::uniform(Expression::Angry).expressions[0], "the sketch layer still does");

        // Removing the last layer moves the face to the plain query: it must still recompose.
        world.entity_mut(face).remove::<SketchLayer>();
        schedule.run(&mut world);
        assert_eq!(composed(&world, face), base, "the removed layer no longer shows");
        // Nothing changed: nothing recomposes (the composed pose is not marked changed).
        let tick = world.entity(face).get_ref::<ComposedFacePose>().unwrap().last_changed();
        schedule.run(&mut world);
        assert_eq!(world.entity(face).get_ref::<ComposedFacePose>().unwrap().last_changed(), tick);
    }
}
