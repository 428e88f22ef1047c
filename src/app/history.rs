//! Undo and redo as two stacks of whole states: a document is small (a preset with its strokes),
//! so storing states rather than inverse operations makes every edit undoable the same way.

/// Undo/redo stacks of earlier and later states.
#[derive(Clone, Debug)]
pub(crate) struct History<T> {
    undo: Vec<T>,
    redo: Vec<T>,
    limit: usize,
}

/// Undo steps kept unless the caller asks otherwise.
pub(crate) const DEFAULT_UNDO_LIMIT: usize = 500;

impl<T> Default for History<T> {
    fn default() -> Self {
        Self::with_limit(DEFAULT_UNDO_LIMIT)
    }
}

impl<T> History<T> {
    /// Empty history keeping at most `limit` undo steps (at least 1).
    pub(crate) fn with_limit(limit: usize) -> Self {
        Self {
            undo: Vec::new(),
            redo: Vec::new(),
            limit: limit.max(1),
        }
    }

    /// Records the state before an edit; a new edit forgets what could be redone.
    pub(crate) fn record(&mut self, before: T) {
        self.redo.clear();
        self.undo.push(before);
        if self.undo.len() > self.limit {
            self.undo.remove(0);
        }
    }

    /// The state before the last edit, with `current` kept for redo; `None` when nothing to undo.
    pub(crate) fn undo(&mut self, current: T) -> Result<T, T> {
        match self.undo.pop() {
            Some(before) => {
                self.redo.push(current);
                Ok(before)
            }
            None => Err(current),
        }
    }

    /// The state the last undo left, with `current` kept for undo; `Err(current)` when nothing to redo.
    pub(crate) fn redo(&mut self, current: T) -> Result<T, T> {
        match self.redo.pop() {
            Some(after) => {
                self.undo.push(current);
                Ok(after)
            }
            None => Err(current),
        }
    }

    /// Whether there is an edit to undo.
    pub(crate) fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is an undone edit to redo.
    pub(crate) fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
}

/// A document's edits: the state last committed and the history before it. The document itself
/// stays with its owner, which edits it freely and commits when an edit is done (a drag released),
/// so each commit is one undo step.
#[derive(Clone, Debug)]
pub(crate) struct Edits<T> {
    committed: T,
    history: History<T>,
}

impl<T: Clone + PartialEq> Edits<T> {
    /// No history, with `doc` as the committed state.
    pub(crate) fn new(doc: &T) -> Self {
        Self {
            committed: doc.clone(),
            history: History::default(),
        }
    }

    /// The committed state, for a change that is not an edit (carried over, never undone).
    pub(crate) fn committed_mut(&mut self) -> &mut T {
        &mut self.committed
    }

    /// Records `doc`'s edits since the last commit as one undo step; returns whether there were
    /// any.
    pub(crate) fn commit(&mut self, doc: &T) -> bool {
        if *doc == self.committed {
            return false;
        }
        let before = std::mem::replace(&mut self.committed, doc.clone());
        self.history.record(before);
        true
    }

    /// Sets `doc` to the state before its last edit (committing a pending one first); returns
    /// whether there was one.
    pub(crate) fn undo(&mut self, doc: &mut T) -> bool {
        self.commit(doc);
        self.step(doc, History::undo)
    }

    /// Sets `doc` to the state the last undo left; returns whether there was one.
    pub(crate) fn redo(&mut self, doc: &mut T) -> bool {
        self.commit(doc);
        self.step(doc, History::redo)
    }

    fn step(&mut self, doc: &mut T, go: fn(&mut History<T>, T) -> Result<T, T>) -> bool {
        match go(&mut self.history, self.committed.clone()) {
            Ok(state) => {
                self.committed = state.clone();
                *doc = state;
                true
            }
            Err(_) => false,
        }
    }

    /// Whether undo / redo would change `doc`.
    pub(crate) fn can_undo_redo(&self, doc: &T) -> (bool, bool) {
        (
            self.history.can_undo() || *doc != self.committed,
            self.history.can_redo(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undo_redo_walks_back_and_forth_and_a_new_edit_drops_redo() {
        let mut h = History::default();
        let mut s = 0;
        for next in 1..=3 {
            h.record(s);
            s = next;
        }
        s = h.undo(s).unwrap();
        assert_eq!(s, 2);
        s = h.undo(s).unwrap();
        assert_eq!(s, 1);
        s = h.redo(s).unwrap();
        assert_eq!(s, 2);
        h.record(s);
        s = 10;
        assert!(!h.can_redo());
        assert_eq!(h.redo(s), Err(10));
        assert_eq!(h.undo(s), Ok(2));
    }

    #[test]
    fn limit_drops_the_oldest() {
        let mut h = History::with_limit(2);
        for s in 0..5 {
            h.record(s);
        }
        assert_eq!(h.undo(5), Ok(4));
        assert_eq!(h.undo(4), Ok(3));
        assert_eq!(h.undo(3), Err(3));
    }

    #[test]
    fn edits_commit_once_per_change_and_undo_a_pending_edit() {
        let mut doc = 1;
        let mut e = Edits::new(&doc);
        assert!(!e.commit(&doc), "nothing changed");
        assert_eq!(e.can_undo_redo(&doc), (false, false));
        doc = 2;
        assert_eq!(e.can_undo_redo(&doc), (true, false), "a pending edit can be undone");
        assert!(e.commit(&doc));
        doc = 3;
        // Undo commits the pending 3 first, then goes back from it to 2.
        assert!(e.undo(&mut doc));
        assert_eq!(doc, 2);
        assert!(e.undo(&mut doc));
        assert_eq!(doc, 1);
        assert!(!e.undo(&mut doc));
        assert_eq!(doc, 1);
        assert!(e.redo(&mut doc) && e.redo(&mut doc));
        assert_eq!(doc, 3);
        assert!(!e.redo(&mut doc));
    }
}
