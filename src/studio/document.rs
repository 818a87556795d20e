//! The document the studio edits, with its undo history: the cutscene, the file it belongs to,
//! and whether it has changes not yet saved (and not yet autosaved). Plain data: the state checks
//! and prepares every edit against the loaded media before it is committed here, so what this
//! holds is always a valid cutscene. Imports `history`.

use std::path::{Path, PathBuf};

use crate::cutscene::Cutscene;

use super::history::{History, ProfileState};

/// The cutscene being edited, its file, its unsaved state and its history.
#[derive(Clone, Debug)]
pub struct Document {
    cutscene: Cutscene,
    path: Option<PathBuf>,
    dirty: bool,
    autosave_pending: bool,
    history: History,
}

impl Document {
    /// An untitled document with nothing to save.
    pub fn new(cutscene: Cutscene) -> Document {
        Document { cutscene, path: None, dirty: false, autosave_pending: false, history: History::default() }
    }

    /// The cutscene.
    pub fn cutscene(&self) -> &Cutscene {
        &self.cutscene
    }

    /// The file it was opened from or last saved to (`None`: untitled).
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Whether it has changes not saved to its file.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Whether it has changes the recovery file does not hold yet.
    pub fn autosave_pending(&self) -> bool {
        self.autosave_pending
    }

    /// What Undo would take back.
    pub fn undo_label(&self) -> Option<&str> {
        self.history.undo_label()
    }

    /// What Redo would do again.
    pub fn redo_label(&self) -> Option<&str> {
        self.history.redo_label()
    }

    /// Makes `next` the cutscene by the edit `label` (one undo step); returns the one before.
    pub fn commit(&mut self, label: &str, next: Cutscene) -> Cutscene {
        let before = std::mem::replace(&mut self.cutscene, next);
        self.history.record(label, before.clone());
        self.mark_dirty();
        before
    }

    /// Makes `next` the cutscene without an undo step of its own (a key being dragged: the whole
    /// drag is recorded when it ends, by [`Document::record`]); returns the one before.
    pub fn replace_in_progress(&mut self, next: Cutscene) -> Cutscene {
        std::mem::replace(&mut self.cutscene, next)
    }

    /// Records `before` as the state an edit named `label` left (an edit made in steps).
    pub fn record(&mut self, label: &str, before: Cutscene) {
        self.history.record(label, before);
        self.mark_dirty();
    }

    /// Records an edit that also changed a sketch profile, with the profile as it was.
    pub fn record_with_profile(&mut self, label: &str, before: Cutscene, profile: ProfileState) {
        self.history.record_with_profile(label, before, profile);
    }

    /// Adds the profile as it was to the last recorded edit.
    pub fn attach_profile(&mut self, profile: ProfileState) {
        self.history.attach_profile(profile);
    }

    /// The keys as preparing put them (sorted, clamped): the same document, so no undo step.
    pub fn set_prepared_keys(&mut self, keys: Vec<crate::cutscene::CutsceneKey>) {
        self.cutscene.keys = keys;
    }

    /// One step back (`redo` false) or forward through the history; `restore` puts back a
    /// profile an edit had changed. Returns the step's label (`None`: nothing to step to).
    pub fn step(&mut self, redo: bool, restore: &mut dyn FnMut(ProfileState) -> ProfileState) -> Option<String> {
        let label = if redo { self.history.redo(&mut self.cutscene, restore) } else { self.history.undo(&mut self.cutscene, restore) };
        if label.is_some() {
            self.mark_dirty();
        }
        label
    }

    /// Replaces the whole document (open, new, recover): not an edit, so the history starts over
    /// and nothing is unsaved. Returns the cutscene before.
    pub fn replace(&mut self, cutscene: Cutscene, path: Option<PathBuf>) -> Cutscene {
        self.path = path;
        self.history.clear();
        self.dirty = false;
        self.autosave_pending = false;
        std::mem::replace(&mut self.cutscene, cutscene)
    }

    /// Marks it changed since it was saved (and due for an autosave).
    pub fn mark_dirty(&mut self) {
        self.dirty = true;
        self.autosave_pending = true;
    }

    /// It was saved to `path`, which it now belongs to.
    pub fn saved_as(&mut self, path: PathBuf) {
        self.path = Some(path);
        self.dirty = false;
        self.autosave_pending = false;
    }

    /// The recovery file holds it now (or writing it failed and was reported once).
    pub fn autosaved(&mut self) {
        self.autosave_pending = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_edit_is_unsaved_until_saved_and_undo_takes_it_back() {
        let mut doc = Document::new(Cutscene::new("a.glb"));
        assert!(!doc.is_dirty() && doc.undo_label().is_none());
        let mut next = doc.cutscene().clone();
        next.name = "renamed".into();
        let before = doc.commit("rename", next);
        assert_eq!(before.name, "");
        assert!(doc.is_dirty() && doc.autosave_pending());
        assert_eq!(doc.undo_label(), Some("rename"));
        doc.autosaved();
        assert!(doc.is_dirty() && !doc.autosave_pending());
        doc.saved_as(PathBuf::from("/tmp/a.cutscene.ron"));
        assert!(!doc.is_dirty());
        assert_eq!(doc.step(false, &mut |p: ProfileState| p), Some("rename".into()));
        assert_eq!(doc.cutscene().name, "");
        assert!(doc.is_dirty(), "an undo is a change to save");
        assert_eq!(doc.step(true, &mut |p: ProfileState| p), Some("rename".into()));
        assert_eq!(doc.cutscene().name, "renamed");
        doc.replace(Cutscene::new("b.glb"), None);
        assert!(!doc.is_dirty() && doc.undo_label().is_none() && doc.path().is_none());
    }
}
