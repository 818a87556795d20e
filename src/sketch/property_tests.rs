//! Property tests: no input, however bad, makes the analysis or recognition panic; bad input
//! gets a typed error, good input finite distances and weights that sum to 1.

use proptest::prelude::*;

use super::matcher::RecognitionMode;
use super::profile::SketchProfile;
use super::recognize::{RecognizeError, SketchRecognizer};
use super::stroke::{Stroke, StrokeError, StrokePoint};
use crate::face::FaceRegion;

/// Any f32, with the awkward values well represented.
fn any_coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        4 => -1000.0f32..1000.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(f32::MAX),
        1 => Just(-f32::MAX),
        1 => Just(f32::MIN_POSITIVE),
        1 => Just(1e-42f32),
        1 => Just(0.0f32),
        1 => any::<f32>(),
    ]
}

/// Strokes of 0..120 points with arbitrary coordinates and times (often equal or decreasing).
fn any_stroke() -> impl Strategy<Value = Stroke> {
    prop::collection::vec(
        (
            any_coordinate(),
            any_coordinate(),
            prop_oneof![Just(0.0f32), 0.0f32..10.0, any_coordinate()],
        ),
        0..120,
    )
    .prop_map(|v| Stroke {
        points: v.into_iter().map(|(x, y, t)| StrokePoint::new(x, y, t)).collect(),
    })
}

/// Finite strokes with non-decreasing times (duplicates included), possibly degenerate.
fn finite_stroke() -> impl Strategy<Value = Stroke> {
    prop::collection::vec((-1e6f32..1e6, -1e6f32..1e6, 0.0f32..0.05), 0..80).prop_map(|v| {
        let mut t = 0.0;
        Stroke {
            points: v
                .into_iter()
                .map(|(x, y, dt)| {
                    t += if dt < 0.01 { 0.0 } else { dt };
                    StrokePoint::new(x, y, t)
                })
                .collect(),
        }
    })
}

fn recognizers() -> [SketchRecognizer; 2] {
    let profile = SketchProfile::default_profile();
    [
        SketchRecognizer::new(&profile, RecognitionMode::Paper).unwrap(),
        SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap(),
    ]
}

fn check_recognition(recognizers: &[SketchRecognizer; 2], stroke: &Stroke) -> Result<(), TestCaseError> {
    let validity = stroke.validate();
    for recognizer in recognizers {
        match recognizer.recognize(FaceRegion::Mouth, stroke) {
            Ok(r) => {
                prop_assert!(validity.is_ok());
                prop_assert!(!r.ranking.is_empty());
                let total: f32 = r.ranking.iter().map(|s| s.weight).sum();
                prop_assert!((total - 1.0).abs() < 1e-3, "weights sum to {}", total);
                for s in &r.ranking {
                    prop_assert!(s.distance.is_finite() && s.distance >= 0.0, "{:?}", s);
                    prop_assert!(s.weight.is_finite());
                }
            }
            // Debug text, since NaN fields make the errors unequal to themselves.
            Err(RecognizeError::Stroke { error, .. }) => {
                prop_assert_eq!(
                    format!("{:?}", Err::<(), _>(error)),
                    format!("{:?}", validity.clone().map(|_| ()))
                )
            }
            Err(other) => prop_assert!(false, "unexpected {:?}", other),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_strokes_never_panic(stroke in any_stroke()) {
        let recognizers = recognizers();
        check_recognition(&recognizers, &stroke)?;
    }

    #[test]
    fn finite_strokes_are_recognized_or_rejected_as_degenerate(stroke in finite_stroke()) {
        let recognizers = recognizers();
        match stroke.validate() {
            Ok(_) => {}
            Err(StrokeError::Empty | StrokeError::SinglePoint | StrokeError::ZeroLength { .. }) => {}
            Err(e) => prop_assert!(false, "finite non-decreasing input rejected: {}", e),
        }
        check_recognition(&recognizers, &stroke)?;
    }

    #[test]
    fn repeated_points_and_tiny_strokes_are_fine(x in -1e3f32..1e3, y in -1e3f32..1e3, n in 2usize..50, eps in 1e-3f32..1e-1) {
        // Many repeats of one point, then one tiny step (still above f32 resolution): valid, and
        // analysable.
        let mut points = vec![StrokePoint::new(x, y, 0.0); n];
        points.push(StrokePoint::new(x + eps, y, 0.0));
        let stroke = Stroke { points };
        prop_assert!(stroke.validate().is_ok());
        check_recognition(&recognizers(), &stroke)?;
    }
}

#[test]
fn the_issue_bad_inputs_get_typed_errors_or_documented_results() {
    let recognizers = recognizers();
    let mouth = |s: &Stroke| recognizers[1].recognize(FaceRegion::Mouth, s);
    let err = |s: &Stroke| match mouth(s) {
        Err(RecognizeError::Stroke { error, .. }) => Some(error),
        _ => None,
    };
    assert_eq!(err(&Stroke::default()), Some(StrokeError::Empty));
    assert_eq!(
        err(&Stroke::from_xy([(3.0, 4.0)])),
        Some(StrokeError::SinglePoint)
    );
    assert_eq!(
        err(&Stroke::from_xy([(3.0, 4.0); 10])),
        Some(StrokeError::ZeroLength { points: 10 })
    );
    assert!(matches!(
        err(&Stroke::from_xy([(0.0, 0.0), (f32::NAN, 1.0)])),
        Some(StrokeError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        err(&Stroke::from_xy([(0.0, 0.0), (1.0, f32::NEG_INFINITY)])),
        Some(StrokeError::NonFinite { index: 1, .. })
    ));
    // Duplicate timestamps: accepted (documented in `stroke`).
    let same_time = Stroke {
        points: (0..20)
            .map(|i| StrokePoint::new(i as f32, (i as f32).sin(), 1.0))
            .collect(),
    };
    assert!(mouth(&same_time).is_ok());
    // 100 000 points: accepted and recognized (linear-time resampling).
    let long = Stroke::from_xy((0..100_000).map(|i| (i as f32 * 0.001, 30.0 * (i as f32 * 3e-5).sin())));
    let started = std::time::Instant::now();
    assert!(mouth(&long).is_ok());
    assert!(started.elapsed().as_secs_f32() < 5.0, "a long stroke stays fast");
    // Over the limit: a typed error, checked before any work.
    let too_long = Stroke {
        points: vec![StrokePoint::new(0.0, 0.0, 0.0); Stroke::MAX_POINTS + 1],
    };
    assert!(matches!(err(&too_long), Some(StrokeError::TooManyPoints { .. })));
}
