//! Explicit rules for what a 4-point cubic cannot describe: closed strokes (circle, triangle,
//! rectangle) and sharp corners.
//!
//! All rules work on a stroke resampled to equal arc-length steps and scaled to unit path length
//! (see [`crate::sketch::Stroke::resample_unit`]), so they are invariant to translation and scale.
//!
//! - **Sharp corner**: at point `i` the angle between the chords `p[i] - p[i-k]` and
//!   `p[i+k] - p[i]` (k = [`CORNER_WINDOW`] steps) is at least [`CORNER_ANGLE`]. A contiguous run of
//!   such points is one corner. A circle of 64 points turns about 17 degrees over the window; a
//!   rectangle's corner 90, a triangle's 120, so 45 degrees separates them with margin on both sides.
//! - **Closed**: the gap between the ends is under [`CLOSE_GAP`] of the path length, and the stroke
//!   is not a line drawn out and back (its bounding box's short side is at least [`MIN_THICKNESS`]
//!   of the path length). On a closed stroke the junction of the ends is also a corner when the
//!   final direction and the initial direction differ by at least [`CORNER_ANGLE`].
//! - **Circle**: closed with at most one corner (a single "corner" on a loop is the pen's start or
//!   end hook). **Triangle**: closed with three corners. **Rectangle**: closed with four.
//!
//! The issue lists the corner counts "none, two, three"; we count interior corners of any stroke
//! and report [`CornerClass::None`], `One`, `Two` or `ThreeOrMore` (`One` added because a V or a
//! caret has one).

use nalgebra::Vector2;

/// Chord length (in resampling steps) on each side of a point for the corner angle.
pub const CORNER_WINDOW: usize = 3;
/// Corner window on the smoothed copy of a closed stroke: the smoothing rounds a corner over
/// about its own width, so the chords must reach past it.
pub const CLOSED_CORNER_WINDOW: usize = 5;
/// Least turning angle (radians) of a sharp corner: 45 degrees.
pub const CORNER_ANGLE: f64 = std::f64::consts::FRAC_PI_4;
/// Least turning angle of a corner on a closed stroke's smoothed copy: 60 degrees. A circle of 64
/// points turns 29 degrees over the closed window of 5 steps, a smoothed rectangle corner still
/// about 80.
pub const CLOSED_CORNER_ANGLE: f64 = std::f64::consts::FRAC_PI_3;
/// Largest end-to-end gap of a closed stroke, as a fraction of its path length. A circle's
/// diameter is 0.32 of its perimeter, so 0.1 is a gap of a third of the diameter.
pub const CLOSE_GAP: f64 = 0.1;
/// Least short side of the bounding box of a closed stroke, as a fraction of its path length.
pub const MIN_THICKNESS: f64 = 0.05;

/// A closed shape recognised by rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ClosedShape {
    /// A round loop (ellipses included).
    Circle,
    /// A closed stroke with three sharp corners.
    Triangle,
    /// A closed stroke with four sharp corners.
    Rectangle,
}

/// How many sharp corners a stroke has, in classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CornerClass {
    /// Smooth all along.
    None,
    /// One corner (V, caret, check).
    One,
    /// Two corners (Z, N).
    Two,
    /// Three or more (zigzags, stars).
    ThreeOrMore,
}

impl CornerClass {
    /// The class of a corner count.
    pub fn of(count: usize) -> CornerClass {
        match count {
            0 => CornerClass::None,
            1 => CornerClass::One,
            2 => CornerClass::Two,
            _ => CornerClass::ThreeOrMore,
        }
    }
}

/// What the explicit rules found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShapeRules {
    /// Ends meet (see the module doc).
    pub closed: bool,
    /// Sharp corners along the stroke, the junction of a closed stroke included.
    pub corners: usize,
    /// The closed shape, when the rules name one.
    pub closed_shape: Option<ClosedShape>,
}

impl ShapeRules {
    /// Corner class of [`ShapeRules::corners`].
    pub fn corner_class(&self) -> CornerClass {
        CornerClass::of(self.corners)
    }
}

fn turn_between(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    if a.norm_squared() < 1e-24 || b.norm_squared() < 1e-24 {
        return 0.0;
    }
    (a.x * b.y - a.y * b.x).atan2(a.dot(&b)).abs()
}

/// Half-width (points) of the circular moving average applied to a closed stroke before its
/// corners are counted, so that small teeth or tremble (detail) do not pass for corners.
pub const CLOSED_SMOOTHING: usize = 3;

/// True when the ends meet and the stroke is not a line drawn out and back (module doc).
pub fn is_closed(points: &[Vector2<f64>]) -> bool {
    let (first, last) = (points[0], points[points.len() - 1]);
    let (mut lo, mut hi) = (first, first);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let size = hi - lo;
    (last - first).norm() < CLOSE_GAP && size.x.min(size.y) >= MIN_THICKNESS
}

/// Circular moving average of a closed stroke (window `2 * half_width + 1`), the last point
/// being treated as the neighbour of the first.
pub fn smooth_closed(points: &[Vector2<f64>], half_width: usize, out: &mut Vec<Vector2<f64>>) {
    out.clear();
    let n = points.len();
    // The first and last points coincide (nearly) on a closed stroke: skip the duplicate.
    let ring = n.saturating_sub(1).max(1);
    let h = half_width.min(ring / 2);
    for i in 0..n {
        let mut acc = Vector2::zeros();
        for o in 0..=2 * h {
            acc += points[(i % ring + ring + o - h) % ring];
        }
        out.push(acc / (2 * h + 1) as f64);
    }
}

/// Indices of sharp corners (the sharpest point of each run), interior first; for a closed
/// stroke index 0 stands for the junction of the ends when it is sharp.
pub fn corner_indices(points: &[Vector2<f64>], closed: bool, out: &mut Vec<usize>) {
    out.clear();
    let n = points.len();
    let (k, sharp_angle) = if closed {
        (CLOSED_CORNER_WINDOW, CLOSED_CORNER_ANGLE)
    } else {
        (CORNER_WINDOW, CORNER_ANGLE)
    };
    if n <= 2 * k {
        return;
    }
    let mut run: Option<(usize, f64)> = None;
    for i in k..n - k {
        let turn = turn_between(points[i] - points[i - k], points[i + k] - points[i]);
        if turn >= sharp_angle {
            run = match run {
                Some((j, best)) if best >= turn => Some((j, best)),
                _ => Some((i, turn)),
            };
        } else if let Some((j, _)) = run.take() {
            out.push(j);
        }
    }
    if let Some((j, _)) = run {
        out.push(j);
    }
    if closed {
        let start_dir = points[k] - points[0];
        let end_dir = points[n - 1] - points[n - 1 - k];
        if turn_between(end_dir, start_dir) >= sharp_angle {
            out.push(0);
        }
    }
}

/// Applies the rules to a resampled unit-length stroke (at least 2 points). A closed stroke's
/// corners are counted on its smoothed copy, an open stroke's on the points themselves.
pub fn shape_rules(points: &[Vector2<f64>]) -> ShapeRules {
    let closed = is_closed(points);
    let mut corners = Vec::new();
    if closed {
        let mut smooth = Vec::with_capacity(points.len());
        smooth_closed(points, CLOSED_SMOOTHING, &mut smooth);
        corner_indices(&smooth, true, &mut corners);
    } else {
        corner_indices(points, false, &mut corners);
    }
    rules_from(closed, corners.len())
}

/// The named closed shape (if any) for a closedness and a corner count.
pub fn rules_from(closed: bool, corners: usize) -> ShapeRules {
    let closed_shape = match (closed, corners) {
        (true, 0 | 1) => Some(ClosedShape::Circle),
        (true, 3) => Some(ClosedShape::Triangle),
        (true, 4) => Some(ClosedShape::Rectangle),
        _ => None,
    };
    ShapeRules {
        closed,
        corners,
        closed_shape,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sketch::Stroke;

    fn rules(points: &[(f32, f32)]) -> ShapeRules {
        shape_rules(&Stroke::from_xy(points.iter().copied()).resample_unit(64).unwrap())
    }

    fn polygon(corners: &[(f32, f32)], close: bool) -> Vec<(f32, f32)> {
        let mut out = corners.to_vec();
        if close {
            out.push(corners[0]);
        }
        out
    }

    #[test]
    fn closed_shapes_are_named_by_rule() {
        let circle: Vec<_> = (0..=100)
            .map(|i| {
                let a = i as f32 / 100.0 * std::f32::consts::TAU;
                (50.0 + 40.0 * a.cos(), 50.0 + 30.0 * a.sin())
            })
            .collect();
        assert_eq!(rules(&circle).closed_shape, Some(ClosedShape::Circle));
        let triangle = polygon(&[(0.0, 100.0), (50.0, 0.0), (100.0, 100.0)], true);
        assert_eq!(rules(&triangle).closed_shape, Some(ClosedShape::Triangle));
        let rectangle = polygon(&[(0.0, 0.0), (0.0, 60.0), (100.0, 60.0), (100.0, 0.0)], true);
        assert_eq!(rules(&rectangle).closed_shape, Some(ClosedShape::Rectangle));
        // Started mid-side: the junction is no corner, the four corners still are.
        let mid = [
            (50.0, 0.0),
            (0.0, 0.0),
            (0.0, 60.0),
            (100.0, 60.0),
            (100.0, 0.0),
            (50.0, 0.0),
        ];
        assert_eq!(rules(&mid).closed_shape, Some(ClosedShape::Rectangle));
    }

    #[test]
    fn open_strokes_count_their_corners() {
        assert_eq!(
            rules(&[(0.0, 0.0), (100.0, 0.0)]).corner_class(),
            CornerClass::None
        );
        assert_eq!(
            rules(&[(0.0, 0.0), (50.0, 80.0), (100.0, 0.0)]).corner_class(),
            CornerClass::One
        );
        let z = [(0.0, 0.0), (100.0, 0.0), (0.0, 80.0), (100.0, 80.0)];
        assert_eq!(rules(&z).corner_class(), CornerClass::Two);
        let zigzag: Vec<_> = (0..7)
            .map(|i| (i as f32 * 20.0, if i % 2 == 0 { 0.0 } else { 30.0 }))
            .collect();
        assert_eq!(rules(&zigzag).corner_class(), CornerClass::ThreeOrMore);
        // Out and back along a line is not closed.
        assert!(!rules(&[(0.0, 0.0), (100.0, 0.0), (0.0, 1.0)]).closed);
    }
}
