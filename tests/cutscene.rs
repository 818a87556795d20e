//! Cutscenes end to end, headless (no window, no GPU, no audio device): the bundled demo
//! cutscene, face layers on real characters, the player's clock and events, baking to glTF
//! (reloaded by Bevy's own loader and checked frame by frame, and by the Khronos validator when
//! `SKETCH_FACE_GLTF_VALIDATOR` names its `node_modules`), Live Link Face CSV and cues.
//!
//! Tests that need the shared data read `SKETCH_FACE_DATA`: unset, they print that they were
//! skipped; set but missing, they fail.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy::time::TimeUpdateStrategy;
use bevy_sketch_face::capture::read_live_link_face;
use bevy_sketch_face::cutscene::{
    Cutscene, CutsceneAsset, CutsceneFinished, CutsceneInputs, CutsceneKey, CutsceneKeyReached, CutscenePlayer,
    CutsceneStarted, LipSyncSource, Look, PreparedCutscene,
};
use bevy_sketch_face::export::{self, FaceFrames};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{CompiledRig, EvalScratch, FaceRig};

mod common;
use common::{headless_app, update_until};

#[allow(dead_code)]
#[path = "../examples/make_cutscene.rs"]
mod make_cutscene;

const ICT: &str = "characters/ict_face/ict_face_arkit53.glb";

fn crate_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn assets() -> PathBuf {
    crate_dir().join("assets")
}

fn demo_path() -> PathBuf {
    assets().join("cutscenes/hello.cutscene.ron")
}

fn data_dir() -> Option<PathBuf> {
    let Some(dir) = std::env::var_os("SKETCH_FACE_DATA") else {
        eprintln!("skipped: SKETCH_FACE_DATA not set");
        return None;
    };
    let dir = PathBuf::from(dir)
        .canonicalize()
        .unwrap_or_else(|e| panic!("SKETCH_FACE_DATA is set but unreadable: {e}"));
    assert!(dir.join(ICT).is_file(), "SKETCH_FACE_DATA is set but {ICT} is missing in {}", dir.display());
    Some(dir)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bsf_test_cutscene_{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_bundled_demo_cutscene_is_current_and_plays_the_bundled_line() {
    let generated = make_cutscene::demo_cutscene().unwrap();
    let committed = Cutscene::load(demo_path()).unwrap();
    assert_eq!(
        committed, generated,
        "assets/cutscenes/hello.cutscene.ron is stale: run `cargo run --example make_cutscene`"
    );
    let (prepared, report) = PreparedCutscene::load(&demo_path()).unwrap();
    assert!((prepared.duration() - 7.004).abs() < 0.01, "{}", prepared.duration());
    assert_eq!(prepared.key_times().len(), 6);
    assert!(report.audio_hash.is_some() && prepared.mouth().is_some());
    // every key carries the three strokes it was sketched with, recognized back to its weights
    let recognizer = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best).unwrap();
    for key in &prepared.cutscene().keys {
        for region in FaceRegion::ALL {
            let stroke = key.region(region).stroke.as_ref().expect("a sketched key keeps its stroke");
            assert_eq!(recognizer.recognize(region, stroke).unwrap().best(), key.region(region).dominant());
        }
    }
    // the line is spoken: the jaw opens during it
    let open = (0..70).filter(|k| prepared.sample(*k as f64 * 0.1).jaw > 0.3).count();
    assert!(open > 10, "jaw open in {open} of 70 samples");
}

/// Every bound weight of a character by target name.
fn weights_by_name(world: &World, character: Entity) -> BTreeMap<String, f32> {
    let binding = world.get::<FaceBinding>(character).expect("bound");
    let names = binding.rig.target_names().to_vec();
    let mut out = BTreeMap::new();
    for node in &binding.nodes {
        let weights = world.get::<MorphWeights>(node.entity).expect("node has MorphWeights").weights();
        for &(local, target) in node.map.iter() {
            out.insert(names[target as usize].clone(), weights[local as usize]);
        }
    }
    out
}

/// Sets the layers in Update systems registered in the given order.
#[derive(Resource, Clone)]
struct LayerValues {
    character: Entity,
}

fn write_lip_sync(values: Res<LayerValues>, mut layers: Query<&mut LipSyncLayer>) {
    if let Ok(mut layer) = layers.get_mut(values.character) {
        let mut shapes = [0.0; MouthShape::COUNT];
        shapes[MouthShape::F.index()] = 1.0;
        layer.pose.set_speech(&shapes, 0.2, 1.0);
    }
}

fn write_sketch(values: Res<LayerValues>, mut layers: Query<&mut SketchLayer>) {
    if let Ok(mut layer) = layers.get_mut(values.character) {
        layer.set_region(FaceRegion::LeftEye, FacePose::uniform(Expression::Angry).expressions[0]);
    }
}

fn write_blink(values: Res<LayerValues>, mut layers: Query<&mut BlinkLayer>) {
    if let Ok(mut layer) = layers.get_mut(values.character) {
        layer.pose.blink = [0.0, 1.0];
    }
}

/// The layer rules on one character: a surprised + happy base, a sketched angry left eye, speech
/// (shape F) taking the jaw and lips, a blink of the right eye. Systems are registered in
/// `order`; the weights must not depend on it.
fn layered_weights(asset_root: &Path, path: &str, order: usize) -> BTreeMap<String, f32> {
    let mut app = headless_app(asset_root);
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset(path.to_string()));
    let mut base = FacePose::uniform(Expression::Surprised);
    base.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 1.0;
    let character = app
        .world_mut()
        .spawn((WorldAssetRoot(scene), FaceCharacter::default(), base, LipSyncLayer::default(), SketchLayer::default(), BlinkLayer::default()))
        .id();
    app.insert_resource(LayerValues { character });
    match order {
        0 => app.add_systems(Update, (write_lip_sync, write_sketch, write_blink).chain()),
        _ => app.add_systems(Update, (write_blink, write_sketch, write_lip_sync).chain()),
    };
    update_until(&mut app, "the character to be bound", |world| world.get::<FaceBinding>(character).is_some());
    app.update();
    app.update();
    weights_by_name(app.world(), character)
}

fn check_layer_rules(weights: &BTreeMap<String, f32>, spell: impl Fn(&str) -> String) {
    let w = |name: &str| weights.get(&spell(name)).copied().unwrap_or_else(|| panic!("no target {}", spell(name)));
    // speech (F: pucker 0.9, funnel 0.3, jaw 0.1) took the jaw and lips from the surprised mouth
    assert!((w("jawOpen") - 0.14).abs() < 1e-5, "jawOpen {}: max(F's 0.1, jaw 0.2 x 0.7)", w("jawOpen"));
    assert!((w("mouthPucker") - 0.9).abs() < 1e-5);
    assert!((w("mouthFunnel") - 0.3).abs() < 1e-5, "the expression's funnel yielded to speech");
    // the happy lip corners stayed
    assert!((w("mouthSmileLeft") - 0.85).abs() < 1e-5);
    // the sketched left eye is angry, the right eye keeps the base's surprise
    assert!((w("browDownLeft") - 0.85).abs() < 1e-5);
    assert!((w("eyeWideRight") - 0.65).abs() < 1e-5);
    assert_eq!(w("browOuterUpLeft"), 0.0, "the sketch replaced the left eye's surprise");
    // the blink closes the right eye only
    assert_eq!(w("eyeBlinkRight"), 1.0);
    assert_eq!(w("eyeBlinkLeft"), 0.0);
}

#[test]
fn layers_compose_in_a_fixed_order_on_kiko_and_the_ict_head() {
    let kiko = layered_weights(&assets(), "characters/kiko.glb", 0);
    check_layer_rules(&kiko, |n| n.to_string());
    assert_eq!(kiko, layered_weights(&assets(), "characters/kiko.glb", 1), "system order changed the face");
    let Some(data) = data_dir() else { return };
    let ict = layered_weights(&data, ICT, 1);
    let underscore = |n: &str| bevy_sketch_face::rig::ArkitSpelling::UnderscoreLR.spell(n);
    check_layer_rules(&ict, underscore);
}

fn record(app: &mut App, entity: Entity) -> Arc<Mutex<Vec<String>>> {
    let log = Arc::new(Mutex::new(Vec::new()));
    let (a, b, c) = (log.clone(), log.clone(), log.clone());
    app.world_mut()
        .entity_mut(entity)
        .observe(move |_: On<CutsceneStarted>| a.lock().unwrap().push("start".into()))
        .observe(move |e: On<CutsceneKeyReached>| b.lock().unwrap().push(format!("key{}", e.index)))
        .observe(move |_: On<CutsceneFinished>| c.lock().unwrap().push("end".into()));
    log
}

#[test]
fn players_fire_events_once_in_order_follow_speed_and_seek_and_run_without_audio() {
    let mut app = headless_app(&assets());
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(100)));
    let server = app.world().resource::<AssetServer>().clone();
    let demo: Handle<CutsceneAsset> = server.load("cutscenes/hello.cutscene.ron");
    // a second, different cutscene made in code: 2 s, keys at 0.5 and 1.5, no audio
    let mut short = Cutscene::new("c.glb");
    short.duration = Some(2.0);
    short.lip_sync = LipSyncSource::None;
    short.keys.push(CutsceneKey::from_pose(0.5, &FacePose::uniform(Expression::Happy)));
    short.keys.push(CutsceneKey::from_pose(1.5, &FacePose::uniform(Expression::Sad)));
    let (prepared, _) = PreparedCutscene::from_inputs(short, &CutsceneInputs::default()).unwrap();
    let short: Handle<CutsceneAsset> = app.world_mut().resource_mut::<Assets<CutsceneAsset>>().add(CutsceneAsset::new(prepared, None));

    let talker = app.world_mut().spawn((FacePose::default(), CutscenePlayer::new(demo.clone()))).id();
    let looper = app.world_mut().spawn((FacePose::default(), CutscenePlayer::new(short.clone()).looped())).id();
    let fast = app.world_mut().spawn((FacePose::default(), CutscenePlayer::new(short.clone()))).id();
    app.world_mut().get_mut::<CutscenePlayer>(fast).unwrap().set_speed(2.0);
    let (talk_log, loop_log, fast_log) = (record(&mut app, talker), record(&mut app, looper), record(&mut app, fast));
    update_until(&mut app, "the demo cutscene to load", |world| world.resource::<Assets<CutsceneAsset>>().contains(&demo));

    // play 8 s of the demo (7.0 s long): every event once, in order, and it stops at the end
    for _ in 0..80 {
        app.update();
    }
    let talk = talk_log.lock().unwrap().clone();
    assert_eq!(talk, ["start", "key0", "key1", "key2", "key3", "key4", "key5", "end"], "{talk:?}");
    let player = app.world().get::<CutscenePlayer>(talker).unwrap();
    assert!(player.is_finished() && !player.is_playing());
    assert!((player.time() - 7.004).abs() < 0.01, "{}", player.time());
    // the layer shows the last key (happy eyes) once finished, and the mouth at rest
    let layer = &app.world().get::<CutsceneLayer>(talker).unwrap().pose;
    assert_eq!(layer.dominant_expression(FaceRegion::LeftEye), Expression::Happy);

    // the looping 2 s cutscene played 4 times over 8 s; the double-speed one ended after 1 s
    let loops = loop_log.lock().unwrap().clone();
    let one = ["start", "key0", "key1", "end"];
    assert!(loops.len() >= 12 && loops.chunks(4).take(3).all(|c| c == one), "{loops:?}");
    assert_eq!(fast_log.lock().unwrap().clone(), one);
    let looper = app.world().get::<CutscenePlayer>(looper).unwrap();
    assert!(looper.is_playing() && (0.0..2.0).contains(&looper.time()), "a loop keeps playing: {}", looper.time());

    // seek: no events for skipped keys, then the next key fires; the face follows the new time
    {
        let mut player = app.world_mut().get_mut::<CutscenePlayer>(talker).unwrap();
        player.seek(1.0);
        player.play();
    }
    talk_log.lock().unwrap().clear();
    app.update();
    let time = app.world().get::<CutscenePlayer>(talker).unwrap().time();
    assert!((time - 1.1).abs() < 1e-9, "seek then one 100 ms frame: {time}");
    for _ in 0..12 {
        app.update();
    }
    assert_eq!(talk_log.lock().unwrap().clone(), ["key2"], "after a seek to 1.0 s, 1.3 s later only the key at 2.3 s");
    // pause holds the clock and the layer
    app.world_mut().get_mut::<CutscenePlayer>(talker).unwrap().pause();
    let held = app.world().get::<CutscenePlayer>(talker).unwrap().time();
    let tick = app.world().entity(talker).get_change_ticks::<CutsceneLayer>().unwrap().changed;
    for _ in 0..5 {
        app.update();
    }
    assert_eq!(app.world().get::<CutscenePlayer>(talker).unwrap().time(), held);
    assert_eq!(app.world().entity(talker).get_change_ticks::<CutsceneLayer>().unwrap().changed, tick);
    // restart: a new play-through fires everything again
    talk_log.lock().unwrap().clear();
    {
        let mut player = app.world_mut().get_mut::<CutscenePlayer>(talker).unwrap();
        player.restart();
        player.play();
    }
    app.update();
    assert_eq!(talk_log.lock().unwrap().clone(), ["start", "key0"]);
}

#[test]
fn a_broken_cutscene_file_fails_to_load_with_its_position() {
    let dir = temp_dir("broken");
    std::fs::write(dir.join("bad.cutscene.ron"), "(\n  version: 1,\n  character: \"c.glb\",\n  keys: [(time: 1.0, mouth: (weights: { Bored: 1.0 }))],\n)").unwrap();
    let mut app = headless_app(&dir);
    let handle: Handle<CutsceneAsset> = app.world().resource::<AssetServer>().load("bad.cutscene.ron");
    update_until(&mut app, "the broken cutscene to fail", |world| world.resource::<AssetServer>().load_state(&handle).is_failed());
    let state = app.world().resource::<AssetServer>().load_state(&handle);
    let text = format!("{state:?}");
    assert!(text.contains("4:") && text.contains("Bored"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Bakes the demo cutscene onto a character, returns the GLB, the frames and the report.
fn bake_demo(character: &Path) -> (Vec<u8>, FaceFrames) {
    let (prepared, _) = PreparedCutscene::load(&demo_path()).unwrap();
    let bytes = std::fs::read(character).unwrap();
    let frames = export::sample_frames(&prepared, &bytes, None, 30.0).unwrap();
    let (glb, report) = export::bake_glb(&bytes, character.parent(), &frames, "hello").unwrap();
    assert_eq!(report.frames, frames.times.len());
    assert_eq!(report.frames, 212, "7.004 s at 30 fps: 211 frames from 0 to 7.0 s, and the end");
    (glb, frames)
}

/// Loads a baked GLB with Bevy's glTF loader and plays its last animation, seeking to every frame
/// time; returns the largest difference from the expected weights.
fn replay_in_bevy(dir: &Path, file: &str, frames: &FaceFrames) -> f32 {
    let mut app = headless_app(dir);
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::ZERO));
    let server = app.world().resource::<AssetServer>().clone();
    let gltf: Handle<bevy::gltf::Gltf> = server.load(file.to_string());
    let scene = server.load(GltfAssetLabel::Scene(0).from_asset(file.to_string()));
    let root = app.world_mut().spawn(WorldAssetRoot(scene)).id();
    update_until(&mut app, "the baked file and its scene", |world| {
        world.resource::<Assets<bevy::gltf::Gltf>>().contains(&gltf)
            && world.query::<&AnimationPlayer>().iter(world).next().is_some()
    });
    // A scene may be respawned once its file's other assets finish loading: let it settle, and
    // find the animation player anew every frame.
    for _ in 0..10 {
        app.update();
    }
    let clip = app.world().resource::<Assets<bevy::gltf::Gltf>>().get(&gltf).unwrap().animations.last().unwrap().clone();
    let (graph, node) = AnimationGraph::from_clip(clip);
    let graph = app.world_mut().resource_mut::<Assets<AnimationGraph>>().add(graph);
    let _ = root;
    let json = gltf_json(&std::fs::read(dir.join(file)).unwrap());
    // Take up the graph and the clip before the first frame is read (the first updates after a
    // graph is inserted do not apply it yet).
    for _ in 0..5 {
        let player = app.world_mut().query_filtered::<Entity, With<AnimationPlayer>>().iter(app.world()).next().unwrap();
        app.world_mut().entity_mut(player).insert(AnimationGraphHandle(graph.clone()));
        app.world_mut().get_mut::<AnimationPlayer>(player).unwrap().play(node).pause().seek_to(0.0);
        app.update();
    }
    let mut worst = 0.0f32;
    let read = |app: &mut App| -> BTreeMap<String, Vec<f32>> {
        app.world_mut()
            .query::<(&Name, &MorphWeights)>()
            .iter(app.world())
            .map(|(n, w)| (n.as_str().to_string(), w.weights().to_vec()))
            .collect()
    };
    for (k, &t) in frames.times.iter().enumerate() {
        // Read each frame once two updates agree: in these headless runs Bevy 0.19 now and then
        // leaves one update after a seek of a paused clip with the weights unwritten (zeros).
        let mut previous: Option<BTreeMap<String, Vec<f32>>> = None;
        let mut by_name = BTreeMap::new();
        for _ in 0..6 {
            let player = app.world_mut().query_filtered::<Entity, With<AnimationPlayer>>().iter(app.world()).next().unwrap();
            if app.world().get::<AnimationGraphHandle>(player).is_none() {
                app.world_mut().entity_mut(player).insert(AnimationGraphHandle(graph.clone()));
            }
            let mut animation_player = app.world_mut().get_mut::<AnimationPlayer>(player).unwrap();
            if animation_player.animation(node).is_none() {
                animation_player.play(node).pause();
            }
            // Bevy takes a clip seeked exactly to its end as finished and stops applying it; the
            // end frame is read 0.1 ms before it.
            let end = *frames.times.last().unwrap();
            animation_player.animation_mut(node).unwrap().seek_to(t.min(end - 1e-4));
            app.update();
            let now = read(&mut app);
            if previous.as_ref() == Some(&now) {
                by_name = now;
                break;
            }
            previous = Some(now);
        }
        for node_frames in &frames.nodes {
            let name = json["nodes"][node_frames.node]["name"].as_str().unwrap();
            let weights = &by_name[name];
            let want = &node_frames.weights[k * node_frames.targets..(k + 1) * node_frames.targets];
            for (got, want) in weights.iter().zip(want) {
                if (got - want).abs() > 1e-3 && std::env::var_os("BSF_DEBUG").is_some() {
                    eprintln!("frame {k} t {t} node {name}: got {got} want {want}");
                }
                worst = worst.max((got - want).abs());
            }
        }
    }
    worst
}

fn gltf_json(glb: &[u8]) -> serde_json::Value {
    let length = u32::from_le_bytes([glb[12], glb[13], glb[14], glb[15]]) as usize;
    serde_json::from_slice(&glb[20..20 + length]).unwrap()
}

/// The weights a bound character would show: sample, then evaluate through the rig.
fn expected_weights(prepared: &PreparedCutscene, names: &[String], t: f32) -> Vec<f32> {
    let (rig, _) = FaceRig::build(names, None);
    let compiled = CompiledRig::compile(&rig, names);
    let mut out = Vec::new();
    compiled.evaluate(&prepared.sample(t as f64), &mut EvalScratch::default(), &mut out);
    out
}

fn validate_with_khronos(files: &[&Path]) {
    let Some(modules) = std::env::var_os("SKETCH_FACE_GLTF_VALIDATOR") else {
        eprintln!("skipped the Khronos glTF Validator: SKETCH_FACE_GLTF_VALIDATOR (its node_modules folder) not set");
        return;
    };
    let output = std::process::Command::new("node")
        .arg(crate_dir().join("tools/validate_gltf.js"))
        .args(files)
        .env("NODE_PATH", &modules)
        .output()
        .expect("SKETCH_FACE_GLTF_VALIDATOR is set, so node must run");
    let text = String::from_utf8_lossy(&output.stdout);
    eprintln!("{text}{}", String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "the Khronos glTF Validator found errors:\n{text}");
    assert_eq!(text.matches(" errors=0 ").count(), files.len(), "{text}");
}

#[test]
fn baked_glb_reloads_in_bevy_and_plays_what_sample_gives() {
    let dir = temp_dir("bake");
    let kiko = assets().join("characters/kiko.glb");
    let (glb, frames) = bake_demo(&kiko);
    std::fs::write(dir.join("kiko_hello.glb"), &glb).unwrap();
    // the bake's own weights are the rig's evaluation of `sample` at each frame
    let (prepared, _) = PreparedCutscene::load(&demo_path()).unwrap();
    for k in [0, 17, 105, 211] {
        assert_eq!(frames.frame(k), expected_weights(&prepared, &frames.target_names, frames.times[k]).as_slice());
    }
    // everything else in the file is kept
    let (before, after) = (gltf_json(&std::fs::read(&kiko).unwrap()), gltf_json(&glb));
    for key in ["meshes", "materials", "nodes", "scenes"] {
        assert_eq!(before[key].as_array().map(Vec::len), after[key].as_array().map(Vec::len), "{key}");
    }
    assert_eq!(after["animations"].as_array().unwrap().len(), 1);
    let worst = replay_in_bevy(&dir, "kiko_hello.glb", &frames);
    assert!(worst < 1e-3, "Bevy's playback of the baked clip differs from sample by {worst}");
    let mut files = vec![dir.join("kiko_hello.glb")];

    if let Some(data) = data_dir() {
        // the ICT head, and the skinned robot whose 14 animations must survive
        let (glb, frames) = bake_demo(&data.join(ICT));
        std::fs::write(dir.join("ict_hello.glb"), &glb).unwrap();
        let worst = replay_in_bevy(&dir, "ict_hello.glb", &frames);
        assert!(worst < 1e-3, "ICT: {worst}");
        files.push(dir.join("ict_hello.glb"));
        let robot = data.join("characters/robot_expressive/RobotExpressive.glb");
        let rig = bevy_sketch_face::rig::FaceRigFile::load(crate_dir().join("assets/rigs/robot_expressive.facerig.ron")).unwrap();
        let bytes = std::fs::read(&robot).unwrap();
        let frames = export::sample_frames(&prepared, &bytes, Some(&rig), 30.0).unwrap();
        assert_eq!(frames.nodes.len(), 3, "the robot's three head meshes");
        let (glb, _) = export::bake_glb(&bytes, robot.parent(), &frames, "hello").unwrap();
        assert_eq!(gltf_json(&glb)["animations"].as_array().unwrap().len(), 15, "14 of its own and the face");
        std::fs::write(dir.join("robot_hello.glb"), &glb).unwrap();
        files.push(dir.join("robot_hello.glb"));
        let worst = replay_in_bevy(&dir, "robot_hello.glb", &frames);
        assert!(worst < 1e-3, "robot: {worst}");
        // a .gltf with its buffer as a data URI and images in buffer views
        let morph = data.join("characters/morph_stress_test/MorphStressTest.gltf");
        let morph_rig = bevy_sketch_face::rig::FaceRigFile::load(crate_dir().join("assets/rigs/morph_stress_test.facerig.ron")).unwrap();
        let bytes = std::fs::read(&morph).unwrap();
        let frames = export::sample_frames(&prepared, &bytes, Some(&morph_rig), 24.0).unwrap();
        let (glb, _) = export::bake_glb(&bytes, morph.parent(), &frames, "hello").unwrap();
        std::fs::write(dir.join("morph_hello.glb"), &glb).unwrap();
        files.push(dir.join("morph_hello.glb"));
        let worst = replay_in_bevy(&dir, "morph_hello.glb", &frames);
        assert!(worst < 1e-3, "MorphStressTest: {worst}");
    }
    let refs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    validate_with_khronos(&refs);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn live_link_face_csv_reads_back_through_the_capture_reader() {
    let dir = temp_dir("csv");
    let mut characters = vec![assets().join("characters/kiko.glb")];
    if let Some(data) = data_dir() {
        characters.push(data.join(ICT));
    }
    let (prepared, _) = PreparedCutscene::load(&demo_path()).unwrap();
    for character in characters {
        let frames = export::sample_frames(&prepared, &std::fs::read(&character).unwrap(), None, 30.0).unwrap();
        let csv = export::live_link_face_csv(&frames).unwrap();
        let path = dir.join("take.csv");
        std::fs::write(&path, &csv).unwrap();
        let capture = read_live_link_face(&path).unwrap();
        assert_eq!(capture.frame_count(), frames.times.len());
        assert_eq!(capture.channel_count(), 61);
        let ict = character.to_string_lossy().contains("ict");
        let mut worst = 0.0f32;
        for k in 0..frames.times.len() {
            assert!((capture.times[k] - frames.times[k] as f64).abs() < 1e-3, "frame {k}");
            for (c, channel) in capture.channel_names.iter().enumerate().take(52) {
                let mut canonical = channel.clone();
                canonical[..1].make_ascii_lowercase();
                let spelled = |n: &str| if ict { bevy_sketch_face::rig::ArkitSpelling::UnderscoreLR.spell(n) } else { n.to_string() };
                let lookup = |n: String| frames.target_names.iter().position(|t| *t == n).map(|i| frames.frame(k)[i]);
                let want = lookup(spelled(&canonical))
                    .or_else(|| {
                        let l = lookup(spelled(&format!("{canonical}Left")))?;
                        let r = lookup(spelled(&format!("{canonical}Right")))?;
                        Some(l.max(r))
                    })
                    .unwrap_or(0.0);
                worst = worst.max((capture.frame(k)[c] - want).abs());
            }
        }
        assert!(worst < 1e-4, "{}: {worst}", character.display());
        // the eye columns hold the gaze lane's angles (radians, the app's signs)
        let column = |name: &str| capture.channel_names.iter().position(|c| c == name).unwrap();
        let (ly, lp, ry, rp) = (column("LeftEyeYaw"), column("LeftEyePitch"), column("RightEyeYaw"), column("RightEyePitch"));
        let mut largest = 0.0f32;
        for k in 0..frames.times.len() {
            let (row, g) = (capture.frame(k), frames.gaze[k]);
            for (c, want) in [(ly, g.left[0]), (lp, g.left[1]), (ry, g.right[0]), (rp, g.right[1])] {
                assert!((row[c] - want).abs() < 1e-6, "frame {k} column {}: {} vs {want}", capture.channel_names[c], row[c]);
            }
            largest = largest.max(g.left[0].abs());
        }
        assert!(largest > 0.1, "the demo's gaze lane moves the eyes: {largest}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cues_of_the_demo_equal_the_lip_sync_librarys() {
    let (prepared, _) = PreparedCutscene::load(&demo_path()).unwrap();
    let inputs = CutsceneInputs::read_from_disk(prepared.cutscene(), &demo_path()).unwrap();
    let cues = export::cutscene_cues(&prepared, &inputs, 30.0).unwrap();
    // the demo holds its line's script: the cues are those of the scripted analysis
    let script = bevy_sketch_face::lipsync::Transcript::parse(prepared.cutscene().transcript.as_deref().unwrap()).unwrap();
    let scripted = bevy_sketch_face::lipsync::LipSync::new().with_transcript(script).analyze(assets().join("audio/kiko_hello.wav")).unwrap();
    assert_eq!(cues, scripted.output.to_cues(30.0));
    eprintln!("the demo line and its script: {}", scripted.alignment.unwrap().summary());
    assert!(cues.cues.len() > 10);
    // Rhubarb TSV round trip (TSV marks the end with an X line of its own)
    let back = bevy_sketch_face::lipsync::CueTrack::from_tsv(&cues.to_tsv()).unwrap();
    for k in 0..210 {
        let t = k as f64 / 30.0 + 0.017;
        assert_eq!(back.shape_at(t), cues.shape_at(t), "at {t}");
    }
    let json = cues.to_json("kiko_hello.wav");
    assert_eq!(bevy_sketch_face::lipsync::CueTrack::from_json(&json).unwrap().cues.len(), cues.cues.len());
}

#[test]
fn a_runtime_animation_clip_drives_the_weights_like_the_bake() {
    let kiko = assets().join("characters/kiko.glb");
    let (_, frames) = bake_demo(&kiko);
    let mut app = headless_app(&assets());
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::ZERO));
    let scene = app.world().resource::<AssetServer>().load(GltfAssetLabel::Scene(0).from_asset("characters/kiko.glb"));
    let root = app.world_mut().spawn(WorldAssetRoot(scene)).id();
    update_until(&mut app, "Kiko's scene", |world| world.query::<&MorphWeights>().iter(world).count() == 6);
    let json = gltf_json(&std::fs::read(&kiko).unwrap());
    let by_name: BTreeMap<String, Entity> = app
        .world_mut()
        .query_filtered::<(Entity, &Name), With<MorphWeights>>()
        .iter(app.world())
        .map(|(e, n)| (n.as_str().to_string(), e))
        .collect();
    let mut targets = Vec::new();
    for node in &frames.nodes {
        let name = Name::new(json["nodes"][node.node]["name"].as_str().unwrap().to_string());
        let id = bevy::animation::AnimationTargetId::from_name(&name);
        app.world_mut().entity_mut(by_name[name.as_str()]).insert((id, bevy::animation::AnimatedBy(root)));
        targets.push(id);
    }
    let clip = export::animation_clip(&frames, &targets).unwrap();
    let clip = app.world_mut().resource_mut::<Assets<AnimationClip>>().add(clip);
    let (graph, node) = AnimationGraph::from_clip(clip);
    let graph = app.world_mut().resource_mut::<Assets<AnimationGraph>>().add(graph);
    let mut player = AnimationPlayer::default();
    player.play(node).pause();
    app.world_mut().entity_mut(root).insert((player, AnimationGraphHandle(graph)));
    app.update();
    let mut worst = 0.0f32;
    for k in (0..frames.times.len()).step_by(7) {
        // read once two updates agree (see `replay_in_bevy`)
        let mut previous: Option<Vec<Vec<f32>>> = None;
        for _ in 0..6 {
            app.world_mut().get_mut::<AnimationPlayer>(root).unwrap().animation_mut(node).unwrap().seek_to(frames.times[k]);
            app.update();
            let now: Vec<Vec<f32>> = by_name.values().map(|e| app.world().get::<MorphWeights>(*e).unwrap().weights().to_vec()).collect();
            if previous.as_ref() == Some(&now) {
                break;
            }
            previous = Some(now);
        }
        for node_frames in &frames.nodes {
            let name = json["nodes"][node_frames.node]["name"].as_str().unwrap();
            let got = app.world().get::<MorphWeights>(by_name[name]).unwrap().weights();
            for (g, w) in got.iter().zip(&node_frames.weights[k * node_frames.targets..]) {
                worst = worst.max((g - w).abs());
            }
        }
    }
    assert!(worst < 1e-3, "runtime clip differs by {worst}");
}

/// A small character made here: one morph mesh (target `Smile`) beside a head tilted 20° down,
/// whose children are the eye joints `LeftEye` and `RightEye`; as GLB bytes.
fn eyed_character() -> Vec<u8> {
    let positions: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]];
    let offsets: [[f32; 3]; 3] = [[0.0, 0.0, 0.01], [0.0, 0.0, 0.01], [0.0, 0.0, 0.01]];
    let mut bin = Vec::new();
    for p in positions.iter().chain(&offsets) {
        for v in p {
            bin.extend_from_slice(&v.to_le_bytes());
        }
    }
    let tilt = Quat::from_rotation_x(20f32.to_radians());
    let json = serde_json::json!({
        "asset": { "version": "2.0" },
        "scene": 0,
        "scenes": [{ "nodes": [0] }],
        "nodes": [
            { "name": "Character", "children": [1, 2] },
            { "name": "Face", "mesh": 0 },
            { "name": "Head", "translation": [0.0, 1.6, 0.0], "rotation": tilt.to_array(), "children": [3, 4] },
            { "name": "LeftEye", "translation": [0.032, 0.06, 0.09] },
            { "name": "RightEye", "translation": [-0.032, 0.06, 0.09] },
        ],
        "meshes": [{
            "primitives": [{ "attributes": { "POSITION": 0 }, "targets": [{ "POSITION": 1 }] }],
            "weights": [0.0],
            "extras": { "targetNames": ["Smile"] },
        }],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [0.1, 0.1, 0.0] },
            { "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.01], "max": [0.0, 0.0, 0.01] },
        ],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": 36 },
        ],
        "buffers": [{ "byteLength": 72 }],
    });
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header { magic: *b"glTF", version: 2, length: 0 },
        json: std::borrow::Cow::Owned(serde_json::to_vec(&json).unwrap()),
        bin: Some(std::borrow::Cow::Owned(bin)),
    };
    glb.to_vec().unwrap()
}

#[test]
fn the_gaze_lane_bakes_eye_joint_rotations_and_eye_weights() {
    use bevy_sketch_face::cutscene::{GazeKey, Look};
    let dir = temp_dir("gaze_bake");
    let mut cutscene = Cutscene::new("eyes.glb");
    cutscene.duration = Some(3.0);
    cutscene.lip_sync = LipSyncSource::None;
    cutscene.keys.push(CutsceneKey::from_pose(1.0, &FacePose::uniform(Expression::Happy)));
    cutscene.gaze.insert_key(GazeKey { time: 0.0, look: Look::Direction { yaw: 20.0, pitch: 0.0 } });
    cutscene.gaze.insert_key(GazeKey { time: 1.5, look: Look::Direction { yaw: -10.0, pitch: 10.0 } });
    // round trip through the file form first
    let cutscene = Cutscene::from_ron(&cutscene.to_ron().unwrap(), Path::new("eyes.cutscene.ron")).unwrap();
    let (prepared, _) = PreparedCutscene::from_inputs(cutscene, &CutsceneInputs::default()).unwrap();
    let bytes = eyed_character();
    let rig = bevy_sketch_face::rig::FaceRigFile::from_ron(r#"(version: 1, base: Empty, mouth: { Happy: { "Smile": 1.0 } })"#, std::path::Path::new("-")).unwrap();
    let frames = export::sample_frames(&prepared, &bytes, Some(&rig), 30.0).unwrap();
    for (k, &t) in frames.times.iter().enumerate() {
        assert_eq!(frames.gaze[k], prepared.sample(t as f64).gaze, "frame {k}");
    }
    let (glb, report) = export::bake_glb(&bytes, None, &frames, "look").unwrap();
    assert_eq!(report.joints, 2, "both eye joints turned");
    std::fs::write(dir.join("eyes.glb"), &glb).unwrap();

    // read the rotations back with the gltf crate and check each eye's rotation in the
    // character's frame: the turn (about the character's +Y, then +X) applied to its rest
    let gltf = gltf::Gltf::from_slice(&glb).unwrap();
    let blob = gltf.blob.clone().unwrap();
    let animation = gltf.animations().last().unwrap();
    let tilt = Quat::from_rotation_x(20f32.to_radians());
    let mut checked = 0;
    for channel in animation.channels() {
        if channel.target().property() != gltf::animation::Property::Rotation {
            continue;
        }
        let name = channel.target().node().name().unwrap().to_string();
        let reader = channel.reader(|_| Some(&blob[..]));
        let times: Vec<f32> = reader.read_inputs().unwrap().collect();
        let Some(gltf::animation::util::ReadOutputs::Rotations(rotations)) = reader.read_outputs() else { panic!("rotations") };
        let rotations: Vec<[f32; 4]> = rotations.into_f32().collect();
        assert_eq!(times.len(), frames.times.len());
        for (k, r) in rotations.iter().enumerate() {
            let eye = if name == "LeftEye" { frames.gaze[k].left } else { frames.gaze[k].right };
            let want = Quat::from_rotation_y(-eye[0]) * Quat::from_rotation_x(eye[1]) * tilt;
            let got = tilt * Quat::from_array(*r);
            assert!(got.dot(want).abs() > 1.0 - 1e-5, "{name} frame {k}: {got} vs {want}");
        }
        // held at 20° right: the eye's forward (+Z) points toward the character's right (-X)
        let held = Quat::from_array(rotations[30]);
        let forward = (tilt * held) * Vec3::Z;
        assert!(forward.x < -0.2, "{name} at 1 s looks right: {forward}");
        checked += 1;
    }
    assert_eq!(checked, 2);

    // Kiko, whose rig turns the eyes by ARKit eyeLook targets: the demo's lane moves them, and
    // no joint channel is written
    let (prepared, _) = PreparedCutscene::load(&demo_path()).unwrap();
    let kiko = std::fs::read(assets().join("characters/kiko.glb")).unwrap();
    let frames = export::sample_frames(&prepared, &kiko, None, 30.0).unwrap();
    let look = frames.target_names.iter().position(|n| n == "eyeLookOutLeft").expect("Kiko has eyeLookOutLeft");
    let moved = (0..frames.times.len()).filter(|&k| frames.frame(k)[look] > 0.1).count();
    assert!(moved > 5, "the demo's glance to Kiko's left turns her left eye out in {moved} frames");
    let (glb, report) = export::bake_glb(&kiko, None, &frames, "hello").unwrap();
    assert_eq!(report.joints, 0);
    std::fs::write(dir.join("kiko_gaze.glb"), &glb).unwrap();
    validate_with_khronos(&[&dir.join("eyes.glb"), &dir.join("kiko_gaze.glb")]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cutscenes_gaze_lane_claims_the_eyes_and_hands_live_targets_to_the_characters_look_at() {
    let mut app = headless_app(&assets());
    app.insert_resource(TimeUpdateStrategy::ManualDuration(Duration::from_millis(50)));
    let server = app.world().resource::<AssetServer>().clone();
    let demo: Handle<CutsceneAsset> = server.load("cutscenes/hello.cutscene.ron");
    let camera = app.world_mut().spawn((Camera3d::default(), Transform::from_xyz(0.8, 1.5, 2.0))).id();
    let character = app.world_mut().spawn((FacePose::default(), Transform::default(), CutscenePlayer::new(demo.clone()).without_audio())).id();
    update_until(&mut app, "the demo cutscene to load", |world| world.resource::<Assets<CutsceneAsset>>().contains(&demo));
    let prepared = app.world().resource::<Assets<CutsceneAsset>>().get(&demo).unwrap().prepared.clone();
    let lane = &prepared.cutscene().gaze;
    assert!(!lane.is_empty(), "the demo has a gaze lane");
    let mut saw = [false; 2];
    for _ in 0..140 {
        app.update();
        let time = app.world().get::<CutscenePlayer>(character).unwrap().time();
        let layer = app.world().get::<CutsceneLayer>(character).unwrap();
        let look = lane.key_at(time).map(|k| k.look.clone());
        let scripted = app.world().get::<CutsceneLookAt>(character).copied();
        match look {
            Some(Look::Camera) => {
                // followed live by the character's own look-at: the cutscene does not claim it
                assert_eq!(layer.weights.gaze, 0.0, "at {time}");
                assert_eq!(scripted, Some(CutsceneLookAt(Some(LookAt::Entity(camera)))), "at {time}");
                assert!(app.world().get::<AutoGaze>(character).is_some());
                saw[0] = true;
            }
            Some(Look::Direction { .. } | Look::Idle) => {
                assert_eq!(layer.weights.gaze, 1.0, "at {time}");
                assert_eq!(layer.pose.gaze, prepared.sample(time).gaze, "at {time}");
                assert!(scripted.is_none_or(|s| s.0.is_none()), "at {time}: {scripted:?}");
                saw[1] = true;
            }
            _ => {}
        }
    }
    assert_eq!(saw, [true; 2], "both kinds of key were played");
    // while following the camera the composed eyes turn toward it (to the character's left,
    // +X, so yaw < 0) once the look-at has settled: checked on the last camera stretch
    app.world_mut().get_mut::<CutscenePlayer>(character).unwrap().seek(5.5);
    app.world_mut().get_mut::<CutscenePlayer>(character).unwrap().play();
    for _ in 0..10 {
        app.update();
    }
    let eyes = app.world().get::<GazeLayer>(character).unwrap().pose.gaze;
    assert!(eyes.left[0] < -0.05 && eyes.right[0] < -0.05, "eyes toward the camera at the character's left: {eyes:?}");
}
