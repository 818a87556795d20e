//! Any bytes as each text file the crate reads: rig files, sketch profiles, speaker
//! calibrations (RON), Rhubarb cue files (TSV, JSON, XML) and $1 gesture logs (XML). Each must
//! parse or return its typed error, never panic; what parses must survive a write and re-read.
#![no_main]

use std::path::Path;

use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::lipsync::{CueTrack, MouthCurve, SpeakerCalibration};
use bevy_sketch_face::rig::FaceRigFile;
use bevy_sketch_face::sketch::SketchProfile;
use bevy_sketch_face::sketch::dollar_log::parse_gesture_log;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz.ron");
    if let Ok(rig) = FaceRigFile::from_ron(text, path) {
        let again = FaceRigFile::from_ron(&rig.to_ron().expect("a parsed rig file serialises"), path);
        assert!(again.is_ok(), "a rig file that parsed does not parse after saving: {again:?}");
    }
    if let Ok(profile) = SketchProfile::from_ron(text, path) {
        let again = SketchProfile::from_ron(&profile.to_ron().expect("a parsed profile serialises"), path);
        assert!(again.is_ok(), "a profile that parsed does not parse after saving: {again:?}");
    }
    let _ = SpeakerCalibration::from_ron(text, path);
    for parsed in [CueTrack::from_tsv(text), CueTrack::from_json(text), CueTrack::from_xml(text)] {
        if let Ok(cues) = parsed {
            let again = CueTrack::from_tsv(&cues.to_tsv());
            assert!(again.is_ok(), "cues that parsed do not parse after writing: {again:?}");
            // playing them: a typed error past 24 hours, a curve otherwise (only short ones are
            // built here, to keep the fuzzer fast)
            if cues.duration < 600.0 {
                let curve = MouthCurve::from_cues(&cues).expect("short cues play");
                let w = curve.weights_at(cues.duration * 0.5);
                assert!(w.shapes.iter().sum::<f32>() <= 1.0 + 1e-4);
            } else if cues.duration > 86_400.0 {
                assert!(MouthCurve::from_cues(&cues).is_err());
            }
        }
    }
    let _ = parse_gesture_log(text, Path::new("fuzz.xml"));
});
