//! `sketch-face lipsync INPUT...`: voice lines to cue files on every core
//! (`lipsync::batch::analyze_lines`), one file's error reported while the rest go on.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use bevy_sketch_face::io::RonDocument;
use bevy_sketch_face::lipsync::{LineResult, analyze_lines, default_jobs, find_audio_files, script_beside};
use bevy_sketch_face::lipsync::{CueTrack, LipSync, SUPPORTED_FORMATS, SpeakerCalibration};
use clap::Args;
use serde_json::{Value, json};

use crate::CueFormat;
use crate::output::{Output, exit};

pub const AFTER_HELP: &str = "\
Output: one cue file per input, named after it (line.wav -> line.tsv), beside the input or in
--out DIR (keeping the folder structure below each INPUT folder). When two inputs would write
the same file (line.wav and line.ogg), both are named after the whole file name instead
(line.wav.tsv, line.ogg.tsv). Cue files are the library's cues (`LipSync::cues`):
  tsv   Rhubarb's TSV: `seconds<TAB>shape` per cue, a last X line at the end of the audio
  json  Rhubarb's JSON (metadata.soundFile, metadata.duration, mouthCues[start, end, value])
  xml   Rhubarb's XML
  csv   `start,end,shape`: a header line, then per cue its start and end in seconds (two
        decimals) and its shape letter; the last cue ends at the audio's duration
Shapes are Rhubarb's A-H and X.

Exit codes:
  0  every file was analysed
  1  some inputs failed (the others were still analysed and written)
  2  usage error (unknown option, missing argument)";

#[derive(Args)]
pub struct LipsyncArgs {
    /// Audio files or folders (searched recursively).
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// Folder for the cue files (created if missing); default: beside each input.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Cue file format.
    #[arg(long, value_enum, default_value = "tsv")]
    format: CueFormat,
    /// Cue frame rate (one shape decision per frame).
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// A speaker calibration (`*.calibration.ron`) applied to the built-in model.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// The language of the lines' scripts, as a BCP-47 tag: `en`, `fr`, `es`, `de`, `it`, `pt`
    /// (European Portuguese) or `pt-BR` (Brazilian); regions such as `en-GB` are accepted, and
    /// any other tag is refused rather than read with another language's spelling rules.
    #[arg(long, default_value = "en")]
    language: String,
    /// Threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// The line's script (text), aligned to the audio so every P, B and M of the words closes
    /// the lips; for a single input. Without it, a `.txt` file beside each audio file
    /// (`line.wav` -> `line.txt`) is its script.
    #[arg(long)]
    dialog: Option<PathBuf>,
}

/// Where each input's cue file goes: beside it, or below `out` keeping the path relative to
/// the INPUT folder it was found in; names that would collide use the whole file name.
fn output_paths(inputs: &[PathBuf], files: &[PathBuf], out: Option<&Path>, extension: &str) -> Vec<PathBuf> {
    let relative = |file: &Path| -> PathBuf {
        inputs
            .iter()
            .filter(|i| i.is_dir())
            .find_map(|dir| file.strip_prefix(dir).ok().map(Path::to_path_buf))
            .unwrap_or_else(|| PathBuf::from(file.file_name().unwrap_or_default()))
    };
    let place = |file: &Path, name: PathBuf| -> PathBuf {
        match out {
            Some(dir) => dir.join(relative(file).with_file_name(name)),
            None => file.with_file_name(name),
        }
    };
    let by_stem: Vec<PathBuf> =
        files.iter().map(|f| place(f, PathBuf::from(f.file_stem().unwrap_or_default()).with_extension(extension))).collect();
    let mut uses: HashMap<&PathBuf, usize> = HashMap::new();
    for path in &by_stem {
        *uses.entry(path).or_default() += 1;
    }
    files
        .iter()
        .zip(&by_stem)
        .map(|(file, path)| {
            if uses[path] > 1 {
                let mut name = file.file_name().unwrap_or_default().to_os_string();
                name.push(format!(".{extension}"));
                place(file, PathBuf::from(name))
            } else {
                path.clone()
            }
        })
        .collect()
}

fn cue_text(cues: &CueTrack, format: CueFormat, input: &Path) -> String {
    let sound = input.display().to_string();
    match format {
        CueFormat::Tsv => cues.to_tsv(),
        CueFormat::Json => cues.to_json(&sound),
        CueFormat::Xml => cues.to_xml(&sound),
        CueFormat::Csv => cues.to_csv(),
    }
}

fn write_cues(path: &Path, text: &str) -> Result<(), String> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    bevy_sketch_face::io::write_atomic(path, text.as_bytes()).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

pub fn run(args: &LipsyncArgs, out: &Output) -> ExitCode {
    if !(args.fps.is_finite() && args.fps > 0.0 && args.fps <= 1000.0) {
        out.error(format!("--fps {} is not a frame rate between 0 and 1000", args.fps));
        return ExitCode::from(2);
    }
    if args.jobs == Some(0) {
        out.error("--jobs 0: give at least one thread");
        return ExitCode::from(2);
    }
    let mut options = match LipSync::new().with_language(&args.language) {
        Ok(options) => options,
        Err(e) => {
            out.error(format!("--language: {e}"));
            return ExitCode::from(2);
        }
    };
    if let Some(path) = &args.calibration {
        match SpeakerCalibration::load(path) {
            Ok(calibration) => options = options.with_calibration(calibration),
            Err(e) => {
                out.error(format!("{}: {e}", path.display()));
                out.document(&json!({"error": format!("{}: {e}", path.display())}));
                return exit(false);
            }
        }
    }
    let (files, list_errors) = find_audio_files(&args.inputs);
    for e in &list_errors {
        out.error(e.to_string());
    }
    if files.is_empty() && list_errors.is_empty() {
        out.warn(format!("no audio files ({SUPPORTED_FORMATS}) found in the inputs"));
    }
    let scripts: Vec<Option<String>> = match &args.dialog {
        Some(dialog) => {
            if files.len() != 1 {
                out.error(format!("--dialog gives one line's script, but the inputs hold {} audio files; put a .txt beside each instead", files.len()));
                return ExitCode::from(2);
            }
            match std::fs::read_to_string(dialog) {
                Ok(text) => vec![Some(text)],
                Err(e) => {
                    out.error(format!("{}: {e}", dialog.display()));
                    out.document(&json!({"error": format!("{}: {e}", dialog.display())}));
                    return exit(false);
                }
            }
        }
        None => files.iter().map(|f| script_beside(f).and_then(|p| std::fs::read_to_string(p).ok())).collect(),
    };
    let outputs = output_paths(&args.inputs, &files, args.out.as_deref(), args.format.extension());
    let jobs = args.jobs.unwrap_or_else(default_jobs);
    let bar = out.progress(files.len() as u64, "files");
    let started = Instant::now();
    let mut entries: Vec<Option<Value>> = vec![None; files.len()];
    let mut audio_seconds = 0.0;
    let mut failed = list_errors.len();
    let results: Vec<LineResult> = analyze_lines(&options, &files, &scripts, args.fps, jobs, |index, result| {
        bar.inc(1);
        let output = &outputs[index];
        let written = result.cues.as_ref().map_err(|e| e.to_string()).and_then(|cues| {
            write_cues(output, &cue_text(cues, args.format, &result.input))?;
            Ok(cues)
        });
        entries[index] = Some(match written {
            Ok(cues) => {
                audio_seconds += cues.duration;
                if let Some(alignment) = &result.alignment {
                    bar.suspend(|| out.say(format!("{}: {alignment}", result.input.display())));
                }
                json!({"input": result.input, "output": output, "duration": cues.duration, "cues": cues.cues.len(),
                       "seconds": result.seconds, "script": result.alignment, "error": null})
            }
            Err(e) => {
                failed += 1;
                bar.suspend(|| out.error(format!("{}: {e}", result.input.display())));
                json!({"input": result.input, "output": null, "error": e})
            }
        });
    });
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    debug_assert_eq!(results.len(), files.len());
    let speed = if wall > 0.0 { audio_seconds / wall } else { 0.0 };
    let files_per_second = if wall > 0.0 { files.len() as f64 / wall } else { 0.0 };
    out.say(format!(
        "{} files ({} failed), {:.1} s of audio in {:.2} s on {} threads: {:.0} x real time, {:.1} files/s",
        files.len(),
        failed,
        audio_seconds,
        wall,
        jobs.min(files.len().max(1)),
        speed,
        files_per_second
    ));
    let list_entries = list_errors.iter().map(|e| json!({"input": e.path, "output": null, "error": e.to_string()}));
    out.document(&json!({
        "files": entries.into_iter().flatten().chain(list_entries).collect::<Vec<_>>(),
        "summary": {"files": files.len(), "failed": failed, "audio_seconds": audio_seconds, "wall_seconds": wall,
                    "jobs": jobs, "real_time_factor": speed, "files_per_second": files_per_second},
    }));
    exit(failed == 0)
}
