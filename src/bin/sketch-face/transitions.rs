//! `sketch-face transitions TAKE.csv... --out LIBRARY.transitions.ron`: the transition library
//! from Live Link Face takes (`capture::library::build_from_live_link_face`, the call the
//! `build_transitions` example makes).

use std::path::PathBuf;
use std::process::ExitCode;

use bevy_sketch_face::capture::library::{BuildOptions, MarkerSource, attribution_licence, build_from_live_link_face};
use bevy_sketch_face::capture::virtual_markers::VirtualMarkerRig;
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
