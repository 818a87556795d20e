//! The timeline, as long as the voice line: transport controls, a time ruler, the waveform (the
//! lowest and highest sample of each pixel column), the keys (click to select, drag to move), the
//! gaze lane (where the eyes look: its keys, and the eyes' left-right angle over time; right-click
//! it to add, change or remove a look; Alt+click in the 3D view looks there from the playhead),
//! a lane of the lip-sync mouth shapes, the blinks, and the playhead. Clicking or dragging
//! anywhere but on a key scrubs.

use bevy_egui::egui;

use crate::face::MouthShape;
use crate::lipsync::{Stretch, StretchSource};

use super::canvas::{expression_color, topmost_at};
use super::memory;
use super::state::StudioState;

/// Pixels around a key's centre that grab it.
pub const KEY_GRAB_RADIUS: f32 = 7.0;

/// Lane heights, logical pixels.
const RULER: f32 = 18.0;
const WAVE: f32 = 62.0;
const KEYS: f32 = 30.0;
const GAZE: f32 = 22.0;
const MOUTH: f32 = 22.0;
const BLINKS: f32 = 14.0;
const GAP: f32 = 3.0;
/// Width of the lane names on the left.
const LABELS: f32 = 56.0;

fn geometry_id() -> egui::Id {
    egui::Id::new("studio_timeline_geometry")
}

fn gesture_id() -> egui::Id {
    egui::Id::new("studio_timeline_gesture")
}

fn gaze_menu_id() -> egui::Id {
    egui::Id::new("studio_gaze_menu_at")
}

/// Where the timeline was laid out last frame (for pointing at it: tests, scripted runs).
pub fn timeline_geometry(ctx: &egui::Context) -> Option<TimelineGeometry> {
    memory::get::<Option<TimelineGeometry>>(ctx, geometry_id()).flatten()
}

/// What a press on the timeline started, while the button is down.
pub fn timeline_gesture(ctx: &egui::Context) -> Option<Gesture> {
    memory::get::<Option<Gesture>>(ctx, gesture_id()).flatten()
}

/// Where the timeline was laid out (kept in egui's memory for input mapping and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimelineGeometry {
    /// The time ruler.
    pub ruler: egui::Rect,
    /// The waveform lane.
    pub wave: egui::Rect,
    /// The keys lane.
    pub keys: egui::Rect,
    /// The gaze lane.
    pub gaze: egui::Rect,
    /// The lip-sync lane.
    pub mouth: egui::Rect,
    /// The blinks lane.
    pub blinks: egui::Rect,
    /// The timeline's length, seconds.
    pub duration: f64,
}

impl TimelineGeometry {
    /// The x of `t` seconds.
    pub fn x_of(&self, t: f64) -> f32 {
        let f = if self.duration > 0.0 { (t / self.duration) as f32 } else { 0.0 };
        self.wave.left() + f.clamp(0.0, 1.0) * self.wave.width()
    }

    /// The time at `x`, clamped to the timeline.
    pub fn time_at(&self, x: f32) -> f64 {
        let f = ((x - self.wave.left()) / self.wave.width().max(1.0)).clamp(0.0, 1.0);
        f as f64 * self.duration
    }

    /// Where the key at `t` is drawn.
    pub fn key_pos(&self, t: f64) -> egui::Pos2 {
        egui::pos2(self.x_of(t), self.keys.center().y)
    }

    /// Everything from the ruler to the blinks.
    pub fn lanes(&self) -> egui::Rect {
        self.ruler.union(self.blinks)
    }
}

/// What a press on the timeline started.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Gesture {
    /// Moving the playhead.
    Scrub,
    /// Dragging a key (the state tracks which).
    DragKey,
}

/// The transport row above the lanes.
fn transport_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.horizontal(|ui| {
        if ui.button("⏮").on_hover_text("to the start (Home)").clicked() {
            state.seek(0.0);
        }
        let playing = state.transport.playing;
        if ui.button(if playing { "⏸ Pause" } else { "▶ Play" }).on_hover_text("play or pause (Space)").clicked() {
            state.toggle_play();
        }
        let mut looping = state.transport.looping;
        if ui.toggle_value(&mut looping, "🔁 Loop").on_hover_text("loop playback (L)").changed() {
            state.set_looping(looping);
        }
        ui.label(egui::RichText::new(format!("{:6.2} / {:.2} s", state.transport.playhead, state.duration())).monospace().size(15.0));
        ui.separator();
        let mut blinks = state.cutscene().blinks.enabled;
        if ui.checkbox(&mut blinks, "Blinks").on_hover_text("the blink layer, at the rhythm learned from capture").changed() {
            state.set_blinks(blinks);
        }
        ui.separator();
        let keys = state.cutscene().keys.len();
        ui.weak(format!("{keys} key{}", if keys == 1 { "" } else { "s" }));
        if state.loading_media() {
            ui.separator();
            ui.spinner();
            ui.weak("analysing the voice line...");
        }
    });
}

/// The timeline panel.
pub fn timeline_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    transport_ui(ui, state);
    ui.add_space(2.0);
    let width = ui.available_width();
    let height = RULER + WAVE + KEYS + GAZE + MOUTH + BLINKS + 5.0 * GAP;
    let (rect, _response) = ui.allocate_exact_size(egui::vec2(width, height), egui::Sense::click_and_drag());
    let lanes_x = rect.left() + LABELS..=rect.right() - 8.0;
    let lane = |top: f32, h: f32| egui::Rect::from_x_y_ranges(lanes_x.clone(), top..=top + h);
    let mut y = rect.top();
    let ruler = lane(y, RULER);
    y += RULER + GAP;
    let wave = lane(y, WAVE);
    y += WAVE + GAP;
    let keys = lane(y, KEYS);
    y += KEYS + GAP;
    let gaze = lane(y, GAZE);
    y += GAZE + GAP;
    let mouth = lane(y, MOUTH);
    y += MOUTH + GAP;
    let blinks = lane(y, BLINKS);
    let geometry = TimelineGeometry { ruler, wave, keys, gaze, mouth, blinks, duration: state.duration() };
    memory::put(ui.ctx(), geometry_id(), Some(geometry));

    handle_input(ui, state, &geometry);
    gaze_menu(ui, state, &geometry);

    let painter = ui.painter_at(rect);
    let visuals = ui.visuals().clone();
    let lane_fill = visuals.extreme_bg_color;
    let weak = visuals.weak_text_color();
    let label_font = egui::FontId::proportional(12.0);
    for (r, name) in [(wave, "Voice"), (keys, "Keys"), (gaze, "Gaze"), (mouth, "Mouth"), (blinks, "Blinks")] {
        painter.rect_filled(r, 3.0, lane_fill);
        painter.text(egui::pos2(rect.left() + 4.0, r.center().y), egui::Align2::LEFT_CENTER, name, label_font.clone(), weak);
    }
    paint_ruler(&painter, &geometry, weak);
    paint_waveform(&painter, state, &geometry);
    paint_gaze_lane(ui, &painter, state, &geometry);
    paint_mouth_lane(&painter, state, &geometry);
    paint_script_stretches(ui, &painter, state, &geometry);
    paint_blinks(&painter, state, &geometry);
    paint_keys(ui, &painter, state, &geometry);
    // the playhead over every lane
    let x = geometry.x_of(state.transport.playhead);
    let accent = egui::Color32::from_rgb(255, 110, 90);
    painter.line_segment([egui::pos2(x, ruler.top()), egui::pos2(x, blinks.bottom())], egui::Stroke::new(2.0, accent));
    painter.add(egui::Shape::convex_polygon(
        vec![egui::pos2(x - 6.0, ruler.top()), egui::pos2(x + 6.0, ruler.top()), egui::pos2(x, ruler.top() + 8.0)],
        accent,
        egui::Stroke::NONE,
    ));
}

/// Presses, drags and releases on the lanes (see the module docs), read from the frame's pointer
/// events in order, as the sketch canvas reads strokes: a click whose press and release fall in
/// one frame (a quick click at a low frame rate) still scrubs or selects, and a drag still ends
/// where it was released.
fn handle_input(ui: &egui::Ui, state: &mut StudioState, geometry: &TimelineGeometry) {
    let layer = ui.layer_id();
    let mut gesture: Option<Gesture> = memory::take(ui.ctx(), gesture_id());
    let events: Vec<egui::Event> = ui.input(|i| {
        i.events
            .iter()
            .filter(|e| matches!(e, egui::Event::PointerMoved(_) | egui::Event::PointerButton { button: egui::PointerButton::Primary, .. }))
            .cloned()
            .collect()
    });
    for event in events {
        match event {
            egui::Event::PointerButton { pos, pressed: true, .. }
                if gesture.is_none()
                    && geometry.lanes().expand2(egui::vec2(0.0, 2.0)).contains(pos)
                    && topmost_at(ui, pos, layer) =>
            {
                press(state, &mut gesture, geometry, pos);
            }
            egui::Event::PointerMoved(pos) => follow(state, gesture, geometry, pos),
            egui::Event::PointerButton { pos, pressed: false, .. } => {
                follow(state, gesture, geometry, pos);
                release(state, &mut gesture);
            }
            _ => {}
        }
    }
    // A release egui never reported (the pointer left the window): end the gesture.
    if gesture.is_some() && !ui.input(|i| i.pointer.primary_down()) {
        release(state, &mut gesture);
    }
    memory::put(ui.ctx(), gesture_id(), gesture);
}

/// A press at `at`: on a key it grabs (and selects) the key, elsewhere it scrubs there.
fn press(state: &mut StudioState, gesture: &mut Option<Gesture>, geometry: &TimelineGeometry, at: egui::Pos2) {
    let near = nearest_key(state, geometry, at);
    if let Some(t) = near.filter(|_| geometry.keys.contains(at)) {
        state.begin_key_drag(t);
        *gesture = Some(Gesture::DragKey);
    } else {
        if geometry.keys.contains(at) {
            state.select_key(None);
        }
        state.seek(geometry.time_at(at.x));
        *gesture = Some(Gesture::Scrub);
    }
}

/// The pointer at `at` during a gesture.
fn follow(state: &mut StudioState, gesture: Option<Gesture>, geometry: &TimelineGeometry, at: egui::Pos2) {
    match gesture {
        Some(Gesture::Scrub) => {
            let t = geometry.time_at(at.x);
            if (t - state.transport.playhead).abs() > 1e-9 {
                state.seek(t);
            }
        }
        Some(Gesture::DragKey) => state.drag_key(geometry.time_at(at.x)),
        None => {}
    }
}

/// The end of a gesture.
fn release(state: &mut StudioState, gesture: &mut Option<Gesture>) {
    if *gesture == Some(Gesture::DragKey) {
        state.end_key_drag();
    }
    *gesture = None;
}

/// The time among `times` whose x is nearest to `at`, within the grab radius.
fn nearest_time(times: impl Iterator<Item = f64>, geometry: &TimelineGeometry, at: egui::Pos2) -> Option<f64> {
    times
        .map(|t| (t, (geometry.x_of(t) - at.x).abs()))
        .filter(|(_, d)| *d <= KEY_GRAB_RADIUS)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(t, _)| t)
}

/// The key nearest to `at` within the grab radius.
fn nearest_key(state: &StudioState, geometry: &TimelineGeometry, at: egui::Pos2) -> Option<f64> {
    nearest_time(state.cutscene().keys.iter().map(|k| k.time), geometry, at)
}

fn paint_ruler(painter: &egui::Painter, g: &TimelineGeometry, color: egui::Color32) {
    if g.duration <= 0.0 {
        return;
    }
    let px_per_second = g.wave.width() as f64 / g.duration;
    let step = [0.1, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 60.0].into_iter().find(|s| s * px_per_second >= 60.0).unwrap_or(120.0);
    let minor = step / 5.0;
    let mut k = 0;
    loop {
        let t = k as f64 * minor;
        if t > g.duration + 1e-9 {
            break;
        }
        let x = g.x_of(t);
        let major = k % 5 == 0;
        let h = if major { g.ruler.height() * 0.55 } else { g.ruler.height() * 0.25 };
        painter.line_segment([egui::pos2(x, g.ruler.bottom() - h), egui::pos2(x, g.ruler.bottom())], egui::Stroke::new(1.0, color));
        if major {
            painter.text(
                egui::pos2(x + 3.0, g.ruler.top()),
                egui::Align2::LEFT_TOP,
                if step < 1.0 { format!("{t:.1}") } else { format!("{t:.0} s") },
                egui::FontId::proportional(11.0),
                color,
            );
        }
        k += 1;
    }
}

fn paint_waveform(painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    let Some(peaks) = state.peaks() else {
        let text = if state.cutscene().audio.is_some() { "reading the voice line..." } else { "no voice line: File > Open audio" };
        painter.text(g.wave.center(), egui::Align2::CENTER_CENTER, text, egui::FontId::proportional(12.0), egui::Color32::GRAY);
        return;
    };
    let color = egui::Color32::from_rgb(95, 175, 230);
    let mid = g.wave.center().y;
    let half = g.wave.height() * 0.48;
    let mut mesh = egui::Mesh::default();
    let columns = g.wave.width().floor() as usize;
    for c in 0..columns {
        let x = g.wave.left() + c as f32;
        let (lo, hi) = peaks.range(g.time_at(x), g.time_at(x + 1.0));
        let (lo, hi) = (lo.clamp(-1.0, 1.0), hi.clamp(-1.0, 1.0));
        // at least one pixel, so silence still draws a line
        let top = (mid - hi * half).min(mid - 0.5);
        let bottom = (mid - lo * half).max(mid + 0.5);
        mesh.add_colored_rect(egui::Rect::from_min_max(egui::pos2(x, top), egui::pos2(x + 1.0, bottom)), color);
    }
    painter.add(egui::Shape::mesh(mesh));
}

/// A colour per mouth shape (rest is dim).
fn shape_color(shape: MouthShape) -> egui::Color32 {
    let i = shape.index() as f32;
    if shape == MouthShape::X {
        return egui::Color32::from_gray(60);
    }
    egui::ecolor::Hsva::new(i / 8.0, 0.55, 0.8, 1.0).into()
}

fn paint_mouth_lane(painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    let Some(curve) = state.media().and_then(|m| m.mouth.as_ref()) else {
        let text = if state.loading_media() { "" } else { "no lip-sync" };
        painter.text(g.mouth.center(), egui::Align2::CENTER_CENTER, text, egui::FontId::proportional(11.0), egui::Color32::GRAY);
        return;
    };
    // runs of the dominant shape, one decision per pixel column
    let columns = g.mouth.width().floor() as usize;
    let mut run: Option<(MouthShape, f32)> = None;
    let flush = |shape: MouthShape, from: f32, to: f32| {
        let r = egui::Rect::from_x_y_ranges(from..=to, g.mouth.y_range()).shrink2(egui::vec2(0.0, 2.0));
        painter.rect_filled(r, 2.0, shape_color(shape));
        if to - from >= 11.0 && shape != MouthShape::X {
            painter.text(r.center(), egui::Align2::CENTER_CENTER, shape.letter(), egui::FontId::monospace(11.0), egui::Color32::BLACK);
        }
    };
    for c in 0..=columns {
        let x = g.mouth.left() + c as f32;
        let shape = if c == columns {
            None
        } else {
            let w = curve.weights_at(g.time_at(x + 0.5));
            let (best, weight) = MouthShape::ALL
                .into_iter()
                .map(|s| (s, w.shapes[s.index()]))
                .fold((MouthShape::X, 0.0f32), |a, b| if b.1 > a.1 { b } else { a });
            Some(if weight > 0.3 { best } else { MouthShape::X })
        };
        match (run, shape) {
            (Some((s, _)), Some(n)) if s == n => {}
            (Some((s, from)), _) => {
                flush(s, from, x);
                run = shape.map(|n| (n, x));
            }
            (None, Some(n)) => run = Some((n, x)),
            (None, None) => {}
        }
    }
}

/// The strip along the mouth lane's foot where the line has a script: which stretches followed
/// it (green) and which kept the analysis without it (orange), with the reason on hover.
fn paint_script_stretches(ui: &egui::Ui, painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    let Some(media) = state.media() else { return };
    if media.stretches.is_empty() {
        return;
    }
    let strip = script_strip(g);
    let script_color = egui::Color32::from_rgb(90, 190, 120);
    let fallback_color = egui::Color32::from_rgb(235, 140, 60);
    for s in &media.stretches {
        let r = egui::Rect::from_x_y_ranges(g.x_of(s.start)..=g.x_of(s.end).max(g.x_of(s.start) + 1.0), strip.y_range());
        let color = if s.source == StretchSource::Script { script_color } else { fallback_color };
        painter.rect_filled(r, 0.0, color);
    }
    let response = ui.interact(strip, ui.id().with("script_stretches"), egui::Sense::hover());
    if let Some(at) = response.hover_pos() {
        let t = g.time_at(at.x);
        if let Some(s) = media.stretches.iter().find(|s| s.start <= t && t < s.end).or(media.stretches.last()) {
            response.on_hover_text(describe_stretch(s));
        }
    }
}

/// The rectangle of the script strip: the mouth lane's lowest 5 px.
pub fn script_strip(g: &TimelineGeometry) -> egui::Rect {
    egui::Rect::from_x_y_ranges(g.mouth.x_range(), g.mouth.bottom() - 5.0..=g.mouth.bottom())
}

/// A stretch in words, for its hover text.
pub fn describe_stretch(s: &Stretch) -> String {
    match s.source {
        StretchSource::Script => {
            format!("{:.2}-{:.2} s ({:.1} s of speech): the mouth follows the script", s.start, s.end, s.speech)
        }
        StretchSource::Fallback(reason) => format!(
            "{:.2}-{:.2} s ({:.1} s of speech): fell back to the analysis without the script: {}",
            s.start,
            s.end,
            s.speech,
            reason.describe()
        ),
    }
}

/// The gaze lane's right-click menu: look at the camera, wander, straight ahead, give the eyes
/// back to the game, or remove the key under the pointer.
fn gaze_menu(ui: &mut egui::Ui, state: &mut StudioState, g: &TimelineGeometry) {
    use crate::cutscene::Look;
    let response = ui.interact(g.gaze, ui.id().with("gaze_lane"), egui::Sense::click());
    if response.secondary_clicked()
        && let Some(pos) = response.interact_pointer_pos()
    {
        let at = nearest_gaze_key(state, g, pos).unwrap_or_else(|| g.time_at(pos.x));
        memory::put(ui.ctx(), gaze_menu_id(), Some(at));
    }
    let response = response.on_hover_text("where the eyes look: right-click to add a look, Alt+click the 3D view to look there");
    response.context_menu(|ui| {
        let Some(t) = memory::get::<Option<f64>>(ui.ctx(), gaze_menu_id()).flatten() else { return };
        let existing = state.cutscene().gaze.keys.iter().find(|k| k.time == t).map(|k| k.look.clone());
        ui.label(match &existing {
            Some(look) => format!("look at {t:.2} s: {}", look.label()),
            None => format!("look from {t:.2} s"),
        });
        ui.separator();
        for (text, look) in [
            ("👁 At the camera", Look::Camera),
            ("〰 Wander (idle)", Look::Idle),
            ("⬆ Straight ahead", Look::Direction { yaw: 0.0, pitch: 0.0 }),
            ("🎮 Free (the game's gaze)", Look::Free),
        ] {
            if ui.button(text).clicked() {
                state.set_gaze_key(t, look);
                ui.close();
            }
        }
        if existing.is_some() && ui.button("🗑 Remove this look").clicked() {
            state.remove_gaze_key(t);
            ui.close();
        }
    });
}

/// The gaze key nearest to `at` within the grab radius.
fn nearest_gaze_key(state: &StudioState, g: &TimelineGeometry, at: egui::Pos2) -> Option<f64> {
    nearest_time(state.cutscene().gaze.keys.iter().map(|k| k.time), g, at)
}

/// The gaze lane: the eyes' left-right angle (up is the character's right) where the lane owns
/// the eyes, and a marker per key with its target.
fn paint_gaze_lane(ui: &egui::Ui, painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    let lane = &state.cutscene().gaze;
    if lane.is_empty() {
        let text = "eyes: the game's (right-click to add a look)";
        painter.text(g.gaze.left_center() + egui::vec2(6.0, 0.0), egui::Align2::LEFT_CENTER, text, egui::FontId::proportional(10.0), egui::Color32::GRAY);
        return;
    }
    if let Some(gaze) = state.prepared().and_then(|p| p.gaze()) {
        let mid = g.gaze.center().y;
        let half = g.gaze.height() * 0.45;
        // ±30° fills the lane
        let y_of = |yaw: f32| mid - (yaw * crate::gaze::DEG / 30.0).clamp(-1.0, 1.0) * half;
        let columns = g.gaze.width().floor() as usize;
        let points: Vec<egui::Pos2> = (0..=columns)
            .map(|c| {
                let x = g.gaze.left() + c as f32;
                let e = gaze.eyes(g.time_at(x));
                egui::pos2(x, y_of(0.5 * (e.left[0] + e.right[0])))
            })
            .collect();
        painter.add(egui::Shape::line(points, egui::Stroke::new(1.2, egui::Color32::from_rgb(200, 170, 240))));
    }
    let hover = ui.input(|i| i.pointer.hover_pos());
    for key in &lane.keys {
        let c = egui::pos2(g.x_of(key.time), g.gaze.center().y);
        let color = match key.look {
            crate::cutscene::Look::Free => egui::Color32::from_gray(120),
            crate::cutscene::Look::Idle => egui::Color32::from_rgb(140, 200, 255),
            _ => egui::Color32::from_rgb(235, 200, 90),
        };
        painter.circle(c, 5.0, color, egui::Stroke::new(1.0, egui::Color32::from_gray(30)));
        if let Some(h) = hover
            && (h - c).length() <= KEY_GRAB_RADIUS + 2.0
        {
            let text = format!("{:.3} s: look {}", key.time, key.look.label());
            painter.text(egui::pos2(c.x, g.gaze.top() - 1.0), egui::Align2::CENTER_BOTTOM, text, egui::FontId::proportional(11.0), ui.visuals().strong_text_color());
        }
    }
}

fn paint_blinks(painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    if !state.cutscene().blinks.enabled {
        painter.text(g.blinks.left_center() + egui::vec2(6.0, 0.0), egui::Align2::LEFT_CENTER, "off", egui::FontId::proportional(10.0), egui::Color32::GRAY);
        return;
    }
    let Some(prepared) = state.prepared() else { return };
    let color = egui::Color32::from_rgb(160, 200, 160);
    for blink in prepared.blinks() {
        let (a, b) = (g.x_of(blink.start as f64), g.x_of(blink.end() as f64));
        let r = egui::Rect::from_x_y_ranges(a..=b.max(a + 2.0), g.blinks.y_range()).shrink2(egui::vec2(0.0, 3.0));
        painter.rect_filled(r, 2.0, color.gamma_multiply(blink.amplitude.clamp(0.3, 1.0)));
    }
}

fn paint_keys(ui: &egui::Ui, painter: &egui::Painter, state: &StudioState, g: &TimelineGeometry) {
    let selected = state.selected_time();
    let hover = ui.input(|i| i.pointer.hover_pos());
    for key in &state.cutscene().keys {
        let c = g.key_pos(key.time);
        let is_selected = selected == Some(key.time);
        let r = if is_selected { 9.0 } else { 7.0 };
        let diamond = vec![c + egui::vec2(0.0, -r), c + egui::vec2(r, 0.0), c + egui::vec2(0.0, r), c + egui::vec2(-r, 0.0)];
        let fill = expression_color(key.mouth.dominant());
        let outline = if is_selected { egui::Stroke::new(2.0, egui::Color32::WHITE) } else { egui::Stroke::new(1.0, egui::Color32::from_gray(30)) };
        painter.add(egui::Shape::convex_polygon(diamond, fill, outline));
        // the eyes' expressions as two dots above the diamond
        for (dx, region) in [(-4.0, &key.right_eye), (4.0, &key.left_eye)] {
            painter.circle_filled(c + egui::vec2(dx, -r - 4.0), 2.5, expression_color(region.dominant()));
        }
        if let Some(h) = hover
            && (h - c).length() <= KEY_GRAB_RADIUS + 2.0
        {
            let describe = |r: &crate::cutscene::RegionKey| r.dominant().name();
            let text = format!(
                "{:.3} s: left eye {}, right eye {}, mouth {}",
                key.time,
                describe(&key.left_eye),
                describe(&key.right_eye),
                describe(&key.mouth)
            );
            painter.text(
                egui::pos2(c.x, g.keys.top() - 2.0),
                egui::Align2::CENTER_BOTTOM,
                text,
                egui::FontId::proportional(11.0),
                ui.visuals().strong_text_color(),
            );
        }
    }
}
