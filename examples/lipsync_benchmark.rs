//! Lip-sync benchmark: analyses every file of a manifest without any transcript, writes one
//! Rhubarb-style cue file per id (`OUT/ID.tsv`, 30 fps decisions), prints the five pooled scores
//! of `scoring.md` section 2 (the same numbers as `score_set.py MANIFEST OUT .tsv`) and the
//! speed as a multiple of real time (one thread: decoding, resampling and analysis), and a
//! block-bootstrap interval of `open_r` (how much of the score is the sample).
//!
//! `cargo run --release --example lipsync_benchmark -- --manifest FILE --out DIR [--model FILE]`

use std::path::PathBuf;
use std::time::Instant;

use bevy_sketch_face::lipsync::model::ModelParams;
use bevy_sketch_face::face::MouthShape;
use bevy_sketch_face::lipsync::phones::{phone_openness, shape_openness};
use bevy_sketch_face::lipsync::score::{ScoreAccumulator, parse_phones, pearson, phone_at};
use bevy_sketch_face::lipsync::train::read_manifest;
use bevy_sketch_face::lipsync::{LipSyncTrack, SpeakerCalibration};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Score the lip-sync analysis on a manifest of speech files with phone alignments")]
struct Args {
    /// Manifest of `id<TAB>phones.tsv<TAB>audio.wav` lines (paths relative to it).
    #[arg(long)]
    manifest: PathBuf,
    /// Folder for the cue files.
    #[arg(long)]
    out: PathBuf,
    /// A model file instead of the built-in one.
    #[arg(long)]
    model: Option<PathBuf>,
    /// A speaker calibration (RON) to apply.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Cue frame rate.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Analyse each file this many times for the timing (the cues come from the first run).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Print each file's scores too.
    #[arg(long)]
    per_file: bool,
}

fn fail(message: String) -> ! {
    eprintln!("error: {message}");
    std::process::exit(1);
}

fn main() {
    let args = Args::parse();
    let mut model = match &args.model {
        Some(path) => {
            let bytes = std::fs::read(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
            ModelParams::from_bytes(&bytes).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())))
        }
        None => ModelParams::builtin(),
    };
    if let Some(path) = &args.calibration {
        let calibration = SpeakerCalibration::load(path).unwrap_or_else(|e| fail(format!("{}: {e}", path.display())));
        model = calibration.apply(&model);
    }
    let entries = read_manifest(&args.manifest).unwrap_or_else(|e| fail(e.to_string()));
    std::fs::create_dir_all(&args.out).unwrap_or_else(|e| fail(format!("{}: {e}", args.out.display())));
    let mut pooled = ScoreAccumulator::new(args.fps, 1);
    let mut audio_seconds = 0.0;
    let mut busy = 0.0;
    let (mut spoken, mut jaw, mut blended) = (Vec::new(), Vec::new(), Vec::new());
    for entry in &entries {
        let mut track = None;
        for _ in 0..args.repeat.max(1) {
            let started = Instant::now();
            let t = LipSyncTrack::analyze_wav(&model, &entry.audio)
                .unwrap_or_else(|e| fail(format!("{}: {e}", entry.audio.display())));
            let cues = t.to_cues(args.fps);
            busy += started.elapsed().as_secs_f64();
            audio_seconds += t.duration;
            track.get_or_insert((t, cues));
        }
        let (track, cues) = track.expect("analysed at least once");
        let out = args.out.join(format!("{}.tsv", entry.id));
        cues.save(&out).unwrap_or_else(|e| fail(format!("{}: {e}", out.display())));
        let text = std::fs::read_to_string(&entry.phones).unwrap_or_else(|e| fail(format!("{}: {e}", entry.phones.display())));
        let phones = parse_phones(&text).unwrap_or_else(|e| fail(format!("{}: {e}", entry.phones.display())));
        // score the file as written (two-decimal times), like score_set.py does
        let written = bevy_sketch_face::lipsync::CueTrack::load(&out).unwrap_or_else(|e| fail(e.to_string()));
        pooled.add(&phones, &written.cues);
        // The weights' own quality (scoring.md: report it apart from the argmax scores): the jaw
        // channel, and the openness of the blended shapes, against the spoken phone's openness.
        for k in 0..track.frame_count(args.fps) {
            let t = (k as f64 + 0.5) / args.fps;
            let w = track.weights_at(t);
            spoken.push(phone_openness(phone_at(&phones, t)) as f64);
            jaw.push(w.jaw as f64);
            blended.push(MouthShape::ALL.iter().map(|s| w.shapes[s.index()] * shape_openness(*s)).sum::<f32>() as f64);
        }
        if args.per_file {
            let mut single = ScoreAccumulator::new(args.fps, 1);
            single.add(&phones, &written.cues);
            println!("{} {}", entry.id, single.scores());
        }
    }
    println!("{}", pooled.scores());
    // How much of that is the sample: 1 s blocks, because neighbouring frames are not independent.
    let block = args.fps.round().max(1.0) as usize;
    let goal = bevy_sketch_face::lipsync::train::GOAL[4];
    match pooled.open_r_interval(block, 2000, goal, 1) {
        Some(i) => println!(
            "open_r 95 % interval (block bootstrap, {block}-frame blocks, 2000 resamples): [{:.3}, {:.3}]; share of resamples >= {goal}: {:.3}",
            i.low, i.high, i.share_at_least
        ),
        None => println!("open_r interval: too few frames to resample"),
    }
    println!(
        "weights: jaw channel r = {:.3}, openness of the blended shapes r = {:.3} (against the phone's jaw openness, {} frames)",
        pearson(&jaw, &spoken),
        pearson(&blended, &spoken),
        spoken.len()
    );
    println!(
        "speed: {:.0} x real time ({:.1} s of audio in {:.3} s, one thread, decode + resample + analysis + cues)",
        audio_seconds / busy.max(1e-9),
        audio_seconds,
        busy
    );
}
