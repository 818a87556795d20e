//! Face rigs: what each region's expressions and the mouth's speech shapes mean on one
//! particular character, in that character's own morph target names.
//!
//! A [`FaceRig`] is built from the character's target names by detection ([`PresetSource`]),
//! optionally overridden by a rig file ([`FaceRigFile`], `*.facerig.ron`), and reports what it
//! could and could not realize ([`RigReport`]). [`CompiledRig`] is its fast form: dense target
//! indices and sparse pose deltas, evaluated every frame without allocating.
//!
//! Everything in this module is free of ECS types except the asset derive on the rig file.
//!
//! # How contributions to one target combine
//!
//! Within one region the paper's blend applies: `E = N + sum_i a_i (B_i - N)`, where `N` is the
//! region's neutral pose, `B_i` its expression poses and `a_i` the expression weights of the
//! [`FacePose`](crate::face::FacePose), each clamped to `[0, 1]`.
//!
//! The mouth adds speech. Its speech offset `S` is `sum_k m_k (S_k - N)` over the speech shapes
//! (weights `m_k`), except on the targets of the rig's jaw pose `J`, where it is the larger of
//! that sum and `jaw * (J - N)`: the continuous jaw channel and the shapes both open the jaw, and
//! the jaw opens as far as the wider asks (never twice). With speech strength `s`, each mouth
//! target is `N + (1 - s * y) (E - N) + S`, where `y` is 1 on the targets speech moves (every
//! target of a speech shape or the jaw pose: jaw, lip closure, rounding, stretch) and 0 elsewhere.
//! So the expression keeps the lip corners, cheeks and brows whatever `s`, and yields the jaw and
//! lip closure to speech by `s`: at `s = 0` speech adds on top of the expression, at `s = 1` a
//! surprised mouth's open jaw gives way to the line being spoken.
//!
//! Each eye's blink targets (the rig's blink pose of that eye) take the larger of the eye's own
//! value and `N + blink * (B_blink - N)`: an expression that already narrows the eye is not
//! opened by a blink, and a blink closes the eye fully whatever the expression.
//!
//! A target used by several regions (ARKit's `browInnerUp` serves both eyes) takes the
//! **largest** of those regions' values, so a face showing one expression everywhere equals that
//! expression's full pose, and one raised eye raises the shared brow as far as that eye asks.
//! Direct overrides then replace the value, and every weight is clamped to `[0, 1]`. A target no
//! region uses is never written and stays exactly `0.0`.
//!
//! May import `face` and `io` only (the eyes' learned ARKit gains are kept here, in
//! `arkit_look`, so the rig needs nothing of `gaze`).

mod arkit_look;
mod compiled;
mod file;
pub(crate) mod inspect;
pub(crate) mod presets;

pub use arkit_look::{LEARNED_COEF, LEARNED_FITTED_INTERCEPT, LOOK_WEIGHT_NAMES};
pub use compiled::{CompiledRig, EvalScratch};
#[cfg(feature = "bevy")]
pub use file::FaceRigFileLoader;
pub use file::{FaceRigFile, RigBase, RigFileError, RIG_FILE_VERSION};
pub use inspect::{GltfInspectError, GltfTargets, MeshTargets, inspect_gltf, inspect_gltf_bytes};
pub use presets::{ARKIT_52, ArkitSpelling, OCULUS_VISEMES, PresetSource};

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::face::{Expression, FaceRegion, MouthShape};

/// A pose over a character's own targets: target name -> weight, in name order.
pub type TargetPose = BTreeMap<String, f32>;

/// How a character's eyes follow the gaze channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum GazeDrive {
    /// No look targets turn them (eye joints, where the skeleton has them, are turned by the
    /// runtime's gaze and in bakes).
    #[default]
    None,
    /// This many look morph targets (ARKit `eyeLook*`: 8 for both eyes).
    MorphTargets(usize),
}

/// What a joint the gaze turns does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GazeJointRole {
    /// The left eye (turned by the left eye's angles).
    LeftEye,
    /// The right eye.
    RightEye,
    /// The head (60 % of the look-at's head turn when there is a neck, all of it without).
    Head,
    /// The neck (40 % of the head turn).
    Neck,
}

impl GazeJointRole {
    /// Every role, in the order of [`GAZE_JOINT_NAMES`].
    pub const ALL: [GazeJointRole; 4] = [GazeJointRole::LeftEye, GazeJointRole::RightEye, GazeJointRole::Head, GazeJointRole::Neck];

    /// The role of a joint named `name`, if gaze turns it.
    pub fn of(name: &str) -> Option<GazeJointRole> {
        GazeJointRole::ALL.into_iter().find(|r| GAZE_JOINT_NAMES[*r as usize].contains(&name))
    }
}

/// Joint names the gaze turns, by [`GazeJointRole`]: Ready Player Me's and Mixamo's
/// `LeftEye`/`Head`, VRoid's `J_Adj_L_FaceEye`/`J_Bip_C_Head`, Blender's `eye_L`, and plain
/// `Head`/`Neck`.
pub const GAZE_JOINT_NAMES: [&[&str]; 4] = [
    &["LeftEye", "mixamorig:LeftEye", "J_Adj_L_FaceEye", "eye_L", "Eye_L", "leftEye"],
    &["RightEye", "mixamorig:RightEye", "J_Adj_R_FaceEye", "eye_R", "Eye_R", "rightEye"],
    &["Head", "mixamorig:Head", "J_Bip_C_Head", "head"],
    &["Neck", "mixamorig:Neck", "J_Bip_C_Neck", "neck"],
];

/// Share of the look-at's head turn the head joint takes when a neck joint takes the rest.
pub const HEAD_SHARE_WITH_NECK: f32 = 0.6;

/// Every pose of one character, in its own target names.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FaceRig {
    /// `regions[region][expression]`; `regions[r][Neutral]` is the region's `N`.
    pub regions: [[TargetPose; Expression::COUNT]; FaceRegion::COUNT],
    /// Speech shapes of the mouth region, by [`MouthShape::index`]; `X` is usually empty.
    pub mouth_shapes: [TargetPose; MouthShape::COUNT],
    /// What the continuous jaw channel drives at full openness (mouth region).
    #[serde(default)]
    pub jaw: TargetPose,
    /// Each eye closed (`blink[0]` left eye, `blink[1]` right eye), driven by the blink channels.
    #[serde(default)]
    pub blink: [TargetPose; 2],
    /// The look targets the gaze channel drives (empty: the character's eyes do not turn by
    /// morph targets).
    #[serde(default)]
    pub gaze: Vec<GazeTarget>,
}

/// One morph target the gaze drives: `weight = gains[0]·yaw⁺ + gains[1]·yaw⁻ + gains[2]·pitch⁺ +
/// gains[3]·pitch⁻` of its eye's angles in radians (`yaw⁺ = max(yaw, 0)`, `yaw⁻ = max(-yaw, 0)`;
/// the signs of [`EyeGaze`](crate::face::EyeGaze)), added to what the regions give the target
/// before the clamp. Straight ahead adds exactly nothing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GazeTarget {
    /// The character's target name.
    pub target: String,
    /// 0 = left eye, 1 = right eye.
    pub eye: usize,
    /// Weight per radian of yaw to the right, yaw to the left, pitch down, pitch up.
    pub gains: [f32; 4],
}

/// Which families of names were recognised.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Detection {
    /// Family the expression poses come from.
    pub expressions: Option<PresetSource>,
    /// Family the speech shapes come from (visemes win over ARKit when both exist).
    pub speech: Option<PresetSource>,
}

impl Detection {
    /// Recognises the name families in `names` (the union of all nodes' target names).
    pub fn detect<S: AsRef<str>>(names: &[S]) -> Detection {
        let set: BTreeSet<&str> = names.iter().map(|s| s.as_ref()).collect();
        let has = |n: &str| set.contains(n);
        let best = |candidates: &[PresetSource]| {
            candidates
                .iter()
                .map(|&p| (p, p.matches(&has)))
                .filter(|&(p, n)| n >= p.detection_threshold())
                .max_by_key(|&(_, n)| n)
                .map(|(p, _)| p)
        };
        let arkit = best(&ArkitSpelling::ALL.map(PresetSource::Arkit));
        let vrm = best(&[PresetSource::VroidFcl, PresetSource::VrmBare]);
        let visemes = best(&[PresetSource::OculusVisemes]);
        Detection { expressions: arkit.or(vrm), speech: visemes.or(arkit).or(vrm) }
    }
}

/// How much of a pose the character can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Realizable {
    /// Every target the pose wants exists (an empty pose is trivially full: it is the rest face).
    Fully,
    /// Some targets exist, some are missing.
    Partly {
        /// Targets found.
        found: usize,
        /// Targets wanted.
        wanted: usize,
    },
    /// None of the wanted targets exist.
    Not,
}

/// What a rig could do on a character: the answer of detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RigReport {
    /// Number of distinct targets the character has (over all its morph nodes).
    pub target_count: usize,
    /// Recognised families of names.
    pub detection: Detection,
    /// Whether a rig file took part.
    pub from_rig_file: bool,
    /// `expressions[region][expression]`.
    pub expressions: [[Realizable; Expression::COUNT]; FaceRegion::COUNT],
    /// By [`MouthShape::index`].
    pub mouth_shapes: [Realizable; MouthShape::COUNT],
    /// The jaw channel's pose (an empty pose is [`Realizable::Not`] here: nothing to drive).
    pub jaw: Realizable,
    /// Each eye's blink pose, left then right (empty: [`Realizable::Not`]).
    pub blink: [Realizable; 2],
    /// How the gaze channel turns the eyes.
    pub gaze: GazeDrive,
    /// Targets the poses want that the character lacks, sorted.
    pub missing_targets: Vec<String>,
    /// Character targets no pose uses (they can still be driven by overrides), sorted.
    pub unused_targets: Vec<String>,
}

impl RigReport {
    /// True when at least one non-neutral expression or speech shape moves something.
    pub fn has_face_targets(&self) -> bool {
        let moves = |r: &Realizable| !matches!(r, Realizable::Not);
        let any_expr = self
            .expressions
            .iter()
            .any(|row| row.iter().skip(1).any(&moves));
        let any_shape = self.mouth_shapes.iter().take(MouthShape::COUNT - 1).any(moves);
        (self.detection.expressions.is_some() || self.detection.speech.is_some() || self.from_rig_file)
            && (any_expr || any_shape)
    }

    /// True when every expression in every region and every speech shape is fully realizable.
    pub fn is_complete(&self) -> bool {
        self.expressions.iter().flatten().chain(self.mouth_shapes.iter()).all(|r| *r == Realizable::Fully)
    }
}

impl fmt::Display for RigReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.has_face_targets() {
            writeln!(f, "no face targets found among the character's {} morph targets.", self.target_count)?;
            if !self.unused_targets.is_empty() {
                writeln!(f, "  targets: {}", self.unused_targets.join(", "))?;
            }
            return writeln!(
                f,
                "  The names match no preset (ARKit-52, Oculus visemes, VRoid/VRM). Write a \
                 `<name>.facerig.ron` rig file that maps expressions and mouth shapes to these \
                 targets, or export the character with ARKit blend shape names."
            );
        }
        let label = |p: Option<PresetSource>| p.map_or("none", |p| p.label());
        writeln!(
            f,
            "face rig: expressions from {}, speech shapes from {}{} ({} targets)",
            label(self.detection.expressions),
            label(self.detection.speech),
            if self.from_rig_file { ", with a rig file" } else { "" },
            self.target_count
        )?;
        let cell = |r: &Realizable| match r {
            Realizable::Fully => "full".to_string(),
            Realizable::Partly { found, wanted } => format!("{found}/{wanted}"),
            Realizable::Not => "none".to_string(),
        };
        for region in FaceRegion::ALL {
            write!(f, "  {:<10}", region.name())?;
            for e in Expression::ALL.iter().skip(1) {
                write!(f, " {}={}", e.name(), cell(&self.expressions[region.index()][e.index()]))?;
            }
            writeln!(f)?;
        }
        write!(f, "  {:<10}", "speech")?;
        for s in MouthShape::ALL {
            write!(f, " {}={}", s.letter(), cell(&self.mouth_shapes[s.index()]))?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "  {:<10} jaw={} blink_left={} blink_right={}",
            "channels",
            cell(&self.jaw),
            cell(&self.blink[0]),
            cell(&self.blink[1])
        )?;
        match self.gaze {
            GazeDrive::None => writeln!(f, "  {:<10} not driven (no look targets)", "gaze")?,
            GazeDrive::MorphTargets(n) => writeln!(f, "  {:<10} {n} look morph targets", "gaze")?,
        }
        if !self.missing_targets.is_empty() {
            writeln!(f, "  missing targets: {}", self.missing_targets.join(", "))?;
        }
        if !self.unused_targets.is_empty() {
            writeln!(f, "  unused targets: {}", self.unused_targets.join(", "))?;
        }
        Ok(())
    }
}

impl FaceRig {
    /// Builds the rig for a character with these target names (the union over its nodes):
    /// detected presets first, then the rig file's entries (if any) replacing them pose by
    /// pose. Returns the rig and its report; never fails (a character without face targets
    /// gets an empty rig and a report saying so).
    pub fn build<S: AsRef<str>>(names: &[S], rig_file: Option<&FaceRigFile>) -> (FaceRig, RigReport) {
        let set: BTreeSet<&str> = names.iter().map(|s| s.as_ref()).collect();
        let has = |n: &str| set.contains(n);
        let detection = match rig_file.map(|f| &f.base) {
            Some(RigBase::Preset { expressions, speech }) => {
                Detection { expressions: *expressions, speech: *speech }
            }
            Some(RigBase::Empty) => Detection::default(),
            Some(RigBase::Detect) | None => Detection::detect(names),
        };

        let mut rig = FaceRig::default();
        if let Some(source) = detection.expressions {
            for region in FaceRegion::ALL {
                for e in Expression::ALL {
                    let pose = source.expression_pose(region, e).unwrap_or_default();
                    rig.regions[region.index()][e.index()] = resolve_pose(source, region, &pose, &has);
                }
            }
        }
        if let Some(source) = detection.speech {
            for s in MouthShape::ALL {
                let pose = source.shape_pose(s);
                rig.mouth_shapes[s.index()] = resolve_pose(source, FaceRegion::Mouth, &pose, &has);
            }
            rig.jaw = resolve_pose(source, FaceRegion::Mouth, &source.jaw_pose(), &has);
        }
        // Eyelids come with the expression family (visemes have none).
        if let Some(source) = detection.expressions {
            for (slot, eye) in [FaceRegion::LeftEye, FaceRegion::RightEye].into_iter().enumerate() {
                if let Some(pose) = source.blink_pose(eye, &has) {
                    rig.blink[slot] = resolve_pose(source, eye, &pose, &has);
                }
            }
        }
        // The eyes' look targets come with ARKit names, at the gains learned from capture
        // (`arkit_look.rs`, learned by the gaze code; the fit's intercepts are left out, so straight ahead is the rest face).
        if let Some(source @ PresetSource::Arkit(_)) = detection.expressions {
            for (k, pascal) in LOOK_WEIGHT_NAMES.iter().enumerate() {
                let canonical = format!("e{}", &pascal[1..]);
                let (eye, region) = if k < 4 { (0, FaceRegion::LeftEye) } else { (1, FaceRegion::RightEye) };
                let [_, gains @ ..] = LEARNED_COEF[k];
                for target in source.resolve(&canonical, region, &has) {
                    if has(&target) {
                        rig.gaze.push(GazeTarget { target, eye, gains });
                    }
                }
            }
        }
        if let Some(file) = rig_file {
            file.apply_to(&mut rig);
        }

        let report = rig.report(names, detection, rig_file.is_some());
        (rig, report)
    }

    /// Every pose, with where it sits: for reports and compilation.
    fn poses(&self) -> impl Iterator<Item = (FaceRegion, &TargetPose)> {
        let regions = FaceRegion::ALL
            .into_iter()
            .flat_map(move |r| self.regions[r.index()].iter().map(move |p| (r, p)));
        regions
            .chain(self.mouth_shapes.iter().map(|p| (FaceRegion::Mouth, p)))
            .chain(std::iter::once((FaceRegion::Mouth, &self.jaw)))
            .chain(std::iter::once((FaceRegion::LeftEye, &self.blink[0])))
            .chain(std::iter::once((FaceRegion::RightEye, &self.blink[1])))
    }

    fn report<S: AsRef<str>>(&self, names: &[S], detection: Detection, from_rig_file: bool) -> RigReport {
        let set: BTreeSet<&str> = names.iter().map(|s| s.as_ref()).collect();
        let realizable = |pose: &TargetPose| {
            let wanted = pose.len();
            let found = pose.keys().filter(|n| set.contains(n.as_str())).count();
            if found == wanted {
                Realizable::Fully
            } else if found == 0 {
                Realizable::Not
            } else {
                Realizable::Partly { found, wanted }
            }
        };
        let mut used = BTreeSet::new();
        let mut missing = BTreeSet::new();
        for (_, pose) in self.poses() {
            for name in pose.keys() {
                if set.contains(name.as_str()) {
                    used.insert(name.as_str());
                } else {
                    missing.insert(name.clone());
                }
            }
        }
        let gaze_found = self.gaze.iter().filter(|g| set.contains(g.target.as_str())).count();
        used.extend(self.gaze.iter().map(|g| g.target.as_str()).filter(|n| set.contains(n)));
        RigReport {
            target_count: set.len(),
            detection,
            from_rig_file,
            expressions: std::array::from_fn(|r| std::array::from_fn(|e| realizable(&self.regions[r][e]))),
            mouth_shapes: std::array::from_fn(|s| realizable(&self.mouth_shapes[s])),
            jaw: if self.jaw.is_empty() { Realizable::Not } else { realizable(&self.jaw) },
            blink: std::array::from_fn(|e| if self.blink[e].is_empty() { Realizable::Not } else { realizable(&self.blink[e]) }),
            gaze: match gaze_found {
                0 => GazeDrive::None,
                n => GazeDrive::MorphTargets(n),
            },
            missing_targets: missing.into_iter().collect(),
            unused_targets: set.iter().filter(|n| !used.contains(*n)).map(|n| n.to_string()).collect(),
        }
    }
}

/// Writes a canonical pose in the character's names. Two canonical names resolving to one
/// target add up (clamped later), which only happens for split/merged shapes.
fn resolve_pose(
    source: PresetSource,
    region: FaceRegion,
    pose: &[(String, f32)],
    has: &dyn Fn(&str) -> bool,
) -> TargetPose {
    let mut out = TargetPose::new();
    for (canonical, weight) in pose {
        for name in source.resolve(canonical, region, has) {
            *out.entry(name).or_insert(0.0) += weight;
        }
    }
    out
}

#[cfg(test)]
mod tests;
