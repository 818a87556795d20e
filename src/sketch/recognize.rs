//! Face-stroke recognition against a [`SketchProfile`]: one stroke per region ranks every
//! expression with its distance and a soft weight; three strokes give a [`FacePose`].
//!
//! The two modes are those of [`super::matcher`]: [`RecognitionMode::Paper`] uses the paper's
//! features alone; [`RecognitionMode::Best`] (the default) uses the project's elastic point cue
//! (resampled, centred, RMS-scaled points and drawing directions compared by banded dynamic time
//! warping), see [`super::matcher`] for the details and [`BestSettings`] for its constants. The
//! soft weights are inverse-distance weights (`d^-4`, normalised), so a stroke halfway between
//! two registered shapes gets a mix of both expressions; they feed the blend as its `a_i`.
//! When the profile's [`SketchProfile::stroke_intensity`] is on (the default), each expression's
//! weight is then scaled by how far the stroke goes toward it ([`super::intensity`]; what it
//! loses goes to neutral, the ranking by distance stays).
//!
//! [`BestSettings`]: super::matcher::BestSettings

use super::analysis::PaperFeatures;
use super::intensity;
use super::matcher::{LabelScore, MatchSettings, RecognitionMode, TemplateMatcher};
use super::profile::{ProfileError, SketchProfile};
use super::stroke::{Stroke, StrokeError};
use crate::face::{Expression, FacePose, FaceRegion};

/// Why a stroke could not be recognized.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecognizeError {
    /// The stroke itself is unusable.
    #[error("the {region:?} stroke cannot be recognized: {error}")]
    Stroke {
        /// Region it was drawn for.
        region: FaceRegion,
        /// Why.
        error: StrokeError,
    },
    /// The profile has no template for the region.
    #[error("the sketch profile has no template for {region:?}: register at least one stroke for it")]
    NoTemplates {
        /// The region.
        region: FaceRegion,
    },
}

/// One expression's place in a ranking.
pub type ExpressionScore = LabelScore<Expression>;

/// The result of recognizing one stroke.
#[derive(Clone, Debug, PartialEq)]
pub struct Recognition {
    /// Region the stroke was drawn for.
    pub region: FaceRegion,
    /// Every expression that has templates, nearest first; weights sum to 1. With stroke
    /// intensity on and no neutral template, neutral is appended at infinite distance when it
    /// takes weight the others lost.
    pub ranking: Vec<ExpressionScore>,
    /// The paper's features of the stroke (present in paper mode).
    pub features: Option<PaperFeatures>,
}

impl Recognition {
    /// The nearest expression.
    pub fn best(&self) -> Expression {
        self.ranking.first().map_or(Expression::Neutral, |s| s.label)
    }

    /// Soft weights indexed by [`Expression::index`] (0 for expressions without templates).
    pub fn weights(&self) -> [f32; Expression::COUNT] {
        let mut w = [0.0; Expression::COUNT];
        for s in &self.ranking {
            w[s.label.index()] = s.weight;
        }
        w
    }
}

/// A profile's templates, described once, ready to recognize strokes.
#[derive(Clone, Debug)]
pub struct SketchRecognizer {
    regions: [TemplateMatcher<Expression>; FaceRegion::COUNT],
    /// The profile's [`SketchProfile::stroke_intensity`].
    stroke_intensity: bool,
}

impl SketchRecognizer {
    /// Registers every template of `profile` with the default settings of `mode`.
    pub fn new(profile: &SketchProfile, mode: RecognitionMode) -> Result<Self, ProfileError> {
        SketchRecognizer::with_settings(profile, MatchSettings::new(mode))
    }

    /// Registers every template of `profile` with explicit settings.
    pub fn with_settings(profile: &SketchProfile, settings: MatchSettings) -> Result<Self, ProfileError> {
        let mut regions = std::array::from_fn(|_| TemplateMatcher::new(settings));
        for (index, t) in profile.templates.iter().enumerate() {
            let matcher = &mut regions[t.region.index()];
            let added = if t.any_start {
                matcher.add(t.expression, &t.stroke)
            } else {
                matcher.add_keeping_start(t.expression, &t.stroke)
            };
            added
                .map_err(|error| ProfileError::InvalidTemplate {
                    index,
                    region: t.region,
                    expression: t.expression,
                    error,
                })?;
        }
        Ok(SketchRecognizer {
            regions,
            stroke_intensity: profile.stroke_intensity,
        })
    }

    /// Whether weights are scaled by the stroke's intensity (from the profile).
    pub fn stroke_intensity(&self) -> bool {
        self.stroke_intensity
    }

    /// Turns the intensity scaling on or off (overriding the profile's setting).
    pub fn set_stroke_intensity(&mut self, on: bool) {
        self.stroke_intensity = on;
    }

    /// The matching settings.
    pub fn settings(&self) -> &MatchSettings {
        self.regions[0].settings()
    }

    /// Ranks every expression of `region` for `stroke`.
    pub fn recognize(&self, region: FaceRegion, stroke: &Stroke) -> Result<Recognition, RecognizeError> {
        self.recognize_in_slot(region, stroke, None)
    }

    /// [`SketchRecognizer::recognize`], the intensity measured against the width of the slot the
    /// stroke was drawn in (in the stroke's units) rather than the stroke's own width.
    pub fn recognize_in_slot(
        &self,
        region: FaceRegion,
        stroke: &Stroke,
        slot_width: Option<f32>,
    ) -> Result<Recognition, RecognizeError> {
        let matcher = &self.regions[region.index()];
        if matcher.is_empty() {
            return Err(RecognizeError::NoTemplates { region });
        }
        let descriptor = matcher
            .describe(stroke)
            .map_err(|error| RecognizeError::Stroke { region, error })?;
        let mut ranking = matcher.rank(&descriptor);
        if self.stroke_intensity {
            let mut weights = [0.0; Expression::COUNT];
            for score in &ranking {
                weights[score.label.index()] = score.weight;
            }
            let neutral_before = weights[Expression::Neutral.index()];
            intensity::apply_intensity(region, stroke, slot_width, &mut weights);
            let has_neutral = ranking.iter().any(|s| s.label == Expression::Neutral);
            for score in &mut ranking {
                score.weight = weights[score.label.index()];
            }
            if !has_neutral && weights[Expression::Neutral.index()] > neutral_before {
                // Neutral takes what the others lose even without a neutral template.
                ranking.push(ExpressionScore {
                    label: Expression::Neutral,
                    distance: f32::INFINITY,
                    weight: weights[Expression::Neutral.index()],
                });
            }
        }
        Ok(Recognition {
            region,
            ranking,
            features: descriptor.paper,
        })
    }

    /// Recognizes the three strokes (left eye, right eye, mouth) into a pose whose expression
    /// weights are the soft weights (the neutral column included, which the blend ignores).
    pub fn recognize_face(&self, strokes: [&Stroke; FaceRegion::COUNT]) -> Result<FacePose, RecognizeError> {
        let mut pose = FacePose::NEUTRAL;
        for region in FaceRegion::ALL {
            let recognition = self.recognize(region, strokes[region.index()])?;
            pose.expressions[region.index()] = recognition.weights();
        }
        Ok(pose)
    }

    /// Writes one region's recognition into a pose (leaving the other regions as they are).
    pub fn apply(recognition: &Recognition, pose: &mut FacePose) {
        pose.expressions[recognition.region.index()] = recognition.weights();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sketch::profile::canonical_stroke;

    fn transformed(stroke: &Stroke, scale: f32, dx: f32, dy: f32) -> Stroke {
        Stroke::from_xy(stroke.points.iter().map(|p| (p.x * scale + dx, p.y * scale + dy)))
    }

    #[test]
    fn default_profile_recognizes_its_own_strokes_in_both_modes() {
        let profile = SketchProfile::default_profile();
        for mode in [RecognitionMode::Paper, RecognitionMode::Best] {
            let recognizer = SketchRecognizer::new(&profile, mode).unwrap();
            for region in FaceRegion::ALL {
                for expression in Expression::ALL {
                    let stroke = canonical_stroke(region, expression);
                    // Moved, scaled and drawn backwards: still the same expression.
                    for s in [
                        stroke.clone(),
                        transformed(&stroke, 3.5, 400.0, -80.0),
                        stroke.reversed(),
                    ] {
                        let r = recognizer.recognize(region, &s).unwrap();
                        assert_eq!(r.best(), expression, "{mode:?} {region:?}: {:?}", r.ranking);
                        let total: f32 = r.ranking.iter().map(|s| s.weight).sum();
                        assert!((total - 1.0).abs() < 1e-4);
                    }
                }
            }
        }
    }

    #[test]
    fn a_stroke_between_two_shapes_gets_a_mix() {
        let profile = SketchProfile::default_profile();
        let recognizer = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        let happy = canonical_stroke(FaceRegion::Mouth, Expression::Happy);
        let neutral = canonical_stroke(FaceRegion::Mouth, Expression::Neutral);
        let weight_of_happy = |f: f32| {
            let mix = Stroke::from_xy(
                happy
                    .points
                    .iter()
                    .zip(&neutral.points)
                    .map(|(a, b)| (a.x, b.y + (a.y - b.y) * f)),
            );
            recognizer.recognize(FaceRegion::Mouth, &mix).unwrap().weights()[Expression::Happy.index()]
        };
        let (full, half, none) = (weight_of_happy(1.0), weight_of_happy(0.4), weight_of_happy(0.0));
        assert!(full > 0.9 && none < 0.1, "{full} {none}");
        assert!(
            half > 0.15 && half < 0.85,
            "a half-bowed smile is a mix, got {half}"
        );
    }

    #[test]
    fn three_strokes_give_a_face_pose() {
        let profile = SketchProfile::default_profile();
        let recognizer = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        let l = canonical_stroke(FaceRegion::LeftEye, Expression::Happy);
        let r = canonical_stroke(FaceRegion::RightEye, Expression::Angry);
        let m = canonical_stroke(FaceRegion::Mouth, Expression::Surprised);
        let pose = recognizer.recognize_face([&l, &r, &m]).unwrap();
        assert_eq!(pose.dominant_expression(FaceRegion::LeftEye), Expression::Happy);
        assert_eq!(pose.dominant_expression(FaceRegion::RightEye), Expression::Angry);
        assert_eq!(pose.dominant_expression(FaceRegion::Mouth), Expression::Surprised);
    }

    /// A circle of diameter `size` started at angle `start` (radians, 0 = its right, screen y
    /// down), clockwise on screen or not.
    fn circle(size: f32, start: f32, clockwise: bool) -> Stroke {
        let sign = if clockwise { 1.0 } else { -1.0 };
        Stroke::from_xy((0..=72).map(|i| {
            let a = start + sign * std::f32::consts::TAU * i as f32 / 72.0;
            (300.0 + 0.5 * size * a.cos(), 200.0 + 0.5 * size * a.sin())
        }))
    }

    #[test]
    fn a_circle_reads_surprised_on_the_mouth_from_any_start_either_way_at_any_size() {
        let recognizer = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best).unwrap();
        for size in [20.0, 80.0, 400.0] {
            for k in 0..8 {
                let start = k as f32 * std::f32::consts::FRAC_PI_4;
                for clockwise in [true, false] {
                    let r = recognizer.recognize(FaceRegion::Mouth, &circle(size, start, clockwise)).unwrap();
                    assert_eq!(
                        r.best(),
                        Expression::Surprised,
                        "size {size}, start {k} x 45 deg, clockwise {clockwise}: {:?}",
                        r.ranking
                    );
                }
            }
        }
    }

    /// A stroke redrawn by a new hand: rotated by `degrees`, scaled by `scale`, with a smooth
    /// wobble and point noise of about 1 % of its 100-unit box, resampled to `points` points at
    /// an uneven speed (slow start, fast end), reversed when asked.
    fn perturbed(stroke: &Stroke, degrees: f32, scale: f32, seed: u64, points: usize, reverse: bool) -> Stroke {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (sin, cos) = degrees.to_radians().sin_cos();
        let phase: f32 = rng.random_range(0.0..6.0);
        let n = stroke.points.len();
        let out: Vec<(f32, f32)> = (0..points)
            .map(|i| {
                // Uneven speed: the parameter runs as s^1.3.
                let s = (i as f32 / (points - 1) as f32).powf(1.3);
                let f = s * (n - 1) as f32;
                let (k, frac) = ((f.floor() as usize).min(n - 2), f - f.floor().min((n - 2) as f32));
                let (a, b) = (stroke.points[k], stroke.points[k + 1]);
                let (x, y) = (a.x + (b.x - a.x) * frac, a.y + (b.y - a.y) * frac);
                let wobble = 1.2 * (7.0 * s + phase).sin();
                let (x, y) = (
                    x + wobble + rng.random_range(-0.6..0.6),
                    y - 0.7 * wobble + rng.random_range(-0.6..0.6),
                );
                let (x, y) = (x - 50.0, y - 50.0);
                (scale * (x * cos - y * sin) + 500.0, scale * (x * sin + y * cos) + 300.0)
            })
            .collect();
        let s = Stroke::from_xy(out);
        if reverse { s.reversed() } else { s }
    }

    #[test]
    fn every_default_template_perturbed_reads_as_its_own_expression() {
        use crate::sketch::profile::default_variants;
        let recognizer = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best).unwrap();
        let mut failures = Vec::new();
        let mut checked = 0;
        for region in FaceRegion::ALL {
            for expression in Expression::ALL {
                for (v, variant) in default_variants(region, expression).into_iter().enumerate() {
                    for (c, (degrees, scale, points)) in
                        [(10.0, 0.5, 40), (-10.0, 2.0, 90), (10.0, 2.0, 25), (-10.0, 0.5, 60), (0.0, 1.0, 50)]
                            .into_iter()
                            .enumerate()
                    {
                        // Every default expression may be drawn either way (the profile doc).
                        for reverse in [false, true] {
                            let seed = (region.index() * 1000 + expression.index() * 100 + v * 10 + c) as u64;
                            let stroke = perturbed(&variant.stroke, degrees, scale, seed, points, reverse);
                            let r = recognizer.recognize(region, &stroke).unwrap();
                            checked += 1;
                            if r.best() != expression {
                                failures.push(format!(
                                    "{region:?} {expression:?} {:?} rot {degrees} scale {scale} {points} pts reversed {reverse}: {:?}",
                                    variant.name,
                                    r.best()
                                ));
                            }
                        }
                    }
                }
            }
        }
        assert!(failures.is_empty(), "{} of {checked} misread:\n{}", failures.len(), failures.join("\n"));
    }

    #[test]
    fn slants_keep_their_meaning_drawn_either_way() {
        let recognizer = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best).unwrap();
        for region in [FaceRegion::LeftEye, FaceRegion::RightEye] {
            for expression in [Expression::Sad, Expression::Angry] {
                let stroke = canonical_stroke(region, expression);
                for s in [stroke.clone(), stroke.reversed()] {
                    assert_eq!(recognizer.recognize(region, &s).unwrap().best(), expression, "{region:?}");
                }
            }
        }
    }

    #[test]
    fn intensity_scales_the_weight_and_a_profile_can_turn_it_off() {
        let arc = |h: f32| {
            Stroke::from_xy((0..=60).map(|i| {
                let s = i as f32 / 60.0;
                (100.0 * s, 50.0 + h * (std::f32::consts::PI * s).sin())
            }))
        };
        let mut profile = SketchProfile::default_profile();
        let recognizer = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        let happy = |r: &SketchRecognizer, h: f32| {
            let rec = r.recognize(FaceRegion::Mouth, &arc(h)).unwrap();
            let total: f32 = rec.ranking.iter().map(|s| s.weight).sum();
            assert!((total - 1.0).abs() < 1e-4);
            rec.weights()[Expression::Happy.index()]
        };
        let values: Vec<f32> = [12.0, 18.0, 24.0, 30.0].iter().map(|&h| happy(&recognizer, h)).collect();
        assert!(values.windows(2).all(|w| w[1] > w[0]), "the happy weight rises with the smile: {values:?}");
        assert!(values[0] < 0.5, "{values:?}");
        profile.stroke_intensity = false;
        let plain = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        assert!(happy(&plain, 18.0) > values[1] + 0.1, "without intensity the shallow smile weighs more");
        // Neutral is unaffected: a level line weighs the same either way.
        let line = arc(0.0);
        let a = recognizer.recognize(FaceRegion::Mouth, &line).unwrap().weights();
        let b = plain.recognize(FaceRegion::Mouth, &line).unwrap().weights();
        assert!(a[Expression::Neutral.index()] >= b[Expression::Neutral.index()] - 1e-6);
        assert_eq!(
            recognizer.recognize(FaceRegion::Mouth, &line).unwrap().best(),
            Expression::Neutral
        );
        // A canonical stroke is at full intensity: its weights do not change.
        let smile = canonical_stroke(FaceRegion::Mouth, Expression::Happy);
        let (a, b) = (
            recognizer.recognize(FaceRegion::Mouth, &smile).unwrap().weights(),
            plain.recognize(FaceRegion::Mouth, &smile).unwrap().weights(),
        );
        assert!((a[Expression::Happy.index()] - b[Expression::Happy.index()]).abs() < 1e-6);
    }

    #[test]
    fn a_correction_teaches_the_stroke_and_undo_forgets_it() {
        let mut profile = SketchProfile::default_profile();
        // A user's own way of drawing a happy left eye: a flat-topped trapezoid.
        let stroke = Stroke::from_xy([(0.0, 70.0), (25.0, 40.0), (75.0, 40.0), (100.0, 70.0), (100.0, 40.0)]);
        let before = SketchRecognizer::new(&profile, RecognitionMode::Best)
            .unwrap()
            .recognize(FaceRegion::LeftEye, &stroke)
            .unwrap()
            .best();
        let meant = if before == Expression::Afraid { Expression::Disgusted } else { Expression::Afraid };
        let templates = profile.templates.len();
        let added = profile.add_correction(FaceRegion::LeftEye, meant, stroke.clone()).unwrap();
        let taught = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        assert_eq!(taught.recognize(FaceRegion::LeftEye, &stroke).unwrap().best(), meant);
        // Drawn again a little differently, still the corrected expression.
        let again = perturbed(&stroke, 3.0, 1.5, 7, 50, false);
        assert_eq!(taught.recognize(FaceRegion::LeftEye, &again).unwrap().best(), meant);
        assert_eq!(profile.remove_correction(&added).unwrap().expression, meant);
        assert_eq!(profile.templates.len(), templates);
        assert_eq!(profile, SketchProfile::default_profile());
        let undone = SketchRecognizer::new(&profile, RecognitionMode::Best).unwrap();
        assert_eq!(undone.recognize(FaceRegion::LeftEye, &stroke).unwrap().best(), before);
    }

    #[test]
    fn errors_name_the_region() {
        let recognizer = SketchRecognizer::new(&SketchProfile::new("empty"), RecognitionMode::Best).unwrap();
        let s = canonical_stroke(FaceRegion::Mouth, Expression::Happy);
        assert!(matches!(
            recognizer.recognize(FaceRegion::Mouth, &s),
            Err(RecognizeError::NoTemplates { .. })
        ));
        let full = SketchRecognizer::new(&SketchProfile::default_profile(), RecognitionMode::Best).unwrap();
        assert!(matches!(
            full.recognize(FaceRegion::LeftEye, &Stroke::default()),
            Err(RecognizeError::Stroke {
                region: FaceRegion::LeftEye,
                error: StrokeError::Empty
            })
        ));
    }
}
