//! # bevy_sketch_face
//!
//! Pose a 3D character's face with three quick strokes (left eye, right eye, mouth) and turn a
//! voice recording into a talking, emoting face, after "Data-driven Facial Animation Using Sketch
//! Interface" (Ju, Ahn, Lee).
//!
//! Add [`SketchFacePlugin`], spawn a character with [`FaceCharacter`](runtime::FaceCharacter)
//! next to its `WorldAssetRoot`, and write its [`FacePose`](face::FacePose):
//!
//! ```no_run
//! # // The example needs the `bevy` feature; without it (the core alone) it compiles to nothing.
//! # #[cfg(feature = "bevy")] {
//! use bevy::prelude::*;
//! use bevy_sketch_face::prelude::*;
//!
//! fn setup(mut commands: Commands, assets: Res<AssetServer>) {
//!     commands.spawn((
//!         WorldAssetRoot(assets.load(GltfAssetLabel::Scene(0).from_asset("characters/kiko.glb"))),
//!         FaceCharacter::default(),
//!         FacePose::mixed(Expression::Happy, Expression::Sad, Expression::Surprised),
//!     ));
//! }
//! App::new().add_plugins((DefaultPlugins, SketchFacePlugin::default())).add_systems(Startup, setup).run();
//! # }
//! ```
//!
//! The algorithmic core ([`face`], [`rig`], [`sketch`], [`lipsync`], [`timeline`], [`capture`],
//! the documents of [`cutscene`]) is free of ECS types; the Bevy layer ([`runtime`] and one
//! plugin file per concern) stays thin.
//!
//! Each folder's files are private and its module re-exports what users need, so every public
//! type has one path: [`lipsync::LipSync`], [`sketch::SketchRecognizer`], [`timeline::IntervalPlan`].
//! The only public sub-modules are [`prelude`], [`sketch::constants`] and, behind the `training`
//! feature, the research modules (benchmark metrics, training, the $1 log reader).

#[cfg(feature = "bundled_assets")]
pub mod bundled;
pub mod capture;
pub mod cutscene;
pub mod export;
pub mod face;
pub mod gaze;
pub mod gltf_tools;
pub mod io;
pub mod lipsync;
pub mod rig;
pub mod rng;
#[cfg(feature = "bevy")]
pub mod runtime;
pub mod sketch;
#[cfg(feature = "studio")]
pub mod studio;
pub mod timeline;
// (modules: one line each, keep sorted)

#[cfg(feature = "bevy")]
use bevy::app::{PluginGroup, PluginGroupBuilder};

/// Everything this crate adds to an app, as a plugin group of one plugin per concern: the face
/// runtime (rig binding, layers and pose application), sketch input, lip-sync playback and
/// cutscenes. Configure it
/// through its fields, or like `DefaultPlugins` with `set` / `disable`.
#[cfg(feature = "bevy")]
#[derive(Default)]
pub struct SketchFacePlugin {
    /// Settings of the face runtime.
    pub runtime: runtime::FaceRuntimeSettings,
    /// Where strokes may start and when they count.
    pub sketch_input: sketch::SketchInputSettings,
}

#[cfg(feature = "bevy")]
impl PluginGroup for SketchFacePlugin {
    fn build(self) -> PluginGroupBuilder {
        let group = PluginGroupBuilder::start::<Self>();
        // First, so that anything the other plugins load may name a bundled file.
        #[cfg(feature = "bundled_assets")]
        let group = group.add(bundled::BundledAssetsPlugin);
        group
            .add(runtime::FaceRuntimePlugin { settings: self.runtime })
            .add(timeline::AutoBlinkPlugin)
            .add(gaze::AutoGazePlugin)
            .add(sketch::SketchInputPlugin { settings: self.sketch_input })
            .add(lipsync::LipSyncPlugin)
            .add(cutscene::CutscenePlugin)
    }
}

/// The types most users need: `use bevy_sketch_face::prelude::*;`.
#[cfg(feature = "bevy")]
pub mod prelude {
    pub use crate::SketchFacePlugin;
    #[cfg(feature = "bundled_assets")]
    pub use crate::bundled::BundledAssetsPlugin;
    pub use crate::cutscene::{
        Cutscene, CutsceneAsset, CutsceneFinished, CutsceneKey, CutsceneKeyReached, CutscenePlayer, CutsceneStarted,
        PreparedCutscene,
    };
    pub use crate::gaze::{AutoGaze, AutoGazePlugin, CutsceneLookAt, GazeJoints, LookAt};
    pub use crate::timeline::{AutoBlink, AutoBlinkPlugin};
    pub use crate::face::{EyeGaze, Expression, FacePose, FaceRegion, LayerPose, LayerWeights, MouthShape};
    pub use crate::io::RonDocument;
    pub use crate::lipsync::{
        LipSync, LipSyncAnalysis, LipSyncAnalysisFailed, LipSyncFailed, LipSyncPlayback, LipSyncPlugin, LipSyncReady, LipSyncSystems,
        LiveVoiceMouth, MouthCurve, VoiceEnded, VoiceSamples,
    };
    pub use crate::rig::{FaceRig, FaceRigFile, RigReport};
    pub use crate::runtime::{
        BlinkLayer, ComposedFacePose, CutsceneLayer, FaceBinding, FaceCharacter, FaceRigBound, FaceSystems, FrameFace,
        GazeLayer, LipSyncLayer, SketchLayer,
    };
    pub use crate::sketch::{
        ActiveSketchProfile, RecognitionMode, SketchInputPlugin, SketchProfile, SketchRecognizer, SketchTarget,
        Stroke, StrokeFinished,
    };
    #[cfg(feature = "studio")]
    pub use crate::studio::{
        StudioCamera, StudioCharacter, StudioOpen, StudioPlugin, StudioSettings, StudioState, StudioSystems,
        register_studio_file_source,
    };
}

/// README.md's snippets, compiled (and, where they need no window, run) by `cargo test`.
#[cfg(all(doctest, feature = "bevy", feature = "audio", feature = "bundled_assets"))]
#[doc = include_str!("../README.md")]
pub struct ReadmeSnippets;
