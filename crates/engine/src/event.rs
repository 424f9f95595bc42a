//! Events: the one scheduled event per particle, and records of executed events.

use super::cells::Dir;

/// What a scheduled event is. (`repr(C, u32)`: a tag word and the pair's two words, so an
/// event is filed with three stores rather than byte by byte.)
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, u32)]
pub enum Target {
    /// Nothing will ever happen to this particle.
    Never,
    /// Collision with `partner`, valid while the partner's collision counter still equals
    /// `partner_count` (else the event is stale).
    Pair {
        /// The partner particle.
        partner: u32,
        /// The partner's collision counter when the event was predicted.
        partner_count: u32,
    },
    /// Reaches the circular wall.
    Wall,
    /// Leaves its cell in this direction.
    Cross(Dir),
    /// Leaves its neighbour list's shell (list mode).
    Rebuild,
}

/// The earliest predicted event of one particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Event {
    /// Absolute time.
    pub time: f64,
    /// What happens.
    pub target: Target,
}

impl Event {
    /// The never-happening event.
    pub const NEVER: Event = Event { time: f64::INFINITY, target: Target::Never };
}

/// What one engine step did (for tracing and tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Executed {
    /// Binary collision of two particles.
    Pair {
        /// Time.
        t: f64,
        /// First particle (the one whose event it was).
        i: usize,
        /// Partner.
        j: usize,
    },
    /// Wall hit.
    Wall {
        /// Time.
        t: f64,
        /// Particle.
        i: usize,
    },
    /// Cell crossing.
    Cross {
        /// Time.
        t: f64,
        /// Particle.
        i: usize,
    },
    /// A neighbour list rebuilt (the disk left its shell).
    Rebuild {
        /// Time.
        t: f64,
        /// Particle.
        i: usize,
    },
    /// A stale event dropped and re-predicted.
    Stale {
        /// Time.
        t: f64,
        /// Particle.
        i: usize,
    },
}

/// Counts of executed events by kind.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EventCounts {
    /// Binary collisions.
    pub pair_collisions: u64,
    /// Wall hits.
    pub wall_hits: u64,
    /// Cell crossings.
    pub cell_crossings: u64,
    /// Stale events dropped (partner changed since prediction).
    pub stale_events: u64,
}

impl EventCounts {
    /// All events popped from the calendar.
    pub fn total(&self) -> u64 {
        self.pair_collisions + self.wall_hits + self.cell_crossings + self.stale_events
    }
}
