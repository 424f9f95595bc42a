//! Which cross-check inputs go together: a pure function from what was asked (seeds, finished
//! runs of each engine, a scene or overrides, the engine choice) to how each side is obtained,
//! refusing a combination that has no meaning in one line that names the options. The command
//! line and the Python module hand their arguments to it unchanged.

use crate::error::{Result, opt};

/// What a cross-check was asked to compare, before anything is read or run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Request {
    /// Seeds per engine (`seeds`).
    pub seeds: usize,
    /// Finished native runs given (`native`).
    pub native_runs: usize,
    /// Finished LAMMPS runs given (`lammps`).
    pub lammps_runs: usize,
    /// Whether a scene file or `set` overrides were given.
    pub scene_given: bool,
    /// Whether the native engine is chosen by the planner (`engine = auto`).
    pub engine_auto: bool,
}

/// Where the native side comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NativeSide {
    /// Finished native runs: one judged by its own bars, or K ≥ 4 by their spread.
    Finished {
        /// Runs.
        runs: usize,
    },
    /// The native engine runs the given (or default) scene at this many seeds.
    RunScene {
        /// Seeds.
        seeds: usize,
    },
    /// The same-start ensemble: the native engine runs the one finished LAMMPS run's own scene
    /// (its start, warm-up, production and intervals) at this many seeds, and each native
    /// number carries the spread of one run about their mean.
    RunLammpsScene {
        /// Seeds.
        seeds: usize,
    },
}

/// Where the LAMMPS side comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LammpsSide {
    /// Finished LAMMPS runs: one judged by its own bars (or alone against a same-start
    /// ensemble), or K ≥ 4 by their spread.
    Finished {
        /// Runs.
        runs: usize,
    },
    /// LAMMPS runs the native side's system at this many seeds (when `lmp` is found).
    Run {
        /// Seeds.
        seeds: usize,
    },
}

/// How each side of a cross-check is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunPlan {
    /// The native side.
    pub native: NativeSide,
    /// The LAMMPS side.
    pub lammps: LammpsSide,
}

impl RunPlan {
    /// Whether this is the same-start comparison (one LAMMPS run against a native ensemble).
    pub fn same_start(&self) -> bool {
        matches!(self.native, NativeSide::RunLammpsScene { .. })
    }
}

/// Finished runs of one engine: one (its own bars) or 4 to 1000 (their spread).
fn runs_allowed(flag: &str, k: usize) -> Result<()> {
    if k > 1000 || (2..4).contains(&k) {
        crate::fail!(
            "{} given {k} runs: allowed: 1 (its own error bars) or 4 to 1000 runs of one scene at distinct seeds (the spread over them)",
            opt(flag)
        );
    }
    Ok(())
}

/// Decides how each side is obtained, or refuses the combination (see the module docs).
pub fn plan(r: &Request) -> Result<RunPlan> {
    let (native, lammps, seeds) = (opt("native"), opt("lammps"), opt("seeds"));
    if r.native_runs > 0 && r.scene_given {
        crate::fail!("{native}: the finished run's own scene is compared; drop the scene and {}", opt("set"));
    }
    if r.lammps_runs > 0 && r.seeds != 1 && r.scene_given {
        crate::fail!(
            "{lammps} with {seeds} {}: the native runs take the LAMMPS run's own scene; drop the scene and {}",
            r.seeds,
            opt("set")
        );
    }
    if r.engine_auto && r.native_runs > 0 {
        crate::fail!("{} auto with {native}: the finished run is the native side", opt("engine"));
    }
    runs_allowed("native", r.native_runs)?;
    runs_allowed("lammps", r.lammps_runs)?;
    if r.lammps_runs > 1 && r.seeds != 1 {
        crate::fail!(
            "{seeds} = {} with {} {lammps} runs: the finished LAMMPS runs are the ensemble; the same-start comparison takes one ({seeds} 1 here)",
            r.seeds,
            r.lammps_runs
        );
    }
    if r.native_runs > 0 && r.seeds != 1 {
        crate::fail!(
            "{seeds} = {} with {native}: the finished native runs are the native side ({seeds} 1; give 4 or more for the spread over them)",
            r.seeds
        );
    }
    if r.engine_auto && r.lammps_runs == 1 && r.seeds != 1 {
        crate::fail!(
            "{} auto with {lammps} and {seeds} {}: the same-start runs take the LAMMPS run's own scene, which says whether it ran with the TC model",
            opt("engine"),
            r.seeds
        );
    }
    if r.seeds == 0 || r.seeds == 2 || r.seeds == 3 || r.seeds > 1000 {
        crate::fail!(
            "{seeds} = {}: allowed: 1 (each run's own error bars) or 4 to 1000 (the spread over seeds)",
            r.seeds
        );
    }
    let native = match (r.native_runs, r.lammps_runs, r.seeds) {
        (k, _, _) if k > 0 => NativeSide::Finished { runs: k },
        (0, 1, k) if k > 1 => NativeSide::RunLammpsScene { seeds: k },
        (_, _, k) => NativeSide::RunScene { seeds: k },
    };
    let lammps = if r.lammps_runs > 0 {
        LammpsSide::Finished { runs: r.lammps_runs }
    } else {
        LammpsSide::Run { seeds: if r.native_runs > 0 { 1 } else { r.seeds } }
    };
    Ok(RunPlan { native, lammps })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(seeds: usize, native_runs: usize, lammps_runs: usize) -> Request {
        Request { seeds, native_runs, lammps_runs, scene_given: false, engine_auto: false }
    }

    fn refused(r: Request) -> String {
        plan(&r).unwrap_err().to_string()
    }

    #[test]
    fn every_meaningful_combination_has_its_sides() {
        use LammpsSide as L;
        use NativeSide as N;
        let p = |r| plan(&r).unwrap();
        // Both engines run the scene, at one seed or K.
        assert_eq!(p(req(1, 0, 0)), RunPlan { native: N::RunScene { seeds: 1 }, lammps: L::Run { seeds: 1 } });
        assert_eq!(p(req(8, 0, 0)), RunPlan { native: N::RunScene { seeds: 8 }, lammps: L::Run { seeds: 8 } });
        // A finished native run (or 4+) against LAMMPS run on its scene once.
        assert_eq!(p(req(1, 1, 0)), RunPlan { native: N::Finished { runs: 1 }, lammps: L::Run { seeds: 1 } });
        assert_eq!(p(req(1, 4, 0)), RunPlan { native: N::Finished { runs: 4 }, lammps: L::Run { seeds: 1 } });
        // Finished LAMMPS runs against the native engine on the scene given.
        assert_eq!(p(req(1, 0, 1)), RunPlan { native: N::RunScene { seeds: 1 }, lammps: L::Finished { runs: 1 } });
        assert_eq!(p(req(1, 0, 5)), RunPlan { native: N::RunScene { seeds: 1 }, lammps: L::Finished { runs: 5 } });
        // One LAMMPS run and K seeds: the same-start ensemble.
        let same = p(req(6, 0, 1));
        assert_eq!(same, RunPlan { native: N::RunLammpsScene { seeds: 6 }, lammps: L::Finished { runs: 1 } });
        assert!(same.same_start());
        // Both finished.
        assert_eq!(p(req(1, 4, 4)), RunPlan { native: N::Finished { runs: 4 }, lammps: L::Finished { runs: 4 } });
    }

    #[test]
    fn combinations_without_meaning_are_refused_naming_the_options() {
        assert!(refused(req(2, 0, 0)).starts_with("--seeds = 2: allowed: 1"));
        assert!(refused(req(1001, 0, 0)).starts_with("--seeds = 1001: allowed: 1"));
        assert!(refused(req(1, 3, 0)).starts_with("--native given 3 runs: allowed: 1"));
        assert!(refused(req(1, 0, 2)).starts_with("--lammps given 2 runs: allowed: 1"));
        assert!(refused(req(4, 1, 0)).starts_with("--seeds = 4 with --native"));
        assert!(refused(req(4, 0, 4)).starts_with("--seeds = 4 with 4 --lammps runs"));
        let scene = Request { scene_given: true, ..req(1, 1, 0) };
        assert!(refused(scene).starts_with("--native: the finished run's own scene is compared"));
        let scene = Request { scene_given: true, ..req(4, 0, 1) };
        assert!(refused(scene).starts_with("--lammps with --seeds 4: the native runs take the LAMMPS run's own scene"));
        // A scene with finished LAMMPS runs at one seed is the native side's scene: allowed.
        assert!(plan(&Request { scene_given: true, ..req(1, 0, 1) }).is_ok());
        let auto = Request { engine_auto: true, ..req(1, 1, 0) };
        assert!(refused(auto).starts_with("--engine auto with --native"));
        let auto = Request { engine_auto: true, ..req(4, 0, 1) };
        assert!(refused(auto).starts_with("--engine auto with --lammps and --seeds 4"));
    }
}
