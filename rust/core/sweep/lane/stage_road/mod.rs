//! The road of a Monte-Carlo run at the nodes its RK4 stages visit, for
//! several realisations at once (lanes), at a fraction of the cost of
//! evaluating every node.
//!
//! A run at constant speed v and step dt reads the front and rear contacts'
//! height and rate at the half-step nodes `x = x_s + k δ`, `δ = v dt / 2`,
//! k ≤ 2n, the front contact a wheelbase b ahead of the rear one. The ISO
//! 8608 road is a sum of sines up to Ω_N, and δ is tiny beside its shortest
//! wavelength (25 km/h, 1 ms, Ω_N = 6π: 96 nodes per wavelength), so the
//! nodes oversample it heavily. The plan therefore
//!
//! 1. evaluates the road exactly (block chirp-z, [`ChirpPlan`]) only on every
//!    D-th node (D = 2^L) of the rear contact's grid, extended to cover the front;
//! 2. fills the nodes between by L halvings of the spacing: each halving keeps
//!    the nodes it has and puts a K_l-point midpoint between them,
//!    ```text
//!    y_{2m+1} = Σ_{t<K} w_t y_{m − K/2 + 1 + t},   s_t = t − K/2 + 1
//!    ```
//!    (Lagrange's `w_t = Π_{u≠t} (½ − s_u) / (s_t − s_u)` or fitted, below)
//!    (the finest halving at the node spacing δ, where the road is smoothest,
//!    needs the fewest taps; each node is computed once, in a window that
//!    slides with the run and holds every level in place, level l's nodes at
//!    the fine indices that are multiples of 2^l, so no level is copied);
//! 3. reads the front contact, `b/δ = s + f` nodes ahead (s whole, 0 ≤ f < 1),
//!    as a K_f-point fractional delay f of that fine grid (a copy when f = 0).
//!
//! Each filter is Lagrange's or, on roads of up to [`DESIGN_MAX_LINES`]
//! lines, the weighted least-squares fit over the road's own lines, whichever
//! errs less ([`crate::sweep::lane::stage_road::interp_filters`]); its error on the road,
//! `e_l = Σ_j A_j |E(Ω_j h_l)| / S` (exact per line, double-double; on roads
//! of more lines Lagrange's remainder bound), whatever the phases, with
//! `S = Σ A_j` (heights) or `Σ A_j Ω_j` (slopes), composes as
//!
//! ```text
//! ε_l = Λ_l ε_{l+1} + e_l,   ε_L = 0     (halving l; Λ_l = Σ_t |w_t|)
//! ε   = max(ε_0, Λ_f ε_0 + e_f)          (front)
//! ```
//!
//! so from the finest halving up each gets the fewest taps with
//! `e_l ≤ tol_grid / (L Π_{m<l} Λ_m)`.
//!
//! The plan takes the cheapest (D, K_l, K_f) with ε at most
//! [`INTERPOLATION_TOL`], a tenth of the chirp-z's own round-off, so the
//! interpolated road is as exact as the evaluated one; where none achieves it
//! (sparse sampling of a very rough road) every node of both contacts is
//! evaluated. Every lane performs the operations a lone realisation would, so
//! a realisation's road does not depend on its lane-mates.

// Lane loops index several arrays in step (q[i][l], qd[i][l], …): plainer than zips.
#![allow(clippy::needless_range_loop)]
mod choices;
pub mod interp_filters;

use nalgebra::Complex;

use crate::road::chirp::{ChirpPlan, ChirpScratch};
use crate::road::iso8608::Realisation;
use crate::sweep::lane::vector::MulAdd;
use choices::ChoiceKey;
pub use choices::StageRoadChoices;
use interp_filters::{lagrange, lagrange_remainder_bound, Lines};

type C64 = Complex<f64>;

/// Largest interpolation error accepted, relative to `Σ A_j` (heights) and
/// `Σ A_j Ω_j` (slopes).
pub const INTERPOLATION_TOL: f64 = 1e-14;

/// Road quantities per node: front height, front rate, rear height, rear rate.
pub const N_QUANTITIES: usize = 4;

/// One grid point of one contact for `L` lanes: `[height, rate][lane]`
/// (heights in m, rates `v dh/dx` in m/s).
pub type GridPoint<const L: usize> = [[f64; L]; 2];

/// The road of a block of consecutive nodes: grid point k of each contact.
#[derive(Debug, Clone, Copy)]
pub struct RoadBlock<'a, const L: usize> {
    /// Front contact.
    pub front: &'a [GridPoint<L>],
    /// Rear contact.
    pub rear: &'a [GridPoint<L>],
}

/// Candidate halvings (D = 2^L), tap counts, and the cost of one exact value of
/// one realisation in interpolation taps of one lane (a chirp-z output costs
/// about as much as 200 taps).
const MAX_HALVINGS: usize = 4;
const TAPS: [usize; 19] = [4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30, 32, 36, 40, 44, 48];
const COARSE_COST_IN_TAPS: f64 = 200.0;
/// Roads of up to this many lines get least-squares filters (their design and
/// exact error cost O(N K) per filter: ~25 ms a plan at N = 200, ~0.5 s at 4096).
const DESIGN_MAX_LINES: usize = 512;

/// Interpolation of the fine grid and of the front contact.
#[derive(Debug, Clone)]
struct Interpolation {
    /// Midpoint weights of halving l = 0 (finest) .. L − 1 (from the coarse grid).
    halvings: Vec<Vec<f64>>,
    /// Whole nodes s the front contact leads by.
    front_shift: usize,
    /// Fractional delay weights (empty when the lead is whole), and K_f/2 − 1.
    front_weights: Vec<f64>,
    front_pad: usize,
    /// Fine-grid index of rear node 0 (a margin so that no halving reaches
    /// below coarse node 0).
    fine_offset: usize,
    /// Fine nodes needed (rear grid, extended over the front's lead).
    fine_len: usize,
}

impl Interpolation {
    /// D, fine nodes per coarse node.
    fn spacing(&self) -> usize {
        1 << self.halvings.len()
    }
}

/// Everything fixed for one (road lines, node spacing, node count, contact starts).
#[derive(Debug, Clone)]
pub struct StageRoadPlan {
    chirp: ChirpPlan,
    /// `None`: every node of both contacts evaluated.
    interp: Option<Interpolation>,
    /// Nodes per contact (2n + 1).
    count: usize,
    coarse_count: usize,
    dx_m: f64,
    /// First node of the front and rear contact, m.
    start_x_m: [f64; 2],
    speed_mps: f64,
    bound: f64,
}

/// A plan's choice: its interpolation and error bound (`None`: every node evaluated).
type Choice = Option<(Interpolation, f64)>;

/// A filter's weights and its error on the road.
type Filter = (Vec<f64>, f64);

/// Index into [`TAPS`] of the fewest taps whose filter (`make(K)`) errs at
/// most `budget`, the filters made once into `memo`; `None` if even the
/// most taps do not reach it. The error falls with the taps, so a doubling
/// search from the fewest, then bisection: few filters made, mostly short ones.
fn fewest_taps(make: &impl Fn(usize) -> Filter, memo: &mut [Option<Filter>], budget: f64) -> Option<usize> {
    let mut fits = |i: usize| memo[i].get_or_insert_with(|| make(TAPS[i])).1 <= budget;
    let last = TAPS.len() - 1;
    let (mut lo, mut hi) = (0, 0);
    while !fits(hi) {
        if hi == last {
            return None;
        }
        lo = hi + 1;
        hi = (2 * hi + 1).min(last);
    }
    while lo < hi {
        let mid = (lo + hi) / 2;
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(hi)
}

/// Working memory of one lane group (reused across groups): the chirp-z's,
/// and the sliding window of fine-grid values with the index of its first.
#[derive(Debug, Clone)]
pub struct StageRoadScratch<const L: usize> {
    chirp: ChirpScratch,
    coef: Vec<C64>,
    line: Vec<f64>,
    /// Fine-grid values from fine index `window_lo` on, every level in
    /// place: level l's nodes are the fine indices that are multiples of 2^l.
    window: Vec<GridPoint<L>>,
    window_lo: usize,
    /// Per level, the last level index filled (all from the run's first on).
    filled: Vec<Option<usize>>,
}

/// The exactly evaluated road of a lane group: the coarse rear-aligned grid
/// (interpolating plan), or every node of the front and rear contact.
#[derive(Debug, Clone)]
pub struct CoarseRoad<const L: usize> {
    grids: Vec<Vec<GridPoint<L>>>,
}

impl<const L: usize> CoarseRoad<L> {
    /// The coarse grid `g` (0 the rear's, or its only one), to alter in tests.
    #[cfg(test)]
    pub(crate) fn grid_mut(&mut self, g: usize) -> &mut [GridPoint<L>] {
        &mut self.grids[g]
    }

    /// Make lanes `from..L` copies of lane 0 (padding of a partial group).
    pub fn pad_lanes(&mut self, from: usize) {
        for grid in &mut self.grids {
            for point in grid.iter_mut() {
                for q in point.iter_mut() {
                    for l in from..L {
                        q[l] = q[0];
                    }
                }
            }
        }
    }
}

impl StageRoadPlan {
    /// Plan for realisations with lines `omega_rad_per_m` (uniformly spaced) and
    /// amplitudes `amplitude_m` on `count` nodes `start_x_m[c] + k dx_m` per
    /// contact (front, rear), rates at `speed_mps`; its interpolation is
    /// looked up in, or added to, `choices` (shared by the plans of a study).
    #[must_use]
    pub fn new(
        omega_rad_per_m: &[f64],
        amplitude_m: &[f64],
        dx_m: f64,
        count: usize,
        start_x_m: [f64; 2],
        speed_mps: f64,
        choices: &StageRoadChoices,
    ) -> Self {
        Self::with_interpolation(omega_rad_per_m, amplitude_m, dx_m, count, start_x_m, speed_mps, Some(choices))
    }

    /// As [`Self::new`]; `choices = None` evaluates every node (reference).
    #[must_use]
    pub fn with_interpolation(
        omega_rad_per_m: &[f64],
        amplitude_m: &[f64],
        dx_m: f64,
        count: usize,
        start_x_m: [f64; 2],
        speed_mps: f64,
        choices: Option<&StageRoadChoices>,
    ) -> Self {
        let lead = (start_x_m[0] - start_x_m[1]) / dx_m;
        let interp = match choices {
            Some(choices) if lead >= 0.0 && lead.is_finite() => choices
                .get_or_choose(ChoiceKey::new(omega_rad_per_m, amplitude_m, dx_m, count, lead), || {
                    Self::choose(omega_rad_per_m, amplitude_m, dx_m, count, lead)
                }),
            _ => None,
        };
        let (coarse_count, step, bound) = match &interp {
            Some((i, b)) => {
                let taps_sum: usize = i.halvings.iter().map(Vec::len).sum();
                ((i.fine_len - 1) / i.spacing() + taps_sum + 2, dx_m * i.spacing() as f64, *b)
            }
            None => (count, dx_m, 0.0),
        };
        let (omega0, theta) = match omega_rad_per_m {
            [] => (0.0, 0.0),
            [w] => (w * step, 0.0),
            [first, .., last] => (first * step, (last - first) / (omega_rad_per_m.len() - 1) as f64 * step),
        };
        Self {
            chirp: ChirpPlan::new(omega_rad_per_m.len(), omega0, theta, coarse_count),
            interp: interp.map(|(i, _)| i),
            count,
            coarse_count,
            dx_m,
            start_x_m,
            speed_mps,
            bound,
        }
    }

    /// The cheapest interpolation within the tolerance, and its bound.
    fn choose(omega: &[f64], amp: &[f64], dx_m: f64, count: usize, lead: f64) -> Choice {
        let front_shift = lead.floor() as usize;
        let frac = lead - lead.floor();
        let lebesgue = |w: &[f64]| w.iter().map(|x| x.abs()).sum::<f64>();
        let pad = |k: usize| k / 2 - 1;
        // A K-tap filter at τ on a grid of spacing `step_m`: on roads of few
        // lines the better of Lagrange's and the least-squares one, by their
        // exact errors (O(N K) double-double work per filter); on roads of
        // many lines Lagrange's, by the remainder bound (O(N)).
        let designed = omega.len() <= DESIGN_MAX_LINES;
        let lines_at = |step_m: f64| designed.then(|| Lines::new(omega, amp, step_m));
        let filter_for = |lines: &Option<Lines>, step_m: f64, k: usize, tau: f64| -> Filter {
            match lines {
                Some(lines) => lines.best_filter(k, tau),
                None => (lagrange(k, pad(k), tau), lagrange_remainder_bound(omega, amp, step_m, k, tau)),
            }
        };
        // Front: the fewest taps whose own error leaves room for the grid's.
        let (front_weights, front_bound) = if frac == 0.0 {
            (Vec::new(), 0.0)
        } else {
            let lines = lines_at(dx_m);
            let mut memo = vec![None; TAPS.len()];
            let i = fewest_taps(&|k| filter_for(&lines, dx_m, k, frac), &mut memo, 0.5 * INTERPOLATION_TOL)?;
            memo[i].take()?
        };
        let lambda_f = if front_weights.is_empty() { 1.0 } else { lebesgue(&front_weights) };
        let grid_tol = (INTERPOLATION_TOL - front_bound) / lambda_f;
        let halving_lines: Vec<Option<Lines>> = (0..MAX_HALVINGS).map(|l| lines_at(dx_m * (2 << l) as f64)).collect();
        // Filters of halving l with TAPS[i] taps and their own errors, made when first asked for.
        let mut memo: Vec<Vec<Option<Filter>>> = vec![vec![None; TAPS.len()]; MAX_HALVINGS];
        let mut best: Option<(f64, Vec<Vec<f64>>, f64)> = None;
        for levels in 1..=MAX_HALVINGS {
            let spacing = 1 << levels;
            if 4 * spacing > count {
                continue;
            }
            // The fine grid's error is ε_0 = Σ_l (Π_{m<l} Λ_m) e_l (e_l: halving
            // l's own error, Λ_m: halving m's Lebesgue constant), so from the
            // finest halving up each gets the fewest taps with
            // e_l ≤ tol / (levels · Π_{m<l} Λ_m): ε_0 ≤ tol.
            let mut halvings = vec![Vec::new(); levels];
            let mut own = vec![0.0; levels];
            let mut gain = 1.0;
            let mut cost = COARSE_COST_IN_TAPS / spacing as f64;
            let mut ok = true;
            for l in 0..levels {
                let make = |k| filter_for(&halving_lines[l], dx_m * (2 << l) as f64, k, 0.5);
                let Some((w, e)) = fewest_taps(&make, &mut memo[l], grid_tol / (levels as f64 * gain)).and_then(|i| memo[l][i].clone())
                else {
                    ok = false;
                    break;
                };
                cost += w.len() as f64 / (2 << l) as f64;
                gain *= lebesgue(&w);
                own[l] = e;
                halvings[l] = w;
            }
            if !ok {
                continue;
            }
            // The composed error, from the coarse grid (exact) down.
            let err = (0..levels).rev().fold(0.0, |err, l| lebesgue(&halvings[l]) * err + own[l]);
            if err <= grid_tol && best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, halvings, err));
            }
        }
        let (_, halvings, err) = best?;
        let front_pad = if front_weights.is_empty() { 0 } else { pad(front_weights.len()) };
        // Margin: halving l reaches K_l/2 − 1 nodes of its source below a node,
        // so Σ K_l coarse nodes below rear node 0 (and the front's pad) suffice.
        let spacing = 1usize << halvings.len();
        let taps_sum: usize = halvings.iter().map(Vec::len).sum();
        let fine_offset = spacing * (taps_sum + 1) + front_pad;
        let fine_len = fine_offset + count + front_shift + front_weights.len() + 1;
        let bound = err.max(lambda_f * err + front_bound);
        Some((Interpolation { halvings, front_shift, front_weights, front_pad, fine_offset, fine_len }, bound))
    }

    /// Nodes per contact.
    #[must_use]
    pub fn count(&self) -> usize {
        self.count
    }

    /// (D, taps of each halving from the finest, front delay taps): ((1, [], 0)
    /// when every node is evaluated).
    #[must_use]
    pub fn layout(&self) -> (usize, Vec<usize>, usize) {
        self.interp.as_ref().map_or((1, Vec::new(), 0), |i| (i.spacing(), i.halvings.iter().map(Vec::len).collect(), i.front_weights.len()))
    }

    /// The interpolation's error bound relative to `Σ A_j` (heights) or
    /// `Σ A_j Ω_j` (slopes); 0 when every node is evaluated.
    #[must_use]
    pub fn error_bound(&self) -> f64 {
        self.bound
    }

    /// Working memory.
    #[must_use]
    pub fn scratch<const L: usize>(&self) -> StageRoadScratch<L> {
        StageRoadScratch {
            chirp: self.chirp.scratch(),
            coef: Vec::new(),
            line: vec![0.0; self.coarse_count],
            window: Vec::new(),
            window_lo: 0,
            filled: Vec::new(),
        }
    }

    /// Storage for the exactly evaluated road of `L` lanes.
    #[must_use]
    pub fn coarse_buffer<const L: usize>(&self) -> CoarseRoad<L> {
        let n_grids = if self.interp.is_some() { 1 } else { 2 };
        CoarseRoad { grids: vec![vec![[[0.0; L]; 2]; self.coarse_count]; n_grids] }
    }

    /// Evaluate realisation `real` exactly where the plan needs it, into lane `lane` of `coarse`.
    pub fn evaluate_lane<const L: usize>(
        &self,
        real: &Realisation,
        lane: usize,
        coarse: &mut CoarseRoad<L>,
        scratch: &mut StageRoadScratch<L>,
    ) {
        let StageRoadScratch { chirp, coef, line, .. } = scratch;
        let starts: Vec<f64> = match &self.interp {
            // Coarse node c sits at fine index D c, rear node 0 at fine index `fine_offset`.
            Some(i) => vec![self.start_x_m[1] - i.fine_offset as f64 * self.dx_m],
            None => self.start_x_m.to_vec(),
        };
        for (grid, x0) in coarse.grids.iter_mut().zip(starts) {
            coef.clear();
            coef.extend(
                real.amplitude_m
                    .iter()
                    .zip(&real.phase_rad)
                    .zip(&real.omega_rad_per_m)
                    .map(|((&a, &p), &w)| C64::from_polar(a, w * x0 - p)),
            );
            self.chirp.eval_im(coef, line, chirp);
            for (point, &h) in grid.iter_mut().zip(line.iter()) {
                point[0][lane] = h;
            }
            // Rate v dh/dx: coefficients i Ω_j c_j.
            for (c, &w) in coef.iter_mut().zip(&real.omega_rad_per_m) {
                *c *= C64::new(0.0, w);
            }
            self.chirp.eval_im(coef, line, chirp);
            for (point, &s) in grid.iter_mut().zip(line.iter()) {
                point[1][lane] = s * self.speed_mps;
            }
        }
    }

    /// Start a run: the sliding window forgets the previous group.
    pub fn reset<const L: usize>(&self, scratch: &mut StageRoadScratch<L>) {
        scratch.window.clear();
        scratch.window_lo = 0;
        scratch.filled.clear();
    }

    /// Nodes `first ..= first + front_buf.len() − 1` of all lanes, for a run
    /// that asks for its nodes in increasing order (after [`Self::reset`]):
    /// the front contact's and the rear contact's, each a slice of that many
    /// grid points. The rear ones are read where the plan holds them (no copy);
    /// the front ones too where the lead is whole, else they are interpolated
    /// into `front_buf`.
    #[inline(always)]
    pub fn fill_body<'a, M: MulAdd, const L: usize>(
        &self,
        coarse: &'a CoarseRoad<L>,
        first: usize,
        front_buf: &'a mut [GridPoint<L>],
        scratch: &'a mut StageRoadScratch<L>,
    ) -> RoadBlock<'a, L> {
        let len = front_buf.len();
        let Some(ip) = &self.interp else {
            return RoadBlock { front: &coarse.grids[0][first..first + len], rear: &coarse.grids[1][first..first + len] };
        };
        let last = first + len - 1;
        // Fine indices this block reads: rear nodes at k + offset, front ones
        // from k + s + offset − pad_f.
        let front_lo = ip.front_shift + ip.fine_offset - ip.front_pad;
        let lo = first + ip.fine_offset.min(front_lo);
        let hi = last + ip.fine_offset.max(front_lo + ip.front_weights.len().max(1) - 1);
        let StageRoadScratch { window, window_lo, filled, .. } = scratch;
        self.cascade::<M, L>(ip, &coarse.grids[0], lo, hi, len, window, window_lo, filled);
        let base = *window_lo;
        let window: &'a [GridPoint<L>] = window;
        let rear_from = first + ip.fine_offset - base;
        let rear = &window[rear_from..rear_from + len];
        let from = first + front_lo - base;
        if ip.front_weights.is_empty() {
            return RoadBlock { front: &window[from..from + len], rear };
        }
        fir::<M, L, _>(&window[from..], &ip.front_weights, len, |i, v| front_buf[i] = v);
        RoadBlock { front: front_buf, rear }
    }

    /// Make the window hold the fine nodes `lo ..= hi`, by the halvings from
    /// the coarse grid. Every level lives in the window itself (level l's
    /// node i at fine index i·2^l), so a halving writes its odd nodes between
    /// the even ones it reads, and a node computed for one block serves the
    /// next: nothing is copied between levels and each node is computed once.
    /// The window slides (its tail copied to its front) about every other block.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn cascade<M: MulAdd, const L: usize>(
        &self,
        ip: &Interpolation,
        coarse: &[GridPoint<L>],
        lo: usize,
        hi: usize,
        advance: usize,
        window: &mut Vec<GridPoint<L>>,
        window_lo: &mut usize,
        filled: &mut Vec<Option<usize>>,
    ) {
        let n_levels = ip.halvings.len();
        // Level-index range each level needs (level 0 the fine grid, level
        // n_levels the coarse one): the midpoints of level l over its range read
        // level l + 1 from m − K/2 + 1 to m + K/2.
        let mut ranges = [(0, 0); MAX_HALVINGS + 1];
        ranges[0] = (lo, hi);
        for (l, w) in ip.halvings.iter().enumerate() {
            let (a, b) = ranges[l];
            ranges[l + 1] = (a / 2 - (w.len() / 2 - 1), b / 2 + w.len() / 2);
        }
        filled.resize(n_levels + 1, None);
        // Level indices each level computes now: after what it holds (a block
        // overlaps the previous one), up to what this block needs.
        let todo: [(usize, usize); MAX_HALVINGS + 1] = std::array::from_fn(|l| {
            if l > n_levels {
                (1, 0)
            } else {
                (filled[l].map_or(ranges[l].0, |f| (f + 1).max(ranges[l].0)), ranges[l].1)
            }
        });
        // The lowest fine index this or a later block reads or writes (the
        // next computation of every level starts at todo.0), and the highest.
        let mut need_lo = lo.min(todo[n_levels].0 << n_levels);
        for (l, w) in ip.halvings.iter().enumerate() {
            let first_odd = todo[l].0 | 1;
            need_lo = need_lo.min(((first_odd - 1) / 2 - (w.len() / 2 - 1)) << (l + 1));
        }
        let need_hi = ranges[n_levels].1 << n_levels;
        // Room for this block's span and two more blocks' advance, so that the
        // window slides every other block or less.
        let room = need_hi + 1 - need_lo + 2 * advance;
        if window.is_empty() {
            *window_lo = need_lo;
            window.resize(room, [[0.0; L]; 2]);
        } else if need_hi - *window_lo >= window.len() {
            // Slide: keep what is filled from `need_lo` on (the coarse level's
            // last node is the highest filled).
            debug_assert!(need_lo >= *window_lo, "blocks go forward");
            let end = filled[n_levels].map_or(need_lo, |f| (f << n_levels) + 1).max(need_lo);
            window.copy_within(need_lo - *window_lo..end - *window_lo, 0);
            *window_lo = need_lo;
            if need_hi - need_lo >= window.len() {
                window.resize(room, [[0.0; L]; 2]);
            }
        }
        let base = *window_lo;
        let (a, b) = todo[n_levels];
        for c in a..=b {
            window[(c << n_levels) - base] = coarse[c];
        }
        for l in (0..n_levels).rev() {
            // Odd level-l nodes 2m + 1 (fine index (2m + 1)·2^l): the midpoint
            // FIR over level-(l + 1) nodes m − K/2 + 1 ..= m + K/2.
            let (a, b) = todo[l];
            let first_odd = a | 1;
            if first_odd <= b {
                let w = &ip.halvings[l];
                let m0 = (first_odd - 1) / 2 - (w.len() / 2 - 1);
                let stride = 2 << l;
                let n_odd = (b - first_odd) / 2 + 1;
                fir_in_place::<M, L>(window, (m0 << (l + 1)) - base, (first_odd << l) - base, stride, w, n_odd);
            }
        }
        for (f, &(a, b)) in filled.iter_mut().zip(&todo) {
            if a <= b {
                *f = Some(b);
            }
        }
    }
}

/// In `buf`, `buf[out + j·stride] = Σ_t w_t buf[src + (j + t)·stride]` for
/// `j < count` (a halving: outputs and inputs at different residues of the
/// stride, so no output is read), several outputs at a time as [`fir`].
#[inline(always)]
fn fir_in_place<M: MulAdd, const L: usize>(buf: &mut [GridPoint<L>], src: usize, out: usize, stride: usize, w: &[f64], count: usize) {
    if L > 4 {
        fir_in_place_by::<M, L, 2>(buf, src, out, stride, w, count);
    } else {
        fir_in_place_by::<M, L, 4>(buf, src, out, stride, w, count);
    }
}

/// [`fir_in_place`], `G` outputs at a time. The same sums in the same order
/// as [`fir_by`], whose loop it does not share: `fir_by` reads each tap's G
/// inputs as one contiguous slice, which keeps the front delay's loads
/// contiguous; through this indexed form the lane group runs slower.
#[inline(always)]
fn fir_in_place_by<M: MulAdd, const L: usize, const G: usize>(
    buf: &mut [GridPoint<L>],
    src: usize,
    out: usize,
    stride: usize,
    w: &[f64],
    count: usize,
) {
    let taps = |buf: &[GridPoint<L>], from: usize, outputs: usize| {
        let mut acc = [[[0.0; L]; 2]; G];
        for (t, &wt) in w.iter().enumerate() {
            for (g, a) in acc.iter_mut().enumerate().take(outputs) {
                for (aq, sq) in a.iter_mut().zip(&buf[from + (g + t) * stride]) {
                    for l in 0..L {
                        aq[l] = M::mul_add(wt, sq[l], aq[l]);
                    }
                }
            }
        }
        acc
    };
    let mut j = 0;
    while j < count {
        let outputs = G.min(count - j);
        let acc = if outputs == G { taps(buf, src + j * stride, G) } else { taps(buf, src + j * stride, outputs) };
        for (g, a) in acc.into_iter().enumerate().take(outputs) {
            buf[out + (j + g) * stride] = a;
        }
        j += G;
    }
}

/// `emit(j, Σ_t w_t src[j + t])` for `j < count`, several outputs at a time
/// (independent chains of multiply-adds): as many as keep the accumulators in
/// the 16 vector registers of AVX (four outputs of four lanes, two of eight;
/// four of eight spilled two accumulators to the stack).
#[inline(always)]
fn fir<M: MulAdd, const L: usize, F: FnMut(usize, GridPoint<L>)>(src: &[GridPoint<L>], w: &[f64], count: usize, emit: F) {
    if L > 4 {
        fir_by::<M, L, 2, F>(src, w, count, emit);
    } else {
        fir_by::<M, L, 4, F>(src, w, count, emit);
    }
}

/// [`fir`], `G` outputs at a time.
#[inline(always)]
fn fir_by<M: MulAdd, const L: usize, const G: usize, F: FnMut(usize, GridPoint<L>)>(
    src: &[GridPoint<L>],
    w: &[f64],
    count: usize,
    mut emit: F,
) {
    let mut j = 0;
    while j + G <= count {
        let mut acc = [[[0.0; L]; 2]; G];
        for (t, &wt) in w.iter().enumerate() {
            let Ok(pg) = <&[GridPoint<L>; G]>::try_from(&src[j + t..j + t + G]) else { break };
            for (a, p) in acc.iter_mut().zip(pg) {
                for (aq, sq) in a.iter_mut().zip(p) {
                    for l in 0..L {
                        aq[l] = M::mul_add(wt, sq[l], aq[l]);
                    }
                }
            }
        }
        for (g, a) in acc.into_iter().enumerate() {
            emit(j + g, a);
        }
        j += G;
    }
    while j < count {
        let mut a = [[0.0; L]; 2];
        for (p, &wt) in src[j..].iter().zip(w) {
            for (aq, sq) in a.iter_mut().zip(p) {
                for l in 0..L {
                    aq[l] = M::mul_add(wt, sq[l], aq[l]);
                }
            }
        }
        emit(j, a);
        j += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::iso8608::Iso8608Spec;
    use crate::sweep::lane::vector::{Fused, Plain};

    /// Every node: `[front height, front rate, rear height, rear rate][lane]`.
    fn fill_all<M: MulAdd, const L: usize>(plan: &StageRoadPlan, coarse: &CoarseRoad<L>, block: usize) -> Vec<[[f64; L]; N_QUANTITIES]> {
        let mut scratch = plan.scratch::<L>();
        plan.reset(&mut scratch);
        let mut out = vec![[[0.0; L]; N_QUANTITIES]; plan.count()];
        let mut front_buf = vec![[[0.0; L]; 2]; block + 1];
        // Blocks overlap by one node, as the stepper asks for them.
        let mut first = 0;
        while first + 1 < plan.count() {
            let last = (first + block).min(plan.count() - 1);
            let got = plan.fill_body::<M, L>(coarse, first, &mut front_buf[..=last - first], &mut scratch);
            for (k, (f, r)) in got.front.iter().zip(got.rear).enumerate() {
                out[first + k] = [f[0], f[1], r[0], r[1]];
            }
            first = last;
        }
        out
    }

    /// Interpolated nodes equal direct summation to the bound, for every lane, on
    /// both contacts, whatever the block size; a lane's road does not depend on
    /// the lane or group it sits in.
    #[test]
    fn interpolated_nodes_match_direct_summation() {
        let mut spec = Iso8608Spec::new(2e-6);
        spec.n_sines = 200;
        let (v, dt) = (25.0 / 3.6, 1e-3);
        let dx = v * dt / 2.0;
        let count = 2 * 3000 + 1;
        let start = [0.79, 0.0];
        let reals: Vec<Realisation> = (0..3).map(|i| spec.realise(3, i).unwrap_or_else(|e| panic!("{e}"))).collect();
        let plan = StageRoadPlan::new(&reals[0].omega_rad_per_m, &reals[0].amplitude_m, dx, count, start, v, &StageRoadChoices::default());
        let (d, taps, kf) = plan.layout();
        assert!(d > 1 && !taps.is_empty() && kf > 0, "this road should be interpolated: {d} {taps:?} {kf}");
        assert!(plan.error_bound() <= INTERPOLATION_TOL);
        let mut coarse = plan.coarse_buffer::<3>();
        let mut scratch = plan.scratch::<3>();
        for (lane, r) in reals.iter().enumerate() {
            plan.evaluate_lane(r, lane, &mut coarse, &mut scratch);
        }
        let fine = fill_all::<Fused, 3>(&plan, &coarse, 512);
        let mut single = plan.coarse_buffer::<1>();
        let mut scratch1 = plan.scratch::<1>();
        plan.evaluate_lane(&reals[2], 0, &mut single, &mut scratch1);
        for (block, fine1) in [(512, fill_all::<Fused, 1>(&plan, &single, 512)), (37, fill_all::<Fused, 1>(&plan, &single, 37))] {
            for (a, b) in fine.iter().zip(&fine1) {
                for q in 0..N_QUANTITIES {
                    assert_eq!(a[q][2].to_bits(), b[q][0].to_bits(), "block {block}");
                }
            }
        }
        let plain = fill_all::<Plain, 3>(&plan, &coarse, 512);
        for (lane, r) in reals.iter().enumerate() {
            let scale_h = r.amplitude_sum_m();
            let scale_s: f64 = r.amplitude_m.iter().zip(&r.omega_rad_per_m).map(|(a, w)| a * w).sum();
            for k in (0..count).step_by(7).chain([count - 1]) {
                for (c, &x0) in start.iter().enumerate() {
                    let (h, s) = r.direct(x0 + k as f64 * dx);
                    for f in [&fine, &plain] {
                        let eh = (f[k][2 * c][lane] - h).abs() / scale_h;
                        let es = (f[k][2 * c + 1][lane] / v - s).abs() / scale_s;
                        assert!(eh < 1e-13 && es < 1e-13, "lane {lane} node {k} contact {c}: {eh:e} {es:e}");
                    }
                }
            }
        }
    }

    /// Plans built alike through one caller's choices choose once, and what
    /// they share is the choice a plan makes alone; a plan of another step
    /// adds its own.
    #[test]
    fn plans_alike_share_one_choice() {
        let mut spec = Iso8608Spec::new(2e-6);
        spec.n_sines = 200;
        let real = spec.realise(3, 0).unwrap_or_else(|e| panic!("{e}"));
        let plan = |v: f64, choices: &StageRoadChoices| {
            StageRoadPlan::new(&real.omega_rad_per_m, &real.amplitude_m, v * 1e-3 / 2.0, 2 * 3000 + 1, [0.79, 0.0], v, choices)
        };
        let choices = StageRoadChoices::default();
        let shared = [plan(25.0 / 3.6, &choices), plan(25.0 / 3.6, &choices)];
        assert_eq!(choices.len(), 1);
        let alone = plan(25.0 / 3.6, &StageRoadChoices::default());
        assert!(alone.layout().0 > 1, "this road should be interpolated");
        for p in &shared {
            assert_eq!(p.layout(), alone.layout());
            assert_eq!(p.error_bound().to_bits(), alone.error_bound().to_bits());
        }
        let _ = plan(15.0 / 3.6, &choices);
        assert_eq!(choices.len(), 2);
    }

    /// A road the nodes sample too sparsely for the tolerance is evaluated at every node.
    #[test]
    fn sparse_sampling_evaluates_every_node() {
        let mut spec = Iso8608Spec::new(2e-6);
        spec.n_sines = 50;
        spec.omega_max_rad_per_m = 400.0 * std::f64::consts::PI;
        let real = spec.realise(1, 0).unwrap_or_else(|e| panic!("{e}"));
        let (v, dt) = (10.0, 1e-3);
        let count = 501;
        let plan =
            StageRoadPlan::new(&real.omega_rad_per_m, &real.amplitude_m, v * dt / 2.0, count, [0.5, 0.0], v, &StageRoadChoices::default());
        assert_eq!(plan.layout(), (1, Vec::new(), 0));
        let mut coarse = plan.coarse_buffer::<1>();
        plan.evaluate_lane(&real, 0, &mut coarse, &mut plan.scratch::<1>());
        let fine = fill_all::<Plain, 1>(&plan, &coarse, 64);
        let scale = real.amplitude_sum_m();
        for k in (0..count).step_by(11) {
            for (c, x0) in [0.5, 0.0].into_iter().enumerate() {
                let (h, _) = real.direct(x0 + k as f64 * v * dt / 2.0);
                assert!((fine[k][2 * c][0] - h).abs() < 1e-12 * scale);
            }
        }
    }
}
