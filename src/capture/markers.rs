//! Readers for optical marker capture: TRC files and plain CSV (3-D position per marker per frame).
//!
//! TRC (Motion Analysis / OpenSim): `PathFileType` line, a `DataRate … NumMarkers … Units` header
//! and its values, a `Frame# Time <marker> …` line, an `X1 Y1 Z1 …` line, then tab-separated rows.
//! CSV: a header with a `Time` column (any case) and `<marker>_X`, `<marker>_Y`, `<marker>_Z`
//! columns (also `.X`/` X`, any case); an optional `Frame` column is ignored.
//!
//! Documented repair: an empty field or `NaN` is an **occluded marker** (exporters write either):
//! the marker's position is linearly interpolated in time between its visible frames (held at the
//! ends) and `visible` records which were seen. Text that is not a number, infinities, a marker
//! that is never visible, missing columns, rows of the wrong length and time that does not increase
//! are typed errors.

use std::path::Path;

use super::error::shorten;
use super::transition::MarkerTrajectories;
use super::{CaptureError, WeightCapture};

/// Marker positions per frame.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerCapture {
    /// Marker names.
    pub names: Vec<String>,
    /// Seconds from the first frame.
    pub times: Vec<f64>,
    /// `positions[frame * markers + marker]` (repaired where occluded).
    pub positions: Vec<[f32; 3]>,
    /// Whether the marker was seen in that frame (same indexing).
    pub visible: Vec<bool>,
    /// Length unit as written in the file (`mm`, `m`, … ; empty if unknown).
    pub units: String,
}

impl MarkerCapture {
    /// Number of markers.
    pub fn marker_count(&self) -> usize {
        self.names.len()
    }

    /// Number of frames.
    pub fn frame_count(&self) -> usize {
        self.times.len()
    }

    /// As marker trajectories for the transition information.
    pub fn trajectories(&self) -> MarkerTrajectories {
        MarkerTrajectories {
            names: self.names.clone(),
            times: self.times.clone(),
            dims: 3,
            positions: self.positions.iter().flatten().copied().collect(),
        }
    }

    /// As a weight-style capture (channels `<marker>_x/_y/_z`; a frame is valid when every marker
    /// was seen), e.g. to resample it with [`super::resample::resample`].
    pub fn to_channels(&self) -> WeightCapture {
        let m = self.marker_count();
        WeightCapture {
            channel_names: self.names.iter().flat_map(|n| ["x", "y", "z"].map(|a| format!("{n}_{a}"))).collect(),
            times: self.times.clone(),
            weights: self.positions.iter().flatten().copied().collect(),
            valid: (0..self.frame_count()).map(|i| self.visible[i * m..(i + 1) * m].iter().all(|v| *v)).collect(),
        }
    }

    fn repair(&mut self, path: &Path) -> Result<(), CaptureError> {
        let m = self.marker_count();
        let n = self.frame_count();
        for j in 0..m {
            let seen: Vec<usize> = (0..n).filter(|&i| self.visible[i * m + j]).collect();
            let (Some(&first), Some(&last)) = (seen.first(), seen.last()) else {
                return Err(CaptureError::BadRow {
                    path: path.to_path_buf(),
                    line: 0,
                    reason: format!("marker `{}` is never visible (drop its columns)", self.names[j]),
                });
            };
            for i in 0..first {
                self.positions[i * m + j] = self.positions[first * m + j];
            }
            for i in last + 1..n {
                self.positions[i * m + j] = self.positions[last * m + j];
            }
            for pair in seen.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                let (pa, pb) = (self.positions[a * m + j], self.positions[b * m + j]);
                for i in a + 1..b {
                    let s = ((self.times[i] - self.times[a]) / (self.times[b] - self.times[a])) as f32;
                    self.positions[i * m + j] = [0, 1, 2].map(|d| pa[d] + s * (pb[d] - pa[d]));
                }
            }
        }
        Ok(())
    }
}

/// Reads a TRC or CSV marker file, by extension (`.trc` is TRC, anything else CSV).
pub fn read_markers(path: &Path) -> Result<MarkerCapture, CaptureError> {
    let text = std::fs::read_to_string(path).map_err(|e| CaptureError::io(path, e))?;
    let is_trc = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    if is_trc { parse_trc(&text, path) } else { parse_marker_csv(&text, path) }
}

/// A field: `Ok(None)` when empty or NaN (occluded), a number otherwise.
fn coordinate(text: &str, path: &Path, line: usize, column: &str) -> Result<Option<f32>, CaptureError> {
    let t = text.trim();
    if t.is_empty() || t.eq_ignore_ascii_case("nan") {
        return Ok(None);
    }
    let value: f64 = t.parse().map_err(|_| CaptureError::BadNumber {
        path: path.to_path_buf(),
        line,
        column: column.to_string(),
        text: shorten(t),
    })?;
    if !value.is_finite() {
        return Err(CaptureError::NotFinite { path: path.to_path_buf(), line, column: column.to_string(), value });
    }
    Ok(Some(value as f32))
}

struct Builder<'p> {
    path: &'p Path,
    capture: MarkerCapture,
    first_time: Option<f64>,
}

impl Builder<'_> {
    fn push_time(&mut self, text: &str, line: usize) -> Result<(), CaptureError> {
        let time: f64 = text.trim().parse().ok().filter(|t: &f64| t.is_finite()).ok_or_else(|| CaptureError::BadTime {
            path: self.path.to_path_buf(),
            line,
            text: shorten(text),
            expected: "seconds as a decimal number",
        })?;
        let t = time - *self.first_time.get_or_insert(time);
        if let Some(&prev) = self.capture.times.last()
            && t <= prev
        {
            return Err(CaptureError::NonMonotonicTime { path: self.path.to_path_buf(), line, previous: prev, time: t });
        }
        self.capture.times.push(t);
        Ok(())
    }

    fn push_marker(&mut self, xyz: [Option<f32>; 3]) {
        match xyz {
            [Some(x), Some(y), Some(z)] => {
                self.capture.positions.push([x, y, z]);
                self.capture.visible.push(true);
            }
            _ => {
                self.capture.positions.push([0.0; 3]);
                self.capture.visible.push(false);
            }
        }
    }

    fn finish(mut self) -> Result<MarkerCapture, CaptureError> {
        if self.capture.times.is_empty() {
            return Err(CaptureError::Empty { path: self.path.to_path_buf() });
        }
        self.capture.repair(self.path)?;
        Ok(self.capture)
    }
}

/// Parses TRC text. `path` is only used in error messages.
pub fn parse_trc(text: &str, path: &Path) -> Result<MarkerCapture, CaptureError> {
    let lines: Vec<&str> = text.lines().collect();
    let missing = |column: &str, found: &str| CaptureError::MissingColumn {
        path: path.to_path_buf(),
        column: column.to_string(),
        format: "TRC",
        found: shorten(found),
    };
    if lines.len() < 5 || !lines[0].starts_with("PathFileType") {
        return Err(missing("PathFileType", lines.first().copied().unwrap_or("")));
    }
    let keys: Vec<&str> = lines[1].split('\t').map(str::trim).collect();
    let values: Vec<&str> = lines[2].split('\t').map(str::trim).collect();
    let units = keys.iter().position(|k| *k == "Units").and_then(|k| values.get(k)).copied().unwrap_or("");
    let names_line: Vec<&str> = lines[3].split('\t').map(str::trim).collect();
    if names_line.first() != Some(&"Frame#") || names_line.get(1) != Some(&"Time") {
        return Err(missing("Frame#\tTime", lines[3]));
    }
    let names: Vec<String> = names_line[2..].iter().filter(|n| !n.is_empty()).map(|n| n.to_string()).collect();
    if names.is_empty() {
        return Err(missing("<marker names>", lines[3]));
    }
    let mut b = Builder {
        path,
        capture: MarkerCapture {
            names: names.clone(),
            times: vec![],
            positions: vec![],
            visible: vec![],
            units: units.to_string(),
        },
        first_time: None,
    };
    for (index, line) in lines.iter().enumerate().skip(5) {
        if line.trim().is_empty() {
            continue;
        }
        let line_no = index + 1;
        let fields: Vec<&str> = line.split('\t').collect();
        let expected = 2 + 3 * names.len();
        // Trailing occluded markers may be cut off entirely; more fields than columns is an error.
        if fields.len() > expected + 1 || fields.len() < 2 {
            return Err(CaptureError::BadRow {
                path: path.to_path_buf(),
                line: line_no,
                reason: format!("{} fields, expected {expected} (Frame#, Time, 3 per marker)", fields.len()),
            });
        }
        b.push_time(fields[1], line_no)?;
        for (j, name) in names.iter().enumerate() {
            let mut xyz = [None; 3];
            for (d, slot) in xyz.iter_mut().enumerate() {
                let text = fields.get(2 + 3 * j + d).copied().unwrap_or("");
                *slot = coordinate(text, path, line_no, &format!("{name} {}", ["X", "Y", "Z"][d]))?;
            }
            b.push_marker(xyz);
        }
    }
    b.finish()
}

/// Parses marker CSV text. `path` is only used in error messages.
pub fn parse_marker_csv(text: &str, path: &Path) -> Result<MarkerCapture, CaptureError> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
    let Some((_, header)) = lines.next() else {
        return Err(CaptureError::Empty { path: path.to_path_buf() });
    };
    let columns: Vec<&str> = header.split(',').map(str::trim).collect();
    let missing = |column: &str| CaptureError::MissingColumn {
        path: path.to_path_buf(),
        column: column.to_string(),
        format: "marker CSV",
        found: shorten(header),
    };
    let time_col = columns.iter().position(|c| c.eq_ignore_ascii_case("time")).ok_or_else(|| missing("Time"))?;
    // marker name -> [x, y, z] column indices
    let mut markers: Vec<(String, [Option<usize>; 3])> = Vec::new();
    for (k, c) in columns.iter().enumerate() {
        let Some((name, axis)) = split_axis(c) else { continue };
        let slot = match markers.iter().position(|(n, _)| *n == name) {
            Some(p) => p,
            None => {
                markers.push((name, [None; 3]));
                markers.len() - 1
            }
        };
        markers[slot].1[axis] = Some(k);
    }
    if markers.is_empty() {
        return Err(missing("<marker>_X"));
    }
    let mut marker_cols = Vec::new();
    for (name, cols) in &markers {
        match cols {
            [Some(x), Some(y), Some(z)] => marker_cols.push([*x, *y, *z]),
            _ => return Err(missing(&format!("{name}_X/_Y/_Z (all three)"))),
        }
    }
    let names: Vec<String> = markers.into_iter().map(|(n, _)| n).collect();
    let mut b = Builder {
        path,
        capture: MarkerCapture { names: names.clone(), times: vec![], positions: vec![], visible: vec![], units: String::new() },
        first_time: None,
    };
    for (index, line) in lines {
        let line_no = index + 1;
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != columns.len() {
            return Err(CaptureError::BadRow {
                path: path.to_path_buf(),
                line: line_no,
                reason: format!("{} fields but the header has {} columns", fields.len(), columns.len()),
            });
        }
        b.push_time(fields[time_col], line_no)?;
        for cols in &marker_cols {
            let mut xyz = [None; 3];
            for d in 0..3 {
                xyz[d] = coordinate(fields[cols[d]], path, line_no, columns[cols[d]])?;
            }
            b.push_marker(xyz);
        }
    }
    b.finish()
}

/// `Nose_X` / `nose.x` / `nose x` -> ("Nose", 0).
fn split_axis(column: &str) -> Option<(String, usize)> {
    let (name, axis) = column.rsplit_once(['_', '.', ' '])?;
    let axis = match axis {
        "X" | "x" => 0,
        "Y" | "y" => 1,
        "Z" | "z" => 2,
        _ => return None,
    };
    (!name.is_empty()).then(|| (name.to_string(), axis))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRC: &str = "PathFileType\t4\t(X/Y/Z)\tface.trc\n\
DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n\
60.00\t60.00\t3\t2\tmm\t60.00\t1\t3\n\
Frame#\tTime\tBrowL\t\t\tLipR\t\t\n\
\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\
\n\
1\t0.000\t1.0\t2.0\t3.0\t10.0\t0.0\t0.0\n\
2\t0.0167\t\t\t\t11.0\t0.0\t0.0\n\
3\t0.0333\t3.0\t2.0\t3.0\t12.0\t0.0\t0.0\n";

    #[test]
    fn reads_trc_and_repairs_occluded_markers() {
        let cap = parse_trc(TRC, Path::new("face.trc")).unwrap();
        assert_eq!(cap.names, vec!["BrowL", "LipR"]);
        assert_eq!(cap.units, "mm");
        assert_eq!(cap.frame_count(), 3);
        assert!(!cap.visible[2]);
        assert!((cap.positions[2][0] - 2.0).abs() < 0.01);
        assert_eq!(cap.positions[5], [12.0, 0.0, 0.0]);
        assert!(!cap.to_channels().valid[1]);
    }

    #[test]
    fn reads_marker_csv() {
        let csv = "Frame,Time,brow_x,brow_y,brow_z,lip.X,lip.Y,lip.Z\n0,0.0,1,2,3,4,5,6\n1,0.1,NaN,NaN,NaN,4,5,7\n2,0.2,1,2,5,4,5,8\n";
        let cap = parse_marker_csv(csv, Path::new("m.csv")).unwrap();
        assert_eq!(cap.names, vec!["brow", "lip"]);
        assert_eq!(cap.positions[2], [1.0, 2.0, 4.0]);
        assert_eq!(cap.trajectories().point(2, 1), &[4.0, 5.0, 8.0]);
    }

    #[test]
    fn marker_errors_are_typed() {
        let p = Path::new("m.csv");
        assert!(matches!(parse_marker_csv("t,a_x,a_y,a_z\n0,1,2,3\n", p), Err(CaptureError::MissingColumn { .. })));
        assert!(matches!(parse_marker_csv("time,a_x,a_y\n0,1,2\n", p), Err(CaptureError::MissingColumn { .. })));
        assert!(matches!(parse_marker_csv("time,a_x,a_y,a_z\n0,1,2\n", p), Err(CaptureError::BadRow { line: 2, .. })));
        assert!(matches!(parse_marker_csv("time,a_x,a_y,a_z\n0,1,x,3\n", p), Err(CaptureError::BadNumber { .. })));
        assert!(matches!(parse_marker_csv("time,a_x,a_y,a_z\n0,1,inf,3\n", p), Err(CaptureError::NotFinite { .. })));
        assert!(matches!(
            parse_marker_csv("time,a_x,a_y,a_z\n0.1,1,2,3\n0.1,1,2,3\n", p),
            Err(CaptureError::NonMonotonicTime { .. })
        ));
        assert!(matches!(parse_marker_csv("time,a_x,a_y,a_z\n0,,,\n1,,,\n", p), Err(CaptureError::BadRow { .. })));
        assert!(matches!(parse_trc("hello\n", Path::new("x.trc")), Err(CaptureError::MissingColumn { .. })));
    }
}
