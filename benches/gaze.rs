//! What living eyes cost per frame: 1,000 characters' gaze stepped once (a 60 fps frame), idle
//! (the learned generator) and looking at a moving target (look-at with face scanning and the
//! head turn), each writing the eyes' eight ARKit look weights as the rig would.
//!
//! `cargo bench --bench gaze` (ids `gaze/idle_1000`, `gaze/look_at_1000`).

// criterion's macros define the undocumented `main` and group functions
#![allow(missing_docs)]

use std::time::Duration;

use bevy_sketch_face::gaze::GazeSource;
use bevy_sketch_face::gaze::ArkitLookMap;
use bevy_sketch_face::gaze::{LookAtGaze, LookAtParams};
use bevy_sketch_face::gaze::GazeGenerator;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

const CHARACTERS: usize = 1_000;
const DT: f32 = 1.0 / 60.0;

fn bench(c: &mut Criterion) {
    let model = bevy_sketch_face::gaze::bundled_model();
    let map = ArkitLookMap::default();
    let mut group = c.benchmark_group("gaze");
    group.sample_size(30).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));

    let mut idle: Vec<GazeGenerator> = (0..CHARACTERS).map(|i| GazeGenerator::new(model.clone(), i as u64)).collect();
    let mut weights = vec![[0.0f32; 8]; CHARACTERS];
    group.bench_function("idle_1000", |b| {
        b.iter(|| {
            for (g, w) in idle.iter_mut().zip(weights.iter_mut()) {
                let eyes = g.step(DT);
                *w = map.weights(eyes.left, eyes.right);
            }
            black_box(&weights);
        })
    });

    let mut looking: Vec<LookAtGaze> = (0..CHARACTERS)
        .map(|i| LookAtGaze::new(model.clone(), LookAtParams::default(), i as u64).expect("default parameters"))
        .collect();
    let mut frame = 0u32;
    group.bench_function("look_at_1000", |b| {
        b.iter(|| {
            frame = frame.wrapping_add(1);
            let t = frame as f32 * DT;
            for (i, (g, w)) in looking.iter_mut().zip(weights.iter_mut()).enumerate() {
                // a target walking across in front of each character
                let x = (t * 0.3 + i as f32 * 0.01).sin() * 0.8;
                let _ = g.set_target(Some([x, 0.1, 1.5]));
                let out = g.step(DT);
                *w = map.weights(out.eyes.left, out.eyes.right);
            }
            black_box(&weights);
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
