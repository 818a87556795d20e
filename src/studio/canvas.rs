//! The sketch canvas: three slots (the character's right eye, its left eye, as they sit on the
//! screen, and the mouth) drawn with the mouse or a pen, and the registration canvas.
//!
//! A stroke keeps every pointer event egui received, in order, not the pointer's position once a
//! frame: a quick smile drawn at a low frame rate is still a smile (the same reason
//! `SketchInputPlugin` reads every window event). egui gives its events no times of their own,
//! so the events of one frame get times spread evenly over that frame. A stroke starts only where
//! the canvas is the topmost layer, so a window over the canvas (a dialog) never draws.

use bevy_egui::egui;

use crate::face::{Expression, FaceRegion};
use crate::sketch::{RecognitionMode, Stroke, StrokePoint};
use crate::sketch::table::table_cell;

use super::memory;
use super::state::{SketchMode, SketchSlot, StudioState};

/// Shortest stroke sent, logical pixels (shorter is a tap).
pub const MIN_STROKE_LENGTH: f32 = 8.0;
/// Least distance between two recorded points, logical pixels.
pub const MIN_STEP: f32 = 1.0;

/// Which canvas a stroke is drawn on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CanvasTarget {
    /// A region's slot of the sketch panel.
    Slot(FaceRegion),
    /// The registration canvas.
    Registration,
}

/// A stroke being drawn.
#[derive(Clone, Debug)]
pub struct StrokeInProgress {
    /// Its canvas.
    pub target: CanvasTarget,
    /// The points so far (canvas coordinates, `t` from the first point).
    pub stroke: Stroke,
    length: f32,
    start_time: f64,
    last_time: f64,
}

impl StrokeInProgress {
    fn new(target: CanvasTarget, at: egui::Vec2, time: f64) -> StrokeInProgress {
        let mut stroke = Stroke::default();
        stroke.points.push(StrokePoint::new(at.x, at.y, 0.0));
        StrokeInProgress { target, stroke, length: 0.0, start_time: time, last_time: time }
    }

    #[expect(clippy::neg_cmp_op_on_partial_ord, reason = "a NaN step must fail the test")]
    fn extend(&mut self, at: egui::Vec2, time: f64) {
        self.last_time = time;
        if let Some(last) = self.stroke.points.last() {
            let step = (at - egui::vec2(last.x, last.y)).length();
            // also skips NaN positions: the comparison is false
            if !(step >= MIN_STEP) || self.stroke.points.len() >= Stroke::MAX_POINTS {
                return;
            }
            self.length += step;
        }
        self.stroke.points.push(StrokePoint::new(at.x, at.y, (time - self.start_time) as f32));
    }
}

fn stroke_id() -> egui::Id {
    egui::Id::new("studio_stroke_in_progress")
}

/// The stroke being drawn on a canvas, if any (kept in egui's memory while the button is down).
pub fn stroke_in_progress(ctx: &egui::Context) -> Option<StrokeInProgress> {
    memory::get::<Option<StrokeInProgress>>(ctx, stroke_id()).flatten()
}

/// Whether a stroke is being drawn (without copying it).
pub fn drawing_a_stroke(ctx: &egui::Context) -> bool {
    memory::peek(ctx, stroke_id(), |d: &Option<StrokeInProgress>| d.is_some())
}

/// Drops the stroke in progress (its canvas went away).
pub fn drop_stroke_in_progress(ctx: &egui::Context) {
    memory::put::<Option<StrokeInProgress>>(ctx, stroke_id(), None);
}

/// A drawing area of `size`: handles the pointer and paints the frame, `label`, the stroke being
/// drawn and `shown` (the stroke it holds). Returns a finished stroke (canvas coordinates) with
/// the canvas's top-left corner in the window.
pub fn stroke_canvas(
    ui: &mut egui::Ui,
    state: &mut StudioState,
    target: CanvasTarget,
    size: egui::Vec2,
    label: &str,
    shown: Option<&Stroke>,
) -> Option<(Stroke, egui::Pos2)> {
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
    match target {
        CanvasTarget::Slot(region) => state.ui.slot_rects[region.index()] = Some(rect),
        CanvasTarget::Registration => state.ui.registration_rect = Some(rect),
    }
    // the slot's clear button sits in its top-right corner: a press there is a click, not a stroke
    let keep_out = (shown.is_some() && matches!(target, CanvasTarget::Slot(_))).then(|| clear_button_rect(rect));
    // the stroke in progress is taken out of egui's memory for this canvas and put back after
    let mut drawing: Option<StrokeInProgress> = memory::take(ui.ctx(), stroke_id());
    let finished = handle_pointer(ui, &mut drawing, target, rect, keep_out);

    // paint
    let visuals = ui.visuals().clone();
    let painter = ui.painter_at(rect);
    let drawing_here = drawing.as_ref().is_some_and(|d| d.target == target);
    let frame_color = if drawing_here || response.hovered() { visuals.selection.stroke.color } else { visuals.widgets.inactive.bg_stroke.color };
    painter.rect_filled(rect, 6.0, visuals.extreme_bg_color);
    painter.rect_stroke(rect, 6.0, egui::Stroke::new(1.0, frame_color), egui::StrokeKind::Inside);
    paint_guide(&painter, rect, target, visuals.widgets.noninteractive.bg_stroke.color);
    painter.text(rect.left_top() + egui::vec2(8.0, 5.0), egui::Align2::LEFT_TOP, label, egui::FontId::proportional(13.0), visuals.weak_text_color());
    let ink = egui::Color32::from_rgb(250, 205, 90);
    if let Some(stroke) = shown {
        let fits = stroke.points.iter().all(|p| p.x >= 0.0 && p.y >= 0.0 && p.x <= rect.width() && p.y <= rect.height());
        if fits {
            paint_stroke(&painter, rect.min, stroke, ink, 2.5);
        } else {
            paint_fitted_stroke(&painter, rect.shrink(14.0), stroke, ink, 2.5);
        }
    }
    if let Some(drawing) = drawing.as_ref().filter(|d| d.target == target) {
        paint_stroke(&painter, rect.min, &drawing.stroke, egui::Color32::WHITE, 2.5);
    }
    memory::put(ui.ctx(), stroke_id(), drawing);
    finished.map(|s| (s, rect.min))
}

/// Feeds this frame's pointer events to the stroke in progress (see the module docs).
fn handle_pointer(
    ui: &egui::Ui,
    drawing: &mut Option<StrokeInProgress>,
    target: CanvasTarget,
    rect: egui::Rect,
    keep_out: Option<egui::Rect>,
) -> Option<Stroke> {
    let (events, now) = ui.input(|i| (i.events.clone(), i.time));
    let pointer_events = events
        .iter()
        .filter(|e| matches!(e, egui::Event::PointerMoved(_) | egui::Event::PointerButton { button: egui::PointerButton::Primary, .. }))
        .count();
    if pointer_events == 0 {
        return None;
    }
    let layer = ui.layer_id();
    let mut finished = None;
    let mut k = 0;
    for event in &events {
        let before = drawing.as_ref().filter(|d| d.target == target).map_or(now, |d| d.last_time);
        match event {
            egui::Event::PointerButton { pos, button: egui::PointerButton::Primary, pressed, .. } => {
                k += 1;
                let t = before + (now - before) * k as f64 / pointer_events as f64;
                if *pressed {
                    if drawing.is_none()
                        && rect.contains(*pos)
                        && !keep_out.is_some_and(|k| k.contains(*pos))
                        && topmost_at(ui, *pos, layer)
                    {
                        *drawing = Some(StrokeInProgress::new(target, *pos - rect.min, now));
                    }
                } else if let Some(mut drawing) = drawing.take_if(|d| d.target == target) {
                    drawing.extend(*pos - rect.min, t);
                    if drawing.length >= MIN_STROKE_LENGTH {
                        finished = Some(drawing.stroke);
                    }
                }
            }
            egui::Event::PointerMoved(pos) => {
                k += 1;
                let t = before + (now - before) * k as f64 / pointer_events as f64;
                if let Some(drawing) = drawing.as_mut().filter(|d| d.target == target) {
                    drawing.extend(*pos - rect.min, t);
                }
            }
            egui::Event::PointerGone => {
                drawing.take_if(|d| d.target == target);
            }
            _ => {}
        }
    }
    finished
}

/// Whether `layer` is the topmost layer at `pos`: no window or popup lies over it. The panels'
/// root `Ui` is on the background layer, which egui does not list as an area.
pub fn topmost_at(ui: &egui::Ui, pos: egui::Pos2, layer: egui::LayerId) -> bool {
    match ui.ctx().layer_id_at(pos) {
        None => layer == egui::LayerId::background(),
        Some(top) => top == layer,
    }
}

/// A faint outline of the feature a slot is for, so strokes land where a face has it.
fn paint_guide(painter: &egui::Painter, rect: egui::Rect, target: CanvasTarget, color: egui::Color32) {
    let c = rect.center();
    let stroke = egui::Stroke::new(1.0, color);
    let (w, h) = (rect.width(), rect.height());
    let region = match target {
        CanvasTarget::Slot(r) => r,
        CanvasTarget::Registration => return,
    };
    let n = 24;
    let curve = |f: &dyn Fn(f32) -> egui::Pos2| -> Vec<egui::Pos2> { (0..=n).map(|i| f(i as f32 / n as f32)).collect() };
    match region {
        FaceRegion::LeftEye | FaceRegion::RightEye => {
            // an almond, with the brow above
            let (ew, eh) = (w * 0.34, h * 0.14);
            let upper = curve(&|s| egui::pos2(c.x - ew + 2.0 * ew * s, c.y + 6.0 - eh * (std::f32::consts::PI * s).sin()));
            let lower = curve(&|s| egui::pos2(c.x - ew + 2.0 * ew * s, c.y + 6.0 + eh * 0.7 * (std::f32::consts::PI * s).sin()));
            painter.add(egui::Shape::line(upper, stroke));
            painter.add(egui::Shape::line(lower, stroke));
            let brow = curve(&|s| egui::pos2(c.x - ew * 1.1 + 2.2 * ew * s, c.y - h * 0.22 - 5.0 * (std::f32::consts::PI * s).sin()));
            painter.add(egui::Shape::line(brow, stroke));
        }
        FaceRegion::Mouth => {
            let mw = w * 0.3;
            let line = curve(&|s| egui::pos2(c.x - mw + 2.0 * mw * s, c.y + 4.0 * (std::f32::consts::PI * s).sin()));
            painter.add(egui::Shape::line(line, stroke));
        }
    }
}

/// Paints a stroke as drawn, offset by `origin`.
pub fn paint_stroke(painter: &egui::Painter, origin: egui::Pos2, stroke: &Stroke, color: egui::Color32, width: f32) {
    let points: Vec<egui::Pos2> = stroke.points.iter().map(|p| origin + egui::vec2(p.x, p.y)).collect();
    if points.len() >= 2 {
        painter.add(egui::Shape::line(points, egui::Stroke::new(width, color)));
    }
}

/// Paints a stroke scaled (keeping its proportions) and centred to fit `rect`.
pub fn paint_fitted_stroke(painter: &egui::Painter, rect: egui::Rect, stroke: &Stroke, color: egui::Color32, width: f32) {
    let mut min = egui::pos2(f32::INFINITY, f32::INFINITY);
    let mut max = egui::pos2(f32::NEG_INFINITY, f32::NEG_INFINITY);
    for p in &stroke.points {
        min = min.min(egui::pos2(p.x, p.y));
        max = max.max(egui::pos2(p.x, p.y));
    }
    if !(min.x.is_finite() && max.x.is_finite()) {
        return;
    }
    let size = (max - min).max(egui::vec2(1e-3, 1e-3));
    let scale = (rect.width() / size.x).min(rect.height() / size.y);
    let offset = rect.center() - (min.to_vec2() + size / 2.0) * scale;
    let points: Vec<egui::Pos2> = stroke.points.iter().map(|p| offset + egui::vec2(p.x, p.y) * scale).collect();
    if points.len() >= 2 {
        painter.add(egui::Shape::line(points, egui::Stroke::new(width, color)));
    }
}

/// The clear button of a slot.
fn clear_button_rect(slot: egui::Rect) -> egui::Rect {
    egui::Rect::from_min_size(slot.right_top() + egui::vec2(-24.0, 4.0), egui::vec2(20.0, 18.0))
}

/// A weight as a percentage, with a decimal under 1 %.
fn percent(w: f32) -> String {
    let p = w * 100.0;
    if p >= 1.0 || p == 0.0 { format!("{p:.0} %") } else { format!("{p:.1} %") }
}

/// What a slot's stroke was read as: the expression and its confidence, then the runner-up.
pub fn recognition_text(slot: &SketchSlot) -> (String, Option<String>) {
    let ranking = slot.ranking();
    match ranking.as_slice() {
        [] => ("neutral".to_string(), None),
        [(e, w)] => (format!("{} {}", e.name(), percent(*w)), None),
        [(e, w), (r, rw), ..] => (format!("{} {}", e.name(), percent(*w)), Some(format!("then {} {}", r.name(), percent(*rw)))),
    }
}

/// The sketch panel: mode, recognition, profile, and the three slots.
pub fn sketch_panel_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.horizontal(|ui| {
        ui.heading("Sketch");
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            let mut mode = state.sketch_mode();
            ui.selectable_value(&mut mode, SketchMode::Pose, "Pose").on_hover_text("strokes preview on the face; Add key puts them on the timeline");
            ui.selectable_value(&mut mode, SketchMode::Keyframe, "Keyframe").on_hover_text("each stroke sets the key at the playhead");
            state.set_sketch_mode(mode);
        });
    });
    ui.horizontal(|ui| {
        ui.label("Profile");
        let active = state.profiles().active_name().to_string();
        let names: Vec<String> = state.profiles().names().map(str::to_string).collect();
        let mut chosen = None;
        egui::ComboBox::from_id_salt("studio_profile").selected_text(&active).width(110.0).show_ui(ui, |ui| {
            for name in &names {
                if ui.selectable_label(*name == active, name).clicked() {
                    chosen = Some(name.clone());
                }
            }
        });
        if let Some(name) = chosen.filter(|n| *n != active) {
            state.switch_profile(&name);
        }
        let mut mode = state.profiles().mode();
        egui::ComboBox::from_id_salt("studio_recognition_mode")
            .selected_text(match mode {
                RecognitionMode::Best => "best",
                RecognitionMode::Paper => "paper",
            })
            .width(64.0)
            .show_ui(ui, |ui| {
                ui.selectable_value(&mut mode, RecognitionMode::Best, "best").on_hover_text("the paper's features plus elastic matching");
                ui.selectable_value(&mut mode, RecognitionMode::Paper, "paper").on_hover_text("the paper's features alone");
            });
        if mode != state.profiles().mode() {
            state.set_recognition_mode(mode);
        }
    });
    ui.add_space(4.0);
    let width = ui.available_width();
    let gap = ui.spacing().item_spacing.x;
    let eye = egui::vec2((width - gap) / 2.0, 96.0);
    // The character faces the viewer: its right eye is on the screen's left.
    ui.horizontal_top(|ui| {
        for region in [FaceRegion::RightEye, FaceRegion::LeftEye] {
            ui.allocate_ui_with_layout(egui::vec2(eye.x, 0.0), egui::Layout::top_down(egui::Align::Min), |ui| {
                ui.set_max_width(eye.x);
                slot_ui(ui, state, region, eye);
            });
        }
    });
    slot_ui(ui, state, FaceRegion::Mouth, egui::vec2(width, 92.0));
    ui.add_space(2.0);
    ui.horizontal(|ui| {
        let t = super::state::snap_time(state.transport.playhead);
        match state.sketch_mode() {
            SketchMode::Keyframe => {
                let on_key = state.cutscene().key_at(t).is_some();
                ui.weak(if on_key { format!("editing the key at {t:.2} s") } else { format!("a stroke adds a key at {t:.2} s") });
            }
            SketchMode::Pose => {
                let any = state.slots().iter().any(|s| s.stroke.is_some());
                if ui.add_enabled(any, egui::Button::new(format!("Add key at {t:.2} s"))).clicked() {
                    state.add_key_from_slots();
                }
            }
        }
    });
}

/// One slot: the canvas (with its clear button) and what its stroke was read as.
fn slot_ui(ui: &mut egui::Ui, state: &mut StudioState, region: FaceRegion, size: egui::Vec2) {
    let shown = state.slots()[region.index()].stroke.clone();
    if let Some((stroke, origin)) = stroke_canvas(ui, state, CanvasTarget::Slot(region), size, region_title(region), shown.as_ref()) {
        state.sketch_stroke(region, stroke, (origin.x, origin.y));
    }
    if shown.is_some()
        && let Some(slot_rect) = state.ui.slot_rects[region.index()]
    {
        let clear = ui.put(clear_button_rect(slot_rect), egui::Button::new("✕").small()).on_hover_text("clear this stroke (the region goes back to neutral)");
        if clear.clicked() {
            state.clear_slot(region);
        }
    }
    let slot = state.slots()[region.index()].clone();
    let dominant = slot.ranking().first().map_or(Expression::Neutral, |r| r.0);
    let hover = match &slot.features {
        Some(f) => format!("the paper's analysis: {} ({} x {})", table_cell(f.coarse, f.detail).label, f.coarse.name(), f.detail.name()),
        None => "no stroke here".to_string(),
    };
    // The text under a slot always takes two rows, whatever it says, so drawing in one slot
    // never moves the others (a stroke in progress would slide off its canvas).
    let rows = 2.0 * ui.spacing().interact_size.y + ui.spacing().item_spacing.y;
    ui.allocate_ui_with_layout(egui::vec2(size.x, rows), egui::Layout::top_down(egui::Align::Min), |ui| {
        ui.set_min_height(rows);
        if slot.stroke.is_some() || slot.from_key {
            let (first, runner_up) = recognition_text(&slot);
            let held = if slot.stroke.is_none() { " (held)" } else { "" };
            ui.label(egui::RichText::new(format!("{first}{held}")).strong().color(expression_color(dominant))).on_hover_text(hover);
            ui.horizontal(|ui| {
                if slot.stroke.is_some() {
                    correction_ui(ui, state, region, &slot);
                }
                if let Some(r) = runner_up {
                    ui.label(egui::RichText::new(r).small().weak());
                }
            });
        } else {
            ui.weak("draw here");
        }
    });
}

/// The slot's result list: every expression with its weight; picking one says what the stroke
/// meant, and it is learned ([`StudioState::correct_slot`]).
fn correction_ui(ui: &mut egui::Ui, state: &mut StudioState, region: FaceRegion, slot: &SketchSlot) {
    let mut chosen = None;
    egui::ComboBox::from_id_salt(("studio_correct", region.index()))
        .selected_text("not right?")
        .width(90.0)
        .show_ui(ui, |ui| {
            for expression in Expression::ALL {
                let label = format!("{} {}", expression.name(), percent(slot.weights[expression.index()]));
                let text = egui::RichText::new(label).color(expression_color(expression));
                if ui.selectable_label(false, text).on_hover_text("this stroke means this: add it to your profile").clicked() {
                    chosen = Some(expression);
                }
            }
        })
        .response
        .on_hover_text("the stroke was read wrong? pick what it means, and your profile learns it (undo takes it back)");
    if let Some(expression) = chosen {
        state.correct_slot(region, expression);
    }
}

/// A colour per expression, used wherever expressions are shown.
pub fn expression_color(expression: Expression) -> egui::Color32 {
    match expression {
        Expression::Neutral => egui::Color32::from_rgb(170, 176, 186),
        Expression::Happy => egui::Color32::from_rgb(250, 200, 80),
        Expression::Sad => egui::Color32::from_rgb(110, 160, 240),
        Expression::Angry => egui::Color32::from_rgb(240, 95, 85),
        Expression::Surprised => egui::Color32::from_rgb(190, 130, 250),
        Expression::Afraid => egui::Color32::from_rgb(120, 210, 190),
        Expression::Disgusted => egui::Color32::from_rgb(150, 200, 90),
    }
}

/// A region's name for titles.
pub fn region_title(region: FaceRegion) -> &'static str {
    match region {
        FaceRegion::LeftEye => "Left eye",
        FaceRegion::RightEye => "Right eye",
        FaceRegion::Mouth => "Mouth",
    }
}

/// One letter per expression, for compact strips.
pub fn expression_initial(expression: Expression) -> &'static str {
    match expression {
        Expression::Neutral => "N",
        Expression::Happy => "H",
        Expression::Sad => "S",
        Expression::Angry => "A",
        Expression::Surprised => "U",
        Expression::Afraid => "F",
        Expression::Disgusted => "D",
    }
}
