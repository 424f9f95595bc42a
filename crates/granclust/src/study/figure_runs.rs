//! Which runs each N of a sweep's figures draws: the engine per N (one engine, or `auto`: the
//! native engine where it ran, LAMMPS elsewhere), the kind of run (plain native, native with
//! the TC model at its t_c, LAMMPS), how long each run's production was, and which sweep an N
//! is drawn from when several sweeps are drawn together.

use crate::error::Result;
use crate::sweep::{self, EngineKind, SweepPlan};
use std::path::{Path, PathBuf};

/// The kind of run a point of a figure comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunKind {
    /// The event-driven engine with hard, instantaneous collisions.
    Native,
    /// The event-driven engine with the TC model at this t_c.
    NativeTc(f64),
    /// LAMMPS (soft Hookean disks).
    Lammps,
}

impl RunKind {
    /// The value of the CSVs' `engine` column: `native`, `native_tc` or `lammps`.
    pub fn key(&self) -> &'static str {
        match self {
            RunKind::Native => "native",
            RunKind::NativeTc(_) => "native_tc",
            RunKind::Lammps => "lammps",
        }
    }

    /// The legend's name: "native", "native, t_c = 1e-4", "LAMMPS".
    pub fn label(&self) -> String {
        match self {
            RunKind::Native => "native".into(),
            RunKind::NativeTc(tc) => format!("native, t_c = {tc:e}"),
            RunKind::Lammps => "LAMMPS".into(),
        }
    }

    /// The TC model's t_c, if any.
    pub fn tc(&self) -> Option<f64> {
        match self {
            RunKind::NativeTc(tc) => Some(*tc),
            _ => None,
        }
    }
}

/// The runs drawn at one N: all completed runs of one kind.
#[derive(Debug, Clone)]
pub struct NRuns {
    /// Disks.
    pub n: usize,
    /// Their kind.
    pub kind: RunKind,
    /// Their directories.
    pub dirs: Vec<PathBuf>,
    /// Their rows of `sweep.csv`.
    pub rows: Vec<sweep::Row>,
    /// Production (sampled simulated time) of each run, from its scene.
    pub production: f64,
    /// Completed runs of other kinds at this N, not drawn (said in `figures.md`).
    pub left_out: usize,
}

/// "1e5", "300", "1.145e5": a simulated time as short as it reads exactly enough.
pub fn time_text(t: f64) -> String {
    if t >= 1e4 {
        let s = format!("{t:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        let m = m.trim_end_matches('0').trim_end_matches('.');
        format!("{m}e{e}")
    } else {
        format!("{}", (t * 10.0).round() / 10.0)
    }
}

/// The completed runs the figures draw, one kind per N, in order of N. `engine`: that engine
/// only; `None` (auto): the native engine's runs where there are any, LAMMPS's elsewhere.
/// Where one engine has runs of several kinds at an N (plain and TC), the most numerous kind
/// is drawn (plain before TC on a tie) and the rest counted in `left_out`.
pub fn select(dir: &Path, plan: &SweepPlan, rows: &[sweep::Row], engine: Option<EngineKind>) -> Result<Vec<NRuns>> {
    let mut ns: Vec<usize> = rows.iter().filter(|r| r.status == "completed").map(|r| r.n).collect();
    ns.sort_unstable();
    ns.dedup();
    let mut out = vec![];
    for n in ns {
        let done: Vec<&sweep::Row> = rows.iter().filter(|r| r.n == n && r.status == "completed").collect();
        let pick = match engine {
            Some(e) => e,
            None if done.iter().any(|r| r.engine == EngineKind::Native) => EngineKind::Native,
            None => EngineKind::Lammps,
        };
        let mut kinds: Vec<(RunKind, f64, Vec<&sweep::Row>)> = vec![];
        for r in done.iter().copied().filter(|r| r.engine == pick) {
            let job = plan.jobs.iter().find(|j| j.dir == r.dir).ok_or_else(|| {
                crate::damaged!("{}: sweep.csv names run {} that sweep.json does not hold", dir.display(), r.dir)
            })?;
            let scene = sweep::exec::job_scene(plan, job)?;
            let kind = match (r.engine, scene.collisions.tc) {
                (EngineKind::Lammps, _) => RunKind::Lammps,
                (EngineKind::Native, Some(tc)) if tc > 0.0 => RunKind::NativeTc(tc),
                (EngineKind::Native, _) => RunKind::Native,
            };
            match kinds.iter_mut().find(|k| k.0 == kind) {
                Some(k) => k.2.push(r),
                None => kinds.push((kind, scene.run.production, vec![r])),
            }
        }
        // Most runs first; on a tie the plain engine, then the smallest t_c.
        kinds.sort_by(|a, b| {
            b.2.len().cmp(&a.2.len()).then(a.0.tc().unwrap_or(0.0).total_cmp(&b.0.tc().unwrap_or(0.0)))
        });
        let Some((kind, production, chosen)) = kinds.first() else { continue };
        out.push(NRuns {
            n,
            kind: *kind,
            dirs: chosen.iter().map(|r| dir.join(&r.dir)).collect(),
            rows: chosen.iter().map(|r| (*r).clone()).collect(),
            production: *production,
            left_out: done.len() - chosen.len(),
        });
    }
    Ok(out)
}

/// The runs of several sweeps merged into one set, one sweep's runs per N: each sweep's own
/// choice ([`select`]) competes with the others' at the same N. `auto` (`engine` is `None`):
/// native runs beat LAMMPS runs, as within a sweep; then the most runs, then the longest
/// production, then the sweep named first. The runs not drawn at an N are counted in
/// `left_out`. With one sweep this is that sweep's choice unchanged.
pub fn merge(sweeps: Vec<Vec<NRuns>>, engine: Option<EngineKind>) -> Vec<NRuns> {
    let mut all: Vec<NRuns> = sweeps.into_iter().flatten().collect();
    // Stable: on a full tie the sweep named first stays first.
    all.sort_by(|a, b| {
        let native = |r: &NRuns| engine.is_none() && r.kind != RunKind::Lammps;
        a.n.cmp(&b.n)
            .then(native(b).cmp(&native(a)))
            .then(b.dirs.len().cmp(&a.dirs.len()))
            .then(b.production.total_cmp(&a.production))
    });
    let mut out: Vec<NRuns> = vec![];
    for r in all {
        match out.last_mut() {
            Some(kept) if kept.n == r.n => kept.left_out += r.dirs.len() + r.left_out,
            _ => out.push(r),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_name_themselves_and_times_read_short() {
        assert_eq!(
            (RunKind::NativeTc(1e-4).key(), RunKind::NativeTc(1e-4).label()),
            ("native_tc", "native, t_c = 1e-4".into())
        );
        assert_eq!((RunKind::Lammps.key(), RunKind::Native.tc()), ("lammps", None));
        assert_eq!(time_text(100_000.0), "1e5");
        assert_eq!(time_text(114_500.0), "1.145e5");
        assert_eq!(time_text(300.0), "300");
        assert_eq!(time_text(12.25), "12.3");
    }

    /// A completed row of a job.
    fn row(j: &sweep::Job) -> sweep::Row {
        sweep::Row {
            engine: j.engine,
            n: j.n,
            seed: j.seed,
            status: "completed".into(),
            dir: j.dir.clone(),
            ..Default::default()
        }
    }

    #[test]
    fn each_n_draws_one_kind_and_auto_prefers_the_native_engine() {
        use crate::sweep::Job;
        let mut plan = SweepPlan::new(crate::scene::DEFAULT_SCENE.into(), "(default)".into(), vec![], &[], &[], &[1]);
        // N = 100: plain native ×1, TC ×2, LAMMPS ×1; N = 200: LAMMPS only; N = 300: one plain,
        // one TC (a tie: the plain engine); N = 400: planned, not completed.
        plan.jobs = vec![
            Job::new(EngineKind::Native, 100, 1),
            Job::with_tc(100, 1, 1e-4),
            Job::with_tc(100, 2, 1e-4),
            Job::new(EngineKind::Lammps, 100, 1),
            Job::new(EngineKind::Lammps, 200, 1),
            Job::new(EngineKind::Native, 300, 1),
            Job::with_tc(300, 1, 1e-5),
            Job::new(EngineKind::Native, 400, 1),
        ];
        plan.jobs[5].set.push("run.production=300".into());
        let mut rows: Vec<sweep::Row> = plan.jobs.iter().map(row).collect();
        rows[7].status = "unfinished".into();
        let d = Path::new("/s");
        let auto = select(d, &plan, &rows, None).unwrap();
        let got: Vec<(usize, RunKind, usize, f64, usize)> =
            auto.iter().map(|r| (r.n, r.kind, r.dirs.len(), r.production, r.left_out)).collect();
        assert_eq!(
            got,
            vec![
                (100, RunKind::NativeTc(1e-4), 2, 1e5, 2),
                (200, RunKind::Lammps, 1, 1e5, 0),
                (300, RunKind::Native, 1, 300.0, 1),
            ]
        );
        assert_eq!(auto[0].dirs, vec![d.join("runs/native-tc-n100-s1"), d.join("runs/native-tc-n100-s2")]);
        // One engine: only its runs, and only the N where it ran.
        let lammps = select(d, &plan, &rows, Some(EngineKind::Lammps)).unwrap();
        assert_eq!(
            lammps.iter().map(|r| (r.n, r.kind)).collect::<Vec<_>>(),
            vec![(100, RunKind::Lammps), (200, RunKind::Lammps)]
        );
        // A row that sweep.json does not hold is an error that names it.
        rows.push(sweep::Row { dir: "runs/elsewhere".into(), ..row(&plan.jobs[0]) });
        let e = select(d, &plan, &rows, None).unwrap_err().to_string();
        assert!(e.contains("runs/elsewhere") && e.contains("sweep.json"), "{e}");
    }

    fn nruns(n: usize, kind: RunKind, runs: usize, production: f64, sweep: &str) -> NRuns {
        NRuns {
            n,
            kind,
            dirs: (1..=runs).map(|s| Path::new(sweep).join(format!("runs/n{n}-s{s}"))).collect(),
            rows: vec![],
            production,
            left_out: 0,
        }
    }

    #[test]
    fn merged_sweeps_draw_one_sweep_per_n() {
        // Sweep a: N = 100 native ×1 (1e5), N = 200 LAMMPS ×2, N = 300 TC ×1 (500).
        // Sweep b: N = 100 native ×1 (300), N = 200 native ×1, N = 300 TC ×2 (500), N = 400 TC ×1.
        let a = vec![
            nruns(100, RunKind::Native, 1, 1e5, "/a"),
            nruns(200, RunKind::Lammps, 2, 1e5, "/a"),
            NRuns { left_out: 1, ..nruns(300, RunKind::NativeTc(1e-4), 1, 500.0, "/a") },
        ];
        let b = vec![
            nruns(100, RunKind::Native, 1, 300.0, "/b"),
            nruns(200, RunKind::Native, 1, 1e5, "/b"),
            nruns(300, RunKind::NativeTc(1e-4), 2, 500.0, "/b"),
            nruns(400, RunKind::NativeTc(1e-4), 1, 300.0, "/b"),
        ];
        let got = |m: &[NRuns]| -> Vec<(usize, String, usize, usize)> {
            m.iter().map(|r| (r.n, r.dirs[0].to_string_lossy()[..2].to_string(), r.dirs.len(), r.left_out)).collect()
        };
        let auto = merge(vec![a.clone(), b.clone()], None);
        assert_eq!(
            got(&auto),
            vec![
                (100, "/a".into(), 1, 1), // the longer production
                (200, "/b".into(), 1, 2), // native before LAMMPS, though fewer runs
                (300, "/b".into(), 2, 2), // more runs; a's own left-out run counted
                (400, "/b".into(), 1, 0),
            ]
        );
        // One engine chosen: the most runs win at N = 200.
        assert_eq!(got(&merge(vec![a.clone(), b.clone()], Some(EngineKind::Lammps)))[1], (200, "/a".into(), 2, 1));
        // One sweep: unchanged.
        let one = merge(vec![a.clone()], None);
        assert_eq!(got(&one), got(&a));
        // A full tie: the sweep named first.
        let b2 = vec![nruns(100, RunKind::Native, 1, 1e5, "/b")];
        assert_eq!(got(&merge(vec![b2, a], None))[0], (100, "/b".into(), 1, 1));
    }
}
