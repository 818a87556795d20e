//! The face regions whose timing the interpolators learn: the two regions of the capture
//! protocol ([`ScoredRegion`], upper and lower face, by ARKit channel name) and the three regions
//! of a transition signal ([`TransitionRegion`], the two plus the whole face), with the direction
//! of a transition.

/// The two scored face regions (expression channels only; blinks and speech are separate layers).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum ScoredRegion {
    /// Brows, eye squint/wide, cheek squint.
    Upper,
    /// Smile, frown, dimple, stretch, press, upper lip up, cheek puff, nose sneer.
    Lower,
}

/// ARKit channel-name prefixes of the upper face.
pub const UPPER_FACE_PREFIXES: [&str; 4] = ["Brow", "EyeSquint", "EyeWide", "CheekSquint"];
/// ARKit channel-name prefixes of the lower face.
pub const LOWER_FACE_PREFIXES: [&str; 8] = [
    "MouthSmile",
    "MouthFrown",
    "MouthDimple",
    "MouthStretch",
    "MouthPress",
    "MouthUpperUp",
    "CheekPuff",
    "NoseSneer",
];

impl ScoredRegion {
    /// Both regions, upper first.
    pub const ALL: [ScoredRegion; 2] = [ScoredRegion::Upper, ScoredRegion::Lower];

    /// Lower-case name (`upper`, `lower`).
    pub fn name(self) -> &'static str {
        match self {
            ScoredRegion::Upper => "upper",
            ScoredRegion::Lower => "lower",
        }
    }

    /// Index into per-region arrays (upper 0, lower 1).
    pub fn index(self) -> usize {
        self as usize
    }

    /// Whether a channel (ARKit PascalCase name, as in Live Link Face) belongs to the region.
    pub fn includes(self, channel: &str) -> bool {
        let prefixes: &[&str] = match self {
            ScoredRegion::Upper => &UPPER_FACE_PREFIXES,
            ScoredRegion::Lower => &LOWER_FACE_PREFIXES,
        };
        prefixes.iter().any(|p| channel.starts_with(p))
    }
}

/// Which part of the face a transition signal or curve describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum TransitionRegion {
    /// Above the eyes (brows, lids).
    Upper,
    /// Below the eyes (cheeks, mouth).
    Lower,
    /// The whole face: the mean of the two region means (the paper's w(t)).
    Whole,
}

impl TransitionRegion {
    /// All three, upper first.
    pub const ALL: [TransitionRegion; 3] = [TransitionRegion::Upper, TransitionRegion::Lower, TransitionRegion::Whole];

    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TransitionRegion::Upper => "upper",
            TransitionRegion::Lower => "lower",
            TransitionRegion::Whole => "whole",
        }
    }
}

impl From<ScoredRegion> for TransitionRegion {
    fn from(region: ScoredRegion) -> Self {
        match region {
            ScoredRegion::Upper => TransitionRegion::Upper,
            ScoredRegion::Lower => TransitionRegion::Lower,
        }
    }
}

/// Whether a transition raises or lowers its signal (for distance-from-neutral signals: a rise
/// moves away from the neutral face, a fall returns towards it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub enum TransitionDirection {
    /// The signal increases (into an expression).
    Rise,
    /// The signal decreases (out of an expression).
    Fall,
}

impl TransitionDirection {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            TransitionDirection::Rise => "rise",
            TransitionDirection::Fall => "fall",
        }
    }
}

