//! Per-frame cost of posing faces: evaluating `FacePose`s on a 53-target ARKit rig (the
//! ICT-FaceKit layout), and composing the layers and writing `MorphWeights`, for 1,000
//! characters.
//!
//! `cargo bench --bench pose`

// criterion's macros define the undocumented `main` and group functions
#![allow(missing_docs)]

use std::hint::black_box;
use std::sync::Arc;

use bevy::ecs::schedule::Schedule;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{CompiledRig, EvalScratch, FaceRig};
use bevy_sketch_face::runtime::{BoundMorphNode, apply_face_poses, compose_face_layers};
use criterion::{Criterion, criterion_group, criterion_main};

mod common;

use common::{ict_names, pose_for};

const CHARACTERS: usize = 1000;



fn bench(c: &mut Criterion) {
    let names = ict_names();
    assert_eq!(names.len(), 53);
    let (rig, _) = FaceRig::build(&names, None);
    let compiled = CompiledRig::compile(&rig, &names);

    // The core: evaluate 1,000 poses into weight buffers.
    let poses: Vec<FacePose> = (0..CHARACTERS).map(|i| pose_for(i, 0)).collect();
    let mut scratch: Vec<EvalScratch> = (0..CHARACTERS).map(|_| EvalScratch::default()).collect();
    let mut outputs: Vec<Vec<f32>> = vec![Vec::new(); CHARACTERS];
    c.bench_function("evaluate 1000 poses (53 targets)", |b| {
        b.iter(|| {
            for i in 0..CHARACTERS {
                compiled.evaluate(black_box(&poses[i]), &mut scratch[i], &mut outputs[i]);
            }
            black_box(&outputs);
        })
    });

    // The Bevy systems: every base pose changed every frame, composed (no layers) and written
    // into each character's `MorphWeights` (one node of 53 weights, in a node order unlike the
    // rig's).
    let compiled = Arc::new(compiled);
    let (_, report) = FaceRig::build(&names, None);
    let report = Arc::new(report);
    let mut world = World::new();
    let mut characters = Vec::new();
    for i in 0..CHARACTERS {
        let node = world.spawn(MorphWeights::new(vec![0.0; 53], None).unwrap()).id();
        let map = (0..53u16).map(|local| (local, (52 - local) as u32)).collect();
        let binding = FaceBinding::new(compiled.clone(), report.clone(), vec![BoundMorphNode { entity: node, map }]);
        characters.push(world.spawn((pose_for(i, 0), ComposedFacePose::default(), binding)).id());
    }
    let mut schedule = Schedule::default();
    schedule.add_systems((compose_face_layers, apply_face_poses).chain());
    schedule.run(&mut world);
    let mut frame = 0;
    c.bench_function("compose + apply, 1000 characters, all changed", |b| {
        b.iter(|| {
            frame += 1;
            for (i, &entity) in characters.iter().enumerate() {
                *world.get_mut::<FacePose>(entity).unwrap() = pose_for(i, frame);
            }
            schedule.run(&mut world);
        })
    });
    c.bench_function("compose + apply, 1000 characters, unchanged", |b| {
        b.iter(|| schedule.run(&mut world))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
