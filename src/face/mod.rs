//! The face vocabulary every other module speaks: the three sketchable regions, the seven
//! expressions of each region's database, the mouth's speech shapes, and [`FacePose`], the
//! per-region mix that the rig turns into morph weights.
//!
//! Nothing here knows about a particular character; [`crate::rig`] maps these names onto a
//! character's own morph targets. `layers` composes the poses several sources want for one
//! face into the one it shows. Imports nothing of the crate: every other folder builds on it.

pub(crate) mod layers;

pub use layers::{LayerPose, LayerWeights, compose};

#[cfg(feature = "bevy")]
use bevy::prelude::*;
use serde::{Deserialize, Serialize};

/// A part of the face that gets its own stroke and its own expression (the paper's key model).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub enum FaceRegion {
    /// The character's own left eye (and brow): on the viewer's right when it faces the camera.
    LeftEye,
    /// The character's own right eye (and brow).
    RightEye,
    /// Mouth, jaw and cheeks.
    Mouth,
}

impl FaceRegion {
    /// All regions, in index order.
    pub const ALL: [FaceRegion; 3] = [FaceRegion::LeftEye, FaceRegion::RightEye, FaceRegion::Mouth];
    /// Number of regions.
    pub const COUNT: usize = 3;

    /// Dense index, `0..COUNT`.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name used in files and on screen.
    pub const fn name(self) -> &'static str {
        match self {
            FaceRegion::LeftEye => "left_eye",
            FaceRegion::RightEye => "right_eye",
            FaceRegion::Mouth => "mouth",
        }
    }
}

/// One entry of a region's expression database.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub enum Expression {
    /// The rest face: every region's `N` in the blend formula.
    Neutral,
    /// Happiness (a smile, raised cheeks).
    Happy,
    /// Sadness (inner brows up, lip corners down).
    Sad,
    /// Anger (brows down and together, lips pressed).
    Angry,
    /// Surprise (brows up, eyes wide, jaw dropped).
    Surprised,
    /// Fear (brows up and together, eyes wide, lips stretched).
    Afraid,
    /// Disgust (nose wrinkled, upper lip raised).
    Disgusted,
}

impl Expression {
    /// All expressions, in index order (neutral first).
    pub const ALL: [Expression; 7] = [
        Expression::Neutral,
        Expression::Happy,
        Expression::Sad,
        Expression::Angry,
        Expression::Surprised,
        Expression::Afraid,
        Expression::Disgusted,
    ];
    /// Number of expressions, neutral included.
    pub const COUNT: usize = 7;

    /// Dense index, `0..COUNT`.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name used in files and on screen.
    pub const fn name(self) -> &'static str {
        match self {
            Expression::Neutral => "neutral",
            Expression::Happy => "happy",
            Expression::Sad => "sad",
            Expression::Angry => "angry",
            Expression::Surprised => "surprised",
            Expression::Afraid => "afraid",
            Expression::Disgusted => "disgusted",
        }
    }

    /// Parses [`Expression::name`] (case-insensitive).
    pub fn from_name(name: &str) -> Option<Expression> {
        Expression::ALL.into_iter().find(|e| e.name().eq_ignore_ascii_case(name))
    }
}

/// Rhubarb Lip Sync's mouth shapes (Preston Blair / Hanna-Barbera), `X` being rest.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub enum MouthShape {
    /// Closed lips: P, B, M.
    A,
    /// Slightly open, clenched teeth: most consonants, EE.
    B,
    /// Open: EH, AE.
    C,
    /// Wide open: AA.
    D,
    /// Slightly rounded: AO, ER.
    E,
    /// Puckered: UW, OW, W.
    F,
    /// Upper teeth on the lower lip: F, V.
    G,
    /// Tongue raised behind the upper teeth: long L.
    H,
    /// Rest, mouth relaxed and closed.
    X,
}

impl MouthShape {
    /// All shapes, in index order (`X` last).
    pub const ALL: [MouthShape; 9] = [
        MouthShape::A,
        MouthShape::B,
        MouthShape::C,
        MouthShape::D,
        MouthShape::E,
        MouthShape::F,
        MouthShape::G,
        MouthShape::H,
        MouthShape::X,
    ];
    /// Number of shapes, rest included.
    pub const COUNT: usize = 9;

    /// Dense index, `0..COUNT`.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The single letter Rhubarb writes for this shape.
    pub const fn letter(self) -> char {
        match self {
            MouthShape::A => 'A',
            MouthShape::B => 'B',
            MouthShape::C => 'C',
            MouthShape::D => 'D',
            MouthShape::E => 'E',
            MouthShape::F => 'F',
            MouthShape::G => 'G',
            MouthShape::H => 'H',
            MouthShape::X => 'X',
        }
    }

    /// Parses a Rhubarb letter (case-insensitive).
    pub fn from_letter(letter: char) -> Option<MouthShape> {
        MouthShape::ALL.into_iter().find(|s| s.letter().eq_ignore_ascii_case(&letter))
    }
}

/// Where the eyes look: each eye's eye-in-head yaw and pitch in radians, straight ahead at 0.
/// The convention is the facial capture's (Live Link Face): pitch > 0 looks down, yaw > 0 turns
/// toward the character's own right. The rig turns it into the eyes' look targets (ARKit
/// `eyeLook*`), see [`crate::rig`]; [`crate::gaze`] generates it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Reflect))]
pub struct EyeGaze {
    /// Left eye `[yaw, pitch]`.
    pub left: [f32; 2],
    /// Right eye `[yaw, pitch]`.
    pub right: [f32; 2],
}

impl EyeGaze {
    /// Both eyes straight ahead.
    pub const AHEAD: EyeGaze = EyeGaze { left: [0.0; 2], right: [0.0; 2] };

    /// Both eyes at `[yaw, pitch]`.
    pub const fn both(angles: [f32; 2]) -> EyeGaze {
        EyeGaze { left: angles, right: angles }
    }
}

/// What a face should show this frame, in the face vocabulary: per-region expression weights
/// (the paper's `a_i`), the speech channels of the mouth (shape weights, a continuous jaw and how
/// far speech takes over the mouth), a blink per eye, and direct per-target overrides. The rig's
/// apply system turns it into `MorphWeights`; how the channels combine is written in
/// [`crate::rig`]'s module docs.
///
/// Expression weights are not required to sum to one: each one scales its pose's offset from
/// neutral (`B_new = N + sum_i a_i (B_i - N)`), and the result is clamped per target.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Component, Reflect), reflect(Component, Default, Clone, Debug))]
pub struct FacePose {
    /// `expressions[region][expression]`, each in `[0, 1]`. The neutral column is ignored by the
    /// blend (neutral is the origin) but kept so a recogniser can report it.
    pub expressions: [[f32; Expression::COUNT]; FaceRegion::COUNT],
    /// Weights of the speech shapes, indexed by [`MouthShape::index`]; added to the mouth region.
    pub mouth_shapes: [f32; MouthShape::COUNT],
    /// Jaw openness from speech, `0..1` (lip-sync's continuous jaw channel): drives the rig's jaw
    /// pose; a target that a speech shape also opens takes the larger of the two.
    #[serde(default)]
    pub jaw: f32,
    /// Speech strength, `0..1`: how far speech takes over the mouth. The expression keeps the lip
    /// corners, cheeks and brows, and yields its share of the targets speech moves (jaw, lip
    /// closure and rounding) by this much; at 0 speech adds on top of the expression.
    #[serde(default)]
    pub speech: f32,
    /// Blink of each eye, `blink[0]` the left eye, `blink[1]` the right (`0..1`, 1 = closed): each
    /// eye's blink targets take the larger of the expression's own closure and the blink.
    #[serde(default)]
    pub blink: [f32; 2],
    /// Where the eyes look (straight ahead by default); drives the rig's look targets.
    #[serde(default)]
    pub gaze: EyeGaze,
    /// Weights forced onto named targets after the blend. An override replaces whatever the
    /// blend computed for that target.
    pub overrides: Vec<(String, f32)>,
}

impl Default for FacePose {
    fn default() -> Self {
        FacePose::NEUTRAL
    }
}

impl FacePose {
    /// Every region neutral, mouth at rest, no overrides.
    pub const NEUTRAL: FacePose = FacePose {
        expressions: [[0.0; Expression::COUNT]; FaceRegion::COUNT],
        mouth_shapes: [0.0; MouthShape::COUNT],
        jaw: 0.0,
        speech: 0.0,
        blink: [0.0; 2],
        gaze: EyeGaze::AHEAD,
        overrides: Vec::new(),
    };

    /// The whole face showing one expression at full weight.
    pub fn uniform(expression: Expression) -> FacePose {
        let mut pose = FacePose::NEUTRAL;
        for region in FaceRegion::ALL {
            pose.set_expression(region, expression);
        }
        pose
    }

    /// Three regions, three expressions (the paper's key model).
    pub fn mixed(left_eye: Expression, right_eye: Expression, mouth: Expression) -> FacePose {
        let mut pose = FacePose::NEUTRAL;
        pose.set_expression(FaceRegion::LeftEye, left_eye);
        pose.set_expression(FaceRegion::RightEye, right_eye);
        pose.set_expression(FaceRegion::Mouth, mouth);
        pose
    }

    /// Shows exactly `expression` at full weight in `region`, clearing its other weights.
    pub fn set_expression(&mut self, region: FaceRegion, expression: Expression) {
        let row = &mut self.expressions[region.index()];
        *row = [0.0; Expression::COUNT];
        row[expression.index()] = 1.0;
    }

    /// Weight of one expression in one region.
    pub fn expression_weight(&self, region: FaceRegion, expression: Expression) -> f32 {
        self.expressions[region.index()][expression.index()]
    }

    /// The expression with the largest weight in `region` (neutral when all are zero).
    pub fn dominant_expression(&self, region: FaceRegion) -> Expression {
        let row = &self.expressions[region.index()];
        let mut best = Expression::Neutral;
        let mut best_weight = 0.0;
        for expression in Expression::ALL.into_iter().skip(1) {
            if row[expression.index()] > best_weight {
                best_weight = row[expression.index()];
                best = expression;
            }
        }
        best
    }

    /// Sets (or replaces) the override of one named target.
    pub fn set_override(&mut self, target: &str, weight: f32) {
        match self.overrides.iter_mut().find(|(name, _)| name == target) {
            Some(slot) => slot.1 = weight,
            None => self.overrides.push((target.to_string(), weight)),
        }
    }

    /// Copies `other` into `self`, reusing `self`'s override storage (no allocation when the
    /// overrides fit), so per-frame systems can keep one pose and refill it.
    pub fn copy_from(&mut self, other: &FacePose) {
        self.expressions = other.expressions;
        self.mouth_shapes = other.mouth_shapes;
        self.jaw = other.jaw;
        self.speech = other.speech;
        self.blink = other.blink;
        self.gaze = other.gaze;
        self.overrides.clone_from(&other.overrides);
    }

    /// Shows one instant of speech: the shape weights and the jaw, and the speech strength
    /// `strength` scaled by how far the mouth is from rest (the weight of the speaking shapes,
    /// every shape but `X`), so the pauses of a line give the mouth back to the expression.
    pub fn set_speech(&mut self, shapes: &[f32; MouthShape::COUNT], jaw: f32, strength: f32) {
        self.mouth_shapes = *shapes;
        self.jaw = jaw;
        let speaking: f32 = shapes[..MouthShape::X.index()].iter().filter(|w| w.is_finite()).sum();
        self.speech = (strength * speaking.clamp(0.0, 1.0)).clamp(0.0, 1.0);
    }

    /// Shows exactly one speech shape at full weight (X clears the mouth shapes).
    pub fn set_mouth_shape(&mut self, shape: MouthShape) {
        self.mouth_shapes = [0.0; MouthShape::COUNT];
        if shape != MouthShape::X {
            self.mouth_shapes[shape.index()] = 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_dense_and_names_round_trip() {
        for (i, e) in Expression::ALL.into_iter().enumerate() {
            assert_eq!(e.index(), i);
            assert_eq!(Expression::from_name(e.name()), Some(e));
        }
        for (i, s) in MouthShape::ALL.into_iter().enumerate() {
            assert_eq!(s.index(), i);
            assert_eq!(MouthShape::from_letter(s.letter()), Some(s));
        }
        for (i, r) in FaceRegion::ALL.into_iter().enumerate() {
            assert_eq!(r.index(), i);
        }
        assert_eq!(Expression::from_name("HAPPY"), Some(Expression::Happy));
        assert_eq!(Expression::from_name("bored"), None);
    }

    #[test]
    fn mixed_pose_sets_one_expression_per_region() {
        let pose = FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised);
        assert_eq!(pose.dominant_expression(FaceRegion::LeftEye), Expression::Happy);
        assert_eq!(pose.dominant_expression(FaceRegion::RightEye), Expression::Sad);
        assert_eq!(pose.dominant_expression(FaceRegion::Mouth), Expression::Surprised);
        assert_eq!(pose.expression_weight(FaceRegion::LeftEye, Expression::Sad), 0.0);
        assert_eq!(FacePose::default().dominant_expression(FaceRegion::Mouth), Expression::Neutral);
    }
}
