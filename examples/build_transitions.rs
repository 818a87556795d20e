//! Rebuilds the shipped transition library from the MIT-licensed Live Link Face capture:
//!
//! `cargo run --release --example build_transitions -- --data $SKETCH_FACE_DATA/capture/livelinkface`
//!
//! Transition curves come from the paper's transition information on virtual markers of the ICT
//! face (`--character`, default `$SKETCH_FACE_DATA/characters/ict_face`; `--weights` uses the
//! weight-space variant instead); progress models are fitted per take, blink timing over all takes.
//! `sketch-face transitions` (the `cli` feature) runs the same library call.

use std::path::PathBuf;

use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};

use bevy_sketch_face::capture::library::{BuildOptions, MarkerSource, attribution_licence, build_from_live_link_face};
use bevy_sketch_face::capture::virtual_markers::VirtualMarkerRig;

#[derive(Parser)]
#[command(about = "Build the transition library (RON) from Live Link Face capture")]
struct Args {
    /// Folder of Live Link Face CSV takes.
    #[arg(long)]
    data: PathBuf,
    /// Folder with ict_face_landmarks.json and ict_face_arkit53.glb.
    #[arg(long)]
    character: Option<PathBuf>,
    /// Use the weight-space variant instead of virtual markers.
    #[arg(long)]
    weights: bool,
    /// Output file.
    #[arg(long, default_value = "assets/transitions/default.transitions.ron")]
    out: PathBuf,
}

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&args.data)
        .map_err(|e| format!("cannot list {}: {e}", args.data.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(format!("no .csv takes in {}", args.data.display()).into());
    }
    let rig = if args.weights {
        None
    } else {
        let dir = args
            .character
            .clone()
            .or_else(|| std::env::var_os("SKETCH_FACE_DATA").map(|d| PathBuf::from(d).join("characters/ict_face")))
            .ok_or("no --character and SKETCH_FACE_DATA is not set (or pass --weights)")?;
        Some(VirtualMarkerRig::load(&dir.join("ict_face_landmarks.json"), &dir.join("ict_face_arkit53.glb"))?)
    };
    let source = match &rig {
        Some(rig) => MarkerSource::Virtual(rig),
        None => MarkerSource::Weights,
    };
    let licence_line = attribution_licence(&args.data).unwrap_or_else(|| "see the capture's ATTRIBUTION".into());
    let bar = ProgressBar::new(paths.len() as u64 + 1);
    bar.set_style(ProgressStyle::with_template("{bar:40} {pos}/{len} {msg}")?);
    let mut steps = 0;
    let library = build_from_live_link_face(
        &paths,
        source,
        &BuildOptions::default(),
        |names| {
            format!(
                "Derived by bevy_sketch_face's build_transitions from Live Link Face takes {} \
                 (GitHub alexdjulin/LiveLinkFace-CSV-Retarget-For-Motionbuilder; {licence_line})",
                names.join(", ")
            )
        },
        |step| {
            if steps > 0 {
                bar.inc(1);
            }
            steps += 1;
            bar.set_message(step.to_string());
        },
    )?;
    library.save(&args.out)?;
    bar.inc(1);
    bar.finish_and_clear();
    println!("wrote {} ({} curves, {} progress models)", args.out.display(), library.curves.len(), library.progress_models.len());
    for s in &library.statistics {
        println!(
            "  {:<5} {:<4} {:>3} curves, duration p10/p50/p90 {:.2}/{:.2}/{:.2} s, {:.0} % under 1 s, median lead {:.2} s",
            s.region.name(),
            s.direction.name(),
            s.count,
            s.duration_quantiles[0],
            s.duration_quantiles[2],
            s.duration_quantiles[4],
            100.0 * s.share_under_one_second,
            s.median_lead
        );
    }
    if let Some(b) = &library.blink {
        println!(
            "  blinks: {} measured, close {:.3} s, open {:.3} s, interval {:.2} s (medians)",
            b.blinks,
            b.close_seconds.median(),
            b.open_seconds.median(),
            b.interval_seconds.median()
        );
    }
    for m in &library.progress_models {
        println!(
            "  progress model {:<5} {:<11} ln D = {:.2} {:+.2} ln|d| {:+.2} ln L {:+.2} out, spread {:.2}, linear share {:.2} {:+.2} out ({} intervals)",
            m.region.name(), m.performer, m.log_duration[0], m.log_duration[1], m.log_duration[2], m.log_duration[3],
            m.duration_spread, m.linear_share[0], m.linear_share[1], m.intervals
        );
    }
    Ok(())
}
