//! Many voice lines at once (what `sketch-face lipsync` runs): finding the audio files under
//! folders, and analysing them to mouth cues on several threads, each file's error reported
//! without stopping the others. Each file is streamed in bounded memory as [`LipSync::cues`]
//! does alone, and its cues equal that call's; a line with a script is aligned to it, which
//! holds that line's whole analysis while it runs.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

use super::coded::{AudioError, AudioFormat};
use super::cues::CueTrack;
use super::analysis::LipSync;
use super::transcript::{Transcript, TranscriptError};

/// An input that could not be listed.
#[derive(Debug, thiserror::Error)]
#[error("cannot read {path}: {source}")]
pub struct ListError {
    /// The file or folder.
    pub path: PathBuf,
    /// The cause.
    pub source: std::io::Error,
}

/// The audio files of `inputs`: files as given (whatever their extension: the content decides
/// the format), folders searched recursively for files with an audio extension
/// ([`AudioFormat::extensions`]), in sorted order. Inputs that cannot be read are returned
/// apart, so the rest can go on.
pub fn find_audio_files(inputs: &[PathBuf]) -> (Vec<PathBuf>, Vec<ListError>) {
    let mut files = Vec::new();
    let mut errors = Vec::new();
    for input in inputs {
        match std::fs::metadata(input) {
            Ok(m) if m.is_dir() => walk(input, &mut files, &mut errors),
            Ok(_) => files.push(input.clone()),
            Err(source) => errors.push(ListError { path: input.clone(), source }),
        }
    }
    (files, errors)
}

fn walk(dir: &Path, files: &mut Vec<PathBuf>, errors: &mut Vec<ListError>) {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(source) => return errors.push(ListError { path: dir.to_path_buf(), source }),
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            walk(&path, files, errors);
        } else if path.extension().and_then(|e| e.to_str()).is_some_and(AudioFormat::is_audio_extension) {
            files.push(path);
        }
    }
}

/// Why one line failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LineError {
    /// The audio could not be read.
    #[error(transparent)]
    Audio(#[from] AudioError),
    /// Its script could not be read.
    #[error("its script: {0}")]
    Transcript(#[from] TranscriptError),
}

/// One analysed file.
#[derive(Debug)]
pub struct LineResult {
    /// The file.
    pub input: PathBuf,
    /// Its cues, or why it failed.
    pub cues: Result<CueTrack, LineError>,
    /// With a script: how much of the line followed it ([`super::align::AlignmentReport::summary`]).
    pub alignment: Option<String>,
    /// Wall-clock seconds its analysis took.
    pub seconds: f64,
}

/// The script of `audio` kept beside it as text: the file with the same name and the `.txt`
/// extension (`line.wav` -> `line.txt`), when it exists.
pub fn script_beside(audio: &Path) -> Option<PathBuf> {
    let script = audio.with_extension("txt");
    (script != audio && script.is_file()).then_some(script)
}

fn analyze_line(options: &LipSync, input: &Path, script: Option<&str>, fps: f64) -> (Result<CueTrack, LineError>, Option<String>) {
    let mut line = options.clone();
    line.transcript = match script.map(|text| Transcript::parse_in(text, options.language())) {
        None => None,
        Some(Ok(transcript)) => Some(transcript),
        Some(Err(e)) => return (Err(e.into()), None),
    };
    match line.cues(input, fps) {
        Ok(result) => (Ok(result.output), result.alignment.map(|a| a.summary())),
        Err(e) => (Err(e.into()), None),
    }
}

/// Threads to use when none are asked for: every core.
pub fn default_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Analyses `files` to cues at `fps` on `jobs` threads (at least one, at most one per file)
/// with the model and calibration of `options`, each with its script when `scripts[i]` holds
/// one (`scripts` may be shorter than `files`; a script in `options` is not used).
/// `on_done` is called on the calling thread as each file finishes (for progress), with its
/// position in `files`; the results come back in the order of `files`.
pub fn analyze_lines(
    options: &LipSync,
    files: &[PathBuf],
    scripts: &[Option<String>],
    fps: f64,
    jobs: usize,
    mut on_done: impl FnMut(usize, &LineResult),
) -> Vec<LineResult> {
    let next = AtomicUsize::new(0);
    let mut results: Vec<Option<LineResult>> = files.iter().map(|_| None).collect();
    let workers = jobs.clamp(1, files.len().max(1));
    std::thread::scope(|scope| {
        let (sender, receiver) = mpsc::channel::<(usize, LineResult)>();
        for _ in 0..workers {
            let sender = sender.clone();
            let next = &next;
            scope.spawn(move || {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    let Some(input) = files.get(index) else { break };
                    let started = Instant::now();
                    let script = scripts.get(index).and_then(|s| s.as_deref());
                    let (cues, alignment) = analyze_line(options, input, script, fps);
                    let result = LineResult { input: input.clone(), cues, alignment, seconds: started.elapsed().as_secs_f64() };
                    if sender.send((index, result)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(sender);
        for (index, result) in receiver {
            on_done(index, &result);
            results[index] = Some(result);
        }
    });
    // Every index below files.len() was taken by exactly one worker and sent back.
    results.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_are_searched_and_errors_kept_apart() {
        let dir = std::env::temp_dir().join(format!("batch_find_{}", std::process::id()));
        std::fs::create_dir_all(dir.join("b/c")).unwrap();
        for name in ["a.wav", "b/c/d.OGG", "b/e.flac", "b/notes.txt", "f.mp3"] {
            std::fs::write(dir.join(name), b"x").unwrap();
        }
        let (files, errors) = find_audio_files(&[dir.clone(), dir.join("b/notes.txt"), dir.join("missing.wav")]);
        let names: Vec<String> = files.iter().map(|p| p.strip_prefix(&dir).unwrap().display().to_string()).collect();
        assert_eq!(names, ["a.wav", "b/c/d.OGG", "b/e.flac", "f.mp3", "b/notes.txt"]);
        assert_eq!(errors.len(), 1);
        assert!(errors[0].path.ends_with("missing.wav"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn results_keep_the_input_order_and_equal_single_file_cues() {
        let dir = std::env::temp_dir().join(format!("batch_run_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let line = LipSync::new();
        let mut files = Vec::new();
        for (i, tone) in [220.0f32, 330.0, 440.0].iter().enumerate() {
            let path = dir.join(format!("{i}.wav"));
            let spec = hound::WavSpec { channels: 1, sample_rate: 16_000, bits_per_sample: 16, sample_format: hound::SampleFormat::Int };
            let mut w = hound::WavWriter::create(&path, spec).unwrap();
            for k in 0..8000 {
                let v = (2.0 * std::f32::consts::PI * tone * k as f32 / 16_000.0).sin() * 0.3 * ((k / 1600) % 2) as f32;
                w.write_sample((v * 32767.0) as i16).unwrap();
            }
            w.finalize().unwrap();
            files.push(path);
        }
        let broken = dir.join("broken.wav");
        std::fs::write(&broken, b"RIFF\x10\0\0\0WAVEjunkjunk").unwrap();
        files.insert(1, broken);
        let mut seen = Vec::new();
        let results = analyze_lines(&line, &files, &[], 30.0, 3, |i, _| seen.push(i));
        seen.sort();
        assert_eq!(seen, [0, 1, 2, 3]);
        assert_eq!(results.len(), 4);
        for (result, file) in results.iter().zip(&files) {
            assert_eq!(&result.input, file);
            match &result.cues {
                Ok(cues) => assert_eq!(cues, &line.cues(file, 30.0).unwrap().output),
                Err(_) => assert!(file.ends_with("broken.wav")),
            }
        }
        assert!(results[1].cues.is_err());
        // scripts: one file with a script (a bad one is a typed error of that file alone)
        let scripts = vec![Some("   ".to_string()), None, Some("a tone".to_string())];
        let results = analyze_lines(&line, &files, &scripts, 30.0, 2, |_, _| {});
        assert!(matches!(results[0].cues, Err(LineError::Transcript(_))));
        assert!(results[2].cues.is_ok() && results[2].alignment.is_some());
        assert!(results[3].cues.is_ok() && results[3].alignment.is_none());
        // a script kept beside the audio
        std::fs::write(dir.join("2.txt"), "a tone").unwrap();
        assert_eq!(script_beside(&files[3]), Some(dir.join("2.txt")));
        assert_eq!(script_beside(&files[0]), None);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
