//! Face-stroke recognition against a [`SketchProfile`]: one stroke per region ranks every
//! expression with its distance and a soft weight; three strokes give a [`FacePose`].
//!
//! The two modes are those of [`super::matcher`]: [`RecognitionMode::Paper`] uses the paper's
//! features alone; [`RecognitionMode::Best`] (the default) uses the project's elastic point cue
//! (resampled, centred, RMS-scaled points and drawing directions compared by banded dynamic time
//! warping), see [`super::matcher`] for the details and [`BestSettings`] for its constants. The
//! soft weights are inverse-distance weights (`d^-4`, normalised), so a stroke halfway between
//! two registered shapes gets a mix of both expressions; they feed the blend as its `a_i`.
//!
//! [`BestSettings`]: super::matcher::BestSettings

use super::analysis::PaperFeatures;
use super::matcher::{LabelScore, MatchSettings, RecognitionMode, TemplateMatcher};
use super::profile::{ProfileError, SketchProfile};
use super::stroke::{Stroke, StrokeError};
use crate::face::{Expression, FacePose, FaceRegion};

/// Why a stroke could not be recognized.
#[derive(Debug, thiserror::Error)]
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
    /// Every expression that has templates, nearest first; weights sum to 1.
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
            regions[t.region.index()]
                .add(t.expression, &t.stroke)
                .map_err(|error| ProfileError::InvalidTemplate {
                    index,
                    region: t.region,
                    expression: t.expression,
                    error,
                })?;
        }
        Ok(SketchRecognizer { regions })
    }

    /// The matching settings.
    pub fn settings(&self) -> &MatchSettings {
        self.regions[0].settings()
    }

    /// Ranks every expression of `region` for `stroke`.
    pub fn recognize(&self, region: FaceRegion, stroke: &Stroke) -> Result<Recognition, RecognizeError> {
        let matcher = &self.regions[region.index()];
        if matcher.is_empty() {
            return Err(RecognizeError::NoTemplates { region });
        }
        let descriptor = matcher
            .describe(stroke)
            .map_err(|error| RecognizeError::Stroke { region, error })?;
        let ranking = matcher.rank(&descriptor);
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
