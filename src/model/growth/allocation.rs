//! Bud fate by resource allocation: a basipetal pass gathers light, an acropetal pass shares
//! resource (extended Borchert–Honda, or the priority model).

use super::buds::BudId;
use crate::model::preset::AllocationOptions;
use crate::model::skeleton::{NO_NODE, Skeleton};

/// Light gathered per internode by the basipetal pass.
#[derive(Clone, Debug, Default)]
pub(crate) struct LightSums {
    /// Light from the axis continuation: terminal bud or main-child subtree.
    pub main: Vec<f32>,
    /// Light from the lateral bud or lateral subtree.
    pub lateral: Vec<f32>,
    /// Internodes in the subtree from here up (this one included).
    pub count: Vec<u32>,
}

impl LightSums {
    /// Total light of the subtree rooted at `i`.
    #[inline]
    pub(crate) fn total(&self, i: usize) -> f32 {
        self.main[i] + self.lateral[i]
    }
}

/// Basipetal pass: `buds` lists the live buds in ascending order and `q` their exposures. Also
/// stores each internode's subtree light in `Internode::light`.
pub(crate) fn gather_light(skel: &mut Skeleton, buds: &[BudId], q: &[f32], out: &mut LightSums) {
    let n = skel.len();
    // Walk the buds backwards alongside the internodes: no per-internode scatter arrays.
    let mut k = buds.len();
    out.main.clear();
    out.main.resize(n, 0.0);
    out.lateral.clear();
    out.lateral.resize(n, 0.0);
    out.count.clear();
    out.count.resize(n, 1);
    for i in (0..n).rev() {
        let (mut q_terminal, mut q_lateral) = (0.0, 0.0);
        while k > 0 && buds[k - 1].internode() == i {
            k -= 1;
            if buds[k].is_lateral() {
                q_lateral = q[k];
            } else {
                q_terminal = q[k];
            }
        }
        let node = &skel.internodes[i];
        let (m, l) = (node.main_child, node.lateral_child);
        out.main[i] = if m == NO_NODE {
            q_terminal
        } else {
            out.total(m as usize)
        };
        out.lateral[i] = if l == NO_NODE { q_lateral } else { out.total(l as usize) };
        skel.internodes[i].light = out.main[i] + out.lateral[i];
        let mut c = 1;
        if m != NO_NODE {
            c += out.count[m as usize];
        }
        if l != NO_NODE {
            c += out.count[l as usize];
        }
        out.count[i] = c;
    }
}

/// Resource reaching each live bud, per internode (0 where there is no live bud).
#[derive(Clone, Debug, Default)]
pub(crate) struct BudResource {
    /// Resource for the terminal bud of each internode.
    pub terminal: Vec<f32>,
    /// Resource for the lateral bud of each internode.
    pub lateral: Vec<f32>,
    /// Resource entering each internode (BH) or axis (priority), kept to avoid reallocating.
    incoming: Vec<f32>,
}

impl BudResource {
    /// Resource reaching bud `b`.
    #[inline]
    pub(crate) fn of(&self, b: BudId) -> f32 {
        if b.is_lateral() {
            self.lateral[b.internode()]
        } else {
            self.terminal[b.internode()]
        }
    }

    /// Zeroes both lists at length `n`.
    fn reset(&mut self, n: usize) {
        for v in [&mut self.terminal, &mut self.lateral, &mut self.incoming] {
            v.clear();
            v.resize(n, 0.0);
        }
    }
}

/// Apical control λ for iteration `iteration` (1-based) of `iterations`: `lambda_start` at the
/// first, `lambda_end` at the last, linear in between.
pub(crate) fn apical_control_at(a: &AllocationOptions, iteration: u32, iterations: u32) -> f32 {
    let t = if iterations > 1 {
        (iteration.saturating_sub(1) as f32 / (iterations - 1) as f32).min(1.0)
    } else {
        0.0
    };
    a.lambda_start + (a.lambda_end - a.lambda_start) * t
}

/// Extended Borchert–Honda split of resource `v` at a fork: `(main, lateral)`.
///
/// `v_m = v·λQ_m / (λQ_m + (1−λ)Q_l)`; when the weighted light is zero (both sides dark, or λ ∈
/// {0, 1} with the favoured side dark) the split falls back to `λ` and `1 − λ`.
#[inline]
pub(crate) fn bh_split(v: f32, q_main: f32, q_lateral: f32, lambda: f32) -> (f32, f32) {
    let wm = lambda * q_main;
    let wl = (1.0 - lambda) * q_lateral;
    let denom = wm + wl;
    let vm = if denom > 0.0 && denom.is_finite() {
        v * (wm / denom)
    } else {
        v * lambda
    };
    (vm, (v - vm).max(0.0))
}

/// Extended Borchert–Honda: resource `α·Q` at the base, split at every fork by [`bh_split`].
pub(crate) fn allocate_borchert_honda(
    skel: &Skeleton,
    light: &LightSums,
    alpha: f32,
    lambda: f32,
    out: &mut BudResource,
) {
    let n = skel.len();
    out.reset(n);
    if n == 0 {
        return;
    }
    // Resource entering each internode; parents are visited first, so it is set before use.
    let v_in = &mut out.incoming;
    v_in[0] = alpha * light.total(0);
    for i in 0..n {
        let node = &skel.internodes[i];
        let (vm, vl) = bh_split(v_in[i], light.main[i], light.lateral[i], lambda);
        if node.main_child != NO_NODE {
            v_in[node.main_child as usize] = vm;
        } else if node.has_terminal_bud() {
            out.terminal[i] = vm;
        }
        if node.lateral_child != NO_NODE {
            v_in[node.lateral_child as usize] = vl;
        } else if node.has_lateral_bud() {
            out.lateral[i] = vl;
        }
    }
}

/// Parameters of the priority model.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PriorityParams {
    /// Weight of the first rank.
    pub w_max: f32,
    /// Weight from rank κN on.
    pub w_min: f32,
    /// Fraction of ranks over which the weight falls.
    pub kappa: f32,
}

/// Weight of rank `r` (0-based) of `n`: linear from `w_max` to `w_min` over the first κN ranks.
#[inline]
pub(crate) fn priority_weight(r: usize, n: usize, p: PriorityParams) -> f32 {
    let span = p.kappa * n as f32;
    if span <= 0.0 || r as f32 >= span {
        p.w_min
    } else {
        p.w_max - (p.w_max - p.w_min) * (r as f32 / span)
    }
}

/// Priority model: on every axis the terminal ranks first, the laterals follow by decreasing
/// light (ties by position along the axis); `v_i = v·Q_i·w_i / Σ Q_j·w_j`.
pub(crate) fn allocate_priority(
    skel: &Skeleton,
    light: &LightSums,
    alpha: f32,
    params: PriorityParams,
    out: &mut BudResource,
) {
    let n = skel.len();
    out.reset(n);
    if n == 0 {
        return;
    }
    let mut v_axis = std::mem::take(&mut out.incoming);
    v_axis[0] = alpha * light.total(0);
    // (light, position on axis, internode, is_terminal)
    let mut entries: Vec<(f32, u32, u32, bool)> = Vec::new();
    for start in 0..n {
        let is_axis_start =
            start == 0 || skel.internodes[skel.internodes[start].parent as usize].lateral_child == start as u32;
        if !is_axis_start {
            continue;
        }
        entries.clear();
        let mut i = start;
        let mut k = 0u32;
        loop {
            let node = &skel.internodes[i];
            if node.lateral_child != NO_NODE || node.has_lateral_bud() {
                entries.push((light.lateral[i], k, i as u32, false));
            }
            if node.main_child == NO_NODE {
                if node.has_terminal_bud() {
                    entries.push((light.main[i], 0, i as u32, true));
                }
                break;
            }
            i = node.main_child as usize;
            k += 1;
        }
        entries.sort_by(|a, b| b.3.cmp(&a.3).then(b.0.total_cmp(&a.0)).then(a.1.cmp(&b.1)));
        let count = entries.len();
        let denom: f32 = entries
            .iter()
            .enumerate()
            .map(|(r, e)| e.0 * priority_weight(r, count, params))
            .sum();
        if !(denom > 0.0) {
            continue;
        }
        let v = v_axis[start];
        for (r, &(q, _, node, terminal)) in entries.iter().enumerate() {
            let share = v * q * priority_weight(r, count, params) / denom;
            let nd = &skel.internodes[node as usize];
            if terminal {
                out.terminal[node as usize] = share;
            } else if nd.lateral_child != NO_NODE {
                v_axis[nd.lateral_child as usize] = share;
            } else {
                out.lateral[node as usize] = share;
            }
        }
    }
    out.incoming = v_axis;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bh_split_matches_formula_and_conserves() {
        let (m, l) = bh_split(10.0, 3.0, 1.0, 0.5);
        assert!((m - 7.5).abs() < 1e-5 && (l - 2.5).abs() < 1e-5);
        let (m, l) = bh_split(4.0, 1.0, 1.0, 0.54);
        assert!((m + l - 4.0).abs() < 1e-6 && (m - 2.16).abs() < 1e-5);
    }

    #[test]
    fn bh_split_guards() {
        assert_eq!(bh_split(2.0, 0.0, 0.0, 0.5), (1.0, 1.0));
        assert_eq!(bh_split(2.0, 0.0, 5.0, 1.0), (2.0, 0.0), "λ = 1, dark main side");
        assert_eq!(bh_split(2.0, 5.0, 0.0, 0.0), (0.0, 2.0), "λ = 0, dark lateral side");
        assert_eq!(bh_split(0.0, 0.0, 0.0, 0.0), (0.0, 0.0));
        let (m, l) = bh_split(3.0, 1.0, 1.0, 1.0);
        assert_eq!((m, l), (3.0, 0.0));
    }

    #[test]
    fn lambda_schedule_endpoints() {
        let a = AllocationOptions {
            lambda_start: 0.6,
            lambda_end: 0.5,
            ..Default::default()
        };
        assert_eq!(apical_control_at(&a, 1, 11), 0.6);
        assert!((apical_control_at(&a, 6, 11) - 0.55).abs() < 1e-6);
        assert_eq!(apical_control_at(&a, 11, 11), 0.5);
        assert_eq!(apical_control_at(&a, 1, 1), 0.6);
        assert_eq!(apical_control_at(&a, 1, 0), 0.6);
    }

    /// Root 0 → 1 → 2 along one axis, every lateral bud alive, the terminal bud on 2.
    fn three_node_axis() -> Skeleton {
        let mut s = Skeleton::default();
        for i in 0..3u32 {
            let mut n = crate::model::skeleton::Internode::seedling(0.1, 0.01);
            n.parent = if i == 0 { NO_NODE } else { i - 1 };
            n.main_child = if i < 2 { i + 1 } else { NO_NODE };
            s.internodes.push(n);
        }
        s
    }

    /// Light on [`three_node_axis`]: laterals 3, 1, 2 on nodes 0, 1, 2; terminal 5; sums consistent.
    fn three_node_light() -> LightSums {
        LightSums {
            main: vec![8.0, 7.0, 5.0],
            lateral: vec![3.0, 1.0, 2.0],
            count: vec![3, 2, 1],
        }
    }

    #[test]
    fn priority_model_ranks_terminal_first_then_laterals_by_light() {
        let skel = three_node_axis();
        let light = three_node_light();
        let p = PriorityParams {
            w_max: 1.0,
            w_min: 0.006,
            kappa: 0.5,
        };
        let mut out = BudResource::default();
        allocate_priority(&skel, &light, 1.0, p, &mut out);
        // Ranks: terminal (w 1), lateral 0 (w 0.503), lateral 2 (w_min), lateral 1 (w_min).
        let denom = 5.0 + 3.0 * 0.503 + 2.0 * 0.006 + 1.0 * 0.006;
        let v = 11.0;
        assert!((out.terminal[2] - v * 5.0 / denom).abs() < 1e-4, "{:?}", out);
        assert!((out.lateral[0] - v * 3.0 * 0.503 / denom).abs() < 1e-4, "{:?}", out);
        assert!((out.lateral[2] - v * 2.0 * 0.006 / denom).abs() < 1e-5, "{:?}", out);
        assert!((out.lateral[1] - v * 1.0 * 0.006 / denom).abs() < 1e-5, "{:?}", out);
        assert_eq!(out.terminal[0] + out.terminal[1], 0.0, "no terminal buds there");
        let total: f32 = out.terminal.iter().chain(&out.lateral).sum();
        assert!((total - v).abs() < 1e-4, "resource is conserved: {total}");
    }

    #[test]
    fn borchert_honda_on_an_axis_conserves_resource() {
        let skel = three_node_axis();
        let light = three_node_light();
        let mut out = BudResource::default();
        allocate_borchert_honda(&skel, &light, 2.0, 0.5, &mut out);
        let total: f32 = out.terminal.iter().chain(&out.lateral).sum();
        assert!((total - 22.0).abs() < 1e-4);
        // At λ = 0.5 the first fork splits 8 : 3.
        assert!((out.lateral[0] - 22.0 * 3.0 / 11.0).abs() < 1e-4);
    }

    #[test]
    fn priority_weights() {
        let p = PriorityParams {
            w_max: 1.0,
            w_min: 0.006,
            kappa: 0.5,
        };
        assert_eq!(priority_weight(0, 10, p), 1.0);
        assert!((priority_weight(4, 10, p) - (1.0 - 0.994 * 0.8)).abs() < 1e-6);
        assert_eq!(priority_weight(5, 10, p), 0.006);
        assert_eq!(priority_weight(9, 10, p), 0.006);
        assert_eq!(priority_weight(0, 10, PriorityParams { kappa: 0.0, ..p }), 0.006);
    }
}
