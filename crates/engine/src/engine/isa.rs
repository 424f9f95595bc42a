//! Which machine code runs the event loop: the portable build, or a build for AVX2 where the
//! processor has it (detected at run time), and the public loop entry points that choose.
//!
//! The AVX2 build is the same Rust compiled with wider registers and three-operand
//! instructions: the same IEEE-754 additions, multiplications, divisions and square roots in
//! the same order (no fused multiply-add: `fma` is not enabled, and Rust never contracts a
//! multiply and an add), so a trajectory is bit for bit the same in either build (tested).
//! What it changes is the instruction count per collision (docs/validation/performance.md).

use super::Engine;
use crate::EngineError;
use crate::event::Executed;
use crate::queue::EventQueue;

/// The build of the event loop an engine runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopIsa {
    /// The portable x86-64 (SSE2) or other target's build.
    Portable,
    /// The AVX2 build (x86-64 processors that have AVX2).
    Avx2,
}

/// The environment variable that forces the portable build (`GRANCLUST_LOOP=portable`), for
/// A/B measurements of the two builds on one machine.
pub const LOOP_ENV: &str = "GRANCLUST_LOOP";

impl LoopIsa {
    /// The fastest build this processor runs, unless `GRANCLUST_LOOP=portable` asks for the
    /// portable one.
    pub fn detected() -> LoopIsa {
        if std::env::var_os(LOOP_ENV).is_some_and(|v| v == "portable") {
            return LoopIsa::Portable;
        }
        if LoopIsa::Avx2.available() { LoopIsa::Avx2 } else { LoopIsa::Portable }
    }

    /// Whether this processor can run the build.
    pub fn available(self) -> bool {
        match self {
            LoopIsa::Portable => true,
            #[cfg(target_arch = "x86_64")]
            LoopIsa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            LoopIsa::Avx2 => false,
        }
    }

    /// Its name in reports ("portable", "avx2").
    pub fn name(self) -> &'static str {
        match self {
            LoopIsa::Portable => "portable",
            LoopIsa::Avx2 => "avx2",
        }
    }
}

impl<Q: EventQueue> Engine<Q> {
    /// The build of the event loop this engine runs.
    pub fn loop_isa(&self) -> LoopIsa {
        self.isa
    }

    /// Runs the event loop in build `isa` from now on (the trajectory is the same in either);
    /// refused, with the engine unchanged, where the processor lacks it.
    pub fn set_loop_isa(&mut self, isa: LoopIsa) -> Result<(), EngineError> {
        if !isa.available() {
            return Err(EngineError::Invariant {
                time: self.now,
                what: format!("this processor cannot run the {} build of the event loop", isa.name()),
            });
        }
        self.isa = isa;
        Ok(())
    }

    /// Executes the earliest event and says what it was. Returns None when nothing will ever
    /// happen.
    pub fn step(&mut self) -> Result<Option<Executed>, EngineError> {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is Avx2 only where `LoopIsa::available` detected AVX2.
            LoopIsa::Avx2 => unsafe { self.step_avx2() },
            _ => self.step_body(),
        }
    }

    /// Runs all events up to and including time `t`, then sets the clock to `t`.
    pub fn advance_to(&mut self, t: f64) -> Result<(), EngineError> {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `step`.
            LoopIsa::Avx2 => unsafe { self.advance_to_avx2(t) },
            _ => self.advance_to_body(t),
        }
    }

    /// Runs until `k` more pair collisions have happened (or nothing more can happen).
    pub fn advance_collisions(&mut self, k: u64) -> Result<(), EngineError> {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `step`.
            LoopIsa::Avx2 => unsafe { self.advance_collisions_avx2(k) },
            _ => self.advance_collisions_body(k),
        }
    }

    /// A list rebuild, out of line, in the loop's build.
    #[inline(never)]
    pub(super) fn rebuild(&mut self, i: usize) -> Result<(), EngineError> {
        match self.isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `step`.
            LoopIsa::Avx2 => unsafe { self.rebuild_avx2(i) },
            _ => self.rebuild_body(i),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn rebuild_avx2(&mut self, i: usize) -> Result<(), EngineError> {
        self.rebuild_body(i)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&mut self) -> Result<Option<Executed>, EngineError> {
        self.step_body()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_to_avx2(&mut self, t: f64) -> Result<(), EngineError> {
        self.advance_to_body(t)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn advance_collisions_avx2(&mut self, k: u64) -> Result<(), EngineError> {
        self.advance_collisions_body(k)
    }
}

#[cfg(test)]
mod tests {
    use super::LoopIsa;
    use crate::placement::lattice;
    use crate::wall::WallRule;
    use crate::{Container, Engine, EngineConfig, RunRng, maxwellian_velocities};

    /// One engine per build from the same start, run `collisions` pair collisions; their
    /// states, clocks and event counts must agree bit for bit.
    fn same_in_both_builds(cfg: &EngineConfig, n: usize, collisions: u64) {
        let mut rng = RunRng::from_seed(7);
        let x = lattice(&cfg.container, n, cfg.diameter, &mut rng).expect("placed");
        let v = maxwellian_velocities(n, 1.0, matches!(cfg.container, Container::Periodic { .. }), &mut rng);
        let run = |isa: LoopIsa| {
            let mut e: Engine = Engine::new(cfg, &x, &v, RunRng::from_seed(11)).expect("built");
            e.set_loop_isa(isa).expect("available");
            e.advance_collisions(collisions).expect("ran");
            let t = e.now() + 0.5;
            e.advance_to(t).expect("ran");
            for _ in 0..1000 {
                e.step().expect("stepped");
            }
            let (x, v) = e.state();
            let bits = |a: &[[f64; 2]]| a.iter().flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>();
            (bits(&x), bits(&v), e.now().to_bits(), e.counts(), e.energy_dissipated().to_bits())
        };
        assert_eq!(run(LoopIsa::Portable), run(LoopIsa::Avx2));
    }

    #[test]
    fn both_builds_give_the_same_trajectory() {
        if !LoopIsa::Avx2.available() {
            // Nothing to compare on this processor; the engine must refuse the build.
            let cfg = EngineConfig::new(Container::Periodic { side: 20.0 }, 1.0, None);
            let mut e: Engine = Engine::new(&cfg, &[[1.0, 1.0]], &[[1.0, 0.0]], RunRng::from_seed(1)).expect("built");
            assert!(e.set_loop_isa(LoopIsa::Avx2).is_err());
            assert_eq!(e.loop_isa(), LoopIsa::Portable);
            return;
        }
        // Dense periodic box on neighbour lists, elastic.
        let mut lists = EngineConfig::new(Container::Periodic { side: 40.0 }, 1.0, None);
        lists.neighbour_shell = Some(0.25);
        same_in_both_builds(&lists, 1400, 200_000);
        // Cells, inelastic with the TC model, in a circle with a thermal wall (random draws,
        // square roots of the wall geometry).
        let mut wall =
            EngineConfig::new(Container::Circle { radius: 25.0 }, 0.888, Some(WallRule::Thermal { t_over_m: 1.0 }));
        wall.tc = Some(1e-3);
        same_in_both_builds(&wall, 900, 200_000);
    }
}
