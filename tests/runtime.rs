//! Headless runtime tests (no window, no GPU): real glTF characters loaded by Bevy's own
//! loader, bound by `SketchFacePlugin`, posed, and their `MorphWeights` checked exactly.
//!
//! Tests that need the shared data read `SKETCH_FACE_DATA`: unset, they print that they were
//! skipped; set but missing, they fail.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use bevy::asset::LoadState;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{self, ArkitSpelling, GltfInspectError, PresetSource};

mod common;
use common::{headless_app, update_until};

const ICT: &str = "characters/ict_face/ict_face_arkit53.glb";
const MORPH_TEST: &str = "characters/morph_stress_test/MorphStressTest.gltf";

fn data_dir() -> Option<PathBuf> {
    let Some(dir) = std::env::var_os("SKETCH_FACE_DATA") else {
        eprintln!("skipped: SKETCH_FACE_DATA not set");
        return None;
    };
    let dir = PathBuf::from(dir);
    let dir = dir
        .canonicalize()
        .unwrap_or_else(|e| panic!("SKETCH_FACE_DATA={} is set but unreadable: {e}", dir.display()));
    for file in [ICT, MORPH_TEST] {
        assert!(dir.join(file).is_file(), "SKETCH_FACE_DATA is set but {file} is missing in {}", dir.display());
    }
    Some(dir)
}

fn spawn_character(app: &mut App, path: &str, pose: FacePose) -> Entity {
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset(path.to_string()));
    app.world_mut().spawn((WorldAssetRoot(scene), FaceCharacter::default(), pose)).id()
}

fn wait_bound(app: &mut App, character: Entity) {
    update_until(app, "the character to be bound", |world| world.get::<FaceBinding>(character).is_some());
    // One more frame so the apply system has run after binding.
    app.update();
}

/// Every bound node's weights by target name (asserting names agree across nodes).
fn weights_by_name(app: &mut App, character: Entity) -> BTreeMap<String, f32> {
    let world = app.world();
    let binding = world.get::<FaceBinding>(character).expect("bound");
    let names = binding.rig.target_names().to_vec();
    let mut out = BTreeMap::new();
    for node in &binding.nodes {
        let weights = world.get::<MorphWeights>(node.entity).expect("node has MorphWeights").weights();
        for &(local, target) in node.map.iter() {
            let previous = out.insert(names[target as usize].clone(), weights[local as usize]);
            if let Some(p) = previous {
                assert_eq!(p, weights[local as usize], "nodes disagree on {}", names[target as usize]);
            }
        }
    }
    out
}

#[test]
fn ict_head_mixed_pose_sets_exact_weights() {
    let Some(data) = data_dir() else { return };
    let mut app = headless_app(&data);
    let reports = Arc::new(Mutex::new(Vec::new()));
    let sink = reports.clone();
    app.add_observer(move |bound: On<FaceRigBound>| sink.lock().unwrap().push(bound.report.clone()));

    let character = spawn_character(
        &mut app,
        ICT,
        FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised),
    );
    wait_bound(&mut app, character);

    let report = reports.lock().unwrap()[0].clone();
    assert_eq!(report.detection.expressions, Some(PresetSource::Arkit(ArkitSpelling::UnderscoreLR)), "{report}");
    assert_eq!(report.target_count, 53);
    assert!(report.expressions.iter().flatten().all(|r| *r == rig::Realizable::Fully), "{report}");

    let binding = app.world().get::<FaceBinding>(character).unwrap();
    assert_eq!(binding.nodes.len(), 1, "ICT has one morph node (ICTFace)");
    assert_eq!(binding.nodes[0].map.len(), 53);

    // Left eye happy (AU6), right eye sad (AU1+4), mouth surprised (AU26): exactly these weights,
    // everything else exactly zero.
    let expected: BTreeMap<&str, f32> = [
        ("cheekSquint_L", 0.7),
        ("eyeSquint_L", 0.35),
        ("browInnerUp_R", 0.8),
        ("browDown_R", 0.3),
        ("eyeSquint_R", 0.1),
        ("jawOpen", 0.5),
        ("mouthFunnel", 0.15),
    ]
    .into();
    let weights = weights_by_name(&mut app, character);
    assert_eq!(weights.len(), 53);
    for (name, value) in &weights {
        let want = expected.get(name.as_str()).copied().unwrap_or(0.0);
        assert_eq!(value.to_bits(), want.to_bits(), "{name}: got {value}, want {want}");
    }

    // A new pose reaches the weights next frame.
    *app.world_mut().get_mut::<FacePose>(character).unwrap() = FacePose::uniform(Expression::Neutral);
    app.update();
    assert!(weights_by_name(&mut app, character).values().all(|v| v.to_bits() == 0));
}

#[test]
fn binding_survives_a_respawned_scene() {
    let Some(data) = data_dir() else { return };
    let mut app = headless_app(&data);
    let character = spawn_character(&mut app, ICT, FacePose::uniform(Expression::Happy));
    wait_bound(&mut app, character);
    let first_node = app.world().get::<FaceBinding>(character).unwrap().nodes[0].entity;

    // Respawn: despawn the instance's entities and load the scene again on the same root.
    let scene = app.world().get::<WorldAssetRoot>(character).unwrap().0.clone();
    let children: Vec<Entity> = app.world().get::<Children>(character).map(|c| c.to_vec()).unwrap_or_default();
    for child in children {
        app.world_mut().entity_mut(child).despawn();
    }
    app.world_mut().entity_mut(character).insert(WorldAssetRoot(scene));
    update_until(&mut app, "a new binding on new nodes", |world| {
        world
            .get::<FaceBinding>(character)
            .is_some_and(|b| b.nodes.iter().all(|n| n.entity != first_node && world.get_entity(n.entity).is_ok()))
    });
    app.update();
    let weights = weights_by_name(&mut app, character);
    assert_eq!(weights["mouthSmile_L"], 0.85);
    assert_eq!(weights["jawOpen"], 0.0);
}

#[test]
fn morph_test_model_reports_no_face_targets() {
    let Some(data) = data_dir() else { return };
    let mut app = headless_app(&data);
    let reports = Arc::new(Mutex::new(Vec::new()));
    let sink = reports.clone();
    app.add_observer(move |bound: On<FaceRigBound>| sink.lock().unwrap().push(bound.report.clone()));
    let character = spawn_character(&mut app, MORPH_TEST, FacePose::uniform(Expression::Happy));
    wait_bound(&mut app, character);
    app.update();
    let report = reports.lock().unwrap()[0].clone();
    assert!(!report.has_face_targets(), "{report}");
    assert_eq!(report.unused_targets.len(), 8);
    let text = report.to_string();
    assert!(text.contains("no face targets") && text.contains("Key 1"), "{text}");

    // The same model driven by an explicit rig file.
    let rig_file = FaceRigFile::from_ron(
        r#"(version: 1, base: Empty, mouth: { Happy: { "Key 1": 1.0, "Key 2": 0.5 } })"#,
        std::path::Path::new("-"),
    )
    .unwrap();
    let handle = app.world_mut().resource_mut::<Assets<FaceRigFile>>().add(rig_file);
    app.world_mut().get_mut::<FaceCharacter>(character).unwrap().rig_file = Some(handle);
    update_until(&mut app, "rebinding with the rig file", |world| {
        world.get::<FaceBinding>(character).is_some_and(|b| b.report.from_rig_file)
    });
    app.update();
    let weights = weights_by_name(&mut app, character);
    assert_eq!((weights["Key 1"], weights["Key 2"], weights["Key 3"]), (1.0, 0.5, 0.0));
}

#[test]
fn broken_files_get_clear_errors() {
    let Some(data) = data_dir() else { return };
    let dir = std::env::temp_dir().join(format!("bsf_broken_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ict = std::fs::read(data.join(ICT)).unwrap();
    std::fs::write(dir.join("truncated.glb"), &ict[..ict.len() / 3]).unwrap();
    std::fs::write(dir.join("notes.glb"), b"this is not a model\n").unwrap();

    let err = rig::inspect_gltf(dir.join("truncated.glb")).unwrap_err();
    assert!(matches!(err, GltfInspectError::Truncated { .. }), "{err}");
    assert!(err.to_string().contains("truncated"), "{err}");
    let err = rig::inspect_gltf(dir.join("notes.glb")).unwrap_err();
    assert!(matches!(err, GltfInspectError::NotGltf), "{err}");
    let err = rig::inspect_gltf(dir.join("missing.glb")).unwrap_err();
    assert!(matches!(err, GltfInspectError::Io { .. }), "{err}");

    // Bevy's loader fails on them too, without a panic; the character just never binds.
    let mut app = headless_app(&dir);
    for file in ["truncated.glb", "notes.glb"] {
        let handle: Handle<bevy::gltf::Gltf> = app.world().resource::<AssetServer>().load(file);
        update_until(&mut app, "the load to fail", |world| {
            matches!(world.resource::<AssetServer>().load_state(&handle), LoadState::Failed(_))
        });
    }
    std::fs::remove_dir_all(&dir).unwrap();

    // Reading the real file gives its targets without Bevy.
    let targets = rig::inspect_gltf(data.join(ICT)).unwrap();
    assert_eq!(targets.all_names().len(), 53);
}

/// The bundled line, analysed off the main thread, drives Kiko's morph targets: the jaw opens
/// while she speaks and rests after the line (no shared data needed).
#[test]
fn the_bundled_line_moves_kikos_jaw() {
    let assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets"));
    let mut app = headless_app(&assets);
    let line = assets.join("audio/kiko_hello.wav");
    let kiko = spawn_character(&mut app, "characters/kiko.glb", FacePose::default());
    app.world_mut().entity_mut(kiko).insert(LipSyncAnalysis::new(line, LipSync::new()).paused());
    wait_bound(&mut app, kiko);
    update_until(&mut app, "the analysis of the bundled line", |world| world.get::<LipSyncPlayback>(kiko).is_some());
    let duration = app.world().get::<LipSyncPlayback>(kiko).unwrap().curve.duration();
    assert!((6.9..7.1).contains(&duration), "the line lasts 7 s, got {duration}");
    let mut jaw = Vec::new();
    for k in 0..=((duration + 0.5) / 0.05) as usize {
        app.world_mut().get_mut::<LipSyncPlayback>(kiko).unwrap().time = k as f64 * 0.05;
        // the driver writes the pose in Update, the runtime applies it in PostUpdate
        app.update();
        jaw.push(weights_by_name(&mut app, kiko)["jawOpen"]);
    }
    let speaking = &jaw[..(duration / 0.05) as usize];
    let open_frames = speaking.iter().filter(|&&w| w > 0.2).count();
    let max = speaking.iter().cloned().fold(0.0f32, f32::max);
    eprintln!("jawOpen over the line: max {max:.2}, {open_frames} of {} frames above 0.2", speaking.len());
    assert!(max > 0.4, "the jaw never opened much: max {max}");
    assert!(open_frames > 20 && open_frames < speaking.len() * 9 / 10, "{open_frames} of {} frames open", speaking.len());
    assert_eq!(*jaw.last().unwrap(), 0.0, "the mouth rests after the line");
    assert!(jaw[0] < 0.1, "silence before the first word: {}", jaw[0]);
}

/// Speaker calibrations are assets: a saved one loads equal, a corrupt one fails with the RON error.
#[test]
fn speaker_calibrations_load_as_assets() {
    use bevy_sketch_face::lipsync::{ModelParams, SpeakerCalibration};
    let dir = std::env::temp_dir().join(format!("bsf_calibration_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut saved = SpeakerCalibration::neutral(&ModelParams::builtin());
    saved.name = "narrator".into();
    saved.group_bias[3] = 0.25;
    saved.jaw_bias = -0.5;
    saved.save(dir.join("narrator.calibration.ron")).unwrap();
    std::fs::write(dir.join("broken.calibration.ron"), "(name: \"narrator\", cepstral_mean: [1.0, 2.0]").unwrap();

    let mut app = headless_app(&dir);
    let good: Handle<SpeakerCalibration> = app.world().resource::<AssetServer>().load("narrator.calibration.ron");
    let bad: Handle<SpeakerCalibration> = app.world().resource::<AssetServer>().load("broken.calibration.ron");
    update_until(&mut app, "both loads to end", |world| {
        let server = world.resource::<AssetServer>();
        matches!(server.load_state(&good), LoadState::Loaded) && matches!(server.load_state(&bad), LoadState::Failed(_))
    });
    let loaded = app.world().resource::<Assets<SpeakerCalibration>>().get(&good).unwrap().clone();
    assert_eq!(loaded, saved);
    let LoadState::Failed(error) = app.world().resource::<AssetServer>().load_state(&bad) else { unreachable!() };
    assert!(error.to_string().contains("calibration RON is malformed"), "{error}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The skinned, full-body RobotExpressive (CC0; its armature sits under a rotated, scaled
/// converter node): `FrameFace` finds the head and looks at its front, also when the whole
/// character is turned; the rig file poses the face while a skeletal animation plays.
#[test]
fn robot_expressive_is_framed_posed_and_animated_at_once() {
    let Some(data) = data_dir() else { return };
    const ROBOT: &str = "characters/robot_expressive/RobotExpressive.glb";
    let mut app = headless_app(&data);
    app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(std::time::Duration::from_millis(50)));
    // Bounds as the renderer's visibility plugin computes them (a headless app has none).
    app.add_systems(PostUpdate, bevy::camera::visibility::calculate_bounds);
    let rig = FaceRigFile::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/rigs/robot_expressive.facerig.ron")).unwrap();
    let rig = app.world_mut().resource_mut::<Assets<FaceRigFile>>().add(rig);
    let server = app.world().resource::<AssetServer>().clone();
    let gltf: Handle<bevy::gltf::Gltf> = server.load(ROBOT);
    let scene = server.load(GltfAssetLabel::Scene(0).from_asset(ROBOT));
    let turned = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let mut robots = Vec::new();
    for (x, rotation) in [(0.0, Quat::IDENTITY), (20.0, turned)] {
        let robot = app
            .world_mut()
            .spawn((
                WorldAssetRoot(scene.clone()),
                FaceCharacter::with_rig_file(rig.clone()),
                FacePose::uniform(Expression::Angry),
                Transform::from_xyz(x, 0.0, 0.0).with_rotation(rotation),
            ))
            .id();
        let camera = app
            .world_mut()
            .spawn((Transform::default(), Projection::Perspective(PerspectiveProjection::default()), FrameFace::new(robot)))
            .id();
        robots.push((robot, camera));
    }
    update_until(&mut app, "both robots bound and framed", |world| {
        robots.iter().all(|&(_, c)| world.get::<FrameFace>(c).is_some_and(|f| f.framed))
    });
    let fronts: Vec<Vec3> = robots.iter().map(|&(_, c)| app.world().get::<FrameFace>(c).unwrap().front).collect();
    eprintln!("robot fronts: {fronts:?}");
    // This file's robot faces -Z (not the glTF convention's +Z; the rendered gallery shows its
    // eyes from that side), so the camera must come from -Z.
    assert!(fronts[0].dot(Vec3::NEG_Z) > 0.95, "the robot faces -Z: {}", fronts[0]);
    assert!(fronts[1].dot(turned * fronts[0]) > 0.95, "turned a quarter, its front turns with it: {}", fronts[1]);
    for (i, &(robot, camera)) in robots.iter().enumerate() {
        // the camera stands in front of the face, looking at the head (high on the body)
        let (min, max) = robots_bounds(&mut app, robot);
        let camera_at = *app.world().get::<Transform>(camera).unwrap();
        eprintln!("robot {i}: bounds {min} .. {max}, camera {camera_at:?}");
        let nodes: Vec<Entity> = app.world().get::<FaceBinding>(robot).unwrap().nodes.iter().map(|n| n.entity).collect();
        for n in nodes {
            let name = app.world().get::<Name>(n).map(|n| n.to_string());
            let (lo, hi) = robots_bounds_of(&mut app, n);
            eprintln!("  morph node {name:?}: {lo} .. {hi}");
        }
        let looks_at = camera_at.translation + camera_at.forward() * (camera_at.translation - (min + max) / 2.0).length();
        assert!(looks_at.y > min.y + 0.75 * (max.y - min.y), "robot {i}: the camera looks at the head, not the body: {looks_at} in {min}..{max}");
        assert!((camera_at.translation - looks_at).normalize().dot(fronts[i]) > 0.99, "robot {i}: the camera is in front of the face");
    }
    // A skeletal animation plays while the face holds its pose.
    let dance = app.world().resource::<Assets<bevy::gltf::Gltf>>().get(&gltf).unwrap().named_animations["Dance"].clone();
    let (graph, node) = AnimationGraph::from_clip(dance);
    let graph = app.world_mut().resource_mut::<Assets<AnimationGraph>>().add(graph);
    let players: Vec<Entity> = app.world_mut().query_filtered::<Entity, With<AnimationPlayer>>().iter(app.world()).collect();
    assert_eq!(players.len(), 2);
    for player in players {
        app.world_mut().entity_mut(player).insert(AnimationGraphHandle(graph.clone()));
        app.world_mut().get_mut::<AnimationPlayer>(player).unwrap().play(node).repeat();
    }
    let bone = |app: &mut App| -> Vec<Transform> {
        app.world_mut().query::<(&Name, &Transform)>().iter(app.world()).filter(|(n, _)| n.as_str() == "UpperArmL").map(|(_, t)| *t).collect()
    };
    let before = bone(&mut app);
    let mut moved = false;
    for _ in 0..20 {
        app.update();
        for &(robot, _) in &robots {
            let weights = weights_by_name(&mut app, robot);
            assert_eq!((weights["Angry"], weights["Surprised"], weights["Sad"]), (1.0, 0.0, 0.0), "the face holds while the body dances");
        }
        moved |= bone(&mut app).iter().zip(&before).any(|(a, b)| (a.rotation.dot(b.rotation)).abs() < 0.999);
    }
    assert!(moved, "the Dance clip moves the arm");
}

/// World bounds of every mesh of a character.
fn robots_bounds(app: &mut App, character: Entity) -> (Vec3, Vec3) {
    let descendants: Vec<Entity> = app.world().get::<Children>(character).map(|c| c.to_vec()).unwrap_or_default();
    bounds_of(app, descendants)
}

/// World bounds of an entity and its descendants.
fn robots_bounds_of(app: &mut App, entity: Entity) -> (Vec3, Vec3) {
    bounds_of(app, vec![entity])
}

fn bounds_of(app: &mut App, roots: Vec<Entity>) -> (Vec3, Vec3) {
    let mut min = Vec3::splat(f32::INFINITY);
    let mut max = Vec3::splat(f32::NEG_INFINITY);
    let mut stack = roots;
    while let Some(e) = stack.pop() {
        if let (Some(aabb), Some(t)) = (app.world().get::<bevy::camera::primitives::Aabb>(e), app.world().get::<GlobalTransform>(e)) {
            for corner in 0..8 {
                let sign = Vec3::new(
                    if corner & 1 == 0 { -1.0 } else { 1.0 },
                    if corner & 2 == 0 { -1.0 } else { 1.0 },
                    if corner & 4 == 0 { -1.0 } else { 1.0 },
                );
                let p = t.transform_point(Vec3::from(aabb.center) + Vec3::from(aabb.half_extents) * sign);
                min = min.min(p);
                max = max.max(p);
            }
        }
        if let Some(children) = app.world().get::<Children>(e) {
            stack.extend(children.iter());
        }
    }
    (min, max)
}

/// A crowd of hand-bound faces (53 targets, one node each, reversed order), some with layers,
/// driven for a few frames with changing poses; returns every node's weights after each frame.
fn crowd_weights(parallel: bool) -> Vec<Vec<f32>> {
    use bevy::ecs::schedule::Schedule;
    use bevy_sketch_face::face::LayerWeights;
    use bevy_sketch_face::rig::{CompiledRig, FaceRig};
    use bevy_sketch_face::runtime::{
        BoundMorphNode, FaceRuntimeSettings, LipSyncLayer, SketchLayer, apply_face_poses, compose_face_layers,
    };
    // more threads than this machine's cores: the parallel path really splits the crowd
    bevy::tasks::ComputeTaskPool::get_or_init(|| bevy::tasks::TaskPoolBuilder::new().num_threads(4).build());
    let names: Vec<String> = rig::ARKIT_52.iter().map(|n| n.to_string()).chain(["extra".to_string()]).collect();
    let (built, report) = FaceRig::build(&names, None);
    let compiled = Arc::new(CompiledRig::compile(&built, &names));
    let report = Arc::new(report);
    let mut world = World::new();
    // every pass parallel, however few faces it has
    world.insert_resource(FaceRuntimeSettings { parallel, parallel_min_faces: 0, ..default() });
    let pose_for = |i: usize, frame: usize| {
        let e = |k: usize| Expression::ALL[(i * 7 + frame + k) % Expression::COUNT];
        let mut pose = FacePose::mixed(e(0), e(2), e(5));
        pose.mouth_shapes[(i + frame) % MouthShape::COUNT] = 0.25 + 0.5 * ((i % 3) as f32 / 2.0);
        pose.jaw = (i % 5) as f32 / 5.0;
        pose.blink[i % 2] = (frame % 3) as f32 / 2.0;
        pose
    };
    let mut faces = Vec::new();
    let mut nodes = Vec::new();
    for i in 0..2000 {
        let node = world.spawn(MorphWeights::new(vec![0.0; names.len()], None).unwrap()).id();
        let map = (0..names.len() as u16).map(|local| (local, (names.len() - 1 - local as usize) as u32)).collect();
        let binding = FaceBinding::new(compiled.clone(), report.clone(), vec![BoundMorphNode { entity: node, map }]);
        let mut face = world.spawn((pose_for(i, 0), ComposedFacePose::default(), binding));
        if i % 3 == 0 {
            let mut layer = LayerPose::claiming(LayerWeights::SPEECH);
            layer.pose.mouth_shapes[i % MouthShape::COUNT] = 0.9;
            face.insert(LipSyncLayer(layer));
        }
        if i % 4 == 1 {
            let mut layer = LayerPose::claiming(LayerWeights::NONE);
            layer.set_region(FaceRegion::LeftEye, FacePose::uniform(Expression::Angry).expressions[0]);
            face.insert(SketchLayer(layer));
        }
        faces.push(face.id());
        nodes.push(node);
    }
    let mut schedule = Schedule::default();
    schedule.add_systems((compose_face_layers, apply_face_poses).chain());
    let mut frames = Vec::new();
    for frame in 0..6 {
        // a different share of the crowd changes each frame; at frame 4 someone else overwrites
        // some nodes, which the plugin must restore
        for (i, &face) in faces.iter().enumerate().filter(|(i, _)| (i + frame) % (frame + 1) == 0) {
            *world.get_mut::<FacePose>(face).unwrap() = pose_for(i, frame);
        }
        if frame == 4 {
            for &node in nodes.iter().step_by(17) {
                world.get_mut::<MorphWeights>(node).unwrap().weights_mut()[3] = 0.123;
            }
        }
        schedule.run(&mut world);
        frames.push(nodes.iter().flat_map(|&n| world.get::<MorphWeights>(n).unwrap().weights().to_vec()).collect());
    }
    frames
}

#[test]
fn the_parallel_path_writes_exactly_the_serial_weights() {
    let serial = crowd_weights(false);
    let parallel = crowd_weights(true);
    assert_eq!(serial.len(), parallel.len());
    for (frame, (s, p)) in serial.iter().zip(&parallel).enumerate() {
        let differing = s.iter().zip(p).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
        assert_eq!(differing, 0, "frame {frame}: {differing} weights differ");
        // without the plugin's observer, hand-made bindings claim their nodes on the first run
        // and write from the second (with the plugin they write on the first)
        assert!(frame == 0 || s.iter().any(|w| *w > 0.1), "frame {frame}: the faces are posed");
    }
    // the overwritten weights were restored
    assert!(serial[4].iter().all(|w| *w != 0.123));
}

#[test]
fn an_unseen_face_is_not_evaluated_and_is_right_on_the_first_frame_it_is_seen() {
    use bevy::camera::visibility::ViewVisibility;
    use bevy::ecs::schedule::Schedule;
    use bevy_sketch_face::rig::{CompiledRig, EvalScratch, FaceRig};
    use bevy_sketch_face::runtime::{BoundMorphNode, FaceRuntimeSettings, apply_face_poses, compose_face_layers};
    let names: Vec<String> = rig::ARKIT_52.iter().map(|n| n.to_string()).collect();
    let (built, report) = FaceRig::build(&names, None);
    let compiled = Arc::new(CompiledRig::compile(&built, &names));
    let mut world = World::new();
    world.insert_resource(FaceRuntimeSettings { parallel: false, ..default() });
    let node = world.spawn(MorphWeights::new(vec![0.0; names.len()], None).unwrap()).id();
    // the primitive a camera would see; Bevy's visibility systems set its ViewVisibility
    let primitive = world.spawn(ViewVisibility::VISIBLE).id();
    let map = (0..names.len() as u16).map(|i| (i, i as u32)).collect();
    let binding = FaceBinding::new(compiled.clone(), Arc::new(report), vec![BoundMorphNode { entity: node, map }])
        .with_visibility_probes(vec![primitive]);
    let face = world.spawn((FacePose::NEUTRAL, ComposedFacePose::default(), binding)).id();
    // visibility counts only where a camera renders (one with a viewport)
    let camera = world
        .spawn(Camera { viewport: Some(bevy::camera::Viewport { physical_size: UVec2::splat(64), ..default() }), ..default() })
        .id();
    let mut schedule = Schedule::default();
    schedule.add_systems((compose_face_layers, apply_face_poses).chain());
    // seen at first: bound and written (neutral: every weight 0)
    for _ in 0..2 {
        schedule.run(&mut world);
    }
    *world.get_mut::<ViewVisibility>(primitive).unwrap() = ViewVisibility::HIDDEN;
    let pose = FacePose::mixed(Expression::Happy, Expression::Angry, Expression::Surprised);
    *world.get_mut::<FacePose>(face).unwrap() = pose.clone();
    for _ in 0..3 {
        schedule.run(&mut world);
    }
    let weights = |world: &World| world.get::<MorphWeights>(node).unwrap().weights().to_vec();
    assert!(weights(&world).iter().all(|w| *w == 0.0), "an unseen face is not written");
    assert!(world.get::<FaceBinding>(face).unwrap().is_stale(), "it remembers that it changed");
    // the frame it is seen: evaluated before it is drawn
    *world.get_mut::<ViewVisibility>(primitive).unwrap() = ViewVisibility::VISIBLE;
    schedule.run(&mut world);
    let mut expected = Vec::new();
    compiled.evaluate(&pose, &mut EvalScratch::default(), &mut expected);
    assert_eq!(weights(&world), expected);
    assert!(expected.iter().any(|w| *w > 0.2));
    assert!(!world.get::<FaceBinding>(face).unwrap().is_stale());
    // seen, it follows every change at once; with skipping turned off an unseen face is written too
    *world.get_mut::<ViewVisibility>(primitive).unwrap() = ViewVisibility::HIDDEN;
    world.insert_resource(FaceRuntimeSettings { parallel: false, skip_invisible: false, ..default() });
    let sad = FacePose::uniform(Expression::Sad);
    *world.get_mut::<FacePose>(face).unwrap() = sad.clone();
    schedule.run(&mut world);
    compiled.evaluate(&sad, &mut EvalScratch::default(), &mut expected);
    assert_eq!(weights(&world), expected);
    // where no camera renders (a headless app), nothing is skipped: visibility is not computed
    world.insert_resource(FaceRuntimeSettings { parallel: false, ..default() });
    world.despawn(camera);
    let surprised = FacePose::uniform(Expression::Surprised);
    *world.get_mut::<FacePose>(face).unwrap() = surprised.clone();
    schedule.run(&mut world);
    compiled.evaluate(&surprised, &mut EvalScratch::default(), &mut expected);
    assert_eq!(weights(&world), expected);
}

/// Weights of a far face on the reduced rate and of the same face at full rate, per frame, for a
/// pose that changes every frame like a cutscene's (a 4 s swell of happiness and a mouth shape);
/// the camera comes close at `close_at`.
fn lod_run(frames: usize, close_at: usize, interval: u32) -> (Vec<Vec<f32>>, Vec<Vec<f32>>, u64, u64) {
    use bevy::ecs::schedule::Schedule;
    use bevy_sketch_face::rig::{CompiledRig, FaceRig};
    use bevy_sketch_face::runtime::{BoundMorphNode, DistanceLod, FaceLod, FaceRuntimeSettings, apply_face_poses, compose_face_layers};
    let names: Vec<String> = rig::ARKIT_52.iter().map(|n| n.to_string()).collect();
    let (built, report) = FaceRig::build(&names, None);
    let compiled = Arc::new(CompiledRig::compile(&built, &names));
    let report = Arc::new(report);
    let mut world = World::new();
    world.insert_resource(FaceRuntimeSettings { parallel: false, ..default() });
    let camera = world.spawn((Camera::default(), GlobalTransform::default())).id();
    let spawn = |world: &mut World, at: Vec3, lod: Option<DistanceLod>| {
        let node = world.spawn(MorphWeights::new(vec![0.0; names.len()], None).unwrap()).id();
        let map = (0..names.len() as u16).map(|i| (i, i as u32)).collect();
        let binding = FaceBinding::new(compiled.clone(), report.clone(), vec![BoundMorphNode { entity: node, map }]);
        let face = world.spawn((FacePose::NEUTRAL, ComposedFacePose::default(), binding, GlobalTransform::from_translation(at), FaceLod(lod))).id();
        (face, node)
    };
    let (far, far_node) = spawn(&mut world, Vec3::new(0.0, 0.0, -100.0), Some(DistanceLod { distance: 20.0, interval }));
    let (full, full_node) = spawn(&mut world, Vec3::new(0.0, 0.0, -100.0), None);
    let mut schedule = Schedule::default();
    schedule.add_systems((compose_face_layers, apply_face_poses).chain());
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for frame in 0..frames {
        let t = frame as f32 / 60.0;
        let mut pose = FacePose::NEUTRAL;
        pose.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 0.5 - 0.5 * (t * std::f32::consts::TAU / 4.0).cos();
        pose.expressions[FaceRegion::LeftEye.index()][Expression::Happy.index()] = 0.5 - 0.5 * (t * std::f32::consts::TAU / 4.0).cos();
        pose.mouth_shapes[MouthShape::D.index()] = 0.5 - 0.5 * (t * std::f32::consts::TAU / 2.0).cos();
        for face in [far, full] {
            *world.get_mut::<FacePose>(face).unwrap() = pose.clone();
        }
        if frame == close_at {
            // the camera walks up to the crowd
            *world.get_mut::<GlobalTransform>(camera).unwrap() = GlobalTransform::from_translation(Vec3::new(0.0, 0.0, -99.0));
        }
        schedule.run(&mut world);
        a.push(world.get::<MorphWeights>(far_node).unwrap().weights().to_vec());
        b.push(world.get::<MorphWeights>(full_node).unwrap().weights().to_vec());
    }
    let evaluations = |face| world.get::<FaceBinding>(face).unwrap().evaluations();
    (a, b, evaluations(far), evaluations(full))
}

#[test]
fn a_far_face_on_the_reduced_rate_follows_the_full_rate_one_closely_and_does_not_jump_when_near() {
    let (frames, close_at, interval) = (360, 240, 4u32);
    let (far, full, far_evaluations, full_evaluations) = lod_run(frames, close_at, interval);
    // first frames: binding and claiming
    let start = 4;
    let diff = |x: &[f32], y: &[f32]| x.iter().zip(y).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
    // the stated bound: within what the full-rate face moves over two intervals (its lag)
    let lag = 2 * interval as usize;
    let mut worst = 0.0f32;
    for f in start + lag..close_at {
        let error = diff(&far[f], &full[f]);
        let moved = (f - lag..=f).map(|g| diff(&full[g], &full[f])).fold(0.0f32, f32::max);
        assert!(error <= moved + 1e-5, "frame {f}: error {error} beyond the full-rate face's move over {lag} frames, {moved}");
        worst = worst.max(error);
    }
    assert!(worst < 0.25, "largest error {worst} (interval {interval})");
    assert!(worst > 0.0, "the far face really was on the reduced rate");
    // catching up after the camera came close: never further off than while far
    for f in close_at..frames {
        assert!(diff(&far[f], &full[f]) <= worst + 1e-5, "frame {f}");
    }
    // near again: exactly the full-rate weights once the catch-up is done
    for f in close_at + 2 * interval as usize..frames {
        assert_eq!(far[f], full[f], "frame {f}");
    }
    // no jump: a frame-to-frame step never exceeds the full-rate face's largest over the glide
    let step = |w: &[Vec<f32>], f: usize| diff(&w[f], &w[f - 1]);
    let full_step = (start + 1..frames).map(|f| step(&full, f)).fold(0.0f32, f32::max);
    for f in start + 1..frames {
        assert!(step(&far, f) <= 2.0 * full_step + 1e-5, "frame {f}: the far face jumped by {}", step(&far, f));
    }
    // a quarter of the evaluations while far
    let far_frames = close_at as u64;
    assert!(far_evaluations <= far_frames / interval as u64 + (frames - close_at) as u64 + 2, "{far_evaluations}");
    assert!(far_evaluations < full_evaluations - 150, "far {far_evaluations}, full {full_evaluations}");
    println!("reduced rate (interval {interval}): largest error {worst:.4}, {far_evaluations} evaluations against {full_evaluations}");
}

#[test]
fn clones_of_a_character_share_one_rig_and_an_unchanged_face_is_not_evaluated() {
    let Some(data) = data_dir() else { return };
    let mut app = headless_app(&data);
    let first = spawn_character(&mut app, ICT, FacePose::uniform(Expression::Happy));
    let second = spawn_character(&mut app, ICT, FacePose::uniform(Expression::Sad));
    wait_bound(&mut app, first);
    wait_bound(&mut app, second);
    let world = app.world();
    let (a, b) = (world.get::<FaceBinding>(first).unwrap(), world.get::<FaceBinding>(second).unwrap());
    assert!(Arc::ptr_eq(&a.rig, &b.rig), "the binder compiles a character's rig once");
    assert!(a.nodes.iter().zip(&b.nodes).all(|(x, y)| Arc::ptr_eq(&x.map, &y.map)), "and shares each node's map");
    let happy = weights_by_name(&mut app, first);
    assert_eq!(happy["mouthSmile_L"], 0.85);
    assert_ne!(weights_by_name(&mut app, second), happy, "each clone shows its own pose");

    // Frames in which nothing changed evaluate nothing; a change is evaluated once.
    let evaluations = |app: &App| app.world().get::<FaceBinding>(first).unwrap().evaluations();
    let before = evaluations(&app);
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(evaluations(&app), before, "an unchanged face is not evaluated");
    *app.world_mut().get_mut::<FacePose>(first).unwrap() = FacePose::uniform(Expression::Angry);
    for _ in 0..3 {
        app.update();
    }
    assert_eq!(evaluations(&app), before + 1);
    assert_ne!(weights_by_name(&mut app, first), happy, "the new pose is shown");
}

/// The eight look targets' weights of a bound character, by name.
fn look_weights(app: &mut App, character: Entity) -> BTreeMap<String, f32> {
    weights_by_name(app, character).into_iter().filter(|(name, _)| name.starts_with("eyeLook")).collect()
}

/// A gaze reaches the eyes through the character's `eyeLook*` targets at the rig's gains,
/// exactly, on Kiko (ARKit names) and, with the shared data, on the ICT head (`_L/_R` names).
#[test]
fn kiko_and_the_ict_head_turn_their_eyes_through_their_look_targets() {
    let assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets"));
    let mut cases = vec![(assets, "characters/kiko.glb".to_string())];
    match data_dir() {
        Some(data) => cases.push((data, ICT.to_string())),
        None => eprintln!("skipped the ICT head: SKETCH_FACE_DATA not set"),
    }
    for (root, path) in cases {
        let mut app = headless_app(&root);
        // both eyes to the character's right and down: the left eye turns in, the right out
        let pose = FacePose { gaze: EyeGaze::both([0.2, 0.1]), ..FacePose::default() };
        let character = spawn_character(&mut app, &path, pose.clone());
        wait_bound(&mut app, character);
        let binding = app.world().get::<FaceBinding>(character).unwrap();
        let rig = binding.rig.clone();
        assert_eq!(binding.report.gaze, rig::GazeDrive::MorphTargets(8), "{path}: {}", binding.report);
        let weights = look_weights(&mut app, character);
        assert_eq!(weights.len(), 8, "{path}: {weights:?}");
        let [in_left, out_right, down_left] = ["eyeLookInLeft", "eyeLookOutRight", "eyeLookDownLeft"]
            .map(|n| weights.iter().find(|(k, _)| k.replace("_L", "Left").replace("_R", "Right") == n).map(|(_, w)| *w).unwrap());
        // the learned gains (rig::LEARNED_COEF): in 1.731375 per radian, out 1.437509,
        // down 1.635346; the other terms of each are zero here
        let gains = bevy_sketch_face::rig::LEARNED_COEF;
        assert_eq!(in_left.to_bits(), (gains[1][1] * 0.2 + gains[1][2] * 0.0 + gains[1][3] * 0.1 + gains[1][4] * 0.0).to_bits(), "{path}");
        assert_eq!(out_right.to_bits(), (gains[6][1] * 0.2 + gains[6][2] * 0.0 + gains[6][3] * 0.1 + gains[6][4] * 0.0).to_bits(), "{path}");
        assert_eq!(down_left.to_bits(), (gains[0][1] * 0.2 + gains[0][2] * 0.0 + gains[0][3] * 0.1 + gains[0][4] * 0.0).clamp(0.0, 1.0).to_bits(), "{path}");
        assert!(in_left > 0.3 && out_right > 0.25 && down_left > 0.15, "{path}: {weights:?}");
        // every weight is what the compiled rig gives for the pose
        let mut out = Vec::new();
        rig.evaluate(&pose, &mut Default::default(), &mut out);
        for (name, w) in &weights {
            assert_eq!(w.to_bits(), out[rig.target_index(name).unwrap()].to_bits(), "{path}: {name}");
        }
        // straight ahead again: exactly zero
        app.world_mut().get_mut::<FacePose>(character).unwrap().gaze = EyeGaze::AHEAD;
        app.update();
        assert!(look_weights(&mut app, character).values().all(|w| w.to_bits() == 0), "{path}");
    }
}

/// `AutoGaze` with a `LookAt` target writes the eyes' angles into the gaze layer and the eyes
/// turn toward the target: a point to the character's right turns both eyes right; moving the
/// target to the left turns them left; without a target they wander, and stay in the learned range.
#[test]
fn auto_gaze_looks_at_a_target_and_follows_it() {
    let assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets"));
    let mut app = headless_app(&assets);
    let kiko = spawn_character(&mut app, "characters/kiko.glb", FacePose::default());
    let eyes = Vec3::new(0.0, 1.6, 0.08);
    // glTF characters face +Z, so the character's right is -X
    let target = app.world_mut().spawn(Transform::from_translation(eyes + Vec3::new(-0.6, 0.0, 1.0))).id();
    app.world_mut().entity_mut(kiko).insert((AutoGaze::new(7).with_eyes_center(eyes), LookAt::Entity(target)));
    wait_bound(&mut app, kiko);
    // 60 frames a second of game time, whatever the test machine's speed
    app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(std::time::Duration::from_micros(16_667)));
    let step = |app: &mut App, frames: usize| {
        for _ in 0..frames {
            app.update();
        }
    };
    step(&mut app, 60);
    let gaze = app.world().get::<GazeLayer>(kiko).unwrap().pose.gaze;
    assert!(gaze.left[0] > 0.2 && gaze.right[0] > 0.2, "eyes should turn right toward the target: {gaze:?}");
    let weights = look_weights(&mut app, kiko);
    assert!(weights["eyeLookInLeft"] > 0.2 && weights["eyeLookOutRight"] > 0.2, "{weights:?}");
    // the capture's own cross-talk (the learned map gives Out a little while In is large)
    assert!(weights["eyeLookOutLeft"] < weights["eyeLookInLeft"] / 4.0, "{weights:?}");
    // the target moves to the left: the eyes follow
    app.world_mut().get_mut::<Transform>(target).unwrap().translation = eyes + Vec3::new(0.6, 0.0, 1.0);
    step(&mut app, 60);
    let gaze = app.world().get::<GazeLayer>(kiko).unwrap().pose.gaze;
    assert!(gaze.left[0] < -0.2 && gaze.right[0] < -0.2, "eyes should turn left: {gaze:?}");
    // idle: the eyes move on their own, inside the learned eye-in-head range
    app.world_mut().entity_mut(kiko).insert(LookAt::Idle);
    let mut seen = Vec::new();
    for _ in 0..300 {
        step(&mut app, 1);
        seen.push(app.world().get::<GazeLayer>(kiko).unwrap().pose.gaze);
    }
    let distinct = seen.windows(2).filter(|w| w[0] != w[1]).count();
    assert!(distinct > 10, "idle eyes should move: {distinct} changes in 300 frames");
    assert!(seen.iter().all(|g| g.left.iter().chain(&g.right).all(|a| a.abs() < 0.7)), "idle gaze out of range");
}

/// The world-space forward (+Z) of an entity after propagation.
fn forward(app: &App, entity: Entity) -> Vec3 {
    app.world().get::<GlobalTransform>(entity).unwrap().rotation() * Vec3::Z
}

/// A skinned-style character whose eyes are joints (built here: a head joint with two eye
/// joints, no morph targets): its eye joints turn toward a look-at target on its right, and back
/// when the target moves to its left.
#[test]
fn eye_joints_turn_toward_a_look_at_target() {
    let assets = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR")));
    let mut app = headless_app(&assets);
    app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(std::time::Duration::from_micros(16_667)));
    let target = app.world_mut().spawn(Transform::from_xyz(-0.7, 1.6, 1.2)).id();
    let mut eyes = [Entity::PLACEHOLDER; 2];
    let character = app
        .world_mut()
        .spawn((Transform::default(), AutoGaze::new(3), LookAt::Entity(target)))
        .with_children(|root| {
            root.spawn((Name::new("Head"), Transform::from_xyz(0.0, 1.6, 0.0))).with_children(|head| {
                eyes[0] = head.spawn((Name::new("LeftEye"), Transform::from_xyz(0.032, 0.05, 0.09))).id();
                eyes[1] = head.spawn((Name::new("RightEye"), Transform::from_xyz(-0.032, 0.05, 0.09))).id();
            });
        })
        .id();
    for _ in 0..60 {
        app.update();
    }
    let joints = app.world().get::<GazeJoints>(character).expect("joints found").clone();
    assert_eq!(joints.eyes, [Some(eyes[0]), Some(eyes[1])]);
    for eye in eyes {
        let f = forward(&app, eye);
        assert!(f.x < -0.2 && f.z > 0.5, "eye should look to the character's right (-X): {f}");
    }
    app.world_mut().get_mut::<Transform>(target).unwrap().translation = Vec3::new(0.7, 1.6, 1.2);
    for _ in 0..60 {
        app.update();
    }
    for eye in eyes {
        let f = forward(&app, eye);
        assert!(f.x > 0.2, "eye should follow to the left (+X): {f}");
    }
}

/// The shared robot has no eyes: a look-at target beyond the eyes' reach turns its `Head` and
/// `Neck` joints toward it (about the vertical, toward the target's side), and the turn stays
/// within the head's limit.
#[test]
fn the_robot_turns_its_head_and_neck_toward_a_look_at_target() {
    let Some(data) = data_dir() else { return };
    const ROBOT: &str = "characters/robot_expressive/RobotExpressive.glb";
    let mut app = headless_app(&data);
    app.insert_resource(bevy::time::TimeUpdateStrategy::ManualDuration(std::time::Duration::from_micros(16_667)));
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset(ROBOT));
    // far to the robot's right (it faces +Z), at about head height
    let target = app.world_mut().spawn(Transform::from_xyz(-5.0, 4.0, 2.0)).id();
    let robot = app.world_mut().spawn((WorldAssetRoot(scene), Transform::default(), AutoGaze::new(5), LookAt::Entity(target))).id();
    update_until(&mut app, "the robot's joints", |world| world.get::<GazeJoints>(robot).is_some_and(|j| j.head.is_some()));
    let joints = app.world().get::<GazeJoints>(robot).unwrap().clone();
    let (head, neck) = (joints.head.unwrap(), joints.neck.expect("the robot has a Neck"));
    assert_eq!(joints.eyes, [None, None]);
    let rest = app.world().get::<GlobalTransform>(head).unwrap().rotation();
    let neck_rest = app.world().get::<Transform>(neck).unwrap().rotation;
    for _ in 0..120 {
        app.update();
    }
    let asked = app.world().get::<AutoGaze>(robot).unwrap().head;
    assert!(asked[0] > 0.3, "the look-at should ask the head to turn right: {asked:?}");
    let now = app.world().get::<GlobalTransform>(head).unwrap().rotation();
    let (axis, angle) = (now * rest.inverse()).to_axis_angle();
    let about_y = if axis.y < 0.0 { -angle } else { angle };
    assert!(axis.y.abs() > 0.8, "the head turns about the vertical: axis {axis}");
    // yaw to the right is a negative rotation about +Y
    assert!(about_y < -0.3 && about_y > -1.3, "head turned {about_y} rad (asked {asked:?})");
    let neck_now = app.world().get::<Transform>(neck).unwrap().rotation;
    assert!(neck_now.angle_between(neck_rest) > 0.1, "the neck takes part of the turn");
}
