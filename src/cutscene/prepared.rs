//! A cutscene ready to play: its keys with one interpolation plan per region and pair of keys,
//! the lip-sync curve, the blink schedule and the transition library, all chosen once, so that
//! [`PreparedCutscene::sample`] costs a few microseconds and allocates nothing.
//!
//! # Sampling
//!
//! At time `t` (seconds; clamped to the timeline, a NaN time reads as 0):
//! - **expressions**: before the first key the face holds the first key, after the last key the
//!   last one (as keyframe animation tools do), and with no keys it is neutral. Between key `i`
//!   and key `i + 1`, each region moves from one key's weights to the next's by the progress of
//!   the interpolation chosen for that region *in key `i + 1`* (linear, smoothstep, the paper's
//!   data-driven curve, or the learned one). Every key is hit exactly at its time.
//! - **speech**: shape weights and jaw from the lip-sync curve at `t`, and speech strength =
//!   the cutscene's `speech_strength` times how far the mouth is from rest, so the line's pauses
//!   give the mouth back to the key expression (see [`crate::rig`] for how speech combines).
//! - **blinks**: both eyes from the blink schedule (when blinks are on).
//! - **gaze**: with a gaze lane, both eyes from the lane simulated once ([`PreparedGaze`]); with
//!   none, straight ahead. [`PreparedCutscene::gaze_claim`] says whether the cutscene owns the
//!   eyes at a time (a game gives them to its own gaze before the first key and at
//!   [`Look::Free`](super::Look::Free) keys, and follows the camera and named entities live).

use std::sync::Arc;

use crate::face::{FacePose, FaceRegion};
use crate::lipsync::MouthCurve;
use crate::timeline::blink::{BlinkGenerator, ScheduledBlink};
use crate::timeline::interpolate::face_pose::interval_shape;
use crate::timeline::interpolate::{IntervalPlan, blend};
use crate::timeline::library::TransitionLibrary;

use super::document::{Cutscene, CutsceneError};
use super::gaze_lane::{GazeClaim, PreparedGaze};

/// A cutscene with everything chosen that sampling needs.
#[derive(Clone, Debug)]
pub struct PreparedCutscene {
    cutscene: Cutscene,
    duration: f64,
    library: Arc<TransitionLibrary>,
    mouth: Option<Arc<MouthCurve>>,
    blinks: Vec<ScheduledBlink>,
    /// Key times, sorted.
    times: Vec<f64>,
    /// Each key's expression rows.
    poses: Vec<[[f32; crate::face::Expression::COUNT]; FaceRegion::COUNT]>,
    /// `plans[i][region]`: from key `i` to key `i + 1`.
    plans: Vec<[IntervalPlan; FaceRegion::COUNT]>,
    /// The gaze lane simulated, when it has keys.
    gaze: Option<PreparedGaze>,
}

impl PreparedCutscene {
    /// Prepares `cutscene` for a timeline of `duration` seconds (the audio's length, or the
    /// file's own duration), with its lip-sync curve (if any) and transition library: validates
    /// the keys against the length and plans every interval.
    pub fn new(
        mut cutscene: Cutscene,
        duration: f64,
        mouth: Option<Arc<MouthCurve>>,
        library: Arc<TransitionLibrary>,
    ) -> Result<PreparedCutscene, CutsceneError> {
        if !(duration.is_finite() && duration > 0.0 && duration <= super::document::MAX_DURATION_SECONDS) {
            return Err(CutsceneError::BadValue { what: "the timeline's length".into(), value: duration, range: "0..86400 seconds" });
        }
        cutscene.validate(Some(duration))?;
        let times: Vec<f64> = cutscene.keys.iter().map(|k| k.time).collect();
        let poses: Vec<_> = cutscene.keys.iter().map(|k| k.pose().expressions).collect();
        let mut plans = Vec::with_capacity(cutscene.keys.len().saturating_sub(1));
        for (i, pair) in cutscene.keys.windows(2).enumerate() {
            let (a, b) = (&pair[0], &pair[1]);
            let seconds = (b.time - a.time) as f32;
            let (pose_a, pose_b) = (a.pose(), b.pose());
            let plan = |region: FaceRegion| {
                let shape = interval_shape(region, seconds, &pose_a, &pose_b);
                IntervalPlan::new(b.region(region).interpolation, &shape, Some(&library))
                    .map_err(|source| CutsceneError::Interpolation { from: times[i], to: times[i + 1], source })
            };
            plans.push([plan(FaceRegion::LeftEye)?, plan(FaceRegion::RightEye)?, plan(FaceRegion::Mouth)?]);
        }
        let blinks = match (&library.blink, cutscene.blinks.enabled) {
            (Some(timing), true) => BlinkGenerator::new(timing.clone(), cutscene.blinks.seed).schedule(duration as f32),
            _ => Vec::new(),
        };
        let gaze = if cutscene.gaze.is_empty() { None } else { Some(PreparedGaze::new(&cutscene.gaze, duration, mouth.as_deref())?) };
        Ok(PreparedCutscene { cutscene, duration, library, mouth, blinks, times, poses, plans, gaze })
    }

    /// The document (keys sorted).
    pub fn cutscene(&self) -> &Cutscene {
        &self.cutscene
    }

    /// The timeline's length, seconds.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The lip-sync curve, if the cutscene has speech.
    pub fn mouth(&self) -> Option<&Arc<MouthCurve>> {
        self.mouth.as_ref()
    }

    /// The blinks, in order.
    pub fn blinks(&self) -> &[ScheduledBlink] {
        &self.blinks
    }

    /// The transition library the interpolations read.
    pub fn library(&self) -> &Arc<TransitionLibrary> {
        &self.library
    }

    /// Key times, sorted.
    pub fn key_times(&self) -> &[f64] {
        &self.times
    }

    /// The face at `t` seconds (see the module docs). No allocation.
    pub fn sample(&self, t: f64) -> FacePose {
        let mut pose = FacePose::NEUTRAL;
        self.sample_into(t, &mut pose);
        pose
    }

    /// [`PreparedCutscene::sample`] into an existing pose; its overrides are cleared (keeping
    /// their storage).
    pub fn sample_into(&self, t: f64, out: &mut FacePose) {
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, self.duration) };
        out.overrides.clear();
        self.expressions_into(t, &mut out.expressions);
        match &self.mouth {
            Some(curve) => {
                let w = curve.weights_at(t);
                out.set_speech(&w.shapes, w.jaw, self.cutscene.speech_strength);
            }
            None => {
                out.mouth_shapes = [0.0; crate::face::MouthShape::COUNT];
                out.jaw = 0.0;
                out.speech = 0.0;
            }
        }
        let blink = BlinkGenerator::weight_at(&self.blinks, t as f32);
        out.blink = [blink; 2];
        out.gaze = self.gaze.as_ref().map_or(crate::face::EyeGaze::AHEAD, |g| g.eyes(t));
    }

    /// The gaze lane, simulated (`None` without gaze keys).
    pub fn gaze(&self) -> Option<&PreparedGaze> {
        self.gaze.as_ref()
    }

    /// Who owns the eyes at `t` (always [`GazeClaim::Game`] without a gaze lane).
    pub fn gaze_claim(&self, t: f64) -> GazeClaim {
        GazeClaim::of(self.cutscene.gaze.key_at(t).map(|k| &k.look))
    }


    /// The keys' expression weights at `t` (the interpolated part of [`PreparedCutscene::sample`]).
    pub fn expressions_into(&self, t: f64, out: &mut [[f32; crate::face::Expression::COUNT]; FaceRegion::COUNT]) {
        let n = self.times.len();
        if n == 0 {
            *out = [[0.0; crate::face::Expression::COUNT]; FaceRegion::COUNT];
            return;
        }
        // first key after t; the segment is the one before it
        let next = self.times.partition_point(|&k| k <= t);
        if next == 0 {
            *out = self.poses[0];
            return;
        }
        if next == n {
            *out = self.poses[n - 1];
            return;
        }
        let i = next - 1;
        let fraction = ((t - self.times[i]) / (self.times[next] - self.times[i])) as f32;
        for region in FaceRegion::ALL {
            let r = region.index();
            let u = self.progress(i, region, fraction);
            blend(&self.poses[i][r], &self.poses[next][r], u, &mut out[r]);
        }
    }

    /// Progress of `region` at `fraction` (0..1) of the interval from key `interval` to the next
    /// (for curve views); 0 past the last interval.
    pub fn progress(&self, interval: usize, region: FaceRegion, fraction: f32) -> f32 {
        self.plans.get(interval).map_or(0.0, |p| p[region.index()].progress(fraction, Some(&self.library)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cutscene::{CutsceneKey, LipSyncSource};
    use crate::face::{Expression, MouthShape};
    use crate::timeline::interpolate::{Interpolation, PreparedInterval};

    fn cutscene() -> Cutscene {
        let mut c = Cutscene::new("c.glb");
        c.lip_sync = LipSyncSource::None;
        c.keys.push(CutsceneKey::from_pose(0.5, &FacePose::NEUTRAL));
        let mut happy = CutsceneKey::from_pose(2.0, &FacePose::mixed(Expression::Happy, Expression::Happy, Expression::Surprised));
        happy.left_eye.interpolation = Interpolation::Linear;
        happy.right_eye.interpolation = Interpolation::Paper;
        happy.mouth.interpolation = Interpolation::Learned;
        c.keys.push(happy);
        let mut mixed = CutsceneKey::from_pose(3.0, &FacePose::mixed(Expression::Sad, Expression::Angry, Expression::Happy));
        mixed.mouth.interpolation = Interpolation::Smoothstep;
        c.keys.push(mixed);
        c
    }

    #[test]
    fn sampling_hits_every_key_and_follows_each_regions_interpolator() {
        let library = TransitionLibrary::bundled();
        let prepared = PreparedCutscene::new(cutscene(), 4.0, None, library.clone()).unwrap();
        for key in &prepared.cutscene().keys {
            assert_eq!(prepared.sample(key.time).expressions, key.pose().expressions, "at {}", key.time);
        }
        // held before the first key and after the last
        assert_eq!(prepared.sample(0.0).expressions, prepared.cutscene().keys[0].pose().expressions);
        assert_eq!(prepared.sample(3.7).expressions, prepared.cutscene().keys[2].pose().expressions);
        assert_eq!(prepared.sample(f64::NAN), prepared.sample(0.0));
        assert_eq!(prepared.sample(99.0), prepared.sample(4.0));
        // between keys: each region's own method, as the interpolator computes it
        let keys = &prepared.cutscene().keys;
        let (a, b) = (keys[0].pose(), keys[1].pose());
        for step in 1..30 {
            let f = step as f32 / 30.0;
            let t = 0.5 + 1.5 * f as f64;
            let pose = prepared.sample(t);
            for (region, method) in [
                (FaceRegion::LeftEye, Interpolation::Linear),
                (FaceRegion::RightEye, Interpolation::Paper),
                (FaceRegion::Mouth, Interpolation::Learned),
            ] {
                let shape = interval_shape(region, 1.5, &a, &b);
                let u = PreparedInterval::new(method, &shape, Some(&library)).unwrap().progress(((t - 0.5) / 1.5) as f32);
                let r = region.index();
                let mut expected = [0.0; Expression::COUNT];
                blend(&a.expressions[r], &b.expressions[r], u, &mut expected);
                for e in 0..Expression::COUNT {
                    assert!((pose.expressions[r][e] - expected[e]).abs() < 1e-6, "{region:?} at {t}");
                }
            }
        }
        // the methods really differ in the middle of the interval
        let mid = prepared.sample(1.25);
        let happy = Expression::Happy.index();
        assert!((mid.expressions[0][happy] - 0.5).abs() < 1e-4, "linear is half-way");
        assert!(mid.expressions[2][Expression::Surprised.index()] < 0.45, "learned moves late: {:?}", mid.expressions[2]);
    }

    #[test]
    fn deterministic_with_blinks_and_speech() {
        let mut c = cutscene();
        c.blinks.seed = 11;
        let library = TransitionLibrary::bundled();
        let curve = MouthCurve::from_cues(&crate::lipsync::CueTrack::from_tsv("0.00\tX\n1.00\tD\n1.50\tX\n4.00\tX\n").unwrap()).unwrap();
        let prepared = PreparedCutscene::new(c.clone(), 4.0, Some(Arc::new(curve.clone())), library.clone()).unwrap();
        let again = PreparedCutscene::new(c, 4.0, Some(Arc::new(curve)), library).unwrap();
        assert!(!prepared.blinks().is_empty(), "4 s of blinks at a human rhythm");
        let mut max_blink = 0.0f32;
        for k in 0..400 {
            let t = k as f64 * 0.01;
            let pose = prepared.sample(t);
            assert_eq!(pose, again.sample(t), "same seed, same face at {t}");
            max_blink = max_blink.max(pose.blink[0]);
            assert_eq!(pose.blink[0], pose.blink[1]);
        }
        let peak = prepared.blinks().iter().filter(|b| b.end() < 4.0).map(|b| b.amplitude).fold(0.0f32, f32::max);
        assert!(peak > 0.0 && max_blink > 0.9 * peak, "the eyes close as far as the scheduled blinks: {max_blink} of {peak}");
        // speech from the curve: D at 1.25 s, with full strength; rest at 3 s gives the mouth back
        let speaking = prepared.sample(1.25);
        assert_eq!(speaking.mouth_shapes[MouthShape::D.index()], 1.0);
        assert_eq!(speaking.speech, 1.0);
        assert!(speaking.jaw > 0.9);
        let resting = prepared.sample(3.0);
        assert_eq!(resting.speech, 0.0);
        // blinks off: none
        let mut quiet = cutscene();
        quiet.blinks.enabled = false;
        let prepared = PreparedCutscene::new(quiet, 4.0, None, TransitionLibrary::bundled()).unwrap();
        assert!(prepared.blinks().is_empty());
        assert!((0..40).all(|k| prepared.sample(k as f64 * 0.1).blink == [0.0; 2]));
    }

    #[test]
    fn the_gaze_lane_is_sampled_with_the_pose_and_says_who_owns_the_eyes() {
        use crate::cutscene::{GazeClaim, GazeKey, Look};
        let mut c = cutscene();
        assert!(PreparedCutscene::new(c.clone(), 4.0, None, TransitionLibrary::bundled()).unwrap().gaze().is_none());
        assert_eq!(PreparedCutscene::new(c.clone(), 4.0, None, TransitionLibrary::bundled()).unwrap().sample(1.0).gaze, crate::face::EyeGaze::AHEAD);
        c.gaze.insert_key(GazeKey { time: 1.0, look: Look::Direction { yaw: -12.0, pitch: 6.0 } });
        c.gaze.insert_key(GazeKey { time: 2.0, look: Look::Entity("Player".into()) });
        c.gaze.insert_key(GazeKey { time: 3.0, look: Look::Free });
        let prepared = PreparedCutscene::new(c, 4.0, None, TransitionLibrary::bundled()).unwrap();
        let lane = prepared.gaze().unwrap();
        for k in 0..40 {
            let t = k as f64 * 0.1;
            assert_eq!(prepared.sample(t).gaze, lane.eyes(t));
        }
        let held = prepared.sample(1.8).gaze;
        assert!((held.left[0] * crate::gaze::DEG + 12.0).abs() < 2.5, "{held:?}");
        assert_eq!(prepared.gaze_claim(0.5), GazeClaim::Game);
        assert_eq!(prepared.gaze_claim(1.5), GazeClaim::Lane);
        assert_eq!(prepared.gaze_claim(2.5), GazeClaim::Live);
        assert_eq!(prepared.gaze_claim(3.5), GazeClaim::Game);
        // a gaze key past the end is refused like an expression key
        let mut late = cutscene();
        late.gaze.insert_key(GazeKey { time: 9.0, look: Look::Idle });
        assert!(matches!(PreparedCutscene::new(late, 4.0, None, TransitionLibrary::bundled()), Err(CutsceneError::KeyOutside { .. })));
    }

    #[test]
    fn keys_outside_the_audio_and_empty_cutscenes() {
        assert!(matches!(
            PreparedCutscene::new(cutscene(), 2.5, None, TransitionLibrary::bundled()),
            Err(CutsceneError::KeyOutside { .. })
        ));
        assert!(PreparedCutscene::new(cutscene(), f64::NAN, None, TransitionLibrary::bundled()).is_err());
        let empty = PreparedCutscene::new(Cutscene::new("c.glb"), 1.0, None, TransitionLibrary::bundled()).unwrap();
        assert_eq!(empty.sample(0.5).expressions, FacePose::NEUTRAL.expressions);
        // a library without models cannot plan a learned interval: a typed error, not a panic
        let err = PreparedCutscene::new(cutscene(), 4.0, None, Arc::new(TransitionLibrary::default())).unwrap_err();
        assert!(matches!(err, CutsceneError::Interpolation { .. }), "{err}");
    }
}
