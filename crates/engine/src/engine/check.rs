//! Invariant checks of the engine's state: overlaps, wall excursions, cell membership,
//! finiteness, and pairs the calendar missed.

use super::Engine;
use crate::cells::NONE;
use crate::queue::EventQueue;

/// Result of an invariant check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckReport {
    /// Time of the check.
    pub time: f64,
    /// Largest overlap d − |r_ij| found, in units of d (0 if none).
    pub max_overlap: f64,
    /// Largest distance of a centre beyond R − d/2, in units of d (0 if none).
    pub max_wall_excess: f64,
    /// Particles whose position lies outside their cell by more than 1e-9 d.
    pub misplaced: usize,
    /// Particles with a non-finite position or velocity.
    pub non_finite: usize,
}

impl CheckReport {
    /// Whether the state is sound at tolerance `tol` (in units of d).
    pub fn ok(&self, tol: f64) -> bool {
        self.max_overlap <= tol && self.max_wall_excess <= tol && self.misplaced == 0 && self.non_finite == 0
    }
}

impl<Q: EventQueue> Engine<Q> {
    /// Brute-force audit of the calendar, O(N²), for tests: the pairs (i, j) that will touch
    /// on their present free flights (minimum image in a periodic box) earlier than both
    /// i's and j's scheduled events, beyond a relative
    /// tolerance `tol` on the time. A correct calendar has none: some event of i or j (a
    /// collision, a crossing into the cell from which the pair is found, a wall hit) comes
    /// first. Returns the count and the worst shortfall in time units.
    pub fn missed_pairs(&self, tol: f64) -> (usize, f64) {
        let n = self.len();
        let x: Vec<[f64; 2]> = (0..n).map(|i| self.pos_at(i, self.now)).collect();
        let (mut missed, mut worst) = (0usize, 0.0f64);
        for i in 0..n {
            for j in i + 1..n {
                let (dx, dy) = self.min_image(x[i][0] - x[j][0], x[i][1] - x[j][1]);
                let (dvx, dvy) = (self.p[i].v[0] - self.p[j].v[0], self.p[i].v[1] - self.p[j].v[1]);
                let b = dx * dvx + dy * dvy;
                let c = dx * dx + dy * dy - self.d2;
                let disc = b * b - (dvx * dvx + dvy * dvy) * c;
                if b >= 0.0 || disc < 0.0 {
                    continue;
                }
                // Same root as the engine's prediction (Allen & Tildesley §3.7.1).
                let t = if c <= 0.0 { self.now } else { self.now + c / (-b + disc.sqrt()) };
                let first = self.ev[i].time.min(self.ev[j].time);
                let short = first - t;
                if short > tol * (1.0 + t.abs()) {
                    missed += 1;
                    worst = worst.max(short);
                }
            }
        }
        (missed, worst)
    }

    /// Checks the invariants at the current time: no overlaps, centres inside the circle,
    /// every particle inside its cell, all finite. O(N) with the cell list.
    pub fn check(&self) -> CheckReport {
        let mut r = CheckReport { time: self.now, max_overlap: 0.0, max_wall_excess: 0.0, misplaced: 0, non_finite: 0 };
        let tol = 1e-9 * self.diameter;
        for i in 0..self.len() {
            let xi = self.position(i);
            let vi = self.p[i].v;
            if !(xi[0].is_finite() && xi[1].is_finite() && vi[0].is_finite() && vi[1].is_finite()) {
                r.non_finite += 1;
                continue;
            }
            if self.periodic.is_none() {
                let excess = (xi[0].hypot(xi[1]) - self.rw) / self.diameter;
                r.max_wall_excess = r.max_wall_excess.max(excess);
            }
            let c = self.p[i].cy as usize * self.grid.m + self.p[i].cx as usize;
            let (lo, hi) = self.grid.bounds(c);
            // Cells hold positions, or in list mode build centres (each disk within δ of its).
            let home = match &self.lists {
                Some(l) => {
                    let x = self.pos_at(i, self.now);
                    let (rx, ry) = (x[0] - l.centre[i][0], x[1] - l.centre[i][1]);
                    if rx.hypot(ry) > l.delta * (1.0 + 1e-9) + tol {
                        r.misplaced += 1;
                    }
                    l.centre[i]
                }
                None => xi,
            };
            if home[0] < lo[0] - tol || home[0] > hi[0] + tol || home[1] < lo[1] - tol || home[1] > hi[1] + tol {
                r.misplaced += 1;
            }
        }
        let x: Vec<[f64; 2]> = (0..self.len()).map(|i| self.position(i)).collect();
        self.for_each_near_pair(&x, |_, _, dx, dy| {
            // A non-finite pair gives NaN, which max ignores (counted above as non-finite).
            r.max_overlap = r.max_overlap.max((self.diameter - dx.hypot(dy)) / self.diameter);
        });
        r
    }

    /// Calls `f(i, j, dx, dy)` for every pair i < j in the same or adjacent cells (every pair
    /// that can touch), with (dx, dy) the minimum-image separation x_i − x_j of positions `x`.
    /// In list mode the cells hold build centres within δ of the disks and are (1 + 2δ) d
    /// wide, so a touching pair still lies in adjacent cells.
    pub(super) fn for_each_near_pair(&self, x: &[[f64; 2]], mut f: impl FnMut(usize, usize, f64, f64)) {
        for (i, xi) in x.iter().enumerate() {
            let c = self.p[i].cy as usize * self.grid.m + self.p[i].cx as usize;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let mut j = self.grid.head[self.grid.neighbour(c, dx, dy)];
                    while j != NONE {
                        let ju = j as usize;
                        if ju > i {
                            let (rx, ry) = self.min_image(xi[0] - x[ju][0], xi[1] - x[ju][1]);
                            f(i, ju, rx, ry);
                        }
                        j = self.p[ju].next;
                    }
                }
            }
        }
    }
}
