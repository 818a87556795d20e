//! Any bytes as a stroke (little-endian f32 triples `x, y, t`, so NaN, infinities, duplicate
//! times and degenerate shapes all occur) for any region: analysis and recognition against the
//! default profile must return a ranking or a typed `StrokeError`, never panic.
#![no_main]

use std::sync::OnceLock;

use bevy_sketch_face::face::FaceRegion;
use bevy_sketch_face::sketch::{RecognitionMode, SketchProfile, SketchRecognizer, Stroke, StrokePoint, analyze};
use libfuzzer_sys::fuzz_target;

fn recognizers() -> &'static [SketchRecognizer; 2] {
    static RECOGNIZERS: OnceLock<[SketchRecognizer; 2]> = OnceLock::new();
    RECOGNIZERS.get_or_init(|| {
        let profile = SketchProfile::default_profile();
        [RecognitionMode::Paper, RecognitionMode::Best]
            .map(|mode| SketchRecognizer::new(&profile, mode).expect("the default profile is valid"))
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, rest)) = data.split_first() else { return };
    let region = FaceRegion::ALL[selector as usize % FaceRegion::COUNT];
    let value = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let points = rest
        .chunks_exact(12)
        .map(|c| StrokePoint::new(value(&c[0..4]), value(&c[4..8]), value(&c[8..12])))
        .collect();
    let stroke = Stroke { points };
    let analysed = analyze(&stroke);
    for recognizer in recognizers() {
        match recognizer.recognize(region, &stroke) {
            Ok(recognition) => {
                assert!(analysed.is_ok(), "recognized a stroke that analysis rejects");
                let weights = recognition.weights();
                assert!(weights.iter().all(|w| w.is_finite() && *w >= 0.0));
            }
            Err(_) => {}
        }
    }
});
