//! The studio's layout and its smaller panels: the menu bar and the shortcut handler (both read
//! from the action table, `actions`), the sketch panel on the left, the key inspector and curves on the right, the
//! timeline at the bottom, the status line, messages, and the windows (file browser, recovery,
//! unsaved-changes question, classification table, shortcuts). [`studio_ui`] draws everything
//! around a free central rectangle, which the 3D viewport fills.

use bevy_egui::egui::{self, KeyboardShortcut};

use crate::face::{Expression, FaceRegion};
use crate::timeline::interpolate::Interpolation;

use super::actions::{self, ACTIONS, Menu, StudioAction};
use super::canvas::{self, expression_color, region_title, sketch_panel_ui};
use super::dialog::{DialogOutcome, DialogPurpose, dialog_ui};
use super::memory;
use super::registration_panel::{registration_ui, table_window};
use super::state::{CharacterStatus, MessageLevel, PendingAction, StudioState};
use super::storage::ExportKind;
use super::timeline::timeline_ui;

/// Width of the sketch panel.
pub const LEFT_WIDTH: f32 = 300.0;
/// Width of the inspector panel.
pub const RIGHT_WIDTH: f32 = 320.0;

/// The studio's look: dark, with text a little larger than egui's default for readability.
pub fn apply_style(ctx: &egui::Context) {
    ctx.set_visuals(egui::Visuals::dark());
    ctx.all_styles_mut(|style| {
        use egui::{FontFamily, FontId, TextStyle};
        style.text_styles = [
            (TextStyle::Heading, FontId::new(18.0, FontFamily::Proportional)),
            (TextStyle::Body, FontId::new(14.0, FontFamily::Proportional)),
            (TextStyle::Button, FontId::new(14.0, FontFamily::Proportional)),
            (TextStyle::Monospace, FontId::new(13.0, FontFamily::Monospace)),
            (TextStyle::Small, FontId::new(11.0, FontFamily::Proportional)),
        ]
        .into();
        style.spacing.item_spacing = egui::vec2(8.0, 6.0);
        style.spacing.button_padding = egui::vec2(7.0, 3.0);
        style.visuals.panel_fill = egui::Color32::from_rgb(30, 32, 38);
        style.visuals.window_fill = egui::Color32::from_rgb(36, 38, 45);
        style.visuals.extreme_bg_color = egui::Color32::from_rgb(20, 21, 25);
    });
}

/// Draws the whole studio inside `ui` and returns the free central rectangle (for the viewport).
pub fn studio_ui(ui: &mut egui::Ui, state: &mut StudioState) -> egui::Rect {
    let ctx = ui.ctx().clone();
    // A stroke whose canvas went away (a panel switched) must not hang on.
    if canvas::drawing_a_stroke(&ctx) && !ui.input(|i| i.pointer.primary_down() || i.pointer.primary_released()) {
        canvas::drop_stroke_in_progress(&ctx);
    }
    handle_shortcuts(&ctx, state);
    egui::Panel::top("studio_menu").show(ui, |ui| menu_bar(ui, state));
    egui::Panel::bottom("studio_status").show(ui, |ui| status_bar(ui, state));
    egui::Panel::bottom("studio_timeline").resizable(false).show(ui, |ui| {
        ui.add_space(4.0);
        timeline_ui(ui, state);
        ui.add_space(2.0);
    });
    egui::Panel::left("studio_sketch").resizable(false).exact_size(LEFT_WIDTH).show(ui, |ui| {
        egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
            ui.add_space(4.0);
            if state.registration().is_some() {
                registration_ui(ui, state);
            } else {
                sketch_panel_ui(ui, state);
                ui.separator();
                registration_start_ui(ui, state);
            }
        });
    });
    egui::Panel::right("studio_inspector").resizable(false).exact_size(RIGHT_WIDTH).show(ui, |ui| {
        egui::ScrollArea::vertical().id_salt("studio_inspector_scroll").auto_shrink([false, false]).show(ui, |ui| {
            ui.add_space(4.0);
            inspector_ui(ui, state);
            ui.separator();
            script_ui(ui, state);
            if state.ui.show_curves {
                ui.separator();
                ui.heading("Curves");
                super::curves::curves_ui(ui, state);
            }
        });
    });
    let central = ui.available_rect_before_wrap();
    state.ui.viewport_rect = Some(central);
    viewport_overlay(&ctx, state, central);
    messages_ui(&ctx, state, central);
    windows(&ctx, state);
    central
}

fn shortcut_button(ui: &mut egui::Ui, text: &str, shortcut: &KeyboardShortcut, enabled: bool) -> bool {
    let button = egui::Button::new(text).shortcut_text(ui.ctx().format_shortcut(shortcut));
    ui.add_enabled(enabled, button).clicked()
}

fn menu_bar(ui: &mut egui::Ui, state: &mut StudioState) {
    egui::MenuBar::new().ui(ui, |ui| {
        for menu in Menu::ALL {
            ui.menu_button(menu.title(), |ui| menu_items(ui, state, menu));
        }
        ui.separator();
        let name = match state.document_path() {
            Some(p) => p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned()),
            None => "untitled".into(),
        };
        let dirty = if state.is_dirty() { " •" } else { "" };
        ui.label(egui::RichText::new(format!("{name}{dirty}")).strong());
        if let Some(p) = state.document_path() {
            ui.weak(p.parent().map(|d| d.display().to_string()).unwrap_or_default());
        }
    });
}

/// One menu's items: its rows of the action table, plus what only a menu has (recent files, the
/// other exports, the curves panel's checkbox).
fn menu_items(ui: &mut egui::Ui, state: &mut StudioState, menu: Menu) {
    for entry in ACTIONS.iter().filter(|e| e.menu == menu) {
        if entry.separated {
            ui.separator();
        }
        if entry.action == StudioAction::ExportGlb {
            ui.menu_button("Export", |ui| {
                for kind in ExportKind::ALL {
                    let clicked = if kind == ExportKind::Glb {
                        shortcut_button(ui, kind.label(), &entry.shortcut, true)
                    } else {
                        ui.button(kind.label()).clicked()
                    };
                    if clicked {
                        state.open_dialog(DialogPurpose::Export(kind));
                    }
                }
            });
            continue;
        }
        let enabled = entry.action.enabled(state);
        if shortcut_button(ui, &entry.action.menu_label(state), &entry.shortcut, enabled) {
            entry.action.run(state);
        }
        if entry.action == StudioAction::OpenAudio {
            let recent = state.recent_files().to_vec();
            ui.add_enabled_ui(!recent.is_empty(), |ui| {
                ui.menu_button("Open recent", |ui| {
                    for path in recent {
                        if ui.button(path.display().to_string()).clicked() {
                            open_recent(state, &path);
                        }
                    }
                });
            });
        }
    }
    if menu == Menu::View {
        ui.checkbox(&mut state.ui.show_curves, "Curves panel");
    }
}

fn open_recent(state: &mut StudioState, path: &std::path::Path) {
    let name = path.to_string_lossy().to_ascii_lowercase();
    if name.ends_with(".cutscene.ron") {
        state.ask(PendingAction::Open(Some(path.to_path_buf())));
    } else if super::dialog::is_audio_path(path) {
        state.open_audio(path);
    } else {
        state.open_character(path);
    }
}

/// The action table's shortcuts: those with Ctrl/Cmd always, the plain keys only while no text
/// field has the keyboard and the file browser is closed.
fn handle_shortcuts(ctx: &egui::Context, state: &mut StudioState) {
    let typing = ctx.egui_wants_keyboard_input() || state.ui.dialog.is_some();
    for entry in actions::shortcut_order() {
        if typing && entry.action.is_plain_key() {
            continue;
        }
        let pressed = ctx.input_mut(|i| i.consume_shortcut(&entry.shortcut) || entry.alternate.is_some_and(|s| i.consume_shortcut(&s)));
        if pressed && entry.action.enabled(state) {
            entry.action.run(state);
        }
    }
}

fn registration_start_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.heading("Your strokes");
    ui.label("Register how you draw each expression once, and the studio reads your strokes your way.");
    ui.horizontal(|ui| {
        let id = egui::Id::new("studio_new_profile_name");
        let mut typed: String = memory::take(ui.ctx(), id);
        ui.add(egui::TextEdit::singleline(&mut typed).hint_text("your name").desired_width(130.0));
        let name = typed.trim();
        if ui.add_enabled(!name.is_empty(), egui::Button::new("Register...")).clicked() {
            state.start_registration(name);
        }
        memory::put(ui.ctx(), id, typed);
    });
    if ui.button("Classification table (T)").on_hover_text("where the paper's analysis puts each stroke of the profile").clicked() {
        state.ui.show_table = true;
    }
}

/// The selected key: its time and, per region, its expression and interpolation.
fn inspector_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.heading("Key");
    let Some(index) = state.selected_key() else {
        ui.weak("Click a key on the timeline to edit it; draw strokes to add one at the playhead.");
        return;
    };
    let key = state.cutscene().keys[index].clone();
    let duration = state.duration();
    ui.horizontal(|ui| {
        ui.label("Time");
        let mut t = key.time;
        let response = ui.add(egui::DragValue::new(&mut t).speed(0.005).range(0.0..=duration).suffix(" s").max_decimals(3));
        if response.drag_started() {
            state.begin_key_drag(key.time);
        }
        if response.changed() {
            if state.dragging_key() {
                state.drag_key(t);
            } else {
                state.move_key(key.time, t);
            }
        }
        if response.drag_stopped() {
            state.end_key_drag();
        }
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            if ui.button("🗑 Delete").on_hover_text("delete this key (Delete)").clicked() {
                state.delete_selected_key();
            }
        });
    });
    egui::Grid::new("studio_key_regions").num_columns(3).spacing([10.0, 6.0]).show(ui, |ui| {
        for region in FaceRegion::ALL {
            let r = key.region(region);
            ui.label(egui::RichText::new(region_title(region)).strong());
            let e = r.dominant();
            let w = r.weights.get(&e).copied().unwrap_or(if e == Expression::Neutral { 1.0 } else { 0.0 });
            ui.add(
                egui::ProgressBar::new(w)
                    .desired_width(104.0)
                    .fill(expression_color(e).gamma_multiply(0.7))
                    .text(format!("{} {:.0} %", e.name(), w * 100.0)),
            );
            let mut method = r.interpolation;
            egui::ComboBox::from_id_salt(("studio_interpolation", region.index()))
                .selected_text(method.name())
                .width(92.0)
                .show_ui(ui, |ui| {
                    for m in Interpolation::ALL {
                        ui.selectable_value(&mut method, m, m.name());
                    }
                })
                .response
                .on_hover_text("how this region moves from the previous key into this one");
            if method != r.interpolation {
                state.set_interpolation(key.time, region, method);
            }
            ui.end_row();
        }
    });
}

/// The Script box's text while it is edited, and the document's script it started from.
#[derive(Clone, Debug, Default, PartialEq)]
struct ScriptDraft {
    base: String,
    text: String,
}

fn script_draft_id() -> egui::Id {
    egui::Id::new("studio_script_draft")
}

/// The Script box's text while it is edited and not yet applied (`None`: it shows the
/// document's script).
pub fn script_draft(ctx: &egui::Context) -> Option<String> {
    memory::get::<Option<ScriptDraft>>(ctx, script_draft_id()).flatten().map(|d| d.text)
}

/// The line's script: typed or pasted (applied with the button or Ctrl+Enter), or loaded from
/// the `.txt` beside the voice line; the lip-sync analysis follows it where it fits.
fn script_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.horizontal(|ui| {
        ui.heading("Script");
        language_ui(ui, state);
    });
    let document = state.cutscene().transcript.clone().unwrap_or_default();
    // the draft is the box's own (in egui's memory, taken out and put back: nothing is copied),
    // dropped when the document's script changes under it (applied, loaded from a .txt, undone)
    let mut draft = memory::take::<Option<ScriptDraft>>(ui.ctx(), script_draft_id()).filter(|d| d.base == document);
    let mut shown = None;
    let text = match &mut draft {
        Some(d) => &mut d.text,
        None => shown.insert(document.clone()),
    };
    let label = ui.weak("The words spoken: the mouth follows them where they fit, and every P, B and M closes the lips.");
    let response = ui
        .add(
            egui::TextEdit::multiline(text)
                .id_salt("studio_script")
                .desired_rows(3)
                .desired_width(f32::INFINITY)
                .hint_text("type or paste the line's words"),
        )
        .labelled_by(label.id);
    if response.changed()
        && let Some(text) = shown
    {
        draft = Some(ScriptDraft { base: document.clone(), text });
    }
    let edited = draft.as_ref().is_some_and(|d| d.text != document);
    let ctrl_enter = response.has_focus() && ui.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::Enter));
    ui.horizontal(|ui| {
        let apply = ui.add_enabled(edited, egui::Button::new("✔ Apply script")).on_hover_text("analyse the line again with this script (Ctrl+Enter)");
        if (apply.clicked() || (ctrl_enter && edited))
            && let Some(d) = &draft
        {
            let wanted = Some(d.text.trim().to_string()).filter(|t| !t.is_empty());
            // a script that cannot be read stays in the box, with the error shown
            if state.set_transcript(wanted.clone()) || state.cutscene().transcript == wanted {
                draft = None;
            }
        }
        if ui.add_enabled(edited, egui::Button::new("Revert")).on_hover_text("show the document's script again").clicked() {
            draft = None;
        }
        let has_audio = state.cutscene().audio.is_some();
        if ui
            .add_enabled(has_audio, egui::Button::new("📄 Load .txt"))
            .on_hover_text("the script beside the voice line (line.wav -> line.txt)")
            .clicked()
        {
            state.load_script_beside_audio();
        }
    });
    memory::put(ui.ctx(), script_draft_id(), draft);
    if state.cutscene().transcript.is_some() {
        if matches!(state.cutscene().lip_sync, crate::cutscene::LipSyncSource::Analyze { .. }) {
            match state.media().and_then(|m| m.alignment.as_deref()) {
                Some(summary) => {
                    ui.weak(summary);
                }
                None if state.loading_media() => {
                    ui.weak("analysing the line with its script…");
                }
                None => {}
            }
        } else {
            ui.weak("the lip-sync is not analysed in this document, so the script is kept but not used");
        }
    }
}

/// The line's language, beside its script: the languages this build reads scripts in.
fn language_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    use crate::lipsync::Language;
    let label = |tag: Option<&str>| match tag {
        None => "English (default)".to_string(),
        Some(t) => Language::from_tag(t).map_or_else(|_| t.to_string(), |l| format!("{} ({t})", l.name())),
    };
    let current = state.cutscene().language.clone();
    let mut chosen = current.clone();
    egui::ComboBox::from_id_salt("studio_language")
        .selected_text(label(current.as_deref()))
        .show_ui(ui, |ui| {
            ui.selectable_value(&mut chosen, None, label(None));
            for tag in Language::SUPPORTED {
                ui.selectable_value(&mut chosen, Some(tag.to_string()), label(Some(tag)));
            }
        })
        .response
        .on_hover_text("the language the line is spoken in: its script is read and aligned in it");
    if chosen != current {
        state.set_language(chosen);
    }
}

fn status_bar(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.horizontal(|ui| {
        let last = state.messages().iter().rev().find(|m| m.level != MessageLevel::Error);
        match last {
            Some(m) => {
                let color = if m.level == MessageLevel::Warning { ui.visuals().warn_fg_color } else { ui.visuals().text_color() };
                ui.colored_label(color, &m.text);
            }
            None => {
                ui.weak("Ready");
            }
        }
        ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
            ui.weak(format!("profile: {} ({})", state.profiles().active_name(), match state.profiles().mode() {
                crate::sketch::RecognitionMode::Best => "best",
                crate::sketch::RecognitionMode::Paper => "paper",
            }));
            if state.busy() {
                ui.spinner();
            }
        });
    });
}

/// Text over the 3D view: the character, what the face shows, how to move the camera.
fn viewport_overlay(ctx: &egui::Context, state: &StudioState, rect: egui::Rect) {
    egui::Area::new(egui::Id::new("studio_viewport_overlay"))
        .fixed_pos(rect.left_top() + egui::vec2(10.0, 8.0))
        .interactable(false)
        .show(ctx, |ui| overlay_frame().show(ui, |ui| {
            ui.set_max_width((rect.width() * 0.45).max(120.0));
            let name = std::path::Path::new(&state.cutscene().character)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| "no character".into());
            let status = match &state.character_status {
                CharacterStatus::None => "File > Open character".to_string(),
                CharacterStatus::Loading => "loading...".to_string(),
                CharacterStatus::Ready(summary) => summary.clone(),
                CharacterStatus::Failed(e) => format!("failed: {e}"),
            };
            ui.label(egui::RichText::new(name).strong().color(egui::Color32::from_gray(230)));
            ui.label(egui::RichText::new(status).small().color(egui::Color32::from_gray(170)));
            if let Some(registration) = state.registration()
                && let Some((region, expression)) = registration.current()
            {
                ui.label(egui::RichText::new(format!("showing: {} {}", region_title(region), expression.name())).size(16.0).color(expression_color(expression)));
            }
        }));
    egui::Area::new(egui::Id::new("studio_viewport_hint"))
        .fixed_pos(rect.left_bottom() + egui::vec2(6.0, -30.0))
        .interactable(false)
        .show(ctx, |ui| {
            overlay_frame().show(ui, |ui| {
                ui.label(egui::RichText::new("drag: orbit    wheel: zoom    F: frame the face    Alt+click: look there").small().color(egui::Color32::from_gray(190)));
            });
        });
}

/// A dark, translucent backing for text over the 3D view, so it reads over any scene (a game's
/// bright sky as well as the studio's grey).
fn overlay_frame() -> egui::Frame {
    egui::Frame::new().fill(egui::Color32::from_black_alpha(110)).corner_radius(4).inner_margin(4)
}

/// Errors stay (with a close button) at the top right of the viewport.
fn messages_ui(ctx: &egui::Context, state: &mut StudioState, rect: egui::Rect) {
    let errors: Vec<(usize, String)> =
        state.messages().iter().enumerate().filter(|(_, m)| m.level == MessageLevel::Error).map(|(i, m)| (i, m.text.clone())).collect();
    if errors.is_empty() {
        return;
    }
    let mut dismiss = None;
    let width = (rect.width() - 40.0).clamp(200.0, 480.0);
    egui::Area::new(egui::Id::new("studio_errors"))
        .fixed_pos(egui::pos2(rect.right() - 10.0 - width, rect.top() + 8.0))
        .show(ctx, |ui| {
            ui.set_width(width);
            for (i, text) in errors.iter().rev().take(4) {
                egui::Frame::popup(ui.style()).fill(egui::Color32::from_rgb(90, 30, 32)).show(ui, |ui| {
                    ui.set_width(width - 16.0);
                    ui.add(egui::Label::new(egui::RichText::new(text).color(egui::Color32::from_rgb(255, 220, 220))).wrap());
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Min), |ui| {
                        if ui.small_button("Dismiss").clicked() {
                            dismiss = Some(*i);
                        }
                    });
                });
            }
        });
    if let Some(i) = dismiss {
        state.dismiss(i);
    }
}

fn windows(ctx: &egui::Context, state: &mut StudioState) {
    if let Some(dialog) = &mut state.ui.dialog {
        let purpose = dialog.purpose;
        match dialog_ui(ctx, dialog) {
            DialogOutcome::Open => {}
            DialogOutcome::Cancelled => state.ui.dialog = None,
            DialogOutcome::Chosen(path) => {
                state.ui.dialog = None;
                state.dialog_chose(purpose, &path);
            }
        }
    }
    if let Some(recovery) = state.pending_recovery() {
        let what = recovery.document.as_ref().map_or_else(|| "an unsaved new document".to_string(), |p| p.display().to_string());
        let keys = recovery.cutscene.keys.len();
        let mut choice = None;
        egui::Window::new("Recover unsaved work?")
            .id(egui::Id::new("studio_recovery"))
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label(format!("The last session ended without saving {what} ({keys} keys)."));
                ui.horizontal(|ui| {
                    if ui.button("Recover").clicked() {
                        choice = Some(true);
                    }
                    if ui.button("Discard").clicked() {
                        choice = Some(false);
                    }
                });
            });
        match choice {
            Some(true) => {
                state.recover();
            }
            Some(false) => state.discard_recovery(),
            None => {}
        }
    }
    if let Some(action) = state.ui.confirm_discard.clone() {
        let mut choice = None;
        egui::Window::new("Unsaved changes")
            .id(egui::Id::new("studio_confirm"))
            .collapsible(false)
            .resizable(false)
            .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
            .show(ctx, |ui| {
                ui.label("The document has unsaved changes.");
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        choice = Some(0);
                    }
                    if ui.button("Discard").clicked() {
                        choice = Some(1);
                    }
                    if ui.button("Cancel").clicked() {
                        choice = Some(2);
                    }
                });
            });
        match choice {
            Some(0) => {
                state.ui.confirm_discard = None;
                if state.save() {
                    state.run_action(action);
                }
            }
            Some(1) => {
                state.ui.confirm_discard = None;
                state.run_action(action);
            }
            Some(_) => state.ui.confirm_discard = None,
            None => {}
        }
    }
    if state.ui.show_table {
        table_window(ctx, state);
    }
    if state.ui.show_shortcuts {
        let mut open = true;
        egui::Window::new("Keyboard shortcuts").id(egui::Id::new("studio_shortcuts")).open(&mut open).show(ctx, |ui| {
            egui::Grid::new("shortcut_grid").striped(true).show(ui, |ui| {
                for entry in &ACTIONS {
                    ui.label(entry.label.trim_end_matches("..."));
                    let keys = match entry.alternate {
                        Some(other) => format!("{}  or  {}", ctx.format_shortcut(&entry.shortcut), ctx.format_shortcut(&other)),
                        None => ctx.format_shortcut(&entry.shortcut),
                    };
                    ui.monospace(keys);
                    ui.end_row();
                }
                for (what, how) in actions::POINTER_GESTURES {
                    ui.label(what);
                    ui.monospace(how);
                    ui.end_row();
                }
            });
        });
        state.ui.show_shortcuts = open;
    }
}
