//! The event calendar: one entry (the earliest event time) per particle. A tournament tree
//! for speed and a linear-scan reference queue that tests compare it against.

/// A priority queue holding one time per particle, answering "which particle is next".
/// Ties are broken towards the lower particle index, so all implementations agree exactly.
pub trait EventQueue {
    /// A queue for `n` particles, all at +∞.
    fn with_len(n: usize) -> Self;
    /// Sets particle `i`'s next event time.
    fn update(&mut self, i: usize, t: f64);
    /// The particle with the earliest time and that time.
    fn min(&self) -> (usize, f64);
    /// The time currently stored for particle `i`.
    fn time(&self, i: usize) -> f64;
}

/// Complete binary tournament tree over the particles (padded to a power of two): each inner
/// node holds the winner (earliest time) of its two children; an update replays one leaf-to-root
/// path, O(log N) with one comparison per level.
#[derive(Debug, Clone)]
pub struct TournamentTree {
    leaves: usize,
    times: Vec<f64>,
    /// `winner[k]` for inner node k in 1..leaves; index 0 unused.
    winner: Vec<u32>,
}

impl TournamentTree {
    #[inline]
    fn child_winner(&self, c: usize) -> u32 {
        if c >= self.leaves { (c - self.leaves) as u32 } else { self.winner[c] }
    }
}

impl EventQueue for TournamentTree {
    fn with_len(n: usize) -> Self {
        let leaves = n.max(2).next_power_of_two();
        let times = vec![f64::INFINITY; leaves];
        let mut tree = TournamentTree { leaves, times, winner: vec![0; leaves] };
        for k in (1..leaves).rev() {
            tree.winner[k] = tree.child_winner(2 * k);
        }
        tree
    }

    #[inline]
    fn update(&mut self, i: usize, t: f64) {
        self.times[i] = t;
        let mut k = (i + self.leaves) >> 1;
        while k >= 1 {
            let a = self.child_winner(2 * k);
            let b = self.child_winner(2 * k + 1);
            // Strict comparison: on a tie the left (lower-index) subtree wins.
            self.winner[k] = if self.times[b as usize] < self.times[a as usize] { b } else { a };
            k >>= 1;
        }
    }

    #[inline]
    fn min(&self) -> (usize, f64) {
        let w = self.winner[1] as usize;
        (w, self.times[w])
    }

    fn time(&self, i: usize) -> f64 {
        self.times[i]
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

    fn time(&self, i: usize) -> f64 {
        self.times[i]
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
}
