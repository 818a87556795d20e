//! The cutscene document: what a `*.cutscene.ron` file holds and the studio edits. Plain data,
//! versioned, validated on reading with typed errors.
//!
//! ```ron
//! (
//!     version: 3,
//!     name: "hello",
//!     // Paths are relative to the cutscene file's folder (or absolute).
//!     character: "../characters/kiko.glb",
//!     audio: Some("../audio/kiko_hello.wav"),
//!     frame_rate: 30.0,
//!     lip_sync: Analyze(calibration: None, cache: None),
//!     blinks: (enabled: true, seed: 7),
//!     // The line's script and its language (a BCP-47 tag, version 3; older files are English).
//!     transcript: Some("Hello! I'm Kiko."),
//!     language: Some("en"),
//!     // Where the eyes look (version 2; a version 1 file has no gaze lane).
//!     gaze: (seed: 3, keys: [(time: 0.0, look: Idle), (time: 1.0, look: Camera)]),
//!     keys: [
//!         (time: 0.0),
//!         (
//!             time: 1.2,
//!             left_eye: (weights: { Happy: 1.0 }),
//!             right_eye: (weights: { Happy: 1.0 }),
//!             mouth: (weights: { Happy: 0.8 }, interpolation: Paper),
//!         ),
//!     ],
//! )
//! ```
//!
//! Each key holds, per region, the expression weights (the paper's `a_i`; a missing expression is
//! 0, no weights at all is neutral), the interpolation *into* that key (default: learned), and the
//! stroke it was sketched with (kept so a tool can show and re-recognize it). Keys are sorted by
//! time when read, so a hand-edited file may list them in any order; two keys at the same time,
//! a time that is not a number or a key outside the timeline is an error.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::face::{Expression, FacePose, FaceRegion};
use crate::io::RonDocument;
use crate::lipsync::{Language, LanguageError};
use crate::sketch::Stroke;
use crate::timeline::interpolate::Interpolation;

/// The cutscene file version this build writes. It reads this one and every older one
/// (version 1 has no gaze lane: such files load with an empty [`GazeLane`]; versions 1 and 2
/// have no `language`: their lines are English).
pub const CUTSCENE_VERSION: u32 = 3;

/// The oldest cutscene file version this build reads.
pub const OLDEST_CUTSCENE_VERSION: u32 = 1;

/// Frame rate used for baking when a file gives none.
pub const DEFAULT_FRAME_RATE: f32 = 30.0;

/// Longest timeline accepted (24 hours): a duration is a number in a file and sizes bakes.
pub const MAX_DURATION_SECONDS: f64 = 86_400.0;

/// One face region of a key.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionKey {
    /// Expression weights, `0..1` each; missing expressions are 0 (all missing: neutral).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub weights: BTreeMap<Expression, f32>,
    /// How the region moves from the previous key into this one.
    #[serde(default)]
    pub interpolation: Interpolation,
    /// The stroke this region was sketched with, if it was sketched.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stroke: Option<Stroke>,
}

impl RegionKey {
    /// The weights as a dense row, indexed by [`Expression::index`].
    pub fn row(&self) -> [f32; Expression::COUNT] {
        let mut row = [0.0; Expression::COUNT];
        for (e, w) in &self.weights {
            row[e.index()] = *w;
        }
        row
    }

    /// Sets the weights from a dense row (zeros are left out of the file).
    pub fn set_row(&mut self, row: &[f32; Expression::COUNT]) {
        self.weights = Expression::ALL.into_iter().filter(|e| row[e.index()] != 0.0).map(|e| (e, row[e.index()])).collect();
    }

    /// The region showing exactly one expression.
    pub fn showing(expression: Expression) -> RegionKey {
        RegionKey { weights: BTreeMap::from([(expression, 1.0)]), ..RegionKey::default() }
    }

    /// The expression with the largest weight (neutral when none).
    pub fn dominant(&self) -> Expression {
        let mut best = (Expression::Neutral, 0.0);
        for (e, w) in &self.weights {
            if *e != Expression::Neutral && *w > best.1 {
                best = (*e, *w);
            }
        }
        best.0
    }
}

/// A key expression at a time on the timeline.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CutsceneKey {
    /// Seconds from the start of the timeline.
    pub time: f64,
    /// The character's left eye.
    #[serde(default)]
    pub left_eye: RegionKey,
    /// The character's right eye.
    #[serde(default)]
    pub right_eye: RegionKey,
    /// The mouth.
    #[serde(default)]
    pub mouth: RegionKey,
}

impl CutsceneKey {
    /// A key at `time` showing `pose`'s expression weights (learned interpolation, no strokes).
    pub fn from_pose(time: f64, pose: &FacePose) -> CutsceneKey {
        let mut key = CutsceneKey { time, ..CutsceneKey::default() };
        for region in FaceRegion::ALL {
            key.region_mut(region).set_row(&pose.expressions[region.index()]);
        }
        key
    }

    /// One region.
    pub fn region(&self, region: FaceRegion) -> &RegionKey {
        match region {
            FaceRegion::LeftEye => &self.left_eye,
            FaceRegion::RightEye => &self.right_eye,
            FaceRegion::Mouth => &self.mouth,
        }
    }

    /// One region, to edit.
    pub fn region_mut(&mut self, region: FaceRegion) -> &mut RegionKey {
        match region {
            FaceRegion::LeftEye => &mut self.left_eye,
            FaceRegion::RightEye => &mut self.right_eye,
            FaceRegion::Mouth => &mut self.mouth,
        }
    }

    /// The key's expression weights as a pose (no speech, no blinks).
    pub fn pose(&self) -> FacePose {
        let mut pose = FacePose::NEUTRAL;
        for region in FaceRegion::ALL {
            pose.expressions[region.index()] = self.region(region).row();
        }
        pose
    }
}

/// Where the mouth's speech comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LipSyncSource {
    /// No speech: the mouth shows the keys alone.
    None,
    /// Analyse the audio with the built-in model, optionally adapted to the speaker.
    Analyze {
        /// A speaker calibration (`*.calibration.ron`) to apply to the model.
        #[serde(default)]
        calibration: Option<String>,
        /// A cache of the analysis (a mouth curve file): used while the audio's content hash
        /// matches the one stored in it, rewritten by tools (`sketch-face bake`, the studio)
        /// when it does not.
        #[serde(default)]
        cache: Option<String>,
    },
    /// A cue file made elsewhere (Rhubarb's TSV, JSON or XML): each cue's shape shown fully.
    Cues {
        /// The cue file.
        file: String,
    },
}

impl Default for LipSyncSource {
    fn default() -> Self {
        LipSyncSource::Analyze { calibration: None, cache: None }
    }
}

/// The blink layer of a cutscene.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Blinks {
    /// Whether the eyes blink (at the rhythm learned from capture).
    pub enabled: bool,
    /// The same seed gives the same blinks.
    #[serde(default)]
    pub seed: u64,
}

impl Default for Blinks {
    fn default() -> Self {
        Blinks { enabled: true, seed: 0 }
    }
}

/// What the eyes look at from a gaze key on. Directions and points are in the character's head
/// frame (+Z straight ahead, +Y up, +X the character's left, metres from the point between the
/// eyes), as [`LookAtGaze`](crate::gaze::LookAtGaze) has it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Look {
    /// The game's own gaze takes the eyes back (its `AutoGaze` and `LookAt`, or none). In bakes
    /// and previews, which have no game, the eyes wander as with [`Look::Idle`].
    Free,
    /// The eyes wander, with the fixations and saccades learned from capture (talking while
    /// the line is spoken, listening in its pauses); the lane's seed fixes the wander.
    Idle,
    /// A direction: `yaw` degrees toward the character's right, `pitch` degrees down.
    Direction {
        /// Degrees toward the character's right (negative: its left).
        yaw: f32,
        /// Degrees down (negative: up).
        pitch: f32,
    },
    /// A point in the head frame, metres: near points make the eyes converge.
    Point([f32; 3]),
    /// The camera the scene is seen through (in a game: the active camera, followed live; in
    /// bakes and previews: [`GazeLane::camera`]).
    Camera,
    /// An entity by its `Name` (in a game: followed live; in bakes and previews: its place in
    /// [`GazeLane::places`], or the camera when it has none).
    Entity(String),
}

impl Look {
    /// Whether a game follows this target live (the camera and named entities move).
    pub fn is_live(&self) -> bool {
        matches!(self, Look::Camera | Look::Entity(_))
    }

    /// A short label (timeline, menus).
    pub fn label(&self) -> String {
        match self {
            Look::Free => "free".into(),
            Look::Idle => "idle".into(),
            Look::Direction { yaw, pitch } => format!("{yaw:.0}°, {pitch:.0}°"),
            Look::Point(p) => format!("point {:.2}, {:.2}, {:.2}", p[0], p[1], p[2]),
            Look::Camera => "camera".into(),
            Look::Entity(name) => format!("\"{name}\""),
        }
    }
}

/// A gaze key: from `time` on, the eyes look at `look` (they saccade to it, then hold it with
/// the learned fixation drift and, on a face, scanning).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeKey {
    /// Seconds from the start of the timeline.
    pub time: f64,
    /// What the eyes look at.
    pub look: Look,
}

fn default_camera() -> [f32; 3] {
    [0.0, 0.0, 1.5]
}

/// The gaze lane of a cutscene: keys saying where the eyes look. Before the first key (and
/// with no keys) the cutscene leaves the eyes to the game, as version 1 files did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GazeLane {
    /// The same seed gives the same eye motion.
    #[serde(default)]
    pub seed: u64,
    /// Where the camera is in bakes and previews (head frame, metres; default 1.5 m ahead).
    #[serde(default = "default_camera")]
    pub camera: [f32; 3],
    /// Where named entities stand in bakes and previews (head frame, metres).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub places: BTreeMap<String, [f32; 3]>,
    /// The keys, sorted by time.
    #[serde(default)]
    pub keys: Vec<GazeKey>,
}

impl Default for GazeLane {
    fn default() -> Self {
        GazeLane { seed: 0, camera: default_camera(), places: BTreeMap::new(), keys: Vec::new() }
    }
}

impl GazeLane {
    /// Whether the lane has no keys (the eyes stay the game's).
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// The key in effect at `t`: the last one at or before it.
    pub fn key_at(&self, t: f64) -> Option<&GazeKey> {
        let next = self.keys.partition_point(|k| k.time <= t);
        next.checked_sub(1).map(|i| &self.keys[i])
    }

    /// Adds a key, or replaces the one at the same time; keeps the keys sorted. Returns its index.
    pub fn insert_key(&mut self, key: GazeKey) -> usize {
        insert_timed(&mut self.keys, key)
    }

    /// Where `look` points in bakes and previews (head frame), or `None` for the wander.
    pub fn stand_in_point(&self, look: &Look) -> Option<[f32; 3]> {
        match look {
            Look::Free | Look::Idle => None,
            Look::Direction { yaw, pitch } => {
                let d = crate::gaze::look_at::dir_from_yaw_pitch([yaw / crate::gaze::DEG, pitch / crate::gaze::DEG]);
                // far enough that the eyes look parallel
                Some([d[0] * 10.0, d[1] * 10.0, d[2] * 10.0])
            }
            Look::Point(p) => Some(*p),
            Look::Camera => Some(self.camera),
            Look::Entity(name) => Some(self.places.get(name).copied().unwrap_or(self.camera)),
        }
    }
}

fn default_frame_rate() -> f32 {
    DEFAULT_FRAME_RATE
}

fn default_speech_strength() -> f32 {
    1.0
}

/// A face animation: key expressions on a timeline as long as a voice line, with lip-sync and
/// blinks on top. See the module docs for the file form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cutscene {
    /// File version, [`CUTSCENE_VERSION`].
    pub version: u32,
    /// Display name.
    #[serde(default)]
    pub name: String,
    /// The character (a glTF file), relative to the cutscene's folder.
    pub character: String,
    /// A rig file (`*.facerig.ron`) for the character, when its names need one.
    #[serde(default)]
    pub rig: Option<String>,
    /// The voice line (a WAV file); its length is the timeline's.
    #[serde(default)]
    pub audio: Option<String>,
    /// The timeline's length when there is no audio (ignored when there is: the audio decides).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Frames per second of baked animations.
    #[serde(default = "default_frame_rate")]
    pub frame_rate: f32,
    /// How far speech takes over the mouth while the line is spoken (`0..1`).
    #[serde(default = "default_speech_strength")]
    pub speech_strength: f32,
    /// Where the mouth's speech comes from.
    #[serde(default)]
    pub lip_sync: LipSyncSource,
    /// The blink layer.
    #[serde(default)]
    pub blinks: Blinks,
    /// The gaze lane (version 2 on; empty in older files).
    #[serde(default, skip_serializing_if = "GazeLane::is_empty")]
    pub gaze: GazeLane,
    /// A transition library (`*.transitions.ron`) for the data-driven interpolations; the
    /// bundled one when absent.
    #[serde(default)]
    pub transitions: Option<String>,
    /// The line's text, as the script has it: aligned to the audio when the lip-sync is
    /// analysed, so every P, B and M of the words closes the lips (see [`AlignmentReport`](crate::lipsync::AlignmentReport)).
    #[serde(default)]
    pub transcript: Option<String>,
    /// The line's language, a BCP-47 tag (`"en"`, `"en-GB"`; version 3 on): the script is read
    /// and aligned in it. `None` (every older file): English. A tag this build does not support
    /// is an error on reading ([`CutsceneError::Language`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub language: Option<String>,
    /// The keys, sorted by time.
    #[serde(default)]
    pub keys: Vec<CutsceneKey>,
}

/// Keys placed on the timeline at a time (expression keys, gaze keys).
trait Timed {
    fn time(&self) -> f64;
}

impl Timed for CutsceneKey {
    fn time(&self) -> f64 {
        self.time
    }
}

impl Timed for GazeKey {
    fn time(&self) -> f64 {
        self.time
    }
}

/// Adds `key` to sorted `keys`, or replaces the one at the same time. Returns its index.
fn insert_timed<K: Timed>(keys: &mut Vec<K>, key: K) -> usize {
    match keys.binary_search_by(|k| k.time().total_cmp(&key.time())) {
        Ok(i) => {
            keys[i] = key;
            i
        }
        Err(i) => {
            keys.insert(i, key);
            i
        }
    }
}

/// Checks that every time is finite (the index is as written), sorts, and refuses two keys at
/// one time.
fn sort_timed<K: Timed>(keys: &mut [K]) -> Result<(), CutsceneError> {
    if let Some((index, key)) = keys.iter().enumerate().find(|(_, k)| !k.time().is_finite()) {
        return Err(CutsceneError::BadTime { index, time: key.time() });
    }
    keys.sort_by(|a, b| a.time().total_cmp(&b.time()));
    match keys.windows(2).find(|pair| pair[0].time() == pair[1].time()) {
        Some(pair) => Err(CutsceneError::DuplicateTime { time: pair[0].time() }),
        None => Ok(()),
    }
}

/// What is wrong with a cutscene. Each message says what to do.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CutsceneError {
    /// The cutscene could not be written as RON (not expected: every field is plain data).
    #[error("the cutscene could not be written as RON: {0}")]
    Serialize(String),
    /// The file (or one it names) cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid RON for a cutscene: a damaged file, an unknown expression or field.
    #[error("{path}:{line}:{column}: not a valid cutscene: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the parser said.
        message: String,
    },
    /// Written by another version of the format.
    #[error("cutscene version {found} is not supported (this build reads versions {OLDEST_CUTSCENE_VERSION} to {CUTSCENE_VERSION}); upgrade bevy_sketch_face")]
    Version {
        /// Version in the file.
        found: u32,
    },
    /// A key time that is not a finite number.
    #[error("key {index}: time {time} is not a number of seconds; give a finite time")]
    BadTime {
        /// Index of the key (as written).
        index: usize,
        /// The time.
        time: f64,
    },
    /// Two keys at one time.
    #[error("two keys at {time} s; remove one or move it")]
    DuplicateTime {
        /// The time.
        time: f64,
    },
    /// A key before 0 or after the end.
    #[error("a key at {time} s lies outside the timeline (0 to {duration} s); move it or lengthen the timeline")]
    KeyOutside {
        /// The key's time.
        time: f64,
        /// The timeline's length.
        duration: f64,
    },
    /// A weight or setting out of range.
    #[error("{what} is {value}; it must be a finite number in {range}")]
    BadValue {
        /// Which value.
        what: String,
        /// The value.
        value: f64,
        /// The allowed range.
        range: &'static str,
    },
    /// No audio and no explicit duration: the timeline has no length.
    #[error("the cutscene has no audio and no duration; give `audio` or `duration`")]
    NoDuration,
    /// The audio file could not be read.
    #[error("audio {path}: {message}")]
    Audio {
        /// The file.
        path: PathBuf,
        /// What went wrong (from the audio reader).
        message: String,
    },
    /// The lip-sync source could not be used.
    #[error("lip-sync: {0}")]
    LipSync(String),
    /// The line's `language` is not a tag this build supports.
    #[error("the cutscene's language: {0}")]
    Language(#[from] LanguageError),
    /// The transition library could not be read.
    #[error(transparent)]
    Library(#[from] crate::timeline::library::LibraryError),
    /// An interpolation could not be prepared.
    #[error("between the keys at {from} s and {to} s: {source}")]
    Interpolation {
        /// The earlier key.
        from: f64,
        /// The later key.
        to: f64,
        /// Why.
        source: crate::timeline::interpolate::InterpolateError,
    },
}

/// Cutscenes are RON documents (`*.cutscene.ron`; see [`RonDocument`]).
impl RonDocument for Cutscene {
    type Error = CutsceneError;
    const EXTENSION: &'static str = "cutscene.ron";

    /// Parses RON text; `path` names the file in errors. Keys are sorted by time and every value
    /// checked ([`Cutscene::validate`], without the timeline's length, which needs the audio).
    fn from_ron(text: &str, path: &Path) -> Result<Cutscene, CutsceneError> {
        let mut cutscene: Cutscene = ron::from_str(text).map_err(|e| CutsceneError::Parse {
            path: path.to_path_buf(),
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })?;
        if !(OLDEST_CUTSCENE_VERSION..=CUTSCENE_VERSION).contains(&cutscene.version) {
            return Err(CutsceneError::Version { found: cutscene.version });
        }
        // read as this version: saving writes it
        cutscene.version = CUTSCENE_VERSION;
        cutscene.validate(None)?;
        Ok(cutscene)
    }

    /// Pretty RON text.
    fn to_ron(&self) -> Result<String, CutsceneError> {
        let config = ron::ser::PrettyConfig::new().depth_limit(5).indentor("    ".to_string());
        ron::ser::to_string_pretty(self, config).map_err(|e| CutsceneError::Serialize(e.to_string()))
    }

    fn io_error(path: &Path, source: std::io::Error) -> CutsceneError {
        CutsceneError::Io { path: path.to_path_buf(), source }
    }
}

impl Cutscene {
    /// An empty cutscene for a character (no audio, no keys).
    pub fn new(character: impl Into<String>) -> Cutscene {
        Cutscene {
            version: CUTSCENE_VERSION,
            name: String::new(),
            character: character.into(),
            rig: None,
            audio: None,
            duration: None,
            frame_rate: DEFAULT_FRAME_RATE,
            speech_strength: 1.0,
            lip_sync: LipSyncSource::default(),
            blinks: Blinks::default(),
            gaze: GazeLane::default(),
            transitions: None,
            transcript: None,
            language: None,
            keys: Vec::new(),
        }
    }

    /// The line's language: [`Cutscene::language`] read as a tag, English when there is none.
    pub fn line_language(&self) -> Result<Language, LanguageError> {
        self.language.as_deref().map_or(Ok(Language::English), Language::from_tag)
    }

    /// Sorts the keys by time and checks every value: key times finite, distinct and (when
    /// `duration` is known) inside `0..=duration`; weights in `0..1`; frame rate and speech
    /// strength sensible.
    pub fn validate(&mut self, duration: Option<f64>) -> Result<(), CutsceneError> {
        sort_timed(&mut self.keys)?;
        let limit = duration.unwrap_or(MAX_DURATION_SECONDS);
        for key in &self.keys {
            if key.time < 0.0 || key.time > limit {
                return Err(CutsceneError::KeyOutside { time: key.time, duration: limit });
            }
            for region in FaceRegion::ALL {
                for (e, w) in &key.region(region).weights {
                    if !(w.is_finite() && (0.0..=1.0).contains(w)) {
                        return Err(CutsceneError::BadValue {
                            what: format!("the {} weight of {} in the key at {} s", e.name(), region.name(), key.time),
                            value: *w as f64,
                            range: "0..1",
                        });
                    }
                }
            }
        }
        self.validate_gaze(limit)?;
        self.line_language()?;
        if !(self.frame_rate.is_finite() && (1.0..=1000.0).contains(&self.frame_rate)) {
            return Err(CutsceneError::BadValue { what: "frame_rate".into(), value: self.frame_rate as f64, range: "1..1000" });
        }
        if !(self.speech_strength.is_finite() && (0.0..=1.0).contains(&self.speech_strength)) {
            return Err(CutsceneError::BadValue {
                what: "speech_strength".into(),
                value: self.speech_strength as f64,
                range: "0..1",
            });
        }
        if let Some(d) = self.duration
            && !(d.is_finite() && d > 0.0 && d <= MAX_DURATION_SECONDS)
        {
            return Err(CutsceneError::BadValue { what: "duration".into(), value: d, range: "0..86400 seconds" });
        }
        Ok(())
    }

    /// The gaze lane's part of [`Cutscene::validate`]: sorted, distinct finite times inside the
    /// timeline, finite directions and points.
    fn validate_gaze(&mut self, limit: f64) -> Result<(), CutsceneError> {
        let lane = &mut self.gaze;
        sort_timed(&mut lane.keys)?;
        let point = |what: String, p: &[f32; 3]| match p.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(CutsceneError::BadValue { what, value: *v as f64, range: "finite metres" }),
            None => Ok(()),
        };
        point("the gaze lane's camera".into(), &lane.camera)?;
        for (name, p) in &lane.places {
            point(format!("the place of \"{name}\" in the gaze lane"), p)?;
        }
        for key in &lane.keys {
            if key.time < 0.0 || key.time > limit {
                return Err(CutsceneError::KeyOutside { time: key.time, duration: limit });
            }
            match &key.look {
                Look::Direction { yaw, pitch } => {
                    for (what, v) in [("yaw", yaw), ("pitch", pitch)] {
                        if !(v.is_finite() && (-90.0..=90.0).contains(v)) {
                            return Err(CutsceneError::BadValue {
                                what: format!("the {what} of the gaze key at {} s", key.time),
                                value: *v as f64,
                                range: "-90..90 degrees",
                            });
                        }
                    }
                }
                Look::Point(p) => point(format!("the point of the gaze key at {} s", key.time), p)?,
                Look::Entity(name) if name.trim().is_empty() => {
                    return Err(CutsceneError::BadValue {
                        what: format!("the entity name of the gaze key at {} s (empty)", key.time),
                        value: 0.0,
                        range: "a non-empty name",
                    });
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Index of the key at exactly `time`, if any.
    pub fn key_at(&self, time: f64) -> Option<usize> {
        self.keys.iter().position(|k| k.time == time)
    }

    /// Adds a key, or replaces the one at the same time; keeps the keys sorted. Returns its index.
    pub fn insert_key(&mut self, key: CutsceneKey) -> usize {
        insert_timed(&mut self.keys, key)
    }

    /// Resolves a path written in the cutscene against the cutscene file's folder.
    pub fn resolve(&self, cutscene_path: &Path, written: &str) -> PathBuf {
        let written = Path::new(written);
        if written.is_absolute() {
            written.to_path_buf()
        } else {
            cutscene_path.parent().unwrap_or(Path::new("")).join(written)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Cutscene {
        let mut c = Cutscene::new("../characters/kiko.glb");
        c.audio = Some("../audio/kiko_hello.wav".into());
        c.name = "hello".into();
        c.keys.push(CutsceneKey::from_pose(0.0, &FacePose::NEUTRAL));
        let mut key = CutsceneKey::from_pose(1.5, &FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised));
        key.mouth.interpolation = Interpolation::Paper;
        key.left_eye.stroke = Some(Stroke::from_xy([(0.0, 0.0), (5.0, -3.0), (10.0, 0.0)]));
        c.keys.push(key);
        c
    }

    #[test]
    fn ron_round_trip_keeps_everything() {
        let c = sample();
        let text = c.to_ron().unwrap();
        let back = Cutscene::from_ron(&text, Path::new("x.cutscene.ron")).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.keys[1].pose().dominant_expression(FaceRegion::Mouth), Expression::Surprised);
        assert_eq!(back.keys[1].left_eye.dominant(), Expression::Happy);
        let dir = std::env::temp_dir().join(format!("bsf_cutscene_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.cutscene.ron");
        c.save(&path).unwrap();
        assert_eq!(Cutscene::load(&path).unwrap(), c);
        assert_eq!(c.resolve(&path, "../audio/x.wav"), dir.join("../audio/x.wav"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_language_round_trips_older_files_are_english_and_unknown_tags_are_refused() {
        // a version 2 file has no language: English, and none is written back
        let old = Cutscene::from_ron("(version: 2, character: \"c.glb\", transcript: Some(\"Hi.\"))", Path::new("old")).unwrap();
        assert_eq!(old.language, None);
        assert_eq!(old.line_language(), Ok(Language::English));
        assert!(!old.to_ron().unwrap().contains("language"));
        let mut british = Cutscene::new("c.glb");
        british.language = Some("en-GB".into());
        let text = british.to_ron().unwrap();
        assert!(text.contains("language: Some(\"en-GB\")"), "{text}");
        let back = Cutscene::from_ron(&text, Path::new("gb")).unwrap();
        assert_eq!(back, british);
        assert_eq!(back.line_language(), Ok(Language::English));
        let options = crate::cutscene::lip_sync_options(&back, &crate::cutscene::CutsceneInputs::default()).unwrap();
        assert_eq!(options.language(), Language::English);
        let french = Cutscene::from_ron("(version: 3, character: \"c.glb\", language: Some(\"fr\"))", Path::new("fr")).unwrap();
        assert_eq!(french.line_language(), Ok(Language::French));
        // a language this build cannot read, or no tag at all, is a typed error naming the
        // supported ones
        let dutch = Cutscene::from_ron("(version: 3, character: \"c.glb\", language: Some(\"nl\"))", Path::new("nl"));
        match dutch {
            Err(CutsceneError::Language(LanguageError::Unsupported { tag })) => assert_eq!(tag, "nl"),
            other => panic!("{other:?}"),
        }
        let error = Cutscene::from_ron("(version: 3, character: \"c.glb\", language: Some(\"nl\"))", Path::new("nl")).unwrap_err();
        assert!(error.to_string().contains("supported: en, fr"), "{error}");
        assert!(matches!(
            Cutscene::from_ron("(version: 3, character: \"c.glb\", language: Some(\"\"))", Path::new("x")),
            Err(CutsceneError::Language(LanguageError::Malformed { .. }))
        ));
    }

    #[test]
    fn the_gaze_lane_round_trips_and_version_1_files_load_without_one() {
        let mut c = sample();
        c.gaze.seed = 5;
        c.gaze.places.insert("Player".into(), [0.3, 0.1, 2.0]);
        for (time, look) in [
            (1.0, Look::Camera),
            (0.0, Look::Idle),
            (2.0, Look::Direction { yaw: -20.0, pitch: 5.0 }),
            (3.0, Look::Point([0.1, -0.2, 0.6])),
            (4.0, Look::Entity("Player".into())),
            (5.0, Look::Free),
        ] {
            c.gaze.insert_key(GazeKey { time, look });
        }
        let back = Cutscene::from_ron(&c.to_ron().unwrap(), Path::new("x.cutscene.ron")).unwrap();
        assert_eq!(back, c);
        assert_eq!(back.gaze.keys.iter().map(|k| k.time).collect::<Vec<_>>(), [0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(back.gaze.key_at(1.5).map(|k| &k.look), Some(&Look::Camera));
        assert_eq!(back.gaze.stand_in_point(&Look::Entity("Player".into())), Some([0.3, 0.1, 2.0]));
        assert_eq!(back.gaze.stand_in_point(&Look::Entity("Nobody".into())), Some(back.gaze.camera));
        // straight ahead is +Z
        let ahead = back.gaze.stand_in_point(&Look::Direction { yaw: 0.0, pitch: 0.0 }).unwrap();
        assert!(ahead[0].abs() < 1e-6 && ahead[1].abs() < 1e-6 && ahead[2] > 1.0);
        // the file says which version wrote it
        let text = c.to_ron().unwrap();
        assert!(text.contains(&format!("version: {CUTSCENE_VERSION}")), "{text}");
        // a version 1 file (no gaze lane) loads, empty lane, and saves as the current version
        let old = Cutscene::from_ron("(version: 1, character: \"c.glb\", keys: [(time: 1.0)])", Path::new("old")).unwrap();
        assert!(old.gaze.is_empty());
        assert_eq!(old.version, CUTSCENE_VERSION);
        assert!(!old.to_ron().unwrap().contains("gaze"), "an empty lane is not written");
    }

    #[test]
    fn unsorted_keys_are_sorted_and_inserted_keys_stay_sorted() {
        let text = r#"(version: 1, character: "c.glb", duration: Some(5.0), keys: [
            (time: 3.0, mouth: (weights: { Happy: 1.0 })),
            (time: 1.0),
        ])"#;
        let mut c = Cutscene::from_ron(text, Path::new("x")).unwrap();
        assert_eq!(c.keys.iter().map(|k| k.time).collect::<Vec<_>>(), vec![1.0, 3.0]);
        assert_eq!(c.insert_key(CutsceneKey { time: 2.0, ..CutsceneKey::default() }), 1);
        assert_eq!(c.insert_key(CutsceneKey::from_pose(3.0, &FacePose::uniform(Expression::Sad))), 2);
        assert_eq!(c.keys.len(), 3);
        assert_eq!(c.keys[2].mouth.dominant(), Expression::Sad);
        assert_eq!(c.key_at(2.0), Some(1));
    }

    #[test]
    fn bad_files_get_typed_errors_with_positions() {
        let parse = |text: &str| Cutscene::from_ron(text, Path::new("bad.cutscene.ron"));
        // an unknown expression names its line and column
        match parse("(\n  version: 1,\n  character: \"c.glb\",\n  keys: [(time: 1.0, mouth: (weights: { Bored: 1.0 }))],\n)") {
            Err(CutsceneError::Parse { line, message, .. }) => {
                assert_eq!(line, 4);
                assert!(message.contains("Bored"), "{message}");
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(parse("(version: 1, character: \"c\", keys: [(time: NaN)])"), Err(CutsceneError::BadTime { .. })));
        assert!(matches!(parse("(version: 1, character: \"c\", keys: [(time: inf)])"), Err(CutsceneError::BadTime { .. })));
        assert!(matches!(
            parse("(version: 1, character: \"c\", keys: [(time: 1.0), (time: 1.0)])"),
            Err(CutsceneError::DuplicateTime { .. })
        ));
        assert!(matches!(parse("(version: 1, character: \"c\", keys: [(time: -1.0)])"), Err(CutsceneError::KeyOutside { .. })));
        assert!(matches!(
            parse("(version: 1, character: \"c\", keys: [(time: 1.0, left_eye: (weights: { Sad: 1.5 }))])"),
            Err(CutsceneError::BadValue { .. })
        ));
        assert!(matches!(parse("(version: 4, character: \"c\")"), Err(CutsceneError::Version { found: 4 })));
        assert!(matches!(parse("(version: 0, character: \"c\")"), Err(CutsceneError::Version { found: 0 })));
        let gaze = |keys: &str| parse(&format!("(version: 2, character: \"c\", gaze: (keys: [{keys}]))"));
        assert!(matches!(gaze("(time: NaN, look: Idle)"), Err(CutsceneError::BadTime { .. })));
        assert!(matches!(gaze("(time: 1.0, look: Idle), (time: 1.0, look: Camera)"), Err(CutsceneError::DuplicateTime { .. })));
        assert!(matches!(gaze("(time: -2.0, look: Idle)"), Err(CutsceneError::KeyOutside { .. })));
        assert!(matches!(gaze("(time: 1.0, look: Direction(yaw: 120.0, pitch: 0.0))"), Err(CutsceneError::BadValue { .. })));
        assert!(matches!(gaze("(time: 1.0, look: Point((0.0, NaN, 1.0)))"), Err(CutsceneError::BadValue { .. })));
        assert!(matches!(gaze("(time: 1.0, look: Entity(\" \"))"), Err(CutsceneError::BadValue { .. })));
        assert!(matches!(gaze("(time: 1.0, look: Stare)"), Err(CutsceneError::Parse { .. })));
        assert!(matches!(parse("(version: 1, character: \"c\", frame_rate: 0.0)"), Err(CutsceneError::BadValue { .. })));
        assert!(matches!(parse("not ron at all {"), Err(CutsceneError::Parse { .. })));
        assert!(matches!(parse("(version: 1, character: \"c\", colour: 3)"), Err(CutsceneError::Parse { .. })));
        // a key past the end once the length is known
        let mut c = parse("(version: 1, character: \"c\", keys: [(time: 9.0)])").unwrap();
        assert!(matches!(c.validate(Some(4.0)), Err(CutsceneError::KeyOutside { duration, .. }) if duration == 4.0));
        assert!(matches!(Cutscene::load(Path::new("/no/such.cutscene.ron")), Err(CutsceneError::Io { .. })));
    }
}
