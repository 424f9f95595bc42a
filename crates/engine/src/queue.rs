//! The event calendar: one entry (the earliest event time) per particle. Tournament trees
//! for speed and a linear-scan reference queue that tests compare it against.

/// The calendar the engine runs on unless told otherwise.
pub type Calendar = QuadTree;

/// A priority queue holding one time per particle, answering "which particle is next".
/// Ties are broken towards the lower particle index, so all implementations agree exactly.
pub trait EventQueue {
    /// A queue for `n` particles, all at +∞.
    fn with_len(n: usize) -> Self;
    /// Sets particle `i`'s next event time.
    fn update(&mut self, i: usize, t: f64);
    /// The particle with the earliest time and that time.
    fn min(&self) -> (usize, f64);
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
    fn min(&self) -> (usize, f64) {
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
    fn min(&self) -> (usize, f64) {
        (self.root.index as usize, self.root.time)
    }

    fn memory_bytes(&self) -> usize {
        self.groups.capacity() * std::mem::size_of::<Group>() + self.offsets.capacity() * 8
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

    fn min(&self) -> (usize, f64) {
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
}
