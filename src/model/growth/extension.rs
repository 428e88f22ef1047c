//! Shoot extension: a bud with resource `v ≥ 1` grows `n = ⌊v⌋` metamers of `v/n` base lengths,
//! each heading along default direction + ξ·V + η·up (+ a small seeded deviation).
//!
//! Every axis carries its own frame (`frame_ref`), parallel-transported from internode to
//! internode and rolled by the divergence angle; lateral buds lean along it by the branching
//! angle. No direction is ever built from a cross product with "up", so vertical shoots are safe.

use glam::{Quat, Vec3};
use rayon::prelude::*;

use crate::model::preset::DirectionOptions;
use crate::model::seed::{Seed, Stream, hash_draw, unit_vector};
use crate::model::skeleton::{BudState, Internode, NO_NODE};

/// The branching angle between a lateral bud and its internode, with its sine and cosine worked
/// out once (every bud of every iteration uses them).
#[derive(Clone, Copy, Debug)]
pub(crate) struct BranchingAngle {
    sin: f32,
    cos: f32,
}

impl BranchingAngle {
    /// The angle `rad` (radians).
    pub(crate) fn new(rad: f32) -> Self {
        let (sin, cos) = rad.sin_cos();
        Self { sin, cos }
    }

    /// Default direction of the lateral bud of `node`: leaning from its direction toward its frame.
    #[inline]
    pub(crate) fn lateral_direction(self, node: &Internode) -> Vec3 {
        node.direction * self.cos + node.frame_ref * self.sin
    }

    /// Default direction and frame reference (perpendicular to it) of the lateral bud of `node`.
    #[inline]
    pub(crate) fn lateral_frame(self, node: &Internode) -> (Vec3, Vec3) {
        let reference = node.frame_ref * self.cos - node.direction * self.sin;
        (self.lateral_direction(node), reference)
    }
}

/// Tropism weight η for an axis of order `order`.
#[inline]
pub(crate) fn tropism_weight(d: &DirectionOptions, order: u16) -> f32 {
    if order == 0 {
        d.trunk_tropism
    } else {
        d.branch_tropism + d.branch_tropism_per_order * (order as f32 - 1.0)
    }
}

/// Transports `reference` from heading `from` to heading `to` by the minimal rotation and
/// re-orthonormalises it; falls back to any perpendicular if it collapses.
#[inline]
pub(crate) fn transport_frame(reference: Vec3, from: Vec3, to: Vec3) -> Vec3 {
    let r = Quat::from_rotation_arc(from, to) * reference;
    (r - to * r.dot(to))
        .try_normalize()
        .unwrap_or_else(|| to.any_orthonormal_vector())
}

/// Rolls `reference` about unit `axis` by `angle_rad`.
#[inline]
pub(crate) fn roll(reference: Vec3, axis: Vec3, angle_rad: f32) -> Vec3 {
    let (s, c) = angle_rad.sin_cos();
    (reference * c + axis.cross(reference) * s).normalize_or(reference)
}

/// What a shoot starts from.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShootStart {
    /// Internode whose bud grows.
    pub parent: u32,
    /// True for the lateral bud.
    pub lateral: bool,
    /// Base position (the parent's tip).
    pub base: Vec3,
    /// Default heading of the first metamer.
    pub heading: Vec3,
    /// Frame reference perpendicular to `heading`.
    pub reference: Vec3,
    /// Axis order of the new shoot.
    pub order: u16,
    /// Environment's optimal direction for the bud.
    pub optimal: Vec3,
    /// Resource reaching the bud.
    pub v: f32,
}

/// What every shoot of one iteration shares.
pub(crate) struct ShootContext<'a> {
    /// Direction weights, tropism, phyllotaxis.
    pub direction: &'a DirectionOptions,
    /// Base internode length (m).
    pub internode_length_m: f32,
    /// Most metamers one shoot may add.
    pub max_metamers: u32,
    /// The iteration growing (stored in `created_iteration`).
    pub iteration: u32,
    /// Seed for the direction jitter.
    pub seed: Seed,
    /// Where buds can live (above ground, inside the volume): a metamer whose tip fails it still
    /// grows, but its buds are dead and the shoot ends there, since the next metamer would grow
    /// from one of them.
    pub bud_site_ok: &'a (dyn Fn(Vec3) -> bool + Sync),
}

/// Metamers a shoot with resource `v` is planned to get: `⌊v⌋`, at most `max_metamers` (it gets
/// fewer only where a tip leaves the places buds can live, or at the internode cap).
#[inline]
fn planned_metamers(v: f32, max_metamers: u32) -> usize {
    if v >= 1.0 {
        (v.floor() as u64).min(max_metamers as u64) as usize
    } else {
        0
    }
}

/// Appends the metamers of one shoot to `arena`; returns how many were made.
///
/// `budget` is the most internodes this shoot may add (global cap).
pub(crate) fn grow_shoot(arena: &mut Vec<Internode>, s: ShootStart, ctx: &ShootContext, budget: usize) -> usize {
    let first = arena.len();
    let made = grow_shoot_into(arena, 0, s, ctx, planned_metamers(s.v, ctx.max_metamers).min(budget));
    if made > 0 {
        link_to_parent(arena, &s, first);
    }
    made
}

/// Grows the shoots of one iteration, in order, as [`grow_shoot`] one after another would (the
/// same internodes at the same indices), adding at most `budget` internodes; returns how many.
///
/// A shoot's internodes and their random draws are keyed by arena index, so a shoot's first index
/// must be known before it grows. It is, when every shoot before it gets its planned metamers,
/// which is nearly always (a shoot is cut short only where a tip leaves the volume or the
/// ground): chunks of shoots grow in parallel on that assumption, and from the first chunk in
/// which a shoot came out short, the rest grow again one after another.
pub(crate) fn grow_shoots(
    arena: &mut Vec<Internode>,
    starts: &[ShootStart],
    ctx: &ShootContext,
    budget: usize,
) -> usize {
    let grown_from = arena.len();
    let planned: Vec<usize> = starts.iter().map(|s| planned_metamers(s.v, ctx.max_metamers)).collect();
    let mut serial_from = 0;
    if planned.iter().sum::<usize>() <= budget {
        let mut first_index = Vec::with_capacity(starts.len().div_ceil(SHOOTS_PER_CHUNK));
        let mut next = grown_from;
        for chunk in planned.chunks(SHOOTS_PER_CHUNK) {
            first_index.push(next);
            next += chunk.iter().sum::<usize>();
        }
        let chunks: Vec<(Vec<Internode>, Vec<usize>, bool)> = starts
            .par_chunks(SHOOTS_PER_CHUNK)
            .zip(planned.par_chunks(SHOOTS_PER_CHUNK))
            .zip(first_index.par_iter())
            .map(|((starts, planned), &base)| {
                let mut local = Vec::with_capacity(planned.iter().sum());
                let mut made = Vec::with_capacity(starts.len());
                let mut short = false;
                for (s, &n) in starts.iter().zip(planned) {
                    let m = grow_shoot_into(&mut local, base, *s, ctx, n);
                    short |= m < n;
                    made.push(m);
                }
                (local, made, short)
            })
            .collect();
        for (c, (local, made, short)) in chunks.into_iter().enumerate() {
            let mut first = arena.len();
            arena.extend_from_slice(&local);
            for (s, m) in starts[c * SHOOTS_PER_CHUNK..].iter().zip(made) {
                if m > 0 {
                    link_to_parent(arena, s, first);
                }
                first += m;
            }
            serial_from = (c + 1) * SHOOTS_PER_CHUNK;
            if short {
                break;
            }
        }
    }
    for s in starts.iter().skip(serial_from) {
        let left = budget.saturating_sub(arena.len() - grown_from);
        if left == 0 {
            break;
        }
        grow_shoot(arena, *s, ctx, left);
    }
    arena.len() - grown_from
}

/// Shoots one parallel task grows.
const SHOOTS_PER_CHUNK: usize = 256;

/// Makes the shoot whose first internode is `first` its parent's lateral or main child.
fn link_to_parent(arena: &mut [Internode], s: &ShootStart, first: usize) {
    let p = &mut arena[s.parent as usize];
    if s.lateral {
        p.lateral_child = first as u32;
    } else {
        p.main_child = first as u32;
    }
}

/// Appends up to `n` metamers of one shoot to `out`, whose first element is arena index `base`;
/// returns how many were made. The first metamer is not linked to its parent (it may not be in
/// `out`): the caller does that.
fn grow_shoot_into(out: &mut Vec<Internode>, base: usize, s: ShootStart, ctx: &ShootContext, n: usize) -> usize {
    if n == 0 {
        return 0;
    }
    let n_raw = s.v.floor();
    let d = ctx.direction;
    let iteration = ctx.iteration;
    let seg_len = ctx.internode_length_m * (s.v / n_raw);
    let eta = tropism_weight(d, s.order);
    let mut heading = s.heading;
    let mut reference = s.reference;
    let mut pos = s.base;
    let mut parent = s.parent;
    for j in 0..n {
        let index = base + out.len();
        // Keyed by iteration and arena index: unique per new internode, and an index reused after
        // shedding gets a fresh draw.
        let key = (iteration as u64) << 32 | index as u64;
        let jitter = unit_vector(hash_draw(ctx.seed, Stream::Direction, key)) * d.random_deviation_rad;
        let raw = heading + s.optimal * d.environment_weight + Vec3::Y * eta + jitter;
        let dir = raw.try_normalize().unwrap_or(heading);
        reference = roll(transport_frame(reference, heading, dir), dir, d.divergence_angle_rad);
        out.push(Internode {
            base_plant_m: pos,
            direction: dir,
            frame_ref: reference,
            length_m: seg_len,
            radius_m: 0.0,
            light: 0.0,
            parent,
            main_child: NO_NODE,
            lateral_child: NO_NODE,
            created_iteration: iteration.min(u16::MAX as u32) as u16,
            axis_order: s.order,
            terminal_bud: BudState::Alive,
            lateral_bud: BudState::Alive,
        });
        if j > 0 {
            out[parent as usize - base].main_child = index as u32;
        }
        pos += dir * seg_len;
        if !(ctx.bud_site_ok)(pos) {
            let tip = out.last_mut().expect("just pushed");
            tip.terminal_bud = BudState::Dead;
            tip.lateral_bud = BudState::Dead;
            return j + 1;
        }
        heading = dir;
        parent = index as u32;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateral_frame_is_orthonormal() {
        let node = Internode::seedling(1.0, 0.1);
        let (d, r) = BranchingAngle::new(0.7).lateral_frame(&node);
        assert!((d.length() - 1.0).abs() < 1e-6 && (r.length() - 1.0).abs() < 1e-6);
        assert!(d.dot(r).abs() < 1e-6);
        assert!((d.dot(Vec3::Y) - 0.7f32.cos()).abs() < 1e-6);
    }

    #[test]
    fn transport_handles_reversal_and_vertical() {
        let r = transport_frame(Vec3::X, Vec3::Y, -Vec3::Y);
        assert!(r.is_finite() && r.dot(Vec3::Y).abs() < 1e-5 && (r.length() - 1.0).abs() < 1e-5);
        let r = transport_frame(Vec3::X, Vec3::Y, Vec3::Y);
        assert!((r - Vec3::X).length() < 1e-6);
        let r = roll(Vec3::X, Vec3::Y, std::f32::consts::FRAC_PI_2);
        assert!((r - (-Vec3::Z)).length() < 1e-6);
    }

    /// Directions with no randomness, environment or tropism: shoots follow their heading.
    fn straight_up() -> DirectionOptions {
        DirectionOptions {
            random_deviation_rad: 0.0,
            environment_weight: 0.0,
            trunk_tropism: 0.0,
            ..Default::default()
        }
    }

    /// A terminal shoot from the seedling's tip (1 m up), heading up, with resource `v`.
    fn upward_shoot(v: f32) -> ShootStart {
        ShootStart {
            parent: 0,
            lateral: false,
            base: Vec3::Y,
            heading: Vec3::Y,
            reference: Vec3::X,
            order: 0,
            optimal: Vec3::Y,
            v,
        }
    }

    fn context(d: &DirectionOptions) -> ShootContext<'_> {
        ShootContext {
            direction: d,
            internode_length_m: 0.1,
            max_metamers: 8,
            iteration: 1,
            seed: Seed(1),
            bud_site_ok: &|_| true,
        }
    }

    #[test]
    fn shoots_grown_in_parallel_equal_one_after_another() {
        // Many shoots from many parents with jitter, some cut short by a slanted roof (in the
        // first, a middle and the last chunk), and a budget that runs out: every case must give
        // the internodes one-after-another growth gives, on any thread count.
        let d = DirectionOptions::default();
        let parents: Vec<Internode> = (0..900)
            .map(|i| Internode {
                base_plant_m: Vec3::new(i as f32 * 0.01, 0.0, 0.0),
                ..Internode::seedling(1.0, 0.1)
            })
            .collect();
        let starts: Vec<ShootStart> = (0..900)
            .map(|i| ShootStart {
                parent: i as u32,
                lateral: i % 3 == 0,
                base: parents[i].tip_plant_m(),
                v: 1.0 + (i % 7) as f32,
                ..upward_shoot(1.0)
            })
            .collect();
        let roofs: [&(dyn Fn(Vec3) -> bool + Sync); 3] = [
            &|_| true,
            &|p: Vec3| !(p.x < 0.02 || (4.0..4.05).contains(&p.x) || p.x > 8.95) || p.y < 1.15,
            &|p: Vec3| p.y < 1.05 + p.x * 0.01,
        ];
        let planned: usize = starts.iter().map(|s| planned_metamers(s.v, 8)).sum();
        for (r, roof) in roofs.into_iter().enumerate() {
            for budget in [usize::MAX, 1500, 0] {
                let ctx = ShootContext {
                    bud_site_ok: roof,
                    ..context(&d)
                };
                let mut serial = parents.clone();
                for s in &starts {
                    let left = budget.saturating_sub(serial.len() - parents.len());
                    if left == 0 {
                        break;
                    }
                    grow_shoot(&mut serial, *s, &ctx, left);
                }
                if budget == usize::MAX {
                    let made = serial.len() - parents.len();
                    assert_eq!(made < planned, r > 0, "roof {r} cuts shoots short: {made} of {planned}");
                }
                for threads in [1, 2, 4] {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                    let mut parallel = parents.clone();
                    let made = pool.install(|| grow_shoots(&mut parallel, &starts, &ctx, budget));
                    assert_eq!(made, serial.len() - parents.len(), "{threads} threads, budget {budget}");
                    assert!(parallel == serial, "{threads} threads, budget {budget}");
                }
            }
        }
    }

    #[test]
    fn shoot_ends_where_its_buds_could_not_live() {
        let mut arena = vec![Internode::seedling(1.0, 0.1)];
        let d = straight_up();
        let below_roof = |p: Vec3| p.y < 1.25;
        let ctx = ShootContext {
            bud_site_ok: &below_roof,
            ..context(&d)
        };
        let start = upward_shoot(5.0);
        // Five metamers of 0.1 m asked for; the third tip (1.3 m) is past the roof.
        assert_eq!(grow_shoot(&mut arena, start, &ctx, usize::MAX), 3);
        assert_eq!(arena[2].lateral_bud, BudState::Alive, "1.2 m: below the roof");
        assert_eq!(
            (arena[3].terminal_bud, arena[3].lateral_bud),
            (BudState::Dead, BudState::Dead)
        );
        assert!(!arena[3].has_terminal_bud() && !arena[3].has_lateral_bud());
    }

    #[test]
    fn shoot_lengths_follow_v_over_n() {
        let mut arena = vec![Internode::seedling(1.0, 0.1)];
        let d = straight_up();
        let start = upward_shoot(2.5);
        assert_eq!(grow_shoot(&mut arena, start, &context(&d), usize::MAX), 2);
        assert!((arena[1].length_m - 0.125).abs() < 1e-6);
        assert_eq!(arena[0].main_child, 1);
        assert_eq!(arena[1].main_child, 2);
        assert_eq!(
            grow_shoot(&mut arena, ShootStart { v: 0.99, ..start }, &context(&d), usize::MAX),
            0
        );
        assert_eq!(
            grow_shoot(
                &mut arena,
                ShootStart { v: f32::NAN, ..start },
                &context(&d),
                usize::MAX
            ),
            0
        );
        // Opposing environment direction cancelling the heading keeps the heading.
        let d2 = DirectionOptions {
            environment_weight: 1.0,
            ..d
        };
        let mut a2 = arena[..1].to_vec();
        grow_shoot(
            &mut a2,
            ShootStart {
                optimal: -Vec3::Y,
                v: 1.0,
                ..start
            },
            &context(&d2),
            usize::MAX,
        );
        assert_eq!(a2[1].direction, Vec3::Y);
    }
}
