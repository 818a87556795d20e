//! Scripted runs of the real app and what the studio costs per frame.
//!
//! [`StudioScript`] drives the studio through the same [`StudioState`] methods the UI calls
//! (open, a stroke on each slot, play, save, screenshot) and exits by itself: the smoke test of
//! `tools/studio_smoke.sh`. Every wait counts frames, never seconds, with a generous budget, so a
//! software renderer that takes seconds for its first frames only makes the run slower. A
//! failure (a step that never completes, a saved file that does not read back) exits with an
//! error and says why.
//!
//! With the feature `studio_profiling`, [`Step::Measure`] records what the studio costs per
//! frame (`super::frame_costs`).

use std::path::PathBuf;
use std::time::Instant;

use bevy::prelude::*;

use crate::cutscene::Cutscene;
use crate::face::{Expression, FaceRegion};
use crate::io::RonDocument;
use crate::runtime::FrameFace;
use crate::sketch::Stroke;
use crate::sketch::profile::canonical_stroke;

#[cfg(feature = "studio_profiling")]
use super::frame_costs::StudioFrameCosts;
use super::resources::StudioStage;
use super::state::{CharacterStatus, StudioRequest, StudioState};
use super::viewport::StudioCamera;

/// A scripted run (see the module docs). Insert it as a resource next to [`super::StudioPlugin`].
#[derive(Resource, Debug)]
pub struct StudioScript {
    steps: Vec<Step>,
    index: usize,
    /// Frames spent on the current step.
    frames_on_step: u32,
    /// Frames since the start.
    frame: u64,
    started: Option<Instant>,
    mark: f64,
}

/// One step of a script.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Until the document, its voice line, the character and the framing are ready (at most
    /// this many frames).
    WaitReady(u32),
    /// A number of frames.
    WaitFrames(u32),
    /// Moves the playhead.
    Seek(f64),
    /// Draws the default profile's stroke for an expression into a region's slot (the canvas
    /// is laid out first), as the canvas does with a pointer stroke.
    Stroke(FaceRegion, Expression),
    /// Plays this many seconds of the timeline (at most `frames` frames), then pauses.
    Play {
        /// Seconds of the timeline.
        seconds: f64,
        /// Frame budget.
        frames: u32,
    },
    /// Selects the key at a time.
    Select(f64),
    /// Saves the document to a file.
    Save(PathBuf),
    /// Checks that a saved file reads back with a key at `time` whose regions show the expressions.
    CheckSaved {
        /// The file.
        path: PathBuf,
        /// The key's time.
        time: f64,
        /// Left eye, right eye, mouth.
        expressions: [Expression; 3],
    },
    /// Saves a screenshot and waits (at most this many frames) for the file.
    Screenshot(PathBuf, u32),
    /// Plays looping and records this many frames of costs, then prints the table.
    #[cfg(feature = "studio_profiling")]
    Measure(usize),
    /// Exits successfully.
    Quit,
}

/// Frames a smoke run may wait for the app to be ready (lavapipe's first frames are slow).
pub const READY_FRAMES: u32 = 3000;

impl StudioScript {
    /// A script of these steps.
    pub fn new(steps: Vec<Step>) -> StudioScript {
        StudioScript { steps, index: 0, frames_on_step: 0, frame: 0, started: None, mark: 0.0 }
    }

    /// The smoke run: wait until ready, a stroke on each slot with the playhead at 1.0 s (a key
    /// there), play one second, save to `save` and check it, show the key, screenshot, quit.
    pub fn smoke(save: PathBuf, screenshot: Option<PathBuf>) -> StudioScript {
        let expressions = [Expression::Happy, Expression::Happy, Expression::Surprised];
        let mut steps = vec![
            Step::WaitReady(READY_FRAMES),
            Step::Seek(1.0),
            Step::WaitFrames(2),
            Step::Stroke(FaceRegion::LeftEye, expressions[0]),
            Step::Stroke(FaceRegion::RightEye, expressions[1]),
            Step::Stroke(FaceRegion::Mouth, expressions[2]),
            Step::WaitFrames(2),
            Step::Play { seconds: 1.0, frames: 2000 },
            Step::Save(save.clone()),
            Step::CheckSaved { path: save, time: 1.0, expressions },
            Step::Seek(1.0),
            Step::Select(1.0),
        ];
        if let Some(shot) = screenshot {
            // a few frames for the face and the panels to settle on the key
            steps.push(Step::WaitFrames(8));
            steps.push(Step::Screenshot(shot, 600));
        }
        steps.push(Step::Quit);
        StudioScript::new(steps)
    }

    /// Measures `frames` frames of playback once ready, then quits.
    #[cfg(feature = "studio_profiling")]
    pub fn measure(frames: usize) -> StudioScript {
        StudioScript::new(vec![Step::WaitReady(READY_FRAMES), Step::WaitFrames(30), Step::Measure(frames), Step::Quit])
    }
}

/// The canonical stroke for `expression`, scaled into a slot of `size` (logical pixels).
pub fn stroke_in_slot(region: FaceRegion, expression: Expression, size: (f32, f32)) -> Stroke {
    let canonical = canonical_stroke(region, expression);
    let scale = ((size.0 - 24.0) / 100.0).min((size.1 - 24.0) / 100.0).max(0.1);
    let (dx, dy) = ((size.0 - 100.0 * scale) / 2.0, (size.1 - 100.0 * scale) / 2.0);
    let mut stroke = Stroke::from_xy(canonical.points.iter().map(|p| (dx + p.x * scale, dy + p.y * scale)));
    // drawn in 0.4 s
    let n = stroke.points.len().max(2) as f32;
    for (i, p) in stroke.points.iter_mut().enumerate() {
        p.t = 0.4 * i as f32 / (n - 1.0);
    }
    stroke
}

fn fail(exit: &mut MessageWriter<AppExit>, why: String) {
    error!("studio script failed: {why}");
    eprintln!("studio script failed: {why}");
    exit.write(AppExit::error());
}

/// Runs the script's current step (first in `StudioSystems::Input`); also ends each frame of
/// cost measurement.
#[allow(clippy::too_many_arguments)]
pub(crate) fn run_script(
    script: Option<ResMut<StudioScript>>,
    mut state: ResMut<StudioState>,
    stage: Res<StudioStage>,
    frames: Query<&FrameFace, With<StudioCamera>>,
    #[cfg(feature = "studio_profiling")] mut costs: ResMut<StudioFrameCosts>,
    mut exit: MessageWriter<AppExit>,
) {
    #[cfg(feature = "studio_profiling")]
    costs.end_frame();
    let Some(mut script) = script else { return };
    let script = &mut *script;
    script.frame += 1;
    let started = *script.started.get_or_insert_with(Instant::now);
    let Some(step) = script.steps.get(script.index).cloned() else { return };
    script.frames_on_step += 1;
    let mut next = true;
    match step {
        Step::WaitReady(budget) => {
            state.poll_jobs();
            let framed = !frames.is_empty() && frames.iter().all(|f| f.framed) && !stage.frame_pending;
            let ready = !state.loading_media()
                && state.prepared().is_some()
                && matches!(state.character_status, CharacterStatus::Ready(_))
                && framed
                && state.ui.slot_rects.iter().all(Option::is_some);
            if let CharacterStatus::Failed(e) = &state.character_status {
                return fail(&mut exit, format!("the character failed to load: {e}"));
            }
            if !ready {
                next = false;
                if script.frames_on_step >= budget {
                    let errors: Vec<&str> = state.errors().collect();
                    return fail(
                        &mut exit,
                        format!(
                            "not ready after {budget} frames (media loading: {}, prepared: {}, character: {:?}, framed: {framed}; errors: {errors:?})",
                            state.loading_media(),
                            state.prepared().is_some(),
                            state.character_status
                        ),
                    );
                }
            } else {
                info!("studio script: ready after {} frames, {:.1} s", script.frame, started.elapsed().as_secs_f64());
            }
        }
        Step::WaitFrames(n) => next = script.frames_on_step >= n,
        Step::Seek(t) => state.seek(t),
        Step::Stroke(region, expression) => {
            let Some(rect) = state.ui.slot_rects[region.index()] else {
                return fail(&mut exit, format!("the {} slot was never laid out", region.name()));
            };
            let stroke = stroke_in_slot(region, expression, (rect.width(), rect.height()));
            match state.sketch_stroke(region, stroke, (rect.min.x, rect.min.y)) {
                Some(r) if r.best() == expression => {}
                Some(r) => return fail(&mut exit, format!("the {} stroke for {} was read as {}", region.name(), expression.name(), r.best().name())),
                None => return fail(&mut exit, format!("the {} stroke was not recognized", region.name())),
            }
        }
        Step::Play { seconds, frames } => {
            if script.frames_on_step == 1 {
                script.mark = state.transport.playhead;
                state.play();
                next = false;
            } else if state.transport.playhead >= script.mark + seconds - 1e-3 || !state.transport.playing && script.frames_on_step > 3 {
                let played = state.transport.playhead - script.mark;
                state.pause();
                info!("studio script: played {played:.2} s in {} frames", script.frames_on_step);
                if played < seconds - 0.05 {
                    return fail(&mut exit, format!("playback stopped after {played:.2} s"));
                }
            } else {
                next = false;
                if script.frames_on_step >= frames {
                    return fail(&mut exit, format!("{seconds} s of playback took more than {frames} frames"));
                }
            }
        }
        Step::Select(t) => state.select_key(Some(super::state::snap_time(t))),
        Step::Save(path) => {
            if !state.save_as(&path) {
                let errors: Vec<&str> = state.errors().collect();
                return fail(&mut exit, format!("saving {} failed: {errors:?}", path.display()));
            }
        }
        Step::CheckSaved { path, time, expressions } => match Cutscene::load(&path) {
            Err(e) => return fail(&mut exit, format!("the saved file does not read back: {e}")),
            Ok(saved) => {
                let Some(i) = saved.key_at(time) else {
                    return fail(&mut exit, format!("the saved file has no key at {time} s"));
                };
                let key = &saved.keys[i];
                for (region, expected) in FaceRegion::ALL.into_iter().zip(expressions) {
                    let r = key.region(region);
                    if r.dominant() != expected || r.stroke.is_none() {
                        return fail(&mut exit, format!("the saved key's {} is {} (stroke kept: {})", region.name(), r.dominant().name(), r.stroke.is_some()));
                    }
                }
                info!("studio script: {} holds the key at {time} s", path.display());
            }
        },
        Step::Screenshot(path, budget) => {
            if script.frames_on_step == 1 {
                let _ = std::fs::remove_file(&path);
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    let _ = std::fs::create_dir_all(dir);
                }
                state.request(StudioRequest::Screenshot(path.clone()));
                next = false;
            } else if path.is_file() && std::fs::metadata(&path).map(|m| m.len() > 0).unwrap_or(false) {
                info!("studio script: screenshot {} after {} frames", path.display(), script.frames_on_step);
            } else {
                next = false;
                if script.frames_on_step >= budget {
                    return fail(&mut exit, format!("the screenshot {} was not written within {budget} frames", path.display()));
                }
            }
        }
        #[cfg(feature = "studio_profiling")]
        Step::Measure(n) => {
            if script.frames_on_step == 1 {
                state.set_looping(true);
                state.play();
                costs.frames.clear();
                costs.recording = true;
                next = false;
            } else if costs.frames.len() >= n {
                costs.recording = false;
                state.pause();
                let table = costs.table();
                println!("{table}");
                info!("studio per-frame cost:\n{table}");
            } else {
                next = false;
            }
        }
        Step::Quit => {
            info!("studio script: done in {} frames, {:.1} s", script.frame, started.elapsed().as_secs_f64());
            state.shutdown();
            exit.write(AppExit::Success);
        }
    }
    if next {
        script.index += 1;
        script.frames_on_step = 0;
    }
}
