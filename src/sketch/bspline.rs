//! The coarse shape of a stroke: a least-squares cubic B-spline with four control points, its
//! class (straight, one bend, two bends) and its normalised description.
//!
//! A cubic B-spline with 4 control points on the clamped knot vector `[0,0,0,0,1,1,1,1]` is a
//! single cubic segment, the Bézier curve of those control points: it starts at the first
//! control point and ends at the last, as a drawn stroke does. The fit minimises the squared
//! distance between the stroke's points `p_i` and `C(u_i)`; the parameters `u_i` start at the
//! chord-length values and are then corrected (Hoschek's parameter correction, done globally by
//! matching arc-length fractions, then one Newton step towards each point's foot point), which
//! makes the fit a least-squares fit of the *shape* rather than of a parameterisation. The 4x4 normal equations are solved with
//! nalgebra.
//!
//! Our reading of the paper's classification: sample the fitted curve at equal parameter steps,
//! take the cross product of each pair of consecutive segment vectors (its sign is the turning
//! direction), drop turns below numerical noise, and group the rest into runs of one sign. A run
//! counts as a *bend* when it turns at least [`BEND_MIN_TURN`] in total. No bend: straight; one:
//! one bend; two or more: two bends (a cubic has at most two inflections, and an S is the shape
//! that matters).
//!
//! The curve is then described by its control points normalised so that their centroid is the
//! origin and the sum of their distances to it is 1 (invariant to translation and scale, not to
//! rotation: an arc bowed up is not an arc bowed down); a straight line by its slope instead.

use nalgebra::{Matrix4, Vector2, Vector4};

/// A cubic curve given by 4 control points (the clamped B-spline, i.e. Bézier form).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubicCurve {
    /// Control points; the curve starts at `control[0]` and ends at `control[3]`.
    pub control: [Vector2<f64>; 4],
}

/// Cubic B-spline basis on the clamped knots (Bernstein polynomials) at `u` in `[0, 1]`.
fn basis(u: f64) -> [f64; 4] {
    let v = 1.0 - u;
    [v * v * v, 3.0 * u * v * v, 3.0 * u * u * v, u * u * u]
}

impl CubicCurve {
    /// Position at parameter `u` in `[0, 1]`.
    pub fn point(&self, u: f64) -> Vector2<f64> {
        let b = basis(u);
        let c = &self.control;
        c[0] * b[0] + c[1] * b[1] + c[2] * b[2] + c[3] * b[3]
    }

    /// First derivative with respect to `u`.
    pub fn derivative(&self, u: f64) -> Vector2<f64> {
        let c = &self.control;
        let v = 1.0 - u;
        (c[1] - c[0]) * (3.0 * v * v) + (c[2] - c[1]) * (6.0 * u * v) + (c[3] - c[2]) * (3.0 * u * u)
    }

    /// Second derivative with respect to `u`.
    pub fn second_derivative(&self, u: f64) -> Vector2<f64> {
        let c = &self.control;
        (c[2] - c[1] * 2.0 + c[0]) * (6.0 * (1.0 - u)) + (c[3] - c[2] * 2.0 + c[1]) * (6.0 * u)
    }

    /// Unit tangent at `u` (falls back to the chord direction where the derivative vanishes).
    pub fn unit_tangent(&self, u: f64) -> Vector2<f64> {
        let d = self.derivative(u);
        let n = d.norm();
        if n > 1e-12 {
            return d / n;
        }
        let chord = self.control[3] - self.control[0];
        let n = chord.norm();
        if n > 1e-12 {
            chord / n
        } else {
            Vector2::new(1.0, 0.0)
        }
    }

    /// The same curve traversed backwards.
    pub fn reversed(&self) -> CubicCurve {
        let c = self.control;
        CubicCurve {
            control: [c[3], c[2], c[1], c[0]],
        }
    }
}

/// Parameter-correction passes after the chord-length fit. Each pass moves every point's
/// parameter to where the fitted curve's arc-length fraction equals the point's own (strokes are
/// resampled at equal arc-length steps, so this is the foot point up to the stroke's detail) and
/// refits. Convergence is linear; six passes bring a cubic's control points within about 1 % of
/// its size (see the test), and each pass costs about as much as the first fit.
pub const PARAMETER_CORRECTIONS: usize = 6;

/// A least-squares fit of a [`CubicCurve`] to a point sequence.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveFit {
    /// The fitted curve.
    pub curve: CubicCurve,
    /// Parameter of each input point's foot point on the curve (non-decreasing is not guaranteed
    /// for loops).
    pub params: Vec<f64>,
    /// Root-mean-square distance of the points to `C(u_i)`.
    pub rms_error: f64,
}

/// Fits a cubic to `points` (at least 2, finite, not all equal) by least squares with
/// [`PARAMETER_CORRECTIONS`] passes of foot-point parameter correction.
pub fn fit_cubic(points: &[Vector2<f64>]) -> CurveFit {
    fit_cubic_with(points, PARAMETER_CORRECTIONS)
}

/// [`fit_cubic`] with a chosen number of parameter-correction passes.
pub fn fit_cubic_with(points: &[Vector2<f64>], corrections: usize) -> CurveFit {
    let fractions = chord_length_params(points);
    let mut params = fractions.clone();
    let mut curve = solve_controls(points, &params);
    for _ in 0..corrections {
        arc_length_params(&curve, &fractions, &mut params);
        curve = solve_controls(points, &params);
    }
    // Foot points for the detail curve: one Newton step from the arc-length parameters.
    correct_params(&curve, points, &mut params);
    let rms_error = (points
        .iter()
        .zip(&params)
        .map(|(p, &u)| (curve.point(u) - p).norm_squared())
        .sum::<f64>()
        / points.len().max(1) as f64)
        .sqrt();
    CurveFit {
        curve,
        params,
        rms_error,
    }
}

fn chord_length_params(points: &[Vector2<f64>]) -> Vec<f64> {
    let mut params = Vec::with_capacity(points.len());
    let mut acc = 0.0;
    params.push(0.0);
    for w in points.windows(2) {
        acc += (w[1] - w[0]).norm();
        params.push(acc);
    }
    let total = acc.max(f64::MIN_POSITIVE);
    for u in &mut params {
        *u /= total;
    }
    if let Some(last) = params.last_mut() {
        *last = 1.0;
    }
    params
}

/// Solves the normal equations `(A^T A) C = A^T P` for the 4 control points.
fn solve_controls(points: &[Vector2<f64>], params: &[f64]) -> CubicCurve {
    // Accumulate the 10 distinct entries of the symmetric A^T A by hand: this loop is the
    // fit's hot spot.
    let mut m = [[0.0f64; 4]; 4];
    let mut rx = [0.0f64; 4];
    let mut ry = [0.0f64; 4];
    for (p, &u) in points.iter().zip(params) {
        let b = basis(u);
        for r in 0..4 {
            for c in r..4 {
                m[r][c] += b[r] * b[c];
            }
            rx[r] += b[r] * p.x;
            ry[r] += b[r] * p.y;
        }
    }
    let mut ata = Matrix4::<f64>::from_fn(|r, c| if r <= c { m[r][c] } else { m[c][r] });
    // Tiny ridge term: keeps the system solvable for 2-3 points (the fit is then a line).
    let ridge = 1e-9 * ata.trace().max(1e-12);
    ata += Matrix4::identity() * ridge;
    let (atx, aty) = (Vector4::from(rx), Vector4::from(ry));
    let (cx, cy) = match ata.cholesky() {
        Some(ch) => (ch.solve(&atx), ch.solve(&aty)),
        None => {
            // Unreachable with the ridge for finite input; a straight chord is the safe answer.
            let (a, b) = (points[0], points[points.len() - 1]);
            let line = |f: f64| a + (b - a) * f;
            let c = [line(0.0), line(1.0 / 3.0), line(2.0 / 3.0), line(1.0)];
            return CubicCurve { control: c };
        }
    };
    CubicCurve {
        control: std::array::from_fn(|k| Vector2::new(cx[k], cy[k])),
    }
}

/// Samples of the curve used to invert its arc length.
const ARC_TABLE: usize = 65;

/// Sets each point's parameter to where the curve's arc-length fraction equals the point's own
/// arc-length fraction `fractions[i]` along the stroke.
fn arc_length_params(curve: &CubicCurve, fractions: &[f64], params: &mut [f64]) {
    let mut table = [0.0f64; ARC_TABLE];
    let mut prev = curve.point(0.0);
    for i in 1..ARC_TABLE {
        let p = curve.point(i as f64 / (ARC_TABLE - 1) as f64);
        table[i] = table[i - 1] + (p - prev).norm();
        prev = p;
    }
    let total = table[ARC_TABLE - 1];
    if total <= 1e-12 {
        return;
    }
    let mut j = 0;
    for (u, &f) in params.iter_mut().zip(fractions) {
        let target = f * total;
        while j + 2 < ARC_TABLE && table[j + 1] < target {
            j += 1;
        }
        let span = table[j + 1] - table[j];
        let local = if span > 0.0 {
            ((target - table[j]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        *u = (j as f64 + local) / (ARC_TABLE - 1) as f64;
    }
}

/// One Newton step of `(C(u) - p) . C'(u) = 0` per interior point; ends stay at 0 and 1.
fn correct_params(curve: &CubicCurve, points: &[Vector2<f64>], params: &mut [f64]) {
    let n = params.len();
    for i in 1..n.saturating_sub(1) {
        let u = params[i];
        let diff = curve.point(u) - points[i];
        let d1 = curve.derivative(u);
        let d2 = curve.second_derivative(u);
        let denom = d1.norm_squared() + diff.dot(&d2);
        if denom.abs() > 1e-12 {
            let next = u - diff.dot(&d1) / denom;
            if next.is_finite() {
                params[i] = next.clamp(0.0, 1.0);
            }
        }
    }
}

/// The coarse class of a fitted curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CurveClass {
    /// No bend worth the name.
    Straight,
    /// Turns one way: an arc, a C, a U.
    OneBend,
    /// Turns one way then the other: an S, a wave.
    TwoBends,
}

/// Least total turning (radians) for a run of same-sign turns to count as a bend: 15 degrees.
/// A hand-drawn "straight" line fitted by a cubic bows by a few percent of its length (about
/// 8 x sagitta/length radians of turning, i.e. under 10 degrees for a 2 % bow); 15 degrees keeps
/// such lines straight while any visible arc (sagitta above ~3 %) is a bend.
pub const BEND_MIN_TURN: f64 = 15.0 * std::f64::consts::PI / 180.0;
/// Per-step turns below this (radians) are numerical noise, not a sign.
const TURN_NOISE: f64 = 1e-4;
/// Samples along the fitted curve for the cross-product classification.
const CLASSIFY_SAMPLES: usize = 33;

/// Turning-run analysis of a fitted curve, see the module doc.
pub fn classify_curve(curve: &CubicCurve) -> CurveClass {
    let pts: [Vector2<f64>; CLASSIFY_SAMPLES] =
        std::array::from_fn(|i| curve.point(i as f64 / (CLASSIFY_SAMPLES - 1) as f64));
    let mut bends = 0;
    let mut run_sign = 0.0f64;
    let mut run_turn = 0.0f64;
    let mut run_counted = false;
    for w in pts.windows(3) {
        let (a, b) = (w[1] - w[0], w[2] - w[1]);
        if a.norm_squared() < 1e-24 || b.norm_squared() < 1e-24 {
            continue;
        }
        let cross = a.x * b.y - a.y * b.x;
        let turn = cross.atan2(a.dot(&b));
        if turn.abs() < TURN_NOISE {
            continue;
        }
        let sign = turn.signum();
        if sign != run_sign {
            run_sign = sign;
            run_turn = 0.0;
            run_counted = false;
        }
        run_turn += turn.abs();
        if !run_counted && run_turn >= BEND_MIN_TURN {
            run_counted = true;
            bends += 1;
        }
    }
    match bends {
        0 => CurveClass::Straight,
        1 => CurveClass::OneBend,
        _ => CurveClass::TwoBends,
    }
}

/// Control points translated so their centroid is the origin and scaled so the sum of their
/// distances to it is 1 (all zero for a degenerate curve).
pub fn normalized_controls(curve: &CubicCurve) -> [Vector2<f64>; 4] {
    let c = curve.control;
    let centroid = (c[0] + c[1] + c[2] + c[3]) / 4.0;
    let centred = c.map(|p| p - centroid);
    let spread: f64 = centred.iter().map(|p| p.norm()).sum();
    if spread <= 1e-12 {
        return [Vector2::zeros(); 4];
    }
    centred.map(|p| p / spread)
}

/// Slope of a straight stroke: the angle of its end-to-end chord, counter-clockwise as seen on
/// screen (y flipped to point up), folded into `[0, pi)` because a line has no direction.
pub fn line_slope(curve: &CubicCurve) -> f64 {
    let d = curve.control[3] - curve.control[0];
    let angle = (-d.y).atan2(d.x);
    let folded = angle.rem_euclid(std::f64::consts::PI);
    if folded >= std::f64::consts::PI {
        0.0
    } else {
        folded
    }
}

/// Distance between two slopes from [`line_slope`]: the smaller angle between the lines over
/// pi/2, in `[0, 1]`.
pub fn slope_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).abs() % std::f64::consts::PI;
    d.min(std::f64::consts::PI - d) / std::f64::consts::FRAC_PI_2
}

/// Sum of distances between corresponding normalised control points, in `[0, 2]`.
pub fn control_distance(a: &[Vector2<f64>; 4], b: &[Vector2<f64>; 4]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p - q).norm()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(curve: &CubicCurve, n: usize) -> Vec<Vector2<f64>> {
        // Dense uneven parameter sampling, then equal-arc-length resampling, as strokes arrive.
        let dense: Vec<_> = (0..=2000)
            .map(|i| curve.point((i as f64 / 2000.0).powf(1.3)))
            .collect();
        let stroke = crate::sketch::Stroke::from_xy(dense.iter().map(|p| (p.x as f32, p.y as f32)));
        let len: f64 = dense.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        stroke
            .resample_unit(n)
            .unwrap()
            .into_iter()
            .map(|p| p * len + dense[0])
            .collect()
    }

    #[test]
    fn fitting_recovers_a_known_cubic() {
        let truth = CubicCurve {
            control: [
                Vector2::new(0.0, 0.0),
                Vector2::new(30.0, -60.0),
                Vector2::new(70.0, 40.0),
                Vector2::new(100.0, 10.0),
            ],
        };
        let points = sample(&truth, 64);
        let fit = fit_cubic(&points);
        for (got, want) in fit.curve.control.iter().zip(&truth.control) {
            assert!((got - want).norm() < 1.5, "got {got:?}, want {want:?}");
        }
        assert!(fit.rms_error < 0.1, "rms {}", fit.rms_error);
    }

    #[test]
    fn curves_are_classified_by_their_bends() {
        let v = |x, y| Vector2::new(x, y);
        let straight = CubicCurve {
            control: [v(0., 0.), v(1., 0.01), v(2., -0.01), v(3., 0.)],
        };
        let arc = CubicCurve {
            control: [v(0., 0.), v(1., -1.), v(2., -1.), v(3., 0.)],
        };
        let s = CubicCurve {
            control: [v(0., 0.), v(1., -1.), v(2., 1.), v(3., 0.)],
        };
        assert_eq!(classify_curve(&straight), CurveClass::Straight);
        assert_eq!(classify_curve(&arc), CurveClass::OneBend);
        assert_eq!(classify_curve(&s), CurveClass::TwoBends);
    }

    #[test]
    fn normalised_controls_are_centred_with_unit_spread() {
        let v = |x, y| Vector2::new(x, y);
        let c = CubicCurve {
            control: [v(3., 4.), v(10., -7.), v(20., 1.), v(30., 9.)],
        };
        let n = normalized_controls(&c);
        let centroid = (n[0] + n[1] + n[2] + n[3]) / 4.0;
        assert!(centroid.norm() < 1e-12);
        assert!((n.iter().map(|p| p.norm()).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn slopes_fold_direction_away() {
        let v = |x, y| Vector2::new(x, y);
        let line = |a: Vector2<f64>, b: Vector2<f64>| CubicCurve {
            control: [a, a + (b - a) / 3.0, a + (b - a) * 2.0 / 3.0, b],
        };
        let up_right = line_slope(&line(v(0., 0.), v(1., -1.)));
        let down_left = line_slope(&line(v(1., -1.), v(0., 0.)));
        assert!((up_right - std::f64::consts::FRAC_PI_4).abs() < 1e-9);
        assert!(slope_distance(up_right, down_left) < 1e-9);
        let flat = line_slope(&line(v(0., 0.), v(1., 0.)));
        let flat_back = line_slope(&line(v(1., 0.), v(0., 0.)));
        assert!(slope_distance(flat, flat_back) < 1e-9);
        assert!((slope_distance(0.0, std::f64::consts::FRAC_PI_2) - 1.0).abs() < 1e-12);
    }
}
