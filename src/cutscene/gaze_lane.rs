//! The gaze lane, prepared: the eyes over the whole timeline, simulated once by the look-at
//! stepper of [`crate::gaze::look_at`] with the bundled gaze model, so that sampling is a pure
//! function of time (a bake, the studio and a game show the same eyes) and costs an
//! interpolation. The head is held still (most face characters have no head joint, and a
//! cutscene's head motion is the animator's): the eyes take the whole gaze shift, soft-clamped
//! to the eye-in-head limits learned from capture.
//!
//! The stepper runs at [`GAZE_RATE`] samples per second (fewer for very long timelines, at most
//! [`MAX_GAZE_SAMPLES`]): each key's target is set when the playhead reaches it, so the eyes
//! saccade to it along the main sequence and hold it with the learned drift; the mode is
//! talking while the line's mouth speaks and listening in its pauses. Targets a game follows
//! live ([`Look::Camera`], [`Look::Entity`]) are simulated at their stand-ins
//! ([`GazeLane::stand_in_point`]).

use crate::face::EyeGaze;
use crate::gaze::GazeMode;
use crate::gaze::look_at::{LookAtGaze, LookAtParams, LookTarget};
use crate::lipsync::MouthCurve;

use super::document::{CutsceneError, GazeLane, Look};

/// Samples per second of a prepared gaze lane: a saccade lasts 20-80 ms, so several samples
/// fall inside each one.
pub const GAZE_RATE: f64 = 120.0;

/// Most samples a lane keeps (four floats each): a 24-hour timeline is sampled more coarsely
/// instead of taking gigabytes.
pub const MAX_GAZE_SAMPLES: usize = 1 << 21;

/// Who owns the eyes at a time of a cutscene with a gaze lane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GazeClaim {
    /// The game's own gaze (no key yet, or a [`Look::Free`] key): the cutscene layer does not
    /// claim the eyes.
    Game,
    /// The lane's prepared eyes.
    Lane,
    /// A target the game follows live (the camera, a named entity); the prepared eyes are the
    /// stand-in's.
    Live,
}

impl GazeClaim {
    /// The claim of a key's target.
    pub fn of(look: Option<&Look>) -> GazeClaim {
        match look {
            None | Some(Look::Free) => GazeClaim::Game,
            Some(l) if l.is_live() => GazeClaim::Live,
            Some(_) => GazeClaim::Lane,
        }
    }
}

/// A gaze lane simulated over a timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedGaze {
    /// Samples per second.
    rate: f64,
    /// Per sample: left yaw, left pitch, right yaw, right pitch (radians).
    samples: Vec<[f32; 4]>,
}

impl PreparedGaze {
    /// Simulates `lane` over `duration` seconds; `mouth` (the line's speech) switches between
    /// talking and listening.
    pub fn new(lane: &GazeLane, duration: f64, mouth: Option<&MouthCurve>) -> Result<PreparedGaze, CutsceneError> {
        let rate = GAZE_RATE.min((MAX_GAZE_SAMPLES - 2) as f64 / duration.max(1e-9));
        let count = (duration * rate).ceil() as usize + 2;
        let mut stepper = LookAtGaze::new(crate::gaze::bundled_model(), LookAtParams::default(), lane.seed)
            .map_err(|e| CutsceneError::BadValue { what: format!("the gaze model ({e})"), value: 0.0, range: "the bundled model" })?;
        let dt = (1.0 / rate) as f32;
        let mut samples = Vec::with_capacity(count);
        let mut key = usize::MAX;
        for k in 0..count {
            let t = k as f64 / rate;
            let next = lane.keys.partition_point(|g| g.time <= t);
            if next != key {
                key = next;
                let point = next.checked_sub(1).and_then(|i| lane.stand_in_point(&lane.keys[i].look));
                // validated points are finite, so the stepper takes them
                stepper.set_look_target(point.map(LookTarget::Point)).map_err(|e| CutsceneError::BadValue {
                    what: format!("the gaze target at {t} s ({e})"),
                    value: 0.0,
                    range: "finite",
                })?;
            }
            let talking = mouth.is_some_and(|m| {
                let w = m.weights_at(t);
                w.shapes[..crate::face::MouthShape::X.index()].iter().sum::<f32>() > 0.05
            });
            stepper.set_mode(if talking { GazeMode::Talking } else { GazeMode::Listening });
            let out = stepper.step_with_head(if k == 0 { 0.0 } else { dt }, [0.0; 2]);
            let (l, r) = (out.eyes.left, out.eyes.right);
            samples.push([l[0], l[1], r[0], r[1]]);
        }
        Ok(PreparedGaze { rate, samples })
    }

    /// Samples per second.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    fn at(&self, t: f64) -> [f32; 4] {
        let x = (if t.is_nan() { 0.0 } else { t.max(0.0) }) * self.rate;
        let last = self.samples.len() - 1;
        let i = (x.floor() as usize).min(last);
        let (a, b) = (self.samples[i], self.samples[(i + 1).min(last)]);
        let f = (x - i as f64).clamp(0.0, 1.0) as f32;
        std::array::from_fn(|c| a[c] + (b[c] - a[c]) * f)
    }

    /// Both eyes at `t` seconds (linear between samples).
    pub fn eyes(&self, t: f64) -> EyeGaze {
        let s = self.at(t);
        EyeGaze { left: [s[0], s[1]], right: [s[2], s[3]] }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cutscene::GazeKey;

    fn lane(keys: &[(f64, Look)]) -> GazeLane {
        let mut lane = GazeLane { seed: 9, ..GazeLane::default() };
        for (time, look) in keys {
            lane.insert_key(GazeKey { time: *time, look: look.clone() });
        }
        lane
    }

    #[test]
    fn directions_are_reached_and_held_and_the_lane_is_deterministic() {
        let lane = lane(&[(0.0, Look::Idle), (1.0, Look::Direction { yaw: 15.0, pitch: -8.0 }), (2.5, Look::Camera)]);
        let a = PreparedGaze::new(&lane, 4.0, None).unwrap();
        assert_eq!(a, PreparedGaze::new(&lane, 4.0, None).unwrap(), "same seed, same eyes");
        // held direction: both eyes near 15 deg right, 8 deg up (drift and vergence aside)
        for t in [1.4, 1.8, 2.3] {
            let g = a.eyes(t);
            let yaw = 0.5 * (g.left[0] + g.right[0]) * crate::gaze::DEG;
            let pitch = 0.5 * (g.left[1] + g.right[1]) * crate::gaze::DEG;
            assert!((yaw - 15.0).abs() < 2.5 && (pitch + 8.0).abs() < 2.5, "at {t}: {yaw} {pitch}");
        }
        // the camera, 1.5 m ahead: eyes converge near straight ahead
        let g = a.eyes(3.5);
        assert!(g.left[0].abs() < 0.08 && g.right[0].abs() < 0.08, "{g:?}");
        assert!(g.left[0] > g.right[0], "converging on a near point: left eye turns right, {g:?}");
        // every sample finite, clamped times
        assert!((0..500).all(|k| {
            let g = a.eyes(k as f64 * 0.01);
            g.left.iter().chain(&g.right).all(|v| v.is_finite())
        }));
        assert_eq!(a.eyes(f64::NAN), a.eyes(0.0));
        assert_eq!(a.eyes(99.0), a.eyes(4.0 + 1.0));
        let other = PreparedGaze::new(&GazeLane { seed: 10, ..lane.clone() }, 4.0, None).unwrap();
        assert_ne!(a.eyes(0.5), other.eyes(0.5), "the seed changes the idle wander");
    }

    #[test]
    fn claims_follow_the_key_in_effect() {
        let lane = lane(&[(1.0, Look::Idle), (2.0, Look::Camera), (3.0, Look::Free)]);
        let claim = |t: f64| GazeClaim::of(lane.key_at(t).map(|k| &k.look));
        assert_eq!(claim(0.5), GazeClaim::Game);
        assert_eq!(claim(1.0), GazeClaim::Lane);
        assert_eq!(claim(2.2), GazeClaim::Live);
        assert_eq!(claim(3.2), GazeClaim::Game);
    }

    #[test]
    fn long_timelines_are_sampled_more_coarsely() {
        let lane = lane(&[(0.0, Look::Idle)]);
        let day = PreparedGaze::new(&lane, 86_400.0, None).unwrap();
        assert!(day.samples.len() <= MAX_GAZE_SAMPLES && day.rate() < GAZE_RATE);
    }
}
