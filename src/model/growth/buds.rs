//! The live buds of a skeleton, listed once per iteration with their positions and default
//! directions. A bud is named by its internode and whether it is the lateral one.

use glam::Vec3;
use rayon::prelude::*;

use super::extension::BranchingAngle;
use crate::model::skeleton::Skeleton;

/// A bud: `internode << 1 | lateral`. Sorting by id sorts by internode, terminal first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct BudId(u32);

impl BudId {
    /// The terminal (`lateral = false`) or lateral bud of `internode`.
    #[inline]
    pub(crate) fn new(internode: usize, lateral: bool) -> Self {
        Self((internode as u32) << 1 | lateral as u32)
    }

    /// Index of the internode the bud sits on (at its tip).
    #[inline]
    pub(crate) fn internode(self) -> usize {
        (self.0 >> 1) as usize
    }

    /// True for the lateral bud.
    #[inline]
    pub(crate) fn is_lateral(self) -> bool {
        self.0 & 1 == 1
    }
}

/// Every live bud, in ascending id order, with its position and default direction.
#[derive(Clone, Debug, Default)]
pub(crate) struct BudList {
    /// Bud ids, ascending.
    pub ids: Vec<BudId>,
    /// Position of each bud (its internode's tip, plant space, m).
    pub pos: Vec<Vec3>,
    /// Default growth direction of each bud (unit).
    pub dir: Vec<Vec3>,
}

impl BudList {
    /// Number of buds.
    pub(crate) fn len(&self) -> usize {
        self.ids.len()
    }

    /// Refills the list from `skel`.
    pub(crate) fn collect(&mut self, skel: &Skeleton, angle: BranchingAngle) {
        self.ids.clear();
        // In parallel, in internode order (rayon keeps the order when it collects).
        self.ids.par_extend(
            skel.internodes
                .par_iter()
                .enumerate()
                .with_min_len(8192)
                .flat_map_iter(|(i, n)| {
                    let terminal = n.has_terminal_bud().then(|| BudId::new(i, false));
                    let lateral = n.has_lateral_bud().then(|| BudId::new(i, true));
                    terminal.into_iter().chain(lateral)
                }),
        );
        self.pos.clear();
        self.dir.clear();
        self.ids
            .par_iter()
            .with_min_len(4096)
            .map(|&b| {
                let n = &skel.internodes[b.internode()];
                let dir = if b.is_lateral() {
                    angle.lateral_direction(n)
                } else {
                    n.direction
                };
                (n.tip_plant_m(), dir)
            })
            .unzip_into_vecs(&mut self.pos, &mut self.dir);
    }
}
