//! The pair test of a prediction: each candidate partner rejected as early as it can be, the
//! earliest collision kept.

use super::{Particle, fold};
use crate::cells::NONE;
use crate::event::{Event, Target};

/// The earliest collision found so far in one prediction, as a lead on `now`, and the bound
/// beyond which a candidate is not worth finishing (the earliest event known, of any kind).
pub(super) struct Earliest {
    /// Twice the bound (the form the rejection test uses).
    two_bound: f64,
    lead: f64,
    partner: u32,
    partner_count: u32,
}

impl Earliest {
    /// Nothing found yet; candidates colliding more than `bound` after now are not wanted
    /// (+∞: every collision is).
    #[inline(always)]
    pub(super) fn within(bound: f64) -> Earliest {
        // No bound (+∞) as the largest finite one, so that b·2·bound is never ∞·0.
        Earliest { two_bound: (2.0 * bound).min(f64::MAX), lead: f64::INFINITY, partner: NONE, partner_count: 0 }
    }

    /// Starts from a pair event already known (a cell crossing keeps its old cells' best).
    #[inline(always)]
    pub(super) fn from_event(e: Event, now: f64) -> Earliest {
        match e.target {
            Target::Pair { partner, partner_count } => {
                let lead = e.time - now;
                Earliest { two_bound: (2.0 * lead).min(f64::MAX), lead, partner, partner_count }
            }
            _ => Earliest::within(f64::INFINITY),
        }
    }

    /// Tests disk `j` (state `q`) against a disk at `xi` now with velocity `vi`, `d2` = d².
    /// A pair that separates (b = r·v ≥ 0) cannot collide; one that approaches satisfies
    /// 2b·t < d² − r² at its contact time t (|r + v t|² = d² gives 2b·t = d² − r² − v²t²), so
    /// 2b·bound ≥ d² − r² proves it collides after the bound, without a square root
    /// (Smallenburg, EPJE 45, 22 (2022), §2). The rest take the smaller root of |r + v t| = d
    /// as (r² − d²)/(−b + √disc), free of cancellation (Allen & Tildesley, Computer Simulation
    /// of Liquids, 2nd ed., §3.7.1); a pair found overlapped (round-off) collides at once.
    /// The earliest is kept, the first tested on a tie. `WRAP`: take the periodic minimum
    /// image of the separation (`periodic` is the box side).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn test<const WRAP: bool>(
        &mut self,
        j: u32,
        q: &Particle,
        xi: [f64; 2],
        vi: [f64; 2],
        now: f64,
        d2: f64,
        periodic: Option<f64>,
    ) {
        let xj = q.position_at(now);
        let (mut dx, mut dy) = (xi[0] - xj[0], xi[1] - xj[1]);
        if WRAP {
            (dx, dy) = fold(periodic, dx, dy);
        }
        let (dvx, dvy) = (vi[0] - q.v[0], vi[1] - q.v[1]);
        let b = dx * dvx + dy * dvy;
        // A = d² − r² (negative while apart).
        let big_a = d2 - (dx * dx + dy * dy);
        // Receding (b ≥ 0), or colliding after the bound (2b·bound ≥ A, then the contact time
        // exceeds A/2b ≥ bound): both tested as one comparison of the larger of b and
        // 2b·bound − A with 0 (a `maxsd`, no branch between them). Whether a pair recedes is
        // a coin toss; one branch that ~80 % of candidates take is predicted far better
        // than two such tosses.
        // (`two_bound` is finite, so b·2·bound is never NaN: a disk tested against itself,
        // b = 0, is rejected as receding.)
        let late = b * self.two_bound - big_a;
        if (if b > late { b } else { late }) >= 0.0 {
            return;
        }
        let v2 = dvx * dvx + dvy * dvy;
        let disc = b * b + v2 * big_a;
        if disc < 0.0 {
            return;
        }
        let t = if big_a >= 0.0 { 0.0 } else { -big_a / (-b + disc.sqrt()) };
        if t < self.lead {
            (self.lead, self.partner, self.partner_count) = (t, j, q.count);
            if 2.0 * t < self.two_bound {
                self.two_bound = 2.0 * t;
            }
        }
    }

    /// The earliest collision as an event at `now` + lead ([`Event::NEVER`] if none).
    #[inline(always)]
    pub(super) fn event(&self, now: f64) -> Event {
        if self.partner == NONE {
            Event::NEVER
        } else {
            Event {
                time: now + self.lead,
                target: Target::Pair { partner: self.partner, partner_count: self.partner_count },
            }
        }
    }
}
