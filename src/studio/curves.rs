//! The curves panel (the paper's Fig. 10): over the selected interval, each region's blend weight
//! under the learned, the paper's data-driven and linear interpolation, side by side, with the
//! method the key uses drawn boldest. The plotted weight is the region's expression that changes
//! most between the two keys; its progress comes from the same [`IntervalPlan`] the cutscene
//! plays with, so the curve is what the face does.

use bevy_egui::egui;
use egui_plot::{Line, LineStyle, Plot, VLine};

use crate::face::{Expression, FaceRegion};
use crate::timeline::interpolate::face_pose::interval_shape;
use crate::timeline::interpolate::{Interpolation, IntervalPlan};

use super::canvas::expression_color;
use super::canvas::region_title;
use super::state::StudioState;

/// Samples per curve.
const SAMPLES: usize = 96;

/// One region's curves over an interval.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionCurves {
    /// The region.
    pub region: FaceRegion,
    /// The expression plotted.
    pub expression: Expression,
    /// The method the later key uses for this region.
    pub chosen: Interpolation,
    /// `(method, [time, weight] samples)`.
    pub lines: Vec<(Interpolation, Vec<[f64; 2]>)>,
}

/// The curves of one interval, kept (in egui's memory, by the panel) until the document changes.
#[derive(Clone, Debug, Default)]
pub struct CurvesCache {
    key: Option<(u64, usize)>,
    /// The interval's keys' times.
    pub span: (f64, f64),
    /// Per region.
    pub regions: Vec<RegionCurves>,
}

/// The interval shown: ending at the selected key (or starting at it, for the first key), else
/// the one under the playhead. `i` stands for the interval from key `i` to key `i + 1`.
pub fn selected_interval(state: &StudioState) -> Option<usize> {
    let keys = &state.cutscene().keys;
    if keys.len() < 2 {
        return None;
    }
    if let Some(k) = state.selected_key() {
        return Some(k.saturating_sub(1).min(keys.len() - 2));
    }
    let next = keys.partition_point(|k| k.time <= state.transport.playhead);
    (next > 0 && next < keys.len()).then(|| next - 1)
}

/// Computes the curves of interval `i` of the prepared document.
pub fn interval_curves(state: &StudioState, i: usize) -> Option<CurvesCache> {
    let prepared = state.prepared()?;
    let keys = &prepared.cutscene().keys;
    let (a, b) = (keys.get(i)?, keys.get(i + 1)?);
    let seconds = (b.time - a.time) as f32;
    let (pose_a, pose_b) = (a.pose(), b.pose());
    let library = prepared.library();
    let mut regions = Vec::new();
    for region in FaceRegion::ALL {
        let (row_a, row_b) = (pose_a.expressions[region.index()], pose_b.expressions[region.index()]);
        // the expression that moves most (the neutral column is the origin, not a target); when
        // nothing moves, the one the later key shows
        let change = |e: &Expression| (row_b[e.index()] - row_a[e.index()]).abs();
        let moving = Expression::ALL[1..].iter().copied().filter(|e| change(e) > 1e-4).fold(None, |best: Option<Expression>, e| match best {
            Some(b) if change(&b) >= change(&e) => Some(b),
            _ => Some(e),
        });
        let expression = moving.unwrap_or_else(|| b.region(region).dominant());
        let shape = interval_shape(region, seconds, &pose_a, &pose_b);
        let chosen = b.region(region).interpolation;
        let mut methods = vec![Interpolation::Learned, Interpolation::Paper, Interpolation::Linear];
        if !methods.contains(&chosen) {
            methods.push(chosen);
        }
        let lines = methods
            .into_iter()
            .filter_map(|method| {
                let plan = IntervalPlan::new(method, &shape, Some(library)).ok()?;
                let (wa, wb) = (row_a[expression.index()] as f64, row_b[expression.index()] as f64);
                let points = (0..=SAMPLES)
                    .map(|k| {
                        let f = k as f32 / SAMPLES as f32;
                        let u = plan.progress(f, Some(library)) as f64;
                        [a.time + f as f64 * seconds as f64, (1.0 - u) * wa + u * wb]
                    })
                    .collect();
                Some((method, points))
            })
            .collect();
        regions.push(RegionCurves { region, expression, chosen, lines });
    }
    Some(CurvesCache { key: Some((state.revision(), i)), span: (a.time, b.time), regions })
}

fn method_style(method: Interpolation) -> (egui::Color32, LineStyle) {
    match method {
        Interpolation::Learned => (egui::Color32::from_rgb(255, 170, 60), LineStyle::Solid),
        Interpolation::Paper => (egui::Color32::from_rgb(90, 190, 255), LineStyle::Solid),
        Interpolation::Linear => (egui::Color32::from_gray(170), LineStyle::dashed_dense()),
        Interpolation::Smoothstep => (egui::Color32::from_rgb(170, 230, 120), LineStyle::dotted_dense()),
    }
}

/// The curves panel.
pub fn curves_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    let Some(interval) = selected_interval(state) else {
        ui.weak("Select a key (or put the playhead between two keys) to see how each region moves into it.");
        return;
    };
    // the panel's cache lives in egui's memory (an `Arc`, so reading it each frame copies nothing)
    let id = egui::Id::new("studio_curves_cache");
    let cached: Option<std::sync::Arc<CurvesCache>> = ui.data(|d| d.get_temp(id));
    let cache = match cached.filter(|c| c.key == Some((state.revision(), interval))) {
        Some(c) => c,
        None => match interval_curves(state, interval) {
            Some(c) => {
                let c = std::sync::Arc::new(c);
                ui.data_mut(|d| d.insert_temp(id, c.clone()));
                c
            }
            None => {
                ui.weak("waiting for the document to be prepared...");
                return;
            }
        },
    };
    ui.label(format!("From the key at {:.2} s to the key at {:.2} s", cache.span.0, cache.span.1));
    ui.horizontal(|ui| {
        for method in [Interpolation::Learned, Interpolation::Paper, Interpolation::Linear] {
            let (color, _) = method_style(method);
            let dash = if method == Interpolation::Linear { "- -" } else { "——" };
            ui.label(egui::RichText::new(format!("{dash} {}", method.name())).color(color).small());
        }
        ui.label(egui::RichText::new("(bold: the key's)").small().weak());
    });
    let playhead = state.transport.playhead;
    // Three plots share what is left of the panel: each has a title row (about 26 px with
    // spacing) and the last one its time axis (about 20 px), so all three fit on a 720 px screen.
    let height = ((ui.available_height() - 20.0) / 3.0 - 26.0).clamp(36.0, 120.0);
    for (n, curves) in cache.regions.iter().enumerate() {
        ui.horizontal(|ui| {
            ui.label(egui::RichText::new(region_title(curves.region)).strong());
            ui.label(egui::RichText::new(curves.expression.name()).color(expression_color(curves.expression)));
            ui.weak(format!("key uses {}", curves.chosen.name()));
        });
        let plot = Plot::new(("studio_curves", n))
            .height(height)
            .include_y(0.0)
            .include_y(1.0)
            .include_x(cache.span.0)
            .include_x(cache.span.1)
            .allow_drag(false)
            .allow_zoom(false)
            .allow_scroll(false)
            .allow_boxed_zoom(false)
            .show_axes([n == cache.regions.len() - 1, true])
            .y_axis_min_width(18.0);
        plot.show(ui, |plot_ui| {
            for (method, points) in &curves.lines {
                let (color, style) = method_style(*method);
                let width = if *method == curves.chosen { 3.0 } else { 1.5 };
                plot_ui.line(Line::new(method.name(), points.clone()).color(color).style(style).width(width));
            }
            if (cache.span.0..=cache.span.1).contains(&playhead) {
                plot_ui.vline(VLine::new("", playhead).color(egui::Color32::from_rgb(255, 110, 90)).width(1.0));
            }
        });
    }
}
