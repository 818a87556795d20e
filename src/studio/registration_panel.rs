//! The registration pass in the studio: the [`StudioState`] methods that start, feed and finish
//! it (and correct a slot's reading into the user's profile), the panel that guides it, and the
//! classification table window (the paper's Fig. 5): where each stroke of the active profile
//! falls, its coarse shape (rows) and detail (columns), as the paper's analysis reads it
//! ([`crate::sketch::analyze`]).

use bevy_egui::egui;

use crate::face::{Expression, FaceRegion};
use crate::sketch::{CLASSIFICATION_TABLE, CoarseClass, DetailClass, Stroke};

use super::canvas::{self, CanvasTarget, expression_initial, region_title};
use super::memory;
use super::profiles::valid_profile_name;
use super::registration::{CORRECTIONS_PROFILE, Registration};
use super::state::StudioState;

impl StudioState {
    /// Starts a registration pass for a new profile `name`.
    pub fn start_registration(&mut self, name: &str) -> bool {
        if !valid_profile_name(name) {
            self.error(format!(
                "\"{name}\" cannot be a profile name: use letters, digits, spaces, - or _ (and not \"{}\")",
                super::profiles::DEFAULT_PROFILE
            ));
            return false;
        }
        self.registration = Some(Registration::new(name));
        true
    }

    /// The user's stroke for the current step; the pass moves on (and finishes after the last).
    pub fn register_stroke(&mut self, stroke: Stroke) {
        let Some(registration) = &mut self.registration else { return };
        if let Err(e) = registration.register(stroke) {
            self.error(format!("that stroke cannot be registered ({e}); draw it again"));
            return;
        }
        self.finish_registration_if_done();
    }

    /// Skips the current step.
    pub fn registration_skip(&mut self) {
        if let Some(registration) = &mut self.registration {
            registration.skip();
        }
        self.finish_registration_if_done();
    }

    /// Goes back one step to draw it again.
    pub fn registration_retry(&mut self) {
        if let Some(registration) = &mut self.registration {
            registration.retry();
        }
    }

    /// Stops the pass without saving.
    pub fn cancel_registration(&mut self) {
        if self.registration.take().is_some() {
            self.info("registration cancelled; nothing was saved");
        }
    }

    fn finish_registration_if_done(&mut self) {
        let Some(registration) = &self.registration else { return };
        if !registration.at_end() {
            return;
        }
        let empty = registration.empty_regions();
        if !empty.is_empty() {
            let names: Vec<&str> = empty.iter().map(|r| r.name()).collect();
            self.error(format!(
                "the profile has no stroke for {}: go back (Retry) and draw at least one for each region",
                names.join(", ")
            ));
            return;
        }
        let registration = self.registration.take().expect("checked above");
        let name = registration.name().to_string();
        let count = registration.profile().templates.len();
        match self.profiles.save_as_active(&name, registration.into_profile()) {
            Ok(path) => {
                self.config.profile = name.clone();
                self.save_config();
                self.info(format!("profile \"{name}\" saved ({count} strokes) to {} and in use", path.display()));
            }
            Err(e) => {
                self.error(format!("the profile could not be saved: {e}"));
            }
        }
    }

    /// Learning from corrections: the stroke in `region`'s slot means `expression` (the user
    /// picked it from the slot's result list). The stroke becomes a template of the active
    /// profile, saved atomically; with the built-in profile active, a new profile ("my strokes")
    /// starts as a copy of it and becomes the active one, so registering can be done by correcting.
    /// The slot, and in keyframe mode the key at the playhead, then read the stroke again. One
    /// undo takes back the template (and a profile it created) with the key's weights.
    pub fn correct_slot(&mut self, region: FaceRegion, expression: Expression) -> bool {
        let Some(stroke) = self.slots[region.index()].stroke.clone() else {
            self.error("draw a stroke first: a correction adds the slot's stroke to your profile");
            return false;
        };
        let creating = self.profiles.active_name() == super::profiles::DEFAULT_PROFILE;
        let file = if creating { self.profiles.unused_name(CORRECTIONS_PROFILE) } else { self.profiles.active_name().to_string() };
        let before = self.profiles.state_of(&file);
        let mut profile = self.profiles.active().clone();
        if creating {
            profile.name = file.clone();
        }
        if let Err(e) = profile.add(region, expression, stroke.clone()) {
            self.error(format!("this stroke cannot be a template: {e}"));
            return false;
        }
        if let Err(e) = self.profiles.save_as_active(&file, profile) {
            self.error(format!("the profile could not be saved: {e}"));
            return false;
        }
        self.config.profile = file.clone();
        self.save_config();
        let weights = match self.profiles.recognizer().recognize(region, &stroke) {
            Ok(r) => r.weights(),
            Err(e) => {
                self.error(e.to_string());
                return false;
            }
        };
        let label = format!("correct {} to {}", region.name().replace('_', " "), expression.name());
        let before_edit = self.document.cutscene().clone();
        let slot = &mut self.slots[region.index()];
        slot.weights = weights;
        let t = super::state::snap_time(self.transport.playhead);
        let on_key = slot.from_key || self.sketch_mode == super::state::SketchMode::Keyframe;
        let changed = on_key
            && self.document.cutscene().key_at(t).is_some()
            && self.edit(&label, |c| {
                let i = c.key_at(t).ok_or("no key at the playhead")?;
                c.keys[i].region_mut(region).set_row(&weights);
                Ok(())
            });
        if changed {
            self.document.attach_profile(before);
        } else {
            self.document.record_with_profile(&label, before_edit, before);
        }
        let verb = if creating { "created" } else { "added to" };
        self.info(format!("this stroke now means {} on the {}: {verb} profile \"{file}\"", expression.name(), region.name().replace('_', " ")));
        true
    }

    /// Switches the active sketch profile (remembered in the settings).
    pub fn switch_profile(&mut self, name: &str) {
        match self.profiles.switch(name) {
            Ok(()) => {
                self.config.profile = name.to_string();
                self.save_config();
                self.info(format!("sketch profile \"{name}\" in use"));
            }
            Err(e) => self.error(format!("profile {name}: {e}")),
        }
    }

    /// Sets the recognition mode (remembered in the settings).
    pub fn set_recognition_mode(&mut self, mode: crate::sketch::RecognitionMode) {
        match self.profiles.set_mode(mode) {
            Ok(()) => {
                self.config.mode = mode;
                self.save_config();
            }
            Err(e) => self.error(e.to_string()),
        }
    }
}

/// The registration panel (in place of the sketch canvas while a pass runs).
pub fn registration_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    let Some(registration) = state.registration() else { return };
    let (done, total) = registration.progress();
    let name = registration.name().to_string();
    let current = registration.current();
    ui.heading(format!("Registering \"{name}\""));
    ui.add(egui::ProgressBar::new(done as f32 / total as f32).text(format!("{done} / {total}")));
    ui.add_space(4.0);
    match current {
        Some((region, expression)) => {
            ui.label(egui::RichText::new(format!("{}: {}", region_title(region), expression.name())).size(20.0).strong());
            ui.label("The face shows it. Draw the stroke you would draw for it:");
        }
        None => {
            ui.label(egui::RichText::new("Every expression is done.").strong());
        }
    }
    let width = ui.available_width();
    let size = egui::vec2(width, (width * 0.62).min(190.0));
    let label = current.map(|(r, _)| region_title(r)).unwrap_or("done");
    if let Some((stroke, _)) = canvas::stroke_canvas(ui, state, CanvasTarget::Registration, size, label, None) {
        state.register_stroke(stroke);
    }
    ui.horizontal(|ui| {
        if ui.add_enabled(done > 0, egui::Button::new("↶ Retry previous")).on_hover_text("take back the last stroke and draw it again").clicked() {
            state.registration_retry();
        }
        if ui.add_enabled(current.is_some(), egui::Button::new("Skip ⏭")).on_hover_text("leave this expression out of the profile").clicked() {
            state.registration_skip();
        }
        if ui.button("Cancel").clicked() {
            state.cancel_registration();
        }
    });
    // the strokes registered so far, as a strip per region
    if let Some(registration) = state.registration() {
        ui.add_space(6.0);
        for region in FaceRegion::ALL {
            ui.horizontal(|ui| {
                ui.label(egui::RichText::new(format!("{:<9}", region_short(region))).monospace());
                for expression in Expression::ALL {
                    let count = registration.profile().count(region, expression);
                    let text = egui::RichText::new(expression_initial(expression)).monospace();
                    let text = if count > 0 { text.strong().color(ui.visuals().selection.stroke.color) } else { text.weak() };
                    ui.label(text).on_hover_text(format!("{} {}: {count} stroke(s)", region.name(), expression.name()));
                }
            });
        }
    }
}

fn region_short(region: FaceRegion) -> &'static str {
    match region {
        FaceRegion::LeftEye => "left eye",
        FaceRegion::RightEye => "right eye",
        FaceRegion::Mouth => "mouth",
    }
}

/// Where each template of a profile falls in the classification table.
#[derive(Clone, Debug, Default)]
pub struct TableCache {
    /// The profile it was computed for (name and template count).
    key: Option<(String, usize)>,
    /// `(template index, row, column)`; templates the analysis rejects are left out.
    cells: Vec<(usize, CoarseClass, DetailClass)>,
}

/// The classification table window (the paper's Fig. 5) for the active profile.
pub fn table_window(ctx: &egui::Context, state: &mut StudioState) {
    // the window's cache lives in egui's memory, kept until the profile changes
    let id = egui::Id::new("studio_table_cache");
    let mut cache: TableCache = memory::take(ctx, id);
    table_window_with(ctx, state, &mut cache);
    memory::put(ctx, id, cache);
}

fn table_window_with(ctx: &egui::Context, state: &mut StudioState, cache: &mut TableCache) {
    let mut open = state.ui.show_table;
    let profile = state.profiles().active().clone();
    let key = (state.profiles().active_name().to_string(), profile.templates.len());
    if cache.key.as_ref() != Some(&key) {
        cache.cells = profile
            .templates
            .iter()
            .enumerate()
            .filter_map(|(i, t)| crate::sketch::analyze(&t.stroke).ok().map(|a| (i, a.features.coarse, a.features.detail)))
            .collect();
        cache.key = Some(key);
    }
    egui::Window::new(format!("Classification table: profile \"{}\"", state.profiles().active_name()))
        .id(egui::Id::new("studio_classification_table"))
        .open(&mut open)
        .default_size([760.0, 520.0])
        .vscroll(true)
        .show(ctx, |ui| {
            ui.label("Each registered stroke in the cell the paper's analysis puts it in: coarse shape (rows) by detail (columns).");
            egui::Grid::new("classification_grid").striped(true).min_col_width(200.0).show(ui, |ui| {
                ui.label("");
                for detail in DetailClass::ALL {
                    ui.label(egui::RichText::new(detail.name()).strong());
                }
                ui.end_row();
                for coarse in CoarseClass::ALL {
                    ui.label(egui::RichText::new(coarse.name()).strong());
                    for detail in DetailClass::ALL {
                        let cell = &CLASSIFICATION_TABLE[coarse.index()][detail.index()];
                        ui.vertical(|ui| {
                            ui.weak(cell.label).on_hover_text(cell.description);
                            ui.horizontal_wrapped(|ui| {
                                for (i, _, _) in cache.cells.iter().filter(|(_, c, d)| *c == coarse && *d == detail) {
                                    let t = &profile.templates[*i];
                                    let (rect, response) = ui.allocate_exact_size(egui::vec2(44.0, 34.0), egui::Sense::hover());
                                    canvas::paint_fitted_stroke(ui.painter(), rect.shrink(3.0), &t.stroke, ui.visuals().text_color(), 1.5);
                                    ui.painter().rect_stroke(rect, 3.0, ui.visuals().widgets.noninteractive.bg_stroke, egui::StrokeKind::Inside);
                                    response.on_hover_text(format!("{} {}", t.region.name(), t.expression.name()));
                                }
                            });
                        });
                    }
                    ui.end_row();
                }
            });
        });
    state.ui.show_table = open;
}
