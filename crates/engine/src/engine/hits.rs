//! The candidates of one prediction between the pair test's two passes: a fixed buffer of
//! approaching pairs with a real root, finished into the earliest collision time.

use crate::event::{Event, Target};
use std::mem::MaybeUninit;

/// Most candidates held between the two passes of the pair test before pass 2 runs.
pub(super) const HITS_CAP: usize = 32;

/// The candidates of one prediction that approach with a real root (pass 1's hits), with
/// what pass 2 needs to finish their collision times. Slot `n` is always written and `n`
/// advances only on a hit: the compaction costs no branch.
/// The slots are left uninitialised (zeroing ~1 kB per prediction cost 7 % of all
/// instructions): slots below `n` are always written before they are read.
pub(super) struct Hits {
    pub(super) n: usize,
    partner: [MaybeUninit<u32>; HITS_CAP + 1],
    count: [MaybeUninit<u32>; HITS_CAP + 1],
    b: [MaybeUninit<f64>; HITS_CAP + 1],
    c: [MaybeUninit<f64>; HITS_CAP + 1],
    disc: [MaybeUninit<f64>; HITS_CAP + 1],
}

impl Hits {
    #[inline]
    pub(super) fn new() -> Hits {
        Hits {
            n: 0,
            partner: [MaybeUninit::uninit(); HITS_CAP + 1],
            count: [MaybeUninit::uninit(); HITS_CAP + 1],
            b: [MaybeUninit::uninit(); HITS_CAP + 1],
            c: [MaybeUninit::uninit(); HITS_CAP + 1],
            disc: [MaybeUninit::uninit(); HITS_CAP + 1],
        }
    }

    #[inline]
    pub(super) fn push(&mut self, partner: u32, count: u32, b: f64, c: f64, disc: f64, hit: bool) {
        let n = self.n;
        // SAFETY: n ≤ HITS_CAP always (the caller empties the buffer when n reaches HITS_CAP),
        // and the arrays have HITS_CAP + 1 slots.
        unsafe {
            self.partner.get_unchecked_mut(n).write(partner);
            self.count.get_unchecked_mut(n).write(count);
            self.b.get_unchecked_mut(n).write(b);
            self.c.get_unchecked_mut(n).write(c);
            self.disc.get_unchecked_mut(n).write(disc);
        }
        self.n = n + hit as usize;
    }

    /// Pass 2: the collision time of every hit, in scan order, the earliest (first on a tie)
    /// taken into `best`; empties the buffer. For an approaching pair (b = r·v < 0) with
    /// b² − v²(r² − d²) ≥ 0 the contact time is the smaller root of |r + v t| = d, written
    /// c/(−b + √disc) to avoid cancellation (Allen & Tildesley, *Computer Simulation of
    /// Liquids*, 2nd ed., §3.7.1); a pair found overlapped (c ≤ 0, round-off) collides at once.
    #[inline]
    pub(super) fn best_into(&mut self, now: f64, best: &mut Event) {
        for k in 0..self.n {
            // SAFETY: every slot below n was written by `push` since the buffer was emptied.
            let (b, c, disc) =
                unsafe { (self.b[k].assume_init(), self.c[k].assume_init(), self.disc[k].assume_init()) };
            let t = if c <= 0.0 { now } else { now + c / (-b + disc.sqrt()) };
            if t < best.time {
                // SAFETY: as above.
                let (partner, partner_count) = unsafe { (self.partner[k].assume_init(), self.count[k].assume_init()) };
                *best = Event { time: t, target: Target::Pair { partner, partner_count } };
            }
        }
        self.n = 0;
    }
}
