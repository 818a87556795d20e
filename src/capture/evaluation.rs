//! The full keyframe-interpolation benchmark of the shared benchmark protocol (README, Benchmarks), section 3: every method on every take
//! and region, leave-one-take-out for everything learned, errors per take and pooled.
//!
//! Each take's library contribution (curves and its performer's progress models) is built once from
//! that take alone; the library a take is scored with is the union of the *other* takes'
//! contributions, so nothing learned ever saw the scored take.

use super::library::{BuildOptions, MarkerSource, TakeContribution, build_take, protocol_intervals};
use crate::timeline::{ScoredRegion, TransitionLibrary};
use super::protocol::{
    self, ErrorSums, IntervalQuery, ObservedInterval, ProgressMethod, ProtocolConfig, RegionTrack,
};
use super::virtual_markers::VirtualMarkerRig;
use super::{CaptureError, WeightCapture};
use crate::timeline::interpolate::{Interpolation, PreparedInterval};
use crate::timeline::progress::{IntervalShape, smoothstep};

/// A method of the benchmark.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchmarkMethod {
    /// Straight line at constant speed.
    Linear,
    /// Cubic ease-in-out.
    Smoothstep,
    /// Reference stand-in: hold, then a linear ramp over the last D frames (D = median episode
    /// length of the other takes).
    LateRamp,
    /// Reference ceiling: knows where the real movement starts and ramps from there.
    OracleRamp,
    /// The paper's method with curves from virtual markers of the character.
    PaperVirtualMarkers,
    /// The paper's method with curves from the weights directly.
    PaperWeightSpace,
    /// The learned expected progress: one model per training performer, averaged (shipped method).
    LearnedExperts,
    /// Ablation: one expected-progress model fitted on all training takes pooled.
    LearnedPooled,
}

impl BenchmarkMethod {
    /// Row label.
    pub fn label(self) -> &'static str {
        match self {
            BenchmarkMethod::Linear => "linear",
            BenchmarkMethod::Smoothstep => "smoothstep",
            BenchmarkMethod::LateRamp => "late ramp (reference)",
            BenchmarkMethod::OracleRamp => "oracle ramp (ceiling)",
            BenchmarkMethod::PaperVirtualMarkers => "paper (virtual markers)",
            BenchmarkMethod::PaperWeightSpace => "paper (weight space)",
            BenchmarkMethod::LearnedExperts => "learned (per-performer, averaged)",
            BenchmarkMethod::LearnedPooled => "learned (one pooled fit)",
        }
    }
}

/// One method's errors.
#[derive(Clone, Debug)]
pub struct MethodScores {
    /// The method.
    pub method: BenchmarkMethod,
    /// `per_take[take][region.index()]`.
    pub per_take: Vec<[ErrorSums; 2]>,
    /// Pooled over takes, per region.
    pub pooled: [ErrorSums; 2],
    /// Intervals the method could not prepare (no suitable library data) and filled linearly.
    pub fallback_intervals: usize,
}

/// The benchmark's results.
#[derive(Clone, Debug)]
pub struct BenchmarkTable {
    /// Take names, in input order.
    pub takes: Vec<String>,
    /// One row per method, in the order asked for.
    pub rows: Vec<MethodScores>,
}

impl BenchmarkTable {
    /// The scores of a method, if it was run.
    pub fn method(&self, method: BenchmarkMethod) -> Option<&MethodScores> {
        self.rows.iter().find(|r| r.method == method)
    }
}

struct PreparedTake {
    name: String,
    capture: WeightCapture,
    tracks: [RegionTrack; 2],
    episodes: [Vec<protocol::Episode>; 2],
    keys: [Vec<usize>; 2],
}

/// Runs the benchmark. `rig` enables the virtual-marker variant of the paper's method;
/// `report` is called with a short message before each step (for a progress bar).
pub fn run_benchmark(
    takes: &[(String, WeightCapture)],
    methods: &[BenchmarkMethod],
    rig: Option<&VirtualMarkerRig>,
    config: &ProtocolConfig,
    report: &mut dyn FnMut(&str),
) -> Result<BenchmarkTable, CaptureError> {
    if takes.len() < 2 {
        return Err(CaptureError::Invalid("leave-one-take-out needs at least two takes".into()));
    }
    if methods.contains(&BenchmarkMethod::PaperVirtualMarkers) && rig.is_none() {
        return Err(CaptureError::Invalid("the virtual-marker paper method needs the character rig".into()));
    }
    let prepared: Vec<PreparedTake> = takes
        .iter()
        .map(|(name, capture)| {
            let tracks = ScoredRegion::ALL.map(|r| RegionTrack::from_capture(capture, r));
            let episodes = [0, 1].map(|k| protocol::movement_episodes(&tracks[k], config));
            let keys = [0, 1].map(|k| protocol::settle_keys(&tracks[k], &episodes[k]));
            PreparedTake { name: name.clone(), capture: capture.clone(), tracks, episodes, keys }
        })
        .collect();
    let options = BuildOptions { protocol: *config, ..BuildOptions::default() };
    let needs = |m: BenchmarkMethod| methods.contains(&m);
    let mut contribution = |source: MarkerSource| -> Result<Vec<TakeContribution>, CaptureError> {
        prepared
            .iter()
            .map(|t| {
                report(&format!("learning from {}", t.name));
                build_take(&t.name, &t.capture, source, &options)
            })
            .collect()
    };
    let weight_contrib = if needs(BenchmarkMethod::PaperWeightSpace) || needs(BenchmarkMethod::LearnedExperts) {
        contribution(MarkerSource::Weights)?
    } else {
        Vec::new()
    };
    let virtual_contrib = match rig {
        Some(rig) if needs(BenchmarkMethod::PaperVirtualMarkers) => contribution(MarkerSource::Virtual(rig))?,
        _ => Vec::new(),
    };
    let library_without = |contribs: &[TakeContribution], held_out: usize| -> TransitionLibrary {
        let others = contribs.iter().enumerate().filter(|(j, _)| *j != held_out).map(|(_, c)| c.clone()).collect();
        TransitionLibrary::assemble("benchmark fold", "", others, None)
    };
    let mut rows: Vec<MethodScores> = methods
        .iter()
        .map(|&m| MethodScores { method: m, per_take: vec![[ErrorSums::default(); 2]; takes.len()], pooled: Default::default(), fallback_intervals: 0 })
        .collect();
    for (i, take) in prepared.iter().enumerate() {
        report(&format!("scoring {}", take.name));
        let weight_lib = (!weight_contrib.is_empty()).then(|| library_without(&weight_contrib, i));
        let virtual_lib = (!virtual_contrib.is_empty()).then(|| library_without(&virtual_contrib, i));
        for region in ScoredRegion::ALL {
            let r = region.index();
            let track = &take.tracks[r];
            let keys = &take.keys[r];
            let pooled_model = needs(BenchmarkMethod::LearnedPooled).then(|| {
                let intervals: Vec<ObservedInterval> = prepared
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .flat_map(|(_, t)| protocol_intervals(&t.capture, region, config))
                    .collect();
                let refs: Vec<&ObservedInterval> = intervals.iter().collect();
                crate::capture::progress_fit::fit_progress_model(region, "pooled", &refs)
            });
            let late_frames = {
                let mut lengths: Vec<usize> = prepared
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != i)
                    .flat_map(|(_, t)| t.episodes[r].iter().map(|e| e.frames()))
                    .collect();
                lengths.sort_unstable();
                lengths.get(lengths.len() / 2).copied().unwrap_or(1).max(1)
            };
            for row in rows.iter_mut() {
                let sums = match row.method {
                    BenchmarkMethod::Linear => protocol::score_track(track, keys, config, &linear),
                    BenchmarkMethod::Smoothstep => protocol::score_track(track, keys, config, &smooth),
                    BenchmarkMethod::LateRamp => {
                        let late = |q: &IntervalQuery, u: &mut [f32]| late_ramp(q.frames, late_frames, u);
                        protocol::score_track(track, keys, config, &late)
                    }
                    BenchmarkMethod::OracleRamp => oracle_ramp(track, keys, &take.episodes[r], config),
                    BenchmarkMethod::PaperVirtualMarkers | BenchmarkMethod::PaperWeightSpace => {
                        let lib = if row.method == BenchmarkMethod::PaperVirtualMarkers { &virtual_lib } else { &weight_lib };
                        let method = LibraryMethod::new(Interpolation::Paper, lib.as_ref());
                        let sums = protocol::score_track(track, keys, config, &method);
                        row.fallback_intervals += method.fallbacks.get();
                        sums
                    }
                    BenchmarkMethod::LearnedExperts => {
                        let method = LibraryMethod::new(Interpolation::Learned, weight_lib.as_ref());
                        let sums = protocol::score_track(track, keys, config, &method);
                        row.fallback_intervals += method.fallbacks.get();
                        sums
                    }
                    BenchmarkMethod::LearnedPooled => {
                        let lib = TransitionLibrary {
                            progress_models: pooled_model.iter().cloned().collect(),
                            ..TransitionLibrary::default()
                        };
                        let method = LibraryMethod::new(Interpolation::Learned, Some(&lib));
                        let sums = protocol::score_track(track, keys, config, &method);
                        row.fallback_intervals += method.fallbacks.get();
                        sums
                    }
                };
                row.per_take[i][r] = sums;
                row.pooled[r].add(&sums);
            }
        }
    }
    Ok(BenchmarkTable { takes: prepared.into_iter().map(|t| t.name).collect(), rows })
}

fn linear(q: &IntervalQuery, u: &mut [f32]) {
    for (k, x) in u.iter_mut().enumerate() {
        *x = k as f32 / q.frames as f32;
    }
}

fn smooth(q: &IntervalQuery, u: &mut [f32]) {
    for (k, x) in u.iter_mut().enumerate() {
        *x = smoothstep(k as f32 / q.frames as f32);
    }
}

fn late_ramp(frames: usize, ramp: usize, u: &mut [f32]) {
    let d = ramp.min(frames);
    for (k, x) in u.iter_mut().enumerate() {
        *x = ((k as f32 - (frames - d) as f32) / d as f32).clamp(0.0, 1.0);
    }
}

fn oracle_ramp(track: &RegionTrack, keys: &[usize], episodes: &[protocol::Episode], config: &ProtocolConfig) -> ErrorSums {
    let mut sums = ErrorSums::default();
    for k in keys.windows(2) {
        let (a, b) = (k[0], k[1]);
        let start = episodes.iter().find(|e| e.end == b).map(|e| e.start.max(a)).unwrap_or(a);
        let ramp = move |_: &IntervalQuery, u: &mut [f32]| {
            for (i, x) in u.iter_mut().enumerate() {
                let t = a + i;
                *x = if t <= start { 0.0 } else { (t - start) as f32 / (b - start) as f32 };
            }
        };
        sums.add(&protocol::score_track(track, &[a, b], config, &ramp));
    }
    sums
}

/// A library-backed interpolation as a protocol method; where the library cannot help it fills
/// linearly and counts the interval, so the benchmark can say so.
struct LibraryMethod<'l> {
    method: Interpolation,
    library: Option<&'l TransitionLibrary>,
    fallbacks: std::cell::Cell<usize>,
}

impl<'l> LibraryMethod<'l> {
    fn new(method: Interpolation, library: Option<&'l TransitionLibrary>) -> Self {
        LibraryMethod { method, library, fallbacks: std::cell::Cell::new(0) }
    }
}

impl ProgressMethod for LibraryMethod<'_> {
    fn fill(&self, q: &IntervalQuery, u: &mut [f32]) {
        let shape = IntervalShape {
            region: q.region,
            seconds: (q.frames as f64 / q.frame_rate) as f32,
            magnitude: q.magnitude(),
            outwardness: q.outwardness(),
        };
        match PreparedInterval::new(self.method, &shape, self.library) {
            Ok(prepared) => prepared.fill(u),
            Err(_) => {
                self.fallbacks.set(self.fallbacks.get() + 1);
                linear(q, u)
            }
        }
    }
}
