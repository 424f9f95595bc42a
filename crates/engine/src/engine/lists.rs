//! Verlet neighbour lists for the engine: the lists themselves, and the engine's list-mode
//! prediction, rebuild and scheduling.

use super::pair::Earliest;
use super::{Engine, wrap_into};
use crate::EngineError;
use crate::cells::NONE;
use crate::event::{Event, Target};
use crate::queue::EventQueue;
use crate::wall::time_to_wall;

/// Most neighbours one disk's list may hold. Every disk j on i's list has its build centre
/// within d + 2δ of i's and is itself within δ of it, so its disk lies inside the circle of
/// radius 3/2 d + 3δ about i's build centre, which holds at most 4 (3/2 + 3δ)² disjoint disks
/// of diameter d by area (i's own among them): 25 neighbours at δ = 0.35, 31 at the largest
/// δ allowed, 0.45. Dense fluids hold ~6–12. (32 slots would hold every list too; measured
/// slower at N = 10⁵, docs/validation/performance.md.)
pub(super) const LIST_CAP: usize = 48;

/// Verlet neighbour lists (Verlet 1967; for event-driven hard spheres as in Smallenburg,
/// EPJE 45, 22 (2022), §2): disk i keeps a build centre R_i and stays within δ of it (leaving
/// the shell |x_i − R_i| = δ is an event that rebuilds its list). Two disks whose centres are
/// d + 2δ apart or more cannot touch while both stay in their shells, so i's list holds
/// exactly the disks j with |R_i − R_j| < d + 2δ, kept symmetric. The cell grid then holds
/// the build centres (cells at least d + 2δ wide) and is only read when a list is rebuilt:
/// no cell crossings, and a prediction tests only the disks within reach of its build centre.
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
    /// Whether a pair of disk i's list may need the periodic minimum image (their build
    /// centres' plain difference is within 1 d of half the box on an axis). A disk stays
    /// within δ < d/2 of its centre, so a pair without the flag never needs the image: most
    /// predictions skip the fold. Set when a pair is linked, cleared when i's list is rebuilt;
    /// it changes the speed only, never a result (the fold is the identity where not needed).
    pub(super) wrap: Vec<bool>,
}

impl Lists {
    /// Links the pair (i, j): each appended to the other's list.
    #[inline(always)]
    pub(super) fn link_pair(&mut self, i: usize, j: usize, now: f64) -> Result<(), EngineError> {
        let (ki, kj) = (self.len[i] as usize, self.len[j] as usize);
        if ki.max(kj) >= LIST_CAP {
            return Err(EngineError::Invariant {
                time: now,
                what: format!(
                    "disk {} has more than {LIST_CAP} neighbours within its list's reach",
                    if ki >= kj { i } else { j }
                ),
            });
        }
        self.nb[i * LIST_CAP + ki] = j as u32;
        self.nb[j * LIST_CAP + kj] = i as u32;
        self.len[i] += 1;
        self.len[j] += 1;
        Ok(())
    }

    /// Empties i's list and drops i from the list of each disk it named (by moving that
    /// list's last entry into i's place).
    #[inline(always)]
    pub(super) fn unlink_all(&mut self, i: usize) {
        for k in 0..self.len[i] as usize {
            let j = self.nb[i * LIST_CAP + k] as usize;
            let theirs = &mut self.nb[j * LIST_CAP..j * LIST_CAP + self.len[j] as usize];
            if let Some(p) = theirs.iter().position(|&x| x as usize == i) {
                let last = theirs.len() - 1;
                theirs[p] = theirs[last];
                self.len[j] -= 1;
            }
        }
        self.len[i] = 0;
    }

    /// Every disk's `wrap` flag from the lists as they are (after a checkpoint is read).
    pub(super) fn set_wrap_flags(&mut self, periodic: Option<f64>, d: f64) {
        for i in 0..self.len.len() {
            let (ri, base) = (self.centre[i], i * LIST_CAP);
            self.wrap[i] = periodic.is_some_and(|side| {
                self.nb[base..base + self.len[i] as usize].iter().any(|&j| {
                    let rj = self.centre[j as usize];
                    (ri[0] - rj[0]).abs().max((ri[1] - rj[1]).abs()) > 0.5 * side - d
                })
            });
        }
    }
}

impl<Q: EventQueue> Engine<Q> {
    /// Re-predicts particle i in list mode and files its earliest event: the shell exit and
    /// (near the wall) the wall first, then the pairs of its neighbour list, each rejected as
    /// soon as it cannot come before the earliest event known ([`Earliest::test`]). The
    /// earliest pair is found in list order, first on a tie, and a pair wins a tie with the
    /// shell exit or the wall.
    #[inline(always)]
    pub(super) fn predict_list(&mut self, i: usize) {
        let now = self.now;
        assert!(i < self.p.len(), "disk {i} of {}", self.p.len());
        let l = self.lists.as_ref().expect("list mode");
        // SAFETY: every per-disk vector (`p`, `ev`, the lists' `centre`, `len`, `wrap`, and `nb`
        // with LIST_CAP slots a disk) holds one entry per disk from `Engine::new` on and is
        // never resized, i is a disk (asserted above), and `link_pair` keeps len ≤ LIST_CAP.
        let (q, r0, list, wrap) = unsafe {
            let k = i * LIST_CAP;
            (
                *self.p.get_unchecked(i),
                *l.centre.get_unchecked(i),
                l.nb.get_unchecked(k..k + *l.len.get_unchecked(i) as usize),
                *l.wrap.get_unchecked(i),
            )
        };
        // The shell exit and the wall, as times after `now`.
        let xi = q.position_at(now);
        let (rx, ry) = (xi[0] - r0[0], xi[1] - r0[1]);
        let a = q.v[0] * q.v[0] + q.v[1] * q.v[1];
        let mut other = Event::NEVER;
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
            other = Event { time: now + dt, target: Target::Rebuild };
        }
        // Near the wall: the build centre within δ of the circle open to centres (as squares:
        // no call to `hypot` on every prediction).
        if self.wall.is_some() {
            let reach = self.rw * (1.0 - 1e-12) - l.delta;
            if reach <= 0.0 || r0[0] * r0[0] + r0[1] * r0[1] > reach * reach {
                let tw = (q.t + time_to_wall(q.x, q.v, self.rw)).max(now);
                if tw < other.time {
                    other = Event { time: tw, target: Target::Wall };
                }
            }
        }
        let pair = if wrap {
            self.earliest_pair::<true>(list, xi, q.v, other.time - now)
        } else {
            self.earliest_pair::<false>(list, xi, q.v, other.time - now)
        };
        // (`best` is read in cell mode only: a cell crossing keeps the old cells' candidate.)
        let e = if pair.time <= other.time { pair } else { other };
        // SAFETY: as above.
        unsafe { *self.ev.get_unchecked_mut(i) = e };
        self.queue.update(i, e.time);
    }

    /// The earliest collision of a disk at `xi` now with velocity `vi` against the disks of
    /// `list`, if one comes no later than `bound` after now (a pair collision event, or
    /// [`Event::NEVER`]). `WRAP`: take the periodic minimum image of each separation.
    #[inline(always)]
    fn earliest_pair<const WRAP: bool>(&self, list: &[u32], xi: [f64; 2], vi: [f64; 2], bound: f64) -> Event {
        let mut best = Earliest::within(bound);
        for &j in list {
            // SAFETY: lists only ever hold indices of existing particles.
            let q = unsafe { self.p.get_unchecked(j as usize) };
            best.test::<WRAP>(j, q, xi, vi, self.now, self.d2, self.periodic);
        }
        best.event(self.now)
    }

    /// Every disk's list from scratch (the build centres set): each pair found once.
    pub(super) fn build_all_lists(&mut self) -> Result<(), EngineError> {
        for i in 0..self.len() {
            self.link_list::<true>(i)?;
        }
        Ok(())
    }

    /// Adds to i's list, and i to theirs, every disk in the 3×3 cells about i's cell whose
    /// build centre is within d + 2δ of i's: all of them, or (`only_higher`, when every list
    /// is built at once) those of higher index, so that each pair is added once.
    #[inline(always)]
    pub(super) fn link_list<const ONLY_HIGHER: bool>(&mut self, i: usize) -> Result<(), EngineError> {
        let (now, m) = (self.now, self.grid.m);
        // Rows and columns of the 3×3 block with the periodic image shift of each (no modulo
        // per cell, no minimum-image test per candidate): (R_i − R_j) + shift is the folded
        // difference, rounded exactly as `fold` rounds it.
        let (cols, rows) =
            (self.grid.span_shifted(self.p[i].cx as usize), self.grid.span_shifted(self.p[i].cy as usize));
        // A pair whose plain difference exceeds this on an axis may need the image (`wrap`).
        let wrap_from = self.periodic.map_or(f64::INFINITY, |side| 0.5 * side - self.diameter);
        let l = self.lists.as_mut().expect("list mode");
        let ri = l.centre[i];
        for &(row, sy) in &rows {
            if row == usize::MAX {
                continue;
            }
            for &(col, sx) in &cols {
                if col == usize::MAX {
                    continue;
                }
                let mut j = self.grid.head[row * m + col];
                while j != NONE {
                    let ju = j as usize;
                    if if ONLY_HIGHER { ju > i } else { ju != i } {
                        let (px, py) = (ri[0] - l.centre[ju][0], ri[1] - l.centre[ju][1]);
                        let (rx, ry) = (px + sx, py + sy);
                        if rx * rx + ry * ry < l.rc2 {
                            l.link_pair(i, ju, now)?;
                            if px.abs().max(py.abs()) > wrap_from {
                                l.wrap[i] = true;
                                l.wrap[ju] = true;
                            }
                        }
                    }
                    j = self.p[ju].next;
                }
            }
        }
        Ok(())
    }

    /// Disk i left its shell: a new build centre where it is, its cell moved to match, its
    /// list rebuilt (and the neighbours' kept symmetric), then re-predicted. Called out of the
    /// event loop's line through `Engine::rebuild` (engine::isa), in the loop's build.
    #[inline(always)]
    pub(super) fn rebuild_body(&mut self, i: usize) -> Result<(), EngineError> {
        self.sync(i);
        if let Some(side) = self.periodic {
            let x = &mut self.p[i].x;
            *x = [wrap_into(x[0], side), wrap_into(x[1], side)];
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
        l.unlink_all(i);
        l.wrap[i] = false;
        l.centre[i] = x;
        l.rebuilds += 1;
        self.link_list::<false>(i)?;
        self.predict_list(i);
        Ok(())
    }
}
