//! The built-in file browser of File > Open, Save as and Export: a folder listing (folders first,
//! then the files the action reads) and a name field that also takes a whole path. Built on egui
//! alone, so the studio needs no native dialog library and works the same under Xvfb and in tests.

use std::path::{Path, PathBuf};

use bevy_egui::egui;

use super::storage::ExportKind;

/// The voice line formats the studio reads (by content; these are the names listed and recognised).
pub const AUDIO_EXTENSIONS: &[&str] = &[".wav", ".ogg", ".oga", ".flac", ".mp3"];

/// Whether `path` names a voice line by its extension.
pub fn is_audio_path(path: &Path) -> bool {
    let name = path.to_string_lossy().to_ascii_lowercase();
    AUDIO_EXTENSIONS.iter().any(|e| name.ends_with(e))
}

/// What the chosen file is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogPurpose {
    /// File > Open cutscene.
    OpenCutscene,
    /// File > Open character (a glTF, or a rig file for the current character).
    OpenCharacter,
    /// File > Open audio.
    OpenAudio,
    /// File > Save as.
    SaveAs,
    /// File > Export.
    Export(ExportKind),
}

impl DialogPurpose {
    /// Window title.
    pub fn title(self) -> &'static str {
        match self {
            DialogPurpose::OpenCutscene => "Open cutscene",
            DialogPurpose::OpenCharacter => "Open character or rig file",
            DialogPurpose::OpenAudio => "Open voice line",
            DialogPurpose::SaveAs => "Save cutscene as",
            DialogPurpose::Export(_) => "Export",
        }
    }

    /// File name endings listed.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            DialogPurpose::OpenCutscene | DialogPurpose::SaveAs => &[".cutscene.ron"],
            DialogPurpose::OpenCharacter => &[".glb", ".gltf", ".facerig.ron"],
            DialogPurpose::OpenAudio => AUDIO_EXTENSIONS,
            DialogPurpose::Export(kind) => match kind {
                ExportKind::Glb => &[".glb"],
                ExportKind::RhubarbTsv => &[".tsv"],
                ExportKind::RhubarbJson => &[".json"],
                ExportKind::LiveLinkCsv => &[".csv"],
            },
        }
    }

    /// Whether the action writes the file.
    pub fn saves(self) -> bool {
        matches!(self, DialogPurpose::SaveAs | DialogPurpose::Export(_))
    }
}

/// One entry of the listing.
#[derive(Clone, Debug, PartialEq)]
struct Entry {
    name: String,
    is_dir: bool,
}

/// An open file browser.
#[derive(Clone, Debug)]
pub struct FileDialog {
    /// What it is for.
    pub purpose: DialogPurpose,
    /// The folder listed.
    pub dir: PathBuf,
    /// The name (or whole path) typed or clicked.
    pub name: String,
    entries: Vec<Entry>,
    error: Option<String>,
}

/// What the user did with the dialog this frame.
#[derive(Clone, Debug, PartialEq)]
pub enum DialogOutcome {
    /// Still open.
    Open,
    /// Closed without choosing.
    Cancelled,
    /// This file was chosen.
    Chosen(PathBuf),
}

impl FileDialog {
    /// A browser for `purpose` in `dir`, with `name` filled in.
    pub fn new(purpose: DialogPurpose, dir: PathBuf, name: String) -> FileDialog {
        let mut dialog = FileDialog { purpose, dir, name, entries: Vec::new(), error: None };
        dialog.refresh();
        dialog
    }

    /// Lists the folder again.
    pub fn refresh(&mut self) {
        self.entries.clear();
        self.error = None;
        let exts = self.purpose.extensions();
        match std::fs::read_dir(&self.dir) {
            Err(e) => self.error = Some(format!("{}: {e}", self.dir.display())),
            Ok(read) => {
                for entry in read.flatten() {
                    let name = entry.file_name().to_string_lossy().into_owned();
                    if name.starts_with('.') {
                        continue;
                    }
                    let is_dir = entry.file_type().map(|t| t.is_dir()).unwrap_or(false);
                    if is_dir || exts.iter().any(|e| name.to_ascii_lowercase().ends_with(e)) {
                        self.entries.push(Entry { name, is_dir });
                    }
                }
            }
        }
        self.entries.sort_by(|a, b| b.is_dir.cmp(&a.is_dir).then_with(|| a.name.to_lowercase().cmp(&b.name.to_lowercase())));
    }

    /// Lists another folder.
    pub fn enter(&mut self, dir: PathBuf) {
        self.dir = dir;
        self.refresh();
    }

    /// The file the name field names (a whole path, or a name in the listed folder).
    pub fn chosen(&self) -> Option<PathBuf> {
        let name = self.name.trim();
        if name.is_empty() {
            return None;
        }
        let typed = Path::new(name);
        Some(if typed.is_absolute() { typed.to_path_buf() } else { self.dir.join(typed) })
    }
}

/// Shows `dialog` as a window.
pub fn dialog_ui(ctx: &egui::Context, dialog: &mut FileDialog) -> DialogOutcome {
    let mut outcome = DialogOutcome::Open;
    let mut open = true;
    egui::Window::new(dialog.purpose.title())
        .id(egui::Id::new("studio_file_dialog"))
        .collapsible(false)
        .resizable(true)
        .default_size([520.0, 380.0])
        .anchor(egui::Align2::CENTER_CENTER, [0.0, 0.0])
        .open(&mut open)
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                if ui.button("⬆ Up").on_hover_text("the folder above").clicked()
                    && let Some(parent) = dialog.dir.parent().map(Path::to_path_buf)
                {
                    dialog.enter(parent);
                }
                ui.label(egui::RichText::new(dialog.dir.display().to_string()).monospace());
            });
            ui.separator();
            let mut enter = None;
            egui::ScrollArea::vertical().max_height(240.0).auto_shrink([false, false]).show(ui, |ui| {
                if let Some(error) = &dialog.error {
                    ui.colored_label(ui.visuals().error_fg_color, error);
                }
                for entry in &dialog.entries {
                    let text = if entry.is_dir { format!("📁 {}", entry.name) } else { format!("📄 {}", entry.name) };
                    let selected = !entry.is_dir && dialog.name == entry.name;
                    let response = ui.selectable_label(selected, text);
                    if response.clicked() {
                        if entry.is_dir {
                            enter = Some(dialog.dir.join(&entry.name));
                        } else {
                            dialog.name = entry.name.clone();
                        }
                    }
                    if response.double_clicked() && !entry.is_dir {
                        outcome = DialogOutcome::Chosen(dialog.dir.join(&entry.name));
                    }
                }
                if dialog.entries.is_empty() && dialog.error.is_none() {
                    ui.weak(format!("no {} files here", dialog.purpose.extensions().join(" / ")));
                }
            });
            if let Some(dir) = enter {
                dialog.enter(dir);
            }
            ui.separator();
            ui.horizontal(|ui| {
                ui.label("File:");
                let field = ui.add(egui::TextEdit::singleline(&mut dialog.name).desired_width(320.0).hint_text("name or full path"));
                let pressed_enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
                let verb = if dialog.purpose.saves() { "Save" } else { "Open" };
                if (ui.add_enabled(dialog.chosen().is_some(), egui::Button::new(verb)).clicked() || pressed_enter)
                    && let Some(path) = dialog.chosen()
                {
                    if path.is_dir() {
                        dialog.name.clear();
                        dialog.enter(path);
                    } else {
                        outcome = DialogOutcome::Chosen(path);
                    }
                }
                if ui.button("Cancel").clicked() {
                    outcome = DialogOutcome::Cancelled;
                }
            });
        });
    if !open && outcome == DialogOutcome::Open {
        outcome = DialogOutcome::Cancelled;
    }
    outcome
}
