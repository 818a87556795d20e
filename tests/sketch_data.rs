//! A reduced $1 user-dependent protocol on the real strokes (README, Benchmarks, section 1): subject s02,
//! medium speed, T = 1 template per gesture, 20 trials; and a reduced user-independent one (a new
//! user, s02, against every medium-speed sample of s03..s06). Needs `SKETCH_FACE_DATA`; skipped
//! when it is unset, failing when it is set and the data is missing.

use std::collections::BTreeMap;
use std::path::PathBuf;

use rand::{RngExt, SeedableRng, seq::SliceRandom};
use rand_chacha::ChaCha8Rng;
use bevy_sketch_face::sketch::dollar_log;
use bevy_sketch_face::sketch::{MatchSettings, RecognitionMode, StrokeDescriptor, TemplateMatcher};

fn data_folder() -> Option<PathBuf> {
    subject_folder("s02")
}

fn subject_folder(subject: &str) -> Option<PathBuf> {
    let Some(root) = std::env::var_os("SKETCH_FACE_DATA") else {
        println!("skipped: SKETCH_FACE_DATA not set");
        return None;
    };
    let dir = PathBuf::from(root).join("strokes/dollar1").join(subject).join("medium");
    assert!(
        dir.is_dir(),
        "SKETCH_FACE_DATA is set but {} is missing",
        dir.display()
    );
    Some(dir)
}

/// Accuracy over `trials` trials of the protocol at T templates per gesture.
fn accuracy(samples: &[Vec<StrokeDescriptor>], settings: MatchSettings, t: usize, trials: usize) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut hits, mut total) = (0, 0);
    for _ in 0..trials {
        let mut matcher = TemplateMatcher::new(settings);
        let mut candidates = Vec::new();
        for (g, gesture) in samples.iter().enumerate() {
            let mut order: Vec<usize> = (0..gesture.len()).collect();
            order.shuffle(&mut rng);
            for &k in &order[..t] {
                matcher.add_descriptor(g, gesture[k].clone());
            }
            candidates.push(order[t + rng.random_range(0..gesture.len() - t)]);
        }
        for (g, &k) in candidates.iter().enumerate() {
            hits += (matcher.classify(&samples[g][k]) == Some(g)) as usize;
            total += 1;
        }
    }
    hits as f64 / total as f64
}

#[test]
fn recognition_on_real_strokes_reaches_its_floor() {
    let Some(dir) = data_folder() else { return };
    let logs = dollar_log::load_gesture_folder(&dir).expect("the $1 logs load");
    assert_eq!(logs.len(), 160, "16 gestures x 10 samples");
    let mut by_gesture: BTreeMap<String, Vec<_>> = BTreeMap::new();
    for log in logs {
        by_gesture.entry(log.gesture).or_default().push(log.stroke);
    }
    assert_eq!(by_gesture.len(), 16);
    for (mode, floor) in [(RecognitionMode::Best, 0.97), (RecognitionMode::Paper, 0.7)] {
        let settings = MatchSettings::new(mode);
        let samples: Vec<Vec<StrokeDescriptor>> = by_gesture
            .values()
            .map(|g| {
                g.iter()
                    .map(|s| StrokeDescriptor::new(s, &settings).expect("real strokes are valid"))
                    .collect()
            })
            .collect();
        let acc = accuracy(&samples, settings, 1, 20);
        println!("{mode:?}: T=1 accuracy {acc:.4} on s02 medium (20 trials)");
        assert!(
            acc >= floor,
            "{mode:?} mode: T=1 accuracy {acc:.4} is below its floor {floor}"
        );
    }
}

#[test]
fn a_new_user_reads_right_with_other_peoples_templates() {
    let Some(candidate_dir) = subject_folder("s02") else { return };
    let settings = MatchSettings::new(RecognitionMode::Best);
    let load = |dir: &PathBuf| {
        let logs = dollar_log::load_gesture_folder(dir).expect("the $1 logs load");
        assert_eq!(logs.len(), 160, "{}: 16 gestures x 10 samples", dir.display());
        logs
    };
    let mut names: Vec<String> = Vec::new();
    let mut label = |gesture: &str| match names.iter().position(|n| n == gesture) {
        Some(i) => i,
        None => {
            names.push(gesture.to_string());
            names.len() - 1
        }
    };
    let mut matcher = TemplateMatcher::new(settings);
    for subject in ["s03", "s04", "s05", "s06"] {
        let dir = subject_folder(subject).expect("SKETCH_FACE_DATA is set");
        for log in load(&dir) {
            matcher.add(label(&log.gesture), &log.stroke).expect("real strokes are valid");
        }
    }
    let (mut hits, mut total) = (0, 0);
    for log in load(&candidate_dir) {
        let d = StrokeDescriptor::new(&log.stroke, &settings).expect("real strokes are valid");
        hits += (matcher.classify(&d) == Some(label(&log.gesture))) as usize;
        total += 1;
    }
    assert_eq!(names.len(), 16);
    let acc = hits as f64 / total as f64;
    println!("Best: s02 medium against s03..s06 medium: accuracy {acc:.4}");
    assert!(acc >= 0.97, "user-independent accuracy {acc:.4} is below its floor 0.97");
}
