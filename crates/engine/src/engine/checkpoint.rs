//! The engine's complete dynamic state as bytes, and its exact restoration: particles with
//! their local times and cell links, the scheduled events, the cell heads, the TC model's
//! last-collision times, the RNG's position in its stream, counters and energy sums. The event
//! queue is rebuilt from the event times: each tree node is a pure function of its leaves
//! (ties go to the lower index), so the rebuilt tree equals the saved one.

use super::{Engine, Event, EventQueue, Lists, Particle, Target};
use crate::EngineError;
use crate::bytes::{ByteReader, ByteWriter, ShortRead};
use crate::cells::{Dir, NONE};
use crate::collide::TcModel;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// An event as (time, kind code, partner or direction code, partner's counter).
fn put_event(w: &mut ByteWriter, e: &Event) {
    let (kind, other, count) = match e.target {
        Target::Never => (0, 0, 0),
        Target::Pair { partner, partner_count } => (1, partner, partner_count),
        Target::Wall => (2, 0, 0),
        Target::Cross(d) => (3, d.code(), 0),
        Target::Rebuild => (4, 0, 0),
    };
    w.f64(e.time);
    w.u8(kind);
    w.u32(other);
    w.u32(count);
}

fn get_event(r: &mut ByteReader, what: &str) -> Result<Event, ShortRead> {
    let time = r.f64(what)?;
    let kind = r.u8(what)?;
    let (other, count) = (r.u32(what)?, r.u32(what)?);
    let target = match kind {
        0 => Target::Never,
        1 => Target::Pair { partner: other, partner_count: count },
        2 => Target::Wall,
        3 => Target::Cross(
            Dir::from_code(other).ok_or_else(|| ShortRead(format!("{what}: unknown crossing direction {other}")))?,
        ),
        4 => Target::Rebuild,
        k => return Err(ShortRead(format!("{what}: unknown event kind {k}"))),
    };
    Ok(Event { time, target })
}

impl<Q: EventQueue> Engine<Q> {
    /// The engine's dynamic state as bytes (the configuration comes from the scene):
    /// restoring it into an engine built from the same scene continues bit for bit.
    pub fn save(&self) -> Vec<u8> {
        let mut w = ByteWriter::default();
        self.save_state(&mut w);
        w.buf
    }

    /// Restores a state made by [`Engine::save`] into an engine freshly built from the same
    /// scene; refuses a state that does not fit, or bytes left over.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<(), EngineError> {
        let mut r = ByteReader::new(bytes);
        self.restore_state(&mut r)?;
        if !r.at_end() {
            return Err(EngineError::Checkpoint("bytes after the engine state".into()));
        }
        Ok(())
    }

    /// Appends the engine's dynamic state to `w` (the configuration comes from the scene).
    pub(crate) fn save_state(&self, w: &mut ByteWriter) {
        w.u64(self.p.len() as u64);
        for q in &self.p {
            for x in [q.x[0], q.x[1], q.v[0], q.v[1], q.t] {
                w.f64(x);
            }
            for k in [q.count, q.next, q.prev, q.cx, q.cy] {
                w.u32(k);
            }
        }
        for e in self.ev.iter().chain(&self.best) {
            put_event(w, e);
        }
        w.u64(self.grid.head.len() as u64);
        for &h in &self.grid.head {
            w.u32(h);
        }
        match &self.tc {
            Some(tc) => {
                w.u8(1);
                for &t in tc.last_times() {
                    w.f64(t);
                }
                w.u64(tc.elastic_collisions);
            }
            None => w.u8(0),
        }
        w.bytes(&self.rng.get_seed());
        w.u64(self.rng.get_stream());
        w.u128(self.rng.get_word_pos());
        for x in [self.now, self.injected, self.dissipated, self.virial, self.mark_time] {
            w.f64(x);
        }
        let c = self.counts;
        for k in [c.pair_collisions, c.wall_hits, c.cell_crossings, c.stale_events, self.since_mark] {
            w.u64(k);
        }
        // List mode only (a trailing section, so cell-mode states are unchanged).
        if let Some(l) = &self.lists {
            save_lists(w, l);
        }
    }

    /// Replaces this engine's dynamic state (an engine freshly built from the same scene) with
    /// one saved by [`Engine::save_state`]; checks that it fits before changing anything.
    pub(crate) fn restore_state(&mut self, r: &mut ByteReader) -> Result<(), EngineError> {
        let n = r.len("particle count", 60).map_err(bad)?;
        if n != self.p.len() {
            return Err(EngineError::Checkpoint(format!("holds {n} disks, the scene has {}", self.p.len())));
        }
        let p = read_particles(r, n, self.grid.m as u32)?;
        let (ev, best) = read_events(r, n)?;
        let head = read_heads(r, n, self.grid.head.len())?;
        let tc = read_tc(r, n, self.tc.as_ref())?;
        let rng = read_rng(r)?;
        let f: Vec<f64> = (0..5).map(|_| r.f64("sums")).collect::<Result<_, _>>().map_err(bad)?;
        let k: Vec<u64> = (0..5).map(|_| r.u64("counters")).collect::<Result<_, _>>().map_err(bad)?;
        let mut lists = read_lists(r, n, self.lists.as_ref())?;
        if let Some(l) = lists.as_mut() {
            l.set_wrap_flags(self.periodic, self.diameter);
        }
        self.p = p;
        self.ev = ev;
        self.best = best;
        self.lists = lists;
        self.grid.head = head;
        self.tc = tc;
        self.rng = rng;
        (self.now, self.injected, self.dissipated, self.virial, self.mark_time) = (f[0], f[1], f[2], f[3], f[4]);
        self.counts.pair_collisions = k[0];
        self.counts.wall_hits = k[1];
        self.counts.cell_crossings = k[2];
        self.counts.stale_events = k[3];
        self.since_mark = k[4];
        self.queue = Q::with_len(n);
        for i in 0..n {
            self.queue.update(i, self.ev[i].time);
        }
        Ok(())
    }
}

fn bad(e: ShortRead) -> EngineError {
    EngineError::Checkpoint(e.0)
}

/// The `n` particles' delayed states, their cell links checked against an `m`×`m` grid.
fn read_particles(r: &mut ByteReader, n: usize, m: u32) -> Result<Vec<Particle>, EngineError> {
    let mut p = Vec::with_capacity(n);
    for i in 0..n {
        let what = "particles";
        let f: Vec<f64> = (0..5).map(|_| r.f64(what)).collect::<Result<_, _>>().map_err(bad)?;
        let k: Vec<u32> = (0..5).map(|_| r.u32(what)).collect::<Result<_, _>>().map_err(bad)?;
        if f.iter().any(|x| !x.is_finite()) {
            return Err(EngineError::Checkpoint(format!("disk {i} has a non-finite state")));
        }
        let link_ok = |l: u32| l == NONE || (l as usize) < n;
        if !link_ok(k[1]) || !link_ok(k[2]) || k[3] >= m || k[4] >= m {
            return Err(EngineError::Checkpoint(format!("disk {i}: cell links outside the grid")));
        }
        p.push(Particle {
            x: [f[0], f[1]],
            v: [f[2], f[3]],
            t: f[4],
            count: k[0],
            next: k[1],
            prev: k[2],
            cx: k[3],
            cy: k[4],
        });
    }
    Ok(p)
}

/// Each disk's scheduled event and its best pair candidate; partners must exist.
fn read_events(r: &mut ByteReader, n: usize) -> Result<(Vec<Event>, Vec<Event>), EngineError> {
    let mut ev = Vec::with_capacity(n);
    let mut best = Vec::with_capacity(n);
    for _ in 0..n {
        ev.push(get_event(r, "events").map_err(bad)?);
    }
    for _ in 0..n {
        best.push(get_event(r, "candidate events").map_err(bad)?);
    }
    let partner_out_of_range = |e: &Event| matches!(e.target, Target::Pair { partner, .. } if partner as usize >= n);
    if ev.iter().chain(&best).any(partner_out_of_range) {
        return Err(EngineError::Checkpoint(format!("an event names a partner beyond the {n} disks")));
    }
    Ok((ev, best))
}

/// The cell list heads: as many as the scene's grid has, each a disk or none.
fn read_heads(r: &mut ByteReader, n: usize, cells: usize) -> Result<Vec<u32>, EngineError> {
    let heads = r.len("cell heads", 4).map_err(bad)?;
    if heads != cells {
        return Err(EngineError::Checkpoint(format!(
            "{heads} cells, the scene's grid has {cells} (another cell size or container)"
        )));
    }
    let head: Vec<u32> = (0..heads).map(|_| r.u32("cell heads")).collect::<Result<_, _>>().map_err(bad)?;
    if head.iter().any(|&h| h != NONE && h as usize >= n) {
        return Err(EngineError::Checkpoint("a cell head names a disk that does not exist".into()));
    }
    Ok(head)
}

/// The TC model's last-collision times and elastic count, when the scene has the model.
fn read_tc(r: &mut ByteReader, n: usize, model: Option<&TcModel>) -> Result<Option<TcModel>, EngineError> {
    let has_tc = r.u8("TC flag").map_err(bad)? == 1;
    match (model, has_tc) {
        (Some(model), true) => {
            let last: Vec<f64> = (0..n).map(|_| r.f64("TC times")).collect::<Result<_, _>>().map_err(bad)?;
            let elastic = r.u64("TC count").map_err(bad)?;
            Ok(Some(TcModel::restored(model.duration(), last, elastic)))
        }
        (None, false) => Ok(None),
        _ => Err(EngineError::Checkpoint("the scene and the checkpoint disagree on collisions.tc".into())),
    }
}

/// The random stream at its saved position.
fn read_rng(r: &mut ByteReader) -> Result<ChaCha8Rng, EngineError> {
    let seed: [u8; 32] = r
        .bytes("RNG seed")
        .map_err(bad)?
        .try_into()
        .map_err(|_| EngineError::Checkpoint("RNG seed is not 32 bytes".into()))?;
    let stream = r.u64("RNG stream").map_err(bad)?;
    let word = r.u128("RNG position").map_err(bad)?;
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(stream);
    rng.set_word_pos(word);
    Ok(rng)
}

/// The lists section's marker: each disk's build centre and list length, then each list's
/// entries only, then the rebuild count.
const LISTS_COMPACT: u8 = 2;
/// The marker of the section earlier versions wrote: every disk's 48 slots, the ones past its
/// length included (never read). Still read.
const LISTS_48_SLOTS: u8 = 1;
const SLOTS_48: usize = 48;

/// Appends the lists section: the build centres with the lists' lengths, the lists in their
/// order, the rebuild count.
fn save_lists(w: &mut ByteWriter, l: &Lists) {
    w.u8(LISTS_COMPACT);
    put_centres_and_lengths(w, l);
    for (i, &len) in l.len.iter().enumerate() {
        for &j in &l.nb[i * super::LIST_CAP..i * super::LIST_CAP + len as usize] {
            w.u32(j);
        }
    }
    w.u64(l.rebuilds);
}

/// Each disk's build centre and list length (the head of the lists section in either layout).
fn put_centres_and_lengths(w: &mut ByteWriter, l: &Lists) {
    for (c, &len) in l.centre.iter().zip(&l.len) {
        w.f64(c[0]);
        w.f64(c[1]);
        w.u32(len);
    }
}

/// The neighbour lists (a trailing section), when the scene uses them: the compact section,
/// or the 48-slot one of earlier checkpoints.
fn read_lists(r: &mut ByteReader, n: usize, model: Option<&Lists>) -> Result<Option<Lists>, EngineError> {
    match (model, r.at_end()) {
        (None, true) => Ok(None),
        (Some(model), false) => {
            let what = "neighbour lists";
            let layout = r.u8(what).map_err(bad)?;
            if layout != LISTS_COMPACT && layout != LISTS_48_SLOTS {
                return Err(EngineError::Checkpoint("unknown engine section".into()));
            }
            let mut l = model.clone();
            for i in 0..n {
                l.centre[i] = [r.f64(what).map_err(bad)?, r.f64(what).map_err(bad)?];
                l.len[i] = r.u32(what).map_err(bad)?;
                if l.len[i] as usize > super::LIST_CAP {
                    return Err(EngineError::Checkpoint(format!("disk {i}: neighbour list too long")));
                }
            }
            for i in 0..n {
                let (len, stored) =
                    (l.len[i] as usize, if layout == LISTS_48_SLOTS { SLOTS_48 } else { l.len[i] as usize });
                for k in 0..stored {
                    let j = r.u32(what).map_err(bad)?;
                    if k < len {
                        if j as usize >= n || j as usize == i {
                            return Err(EngineError::Checkpoint(format!(
                                "disk {i}'s neighbour list names disk {j} (allowed: another of the {n} disks)"
                            )));
                        }
                        l.nb[i * super::LIST_CAP + k] = j;
                    }
                }
            }
            l.rebuilds = r.u64(what).map_err(bad)?;
            Ok(Some(l))
        }
        (model, _) => Err(EngineError::NeighbourMode { lists_in_checkpoint: model.is_none() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::placement::lattice;
    use crate::{Container, EngineConfig, RunRng, maxwellian_velocities};

    /// The lists section as earlier versions wrote it, 48 slots a disk (the slots past a
    /// list's length filled as those versions left them: here with "no disk").
    fn lists_in_48_slots(l: &Lists) -> Vec<u8> {
        let mut w = ByteWriter::default();
        w.u8(LISTS_48_SLOTS);
        put_centres_and_lengths(&mut w, l);
        for (i, &len) in l.len.iter().enumerate() {
            for k in 0..SLOTS_48 {
                w.u32(if k < len as usize { l.nb[i * super::super::LIST_CAP + k] } else { NONE });
            }
        }
        w.u64(l.rebuilds);
        w.buf
    }

    #[test]
    fn a_checkpoint_with_48_list_slots_a_disk_continues_as_the_compact_one() {
        let mut cfg = EngineConfig::new(Container::Periodic { side: 40.0 }, 1.0, None);
        cfg.neighbour_shell = Some(0.35);
        let n = 1400;
        let mut rng = RunRng::from_seed(3);
        let x = lattice(&cfg.container, n, cfg.diameter, &mut rng).expect("placed");
        let v = maxwellian_velocities(n, 1.0, true, &mut rng);
        let mut a: Engine = Engine::new(&cfg, &x, &v, RunRng::from_seed(5)).expect("built");
        a.advance_collisions(50_000).expect("ran");
        let compact = a.save();
        let l = a.lists.as_ref().expect("list mode");
        let mut section = ByteWriter::default();
        save_lists(&mut section, l);
        assert!(compact.ends_with(&section.buf), "the lists are the trailing section");
        let entries: usize = l.len.iter().map(|&k| k as usize).sum();
        assert_eq!(section.buf.len(), 1 + 20 * n + 4 * entries + 8, "each list's entries only");
        let mut legacy = compact[..compact.len() - section.buf.len()].to_vec();
        legacy.extend(lists_in_48_slots(l));
        assert_eq!(legacy.len() - compact.len(), 4 * (SLOTS_48 * n - entries));

        let run_on = |bytes: &[u8]| {
            let mut e: Engine = Engine::new(&cfg, &x, &v, RunRng::from_seed(5)).expect("built");
            e.restore(bytes).expect("restored");
            e.advance_collisions(50_000).expect("ran");
            let (x, v) = e.state();
            let bits = x.iter().chain(&v).flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            (bits, e.now().to_bits(), e.counts(), e.list_rebuilds())
        };
        a.advance_collisions(50_000).expect("ran");
        let (ax, av) = a.state();
        let a_bits = ax.iter().chain(&av).flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
        let uninterrupted = (a_bits, a.now().to_bits(), a.counts(), a.list_rebuilds());
        assert_eq!(run_on(&compact), uninterrupted);
        assert_eq!(run_on(&legacy), uninterrupted);

        // A list naming a disk that does not exist, in either layout, is refused by name.
        let first_entry = compact.len() - section.buf.len() + 1 + 20 * n;
        let mut bad = compact.clone();
        bad[first_entry..first_entry + 4].copy_from_slice(&(n as u32 + 7).to_le_bytes());
        let mut e: Engine = Engine::new(&cfg, &x, &v, RunRng::from_seed(5)).expect("built");
        let err = e.restore(&bad).unwrap_err().to_string();
        assert!(err.contains("names disk 1407"), "{err}");
        // Every cut of the compact section is refused.
        for cut in [first_entry - 3, first_entry + 2, compact.len() - 1] {
            assert!(e.restore(&compact[..cut]).is_err(), "cut at {cut}");
        }
    }
}
