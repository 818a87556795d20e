//! Per-frame cost of playing cutscenes: 1,000 characters on the ICT-FaceKit layout (53 ARKit
//! targets), each playing the bundled demo cutscene (keys, lip-sync, blinks) at its own offset.
//! One frame = advance every player, sample every cutscene into its layer, compose the layers
//! and write `MorphWeights`. Also the core alone: 1,000 `PreparedCutscene::sample_into` calls.
//!
//! `cargo bench --bench cutscene`

// criterion's macros define the undocumented `main` and group functions
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use bevy::ecs::schedule::Schedule;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy_sketch_face::cutscene::{advance_cutscene_players, sample_cutscenes};
use bevy_sketch_face::cutscene::{CutsceneAsset, CutscenePlayer, PreparedCutscene};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{CompiledRig, FaceRig};
use bevy_sketch_face::runtime::{BoundMorphNode, apply_face_poses, compose_face_layers};
use criterion::{Criterion, criterion_group, criterion_main};

mod common;

use common::ict_names;

const CHARACTERS: usize = 1000;


fn bench(c: &mut Criterion) {
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cutscenes/hello.cutscene.ron");
    let (prepared, _) = PreparedCutscene::load(&demo).expect("the bundled demo cutscene loads");
    let duration = prepared.duration();

    // The core: sample 1,000 cutscene instants into reused poses.
    let mut poses: Vec<FacePose> = vec![FacePose::NEUTRAL; CHARACTERS];
    let mut t = 0.0;
    c.bench_function("sample 1000 cutscene instants", |b| {
        b.iter(|| {
            t = (t + 0.016) % duration;
            for (i, pose) in poses.iter_mut().enumerate() {
                prepared.sample_into(black_box((t + i as f64 * 0.007) % duration), pose);
            }
            black_box(&poses);
        })
    });

    // The Bevy systems, one frame of 16 ms for 1,000 players.
    let names = ict_names();
    let (rig, report) = FaceRig::build(&names, None);
    let compiled = Arc::new(CompiledRig::compile(&rig, &names));
    let report = Arc::new(report);
    let mut world = World::new();
    world.init_resource::<Time>();
    world.init_resource::<Assets<CutsceneAsset>>();
    let cutscene = world.resource_mut::<Assets<CutsceneAsset>>().add(CutsceneAsset::new(prepared.clone(), None));
    for i in 0..CHARACTERS {
        let node = world.spawn(MorphWeights::new(vec![0.0; 53], None).unwrap()).id();
        let map = (0..53u16).map(|local| (local, (52 - local) as u32)).collect();
        let binding = FaceBinding::new(compiled.clone(), report.clone(), vec![BoundMorphNode { entity: node, map }]);
        let mut player = CutscenePlayer::new(cutscene.clone()).looped();
        player.seek((i as f64 * 0.007) % duration);
        world.spawn((FacePose::default(), ComposedFacePose::default(), binding, player));
    }
    let mut schedule = Schedule::default();
    schedule.add_systems((advance_cutscene_players, sample_cutscenes, compose_face_layers, apply_face_poses).chain());
    schedule.run(&mut world);
    c.bench_function("1000 playing cutscenes: advance, sample, compose, apply", |b| {
        b.iter(|| {
            world.resource_mut::<Time>().advance_by(Duration::from_millis(16));
            schedule.run(&mut world);
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
