//! O(N) neighbour search: a uniform cell grid, particles sorted into cell
//! (memory) order, and a Verlet pair list with a skin.
//!
//! - The grid's cell edge is at least the list cutoff (2 R_max + margin), so a
//!   particle's partners lie in its own and the 26 adjacent cells.
//! - Pairs (i < j, slot indices after sorting) are listed when their surfaces are
//!   closer than `margin` (= skin + the largest JKR rupture distance). The list is
//!   rebuilt when any particle has moved more than skin/2 since the last build.
//! - The build is parallel and deterministic: a counting pass per particle, a prefix
//!   sum, then a fill pass writing each particle's pairs into its own range.
//! - Contact history is keyed by the permanent ids (id_lo, id_hi), carried through
//!   a sorted table across rebuilds and re-sorts.
//! - A per-particle CSR list of pair slots (with the side, i or j) lets the gather
//!   sum each particle's forces in a fixed order.

use super::contact::ContactHistory;
use super::V3;
use rayon::prelude::*;

/// Output slot of one pair, written by the pair-force pass.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PairOut {
    /// Force on i (j gets −force), N.
    pub force: V3,
    /// Torque on i, N m.
    pub torque_i: V3,
    /// Torque on j, N m.
    pub torque_j: V3,
    /// Overlap δ, m (negative: adhesive neck not yet broken).
    pub delta: f64,
    /// Signed normal force, positive repulsive, N.
    pub fn_signed: f64,
    /// Magnitude of the tangential force, N.
    pub ft: f64,
    /// Whether the contact is active this step.
    pub active: bool,
}

/// A raw pointer that may be shared between rayon tasks writing disjoint ranges.
#[derive(Clone, Copy)]
struct SyncPtr<T>(*mut T);
unsafe impl<T> Send for SyncPtr<T> {}
unsafe impl<T> Sync for SyncPtr<T> {}

/// Uniform cell grid over the particles' bounding box.
#[derive(Debug, Clone, Default)]
pub struct CellGrid {
    origin: V3,
    inv_h: f64,
    dims: [usize; 3],
    /// First slot of each cell (length cells + 1), valid after sorting.
    pub cell_start: Vec<u32>,
    /// New order: slot k of the sorted store holds old slot `order[k]`.
    pub order: Vec<u32>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
}

impl CellGrid {
    /// Bin `pos` into cells of edge ≥ `h`, computing `order` (a stable counting sort)
    /// and `cell_start`. The cell count is capped at 8 N + 64 by enlarging cells.
    pub fn bin(&mut self, pos: &[V3], h: f64) {
        let n = pos.len();
        let mut lo = V3::repeat(f64::INFINITY);
        let mut hi = V3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if n == 0 {
            lo = V3::zeros();
            hi = V3::zeros();
        }
        let mut h = h;
        let ext = hi - lo;
        let max_cells = 8 * n + 64;
        loop {
            let d = [0, 1, 2].map(|k| ((ext[k] / h).floor() as usize + 1).max(1));
            if d[0].saturating_mul(d[1]).saturating_mul(d[2]) <= max_cells {
                self.dims = d;
                break;
            }
            h *= 1.26;
        }
        self.origin = lo;
        self.inv_h = 1.0 / h;
        let ncell = self.dims[0] * self.dims[1] * self.dims[2];
        self.cell_of.clear();
        for p in pos {
            let c = self.coords(p);
            self.cell_of.push(self.linear(c) as u32);
        }
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for k in 0..ncell {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        self.order.clear();
        self.order.resize(n, 0);
        // Stable fill with a running cursor per cell.
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_start[..ncell]);
        for (k, &c) in self.cell_of.iter().enumerate() {
            let c = c as usize;
            self.order[self.cursor[c] as usize] = k as u32;
            self.cursor[c] += 1;
        }
    }

    #[inline]
    fn coords(&self, p: &V3) -> [usize; 3] {
        let r = (p - self.origin) * self.inv_h;
        [0, 1, 2].map(|k| (r[k].max(0.0) as usize).min(self.dims[k] - 1))
    }

    #[inline]
    fn linear(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }
}

/// The Verlet pair list with per-pair history and output slots.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    /// First particle slot of each pair.
    pub pi: Vec<u32>,
    /// Second particle slot of each pair (pj > pi).
    pub pj: Vec<u32>,
    /// Contact history per pair.
    pub hist: Vec<ContactHistory>,
    /// Output slot per pair.
    pub out: Vec<PairOut>,
    /// CSR offsets per particle into `entries` (length N + 1).
    pub offsets: Vec<u32>,
    /// Pair slot × 2 + side (0: the particle is i, 1: it is j).
    pub entries: Vec<u32>,
    counts: Vec<u32>,
    carry: Vec<(u64, ContactHistory)>,
    /// Number of rebuilds so far.
    pub rebuilds: u64,
}

#[inline]
fn key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
}

impl PairList {
    /// Remember the history of every established contact, keyed by permanent ids.
    pub fn save_history(&mut self, id: &[u32]) {
        self.carry.clear();
        for p in 0..self.pi.len() {
            if self.hist[p].bonded {
                let k = key(id[self.pi[p] as usize], id[self.pj[p] as usize]);
                self.carry.push((k, self.hist[p]));
            }
        }
        self.carry.sort_unstable_by_key(|e| e.0);
    }

    /// Rebuild the pairs of particles already sorted into `grid` order, listing pairs
    /// with surface gap < `margin`, then restore saved history and the CSR gather list.
    /// Members of the same rigid body (`body`, equal and not [`super::particles::FREE`]) are never paired.
    pub fn build(&mut self, grid: &CellGrid, pos: &[V3], radius: &[f64], id: &[u32], body: &[u32], margin: f64) {
        let n = pos.len();
        self.counts.clear();
        self.counts.resize(n + 1, 0);
        let visit = |i: usize, f: &mut dyn FnMut(usize)| {
            let c = grid.coords(&pos[i]);
            let d = grid.dims;
            for cz in c[2].saturating_sub(1)..=(c[2] + 1).min(d[2] - 1) {
                for cy in c[1].saturating_sub(1)..=(c[1] + 1).min(d[1] - 1) {
                    for cx in c[0].saturating_sub(1)..=(c[0] + 1).min(d[0] - 1) {
                        let cell = grid.linear([cx, cy, cz]);
                        let (s, e) = (grid.cell_start[cell] as usize, grid.cell_start[cell + 1] as usize);
                        for j in s.max(i + 1)..e {
                            let cut = radius[i] + radius[j] + margin;
                            if (pos[i] - pos[j]).norm_squared() < cut * cut
                                && (body[i] == super::particles::FREE || body[i] != body[j])
                            {
                                f(j);
                            }
                        }
                    }
                }
            }
        };
        self.counts[..n].par_iter_mut().enumerate().with_min_len(64).for_each(|(i, c)| {
            let mut k = 0u32;
            visit(i, &mut |_| k += 1);
            *c = k;
        });
        // Exclusive prefix sum (sequential, deterministic).
        let mut acc = 0u32;
        for c in self.counts.iter_mut() {
            let v = *c;
            *c = acc;
            acc += v;
        }
        let np = acc as usize;
        self.pi.clear();
        self.pi.resize(np, 0);
        self.pj.clear();
        self.pj.resize(np, 0);
        let (ppi, ppj) = (SyncPtr(self.pi.as_mut_ptr()), SyncPtr(self.pj.as_mut_ptr()));
        let counts = &self.counts;
        (0..n).into_par_iter().with_min_len(64).for_each(|i| {
            let (ppi, ppj) = (ppi, ppj);
            let mut k = counts[i] as usize;
            visit(i, &mut |j| {
                // SAFETY: particle i writes only into its own range counts[i]..counts[i+1].
                unsafe {
                    *ppi.0.add(k) = i as u32;
                    *ppj.0.add(k) = j as u32;
                }
                k += 1;
            });
        });
        // Restore history from the saved table.
        self.hist.clear();
        self.hist.resize(np, ContactHistory::default());
        self.out.clear();
        self.out.resize(np, PairOut::default());
        let carry = &self.carry;
        let (pi, pj) = (&self.pi, &self.pj);
        self.hist.par_iter_mut().enumerate().with_min_len(256).for_each(|(p, h)| {
            let k = key(id[pi[p] as usize], id[pj[p] as usize]);
            if let Ok(ix) = carry.binary_search_by_key(&k, |e| e.0) {
                *h = carry[ix].1;
            }
        });
        // CSR gather list.
        self.offsets.clear();
        self.offsets.resize(n + 1, 0);
        for p in 0..np {
            self.offsets[self.pi[p] as usize + 1] += 1;
            self.offsets[self.pj[p] as usize + 1] += 1;
        }
        for i in 0..n {
            self.offsets[i + 1] += self.offsets[i];
        }
        self.entries.clear();
        self.entries.resize(2 * np, 0);
        self.counts.clear();
        self.counts.extend_from_slice(&self.offsets[..n]);
        for p in 0..np {
            let (a, b) = (self.pi[p] as usize, self.pj[p] as usize);
            self.entries[self.counts[a] as usize] = (p as u32) << 1;
            self.counts[a] += 1;
            self.entries[self.counts[b] as usize] = ((p as u32) << 1) | 1;
            self.counts[b] += 1;
        }
        self.rebuilds += 1;
    }
}
