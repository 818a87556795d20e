//! The studio's interaction tests, without a window or a GPU: the real panels
//! (`studio::panels::studio_ui`) run headless in `egui_kittest`, driven by simulated pointer
//! events, over a real `StudioState` (its per-user data in a temporary folder).
//!
//! Tests that need the shared data read `SKETCH_FACE_DATA`: unset, they print that they were
//! skipped; set but missing, they fail.

use std::path::{Path, PathBuf};

use bevy_egui::egui;
use bevy_sketch_face::cutscene::{Cutscene, CutsceneKey, LipSyncSource};
use bevy_sketch_face::face::{Expression, FacePose, FaceRegion};
use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::sketch::{RecognitionMode, SketchProfile, SketchRecognizer, Stroke};
use bevy_sketch_face::studio::{
    ExportKind, Recovery, SketchMode, StudioState, script_draft, stroke_in_progress, stroke_in_slot, studio_ui,
    timeline_geometry, timeline_gesture,
};
use bevy_sketch_face::timeline::Interpolation;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;

const ICT: &str = "characters/ict_face/ict_face_arkit53.glb";

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn data_dir() -> Option<PathBuf> {
    let Some(dir) = std::env::var_os("SKETCH_FACE_DATA") else {
        eprintln!("skipped: SKETCH_FACE_DATA not set");
        return None;
    };
    let dir = PathBuf::from(dir).canonicalize().unwrap_or_else(|e| panic!("SKETCH_FACE_DATA is set but unreadable: {e}"));
    assert!(dir.join(ICT).is_file(), "SKETCH_FACE_DATA is set but {ICT} is missing in {}", dir.display());
    Some(dir)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bsf_test_studio_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A cutscene on Kiko with the bundled line (no lip-sync analysis, to keep the tests quick),
/// written to `dir`.
fn kiko_document(dir: &Path, keys: Vec<CutsceneKey>) -> PathBuf {
    let mut c = Cutscene::new(assets().join("characters/kiko.glb").to_string_lossy().into_owned());
    c.name = "test".into();
    c.audio = Some(assets().join("audio/kiko_hello.wav").to_string_lossy().into_owned());
    c.lip_sync = LipSyncSource::None;
    c.keys = keys;
    let path = dir.join("test.cutscene.ron");
    c.save(&path).unwrap();
    path
}

/// A studio with `document` open and its media read.
fn studio_with(data: &Path, document: &Path) -> StudioState {
    let mut state = StudioState::new(data.to_path_buf());
    assert!(state.open_cutscene(document), "{:?}", state.errors().collect::<Vec<_>>());
    state.wait_for_jobs();
    assert!(state.prepared().is_some(), "{:?}", state.errors().collect::<Vec<_>>());
    state
}

fn harness(state: StudioState) -> Harness<'static, StudioState> {
    let mut harness = Harness::builder().with_size(egui::vec2(1280.0, 720.0)).build_ui_state(
        |ui, state: &mut StudioState| {
            state.tick(1.0 / 60.0);
            studio_ui(ui, state);
        },
        state,
    );
    // two frames: egui lays out on the first and settles on the second
    harness.step();
    harness.step();
    harness
}

/// Queues a whole pointer stroke in one frame (press, every move, release) at `origin` + the
/// stroke's points, as a quick stroke at a low frame rate arrives.
fn stroke_events(harness: &mut Harness<'_, StudioState>, origin: egui::Pos2, stroke: &Stroke) {
    let at = |i: usize| origin + egui::vec2(stroke.points[i].x, stroke.points[i].y);
    let events = &mut harness.input_mut().events;
    events.push(egui::Event::PointerMoved(at(0)));
    events.push(egui::Event::PointerButton { pos: at(0), button: egui::PointerButton::Primary, pressed: true, modifiers: egui::Modifiers::NONE });
    for i in 1..stroke.points.len() {
        events.push(egui::Event::PointerMoved(at(i)));
    }
    let last = at(stroke.points.len() - 1);
    events.push(egui::Event::PointerButton { pos: last, button: egui::PointerButton::Primary, pressed: false, modifiers: egui::Modifiers::NONE });
    harness.step();
}

/// Points at least 1.5 px apart (the canvas skips moves under a pixel, as sketch input does), so
/// that every event is a point.
fn spaced(stroke: Stroke) -> Stroke {
    let mut points = vec![stroke.points[0]];
    for p in &stroke.points[1..] {
        let last = points.last().unwrap();
        if ((p.x - last.x).powi(2) + (p.y - last.y).powi(2)).sqrt() >= 1.5 {
            points.push(*p);
        }
    }
    Stroke { points }
}

/// Draws the default profile's stroke for `expression` in a region's canvas slot.
fn draw_in_slot(harness: &mut Harness<'_, StudioState>, region: FaceRegion, expression: Expression) -> Stroke {
    let rect = harness.state().ui.slot_rects[region.index()].expect("the slot is laid out");
    let stroke = spaced(stroke_in_slot(region, expression, (rect.width(), rect.height())));
    assert!(stroke.points.len() > 30);
    stroke_events(harness, rect.min, &stroke);
    stroke
}

/// A drag from `from` to `to` over several frames.
fn drag(harness: &mut Harness<'_, StudioState>, from: egui::Pos2, to: egui::Pos2) {
    harness.input_mut().events.push(egui::Event::PointerMoved(from));
    harness.step();
    harness.input_mut().events.push(egui::Event::PointerButton { pos: from, button: egui::PointerButton::Primary, pressed: true, modifiers: egui::Modifiers::NONE });
    harness.step();
    for k in 1..=6 {
        let p = from + (to - from) * (k as f32 / 6.0);
        harness.input_mut().events.push(egui::Event::PointerMoved(p));
        harness.step();
    }
    harness.input_mut().events.push(egui::Event::PointerButton { pos: to, button: egui::PointerButton::Primary, pressed: false, modifiers: egui::Modifiers::NONE });
    harness.step();
    harness.step();
}

#[test]
fn three_strokes_with_the_playhead_at_one_second_make_a_key_there() {
    let dir = temp_dir("three_strokes");
    let doc = kiko_document(&dir, vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL)]);
    let mut state = studio_with(&dir.join("data"), &doc);
    state.seek(1.0);
    let mut h = harness(state);
    let wanted = [(FaceRegion::LeftEye, Expression::Happy), (FaceRegion::RightEye, Expression::Angry), (FaceRegion::Mouth, Expression::Surprised)];
    let mut drawn = Vec::new();
    for (region, expression) in wanted {
        drawn.push(draw_in_slot(&mut h, region, expression));
    }
    h.step();
    let state = h.state();
    let keys = &state.cutscene().keys;
    assert_eq!(keys.len(), 2, "{keys:?}");
    let key = &keys[state.cutscene().key_at(1.0).expect("a key at exactly 1.0 s")];
    for ((region, expression), stroke) in wanted.iter().zip(&drawn) {
        let r = key.region(*region);
        assert_eq!(r.dominant(), *expression, "{region:?}: {:?}", r.weights);
        // the stroke keeps every point of the events (all in one frame), canvas coordinates
        let kept = r.stroke.as_ref().expect("the key keeps its stroke");
        assert_eq!(kept.points.len(), stroke.points.len(), "{region:?}");
        assert!((kept.points[5].x - stroke.points[5].x).abs() < 1e-3);
        assert!(kept.points.windows(2).all(|w| w[1].t >= w[0].t), "times in order");
    }
    // the face shows it at 1.0 s (the prepared cutscene hits every key exactly)
    let pose = state.prepared().unwrap().sample(1.0);
    assert_eq!(pose.dominant_expression(FaceRegion::LeftEye), Expression::Happy);
    assert_eq!(pose.dominant_expression(FaceRegion::RightEye), Expression::Angry);
    assert_eq!(pose.dominant_expression(FaceRegion::Mouth), Expression::Surprised);
    // the slots show what each stroke was read as, with the runner-up
    for (region, expression) in wanted {
        let slot = &state.slots()[region.index()];
        assert_eq!(slot.ranking()[0].0, expression);
    }
    assert!(h.query_all_by_label_contains("happy 100").next().is_some(), "the recognition is on screen");
    // a stroke in pose mode only previews: no key, the sketch layer claims the region
    h.state_mut().set_sketch_mode(SketchMode::Pose);
    h.state_mut().seek(3.0);
    h.step();
    draw_in_slot(&mut h, FaceRegion::Mouth, Expression::Sad);
    assert_eq!(h.state().cutscene().keys.len(), 2);
    let layer = h.state().sketch_layer().expect("the preview claims the mouth");
    assert_eq!(layer.weights.expressions, [0.0, 0.0, 1.0]);
    assert_eq!(layer.pose.dominant_expression(FaceRegion::Mouth), Expression::Sad);
    h.state_mut().add_key_from_slots();
    let state = h.state();
    let key = &state.cutscene().keys[state.cutscene().key_at(3.0).expect("Add key puts it on the timeline")];
    assert_eq!(key.mouth.dominant(), Expression::Sad);
    assert_eq!(key.left_eye.dominant(), Expression::Happy, "unsketched regions hold what the timeline shows");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dragging_a_key_moves_it_and_undo_and_redo_restore_the_exact_state() {
    let dir = temp_dir("drag");
    let keys = vec![
        CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL),
        CutsceneKey::from_pose(2.0, &FacePose::uniform(Expression::Happy)),
        CutsceneKey::from_pose(5.0, &FacePose::mixed(Expression::Sad, Expression::Sad, Expression::Afraid)),
    ];
    let doc = kiko_document(&dir, keys);
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    let original = h.state().cutscene().clone();
    let geometry = timeline_geometry(&h.ctx).expect("the timeline is laid out");
    let from = geometry.key_pos(2.0);
    let to = egui::pos2(geometry.x_of(3.5), from.y);
    drag(&mut h, from, to);
    let moved_to = bevy_sketch_face::studio::snap_time(geometry.time_at(to.x));
    let state = h.state();
    assert!(state.cutscene().key_at(2.0).is_none(), "the key left 2.0 s: {:?}", state.cutscene().keys.iter().map(|k| k.time).collect::<Vec<_>>());
    let index = state.cutscene().key_at(moved_to).expect("the key is where it was dropped");
    assert!((moved_to - 3.5).abs() < 0.02, "{moved_to}");
    assert_eq!(state.cutscene().keys[index].mouth.dominant(), Expression::Happy, "the same key moved");
    assert_eq!(state.selected_time(), Some(moved_to), "a dragged key is selected");
    assert_eq!(state.undo_label(), Some("move key"), "the whole drag is one edit");
    let after_drag = state.cutscene().clone();

    // more edits: interpolation, blinks, delete
    h.state_mut().set_interpolation(moved_to, FaceRegion::Mouth, Interpolation::Paper);
    let after_interpolation = h.state().cutscene().clone();
    h.state_mut().set_blinks(false);
    let after_blinks = h.state().cutscene().clone();
    h.state_mut().select_key(Some(5.0));
    h.state_mut().delete_selected_key();
    let after_delete = h.state().cutscene().clone();
    assert_eq!(after_delete.keys.len(), 2);
    let history = [&original, &after_drag, &after_interpolation, &after_blinks, &after_delete];
    // undo all the way, through the Edit menu's shortcut, then redo all the way
    for expected in history.iter().rev().skip(1) {
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
        h.step();
        assert_eq!(h.state().cutscene(), *expected);
        // what is shown is what is in the document
        let prepared = h.state().prepared().unwrap();
        assert_eq!(prepared.cutscene().keys, expected.keys);
    }
    for expected in history.iter().skip(1) {
        h.state_mut().redo();
        h.step();
        assert_eq!(h.state().cutscene(), *expected);
    }
    // an edit that would make the document invalid is refused and changes nothing
    let before = h.state().cutscene().clone();
    h.state_mut().edit("bad", |c| {
        c.keys[0].time = 99.0;
        Ok(())
    });
    assert_eq!(h.state().cutscene(), &before);
    assert!(h.state().errors().any(|e| e.contains("outside the timeline")), "{:?}", h.state().errors().collect::<Vec<_>>());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn opening_a_corrupt_file_shows_an_error_and_keeps_the_current_cutscene() {
    let dir = temp_dir("corrupt");
    let doc = kiko_document(&dir, vec![CutsceneKey::from_pose(1.0, &FacePose::uniform(Expression::Happy))]);
    let mut state = studio_with(&dir.join("data"), &doc);
    state.seek(2.0);
    state.sketch_stroke(FaceRegion::Mouth, bevy_sketch_face::sketch::canonical_stroke(FaceRegion::Mouth, Expression::Sad), (0.0, 0.0));
    let before = state.cutscene().clone();
    let mut h = harness(state);
    for (name, text) in [
        ("torn.cutscene.ron", "(version: 1, character: \"kiko.glb\", keys: [(time: 1.0, mouth: (weights: {".to_string()),
        ("garbage.cutscene.ron", "\u{0}\u{1}not ron at all".to_string()),
        ("future.cutscene.ron", "(version: 9, character: \"kiko.glb\")".to_string()),
        ("missing_audio.cutscene.ron", format!("(version: 1, character: {:?}, audio: Some(\"nowhere.wav\"))", assets().join("characters/kiko.glb"))),
        ("bad_character.cutscene.ron", "(version: 1, character: \"not_a_character.glb\", duration: Some(2.0))".to_string()),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        if name == "bad_character.cutscene.ron" {
            std::fs::write(dir.join("not_a_character.glb"), b"glTF but not really").unwrap();
        }
        assert!(!h.state_mut().open_cutscene(&path), "{name} opened");
        h.step();
        assert_eq!(h.state().cutscene(), &before, "{name} changed the document");
        assert!(h.state().is_dirty(), "the unsaved edit is still unsaved");
        let error = h.state().errors().last().expect("an error is shown").to_string();
        assert!(error.contains(name), "{error}");
        // the error is on screen, and can be dismissed
        assert!(h.query_by_label_contains(name).is_some(), "{error} is not on screen");
    }
    let count = h.state().errors().count();
    let button = h.get_all_by_label("Dismiss").next().expect("a dismiss button");
    let viewport = h.state().ui.viewport_rect.unwrap();
    assert!(viewport.contains(button.rect().center()), "errors show over the 3D view: {:?} in {viewport:?}", button.rect());
    button.click();
    h.step();
    h.step();
    assert_eq!(h.state().errors().count(), count - 1);
    // a broken character or voice line opened on its own changes nothing either
    assert!(!h.state_mut().open_character(&dir.join("not_a_character.glb")));
    assert!(!h.state_mut().open_audio(&dir.join("torn.cutscene.ron")));
    assert_eq!(h.state().cutscene(), &before);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn autosave_then_a_crash_restores_the_edit() {
    let dir = temp_dir("autosave");
    let data = dir.join("data");
    let doc = kiko_document(&dir, vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL)]);
    let edited = {
        let mut state = studio_with(&data, &doc);
        state.set_autosave_seconds(2.0);
        state.seek(1.5);
        state.sketch_stroke(FaceRegion::LeftEye, bevy_sketch_face::sketch::canonical_stroke(FaceRegion::LeftEye, Expression::Surprised), (0.0, 0.0));
        assert!(state.is_dirty());
        assert!(!Recovery::path(&data).exists(), "nothing autosaved before the interval");
        // the clock runs: after the interval the edit is autosaved
        for _ in 0..150 {
            state.tick(1.0 / 60.0);
        }
        assert!(Recovery::path(&data).exists(), "autosaved");
        state.cutscene().clone()
        // the state is dropped here without saving or shutting down: a crash
    };
    let state = StudioState::new(data.clone());
    let recovery = state.pending_recovery().expect("the next start offers the work");
    assert_eq!(recovery.document.as_deref(), Some(doc.as_path()));
    // the prompt is on screen
    let mut h = harness(state);
    assert!(h.query_by_label_contains("Recover unsaved work").is_some());
    h.get_by_label("Recover").click();
    h.step();
    h.step();
    let state = h.state_mut();
    state.wait_for_jobs();
    assert_eq!(state.cutscene(), &edited, "the edit is back");
    assert_eq!(state.document_path(), Some(doc.as_path()), "and belongs to its file");
    assert!(state.is_dirty(), "still unsaved until saved");
    assert!(state.save());
    assert!(!Recovery::path(&data).exists(), "saving clears the recovery file");
    let saved = Cutscene::load(&doc).unwrap();
    assert_eq!(saved.keys[saved.key_at(1.5).unwrap()].left_eye.dominant(), Expression::Surprised);
    // a clean exit with nothing unsaved leaves no recovery, and the next start offers none
    state.shutdown();
    assert!(StudioState::new(data.clone()).pending_recovery().is_none());
    // saved paths are relative to the file's folder where they can be
    let text = std::fs::read_to_string(&doc).unwrap();
    assert!(text.contains("kiko_hello.wav"), "{text}");
    assert_eq!(state.recent_files().first().map(PathBuf::as_path), Some(doc.as_path()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn registering_a_stroke_for_every_expression_completes_a_profile_that_reads_them_back() {
    let dir = temp_dir("registration");
    let data = dir.join("data");
    let doc = kiko_document(&dir, Vec::new());
    let mut state = studio_with(&data, &doc);
    assert!(!state.start_registration("default"), "the built-in name is taken");
    assert!(state.start_registration("tester"));
    let mut h = harness(state);
    // "the user's own way": the default shapes, but rotated, squashed and drawn big
    let own = |region: FaceRegion, expression: Expression, size: (f32, f32)| {
        let base = stroke_in_slot(region, expression, size);
        let (c, s) = (0.17f32.cos(), 0.17f32.sin());
        let (cx, cy) = (size.0 / 2.0, size.1 / 2.0);
        Stroke::from_xy(base.points.iter().map(|p| {
            let (x, y) = (p.x - cx, (p.y - cy) * 0.8);
            (cx + c * x - s * y, cy + s * x + c * y)
        }))
    };
    let mut registered = Vec::new();
    let mut steps = 0;
    while let Some((region, expression)) = h.state().registration().and_then(|r| r.current()) {
        // the face shows the expression being registered, in its region
        let layer = h.state().sketch_layer().expect("registration shows the expression");
        assert_eq!(layer.pose.dominant_expression(region), expression);
        assert!(h.query_all_by_label_contains(expression.name()).next().is_some());
        let rect = h.state().ui.registration_rect.expect("the registration canvas is laid out");
        let stroke = own(region, expression, (rect.width(), rect.height()));
        // one wrong stroke, taken back with Retry
        if steps == 3 {
            stroke_events(&mut h, rect.min, &own(region, Expression::Angry, (rect.width(), rect.height())));
            h.get_by_label("↶ Retry previous").click();
            h.step();
            h.step();
        }
        stroke_events(&mut h, rect.min, &stroke);
        registered.push((region, expression, stroke));
        steps += 1;
        assert!(steps <= 21, "the pass never ends");
    }
    assert_eq!(registered.len(), 21, "every expression of the three regions");
    let state = h.state();
    assert!(state.registration().is_none(), "the pass finished");
    assert_eq!(state.profiles().active_name(), "tester");
    let path = data.join("profiles/tester.sketch.ron");
    let saved = SketchProfile::load(&path).expect("saved to the user's data folder");
    assert_eq!(saved.templates.len(), 21, "the retried stroke was taken back");
    // the saved profile reads the user's strokes back, also a little shaky, in both modes
    for mode in [RecognitionMode::Best, RecognitionMode::Paper] {
        let recognizer = SketchRecognizer::new(&saved, mode).unwrap();
        for (region, expression, stroke) in &registered {
            // a hand's slow wobble, a pixel or so
            let shaky = Stroke::from_xy(stroke.points.iter().enumerate().map(|(i, p)| (p.x + 0.9 * (i as f32 * 0.11).sin(), p.y + 1.1 * (i as f32 * 0.07).cos())));
            for s in [stroke, &shaky] {
                let r = recognizer.recognize(*region, s).unwrap();
                assert_eq!(r.best(), *expression, "{mode:?} {region:?}: {:?}", r.ranking);
            }
        }
    }
    // the studio now reads strokes with it: a user stroke in a slot gives its expression
    let (region, expression, _) = &registered[10];
    let mut h = h;
    h.state_mut().seek(2.0);
    h.step();
    let rect = h.state().ui.slot_rects[region.index()].unwrap();
    stroke_events(&mut h, rect.min, &own(*region, *expression, (rect.width(), rect.height())));
    assert_eq!(h.state().slots()[region.index()].ranking()[0].0, *expression);
    // profiles are switchable, and the choice is remembered
    h.state_mut().switch_profile("default");
    assert_eq!(h.state().profiles().active_name(), "default");
    h.state_mut().switch_profile("tester");
    let again = StudioState::new(data.clone());
    assert_eq!(again.profiles().active_name(), "tester");
    assert_eq!(again.profiles().active(), &saved);
    // the classification table places every stroke of the profile
    h.state_mut().ui.show_table = true;
    h.step();
    h.step();
    assert!(h.query_all_by_label_contains("Classification table: profile").next().is_some());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_quick_stroke_in_one_frame_keeps_every_point_and_panels_do_not_draw() {
    let dir = temp_dir("quick");
    let doc = kiko_document(&dir, Vec::new());
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    // a smile drawn within one frame: 121 events, every one a point
    let stroke = draw_in_slot(&mut h, FaceRegion::Mouth, Expression::Happy);
    let key = &h.state().cutscene().keys[0];
    assert_eq!(key.mouth.stroke.as_ref().unwrap().points.len(), stroke.points.len());
    assert_eq!(key.mouth.dominant(), Expression::Happy);
    // a drag that starts on a panel outside the slots draws nothing
    let keys = h.state().cutscene().keys.clone();
    let slot = h.state().ui.slot_rects[FaceRegion::Mouth.index()].unwrap();
    let below = egui::pos2(slot.center().x, slot.bottom() + 40.0);
    drag(&mut h, below, below + egui::vec2(120.0, 10.0));
    assert_eq!(h.state().cutscene().keys, keys);
    assert!(stroke_in_progress(&h.ctx).is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn exports_write_glb_cues_and_csv_and_the_demo_opens_with_its_lip_sync() {
    let dir = temp_dir("export");
    let mut state = StudioState::new(dir.join("data"));
    assert!(state.open_cutscene(&assets().join("cutscenes/hello.cutscene.ron")));
    state.wait_for_jobs();
    let media = state.media().expect("read");
    assert!(media.mouth.is_some() && media.peaks.is_some());
    assert!((state.duration() - 7.004).abs() < 0.01);
    assert_eq!(state.cutscene().keys.len(), 6);
    for kind in ExportKind::ALL {
        let out = dir.join(format!("out.{}", kind.extension()));
        state.export(kind, &out);
        state.wait_for_jobs();
        assert!(state.errors().next().is_none(), "{kind:?}: {:?}", state.errors().collect::<Vec<_>>());
        let bytes = std::fs::read(&out).unwrap_or_else(|e| panic!("{kind:?}: {e}"));
        match kind {
            ExportKind::Glb => assert_eq!(&bytes[..4], b"glTF"),
            ExportKind::RhubarbTsv => assert!(String::from_utf8(bytes).unwrap().lines().count() > 10),
            ExportKind::RhubarbJson => assert!(String::from_utf8(bytes).unwrap().contains("mouthCues")),
            ExportKind::LiveLinkCsv => assert!(String::from_utf8(bytes).unwrap().starts_with("Timecode,BlendShapeCount")),
        }
    }
    // saving elsewhere keeps the document whole: it opens again as it was
    let copy = dir.join("copy.cutscene.ron");
    assert!(state.save_as(&copy));
    let mut other = StudioState::new(dir.join("data2"));
    assert!(other.open_cutscene(&copy));
    assert_eq!(other.cutscene(), state.cutscene());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_ict_head_opens_with_a_voice_line_and_exports_live_link_face_csv() {
    let Some(data) = data_dir() else { return };
    let dir = temp_dir("ict");
    let mut state = StudioState::new(dir.join("data"));
    state.new_document_for(Some(&data.join(ICT)), None);
    assert!(state.open_audio(&assets().join("audio/kiko_hello.wav")), "{:?}", state.errors().collect::<Vec<_>>());
    state.wait_for_jobs();
    assert!(state.prepared().is_some(), "{:?}", state.errors().collect::<Vec<_>>());
    state.seek(2.0);
    for (region, expression) in [(FaceRegion::LeftEye, Expression::Happy), (FaceRegion::RightEye, Expression::Happy), (FaceRegion::Mouth, Expression::Happy)] {
        state.sketch_stroke(region, bevy_sketch_face::sketch::canonical_stroke(region, expression), (0.0, 0.0));
    }
    let out = dir.join("ict.csv");
    state.export(ExportKind::LiveLinkCsv, &out);
    state.wait_for_jobs();
    assert!(state.errors().next().is_none(), "{:?}", state.errors().collect::<Vec<_>>());
    let csv = std::fs::read_to_string(&out).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let smile = header.iter().position(|h| *h == "MouthSmileLeft").unwrap();
    // at the key (2.0 s = frame 60 at 30 fps) the ICT head smiles
    let row: Vec<&str> = csv.lines().nth(61).unwrap().split(',').collect();
    let value: f32 = row[smile].parse().unwrap();
    assert!(value > 0.5, "MouthSmileLeft {value} at the happy key");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A press and release within one frame at `at` (a quick click at a low frame rate).
fn quick_click(harness: &mut Harness<'_, StudioState>, at: egui::Pos2) {
    let events = &mut harness.input_mut().events;
    events.push(egui::Event::PointerMoved(at));
    events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Primary, pressed: true, modifiers: egui::Modifiers::NONE });
    events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Primary, pressed: false, modifiers: egui::Modifiers::NONE });
    harness.step();
    harness.step();
}

#[test]
fn a_quick_click_on_the_timeline_moves_the_playhead_and_selects_a_key() {
    let dir = temp_dir("click");
    let keys = vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL), CutsceneKey::from_pose(4.0, &FacePose::uniform(Expression::Happy))];
    let doc = kiko_document(&dir, keys);
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    let geometry = timeline_geometry(&h.ctx).expect("the timeline is laid out");
    assert!(h.state().transport.playhead < 0.01);
    // on the waveform, away from any key: the playhead goes there
    quick_click(&mut h, egui::pos2(geometry.x_of(2.5), geometry.wave.center().y));
    assert!((h.state().transport.playhead - 2.5).abs() < 0.02, "playhead {}", h.state().transport.playhead);
    assert_eq!(h.state().selected_time(), None);
    // on a key: it is selected, and nothing moved
    let before = h.state().cutscene().clone();
    quick_click(&mut h, geometry.key_pos(4.0));
    assert_eq!(h.state().selected_time(), Some(4.0));
    assert_eq!(h.state().cutscene(), &before, "a click is not a drag");
    assert_eq!(h.state().undo_label(), None, "nothing to undo after clicks");
    assert!(timeline_gesture(&h.ctx).is_none(), "the click ended its gesture");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_correction_adds_the_stroke_to_a_new_profile_that_then_reads_it_and_undo_takes_it_back() {
    let dir = temp_dir("correct");
    let doc = kiko_document(&dir, Vec::new());
    let data = dir.join("data");
    let mut h = harness(studio_with(&data, &doc));
    assert_eq!(h.state().profiles().active_name(), "default");
    // a smile on the mouth, which the default profile reads as happy; the user meant disgusted
    let stroke = draw_in_slot(&mut h, FaceRegion::Mouth, Expression::Happy);
    assert_eq!(h.state().cutscene().keys[0].mouth.dominant(), Expression::Happy);
    let after_stroke = h.state().cutscene().clone();
    assert!(h.state_mut().correct_slot(FaceRegion::Mouth, Expression::Disgusted));
    h.step();
    let state = h.state();
    assert_eq!(state.profiles().active_name(), "my strokes", "a profile was created for the correction");
    let defaults = SketchProfile::default_profile().templates.len();
    assert_eq!(state.profiles().active().templates.len(), defaults + 1);
    let learned = state.profiles().active().templates.last().unwrap();
    assert_eq!((learned.region, learned.expression), (FaceRegion::Mouth, Expression::Disgusted));
    let file = data.join("profiles/my strokes.sketch.ron");
    assert_eq!(SketchProfile::load(&file).unwrap().templates.len(), defaults + 1, "saved");
    // the profile now reads the same stroke as the correction, and the key shows it
    let read = state.profiles().recognizer().recognize(FaceRegion::Mouth, &stroke).unwrap();
    assert_eq!(read.best(), Expression::Disgusted);
    assert_eq!(state.cutscene().keys[0].mouth.dominant(), Expression::Disgusted);
    assert_eq!(state.undo_label(), Some("correct mouth to disgusted"));
    // one undo: the template, the profile it created and the key's weights are gone
    h.state_mut().undo();
    h.step();
    let state = h.state();
    assert_eq!(state.profiles().active_name(), "default");
    assert!(!file.exists(), "the created profile file is removed");
    assert_eq!(state.cutscene(), &after_stroke);
    let read = state.profiles().recognizer().recognize(FaceRegion::Mouth, &stroke).unwrap();
    assert_eq!(read.best(), Expression::Happy);
    // redo brings them back; a second correction goes into the same profile
    h.state_mut().redo();
    assert_eq!(h.state().profiles().active_name(), "my strokes");
    assert_eq!(SketchProfile::load(&file).unwrap().templates.len(), defaults + 1);
    assert!(h.state_mut().correct_slot(FaceRegion::Mouth, Expression::Disgusted));
    assert_eq!(h.state().profiles().active().templates.len(), defaults + 2);
    assert_eq!(h.state().profiles().names().filter(|n| n.starts_with("my strokes")).count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_demo_opens_from_the_bundled_files_untitled() {
    let dir = temp_dir("demo");
    let data = dir.join("data");
    let mut state = StudioState::new(data.clone());
    assert!(state.open_demo(), "{:?}", state.errors().collect::<Vec<_>>());
    state.wait_for_jobs();
    assert!(state.document_path().is_none(), "untitled: saving asks where, the demo itself is never overwritten");
    assert_eq!(state.cutscene().keys.len(), 6);
    let kiko = data.join("bundled/characters/kiko.glb");
    assert_eq!(Path::new(&state.cutscene().character), kiko.as_path());
    assert_eq!(std::fs::read(&kiko).unwrap().len(), bevy_sketch_face::bundled::file("characters/kiko.glb").unwrap().bytes.len());
    assert!(state.media().is_some_and(|m| m.mouth.is_some()), "the bundled voice line was read and analysed");
    assert!((state.duration() - 7.004).abs() < 0.01);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_gaze_lane_takes_looks_from_its_menu_and_a_3d_click_and_undo_takes_them_back() {
    use bevy_sketch_face::cutscene::Look;
    let dir = temp_dir("gaze");
    let doc = kiko_document(&dir, vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL)]);
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    let geometry = timeline_geometry(&h.ctx).expect("the timeline is laid out");
    assert!(h.state().cutscene().gaze.is_empty());
    // right-click the gaze lane at 2 s, then choose "At the camera"
    let at = egui::pos2(geometry.x_of(2.0), geometry.gaze.center().y);
    h.hover_at(at);
    h.step();
    let events = &mut h.input_mut().events;
    events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Secondary, pressed: true, modifiers: egui::Modifiers::NONE });
    events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Secondary, pressed: false, modifiers: egui::Modifiers::NONE });
    h.step();
    h.step();
    h.get_by_label_contains("At the camera").click();
    h.step();
    h.step();
    let lane = &h.state().cutscene().gaze;
    assert_eq!(lane.keys.len(), 1, "{lane:?}");
    assert!((lane.keys[0].time - 2.0).abs() < 0.02 && lane.keys[0].look == Look::Camera, "{lane:?}");
    assert!(h.state().prepared().unwrap().gaze().is_some(), "the lane is simulated for the preview");
    // what an Alt+click in the 3D view does: a point key at the playhead
    h.state_mut().seek(1.0);
    assert!(h.state_mut().look_at_point([0.3, 0.1, 0.9]));
    let keys = &h.state().cutscene().gaze.keys;
    assert_eq!(keys.len(), 2);
    assert_eq!(keys[0].look, Look::Point([0.3, 0.1, 0.9]));
    assert!(!h.state_mut().look_at_point([f32::NAN, 0.0, 1.0]), "a NaN point is refused");
    // saved with the document, and undone step by step
    assert!(h.state_mut().save());
    assert_eq!(Cutscene::load(&doc).unwrap().gaze, h.state().cutscene().gaze);
    assert!(h.state().undo_label().is_some_and(|l| l.contains("look")), "{:?}", h.state().undo_label());
    h.state_mut().undo();
    h.state_mut().undo();
    assert!(h.state().cutscene().gaze.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The line's script typed in the studio: the analysis runs again with it, the saved cutscene
/// holds it, the lip-sync lane marks the stretch that fell back (non-speech the script names),
/// undo takes it away, and the `.txt` beside the voice line loads.
/// The line's language, beside its script (issue 19): chosen from the languages this build reads
/// scripts in, saved in the cutscene as an undoable edit; a tag it cannot read is refused with a
/// message naming the supported ones.
#[test]
fn the_line_language_is_chosen_beside_the_script_and_saved() {
    let dir = temp_dir("language");
    let mut c = Cutscene::new(assets().join("characters/kiko.glb").to_string_lossy().into_owned());
    c.duration = Some(3.0);
    c.lip_sync = LipSyncSource::None;
    c.keys = vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL)];
    let doc = dir.join("language.cutscene.ron");
    c.save(&doc).unwrap();
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    assert_eq!(h.state().cutscene().language, None);
    // the selector's value is the language shown
    h.get_by_value("English (default)").click();
    h.step();
    h.get_by_label("English (en)").click();
    h.step();
    assert_eq!(h.state().cutscene().language.as_deref(), Some("en"));
    assert!(h.state_mut().save());
    assert_eq!(Cutscene::load(&doc).unwrap().language.as_deref(), Some("en"));
    assert!(!h.state_mut().set_language(Some("nl".into())), "Dutch is not read");
    assert_eq!(h.state().cutscene().language.as_deref(), Some("en"));
    assert!(h.state().messages().iter().any(|m| m.text.contains("supported: en, fr")), "the message names the supported tags");
    h.step();
    h.get_by_value("English (en)").click();
    h.step();
    h.get_by_label("French (fr)").click();
    h.step();
    assert_eq!(h.state().cutscene().language.as_deref(), Some("fr"));
    h.state_mut().undo();
    h.step();
    h.state_mut().undo();
    h.step();
    assert_eq!(h.state().cutscene().language, None);
    drop(h);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_typed_script_reruns_the_analysis_is_saved_and_the_lane_marks_its_fallback() {
    use bevy_sketch_face::lipsync::{FallbackReason, StretchSource};
    use bevy_sketch_face::studio::{describe_stretch, script_strip};
    let dir = temp_dir("script");
    // the voice line copied beside the document, so a script can sit beside it
    let audio = dir.join("line.wav");
    std::fs::copy(assets().join("audio/kiko_hello.wav"), &audio).unwrap();
    let mut c = Cutscene::new(assets().join("characters/kiko.glb").to_string_lossy().into_owned());
    c.audio = Some(audio.to_string_lossy().into_owned());
    c.lip_sync = LipSyncSource::Analyze { calibration: None, cache: None };
    c.keys = vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL)];
    let doc = dir.join("script.cutscene.ron");
    c.save(&doc).unwrap();
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    assert!(h.state().media().unwrap().stretches.is_empty(), "no script, no stretches");
    let script = "Hello! I'm Kiko. [laughs] Draw my eyes and my mouth with three quick strokes, and give me your voice.";
    h.get_by_label_contains("The words spoken").focus();
    h.step();
    h.get_by_label_contains("The words spoken").type_text(script);
    h.step();
    assert_eq!(script_draft(&h.ctx).as_deref(), Some(script), "typing fills the draft");
    assert_eq!(h.state().cutscene().transcript, None, "not applied until asked");
    h.get_by_label("✔ Apply script").click();
    h.step();
    assert_eq!(h.state().cutscene().transcript.as_deref(), Some(script));
    h.state_mut().wait_for_jobs();
    h.step();
    h.step();
    let media = h.state().media().expect("the line was analysed again");
    let summary = media.alignment.clone().expect("the analysis reports its alignment");
    assert!(summary.contains("from the script"), "{summary}");
    let fallback = *media
        .stretches
        .iter()
        .find(|s| s.source == StretchSource::Fallback(FallbackReason::NonSpeech))
        .unwrap_or_else(|| panic!("the laugh falls back: {:?}", media.stretches));
    assert!(media.stretches.iter().any(|s| s.source == StretchSource::Script), "{:?}", media.stretches);
    println!("{summary}; stretches {:?}", media.stretches);
    // hovering the lane's strip over that stretch says why
    let geometry = timeline_geometry(&h.ctx).expect("the timeline is laid out");
    let strip = script_strip(&geometry);
    h.hover_at(egui::pos2(geometry.x_of(0.5 * (fallback.start + fallback.end)), strip.center().y));
    for _ in 0..30 {
        h.step();
    }
    let text = describe_stretch(&fallback);
    assert!(text.contains("fell back") && text.contains("non-speech"), "{text}");
    h.get_by_label(&text);
    // saved with the document; undo takes the script (and its stretches) away
    assert!(h.state_mut().save());
    assert_eq!(Cutscene::load(&doc).unwrap().transcript.as_deref(), Some(script));
    h.state_mut().undo();
    h.state_mut().wait_for_jobs();
    h.step();
    assert_eq!(h.state().cutscene().transcript, None);
    assert!(h.state().media().unwrap().stretches.is_empty());
    // the .txt beside the voice line
    std::fs::write(dir.join("line.txt"), "Hello! I'm Kiko.\n").unwrap();
    h.get_by_label("📄 Load .txt").click();
    h.step();
    assert_eq!(h.state().cutscene().transcript.as_deref(), Some("Hello! I'm Kiko."));
    // a script that cannot be read is refused and stays in the box
    h.get_by_label_contains("The words spoken").focus();
    h.step();
    h.get_by_label_contains("The words spoken").type_text(" [laughs");
    h.step();
    let unreadable = script_draft(&h.ctx).expect("typing fills the draft");
    assert!(unreadable.contains("[laughs"), "{unreadable}");
    h.get_by_label("✔ Apply script").click();
    h.step();
    assert_eq!(h.state().cutscene().transcript.as_deref(), Some("Hello! I'm Kiko."));
    assert!(h.state().errors().any(|e| e.contains("script")), "{:?}", h.state().errors().collect::<Vec<_>>());
    assert_eq!(script_draft(&h.ctx).as_deref(), Some(unreadable.as_str()), "the refused script stays in the box");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One action table (issue 22): the shortcut window lists every row, a row's key runs it, and
/// its menu item (labelled as the state says) runs the same action; plain keys wait while a
/// text field has the keyboard.
#[test]
fn the_action_table_drives_the_keys_the_menus_and_the_shortcut_window() {
    use bevy_sketch_face::studio::{ACTIONS, StudioAction};
    let dir = temp_dir("actions");
    let doc = kiko_document(&dir, vec![CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL), CutsceneKey::from_pose(1.5, &FacePose::NEUTRAL)]);
    let mut h = harness(studio_with(&dir.join("data"), &doc));
    // F1 (the table's Shortcuts row) opens the window, which lists every row once
    h.key_press(egui::Key::F1);
    h.step();
    assert!(h.state().ui.show_shortcuts);
    for entry in &ACTIONS {
        let label = entry.label.trim_end_matches("...");
        assert!(h.query_all_by_label(label).count() >= 1, "the shortcut window lacks {label}");
    }
    h.key_press(egui::Key::F1);
    h.step();
    assert!(!h.state().ui.show_shortcuts);
    // a plain key: L loops; its menu item, labelled by the state, turns it off again
    assert!(!h.state().transport.looping);
    h.key_press(egui::Key::L);
    h.step();
    assert!(h.state().transport.looping);
    h.get_by_label("Playback").click();
    h.step();
    h.step();
    h.get_by_label_contains("Loop: on").click();
    h.step();
    assert!(!h.state().transport.looping);
    // Shift+Right (Next key) is tried before Right (On 0.1 s): the playhead jumps to the key
    h.key_press_modifiers(egui::Modifiers::SHIFT, egui::Key::ArrowRight);
    h.step();
    assert!((h.state().transport.playhead - 1.5).abs() < 1e-9, "{}", h.state().transport.playhead);
    assert_eq!(h.state().selected_time(), Some(1.5));
    // a disabled row (Add key outside pose mode) ignores its key
    assert!(!StudioAction::AddKey.enabled(h.state()));
    let keys = h.state().cutscene().keys.len();
    h.key_press(egui::Key::K);
    h.step();
    assert_eq!(h.state().cutscene().keys.len(), keys);
    // while the script box has the keyboard, L is a letter, not Loop
    h.get_by_label_contains("The words spoken").focus();
    h.step();
    h.key_press(egui::Key::L);
    h.step();
    assert!(!h.state().transport.looping, "a plain key typed into a text field runs nothing");
    std::fs::remove_dir_all(&dir).unwrap();
}
