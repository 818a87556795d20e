//! Reader for Epic's Live Link Face CSV takes (ARKit blendshape weights, usually 30 fps).
//!
//! Format: a header `Timecode,BlendShapeCount,<channel>,…` (52 ARKit weights in PascalCase, then
//! head and eye rotations), then one row per frame. `Timecode` is `HH:MM:SS:FF.fff` at a timecode
//! rate (60 per second in current versions of the app, see [`LiveLinkFaceOptions`]).
//!
//! Documented repair: a row whose `BlendShapeCount` is 0, or that has fewer fields than the header
//! (the app writes `timecode,0` when tracking is lost), is a **tracking loss**: the frame is kept at its
//! time with `valid = false` and its values are filled by [`WeightCapture::repair_gaps`]. Everything
//! else that is wrong (too many fields, text where a number belongs, NaN or infinity, time going
//! backwards or repeating, a missing `Timecode` column) is a typed [`CaptureError`].

use std::path::Path;

use super::error::shorten;
use super::{CaptureError, WeightCapture};

/// Options of the Live Link Face reader.
#[derive(Clone, Copy, Debug)]
pub struct LiveLinkFaceOptions {
    /// Frames per second of the timecode's `FF` field (60 for Live Link Face 1.1 and later).
    pub timecode_rate: f64,
}

impl Default for LiveLinkFaceOptions {
    fn default() -> Self {
        LiveLinkFaceOptions { timecode_rate: 60.0 }
    }
}

/// Reads a Live Link Face CSV file with default options; tracking losses are marked and repaired.
pub fn read_live_link_face(path: &Path) -> Result<WeightCapture, CaptureError> {
    let text = std::fs::read_to_string(path).map_err(|e| CaptureError::io(path, e))?;
    parse_live_link_face(&text, path, LiveLinkFaceOptions::default())
}

/// Parses Live Link Face CSV text. `path` is only used in error messages.
pub fn parse_live_link_face(
    text: &str,
    path: &Path,
    options: LiveLinkFaceOptions,
) -> Result<WeightCapture, CaptureError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(CaptureError::Empty { path: path.to_path_buf() });
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let missing = |column: &str| CaptureError::MissingColumn {
        path: path.to_path_buf(),
        column: column.to_string(),
        format: "Live Link Face CSV",
        found: shorten(&names.join(",")),
    };
    let time_col = names.iter().position(|n| *n == "Timecode").ok_or_else(|| missing("Timecode"))?;
    let count_col =
        names.iter().position(|n| *n == "BlendShapeCount").ok_or_else(|| missing("BlendShapeCount"))?;
    // Some versions end the header with a trailing comma; an empty name is not a channel.
    let channel_cols: Vec<usize> = (0..names.len())
        .filter(|&k| k != time_col && k != count_col && !names[k].is_empty())
        .collect();
    if channel_cols.is_empty() {
        return Err(missing("<blendshape channels>"));
    }
    let channels = channel_cols.len();
    let mut cap = WeightCapture {
        channel_names: channel_cols.iter().map(|&k| names[k].to_string()).collect(),
        times: Vec::new(),
        weights: Vec::new(),
        valid: Vec::new(),
    };
    let mut first_time: Option<f64> = None;
    let mut fields: Vec<&str> = Vec::with_capacity(names.len());
    for (index, line) in lines {
        let line_no = index + 1;
        fields.clear();
        fields.extend(line.split(',').map(str::trim));
        // A trailing comma yields one empty field too many; ignore exactly that.
        if fields.len() > names.len() && fields.last() == Some(&"") {
            fields.pop();
        }
        if fields.len() > names.len() {
            return Err(CaptureError::BadRow {
                path: path.to_path_buf(),
                line: line_no,
                reason: format!(
                    "{} fields but the header has {} columns (a merged or corrupted row?)",
                    fields.len(),
                    names.len()
                ),
            });
        }
        let timecode = fields.get(time_col).copied().unwrap_or("");
        let absolute = parse_timecode(timecode, options.timecode_rate).ok_or_else(|| CaptureError::BadTime {
            path: path.to_path_buf(),
            line: line_no,
            text: shorten(timecode),
            expected: "HH:MM:SS:FF or HH:MM:SS:FF.fff",
        })?;
        let start = *first_time.get_or_insert(absolute);
        let mut time = absolute - start;
        // A take that runs over midnight: the timecode wraps from 23:59:59 to 00:00:00.
        if let Some(&prev) = cap.times.last() {
            if time < prev - 12.0 * 3600.0 {
                time += 24.0 * 3600.0;
            }
            if time <= prev {
                return Err(CaptureError::NonMonotonicTime {
                    path: path.to_path_buf(),
                    line: line_no,
                    previous: prev,
                    time,
                });
            }
        }
        let count_text = fields.get(count_col).copied().unwrap_or("0");
        let count: i64 = count_text.parse().map_err(|_| CaptureError::BadNumber {
            path: path.to_path_buf(),
            line: line_no,
            column: "BlendShapeCount".into(),
            text: shorten(count_text),
        })?;
        let tracked = count > 0 && fields.len() == names.len();
        cap.times.push(time);
        cap.valid.push(tracked);
        if !tracked {
            cap.weights.extend(std::iter::repeat_n(0.0, channels));
            continue;
        }
        for &k in &channel_cols {
            let text = fields[k];
            let value: f64 = text.parse().map_err(|_| CaptureError::BadNumber {
                path: path.to_path_buf(),
                line: line_no,
                column: names[k].to_string(),
                text: shorten(text),
            })?;
            if !value.is_finite() {
                return Err(CaptureError::NotFinite {
                    path: path.to_path_buf(),
                    line: line_no,
                    column: names[k].to_string(),
                    value,
                });
            }
            cap.weights.push(value as f32);
        }
    }
    if cap.times.is_empty() {
        return Err(CaptureError::Empty { path: path.to_path_buf() });
    }
    if !cap.repair_gaps() {
        return Err(CaptureError::NoValidFrames { path: path.to_path_buf() });
    }
    Ok(cap)
}

/// `HH:MM:SS:FF[.fff]` to seconds since midnight, with `FF` (and its fraction) at `rate` per second.
fn parse_timecode(text: &str, rate: f64) -> Option<f64> {
    let mut parts = text.split(':');
    let h: f64 = parts.next()?.parse().ok()?;
    let m: f64 = parts.next()?.parse().ok()?;
    let s: f64 = parts.next()?.parse().ok()?;
    let f: f64 = parts.next()?.parse().ok()?;
    if parts.next().is_some() || !(h.is_finite() && m.is_finite() && s.is_finite() && f.is_finite()) {
        return None;
    }
    if h < 0.0 || !(0.0..60.0).contains(&m) || !(0.0..61.0).contains(&s) || f < 0.0 {
        return None;
    }
    Some(h * 3600.0 + m * 60.0 + s + f / rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEADER: &str = "Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen";

    fn parse(text: &str) -> Result<WeightCapture, CaptureError> {
        parse_live_link_face(text, Path::new("test.csv"), LiveLinkFaceOptions::default())
    }

    #[test]
    fn reads_frames_and_timecode() {
        let cap = parse(&format!("{HEADER}\n10:00:00:00.000,2,0.1,0.2\n10:00:00:02.000,2,0.3,0.4\n")).unwrap();
        assert_eq!(cap.channel_names, vec!["EyeBlinkLeft", "JawOpen"]);
        assert_eq!(cap.frame_count(), 2);
        assert!((cap.times[1] - 1.0 / 30.0).abs() < 1e-9);
        assert_eq!(cap.frame(1), &[0.3, 0.4]);
    }

    #[test]
    fn tracking_loss_rows_are_marked_and_repaired() {
        let text = format!(
            "{HEADER}\n10:00:00:00.000,2,0.0,0.0\n10:00:00:02.000,0\n10:00:00:04.000,2,0.5\n10:00:00:06.000,2,0.3,0.6\n"
        );
        let cap = parse(&text).unwrap();
        assert_eq!(cap.valid, vec![true, false, false, true]);
        assert!((cap.frame(1)[0] - 0.1).abs() < 1e-6);
        assert!((cap.frame(2)[1] - 0.4).abs() < 1e-6);
    }

    #[test]
    fn missing_timecode_column_is_an_error() {
        let err = parse("Time,BlendShapeCount,JawOpen\n0,1,0.5\n").unwrap_err();
        assert!(matches!(err, CaptureError::MissingColumn { ref column, .. } if column == "Timecode"), "{err}");
    }

    #[test]
    fn missing_count_column_is_an_error() {
        let err = parse("Timecode,JawOpen\n10:00:00:00.000,0.5\n").unwrap_err();
        assert!(matches!(err, CaptureError::MissingColumn { ref column, .. } if column == "BlendShapeCount"));
    }

    #[test]
    fn nan_is_an_error_with_line_and_column() {
        let err = parse(&format!("{HEADER}\n10:00:00:00.000,2,0.1,NaN\n")).unwrap_err();
        match err {
            CaptureError::NotFinite { line, column, .. } => {
                assert_eq!(line, 2);
                assert_eq!(column, "JawOpen");
            }
            other => panic!("expected NotFinite, got {other}"),
        }
    }

    #[test]
    fn text_in_a_number_field_is_an_error() {
        let err = parse(&format!("{HEADER}\n10:00:00:00.000,2,0.1,abc\n")).unwrap_err();
        assert!(matches!(err, CaptureError::BadNumber { line: 2, .. }), "{err}");
    }

    #[test]
    fn non_monotonic_time_is_an_error() {
        let text = format!("{HEADER}\n10:00:00:04.000,2,0.1,0.1\n10:00:00:02.000,2,0.1,0.1\n");
        assert!(matches!(parse(&text).unwrap_err(), CaptureError::NonMonotonicTime { line: 3, .. }));
        let dup = format!("{HEADER}\n10:00:00:04.000,2,0.1,0.1\n10:00:00:04.000,2,0.1,0.1\n");
        assert!(matches!(parse(&dup).unwrap_err(), CaptureError::NonMonotonicTime { .. }));
    }

    #[test]
    fn bad_timecode_and_long_rows_are_errors() {
        assert!(matches!(parse(&format!("{HEADER}\nnoon,2,0.1,0.1\n")).unwrap_err(), CaptureError::BadTime { .. }));
        let long = format!("{HEADER}\n10:00:00:00.000,2,0.1,0.1,0.3\n");
        assert!(matches!(parse(&long).unwrap_err(), CaptureError::BadRow { line: 2, .. }));
    }

    #[test]
    fn empty_and_all_lost_are_errors() {
        assert!(matches!(parse("").unwrap_err(), CaptureError::Empty { .. }));
        assert!(matches!(parse(&format!("{HEADER}\n")).unwrap_err(), CaptureError::Empty { .. }));
        let lost = format!("{HEADER}\n10:00:00:00.000,0\n10:00:00:02.000,0\n");
        assert!(matches!(parse(&lost).unwrap_err(), CaptureError::NoValidFrames { .. }));
    }
}
