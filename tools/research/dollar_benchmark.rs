//! The $1 user-dependent benchmark (the shared protocol, section 1) for the sketch recognizer's two modes
//! and for $1 and Protractor baselines implemented here, on the same splits.
//!
//! ```text
//! cargo run --release --features training --example dollar_benchmark -- --data DIR [--subjects s02,s03,...]
//! ```
//! `DIR` is the data folder (`SKETCH_FACE_DATA`, holding `strokes/dollar1`) or the `dollar1` folder
//! itself; without `--data` the `SKETCH_FACE_DATA` variable is used.
//!
//! Protocol: for each subject U, speed S and T in 1..=9, 100 trials. In one trial, for each of
//! the 16 gestures, U's 10 samples at speed S are shuffled; the first T are templates and one of
//! the other 10 - T, drawn at random, is the candidate. A fresh recognizer is loaded with the
//! 16 x T templates and classifies the 16 candidates; accuracy = hits / 1600. The splits come from
//! one fixed seed (ChaCha8, seeded per subject, speed and T, so a subset of subjects gets the same
//! splits) and are shared by all recognizers. Each sample's features are computed once (they are
//! a pure function of the stroke); every trial builds its recognizers afresh from them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Parser;
use rand::{RngExt, SeedableRng, seq::SliceRandom};
use rand_chacha::ChaCha8Rng;
use bevy_sketch_face::sketch::dollar_log::{self, GestureLog};
use bevy_sketch_face::sketch::{
    BestSettings, ClosedMatch, MatchSettings, RecognitionMode, StrokeDescriptor, TemplateMatcher,
};
use bevy_sketch_face::sketch::Stroke;
use bevy_sketch_face::sketch::constants as tuning;

#[derive(Parser, Debug)]
#[command(about = "The $1 user-dependent protocol (the shared protocol, section 1)")]
struct Args {
    /// Data folder (holding strokes/dollar1) or the dollar1 folder; default $SKETCH_FACE_DATA.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Subjects, comma-separated (s01-pilot is for choosing constants only).
    #[arg(long, default_value = "s02,s03,s04,s05,s06", value_delimiter = ',')]
    subjects: Vec<String>,
    /// Trials per subject, speed and T.
    #[arg(long, default_value_t = 100)]
    trials: usize,
    /// Seed of the splits.
    #[arg(long, default_value_t = 20070101)]
    seed: u64,
    /// Recognizers to run, comma-separated: paper, best, dollar1, protractor.
    #[arg(long, default_value = "paper,best,dollar1,protractor", value_delimiter = ',')]
    recognizers: Vec<String>,
    /// Largest T.
    #[arg(long, default_value_t = 9)]
    max_t: usize,
    /// Best mode: resampled points of the point cue (default: the library's).
    #[arg(long)]
    best_points: Option<usize>,
    /// Best mode: warping band half-width.
    #[arg(long)]
    best_band: Option<usize>,
    /// Best mode: direction weight.
    #[arg(long)]
    best_direction: Option<f32>,
    /// Best mode: weight of the paper's distance.
    #[arg(long)]
    best_paper: Option<f32>,
    /// Best mode: how closed strokes are compared: off, canonical, shifts (default: the library's).
    #[arg(long)]
    best_closed: Option<String>,
    /// Best mode: stored orientations per label that are warped (0: all).
    #[arg(long)]
    best_refine: Option<usize>,
    /// Best mode: a label's distance is the mean of its this many nearest templates.
    #[arg(long)]
    best_nearest: Option<usize>,
    /// Best mode: one more neighbour per this many templates of a label (0: always --best-nearest).
    #[arg(long)]
    best_per_nearest: Option<usize>,
    /// Best mode: largest end gap (fraction of the path length) of a closed stroke.
    #[arg(long)]
    best_closed_gap: Option<f32>,
    /// Match strokes in their drawn direction only (the library accepts both by default).
    #[arg(long)]
    one_direction: bool,
    /// The user-independent protocol instead: templates from other people (--template-subjects),
    /// candidates from `--subjects`; a candidate subject is never among its own template subjects
    /// (leave-one-subject-out when both lists are the same, the default).
    #[arg(long)]
    user_independent: bool,
    /// User-independent: the subjects whose samples are templates (default: the same as --subjects).
    #[arg(long, value_delimiter = ',')]
    template_subjects: Option<Vec<String>>,
    /// User-independent: random template draws per T (T = "all" is drawn once).
    #[arg(long, default_value_t = 10)]
    ui_trials: usize,
    /// Penalty of a match against a reversed template (default: the library's).
    #[arg(long)]
    reverse_penalty: Option<f32>,
    /// Skip the timing section.
    #[arg(long)]
    no_timing: bool,
    /// Also print the most frequent confusions of each recognizer (true -> predicted).
    #[arg(long)]
    confusions: bool,
}

const SPEEDS: [&str; 3] = ["slow", "medium", "fast"];
const SAMPLES_PER_GESTURE: usize = 10;

/// One subject's samples at one speed, grouped by gesture (sorted by name).
struct SampleSet {
    gestures: Vec<String>,
    /// `samples[g][k]`
    samples: Vec<Vec<Stroke>>,
}

fn load_set(dir: &Path) -> Result<SampleSet, String> {
    let logs: Vec<GestureLog> = dollar_log::load_gesture_folder(dir).map_err(|e| e.to_string())?;
    let mut by_gesture: BTreeMap<String, Vec<(u32, Stroke)>> = BTreeMap::new();
    for log in logs {
        by_gesture
            .entry(log.gesture)
            .or_default()
            .push((log.number, log.stroke));
    }
    let mut set = SampleSet {
        gestures: Vec::new(),
        samples: Vec::new(),
    };
    for (name, mut samples) in by_gesture {
        if samples.len() != SAMPLES_PER_GESTURE {
            return Err(format!(
                "{}: gesture {name} has {} samples, expected 10",
                dir.display(),
                samples.len()
            ));
        }
        samples.sort_by_key(|s| s.0);
        set.gestures.push(name);
        set.samples.push(samples.into_iter().map(|s| s.1).collect());
    }
    Ok(set)
}

// ---------------------------------------------------------------------------------------------
// Baselines, after the published pseudocode.

mod baselines {
    use super::*;

    pub type P = [f64; 2];

    fn resample(stroke: &Stroke, n: usize) -> Vec<P> {
        stroke
            .resample_unit(n)
            .expect("benchmark strokes are valid")
            .iter()
            .map(|p| [p.x, p.y])
            .collect()
    }

    fn centroid(points: &[P]) -> P {
        let n = points.len() as f64;
        let s = points.iter().fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n, s[1] / n]
    }

    fn rotate(points: &[P], angle: f64) -> Vec<P> {
        let c = centroid(points);
        let (s, co) = angle.sin_cos();
        points
            .iter()
            .map(|p| {
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                [dx * co - dy * s + c[0], dx * s + dy * co + c[1]]
            })
            .collect()
    }

    /// $1 (Wobbrock et al. 2007): 64 points, rotate to the indicative angle, scale to a 250 square
    /// (non-uniformly), centroid to origin; golden-section search over +-45 degrees to 2 degrees.
    pub const DOLLAR_POINTS: usize = 64;
    pub const DOLLAR_SQUARE: f64 = 250.0;
    pub const DOLLAR_RANGE_DEG: f64 = 45.0;
    pub const DOLLAR_PRECISION_DEG: f64 = 2.0;

    pub fn dollar_prepare(stroke: &Stroke) -> Vec<P> {
        let pts = resample(stroke, DOLLAR_POINTS);
        let c = centroid(&pts);
        let indicative = (c[1] - pts[0][1]).atan2(c[0] - pts[0][0]);
        let pts = rotate(&pts, -indicative);
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in &pts {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let w = (hi[0] - lo[0]).max(1e-9);
        let h = (hi[1] - lo[1]).max(1e-9);
        let pts: Vec<P> = pts
            .iter()
            .map(|p| [p[0] * DOLLAR_SQUARE / w, p[1] * DOLLAR_SQUARE / h])
            .collect();
        let c = centroid(&pts);
        pts.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect()
    }

    fn path_distance(a: &[P], b: &[P]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
            .sum::<f64>()
            / a.len() as f64
    }

    fn distance_at_angle(candidate: &[P], template: &[P], angle: f64) -> f64 {
        path_distance(&rotate(candidate, angle), template)
    }

    pub fn dollar_distance(candidate: &[P], template: &[P]) -> f64 {
        let phi = 0.5 * (-1.0 + 5f64.sqrt());
        let (mut a, mut b) = (-DOLLAR_RANGE_DEG.to_radians(), DOLLAR_RANGE_DEG.to_radians());
        let threshold = DOLLAR_PRECISION_DEG.to_radians();
        let mut x1 = phi * a + (1.0 - phi) * b;
        let mut f1 = distance_at_angle(candidate, template, x1);
        let mut x2 = (1.0 - phi) * a + phi * b;
        let mut f2 = distance_at_angle(candidate, template, x2);
        while (b - a).abs() > threshold {
            if f1 < f2 {
                b = x2;
                x2 = x1;
                f2 = f1;
                x1 = phi * a + (1.0 - phi) * b;
                f1 = distance_at_angle(candidate, template, x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = (1.0 - phi) * a + phi * b;
                f2 = distance_at_angle(candidate, template, x2);
            }
        }
        f1.min(f2)
    }

    /// Protractor (Li 2010): 16 points, centroid to origin, rotated to the indicative angle
    /// (orientation-invariant variant), unit vector; closed-form optimal rotation.
    pub const PROTRACTOR_POINTS: usize = 16;

    pub fn protractor_prepare(stroke: &Stroke) -> Vec<f64> {
        let pts = resample(stroke, PROTRACTOR_POINTS);
        let c = centroid(&pts);
        let pts: Vec<P> = pts.iter().map(|p| [p[0] - c[0], p[1] - c[1]]).collect();
        let indicative = pts[0][1].atan2(pts[0][0]);
        let (s, co) = (-indicative).sin_cos();
        let mut v: Vec<f64> = pts
            .iter()
            .flat_map(|p| [p[0] * co - p[1] * s, p[0] * s + p[1] * co])
            .collect();
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-12);
        v.iter_mut().for_each(|x| *x /= norm);
        v
    }

    pub fn protractor_distance(a: &[f64], b: &[f64]) -> f64 {
        let (mut dot, mut cross) = (0.0, 0.0);
        for i in (0..a.len()).step_by(2) {
            dot += a[i] * b[i] + a[i + 1] * b[i + 1];
            cross += a[i] * b[i + 1] - a[i + 1] * b[i];
        }
        let angle = (cross / dot).atan();
        (dot * angle.cos() + cross * angle.sin()).clamp(-1.0, 1.0).acos()
    }
}

// ---------------------------------------------------------------------------------------------

/// A recognizer under test: per-sample features, then fresh per-trial template sets.
enum Recognizer {
    Sketch {
        name: &'static str,
        settings: MatchSettings,
    },
    Dollar,
    Protractor,
}

#[expect(clippy::large_enum_variant, reason = "a few per subject, built once")]
enum Prepared {
    Sketch(StrokeDescriptor),
    Dollar(Vec<baselines::P>),
    Protractor(Vec<f64>),
}

enum Model<'a> {
    Sketch(TemplateMatcher<usize>),
    Points(Vec<(usize, &'a Prepared)>),
}

impl Recognizer {
    fn name(&self) -> &'static str {
        match self {
            Recognizer::Sketch { name, .. } => name,
            Recognizer::Dollar => "$1",
            Recognizer::Protractor => "Protractor",
        }
    }

    fn prepare(&self, stroke: &Stroke) -> Prepared {
        match self {
            Recognizer::Sketch { settings, .. } => Prepared::Sketch(
                StrokeDescriptor::new(stroke, settings).expect("benchmark strokes are valid"),
            ),
            Recognizer::Dollar => Prepared::Dollar(baselines::dollar_prepare(stroke)),
            Recognizer::Protractor => Prepared::Protractor(baselines::protractor_prepare(stroke)),
        }
    }

    /// A fresh recognizer loaded with the templates (registration happens here). `own`: the
    /// candidate's own strokes (user-dependent), registered as the library registers a user's
    /// profile templates (closed ones keep their start, `StrokeDescriptor::keeping_start`);
    /// else other people's (user-independent), registered as the default profile's (any start).
    fn load<'a>(&self, templates: &[(usize, &'a Prepared)], own: bool) -> Model<'a> {
        match self {
            Recognizer::Sketch { settings, .. } => {
                let mut m = TemplateMatcher::new(*settings);
                for (label, p) in templates {
                    if let Prepared::Sketch(d) = p {
                        let d = if own { d.clone().keeping_start() } else { d.clone() };
                        m.add_descriptor(*label, d);
                    }
                }
                Model::Sketch(m)
            }
            _ => Model::Points(templates.to_vec()),
        }
    }

    fn classify(&self, model: &Model, candidate: &Prepared) -> usize {
        match (model, candidate) {
            (Model::Sketch(m), Prepared::Sketch(d)) => m.classify(d).expect("templates loaded"),
            (Model::Points(t), Prepared::Dollar(c)) => nearest(t, |p| match p {
                Prepared::Dollar(q) => baselines::dollar_distance(c, q),
                _ => f64::INFINITY,
            }),
            (Model::Points(t), Prepared::Protractor(c)) => nearest(t, |p| match p {
                Prepared::Protractor(q) => baselines::protractor_distance(c, q),
                _ => f64::INFINITY,
            }),
            _ => unreachable!("model and candidate come from the same recognizer"),
        }
    }
}

fn nearest(templates: &[(usize, &Prepared)], distance: impl Fn(&Prepared) -> f64) -> usize {
    let mut best = (f64::INFINITY, usize::MAX);
    for (label, p) in templates {
        let d = distance(p);
        if d < best.0 {
            best = (d, *label);
        }
    }
    best.1
}

/// Seed of one (subject, speed, T) block: FNV-1a of the names mixed with the base seed.
fn block_seed(seed: u64, subject: &str, speed: &str, t: usize) -> u64 {
    let mut h: u64 = 0xcbf29ce484222325 ^ seed;
    for b in subject
        .bytes()
        .chain([0u8])
        .chain(speed.bytes())
        .chain([0u8, t as u8])
    {
        h ^= b as u64;
        h = h.wrapping_mul(0x100000001b3);
    }
    h
}

/// One trial's split: per gesture, the template indices and the candidate index.
struct Split {
    templates: Vec<Vec<usize>>,
    candidates: Vec<usize>,
}

fn make_splits(rng: &mut ChaCha8Rng, gestures: usize, t: usize, trials: usize) -> Vec<Split> {
    (0..trials)
        .map(|_| {
            let mut templates = Vec::with_capacity(gestures);
            let mut candidates = Vec::with_capacity(gestures);
            for _ in 0..gestures {
                let mut order: Vec<usize> = (0..SAMPLES_PER_GESTURE).collect();
                order.shuffle(rng);
                templates.push(order[..t].to_vec());
                candidates.push(order[t + rng.random_range(0..SAMPLES_PER_GESTURE - t)]);
            }
            Split {
                templates,
                candidates,
            }
        })
        .collect()
}

fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (mean, var.sqrt())
}

/// The best mode's settings, as both protocols print them.
fn describe_best(best: &BestSettings) -> String {
    format!(
        "points {}, band {}, direction weight {}, paper weight {}, closed {:?} (gap {}), refine {}, nearest per label {} (one per {} templates)",
        best.points,
        best.band,
        best.direction_weight,
        best.paper_weight,
        best.closed,
        best.closed_gap,
        best.refine_per_label,
        best.nearest_per_label,
        best.templates_per_nearest
    )
}

fn main() {
    let args = Args::parse();
    let data = args
        .data
        .clone()
        .or_else(|| std::env::var_os("SKETCH_FACE_DATA").map(PathBuf::from))
        .unwrap_or_else(|| {
            eprintln!("error: give --data DIR or set SKETCH_FACE_DATA");
            std::process::exit(2)
        });
    let root = if data.join("strokes/dollar1").is_dir() {
        data.join("strokes/dollar1")
    } else {
        data.clone()
    };

    let mut best = BestSettings::default();
    if let Some(v) = args.best_points {
        best.points = v;
    }
    if let Some(v) = args.best_band {
        best.band = v;
    }
    if let Some(v) = args.best_direction {
        best.direction_weight = v;
    }
    if let Some(v) = args.best_paper {
        best.paper_weight = v;
    }
    if let Some(v) = &args.best_closed {
        best.closed = match v.as_str() {
            "off" => ClosedMatch::Off,
            "canonical" => ClosedMatch::CanonicalStart,
            "shifts" => ClosedMatch::AllShifts,
            other => {
                eprintln!("error: unknown --best-closed {other:?} (off, canonical, shifts)");
                std::process::exit(2)
            }
        };
    }
    if let Some(v) = args.best_refine {
        best.refine_per_label = v;
    }
    if let Some(v) = args.best_nearest {
        best.nearest_per_label = v;
    }
    if let Some(v) = args.best_per_nearest {
        best.templates_per_nearest = v;
    }
    if let Some(v) = args.best_closed_gap {
        best.closed_gap = v;
    }
    let sketch_settings = |mode| {
        let mut s = MatchSettings::new(mode);
        s.either_direction = !args.one_direction;
        s.best = best;
        if let Some(p) = args.reverse_penalty {
            s.reverse_penalty = p;
        }
        s
    };
    let shown = sketch_settings(RecognitionMode::Best);
    let recognizers: Vec<Recognizer> = args
        .recognizers
        .iter()
        .map(|r| match r.as_str() {
            "paper" => Recognizer::Sketch {
                name: "paper",
                settings: sketch_settings(RecognitionMode::Paper),
            },
            "best" => Recognizer::Sketch {
                name: "best",
                settings: sketch_settings(RecognitionMode::Best),
            },
            "dollar1" => Recognizer::Dollar,
            "protractor" => Recognizer::Protractor,
            other => {
                eprintln!("error: unknown recognizer {other:?} (paper, best, dollar1, protractor)");
                std::process::exit(2)
            }
        })
        .collect();

    if args.user_independent {
        user_independent(&args, &root, &recognizers, &best);
        return;
    }
    println!("# $1 user-dependent benchmark (the shared protocol, section 1)");
    println!("data: {}", root.display());
    println!(
        "subjects: {}   speeds: {}   trials per (subject, speed, T): {}   seed: {}",
        args.subjects.join(","),
        SPEEDS.join(","),
        args.trials,
        args.seed
    );
    println!("constants:");
    println!(
        "  sketch: analysis points {}, histogram bins {}, neighbour weight {}, bend min turn {:.1} deg, parameter corrections {}",
        tuning::ANALYSIS_POINTS,
        tuning::HISTOGRAM_BINS,
        tuning::NEIGHBOUR_WEIGHT,
        tuning::BEND_MIN_TURN.to_degrees(),
        tuning::PARAMETER_CORRECTIONS
    );
    println!(
        "  sketch: corner window {} / closed {} pts, corner angle {:.0} / closed {:.0} deg, close gap {}, closed smoothing {}",
        tuning::CORNER_WINDOW,
        tuning::CLOSED_CORNER_WINDOW,
        tuning::CORNER_ANGLE.to_degrees(),
        tuning::CLOSED_CORNER_ANGLE.to_degrees(),
        tuning::CLOSE_GAP,
        tuning::CLOSED_SMOOTHING
    );
    println!(
        "  sketch: wavy >= {} beyond {:.0} deg, jagged >= {} beyond {:.0} deg; penalties coarse {} detail {} corners {}, histogram weight {}",
        tuning::WAVY_SHARE,
        tuning::WAVY_ANGLE.to_degrees(),
        tuning::JAGGED_SHARE,
        tuning::JAGGED_ANGLE.to_degrees(),
        tuning::COARSE_CLASS_PENALTY,
        tuning::DETAIL_CLASS_PENALTY,
        tuning::CORNER_CLASS_PENALTY,
        tuning::HISTOGRAM_WEIGHT
    );
    println!(
        "  best: {}; either direction: {}, reverse penalty {}",
        describe_best(&best),
        shown.either_direction,
        shown.reverse_penalty
    );
    println!(
        "  $1: {} points, {} square, +-{} deg golden section to {} deg; Protractor: {} points, closed-form rotation",
        baselines::DOLLAR_POINTS,
        baselines::DOLLAR_SQUARE,
        baselines::DOLLAR_RANGE_DEG,
        baselines::DOLLAR_PRECISION_DEG,
        baselines::PROTRACTOR_POINTS
    );

    let ts: Vec<usize> = (1..=args.max_t.min(SAMPLES_PER_GESTURE - 1)).collect();
    // acc[recognizer][speed][t] = per-subject accuracies
    let mut acc = vec![vec![vec![Vec::new(); ts.len()]; SPEEDS.len()]; recognizers.len()];
    let mut timing_set: Option<SampleSet> = None;
    let mut confusions: Vec<BTreeMap<(String, String), usize>> = vec![BTreeMap::new(); recognizers.len()];
    let started = Instant::now();
    for subject in &args.subjects {
        for (si, speed) in SPEEDS.iter().enumerate() {
            let dir = root.join(subject).join(speed);
            let set = load_set(&dir).unwrap_or_else(|e| {
                eprintln!("error: {e}");
                std::process::exit(1)
            });
            let prepared: Vec<Vec<Vec<Prepared>>> = recognizers
                .iter()
                .map(|r| {
                    set.samples
                        .iter()
                        .map(|g| g.iter().map(|s| r.prepare(s)).collect())
                        .collect()
                })
                .collect();
            for (ti, &t) in ts.iter().enumerate() {
                let mut rng = ChaCha8Rng::seed_from_u64(block_seed(args.seed, subject, speed, t));
                let splits = make_splits(&mut rng, set.gestures.len(), t, args.trials);
                for (ri, r) in recognizers.iter().enumerate() {
                    let mut hits = 0usize;
                    let mut total = 0usize;
                    for split in &splits {
                        let templates: Vec<(usize, &Prepared)> = split
                            .templates
                            .iter()
                            .enumerate()
                            .flat_map(|(g, idx)| idx.iter().map(move |&k| (g, k)))
                            .map(|(g, k)| (g, &prepared[ri][g][k]))
                            .collect();
                        let model = r.load(&templates, true);
                        for (g, &k) in split.candidates.iter().enumerate() {
                            let got = r.classify(&model, &prepared[ri][g][k]);
                            hits += (got == g) as usize;
                            if got != g && args.confusions {
                                *confusions[ri]
                                    .entry((
                                        format!("{speed} {}", set.gestures[g]),
                                        set.gestures[got].clone(),
                                    ))
                                    .or_default() += 1;
                            }
                            total += 1;
                        }
                    }
                    acc[ri][si][ti].push(hits as f64 / total as f64);
                }
            }
            if timing_set.is_none() && *speed == "medium" {
                timing_set = Some(set);
            }
        }
        eprintln!("  {subject} done ({:.0} s)", started.elapsed().as_secs_f64());
    }

    println!();
    println!("## Accuracy (%), mean over subjects +- sd over subjects");
    for (si, speed) in SPEEDS
        .iter()
        .enumerate()
        .map(|(i, s)| (Some(i), *s))
        .chain([(None, "pooled")])
    {
        println!();
        println!("### {speed}");
        print!("| recognizer |");
        for t in &ts {
            print!(" T={t} |");
        }
        println!();
        print!("|---|");
        for _ in &ts {
            print!("---|");
        }
        println!();
        for (ri, r) in recognizers.iter().enumerate() {
            print!("| {} |", r.name());
            for (ti, _) in ts.iter().enumerate() {
                let per_subject: Vec<f64> = match si {
                    Some(si) => acc[ri][si][ti].clone(),
                    None => (0..args.subjects.len())
                        .map(|u| {
                            (0..SPEEDS.len()).map(|s| acc[ri][s][ti][u]).sum::<f64>() / SPEEDS.len() as f64
                        })
                        .collect(),
                };
                let (m, sd) = mean_sd(&per_subject);
                print!(" {:.2} +-{:.2} |", 100.0 * m, 100.0 * sd);
            }
            println!();
        }
    }

    if args.confusions {
        println!();
        println!("## Most frequent confusions (all T pooled)");
        for (ri, r) in recognizers.iter().enumerate() {
            let mut list: Vec<_> = confusions[ri].iter().collect();
            list.sort_by(|a, b| b.1.cmp(a.1));
            let text: Vec<String> = list
                .iter()
                .take(12)
                .map(|((a, b), n)| format!("{a}->{b} {n}"))
                .collect();
            println!("{}: {}", r.name(), text.join(", "));
        }
    }
    if args.no_timing {
        return;
    }
    let Some(set) = timing_set else { return };
    println!();
    println!(
        "## Time of one classification (warm, release; describes the raw candidate stroke, then matches; no parsing)"
    );
    println!(
        "subject {}, medium speed; per classification of the 16 gestures' last samples, fastest of 7 batches of 10",
        args.subjects[0]
    );
    print!("| recognizer |");
    for t in &ts {
        print!(" {} tpl |", 16 * t);
    }
    println!();
    print!("|---|");
    for _ in &ts {
        print!("---|");
    }
    println!();
    for r in &recognizers {
        print!("| {} |", r.name());
        for &t in &ts {
            let prepared: Vec<Vec<Prepared>> = set
                .samples
                .iter()
                .map(|g| g[..t].iter().map(|s| r.prepare(s)).collect())
                .collect();
            let templates: Vec<(usize, &Prepared)> = prepared
                .iter()
                .enumerate()
                .flat_map(|(g, ps)| ps.iter().map(move |p| (g, p)))
                .collect();
            let model = r.load(&templates, true);
            let candidates: Vec<&Stroke> = set.samples.iter().map(|g| &g[SAMPLES_PER_GESTURE - 1]).collect();
            let run = |reps: usize| {
                let mut sink = 0usize;
                for _ in 0..reps {
                    for c in &candidates {
                        sink = sink.wrapping_add(r.classify(&model, &r.prepare(c)));
                    }
                }
                sink
            };
            std::hint::black_box(run(2));
            // Fastest of several batches: the least disturbed by other work on the machine.
            let reps = 10;
            let mut best = f64::INFINITY;
            for _ in 0..7 {
                let start = Instant::now();
                std::hint::black_box(run(reps));
                best = best.min(start.elapsed().as_secs_f64());
            }
            let us = best * 1e6 / (reps * candidates.len()) as f64;
            print!(" {us:.1} us |");
        }
        println!();
    }
}

// ---------------------------------------------------------------------------------------------
// The user-independent protocol.

/// Every sample of one subject (all speeds), grouped by gesture: `samples[g]` holds the 30
/// samples of gesture `g` (slow, medium, fast).
struct SubjectSet {
    gestures: Vec<String>,
    samples: Vec<Vec<Stroke>>,
}

fn load_subject(root: &Path, subject: &str) -> SubjectSet {
    let mut out = SubjectSet {
        gestures: Vec::new(),
        samples: Vec::new(),
    };
    for speed in SPEEDS {
        let set = load_set(&root.join(subject).join(speed)).unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(1)
        });
        if out.gestures.is_empty() {
            out.gestures = set.gestures.clone();
            out.samples = vec![Vec::new(); set.gestures.len()];
        }
        if set.gestures != out.gestures {
            eprintln!("error: {subject} {speed}: the gestures differ from the other speeds'");
            std::process::exit(1)
        }
        for (g, samples) in set.samples.into_iter().enumerate() {
            out.samples[g].extend(samples);
        }
    }
    out
}

/// Templates from other people, candidates from a new user (module doc of this section in
/// README): for each candidate subject C, the template subjects other than C give T samples per
/// gesture each (T in 1..=9, drawn at random from their 30 samples of all speeds; `ui_trials`
/// draws per T, seeded per C and T) or all 30 ("all", one draw); every sample of C (480: 16
/// gestures x 10 x 3 speeds) is a candidate. Accuracy is pooled over candidate subjects, speeds
/// and draws. Every recognizer sees the same draws.
fn user_independent(args: &Args, root: &Path, recognizers: &[Recognizer], best: &BestSettings) {
    let candidates = &args.subjects;
    let template_subjects = args.template_subjects.clone().unwrap_or_else(|| candidates.clone());
    println!("# $1 user-independent benchmark (templates from other people)");
    println!("data: {}", root.display());
    println!(
        "candidate subjects: {}   template subjects: {}   draws per T: {}   seed: {}",
        candidates.join(","),
        template_subjects.join(","),
        args.ui_trials,
        args.seed
    );
    println!("best: {}", describe_best(best));
    let mut names: Vec<String> = candidates.clone();
    for s in &template_subjects {
        if !names.contains(s) {
            names.push(s.clone());
        }
    }
    let sets: BTreeMap<String, SubjectSet> = names.iter().map(|s| (s.clone(), load_subject(root, s))).collect();
    let gestures = sets[&names[0]].gestures.clone();
    for (name, set) in &sets {
        if set.gestures != gestures {
            eprintln!("error: {name} has other gestures than {}", names[0]);
            std::process::exit(1)
        }
    }
    let per_subject = SPEEDS.len() * SAMPLES_PER_GESTURE;
    // prepared[recognizer][subject][gesture][k]
    let started = Instant::now();
    let prepared: Vec<BTreeMap<&String, Vec<Vec<Prepared>>>> = recognizers
        .iter()
        .map(|r| {
            sets.iter()
                .map(|(name, set)| {
                    (name, set.samples.iter().map(|g| g.iter().map(|s| r.prepare(s)).collect()).collect())
                })
                .collect()
        })
        .collect();
    // Column k: T = k + 1 for k < 9, then "all".
    let columns: Vec<Option<usize>> = (1..=9).map(Some).chain([None]).collect();
    // hits[recognizer][column], total[column]
    let mut hits = vec![vec![0usize; columns.len()]; recognizers.len()];
    let mut totals = vec![0usize; columns.len()];
    // hits_by_subject[recognizer][subject][column]
    let mut by_subject = vec![vec![vec![0usize; columns.len()]; candidates.len()]; recognizers.len()];
    let mut totals_by_subject = vec![vec![0usize; columns.len()]; candidates.len()];
    let mut confusions: Vec<BTreeMap<(String, String), usize>> = vec![BTreeMap::new(); recognizers.len()];
    for (ci, candidate) in candidates.iter().enumerate() {
        let others: Vec<&String> = template_subjects.iter().filter(|s| *s != candidate).collect();
        if others.is_empty() {
            eprintln!("error: candidate {candidate} has no other template subject");
            std::process::exit(2)
        }
        for (col, t) in columns.iter().enumerate() {
            let draws = if t.is_some() { args.ui_trials } else { 1 };
            let mut rng = ChaCha8Rng::seed_from_u64(block_seed(args.seed, candidate, "user-independent", t.unwrap_or(0)));
            for _ in 0..draws {
                // (subject, gesture, sample index) of the templates
                let mut chosen: Vec<(&String, usize, usize)> = Vec::new();
                for s in &others {
                    for g in 0..gestures.len() {
                        let mut order: Vec<usize> = (0..per_subject).collect();
                        if let Some(t) = t {
                            order.shuffle(&mut rng);
                            order.truncate(*t);
                        }
                        chosen.extend(order.into_iter().map(|k| (*s, g, k)));
                    }
                }
                for (ri, r) in recognizers.iter().enumerate() {
                    let templates: Vec<(usize, &Prepared)> =
                        chosen.iter().map(|&(s, g, k)| (g, &prepared[ri][s][g][k])).collect();
                    let model = r.load(&templates, false);
                    for (g, samples) in prepared[ri][candidate].iter().enumerate() {
                        for (k, c) in samples.iter().enumerate() {
                            let got = r.classify(&model, c);
                            let hit = (got == g) as usize;
                            hits[ri][col] += hit;
                            by_subject[ri][ci][col] += hit;
                            if got != g && args.confusions && t.is_none() {
                                *confusions[ri]
                                    .entry((
                                        format!("{candidate} {} {}", SPEEDS[k / SAMPLES_PER_GESTURE], gestures[g]),
                                        gestures[got].clone(),
                                    ))
                                    .or_default() += 1;
                            }
                        }
                    }
                }
                let n = gestures.len() * per_subject;
                totals[col] += n;
                totals_by_subject[ci][col] += n;
            }
        }
        eprintln!("  candidate {candidate} done ({:.0} s)", started.elapsed().as_secs_f64());
    }
    let header = |what: &str| {
        print!("| {what} |");
        for t in &columns {
            match t {
                Some(t) => print!(" T={t} |"),
                None => print!(" all |"),
            }
        }
        println!();
        print!("|---|");
        for _ in &columns {
            print!("---|");
        }
        println!();
    };
    println!();
    println!("## Accuracy (%) per candidate subject");
    for (ri, r) in recognizers.iter().enumerate() {
        println!();
        println!("### {}", r.name());
        header("candidate");
        for (ci, c) in candidates.iter().enumerate() {
            print!("| {c} |");
            for col in 0..columns.len() {
                print!(" {:.2} |", 100.0 * by_subject[ri][ci][col] as f64 / totals_by_subject[ci][col] as f64);
            }
            println!();
        }
    }
    if args.confusions {
        println!();
        println!("## Most frequent confusions with all templates (candidate speed gesture -> predicted)");
        for (ri, r) in recognizers.iter().enumerate() {
            let mut list: Vec<_> = confusions[ri].iter().collect();
            list.sort_by(|a, b| b.1.cmp(a.1));
            let text: Vec<String> = list.iter().take(15).map(|((a, b), n)| format!("{a}->{b} {n}")).collect();
            println!("{}: {}", r.name(), text.join(", "));
        }
    }
    println!();
    println!("## Accuracy (%), pooled over candidate subjects, speeds and draws");
    header("recognizer");
    for (ri, r) in recognizers.iter().enumerate() {
        print!("| {} |", r.name());
        for col in 0..columns.len() {
            print!(" {:.2} |", 100.0 * hits[ri][col] as f64 / totals[col] as f64);
        }
        println!();
    }
    println!();
    for (ri, r) in recognizers.iter().enumerate() {
        let cells: Vec<String> = columns
            .iter()
            .enumerate()
            .map(|(col, t)| {
                let a = 100.0 * hits[ri][col] as f64 / totals[col] as f64;
                match t {
                    Some(t) => format!("T={t} {a:.2} %"),
                    None => format!("all {a:.2} %"),
                }
            })
            .collect();
        println!("user-independent {}: {}", r.name(), cells.join(" "));
    }
}
