//! The paper's stroke analysis in one pass: resample, fit the coarse cubic, apply the closed-shape
//! and corner rules, build the detail curve and its histogram, and name the table cell.
//!
//! The detail curve is taken against the stroke's coarse shape. For an open stroke (and a closed
//! one the rules do not name) that is the fitted cubic. A circle, triangle or rectangle is
//! exactly what a 4-point cubic cannot describe, so its coarse shape is its smoothed loop
//! (circle) or the polygon through its corners (triangle, rectangle) instead; otherwise every
//! circle would look "jagged" against a cubic that cannot follow it.

use nalgebra::Vector2;

use super::bspline::{self, CubicCurve, CurveClass};
use super::closed::{self, ClosedShape, CornerClass};
use super::detail::{self, DetailClass, TurnHistogram};
use super::stroke::{Stroke, StrokeError};
use super::table::CoarseClass;

/// Points a stroke is resampled to for the paper's analysis (equal arc-length steps). 64 is the
/// $1 recognizer's choice and gives 62 turning angles for the 30-bin histogram.
pub const ANALYSIS_POINTS: usize = 64;

/// Half-width (points) of the moving average that is a circle's coarse shape: a quarter of the
/// loop, so any wave of four or more periods is left to the detail curve.
pub const CIRCLE_BASE_SMOOTHING: usize = 8;

/// The paper's description of one stroke, invariant to translation and scale.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperFeatures {
    /// Row of the classification table.
    pub coarse: CoarseClass,
    /// Column of the classification table.
    pub detail: DetailClass,
    /// Sharp corners, in classes.
    pub corners: CornerClass,
    /// Whether the ends meet (closed-shape rule).
    pub closed: bool,
    /// Normalised control points of the fitted cubic (centroid 0, sum of distances 1).
    pub controls: [Vector2<f64>; 4],
    /// Slope of the fitted cubic's chord in `[0, pi)`, the description of a straight stroke.
    pub slope: f64,
    /// Normalised turning-angle histogram of the detail curve.
    pub histogram: TurnHistogram,
}

impl PaperFeatures {
    /// The features of the same stroke drawn backwards (control points in reverse order, turns
    /// mirrored; classes and slope unchanged).
    pub fn reversed(&self) -> PaperFeatures {
        let c = self.controls;
        PaperFeatures {
            controls: [c[3], c[2], c[1], c[0]],
            histogram: detail::mirrored(&self.histogram),
            ..self.clone()
        }
    }
}

/// Everything the analysis computed for one stroke.
#[derive(Clone, Debug, PartialEq)]
pub struct StrokeAnalysis {
    /// The features used for matching.
    pub features: PaperFeatures,
    /// The fitted cubic, in unit-path-length coordinates relative to the first point.
    pub curve: CubicCurve,
    /// The resampled stroke ([`ANALYSIS_POINTS`] points, unit path length, first point at 0).
    pub points: Vec<Vector2<f64>>,
    /// The detail curve `(X_i, Y_i)`.
    pub detail_curve: Vec<Vector2<f64>>,
    /// Sharp corners counted by the rules (closed junction included).
    pub corner_count: usize,
}

/// Analyses a stroke (validating it first; see [`Stroke::validate`] for what is rejected).
pub fn analyze(stroke: &Stroke) -> Result<StrokeAnalysis, StrokeError> {
    let points = stroke.resample_unit(ANALYSIS_POINTS)?;
    Ok(analyze_resampled(points))
}

/// Analyses an already resampled unit-length stroke (at least 2 points, not all equal).
pub fn analyze_resampled(points: Vec<Vector2<f64>>) -> StrokeAnalysis {
    let fit = bspline::fit_cubic(&points);
    let closed = closed::is_closed(&points);
    let mut corner_at = Vec::new();
    let mut smooth = Vec::new();
    if closed {
        closed::smooth_closed(&points, closed::CLOSED_SMOOTHING, &mut smooth);
        closed::corner_indices(&smooth, true, &mut corner_at);
    } else {
        closed::corner_indices(&points, false, &mut corner_at);
    }
    let rules = closed::rules_from(closed, corner_at.len());
    let mut detail_curve = Vec::with_capacity(points.len());
    let coarse = match rules.closed_shape {
        Some(ClosedShape::Circle) => {
            closed::smooth_closed(&points, CIRCLE_BASE_SMOOTHING, &mut smooth);
            detail_along(&points, &smooth, &mut detail_curve);
            CoarseClass::Circle
        }
        Some(shape @ (ClosedShape::Triangle | ClosedShape::Rectangle)) => {
            let base = polygon_base(&points, &corner_at);
            detail_along(&points, &base, &mut detail_curve);
            if shape == ClosedShape::Triangle {
                CoarseClass::Triangle
            } else {
                CoarseClass::Rectangle
            }
        }
        None => {
            detail::detail_curve(&points, &fit, &mut detail_curve);
            match bspline::classify_curve(&fit.curve) {
                CurveClass::Straight => CoarseClass::Straight,
                CurveClass::OneBend => CoarseClass::OneBend,
                CurveClass::TwoBends => CoarseClass::TwoBends,
            }
        }
    };
    let histogram = detail::turn_histogram(&detail_curve);
    let features = PaperFeatures {
        coarse,
        detail: detail::detail_class(&histogram),
        corners: rules.corner_class(),
        closed,
        controls: bspline::normalized_controls(&fit.curve),
        slope: bspline::line_slope(&fit.curve),
        histogram,
    };
    StrokeAnalysis {
        features,
        curve: fit.curve,
        points,
        detail_curve,
        corner_count: rules.corners,
    }
}

/// The polygon through the stroke's ends and corners, sampled at each point's projection onto
/// the side it lies on.
fn polygon_base(points: &[Vector2<f64>], corners: &[usize]) -> Vec<Vector2<f64>> {
    let n = points.len();
    let mut vertices: Vec<usize> = corners.iter().copied().filter(|&i| i > 0 && i < n - 1).collect();
    vertices.push(0);
    vertices.push(n - 1);
    vertices.sort_unstable();
    vertices.dedup();
    let mut base = Vec::with_capacity(n);
    for side in vertices.windows(2) {
        let (a, b) = (points[side[0]], points[side[1]]);
        let ab = b - a;
        let len2 = ab.norm_squared();
        let from = if base.is_empty() { side[0] } else { side[0] + 1 };
        for p in &points[from..=side[1]] {
            let f = if len2 > 0.0 {
                ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            base.push(a + ab * f);
        }
    }
    base
}

/// Detail curve of `points` against a base polyline with one sample per point: frame origin at
/// the base's arc length, axes its tangent and normal.
fn detail_along(points: &[Vector2<f64>], base: &[Vector2<f64>], out: &mut Vec<Vector2<f64>>) {
    out.clear();
    let n = points.len().min(base.len());
    let mut arc = 0.0;
    for i in 0..n {
        if i > 0 {
            arc += (base[i] - base[i - 1]).norm();
        }
        let t = base[(i + 1).min(n - 1)] - base[i.saturating_sub(1)];
        let len = t.norm();
        let tangent = if len > 1e-12 {
            t / len
        } else {
            Vector2::new(1.0, 0.0)
        };
        let normal = Vector2::new(-tangent.y, tangent.x);
        let d = points[i] - base[i];
        out.push(Vector2::new(arc + d.dot(&tangent), d.dot(&normal)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sketch::table::{CoarseClass, example_stroke};

    fn moved(stroke: &Stroke, scale: f32, dx: f32, dy: f32) -> Stroke {
        Stroke::from_xy(stroke.points.iter().map(|p| (p.x * scale + dx, p.y * scale + dy)))
    }

    #[test]
    fn features_are_invariant_to_translation_and_scale() {
        for coarse in CoarseClass::ALL {
            for detail in DetailClass::ALL {
                let stroke = example_stroke(coarse, detail);
                let a = analyze(&stroke).unwrap().features;
                for (scale, dx, dy) in [(0.01, 0.0, 0.0), (7.0, -300.0, 1e3), (1.0, 1e3, -1e3)] {
                    let b = analyze(&moved(&stroke, scale, dx, dy)).unwrap().features;
                    assert_eq!(
                        (a.coarse, a.detail, a.corners, a.closed),
                        (b.coarse, b.detail, b.corners, b.closed)
                    );
                    assert!(
                        bspline::control_distance(&a.controls, &b.controls) < 1e-3,
                        "{coarse:?}/{detail:?}"
                    );
                    assert!(bspline::slope_distance(a.slope, b.slope) < 1e-3);
                    let d = detail::histogram_distance(&a.histogram, &b.histogram);
                    assert!(d < 0.05, "{coarse:?}/{detail:?} x{scale}: histogram moved by {d}");
                }
            }
        }
    }

    #[test]
    fn reversed_features_match_the_reversed_stroke() {
        let stroke = example_stroke(CoarseClass::TwoBends, DetailClass::Smooth);
        let forward = analyze(&stroke).unwrap().features.reversed();
        let backward = analyze(&stroke.reversed()).unwrap().features;
        assert_eq!(forward.coarse, backward.coarse);
        assert!(bspline::control_distance(&forward.controls, &backward.controls) < 1e-3);
        assert!(detail::histogram_distance(&forward.histogram, &backward.histogram) < 0.05);
    }
}
