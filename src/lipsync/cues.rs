//! Mouth-cue interchange with Rhubarb Lip Sync: read its TSV, JSON and XML exports, write TSV,
//! JSON and XML in the same forms, so tracks made here and by Rhubarb can be swapped; and CSV
//! (`start,end,shape`, this crate's own, for spreadsheets and pipeline scripts).
//!
//! A [`CueTrack`] is a list of cues (start time, shape), each lasting until the next one, plus
//! the audio's duration. Rhubarb's TSV has no duration field: its last line (shape X) is at the
//! end of the audio, so reading TSV takes the last line's time as the duration, and writing TSV
//! appends such a line when the last cue starts before the end.

use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::face::MouthShape;

/// One mouth cue: `shape` from `start` until the next cue.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MouthCue {
    /// Seconds from the start of the audio.
    pub start: f64,
    /// Shape shown.
    pub shape: MouthShape,
}

/// A cue track with the duration of its audio.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CueTrack {
    /// Cues sorted by start time.
    pub cues: Vec<MouthCue>,
    /// Length of the audio, seconds.
    pub duration: f64,
}

/// What can be wrong with a cue file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CueError {
    /// A TSV line that is not `time<TAB>shape`.
    #[error("cue TSV line {line}: {detail} (expected `seconds<TAB>shape`, shape one of A-H or X)")]
    Tsv {
        /// 1-based line number.
        line: usize,
        /// What was wrong.
        detail: String,
    },
    /// JSON that does not match Rhubarb's `{"metadata": .., "mouthCues": [..]}` form.
    #[error("cue JSON is not in Rhubarb's form: {0}")]
    Json(#[from] serde_json::Error),
    /// XML that does not match Rhubarb's `<rhubarbResult>` form.
    #[error("cue XML is not in Rhubarb's form: {0}")]
    Xml(String),
    /// A shape letter other than A-H or X.
    #[error("unknown mouth shape {0:?}; expected one of A-H or X")]
    Shape(String),
    /// Times going backwards or negative.
    #[error("cue times must be non-negative and non-decreasing (cue {index} at {time} s)")]
    Order {
        /// Index of the offending cue.
        index: usize,
        /// Its time.
        time: f64,
    },
    /// The file has no cues.
    #[error("the cue file holds no cues")]
    Empty,
    /// The file's extension is not .tsv, .json or .xml (or, for writing, .csv).
    #[error("unknown cue file type {0:?}; use .tsv, .json or .xml (or .csv to write)")]
    UnknownFormat(String),
    /// Reading or writing the file failed.
    #[error("cue file I/O failed: {0}")]
    Io(#[from] std::io::Error),
    /// The cues last longer than playback takes (a day).
    #[error("the cues last {0} s; at most 86400 s (24 hours) can be played; split the file")]
    TooLong(f64),
}

fn parse_shape(text: &str) -> Result<MouthShape, CueError> {
    let mut chars = text.trim().chars();
    match (chars.next(), chars.next()) {
        (Some(c), None) => MouthShape::from_letter(c).ok_or_else(|| CueError::Shape(text.into())),
        _ => Err(CueError::Shape(text.into())),
    }
}

impl CueTrack {
    fn validated(self) -> Result<CueTrack, CueError> {
        if self.cues.is_empty() {
            return Err(CueError::Empty);
        }
        let mut last = 0.0;
        for (index, cue) in self.cues.iter().enumerate() {
            if !cue.start.is_finite() || cue.start < last {
                return Err(CueError::Order { index, time: cue.start });
            }
            last = cue.start;
        }
        if self.duration.is_nan() || self.duration < last {
            return Err(CueError::Order { index: self.cues.len(), time: self.duration });
        }
        Ok(self)
    }

    /// The shape shown at `t` seconds.
    pub fn shape_at(&self, t: f64) -> MouthShape {
        shape_at(&self.cues, t)
    }

    /// End time of cue `index` (the next cue's start, or the duration).
    pub fn cue_end(&self, index: usize) -> f64 {
        self.cues.get(index + 1).map_or(self.duration, |c| c.start)
    }

    /// Parses Rhubarb's TSV export (`seconds<TAB>shape` lines; blank lines ignored).
    pub fn from_tsv(text: &str) -> Result<CueTrack, CueError> {
        let mut cues = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let mut fields = line.split_whitespace();
            let (Some(time), Some(shape)) = (fields.next(), fields.next()) else {
                if line.trim().is_empty() {
                    continue;
                }
                return Err(CueError::Tsv { line: i + 1, detail: "missing a field".into() });
            };
            let start = time
                .parse::<f64>()
                .map_err(|e| CueError::Tsv { line: i + 1, detail: format!("time {time:?}: {e}") })?;
            cues.push(MouthCue { start, shape: parse_shape(shape)? });
        }
        let duration = cues.last().map_or(0.0, |c| c.start);
        CueTrack { cues, duration }.validated()
    }

    /// Writes Rhubarb's TSV form: one line per cue, times with two decimals, and a final X line
    /// at the duration.
    pub fn to_tsv(&self) -> String {
        let mut out = String::new();
        for cue in &self.cues {
            let _ = writeln!(out, "{:.2}\t{}", cue.start, cue.shape.letter());
        }
        let ends_at_duration = self.cues.last().is_some_and(|c| format!("{:.2}", c.start) == format!("{:.2}", self.duration));
        if !ends_at_duration {
            let _ = writeln!(out, "{:.2}\tX", self.duration);
        }
        out
    }

    /// Parses Rhubarb's JSON export.
    pub fn from_json(text: &str) -> Result<CueTrack, CueError> {
        let file: RhubarbJson = serde_json::from_str(text)?;
        let mut cues = Vec::with_capacity(file.mouth_cues.len());
        let mut end: f64 = 0.0;
        for cue in &file.mouth_cues {
            cues.push(MouthCue { start: cue.start, shape: parse_shape(&cue.value)? });
            end = end.max(cue.end);
        }
        let duration = file.metadata.and_then(|m| m.duration).unwrap_or(end).max(end);
        CueTrack { cues, duration }.validated()
    }

    /// Writes Rhubarb's JSON form (`sound_file` goes into the metadata).
    pub fn to_json(&self, sound_file: &str) -> String {
        let file = RhubarbJson {
            metadata: Some(RhubarbMetadata { sound_file: Some(sound_file.to_string()), duration: Some(round2(self.duration)) }),
            mouth_cues: (0..self.cues.len())
                .map(|i| RhubarbJsonCue {
                    start: round2(self.cues[i].start),
                    end: round2(self.cue_end(i)),
                    value: self.cues[i].shape.letter().to_string(),
                })
                .collect(),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }

    /// Parses Rhubarb's XML export (`<rhubarbResult><mouthCues><mouthCue start= end=>X</mouthCue>`).
    pub fn from_xml(text: &str) -> Result<CueTrack, CueError> {
        let xml_error = |e: String| CueError::Xml(e);
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let document = roxmltree::Document::parse(text).map_err(|e| xml_error(e.to_string()))?;
        let root = document
            .descendants()
            .find(|n| n.has_tag_name("rhubarbResult"))
            .ok_or_else(|| xml_error("no <rhubarbResult> element".into()))?;
        let number = |node: &roxmltree::Node, what: &str, value: &str| -> Result<f64, CueError> {
            value
                .trim()
                .parse::<f64>()
                .map_err(|e| xml_error(format!("{} {what} {value:?}: {e}", node.tag_name().name())))
        };
        let mut duration: Option<f64> = None;
        if let Some(node) = root.descendants().find(|n| n.has_tag_name("duration")) {
            duration = Some(number(&node, "text", node.text().unwrap_or(""))?);
        }
        let mut cues = Vec::new();
        let mut end: f64 = 0.0;
        for cue in root.descendants().filter(|n| n.has_tag_name("mouthCue")) {
            let start = cue.attribute("start").ok_or_else(|| xml_error("mouthCue without start".into()))?;
            let start = number(&cue, "start", start)?;
            if let Some(e) = cue.attribute("end") {
                end = end.max(number(&cue, "end", e)?);
            }
            let shape_text = cue.text().ok_or_else(|| xml_error("mouthCue without a shape".into()))?;
            cues.push(MouthCue { start, shape: parse_shape(shape_text)? });
        }
        let duration = duration.unwrap_or(end).max(end);
        CueTrack { cues, duration }.validated()
    }

    /// Writes Rhubarb's XML form.
    pub fn to_xml(&self, sound_file: &str) -> String {
        let escaped = sound_file.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        let mut out = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n");
        let _ = writeln!(out, "    <soundFile>{escaped}</soundFile>\n    <duration>{:.2}</duration>", self.duration);
        out.push_str("  </metadata>\n  <mouthCues>\n");
        for i in 0..self.cues.len() {
            let _ = writeln!(
                out,
                "    <mouthCue start=\"{:.2}\" end=\"{:.2}\">{}</mouthCue>",
                self.cues[i].start,
                self.cue_end(i),
                self.cues[i].shape.letter()
            );
        }
        out.push_str("  </mouthCues>\n</rhubarbResult>\n");
        out
    }

    /// Reads a cue file, choosing the parser by extension (.tsv, .json, .xml).
    pub fn load(path: impl AsRef<Path>) -> Result<CueTrack, CueError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)?;
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("tsv") | Some("txt") => CueTrack::from_tsv(&text),
            Some("json") => CueTrack::from_json(&text),
            Some("xml") => CueTrack::from_xml(&text),
            other => Err(CueError::UnknownFormat(other.unwrap_or("").to_string())),
        }
    }

    /// CSV: a header line `start,end,shape`, then one line per cue with its start and end in
    /// seconds (two decimals, like the other formats) and its shape letter; the last cue ends at
    /// the audio's duration.
    pub fn to_csv(&self) -> String {
        let mut out = String::from("start,end,shape\n");
        for (i, cue) in self.cues.iter().enumerate() {
            let _ = writeln!(out, "{:.2},{:.2},{}", cue.start, self.cue_end(i), cue.shape.letter());
        }
        out
    }

    /// Writes a cue file atomically (temporary file in the same folder, then rename), choosing
    /// the form by extension (.tsv, .json, .xml, .csv).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), CueError> {
        let path = path.as_ref();
        let sound = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        let text = match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("tsv") | Some("txt") => self.to_tsv(),
            Some("json") => self.to_json(sound),
            Some("xml") => self.to_xml(sound),
            Some("csv") => self.to_csv(),
            other => return Err(CueError::UnknownFormat(other.unwrap_or("").to_string())),
        };
        write_atomic(path, text.as_bytes())?;
        Ok(())
    }
}

/// The shape a cue track shows at time `t` (the first cue's shape before it starts).
pub fn shape_at(cues: &[MouthCue], t: f64) -> MouthShape {
    let mut shape = cues.first().map_or(MouthShape::X, |c| c.shape);
    for cue in cues {
        if cue.start <= t {
            shape = cue.shape;
        } else {
            break;
        }
    }
    shape
}

/// Writes `bytes` to `path` atomically (see [`crate::io::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    crate::io::write_atomic(path, bytes)
}

fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct RhubarbJson {
    #[serde(default)]
    metadata: Option<RhubarbMetadata>,
    mouth_cues: Vec<RhubarbJsonCue>,
}

#[derive(Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
struct RhubarbMetadata {
    #[serde(default)]
    sound_file: Option<String>,
    #[serde(default)]
    duration: Option<f64>,
}

#[derive(Serialize, Deserialize)]
struct RhubarbJsonCue {
    start: f64,
    end: f64,
    value: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> CueTrack {
        let shapes = [MouthShape::X, MouthShape::B, MouthShape::D, MouthShape::A, MouthShape::F, MouthShape::X];
        CueTrack {
            cues: shapes.iter().enumerate().map(|(i, &shape)| MouthCue { start: (i * 17) as f64 / 100.0, shape }).collect(),
            duration: 1.2,
        }
    }

    #[test]
    fn tsv_round_trips() {
        let track = sample();
        let text = track.to_tsv();
        assert!(text.starts_with("0.00\tX\n"));
        assert!(text.ends_with("1.20\tX\n"));
        let back = CueTrack::from_tsv(&text).unwrap();
        // TSV carries the end as an extra X cue at the duration
        assert_eq!(&back.cues[..track.cues.len()], &track.cues[..]);
        assert_eq!(back.duration, 1.2);
        assert_eq!(CueTrack::from_tsv(&back.to_tsv()).unwrap(), back);
    }

    #[test]
    fn json_round_trips() {
        let track = sample();
        let back = CueTrack::from_json(&track.to_json("speech.wav")).unwrap();
        assert_eq!(back, track);
    }

    #[test]
    fn xml_round_trips() {
        let track = sample();
        let back = CueTrack::from_xml(&track.to_xml("a <b> & c.wav")).unwrap();
        assert_eq!(back, track);
    }

    #[test]
    fn reads_rhubarb_exports() {
        let json = r#"{
  "metadata": { "soundFile": "x.wav", "duration": 0.62 },
  "mouthCues": [
    { "start": 0.00, "end": 0.05, "value": "X" },
    { "start": 0.05, "end": 0.27, "value": "D" },
    { "start": 0.27, "end": 0.62, "value": "X" }
  ]
}"#;
        let xml = r#"<?xml version="1.0" encoding="utf-8"?>
<rhubarbResult>
  <metadata>
    <soundFile>x.wav</soundFile>
    <duration>0.62</duration>
  </metadata>
  <mouthCues>
    <mouthCue start="0.00" end="0.05">X</mouthCue>
    <mouthCue start="0.05" end="0.27">D</mouthCue>
    <mouthCue start="0.27" end="0.62">X</mouthCue>
  </mouthCues>
</rhubarbResult>"#;
        let tsv = "0.00\tX\n0.05\tD\n0.27\tX\n0.62\tX\n";
        let a = CueTrack::from_json(json).unwrap();
        let b = CueTrack::from_xml(xml).unwrap();
        let c = CueTrack::from_tsv(tsv).unwrap();
        assert_eq!(a, b);
        assert_eq!(a.duration, 0.62);
        assert_eq!(c.duration, 0.62);
        for t in [0.01, 0.1, 0.3, 0.6] {
            assert_eq!(a.shape_at(t), c.shape_at(t));
        }
    }

    #[test]
    fn bad_cue_files_are_typed_errors() {
        assert!(matches!(CueTrack::from_tsv("0.0\tQ\n"), Err(CueError::Shape(_))));
        assert!(matches!(CueTrack::from_tsv("zero\tA\n"), Err(CueError::Tsv { line: 1, .. })));
        assert!(matches!(CueTrack::from_tsv("0.5\tA\n0.2\tB\n"), Err(CueError::Order { .. })));
        assert!(matches!(CueTrack::from_tsv(""), Err(CueError::Empty)));
        assert!(matches!(CueTrack::from_json("{\"mouthCues\": 3}"), Err(CueError::Json(_))));
        assert!(matches!(CueTrack::from_xml("<other/>"), Err(CueError::Xml(_))));
        assert!(matches!(CueTrack::from_xml("<rhubarbResult><mouthCues><mouthCue start=\"x\">A</mouthCue></mouthCues></rhubarbResult>"), Err(CueError::Xml(_))));
    }

    #[test]
    fn files_save_atomically_and_load_by_extension() {
        let dir = std::env::temp_dir().join(format!("lipsync_cues_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let track = sample();
        for ext in ["tsv", "json", "xml"] {
            let path = dir.join(format!("t.{ext}"));
            track.save(&path).unwrap();
            let back = CueTrack::load(&path).unwrap();
            assert_eq!(back.shape_at(0.5), track.shape_at(0.5));
            assert_eq!(back.duration, 1.2);
        }
        assert!(matches!(track.save(dir.join("t.doc")), Err(CueError::UnknownFormat(_))));
        let leftovers = std::fs::read_dir(&dir).unwrap().filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().contains(".tmp")).count();
        assert_eq!(leftovers, 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
