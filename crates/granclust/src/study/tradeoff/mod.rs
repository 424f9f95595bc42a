//! The trade-off of speed against accuracy: LAMMPS stiffness and time step, its thermal-wall
//! stand-ins, the native TC threshold, production length against error bars, and
//! event-driven against soft-disk cost versus N; `tradeoff.md`, `tradeoff.csv` and figures.

mod dem_cost;
mod figures;
mod report;
mod studies;

use crate::error::{Result, ResultExt};
use crate::io::{atomic, table};
use crate::lammps::run::{LammpsOutcome, LammpsRunOptions, run_lammps};
use crate::observe::analysis::Analysis;
use crate::record::Summary;
use crate::record::tradeoff::TradeoffRow;
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, analyze_and_record, run_scene};
use crate::scene::{Container, Scene};
use dem_cost::{dem_cost_md, dem_cost_study};
use figures::figures;
use report::{lammps_md, methods_md, production_md, tc_md, wall_md};
use std::fmt::Write;
use std::path::PathBuf;
use std::time::Instant;
use studies::{lammps_grid, methods_study, production_study, tc_study, wall_study};

/// One study of the trade-off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Study {
    /// LAMMPS stiffness kn and time step.
    Lammps,
    /// LAMMPS thermal-wall stand-ins.
    Wall,
    /// The native TC threshold.
    Tc,
    /// Production time against error bars.
    Production,
    /// Event-driven against soft-disk cost versus N.
    Methods,
    /// LAMMPS's cost per atom-step at large N, on one and two ranks.
    DemCost,
}

impl Study {
    /// Every study, in the order they run.
    pub const ALL: [Study; 6] =
        [Study::Lammps, Study::Wall, Study::Tc, Study::Production, Study::Methods, Study::DemCost];

    /// Its name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Study::Lammps => "lammps",
            Study::Wall => "wall",
            Study::Tc => "tc",
            Study::Production => "production",
            Study::Methods => "methods",
            Study::DemCost => "dem-cost",
        }
    }

    /// Parses `--only`: comma-separated study names.
    pub fn parse_list(s: &str) -> Result<Vec<Study>> {
        s.split(',')
            .map(str::trim)
            .map(|t| {
                Study::ALL.into_iter().find(|k| k.name() == t).ok_or_else(|| {
                    crate::err!(
                        "{} = {s:?}: `{t}` is not a study; allowed: {}",
                        crate::error::opt("only"),
                        Study::ALL.map(Study::name).join(", ")
                    )
                })
            })
            .collect()
    }
}

/// What the trade-off study is asked to do.
pub struct TradeoffOptions {
    /// The scene of the LAMMPS studies (the embedded small cross-check scene by default).
    pub scene: Scene,
    /// Output directory.
    pub out: PathBuf,
    /// A small grid and short runs (about a minute).
    pub quick: bool,
    /// The studies to run.
    pub only: Vec<Study>,
    /// N values of the EDMD-against-DEM study (default 500, 1000, 2000, 2761, 4000).
    pub methods_n: Option<Vec<usize>>,
    /// N values of the LAMMPS cost study (default 6000, 8000, 10 000, 15 000, 20 000, 30 000).
    pub dem_n: Option<Vec<usize>>,
    /// Finished native runs whose final states (formed clusters) start the LAMMPS cost study
    /// at their N; other N start from the seed scene's lattice.
    pub dem_states: Vec<PathBuf>,
    /// The LAMMPS binary (needed by the lammps, wall and methods studies).
    pub lmp: Option<PathBuf>,
    /// Runs at once.
    pub jobs: usize,
    /// Replace an earlier study in `out`.
    pub force: bool,
    /// Progress lines on stderr.
    pub progress: bool,
}

/// How many times longer than the LAMMPS runs the native reference runs.
pub const REFERENCE_LENGTH: f64 = 20.0;

/// One measured configuration: a row of tradeoff.csv.
#[derive(Debug, Clone, Default)]
pub struct Entry {
    /// Which study.
    pub study: &'static str,
    /// label.
    pub label: String,
    /// kn.
    pub kn: Option<f64>,
    /// steps per contact.
    pub steps_per_contact: Option<f64>,
    /// tc.
    pub tc: Option<f64>,
    /// n.
    pub n: Option<usize>,
    /// production.
    pub production: Option<f64>,
    /// LAMMPS time steps per simulated time unit, 1/dt with dt = t_c/n_c (deterministic).
    pub steps_per_time_unit: Option<f64>,
    /// wall seconds per time unit.
    pub wall_seconds_per_time_unit: Option<f64>,
    /// collisions per second.
    pub collisions_per_second: Option<f64>,
    /// collisions per time unit.
    pub collisions_per_time_unit: Option<f64>,
    /// restitution target.
    pub restitution_target: Option<f64>,
    /// restitution achieved.
    pub restitution_achieved: Option<f64>,
    /// max overlap over d.
    pub max_overlap_over_d: Option<f64>,
    /// typical overlap over d.
    pub typical_overlap_over_d: Option<f64>,
    /// profile chi2 per bin.
    pub profile_chi2_per_bin: Option<f64>,
    /// profile max abs deviation.
    pub profile_max_abs_deviation: Option<f64>,
    /// n max over nc.
    pub n_max_over_nc: Option<(f64, f64)>,
    /// n max z.
    pub n_max_z: Option<f64>,
    /// sigma over r.
    pub sigma_over_r: Option<(f64, f64)>,
    /// sigma z.
    pub sigma_z: Option<f64>,
    /// mean temperature over t0.
    pub mean_temperature_over_t0: Option<f64>,
    /// elastic fraction.
    pub elastic_fraction: Option<f64>,
    /// MPI ranks of a LAMMPS run.
    pub ranks: Option<u32>,
    /// LAMMPS wall-clock nanoseconds per atom-step.
    pub ns_per_atom_step: Option<f64>,
    /// The same times the ranks (core time).
    pub core_ns_per_atom_step: Option<f64>,
    /// The thermal wall of a LAMMPS run: `exact` or `layer w=… damping=…`.
    pub lammps_wall: Option<String>,
    /// Where a LAMMPS cost run started: `lattice`, or the final state it read.
    pub lammps_start: Option<String>,
    /// The exact wall's realised temperature over T0 and its error (compare::wall_runs).
    pub lammps_realized_wall_temperature: Option<(f64, f64)>,
    /// Error of the mean T/T0.
    pub mean_temperature_over_t0_error: Option<f64>,
    /// Relaxation time of the centre of mass, h/k, and its error.
    pub relaxation_time: Option<(f64, f64)>,
    /// Energy the wall injects per time unit, and its error.
    pub energy_input_rate: Option<(f64, f64)>,
    /// Weighted mean over the profile's bins of Δn/n_ref (centre-of-mass frame) against the
    /// reference, and its error: the packing shift the model-error derivation fits.
    pub profile_mean_relative_shift: Option<(f64, f64)>,
}

impl From<&Entry> for TradeoffRow {
    fn from(e: &Entry) -> TradeoffRow {
        TradeoffRow {
            study: e.study.to_string(),
            label: e.label.clone(),
            kn: e.kn,
            steps_per_contact: e.steps_per_contact,
            tc: e.tc,
            n: e.n,
            production: e.production,
            steps_per_time_unit: e.steps_per_time_unit,
            wall_seconds_per_time_unit: e.wall_seconds_per_time_unit,
            collisions_per_second: e.collisions_per_second,
            collisions_per_time_unit: e.collisions_per_time_unit,
            restitution_target: e.restitution_target,
            restitution_achieved: e.restitution_achieved,
            max_overlap_over_d: e.max_overlap_over_d,
            typical_overlap_over_d: e.typical_overlap_over_d,
            profile_chi2_per_bin: e.profile_chi2_per_bin,
            profile_max_abs_deviation: e.profile_max_abs_deviation,
            n_max_over_nc: e.n_max_over_nc.map(|p| p.0),
            n_max_over_nc_error: e.n_max_over_nc.map(|p| p.1),
            n_max_z: e.n_max_z,
            sigma_over_r: e.sigma_over_r.map(|p| p.0),
            sigma_over_r_error: e.sigma_over_r.map(|p| p.1),
            sigma_z: e.sigma_z,
            mean_temperature_over_t0: e.mean_temperature_over_t0,
            elastic_fraction: e.elastic_fraction,
            ranks: e.ranks,
            ns_per_atom_step: e.ns_per_atom_step,
            core_ns_per_atom_step: e.core_ns_per_atom_step,
            lammps_wall: e.lammps_wall.clone(),
            mean_temperature_over_t0_error: e.mean_temperature_over_t0_error,
            relaxation_time: e.relaxation_time.map(|p| p.0),
            relaxation_time_error: e.relaxation_time.map(|p| p.1),
            energy_input_rate: e.energy_input_rate.map(|p| p.0),
            energy_input_rate_error: e.energy_input_rate.map(|p| p.1),
            profile_mean_relative_shift: e.profile_mean_relative_shift.map(|p| p.0),
            profile_mean_relative_shift_error: e.profile_mean_relative_shift.map(|p| p.1),
            lammps_start: e.lammps_start.clone(),
            lammps_realized_wall_temperature_over_t0: e.lammps_realized_wall_temperature.map(|p| p.0),
            lammps_realized_wall_temperature_over_t0_error: e.lammps_realized_wall_temperature.map(|p| p.1),
        }
    }
}

/// Profile agreement about the centre of mass: (χ² per bin, max |Δ n/n_c|) over bins where
/// both runs saw disks.
fn profile_deviation(a: &Analysis, reference: &Analysis) -> (f64, f64) {
    let (mut chi2, mut bins, mut worst) = (0.0, 0usize, 0.0f64);
    for (x, y) in a.profile.iter().zip(&reference.profile) {
        let (dx, dy) = (x.density_com, y.density_com);
        let var = dx.error.powi(2) + dy.error.powi(2);
        if var > 0.0 && var.is_finite() {
            chi2 += (dx.value - dy.value).powi(2) / var;
            bins += 1;
            worst = worst.max((dx.value - dy.value).abs());
        }
    }
    (chi2 / bins.max(1) as f64, worst)
}

/// The weighted mean over bins of (n − n_ref)/n_ref about the centre of mass, and its error
/// (inverse-variance weights, bins where the reference holds n/n_c ≥ 0.02). A soft contact
/// packs disks a little closer, which shifts every dense bin by about the same fraction.
fn profile_relative_shift(a: &Analysis, reference: &Analysis) -> (f64, f64) {
    let (mut sw, mut swy) = (0.0, 0.0);
    for (x, y) in a.profile.iter().zip(&reference.profile) {
        let (dx, dy) = (x.density_com, y.density_com);
        if dy.value < 0.02 {
            continue;
        }
        let var = (dx.error.powi(2) + dy.error.powi(2)) / dy.value.powi(2);
        if var > 0.0 && var.is_finite() {
            sw += 1.0 / var;
            swy += (dx.value / dy.value - 1.0) / var;
        }
    }
    if sw > 0.0 { (swy / sw, sw.sqrt().recip()) } else { (f64::NAN, f64::NAN) }
}

/// The columns every run reports whatever it is compared with: the scalars the cross-check
/// judges, each with its error.
fn measured(e: &mut Entry, an: &Analysis) {
    e.n_max_over_nc = Some((an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error));
    e.sigma_over_r = Some((an.com.sigma_over_r, an.com.sigma_over_r_error));
    e.mean_temperature_over_t0 = Some(an.mean_temperature_over_t0);
    e.mean_temperature_over_t0_error = Some(an.mean_temperature_over_t0_error);
    e.relaxation_time = Some((an.com.relaxation_time, an.com.relaxation_time_error));
    e.energy_input_rate = Some((an.energy_input_rate, an.energy_input_rate_error));
}

fn z(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0) / (a.1 * a.1 + b.1 * b.1).sqrt()
}

/// Fills the accuracy columns of `e` from a run's analysis against the reference analysis.
fn accuracy(e: &mut Entry, an: &Analysis, reference: &Analysis) {
    let (chi2, worst) = profile_deviation(an, reference);
    e.profile_chi2_per_bin = Some(chi2);
    e.profile_max_abs_deviation = Some(worst);
    e.profile_mean_relative_shift = Some(profile_relative_shift(an, reference));
    measured(e, an);
    let nr = (reference.n_max_over_nc_com_frame, reference.n_max_over_nc_com_frame_error);
    let sr = (reference.com.sigma_over_r, reference.com.sigma_over_r_error);
    e.n_max_z = e.n_max_over_nc.map(|nm| z(nm, nr));
    e.sigma_z = e.sigma_over_r.map(|sm| z(sm, sr));
}

struct Ctx {
    out: PathBuf,
    jobs: usize,
    quick: bool,
    lmp: Option<PathBuf>,
    /// The LAMMPS-study scene.
    small: Scene,
    progress: bool,
    /// Formed clusters for the LAMMPS cost study, by N.
    dem_states: std::collections::BTreeMap<usize, PathBuf>,
}

impl Ctx {
    /// The LAMMPS-study scene (short in quick mode), changed by `f`, validated.
    fn small(&self, f: impl FnOnce(&mut Scene)) -> Result<Scene> {
        let mut s = self.small.clone();
        if self.quick {
            s.run.warmup = 100.0;
            s.run.production = 400.0;
        }
        f(&mut s);
        Ok(s.validated()?)
    }

    /// The seed scene (the embedded default) changed by `f`, or in quick mode a small
    /// stand-in (N = 300, R = 20).
    fn seed(&self, f: impl FnOnce(&mut Scene)) -> Result<Scene> {
        let mut s = Scene::default_scene();
        if self.quick {
            s.container = Container::Circle { radius: 20.0 };
            s.particles.n = 300;
            s.run.warmup = 200.0;
            s.run.production = 800.0;
            s.run.snapshot_interval = 5.0;
        }
        f(&mut s);
        Ok(s.validated()?)
    }

    /// A native run and its analysis.
    fn native(&self, scene: &Scene, name: &str) -> Result<(Analysis, Summary)> {
        let dir = self.out.join("runs").join(name);
        let opts = RunOptions::quiet(dir.clone(), None, None)
            .with_predicted_seconds(crate::plan::predict_native_seconds(scene));
        let r = run_scene(scene, &opts)?;
        let an = analyze_and_record(&dir, DEFAULT_PROFILE_BINS)?;
        Ok((an, r.summary))
    }

    /// A LAMMPS run and its analysis.
    fn lammps(&self, scene: &Scene, name: &str) -> Result<(Analysis, LammpsOutcome)> {
        let dir = self.out.join("runs").join(name);
        let lmp = self.lmp.clone().ok_or_else(|| crate::err!("the LAMMPS studies need LAMMPS"))?;
        let opts = LammpsRunOptions::quiet(dir.clone(), lmp)
            .with_predicted_seconds(crate::plan::predict_lammps_seconds(scene, None));
        let o = run_lammps(scene, &opts)?;
        let an = analyze_and_record(&dir, DEFAULT_PROFILE_BINS)?;
        Ok((an, o))
    }

    fn say(&self, line: &str) {
        if self.progress {
            eprintln!("granclust tradeoff: {line}");
        }
    }
}

/// Refuses options the studies cannot run with, before any work.
fn check(a: &TradeoffOptions) -> Result<()> {
    if !(1..=256).contains(&a.jobs) {
        crate::fail!("{} = {}: allowed: 1 to 256", crate::error::opt("jobs"), a.jobs);
    }
    if a.out.join("tradeoff.md").exists() && !a.force {
        crate::fail!(
            "{} already holds a trade-off study (tradeoff.md); choose another {} or pass {}",
            a.out.display(),
            crate::error::opt("out"),
            crate::error::switch("force")
        );
    }
    let needs_lammps =
        a.only.iter().any(|s| matches!(s, Study::Lammps | Study::Wall | Study::Methods | Study::DemCost));
    if needs_lammps && a.lmp.is_none() {
        crate::fail!(
            "LAMMPS not found: the lammps, wall, methods and dem-cost studies need LAMMPS (or pass {} tc,production)",
            crate::error::opt("only")
        );
    }
    if !matches!(a.scene.container, Container::Circle { .. }) {
        crate::fail!(
            "scene key `container.kind` = \"periodic\": the trade-off study compares radial profiles in the circle"
        );
    }
    Ok(())
}

/// The native reference of the LAMMPS and wall studies on `base`. The native engine is cheap
/// at this N: a reference [`REFERENCE_LENGTH`] times longer than the LAMMPS runs makes its error
/// bars negligible beside theirs, so a difference measures LAMMPS's model and statistics, not
/// the reference's noise.
fn reference_run(cx: &Ctx, base: &Scene) -> Result<(Analysis, Entry)> {
    let mut long = base.clone();
    long.run.production *= REFERENCE_LENGTH;
    cx.say(&format!("native reference run on the LAMMPS-study scene ({} time units)", long.run.production));
    let an = cx.native(&long, "native-reference")?.0;
    let mut e = Entry {
        study: "reference",
        label: "native engine (reference)".into(),
        n: Some(long.particles.n),
        production: Some(long.run.production),
        ..Default::default()
    };
    measured(&mut e, &an);
    Ok((an, e))
}

/// The study's N values: the user's, or the defaults (smaller with `quick`).
fn study_ns(given: &Option<Vec<usize>>, quick: bool, quick_ns: &[usize], full_ns: &[usize]) -> Vec<usize> {
    match given {
        Some(v) => v.clone(),
        None if quick => quick_ns.to_vec(),
        None => full_ns.to_vec(),
    }
}

/// Runs the chosen studies; writes `tradeoff.md`, `tradeoff.csv` and the figures into
/// `a.out`, and returns the measured configurations.
pub fn tradeoff(a: &TradeoffOptions) -> Result<Vec<Entry>> {
    check(a)?;
    let methods_n = study_ns(&a.methods_n, a.quick, &[100, 300], &[500, 1000, 2000, 2761, 4000]);
    let dem_n = study_ns(&a.dem_n, a.quick, &[300], &[6000, 8000, 10_000, 15_000, 20_000, 30_000]);
    let mut cx = Ctx {
        out: a.out.clone(),
        jobs: a.jobs,
        quick: a.quick,
        lmp: a.lmp.clone(),
        small: a.scene.clone(),
        progress: a.progress,
        dem_states: Default::default(),
    };
    // Before any work: formed clusters of the dem-cost study's own container.
    cx.dem_states = dem_cost::formed_clusters(&a.dem_states, &cx.seed(|_| {})?.container)?;
    let _lock = crate::io::lock::DirLock::acquire(&a.out, "tradeoff", a.force)?;
    std::fs::create_dir_all(a.out.join("runs")).with_context(|| format!("cannot create {}", a.out.display()))?;
    let base = cx.small(|_| {})?;
    let started = Instant::now();
    let mut entries: Vec<Entry> = vec![];
    let mut md = String::from("# Speed against accuracy\n\n");
    let _ = writeln!(
        md,
        "Measured by `granclust tradeoff{}` with granclust {} on this machine ({} worker threads). \
         Accuracy is judged against the native event-driven engine on the same scene: profile χ² per bin \
         (about the centre of mass, both error bars), the largest |Δ n/n_c| of any bin, and z-scores of \
         n_max/n_c (centre-of-mass frame) and σ/R.\n",
        if a.quick { " --quick" } else { "" },
        env!("CARGO_PKG_VERSION"),
        a.jobs
    );
    let want = |s: Study| a.only.contains(&s);
    // One step per study; on a log (not a terminal) a line every ~30 s says the study is alive.
    let pb = if a.progress {
        crate::progress::Progress::new("granclust tradeoff", "studies", a.only.len() as f64).with_heartbeat()
    } else {
        crate::progress::Progress::hidden()
    };
    let mut studies_done = 0.0;
    let mut step = || {
        studies_done += 1.0;
        pb.set(studies_done, String::new);
    };
    let reference = if want(Study::Lammps) || want(Study::Wall) {
        let (an, e) = reference_run(&cx, &base)?;
        entries.push(e.clone());
        Some((an, e))
    } else {
        None
    };
    if want(Study::Lammps) {
        let e = lammps_grid(&cx, &base, &reference.as_ref().expect("made above").0)?;
        md.push_str(&lammps_md(&e, &base));
        entries.extend(e);
        step();
    }
    if want(Study::Wall) {
        let (an, row) = reference.as_ref().expect("made above");
        let e = wall_study(&cx, an)?;
        md.push_str(&wall_md(&e, row));
        entries.extend(e);
        step();
    }
    if want(Study::Tc) {
        let e = tc_study(&cx)?;
        md.push_str(&tc_md(&e));
        entries.extend(e);
        step();
    }
    if want(Study::Production) {
        let e = production_study(&cx)?;
        md.push_str(&production_md(&e));
        entries.extend(e);
        step();
    }
    if want(Study::Methods) {
        let e = methods_study(&cx, &methods_n)?;
        md.push_str(&methods_md(&e));
        entries.extend(e);
        step();
    }
    if want(Study::DemCost) {
        let e = dem_cost_study(&cx, &dem_n)?;
        md.push_str(&dem_cost_md(&e));
        entries.extend(e);
        step();
    }
    figures(&cx.out, &entries)?;
    let rows: Vec<TradeoffRow> = entries.iter().map(TradeoffRow::from).collect();
    table::write(&cx.out.join("tradeoff.csv"), &rows)?;
    let _ = writeln!(md, "\nTotal wall-clock time of the study: {:.0} s.", started.elapsed().as_secs_f64());
    atomic::write(&cx.out.join("tradeoff.md"), md.as_bytes())?;
    crate::record::readme::write_dir_readme(&cx.out, crate::record::readme::DirKind::Tradeoff)?;
    cx.say(&format!(
        "{} configurations in {:.0} s; {}/tradeoff.md",
        entries.len(),
        started.elapsed().as_secs_f64(),
        cx.out.display()
    ));
    Ok(entries)
}
