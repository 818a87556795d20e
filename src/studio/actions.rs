//! The studio's one action table: every command a menu item, a keyboard shortcut or the help
//! window names is one row of [`ACTIONS`] (label, menu, shortcut), and [`StudioAction::enabled`]
//! and [`StudioAction::run`] say when it may run and what it does. The menus, the shortcut handler
//! and the shortcut window all read the table, so a command cannot be in one and missing from
//! another. May import `state`, `dialog` and `files`; the panels import it.

use bevy_egui::egui::{Key, KeyboardShortcut, Modifiers};

use super::dialog::DialogPurpose;
use super::storage::ExportKind;
use super::state::{PendingAction, SketchMode, StudioRequest, StudioState};

/// A command of the studio.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum StudioAction {
    /// File > New.
    New,
    /// File > Open cutscene.
    Open,
    /// File > Open character or rig.
    OpenCharacter,
    /// File > Open audio.
    OpenAudio,
    /// File > Save.
    Save,
    /// File > Save as.
    SaveAs,
    /// File > Export > glb.
    ExportGlb,
    /// File > Quit.
    Quit,
    /// Edit > Undo.
    Undo,
    /// Edit > Redo.
    Redo,
    /// Edit > Delete key.
    DeleteKey,
    /// Edit > Add key from the pose slots (pose mode).
    AddKey,
    /// Playback > Play / pause.
    PlayPause,
    /// Playback > To the start.
    ToStart,
    /// Playback > Loop.
    Loop,
    /// Playback > Back a tenth of a second.
    Back,
    /// Playback > On a tenth of a second.
    Forward,
    /// Playback > Previous key.
    PreviousKey,
    /// Playback > Next key.
    NextKey,
    /// View > Frame the face.
    FrameFace,
    /// View > Classification table.
    ClassificationTable,
    /// Help > Keyboard shortcuts.
    Shortcuts,
}

/// The menu an action is listed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Menu {
    /// File.
    File,
    /// Edit.
    Edit,
    /// Playback.
    Playback,
    /// View.
    View,
    /// Help.
    Help,
}

impl Menu {
    /// The menus in menu-bar order.
    pub const ALL: [Menu; 5] = [Menu::File, Menu::Edit, Menu::Playback, Menu::View, Menu::Help];

    /// The menu's title.
    pub fn title(self) -> &'static str {
        match self {
            Menu::File => "File",
            Menu::Edit => "Edit",
            Menu::Playback => "Playback",
            Menu::View => "View",
            Menu::Help => "Help",
        }
    }
}

/// One row of the action table.
#[derive(Clone, Copy, Debug)]
pub struct ActionEntry {
    /// The command.
    pub action: StudioAction,
    /// Its name in the menu and the shortcut window (the menu may say more, e.g. what Undo undoes).
    pub label: &'static str,
    /// Where it is listed.
    pub menu: Menu,
    /// A separator goes above it in its menu.
    pub separated: bool,
    /// Its shortcut.
    pub shortcut: KeyboardShortcut,
    /// A second shortcut for the same command (the other platforms' habit).
    pub alternate: Option<KeyboardShortcut>,
}

const fn entry(action: StudioAction, label: &'static str, menu: Menu, shortcut: KeyboardShortcut) -> ActionEntry {
    ActionEntry { action, label, menu, separated: false, shortcut, alternate: None }
}

const fn key(modifiers: Modifiers, key: Key) -> KeyboardShortcut {
    KeyboardShortcut::new(modifiers, key)
}

const CMD: Modifiers = Modifiers::COMMAND;
const CMD_SHIFT: Modifiers = Modifiers::COMMAND.plus(Modifiers::SHIFT);
const NONE: Modifiers = Modifiers::NONE;

/// Every command, in menu order (which is the enum's order).
pub const ACTIONS: [ActionEntry; 22] = {
    use StudioAction::*;
    [
        entry(New, "New", Menu::File, key(CMD, Key::N)),
        entry(Open, "Open cutscene...", Menu::File, key(CMD, Key::O)),
        entry(OpenCharacter, "Open character or rig...", Menu::File, key(CMD_SHIFT, Key::O)),
        entry(OpenAudio, "Open audio...", Menu::File, key(CMD_SHIFT, Key::A)),
        ActionEntry { separated: true, ..entry(Save, "Save", Menu::File, key(CMD, Key::S)) },
        entry(SaveAs, "Save as...", Menu::File, key(CMD_SHIFT, Key::S)),
        entry(ExportGlb, "Export .glb...", Menu::File, key(CMD, Key::E)),
        ActionEntry { separated: true, ..entry(Quit, "Quit", Menu::File, key(CMD, Key::Q)) },
        entry(Undo, "Undo", Menu::Edit, key(CMD, Key::Z)),
        ActionEntry { alternate: Some(key(CMD, Key::Y)), ..entry(Redo, "Redo", Menu::Edit, key(CMD_SHIFT, Key::Z)) },
        ActionEntry {
            separated: true,
            alternate: Some(key(NONE, Key::Backspace)),
            ..entry(DeleteKey, "Delete key", Menu::Edit, key(NONE, Key::Delete))
        },
        entry(AddKey, "Add key from pose", Menu::Edit, key(NONE, Key::K)),
        entry(PlayPause, "Play / pause", Menu::Playback, key(NONE, Key::Space)),
        entry(ToStart, "To the start", Menu::Playback, key(NONE, Key::Home)),
        entry(Loop, "Loop", Menu::Playback, key(NONE, Key::L)),
        entry(Back, "Back 0.1 s", Menu::Playback, key(NONE, Key::ArrowLeft)),
        entry(Forward, "On 0.1 s", Menu::Playback, key(NONE, Key::ArrowRight)),
        entry(PreviousKey, "Previous key", Menu::Playback, key(Modifiers::SHIFT, Key::ArrowLeft)),
        entry(NextKey, "Next key", Menu::Playback, key(Modifiers::SHIFT, Key::ArrowRight)),
        entry(FrameFace, "Frame the face", Menu::View, key(NONE, Key::F)),
        entry(ClassificationTable, "Classification table", Menu::View, key(NONE, Key::T)),
        entry(Shortcuts, "Keyboard shortcuts", Menu::Help, key(NONE, Key::F1)),
    ]
};

// Row `i` of the table is the action with discriminant `i` (checked when compiling), so an action
// finds its row by index; `StudioAction::run` matching every action keeps the two in step.
const _: () = {
    let mut i = 0;
    while i < ACTIONS.len() {
        assert!(ACTIONS[i].action as usize == i, "ACTIONS must list the actions in declaration order");
        i += 1;
    }
};

/// Gestures of the pointer, which have no key (listed in the shortcut window after the table).
pub const POINTER_GESTURES: [(&str, &str); 2] = [
    ("Look there (gaze key at the playhead)", "Alt+click the 3D view"),
    ("Add, change or remove a look", "right-click the Gaze lane"),
];

impl StudioAction {
    /// This action's row of [`ACTIONS`].
    pub fn entry(self) -> &'static ActionEntry {
        &ACTIONS[self as usize]
    }

    /// Whether a key without Ctrl/Cmd runs it: such shortcuts are left to a text field that has
    /// the keyboard, and to the open file browser.
    pub fn is_plain_key(self) -> bool {
        !self.entry().shortcut.modifiers.command
    }

    /// Whether it can run now (a disabled menu item, an ignored shortcut).
    pub fn enabled(self, state: &StudioState) -> bool {
        match self {
            StudioAction::Undo => state.undo_label().is_some(),
            StudioAction::Redo => state.redo_label().is_some(),
            StudioAction::DeleteKey => state.selected_key().is_some(),
            StudioAction::AddKey => state.sketch_mode() == SketchMode::Pose,
            _ => true,
        }
    }

    /// What the menu item says now (Undo names the edit, Play becomes Pause while playing).
    pub fn menu_label(self, state: &StudioState) -> String {
        match self {
            StudioAction::Undo => state.undo_label().map_or_else(|| "Undo".into(), |l| format!("Undo {l}")),
            StudioAction::Redo => state.redo_label().map_or_else(|| "Redo".into(), |l| format!("Redo {l}")),
            StudioAction::PlayPause => if state.transport.playing { "Pause" } else { "Play" }.into(),
            StudioAction::Loop => if state.transport.looping { "Loop: on" } else { "Loop: off" }.into(),
            _ => self.entry().label.into(),
        }
    }

    /// Runs it (whatever [`StudioAction::enabled`] says: the caller checks).
    pub fn run(self, state: &mut StudioState) {
        match self {
            StudioAction::New => state.ask(PendingAction::New),
            StudioAction::Open => state.ask(PendingAction::Open(None)),
            StudioAction::OpenCharacter => state.open_dialog(DialogPurpose::OpenCharacter),
            StudioAction::OpenAudio => state.open_dialog(DialogPurpose::OpenAudio),
            StudioAction::Save => {
                state.save();
            }
            StudioAction::SaveAs => state.open_dialog(DialogPurpose::SaveAs),
            StudioAction::ExportGlb => state.open_dialog(DialogPurpose::Export(ExportKind::Glb)),
            StudioAction::Quit => state.ask(PendingAction::Quit),
            StudioAction::Undo => state.undo(),
            StudioAction::Redo => state.redo(),
            StudioAction::DeleteKey => state.delete_selected_key(),
            StudioAction::AddKey => state.add_key_from_slots(),
            StudioAction::PlayPause => state.toggle_play(),
            StudioAction::ToStart => state.seek(0.0),
            StudioAction::Loop => {
                let looping = !state.transport.looping;
                state.set_looping(looping);
            }
            StudioAction::Back => step(state, -0.1),
            StudioAction::Forward => step(state, 0.1),
            StudioAction::PreviousKey => jump_key(state, false),
            StudioAction::NextKey => jump_key(state, true),
            StudioAction::FrameFace => state.request(StudioRequest::FrameFace),
            StudioAction::ClassificationTable => state.ui.show_table = !state.ui.show_table,
            StudioAction::Shortcuts => state.ui.show_shortcuts = !state.ui.show_shortcuts,
        }
    }
}

/// The actions in the order the shortcut handler tries them: those whose shortcut holds Shift
/// first, because egui matches Ctrl+S on Ctrl+Shift+S too (and Left on Shift+Left).
pub fn shortcut_order() -> impl Iterator<Item = &'static ActionEntry> {
    let shifted = |e: &&ActionEntry| e.shortcut.modifiers.shift;
    ACTIONS.iter().filter(shifted).chain(ACTIONS.iter().filter(move |e| !shifted(e)))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_action_has_one_row_and_no_two_rows_share_a_key() {
        let mut seen = std::collections::HashSet::new();
        for e in &ACTIONS {
            assert!(seen.insert(e.action), "{:?} has two rows", e.action);
            assert_eq!(e.action.entry().action, e.action);
        }
        let keys: Vec<KeyboardShortcut> = ACTIONS.iter().flat_map(|e| std::iter::once(e.shortcut).chain(e.alternate)).collect();
        for (i, a) in keys.iter().enumerate() {
            for b in &keys[i + 1..] {
                assert!(a != b, "two actions share {a:?}");
            }
        }
    }

    #[test]
    fn shifted_shortcuts_are_tried_first() {
        let order: Vec<StudioAction> = shortcut_order().map(|e| e.action).collect();
        assert_eq!(order.len(), ACTIONS.len());
        let at = |a| order.iter().position(|x| *x == a).unwrap();
        assert!(at(StudioAction::SaveAs) < at(StudioAction::Save));
        assert!(at(StudioAction::OpenCharacter) < at(StudioAction::Open));
        assert!(at(StudioAction::Redo) < at(StudioAction::Undo));
        assert!(at(StudioAction::PreviousKey) < at(StudioAction::Back));
    }
}
