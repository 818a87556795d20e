//! `sketch-face bake CUTSCENE.cutscene.ron --out OUT.glb [--csv FILE] [--cues FILE]`: a
//! cutscene baked into its character's glTF (`export::bake_glb`), with Live Link Face CSV
//! (`export::live_link_face_csv`) and mouth cues (`export::cutscene_cues`) beside it.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use bevy_sketch_face::cutscene::{CutsceneInputs, PreparedCutscene};
use bevy_sketch_face::export::{self, live_link_face_csv};
use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::rig::FaceRigFile;
use clap::Args;
use serde_json::json;

use crate::output::{Output, exit};

#[derive(Args)]
pub struct BakeArgs {
    /// The cutscene (`*.cutscene.ron`); the character, audio and rig file it names are read
    /// relative to its folder.
    cutscene: PathBuf,
    /// The GLB to write: the character's own file plus the cutscene as one more animation.
    #[arg(long)]
    out: PathBuf,
    /// Also write the per-frame weights as Live Link Face CSV (ARKit rigs).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Also write the mouth cues (Rhubarb TSV, JSON or XML, by extension).
    #[arg(long)]
    cues: Option<PathBuf>,
    /// Frames per second of the baked animation (default: the cutscene's `frame_rate`).
    #[arg(long)]
    fps: Option<f32>,
}

fn write(path: &Path, bytes: &[u8]) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    bevy_sketch_face::io::write_atomic(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn bake(args: &BakeArgs, out: &Output) -> Result<serde_json::Value, String> {
    let spinner = out.spinner(&format!("preparing {} (analysing its line unless cached)", args.cutscene.display()));
    let prepared = PreparedCutscene::load(&args.cutscene);
    spinner.finish_and_clear();
    let (prepared, report) = prepared.map_err(|e| format!("{}: {e}", args.cutscene.display()))?;
    let cutscene = prepared.cutscene();
    let character = cutscene.resolve(&args.cutscene, &cutscene.character);
    let bytes = std::fs::read(&character).map_err(|e| format!("{}: {e}", character.display()))?;
    let rig = match &cutscene.rig {
        Some(written) => {
            let path = cutscene.resolve(&args.cutscene, written);
            Some(FaceRigFile::load(&path).map_err(|e| format!("{}: {e}", path.display()))?)
        }
        None => None,
    };
    let fps = args.fps.unwrap_or(cutscene.frame_rate);
    let frames = export::sample_frames(&prepared, &bytes, rig.as_ref(), fps).map_err(|e| format!("{}: {e}", character.display()))?;
    let name = if cutscene.name.is_empty() { "cutscene" } else { cutscene.name.as_str() };
    let (glb, baked) = export::bake_glb(&bytes, character.parent(), &frames, name).map_err(|e| e.to_string())?;
    write(&args.out, &glb)?;
    out.say(format!(
        "wrote {}: animation {name:?}, {} frames at {fps} fps over {:.2} s on {} morph node(s), {} weights a frame, {} gaze joint(s) ({} bytes)",
        args.out.display(),
        baked.frames,
        prepared.duration(),
        baked.morph_nodes,
        baked.weights_per_frame,
        baked.joints,
        baked.bytes
    ));
    if let Some(alignment) = &report.alignment {
        out.say(format!("lip-sync with the line's script: {alignment}"));
    }
    let mut document = json!({
        "cutscene": args.cutscene, "out": args.out, "animation": name, "frames": baked.frames, "fps": fps,
        "duration": prepared.duration(), "morph_nodes": baked.morph_nodes, "weights_per_frame": baked.weights_per_frame,
        "gaze_joints": baked.joints, "bytes": baked.bytes, "cache_hit": report.cache_hit, "alignment": report.alignment,
    });
    if let Some(path) = &args.csv {
        let text = live_link_face_csv(&frames).map_err(|e| e.to_string())?;
        write(path, text.as_bytes())?;
        out.say(format!("wrote {} (Live Link Face CSV, {} frames)", path.display(), frames.times.len()));
        document["csv"] = json!(path);
    }
    if let Some(path) = &args.cues {
        let inputs = CutsceneInputs::read_from_disk(cutscene, &args.cutscene).map_err(|e| e.to_string())?;
        let cues = export::cutscene_cues(&prepared, &inputs, fps as f64).map_err(|e| e.to_string())?;
        cues.save(path).map_err(|e| format!("{}: {e}", path.display()))?;
        out.say(format!("wrote {} ({} mouth cues)", path.display(), cues.cues.len()));
        document["cues"] = json!(path);
    }
    Ok(document)
}

pub fn run(args: &BakeArgs, out: &Output) -> ExitCode {
    if let Some(fps) = args.fps
        && !(fps.is_finite() && (1.0..=1000.0).contains(&fps))
    {
        out.error(format!("--fps {fps} is not a frame rate between 1 and 1000"));
        return ExitCode::from(2);
    }
    match bake(args, out) {
        Ok(document) => {
            out.document(&document);
            exit(true)
        }
        Err(e) => {
            out.error(&e);
            out.document(&json!({"cutscene": args.cutscene, "error": e}));
            exit(false)
        }
    }
}
