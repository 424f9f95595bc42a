//! The event calendar: one entry (the earliest event time) per particle. A bucket calendar
//! for speed, tournament trees, and a linear-scan reference queue that tests compare them
//! against.

/// The calendar the engine runs on unless told otherwise.
pub type Calendar = BucketCalendar;

/// A priority queue holding one time per particle, answering "which particle is next".
/// Ties are broken towards the lower particle index, so all implementations agree exactly.
pub trait EventQueue {
    /// A queue for `n` particles, all at +∞.
    fn with_len(n: usize) -> Self;
    /// Sets particle `i`'s next event time.
    fn update(&mut self, i: usize, t: f64);
    /// The particle with the earliest time and that time (index 0 and +∞ when every time is
    /// +∞). Takes `&mut self`: a calendar may reorganise itself to answer.
    fn min(&mut self) -> (usize, f64);
    /// Bytes the queue holds.
    fn memory_bytes(&self) -> usize;
}

/// Complete binary tournament tree over the particles (padded to a power of two): each node
/// holds the winner (earliest time, then lowest index) of its subtree together with its time,
/// so that replaying a leaf-to-root path reads only sibling pairs that share a cache line and
/// never the scattered per-particle times. An update stops as soon as a node is unchanged.
#[derive(Debug, Clone)]
pub struct TournamentTree {
    leaves: usize,
    /// `node[k]` for k in 1..2·leaves; leaves at `leaves + i`; index 0 unused.
    node: Vec<Slot>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    time: f64,
    index: u32,
}

impl TournamentTree {
    #[inline]
    fn better(a: Slot, b: Slot) -> Slot {
        // Strict comparison: on a tie the left (lower-index) subtree wins.
        if b.time < a.time { b } else { a }
    }
}

impl EventQueue for TournamentTree {
    fn with_len(n: usize) -> Self {
        let leaves = n.max(2).next_power_of_two();
        let mut node = vec![Slot { time: f64::INFINITY, index: 0 }; 2 * leaves];
        for i in 0..leaves {
            node[leaves + i].index = i as u32;
        }
        for k in (1..leaves).rev() {
            node[k] = Self::better(node[2 * k], node[2 * k + 1]);
        }
        TournamentTree { leaves, node }
    }

    #[inline]
    fn update(&mut self, i: usize, t: f64) {
        assert!(i < self.leaves, "particle index {i} outside the queue");
        let mut k = i + self.leaves;
        let node = self.node.as_mut_slice();
        // SAFETY: k starts below 2·leaves = node.len() and only halves; k ^ 1 < 2·leaves too.
        unsafe {
            node.get_unchecked_mut(k).time = t;
            while k > 1 {
                let sib = k ^ 1;
                let (l, r) = if k & 1 == 0 { (k, sib) } else { (sib, k) };
                k >>= 1;
                let w = Self::better(*node.get_unchecked(l), *node.get_unchecked(r));
                let old = node.get_unchecked_mut(k);
                if *old == w {
                    break;
                }
                *old = w;
            }
        }
    }

    #[inline]
    fn min(&mut self) -> (usize, f64) {
        let w = self.node[1];
        (w.index as usize, w.time)
    }

    fn memory_bytes(&self) -> usize {
        self.node.capacity() * std::mem::size_of::<Slot>()
    }
}

/// Four siblings of the [`QuadTree`], aligned so that they fill one 64-byte cache line.
#[derive(Debug, Clone, Copy)]
#[repr(C, align(64))]
struct Group([Slot; 4]);

impl Group {
    const EMPTY: Group = Group([Slot { time: f64::INFINITY, index: 0 }; 4]);

    /// The winner of the four: earliest time, the leftmost (lowest index) on a tie.
    #[inline]
    fn winner(&self) -> Slot {
        let [a, b, c, d] = self.0;
        TournamentTree::better(TournamentTree::better(a, b), TournamentTree::better(c, d))
    }
}

/// Four-way tournament tree: each node holds the winner of its four children, and the four
/// children of a node share one cache line, so a leaf-to-root replay reads half as many
/// levels (and lines) as the binary tree. Levels are stored bottom-up, each padded only to a
/// multiple of four (not the whole tree to a power of four), so memory stays ~4/3·16 bytes
/// per particle. Same ties as [`TournamentTree`]: both answer identically.
#[derive(Debug, Clone)]
pub struct QuadTree {
    /// First group of each level; level 0 holds the particles.
    offsets: Vec<usize>,
    groups: Vec<Group>,
    root: Slot,
}

impl QuadTree {
    #[inline]
    fn slot_mut(&mut self, level: usize, i: usize) -> &mut Slot {
        let g = self.offsets[level] + i / 4;
        &mut self.groups[g].0[i % 4]
    }
}

impl EventQueue for QuadTree {
    fn with_len(n: usize) -> Self {
        let mut offsets = vec![];
        let mut len = n.max(1);
        let mut total = 0;
        loop {
            offsets.push(total);
            let g = len.div_ceil(4);
            total += g;
            if g == 1 {
                break;
            }
            len = g;
        }
        let mut q = QuadTree { offsets, groups: vec![Group::EMPTY; total], root: Group::EMPTY.0[0] };
        let top = q.offsets.len() - 1;
        for i in 0..n.max(1) {
            q.slot_mut(0, i).index = i as u32;
        }
        for level in 0..top {
            let (start, end) = (q.offsets[level], q.offsets[level + 1]);
            for g in start..end {
                let w = q.groups[g].winner();
                *q.slot_mut(level + 1, g - start) = w;
            }
        }
        q.root = q.groups[q.offsets[top]].winner();
        q
    }

    #[inline]
    fn update(&mut self, i: usize, t: f64) {
        assert!(i < self.offsets.get(1).map_or(4, |&o| 4 * o), "particle index {i} outside the queue");
        let top = self.offsets.len() - 1;
        let mut i = i;
        self.slot_mut(0, i).time = t;
        for level in 0..top {
            let w = self.groups[self.offsets[level] + i / 4].winner();
            i /= 4;
            let parent = self.slot_mut(level + 1, i);
            if *parent == w {
                return;
            }
            *parent = w;
        }
        self.root = self.groups[self.offsets[top]].winner();
    }

    #[inline]
    fn min(&mut self) -> (usize, f64) {
        (self.root.index as usize, self.root.time)
    }

    fn memory_bytes(&self) -> usize {
        self.groups.capacity() * std::mem::size_of::<Group>() + self.offsets.capacity() * 8
    }
}

/// "No particle" in the calendar's links.
const NIL: u32 = u32::MAX;
/// Where a particle's entry is: a ring slot below `nb`, or one of these.
const OFF: u32 = u32::MAX;
const IN_CURRENT: u32 = u32::MAX - 1;
const IN_OVERFLOW: u32 = u32::MAX - 2;
/// Events per bucket the width is tuned to, the queries between two checks of the width, and
/// the size of a current bucket that re-tunes at once (its scan would cost too much).
const PER_BUCKET: f64 = 2.0;
const TUNE_EVERY: u64 = 1 << 15;
const CROWDED: usize = 64;

/// Bucket calendar (Brown's calendar queue, CACM 31, 1220 (1988), in the form event-driven
/// MD codes use: G. Paul, J. Comput. Phys. 221, 615 (2007); Smallenburg, EPJE 45, 22 (2022)):
/// time is cut into buckets of width w, tuned to hold about two events; a ring of `nb` buckets
/// covers the near future, each an unsorted intrusive list (filing and removing an event cost
/// a few writes), later events wait in an overflow list, and only the current bucket's few
/// events are searched for the earliest (by time, then index). The bucket of a time is
/// monotone in the time, so every event of a later bucket is later than every event of the
/// current one: the order is exact, ties go to the lower index, and the answers are those of
/// [`ReferenceQueue`] whatever the width.
#[derive(Debug, Clone)]
pub struct BucketCalendar {
    /// One entry per particle (one bounds check reaches all its fields).
    e: Vec<Entry>,
    heads: Vec<u32>,
    overflow: u32,
    /// The current bucket's entries, unsorted, and the earliest of them (`NIL`: not known).
    current: Vec<u32>,
    earliest: u32,
    mask: i64,
    /// The absolute bucket that is current, as a float (compared with leads) and an integer.
    cur: f64,
    cur_k: i64,
    /// The ring's extent in buckets, as a float.
    ring: f64,
    base: f64,
    inv_w: f64,
    /// Finite entries, and those in the ring.
    filed: usize,
    in_ring: usize,
    /// Queries since the width was last checked, and the earliest time then (NaN: not tuned
    /// since the entries were filed).
    pops: u64,
    tune_time: f64,
}

/// A particle's entry: its time, where it is filed, and its list links (in the current
/// bucket, `next` is its position in `current`).
#[derive(Debug, Clone, Copy)]
struct Entry {
    time: f64,
    slot: u32,
    next: u32,
    prev: u32,
}

impl BucketCalendar {
    #[inline]
    fn at(&mut self, i: u32) -> &mut Entry {
        debug_assert!((i as usize) < self.e.len());
        // SAFETY: every index the calendar handles is a particle's (below `e.len()`): `update`
        // checks the index it is given, and the lists and `current` only hold such indices.
        unsafe { self.e.get_unchecked_mut(i as usize) }
    }

    #[inline]
    fn time_of(&self, i: u32) -> f64 {
        debug_assert!((i as usize) < self.e.len());
        // SAFETY: as in `at`.
        unsafe { self.e.get_unchecked(i as usize).time }
    }

    /// Unlinks entry i from the list whose head is `head`; returns the new head.
    #[inline]
    fn unlink(&mut self, i: u32, head: u32) -> u32 {
        let Entry { prev: p, next: n, .. } = *self.at(i);
        let mut head = head;
        if p == NIL {
            head = n;
        } else {
            self.at(p).next = n;
        }
        if n != NIL {
            self.at(n).prev = p;
        }
        head
    }

    /// Links entry i at the front of the list whose head is `head`; returns the new head.
    #[inline]
    fn push_front(&mut self, i: u32, head: u32) -> u32 {
        let e = self.at(i);
        e.prev = NIL;
        e.next = head;
        if head != NIL {
            self.at(head).prev = i;
        }
        i
    }

    #[inline]
    fn push_current(&mut self, i: u32) {
        let k = self.current.len() as u32;
        let e = self.at(i);
        e.slot = IN_CURRENT;
        e.next = k;
        self.current.push(i);
        self.earliest = NIL;
    }

    /// Takes particle i's entry out, wherever it is.
    #[inline]
    fn remove(&mut self, i: u32) {
        let Entry { slot, next, .. } = *self.at(i);
        match slot {
            OFF => return,
            IN_CURRENT => {
                let k = next as usize;
                self.current.swap_remove(k);
                if let Some(&moved) = self.current.get(k) {
                    self.at(moved).next = k as u32;
                }
                if self.earliest == i {
                    self.earliest = NIL;
                }
            }
            IN_OVERFLOW => self.overflow = self.unlink(i, self.overflow),
            s => {
                // SAFETY: a ring slot is below `heads.len()` (masked when filed).
                let h = unsafe { *self.heads.get_unchecked(s as usize) };
                let h = self.unlink(i, h);
                unsafe { *self.heads.get_unchecked_mut(s as usize) = h };
                self.in_ring -= 1;
            }
        }
        self.at(i).slot = OFF;
        self.filed -= 1;
    }

    /// Files particle i at its time: in the current bucket (its bucket is the current one or
    /// earlier), a ring bucket, or the overflow.
    #[inline]
    fn insert(&mut self, i: u32) {
        let t = self.time_of(i);
        if t == f64::INFINITY {
            return;
        }
        self.filed += 1;
        let k = (t - self.base) * self.inv_w;
        if k < self.cur + 1.0 {
            // A negative lead (round-off) files here too.
            self.push_current(i);
        } else if k < self.cur + self.ring {
            // SAFETY: here cur + 1 ≤ k < cur + ring, finite and far below 2⁶³; truncation is
            // the floor for a positive k, and the mask keeps the slot below `heads.len()`.
            let s = (unsafe { k.to_int_unchecked::<i64>() } & self.mask) as usize;
            self.at(i).slot = s as u32;
            let h = unsafe { *self.heads.get_unchecked(s) };
            let h = self.push_front(i, h);
            unsafe { *self.heads.get_unchecked_mut(s) = h };
            self.in_ring += 1;
        } else {
            self.at(i).slot = IN_OVERFLOW;
            self.overflow = self.push_front(i, self.overflow);
        }
    }

    /// Re-files the overflow's entries that the ring now covers.
    fn redistribute(&mut self) {
        let mut j = std::mem::replace(&mut self.overflow, NIL);
        while j != NIL {
            let next = self.at(j).next;
            self.filed -= 1;
            self.insert(j);
            j = next;
        }
    }

    #[inline]
    fn set_cur(&mut self, k: i64) {
        (self.cur_k, self.cur) = (k, k as f64);
    }

    /// The current bucket is empty: moves on to the next bucket that holds events.
    fn advance(&mut self) {
        if self.in_ring == 0 {
            // Only the overflow holds events: jump to the ring cycle of its earliest.
            let mut j = self.overflow;
            let mut kmin = f64::INFINITY;
            while j != NIL {
                kmin = kmin.min((self.time_of(j) - self.base) * self.inv_w);
                j = self.at(j).next;
            }
            self.set_cur((kmin.max(0.0) as i64) & !self.mask);
            self.redistribute();
        } else {
            self.set_cur(self.cur_k + 1);
            if self.cur_k & self.mask == 0 {
                self.redistribute();
            }
        }
        let s = (self.cur_k & self.mask) as usize;
        let mut j = std::mem::replace(&mut self.heads[s], NIL);
        while j != NIL {
            let next = self.at(j).next;
            self.in_ring -= 1;
            self.push_current(j);
            j = next;
        }
        if self.current.len() > CROWDED {
            // Far more events than the width is tuned to: the rate has risen.
            let rate = self.current.len() as f64 * self.inv_w;
            self.rebuild(rate);
        }
    }

    /// Re-files everything with a bucket width of `PER_BUCKET` events at `rate` events per
    /// unit time, the ring starting at the earliest entry.
    fn rebuild(&mut self, rate: f64) {
        let n = self.e.len() as u32;
        let mut t0 = f64::INFINITY;
        for i in 0..n {
            self.remove(i);
            t0 = t0.min(self.time_of(i));
        }
        self.base = if t0.is_finite() { t0 } else { 0.0 };
        self.inv_w = rate / PER_BUCKET;
        if !(self.inv_w.is_finite() && self.inv_w > 0.0) {
            self.inv_w = 1.0;
        }
        self.set_cur(0);
        for i in 0..n {
            self.insert(i);
        }
    }

    /// The rate of events from the entries themselves: as many as are filed, over twice their
    /// mean lead on the earliest.
    fn estimated_rate(&self) -> f64 {
        let finite = || self.e.iter().map(|e| e.time).filter(|t| t.is_finite());
        let t0 = finite().fold(f64::INFINITY, f64::min);
        let (sum, k) = finite().fold((0.0, 0usize), |(s, k), t| (s + (t - t0), k + 1));
        if k < 2 || sum <= 0.0 { 1.0 } else { k as f64 / (2.0 * sum / k as f64) }
    }

    /// Called every `TUNE_EVERY` queries with the earliest time `now`: measures the event rate
    /// since the last call and re-files everything when the buckets hold fewer than half or
    /// more than twice the events they are tuned to. Returns whether it re-filed.
    fn retune(&mut self, now: f64) -> bool {
        let (pops, since) = (self.pops, self.tune_time);
        (self.pops, self.tune_time) = (0, now);
        let span = now - since;
        if !(span > 0.0 && span.is_finite()) {
            return false;
        }
        let rate = pops as f64 / span;
        let per_bucket = rate / self.inv_w;
        if (0.5 * PER_BUCKET..=2.0 * PER_BUCKET).contains(&per_bucket) {
            return false;
        }
        self.rebuild(rate);
        true
    }
}

impl EventQueue for BucketCalendar {
    fn with_len(n: usize) -> Self {
        let n = n.max(1);
        assert!(n < NIL as usize - 3, "{n} particles: the calendar holds fewer than 2³² − 4");
        let nb = (4 * n).next_power_of_two().max(64);
        BucketCalendar {
            e: vec![Entry { time: f64::INFINITY, slot: OFF, next: NIL, prev: NIL }; n],
            heads: vec![NIL; nb],
            overflow: NIL,
            current: Vec::with_capacity(2 * CROWDED),
            earliest: NIL,
            mask: nb as i64 - 1,
            cur: 0.0,
            cur_k: 0,
            ring: nb as f64,
            base: 0.0,
            inv_w: 1.0,
            filed: 0,
            in_ring: 0,
            pops: 0,
            tune_time: f64::NAN,
        }
    }

    #[inline(always)]
    fn update(&mut self, i: usize, t: f64) {
        assert!(i < self.e.len(), "particle index {i} outside the queue");
        let i = i as u32;
        self.remove(i);
        self.at(i).time = t;
        self.insert(i);
    }

    #[inline(always)]
    fn min(&mut self) -> (usize, f64) {
        if self.tune_time.is_nan() {
            // The first query since the entries were filed: a width from the entries' own
            // spread (the rate measured later corrects it).
            let rate = self.estimated_rate();
            self.rebuild(rate);
            (self.pops, self.tune_time) = (0, f64::NEG_INFINITY);
        }
        loop {
            if self.earliest == NIL && !self.current.is_empty() {
                let mut e = self.current[0];
                let mut te = self.time_of(e);
                for &j in &self.current[1..] {
                    let tj = self.time_of(j);
                    if tj < te || (tj == te && j < e) {
                        (e, te) = (j, tj);
                    }
                }
                self.earliest = e;
            }
            if self.earliest != NIL {
                let e = self.earliest;
                let t = self.time_of(e);
                self.pops += 1;
                if self.pops >= TUNE_EVERY && self.retune(t) {
                    continue;
                }
                return (e as usize, t);
            }
            if self.filed == 0 {
                return (0, f64::INFINITY);
            }
            self.advance();
        }
    }

    fn memory_bytes(&self) -> usize {
        self.e.capacity() * std::mem::size_of::<Entry>() + (self.heads.capacity() + self.current.capacity()) * 4
    }
}

/// Slow exact reference: a plain array scanned in full on every query.
#[derive(Debug, Clone)]
pub struct ReferenceQueue {
    times: Vec<f64>,
}

impl EventQueue for ReferenceQueue {
    fn with_len(n: usize) -> Self {
        ReferenceQueue { times: vec![f64::INFINITY; n.max(1)] }
    }

    fn update(&mut self, i: usize, t: f64) {
        self.times[i] = t;
    }

    fn min(&mut self) -> (usize, f64) {
        let mut best = 0;
        for (i, &t) in self.times.iter().enumerate() {
            if t < self.times[best] {
                best = i;
            }
        }
        (best, self.times[best])
    }

    fn memory_bytes(&self) -> usize {
        self.times.capacity() * std::mem::size_of::<f64>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn tournament_matches_reference_on_random_updates_with_ties() {
        let n = 37;
        let mut a = TournamentTree::with_len(n);
        let mut b = ReferenceQueue::with_len(n);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for _ in 0..20_000 {
            let i = rng.gen_range(0..n);
            // Coarse times force many ties; some infinities.
            let t = if rng.gen_bool(0.05) { f64::INFINITY } else { rng.gen_range(0..50) as f64 };
            a.update(i, t);
            b.update(i, t);
            assert_eq!(a.min(), b.min());
        }
    }

    #[test]
    fn quad_tree_matches_reference_at_every_shape() {
        // Sizes around the powers of four and their padding, including one particle.
        for n in [1, 2, 3, 4, 5, 15, 16, 17, 63, 64, 65, 257, 1000] {
            let mut a = QuadTree::with_len(n);
            let mut b = ReferenceQueue::with_len(n);
            assert_eq!(a.min(), b.min(), "n = {n}, empty");
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n as u64);
            for _ in 0..5000 {
                let i = rng.gen_range(0..n);
                let t = if rng.gen_bool(0.05) { f64::INFINITY } else { rng.gen_range(0..40) as f64 };
                a.update(i, t);
                b.update(i, t);
                assert_eq!(a.min(), b.min(), "n = {n}");
            }
        }
    }

    #[test]
    fn bucket_calendar_matches_reference_on_random_updates_with_ties() {
        for n in [1, 2, 5, 37, 1000] {
            let mut a = BucketCalendar::with_len(n);
            let mut b = ReferenceQueue::with_len(n);
            assert_eq!(a.min(), b.min(), "n = {n}, empty");
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11 + n as u64);
            for _ in 0..20_000 {
                let i = rng.gen_range(0..n);
                // Coarse times force ties; some infinities; some far futures (the overflow).
                let t = match rng.gen_range(0..20) {
                    0 => f64::INFINITY,
                    1 => rng.gen_range(0..50) as f64 * 1e6,
                    _ => rng.gen_range(0..50) as f64,
                };
                a.update(i, t);
                b.update(i, t);
                assert_eq!(a.min(), b.min(), "n = {n}");
            }
        }
    }

    /// The pattern of a simulation: the earliest entry is re-filed later, a few others are
    /// moved, the rate changes by orders of magnitude (re-tuning), and long quiet stretches
    /// leave only the overflow (jumps).
    #[test]
    fn bucket_calendar_matches_reference_in_an_event_loop() {
        let n = 300;
        let mut a = BucketCalendar::with_len(n);
        let mut b = ReferenceQueue::with_len(n);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for i in 0..n {
            let t = rng.gen_range(0.0..1.0);
            a.update(i, t);
            b.update(i, t);
        }
        for step in 0..400_000u64 {
            let (i, t) = b.min();
            assert_eq!(a.min(), (i, t), "step {step}");
            // The mean lead changes 10^4-fold over the run, and now and then a jump far ahead.
            let scale = 10f64.powi(((step / 50_000) % 5) as i32 - 2);
            let lead = if rng.gen_bool(0.001) { 1e5 } else { -scale * rng.gen_range(1e-12f64..1.0).ln() };
            a.update(i, t + lead);
            b.update(i, t + lead);
            if rng.gen_bool(0.3) {
                let j = rng.gen_range(0..n);
                let tj = if rng.gen_bool(0.01) { f64::INFINITY } else { t + scale * rng.gen_range(0.0..3.0) };
                a.update(j, tj);
                b.update(j, tj);
            }
        }
    }
}
