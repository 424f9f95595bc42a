//! `granclust tradeoff`: measures what speed costs in accuracy. LAMMPS stiffness and time step,
//! its thermal-wall stand-ins, the native TC threshold, production length against error bars,
//! and event-driven against soft-disk cost versus N; tradeoff.md, tradeoff.csv and figures.

use super::pool::pool;
use super::{EXIT_OK, SceneArgs};
use anyhow::{Context, Result, anyhow, bail};
use granclust::edmd;
use granclust::io::{atomic, snapshot};
use granclust::observe::analysis::{self, Analysis};
use granclust::plot::{Axes, Legend, Panels, Series, Style, XyFigure, both, padded_range};
use granclust::scene::{Container, Scene};
use plotters::style::RGBColor;
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct TradeoffArgs {
    /// Scene of the LAMMPS studies (default: the small cross-check scene, N = 150, R = 20, ε = 0.95).
    #[command(flatten)]
    scene: SceneArgs,
    /// Output directory.
    #[arg(long, default_value = "granclust-tradeoff")]
    out: PathBuf,
    /// A small grid and short runs (about a minute): what the tests run.
    #[arg(long)]
    quick: bool,
    /// Only these studies (comma-separated): lammps, wall, tc, production, methods.
    #[arg(long)]
    only: Option<String>,
    /// N values of the EDMD-against-DEM cost study (default 500,1000,2000,2761,4000 at the seed scene).
    #[arg(long)]
    methods_n: Option<String>,
    /// The LAMMPS binary (default: `lmp` on PATH).
    #[arg(long)]
    lmp: Option<PathBuf>,
    /// Runs at once (default: the number of cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Replace an earlier trade-off study in --out.
    #[arg(long)]
    force: bool,
}

const STUDIES: [&str; 5] = ["lammps", "wall", "tc", "production", "methods"];

/// One measured configuration: a row of tradeoff.csv.
#[derive(Debug, Clone, Default)]
struct Entry {
    study: &'static str,
    label: String,
    kn: Option<f64>,
    steps_per_contact: Option<f64>,
    tc: Option<f64>,
    n: Option<usize>,
    production: Option<f64>,
    /// LAMMPS time steps per simulated time unit, 1/dt with dt = t_c/n_c (deterministic).
    steps_per_time_unit: Option<f64>,
    wall_seconds_per_time_unit: Option<f64>,
    collisions_per_second: Option<f64>,
    collisions_per_time_unit: Option<f64>,
    restitution_target: Option<f64>,
    restitution_achieved: Option<f64>,
    max_overlap_over_d: Option<f64>,
    typical_overlap_over_d: Option<f64>,
    profile_chi2_per_bin: Option<f64>,
    profile_max_abs_deviation: Option<f64>,
    n_max_over_nc: Option<(f64, f64)>,
    n_max_z: Option<f64>,
    sigma_over_r: Option<(f64, f64)>,
    sigma_z: Option<f64>,
    mean_temperature_over_t0: Option<f64>,
    elastic_fraction: Option<f64>,
}

const CSV_HEADER: &str = "study,label,kn,steps_per_contact,tc,n,production,steps_per_time_unit,wall_seconds_per_time_unit,\
collisions_per_second,collisions_per_time_unit,restitution_target,restitution_achieved,max_overlap_over_d,\
typical_overlap_over_d,profile_chi2_per_bin,profile_max_abs_deviation,n_max_over_nc,n_max_over_nc_error,n_max_z,\
sigma_over_R,sigma_over_R_error,sigma_z,mean_temperature_over_T0,elastic_fraction\n";

fn csv_line(e: &Entry) -> String {
    let o = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
    let p = |x: Option<(f64, f64)>| format!("{},{}", o(x.map(|v| v.0)), o(x.map(|v| v.1)));
    format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
        e.study,
        e.label,
        o(e.kn),
        o(e.steps_per_contact),
        o(e.tc),
        e.n.map_or(String::new(), |n| n.to_string()),
        o(e.production),
        o(e.steps_per_time_unit),
        o(e.wall_seconds_per_time_unit),
        o(e.collisions_per_second),
        o(e.collisions_per_time_unit),
        o(e.restitution_target),
        o(e.restitution_achieved),
        o(e.max_overlap_over_d),
        o(e.typical_overlap_over_d),
        o(e.profile_chi2_per_bin),
        o(e.profile_max_abs_deviation),
        p(e.n_max_over_nc),
        o(e.n_max_z),
        p(e.sigma_over_r),
        o(e.sigma_z),
        o(e.mean_temperature_over_t0),
        o(e.elastic_fraction),
    )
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

fn z(a: (f64, f64), b: (f64, f64)) -> f64 {
    (a.0 - b.0) / (a.1 * a.1 + b.1 * b.1).sqrt()
}

/// Fills the accuracy columns of `e` from a run's analysis against the reference analysis.
fn accuracy(e: &mut Entry, an: &Analysis, reference: &Analysis) {
    let (chi2, worst) = profile_deviation(an, reference);
    let nm = (an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error);
    let nr = (reference.n_max_over_nc_com_frame, reference.n_max_over_nc_com_frame_error);
    let sm = (an.com.sigma_over_r, an.com.sigma_over_r_error);
    let sr = (reference.com.sigma_over_r, reference.com.sigma_over_r_error);
    e.profile_chi2_per_bin = Some(chi2);
    e.profile_max_abs_deviation = Some(worst);
    e.n_max_over_nc = Some(nm);
    e.n_max_z = Some(z(nm, nr));
    e.sigma_over_r = Some(sm);
    e.sigma_z = Some(z(sm, sr));
    e.mean_temperature_over_t0 = Some(an.mean_temperature_over_t0);
}

struct Ctx {
    out: PathBuf,
    jobs: usize,
    quick: bool,
    lmp: Option<PathBuf>,
    /// Source text and overrides of the LAMMPS-study scene.
    small: (String, Vec<String>),
}

impl Ctx {
    fn small(&self, extra: &[String]) -> Result<Scene> {
        let mut o = self.small.1.clone();
        if self.quick {
            o.extend(["run.warmup=100".to_string(), "run.production=400".to_string()]);
        }
        o.extend(extra.iter().cloned());
        Scene::parse(&self.small.0, &o).map_err(|e| anyhow!("{e}"))
    }

    /// The seed scene (the embedded default) at N, or in quick mode a small stand-in.
    fn seed(&self, extra: &[String]) -> Result<Scene> {
        let mut o: Vec<String> = if self.quick {
            [
                "container.radius=20",
                "particles.n=300",
                "run.warmup=200",
                "run.production=800",
                "run.snapshot_interval=5",
            ]
            .map(String::from)
            .to_vec()
        } else {
            vec![]
        };
        o.extend(extra.iter().cloned());
        Scene::parse(granclust::scene::DEFAULT_SCENE, &o).map_err(|e| anyhow!("{e}"))
    }

    fn native(&self, scene: &Scene, name: &str) -> Result<(Analysis, serde_json::Value)> {
        let dir = self.out.join("runs").join(name);
        let opts = super::run::RunOptions::quiet(dir.clone(), None, None);
        super::run::run_scene(scene, &opts)?;
        let an = super::analyze::analyze_dir(&dir, 50)?;
        let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json"))?)?;
        Ok((an, s))
    }

    fn lammps(&self, scene: &Scene, name: &str) -> Result<(Analysis, super::lammps_cmd::LammpsOutcome)> {
        let dir = self.out.join("runs").join(name);
        let args = super::lammps_cmd::RunArgs::quiet(dir.clone(), self.lmp.clone());
        let o = super::lammps_cmd::run_lammps(scene, &args, Some(&|_| {}))?;
        let an = super::analyze::analyze_dir(&dir, 50)?;
        Ok((an, o))
    }
}

fn progress(line: &str) {
    eprintln!("granclust tradeoff: {line}");
}

pub fn run(a: TradeoffArgs) -> Result<u8> {
    let only: Vec<String> = match &a.only {
        Some(s) => {
            let v: Vec<String> = s.split(',').map(|t| t.trim().to_string()).collect();
            if let Some(bad) = v.iter().find(|t| !STUDIES.contains(&t.as_str())) {
                bail!("--only = {s:?}: `{bad}` is not a study; allowed: {}", STUDIES.join(", "));
            }
            v
        }
        None => STUDIES.iter().map(|s| s.to_string()).collect(),
    };
    let jobs = a.jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    if !(1..=256).contains(&jobs) {
        bail!("--jobs = {jobs}: allowed: 1 to 256");
    }
    let methods_n = match &a.methods_n {
        Some(s) => granclust::sweep::parse_n_list(s)
            .map_err(|e| anyhow!("{}", e.to_string().replacen("--n", "--methods-n", 1)))?,
        None if a.quick => vec![100, 300],
        None => vec![500, 1000, 2000, 2761, 4000],
    };
    if a.out.join("tradeoff.md").exists() && !a.force {
        bail!(
            "{} already holds a trade-off study (tradeoff.md); choose another --out or pass --force",
            a.out.display()
        );
    }
    let small = match &a.scene.scene {
        Some(p) => std::fs::read_to_string(p).with_context(|| p.display().to_string())?,
        None => granclust::scene::TRADEOFF_SCENE.to_string(),
    };
    let needs_lammps = only.iter().any(|s| s == "lammps" || s == "wall" || s == "methods");
    let lmp = if needs_lammps {
        match granclust::lammps::runner::find(a.lmp.as_deref()) {
            Ok(p) => Some(p),
            Err(e) => bail!("{e}: the lammps, wall and methods studies need LAMMPS (or pass --only tc,production)"),
        }
    } else {
        None
    };
    std::fs::create_dir_all(a.out.join("runs")).with_context(|| format!("cannot create {}", a.out.display()))?;
    let cx = Ctx { out: a.out.clone(), jobs, quick: a.quick, lmp, small: (small, a.scene.set.clone()) };
    let base = cx.small(&[])?;
    if !matches!(base.container, Container::Circle { .. }) {
        bail!("scene key `container.kind` = \"periodic\": the trade-off study compares radial profiles in the circle");
    }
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
        jobs
    );
    let want = |s: &str| only.iter().any(|o| o == s);
    // One step per study; on a log (not a terminal) a line every ~30 s says the study is alive.
    let pb = granclust::progress::Progress::new("granclust tradeoff", "studies", only.len() as f64).with_heartbeat();
    let mut studies_done = 0.0;
    let mut step = || {
        studies_done += 1.0;
        pb.set(studies_done, String::new);
    };
    let reference = if want("lammps") || want("wall") {
        progress("native reference run on the LAMMPS-study scene");
        Some(cx.native(&base, "native-reference")?.0)
    } else {
        None
    };
    if want("lammps") {
        let e = lammps_grid(&cx, &base, reference.as_ref().expect("made above"))?;
        md.push_str(&lammps_md(&e, &base));
        entries.extend(e);
        step();
    }
    if want("wall") {
        let e = wall_study(&cx, reference.as_ref().expect("made above"))?;
        md.push_str(&wall_md(&e));
        entries.extend(e);
        step();
    }
    if want("tc") {
        let e = tc_study(&cx)?;
        md.push_str(&tc_md(&e));
        entries.extend(e);
        step();
    }
    if want("production") {
        let e = production_study(&cx)?;
        md.push_str(&production_md(&e));
        entries.extend(e);
        step();
    }
    if want("methods") {
        let e = methods_study(&cx, &methods_n)?;
        md.push_str(&methods_md(&e));
        entries.extend(e);
        step();
    }
    figures(&cx.out, &entries)?;
    let mut csv = String::from(CSV_HEADER);
    for e in &entries {
        csv.push_str(&csv_line(e));
    }
    atomic::write(&cx.out.join("tradeoff.csv"), csv.as_bytes())?;
    let _ = writeln!(md, "\nTotal wall-clock time of the study: {:.0} s.", started.elapsed().as_secs_f64());
    atomic::write(&cx.out.join("tradeoff.md"), md.as_bytes())?;
    progress(&format!(
        "{} configurations in {:.0} s; {}/tradeoff.md",
        entries.len(),
        started.elapsed().as_secs_f64(),
        cx.out.display()
    ));
    Ok(EXIT_OK)
}

/// LAMMPS stiffness kn and time step dt = t_c/n_c.
fn lammps_grid(cx: &Ctx, base: &Scene, reference: &Analysis) -> Result<Vec<Entry>> {
    let kns: &[f64] = if cx.quick { &[1e3, 1e5] } else { &[1e3, 1e4, 1e5, 1e6] };
    let ncs: &[f64] = if cx.quick { &[25.0, 50.0] } else { &[25.0, 50.0, 100.0] };
    let eps = base.collisions.restitution;
    let lmp = cx.lmp.clone().expect("checked before");
    let grid: Vec<(f64, f64)> = kns.iter().flat_map(|&k| ncs.iter().map(move |&n| (k, n))).collect();
    let results = pool(cx.jobs, grid, |(kn, nc)| -> Result<Entry> {
        let name = format!("lammps-kn{kn:e}-nc{nc}");
        let scene = cx.small(&[format!("lammps.kn={kn}"), format!("lammps.steps_per_contact={nc}")])?;
        let contact = granclust::lammps::deck::build(&scene)?.contact;
        let achieved = granclust::lammps::checks::two_disk_restitution(
            &lmp,
            &cx.out.join("runs").join(format!("{name}-pair")),
            kn,
            eps,
            nc,
        )?;
        let (an, o) = cx.lammps(&scene, &name)?;
        let mut e = Entry {
            study: "lammps",
            label: name,
            kn: Some(kn),
            steps_per_contact: Some(nc),
            n: Some(scene.particles.n),
            production: Some(scene.run.production),
            steps_per_time_unit: Some(1.0 / contact.dt),
            wall_seconds_per_time_unit: Some(o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time),
            restitution_target: Some(eps),
            restitution_achieved: Some(achieved),
            max_overlap_over_d: Some(o.max_overlap),
            typical_overlap_over_d: Some(contact.typical_overlap),
            ..Default::default()
        };
        accuracy(&mut e, &an, reference);
        progress(&format!(
            "LAMMPS kn = {kn:e}, n_c = {nc}: {:.4} s per time unit, epsilon {achieved:.5} (target {eps}), profile chi2/bin {:.2}",
            e.wall_seconds_per_time_unit.unwrap_or(f64::NAN),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN)
        ));
        Ok(e)
    });
    results.into_iter().collect()
}

fn f4(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:.4}"))
}

fn g3(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:.3e}"))
}

fn z2(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{v:+.2}"))
}

fn lammps_md(es: &[Entry], base: &Scene) -> String {
    let mut s = format!(
        "\n## LAMMPS: stiffness and time step\n\nScene N = {}, ε = {}, {} time units of production; dt = t_c/n_c.\n\n\
         | kn | n_c | s per time unit | ε achieved (two disks) | ε error | max overlap / d | typical overlap / d | profile χ²/bin | max abs Δn/n_c | z(n_max) | z(σ) |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        base.particles.n, base.collisions.restitution, base.run.production
    );
    for e in es {
        let err = match (e.restitution_achieved, e.restitution_target) {
            (Some(a), Some(t)) => format!("{:+.2} %", 100.0 * (a - t) / t),
            _ => "–".into(),
        };
        let _ = writeln!(
            s,
            "| {:e} | {} | {} | {} | {err} | {} | {} | {:.2} | {} | {} | {} |",
            e.kn.unwrap_or(f64::NAN),
            e.steps_per_contact.unwrap_or(f64::NAN),
            g3(e.wall_seconds_per_time_unit),
            f4(e.restitution_achieved),
            f4(e.max_overlap_over_d),
            f4(e.typical_overlap_over_d),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN),
            f4(e.profile_max_abs_deviation),
            z2(e.n_max_z),
            z2(e.sigma_z)
        );
    }
    s
}

/// LAMMPS thermal wall: Langevin layer widths and damping times against the exact wall.
fn wall_study(cx: &Ctx, reference: &Analysis) -> Result<Vec<Entry>> {
    let configs: Vec<(String, Vec<String>)> = if cx.quick {
        vec![("layer w=2 damping=1".into(), vec![]), ("exact".into(), vec!["lammps.wall=\"exact\"".into()])]
    } else {
        let mut v: Vec<(String, Vec<String>)> = [(1.0, 1.0), (2.0, 1.0), (4.0, 1.0), (2.0, 0.25), (2.0, 4.0)]
            .iter()
            .map(|&(w, g)| {
                (
                    format!("layer w={w} damping={g}"),
                    vec![format!("lammps.layer_width={w}"), format!("lammps.layer_damping={g}")],
                )
            })
            .collect();
        v.push(("exact".into(), vec!["lammps.wall=\"exact\"".into()]));
        v
    };
    let results = pool(cx.jobs, configs, |(label, set)| -> Result<Entry> {
        let scene = cx.small(&set)?;
        let name = format!("wall-{}", label.replace([' ', '='], "_"));
        let (an, o) = cx.lammps(&scene, &name)?;
        let mut e = Entry {
            study: "wall",
            label: label.clone(),
            n: Some(scene.particles.n),
            production: Some(scene.run.production),
            steps_per_time_unit: Some(1.0 / granclust::lammps::deck::build(&scene)?.dt),
            wall_seconds_per_time_unit: Some(o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time),
            max_overlap_over_d: Some(o.max_overlap),
            ..Default::default()
        };
        accuracy(&mut e, &an, reference);
        progress(&format!(
            "LAMMPS wall {label}: {:.4} s per time unit, T/T0 {:.4} (native {:.4})",
            e.wall_seconds_per_time_unit.unwrap_or(f64::NAN),
            an.mean_temperature_over_t0,
            reference.mean_temperature_over_t0
        ));
        Ok(e)
    });
    let mut v: Vec<Entry> = results.into_iter().collect::<Result<_>>()?;
    v.push(Entry {
        study: "wall",
        label: "native engine (reference)".into(),
        mean_temperature_over_t0: Some(reference.mean_temperature_over_t0),
        n_max_over_nc: Some((reference.n_max_over_nc_com_frame, reference.n_max_over_nc_com_frame_error)),
        sigma_over_r: Some((reference.com.sigma_over_r, reference.com.sigma_over_r_error)),
        ..Default::default()
    });
    Ok(v)
}

fn wall_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## LAMMPS: the thermal wall\n\nA Langevin-thermostatted annulus of width w inside an elastic wall, against the exact \
         wall (velocities re-drawn at R − d/2 as in the native engine, `lammps.wall = \"exact\"`).\n\n\
         | wall | s per time unit | mean T/T0 | profile χ²/bin | max abs Δn/n_c | z(n_max) | z(σ) |\n| --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for e in es {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            e.label,
            g3(e.wall_seconds_per_time_unit),
            f4(e.mean_temperature_over_t0),
            e.profile_chi2_per_bin.map_or("–".into(), |v| format!("{v:.2}")),
            f4(e.profile_max_abs_deviation),
            z2(e.n_max_z),
            z2(e.sigma_z)
        );
    }
    s
}

/// Native TC threshold t_c on the dense seed scene.
fn tc_study(cx: &Ctx) -> Result<Vec<Entry>> {
    let tcs: Vec<Option<f64>> =
        if cx.quick { vec![None, Some(1e-2)] } else { vec![None, Some(1e-5), Some(1e-3), Some(1e-1)] };
    let short = if cx.quick { vec![] } else { vec!["run.production=20000".to_string()] };
    let results = pool(cx.jobs, tcs, |tc| -> Result<(Option<f64>, Analysis, serde_json::Value)> {
        let mut set = short.clone();
        if let Some(t) = tc {
            set.push(format!("collisions.tc={t}"));
        }
        let scene = cx.seed(&set)?;
        let name = tc.map_or("tc-off".to_string(), |t| format!("tc-{t:e}"));
        let (an, s) = cx.native(&scene, &name)?;
        progress(&format!(
            "native TC t_c = {}: {:.3e} collisions/s",
            tc.map_or("off".into(), |t| format!("{t:e}")),
            s["collisions_per_second"].as_f64().unwrap_or(f64::NAN)
        ));
        Ok((tc, an, s))
    });
    let results: Vec<_> = results.into_iter().collect::<Result<_>>()?;
    let reference = &results[0].1;
    Ok(results
        .iter()
        .map(|(tc, an, s)| {
            let collisions = s["collisions"].as_f64().unwrap_or(f64::NAN);
            let mut e = Entry {
                study: "tc",
                label: tc.map_or("off".into(), |t| format!("t_c = {t:e}")),
                tc: *tc,
                n: s["n"].as_u64().map(|n| n as usize),
                production: s["production_time"].as_f64(),
                wall_seconds_per_time_unit: s["simulated_time_per_wall_second"].as_f64().map(|x| 1.0 / x),
                collisions_per_second: s["collisions_per_second"].as_f64(),
                collisions_per_time_unit: s["simulated_time"].as_f64().map(|t| collisions / t),
                elastic_fraction: s["tc_elastic_collisions"].as_f64().map(|k| k / collisions),
                ..Default::default()
            };
            accuracy(&mut e, an, reference);
            e
        })
        .collect())
}

fn tc_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Native engine: the TC threshold\n\nThe TC model (Luding & McNamara 1998) makes a collision elastic when a partner \
         collided less than t_c ago; accuracy against the run without it (same seed).\n\n\
         | t_c | collisions/s | collisions per time unit | s per time unit | elastic fraction | profile χ²/bin | z(n_max) | z(σ) | n_max/n_c | σ/R |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for e in es {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.2} | {} | {} | {} | {} |",
            e.label,
            g3(e.collisions_per_second),
            g3(e.collisions_per_time_unit),
            g3(e.wall_seconds_per_time_unit),
            g3(e.elastic_fraction),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN),
            z2(e.n_max_z),
            z2(e.sigma_z),
            e.n_max_over_nc.map_or("–".into(), |(v, er)| format!("{v:.4} ± {er:.4}")),
            e.sigma_over_r.map_or("–".into(), |(v, er)| format!("{v:.4} ± {er:.4}")),
        );
    }
    s
}

/// Production length against the error bars: one long native run analysed over growing prefixes.
fn production_study(cx: &Ctx) -> Result<Vec<Entry>> {
    let scene = cx.seed(&[])?;
    progress(&format!(
        "native production run of {} time units for the error-versus-length study",
        scene.run.production
    ));
    let dir = cx.out.join("runs").join("production");
    let opts = super::run::RunOptions::quiet(dir.clone(), None, None);
    let wall = super::run::run_scene(&scene, &opts)?;
    // The whole run is analysed as `analyze` would (summary.json, figures); prefixes below.
    super::analyze::analyze_dir(&dir, 50)?;
    let data = super::analyze::load(&dir)?;
    let per_unit = wall / (scene.run.warmup + scene.run.production);
    let mut out = vec![];
    for k in [16.0, 8.0, 4.0, 2.0, 1.0] {
        let t = scene.run.production / k;
        let an = match analysis::analyse(&data.input(50, scene.run.warmup + t)) {
            Ok(a) => a,
            Err(e) => {
                progress(&format!("production {t}: not analysable ({e})"));
                continue;
            }
        };
        out.push(Entry {
            study: "production",
            label: format!("production = {t}"),
            n: Some(scene.particles.n),
            production: Some(t),
            wall_seconds_per_time_unit: Some(per_unit),
            n_max_over_nc: Some((an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error)),
            sigma_over_r: Some((an.com.sigma_over_r, an.com.sigma_over_r_error)),
            mean_temperature_over_t0: Some(an.mean_temperature_over_t0),
            ..Default::default()
        });
    }
    if out.is_empty() {
        bail!("the production study's run gave no analysable prefix");
    }
    Ok(out)
}

/// Production time that buys a 1 % relative error, from the longest prefix, assuming the
/// error falls as T^(-1/2) (independent blocks).
fn one_percent(es: &[Entry], pick: fn(&Entry) -> Option<(f64, f64)>) -> Option<f64> {
    let e = es
        .iter()
        .filter(|e| e.study == "production")
        .max_by(|a, b| a.production.partial_cmp(&b.production).expect("finite"))?;
    let (v, er) = pick(e)?;
    Some(e.production? * (er / v / 0.01).powi(2))
}

fn production_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Native engine: production time against error bars\n\nOne run analysed over growing prefixes of its production.\n\n\
         | production | n_max/n_c | relative error | σ/R | relative error |\n| --- | --- | --- | --- | --- |\n",
    );
    for e in es {
        let (n, ne) = e.n_max_over_nc.unwrap_or((f64::NAN, f64::NAN));
        let (g, ge) = e.sigma_over_r.unwrap_or((f64::NAN, f64::NAN));
        let _ = writeln!(
            s,
            "| {} | {n:.4} ± {ne:.4} | {:.2} % | {g:.4} ± {ge:.4} | {:.2} % |",
            e.production.unwrap_or(f64::NAN),
            100.0 * ne / n,
            100.0 * ge / g
        );
    }
    let per = es.first().and_then(|e| e.wall_seconds_per_time_unit).unwrap_or(f64::NAN);
    for (what, t) in [("n_max/n_c", one_percent(es, |e| e.n_max_over_nc)), ("σ/R", one_percent(es, |e| e.sigma_over_r))]
    {
        if let Some(t) = t {
            let _ = writeln!(
                s,
                "\n1 % relative error on {what} needs about {t:.3e} time units of production (error ∝ T^(-1/2) from the longest run), \
                 {:.0} s of wall-clock time at this run's speed.",
                t * per
            );
        }
    }
    s
}

/// Event-driven against soft-disk cost versus N at the seed's ε: both start from the same
/// warmed-up cluster (the native state handed to LAMMPS).
fn methods_study(cx: &Ctx, ns: &[usize]) -> Result<Vec<Entry>> {
    let (warm, span, lspan) = if cx.quick { (100.0, 20.0, 2.0) } else { (3000.0, 300.0, 10.0) };
    let mut out = vec![];
    for &n in ns {
        let scene = cx.seed(&[format!("particles.n={n}")])?;
        let mut e: edmd::Engine<edmd::TournamentTree> = edmd::build_fresh(&scene)?;
        e.advance_to(warm)?;
        let c0 = e.counts().pair_collisions;
        let t = Instant::now();
        e.advance_to(warm + span)?;
        let native = t.elapsed().as_secs_f64() / span;
        let coll = (e.counts().pair_collisions - c0) as f64;
        let state = cx.out.join("runs").join(format!("methods-n{n}-state.bin"));
        let (x, v) = e.state();
        let Container::Circle { radius } = scene.container else { unreachable!("the seed scene is a circle") };
        let header = snapshot::Header {
            precision: 8,
            n: n as u64,
            diameter: scene.particles.diameter,
            periodic: false,
            size: radius,
        };
        snapshot::write_state(&state, header, e.now(), &x, &v)?;
        let lscene = cx.seed(&[
            format!("particles.n={n}"),
            "particles.placement=\"file\"".into(),
            format!("particles.state={:?}", state.display().to_string()),
            "run.warmup=0".into(),
            format!("run.production={lspan}"),
            format!("run.snapshot_interval={lspan}"),
        ])?;
        let dir = cx.out.join("runs").join(format!("methods-lammps-n{n}"));
        let args = super::lammps_cmd::RunArgs::quiet(dir, cx.lmp.clone());
        let o = super::lammps_cmd::run_lammps(&lscene, &args, Some(&|_| {}))?;
        let lammps = o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time;
        progress(&format!(
            "N = {n}: native {native:.3e} s per time unit ({:.0} collisions per time unit), LAMMPS {lammps:.3e} s per time unit",
            coll / span
        ));
        out.push(Entry {
            study: "methods",
            label: "native".into(),
            n: Some(n),
            production: Some(span),
            wall_seconds_per_time_unit: Some(native),
            collisions_per_second: Some(coll / (native * span)),
            collisions_per_time_unit: Some(coll / span),
            ..Default::default()
        });
        out.push(Entry {
            study: "methods",
            label: "lammps".into(),
            n: Some(n),
            kn: Some(lscene.lammps.kn),
            steps_per_contact: Some(lscene.lammps.steps_per_contact),
            production: Some(o.simulated_time),
            steps_per_time_unit: Some(1.0 / granclust::lammps::deck::build(&lscene)?.dt),
            wall_seconds_per_time_unit: Some(lammps),
            max_overlap_over_d: Some(o.max_overlap),
            ..Default::default()
        });
    }
    Ok(out)
}

fn methods_md(es: &[Entry]) -> String {
    let mut s = String::from(
        "\n## Event-driven against soft-disk DEM: cost versus N\n\nBoth codes start from the same warmed-up native state \
         (the cluster already formed); the native cost is measured over the next stretch of simulated time, LAMMPS's over \
         a short run from that state (kn and n_c as in the scene), counting only its run loops (\"Loop time\" in log.lammps, \
         no start-up).\n\n\
         | N | native s per time unit | collisions per time unit | LAMMPS s per time unit | LAMMPS / native |\n| --- | --- | --- | --- | --- |\n",
    );
    let ns: Vec<usize> = es.iter().filter(|e| e.label == "native").filter_map(|e| e.n).collect();
    for n in ns {
        let nat = es.iter().find(|e| e.label == "native" && e.n == Some(n));
        let lam = es.iter().find(|e| e.label == "lammps" && e.n == Some(n));
        let (a, b) = (nat.and_then(|e| e.wall_seconds_per_time_unit), lam.and_then(|e| e.wall_seconds_per_time_unit));
        let _ = writeln!(
            s,
            "| {n} | {} | {} | {} | {} |",
            g3(a),
            g3(nat.and_then(|e| e.collisions_per_time_unit)),
            g3(b),
            match (a, b) {
                (Some(a), Some(b)) => format!("{:.0}", b / a),
                _ => "–".into(),
            }
        );
    }
    s
}

const BLUE: RGBColor = RGBColor(30, 80, 160);
const RED: RGBColor = RGBColor(200, 40, 40);
const GREEN: RGBColor = RGBColor(20, 140, 60);

/// One n_c of the LAMMPS grid: label, log10 kn, log10 cost, profile χ² per bin.
type PerNc = (String, Vec<f64>, Vec<f64>, Vec<f64>);

/// tradeoff_lammps.png (cost and profile χ² against kn), tradeoff_methods.png (cost against N),
/// tradeoff_production.png (relative error against production time).
fn figures(out: &Path, es: &[Entry]) -> Result<()> {
    let colors = [BLUE, RED, GREEN];
    let lam: Vec<&Entry> = es.iter().filter(|e| e.study == "lammps").collect();
    if !lam.is_empty() {
        let mut ncs: Vec<f64> = lam.iter().filter_map(|e| e.steps_per_contact).collect();
        ncs.sort_by(f64::total_cmp);
        ncs.dedup();
        let mut data: Vec<PerNc> = vec![];
        for &nc in &ncs {
            let pts: Vec<&&Entry> = lam.iter().filter(|e| e.steps_per_contact == Some(nc)).collect();
            let x: Vec<f64> = pts.iter().map(|e| e.kn.unwrap_or(f64::NAN).log10()).collect();
            let cost: Vec<f64> = pts.iter().map(|e| e.wall_seconds_per_time_unit.unwrap_or(f64::NAN).log10()).collect();
            let chi: Vec<f64> = pts.iter().map(|e| e.profile_chi2_per_bin.unwrap_or(f64::NAN)).collect();
            data.push((format!("n_c = {nc}"), x, cost, chi));
        }
        let bounds = |v: &mut dyn Iterator<Item = f64>| {
            let (lo, hi) = padded_range(v, 0.0);
            if lo.is_finite() { (lo - 0.1 * (hi - lo).max(0.5), hi + 0.1 * (hi - lo).max(0.5)) } else { (0.0, 1.0) }
        };
        let xr = bounds(&mut data.iter().flat_map(|d| d.1.iter().cloned()));
        let cr = bounds(&mut data.iter().flat_map(|d| d.2.iter().cloned()));
        let chr = bounds(&mut data.iter().flat_map(|d| d.3.iter().cloned()).chain([0.0, 1.0]));
        // One series per n_c, against log10 kn.
        let per_nc = |y: fn(&PerNc) -> &Vec<f64>, style: Style| -> Vec<Series> {
            data.iter()
                .enumerate()
                .map(|(k, d)| Series { label: &d.0, x: &d.1, y: y(d), err: &[], color: colors[k % 3], style })
                .collect()
        };
        let figs = vec![
            XyFigure {
                axes: Axes {
                    title: "LAMMPS cost",
                    x_label: "log10 kn",
                    y_label: "log10 (s per time unit)",
                    x: xr,
                    y: cr,
                },
                series: per_nc(|d| &d.2, Style::Line),
                hlines: vec![],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperLeft,
            },
            XyFigure {
                axes: Axes {
                    title: "LAMMPS profile against the native engine",
                    x_label: "log10 kn",
                    y_label: "chi2 per bin",
                    x: xr,
                    y: (0.0, chr.1),
                },
                series: per_nc(|d| &d.3, Style::Points),
                hlines: vec![1.0],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperRight,
            },
        ];
        both(out, "tradeoff_lammps", (1300, 520), &Panels { panels: figs })?;
    }
    let met: Vec<&Entry> = es.iter().filter(|e| e.study == "methods").collect();
    if !met.is_empty() {
        let pick = |l: &str| -> (Vec<f64>, Vec<f64>) {
            met.iter()
                .filter(|e| e.label == l)
                .map(|e| (e.n.unwrap_or(0) as f64, e.wall_seconds_per_time_unit.unwrap_or(f64::NAN).log10()))
                .unzip()
        };
        let (nx, ny) = pick("native");
        let (lx, ly) = pick("lammps");
        let all: Vec<f64> = ny.iter().chain(&ly).cloned().filter(|v| v.is_finite()).collect();
        let (lo, hi) = padded_range(all.iter().cloned(), 0.3);
        let xmax = nx.iter().cloned().fold(1.0, f64::max) * 1.08;
        both(
            out,
            "tradeoff_methods",
            (900, 600),
            &XyFigure {
                axes: Axes {
                    title: "Event-driven against soft-disk DEM",
                    x_label: "N",
                    y_label: "log10 (wall s per time unit)",
                    x: (0.0, xmax),
                    y: (lo, hi),
                },
                series: vec![
                    Series {
                        label: "granclust (event-driven)",
                        x: &nx,
                        y: &ny,
                        err: &[],
                        color: BLUE,
                        style: Style::Line,
                    },
                    Series { label: "LAMMPS gran/hooke", x: &lx, y: &ly, err: &[], color: RED, style: Style::Dashed },
                ],
                hlines: vec![],
                vlines: vec![],
                log_x: false,
                legend: Legend::LowerRight,
            },
        )?;
    }
    let pro: Vec<&Entry> = es.iter().filter(|e| e.study == "production").collect();
    if !pro.is_empty() {
        let x: Vec<f64> = pro.iter().map(|e| e.production.unwrap_or(f64::NAN).log10()).collect();
        let rel = |f: fn(&Entry) -> Option<(f64, f64)>| -> Vec<f64> {
            pro.iter().map(|e| f(e).map_or(f64::NAN, |(v, er)| (er / v).log10())).collect()
        };
        let yn = rel(|e| e.n_max_over_nc);
        let ys = rel(|e| e.sigma_over_r);
        // T^(-1/2) through the longest run's σ error.
        let last = x.len() - 1;
        let guide: Vec<f64> = x.iter().map(|&t| ys[last] - 0.5 * (t - x[last])).collect();
        let all: Vec<f64> = yn.iter().chain(&ys).chain(&guide).cloned().filter(|v| v.is_finite()).collect();
        let (lo, hi) = padded_range(all.iter().cloned(), 0.2);
        both(
            out,
            "tradeoff_production",
            (900, 600),
            &XyFigure {
                axes: Axes {
                    title: "Error bars against production time",
                    x_label: "log10 production",
                    y_label: "log10 relative error",
                    x: (x[0] - 0.2, x[last] + 0.2),
                    y: (lo, hi),
                },
                series: vec![
                    Series { label: "n_max / n_c", x: &x, y: &yn, err: &[], color: BLUE, style: Style::Points },
                    Series { label: "sigma / R", x: &x, y: &ys, err: &[], color: RED, style: Style::Points },
                    Series { label: "T^(-1/2)", x: &x, y: &guide, err: &[], color: GREEN, style: Style::Dashed },
                ],
                hlines: vec![-2.0],
                vlines: vec![],
                log_x: false,
                legend: Legend::UpperRight,
            },
        )?;
    }
    Ok(())
}
