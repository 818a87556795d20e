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
//! For a user who registered nothing (issue 21): several templates per region and expression,
//! the ways people draw each one ([`default_variants`]), each stored in both drawing directions
//! (the shape, not the hand's direction, carries the meaning: a slant's *slope* tells sad from
//! angry, and that is kept, since matching keeps orientation). Closed shapes read the same from
//! any start point because the matcher compares two closed strokes at every cyclic start shift
//! ([`super::matcher::ClosedMatch`]). All are drawn in a 100 x 100 box (screen coordinates,
//! y down); the first variant of each is the canonical stroke ([`canonical_stroke`]).
//!
//! Eyes (the stroke stands for the eye and brow line; the left eye's inner end, towards the nose,
//! is on the viewer's left; the right eye's strokes are the left eye's mirrored):
//! - neutral: a level line;
//! - happy: an arc bowed upward (height 35), a shallow one (22), a deep one (50), a caret `^`;
//! - sad: a line whose inner end is higher (rise 40), a steeper one (60), one curving up at its
//!   inner end;
//! - angry: the same three with the inner end lower;
//! - surprised: a circle (eye wide open), an oval taller than wide, one wider than tall;
//! - afraid: a wavy (trembling) line of 4 waves, one of 3 deeper waves, one of 5 shallow ones, a
//!   zigzag;
//! - disgusted: an arc bowed downward (squint; height 35), a shallow one (22), a deep one (50).
//!
//! Mouth:
//! - neutral: a level line;
//! - happy: a smile (bowed downward on screen; height 35), a shallow one (22), a deep one (50);
//! - sad: a frown (bowed upward), shallow and deep as the smile;
//! - angry: a rectangle (bared teeth, 80 x 30), a taller one (80 x 45);
//! - surprised: a tall oval (50 x 80), a circle (60 x 60);
//! - afraid: the eyes' wavy lines and zigzag;
//! - disgusted: an S-curve (one-sided sneer) and its mirror image (the sneer on the other side).
//!
//! [`SketchProfile::stroke_intensity`] (on by default, also for files written before it existed)
//! scales each expression's weight by how far the stroke goes toward it ([`super::intensity`]).
//!
//! # Learning from corrections
//! [`SketchProfile::add_correction`] adds a stroke the user corrected as a template of the
//! expression they meant (the first of its region and expression if there was none) and returns
//! an [`AddedTemplate`]; [`SketchProfile::remove_correction`] takes it out again (undo).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::stroke::{Stroke, StrokeError};
use crate::io::RonDocument;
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
    /// Whether a closed stroke matches it from any start point (the default profile's templates,
    /// made by code for anyone) or only from where it starts (false: a user's own stroke, who
    /// starts the same way each time; see [`super::matcher::StrokeDescriptor::keeping_start`]). Files
    /// written before this field hold users' strokes and load with it false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub any_start: bool,
}

/// A user's templates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SketchProfile {
    /// Display name (the user's, or "default").
    pub name: String,
    /// Every template, in registration order.
    pub templates: Vec<TemplateStroke>,
    /// Scale each expression's weight by the stroke's intensity ([`stroke_intensity`](super::stroke_intensity)): a
    /// shallow smile gives a little happiness. True unless a profile turns it off; files written
    /// before the setting existed load with it on.
    #[serde(default = "stroke_intensity_default")]
    pub stroke_intensity: bool,
}

fn stroke_intensity_default() -> bool {
    true
}

impl Default for SketchProfile {
    fn default() -> Self {
        SketchProfile::new("")
    }
}

/// What [`SketchProfile::add_correction`] added: what [`SketchProfile::remove_correction`] needs
/// to undo it.
#[derive(Clone, Debug, PartialEq)]
pub struct AddedTemplate {
    /// Where it was added in [`SketchProfile::templates`].
    pub index: usize,
    /// The template added.
    pub template: TemplateStroke,
}

/// Why a profile cannot be loaded or saved. Each message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ProfileError {
    /// The profile could not be written as RON (not expected: it is plain data).
    #[error("the sketch profile could not be written as RON: {0}")]
    Serialize(String),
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
        /// `PROFILE_VERSION`.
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

/// Sketch profiles are RON documents (see [`RonDocument`]), with a format tag and a version.
impl RonDocument for SketchProfile {
    type Error = ProfileError;
    const EXTENSION: &'static str = "sketch.ron";

    /// Parses RON text written by [`RonDocument::to_ron`] (`path` is used in errors only).
    fn from_ron(text: &str, path: &Path) -> Result<SketchProfile, ProfileError> {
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

    /// Loads a profile file (text that is not UTF-8 is [`ProfileError::Corrupt`]).
    fn load(path: impl AsRef<Path>) -> Result<SketchProfile, ProfileError> {
        let path = path.as_ref();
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

    /// The profile as RON text (with format tag and version).
    fn to_ron(&self) -> Result<String, ProfileError> {
        let file = ProfileFile {
            format: PROFILE_FORMAT.to_string(),
            version: PROFILE_VERSION,
            profile: self.clone(),
        };
        ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::new().depth_limit(3))
            .map_err(|e| ProfileError::Serialize(e.to_string()))
    }

    fn io_error(path: &Path, source: std::io::Error) -> ProfileError {
        ProfileError::Io { path: path.to_path_buf(), source }
    }
}

impl SketchProfile {
    /// An empty profile.
    pub fn new(name: impl Into<String>) -> Self {
        SketchProfile {
            name: name.into(),
            templates: Vec::new(),
            stroke_intensity: true,
        }
    }

    /// Learns from a correction: `stroke` was meant as `expression` in `region`, so it becomes one
    /// of its templates (the first one if the region and expression had none). Returns what undo
    /// needs ([`SketchProfile::remove_correction`]). A recognizer built from the profile before the
    /// call does not see the new template: build it again ([`super::SketchRecognizer::new`]).
    pub fn add_correction(
        &mut self,
        region: FaceRegion,
        expression: Expression,
        stroke: Stroke,
    ) -> Result<AddedTemplate, StrokeError> {
        stroke.validate()?;
        let template = TemplateStroke {
            region,
            expression,
            stroke,
            any_start: false,
        };
        self.templates.push(template.clone());
        Ok(AddedTemplate {
            index: self.templates.len() - 1,
            template,
        })
    }

    /// Undoes [`SketchProfile::add_correction`]: removes the template it added and returns it.
    /// Found at its index, else (when other templates were added or removed since) the last
    /// template equal to it; None when it is gone already.
    pub fn remove_correction(&mut self, added: &AddedTemplate) -> Option<TemplateStroke> {
        let index = if self.templates.get(added.index) == Some(&added.template) {
            added.index
        } else {
            self.templates.iter().rposition(|t| *t == added.template)?
        };
        Some(self.templates.remove(index))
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
            any_start: false,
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

    /// The default profile (module doc): every [`default_variants`] stroke of each region and
    /// expression, drawn both ways.
    pub fn default_profile() -> SketchProfile {
        let mut profile = SketchProfile::new("default");
        for region in FaceRegion::ALL {
            for expression in Expression::ALL {
                for variant in default_variants(region, expression) {
                    let reversed = variant.stroke.reversed();
                    for stroke in [variant.stroke, reversed] {
                        profile.templates.push(TemplateStroke {
                            region,
                            expression,
                            stroke,
                            any_start: true,
                        });
                    }
                }
            }
        }
        profile
    }
}

/// One way of drawing an expression in the default profile.
#[derive(Clone, Debug, PartialEq)]
pub struct DefaultVariant {
    /// What it is ("arc", "shallow arc", ...).
    pub name: &'static str,
    /// The stroke, in a 100 x 100 box, drawn left to right (closed shapes from their left).
    pub stroke: Stroke,
}

/// Points of a canonical stroke.
const CANONICAL_POINTS: usize = 121;

/// The default profile's canonical stroke for a region and expression (module doc), in a
/// 100 x 100 box: the first of its [`default_variants`].
pub fn canonical_stroke(region: FaceRegion, expression: Expression) -> Stroke {
    default_variants(region, expression)
        .into_iter()
        .next()
        .expect("every expression has a default variant")
        .stroke
}

/// A shape as a function of the arc-length-like parameter `s` in `[0, 1]`.
type Shape = Box<dyn Fn(f32) -> (f32, f32)>;

/// The ways of drawing an expression in a region (module doc), canonical first.
pub fn default_variants(region: FaceRegion, expression: Expression) -> Vec<DefaultVariant> {
    use Expression as E;
    use std::f32::consts::{PI, TAU};
    let arc = |base: f32, height: f32| -> Shape { Box::new(move |s| (100.0 * s, base + height * (PI * s).sin())) };
    let line = |y0: f32, y1: f32| -> Shape { Box::new(move |s| (100.0 * s, y0 + (y1 - y0) * s)) };
    // From y0 at the inner (left) end to y1, bending near the inner end.
    let bent = |y0: f32, y1: f32| -> Shape { Box::new(move |s| (100.0 * s, y1 + (y0 - y1) * (1.0 - s).powi(2))) };
    // Ellipse centred in the box, started at its left, going up first (clockwise on screen).
    let oval = |rx: f32, ry: f32| -> Shape {
        Box::new(move |s| (50.0 - rx * (TAU * s).cos(), 50.0 - ry * (TAU * s).sin()))
    };
    let wave = |waves: f32, amplitude: f32| -> Shape {
        Box::new(move |s| (100.0 * s, 50.0 + amplitude * (waves * TAU * s).sin()))
    };
    let zigzag = |teeth: f32, amplitude: f32| -> Shape {
        Box::new(move |s| {
            // A triangle wave: up and down `teeth` times.
            let phase = (teeth * s).fract();
            let tri = if phase < 0.5 { 4.0 * phase - 1.0 } else { 3.0 - 4.0 * phase };
            (100.0 * s, 50.0 + amplitude * tri)
        })
    };
    let caret = |height: f32| -> Shape {
        Box::new(move |s| (100.0 * s, 65.0 - height * (1.0 - (2.0 * s - 1.0).abs())))
    };
    let rect = |w: f32, h: f32| -> Shape { Box::new(move |s| rectangle(s, w, h)) };
    let sneer = |sign: f32| -> Shape { Box::new(move |s| (100.0 * s, 50.0 - sign * 20.0 * (TAU * s).sin())) };
    let afraid = || -> Vec<(&'static str, Shape)> {
        vec![
            ("wavy line", wave(4.0, 6.0)),
            ("deeper wavy line", wave(3.0, 8.0)),
            ("shallow wavy line", wave(5.0, 5.0)),
            ("zigzag", zigzag(4.0, 6.0)),
        ]
    };
    let shapes: Vec<(&'static str, Shape)> = match (region, expression) {
        (_, E::Neutral) => vec![("level line", line(50.0, 50.0))],
        (FaceRegion::Mouth, E::Happy) => vec![
            ("smile", arc(35.0, 35.0)),
            ("shallow smile", arc(40.0, 22.0)),
            ("deep smile", arc(25.0, 50.0)),
        ],
        (FaceRegion::Mouth, E::Sad) => vec![
            ("frown", arc(65.0, -35.0)),
            ("shallow frown", arc(60.0, -22.0)),
            ("deep frown", arc(75.0, -50.0)),
        ],
        (FaceRegion::Mouth, E::Angry) => vec![
            ("rectangle (bared teeth)", rect(80.0, 30.0)),
            ("taller rectangle", rect(80.0, 45.0)),
        ],
        (FaceRegion::Mouth, E::Surprised) => vec![("tall oval", oval(25.0, 40.0)), ("circle", oval(30.0, 30.0))],
        (FaceRegion::Mouth, E::Afraid) => afraid(),
        (FaceRegion::Mouth, E::Disgusted) => vec![("S-curve (sneer)", sneer(1.0)), ("mirrored S-curve", sneer(-1.0))],
        (_, E::Happy) => vec![
            ("arc bowed upward", arc(65.0, -35.0)),
            ("shallow arc", arc(60.0, -22.0)),
            ("deep arc", arc(75.0, -50.0)),
            ("caret", caret(35.0)),
        ],
        // Left eye: the inner end is on the viewer's left (the character faces the viewer).
        (_, E::Sad) => vec![
            ("slant, inner end higher", line(30.0, 70.0)),
            ("steeper slant", line(20.0, 80.0)),
            ("slant bending up at the inner end", bent(30.0, 70.0)),
        ],
        (_, E::Angry) => vec![
            ("slant, inner end lower", line(70.0, 30.0)),
            ("steeper slant", line(80.0, 20.0)),
            ("slant bending down at the inner end", bent(70.0, 30.0)),
        ],
        (_, E::Surprised) => vec![
            ("circle (eye wide open)", oval(35.0, 35.0)),
            ("tall oval", oval(28.0, 40.0)),
            ("wide oval", oval(40.0, 28.0)),
        ],
        (_, E::Afraid) => afraid(),
        (_, E::Disgusted) => vec![
            ("arc bowed downward (squint)", arc(35.0, 35.0)),
            ("shallow arc", arc(40.0, 22.0)),
            ("deep arc", arc(25.0, 50.0)),
        ],
    };
    shapes
        .into_iter()
        .map(|(name, f)| {
            let points = (0..CANONICAL_POINTS).map(|i| {
                let s = i as f32 / (CANONICAL_POINTS - 1) as f32;
                match region {
                    // Mirrored, and drawn from the mirrored start so it still runs left to right.
                    FaceRegion::RightEye => {
                        let (x, y) = f(1.0 - s);
                        (100.0 - x, y)
                    }
                    _ => f(s),
                }
            });
            DefaultVariant {
                name,
                stroke: Stroke::from_xy(points),
            }
        })
        .collect()
}

/// A `w` x `h` rectangle centred in the 100 x 100 box, traced from its top-left corner
/// clockwise on screen, at arc-length fraction `s`.
fn rectangle(s: f32, w: f32, h: f32) -> (f32, f32) {
    let d = s * 2.0 * (w + h);
    let (x0, y0) = (50.0 - w / 2.0, 50.0 - h / 2.0);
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
        let defaults = 2 * default_variants(FaceRegion::Mouth, Expression::Happy).len();
        assert_eq!(back.count(FaceRegion::Mouth, Expression::Happy), defaults + 1);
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
            .to_ron().unwrap()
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
            any_start: false,
        });
        assert!(matches!(
            SketchProfile::from_ron(&broken.to_ron().unwrap(), p),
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
                let variants = default_variants(region, expression);
                assert_eq!(profile.count(region, expression), 2 * variants.len());
                if expression != Expression::Neutral {
                    assert!(variants.len() >= 2, "{region:?} {expression:?}: several ways to draw it");
                }
            }
        }
        profile.validate().unwrap();
        assert!(profile.stroke_intensity);
    }

    #[test]
    fn old_profile_files_load_with_stroke_intensity_on() {
        let mut profile = SketchProfile::new("old");
        profile.add(FaceRegion::Mouth, Expression::Happy, canonical_stroke(FaceRegion::Mouth, Expression::Happy)).unwrap();
        let text = profile.to_ron().unwrap();
        let old = text.replace("stroke_intensity: true,", "");
        assert_ne!(old, text, "the field is written");
        assert!(SketchProfile::from_ron(&old, Path::new("old.ron")).unwrap().stroke_intensity);
        profile.stroke_intensity = false;
        let back = SketchProfile::from_ron(&profile.to_ron().unwrap(), Path::new("off.ron")).unwrap();
        assert!(!back.stroke_intensity);
    }

    #[test]
    fn a_correction_is_added_and_undone() {
        let mut profile = SketchProfile::new("me");
        let stroke = Stroke::from_xy([(0.0, 0.0), (5.0, 3.0), (9.0, 0.0)]);
        let added = profile.add_correction(FaceRegion::LeftEye, Expression::Afraid, stroke.clone()).unwrap();
        assert_eq!(profile.count(FaceRegion::LeftEye, Expression::Afraid), 1, "the entry is created");
        profile.add(FaceRegion::Mouth, Expression::Sad, stroke.clone()).unwrap();
        // Another template added before it (the index moved): still found.
        profile.templates.insert(0, profile.templates[1].clone());
        let removed = profile.remove_correction(&added).unwrap();
        assert_eq!(removed, added.template);
        assert_eq!(profile.count(FaceRegion::LeftEye, Expression::Afraid), 0);
        assert_eq!(profile.count(FaceRegion::Mouth, Expression::Sad), 2);
        assert_eq!(profile.remove_correction(&added), None, "undoing twice removes nothing more");
        assert!(profile.add_correction(FaceRegion::Mouth, Expression::Sad, Stroke::default()).is_err());
    }
}
