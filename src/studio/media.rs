//! What the studio needs from a cutscene's voice line, read once per line (on a thread, since
//! analysing speech takes a while): the timeline's length, the lip-sync curve, the transition
//! library, the audio's bytes for playback, and waveform peaks for the timeline.
//!
//! The length, curve and library come from the same path every other tool uses
//! ([`PreparedCutscene::from_inputs`] on the files the cutscene names, analysis cache and speaker
//! calibration included), so the studio shows exactly what a game will play. The peaks are the
//! minimum and maximum sample of each millisecond at the file's own rate, in a small pyramid of
//! coarser levels, so drawing a column of the waveform costs a few reads at any zoom.

use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

use crate::cutscene::{Cutscene, CutsceneInputs, LipSyncSource, PreparedCutscene};
use crate::lipsync::{AudioFormat, MonoStream, MouthCurve, Stretch};
use crate::timeline::library::TransitionLibrary;

/// The voice line's part of a document, ready to use.
#[derive(Clone, Debug)]
pub struct Media {
    /// The timeline's length, seconds (the audio's, or the document's own duration).
    pub duration: f64,
    /// The lip-sync curve, when the document has speech.
    pub mouth: Option<Arc<MouthCurve>>,
    /// The transition library the interpolations read.
    pub library: Arc<TransitionLibrary>,
    /// The audio file's bytes (a WAV), for playback.
    pub audio: Option<Arc<[u8]>>,
    /// Waveform peaks, when there is audio.
    pub peaks: Option<Peaks>,
    /// Whether the lip-sync came from the analysis cache.
    pub cache_hit: bool,
    /// With a script: how much of the line followed it (the alignment's summary).
    pub alignment: Option<String>,
    /// With a script: the stretches that followed it and those that fell back, and why.
    pub stretches: Vec<Stretch>,
}

/// The fields of a document that decide its [`Media`]: when they change, it is read again.
#[derive(Clone, Debug, PartialEq)]
pub struct MediaKey {
    audio: Option<String>,
    duration: Option<f64>,
    lip_sync: LipSyncSource,
    transitions: Option<String>,
    transcript: Option<String>,
    language: Option<String>,
}

impl MediaKey {
    /// The key of a document.
    pub fn of(cutscene: &Cutscene) -> MediaKey {
        MediaKey {
            audio: cutscene.audio.clone(),
            // without audio the document's duration is the length; with audio it is ignored
            duration: if cutscene.audio.is_some() { None } else { cutscene.duration },
            lip_sync: cutscene.lip_sync.clone(),
            transitions: cutscene.transitions.clone(),
            // the script and its language change the analysis
            transcript: cutscene.transcript.clone(),
            language: cutscene.language.clone(),
        }
    }
}

/// Reads the media of `cutscene` (whose relative paths resolve against `cutscene_path`'s folder):
/// every file it names, the lip-sync analysis (or its cache, which is rewritten atomically when it
/// is stale), and the waveform. Errors are messages for the user.
pub fn load_media(cutscene: &Cutscene, cutscene_path: &Path) -> Result<Media, String> {
    if let Some(audio) = &cutscene.audio {
        let path = cutscene.resolve(cutscene_path, audio);
        let stream = MonoStream::open(&path).map_err(|e| format!("audio {}: {e}", path.display()))?;
        if stream.info().format != AudioFormat::Wav {
            return Err(format!(
                "audio {}: {:?} voice lines are not played here (the studio's audio is WAV); convert it to WAV",
                path.display(),
                stream.info().format
            ));
        }
    }
    // Only the files matter here: keys are checked against the length when the document is prepared.
    let mut shell = cutscene.clone();
    shell.keys.clear();
    let inputs = CutsceneInputs::read_from_disk(&shell, cutscene_path).map_err(|e| e.to_string())?;
    let audio: Option<Arc<[u8]>> = inputs.audio.clone().map(Arc::from);
    let (prepared, report) = PreparedCutscene::from_inputs(shell, &inputs).map_err(|e| e.to_string())?;
    if let Some((written, bytes)) = &report.cache_update {
        let cache = cutscene.resolve(cutscene_path, written);
        crate::io::write_atomic(&cache, bytes).map_err(|e| format!("lip-sync cache {}: {e}", cache.display()))?;
    }
    let peaks = match &audio {
        Some(bytes) => Some(Peaks::from_wav(bytes).map_err(|e| format!("waveform: {e}"))?),
        None => None,
    };
    Ok(Media {
        duration: prepared.duration(),
        mouth: prepared.mouth().cloned(),
        library: prepared.library().clone(),
        audio,
        peaks,
        cache_hit: report.cache_hit,
        alignment: report.alignment,
        stretches: report.stretches,
    })
}

/// Buckets per second of the finest peak level.
pub const PEAK_BUCKETS_PER_SECOND: f64 = 1000.0;
/// Each coarser level merges this many buckets of the one below.
const PEAK_LEVEL_FACTOR: usize = 8;

/// One level of the peak pyramid: the minimum and maximum sample of each bucket.
#[derive(Clone, Debug, PartialEq)]
struct PeakLevel {
    seconds_per_bucket: f64,
    min: Vec<f32>,
    max: Vec<f32>,
}

/// Waveform peaks: per bucket of time, the lowest and highest sample (mono, `-1..1`).
#[derive(Clone, Debug, PartialEq)]
pub struct Peaks {
    levels: Vec<PeakLevel>,
    duration: f64,
}

impl Peaks {
    /// Peaks of a WAV file's bytes, read at the file's own rate and mixed to mono.
    pub fn from_wav(bytes: &[u8]) -> Result<Peaks, crate::lipsync::AudioError> {
        let mut stream = MonoStream::new(Cursor::new(bytes))?;
        let rate = stream.info().sample_rate.max(1) as f64;
        let per_bucket = ((rate / PEAK_BUCKETS_PER_SECOND).round() as usize).max(1);
        let mut min = Vec::new();
        let mut max = Vec::new();
        let mut chunk = Vec::new();
        let (mut lo, mut hi, mut filled) = (f32::INFINITY, f32::NEG_INFINITY, 0usize);
        let mut total = 0u64;
        while stream.read_native_chunk(&mut chunk)? > 0 {
            total += chunk.len() as u64;
            for &s in &chunk {
                lo = lo.min(s);
                hi = hi.max(s);
                filled += 1;
                if filled == per_bucket {
                    min.push(lo);
                    max.push(hi);
                    (lo, hi, filled) = (f32::INFINITY, f32::NEG_INFINITY, 0);
                }
            }
        }
        if filled > 0 {
            min.push(lo);
            max.push(hi);
        }
        Ok(Peaks::from_finest(min, max, per_bucket as f64 / rate, total as f64 / rate))
    }

    /// Peaks from the finest level's buckets (`seconds_per_bucket` each).
    pub fn from_finest(min: Vec<f32>, max: Vec<f32>, seconds_per_bucket: f64, duration: f64) -> Peaks {
        let mut levels = vec![PeakLevel { seconds_per_bucket, min, max }];
        while levels.last().is_some_and(|l| l.min.len() > PEAK_LEVEL_FACTOR) {
            let below = levels.last().expect("checked");
            let merge = |values: &[f32], pick: fn(f32, f32) -> f32, start: f32| -> Vec<f32> {
                values.chunks(PEAK_LEVEL_FACTOR).map(|c| c.iter().copied().fold(start, pick)).collect()
            };
            let level = PeakLevel {
                seconds_per_bucket: below.seconds_per_bucket * PEAK_LEVEL_FACTOR as f64,
                min: merge(&below.min, f32::min, f32::INFINITY),
                max: merge(&below.max, f32::max, f32::NEG_INFINITY),
            };
            levels.push(level);
        }
        Peaks { levels, duration }
    }

    /// Length of the audio, seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The lowest and highest sample between `t0` and `t1` seconds (`(0, 0)` outside the audio),
    /// read from the coarsest level whose buckets still fit twice into the range.
    #[expect(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN time must give the empty range")]
    pub fn range(&self, t0: f64, t1: f64) -> (f32, f32) {
        let (t0, t1) = (t0.max(0.0), t1.min(self.duration));
        if !(t1 > t0) {
            return (0.0, 0.0);
        }
        let span = t1 - t0;
        let level = self
            .levels
            .iter()
            .rev()
            .find(|l| l.seconds_per_bucket * 2.0 <= span)
            .unwrap_or(&self.levels[0]);
        let first = (t0 / level.seconds_per_bucket).floor() as usize;
        let last = ((t1 / level.seconds_per_bucket).ceil() as usize).min(level.min.len());
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for i in first.min(last)..last {
            lo = lo.min(level.min[i]);
            hi = hi.max(level.max[i]);
        }
        if lo > hi { (0.0, 0.0) } else { (lo, hi) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wav(samples: &[f32], rate: u32) -> Vec<u8> {
        let mut bytes = Cursor::new(Vec::new());
        let spec = hound::WavSpec { channels: 1, sample_rate: rate, bits_per_sample: 32, sample_format: hound::SampleFormat::Float };
        let mut writer = hound::WavWriter::new(&mut bytes, spec).unwrap();
        for s in samples {
            writer.write_sample(*s).unwrap();
        }
        writer.finalize().unwrap();
        bytes.into_inner()
    }

    #[test]
    fn peaks_find_the_extremes_of_any_range_at_every_level() {
        // 2 s at 8 kHz: silence, then one loud click at 1.2345 s, then a quiet tone.
        let rate = 8000;
        let mut samples = vec![0.0f32; 2 * rate as usize];
        samples[(1.2345 * rate as f64) as usize] = -0.9;
        for (i, s) in samples.iter_mut().enumerate().skip(rate as usize * 3 / 2) {
            *s = 0.1 * (i as f32 * 0.3).sin();
        }
        let peaks = Peaks::from_wav(&wav(&samples, rate)).unwrap();
        assert!((peaks.duration() - 2.0).abs() < 1e-9);
        assert_eq!(peaks.range(0.0, 1.0), (0.0, 0.0));
        // the click is found by a narrow window and by a wide one (a coarse level)
        assert_eq!(peaks.range(1.234, 1.236).0, -0.9);
        assert_eq!(peaks.range(0.0, 2.0).0, -0.9);
        let (lo, hi) = peaks.range(1.6, 1.9);
        assert!(lo < -0.09 && hi > 0.09 && hi <= 0.1, "{lo} {hi}");
        assert_eq!(peaks.range(3.0, 4.0), (0.0, 0.0));
        assert_eq!(peaks.range(f64::NAN, 1.0), (0.0, 0.0));
        assert!(Peaks::from_wav(b"not a wav").is_err());
    }
}
