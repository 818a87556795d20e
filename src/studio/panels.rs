//! The studio's layout and its smaller panels: the menu bar (with each action's keyboard
//! shortcut), the sketch panel on the left, the key inspector and curves on the right, the
//! timeline at the bottom, the status line, messages, and the windows (file browser, recovery,
//! unsaved-changes question, classification table, shortcuts). [`studio_ui`] draws everything
//! around a free central rectangle, which the 3D viewport fills.

use bevy_egui::egui::{self, Key, KeyboardShortcut, Modifiers};

use crate::face::{Expression, FaceRegion};
use crate::timeline::interpolate::Interpolation;

use super::canvas::{expression_color, sketch_panel_ui};
use super::dialog::{DialogOutcome, DialogPurpose, dialog_ui};
use super::storage::ExportKind;
use super::canvas::region_title;
use super::registration_panel::{registration_ui, table_window};
use super::state::{CharacterStatus, MessageLevel, PendingAction, StudioRequest, StudioState};
use super::timeline::timeline_ui;

/// Width of the sketch panel.
pub const LEFT_WIDTH: f32 = 300.0;
/// Width of the inspector panel.
pub const RIGHT_WIDTH: f32 = 320.0;

/// The keyboard shortcuts, as the menus show them.
pub mod shortcuts {
    use super::*;
    /// File > New.
    pub const NEW: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::N);
    /// File > Open cutscene.
    pub const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
    /// File > Open character.
    pub const OPEN_CHARACTER: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::O);
    /// File > Open audio.
    pub const OPEN_AUDIO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::A);
    /// File > Save.
    pub const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
    /// File > Save as.
    pub const SAVE_AS: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
    /// File > Export > glb.
    pub const EXPORT_GLB: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
    /// File > Quit.
    pub const QUIT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Q);
    /// Edit > Undo.
    pub const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
    /// Edit > Redo.
    pub const REDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
    /// Edit > Redo (the other habit).
    pub const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
    /// Edit > Delete key.
    pub const DELETE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Delete);
    /// Playback > Play / pause.
    pub const PLAY: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Space);
    /// Playback > To the start.
    pub const HOME: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::Home);
    /// Playback > Loop.
    pub const LOOP: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::L);
    /// Playback > Back a tenth of a second.
    pub const BACK: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::ArrowLeft);
    /// Playback > On a tenth of a second.
    pub const FORWARD: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::ArrowRight);
    /// Playback > Previous key.
    pub const PREVIOUS_KEY: KeyboardShortcut = KeyboardShortcut::new(Modifiers::SHIFT, Key::ArrowLeft);
    /// Playback > Next key.
    pub const NEXT_KEY: KeyboardShortcut = KeyboardShortcut::new(Modifiers::SHIFT, Key::ArrowRight);
    /// Edit > Add key from the pose slots.
    pub const ADD_KEY: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::K);
    /// View > Frame the face.
    pub const FRAME: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F);
    /// View > Classification table.
    pub const TABLE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::T);
    /// Help > Keyboard shortcuts.
    pub const HELP: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F1);
}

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
    if state.ui.drawing.is_some() && !ui.input(|i| i.pointer.primary_down() || i.pointer.primary_released()) {
        state.ui.drawing = None;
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
    use shortcuts::*;
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            if shortcut_button(ui, "New", &NEW, true) {
                state.ask(PendingAction::New);
            }
            if shortcut_button(ui, "Open cutscene...", &OPEN, true) {
                state.ask(PendingAction::Open(None));
            }
            if shortcut_button(ui, "Open character or rig...", &OPEN_CHARACTER, true) {
                state.open_dialog(DialogPurpose::OpenCharacter);
            }
            if shortcut_button(ui, "Open audio...", &OPEN_AUDIO, true) {
                state.open_dialog(DialogPurpose::OpenAudio);
            }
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
            ui.separator();
            if shortcut_button(ui, "Save", &SAVE, true) {
                state.save();
            }
            if shortcut_button(ui, "Save as...", &SAVE_AS, true) {
                state.open_dialog(DialogPurpose::SaveAs);
            }
            ui.menu_button("Export", |ui| {
                for kind in ExportKind::ALL {
                    let clicked = if kind == ExportKind::Glb {
                        shortcut_button(ui, kind.label(), &EXPORT_GLB, true)
                    } else {
                        ui.button(kind.label()).clicked()
                    };
                    if clicked {
                        state.open_dialog(DialogPurpose::Export(kind));
                    }
                }
            });
            ui.separator();
            if shortcut_button(ui, "Quit", &QUIT, true) {
                state.ask(PendingAction::Quit);
            }
        });
        ui.menu_button("Edit", |ui| {
            let undo = state.undo_label().map(|l| format!("Undo {l}")).unwrap_or_else(|| "Undo".into());
            if shortcut_button(ui, &undo, &UNDO, state.undo_label().is_some()) {
                state.undo();
            }
            let redo = state.redo_label().map(|l| format!("Redo {l}")).unwrap_or_else(|| "Redo".into());
            if shortcut_button(ui, &redo, &REDO, state.redo_label().is_some()) {
                state.redo();
            }
            ui.separator();
            if shortcut_button(ui, "Delete key", &DELETE, state.selected_key().is_some()) {
                state.delete_selected_key();
            }
            if shortcut_button(ui, "Add key from pose", &ADD_KEY, state.sketch_mode() == super::state::SketchMode::Pose) {
                state.add_key_from_slots();
            }
        });
        ui.menu_button("Playback", |ui| {
            let play = if state.transport.playing { "Pause" } else { "Play" };
            if shortcut_button(ui, play, &PLAY, true) {
                state.toggle_play();
            }
            if shortcut_button(ui, "To the start", &HOME, true) {
                state.seek(0.0);
            }
            let looping = if state.transport.looping { "Loop: on" } else { "Loop: off" };
            if shortcut_button(ui, looping, &LOOP, true) {
                let l = !state.transport.looping;
                state.set_looping(l);
            }
            if shortcut_button(ui, "Back 0.1 s", &BACK, true) {
                step(state, -0.1);
            }
            if shortcut_button(ui, "On 0.1 s", &FORWARD, true) {
                step(state, 0.1);
            }
            if shortcut_button(ui, "Previous key", &PREVIOUS_KEY, true) {
                jump_key(state, false);
            }
            if shortcut_button(ui, "Next key", &NEXT_KEY, true) {
                jump_key(state, true);
            }
        });
        ui.menu_button("View", |ui| {
            if shortcut_button(ui, "Frame the face", &FRAME, true) {
                state.request(StudioRequest::FrameFace);
            }
            if shortcut_button(ui, "Classification table", &TABLE, true) {
                state.ui.show_table = !state.ui.show_table;
            }
            ui.checkbox(&mut state.ui.show_curves, "Curves panel");
        });
        ui.menu_button("Help", |ui| {
            if shortcut_button(ui, "Keyboard shortcuts", &HELP, true) {
                state.ui.show_shortcuts = true;
            }
        });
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

fn step(state: &mut StudioState, dt: f64) {
    let t = state.transport.playhead + dt;
    state.seek(t);
}

fn jump_key(state: &mut StudioState, forward: bool) {
    let now = state.transport.playhead;
    let times = state.cutscene().keys.iter().map(|k| k.time);
    let target = if forward { times.filter(|t| *t > now + 1e-6).reduce(f64::min) } else { times.filter(|t| *t < now - 1e-6).reduce(f64::max) };
    if let Some(t) = target {
        state.seek(t);
        state.select_key(Some(t));
    }
}

/// Shortcuts; the plain keys only while no text field has the keyboard.
fn handle_shortcuts(ctx: &egui::Context, state: &mut StudioState) {
    use shortcuts::*;
    let typing = ctx.egui_wants_keyboard_input();
    let pressed = |s: &KeyboardShortcut| ctx.input_mut(|i| i.consume_shortcut(s));
    // the shifted forms first: Ctrl+S would also take Ctrl+Shift+S
    if pressed(&SAVE_AS) {
        state.open_dialog(DialogPurpose::SaveAs);
    } else if pressed(&SAVE) {
        state.save();
    }
    if pressed(&OPEN_CHARACTER) {
        state.open_dialog(DialogPurpose::OpenCharacter);
    } else if pressed(&OPEN) {
        state.ask(PendingAction::Open(None));
    }
    if pressed(&OPEN_AUDIO) {
        state.open_dialog(DialogPurpose::OpenAudio);
    }
    if pressed(&NEW) {
        state.ask(PendingAction::New);
    }
    if pressed(&EXPORT_GLB) {
        state.open_dialog(DialogPurpose::Export(ExportKind::Glb));
    }
    if pressed(&QUIT) {
        state.ask(PendingAction::Quit);
    }
    if pressed(&REDO) || pressed(&REDO_Y) {
        state.redo();
    } else if pressed(&UNDO) {
        state.undo();
    }
    if typing || state.ui.dialog.is_some() {
        return;
    }
    if pressed(&PLAY) {
        state.toggle_play();
    }
    if pressed(&HOME) {
        state.seek(0.0);
    }
    if pressed(&LOOP) {
        let l = !state.transport.looping;
        state.set_looping(l);
    }
    if pressed(&PREVIOUS_KEY) {
        jump_key(state, false);
    } else if pressed(&BACK) {
        step(state, -0.1);
    }
    if pressed(&NEXT_KEY) {
        jump_key(state, true);
    } else if pressed(&FORWARD) {
        step(state, 0.1);
    }
    if pressed(&DELETE) || pressed(&KeyboardShortcut::new(Modifiers::NONE, Key::Backspace)) {
        state.delete_selected_key();
    }
    if pressed(&ADD_KEY) && state.sketch_mode() == super::state::SketchMode::Pose {
        state.add_key_from_slots();
    }
    if pressed(&FRAME) {
        state.request(StudioRequest::FrameFace);
    }
    if pressed(&TABLE) {
        state.ui.show_table = !state.ui.show_table;
    }
    if pressed(&HELP) {
        state.ui.show_shortcuts = !state.ui.show_shortcuts;
    }
}

fn registration_start_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.heading("Your strokes");
    ui.label("Register how you draw each expression once, and the studio reads your strokes your way.");
    ui.horizontal(|ui| {
        ui.add(egui::TextEdit::singleline(&mut state.ui.new_profile_name).hint_text("your name").desired_width(130.0));
        let name = state.ui.new_profile_name.trim().to_string();
        if ui.add_enabled(!name.is_empty(), egui::Button::new("Register...")).clicked() {
            state.start_registration(&name);
        }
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

/// The line's script: typed or pasted (applied with the button or Ctrl+Enter), or loaded from
/// the `.txt` beside the voice line; the lip-sync analysis follows it where it fits.
fn script_ui(ui: &mut egui::Ui, state: &mut StudioState) {
    ui.horizontal(|ui| {
        ui.heading("Script");
        language_ui(ui, state);
    });
    let document = state.cutscene().transcript.clone().unwrap_or_default();
    let mut text = state.ui.script_draft.clone().unwrap_or_else(|| document.clone());
    let label = ui.weak("The words spoken: the mouth follows them where they fit, and every P, B and M closes the lips.");
    let response = ui
        .add(
            egui::TextEdit::multiline(&mut text)
                .id_salt("studio_script")
                .desired_rows(3)
                .desired_width(f32::INFINITY)
                .hint_text("type or paste the line's words"),
        )
        .labelled_by(label.id);
    if response.changed() {
        state.ui.script_draft = Some(text.clone());
    }
    let edited = state.ui.script_draft.as_ref().is_some_and(|d| *d != document);
    let ctrl_enter = response.has_focus() && ui.input_mut(|i| i.consume_key(egui::Modifiers::COMMAND, egui::Key::Enter));
    ui.horizontal(|ui| {
        let apply = ui.add_enabled(edited, egui::Button::new("✔ Apply script")).on_hover_text("analyse the line again with this script (Ctrl+Enter)");
        if (apply.clicked() || (ctrl_enter && edited))
            && let Some(draft) = state.ui.script_draft.clone()
        {
            let wanted = Some(draft.trim().to_string()).filter(|t| !t.is_empty());
            // a script that cannot be read stays in the box, with the error shown
            if state.set_transcript(wanted.clone()) || state.cutscene().transcript == wanted {
                state.ui.script_draft = None;
            }
        }
        if ui.add_enabled(edited, egui::Button::new("Revert")).on_hover_text("show the document's script again").clicked() {
            state.ui.script_draft = None;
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
        let mut cache = std::mem::take(&mut state.ui.table_cache);
        table_window(ctx, state, &mut cache);
        state.ui.table_cache = cache;
    }
    if state.ui.show_shortcuts {
        let mut open = true;
        egui::Window::new("Keyboard shortcuts").id(egui::Id::new("studio_shortcuts")).open(&mut open).show(ctx, |ui| {
            use shortcuts::*;
            egui::Grid::new("shortcut_grid").striped(true).show(ui, |ui| {
                for (what, s) in [
                    ("New", NEW),
                    ("Open cutscene", OPEN),
                    ("Open character or rig", OPEN_CHARACTER),
                    ("Open audio", OPEN_AUDIO),
                    ("Save", SAVE),
                    ("Save as", SAVE_AS),
                    ("Export .glb", EXPORT_GLB),
                    ("Undo", UNDO),
                    ("Redo", REDO),
                    ("Delete key", DELETE),
                    ("Add key (pose mode)", ADD_KEY),
                    ("Play / pause", PLAY),
                    ("To the start", HOME),
                    ("Loop", LOOP),
                    ("Back / on 0.1 s", BACK),
                    ("Previous / next key", PREVIOUS_KEY),
                    ("Frame the face", FRAME),
                    ("Classification table", TABLE),
                    ("Quit", QUIT),
                ] {
                    ui.label(what);
                    ui.monospace(ctx.format_shortcut(&s));
                    ui.end_row();
                }
                // pointer gestures, which have no keyboard shortcut
                for (what, how) in [("Look there (gaze key at the playhead)", "Alt+click the 3D view"), ("Add, change or remove a look", "right-click the Gaze lane")] {
                    ui.label(what);
                    ui.monospace(how);
                    ui.end_row();
                }
            });
        });
        state.ui.show_shortcuts = open;
    }
}
