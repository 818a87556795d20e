//! What a frame of a crowd costs: 1,000 / 10,000 / 100,000 faces on the ICT-FaceKit layout (53
//! ARKit targets, one morph node each, in a node order unlike the rig's) whose poses all changed,
//! a tenth changed or none changed, and 1,000 / 10,000 characters playing the bundled demo
//! cutscene at their own offsets. Each is measured on one thread and on every core of Bevy's
//! compute task pool (`_1thread` ids are the single-thread times).
//!
//! A frame of faces is `compose_face_layers` then `apply_face_poses`; a frame of cutscenes also
//! advances and samples every player first. Changing the poses is the game's work, not the
//! plugin's: it happens between the timed frames (`iter_custom`). The memory-traffic floor of
//! 10,000 faces is their weights written once: 10,000 x 53 x 4 bytes = 2.1 MB.
//!
//! `cargo bench --bench crowd` (ids `crowd/faces_10000_all_changed`, `crowd/faces_10000_unchanged`,
//! `crowd/cutscenes_10000`, ...).

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use bevy::ecs::schedule::Schedule;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy::tasks::{ComputeTaskPool, TaskPoolBuilder};
use bevy_sketch_face::cutscene::player::{advance_cutscene_players, sample_cutscenes};
use bevy_sketch_face::cutscene::{CutsceneAsset, CutscenePlayer, PreparedCutscene};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{CompiledRig, FaceRig, RigReport};
use bevy_sketch_face::runtime::{BoundMorphNode, FaceRuntimeSettings, apply_face_poses, compose_face_layers};
use criterion::{Criterion, criterion_group, criterion_main};

mod common;

use common::{ict_names, pose_for};


/// One thread or all of them, through the runtime's setting.
fn use_threads(world: &mut World, parallel: bool) {
    world.insert_resource(FaceRuntimeSettings { parallel, ..default() });
}

struct Rig {
    compiled: Arc<CompiledRig>,
    report: Arc<RigReport>,
}

impl Rig {
    fn ict() -> Rig {
        let names = ict_names();
        let (rig, report) = FaceRig::build(&names, None);
        Rig { compiled: Arc::new(CompiledRig::compile(&rig, &names)), report: Arc::new(report) }
    }

    /// A bound face: its morph node (53 weights, reversed order) and its binding.
    fn face(&self, world: &mut World) -> (Entity, FaceBinding) {
        let node = world.spawn(MorphWeights::new(vec![0.0; 53], None).unwrap()).id();
        let map = (0..53u16).map(|local| (local, (52 - local) as u32)).collect();
        (node, FaceBinding::new(self.compiled.clone(), self.report.clone(), vec![BoundMorphNode { entity: node, map }]))
    }
}

/// How many faces change their pose between frames.
#[derive(Clone, Copy)]
enum Changes {
    All,
    Tenth,
    None,
}

fn faces(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, count: usize) {
    let rig = Rig::ict();
    for parallel in [true, false] {
        let mut world = World::new();
        use_threads(&mut world, parallel);
        let mut characters = Vec::with_capacity(count);
        for i in 0..count {
            let (_, binding) = rig.face(&mut world);
            characters.push(world.spawn((pose_for(i, 0), ComposedFacePose::default(), binding)).id());
        }
        let mut schedule = Schedule::default();
        schedule.add_systems((compose_face_layers, apply_face_poses).chain());
        // bind, claim the nodes, write the first poses
        for _ in 0..3 {
            schedule.run(&mut world);
        }
        let mut frame = 0usize;
        for (changes, name) in [(Changes::All, "all_changed"), (Changes::Tenth, "tenth_changed"), (Changes::None, "unchanged")] {
            let suffix = if parallel { "" } else { "_1thread" };
            group.bench_function(format!("faces_{count}_{name}{suffix}"), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        frame += 1;
                        let step = match changes {
                            Changes::All => 1,
                            Changes::Tenth => 10,
                            Changes::None => 0,
                        };
                        if step > 0 {
                            for (i, &entity) in characters.iter().enumerate().skip(frame % step).step_by(step) {
                                *world.get_mut::<FacePose>(entity).unwrap() = pose_for(i, frame);
                            }
                        }
                        let start = Instant::now();
                        schedule.run(&mut world);
                        total += start.elapsed();
                    }
                    total
                })
            });
        }
    }
}

fn cutscenes(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, count: usize) {
    let demo = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/cutscenes/hello.cutscene.ron");
    let (prepared, _) = PreparedCutscene::load(&demo).expect("the bundled demo cutscene loads");
    let duration = prepared.duration();
    let rig = Rig::ict();
    for parallel in [true, false] {
        let mut world = World::new();
        use_threads(&mut world, parallel);
        world.init_resource::<Time>();
        world.init_resource::<Assets<CutsceneAsset>>();
        let cutscene = world.resource_mut::<Assets<CutsceneAsset>>().add(CutsceneAsset::new(prepared.clone(), None));
        for i in 0..count {
            let (_, binding) = rig.face(&mut world);
            let mut player = CutscenePlayer::new(cutscene.clone()).looped();
            player.seek((i as f64 * 0.007) % duration);
            world.spawn((FacePose::default(), ComposedFacePose::default(), binding, player));
        }
        let mut schedule = Schedule::default();
        schedule.add_systems((advance_cutscene_players, sample_cutscenes, compose_face_layers, apply_face_poses).chain());
        for _ in 0..3 {
            schedule.run(&mut world);
        }
        let suffix = if parallel { "" } else { "_1thread" };
        group.bench_function(format!("cutscenes_{count}{suffix}"), |b| {
            b.iter(|| {
                world.resource_mut::<Time>().advance_by(Duration::from_millis(16));
                schedule.run(&mut world);
            })
        });
    }
}

fn bench(c: &mut Criterion) {
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    ComputeTaskPool::get_or_init(|| TaskPoolBuilder::new().num_threads(threads).build());
    println!("crowd: compute task pool of {threads} threads");
    let mut group = c.benchmark_group("crowd");
    group.sample_size(20).measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    for count in [1_000, 10_000, 100_000] {
        faces(&mut group, count);
    }
    for count in [1_000, 10_000] {
        cutscenes(&mut group, count);
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
