//! Rig files (`*.facerig.ron`): an explicit description of a character's face, for characters
//! no preset recognises, or to override a preset pose by pose.
//!
//! ```ron
//! (
//!     version: 1,
//!     // Start from detected presets (`Detect`), from nothing (`Empty`), or from named ones:
//!     // `Preset(expressions: Some(Arkit(Apple)), speech: Some(OculusVisemes))`.
//!     base: Empty,
//!     left_eye: { Happy: { "Key 1": 1.0 } },
//!     right_eye: { Happy: { "Key 2": 1.0 } },
//!     mouth: { Surprised: { "Key 3": 0.8 } },
//!     mouth_shapes: { D: { "Key 4": 1.0 } },
//!     // The continuous channels (optional): the jaw at full openness, and each eye closed.
//!     jaw: Some({ "Key 4": 0.8 }),
//!     blink_left: Some({ "Key 5": 1.0 }),
//!     blink_right: Some({ "Key 6": 1.0 }),
//! )
//! ```
//!
//! Each entry replaces the base's pose for that region and expression (or speech shape, or
//! channel) entirely. A pose lists target weights; a target the pose does not name stays at the
//! region's neutral value.

use std::collections::BTreeMap;
use std::path::Path;

#[cfg(feature = "bevy")]
use bevy::asset::Asset;
#[cfg(feature = "bevy")]
use bevy::reflect::TypePath;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::face::{Expression, FaceRegion, MouthShape};
use crate::io::RonDocument;

use super::{FaceRig, PresetSource, TargetPose};

/// The rig file format version this crate writes and reads.
pub const RIG_FILE_VERSION: u32 = 1;

/// Where a rig file starts from before its own entries apply.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum RigBase {
    /// Presets detected from the character's target names.
    #[default]
    Detect,
    /// Nothing: only the file's own poses.
    Empty,
    /// Named presets, whatever the names say.
    Preset {
        /// Family for the expression poses.
        expressions: Option<PresetSource>,
        /// Family for the speech shapes.
        speech: Option<PresetSource>,
    },
}

/// The contents of a `*.facerig.ron` file; a Bevy asset.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "bevy", derive(Asset, TypePath))]
#[serde(deny_unknown_fields)]
pub struct FaceRigFile {
    /// Format version, [`RIG_FILE_VERSION`].
    pub version: u32,
    /// Optional display name of the rig.
    #[serde(default)]
    pub name: Option<String>,
    /// What the file starts from.
    #[serde(default)]
    pub base: RigBase,
    /// Poses of the character's left eye, replacing the base's.
    #[serde(default)]
    pub left_eye: BTreeMap<Expression, TargetPose>,
    /// Poses of the character's right eye.
    #[serde(default)]
    pub right_eye: BTreeMap<Expression, TargetPose>,
    /// Expression poses of the mouth.
    #[serde(default)]
    pub mouth: BTreeMap<Expression, TargetPose>,
    /// Speech shapes.
    #[serde(default)]
    pub mouth_shapes: BTreeMap<MouthShape, TargetPose>,
    /// What the continuous jaw channel drives at full openness (mouth region).
    #[serde(default)]
    pub jaw: Option<TargetPose>,
    /// The character's left eye closed, driven by its blink channel.
    #[serde(default)]
    pub blink_left: Option<TargetPose>,
    /// The character's right eye closed.
    #[serde(default)]
    pub blink_right: Option<TargetPose>,
}

/// What can go wrong with a rig file.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RigFileError {
    /// Not readable or writable.
    #[error("rig file {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid RON for a rig file (a corrupt file, or another kind of file).
    #[error(
        "rig file is not a valid face rig ({0}); it must be a RON `(version: 1, ...)` structure \
         as described in the rig module docs"
    )]
    Parse(#[from] ron::error::SpannedError),
    /// Written by a newer or unknown version of the format.
    #[error("rig file version {found} is not supported (this build reads version {supported}); upgrade bevy_sketch_face or re-save the rig")]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// A weight that cannot be a morph weight.
    #[error("rig file pose {pose}: weight {weight} of target `{target}` must be a finite number in [0, 1]")]
    Weight {
        /// Which pose.
        pose: String,
        /// Which target.
        target: String,
        /// The bad weight.
        weight: f32,
    },
    /// Serialising failed (not expected for valid data).
    #[error("could not write rig file: {0}")]
    Serialize(#[from] ron::Error),
}

/// Rig files are RON documents (`*.facerig.ron`): load, atomic save, text (see [`RonDocument`]).
impl RonDocument for FaceRigFile {
    type Error = RigFileError;
    const EXTENSION: &'static str = "facerig.ron";

    /// Parses and validates a rig file's text.
    fn from_ron(text: &str, _path: &Path) -> Result<FaceRigFile, RigFileError> {
        let file: FaceRigFile = ron::from_str(text)?;
        file.validate()?;
        Ok(file)
    }

    /// Pretty RON text of this rig file.
    fn to_ron(&self) -> Result<String, RigFileError> {
        Ok(ron::ser::to_string_pretty(self, ron::ser::PrettyConfig::default())?)
    }

    fn io_error(path: &Path, source: std::io::Error) -> RigFileError {
        RigFileError::Io { path: path.display().to_string(), source }
    }
}

impl FaceRigFile {
    /// Checks the version and every weight.
    pub fn validate(&self) -> Result<(), RigFileError> {
        if self.version != RIG_FILE_VERSION {
            return Err(RigFileError::Version { found: self.version, supported: RIG_FILE_VERSION });
        }
        let check = |pose: String, targets: &TargetPose| {
            for (target, &weight) in targets {
                if !weight.is_finite() || !(0.0..=1.0).contains(&weight) {
                    return Err(RigFileError::Weight { pose, target: target.clone(), weight });
                }
            }
            Ok(())
        };
        for (region, poses) in self.region_poses() {
            for (e, pose) in poses {
                check(format!("{}.{}", region.name(), e.name()), pose)?;
            }
        }
        for (s, pose) in &self.mouth_shapes {
            check(format!("mouth_shapes.{}", s.letter()), pose)?;
        }
        for (name, pose) in [("jaw", &self.jaw), ("blink_left", &self.blink_left), ("blink_right", &self.blink_right)] {
            if let Some(pose) = pose {
                check(name.to_string(), pose)?;
            }
        }
        Ok(())
    }

    fn region_poses(&self) -> [(FaceRegion, &BTreeMap<Expression, TargetPose>); 3] {
        [
            (FaceRegion::LeftEye, &self.left_eye),
            (FaceRegion::RightEye, &self.right_eye),
            (FaceRegion::Mouth, &self.mouth),
        ]
    }

    /// Replaces `rig`'s poses with this file's entries.
    pub(super) fn apply_to(&self, rig: &mut FaceRig) {
        for (region, poses) in self.region_poses() {
            for (e, pose) in poses {
                rig.regions[region.index()][e.index()] = pose.clone();
            }
        }
        for (s, pose) in &self.mouth_shapes {
            rig.mouth_shapes[s.index()] = pose.clone();
        }
        if let Some(pose) = &self.jaw {
            rig.jaw = pose.clone();
        }
        for (slot, pose) in [&self.blink_left, &self.blink_right].into_iter().enumerate() {
            if let Some(pose) = pose {
                rig.blink[slot] = pose.clone();
            }
        }
    }
}

/// Loads `*.facerig.ron` files as [`FaceRigFile`] assets (registered by `FaceRuntimePlugin`).
#[cfg(feature = "bevy")]
pub type FaceRigFileLoader = crate::io::RonDocumentLoader<FaceRigFile>;

