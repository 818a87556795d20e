//! The Bevy side of the rig: binds a character's `MorphWeights` to its face rig once its scene
//! is ready, and writes every [`FacePose`] into them each frame.
//!
//! Put [`FaceCharacter`] on the entity that carries the character's `WorldAssetRoot`. When the
//! scene instance is ready (and again whenever it is respawned) every `MorphWeights` below it is
//! bound: a character has one per node with a morph mesh, each with its own target names and
//! order, so each node keeps its own index map into the rig's target list. A [`FaceRigBound`]
//! event then reports what the rig can do.
//!
//! Every frame, in `PostUpdate` after Bevy's animation systems (so a face wins over a glTF clip
//! that also plays), the sets of [`FaceSystems`] run in order: sources that sample in `PostUpdate`
//! write their layer ([`FaceSystems::Layers`]; `Update` works as well), characters are bound
//! ([`FaceSystems::Bind`]), the base [`FacePose`] and every layer are merged into the
//! [`ComposedFacePose`] ([`FaceSystems::Compose`], see `layers`), and [`apply_face_poses`] turns
//! it into weights ([`FaceSystems::Apply`]).
//!
//! May import `face` and `rig` only. The other concerns' Bevy code (lip-sync, sketch input,
//! cutscenes, gaze, blinks) lives in their own folders and writes the face through a layer of
//! `layers`; the runtime imports none of them.

mod framing;
pub(crate) mod layers;

pub use framing::{FaceMeshes, FrameFace, estimated_eyes_center, face_bounds, face_focus, face_front, frame_faces, framing_transform, framing_transform_from};
pub use layers::{
    BlinkLayer, ComposedFacePose, CutsceneLayer, FaceLayer, GazeLayer, LAYER_ORDER, LayerSource, LipSyncLayer, SketchLayer,
    compose_face_layers,
};
pub use layers::{FaceLayersQuery, RemovedLayers};

use std::path::Path;
use std::sync::Arc;

use bevy::app::AnimationSystems;
use bevy::camera::visibility::{ViewVisibility, VisibilitySystems};
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy::world_serialization::WorldInstanceReady;

use crate::face::FacePose;
use crate::rig::{CompiledRig, EvalScratch, FaceRig, FaceRigFile, FaceRigFileLoader, RigReport};

/// Marks a character whose face this crate drives. Requires a [`FacePose`] (its base layer) and
/// a [`ComposedFacePose`] (what it shows).
#[derive(Component, Clone, Debug, Default, Reflect)]
#[reflect(Component, Default, Clone, Debug)]
#[require(FacePose, ComposedFacePose)]
pub struct FaceCharacter {
    /// An explicit rig (`*.facerig.ron`) to use on top of (or instead of) detected presets.
    pub rig_file: Option<Handle<FaceRigFile>>,
}

impl FaceCharacter {
    /// A character described by a rig file.
    pub fn with_rig_file(rig_file: Handle<FaceRigFile>) -> Self {
        FaceCharacter { rig_file: Some(rig_file) }
    }
}

/// One node's `MorphWeights`, bound to the rig.
#[derive(Clone, Debug)]
pub struct BoundMorphNode {
    /// The node entity carrying `MorphWeights`.
    pub entity: Entity,
    /// `(index in this node's weights, index in the rig's targets)`; shared by clones of a
    /// character (the binder gives identical nodes one map).
    pub map: Arc<[(u16, u32)]>,
}

/// The binding of a [`FaceCharacter`] to its nodes, inserted once its scene is ready.
#[derive(Component, Clone, Debug)]
pub struct FaceBinding {
    /// The compiled rig (shared: clones of a character share it).
    pub rig: Arc<CompiledRig>,
    /// What the rig can and cannot do on this character.
    pub report: Arc<RigReport>,
    /// Every bound morph node.
    pub nodes: Vec<BoundMorphNode>,
    /// Per node: whether its map is the identity (`(i, i)` for every `i`), which is how the
    /// binder maps a character whose one morph node names the rig's targets in order; such a
    /// node is written with one slice copy. Recomputed whenever the binding changes.
    identity: Vec<bool>,
    /// The latest evaluation, kept only by faces on the reduced rate or catching up (at full
    /// rate the weights go from the thread's buffer into the nodes).
    weights: Vec<f32>,
    fresh: bool,
    /// One of its nodes' weights was changed by someone else since the last apply.
    touched: bool,
    /// The mesh primitives whose view visibility says whether anyone sees the face.
    probes: Vec<Entity>,
    /// Its pose changed while nobody saw it: evaluate when it is seen again.
    stale: bool,
    /// The reduced rate of a face far from every camera.
    lod: LodState,
    /// Rig evaluations so far.
    evaluations: u64,
}

/// Where a face on the reduced rate of [`DistanceLod`] is: it glides from `from` to the
/// binding's latest evaluation over `steps` frames, `shown` being what is written.
#[derive(Clone, Debug, Default)]
struct LodState {
    active: bool,
    pending: bool,
    from: Vec<f32>,
    shown: Vec<f32>,
    step: u32,
    steps: u32,
    /// The interval it was last on, for the catch-up back to full rate.
    interval: u32,
    /// Frames left of the catch-up after coming close (`from` then holds the lag).
    catch_up: u32,
    catch_up_frames: u32,
}

/// Level of detail by distance: a face farther than `distance` from every camera is evaluated
/// only every `interval` frames (staggered across the crowd), and its weights glide linearly
/// from one evaluation to the next, so it moves smoothly, at most two intervals behind (the
/// error is at most what the full-rate face moves in that time). When it comes closer it follows
/// its current pose at full rate at once, the lag fading out linearly over two intervals: no jump
/// (a frame's step is at most twice the full-rate face's largest). Off by default ([`FaceRuntimeSettings::distance_lod`]); [`FaceLod`] sets it per character.
#[derive(Clone, Copy, Debug, PartialEq, Reflect)]
pub struct DistanceLod {
    /// World units from the nearest camera beyond which the reduced rate applies.
    pub distance: f32,
    /// Frames between evaluations (1: full rate).
    pub interval: u32,
}

/// A character's own [`DistanceLod`] (`None`: always full rate), over the global setting.
#[derive(Component, Clone, Copy, Debug, PartialEq, Reflect)]
#[reflect(Component)]
pub struct FaceLod(pub Option<DistanceLod>);

impl FaceBinding {
    /// A binding of `rig` to `nodes`; made by the binder, public for tools and benchmarks that
    /// build characters by hand. With `FaceRuntimePlugin` the nodes are claimed (see
    /// [`FaceMorphNode`]) as the binding is inserted; in a bare `World` running the systems by
    /// hand, [`apply_face_poses`] claims them on its first run and writes from the second.
    pub fn new(rig: Arc<CompiledRig>, report: Arc<RigReport>, nodes: Vec<BoundMorphNode>) -> Self {
        FaceBinding {
            rig,
            report,
            nodes,
            identity: Vec::new(),
            weights: Vec::new(),
            fresh: true,
            touched: false,
            probes: Vec::new(),
            stale: false,
            lod: LodState::default(),
            evaluations: 0,
        }
    }

    /// The same binding, skipped while none of `probes` (mesh primitives of the face, with Bevy's
    /// `ViewVisibility`) is seen by any view (see [`FaceRuntimeSettings::skip_invisible`]). The
    /// binder sets them to the primitives of the character's morph nodes.
    pub fn with_visibility_probes(mut self, probes: Vec<Entity>) -> Self {
        self.probes = probes;
        self
    }

    /// The mesh primitives whose visibility decides whether the face is evaluated.
    pub fn visibility_probes(&self) -> &[Entity] {
        &self.probes
    }

    /// How many times its rig was evaluated (level of detail and visibility skip evaluations).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// Whether its pose changed while nobody saw it (it is evaluated once seen).
    pub fn is_stale(&self) -> bool {
        self.stale
    }

}

/// On a bound face that [`apply_face_poses`] owes work even if its pose does not change: a face
/// changed while unseen, a face on the reduced rate of [`DistanceLod`] or catching up, a node
/// not claimed yet. Inserted and removed by the runtime. A marker in sparse storage, so that the
/// faces that have it are found without a pass over the crowd, and a crowd whose poses did not
/// change costs a pass over two change ticks per face.
#[derive(Component, Clone, Copy, Debug, Default)]
#[component(storage = "SparseSet")]
pub struct FaceDue;

/// On a node entity whose `MorphWeights` a [`FaceBinding`] writes: which character owns it.
/// Inserted when the binding is (and taken over by a later binding of the same node), so that
/// every node has exactly one writer, which is what lets [`apply_face_poses`] write the nodes
/// of different characters from several threads at once.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FaceMorphNode {
    /// The character whose binding writes this node.
    pub owner: Entity,
}

/// Triggered on a [`FaceCharacter`] each time it is bound (first spawn and every respawn).
#[derive(EntityEvent, Clone, Debug)]
pub struct FaceRigBound {
    /// The character.
    pub entity: Entity,
    /// What its rig can do; `report.has_face_targets()` is false for a character without face
    /// targets, which then shows nothing (and never panics).
    pub report: Arc<RigReport>,
}

/// A character waiting for (re)binding.
#[derive(Component, Clone, Debug, Default)]
struct PendingBinding {
    /// Its scene instance reported ready (or it has no scene to wait for).
    scene_ready: bool,
}

/// System sets of the face runtime, in `PostUpdate`, after `AnimationSystems`, in this order.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FaceSystems {
    /// Sources that sample in `PostUpdate` (the cutscene player) write their layer.
    Layers,
    /// Binding characters whose scene became ready.
    Bind,
    /// Merging the base `FacePose` and every layer into `ComposedFacePose`.
    Compose,
    /// Writing `ComposedFacePose` into `MorphWeights`.
    Apply,
}

/// Settings of the face runtime.
#[derive(Resource, Clone, Debug, Reflect)]
#[reflect(Resource)]
pub struct FaceRuntimeSettings {
    /// Log each character's rig report when it is bound.
    pub log_reports: bool,
    /// Compose, evaluate and apply faces on every core of Bevy's compute task pool (on by
    /// default; the results are identical either way, see [`FaceRuntimeSettings::parallel`]).
    pub parallel: bool,
    /// Faces that no view sees (Bevy's `ViewVisibility` of every primitive of the face is
    /// hidden: outside every camera's frustum and every shadow view, or hidden) are not
    /// evaluated while they stay unseen; when one becomes visible it is evaluated in that same
    /// frame, before it is drawn, so it never shows a stale pose. On by default: it cannot be
    /// seen. Faces without view visibility (no renderer, hand-made bindings) are always evaluated,
    /// and so is every face while no active camera has a render target (a headless app).
    pub skip_invisible: bool,
    /// A reduced rate for faces far from every camera (see [`DistanceLod`]); `None` (the
    /// default): every face at full rate, since a glide one interval behind can be seen on a
    /// face near enough to read.
    pub distance_lod: Option<DistanceLod>,
    /// With `parallel`, a pass over faces (composing, applying, sampling cutscenes) whose
    /// previous frame had fewer than this many goes on one thread: waking the others costs more
    /// than it saves (measured on 2 cores: 1,000 faces are no faster on two threads, 10,000
    /// are). Results are the same either way.
    pub parallel_min_faces: usize,
}

impl Default for FaceRuntimeSettings {
    fn default() -> Self {
        FaceRuntimeSettings { log_reports: true, parallel: true, skip_invisible: true, distance_lod: None, parallel_min_faces: 4096 }
    }
}

impl FaceRuntimeSettings {
    /// Whether the per-frame systems run in parallel: asked for (a missing resource counts as
    /// yes) and Bevy's compute task pool exists with more than one thread. Each face is
    /// computed the same way on either path, so the weights are bit for bit the same.
    pub fn parallel(settings: Option<&FaceRuntimeSettings>) -> bool {
        settings.is_none_or(|s| s.parallel)
            && bevy::tasks::ComputeTaskPool::try_get().is_some_and(|pool| pool.thread_num() > 1)
    }

    /// Whether a pass that handled `last_frame` faces in its previous frame runs in parallel:
    /// [`FaceRuntimeSettings::parallel`] and at least `parallel_min_faces` of them.
    pub fn parallel_for(settings: Option<&FaceRuntimeSettings>, last_frame: usize) -> bool {
        let least = settings.map_or(FaceRuntimeSettings::default().parallel_min_faces, |s| s.parallel_min_faces);
        last_frame >= least && FaceRuntimeSettings::parallel(settings)
    }
}

/// Rig assets, binding and per-frame application of face poses.
#[derive(Default)]
pub struct FaceRuntimePlugin {
    /// Initial settings (also a resource, changeable at run time).
    pub settings: FaceRuntimeSettings,
}

impl Plugin for FaceRuntimePlugin {
    fn build(&self, app: &mut App) {
        app.init_asset::<FaceRigFile>()
            .init_asset_loader::<FaceRigFileLoader>()
            .register_type::<FacePose>()
            .register_type::<FaceCharacter>()
            .register_type::<FaceRuntimeSettings>()
            .register_type::<ComposedFacePose>()
            .register_type::<CutsceneLayer>()
            .register_type::<LipSyncLayer>()
            .register_type::<SketchLayer>()
            .register_type::<BlinkLayer>()
            .register_type::<GazeLayer>()
            .register_type::<FaceLod>()
            .insert_resource(self.settings.clone())
            .configure_sets(
                PostUpdate,
                (FaceSystems::Layers, FaceSystems::Bind, FaceSystems::Compose, FaceSystems::Apply)
                    .chain()
                    .after(AnimationSystems),
            )
            // Applying after this frame's visibility is known lets a face that becomes visible
            // be evaluated before it is drawn (see `FaceRuntimeSettings::skip_invisible`).
            .configure_sets(PostUpdate, FaceSystems::Apply.after(VisibilitySystems::MarkNewlyHiddenEntitiesInvisible))
            .add_systems(PostUpdate, bind_faces.in_set(FaceSystems::Bind))
            .add_systems(PostUpdate, compose_face_layers.in_set(FaceSystems::Compose))
            .add_systems(PostUpdate, apply_face_poses.in_set(FaceSystems::Apply))
            .register_type::<FrameFace>()
            .add_systems(Update, frame_faces)
            .add_observer(on_character_added)
            .add_observer(on_scene_ready)
            .add_observer(claim_morph_nodes);
    }
}

fn on_character_added(add: On<Add, FaceCharacter>, scenes: Query<(), With<WorldAssetRoot>>, mut commands: Commands) {
    let scene_ready = !scenes.contains(add.entity);
    commands.entity(add.entity).insert(PendingBinding { scene_ready });
}

/// A new binding owns its nodes (see [`FaceMorphNode`]).
fn claim_morph_nodes(insert: On<Insert, FaceBinding>, bindings: Query<&FaceBinding>, mut commands: Commands) {
    let Ok(binding) = bindings.get(insert.entity) else { return };
    for node in &binding.nodes {
        if let Ok(mut entity) = commands.get_entity(node.entity) {
            entity.try_insert(FaceMorphNode { owner: insert.entity });
        }
    }
}

fn on_scene_ready(ready: On<WorldInstanceReady>, characters: Query<(), With<FaceCharacter>>, mut commands: Commands) {
    if characters.contains(ready.entity) {
        commands.entity(ready.entity).insert(PendingBinding { scene_ready: true });
    }
}

/// The rigs [`bind_faces`] compiled, by the character's target names and rig file.
#[derive(Default)]
struct SharedRigs {
    rigs: bevy::platform::collections::HashMap<(Vec<String>, Option<AssetId<FaceRigFile>>), SharedRig>,
}

struct SharedRig {
    compiled: Arc<CompiledRig>,
    report: Arc<RigReport>,
    /// Each node's target names and its map into the rig.
    maps: Vec<(Vec<String>, Arc<[(u16, u32)]>)>,
}

/// Binds characters whose scene is ready and whose meshes and rig file are loaded.
#[allow(clippy::type_complexity)]
fn bind_faces(
    mut commands: Commands,
    pending: Query<(Entity, &FaceCharacter, &PendingBinding)>,
    changed: Query<Entity, (Changed<FaceCharacter>, With<FaceBinding>)>,
    children: Query<&Children>,
    morph_nodes: Query<&MorphWeights>,
    viewed: Query<(), With<ViewVisibility>>,
    meshes: Res<Assets<Mesh>>,
    rig_files: Res<Assets<FaceRigFile>>,
    mut rig_file_events: MessageReader<AssetEvent<FaceRigFile>>,
    asset_server: Res<AssetServer>,
    settings: Res<FaceRuntimeSettings>,
    mut shared: Local<SharedRigs>,
) {
    // An edited rig file makes new rigs.
    if rig_file_events.read().any(|event| !matches!(event, AssetEvent::LoadedWithDependencies { .. } | AssetEvent::Unused { .. })) {
        shared.rigs.clear();
    }
    // A changed rig file handle means a new rig.
    for entity in &changed {
        commands.entity(entity).insert(PendingBinding { scene_ready: true });
    }
    for (entity, character, state) in &pending {
        if !state.scene_ready {
            continue;
        }
        let rig_file = match &character.rig_file {
            None => None,
            Some(handle) => match rig_files.get(handle) {
                Some(file) => Some(file),
                None if asset_server.load_state(handle).is_failed() => {
                    warn!("face character {entity}: its rig file failed to load; using detected presets only");
                    None
                }
                None => continue,
            },
        };
        // Every node with morph targets, with its own names in its own order.
        let mut nodes: Vec<(Entity, Vec<String>)> = Vec::new();
        let mut mesh_missing = false;
        for node in std::iter::once(entity).chain(children.iter_descendants(entity)) {
            let Ok(weights) = morph_nodes.get(node) else { continue };
            let names = match weights.first_mesh().map(|h| meshes.get(h)) {
                Some(None) => {
                    mesh_missing = true;
                    break;
                }
                Some(Some(mesh)) => mesh.try_morph_target_names().ok().flatten().map(<[String]>::to_vec),
                None => None,
            };
            // Same fallback as `rig::inspect_gltf` for files that name no targets.
            let names = names.unwrap_or_else(|| (0..weights.weights().len()).map(|i| format!("target_{i}")).collect());
            nodes.push((node, names));
        }
        if mesh_missing {
            continue;
        }
        let mut all_names: Vec<String> = Vec::new();
        {
            let mut seen = bevy::platform::collections::HashSet::new();
            for (_, names) in &nodes {
                for name in names {
                    if seen.insert(name.as_str()) {
                        all_names.push(name.clone());
                    }
                }
            }
        }
        // Clones of a character share one compiled rig and one map per node: a crowd's
        // evaluations then read one rig from cache instead of one per character.
        let key = (all_names, character.rig_file.as_ref().filter(|_| rig_file.is_some()).map(Handle::id));
        let rig = match shared.rigs.get_mut(&key) {
            Some(rig) => rig,
            None => {
                let (rig, report) = FaceRig::build(&key.0, rig_file);
                let compiled = Arc::new(CompiledRig::compile(&rig, &key.0));
                shared.rigs.entry(key).or_insert(SharedRig { compiled, report: Arc::new(report), maps: Vec::new() })
            }
        };
        let bound: Vec<BoundMorphNode> = nodes
            .into_iter()
            .map(|(node, names)| {
                let map = match rig.maps.iter().find(|(n, _)| *n == names) {
                    Some((_, map)) => map.clone(),
                    None => {
                        let map: Arc<[(u16, u32)]> = names
                            .iter()
                            .enumerate()
                            .filter_map(|(i, n)| rig.compiled.target_index(n).map(|t| (i as u16, t as u32)))
                            .collect();
                        rig.maps.push((names, map.clone()));
                        map
                    }
                };
                BoundMorphNode { entity: node, map }
            })
            .collect();
        let (compiled, report) = (rig.compiled.clone(), rig.report.clone());
        if settings.log_reports {
            info!("face character {entity} bound to {} morph node(s): {report}", bound.len());
        }
        // The primitives of the morph nodes (the node itself when it is the mesh).
        let probes: Vec<Entity> = bound
            .iter()
            .flat_map(|node| std::iter::once(node.entity).chain(children.get(node.entity).into_iter().flatten().copied()))
            .filter(|e| viewed.contains(*e))
            .collect();
        commands
            .entity(entity)
            .remove::<PendingBinding>()
            .insert(FaceBinding::new(compiled, report.clone(), bound).with_visibility_probes(probes));
        commands.trigger(FaceRigBound { entity, report });
    }
}

/// Writes each bound character's [`ComposedFacePose`] into its nodes' `MorphWeights`. Evaluates
/// only when the pose or binding changed; writes (and so marks changed) only weights that differ,
/// which also restores them after a glTF clip (or anything else) changed them. A node whose
/// weights nobody changed since this system's last run, of a character whose pose did not
/// change, is not even compared (a writer that bypasses change detection is not seen).
/// Allocation-free after the first frame of a binding. Only characters whose composed pose or
/// binding changed, and those marked [`FaceDue`], are visited.
///
/// Characters are processed in parallel on Bevy's compute task pool (see
/// [`FaceRuntimeSettings::parallel`] and [`FaceRuntimeSettings::parallel_min_faces`]); each writes only the nodes it owns ([`FaceMorphNode`]),
/// so no two threads touch the same `MorphWeights`, and the result is the serial one exactly.
#[allow(clippy::type_complexity)]
pub fn apply_face_poses(
    mut characters: ParamSet<(ChangedFaces, DueFaces, Query<FaceApplyItem>)>,
    mut morph_nodes: ParamSet<(Query<&FaceMorphNode, Changed<MorphWeights>>, Query<&mut MorphWeights, With<FaceMorphNode>>)>,
    owners: Query<Option<&FaceMorphNode>, With<MorphWeights>>,
    views: Query<&ViewVisibility>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    settings: Option<Res<FaceRuntimeSettings>>,
    mut commands: Commands,
    mut state: Local<ApplyState>,
) {
    let state = &mut *state;
    // Visibility is only known where some camera renders (a headless app, or one whose window is
    // not there yet, computes none): without one, every face is evaluated.
    let skip_invisible = settings.as_deref().is_none_or(|s| s.skip_invisible)
        && cameras.iter().any(|(camera, _)| camera.is_active && camera.physical_viewport_size().is_some());
    let global_lod = settings.as_deref().and_then(|s| s.distance_lod);
    state.frame = state.frame.wrapping_add(1);
    state.eyes.clear();
    state.eyes.extend(cameras.iter().map(|(_, place)| place.translation()));
    let frame = Frame { number: state.frame, skip_invisible, global_lod, eyes: &state.eyes };
    // Nodes someone else wrote since our last run (our own writes of that run do not count:
    // a change is newer than this system's last run): their owners compare every node.
    state.touched.clear();
    state.touched.extend(morph_nodes.p0().iter().map(|node| node.owner));
    for &owner in state.touched.iter() {
        if let Ok((_, _, mut binding, _, _, _)) = characters.p2().get_mut(owner) {
            binding.bypass_change_detection().touched = true;
        }
    }
    let nodes = morph_nodes.p1();
    let apply = |(entity, pose, mut binding, place, lod, is_due): FaceApplyData, worker: &mut ApplyWorker| {
        worker.processed += 1;
        if binding.is_changed() {
            // new, or changed by its owner: its nodes may be new
            let binding = binding.bypass_change_detection();
            binding.identity.clear();
            binding.identity.extend(binding.nodes.iter().map(|node| node.map.iter().enumerate().all(|(i, &(local, target))| local as usize == i && target as usize == i)));
        }
        let binding = binding.bypass_change_detection();
        apply_face(entity, &pose, binding, (place, lod), &frame, &views, &owners, &nodes, worker);
        let lod = &binding.lod;
        let due = binding.fresh || binding.stale || binding.touched || lod.active || lod.catch_up > 0;
        if due != is_due {
            worker.due.push((entity, due));
        }
    };
    // The faces whose pose or binding changed, then those owed work. Each pass goes parallel
    // when its previous frame had enough faces to be worth waking the other threads for.
    for pass in 0..2 {
        let wide = FaceRuntimeSettings::parallel_for(settings.as_deref(), state.processed[pass]);
        let workers = &state.workers;
        match (pass, wide) {
            (0, true) => characters.p0().par_iter_mut().for_each_init(|| workers.borrow_local_mut(), |w, item| apply(item, w)),
            (0, false) => {
                let mut worker = workers.borrow_local_mut();
                characters.p0().iter_mut().for_each(|item| apply(item, &mut worker));
            }
            (_, true) => characters.p1().par_iter_mut().for_each_init(|| workers.borrow_local_mut(), |w, item| apply(item, w)),
            (_, false) => {
                let mut worker = workers.borrow_local_mut();
                characters.p1().iter_mut().for_each(|item| apply(item, &mut worker));
            }
        }
        state.processed[pass] = state.workers.iter_mut().map(|w| std::mem::take(&mut w.processed)).sum();
    }
    // Owners of a node someone else wrote that neither pass took: restore their nodes.
    {
        let mut worker = state.workers.borrow_local_mut();
        let mut all = characters.p2();
        for &owner in state.touched.iter() {
            if let Ok(item) = all.get_mut(owner)
                && item.2.touched
            {
                apply(item, &mut worker);
            }
        }
    }
    state.troubles.clear();
    for worker in state.workers.iter_mut() {
        worker.processed = 0;
    }
    for worker in state.workers.iter_mut() {
        state.troubles.append(&mut worker.troubles);
        for (entity, due) in worker.due.drain(..) {
            if due {
                commands.entity(entity).try_insert(FaceDue);
            } else {
                commands.entity(entity).try_remove::<FaceDue>();
            }
        }
    }
    state.troubles.sort_unstable();
    state.troubles.dedup();
    for trouble in state.troubles.drain(..) {
        match trouble {
            NodeTrouble::Lost(entity) => {
                commands.entity(entity).remove::<(FaceBinding, FaceDue)>().insert(PendingBinding { scene_ready: false });
            }
            NodeTrouble::Unclaimed { owner, node } => {
                commands.entity(node).try_insert(FaceMorphNode { owner });
                if let Ok((_, _, mut binding, _, _, _)) = characters.p2().get_mut(owner) {
                    binding.bypass_change_detection().fresh = true;
                    commands.entity(owner).try_insert(FaceDue);
                }
            }
        }
    }
}

/// [`apply_face_poses`]'s state between frames, kept to reuse its storage.
#[derive(Default)]
#[doc(hidden)]
pub struct ApplyState {
    touched: Vec<Entity>,
    workers: bevy::utils::Parallel<ApplyWorker>,
    troubles: Vec<NodeTrouble>,
    eyes: Vec<Vec3>,
    frame: u32,
    /// Faces each pass processed last frame.
    processed: [usize; 2],
}

/// Faces whose pose or binding changed (a binding inserted again, by a respawn, is changed).
#[doc(hidden)]
pub type ChangedFaces<'w, 's> = Query<'w, 's, FaceApplyItem, (Without<FaceDue>, Or<(Changed<ComposedFacePose>, Changed<FaceBinding>)>)>;
/// Faces owed work ([`FaceDue`]).
#[doc(hidden)]
pub type DueFaces<'w, 's> = Query<'w, 's, FaceApplyItem, With<FaceDue>>;

/// What [`apply_face_poses`] reads and writes of a character.
#[doc(hidden)]
pub type FaceApplyItem = (
    Entity,
    Ref<'static, ComposedFacePose>,
    &'static mut FaceBinding,
    Option<&'static GlobalTransform>,
    Option<&'static FaceLod>,
    Has<FaceDue>,
);

type FaceApplyData<'w> = (Entity, Ref<'w, ComposedFacePose>, Mut<'w, FaceBinding>, Option<&'w GlobalTransform>, Option<&'w FaceLod>, bool);

/// One thread's share of [`apply_face_poses`]: its evaluation buffers (one per thread, so they
/// stay in its cache) and what it found wrong.
#[derive(Default)]
#[doc(hidden)]
pub struct ApplyWorker {
    scratch: EvalScratch,
    weights: Vec<f32>,
    troubles: Vec<NodeTrouble>,
    /// Faces whose [`FaceDue`] is to be inserted (`true`) or removed.
    due: Vec<(Entity, bool)>,
    processed: usize,
}

/// What every face of a frame shares.
struct Frame<'a> {
    number: u32,
    skip_invisible: bool,
    global_lod: Option<DistanceLod>,
    eyes: &'a [Vec3],
}

/// One face's frame: evaluate when due (visibility and level of detail decide), then write.
#[allow(clippy::too_many_arguments)]
fn apply_face(
    entity: Entity,
    pose: &Ref<ComposedFacePose>,
    binding: &mut FaceBinding,
    (place, lod): (Option<&GlobalTransform>, Option<&FaceLod>),
    frame: &Frame,
    views: &Query<&ViewVisibility>,
    owners: &Query<Option<&FaceMorphNode>, With<MorphWeights>>,
    nodes: &Query<&mut MorphWeights, With<FaceMorphNode>>,
    worker: &mut ApplyWorker,
) {
    let scratch = &mut worker.scratch;
    let found = &mut worker.troubles;

    // A face that changed while unseen is evaluated the first frame it is seen again.
    let mut evaluated = binding.fresh || pose.is_changed() || binding.stale;
    if evaluated
        && frame.skip_invisible
        && !binding.probes.is_empty()
        && !binding.probes.iter().any(|&p| views.get(p).is_ok_and(|v| v.get()))
    {
        // nobody sees it: remember, and evaluate once someone does
        binding.stale = true;
        binding.fresh = false;
        evaluated = false;
        if !binding.touched {
            return;
        }
    }
    binding.stale &= !evaluated;
    // Far from every camera: a reduced rate (see `DistanceLod`).
    let eyes = frame.eyes;
    let far = lod
        .map_or(frame.global_lod, |l| l.0)
        .filter(|l| l.interval > 1 && place.is_some_and(|p| !eyes.is_empty() && eyes.iter().all(|e| e.distance(p.translation()) > l.distance)))
        .map(|l| l.interval);
    if let Some(interval) = far {
        let state = &mut binding.lod;
        let mut write = binding.touched;
        if !state.active {
            // The glide starts from the current pose, shown at once (as at full rate).
            state.active = true;
            binding.rig.evaluate(pose.pose(), scratch, &mut binding.weights);
            binding.evaluations += 1;
            binding.stale = false;
            let state = &mut binding.lod;
            state.shown.clone_from(&binding.weights);
            (state.step, state.steps, state.catch_up, state.pending) = (0, 0, 0, false);
            binding.fresh = false;
            write = true;
        } else if evaluated {
            state.pending = true;
            binding.fresh = false;
        }
        let state = &mut binding.lod;
        // staggered, so a far crowd spreads its evaluations over the frames
        let due = (frame.number.wrapping_add(entity.to_bits() as u32)).is_multiple_of(interval);
        if state.pending && due {
            state.from.clone_from(&state.shown);
            binding.rig.evaluate(pose.pose(), scratch, &mut binding.weights);
            state.pending = false;
            (state.step, state.steps, state.interval) = (0, interval, interval);
            binding.evaluations += 1;
        }
        let state = &mut binding.lod;
        if state.step < state.steps {
            state.step += 1;
            let k = state.step as f32 / state.steps as f32;
            state.shown.resize(binding.weights.len(), 0.0);
            for ((shown, &from), &to) in state.shown.iter_mut().zip(&state.from).zip(&binding.weights) {
                // exact at both ends, and an exact 0 stays 0 (the shader skips it)
                *shown = (1.0 - k) * from + k * to;
            }
            write = true;
        }
        binding.touched = false;
        if write {
            write_nodes(entity, &binding.nodes, &binding.identity, &binding.lod.shown, owners, nodes, found);
        }
        return;
    }
    if binding.lod.active {
        // Close again: follow the current pose at once, with what the face lagged behind
        // (shown minus current) fading out over two intervals, so it catches up without a jump.
        let state = &mut binding.lod;
        state.active = false;
        binding.rig.evaluate(pose.pose(), scratch, &mut binding.weights);
        binding.evaluations += 1;
        binding.fresh = false;
        state.shown.resize(binding.weights.len(), 0.0);
        state.from.clear();
        state.from.extend(state.shown.iter().zip(&binding.weights).map(|(shown, now)| shown - now));
        state.catch_up_frames = 2 * state.interval.max(1);
        state.catch_up = state.catch_up_frames;
    } else if binding.lod.catch_up > 0 && evaluated {
        binding.rig.evaluate(pose.pose(), scratch, &mut binding.weights);
        binding.evaluations += 1;
        binding.fresh = false;
    }
    if binding.lod.catch_up > 0 {
        let state = &mut binding.lod;
        state.catch_up -= 1;
        let left = state.catch_up as f32 / state.catch_up_frames as f32;
        for ((shown, &offset), &now) in state.shown.iter_mut().zip(&state.from).zip(&binding.weights) {
            // `left` reaches exactly 0: the last frame is the current pose exactly
            *shown = (now + offset * left).clamp(0.0, 1.0) + 0.0;
        }
        binding.touched = false;
        write_nodes(entity, &binding.nodes, &binding.identity, &binding.lod.shown, owners, nodes, found);
        return;
    }
    if !evaluated && !binding.touched {
        return;
    }
    // At full rate the weights go from the thread's buffer straight into the nodes (a node
    // someone else wrote is restored from a new evaluation of the same pose).
    binding.rig.evaluate(pose.pose(), scratch, &mut worker.weights);
    binding.fresh = false;
    binding.stale = false;
    binding.evaluations += 1;
    binding.touched = false;
    write_nodes(entity, &binding.nodes, &binding.identity, &worker.weights, owners, nodes, found);
}

/// Writes `values` (indexed like the rig's targets) into the nodes `entity` owns, marking a node
/// changed only when one of its weights differs.
fn write_nodes(
    entity: Entity,
    bound: &[BoundMorphNode],
    identity: &[bool],
    values: &[f32],
    owners: &Query<Option<&FaceMorphNode>, With<MorphWeights>>,
    nodes: &Query<&mut MorphWeights, With<FaceMorphNode>>,
    found: &mut Vec<NodeTrouble>,
) {
    for (index, node) in bound.iter().enumerate() {
        // Only the owner writes a node: that keeps the threads apart (see `apply_face_poses`).
        match owners.get(node.entity) {
            Ok(Some(o)) if o.owner == entity => {}
            // another binding took this node over
            Ok(Some(_)) => continue,
            // a binding made by hand, not claimed yet: claim it, write next frame
            Ok(None) => {
                found.push(NodeTrouble::Unclaimed { owner: entity, node: node.entity });
                continue;
            }
            // the scene was despawned or respawned under us: bind again when it is ready
            Err(_) => {
                found.push(NodeTrouble::Lost(entity));
                continue;
            }
        }
        // SAFETY: `node.entity` is owned by `entity` (checked just above), and a node has one
        // `FaceMorphNode`, so no other character (on this or another thread) gets a reference to
        // these weights; this character's own reference ends each iteration.
        let Ok(mut morph) = (unsafe { nodes.get_unchecked(node.entity) }) else { continue };
        let current = morph.bypass_change_detection().weights_mut();
        let count = node.map.len();
        if identity.get(index).copied().unwrap_or(false) && count <= current.len() && count <= values.len() {
            // one compare and one copy, both vectorised
            let (current, values) = (&mut current[..count], &values[..count]);
            let differs = current.iter().zip(values).fold(0u32, |acc, (a, b)| acc | (a.to_bits() ^ b.to_bits())) != 0;
            if differs {
                current.copy_from_slice(values);
                morph.set_changed();
            }
            continue;
        }
        // Branch-free: every mapped weight is written, the comparison only decides the mark.
        let mut differs = false;
        for &(local, target) in node.map.iter() {
            let value = values.get(target as usize).copied().unwrap_or(0.0);
            if let Some(slot) = current.get_mut(local as usize) {
                differs |= slot.to_bits() != value.to_bits();
                *slot = value;
            }
        }
        if differs {
            morph.set_changed();
        }
    }
}

/// What [`apply_face_poses`] found wrong with a node, handled after the parallel pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[doc(hidden)]
pub enum NodeTrouble {
    /// The character's node is gone: it binds again.
    Lost(Entity),
    /// A node nobody owns yet.
    Unclaimed { owner: Entity, node: Entity },
}

/// Makes a character file anywhere on disk loadable: registers an asset source named
/// `character` rooted at the file's folder and returns the asset path to load
/// (`character://file.glb`). Call before adding `DefaultPlugins` (Bevy's `AssetPlugin` refuses
/// paths outside its asset folder).
pub fn register_character_source(app: &mut App, file: &Path) -> String {
    use bevy::asset::io::AssetSourceBuilder;
    let dir = file.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
    app.register_asset_source("character", AssetSourceBuilder::platform_default(&dir.display().to_string(), None));
    let name = file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    format!("character://{name}")
}
