//! The detail shape of a stroke: what is left after the coarse cubic is taken away, as a
//! "detail curve", its turning-angle histogram, the histogram distance, and the detail class.
//!
//! Our reading of the paper: every stroke point `p_i` has a foot point `C(u_i)` on the fitted
//! curve (the parameters come out of the fit's foot-point correction). In the frame of the
//! curve's unit tangent `T_i` and normal `N_i` there, the point's displacement `d_i = p_i - C(u_i)`
//! has coordinates `(d_i . T_i, d_i . N_i)`. Accumulating the frames along the curve, i.e. putting
//! the frame's origin at the arc length `s_i` of the foot point, gives the detail curve
//! `(X_i, Y_i) = (s_i + d_i . T_i, d_i . N_i)`: the stroke straightened along its coarse shape.
//! A stroke that follows its cubic gives a straight detail curve; a trembling one a wavy curve; a
//! zigzag one a curve with sharp turns.
//!
//! The turning angle between consecutive unit steps of the detail curve, `atan2(a x b, a . b)` in
//! `[-pi, pi]`, is counted in [`HISTOGRAM_BINS`] equal bins over `[-pi, pi]` and normalised to sum
//! 1. The bins are circular (an angle of pi and one of -pi are the same reversal).
//!
//! The paper's neighbour-weighted histogram distance, as we read it: the bin-wise difference
//! `h - g` is smoothed with weights `(1/2, 1, 1/2)` over each bin and its two neighbours (so a
//! turn that lands one bin over costs less than one that lands far away), and the L1 norm of the
//! result is halved twice, which maps it to `[0, 1]` (1 for disjoint, far-apart histograms).

use nalgebra::Vector2;

use super::bspline::CurveFit;

/// Number of turning-angle bins over `[-pi, pi]` (the paper's 30: 12 degrees each).
pub const HISTOGRAM_BINS: usize = 30;

/// A normalised turning-angle histogram.
pub type TurnHistogram = [f32; HISTOGRAM_BINS];

/// Turns (radians) this close to zero count as exactly zero (half in each central bin).
pub const ZERO_TURN: f64 = 1e-3;

/// Weight of the two neighbouring bins in `histogram_distance` (the bin itself weighs 1).
pub const NEIGHBOUR_WEIGHT: f32 = 0.5;

/// The detail class of a stroke, from its histogram.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DetailClass {
    /// Follows its coarse shape.
    Smooth,
    /// Small regular oscillation around it (tremble, wave).
    Wavy,
    /// Sharp turns (zigzag, teeth).
    Jagged,
}

/// Share of the turning mass beyond [`WAVY_ANGLE`] that makes a stroke at least wavy. The two
/// central bins (within 12 degrees of zero) hold a smooth stroke and its jitter at 64 points; a
/// wave of a few periods puts a third or more of its steps beyond them.
pub const WAVY_SHARE: f32 = 0.2;
/// Angle (radians) beyond which a step's turn is more than jitter: 12 degrees (one bin).
pub const WAVY_ANGLE: f32 = 12.0 * std::f32::consts::PI / 180.0;
/// Share of the turning mass beyond [`JAGGED_ANGLE`] that makes a stroke jagged: five sharp
/// steps in the 62 turns of a 64-point stroke (a polygon's own vertices can add two or three).
pub const JAGGED_SHARE: f32 = 0.08;
/// Angle (radians) of a sharp turn of the detail curve: 72 degrees (six bins).
pub const JAGGED_ANGLE: f32 = 72.0 * std::f32::consts::PI / 180.0;

/// The detail curve `(X_i, Y_i)` of `points` against their fit (see the module doc).
pub fn detail_curve(points: &[Vector2<f64>], fit: &CurveFit, out: &mut Vec<Vector2<f64>>) {
    out.clear();
    let curve = &fit.curve;
    let mut arc = 0.0;
    let mut previous_foot: Option<(f64, Vector2<f64>)> = None;
    for (p, &u) in points.iter().zip(&fit.params) {
        let foot = curve.point(u);
        if let Some((pu, pf)) = previous_foot {
            // Signed arc length along the curve, so a foot point that moves back stays honest.
            let step = (foot - pf).norm();
            arc += if u >= pu { step } else { -step };
        }
        previous_foot = Some((u, foot));
        let tangent = curve.unit_tangent(u);
        let normal = Vector2::new(-tangent.y, tangent.x);
        let d = p - foot;
        out.push(Vector2::new(arc + d.dot(&tangent), d.dot(&normal)));
    }
}

/// Turning-angle histogram of a polyline, normalised to sum 1. A polyline with no turn (fewer
/// than three distinct points) has all its mass at zero turn, split over the two central bins.
pub fn turn_histogram(curve: &[Vector2<f64>]) -> TurnHistogram {
    let mut hist = [0.0f32; HISTOGRAM_BINS];
    let mut count = 0usize;
    let mut previous: Option<Vector2<f64>> = None;
    for w in curve.windows(2) {
        let step = w[1] - w[0];
        let len = step.norm();
        if len < 1e-12 {
            continue;
        }
        let unit = step / len;
        if let Some(a) = previous {
            let turn = (a.x * unit.y - a.y * unit.x).atan2(a.dot(&unit));
            if turn.abs() < ZERO_TURN {
                // Zero turn lies on the edge of the two central bins: split it, so rounding
                // noise cannot flip a straight stretch from one bin to the other.
                hist[HISTOGRAM_BINS / 2 - 1] += 0.5;
                hist[HISTOGRAM_BINS / 2] += 0.5;
            } else {
                hist[angle_bin(turn)] += 1.0;
            }
            count += 1;
        }
        previous = Some(unit);
    }
    if count == 0 {
        hist[HISTOGRAM_BINS / 2 - 1] = 0.5;
        hist[HISTOGRAM_BINS / 2] = 0.5;
        return hist;
    }
    for h in &mut hist {
        *h /= count as f32;
    }
    hist
}

fn angle_bin(angle: f64) -> usize {
    let f = (angle + std::f64::consts::PI) / std::f64::consts::TAU * HISTOGRAM_BINS as f64;
    (f.floor().max(0.0) as usize).min(HISTOGRAM_BINS - 1)
}

/// The histogram of the same stroke drawn backwards: turns change sign, so bins mirror.
pub fn mirrored(hist: &TurnHistogram) -> TurnHistogram {
    std::array::from_fn(|i| hist[HISTOGRAM_BINS - 1 - i])
}

/// The neighbour-weighted histogram distance (see the module doc), in `[0, 1]`.
pub fn histogram_distance(a: &TurnHistogram, b: &TurnHistogram) -> f32 {
    let diff: [f32; HISTOGRAM_BINS] = std::array::from_fn(|i| a[i] - b[i]);
    let mut total = 0.0;
    for i in 0..HISTOGRAM_BINS {
        let left = diff[(i + HISTOGRAM_BINS - 1) % HISTOGRAM_BINS];
        let right = diff[(i + 1) % HISTOGRAM_BINS];
        total += (diff[i] + NEIGHBOUR_WEIGHT * (left + right)).abs();
    }
    total / (2.0 * (1.0 + 2.0 * NEIGHBOUR_WEIGHT))
}

/// Share of a histogram's mass whose bins lie entirely beyond `angle` from zero turn.
fn share_beyond(hist: &TurnHistogram, angle: f32) -> f32 {
    let width = std::f32::consts::TAU / HISTOGRAM_BINS as f32;
    hist.iter()
        .enumerate()
        .filter(|&(i, _)| {
            let lo = -std::f32::consts::PI + i as f32 * width;
            let hi = lo + width;
            lo >= angle - 1e-6 || hi <= -angle + 1e-6
        })
        .map(|(_, h)| h)
        .sum()
}

/// The detail class of a histogram: jagged when at least [`JAGGED_SHARE`] of the turns exceed
/// [`JAGGED_ANGLE`], else wavy when at least [`WAVY_SHARE`] exceed [`WAVY_ANGLE`], else smooth.
pub fn detail_class(hist: &TurnHistogram) -> DetailClass {
    if share_beyond(hist, JAGGED_ANGLE) >= JAGGED_SHARE {
        DetailClass::Jagged
    } else if share_beyond(hist, WAVY_ANGLE) >= WAVY_SHARE {
        DetailClass::Wavy
    } else {
        DetailClass::Smooth
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn histogram_sums_to_one_and_distance_is_bounded() {
        let zigzag: Vec<_> = (0..40)
            .map(|i| Vector2::new(i as f64, if i % 2 == 0 { 0.0 } else { 1.5 }))
            .collect();
        let line: Vec<_> = (0..40).map(|i| Vector2::new(i as f64, 0.0)).collect();
        for c in [&zigzag, &line] {
            let h = turn_histogram(c);
            assert!((h.iter().sum::<f32>() - 1.0).abs() < 1e-5);
        }
        let (hz, hl) = (turn_histogram(&zigzag), turn_histogram(&line));
        assert_eq!(histogram_distance(&hz, &hz), 0.0);
        let d = histogram_distance(&hz, &hl);
        assert!(d > 0.5 && d <= 1.0 + 1e-6, "{d}");
        assert_eq!(detail_class(&hl), DetailClass::Smooth);
        assert_eq!(detail_class(&hz), DetailClass::Jagged);
        assert!((turn_histogram(&line[..2]).iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn neighbouring_bins_cost_less_than_far_ones() {
        let mut a = [0.0; HISTOGRAM_BINS];
        let mut near = [0.0; HISTOGRAM_BINS];
        let mut far = [0.0; HISTOGRAM_BINS];
        a[10] = 1.0;
        near[11] = 1.0;
        far[20] = 1.0;
        assert!(histogram_distance(&a, &near) < histogram_distance(&a, &far));
        assert!((histogram_distance(&a, &far) - 1.0).abs() < 1e-6);
        assert!((histogram_distance(&a, &near) - histogram_distance(&near, &a)).abs() < 1e-7);
    }
}
