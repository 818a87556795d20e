use super::*;
use crate::face::FacePose;
use crate::io::RonDocument;

fn arkit_names(spelling: ArkitSpelling) -> Vec<String> {
    presets::ARKIT_52.iter().map(|n| spelling.spell(n)).collect()
}

fn weights(rig: &FaceRig, names: &[String], pose: &FacePose) -> Vec<(String, f32)> {
    let compiled = CompiledRig::compile(rig, names);
    let mut scratch = EvalScratch::default();
    let mut out = Vec::new();
    compiled.evaluate(pose, &mut scratch, &mut out);
    compiled.target_names().iter().cloned().zip(out).collect()
}

fn weight_of(w: &[(String, f32)], name: &str) -> f32 {
    w.iter().find(|(n, _)| n == name).unwrap_or_else(|| panic!("no target {name}")).1
}

#[test]
fn detects_all_three_arkit_spellings() {
    for spelling in ArkitSpelling::ALL {
        let names = arkit_names(spelling);
        let d = Detection::detect(&names);
        assert_eq!(d.expressions, Some(PresetSource::Arkit(spelling)), "{spelling:?}");
        assert_eq!(d.speech, Some(PresetSource::Arkit(spelling)));
        let (_, report) = FaceRig::build(&names, None);
        assert!(report.is_complete(), "{spelling:?}\n{report}");
        assert!(report.has_face_targets());
    }
}

#[test]
fn detects_ict_style_split_targets() {
    // ICT-FaceKit: `_L/_R`, `browInnerUp` and `cheekPuff` split in halves, no tongueOut.
    let mut names: Vec<String> = arkit_names(ArkitSpelling::UnderscoreLR)
        .into_iter()
        .filter(|n| !matches!(n.as_str(), "browInnerUp" | "cheekPuff" | "tongueOut"))
        .collect();
    names.extend(["browInnerUp_L", "browInnerUp_R", "cheekPuff_L", "cheekPuff_R"].map(String::from));
    let (rig, report) = FaceRig::build(&names, None);
    assert_eq!(report.detection.expressions, Some(PresetSource::Arkit(ArkitSpelling::UnderscoreLR)));
    let sad_left = &rig.regions[FaceRegion::LeftEye.index()][Expression::Sad.index()];
    assert!(sad_left.contains_key("browInnerUp_L") && !sad_left.contains_key("browInnerUp_R"));
    let sad_right = &rig.regions[FaceRegion::RightEye.index()][Expression::Sad.index()];
    assert!(sad_right.contains_key("browInnerUp_R") && !sad_right.contains_key("browInnerUp_L"));
    // Every expression is there; only H (which wants the tongue) is partial.
    assert!(report.expressions.iter().flatten().all(|r| *r == Realizable::Fully), "{report}");
    assert!(matches!(report.mouth_shapes[MouthShape::H.index()], Realizable::Partly { .. }));
    assert_eq!(report.missing_targets, vec!["tongueOut".to_string()]);
}

#[test]
fn visemes_drive_speech_when_present() {
    let mut names = arkit_names(ArkitSpelling::Apple);
    names.extend(presets::OCULUS_VISEMES.iter().map(|s| s.to_string()));
    let d = Detection::detect(&names);
    assert_eq!(d.expressions, Some(PresetSource::Arkit(ArkitSpelling::Apple)));
    assert_eq!(d.speech, Some(PresetSource::OculusVisemes));
    let (rig, report) = FaceRig::build(&names, None);
    assert!(rig.mouth_shapes[MouthShape::D.index()].contains_key("viseme_aa"));
    assert!(report.is_complete(), "{report}");

    // Visemes alone: speech, no expressions.
    let only: Vec<String> = presets::OCULUS_VISEMES.iter().map(|s| s.to_string()).collect();
    let d = Detection::detect(&only);
    assert_eq!((d.expressions, d.speech), (None, Some(PresetSource::OculusVisemes)));
    let (_, report) = FaceRig::build(&only, None);
    assert!(report.has_face_targets());
    assert!(report.unused_targets.contains(&"viseme_sil".to_string()));
}

#[test]
fn detects_vroid_and_bare_vrm_names() {
    let vroid: Vec<String> = [
        "Fcl_ALL_Neutral", "Fcl_BRW_Angry", "Fcl_BRW_Joy", "Fcl_BRW_Sorrow", "Fcl_BRW_Surprised",
        "Fcl_EYE_Angry", "Fcl_EYE_Joy_L", "Fcl_EYE_Joy_R", "Fcl_EYE_Sorrow", "Fcl_EYE_Surprised",
        "Fcl_MTH_Angry", "Fcl_MTH_Joy", "Fcl_MTH_Sorrow", "Fcl_MTH_Surprised", "Fcl_MTH_A",
        "Fcl_MTH_I", "Fcl_MTH_U", "Fcl_MTH_E", "Fcl_MTH_O",
    ]
    .map(String::from)
    .to_vec();
    let d = Detection::detect(&vroid);
    assert_eq!((d.expressions, d.speech), (Some(PresetSource::VroidFcl), Some(PresetSource::VroidFcl)));
    let bare: Vec<String> = ["A", "I", "U", "E", "O", "Joy", "Angry", "Sorrow", "Surprised"].map(String::from).to_vec();
    let d = Detection::detect(&bare);
    assert_eq!(d.expressions, Some(PresetSource::VrmBare));
    // Four vowels are not enough to call single letters a VRM rig.
    let d = Detection::detect(&["A", "I", "U", "E"]);
    assert_eq!(d, Detection::default());
}

#[test]
fn generic_names_get_a_no_face_targets_report() {
    let names: Vec<String> = (1..=8).map(|i| format!("Key {i}")).collect();
    let (rig, report) = FaceRig::build(&names, None);
    assert!(!report.has_face_targets());
    assert_eq!(report.unused_targets.len(), 8);
    let text = report.to_string();
    assert!(text.contains("no face targets"), "{text}");
    assert!(text.contains("facerig.ron"), "{text}");
    // Evaluating such a rig moves nothing.
    let w = weights(&rig, &names, &FacePose::uniform(Expression::Happy));
    assert!(w.iter().all(|(_, v)| *v == 0.0));
}

#[test]
fn shared_target_takes_the_largest_region_value() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    // Left eye surprised wants browInnerUp 0.8, right eye sad 0.8, afraid 0.9.
    let w = weights(&rig, &names, &FacePose::mixed(Expression::Surprised, Expression::Afraid, Expression::Neutral));
    assert_eq!(weight_of(&w, "browInnerUp"), 0.9);
    // One eye alone raises the shared brow as far as it asks, not half.
    let w = weights(&rig, &names, &FacePose::mixed(Expression::Surprised, Expression::Neutral, Expression::Neutral));
    assert_eq!(weight_of(&w, "browInnerUp"), 0.8);
    assert_eq!(weight_of(&w, "eyeWideLeft"), 0.65);
    assert_eq!(weight_of(&w, "eyeWideRight"), 0.0);
    // A uniform face equals the expression's full pose: no double counting.
    let w = weights(&rig, &names, &FacePose::uniform(Expression::Surprised));
    assert_eq!(weight_of(&w, "browInnerUp"), 0.8);
    // Within the mouth, speech shapes add to the expression (jawOpen: 0.5 + 0.7, clamped).
    let mut pose = FacePose::uniform(Expression::Surprised);
    pose.set_mouth_shape(MouthShape::D);
    let w = weights(&rig, &names, &pose);
    assert_eq!(weight_of(&w, "jawOpen"), 1.0);
}

#[test]
fn blend_is_the_papers_weighted_sum() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    let mut pose = FacePose::NEUTRAL;
    pose.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 0.5;
    pose.expressions[FaceRegion::Mouth.index()][Expression::Sad.index()] = 0.5;
    let w = weights(&rig, &names, &pose);
    assert!((weight_of(&w, "mouthSmileLeft") - 0.425).abs() < 1e-6);
    assert!((weight_of(&w, "mouthFrownLeft") - 0.375).abs() < 1e-6);
}

#[test]
fn clamping_and_exact_zeros() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    let mut pose = FacePose::NEUTRAL;
    pose.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 7.0; // clamped to 1
    pose.expressions[FaceRegion::Mouth.index()][Expression::Sad.index()] = f32::NAN; // ignored
    pose.expressions[FaceRegion::LeftEye.index()][Expression::Angry.index()] = -3.0; // clamped to 0
    pose.overrides = vec![("eyeBlinkLeft".into(), 1.5), ("jawLeft".into(), -1.0), ("noSuchTarget".into(), 1.0)];
    let w = weights(&rig, &names, &pose);
    assert_eq!(weight_of(&w, "mouthSmileLeft"), 0.85);
    assert_eq!(weight_of(&w, "eyeBlinkLeft"), 1.0);
    for (name, value) in &w {
        assert!((0.0..=1.0).contains(value), "{name} = {value}");
        assert!(!value.is_sign_negative(), "{name} is -0.0");
        if !matches!(name.as_str(), "mouthSmileLeft" | "mouthSmileRight" | "eyeBlinkLeft") {
            assert_eq!(value.to_bits(), 0.0f32.to_bits(), "{name} should be exactly +0.0");
        }
    }
    let neutral = weights(&rig, &names, &FacePose::NEUTRAL);
    assert!(neutral.iter().all(|(_, v)| v.to_bits() == 0));
}

#[test]
fn nonzero_neutral_is_the_origin_of_the_blend() {
    let names: Vec<String> = ["Smile", "Close"].map(String::from).to_vec();
    let file = FaceRigFile {
        version: RIG_FILE_VERSION,
        base: RigBase::Empty,
        mouth: [
            (Expression::Neutral, TargetPose::from([("Close".to_string(), 0.2)])),
            (Expression::Happy, TargetPose::from([("Smile".to_string(), 1.0)])),
            (Expression::Surprised, TargetPose::from([("Close".to_string(), 0.0)])),
        ]
        .into(),
        ..Default::default()
    };
    let (rig, report) = FaceRig::build(&names, Some(&file));
    assert!(report.has_face_targets());
    let w = weights(&rig, &names, &FacePose::NEUTRAL);
    assert_eq!(weight_of(&w, "Close"), 0.2);
    // Happy does not name Close: it keeps the neutral 0.2.
    let w = weights(&rig, &names, &FacePose::uniform(Expression::Happy));
    assert_eq!((weight_of(&w, "Smile"), weight_of(&w, "Close")), (1.0, 0.2));
    // Surprised sets it to 0: N + 1 * (0 - N) = 0.
    let w = weights(&rig, &names, &FacePose::uniform(Expression::Surprised));
    assert_eq!(weight_of(&w, "Close"), 0.0);
}

#[test]
fn rig_file_round_trips_and_overrides_a_preset() {
    let file = FaceRigFile {
        version: RIG_FILE_VERSION,
        name: Some("test".into()),
        base: RigBase::Detect,
        left_eye: [(Expression::Happy, TargetPose::from([("eyeSquintLeft".to_string(), 1.0)]))].into(),
        mouth_shapes: [(MouthShape::D, TargetPose::from([("jawOpen".to_string(), 1.0)]))].into(),
        ..Default::default()
    };
    let text = file.to_ron().unwrap();
    let back = FaceRigFile::from_ron(&text, std::path::Path::new("-")).unwrap();
    assert_eq!(back, file);

    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, report) = FaceRig::build(&names, Some(&back));
    assert!(report.from_rig_file);
    assert_eq!(
        rig.regions[FaceRegion::LeftEye.index()][Expression::Happy.index()],
        TargetPose::from([("eyeSquintLeft".to_string(), 1.0)])
    );
    // Untouched entries keep the preset.
    assert!(rig.regions[FaceRegion::RightEye.index()][Expression::Happy.index()].contains_key("cheekSquintRight"));
    assert_eq!(rig.mouth_shapes[MouthShape::D.index()].len(), 1);

    // Atomic save and load from disk.
    let dir = std::env::temp_dir().join(format!("bsf_rig_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("x.facerig.ron");
    back.save(&path).unwrap();
    assert_eq!(FaceRigFile::load(&path).unwrap(), file);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn explicit_rig_file_maps_generic_targets() {
    let text = r#"(
        version: 1,
        base: Empty,
        left_eye: { Happy: { "Key 1": 1.0 } },
        right_eye: { Happy: { "Key 2": 1.0 } },
        mouth: { Happy: { "Key 3": 0.5 } },
        mouth_shapes: { D: { "Key 4": 1.0 } },
    )"#;
    let file = FaceRigFile::from_ron(text, std::path::Path::new("-")).unwrap();
    let names: Vec<String> = (1..=8).map(|i| format!("Key {i}")).collect();
    let (rig, report) = FaceRig::build(&names, Some(&file));
    assert!(report.has_face_targets(), "{report}");
    let mut pose = FacePose::mixed(Expression::Happy, Expression::Neutral, Expression::Happy);
    pose.set_mouth_shape(MouthShape::D);
    let w = weights(&rig, &names, &pose);
    assert_eq!(
        w.iter().map(|(_, v)| *v).collect::<Vec<_>>(),
        vec![1.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0]
    );
}

#[test]
fn corrupt_and_foreign_rig_files_get_clear_errors() {
    assert!(matches!(FaceRigFile::from_ron("(version: 1, left_eye: {", std::path::Path::new("-")), Err(RigFileError::Parse(_))));
    assert!(matches!(FaceRigFile::from_ron("\u{0}\u{1}garbage", std::path::Path::new("-")), Err(RigFileError::Parse(_))));
    // Another kind of RON file.
    let err = FaceRigFile::from_ron("(version: 1, strokes: [])", std::path::Path::new("-")).unwrap_err();
    assert!(err.to_string().contains("not a valid face rig"), "{err}");
    let err = FaceRigFile::from_ron("(version: 9)", std::path::Path::new("-")).unwrap_err();
    assert!(matches!(err, RigFileError::Version { found: 9, supported: 1 }), "{err}");
    let err = FaceRigFile::from_ron(r#"(version: 1, mouth: { Happy: { "x": 2.0 } })"#, std::path::Path::new("-")).unwrap_err();
    assert!(err.to_string().contains("mouth.happy"), "{err}");
    let err = FaceRigFile::from_ron(r#"(version: 1, mouth_shapes: { A: { "x": NaN } })"#, std::path::Path::new("-")).unwrap_err();
    assert!(matches!(err, RigFileError::Weight { .. }), "{err}");
    let missing = std::env::temp_dir().join("bsf_no_such_dir/none.facerig.ron");
    assert!(matches!(FaceRigFile::load(missing), Err(RigFileError::Io { .. })));
}

#[test]
fn jaw_channel_opens_the_jaw_once_with_the_shapes() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, report) = FaceRig::build(&names, None);
    assert_eq!(report.jaw, Realizable::Fully);
    assert_eq!(report.blink, [Realizable::Fully, Realizable::Fully]);
    let mut pose = FacePose::NEUTRAL;
    pose.jaw = 1.0;
    let w = weights(&rig, &names, &pose);
    assert!((weight_of(&w, "jawOpen") - 0.7).abs() < 1e-6);
    // Shape D opens jawOpen to 0.7 itself: a half-open jaw channel adds nothing (the larger wins).
    pose.jaw = 0.5;
    pose.set_mouth_shape(MouthShape::D);
    let w = weights(&rig, &names, &pose);
    assert!((weight_of(&w, "jawOpen") - 0.7).abs() < 1e-6);
    // A closed shape (A) with an open jaw channel: the channel opens the jaw, the lips still press.
    pose.set_mouth_shape(MouthShape::A);
    pose.jaw = 0.4;
    let w = weights(&rig, &names, &pose);
    assert!((weight_of(&w, "jawOpen") - 0.28).abs() < 1e-6);
    assert!((weight_of(&w, "mouthPressLeft") - 0.35).abs() < 1e-6);
}

#[test]
fn speech_strength_takes_the_jaw_and_lips_and_leaves_the_corners() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    // A surprised (jawOpen 0.5, funnel 0.15) and happy (smile 0.85) mouth, nothing spoken.
    let mut pose = FacePose::NEUTRAL;
    pose.expressions[FaceRegion::Mouth.index()][Expression::Surprised.index()] = 1.0;
    pose.expressions[FaceRegion::Mouth.index()][Expression::Happy.index()] = 1.0;
    pose.expressions[FaceRegion::LeftEye.index()][Expression::Surprised.index()] = 1.0;
    for (strength, jaw_open, funnel) in [(0.0, 0.5, 0.15), (0.5, 0.25, 0.075), (1.0, 0.0, 0.0)] {
        pose.speech = strength;
        let w = weights(&rig, &names, &pose);
        assert!((weight_of(&w, "jawOpen") - jaw_open).abs() < 1e-6, "s = {strength}");
        assert!((weight_of(&w, "mouthFunnel") - funnel).abs() < 1e-6, "s = {strength}");
        // lip corners and brows stay whatever the strength
        assert!((weight_of(&w, "mouthSmileLeft") - 0.85).abs() < 1e-6, "s = {strength}");
        assert!((weight_of(&w, "browOuterUpLeft") - 0.85).abs() < 1e-6, "s = {strength}");
    }
    // Fully spoken, shape F (pucker 0.9, funnel 0.3, jaw 0.1): speech alone on the lips and jaw.
    pose.speech = 1.0;
    pose.set_mouth_shape(MouthShape::F);
    let w = weights(&rig, &names, &pose);
    assert!((weight_of(&w, "jawOpen") - 0.1).abs() < 1e-6);
    assert!((weight_of(&w, "mouthFunnel") - 0.3).abs() < 1e-6);
    assert!((weight_of(&w, "mouthPucker") - 0.9).abs() < 1e-6);
    assert!((weight_of(&w, "mouthSmileLeft") - 0.85).abs() < 1e-6);
}

#[test]
fn a_blink_closes_each_eye_unless_the_expression_already_does() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    let mut pose = FacePose::mixed(Expression::Happy, Expression::Happy, Expression::Neutral);
    pose.blink = [1.0, 0.25];
    let w = weights(&rig, &names, &pose);
    assert_eq!(weight_of(&w, "eyeBlinkLeft"), 1.0);
    assert_eq!(weight_of(&w, "eyeBlinkRight"), 0.25);
    // the expression's own narrowing is untouched by the blink
    assert!((weight_of(&w, "eyeSquintLeft") - 0.35).abs() < 1e-6);
    // A rig whose happy eye half closes the lid: the larger of the two wins.
    let file = FaceRigFile {
        version: RIG_FILE_VERSION,
        left_eye: [(Expression::Happy, TargetPose::from([("eyeBlinkLeft".to_string(), 0.6)]))].into(),
        ..Default::default()
    };
    let (rig, _) = FaceRig::build(&names, Some(&file));
    for (blink, expected) in [(0.0, 0.6), (0.3, 0.6), (0.9, 0.9)] {
        pose.blink = [blink, 0.0];
        let w = weights(&rig, &names, &pose);
        assert!((weight_of(&w, "eyeBlinkLeft") - expected).abs() < 1e-6, "blink {blink}");
    }
}

#[test]
fn channels_resolve_for_every_preset_and_rig_files() {
    // ICT-style spelling
    let names = arkit_names(ArkitSpelling::UnderscoreLR);
    let (rig, _) = FaceRig::build(&names, None);
    assert!(rig.jaw.contains_key("jawOpen"));
    assert!(rig.blink[0].contains_key("eyeBlink_L") && rig.blink[1].contains_key("eyeBlink_R"));
    // Visemes drive the jaw; ARKit still gives the eyelids.
    let mut both = arkit_names(ArkitSpelling::Apple);
    both.extend(presets::OCULUS_VISEMES.iter().map(|s| s.to_string()));
    let (rig, _) = FaceRig::build(&both, None);
    assert!(rig.jaw.contains_key("viseme_aa"));
    assert!(rig.blink[0].contains_key("eyeBlinkLeft"));
    // Bare VRM: sided blinks when present, else the one `Blink`.
    let vrm: Vec<String> = ["A", "I", "U", "E", "O", "Joy", "Blink"].map(String::from).to_vec();
    let (rig, report) = FaceRig::build(&vrm, None);
    assert!(rig.blink[0].contains_key("Blink") && rig.blink[1].contains_key("Blink"));
    assert_eq!(report.blink, [Realizable::Fully, Realizable::Fully]);
    let mut pose = FacePose::NEUTRAL;
    pose.blink = [0.0, 0.7];
    assert!((weight_of(&weights(&rig, &vrm, &pose), "Blink") - 0.7).abs() < 1e-6);
    // Visemes alone: a jaw, no eyelids.
    let visemes: Vec<String> = presets::OCULUS_VISEMES.iter().map(|s| s.to_string()).collect();
    let (_, report) = FaceRig::build(&visemes, None);
    assert_eq!(report.jaw, Realizable::Fully);
    assert_eq!(report.blink, [Realizable::Not, Realizable::Not]);
    // A rig file names them for generic targets, and the report shows them.
    let text = r#"(version: 1, base: Empty, mouth_shapes: { D: { "Open": 1.0 } }, jaw: Some({ "Open": 0.9 }),
        blink_left: Some({ "LidL": 1.0 }), blink_right: Some({ "LidR": 1.0 }))"#;
    let file = FaceRigFile::from_ron(text, std::path::Path::new("-")).unwrap();
    let generic: Vec<String> = ["Open", "LidL", "LidR"].map(String::from).to_vec();
    let (rig, report) = FaceRig::build(&generic, Some(&file));
    assert_eq!(report.jaw, Realizable::Fully);
    assert!(report.to_string().contains("jaw=full blink_left=full blink_right=full"), "{report}");
    let mut pose = FacePose::NEUTRAL;
    pose.jaw = 1.0;
    pose.blink = [1.0, 0.0];
    let w = weights(&rig, &generic, &pose);
    assert_eq!(w.iter().map(|(_, v)| *v).collect::<Vec<_>>(), vec![0.9, 1.0, 0.0]);
    assert!(FaceRigFile::from_ron(r#"(version: 1, jaw: Some({ "x": 3.0 }))"#, std::path::Path::new("-")).is_err());
}

#[test]
fn override_names_are_resolved_once_and_follow_changes() {
    let names = arkit_names(ArkitSpelling::Apple);
    let (rig, _) = FaceRig::build(&names, None);
    let compiled = CompiledRig::compile(&rig, &names);
    let mut scratch = EvalScratch::default();
    let mut out = Vec::new();
    let index = |n: &str| compiled.target_index(n).unwrap();
    let mut pose = FacePose::NEUTRAL;
    pose.set_override("jawLeft", 0.5);
    pose.set_override("tongueOut", 0.25);
    compiled.evaluate(&pose, &mut scratch, &mut out);
    assert_eq!((out[index("jawLeft")], out[index("tongueOut")]), (0.5, 0.25));
    // A changed name in the same slot resolves anew; a dropped override stops applying.
    pose.overrides[0].0 = "jawRight".into();
    pose.overrides.truncate(1);
    compiled.evaluate(&pose, &mut scratch, &mut out);
    assert_eq!((out[index("jawLeft")], out[index("jawRight")], out[index("tongueOut")]), (0.0, 0.5, 0.0));
    pose.set_override("jawRight", 0.75);
    compiled.evaluate(&pose, &mut scratch, &mut out);
    assert_eq!(out[index("jawRight")], 0.75);
}

#[test]
fn one_scratch_serves_rigs_of_different_target_orders() {
    // A thread's scratch evaluates characters of different rigs in turn: an override name
    // resolved on one must not land on the other's index of it.
    let names = arkit_names(ArkitSpelling::Apple);
    let reversed: Vec<String> = names.iter().rev().cloned().collect();
    let (rig, _) = FaceRig::build(&names, None);
    let (first, second) = (CompiledRig::compile(&rig, &names), CompiledRig::compile(&rig, &reversed));
    let mut pose = FacePose::NEUTRAL;
    pose.set_override("jawLeft", 0.5);
    let mut scratch = EvalScratch::default();
    let mut out = Vec::new();
    for _ in 0..2 {
        first.evaluate(&pose, &mut scratch, &mut out);
        assert_eq!(out[first.target_index("jawLeft").unwrap()], 0.5);
        second.evaluate(&pose, &mut scratch, &mut out);
        assert_eq!(out[second.target_index("jawLeft").unwrap()], 0.5);
        assert_eq!(out.iter().filter(|&&w| w == 0.5).count(), 1);
    }
}

/// The combination rules of the module docs, target by target and name by name (slow and
/// plain): the reference the compiled form must match bit for bit.
fn reference_weights(rig: &FaceRig, names: &[String], pose: &FacePose) -> Vec<f32> {
    let clamp = |v: f32| if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) + 0.0 };
    let sanitize = |w: f32| if w.is_finite() { w.clamp(0.0, 1.0) } else { 0.0 };
    let mut distinct: Vec<&String> = Vec::new();
    for name in names {
        if !distinct.contains(&name) {
            distinct.push(name);
        }
    }
    let mut best: Vec<Option<f32>> = vec![None; distinct.len()];
    for region in FaceRegion::ALL {
        let r = region.index();
        let poses = &rig.regions[r];
        let neutral = &poses[Expression::Neutral.index()];
        let speech_poses: Vec<&TargetPose> = match region {
            FaceRegion::Mouth => rig.mouth_shapes.iter().chain(std::iter::once(&rig.jaw)).collect(),
            _ => Vec::new(),
        };
        let blink_pose = match region {
            FaceRegion::LeftEye => Some(&rig.blink[0]),
            FaceRegion::RightEye => Some(&rig.blink[1]),
            FaceRegion::Mouth => None,
        };
        for (i, name) in distinct.iter().enumerate() {
            let name = name.as_str();
            let touched = poses.iter().chain(speech_poses.iter().copied()).chain(blink_pose).any(|p| p.contains_key(name));
            if !touched {
                continue;
            }
            let n = neutral.get(name).copied().unwrap_or(0.0);
            let delta = |p: &TargetPose| p.get(name).map_or(0.0, |w| w - n);
            let add = |v: &mut f32, p: &TargetPose, w: f32| {
                let (w, d) = (sanitize(w), delta(p));
                if w != 0.0 && d != 0.0 {
                    *v += w * d;
                }
            };
            let mut v = n;
            for e in 1..Expression::COUNT {
                add(&mut v, &poses[e], pose.expressions[r][e]);
            }
            match region {
                FaceRegion::Mouth if sanitize(pose.speech) == 0.0 && sanitize(pose.jaw) == 0.0 => {
                    for s in 0..MouthShape::COUNT {
                        add(&mut v, &rig.mouth_shapes[s], pose.mouth_shapes[s]);
                    }
                }
                FaceRegion::Mouth => {
                    let mut speech = 0.0;
                    for s in 0..MouthShape::COUNT {
                        add(&mut speech, &rig.mouth_shapes[s], pose.mouth_shapes[s]);
                    }
                    let (jaw, d) = (sanitize(pose.jaw), delta(&rig.jaw));
                    if jaw > 0.0 && d != 0.0 {
                        speech = f32::max(speech, jaw * d);
                    }
                    let y = if speech_poses.iter().any(|p| p.contains_key(name)) { 1.0 } else { 0.0 };
                    v = n + (1.0 - sanitize(pose.speech) * y) * (v - n) + speech;
                }
                FaceRegion::LeftEye | FaceRegion::RightEye => {
                    let (blink, d) = (sanitize(pose.blink[r]), blink_pose.map_or(0.0, delta));
                    if blink > 0.0 && d != 0.0 {
                        v = v.max(n + blink * d);
                    }
                }
            }
            best[i] = Some(best[i].map_or(v, |b| b.max(v)));
        }
    }
    let mut out: Vec<f32> = best.iter().map(|b| b.map_or(0.0, clamp)).collect();
    for (name, weight) in &pose.overrides {
        if let Some(i) = distinct.iter().position(|n| *n == name) {
            out[i] = clamp(*weight);
        }
    }
    out
}

#[test]
fn compiled_evaluation_matches_the_plain_rules_bit_for_bit() {
    use crate::rng::SplitMix64;
    // Rigs with shared targets (the brows of both eyes, a cheek shared by eye and mouth), split
    // targets, visemes for speech, a nonzero neutral, and a node listing a target twice.
    let apple = arkit_names(ArkitSpelling::Apple);
    let mut ict: Vec<String> = arkit_names(ArkitSpelling::UnderscoreLR)
        .into_iter()
        .filter(|n| !matches!(n.as_str(), "browInnerUp" | "cheekPuff" | "tongueOut"))
        .collect();
    ict.extend(["browInnerUp_L", "browInnerUp_R", "cheekPuff_L", "cheekPuff_R"].map(String::from));
    let mut visemes = apple.clone();
    visemes.extend(presets::OCULUS_VISEMES.iter().map(|n| n.to_string()));
    visemes.push("jawOpen".to_string());
    let mut rigs: Vec<(FaceRig, Vec<String>)> = Vec::new();
    for names in [apple.clone(), ict, visemes] {
        let (rig, _) = FaceRig::build(&names, None);
        rigs.push((rig, names));
    }
    let (mut shared, _) = FaceRig::build(&apple, None);
    shared.regions[FaceRegion::LeftEye.index()][Expression::Happy.index()].insert("cheekSquintLeft".into(), 0.6);
    shared.regions[FaceRegion::Mouth.index()][Expression::Neutral.index()].insert("cheekSquintLeft".into(), 0.1);
    shared.regions[FaceRegion::Mouth.index()][Expression::Neutral.index()].insert("mouthClose".into(), 0.2);
    shared.regions[FaceRegion::RightEye.index()][Expression::Sad.index()].insert("mouthFrownRight".into(), 0.3);
    shared.blink[1].insert("cheekSquintRight".into(), 0.5);
    rigs.push((shared, apple));

    let mut rng = SplitMix64::new(23);
    let weight = |rng: &mut SplitMix64| match rng.next_u64() % 16 {
        0..=5 => 0.0,
        6 => 1.0,
        7 => f32::NAN,
        8 => -0.4,
        9 => 1.7,
        10 => f32::INFINITY,
        _ => rng.uniform(),
    };
    let mut scratch = EvalScratch::default();
    let mut out = Vec::new();
    let mut checked = 0;
    for (rig, names) in &rigs {
        let compiled = CompiledRig::compile(rig, names);
        for _ in 0..2_000 {
            let mut pose = FacePose::NEUTRAL;
            for region in pose.expressions.iter_mut() {
                for w in region.iter_mut() {
                    *w = weight(&mut rng);
                }
            }
            for w in pose.mouth_shapes.iter_mut() {
                *w = weight(&mut rng);
            }
            (pose.jaw, pose.speech, pose.blink) = (weight(&mut rng), weight(&mut rng), [weight(&mut rng), weight(&mut rng)]);
            if rng.next_u64().is_multiple_of(4) {
                let name = &names[(rng.next_u64() % names.len() as u64) as usize];
                pose.set_override(name, weight(&mut rng));
            }
            compiled.evaluate(&pose, &mut scratch, &mut out);
            let expected = reference_weights(rig, names, &pose);
            let bits = |w: &[f32]| w.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&out), bits(&expected), "pose {pose:?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 8_000);
}
