//! Kiko's proportions: the landmark positions every part and every blend shape is built from.
//!
//! Units are metres, +Y up, +Z forward (the character looks down +Z), +X is the character's own
//! left. The neck base (where a body would attach) is at the origin; the chin is about 8 cm
//! above it and the top of the hair about 33 cm, so the head (chin to crown) is about 0.24 m.
//! The tests in `tests/character.rs` repeat the few numbers they classify vertices with.

use super::math::{V3, v3};

/// Centre of the skull: the origin of the rays that sample the head's surface.
pub const HEAD_CENTER: V3 = v3(0.0, 0.195, 0.0);

/// Centre of the character's left eyeball (+X); the right one is its mirror image.
pub const EYE_LEFT: V3 = v3(0.037, 0.196, 0.0745);
/// Eyeball radius (stylised: about 1.5x a human eye).
pub const EYE_RADIUS: f64 = 0.0215;
/// How far the eyelid skin lies above the eyeball.
pub const LID_GAP: f64 = 0.0017;

/// Height of the line where the lips meet, at the middle of the mouth.
pub const MOUTH_Y: f64 = 0.128;
/// Half the width of the mouth (corner to middle), approximately; the exact corners come from
/// the sampling grid.
pub const MOUTH_HALF_WIDTH: f64 = 0.0235;

/// Hinge of the jaw (a line parallel to X through this point).
pub const JAW_PIVOT: V3 = v3(0.0, 0.176, -0.018);

/// Height separating the upper face (eyes, lids, brows, forehead: moved only by eye and brow
/// shapes) from the lower face (nose tip, cheeks, mouth, jaw, neck: moved only by mouth, jaw,
/// cheek-puff, nose and tongue shapes). Every deformation field is exactly zero across it.
pub const REGION_SPLIT_Y: f64 = 0.168;
/// Half-width of the median strip between the two upper-face halves: a left-side shape never
/// moves skin with `x < REGION_MID_HALF_WIDTH`, a right-side shape never skin with
/// `x > -REGION_MID_HALF_WIDTH`.
pub const REGION_MID_HALF_WIDTH: f64 = 0.003;

/// Height of the bottom rim of the neck.
pub const NECK_BASE_Y: f64 = 0.0;
