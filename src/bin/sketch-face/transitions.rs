//! `sketch-face transitions TAKE.csv... --out LIBRARY.transitions.ron`: the transition library
//! from Live Link Face takes (`capture::library::build_from_live_link_face`); it rebuilds the
//! shipped `assets/transitions/default.transitions.ron` and prints what it learned.

use std::path::PathBuf;
use std::process::ExitCode;

use bevy_sketch_face::capture::{BuildOptions, MarkerSource, attribution_licence, build_from_live_link_face};
use bevy_sketch_face::capture::VirtualMarkerRig;
use bevy_sketch_face::io::RonDocument;
use clap::Args;
use serde_json::json;

use crate::output::{Output, exit};

#[derive(Args)]
pub struct TransitionsArgs {
    /// Live Link Face CSV takes, or folders of them.
    #[arg(required = true)]
    takes: Vec<PathBuf>,
    /// The library to write (RON, replaced atomically).
    #[arg(long)]
    out: PathBuf,
    /// Folder with `ict_face_landmarks.json` and `ict_face_arkit53.glb` for the virtual markers
    /// (default: `$SKETCH_FACE_DATA/characters/ict_face`).
    #[arg(long, conflicts_with = "weights")]
    character: Option<PathBuf>,
    /// Compute transitions on the weights instead of virtual markers.
    #[arg(long)]
    weights: bool,
}

/// The takes: files as given, folders' `.csv` files sorted.
fn takes(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, String> {
    let mut out = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut found: Vec<PathBuf> = std::fs::read_dir(input)
                .map_err(|e| format!("cannot list {}: {e}", input.display()))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("csv")))
                .collect();
            found.sort();
            if found.is_empty() {
                return Err(format!("no .csv takes in {}", input.display()));
            }
            out.extend(found);
        } else {
            out.push(input.clone());
        }
    }
    Ok(out)
}

pub fn run(args: &TransitionsArgs, out: &Output) -> ExitCode {
    let result = (|| -> Result<_, String> {
        let paths = takes(&args.takes)?;
        let rig = if args.weights {
            None
        } else {
            let dir = args
                .character
                .clone()
                .or_else(|| std::env::var_os("SKETCH_FACE_DATA").map(|d| PathBuf::from(d).join("characters/ict_face")))
                .ok_or("no --character given and SKETCH_FACE_DATA is not set (or pass --weights)")?;
            let spinner = out.spinner("loading the virtual-marker character");
            let rig = VirtualMarkerRig::load(&dir.join("ict_face_landmarks.json"), &dir.join("ict_face_arkit53.glb"));
            spinner.finish_and_clear();
            Some(rig.map_err(|e| e.to_string())?)
        };
        let source = rig.as_ref().map_or(MarkerSource::Weights, MarkerSource::Virtual);
        let licence = paths
            .first()
            .and_then(|p| p.parent())
            .and_then(attribution_licence)
            .unwrap_or_else(|| "see the capture's ATTRIBUTION".into());
        let bar = out.progress(paths.len() as u64 + 1, "steps");
        let mut steps = 0;
        let library = build_from_live_link_face(
            &paths,
            source,
            &BuildOptions::default(),
            |names| format!("Derived by sketch-face transitions from Live Link Face takes {} ({licence})", names.join(", ")),
            |step| {
                if steps > 0 {
                    bar.inc(1);
                }
                steps += 1;
                bar.set_message(step.to_string());
            },
        )
        .map_err(|e| e.to_string())?;
        library.save(&args.out).map_err(|e| e.to_string())?;
        bar.finish_and_clear();
        Ok(library)
    })();
    match result {
        Ok(library) => {
            out.say(format!(
                "wrote {} ({} curves, {} progress models, blink timing {}) from {} takes",
                args.out.display(),
                library.curves.len(),
                library.progress_models.len(),
                if library.blink.is_some() { "learned" } else { "not learned (too few blinks)" },
                library.takes.len()
            ));
            for s in &library.statistics {
                out.say(format!(
                    "  {:<5} {:<4} {:>3} curves, duration p10/p50/p90 {:.2}/{:.2}/{:.2} s, {:.0} % under 1 s, median lead {:.2} s",
                    s.region.name(),
                    s.direction.name(),
                    s.count,
                    s.duration_quantiles[0],
                    s.duration_quantiles[2],
                    s.duration_quantiles[4],
                    100.0 * s.share_under_one_second,
                    s.median_lead
                ));
            }
            if let Some(b) = &library.blink {
                out.say(format!(
                    "  blinks: {} measured, close {:.3} s, open {:.3} s, interval {:.2} s (medians)",
                    b.blinks,
                    b.close_seconds.median(),
                    b.open_seconds.median(),
                    b.interval_seconds.median()
                ));
            }
            for m in &library.progress_models {
                out.say(format!(
                    "  progress model {:<5} {:<11} ln D = {:.2} {:+.2} ln|d| {:+.2} ln L {:+.2} out, spread {:.2}, linear share {:.2} {:+.2} out ({} intervals)",
                    m.region.name(), m.performer, m.log_duration[0], m.log_duration[1], m.log_duration[2], m.log_duration[3],
                    m.duration_spread, m.linear_share[0], m.linear_share[1], m.intervals
                ));
            }
            out.document(&json!({
                "output": args.out,
                "takes": library.takes,
                "curves": library.curves.len(),
                "progress_models": library.progress_models.len(),
                "blink": library.blink.is_some(),
                "marker_source": library.marker_source,
            }));
            exit(true)
        }
        Err(e) => {
            out.error(&e);
            out.document(&json!({"output": args.out, "error": e}));
            exit(false)
        }
    }
}
