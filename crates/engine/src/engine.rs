//! The event loop: pop the earliest event, re-check it, execute it, re-predict what changed.
//!
//! Algorithm (one event per particle, Lubachevsky-style; cf. DynamO's design): each particle
//! holds only its earliest event (a pair collision, a wall hit or a cell crossing) in the
//! calendar. A pair event remembers the partner's collision counter; if the partner's velocity
//! changed since the prediction the event is stale and the particle is re-predicted. States
//! are delayed: a particle's position is stored at the time of its last velocity change and
//! advanced in free flight only when needed. The best pair candidate is kept separately so
//! that a cell crossing scans only the three cells that join the neighbourhood.

mod check;
mod checkpoint;
mod isa;
mod lists;
mod pair;
mod precision;

pub use check::CheckReport;
pub use isa::LoopIsa;
use lists::{LIST_CAP, Lists};
use pair::Earliest;

pub use precision::ulp;

use super::cells::{CellGrid, Dir, NONE};
use super::collide::{TcModel, restitution};
use super::event::{Event, EventCounts, Executed, Target};
use super::queue::{Calendar, EventQueue};
use super::wall::{WallRule, time_to_wall};
use crate::Container;
use crate::EngineError;
use rand_chacha::ChaCha8Rng;

/// Most cells the grid may have per disk, and in any case: a huge sparse box gets cells wider
/// than `engine.cell_size` rather than a head array far larger than the particles.
const MAX_CELLS_PER_DISK: usize = 64;
const MAX_CELLS_ANYWAY: usize = 1 << 16;

/// Delayed state of one disk: exactly one 64-byte cache line, links of the cell list included,
/// so that testing a candidate partner costs one memory access.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Particle {
    /// Position at local time `t`.
    pub x: [f64; 2],
    /// Velocity.
    pub v: [f64; 2],
    /// Local time of the stored position.
    pub t: f64,
    /// Number of velocity changes (collisions and wall hits), wrapping.
    pub count: u32,
    /// Next particle in the same cell.
    pub next: u32,
    /// Previous particle in the same cell.
    pub prev: u32,
    /// Cell column.
    pub cx: u32,
    /// Cell row.
    pub cy: u32,
}

impl Particle {
    /// Where the disk is at time `t` (free flight from its stored position).
    #[inline(always)]
    fn position_at(&self, t: f64) -> [f64; 2] {
        let dt = t - self.t;
        [self.x[0] + self.v[0] * dt, self.x[1] + self.v[1] * dt]
    }

    /// Brings the stored position to time `t`.
    #[inline(always)]
    fn move_to(&mut self, t: f64) {
        self.x = self.position_at(t);
        self.t = t;
    }
}

/// What the engine is built from: exactly the parts a scene declares.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineConfig {
    /// Container.
    pub container: Container,
    /// Disk diameter.
    pub diameter: f64,
    /// Disk mass.
    pub mass: f64,
    /// Restitution ε.
    pub restitution: f64,
    /// TC model duration, if on.
    pub tc: Option<f64>,
    /// Wall rule (circle only).
    pub wall: Option<WallRule>,
    /// Minimum cell width in diameters.
    pub cell_size: f64,
    /// Verlet neighbour lists with this shell half-width δ (in diameters) instead of cell
    /// scans, if set (Verlet lists: Smallenburg, EPJE 45, 22 (2022)).
    pub neighbour_shell: Option<f64>,
    /// Events per collapse window (0 = automatic).
    pub collapse_window: u64,
    /// Minimum simulated time a window must advance.
    pub collapse_min_advance: f64,
}

impl EngineConfig {
    /// Disks of diameter and mass 1 in `container` with restitution `restitution` and `wall`
    /// (a circle's), with the default tuning: cells one diameter wide, no neighbour lists, an
    /// automatic collapse window and a minimum advance of 10⁻⁹ per window, no TC model.
    pub fn new(container: Container, restitution: f64, wall: Option<WallRule>) -> EngineConfig {
        EngineConfig {
            container,
            diameter: 1.0,
            mass: 1.0,
            restitution,
            tc: None,
            wall,
            cell_size: 1.0,
            neighbour_shell: None,
            collapse_window: 0,
            collapse_min_advance: 1e-9,
        }
    }
}

/// `x` brought into [0, side): `x.rem_euclid(side)` bit for bit, without the call to `fmod`
/// for a coordinate at most one box away (x ± side is exact there: Sterbenz's lemma for
/// side ≤ x < 2·side, and the same addition `rem_euclid` makes below 0).
#[inline]
fn wrap_into(x: f64, side: f64) -> f64 {
    if (0.0..side).contains(&x) {
        x
    } else if (side..2.0 * side).contains(&x) {
        x - side
    } else if x == -side {
        -0.0 // `rem_euclid` keeps the sign of −side % side = −0
    } else if (-side..0.0).contains(&x) {
        x + side
    } else {
        x.rem_euclid(side)
    }
}

/// Minimum image of a separation in a periodic box of side `l` (one fold suffices: every
/// separation the engine forms is within 1.5 l).
#[inline]
fn fold(periodic: Option<f64>, mut dx: f64, mut dy: f64) -> (f64, f64) {
    if let Some(l) = periodic {
        let h = 0.5 * l;
        if dx > h {
            dx -= l;
        } else if dx < -h {
            dx += l;
        }
        if dy > h {
            dy -= l;
        } else if dy < -h {
            dy += l;
        }
    }
    (dx, dy)
}

/// The event-driven engine, generic over its event calendar.
pub struct Engine<Q: EventQueue = Calendar> {
    p: Vec<Particle>,
    ev: Vec<Event>,
    best: Vec<Event>,
    queue: Q,
    grid: CellGrid,
    lists: Option<Lists>,
    diameter: f64,
    d2: f64,
    mass: f64,
    eps: f64,
    /// Radius open to centres (circle), ∞ for the periodic box.
    rw: f64,
    periodic: Option<f64>,
    wall: Option<WallRule>,
    tc: Option<TcModel>,
    rng: ChaCha8Rng,
    now: f64,
    counts: EventCounts,
    injected: f64,
    dissipated: f64,
    virial: f64,
    window: u64,
    min_advance: f64,
    mark_time: f64,
    since_mark: u64,
    /// The build of the event loop that runs ([`LoopIsa`]).
    isa: LoopIsa,
}

impl<Q: EventQueue> Engine<Q> {
    /// Builds the engine at t = 0 from positions and velocities; refuses overlaps and disks
    /// outside the container.
    pub fn new(cfg: &EngineConfig, x: &[[f64; 2]], v: &[[f64; 2]], rng: super::RunRng) -> Result<Self, EngineError> {
        let n = x.len();
        if v.len() != n {
            return Err(EngineError::Placement(format!("{n} positions but {} velocities", v.len())));
        }
        let d = cfg.diameter;
        let (origin, span, rw, periodic) = match cfg.container {
            Container::Circle { radius } => (-radius, 2.0 * radius, radius - 0.5 * d, None),
            Container::Periodic { side } => (0.0, side, f64::INFINITY, Some(side)),
        };
        // Cells at least d (1 + 1e-9) wide: two disks in non-adjacent cells are then farther
        // apart than d even when round-off leaves a centre a hair outside its cell.
        // The scene refuses δ outside (0, 0.45]: LIST_CAP and the `wrap` rule rely on it.
        let shell = cfg.neighbour_shell.filter(|&s| s > 0.0 && s <= 0.45);
        let reach = 1.0 + 2.0 * shell.unwrap_or(0.0);
        let cell = cfg.cell_size.max(reach * (1.0 + 1e-9)) * d;
        let cap = ((MAX_CELLS_PER_DISK * n).max(MAX_CELLS_ANYWAY) as f64).sqrt() as usize;
        let m = ((span / cell).floor() as usize).clamp(1, cap);
        // A periodic box needs three distinct cells a side for the lists' 3×3 search.
        let shell = shell.filter(|_| periodic.is_none() || m >= 3);
        let width = span / m as f64;
        let grid = CellGrid::new(m, origin, width, periodic);
        let mut p = Vec::with_capacity(n);
        for i in 0..n {
            let mut xi = x[i];
            if !(xi[0].is_finite() && xi[1].is_finite() && v[i][0].is_finite() && v[i][1].is_finite()) {
                return Err(EngineError::NonFinite { particle: i, time: 0.0, what: "initial state".into() });
            }
            if let Some(l) = periodic {
                xi = [xi[0].rem_euclid(l), xi[1].rem_euclid(l)];
            } else if xi[0].hypot(xi[1]) > rw * (1.0 + 1e-12) {
                return Err(EngineError::Placement(format!(
                    "disk {i} at ({}, {}) lies outside the circle open to centres (radius {rw})",
                    xi[0], xi[1]
                )));
            }
            let c = grid.locate(xi);
            let (cx, cy) = grid.coords(c);
            p.push(Particle { x: xi, v: v[i], t: 0.0, count: 0, next: NONE, prev: NONE, cx: cx as u32, cy: cy as u32 });
        }
        let window = if cfg.collapse_window > 0 { cfg.collapse_window } else { (20 * n as u64).max(100_000) };
        let mut e = Engine {
            ev: vec![Event::NEVER; n],
            best: vec![Event::NEVER; n],
            queue: Q::with_len(n),
            grid,
            lists: shell.map(|s| Lists {
                delta: s * d,
                rc2: (reach * d) * (reach * d),
                centre: p.iter().map(|q| q.x).collect(),
                len: vec![0; n],
                nb: vec![NONE; n * LIST_CAP],
                rebuilds: 0,
                wrap: vec![false; n],
            }),
            p,
            diameter: d,
            d2: d * d,
            mass: cfg.mass,
            eps: cfg.restitution,
            rw,
            periodic,
            wall: cfg.wall,
            tc: cfg.tc.map(|tc| TcModel::new(tc, n)),
            rng: rng.0,
            now: 0.0,
            counts: EventCounts::default(),
            injected: 0.0,
            dissipated: 0.0,
            virial: 0.0,
            window,
            min_advance: cfg.collapse_min_advance,
            mark_time: 0.0,
            since_mark: 0,
            isa: LoopIsa::detected(),
        };
        for i in 0..n {
            let c = e.grid.coords_to_cell(e.p[i].cx as usize, e.p[i].cy as usize);
            e.link(i, c);
        }
        let report = e.check();
        if report.max_overlap > 0.0 {
            return Err(EngineError::Placement(format!("initial disks overlap by up to {:.3e} d", report.max_overlap)));
        }
        if e.lists.is_some() {
            e.build_all_lists()?;
        }
        for i in 0..n {
            e.predict(i);
        }
        Ok(e)
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// Current simulated time.
    pub fn now(&self) -> f64 {
        self.now
    }

    /// Events executed so far, by kind.
    pub fn counts(&self) -> EventCounts {
        self.counts
    }

    /// Energy injected by the wall so far.
    pub fn energy_injected(&self) -> f64 {
        self.injected
    }

    /// Energy dissipated by inelastic collisions so far.
    pub fn energy_dissipated(&self) -> f64 {
        self.dissipated
    }

    /// Sum of collision virials r_ij·Δp_i so far.
    pub fn virial_sum(&self) -> f64 {
        self.virial
    }

    /// (KE − KE₀) − (injected − dissipated), relative to the largest energy involved: zero to
    /// round-off when the energy bookkeeping closes. `ke0` is the kinetic energy at t = 0.
    pub fn energy_budget_residual(&self, ke0: f64) -> f64 {
        let lhs = self.kinetic_energy() - ke0;
        let rhs = self.injected - self.dissipated;
        let scale = ke0.max(self.injected).max(self.dissipated).max(f64::MIN_POSITIVE);
        (lhs - rhs) / scale
    }

    /// Collisions made elastic by the TC model (0 when it is off).
    pub fn tc_elastic_collisions(&self) -> u64 {
        self.tc.as_ref().map_or(0, |t| t.elastic_collisions)
    }

    /// The TC model's duration t_c, when the scene turned it on.
    pub fn tc_duration(&self) -> Option<f64> {
        self.tc.as_ref().map(|t| t.duration())
    }

    /// Bytes held by the engine's per-disk and per-cell arrays (particles, events, the
    /// calendar, the cell heads, the TC model's times): what grows with N.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.p.capacity() * size_of::<Particle>()
            + (self.ev.capacity() + self.best.capacity()) * size_of::<Event>()
            + self.queue.memory_bytes()
            + self.grid.head.capacity() * size_of::<u32>()
            + self.tc.as_ref().map_or(0, |t| t.memory_bytes())
            + self.lists.as_ref().map_or(0, |l| {
                l.centre.capacity() * size_of::<[f64; 2]>() + (l.len.capacity() + l.nb.capacity()) * size_of::<u32>()
            })
    }

    /// Disk mass.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Position of particle i at the current time.
    #[inline]
    pub fn position(&self, i: usize) -> [f64; 2] {
        let x = self.pos_at(i, self.now);
        match (self.periodic, &self.lists) {
            // In list mode a disk is folded back into the box only when its list is rebuilt.
            (Some(side), Some(_)) => [x[0].rem_euclid(side), x[1].rem_euclid(side)],
            _ => x,
        }
    }

    /// Neighbour-list rebuilds so far (0 without lists).
    pub fn list_rebuilds(&self) -> u64 {
        self.lists.as_ref().map_or(0, |l| l.rebuilds)
    }

    /// Whether the engine runs on Verlet neighbour lists.
    pub fn uses_lists(&self) -> bool {
        self.lists.is_some()
    }

    /// Velocity of particle i.
    #[inline]
    pub fn velocity(&self, i: usize) -> [f64; 2] {
        self.p[i].v
    }

    /// Total kinetic energy.
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass * self.p.iter().map(|q| q.v[0] * q.v[0] + q.v[1] * q.v[1]).sum::<f64>()
    }

    /// Inserts particle `i` at the head of cell `c`.
    #[inline]
    fn link(&mut self, i: usize, c: usize) {
        let h = self.grid.head[c];
        self.p[i].next = h;
        self.p[i].prev = NONE;
        if h != NONE {
            self.p[h as usize].prev = i as u32;
        }
        self.grid.head[c] = i as u32;
    }

    /// Removes particle `i` from cell `c`.
    #[inline]
    fn unlink(&mut self, i: usize, c: usize) {
        let (pv, nx) = (self.p[i].prev, self.p[i].next);
        if pv == NONE {
            self.grid.head[c] = nx;
        } else {
            self.p[pv as usize].next = nx;
        }
        if nx != NONE {
            self.p[nx as usize].prev = pv;
        }
    }

    #[inline]
    fn pos_at(&self, i: usize, t: f64) -> [f64; 2] {
        self.p[i].position_at(t)
    }

    #[inline]
    fn min_image(&self, dx: f64, dy: f64) -> (f64, f64) {
        fold(self.periodic, dx, dy)
    }

    /// Tests every disk of cell `c` against disk i, which is at `xi` now (already shifted to
    /// the periodic image nearest the cell) with velocity `vi` ([`Earliest::test`]; i itself
    /// is rejected there, as it does not approach itself).
    #[inline(always)]
    fn scan_cell(&self, c: usize, xi: [f64; 2], vi: [f64; 2], best: &mut Earliest) {
        let mut j = self.grid.head[c];
        while j != NONE {
            // SAFETY: cell lists only ever hold indices of existing particles (link/unlink).
            let q = unsafe { self.p.get_unchecked(j as usize) };
            best.test::<false>(j, q, xi, vi, self.now, self.d2, None);
            j = q.next;
        }
    }

    /// Re-predicts particle i: against its neighbour list, or its whole 3×3 neighbourhood.
    #[inline(always)]
    fn predict(&mut self, i: usize) {
        if self.lists.is_some() { self.predict_list(i) } else { self.predict_full(i) }
    }

    /// Re-predicts particle i against its whole 3×3 neighbourhood.
    #[inline(always)]
    fn predict_full(&mut self, i: usize) {
        let xi = self.pos_at(i, self.now);
        let q = self.p[i];
        let cols = self.grid.span_shifted(q.cx as usize);
        let rows = self.grid.span_shifted(q.cy as usize);
        let m = self.grid.m;
        // The best pair is kept whole (no bound but the pairs found): a cell crossing keeps it
        // and scans only the cells that join the neighbourhood.
        let mut best = Earliest::within(f64::INFINITY);
        for &(r, sy) in &rows {
            if r == usize::MAX {
                continue;
            }
            for &(c, sx) in &cols {
                if c != usize::MAX {
                    // The image offset of the whole cell replaces a per-pair minimum image.
                    self.scan_cell(r * m + c, [xi[0] + sx, xi[1] + sy], q.v, &mut best);
                }
            }
        }
        let best = best.event(self.now);
        self.best[i] = best;
        self.schedule(i);
    }

    /// Whether a disk in the cell with corners `lo`, `hi` could reach the wall without
    /// leaving the cell.
    #[inline]
    fn touches_wall(&self, lo: [f64; 2], hi: [f64; 2]) -> bool {
        let fx = lo[0].abs().max(hi[0].abs());
        let fy = lo[1].abs().max(hi[1].abs());
        fx * fx + fy * fy > self.rw * self.rw * (1.0 - 1e-12)
    }

    /// Chooses particle i's earliest event among its best pair, its cell crossing and (in a
    /// wall cell) the wall, and files it in the calendar.
    #[inline(always)]
    fn schedule(&mut self, i: usize) {
        let mut e = self.best[i];
        let q = self.p[i];
        let lo = self.grid.lower(q.cx as usize, q.cy as usize);
        let hi = [lo[0] + self.grid.width, lo[1] + self.grid.width];
        let mut tcross = f64::INFINITY;
        let mut dir = Dir::East;
        if q.v[0] > 0.0 {
            tcross = (hi[0] - q.x[0]) / q.v[0];
        } else if q.v[0] < 0.0 {
            tcross = (lo[0] - q.x[0]) / q.v[0];
            dir = Dir::West;
        }
        if q.v[1] > 0.0 {
            let t = (hi[1] - q.x[1]) / q.v[1];
            if t < tcross {
                tcross = t;
                dir = Dir::North;
            }
        } else if q.v[1] < 0.0 {
            let t = (lo[1] - q.x[1]) / q.v[1];
            if t < tcross {
                tcross = t;
                dir = Dir::South;
            }
        }
        let tcross = (q.t + tcross).max(self.now);
        if tcross < e.time {
            e = Event { time: tcross, target: Target::Cross(dir) };
        }
        if self.wall.is_some() && self.touches_wall(lo, hi) {
            let tw = (q.t + time_to_wall(q.x, q.v, self.rw)).max(self.now);
            if tw < e.time {
                e = Event { time: tw, target: Target::Wall };
            }
        }
        self.ev[i] = e;
        self.queue.update(i, e.time);
    }

    #[inline]
    fn sync(&mut self, i: usize) {
        let now = self.now;
        self.p[i].move_to(now);
    }

    /// [`Engine::step`], compiled into each build of the loop (`isa`).
    #[inline(always)]
    fn step_body(&mut self) -> Result<Option<Executed>, EngineError> {
        let (i, t) = self.queue.min();
        if t == f64::INFINITY {
            return Ok(None);
        }
        let record = match self.ev[i].target {
            Target::Pair { partner, partner_count } => {
                let j = partner as usize;
                if self.p[j].count != partner_count { Executed::Stale { t, i } } else { Executed::Pair { t, i, j } }
            }
            Target::Wall => Executed::Wall { t, i },
            Target::Cross(_) => Executed::Cross { t, i },
            Target::Rebuild => Executed::Rebuild { t, i },
            Target::Never => unreachable!("a never-event is filed at +inf and never popped"),
        };
        self.execute(i, t)?;
        Ok(Some(record))
    }

    /// Executes particle i's event, due at `t` (the calendar's earliest).
    #[inline(always)]
    fn execute(&mut self, i: usize, t: f64) -> Result<(), EngineError> {
        debug_assert!(t >= self.now);
        self.now = t;
        self.since_mark += 1;
        if self.since_mark >= self.window {
            let advance = t - self.mark_time;
            if advance < self.min_advance {
                return Err(EngineError::Collapse {
                    time: t,
                    events: self.since_mark,
                    advance,
                    threshold: self.min_advance,
                });
            }
            self.mark_time = t;
            self.since_mark = 0;
        }
        match self.ev[i].target {
            Target::Pair { partner, partner_count } => {
                let j = partner as usize;
                if self.p[j].count != partner_count {
                    self.counts.stale_events += 1;
                    self.predict(i);
                    return Ok(());
                }
                self.collide(i, j)
            }
            Target::Wall => self.hit_wall(i),
            Target::Cross(dir) => self.cross(i, dir),
            Target::Rebuild => self.rebuild(i),
            Target::Never => unreachable!("a never-event is filed at +inf and never popped"),
        }
    }

    #[inline(always)]
    fn collide(&mut self, i: usize, j: usize) -> Result<(), EngineError> {
        let (now, periodic, mass) = (self.now, self.periodic, self.mass);
        // Both disks borrowed at once (one bounds check for the pair; a partner is never the
        // disk itself), each brought to now.
        let Ok([pi, pj]) = self.p.get_disjoint_mut([i, j]) else {
            return Err(EngineError::Invariant { time: now, what: format!("a collision of disks {i} and {j}") });
        };
        pi.move_to(now);
        pj.move_to(now);
        let (dx, dy) = fold(periodic, pi.x[0] - pj.x[0], pi.x[1] - pj.x[1]);
        let eps = match self.tc.as_mut() {
            Some(tc) => tc.restitution(i, j, now, self.eps),
            None => self.eps,
        };
        let o = restitution([dx, dy], pi.v, pj.v, eps, mass);
        if !(o.vi[0].is_finite() && o.vi[1].is_finite() && o.vj[0].is_finite() && o.vj[1].is_finite()) {
            return Err(EngineError::NonFinite {
                particle: i,
                time: now,
                what: format!("collision with particle {j} at distance {}", dx.hypot(dy)),
            });
        }
        pi.v = o.vi;
        pj.v = o.vj;
        pi.count = pi.count.wrapping_add(1);
        pj.count = pj.count.wrapping_add(1);
        self.dissipated += o.dissipated;
        self.virial += o.virial;
        self.counts.pair_collisions += 1;
        self.predict(i);
        self.predict(j);
        Ok(())
    }

    #[inline(always)]
    fn hit_wall(&mut self, i: usize) -> Result<(), EngineError> {
        let rule = self.wall.expect("wall events are only filed when a wall exists");
        self.sync(i);
        let x = self.p[i].x;
        let r = x[0].hypot(x[1]);
        if !(r > 0.0 && r.is_finite()) {
            return Err(EngineError::NonFinite { particle: i, time: self.now, what: "wall hit at the centre".into() });
        }
        let n = [x[0] / r, x[1] / r];
        let v = self.p[i].v;
        let nv = rule.reflect(v, n, &mut self.rng);
        self.injected += 0.5 * self.mass * ((nv[0] * nv[0] + nv[1] * nv[1]) - (v[0] * v[0] + v[1] * v[1]));
        self.p[i].v = nv;
        self.p[i].count = self.p[i].count.wrapping_add(1);
        self.counts.wall_hits += 1;
        self.predict(i);
        Ok(())
    }

    #[inline(always)]
    fn cross(&mut self, i: usize, dir: Dir) -> Result<(), EngineError> {
        let (cx, cy) = (self.p[i].cx as usize, self.p[i].cy as usize);
        let (nx, ny, shift) = self.grid.step(cx, cy, dir).ok_or_else(|| EngineError::Invariant {
            time: self.now,
            what: format!("particle {i} left the cell grid through the {dir:?} edge"),
        })?;
        let m = self.grid.m;
        self.unlink(i, cy * m + cx);
        self.link(i, ny * m + nx);
        let q = &mut self.p[i];
        q.cx = nx as u32;
        q.cy = ny as u32;
        q.x[0] += shift[0];
        q.x[1] += shift[1];
        self.counts.cell_crossings += 1;
        let b = self.best[i];
        // The best candidate is a pair event or none (scans only ever file pairs).
        let still_valid = match b.target {
            Target::Never => true,
            Target::Pair { partner, partner_count } => self.p[partner as usize].count == partner_count,
            Target::Wall | Target::Cross(_) | Target::Rebuild => false,
        };
        if still_valid {
            // The old neighbourhood's best candidate still stands: scan only the new cells.
            let xi = self.pos_at(i, self.now);
            let vi = self.p[i].v;
            let mut best = Earliest::from_event(b, self.now);
            let cols = self.grid.span_shifted(nx);
            let rows = self.grid.span_shifted(ny);
            for (dx, dy) in dir.new_neighbours() {
                let (c, sx) = cols[(dx + 1) as usize];
                let (r, sy) = rows[(dy + 1) as usize];
                if c != usize::MAX && r != usize::MAX {
                    self.scan_cell(r * m + c, [xi[0] + sx, xi[1] + sy], vi, &mut best);
                }
            }
            let best = best.event(self.now);
            self.best[i] = best;
            self.schedule(i);
        } else {
            self.predict_full(i);
        }
        Ok(())
    }

    /// [`Engine::advance_to`], compiled into each build of the loop (`isa`).
    #[inline(always)]
    fn advance_to_body(&mut self, t: f64) -> Result<(), EngineError> {
        loop {
            let (i, ti) = self.queue.min();
            if ti.is_nan() || ti > t || ti == f64::INFINITY {
                break;
            }
            self.execute(i, ti)?;
        }
        if t > self.now {
            self.now = t;
        }
        Ok(())
    }

    /// [`Engine::advance_collisions`], compiled into each build of the loop (`isa`).
    #[inline(always)]
    fn advance_collisions_body(&mut self, k: u64) -> Result<(), EngineError> {
        let target = self.counts.pair_collisions + k;
        while self.counts.pair_collisions < target {
            let (i, t) = self.queue.min();
            if t == f64::INFINITY {
                break;
            }
            self.execute(i, t)?;
        }
        Ok(())
    }

    /// Positions and velocities of all particles at the current time.
    pub fn state(&self) -> (Vec<[f64; 2]>, Vec<[f64; 2]>) {
        ((0..self.len()).map(|i| self.position(i)).collect(), self.p.iter().map(|q| q.v).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::wrap_into;

    /// `wrap_into` is `rem_euclid` bit for bit: at the edges (±0, ±side, 2·side, the
    /// neighbours of each in ulps) and on a sweep of ordinary values.
    #[test]
    fn wrap_into_is_rem_euclid() {
        for side in [1.0, 3.7, 105.87, 1e-3] {
            let mut xs: Vec<f64> = vec![0.0, -0.0, side, -side, 2.0 * side, -2.0 * side, 3.5 * side, -7.25 * side];
            for edge in [0.0, side, -side, 2.0 * side] {
                for k in 1..4u64 {
                    let up = f64::from_bits(f64::to_bits(edge.max(f64::MIN_POSITIVE)) + k);
                    xs.push(up);
                    xs.push(-up);
                    xs.push(edge - side * 1e-16 * k as f64);
                }
            }
            xs.extend((0..2000).map(|k| -2.3 * side + 4.6 * side * k as f64 / 1999.0));
            for x in xs {
                assert_eq!(wrap_into(x, side).to_bits(), x.rem_euclid(side).to_bits(), "x = {x:e}, side = {side}");
            }
        }
    }
}
