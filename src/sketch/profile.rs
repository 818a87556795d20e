//! Per-user sketch profiles: for each face region and expression, any number of template strokes
//! drawn the user's own way; saved and loaded as RON (atomically, versioned); and the default
//! profile made by code so a new user can sketch at once.
//!
//! # File format
//! ```text
//! (
//!     format: "bevy_sketch_face/sketch_profile",
//!     version: 1,
//!     profile: (name: "...", templates: [(region: LeftEye, expression: Happy, stroke: (points: [...])), ...]),
//! )
//! ```
//! Loading tells apart a file that is not RON or is damaged ([`ProfileError::Corrupt`]), a RON
//! file of something else ([`ProfileError::Foreign`]), a profile written by a newer version
//! ([`ProfileError::NewerVersion`]), and a profile with an unusable stroke
//! ([`ProfileError::InvalidTemplate`]).
//!
//! # The default profile
//! One canonical stroke per region and expression, drawn left to right in a 100 x 100 box
//! (screen coordinates, y down). Eyes (the stroke stands for the eye and brow line):
//! neutral a level line; happy an arc bowed upward; sad a line whose inner end (towards the
//! nose) is higher; angry a line whose inner end is lower; surprised a circle (eye wide open);
//! afraid a wavy (trembling) line; disgusted an arc bowed downward (squint). The right eye's
//! strokes are the left eye's mirrored. Mouth: neutral a level line; happy a smile (bowed
//! downward on screen); sad a frown (bowed upward); angry a rectangle (bared teeth); surprised a
//! tall circle; afraid a wavy line; disgusted an S-curve (one-sided sneer).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::stroke::{Stroke, StrokeError};
use crate::face::{Expression, FaceRegion};

/// The `format` tag of a profile file.
pub const PROFILE_FORMAT: &str = "bevy_sketch_face/sketch_profile";
/// The profile file version this code writes and reads.
pub const PROFILE_VERSION: u32 = 1;

/// One registered stroke.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TemplateStroke {
    /// Face region it was drawn for.
    pub region: FaceRegion,
    /// Expression it stands for.
    pub expression: Expression,
    /// The stroke as drawn.
    pub stroke: Stroke,
}

/// A user's templates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SketchProfile {
    /// Display name (the user's, or "default").
    pub name: String,
    /// Every template, in registration order.
    pub templates: Vec<TemplateStroke>,
}

/// Why a profile cannot be loaded or saved. Each message says what to do.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    /// Reading or writing failed.
    #[error("cannot access sketch profile {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not RON, truncated or damaged.
    #[error(
        "sketch profile {path} is damaged ({message}): restore a backup or delete it to start from the default profile"
    )]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A RON file, but not a sketch profile.
    #[error(
        "{path} is not a sketch profile (format {found:?}, expected {PROFILE_FORMAT:?}): choose a profile file"
    )]
    Foreign {
        /// The file.
        path: PathBuf,
        /// The format tag found, if any.
        found: Option<String>,
    },
    /// Written by a newer version of this crate.
    #[error(
        "sketch profile {path} has version {found}, newer than the supported {supported}: update bevy_sketch_face to read it"
    )]
    NewerVersion {
        /// The file.
        path: PathBuf,
        /// Version in the file.
        found: u32,
        /// [`PROFILE_VERSION`].
        supported: u32,
    },
    /// A template stroke cannot be analysed.
    #[error(
        "template {index} ({region:?} {expression:?}) of the sketch profile is unusable: {error}; redraw it"
    )]
    InvalidTemplate {
        /// Index in [`SketchProfile::templates`].
        index: usize,
        /// Its region.
        region: FaceRegion,
        /// Its expression.
        expression: Expression,
        /// Why.
        error: StrokeError,
    },
}

#[derive(Serialize, Deserialize)]
struct ProfileFile {
    format: String,
    version: u32,
    profile: SketchProfile,
}

/// Just the header, to tell foreign and newer files apart before the full parse.
#[derive(Deserialize)]
struct ProfileHeader {
    #[serde(default)]
    format: String,
    #[serde(default)]
    version: u32,
}

impl SketchProfile {
    /// An empty profile.
    pub fn new(name: impl Into<String>) -> Self {
        SketchProfile {
            name: name.into(),
            templates: Vec::new(),
        }
    }

    /// Registers a template after checking that it can be analysed.
    pub fn add(
        &mut self,
        region: FaceRegion,
        expression: Expression,
        stroke: Stroke,
    ) -> Result<(), StrokeError> {
        stroke.validate()?;
        self.templates.push(TemplateStroke {
            region,
            expression,
            stroke,
        });
        Ok(())
    }

    /// Removes every template of one region and expression; returns how many.
    pub fn clear(&mut self, region: FaceRegion, expression: Expression) -> usize {
        let before = self.templates.len();
        self.templates
            .retain(|t| !(t.region == region && t.expression == expression));
        before - self.templates.len()
    }

    /// Templates of one region.
    pub fn region_templates(&self, region: FaceRegion) -> impl Iterator<Item = &TemplateStroke> {
        self.templates.iter().filter(move |t| t.region == region)
    }

    /// Number of templates of one region and expression.
    pub fn count(&self, region: FaceRegion, expression: Expression) -> usize {
        self.region_templates(region)
            .filter(|t| t.expression == expression)
            .count()
    }

    /// Checks every template (see [`Stroke::validate`]).
    pub fn validate(&self) -> Result<(), ProfileError> {
        for (index, t) in self.templates.iter().enumerate() {
            t.stroke
                .validate()
                .map_err(|error| ProfileError::InvalidTemplate {
                    index,
                    region: t.region,
                    expression: t.expression,
                    error,
                })?;
        }
        Ok(())
    }

    /// The profile as RON text (with format tag and version).
    pub fn to_ron(&self) -> String {
        let file = ProfileFile {
            format: PROFILE_FORMAT.to_string(),
            version: PROFILE_VERSION,
            profile: self.clone(),
        };
        ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::new().depth_limit(3))
            .expect("a profile always serialises")
    }

    /// Parses RON text written by [`SketchProfile::to_ron`] (`path` is used in errors only).
    pub fn from_ron(text: &str, path: &Path) -> Result<SketchProfile, ProfileError> {
        let corrupt = |message: String| ProfileError::Corrupt {
            path: path.to_path_buf(),
            message,
        };
        let header: ProfileHeader = match ron::from_str(text) {
            Ok(h) => h,
            Err(e) => {
                // Valid RON of another shape is foreign; anything else is damaged.
                return Err(match ron::from_str::<ron::Value>(text) {
                    Ok(_) => ProfileError::Foreign {
                        path: path.to_path_buf(),
                        found: None,
                    },
                    Err(_) => corrupt(e.to_string()),
                });
            }
        };
        if header.format != PROFILE_FORMAT {
            let found = (!header.format.is_empty()).then_some(header.format);
            return Err(ProfileError::Foreign {
                path: path.to_path_buf(),
                found,
            });
        }
        let version = header.version;
        if version > PROFILE_VERSION {
            return Err(ProfileError::NewerVersion {
                path: path.to_path_buf(),
                found: version,
                supported: PROFILE_VERSION,
            });
        }
        if version == 0 {
            return Err(corrupt("missing or zero version".to_string()));
        }
        let file: ProfileFile = ron::from_str(text).map_err(|e| corrupt(e.to_string()))?;
        file.profile.validate()?;
        Ok(file.profile)
    }

    /// Loads a profile file.
    pub fn load(path: &Path) -> Result<SketchProfile, ProfileError> {
        let bytes = std::fs::read(path).map_err(|source| ProfileError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let text = String::from_utf8(bytes).map_err(|_| ProfileError::Corrupt {
            path: path.to_path_buf(),
            message: "not UTF-8 text".to_string(),
        })?;
        SketchProfile::from_ron(&text, path)
    }

    /// Saves atomically: writes a temporary file beside `path`, flushes it, then renames it
    /// over `path`, so a crash never leaves a half-written profile.
    pub fn save(&self, path: &Path) -> Result<(), ProfileError> {
        crate::io::write_atomic(path, self.to_ron().as_bytes())
            .map_err(|source| ProfileError::Io { path: path.to_path_buf(), source })
    }

    /// The default profile (module doc): one canonical stroke per region and expression.
    pub fn default_profile() -> SketchProfile {
        let mut profile = SketchProfile::new("default");
        for region in FaceRegion::ALL {
            for expression in Expression::ALL {
                profile.templates.push(TemplateStroke {
                    region,
                    expression,
                    stroke: canonical_stroke(region, expression),
                });
            }
        }
        profile
    }
}

/// Points of a canonical stroke.
const CANONICAL_POINTS: usize = 121;

/// The default profile's stroke for a region and expression (module doc), in a 100 x 100 box.
pub fn canonical_stroke(region: FaceRegion, expression: Expression) -> Stroke {
    use Expression as E;
    use std::f32::consts::{PI, TAU};
    let eye = |s: f32| -> (f32, f32) {
        match expression {
            E::Neutral => (100.0 * s, 50.0),
            E::Happy => (100.0 * s, 65.0 - 35.0 * (PI * s).sin()),
            // Left eye: its inner end is on the viewer's left (the character faces the viewer).
            E::Sad => (100.0 * s, 30.0 + 40.0 * s),
            E::Angry => (100.0 * s, 70.0 - 40.0 * s),
            E::Surprised => (50.0 - 35.0 * (TAU * s).cos(), 50.0 - 35.0 * (TAU * s).sin()),
            E::Afraid => (100.0 * s, 50.0 + 6.0 * (4.0 * TAU * s).sin()),
            E::Disgusted => (100.0 * s, 35.0 + 35.0 * (PI * s).sin()),
        }
    };
    let mouth = |s: f32| -> (f32, f32) {
        match expression {
            E::Neutral => (100.0 * s, 50.0),
            E::Happy => (100.0 * s, 35.0 + 35.0 * (PI * s).sin()),
            E::Sad => (100.0 * s, 65.0 - 35.0 * (PI * s).sin()),
            E::Angry => rectangle(s),
            E::Surprised => (50.0 - 25.0 * (TAU * s).cos(), 50.0 - 40.0 * (TAU * s).sin()),
            E::Afraid => (100.0 * s, 50.0 + 6.0 * (4.0 * TAU * s).sin()),
            E::Disgusted => (100.0 * s, 50.0 - 20.0 * (TAU * s).sin()),
        }
    };
    let points = (0..CANONICAL_POINTS).map(|i| {
        let s = i as f32 / (CANONICAL_POINTS - 1) as f32;
        match region {
            FaceRegion::LeftEye => eye(s),
            // Mirrored, and drawn from the mirrored start so it still runs left to right.
            FaceRegion::RightEye => {
                let (x, y) = eye(1.0 - s);
                (100.0 - x, y)
            }
            FaceRegion::Mouth => mouth(s),
        }
    });
    Stroke::from_xy(points)
}

/// A 80 x 30 rectangle traced from its top-left corner, at arc-length fraction `s`.
fn rectangle(s: f32) -> (f32, f32) {
    let (w, h) = (80.0, 30.0);
    let d = s * 2.0 * (w + h);
    let (x0, y0) = (10.0, 35.0);
    if d <= w {
        (x0 + d, y0)
    } else if d <= w + h {
        (x0 + w, y0 + d - w)
    } else if d <= 2.0 * w + h {
        (x0 + w - (d - w - h), y0 + h)
    } else {
        (x0, y0 + h - (d - 2.0 * w - h))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sketch_profile_test_{name}_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn save_and_load_round_trip() {
        let dir = temp_dir("round_trip");
        let path = dir.join("me.sketch.ron");
        let mut profile = SketchProfile::default_profile();
        profile.name = "me".into();
        profile
            .add(
                FaceRegion::Mouth,
                Expression::Happy,
                Stroke::from_xy([(0.0, 0.0), (5.0, 3.0), (9.0, 0.0)]),
            )
            .unwrap();
        profile.save(&path).unwrap();
        let back = SketchProfile::load(&path).unwrap();
        assert_eq!(back, profile);
        assert_eq!(back.count(FaceRegion::Mouth, Expression::Happy), 2);
        assert!(
            !dir.join(".me.sketch.ron.tmp").exists(),
            "the temporary file is renamed away"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn bad_files_get_typed_errors() {
        let p = Path::new("x.ron");
        assert!(matches!(
            SketchProfile::from_ron("(format: \"bevy_sketch", p),
            Err(ProfileError::Corrupt { .. })
        ));
        assert!(matches!(
            SketchProfile::from_ron("not ron at all {{", p),
            Err(ProfileError::Corrupt { .. })
        ));
        assert!(matches!(
            SketchProfile::from_ron("(format: \"other/thing\", version: 1)", p),
            Err(ProfileError::Foreign { found: Some(_), .. })
        ));
        assert!(matches!(
            SketchProfile::from_ron("[1, 2, 3]", p),
            Err(ProfileError::Foreign { found: None, .. })
        ));
        let newer = SketchProfile::default_profile()
            .to_ron()
            .replace("version: 1", "version: 7");
        assert!(matches!(
            SketchProfile::from_ron(&newer, p),
            Err(ProfileError::NewerVersion {
                found: 7,
                supported: 1,
                ..
            })
        ));
        let mut broken = SketchProfile::new("broken");
        broken.templates.push(TemplateStroke {
            region: FaceRegion::Mouth,
            expression: Expression::Sad,
            stroke: Stroke::from_xy([(1.0, 1.0)]),
        });
        assert!(matches!(
            SketchProfile::from_ron(&broken.to_ron(), p),
            Err(ProfileError::InvalidTemplate {
                index: 0,
                error: StrokeError::SinglePoint,
                ..
            })
        ));
        assert!(matches!(
            SketchProfile::load(Path::new("/nonexistent/p.ron")),
            Err(ProfileError::Io { .. })
        ));
        let mut profile = SketchProfile::new("x");
        assert!(
            profile
                .add(FaceRegion::Mouth, Expression::Sad, Stroke::default())
                .is_err()
        );
    }

    #[test]
    fn default_profile_covers_every_region_and_expression() {
        let profile = SketchProfile::default_profile();
        for region in FaceRegion::ALL {
            for expression in Expression::ALL {
                assert_eq!(profile.count(region, expression), 1);
            }
        }
        profile.validate().unwrap();
    }
}
