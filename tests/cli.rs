//! The `sketch-face` binary (the `cli` feature) run as a user would, on the shared data
//! (`$SKETCH_FACE_DATA`: the ICT head, MorphStressTest, the speech WAVs, the Live Link Face
//! takes) and the committed voice fixtures: output files exist and parse, equal the library's
//! results, `--json` parses, exit codes are the documented ones.
//!
//! Without `SKETCH_FACE_DATA` every test prints "skipped: SKETCH_FACE_DATA not set" and returns;
//! with it set, a missing file is a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use bevy_sketch_face::timeline::TransitionLibrary;
use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::lipsync::parse_phones;
use bevy_sketch_face::lipsync::{CueTrack, LipSync, ModelParams, SpeakerCalibration};
use serde_json::Value;

fn data() -> Option<PathBuf> {
    match std::env::var_os("SKETCH_FACE_DATA") {
        Some(root) => {
            let root = PathBuf::from(root);
            assert!(root.join("characters").is_dir(), "SKETCH_FACE_DATA is set but {} is missing", root.join("characters").display());
            // Absolute: the tests write documents elsewhere that name these files (CI passes a
            // relative path).
            Some(root.canonicalize().unwrap_or_else(|e| panic!("SKETCH_FACE_DATA={} is unreadable: {e}", root.display())))
        }
        None => {
            println!("skipped: SKETCH_FACE_DATA not set");
            None
        }
    }
}

fn sketch_face(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sketch-face")).args(args).output().expect("the binary runs")
}

fn code(output: &Output) -> i32 {
    output.status.code().expect("exited")
}

fn json(output: &Output) -> Value {
    serde_json::from_slice(&output.stdout)
        .unwrap_or_else(|e| panic!("--json output does not parse ({e}): {}", String::from_utf8_lossy(&output.stdout)))
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sketch_face_cli_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/voice").join(name)
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn usage_errors_exit_2_and_help_documents_the_exit_codes() {
    let out = sketch_face(&["lipsync"]);
    assert_eq!(code(&out), 2, "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(code(&sketch_face(&["no-such-command"])), 2);
    assert_eq!(code(&sketch_face(&["lipsync", "x.wav", "--format", "mp4"])), 2);
    assert_eq!(code(&sketch_face(&["lipsync", "x.wav", "--jobs", "0"])), 2);
    let help = sketch_face(&["--help"]);
    assert_eq!(code(&help), 0);
    let text = String::from_utf8_lossy(&help.stdout);
    for needle in ["Exit codes:", "0  everything succeeded", "2  usage error", "inspect", "lipsync", "transitions", "decompress"] {
        assert!(text.contains(needle), "--help lacks {needle:?}:\n{text}");
    }
    let help = String::from_utf8_lossy(&sketch_face(&["lipsync", "--help"]).stdout).to_string();
    assert!(help.contains("start,end,shape") && help.contains("1  some inputs failed"), "{help}");
}

#[test]
fn inspect_reports_the_ict_head_and_the_morph_test_model() {
    let Some(data) = data() else { return };
    let ict = data.join("characters/ict_face/ict_face_arkit53.glb");
    let out = sketch_face(&["inspect", s(&ict)]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("mesh 0 \"ICTFace\": 53 targets") && text.contains("ARKit-52"), "{text}");
    assert!(text.contains("missing targets: tongueOut"), "{text}");
    let doc = json(&sketch_face(&["inspect", s(&ict), "--json"]));
    assert_eq!(doc["loadable"], true);
    assert_eq!(doc["report"]["target_count"], 53);
    assert_eq!(doc["meshes"][0]["targets"].as_array().unwrap().len(), 53);

    let morph = data.join("characters/morph_stress_test/MorphStressTest.gltf");
    let rig = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/rigs/morph_stress_test.facerig.ron");
    let doc = json(&sketch_face(&["inspect", s(&morph), "--rig", s(&rig), "--json"]));
    assert_eq!(doc["meshes"][0]["targets"][0], "Key 1");
    assert_eq!(doc["report"]["from_rig_file"], true);
    let out = sketch_face(&["inspect", s(&morph)]);
    assert_eq!(code(&out), 0);
    assert!(String::from_utf8_lossy(&out.stdout).contains("8 targets"));
    // the joints the gaze turns: the ICT head has none, the robot its head and neck
    assert_eq!(doc_gaze_joints(&json(&sketch_face(&["inspect", s(&ict), "--json"]))), Vec::<String>::new());
    assert!(text.contains("gaze joints none"), "{text}");
    let robot = data.join("characters/robot_expressive/RobotExpressive.glb");
    let doc = json(&sketch_face(&["inspect", s(&robot), "--json"]));
    assert_eq!(doc_gaze_joints(&doc), ["Head Head", "Neck Neck"]);
    // a file that is no glTF
    let out = sketch_face(&["inspect", s(&fixture("line.wav")), "--json"]);
    assert_eq!(code(&out), 1);
    assert!(json(&out)["error"].as_str().unwrap().contains("not a glTF"));
}

/// `role node` of each gaze joint `inspect --json` lists.
fn doc_gaze_joints(doc: &Value) -> Vec<String> {
    doc["gaze_joints"].as_array().unwrap().iter().map(|j| format!("{} {}", j["role"].as_str().unwrap(), j["node"].as_str().unwrap())).collect()
}

/// MorphStressTest as an exporter that sets `KHR_mesh_quantization` required writes it (here
/// with float data, so only the extension lists change): Bevy refuses it, `inspect` says so and
/// prints the command that fixes it, which works.
#[test]
fn inspect_names_the_decompress_command_and_decompress_fixes_the_file() {
    let Some(data) = data() else { return };
    let dir = temp_dir("decompress");
    let text = std::fs::read_to_string(data.join("characters/morph_stress_test/MorphStressTest.gltf")).unwrap();
    let mut root: Value = serde_json::from_str(&text).unwrap();
    root["extensionsUsed"] = serde_json::json!(["KHR_mesh_quantization"]);
    root["extensionsRequired"] = serde_json::json!(["KHR_mesh_quantization"]);
    let input = dir.join("quantized.gltf");
    std::fs::write(&input, serde_json::to_vec(&root).unwrap()).unwrap();
    let out = sketch_face(&["inspect", s(&input)]);
    assert_eq!(code(&out), 1, "not loadable as it is");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let fixed = dir.join("quantized.decompressed.glb");
    let command = format!("sketch-face decompress {} {}", s(&input), s(&fixed));
    assert!(stderr.contains(&command), "the fix is printed exactly: {stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("8 targets"), "the targets are still reported");
    let doc = json(&sketch_face(&["inspect", s(&input), "--json"]));
    assert_eq!(doc["loadable"], false);
    assert_eq!(doc["requires"], "KHR_mesh_quantization");
    assert_eq!(doc["fix"], command.as_str());

    let out = sketch_face(&["decompress", s(&input), s(&fixed), "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let report = json(&out);
    assert_eq!(report["report"]["removed_extensions"][0], "KHR_mesh_quantization");
    assert!(fixed.is_file());
    assert!(std::fs::read(&fixed).unwrap().starts_with(b"glTF"));
    assert_eq!(code(&sketch_face(&["inspect", s(&fixed)])), 0, "the decompressed file is loadable");
    let out = sketch_face(&["decompress", s(&fixture("line.ogg")), s(&dir.join("x.glb"))]);
    assert_eq!(code(&out), 1);
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a glTF"));
    assert!(!dir.join("x.glb").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A folder of voice lines (the shared real and synthetic speech, the fixtures in every format,
/// one broken WAV): the broken file is reported, the others are written and equal the library's
/// cues, the exit code is 1, and the JSON summary counts them.
#[test]
fn lipsync_batch_reports_a_broken_file_and_finishes_the_rest() {
    let Some(data) = data() else { return };
    let dir = temp_dir("batch");
    let input = dir.join("lines");
    std::fs::create_dir_all(input.join("nested/deeper")).unwrap();
    let speech = data.join("speech");
    for (from, to) in [
        (speech.join("praatio/bobby.wav"), input.join("bobby.wav")),
        (speech.join("praatio/mary.wav"), input.join("nested/mary.wav")),
        (speech.join("arctic/arctic_a0009.wav"), input.join("arctic_a0009.wav")),
        (speech.join("espeak/s1.wav"), input.join("nested/s1.wav")),
        (fixture("line.ogg"), input.join("line.ogg")),
        (fixture("line.flac"), input.join("nested/deeper/line.flac")),
        (fixture("line.mp3"), input.join("nested/line.mp3")),
    ] {
        std::fs::copy(&from, &to).unwrap_or_else(|e| panic!("{}: {e}", from.display()));
    }
    let mut broken = std::fs::read(speech.join("espeak/s2.wav")).unwrap();
    broken.truncate(broken.len() / 2);
    std::fs::write(input.join("broken.wav"), broken).unwrap();
    std::fs::write(input.join("notes.txt"), "not audio, not picked").unwrap();
    let out_dir = dir.join("cues");
    let out = sketch_face(&["lipsync", s(&input), "--out", s(&out_dir), "--jobs", "2", "--json"]);
    assert_eq!(code(&out), 1, "one input failed: {}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("broken.wav"), "the failure is reported on stderr");
    let doc = json(&out);
    assert_eq!(doc["summary"]["files"], 8);
    assert_eq!(doc["summary"]["failed"], 1);
    assert!(doc["summary"]["real_time_factor"].as_f64().unwrap() > 1.0);
    let line = LipSync::new();
    let mut written = 0;
    for entry in doc["files"].as_array().unwrap() {
        let source = PathBuf::from(entry["input"].as_str().unwrap());
        if source.ends_with("broken.wav") {
            assert!(entry["error"].as_str().unwrap().contains("truncated"), "{entry}");
            assert!(entry["output"].is_null());
            continue;
        }
        assert!(entry["error"].is_null(), "{entry}");
        let output = PathBuf::from(entry["output"].as_str().unwrap());
        let relative = source.strip_prefix(&input).unwrap();
        assert_eq!(output, out_dir.join(relative).with_extension("tsv"), "named after the input, folders kept");
        let text = std::fs::read_to_string(&output).unwrap();
        let expected = line.cues(&source, 30.0).unwrap().output;
        assert_eq!(text, expected.to_tsv(), "{}: the library's cues", source.display());
        assert!(CueTrack::load(&output).is_ok());
        written += 1;
    }
    assert_eq!(written, 7);
    assert!(!out_dir.join("notes.tsv").exists());
    // Text mode prints the summary line.
    let out = sketch_face(&["lipsync", s(&input.join("bobby.wav")), s(&input.join("nested/deeper/line.flac")), "--out", s(&dir.join("two"))]);
    assert_eq!(code(&out), 0);
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("2 files (0 failed)") && summary.contains("x real time") && summary.contains("files/s"), "{summary}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Every output format parses back to the library's cues; --fps and --calibration reach the
/// analysis; two inputs that would write one file are both kept.
#[test]
fn lipsync_formats_fps_and_calibration() {
    let Some(data) = data() else { return };
    let dir = temp_dir("formats");
    let wav = data.join("speech/praatio/bobby.wav");
    let model = ModelParams::builtin();
    let expected = LipSync::new().cues(&wav, 30.0).unwrap().output;
    for format in ["tsv", "json", "xml", "csv"] {
        let out = sketch_face(&["lipsync", s(&wav), "--out", s(&dir), "--format", format, "--quiet"]);
        assert_eq!(code(&out), 0, "{format}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(out.stdout.is_empty(), "--quiet prints nothing");
        let path = dir.join(format!("bobby.{format}"));
        let text = std::fs::read_to_string(&path).unwrap();
        let sound = wav.display().to_string();
        match format {
            "tsv" => assert_eq!(text, expected.to_tsv()),
            "json" => assert_eq!(text, expected.to_json(&sound)),
            "xml" => assert_eq!(text, expected.to_xml(&sound)),
            _ => assert_eq!(text, expected.to_csv()),
        }
        let parsed = match format {
            "tsv" => CueTrack::from_tsv(&text).unwrap(),
            "json" => CueTrack::from_json(&text).unwrap(),
            "xml" => CueTrack::from_xml(&text).unwrap(),
            _ => {
                let mut lines = text.lines();
                assert_eq!(lines.next(), Some("start,end,shape"));
                let cues = lines
                    .map(|l| {
                        let f: Vec<&str> = l.split(',').collect();
                        assert_eq!(f.len(), 3, "{l}");
                        let end: f64 = f[1].parse().unwrap();
                        (format!("{}\t{}", f[0], f[2]), end)
                    })
                    .collect::<Vec<_>>();
                let last_end = cues.last().unwrap().1;
                let tsv: String = cues.iter().map(|(line, _)| format!("{line}\n")).collect::<String>() + &format!("{last_end:.2}\tX\n");
                CueTrack::from_tsv(&tsv).unwrap()
            }
        };
        // What each format reads back is the cues at two decimals (TSV adds an X line at the
        // end of the audio, which reads back as one more cue).
        let n = expected.cues.len();
        assert!(
            parsed.cues.len() == n || (parsed.cues.len() == n + 1 && parsed.cues[n].shape.letter() == 'X'),
            "{format}: {} cues for {n}",
            parsed.cues.len()
        );
        for (a, b) in parsed.cues.iter().zip(&expected.cues) {
            assert_eq!(a.shape, b.shape, "{format}");
            assert!((a.start - b.start).abs() < 0.006, "{format}");
        }
    }
    let out = sketch_face(&["lipsync", s(&wav), "--out", s(&dir.join("fps24")), "--fps", "24"]);
    assert_eq!(code(&out), 0);
    let at24 = std::fs::read_to_string(dir.join("fps24/bobby.tsv")).unwrap();
    assert_eq!(at24, LipSync::new().cues(&wav, 24.0).unwrap().output.to_tsv());
    // A calibration (fitted on the longest shared recording; bobby is too short to fit one).
    let samples = bevy_sketch_face::lipsync::read_wav_16k(data.join("speech/mfa/acoustic_corpus.wav")).unwrap();
    let phones = parse_phones(&std::fs::read_to_string(data.join("speech/mfa/acoustic_corpus.phones.tsv")).unwrap()).unwrap();
    let calibration = SpeakerCalibration::fit(&model, "mfa speaker", &samples, &phones).unwrap();
    let calibration_path = dir.join("bobby.calibration.ron");
    calibration.save(&calibration_path).unwrap();
    let out = sketch_face(&["lipsync", s(&wav), "--out", s(&dir.join("calibrated")), "--calibration", s(&calibration_path)]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let calibrated = std::fs::read_to_string(dir.join("calibrated/bobby.tsv")).unwrap();
    assert_eq!(calibrated, LipSync::new().with_calibration(calibration.clone()).cues(&wav, 30.0).unwrap().output.to_tsv());
    assert_ne!(calibrated, expected.to_tsv(), "the calibration reached the analysis");
    let out = sketch_face(&["lipsync", s(&wav), "--calibration", s(&dir.join("missing.calibration.ron"))]);
    assert_eq!(code(&out), 1);
    // --language: English tags run, others are a usage error naming the supported ones
    let out = sketch_face(&["lipsync", s(&wav), "--out", s(&dir.join("en_gb")), "--language", "en-GB"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_to_string(dir.join("en_gb/bobby.tsv")).unwrap(), expected.to_tsv());
    let out = sketch_face(&["lipsync", s(&wav), "--language", "nl"]);
    assert_eq!(code(&out), 2);
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("\"nl\"") && message.contains("supported: en, fr, es, de, it, pt"), "{message}");
    // line.wav and line.ogg in one folder would both write line.tsv
    let same = dir.join("same");
    std::fs::create_dir_all(&same).unwrap();
    std::fs::copy(fixture("line.wav"), same.join("line.wav")).unwrap();
    std::fs::copy(fixture("line.ogg"), same.join("line.ogg")).unwrap();
    assert_eq!(code(&sketch_face(&["lipsync", s(&same)])), 0);
    assert!(same.join("line.wav.tsv").is_file() && same.join("line.ogg.tsv").is_file() && !same.join("line.tsv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The four Live Link Face takes give the shipped library (everything but its `source` text,
/// which names the tool that made it).
#[test]
fn transitions_rebuilds_the_shipped_library() {
    let Some(data) = data() else { return };
    let dir = temp_dir("transitions");
    let out_path = dir.join("rebuilt.transitions.ron");
    let takes = data.join("capture/livelinkface");
    let character = data.join("characters/ict_face");
    let out = sketch_face(&["transitions", s(&takes), "--out", s(&out_path), "--character", s(&character), "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let doc = json(&out);
    assert_eq!(doc["takes"].as_array().unwrap().len(), 4);
    let rebuilt = TransitionLibrary::load(&out_path).unwrap();
    let shipped = TransitionLibrary::load(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/transitions/default.transitions.ron")).unwrap();
    assert!(rebuilt.source.contains("sketch-face transitions"));
    assert_eq!(TransitionLibrary { source: String::new(), ..rebuilt }, TransitionLibrary { source: String::new(), ..shipped });
    let out = sketch_face(&["transitions", s(&dir.join("missing.csv")), "--out", s(&dir.join("x.ron")), "--weights"]);
    assert_eq!(code(&out), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bake` on the bundled demo cutscene (Kiko, its line, six keys) and on a cutscene for the
/// shared ICT head: the GLB parses with one more animation, the CSV reads back through the Live
/// Link Face reader, the cues parse, `--json` parses.
#[test]
fn bake_writes_the_glb_the_csv_and_the_cues() {
    let dir = temp_dir("bake");
    let demo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/cutscenes/hello.cutscene.ron");
    let (glb, csv, cues) = (dir.join("kiko_hello.glb"), dir.join("kiko_hello.csv"), dir.join("kiko_hello.tsv"));
    let out = sketch_face(&["bake", s(&demo), "--out", s(&glb), "--csv", s(&csv), "--cues", s(&cues), "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let doc = json(&out);
    assert_eq!(doc["frames"], 212);
    assert_eq!(doc["morph_nodes"], 6);
    assert!(doc["alignment"].as_str().unwrap().contains("from the script"), "{doc}");
    let baked = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).expect("the baked GLB parses");
    assert_eq!(baked.animations().count(), 1);
    assert_eq!(baked.animations().next().unwrap().name(), Some("hello"));
    let take = bevy_sketch_face::capture::read_live_link_face(&csv).unwrap();
    assert_eq!(take.frame_count(), 212);
    assert!(CueTrack::load(&cues).unwrap().cues.len() > 10);
    // a bad frame rate is a usage error; a missing cutscene a failed input
    assert_eq!(code(&sketch_face(&["bake", s(&demo), "--out", s(&glb), "--fps", "0"])), 2);
    let missing = sketch_face(&["bake", s(&dir.join("none.cutscene.ron")), "--out", s(&glb)]);
    assert_eq!(code(&missing), 1);
    assert!(String::from_utf8_lossy(&missing.stderr).contains("none.cutscene.ron"));

    let Some(data) = data() else { return };
    // the same keys and line on the ICT head, named by absolute paths
    let mut cutscene = bevy_sketch_face::cutscene::Cutscene::load(&demo).unwrap();
    cutscene.character = data.join("characters/ict_face/ict_face_arkit53.glb").display().to_string();
    cutscene.audio = Some(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/audio/kiko_hello.wav").display().to_string());
    cutscene.frame_rate = 24.0;
    let path = dir.join("ict.cutscene.ron");
    cutscene.save(&path).unwrap();
    let ict = dir.join("ict.glb");
    let out = sketch_face(&["bake", s(&path), "--out", s(&ict), "--csv", s(&dir.join("ict.csv"))]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let baked = gltf::Gltf::from_slice(&std::fs::read(&ict).unwrap()).unwrap();
    let animation = baked.animations().next().unwrap();
    assert_eq!(animation.channels().count(), 1, "the ICT head has one morph node");
    assert_eq!(bevy_sketch_face::capture::read_live_link_face(&dir.join("ict.csv")).unwrap().frame_count(), 170);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `lipsync --dialog` aligns the line's script; a `.txt` beside a file is its script; `--dialog`
/// with several inputs is a usage error.
#[test]
fn lipsync_takes_the_lines_script() {
    let Some(data) = data() else { return };
    let dir = temp_dir("dialog");
    let wav = dir.join("bobby.wav");
    std::fs::copy(data.join("speech/praatio/bobby.wav"), &wav).unwrap();
    let script = dir.join("script.txt");
    std::fs::write(&script, "Bobby ripped the ledger.").unwrap();
    let out = sketch_face(&["lipsync", s(&wav), "--dialog", s(&script), "--json"]);
    assert_eq!(code(&out), 0, "{}", String::from_utf8_lossy(&out.stderr));
    let doc = json(&out);
    let entry = &doc["files"][0];
    assert!(entry["script"].as_str().unwrap().contains("from the script"), "{entry}");
    let transcript = bevy_sketch_face::lipsync::Transcript::parse("Bobby ripped the ledger.").unwrap();
    let track = LipSync::new().with_transcript(transcript).analyze(&wav).unwrap().output;
    assert_eq!(std::fs::read_to_string(dir.join("bobby.tsv")).unwrap(), track.to_cues(30.0).to_tsv(), "the library's scripted cues");
    // a .txt beside the audio
    std::fs::remove_file(dir.join("bobby.tsv")).unwrap();
    std::fs::write(dir.join("bobby.txt"), "Bobby ripped the ledger.").unwrap();
    let out = sketch_face(&["lipsync", s(&dir), "--json"]);
    assert_eq!(code(&out), 0);
    assert!(json(&out)["files"][0]["script"].is_string());
    // --dialog for two files
    std::fs::copy(&wav, dir.join("again.wav")).unwrap();
    assert_eq!(code(&sketch_face(&["lipsync", s(&dir), "--dialog", s(&script)])), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}
