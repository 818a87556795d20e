//! Strokes as they come from a pointer, their validation, and arc-length resampling.
//!
//! # Coordinates
//! A [`Stroke`] is in **screen coordinates**: `x` grows to the right, `y` grows **downward** (as in
//! window cursor positions and the $1 logs), in any unit (pixels usually). `t` is in seconds on any
//! clock (only differences matter). Nothing in the analysis depends on the unit: every feature is
//! computed after scaling the stroke to unit path length.
//!
//! # What is accepted
//! [`Stroke::validate`] decides, once, whether a stroke can be analysed:
//!
//! | input | result |
//! |---|---|
//! | no points | [`StrokeError::Empty`] |
//! | one point (a tap) | [`StrokeError::SinglePoint`] |
//! | a NaN or infinite `x`, `y` or `t` | [`StrokeError::NonFinite`] (index of the first bad point) |
//! | all points at one place (path length 0) | [`StrokeError::ZeroLength`] |
//! | a time earlier than the previous point's | [`StrokeError::TimeGoesBack`] |
//! | equal timestamps (duplicates) | **accepted**: input devices coalesce events, and the shape analysis uses positions only |
//! | repeated positions | accepted: zero-length segments are skipped by resampling |
//! | more than [`Stroke::MAX_POINTS`] points | [`StrokeError::TooManyPoints`] |
//! | up to [`Stroke::MAX_POINTS`] points (e.g. 100 000) | accepted; resampling is linear in the point count |
//! | very large or very small finite coordinates | accepted: lengths are summed in `f64` and the stroke is scaled to unit length before analysis |
//!
//! Deciding that a very short stroke is a tap rather than a line is the input layer's business (it
//! knows the pixel size); the analysis accepts any positive length.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// One sample of a pointer: position in screen coordinates (y down) and time in seconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StrokePoint {
    /// Horizontal position, growing to the right.
    pub x: f32,
    /// Vertical position, growing **downward** (screen convention).
    pub y: f32,
    /// Time in seconds (any origin).
    pub t: f32,
}

impl StrokePoint {
    /// A point at `(x, y)` sampled at time `t` seconds.
    pub const fn new(x: f32, y: f32, t: f32) -> Self {
        StrokePoint { x, y, t }
    }
}

/// One pen-down-to-pen-up gesture: the points in drawing order. See the module doc for the
/// coordinate convention and for what [`Stroke::validate`] accepts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stroke {
    /// Samples in drawing order.
    pub points: Vec<StrokePoint>,
}

/// Why a stroke cannot be analysed. Each message says what is wrong and what to do.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StrokeError {
    /// The stroke has no points.
    #[error("the stroke has no points: draw a stroke before recognizing it")]
    Empty,
    /// The stroke has a single point.
    #[error("the stroke has a single point (a tap): draw a line of at least two points")]
    SinglePoint,
    /// A coordinate or a time is NaN or infinite.
    #[error("point {index} is not finite (x={x}, y={y}, t={t}): drop non-finite samples from the input")]
    NonFinite {
        /// Index of the first offending point.
        index: usize,
        /// Its x.
        x: f32,
        /// Its y.
        y: f32,
        /// Its t.
        t: f32,
    },
    /// All points are at the same place.
    #[error("the stroke has zero length (all {points} points at one place): draw a line, not a dot")]
    ZeroLength {
        /// Number of points in the stroke.
        points: usize,
    },
    /// A timestamp decreases.
    #[error(
        "point {index} has time {t} s, earlier than the previous point's {previous} s: timestamps must not decrease"
    )]
    TimeGoesBack {
        /// Index of the offending point.
        index: usize,
        /// Its time.
        t: f32,
        /// The previous point's time.
        previous: f32,
    },
    /// The stroke is longer than the analysis accepts.
    #[error("the stroke has {found} points, more than the {max} accepted: decimate or split it")]
    TooManyPoints {
        /// Number of points in the stroke.
        found: usize,
        /// [`Stroke::MAX_POINTS`].
        max: usize,
    },
}

/// Facts about a valid stroke, returned by [`Stroke::validate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrokeStats {
    /// Path length in the stroke's own unit (summed in `f64`).
    pub length: f64,
    /// Time from the first to the last point, in seconds.
    pub duration: f32,
}

impl Stroke {
    /// Most points a stroke may have: about an hour of a 240 Hz pen, far more than any gesture.
    pub const MAX_POINTS: usize = 1 << 20;

    /// A stroke from `(x, y)` positions, timestamped 1/60 s apart (for code-made strokes).
    pub fn from_xy(points: impl IntoIterator<Item = (f32, f32)>) -> Stroke {
        Stroke {
            points: points
                .into_iter()
                .enumerate()
                .map(|(i, (x, y))| StrokePoint::new(x, y, i as f32 / 60.0))
                .collect(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the stroke has no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Checks that the stroke can be analysed (see the module doc's table).
    pub fn validate(&self) -> Result<StrokeStats, StrokeError> {
        let points = &self.points;
        match points.len() {
            0 => return Err(StrokeError::Empty),
            1 => {
                let p = points[0];
                if !(p.x.is_finite() && p.y.is_finite() && p.t.is_finite()) {
                    return Err(StrokeError::NonFinite {
                        index: 0,
                        x: p.x,
                        y: p.y,
                        t: p.t,
                    });
                }
                return Err(StrokeError::SinglePoint);
            }
            n if n > Self::MAX_POINTS => {
                return Err(StrokeError::TooManyPoints {
                    found: n,
                    max: Self::MAX_POINTS,
                });
            }
            _ => {}
        }
        let mut length = 0.0f64;
        for (index, p) in points.iter().enumerate() {
            if !(p.x.is_finite() && p.y.is_finite() && p.t.is_finite()) {
                return Err(StrokeError::NonFinite {
                    index,
                    x: p.x,
                    y: p.y,
                    t: p.t,
                });
            }
            if index > 0 {
                let q = points[index - 1];
                if p.t < q.t {
                    return Err(StrokeError::TimeGoesBack {
                        index,
                        t: p.t,
                        previous: q.t,
                    });
                }
                length += segment_length(q, *p);
            }
        }
        if length <= 0.0 {
            return Err(StrokeError::ZeroLength { points: points.len() });
        }
        let duration = points[points.len() - 1].t - points[0].t;
        Ok(StrokeStats { length, duration })
    }

    /// The same stroke drawn the other way (times mirrored so they still increase).
    pub fn reversed(&self) -> Stroke {
        let end = self.points.last().map_or(0.0, |p| p.t);
        let start = self.points.first().map_or(0.0, |p| p.t);
        Stroke {
            points: self
                .points
                .iter()
                .rev()
                .map(|p| StrokePoint::new(p.x, p.y, start + (end - p.t)))
                .collect(),
        }
    }

    /// `count` points equally spaced along the path (first and last point kept), scaled to unit
    /// path length with the first point at the origin. Validates first.
    pub fn resample_unit(&self, count: usize) -> Result<Vec<Vector2<f64>>, StrokeError> {
        let stats = self.validate()?;
        let mut out = Vec::with_capacity(count.max(2));
        resample_into(&self.points, stats.length, count.max(2), &mut out);
        Ok(out)
    }
}

fn segment_length(a: StrokePoint, b: StrokePoint) -> f64 {
    let dx = b.x as f64 - a.x as f64;
    let dy = b.y as f64 - a.y as f64;
    (dx * dx + dy * dy).sqrt()
}

/// Resamples a valid polyline of path length `length` (> 0) into exactly `count` >= 2 points at
/// equal arc-length spacing, in units of the path length, relative to the first point. Linear in
/// the input size; exact count whatever the rounding.
fn resample_into(points: &[StrokePoint], length: f64, count: usize, out: &mut Vec<Vector2<f64>>) {
    out.clear();
    let origin = points[0];
    let rel = |p: StrokePoint| {
        Vector2::new(
            (p.x as f64 - origin.x as f64) / length,
            (p.y as f64 - origin.y as f64) / length,
        )
    };
    let step = 1.0 / (count - 1) as f64;
    out.push(Vector2::zeros());
    let mut walked = 0.0f64; // arc length (unit) at the start of the current segment
    let mut next = step; // arc length of the next output point
    for pair in points.windows(2) {
        let (a, b) = (rel(pair[0]), rel(pair[1]));
        let seg = (b - a).norm();
        if seg <= 0.0 {
            continue;
        }
        while next <= walked + seg && out.len() < count - 1 {
            let f = ((next - walked) / seg).clamp(0.0, 1.0);
            out.push(a + (b - a) * f);
            next = step * out.len() as f64;
        }
        walked += seg;
    }
    // The last point is the stroke's end (rounding may leave fewer points before it).
    let last = rel(points[points.len() - 1]);
    while out.len() < count - 1 {
        out.push(last);
    }
    out.push(last);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_gives_typed_errors() {
        assert_eq!(Stroke::default().validate(), Err(StrokeError::Empty));
        assert_eq!(
            Stroke::from_xy([(1.0, 2.0)]).validate(),
            Err(StrokeError::SinglePoint)
        );
        assert_eq!(
            Stroke::from_xy([(1.0, 2.0), (1.0, 2.0), (1.0, 2.0)]).validate(),
            Err(StrokeError::ZeroLength { points: 3 })
        );
        assert!(matches!(
            Stroke::from_xy([(0.0, 0.0), (f32::NAN, 1.0)]).validate(),
            Err(StrokeError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            Stroke::from_xy([(0.0, 0.0), (1.0, f32::INFINITY)]).validate(),
            Err(StrokeError::NonFinite { index: 1, .. })
        ));
        let back = Stroke {
            points: vec![StrokePoint::new(0.0, 0.0, 1.0), StrokePoint::new(1.0, 0.0, 0.5)],
        };
        assert!(matches!(
            back.validate(),
            Err(StrokeError::TimeGoesBack { index: 1, .. })
        ));
        let same_time = Stroke {
            points: vec![StrokePoint::new(0.0, 0.0, 1.0), StrokePoint::new(1.0, 0.0, 1.0)],
        };
        assert!(same_time.validate().is_ok(), "duplicate timestamps are accepted");
        let huge = Stroke {
            points: vec![StrokePoint::new(0.0, 0.0, 0.0); Stroke::MAX_POINTS + 1],
        };
        assert!(matches!(huge.validate(), Err(StrokeError::TooManyPoints { .. })));
    }

    #[test]
    fn resampling_is_equally_spaced_and_exact_in_count() {
        let s = Stroke::from_xy([(0.0, 0.0), (3.0, 0.0), (3.0, 1.0), (3.0, 1.0)]);
        for count in [2, 3, 17, 64, 200] {
            let r = s.resample_unit(count).unwrap();
            assert_eq!(r.len(), count);
            assert!((r[count - 1] - Vector2::new(0.75, 0.25)).norm() < 1e-12);
            for w in r.windows(2).take(count - 2) {
                // Points on one straight segment are exactly one step apart.
                let d = (w[1] - w[0]).norm();
                assert!(d <= 1.0 / (count - 1) as f64 + 1e-9);
            }
        }
    }

    #[test]
    fn a_hundred_thousand_points_are_accepted() {
        let s = Stroke::from_xy((0..100_000).map(|i| (i as f32 * 0.01, (i as f32 * 0.001).sin())));
        assert_eq!(s.resample_unit(64).unwrap().len(), 64);
    }
}
