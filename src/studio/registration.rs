//! Registration, the paper's per-user step: a guided pass over every expression of each region.
//! The face shows the expression (through the studio's `SketchLayer`), the user draws the stroke
//! they would draw for it, and the pass moves on; a stroke can be taken back ("retry") or an
//! expression skipped. At the end the strokes are the user's own profile, saved atomically under
//! their name and made active, so from then on their strokes are read their way.
//!
//! This file is the pass itself, plain data; `registration_panel` runs it from the studio and
//! draws it. Imports nothing of the studio.

use crate::face::{Expression, FaceRegion};
use crate::sketch::{SketchProfile, Stroke};

/// The name of the profile a first correction creates (when the built-in profile is in use).
pub const CORRECTIONS_PROFILE: &str = "my strokes";

/// What became of one step of the pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepOutcome {
    /// A stroke was registered.
    Registered,
    /// Skipped.
    Skipped,
}

/// A registration pass in progress.
#[derive(Clone, Debug)]
pub struct Registration {
    name: String,
    profile: SketchProfile,
    steps: Vec<(FaceRegion, Expression)>,
    outcomes: Vec<Option<StepOutcome>>,
    index: usize,
}

impl Registration {
    /// A pass for a new profile `name`: every expression of the left eye, the right eye, then the
    /// mouth.
    pub fn new(name: &str) -> Registration {
        let steps: Vec<(FaceRegion, Expression)> =
            FaceRegion::ALL.into_iter().flat_map(|r| Expression::ALL.into_iter().map(move |e| (r, e))).collect();
        Registration { name: name.trim().to_string(), profile: SketchProfile::new(name.trim()), outcomes: vec![None; steps.len()], steps, index: 0 }
    }

    /// The profile's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The step waiting for a stroke (`None` at the end).
    pub fn current(&self) -> Option<(FaceRegion, Expression)> {
        self.steps.get(self.index).copied()
    }

    /// Steps done and the number of steps.
    pub fn progress(&self) -> (usize, usize) {
        (self.index, self.steps.len())
    }

    /// Whether every step is done.
    pub fn at_end(&self) -> bool {
        self.index >= self.steps.len()
    }

    /// The strokes registered so far.
    pub fn profile(&self) -> &SketchProfile {
        &self.profile
    }

    /// What became of each step so far.
    pub fn outcomes(&self) -> &[Option<StepOutcome>] {
        &self.outcomes
    }

    /// Regions without a single registered stroke (a profile needs one per region to read it).
    pub fn empty_regions(&self) -> Vec<FaceRegion> {
        FaceRegion::ALL.into_iter().filter(|r| self.profile.region_templates(*r).next().is_none()).collect()
    }

    pub(crate) fn register(&mut self, stroke: Stroke) -> Result<(), crate::sketch::StrokeError> {
        let Some((region, expression)) = self.current() else { return Ok(()) };
        self.profile.add(region, expression, stroke)?;
        self.outcomes[self.index] = Some(StepOutcome::Registered);
        self.index += 1;
        Ok(())
    }

    pub(crate) fn skip(&mut self) {
        if !self.at_end() {
            self.outcomes[self.index] = Some(StepOutcome::Skipped);
            self.index += 1;
        }
    }

    /// The profile made so far, given up (the pass is over).
    pub fn into_profile(self) -> SketchProfile {
        self.profile
    }

    /// Goes back one step, taking back the stroke registered there.
    pub(crate) fn retry(&mut self) {
        if self.index == 0 {
            return;
        }
        self.index -= 1;
        if self.outcomes[self.index] == Some(StepOutcome::Registered) {
            let (region, expression) = self.steps[self.index];
            if let Some(i) = self.profile.templates.iter().rposition(|t| t.region == region && t.expression == expression) {
                self.profile.templates.remove(i);
            }
        }
        self.outcomes[self.index] = None;
    }
}
