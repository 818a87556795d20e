//! `gaze_benchmark`: leave one take out over the four shared Live Link Face takes; KS distance
//! between generated and real inter-saccade interval, amplitude and fixation duration for the
//! learned model, Eyes Alive and the random baseline. Extra takes given as arguments are scored
//! by a model learned from the shared takes only.
//!
//! `SKETCH_FACE_DATA=../shared/data cargo run --release --no-default-features --features training --example gaze_benchmark -- [--write-model assets/gaze/default.gaze.ron] [EXTRA.csv ...]`

use std::sync::Arc;

use bevy_sketch_face::capture::read_live_link_face;

use bevy_sketch_face::gaze::bench::{self, BenchConfig, KsTriple, TakeScore};
use bevy_sketch_face::gaze::detect_saccades;
use bevy_sketch_face::gaze::EyeTrack;
use bevy_sketch_face::rig::LOOK_WEIGHT_NAMES;

const TAKES: [&str; 4] = ["S07-001", "S88-001", "alex_rom_3", "apfel"];

fn load(path: &std::path::Path) -> Result<EyeTrack, String> {
    let capture = read_live_link_face(path).map_err(|e| e.to_string())?;
    EyeTrack::from_channels(&capture.channel_names, &capture.times, &capture.weights, &capture.valid).map_err(|e| format!("{}: {e}", path.display()))
}

fn main() {
    let Some(root) = std::env::var_os("SKETCH_FACE_DATA") else {
        println!("gaze_benchmark skipped: SKETCH_FACE_DATA unset");
        return;
    };
    if let Err(e) = run(std::path::Path::new(&root)) {
        eprintln!("gaze_benchmark: {e}");
        std::process::exit(1);
    }
}

fn run(root: &std::path::Path) -> Result<(), String> {
    let dir = root.join("capture").join("livelinkface");
    let mut takes = Vec::new();
    for t in TAKES {
        takes.push((t.to_string(), load(&dir.join(format!("{t}.csv")))?));
    }
    let cfg = BenchConfig::default();
    println!("{}", cfg.detector.describe());
    println!(
        "eye angles: radians (capture range {:.2}..{:.2} rad); generated tracks: {} replicates per take at the take's frame times",
        takes.iter().flat_map(|t| t.1.left.iter().map(|a| a[0])).fold(f32::INFINITY, f32::min),
        takes.iter().flat_map(|t| t.1.left.iter().map(|a| a[0])).fold(f32::NEG_INFINITY, f32::max),
        cfg.replicates
    );
    for (name, t) in &takes {
        let ev = detect_saccades(t, &cfg.detector).map_err(|e| format!("{name}: {e}"))?;
        let invalid = t.valid.iter().filter(|v| !**v).count();
        let talking = t.modes.as_ref().map_or(0, |m| m.iter().filter(|m| **m == bevy_sketch_face::gaze::GazeMode::Talking).count());
        println!(
            "take {name}: {} frames ({invalid} tracking losses), {:.1} s valid, {} saccades ({:.2}/s), {} intervals, {} fixations, talking {:.0}% of frames",
            t.len(),
            ev.valid_seconds,
            ev.saccades.len(),
            ev.saccades.len() as f64 / ev.valid_seconds,
            ev.intervals_s.len(),
            ev.fixations_s.len(),
            100.0 * talking as f64 / t.len() as f64
        );
    }
    let report = bench::leave_one_take_out(&takes, &cfg).map_err(|e| e.to_string())?;
    for f in &report.folds {
        println!("fold {} (chosen by inner leave-one-out: {})", f.score.name, f.chosen.name());
        for (opt, ks, sum) in &f.inner {
            println!("  inner {:<22} ks {} sum {:.3}", opt.name(), ks.slash(), sum);
        }
        for (opt, ks) in &f.outer_all {
            println!("  outer {:<22} ks {}", opt.name(), ks.slash());
        }
        println!("  {}", bench::result_line(&f.score.name, &f.score.ks));
    }
    println!("pooled over folds, learned model with one fixed variant in every fold (reported, not used to choose):");
    for (opt, ks) in &report.pooled_per_variant {
        println!("  pooled {:<22} ks {} sum {:.3}", opt.name(), ks.slash(), ks.sum());
    }
    let beats = report.pooled[0].beats(&report.pooled[1]);
    println!(
        "learned closer than eyes_alive on all three pooled distances: {}",
        if beats { "yes" } else { "NO" }
    );

    // Model on all four shared takes: runtime tables, and the scorer of extra takes.
    let refs: Vec<&EyeTrack> = takes.iter().map(|t| &t.1).collect();
    let (model, _) = bench::learn_selected(&refs, &cfg).map_err(|e| e.to_string())?;
    println!("model on all shared takes: variant {}, {} saccades", model.options.name(), model.saccades);
    let ms = model.main_sequence;
    println!(
        "  main sequence: duration = {:.1} ms + {:.2} ms/deg * A (residual sd {:.1} ms); drift sd {:.2} deg, tau {:.2} s; vergence = {:.2} + {:.3}*yaw + {:.3}*pitch deg (fixation sd {:.2})",
        ms.intercept_s * 1e3, ms.slope_s_per_deg * 1e3, ms.residual_sd_s * 1e3, model.drift.sd_deg, model.drift.tau_s,
        model.vergence.coef[0], model.vergence.coef[1], model.vergence.coef[2], model.vergence.fixation_sd_deg
    );
    let l = model.limits;
    println!(
        "  eye-in-head limits (rad, 1st..99th pct): left yaw {:.3}..{:.3} pitch {:.3}..{:.3}; right yaw {:.3}..{:.3} pitch {:.3}..{:.3}",
        l.left_yaw[0], l.left_yaw[1], l.left_pitch[0], l.left_pitch[1], l.right_yaw[0], l.right_yaw[1], l.right_pitch[0], l.right_pitch[1]
    );
    for (x, p, n) in &model.blink.above {
        println!("  blink coincidence: P(blink | amplitude > {x:>4.1} deg) = {p:.3} ({n} saccades)");
    }
    if let Some(fit) = &model.look_weights {
        #[allow(clippy::needless_range_loop)]
        for k in 0..8 {
            println!(
                "  look-weight fit {:<17} rmse {:.4} (plain linear {:.4}) r2 {:.3} coef [1,yaw+,yaw-,pitch+,pitch-] = {:?}",
                LOOK_WEIGHT_NAMES[k], fit.rmse[k], fit.rmse_plain[k], fit.r2[k], fit.coef[k].map(|c| (c * 1000.0).round() / 1000.0)
            );
        }
    }
    // `--write-model PATH`: the model of the four takes as the crate's bundled RON asset.
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut takes_args = Vec::new();
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        if arg == "--write-model" {
            let path = iter.next().ok_or("--write-model needs a path")?;
            let text = ron::ser::to_string_pretty(&model, ron::ser::PrettyConfig::default().compact_arrays(true)).map_err(|e| e.to_string())?;
            let header = "// Gaze model learned by `gaze_benchmark --write-model` from the four shared Live Link Face\n// takes (S07-001, S88-001, alex_rom_3, apfel; MIT, Copyright (c) 2021 Alexandre Donciu-Julin; see\n// assets/gaze/ATTRIBUTION.md). Derived statistics only, no capture frames.\n";
            std::fs::write(path, format!("{header}{text}\n")).map_err(|e| format!("{path}: {e}"))?;
            println!("wrote {path}");
        } else {
            takes_args.push(arg.clone());
        }
    }
    let model = Arc::new(model);
    let mut extra: Vec<TakeScore> = Vec::new();
    for (i, arg) in takes_args.into_iter().enumerate() {
        let p = std::path::Path::new(&arg);
        let t = load(p)?;
        let name = p.file_stem().map_or(arg.clone(), |s| s.to_string_lossy().into_owned());
        extra.push(bench::score_take(&name, &model, &t, &cfg, 100 + i as u64).map_err(|e| format!("{name}: {e}"))?);
    }
    println!("results:");
    for f in &report.folds {
        println!("{}", bench::result_line(&f.score.name, &f.score.ks));
    }
    println!("{}", bench::result_line("pooled", &report.pooled));
    if !extra.is_empty() {
        println!("extra takes, scored by the model learned on the four shared takes:");
        for s in &extra {
            println!("{}", bench::result_line(&s.name, &s.ks));
        }
        let refs: Vec<&TakeScore> = extra.iter().collect();
        let pooled: [KsTriple; 3] = bench::pool(&refs);
        println!("{}", bench::result_line("pooled", &pooled));
    }
    Ok(())
}
