//! Undo and redo: whole snapshots of the document, each with the name of the edit that left it.
//! A cutscene is a few kilobytes (its strokes included), so snapshots are cheap and restoring one
//! is exact, whatever the edit was. An edit that also changed a sketch profile (a correction adds
//! the stroke to the user's profile) keeps that profile file's contents and the active profile's
//! name too, so one undo takes both back.

use crate::cutscene::Cutscene;
use crate::sketch::SketchProfile;

/// A sketch profile file and the active profile, as they were around an edit.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileState {
    /// The active profile's name.
    pub active: String,
    /// The name of the profile file the edit changed.
    pub file: String,
    /// That file's contents (`None`: there was no such file).
    pub contents: Option<SketchProfile>,
}

/// Most snapshots kept; the oldest are dropped first.
pub const HISTORY_LIMIT: usize = 200;

/// A document as it was before an edit.
#[derive(Clone, Debug, PartialEq)]
struct Snapshot {
    /// What the edit was ("move key", "sketch left eye").
    label: String,
    cutscene: Cutscene,
    /// The profile as it was, for edits that changed one.
    profile: Option<ProfileState>,
}

/// The undo and redo stacks.
#[derive(Clone, Debug, Default)]
pub struct History {
    undo: Vec<Snapshot>,
    redo: Vec<Snapshot>,
}

impl History {
    /// Records the document as it was before the edit `label`; a new edit forgets the redo stack.
    pub fn record(&mut self, label: &str, before: Cutscene) {
        self.push(Snapshot { label: label.to_string(), cutscene: before, profile: None });
    }

    /// Records an edit that changed a sketch profile too: `profile` is how it was before.
    pub fn record_with_profile(&mut self, label: &str, before: Cutscene, profile: ProfileState) {
        self.push(Snapshot { label: label.to_string(), cutscene: before, profile: Some(profile) });
    }

    /// Adds the profile state of before the last recorded edit to it (an edit that turned out
    /// to change a profile as well).
    pub fn attach_profile(&mut self, profile: ProfileState) {
        if let Some(last) = self.undo.last_mut() {
            last.profile = Some(profile);
        }
    }

    fn push(&mut self, snapshot: Snapshot) {
        self.undo.push(snapshot);
        if self.undo.len() > HISTORY_LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Undoes the last edit: `current` becomes the snapshot and goes on the redo stack. An edit
    /// that changed a profile hands its [`ProfileState`] to `restore`, which puts it back and
    /// returns the state it replaced (kept for redo). Returns the edit's name, or `None` when
    /// there is nothing to undo.
    pub fn undo(&mut self, current: &mut Cutscene, restore: &mut dyn FnMut(ProfileState) -> ProfileState) -> Option<String> {
        let snapshot = self.undo.pop()?;
        let label = snapshot.label.clone();
        let now = Self::swap(snapshot, current, restore);
        self.redo.push(now);
        Some(label)
    }

    /// Redoes the last undone edit (see [`History::undo`]).
    pub fn redo(&mut self, current: &mut Cutscene, restore: &mut dyn FnMut(ProfileState) -> ProfileState) -> Option<String> {
        let snapshot = self.redo.pop()?;
        let label = snapshot.label.clone();
        let now = Self::swap(snapshot, current, restore);
        self.undo.push(now);
        Some(label)
    }

    /// Puts `snapshot` in place and returns what it replaced.
    fn swap(snapshot: Snapshot, current: &mut Cutscene, restore: &mut dyn FnMut(ProfileState) -> ProfileState) -> Snapshot {
        let cutscene = std::mem::replace(current, snapshot.cutscene);
        let profile = snapshot.profile.map(restore);
        Snapshot { label: snapshot.label, cutscene, profile }
    }

    /// The name of the edit [`History::undo`] would undo.
    pub fn undo_label(&self) -> Option<&str> {
        self.undo.last().map(|s| s.label.as_str())
    }

    /// The name of the edit [`History::redo`] would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|s| s.label.as_str())
    }

    /// Forgets everything (a new document).
    pub fn clear(&mut self) {
        self.undo.clear();
        self.redo.clear();
    }

    /// Number of edits that can be undone.
    pub fn undo_depth(&self) -> usize {
        self.undo.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_and_redo_walk_the_snapshots_exactly() {
        let mut history = History::default();
        let mut doc = Cutscene::new("a.glb");
        let states: Vec<Cutscene> = (0..4)
            .map(|i| {
                let mut c = Cutscene::new("a.glb");
                c.name = format!("v{i}");
                c
            })
            .collect();
        for (i, next) in states.iter().enumerate() {
            history.record(&format!("edit {i}"), doc.clone());
            doc = next.clone();
        }
        assert_eq!(history.undo_label(), Some("edit 3"));
        assert_eq!(history.undo(&mut doc, &mut |p| p).as_deref(), Some("edit 3"));
        assert_eq!(doc, states[2]);
        assert_eq!(history.undo(&mut doc, &mut |p| p).as_deref(), Some("edit 2"));
        assert_eq!(doc, states[1]);
        assert_eq!(history.redo(&mut doc, &mut |p| p).as_deref(), Some("edit 2"));
        assert_eq!(doc, states[2]);
        // a new edit drops the redo stack
        history.record("other", doc.clone());
        assert_eq!(history.redo_label(), None);
        assert!(history.redo(&mut doc, &mut |p| p).is_none());
        while history.undo(&mut doc, &mut |p| p).is_some() {}
        assert_eq!(doc, Cutscene::new("a.glb"));
    }

    #[test]
    fn an_edit_with_a_profile_hands_its_state_back_and_keeps_the_replaced_one_for_redo() {
        let mut history = History::default();
        let mut doc = Cutscene::new("a.glb");
        let before = ProfileState { active: "default".into(), file: "mine".into(), contents: None };
        let after = ProfileState { active: "mine".into(), file: "mine".into(), contents: Some(SketchProfile::new("mine")) };
        history.record_with_profile("correct mouth", doc.clone(), before.clone());
        doc.name = "edited".into();
        let mut live = after.clone();
        let mut restore = |state: ProfileState| std::mem::replace(&mut live, state);
        assert_eq!(history.undo(&mut doc, &mut restore).as_deref(), Some("correct mouth"));
        assert_eq!(live, before);
        let mut restore = |state: ProfileState| std::mem::replace(&mut live, state);
        assert_eq!(history.redo(&mut doc, &mut restore).as_deref(), Some("correct mouth"));
        assert_eq!(live, after);
        assert_eq!(doc.name, "edited");
    }
}
