//! Verlet neighbour lists for the engine: the lists themselves, and the engine's list-mode
//! prediction, rebuild and scheduling.

use super::hits::HITS_CAP;
use super::{Engine, Hits, fold};
use crate::EngineError;
use crate::cells::NONE;
use crate::event::{Event, Target};
use crate::queue::EventQueue;
use crate::wall::time_to_wall;

/// Most neighbours one disk's list may hold. Build centres stay 0.5 d apart at least (each
/// disk is within δ ≤ d/4 of its own), so at most ~44 fit within d + 2δ; dense packings
/// hold ~6–12.
pub(super) const LIST_CAP: usize = 48;

/// Verlet neighbour lists (Verlet 1967; for event-driven hard spheres as in Smallenburg,
/// EPJE 45, 22 (2022), §2): disk i keeps a build centre R_i and stays within δ of it (leaving
/// the shell |x_i − R_i| = δ is an event that rebuilds its list). Two disks whose centres are
/// d + 2δ apart or more cannot touch while both stay in their shells, so i's list holds
/// exactly the disks j with |R_i − R_j| < d + 2δ, kept symmetric. The cell grid then holds
/// the build centres (cells at least d + 2δ wide) and is only read when a list is rebuilt:
/// no cell crossings, and a prediction tests ~7 candidates at φ = 0.85 instead of ~10.
#[derive(Debug, Clone)]
pub(super) struct Lists {
    /// δ, absolute.
    pub(super) delta: f64,
    /// (d + 2δ)².
    pub(super) rc2: f64,
    pub(super) centre: Vec<[f64; 2]>,
    pub(super) len: Vec<u32>,
    /// `LIST_CAP` slots per disk.
    pub(super) nb: Vec<u32>,
    pub(super) rebuilds: u64,
}

impl Lists {
    pub(super) fn push(&mut self, i: usize, j: u32, now: f64) -> Result<(), EngineError> {
        let k = self.len[i] as usize;
        if k >= LIST_CAP {
            return Err(EngineError::Invariant {
                time: now,
                what: format!("disk {i} has more than {LIST_CAP} neighbours within its list's reach"),
            });
        }
        self.nb[i * LIST_CAP + k] = j;
        self.len[i] += 1;
        Ok(())
    }

    pub(super) fn remove(&mut self, i: usize, j: u32) {
        let base = i * LIST_CAP;
        let n = self.len[i] as usize;
        if let Some(k) = self.nb[base..base + n].iter().position(|&x| x == j) {
            self.nb[base + k] = self.nb[base + n - 1];
            self.len[i] -= 1;
        }
    }
}

impl<Q: EventQueue> Engine<Q> {
    /// Re-predicts particle i against the disks of its neighbour list (pass 1 and 2 as in
    /// [`Engine::scan_cell`], the minimum image taken per pair).
    pub(super) fn predict_list(&mut self, i: usize) {
        let now = self.now;
        let xi = self.pos_at(i, now);
        let vi = self.p[i].v;
        let l = self.lists.as_ref().expect("list mode");
        let base = i * LIST_CAP;
        let mut best = Event::NEVER;
        let mut hits = Hits::new();
        for k in 0..l.len[i] as usize {
            let j = l.nb[base + k];
            // SAFETY: lists only ever hold indices of existing particles.
            let q = unsafe { self.p.get_unchecked(j as usize) };
            let dtj = now - q.t;
            let (dx, dy) = fold(self.periodic, xi[0] - (q.x[0] + q.v[0] * dtj), xi[1] - (q.x[1] + q.v[1] * dtj));
            // The same pass 1 as `scan_cell`, written out: a shared helper measured 6.5 % slower
            // on cells (interleaved A/B at φ = 0.85), its inlining changing the loop's code.
            let (dvx, dvy) = (vi[0] - q.v[0], vi[1] - q.v[1]);
            let b = dx * dvx + dy * dvy;
            let cc = dx * dx + dy * dy - self.d2;
            let a = dvx * dvx + dvy * dvy;
            let disc = b * b - a * cc;
            hits.push(j, q.count, b, cc, disc, b < 0.0 && disc >= 0.0);
            if hits.n == HITS_CAP {
                hits.best_into(now, &mut best);
            }
        }
        hits.best_into(now, &mut best);
        self.best[i] = best;
        self.schedule(i);
    }

    /// Every disk's list from scratch (the build centres set): each pair found once.
    pub(super) fn build_all_lists(&mut self) -> Result<(), EngineError> {
        for i in 0..self.len() {
            self.link_list(i, true)?;
        }
        Ok(())
    }

    /// Adds to i's list, and i to theirs, every disk in the 3×3 cells about i's cell whose
    /// build centre is within d + 2δ of i's: all of them, or (`only_higher`, when every list
    /// is built at once) those of higher index, so that each pair is added once.
    // Cold (list rebuilds are rare where lists pay): kept out of line, which measured 6 %
    // faster on cells at φ = 0.85 than letting it inline into the event loop.
    #[inline(never)]
    pub(super) fn link_list(&mut self, i: usize, only_higher: bool) -> Result<(), EngineError> {
        let (periodic, now) = (self.periodic, self.now);
        let c = self.grid.coords_to_cell(self.p[i].cx as usize, self.p[i].cy as usize);
        let l = self.lists.as_mut().expect("list mode");
        let ri = l.centre[i];
        for dy in -1..=1 {
            for dx in -1..=1 {
                let mut j = self.grid.head[self.grid.neighbour(c, dx, dy)];
                while j != NONE {
                    let ju = j as usize;
                    if ju > i || (!only_higher && ju != i) {
                        let (rx, ry) = fold(periodic, ri[0] - l.centre[ju][0], ri[1] - l.centre[ju][1]);
                        if rx * rx + ry * ry < l.rc2 {
                            l.push(i, j, now)?;
                            l.push(ju, i as u32, now)?;
                        }
                    }
                    j = self.p[ju].next;
                }
            }
        }
        Ok(())
    }

    /// Disk i left its shell: a new build centre where it is, its cell moved to match, its
    /// list rebuilt (and the neighbours' kept symmetric), then re-predicted.
    #[inline(never)]
    pub(super) fn rebuild(&mut self, i: usize) -> Result<(), EngineError> {
        self.sync(i);
        if let Some(side) = self.periodic {
            let x = &mut self.p[i].x;
            *x = [x[0].rem_euclid(side), x[1].rem_euclid(side)];
        }
        let x = self.p[i].x;
        let old = self.grid.coords_to_cell(self.p[i].cx as usize, self.p[i].cy as usize);
        let new = self.grid.locate(x);
        if new != old {
            self.unlink(i, old);
            self.link(i, new);
            let (cx, cy) = self.grid.coords(new);
            self.p[i].cx = cx as u32;
            self.p[i].cy = cy as u32;
        }
        let l = self.lists.as_mut().expect("list mode");
        for k in 0..l.len[i] as usize {
            let j = l.nb[i * LIST_CAP + k];
            l.remove(j as usize, i as u32);
        }
        l.len[i] = 0;
        l.centre[i] = x;
        l.rebuilds += 1;
        self.link_list(i, false)?;
        self.predict_list(i);
        Ok(())
    }

    /// List mode: the earliest of i's best pair, its shell exit and (near the wall) the wall.
    pub(super) fn schedule_list(&mut self, i: usize) {
        let mut e = self.best[i];
        let q = self.p[i];
        let l = self.lists.as_ref().expect("list mode");
        let r0 = l.centre[i];
        let (rx, ry) = (q.x[0] - r0[0], q.x[1] - r0[1]);
        let a = q.v[0] * q.v[0] + q.v[1] * q.v[1];
        if a > 0.0 {
            // |r + v t| = δ, the root ahead; written without cancellation for either sign of b.
            let b = rx * q.v[0] + ry * q.v[1];
            let c = rx * rx + ry * ry - l.delta * l.delta;
            let s = (b * b - a * c).max(0.0).sqrt();
            let dt = if c >= 0.0 {
                0.0
            } else if b > 0.0 {
                -c / (b + s)
            } else {
                (s - b) / a
            };
            let ts = (q.t + dt).max(self.now);
            if ts < e.time {
                e = Event { time: ts, target: Target::Rebuild };
            }
        }
        if self.wall.is_some() && r0[0].hypot(r0[1]) + l.delta > self.rw * (1.0 - 1e-12) {
            let tw = (q.t + time_to_wall(q.x, q.v, self.rw)).max(self.now);
            if tw < e.time {
                e = Event { time: tw, target: Target::Wall };
            }
        }
        self.ev[i] = e;
        self.queue.update(i, e.time);
    }
}
