//! Keyframe-interpolation benchmark, exactly the shared benchmark protocol (README, Benchmarks), section 3: keys at the settle points of real
//! capture, every method fills the frames between keys, leave-one-take-out for everything learned.
//!
//! `cargo run --release --features training --example interpolation_benchmark -- TAKE.csv ...`
//! (Live Link Face CSV takes; the paper's virtual-marker variant uses the ICT face from
//! `$SKETCH_FACE_DATA/characters/ict_face`, or `--character DIR`.)

use std::path::PathBuf;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};

use bevy_sketch_face::capture::evaluation::{BenchmarkMethod, BenchmarkTable, run_benchmark};
use bevy_sketch_face::capture::{ErrorSums, ProtocolConfig, VirtualMarkerRig, read_live_link_face};
use bevy_sketch_face::timeline::ScoredRegion;

#[derive(Parser)]
#[command(about = "Score keyframe interpolators on real capture (the shared protocol, section 3)")]
struct Args {
    /// Live Link Face CSV takes (at least two).
    #[arg(required = true, num_args = 2..)]
    takes: Vec<PathBuf>,
    /// Folder with ict_face_landmarks.json and ict_face_arkit53.glb (default:
    /// $SKETCH_FACE_DATA/characters/ict_face); without it the virtual-marker row is skipped.
    #[arg(long)]
    character: Option<PathBuf>,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let config = ProtocolConfig::default();
    let mut takes = Vec::new();
    for path in &args.takes {
        let capture = read_live_link_face(path)?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        println!(
            "take {name}: {} frames, {:.1} s, {} tracking-loss frames (repaired by linear interpolation, not scored)",
            capture.frame_count(),
            capture.times.last().copied().unwrap_or(0.0),
            capture.lost_frame_count()
        );
        takes.push((name, capture));
    }
    let character = args
        .character
        .clone()
        .or_else(|| std::env::var_os("SKETCH_FACE_DATA").map(|d| PathBuf::from(d).join("characters/ict_face")));
    let rig = match &character {
        Some(dir) if dir.join("ict_face_landmarks.json").exists() => {
            Some(VirtualMarkerRig::load(&dir.join("ict_face_landmarks.json"), &dir.join("ict_face_arkit53.glb"))?)
        }
        Some(dir) if args.character.is_some() => {
            return Err(format!("{} has no ict_face_landmarks.json", dir.display()).into());
        }
        _ => {
            println!("(no character rig found: the virtual-marker row of the paper's method is skipped)");
            None
        }
    };
    let mut methods = vec![
        BenchmarkMethod::Linear,
        BenchmarkMethod::Smoothstep,
        BenchmarkMethod::LateRamp,
        BenchmarkMethod::OracleRamp,
    ];
    if rig.is_some() {
        methods.push(BenchmarkMethod::PaperVirtualMarkers);
    }
    methods.extend([BenchmarkMethod::PaperWeightSpace, BenchmarkMethod::LearnedExperts, BenchmarkMethod::LearnedPooled]);
    println!(
        "protocol constants: speed threshold {} per frame, moving average {} frames (zero padding), merge gap < {} frames, \
         min episode displacement {}, progress skipped below |w(b)-w(a)|^2 = {:e}",
        config.speed_threshold, config.smoothing_frames, config.merge_gap, config.min_displacement, config.min_change_sq
    );
    let steps = (takes.len() * 3 + takes.len()) as u64;
    let bar = ProgressBar::new(steps);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}").unwrap());
    let table = run_benchmark(&takes, &methods, rig.as_ref(), &config, &mut |msg| {
        bar.inc(1);
        bar.set_message(msg.to_string());
    })?;
    bar.finish_and_clear();
    print_table(&table);
    Ok(())
}

fn print_table(table: &BenchmarkTable) {
    let linear = table.method(BenchmarkMethod::Linear).expect("linear row").clone();
    for region in ScoredRegion::ALL {
        let r = region.index();
        println!("\n== {} face ==", region.name());
        print!("{:<36}", "method");
        for take in &table.takes {
            print!(" {:>17}", take);
        }
        println!(" {:>17} {:>15}", "POOLED", "ratio to linear");
        print!("{:<36}", "");
        for _ in &table.takes {
            print!(" {:>17}", "pose / progress");
        }
        println!(" {:>17} {:>15}", "pose / progress", "pose / progress");
        for row in &table.rows {
            print!("{:<36}", row.method.label());
            for per in &row.per_take {
                print!(" {:>17}", cell(&per[r]));
            }
            let p = &row.pooled[r];
            let l = &linear.pooled[r];
            println!(
                " {:>17} {:>7.3} / {:.3}",
                cell(p),
                p.pose_rmse() / l.pose_rmse(),
                p.progress_rmse() / l.progress_rmse()
            );
        }
    }
    for row in &table.rows {
        if row.fallback_intervals > 0 {
            println!("note: {} filled {} intervals linearly (library had nothing suitable)", row.method.label(), row.fallback_intervals);
        }
    }
    println!("\nscored frames per region (valid, not keys): upper {}, lower {}", linear.pooled[0].frames, linear.pooled[1].frames);
}

fn cell(s: &ErrorSums) -> String {
    format!("{:.4} / {:.3}", s.pose_rmse(), s.progress_rmse())
}
