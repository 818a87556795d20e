//! Import of stroke sets in the $1 unistroke gesture-log format (Wobbrock, Wilson and Li, UIST
//! 2007): one XML file per sample,
//! `<Gesture Name="arrow01" Subject="2" Speed="medium" Number="1" ...>` with
//! `<Point X=".." Y=".." T=".."/>` children, `T` in milliseconds on an absolute clock, `Y` growing
//! downward. Files may start with a UTF-8 byte-order mark, which is skipped.
//!
//! The loader is plain user code: it turns such a log into a [`Stroke`] (times in seconds from the
//! first point) labelled with its gesture name, so a user can import a recorded stroke set as
//! templates. It does not validate the stroke for analysis; [`Stroke::validate`] does that.

use std::path::{Path, PathBuf};

use super::stroke::{Stroke, StrokePoint};

/// One gesture sample from a log.
#[derive(Clone, Debug, PartialEq)]
pub struct GestureLog {
    /// The gesture's name without the sample number: `arrow` for `Name="arrow01"`.
    pub gesture: String,
    /// The `Name` attribute as written (`arrow01`).
    pub sample_name: String,
    /// The `Subject` attribute (empty when absent).
    pub subject: String,
    /// The `Speed` attribute (`slow`, `medium`, `fast`; empty when absent).
    pub speed: String,
    /// The `Number` attribute, else the digits at the end of `Name`, else 0.
    pub number: u32,
    /// The points, `t` in seconds from the first point.
    pub stroke: Stroke,
}

/// What went wrong while reading a $1 log.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DollarLogError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not UTF-8 text.
    #[error("{path} is not UTF-8 text: is it really a $1 gesture log?")]
    NotText {
        /// The file.
        path: PathBuf,
    },
    /// The XML is malformed.
    #[error("{path}: malformed XML at line {position}: {message}")]
    Xml {
        /// The file (empty when parsing a string).
        path: PathBuf,
        /// Line of the error.
        position: u64,
        /// The parser's message.
        message: String,
    },
    /// There is no `<Gesture>` element.
    #[error("{path}: no <Gesture> element: this is not a $1 gesture log")]
    NoGesture {
        /// The file.
        path: PathBuf,
    },
    /// A required attribute is missing.
    #[error("{path}: <{element}> lacks the {attribute} attribute")]
    MissingAttribute {
        /// The file.
        path: PathBuf,
        /// Element name.
        element: &'static str,
        /// Attribute name.
        attribute: &'static str,
    },
    /// An attribute is not a number.
    #[error("{path}: point {index}: {attribute}={value:?} is not a number")]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// Index of the point.
        index: usize,
        /// Attribute name.
        attribute: &'static str,
        /// The text found.
        value: String,
    },
    /// A folder holds no `.xml` file.
    #[error("{path} holds no .xml gesture logs")]
    EmptyFolder {
        /// The folder.
        path: PathBuf,
    },
}

/// Parses one log from its text (`path` is only used in error messages).
pub fn parse_gesture_log(text: &str, path: &Path) -> Result<GestureLog, DollarLogError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let document = roxmltree::Document::parse(text).map_err(|e| DollarLogError::Xml {
        path: path.to_path_buf(),
        position: e.pos().row as u64,
        message: e.to_string(),
    })?;
    let gesture = document
        .descendants()
        .find(|n| n.has_tag_name("Gesture"))
        .ok_or_else(|| DollarLogError::NoGesture { path: path.to_path_buf() })?;
    let mut log = gesture_header(&gesture, path)?;
    let mut times_ms: Vec<f64> = Vec::new();
    let mut xy: Vec<(f32, f32)> = Vec::new();
    for point in gesture.descendants().filter(|n| n.has_tag_name("Point")) {
        let index = xy.len();
        let x = number_attribute(&point, "X", index, path)?;
        let y = number_attribute(&point, "Y", index, path)?;
        let t = number_attribute(&point, "T", index, path)?;
        xy.push((x as f32, y as f32));
        times_ms.push(t);
    }
    // Subtract the first time in f64: the absolute clock does not fit an f32's precision.
    let t0 = times_ms.first().copied().unwrap_or(0.0);
    log.stroke.points = xy
        .iter()
        .zip(&times_ms)
        .map(|(&(x, y), &t)| StrokePoint::new(x, y, ((t - t0) / 1000.0) as f32))
        .collect();
    Ok(log)
}

fn attribute(e: &roxmltree::Node, name: &str) -> Option<String> {
    e.attribute(name).map(str::to_string)
}

fn gesture_header(e: &roxmltree::Node, path: &Path) -> Result<GestureLog, DollarLogError> {
    let sample_name = attribute(e, "Name").ok_or_else(|| DollarLogError::MissingAttribute {
        path: path.to_path_buf(),
        element: "Gesture",
        attribute: "Name",
    })?;
    let gesture = sample_name.trim_end_matches(|c: char| c.is_ascii_digit()).to_string();
    let number = attribute(e, "Number")
        .and_then(|n| n.trim().parse().ok())
        .or_else(|| sample_name[gesture.len()..].parse().ok())
        .unwrap_or(0);
    Ok(GestureLog {
        gesture,
        sample_name,
        subject: attribute(e, "Subject").unwrap_or_default(),
        speed: attribute(e, "Speed").unwrap_or_default(),
        number,
        stroke: Stroke::default(),
    })
}

fn number_attribute(e: &roxmltree::Node, name: &'static str, index: usize, path: &Path) -> Result<f64, DollarLogError> {
    let text = attribute(e, name).ok_or_else(|| DollarLogError::MissingAttribute {
        path: path.to_path_buf(),
        element: "Point",
        attribute: name,
    })?;
    text.trim().parse().map_err(|_| DollarLogError::BadNumber {
        path: path.to_path_buf(),
        index,
        attribute: name,
        value: text,
    })
}

/// Reads one log file.
pub fn load_gesture_log(path: &Path) -> Result<GestureLog, DollarLogError> {
    let bytes = std::fs::read(path).map_err(|source| DollarLogError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|_| DollarLogError::NotText {
        path: path.to_path_buf(),
    })?;
    parse_gesture_log(&text, path)
}

/// Reads every `.xml` file of a folder (not recursive), sorted by file name.
pub fn load_gesture_folder(dir: &Path) -> Result<Vec<GestureLog>, DollarLogError> {
    let io = |source| DollarLogError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(io)?
        .filter_map(|entry| entry.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml")))
        .collect();
    if files.is_empty() {
        return Err(DollarLogError::EmptyFolder {
            path: dir.to_path_buf(),
        });
    }
    files.sort();
    files.iter().map(|p| load_gesture_log(p)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SAMPLE: &str = "\u{feff}<?xml version=\"1.0\" encoding=\"utf-8\" standalone=\"yes\"?>\n\
        <Gesture Name=\"arrow03\" Subject=\"2\" Speed=\"medium\" Number=\"3\" NumPts=\"3\">\n\
        <Point X=\"50\" Y=\"242\" T=\"11435895\" />\n\
        <Point X=\"52\" Y=\"240\" T=\"11435910\" />\n\
        <Point X=\"54.5\" Y=\"239\" T=\"11435922\" />\n\
        </Gesture>";

    #[test]
    fn parses_a_log_with_a_byte_order_mark() {
        let log = parse_gesture_log(SAMPLE, Path::new("arrow03.xml")).unwrap();
        assert_eq!(log.gesture, "arrow");
        assert_eq!(
            (log.subject.as_str(), log.speed.as_str(), log.number),
            ("2", "medium", 3)
        );
        assert_eq!(log.stroke.len(), 3);
        assert_eq!(log.stroke.points[2], StrokePoint::new(54.5, 239.0, 0.027));
    }

    #[test]
    fn bad_logs_get_typed_errors() {
        let p = Path::new("x.xml");
        assert!(matches!(
            parse_gesture_log("<Other/>", p),
            Err(DollarLogError::NoGesture { .. })
        ));
        assert!(matches!(
            parse_gesture_log(
                "<Gesture Name=\"a1\"><Point X=\"1\" Y=\"q\" T=\"0\"/></Gesture>",
                p
            ),
            Err(DollarLogError::BadNumber { attribute: "Y", .. })
        ));
        assert!(matches!(
            parse_gesture_log("<Gesture Name=\"a1\"><Point X=\"1\" T=\"0\"/></Gesture>", p),
            Err(DollarLogError::MissingAttribute { attribute: "Y", .. })
        ));
        assert!(matches!(
            parse_gesture_log("<Gesture Name=\"a1\"><Point", p),
            Err(DollarLogError::Xml { .. })
        ));
        assert!(matches!(
            load_gesture_log(Path::new("/nonexistent/x.xml")),
            Err(DollarLogError::Io { .. })
        ));
    }
}
