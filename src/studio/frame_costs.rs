//! What the studio costs per frame (feature `studio_profiling`, for `--measure-frames`):
//! [`StudioFrameCosts`] measures its own CPU time with `Instant`: its systems (in `Update`), its
//! UI (the panel functions), the whole egui pass (its UI plus egui's layout), and egui's output
//! processing (tessellation); GPU work is not included. Imports nothing of the studio.

use std::time::{Duration, Instant};

use bevy::prelude::*;

/// One frame's costs, milliseconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameCost {
    /// The studio's systems in `Update` (state clock, requests, syncing the character).
    pub systems: f64,
    /// The studio's panel functions.
    pub ui: f64,
    /// The whole egui pass (the studio's UI and egui's own layout).
    pub egui_pass: f64,
    /// egui's output processing (tessellation).
    pub egui_output: f64,
}

impl FrameCost {
    /// Everything the studio costs on the CPU in one frame: its systems, the egui pass (which
    /// includes its UI) and the tessellation.
    pub fn total(&self) -> f64 {
        self.systems + self.egui_pass + self.egui_output
    }
}

/// Per-frame CPU costs of the studio (see the module docs).
#[derive(Resource, Debug, Default)]
pub struct StudioFrameCosts {
    current: FrameCost,
    pass_start: Option<Instant>,
    output_start: Option<Instant>,
    /// Whether frames are being recorded into `frames`.
    pub recording: bool,
    /// Recorded frames.
    pub frames: Vec<FrameCost>,
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

impl StudioFrameCosts {
    /// Adds time spent in a studio system this frame.
    pub fn add_systems(&mut self, d: Duration) {
        self.current.systems += ms(d);
    }

    /// Adds time spent in the studio's panels this frame.
    pub fn add_ui(&mut self, d: Duration) {
        self.current.ui += ms(d);
    }

    /// Ends a frame: records it when recording, and starts the next.
    pub fn end_frame(&mut self) {
        let frame = std::mem::take(&mut self.current);
        if self.recording {
            self.frames.push(frame);
        }
    }

    /// Mean, median, 95th percentile and largest of one column over the recorded frames.
    pub fn summary(&self, column: impl Fn(&FrameCost) -> f64) -> [f64; 4] {
        let mut values: Vec<f64> = self.frames.iter().map(column).collect();
        if values.is_empty() {
            return [0.0; 4];
        }
        values.sort_by(f64::total_cmp);
        let at = |p: f64| values[((values.len() - 1) as f64 * p).round() as usize];
        [values.iter().sum::<f64>() / values.len() as f64, at(0.5), at(0.95), values[values.len() - 1]]
    }

    /// The recorded frames as a Markdown table.
    pub fn table(&self) -> String {
        let mut out = format!("{} frames, milliseconds of CPU per frame\n\n| part | mean | median | p95 | max |\n|---|---|---|---|---|\n", self.frames.len());
        let rows: [(&str, fn(&FrameCost) -> f64); 5] = [
            ("studio systems (Update)", |f| f.systems),
            ("studio panels (inside the egui pass)", |f| f.ui),
            ("egui pass (panels + egui layout)", |f| f.egui_pass),
            ("egui output (tessellation)", |f| f.egui_output),
            ("total (systems + pass + output)", FrameCost::total),
        ];
        for (name, column) in rows {
            let [mean, median, p95, max] = self.summary(column);
            out.push_str(&format!("| {name} | {mean:.2} | {median:.2} | {p95:.2} | {max:.2} |\n"));
        }
        out
    }
}

pub(crate) fn time_egui_pass_start(mut costs: ResMut<StudioFrameCosts>) {
    costs.pass_start = Some(Instant::now());
}

pub(crate) fn time_egui_pass_end(mut costs: ResMut<StudioFrameCosts>) {
    if let Some(start) = costs.pass_start.take() {
        costs.current.egui_pass += ms(start.elapsed());
    }
}

pub(crate) fn time_output_start(mut costs: ResMut<StudioFrameCosts>) {
    costs.output_start = Some(Instant::now());
}

pub(crate) fn time_output_end(mut costs: ResMut<StudioFrameCosts>) {
    if let Some(start) = costs.output_start.take() {
        costs.current.egui_output += ms(start.elapsed());
    }
}
