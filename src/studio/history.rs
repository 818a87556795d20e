//! Undo and redo: whole snapshots of the document, each with the name of the edit that left it.
//! A cutscene is a few kilobytes (its strokes included), so snapshots are cheap and restoring one
//! is exact, whatever the edit was.

use crate::cutscene::Cutscene;

/// Most snapshots kept; the oldest are dropped first.
pub const HISTORY_LIMIT: usize = 200;

/// A document as it was before an edit.
#[derive(Clone, Debug, PartialEq)]
struct Snapshot {
    /// What the edit was ("move key", "sketch left eye").
    label: String,
    cutscene: Cutscene,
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
        self.undo.push(Snapshot { label: label.to_string(), cutscene: before });
        if self.undo.len() > HISTORY_LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
    }

    /// Undoes the last edit: `current` becomes the snapshot and goes on the redo stack. Returns
    /// the edit's name, or `None` when there is nothing to undo.
    pub fn undo(&mut self, current: &mut Cutscene) -> Option<String> {
        let snapshot = self.undo.pop()?;
        let label = snapshot.label.clone();
        let now = std::mem::replace(current, snapshot.cutscene);
        self.redo.push(Snapshot { label: snapshot.label, cutscene: now });
        Some(label)
    }

    /// Redoes the last undone edit (see [`History::undo`]).
    pub fn redo(&mut self, current: &mut Cutscene) -> Option<String> {
        let snapshot = self.redo.pop()?;
        let label = snapshot.label.clone();
        let now = std::mem::replace(current, snapshot.cutscene);
        self.undo.push(Snapshot { label: snapshot.label, cutscene: now });
        Some(label)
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
        assert_eq!(history.undo(&mut doc).as_deref(), Some("edit 3"));
        assert_eq!(doc, states[2]);
        assert_eq!(history.undo(&mut doc).as_deref(), Some("edit 2"));
        assert_eq!(doc, states[1]);
        assert_eq!(history.redo(&mut doc).as_deref(), Some("edit 2"));
        assert_eq!(doc, states[2]);
        // a new edit drops the redo stack
        history.record("other", doc.clone());
        assert_eq!(history.redo_label(), None);
        assert!(history.redo(&mut doc).is_none());
        while history.undo(&mut doc).is_some() {}
        assert_eq!(doc, Cutscene::new("a.glb"));
    }
}
