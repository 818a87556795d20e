//! What a frame of a crowd costs: 1,000 / 10,000 / 100,000 faces on the ICT-FaceKit layout (53
//! ARKit targets, one morph node each, bound as the binder binds a one-mesh character: the rig's
//! targets in the node's order) whose poses all changed, a tenth changed or none changed (and
//! 10,000 whose node orders its targets unlike the rig, `_scrambled`: every weight gathered), and 1,000 / 10,000 characters playing the bundled demo
//! cutscene at their own offsets. Each is measured on one thread and on every core of Bevy's
//! compute task pool (`_1thread` ids are the single-thread times).
//!
//! A frame of faces is `compose_face_layers` then `apply_face_poses`; a frame of cutscenes also
//! advances and samples every player first. Changing the poses is the game's work, not the
//! plugin's: it happens between the timed frames (`iter_custom`). The memory-traffic floor of
//! 10,000 faces is their weights written once: 10,000 x 53 x 4 bytes = 2.1 MB.
//!
//! The systems run on Bevy's single-threaded executor, so a frame's time is the plugin's systems
//! (within them, the parallel queries use every thread of the compute task pool); what Bevy's
//! multi-threaded executor adds for waking its threads, which a game pays once a frame for all
//! its systems, is measured apart: `crowd/executor_two_empty_systems`.
//!
//! `cargo bench --bench crowd` (ids `crowd/faces_10000_all_changed`, `crowd/faces_10000_unchanged`,
//! `crowd/cutscenes_10000`, ...).

// criterion's macros define the undocumented `main` and group functions
#![allow(missing_docs)]

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use bevy::ecs::schedule::{IntoScheduleConfigs, MultiThreadedExecutor, Schedule, SingleThreadedExecutor};
use bevy::ecs::system::ScheduleSystem;
use bevy::mesh::morph::MorphWeights;
use bevy::prelude::*;
use bevy::tasks::{ComputeTaskPool, TaskPoolBuilder};
use bevy_sketch_face::cutscene::{advance_cutscene_players, sample_cutscenes};
use bevy_sketch_face::cutscene::{CutsceneAsset, CutscenePlayer, PreparedCutscene};
use bevy_sketch_face::prelude::*;
use bevy_sketch_face::rig::{CompiledRig, FaceRig, RigReport};
use bevy_sketch_face::runtime::{BoundMorphNode, FaceRuntimeSettings, apply_face_poses, compose_face_layers};
use criterion::{Criterion, criterion_group, criterion_main};

mod common;

use common::{ict_names, pose_for};


/// A schedule of `systems` on the single-threaded executor (see the module docs).
fn frame_schedule<M>(systems: impl IntoScheduleConfigs<ScheduleSystem, M>) -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.add_systems(systems);
    schedule
}

/// What Bevy's multi-threaded executor costs a frame for two systems that do nothing.
fn executor(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    let mut world = World::new();
    let mut schedule = Schedule::default();
    schedule.set_executor(MultiThreadedExecutor::new());
    schedule.add_systems((|| {}, || {}).chain());
    schedule.run(&mut world);
    group.bench_function("executor_two_empty_systems", |b| b.iter(|| schedule.run(&mut world)));
}

/// One thread or all of them, through the runtime's setting.
fn use_threads(world: &mut World, parallel: bool) {
    world.insert_resource(FaceRuntimeSettings { parallel, ..default() });
}

struct Rig {
    compiled: Arc<CompiledRig>,
    report: Arc<RigReport>,
    /// One node map for every face, as the binder shares it between clones of a character.
    map: Arc<[(u16, u32)]>,
}

/// How a face's node orders its targets.
#[derive(Clone, Copy, PartialEq)]
enum Layout {
    /// As the rig does (what the binder makes of a one-mesh character).
    Bound,
    /// Reversed: every weight is gathered.
    Scrambled,
}

impl Rig {
    fn ict(layout: Layout) -> Rig {
        let names = ict_names();
        let (rig, report) = FaceRig::build(&names, None);
        let map = match layout {
            Layout::Bound => (0..53u16).map(|local| (local, local as u32)).collect(),
            Layout::Scrambled => (0..53u16).map(|local| (local, (52 - local) as u32)).collect(),
        };
        Rig { compiled: Arc::new(CompiledRig::compile(&rig, &names)), report: Arc::new(report), map }
    }

    /// A bound face: its morph node (53 weights) and its binding.
    fn face(&self, world: &mut World) -> (Entity, FaceBinding) {
        let node = world.spawn(MorphWeights::new(vec![0.0; 53], None).unwrap()).id();
        (node, FaceBinding::new(self.compiled.clone(), self.report.clone(), vec![BoundMorphNode { entity: node, map: self.map.clone() }]))
    }
}

/// How many faces change their pose between frames.
#[derive(Clone, Copy)]
enum Changes {
    All,
    Tenth,
    None,
}

fn faces(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, count: usize, layout: Layout) {
    let rig = Rig::ict(layout);
    for parallel in [true, false] {
        let mut world = World::new();
        use_threads(&mut world, parallel);
        let mut characters = Vec::with_capacity(count);
        for i in 0..count {
            let (_, binding) = rig.face(&mut world);
            characters.push(world.spawn((pose_for(i, 0), ComposedFacePose::default(), binding)).id());
        }
        let mut schedule = frame_schedule((compose_face_layers, apply_face_poses).chain());
        // bind, claim the nodes, write the first poses
        for _ in 0..3 {
            schedule.run(&mut world);
        }
        let mut frame = 0usize;
        let all = [(Changes::All, "all_changed"), (Changes::Tenth, "tenth_changed"), (Changes::None, "unchanged")];
        let cases = if layout == Layout::Bound { &all[..] } else { &all[..1] };
        for &(changes, name) in cases {
            let thread = if parallel { "" } else { "_1thread" };
            let suffix = if layout == Layout::Bound { thread.to_string() } else { format!("_scrambled{thread}") };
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
    let rig = Rig::ict(Layout::Bound);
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
        let mut schedule = frame_schedule((advance_cutscene_players, sample_cutscenes, compose_face_layers, apply_face_poses).chain());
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
        faces(&mut group, count, Layout::Bound);
    }
    faces(&mut group, 10_000, Layout::Scrambled);
    for count in [1_000, 10_000] {
        cutscenes(&mut group, count);
    }
    executor(&mut group);
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
