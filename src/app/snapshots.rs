//! The skeleton after every iteration of a growth run, kept within a memory budget, so the
//! scrubber shows any earlier iteration without regrowing.

use std::sync::Arc;

use crate::model::skeleton::{Internode, Skeleton};

/// Memory the per-iteration skeletons may take before every other one is dropped (bytes).
pub const SNAPSHOT_BUDGET_BYTES: usize = 512 << 20;

/// Skeletons after each iteration (every `stride`-th once the budget is reached; the last is
/// always kept).
#[derive(Clone, Debug, Default)]
pub struct Snapshots {
    items: Vec<(u32, Arc<Skeleton>)>,
    stride: u32,
    bytes: usize,
    budget_bytes: usize,
}

impl Snapshots {
    /// Empty, with a memory budget (bytes).
    pub fn with_budget(budget_bytes: usize) -> Self {
        Self {
            items: Vec::new(),
            stride: 1,
            bytes: 0,
            budget_bytes,
        }
    }

    /// Whether the skeleton after `iteration` would be kept past the next push: the growth thread
    /// copies only those (and the last), not every iteration the stride thins away at once.
    pub fn keeps(&self, iteration: u32) -> bool {
        iteration.is_multiple_of(self.stride)
    }

    /// Every how many iterations one is kept (1: all).
    pub fn stride(&self) -> u32 {
        self.stride
    }

    /// The memory budget (bytes).
    pub fn budget_bytes(&self) -> usize {
        self.budget_bytes
    }

    /// Which iterations the scrubber has: "every iteration" or "every 4th iteration".
    pub fn stride_report(&self) -> String {
        match self.stride {
            1 => "every iteration".to_string(),
            n => format!("every {} iteration", ordinal(n)),
        }
    }

    /// How many are kept and the memory they hold against the budget: "43 kept, 498 of 512 MB".
    pub fn memory_report(&self) -> String {
        let mb = |b: usize| b as f64 / (1 << 20) as f64;
        // Whole MB for the real budget; a small one (tests) needs decimals to say anything.
        let decimals = if self.budget_bytes < 10 << 20 { 2 } else { 0 };
        format!(
            "{} kept, {:.*} of {:.*} MB",
            self.items.len(),
            decimals,
            mb(self.bytes),
            decimals,
            mb(self.budget_bytes)
        )
    }

    /// Both: "every 4th iteration: 43 kept, 498 of 512 MB".
    pub fn budget_report(&self) -> String {
        format!("{}: {}", self.stride_report(), self.memory_report())
    }

    /// Keeps the skeleton after `iteration`; past the budget, thins the older ones to every
    /// other kept iteration (the newest stays, so the grown plant is always there).
    pub fn push(&mut self, iteration: u32, skeleton: Arc<Skeleton>) {
        // The previous newest was kept unconditionally; drop it now if it is off the stride.
        if let Some(&(last, _)) = self.items.last()
            && self.items.len() > 1
            && !last.is_multiple_of(self.stride)
        {
            let (_, s) = self.items.pop().expect("checked non-empty");
            self.bytes -= skeleton_bytes(&s);
        }
        self.bytes += skeleton_bytes(&skeleton);
        self.items.push((iteration, skeleton));
        while self.bytes > self.budget_bytes && self.items.len() > 2 {
            self.stride = self.stride.saturating_mul(2);
            let newest = self.items.len() - 1;
            let stride = self.stride;
            let mut bytes = 0;
            let mut k = 0;
            self.items.retain(|(it, s)| {
                let keep = k == newest || it.is_multiple_of(stride);
                k += 1;
                if keep {
                    bytes += skeleton_bytes(s);
                }
                keep
            });
            self.bytes = bytes;
        }
    }

    /// The kept skeleton at or before `iteration` (the first one if none is): (its iteration, it).
    pub fn at(&self, iteration: u32) -> Option<(u32, Arc<Skeleton>)> {
        let k = self.items.partition_point(|(it, _)| *it <= iteration);
        let (it, s) = self.items.get(k.saturating_sub(1))?;
        Some((*it, s.clone()))
    }

    /// The newest (the grown plant).
    pub fn last(&self) -> Option<(u32, Arc<Skeleton>)> {
        self.items.last().map(|(it, s)| (*it, s.clone()))
    }

    /// Iterations kept, oldest first.
    pub fn iterations(&self) -> Vec<u32> {
        self.items.iter().map(|(it, _)| *it).collect()
    }

    /// Memory held (bytes).
    pub fn bytes(&self) -> usize {
        self.bytes
    }
}

/// "2nd", "3rd", "4th", "11th", "21st".
fn ordinal(n: u32) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

fn skeleton_bytes(s: &Skeleton) -> usize {
    s.internodes.len() * size_of::<Internode>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn skeleton_of(n: usize) -> Arc<Skeleton> {
        Arc::new(Skeleton {
            internodes: vec![Internode::seedling(0.1, 0.01); n],
            ..Default::default()
        })
    }

    #[test]
    fn snapshots_keep_every_iteration_under_budget_and_thin_past_it() {
        let mut s = Snapshots::with_budget(usize::MAX);
        for it in 0..10 {
            s.push(it, skeleton_of(1));
        }
        assert_eq!(s.iterations(), (0..10).collect::<Vec<_>>());
        assert_eq!(s.at(4).unwrap().0, 4);
        assert_eq!(s.at(99).unwrap().0, 9);

        let one = size_of::<Internode>();
        let mut s = Snapshots::with_budget(10 * one);
        for it in 0..20 {
            s.push(it, skeleton_of(1));
            assert!(s.bytes() <= 10 * one, "over budget at {it}");
            assert_eq!(s.last().unwrap().0, it, "the newest is always kept");
        }
        let kept = s.iterations();
        assert!(kept.len() >= 5, "{kept:?}");
        // Asking for a dropped iteration gives the nearest earlier one.
        let gap = (1..19).find(|it| !kept.contains(it)).unwrap();
        assert!(s.at(gap).unwrap().0 < gap);
        assert!(s.stride() > 1);
        assert!(s.budget_report().starts_with(&format!("every {}", ordinal(s.stride()))));
    }

    #[test]
    fn pushing_only_kept_iterations_gives_the_same_history() {
        // The growth thread copies only iterations `keeps` accepts, plus the last: the history
        // thins the same way as pushing every iteration (the stride may double at a different
        // push, since a copy about to be dropped no longer counts against the budget).
        let one = size_of::<Internode>();
        let (mut every, mut kept) = (Snapshots::with_budget(40 * one), Snapshots::with_budget(40 * one));
        for it in 0..30u32 {
            let s = skeleton_of(1 + it as usize / 3);
            every.push(it, s.clone());
            if kept.keeps(it) || it == 29 {
                kept.push(it, s);
            }
        }
        assert_eq!(every.last().unwrap().0, 29);
        assert_eq!(kept.last().unwrap().0, 29);
        assert!(kept.bytes() <= 40 * one);
        let its = kept.iterations();
        assert!(
            its[..its.len() - 1].iter().all(|it| it.is_multiple_of(kept.stride())),
            "{its:?}"
        );
        assert!(kept.stride() <= every.stride());
        assert!(
            its.len() >= every.iterations().len(),
            "{its:?} {:?}",
            every.iterations()
        );
    }

    #[test]
    fn the_budget_report_names_the_stride_and_the_memory() {
        let s = Snapshots::with_budget(512 << 20);
        assert_eq!(s.budget_report(), "every iteration: 0 kept, 0 of 512 MB");
        assert_eq!(
            [1, 2, 3, 4, 11, 12, 13, 21, 22, 101].map(ordinal),
            [
                "1st", "2nd", "3rd", "4th", "11th", "12th", "13th", "21st", "22nd", "101st"
            ]
        );
    }
}
