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
//! [`ComposedFacePose`] ([`FaceSystems::Compose`], see [`layers`]), and [`apply_face_poses`] turns
//! it into weights ([`FaceSystems::Apply`]).

mod blinks;
mod framing;
pub mod layers;

pub use blinks::{AutoBlink, drive_auto_blinks};
pub use framing::{FaceMeshes, FrameFace, face_bounds, face_focus, face_front, frame_faces, framing_transform, framing_transform_from};
pub use layers::{BlinkLayer, ComposedFacePose, CutsceneLayer, LipSyncLayer, SketchLayer, compose_face_layers};

use std::path::Path;
use std::sync::Arc;

use bevy::app::AnimationSystems;
use bevy::ecs::entity::EntityHashSet;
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
    /// `(index in this node's weights, index in the rig's targets)`.
    pub map: Vec<(u16, u32)>,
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
    scratch: EvalScratch,
    weights: Vec<f32>,
    fresh: bool,
}

impl FaceBinding {
    /// A binding of `rig` to `nodes`; made by the binder, public for tools and benchmarks that
    /// build characters by hand.
    pub fn new(rig: Arc<CompiledRig>, report: Arc<RigReport>, nodes: Vec<BoundMorphNode>) -> Self {
        FaceBinding { rig, report, nodes, scratch: EvalScratch::default(), weights: Vec::new(), fresh: true }
    }

    /// Target weights computed for the latest pose, indexed like [`CompiledRig::target_names`].
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }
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
}

impl Default for FaceRuntimeSettings {
    fn default() -> Self {
        FaceRuntimeSettings { log_reports: true }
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
            .register_type::<AutoBlink>()
            .insert_resource(self.settings.clone())
            .configure_sets(
                PostUpdate,
                (FaceSystems::Layers, FaceSystems::Bind, FaceSystems::Compose, FaceSystems::Apply)
                    .chain()
                    .after(AnimationSystems),
            )
            .add_systems(PostUpdate, drive_auto_blinks.in_set(FaceSystems::Layers))
            .add_systems(PostUpdate, bind_faces.in_set(FaceSystems::Bind))
            .add_systems(PostUpdate, compose_face_layers.in_set(FaceSystems::Compose))
            .add_systems(PostUpdate, apply_face_poses.in_set(FaceSystems::Apply))
            .register_type::<FrameFace>()
            .add_systems(Update, frame_faces)
            .add_observer(on_character_added)
            .add_observer(on_scene_ready);
    }
}

fn on_character_added(add: On<Add, FaceCharacter>, scenes: Query<(), With<WorldAssetRoot>>, mut commands: Commands) {
    let scene_ready = !scenes.contains(add.entity);
    commands.entity(add.entity).insert(PendingBinding { scene_ready });
}

fn on_scene_ready(ready: On<WorldInstanceReady>, characters: Query<(), With<FaceCharacter>>, mut commands: Commands) {
    if characters.contains(ready.entity) {
        commands.entity(ready.entity).insert(PendingBinding { scene_ready: true });
    }
}

/// Binds characters whose scene is ready and whose meshes and rig file are loaded.
#[allow(clippy::type_complexity)]
fn bind_faces(
    mut commands: Commands,
    pending: Query<(Entity, &FaceCharacter, &PendingBinding)>,
    changed: Query<Entity, (Changed<FaceCharacter>, With<FaceBinding>)>,
    children: Query<&Children>,
    morph_nodes: Query<&MorphWeights>,
    meshes: Res<Assets<Mesh>>,
    rig_files: Res<Assets<FaceRigFile>>,
    asset_server: Res<AssetServer>,
    settings: Res<FaceRuntimeSettings>,
) {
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
        let mut seen = bevy::platform::collections::HashSet::new();
        for (_, names) in &nodes {
            for name in names {
                if seen.insert(name.as_str()) {
                    all_names.push(name.clone());
                }
            }
        }
        let (rig, report) = FaceRig::build(&all_names, rig_file);
        let compiled = CompiledRig::compile(&rig, &all_names);
        let bound: Vec<BoundMorphNode> = nodes
            .iter()
            .map(|(node, names)| BoundMorphNode {
                entity: *node,
                map: names
                    .iter()
                    .enumerate()
                    .filter_map(|(i, n)| compiled.target_index(n).map(|t| (i as u16, t as u32)))
                    .collect(),
            })
            .collect();
        if settings.log_reports {
            info!("face character {entity} bound to {} morph node(s): {report}", bound.len());
        }
        let report = Arc::new(report);
        commands
            .entity(entity)
            .remove::<PendingBinding>()
            .insert(FaceBinding::new(Arc::new(compiled), report.clone(), bound));
        commands.trigger(FaceRigBound { entity, report });
    }
}

/// Writes each bound character's [`ComposedFacePose`] into its nodes' `MorphWeights`. Evaluates
/// only when the pose or binding changed; writes (and so marks changed) only weights that differ,
/// which also restores them after a glTF clip (or anything else) changed them. A node whose
/// weights nobody changed since this system's last run, of a character whose pose did not
/// change, is not even compared (a writer that bypasses change detection is not seen).
/// Allocation-free after the first frame of a binding.
pub fn apply_face_poses(
    mut characters: Query<(Entity, Ref<ComposedFacePose>, &mut FaceBinding)>,
    mut morph_nodes: Query<&mut MorphWeights>,
    mut commands: Commands,
    mut lost: Local<EntityHashSet>,
) {
    lost.clear();
    for (entity, pose, mut binding) in &mut characters {
        let binding = &mut *binding;
        let evaluated = binding.fresh || pose.is_changed();
        if evaluated {
            binding.rig.evaluate(pose.pose(), &mut binding.scratch, &mut binding.weights);
            binding.fresh = false;
        }
        for node in &binding.nodes {
            let Ok(mut morph) = morph_nodes.get_mut(node.entity) else {
                // The scene was despawned or respawned under us: bind again when it is ready.
                lost.insert(entity);
                continue;
            };
            // Our own writes of the last run do not count as changes here (a change is newer
            // than this system's last run), so this skips exactly the nodes nothing touched.
            if !evaluated && !morph.is_changed() {
                continue;
            }
            let current = morph.bypass_change_detection().weights_mut();
            let mut differs = false;
            for &(local, target) in &node.map {
                let value = binding.weights[target as usize];
                if let Some(slot) = current.get_mut(local as usize)
                    && slot.to_bits() != value.to_bits()
                {
                    *slot = value;
                    differs = true;
                }
            }
            if differs {
                morph.set_changed();
            }
        }
    }
    for &entity in lost.iter() {
        commands.entity(entity).remove::<FaceBinding>().insert(PendingBinding { scene_ready: false });
    }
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
