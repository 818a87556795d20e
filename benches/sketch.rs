//! Recognizing the three face strokes against a profile of 7 expressions x 3 regions x 5
//! templates (issue 4's criterion benchmark; the aim is under 50 us for all three strokes).

// criterion's macros define the undocumented `main` and group functions
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use bevy_sketch_face::face::{Expression, FaceRegion};
use bevy_sketch_face::sketch::canonical_stroke;
use bevy_sketch_face::sketch::{RecognitionMode, SketchProfile, SketchRecognizer, Stroke};

/// A canonical stroke redrawn by a "hand": scaled, rotated a little, with a smooth wobble and
/// 60-ish points, all from a deterministic variant number.
fn variant(region: FaceRegion, expression: Expression, k: u32) -> Stroke {
    let base = canonical_stroke(region, expression);
    let f = k as f32 + 1.0;
    let (scale, angle) = (0.8 + 0.1 * (f * 1.7).sin().abs() * 4.0, 0.06 * (f * 2.3).sin());
    let (s, c) = angle.sin_cos();
    let keep = 2; // every second point: about 60 points per stroke
    Stroke::from_xy(base.points.iter().step_by(keep).enumerate().map(|(i, p)| {
        let wobble = 1.5 * (i as f32 * 0.7 + f).sin();
        let (x, y) = (p.x + wobble, p.y - wobble * 0.5);
        (scale * (x * c - y * s) + 200.0, scale * (x * s + y * c) + 100.0)
    }))
}

fn profile() -> SketchProfile {
    let mut profile = SketchProfile::new("bench");
    for region in FaceRegion::ALL {
        for expression in Expression::ALL {
            for k in 0..5 {
                profile
                    .add(region, expression, variant(region, expression, k))
                    .unwrap();
            }
        }
    }
    profile
}

fn bench(c: &mut Criterion) {
    let profile = profile();
    let strokes = [
        variant(FaceRegion::LeftEye, Expression::Happy, 11),
        variant(FaceRegion::RightEye, Expression::Sad, 12),
        variant(FaceRegion::Mouth, Expression::Surprised, 13),
    ];
    for (name, mode) in [("best", RecognitionMode::Best), ("paper", RecognitionMode::Paper)] {
        let recognizer = SketchRecognizer::new(&profile, mode).unwrap();
        let pose = recognizer
            .recognize_face([&strokes[0], &strokes[1], &strokes[2]])
            .unwrap();
        assert_eq!(
            pose.dominant_expression(FaceRegion::LeftEye),
            Expression::Happy,
            "{name}"
        );
        c.bench_function(&format!("three strokes vs 7x3x5 templates ({name} mode)"), |b| {
            b.iter(|| {
                recognizer
                    .recognize_face(std::hint::black_box([&strokes[0], &strokes[1], &strokes[2]]))
                    .unwrap()
            })
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
