//! How strongly a stroke shows its expression (issue 21): a pure function of the stroke's
//! geometry per region and expression, in `[0, 1]`, that scales the expression's soft weight.
//!
//! The recognizer decides *which* expression a stroke is (by template distance); this module
//! decides *how much* of it: a shallow smile is a little happy, a deep one fully happy. Every
//! measure is continuous in the stroke's points, invariant to translation, scale and drawing
//! direction, and reaches 1 at or before the default profile's canonical stroke
//! ([`super::profile::canonical_stroke`]), so a canonical stroke is always at full intensity.
//!
//! # Measures (screen coordinates, y down)
//! The *width* is the stroke's bounding-box width, or the slot's width when the caller knows it
//! ([`stroke_intensity`]'s `slot_width`). The *chord* runs from the stroke's first to its last
//! point, taken left to right; *bow up* (*bow down*) is the largest distance of a point above
//! (below) the chord. Each measure maps linearly to `[0, 1]` and is clamped: `i = min(1, m / full)`.
//!
//! | region | expression | measure `m` | `full` | canonical |
//! |---|---|---|---|---|
//! | any | neutral | none: always 1 | | |
//! | eyes | happy (arc bowed up) | bow up / width | 0.30 | 0.35 |
//! | eyes | disgusted (arc bowed down, squint) | bow down / width | 0.30 | 0.35 |
//! | eyes | sad (inner end higher) | angle of the chord rising toward the inner end, degrees | 20 | 21.8 |
//! | eyes | angry (inner end lower) | angle of the chord falling toward the inner end, degrees | 20 | 21.8 |
//! | mouth | happy (smile, bowed down) | bow down / width | 0.30 | 0.35 |
//! | mouth | sad (frown, bowed up) | bow up / width | 0.30 | 0.35 |
//! | mouth | angry (rectangle, bared teeth) | height / width | 0.35 | 0.375 |
//! | mouth | disgusted (S-curve, sneer) | largest distance from the chord / width | 0.18 | 0.20 |
//! | any | surprised (an O) | height / width (how open) | eye 0.9, mouth 1.2 | eye 1.0, mouth 1.6 |
//! | any | afraid (wavy line) | RMS distance from the chord / width (arc-length samples) | 0.03 | 0.037 |
//!
//! The inner end of an eye is the one towards the nose: the viewer's left end for the left eye
//! (the character faces the viewer), the right end for the right eye. A stroke that bows or
//! slants the wrong way for an expression measures 0 for it.
//!
//! # Weights
//! [`apply_intensity`]: each non-neutral expression's weight `w` becomes `w * i`; what it loses
//! goes to neutral, so the weights still sum to 1 and the blend (which ignores neutral) shows the
//! expression at `w * i`. Neutral's own measure is always 1. The ranking (by distance) and so the
//! recognized expression do not change.

use super::stroke::Stroke;
use crate::face::{Expression, FaceRegion};

/// Points the measures resample a stroke to.
pub const INTENSITY_POINTS: usize = 64;
/// `full` of the arcs (bow / width).
pub const ARC_FULL: f32 = 0.30;
/// `full` of the eye slants, degrees.
pub const SLANT_FULL_DEG: f32 = 20.0;
/// `full` of the angry mouth's rectangle (height / width).
pub const RECTANGLE_FULL: f32 = 0.35;
/// `full` of the disgusted mouth's S-curve (largest distance from the chord / width).
pub const SNEER_FULL: f32 = 0.18;
/// `full` of a surprised eye's O (height / width).
pub const EYE_O_FULL: f32 = 0.9;
/// `full` of a surprised mouth's O (height / width).
pub const MOUTH_O_FULL: f32 = 1.2;
/// `full` of the afraid wavy line (RMS distance from the chord / width).
pub const WAVE_FULL: f32 = 0.03;

/// Geometry of a stroke the measures share.
struct Shape {
    width: f32,
    height: f32,
    bow_up: f32,
    bow_down: f32,
    rms_offset: f32,
    /// Chord from the left end to the right end: (left, right) points.
    left: (f32, f32),
    right: (f32, f32),
}

fn shape(stroke: &Stroke) -> Option<Shape> {
    let points = stroke.resample_unit(INTENSITY_POINTS).ok()?;
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in &points {
        lo = [lo[0].min(p.x), lo[1].min(p.y)];
        hi = [hi[0].max(p.x), hi[1].max(p.y)];
    }
    let (first, last) = (points[0], points[points.len() - 1]);
    let (left, right) = if last.x >= first.x { (first, last) } else { (last, first) };
    let chord = right - left;
    let len = chord.norm();
    // Normal pointing up on screen (y down): (u.y, -u.x) for a chord going right.
    let normal = if len > 1e-9 {
        nalgebra::Vector2::new(chord.y / len, -chord.x / len)
    } else {
        nalgebra::Vector2::new(0.0, -1.0)
    };
    let (mut up, mut down, mut sq) = (0.0f64, 0.0f64, 0.0f64);
    for p in &points {
        let o = (p - left).dot(&normal);
        up = up.max(o);
        down = down.max(-o);
        sq += o * o;
    }
    Some(Shape {
        width: (hi[0] - lo[0]) as f32,
        height: (hi[1] - lo[1]) as f32,
        bow_up: up as f32,
        bow_down: down as f32,
        rms_offset: (sq / points.len() as f64).sqrt() as f32,
        left: (left.x as f32, left.y as f32),
        right: (right.x as f32, right.y as f32),
    })
}

fn ramp(m: f32, full: f32) -> f32 {
    if m.is_finite() { (m / full).clamp(0.0, 1.0) } else { 1.0 }
}

/// How strongly `stroke` shows `expression` in `region`, in `[0, 1]` (module doc's table).
/// `slot_width`, in the stroke's units, replaces the stroke's own width as the reference when
/// the caller knows the slot the stroke was drawn in. A stroke that cannot be measured (invalid,
/// or of zero width where a width is needed) gets 1, leaving its weight as it is.
pub fn stroke_intensity(region: FaceRegion, expression: Expression, stroke: &Stroke, slot_width: Option<f32>) -> f32 {
    use Expression as E;
    if expression == E::Neutral {
        return 1.0;
    }
    let Some(s) = shape(stroke) else { return 1.0 };
    // `shape` works at unit path length; a slot width is in the stroke's units.
    let width = match slot_width {
        Some(w) if w > 0.0 => {
            let length = stroke.validate().map(|st| st.length as f32).unwrap_or(0.0);
            if length > 0.0 { w / length } else { s.width }
        }
        _ => s.width,
    };
    if width <= 1e-6 {
        return 1.0;
    }
    let eye = region != FaceRegion::Mouth;
    // Rise toward the inner end, as an angle: positive when the inner end is higher.
    let inner_rise_deg = || {
        let (dx, dy) = (s.right.0 - s.left.0, s.right.1 - s.left.1);
        // Screen y down: the right end is higher when dy < 0.
        let right_higher = -dy;
        let inner_is_right = region == FaceRegion::RightEye;
        let rise = if inner_is_right { right_higher } else { -right_higher };
        rise.atan2(dx.abs().max(1e-9)).to_degrees()
    };
    match (eye, expression) {
        (_, E::Neutral) => 1.0,
        (true, E::Happy) | (false, E::Sad) => ramp(s.bow_up / width, ARC_FULL),
        (true, E::Disgusted) | (false, E::Happy) => ramp(s.bow_down / width, ARC_FULL),
        (true, E::Sad) => ramp(inner_rise_deg(), SLANT_FULL_DEG),
        (true, E::Angry) => ramp(-inner_rise_deg(), SLANT_FULL_DEG),
        (false, E::Angry) => ramp(s.height / width, RECTANGLE_FULL),
        (false, E::Disgusted) => ramp(s.bow_up.max(s.bow_down) / width, SNEER_FULL),
        (true, E::Surprised) => ramp(s.height / width, EYE_O_FULL),
        (false, E::Surprised) => ramp(s.height / width, MOUTH_O_FULL),
        (_, E::Afraid) => ramp(s.rms_offset / width, WAVE_FULL),
    }
}

/// Scales soft weights (indexed by [`Expression::index`]) by the stroke's intensity per
/// expression, moving what they lose to neutral (module doc).
pub fn apply_intensity(
    region: FaceRegion,
    stroke: &Stroke,
    slot_width: Option<f32>,
    weights: &mut [f32; Expression::COUNT],
) {
    let mut lost = 0.0;
    for expression in Expression::ALL {
        if expression == Expression::Neutral {
            continue;
        }
        let w = &mut weights[expression.index()];
        if *w > 0.0 {
            let scaled = *w * stroke_intensity(region, expression, stroke, slot_width);
            lost += *w - scaled;
            *w = scaled;
        }
    }
    weights[Expression::Neutral.index()] += lost;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sketch::profile::canonical_stroke;

    fn arc(height: f32, down: bool) -> Stroke {
        let sign = if down { 1.0 } else { -1.0 };
        Stroke::from_xy((0..=60).map(|i| {
            let s = i as f32 / 60.0;
            (100.0 * s, 50.0 + sign * height * (std::f32::consts::PI * s).sin())
        }))
    }

    #[test]
    fn canonical_strokes_are_at_full_intensity() {
        for region in FaceRegion::ALL {
            for expression in Expression::ALL {
                let stroke = canonical_stroke(region, expression);
                for s in [stroke.clone(), stroke.reversed()] {
                    let i = stroke_intensity(region, expression, &s, None);
                    assert!(i > 0.999, "{region:?} {expression:?}: {i}");
                }
            }
        }
    }

    #[test]
    fn intensity_rises_with_arc_height_for_happy_and_sad() {
        // Mouth: happy is a smile (bowed down on screen), sad a frown (bowed up); eyes: happy is
        // bowed up.
        for (region, expression, down) in [
            (FaceRegion::Mouth, Expression::Happy, true),
            (FaceRegion::Mouth, Expression::Sad, false),
            (FaceRegion::LeftEye, Expression::Happy, false),
            (FaceRegion::RightEye, Expression::Happy, false),
        ] {
            let values: Vec<f32> = (0..=8)
                .map(|k| stroke_intensity(region, expression, &arc(4.0 * k as f32, down), None))
                .collect();
            assert!(values[0] < 0.01, "{region:?} {expression:?}: a flat line has none: {values:?}");
            for w in values.windows(2) {
                assert!(w[1] > w[0], "{region:?} {expression:?}: not rising: {values:?}");
            }
            assert!(values[8] > 0.999, "{values:?}");
            // Bowed the other way: none of it.
            assert!(stroke_intensity(region, expression, &arc(30.0, !down), None) < 0.01);
        }
    }

    #[test]
    fn slants_and_os_scale_continuously() {
        let slant = |rise: f32| Stroke::from_xy([(0.0, 50.0 - rise), (50.0, 50.0 - rise / 2.0), (100.0, 50.0)]);
        let sad: Vec<f32> = [0.0, 10.0, 20.0, 30.0]
            .iter()
            .map(|&r| stroke_intensity(FaceRegion::LeftEye, Expression::Sad, &slant(r), None))
            .collect();
        assert!(sad.windows(2).all(|w| w[1] > w[0]) && sad[0] < 0.01, "{sad:?}");
        // The same slant on the right eye has its inner end lower: angry, not sad.
        assert!(stroke_intensity(FaceRegion::RightEye, Expression::Sad, &slant(30.0), None) < 0.01);
        assert!(stroke_intensity(FaceRegion::RightEye, Expression::Angry, &slant(30.0), None) > 0.7);
        let oval = |h: f32| {
            Stroke::from_xy((0..=64).map(|i| {
                let a = std::f32::consts::TAU * i as f32 / 64.0;
                (50.0 + 25.0 * a.cos(), 50.0 + h * a.sin())
            }))
        };
        let o: Vec<f32> = [5.0, 15.0, 25.0]
            .iter()
            .map(|&h| stroke_intensity(FaceRegion::Mouth, Expression::Surprised, &oval(h), None))
            .collect();
        assert!(o.windows(2).all(|w| w[1] > w[0]), "{o:?}");
        // Against a slot three times the O's width, the same O is smaller.
        let in_slot = stroke_intensity(FaceRegion::Mouth, Expression::Surprised, &oval(25.0), Some(150.0));
        assert!(in_slot < o[2] * 0.5, "{in_slot} {}", o[2]);
    }

    #[test]
    fn weights_keep_their_sum_and_neutral_takes_the_rest() {
        let mut w = [0.0; Expression::COUNT];
        w[Expression::Happy.index()] = 0.8;
        w[Expression::Neutral.index()] = 0.2;
        apply_intensity(FaceRegion::Mouth, &arc(10.0, true), None, &mut w);
        let happy = w[Expression::Happy.index()];
        assert!((happy - 0.8 * (10.0 / 100.0 / ARC_FULL)).abs() < 0.02, "{happy}");
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
}
