//! The Bevy side of blinks (feature `bevy`): [`AutoBlink`] writes a character's [`BlinkLayer`]
//! from the blink timing learned from capture ([`BlinkGenerator`], beside it in `blink.rs`),
//! reproducible from a seed, and [`AutoBlinkPlugin`] runs it. Blinks are measured in capture
//! (`crate::capture`), generated here, and written through the face runtime's layer; the
//! runtime does not know them.

use bevy::prelude::*;

use super::blink::{BlinkGenerator, ScheduledBlink};
use super::library::TransitionLibrary;
use crate::runtime::{BlinkLayer, FaceSystems};

/// Procedural blinks: registers [`AutoBlink`] and drives it in [`FaceSystems::Layers`]. Part of
/// [`SketchFacePlugin`](crate::SketchFacePlugin).
#[derive(Default)]
pub struct AutoBlinkPlugin;

impl Plugin for AutoBlinkPlugin {
    fn build(&self, app: &mut App) {
        app.register_type::<AutoBlink>().add_systems(PostUpdate, drive_auto_blinks.in_set(FaceSystems::Layers));
    }
}

/// Seconds of blinks scheduled at a time; the next window is drawn from the seed and its index.
const WINDOW_SECONDS: f32 = 60.0;

/// Blinks a character's eyes at the rhythm learned from capture. Requires a [`BlinkLayer`].
#[derive(Component, Clone, Debug, Reflect)]
#[reflect(Component, Clone, Debug)]
#[require(BlinkLayer)]
pub struct AutoBlink {
    /// Seconds since the blinking started (advanced by `Time`).
    pub time: f32,
    /// Whether the clock advances.
    pub playing: bool,
    #[reflect(ignore)]
    generator: Option<BlinkGenerator>,
    #[reflect(ignore)]
    window: Option<(u32, Vec<ScheduledBlink>)>,
    seed: u64,
}

impl AutoBlink {
    /// Blinks with the bundled library's timing; the same seed gives the same blinks.
    pub fn new(seed: u64) -> AutoBlink {
        let timing = TransitionLibrary::bundled().blink.clone();
        AutoBlink { time: 0.0, playing: true, generator: timing.map(|t| BlinkGenerator::new(t, seed)), window: None, seed }
    }

    /// Blinks with the given generator (a game's own timing).
    pub fn with_generator(generator: BlinkGenerator) -> AutoBlink {
        AutoBlink { time: 0.0, playing: true, generator: Some(generator), window: None, seed: 0 }
    }

    /// The blink weight at the current time (0 when the library has no blink timing).
    fn weight(&mut self) -> f32 {
        let Some(generator) = &self.generator else { return 0.0 };
        let index = (self.time / WINDOW_SECONDS).floor().max(0.0) as u32;
        if self.window.as_ref().is_none_or(|(i, _)| *i != index) {
            let windowed = BlinkGenerator::new(generator.timing().clone(), self.seed ^ (u64::from(index) << 32));
            self.window = Some((index, windowed.schedule(WINDOW_SECONDS)));
        }
        let (_, schedule) = self.window.as_ref().expect("window set above");
        BlinkGenerator::weight_at(schedule, self.time - index as f32 * WINDOW_SECONDS)
    }
}

impl Default for AutoBlink {
    fn default() -> Self {
        AutoBlink::new(0)
    }
}

/// Advances every [`AutoBlink`] and writes both eyes' blink into its [`BlinkLayer`] (marking it
/// changed only when the weight changes, so open eyes cost no re-evaluation).
pub fn drive_auto_blinks(time: Res<Time>, mut blinkers: Query<(&mut AutoBlink, &mut BlinkLayer)>) {
    for (mut blinker, mut layer) in &mut blinkers {
        if blinker.playing {
            blinker.time += time.delta_secs();
        }
        let weight = blinker.weight();
        if layer.pose.blink != [weight; 2] {
            layer.pose.blink = [weight; 2];
        }
    }
}
