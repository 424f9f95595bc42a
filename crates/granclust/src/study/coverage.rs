//! Error bars proven by their coverage: K independent seeds of one scene, and for every
//! reported estimate the seed-to-seed spread against the mean reported error (1 when the
//! error bars are honest), the distribution of z = (x_i − x̄)/e_i against N(0, 1), and how often
//! the runs flagged the estimate unreliable; `coverage.md`, `coverage.csv`.
//!
//! The coverage c = s/ē (s the sample standard deviation over seeds, ē the mean reported error)
//! has its own sampling error: for Gaussian estimates s/σ fluctuates by about 1/√(2(K−1)), so
//! with K seeds a c outside [1 − 2.5/√(2(K−1)), 1 + 2.5/√(2(K−1))] is evidence of a dishonest
//! bar (at K = 24: [0.63, 1.37]); the target band 0.8–1.25 needs K ≳ 50 to be resolved.

use crate::error::{Result, ResultExt};
use crate::io::{atomic, table};
use crate::observe::analysis::Analysis;
use crate::observe::stats::mean;
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, analyze_and_record, run_scene};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::path::PathBuf;

/// The band a coverage must fall in for an estimate's error bar to count as honest.
pub const COVERAGE_BAND: (f64, f64) = (0.8, 1.25);

/// What a coverage study needs.
pub struct CoverageOptions {
    /// The scene (its seed is the first of the K).
    pub scene: Scene,
    /// Independent seeds K (≥ 4).
    pub seeds: usize,
    /// Output directory (`runs/seed-S/`, `coverage.md`, `coverage.csv`).
    pub out: PathBuf,
    /// Runs at once.
    pub jobs: usize,
    /// Replace an earlier study in `out` (its finished runs of the same scene are reused).
    pub force: bool,
    /// Progress lines on stderr.
    pub progress: bool,
    /// How the job is priced before it starts (the command line's is a limit of
    /// [`crate::cost::DEFAULT_MAX_HOURS`]).
    pub pricing: crate::cost::Pricing,
}

/// One row of `coverage.csv`: one estimate over the K seeds.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CoverageRow {
    /// The estimate (a key of `analysis.estimates`, or `profile_box_K` / `profile_com_K`).
    pub quantity: String,
    /// Seeds with a finite value and error.
    pub seeds: usize,
    /// Mean over seeds.
    pub mean: f64,
    /// Sample standard deviation over seeds.
    pub spread: f64,
    /// Mean of the reported errors.
    pub mean_error: f64,
    /// spread / mean_error: 1 for honest error bars.
    pub coverage: f64,
    /// The coverage's own sampling error, coverage / √(2(K − 1)).
    pub coverage_uncertainty: f64,
    /// √⟨z²⟩ of z = (x_i − x̄)/e_i, times √(K/(K − 1)): 1 for honest bars.
    pub z_rms: f64,
    /// Kolmogorov–Smirnov p-value of those z (rescaled) against N(0, 1).
    pub z_ks_p: f64,
    /// Fraction of seeds whose run flagged the estimate reliable.
    pub reliable_fraction: f64,
    /// `covers` (coverage in the band), `flagged` (outside it, but most runs say unreliable),
    /// `consistent` (outside it by less than twice its own sampling error: K is too small to
    /// tell), or `fails` (outside it by more, while the runs call it reliable).
    pub verdict: String,
}

/// (value, error, reliable) of every quantity of one run's analysis.
fn quantities(an: &Analysis) -> Vec<(String, f64, f64, bool)> {
    let mut q: Vec<(String, f64, f64, bool)> =
        an.estimates.iter().map(|(k, r)| (k.clone(), r.value, r.error, r.reliable)).collect();
    for (k, b) in an.profile.iter().enumerate() {
        let (x, c) = (&b.density_box, &b.density_com);
        q.push((format!("profile_box_{k:02}"), x.value, x.error, x.reliable));
        q.push((format!("profile_com_{k:02}"), c.value, c.error, c.reliable));
    }
    q
}

/// Coverage of one quantity from its (value, error, reliable) over seeds.
pub fn coverage_row(quantity: &str, v: &[(f64, f64, bool)]) -> CoverageRow {
    let ok: Vec<&(f64, f64, bool)> = v.iter().filter(|(x, e, _)| x.is_finite() && e.is_finite() && *e > 0.0).collect();
    let k = ok.len();
    let xs: Vec<f64> = ok.iter().map(|p| p.0).collect();
    let es: Vec<f64> = ok.iter().map(|p| p.1).collect();
    let m = mean(&xs);
    let spread =
        if k > 1 { (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (k - 1) as f64).sqrt() } else { f64::NAN };
    let me = mean(&es);
    let coverage = spread / me;
    let scale = if k > 1 { (k as f64 / (k - 1) as f64).sqrt() } else { f64::NAN };
    let z: Vec<f64> = ok.iter().map(|p| (p.0 - m) / p.1 * scale).collect();
    let z_rms = (z.iter().map(|v| v * v).sum::<f64>() / k.max(1) as f64).sqrt();
    let z_ks_p = if k >= 4 { ks_p(&z) } else { f64::NAN };
    let reliable_fraction = v.iter().filter(|p| p.2).count() as f64 / v.len().max(1) as f64;
    let inside = coverage >= COVERAGE_BAND.0 && coverage <= COVERAGE_BAND.1;
    let uncertainty = coverage / (2.0 * (k as f64 - 1.0)).sqrt();
    let near = coverage + 2.0 * uncertainty >= COVERAGE_BAND.0 && coverage - 2.0 * uncertainty <= COVERAGE_BAND.1;
    let verdict = if inside {
        "covers"
    } else if reliable_fraction < 0.5 {
        "flagged"
    } else if near {
        "consistent"
    } else {
        "fails"
    };
    CoverageRow {
        quantity: quantity.to_string(),
        seeds: k,
        mean: m,
        spread,
        mean_error: me,
        coverage,
        coverage_uncertainty: uncertainty,
        z_rms,
        z_ks_p,
        reliable_fraction,
        verdict: verdict.into(),
    }
}

/// KS p-value of z against N(0, 1) (asymptotic Kolmogorov distribution with Stephens'
/// correction, as for the centre of mass).
fn ks_p(z: &[f64]) -> f64 {
    use crate::observe::com::{ks_pvalue, ks_statistic_against, normal_cdf};
    ks_pvalue(ks_statistic_against(z, normal_cdf), z.len() as f64)
}

/// Coverage of every quantity over a set of analyses of independent seeds.
pub fn coverage_rows(analyses: &[Analysis]) -> Vec<CoverageRow> {
    let mut names: Vec<String> = vec![];
    let mut values: Vec<Vec<(f64, f64, bool)>> = vec![];
    for an in analyses {
        for (name, v, e, r) in quantities(an) {
            match names.iter().position(|n| *n == name) {
                Some(i) => values[i].push((v, e, r)),
                None => {
                    names.push(name);
                    values.push(vec![(v, e, r)]);
                }
            }
        }
    }
    names.iter().zip(&values).map(|(n, v)| coverage_row(n, v)).collect()
}

/// Runs the K seeds and writes the coverage of every estimate; returns the rows.
pub fn coverage(a: &CoverageOptions) -> Result<Vec<CoverageRow>> {
    if !(4..=10_000).contains(&a.seeds) {
        crate::fail!(
            "{} = {}: allowed: 4 to 10000 (the spread needs several seeds)",
            crate::error::opt("seeds"),
            a.seeds
        );
    }
    if a.out.join("coverage.md").exists() && !a.force {
        crate::fail!(
            "{} already holds a coverage study (coverage.md); choose another {} or pass {}",
            a.out.display(),
            crate::error::opt("out"),
            crate::error::switch("force")
        );
    }
    if !matches!(a.scene.container, crate::scene::Container::Circle { .. }) || !a.scene.run.snapshots {
        crate::fail!("the coverage study analyses radial profiles: it needs a circle with run.snapshots = true");
    }
    let _lock = crate::io::lock::DirLock::acquire(&a.out, "coverage", a.force)?;
    let each = crate::plan::predict_native_seconds(&a.scene);
    crate::cost::Price {
        job: "coverage".into(),
        what: format!(
            "{} seeds of N = {}, {} time units, on {} workers",
            a.seeds,
            a.scene.particles.n,
            a.scene.run.warmup + a.scene.run.production,
            a.jobs
        ),
        seconds: crate::cost::on_workers(&vec![each; a.seeds], a.jobs),
        cheaper: "fewer seeds (24 resolve a coverage outside 0.63–1.37, docs/validation/coverage.md), a shorter run.production, or the seeds as a Slurm sweep (`granclust sweep --seeds K --executor slurm`) analysed here afterwards".into(),
    }
    .apply(a.pricing)?;
    std::fs::create_dir_all(a.out.join("runs")).with_context(|| format!("cannot create {}", a.out.display()))?;
    let seeds: Vec<u64> = (0..a.seeds as u64).map(|k| a.scene.run.seed + k).collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let pb = if a.progress {
        crate::progress::Progress::new("granclust coverage", "runs", a.seeds as f64).with_heartbeat()
    } else {
        crate::progress::Progress::hidden()
    };
    let results = crate::pool::pool(a.jobs, seeds, |seed| -> Result<Analysis> {
        let mut s = a.scene.clone();
        s.run.seed = seed;
        let dir = a.out.join("runs").join(format!("seed-{seed}"));
        // A finished run of the same scene and seed (an earlier study in `out`) is reused and
        // only analysed again; delete `runs/` to simulate afresh.
        let reusable = crate::record::Summary::read(&dir)
            .is_ok_and(|old| old.status == crate::record::Status::Completed && old.scene == s);
        if !reusable {
            run_scene(
                &s,
                &RunOptions::quiet(dir.clone(), None, None)
                    .with_predicted_seconds(crate::plan::predict_native_seconds(&s)),
            )?;
        }
        let an = analyze_and_record(&dir, DEFAULT_PROFILE_BINS).with_context(|| format!("seed {seed}"))?;
        let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        pb.set(k as f64, String::new);
        Ok(an)
    });
    pb.finish();
    let analyses: Vec<Analysis> = results.into_iter().collect::<Result<_>>()?;
    let rows = coverage_rows(&analyses);
    table::write(&a.out.join("coverage.csv"), &rows)?;
    atomic::write(&a.out.join("coverage.md"), markdown(&a.scene, a.seeds, &analyses, &rows).as_bytes())?;
    crate::record::readme::write_dir_readme(&a.out, crate::record::readme::DirKind::Coverage)?;
    Ok(rows)
}

fn markdown(scene: &Scene, k: usize, analyses: &[Analysis], rows: &[CoverageRow]) -> String {
    let tau: Vec<f64> = analyses.iter().map(|a| a.com.relaxation_time).filter(|t| t.is_finite()).collect();
    let t_prod = scene.run.production;
    let mut m = format!(
        "# Coverage of the error bars\n\nScene: N = {}, R = {}, ε = {}, warm-up {}, production {} time units; K = {k} seeds \
         ({} to {}). Mean h/k = {:.1}, so T/(h/k) ≈ {:.0}.\n\n\
         Coverage = spread over seeds / mean reported error (1 when the bars are honest; its own sampling error at \
         K = {k} is about ±{:.0} %, so only coverages beyond about ±{:.0} % are evidence of a dishonest bar). \
         z_rms = √⟨z²⟩ of z = (x_i − x̄)/e_i (1 for honest bars). Reliable: the fraction of runs that call the bar \
         reliable at this length. Verdict: covers (coverage in 0.8–1.25), flagged (outside, but the runs call it \
         unreliable), consistent (outside by less than twice the coverage's own sampling error: K too small \
         to tell), fails (outside by more while called reliable).\n\n\
         | estimate | mean | spread | mean error | coverage | z_rms | KS p(z) | reliable | verdict |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        scene.particles.n,
        match scene.container {
            crate::scene::Container::Circle { radius } => radius,
            crate::scene::Container::Periodic { side } => side,
        },
        scene.collisions.restitution,
        scene.run.warmup,
        t_prod,
        scene.run.seed,
        scene.run.seed + k as u64 - 1,
        mean(&tau),
        t_prod / mean(&tau),
        100.0 / (2.0 * (k as f64 - 1.0)).sqrt(),
        250.0 / (2.0 * (k as f64 - 1.0)).sqrt(),
    );
    for r in rows.iter().filter(|r| !r.quantity.starts_with("profile_")) {
        let _ = writeln!(
            m,
            "| {} | {:.5} | {:.5} | {:.5} | {:.2} ± {:.2} | {:.2} | {:.2} | {:.0} % | {} |",
            r.quantity,
            r.mean,
            r.spread,
            r.mean_error,
            r.coverage,
            r.coverage_uncertainty,
            r.z_rms,
            r.z_ks_p,
            100.0 * r.reliable_fraction,
            if r.verdict == "fails" { "**fails**".to_string() } else { r.verdict.clone() }
        );
    }
    for frame in ["box", "com"] {
        let bins: Vec<&CoverageRow> =
            rows.iter().filter(|r| r.quantity.starts_with(&format!("profile_{frame}_")) && r.seeds >= 4).collect();
        if bins.is_empty() {
            continue;
        }
        let mut c: Vec<f64> = bins.iter().map(|r| r.coverage).filter(|c| c.is_finite()).collect();
        c.sort_by(f64::total_cmp);
        let count = |v: &str| bins.iter().filter(|r| r.verdict == v).count();
        let _ = writeln!(
            m,
            "| profile bins ({frame} frame, {} bins) | | | | median {:.2} (range {:.2}–{:.2}) | | | | {} cover, {} consistent, {} flagged, {} fail |",
            bins.len(),
            c.get(c.len() / 2).copied().unwrap_or(f64::NAN),
            c.first().copied().unwrap_or(f64::NAN),
            c.last().copied().unwrap_or(f64::NAN),
            count("covers"),
            count("consistent"),
            count("flagged"),
            count("fails")
        );
    }
    m.push_str("\nEvery bin is in coverage.csv (`profile_box_KK`, `profile_com_KK`).\n");
    m
}
