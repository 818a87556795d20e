//! Cutscenes: the face animation itself, after the paper's system — a timeline as long as a voice
//! recording, key expressions sketched at chosen times (one expression mix per region), a
//! data-driven interpolation between keys, lip-sync and blinks on top.
//!
//! - [`Cutscene`] is the document, a versioned `*.cutscene.ron` file (`document`), with its
//!   gaze lane ([`GazeLane`]; prepared by `gaze_lane`);
//! - [`PreparedCutscene`] is a cutscene ready to sample: [`PreparedCutscene::sample`] gives the
//!   [`FacePose`](crate::face::FacePose) at any time, deterministic and allocation-free
//!   (`prepared`);
//! - [`CutsceneInputs`] and [`PreparedCutscene::from_inputs`] / [`PreparedCutscene::load`] turn
//!   the files a cutscene names (audio, cue file, calibration, analysis cache, transition library)
//!   into one (`sources`);
//! - `player` (feature `bevy`) is the thin Bevy layer: the asset and its loader, and
//!   [`CutscenePlayer`] on a character, in sync with its audio.
//!
//! Everything but `player` is free of ECS types.
//!
//! May import `face`, `gaze`, `io`, `lipsync`, `sketch` and `timeline`; `player` also `runtime`.

pub(crate) mod document;
pub(crate) mod gaze_lane;
#[cfg(feature = "bevy")]
pub(crate) mod player;
pub(crate) mod prepared;
pub(crate) mod sources;

pub use document::{
    Blinks, CUTSCENE_VERSION, Cutscene, CutsceneError, CutsceneKey, DEFAULT_FRAME_RATE, GazeKey, GazeLane, LipSyncSource, Look,
    OLDEST_CUTSCENE_VERSION, RegionKey,
};
#[cfg(feature = "bevy")]
pub use player::{
    CutsceneAsset, CutsceneFinished, CutsceneKeyReached, CutsceneLoader, CutscenePlayer, CutscenePlugin, CutsceneStarted,
    CutsceneSystems,
};
pub use gaze_lane::{GazeClaim, PreparedGaze};
pub use prepared::PreparedCutscene;
pub use sources::{CutsceneInputs, InputKind, PrepareReport, lip_sync_options};
#[cfg(feature = "bevy")]
pub use player::{advance_cutscene_players, sample_cutscenes};
