//! `summary.json`: one typed record of a run, written by native and LAMMPS runs alike and read
//! by the analysis, sweeps, the cross-check and the trade-off study (a schema drift fails to
//! compile instead of silently). Summaries written by granclust 0.1.0 still load.

use crate::edmd::EventCounts;
use crate::error::{FormatError, Result};
use crate::observe::analysis::Analysis;
use crate::record::EngineKind;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// File name inside the run directory.
pub const FILE: &str = "summary.json";

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// It reached the end.
    Completed,
    /// The native engine stopped on inelastic collapse.
    InelasticCollapse,
    /// It failed (the error says why).
    Failed,
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Status::Completed => "completed",
            Status::InelasticCollapse => "inelastic_collapse",
            Status::Failed => "failed",
        })
    }
}

/// What LAMMPS was asked to do (LAMMPS runs only).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LammpsInfo {
    /// The `lmp` binary.
    pub binary: String,
    /// Hookean stiffness.
    pub kn: f64,
    /// Normal damping.
    pub gamma_n: f64,
    /// Binary contact time t_c.
    pub contact_time: f64,
    /// Time step t_c/n_c.
    pub dt: f64,
    /// Steps asked for (warm-up and production).
    pub steps: u64,
    /// Typical peak overlap of a thermal head-on pair, in d.
    pub typical_overlap_over_d: f64,
    /// Whether the wall is a Langevin layer (false: exact re-draws).
    pub thermostat_layer: bool,
    /// Seconds inside LAMMPS's run loops ("Loop time"), when its log says.
    pub loop_seconds: Option<f64>,
    /// Warnings about the deck (soft or coarse contacts).
    #[serde(default)]
    pub warnings: Vec<String>,
    /// MPI ranks LAMMPS ran on (1: serial; absent in files written before ranks existed).
    #[serde(default = "one_rank")]
    pub ranks: u32,
    /// Nanoseconds of LAMMPS's run loops per atom and time step, times the ranks (the cost
    /// in core time; divide by the ranks for wall time), when its log gives the loop time.
    #[serde(default)]
    pub core_ns_per_atom_step: Option<f64>,
    /// Segments the run took: 1, plus one per `lammps-run --resume` after a stop or a kill.
    #[serde(default = "one_rank")]
    pub segments: u32,
    /// What the exact thermal wall did over the production run (exact wall, last segment).
    #[serde(default)]
    pub exact_wall: Option<ExactWallStats>,
}

/// The exact thermal wall's production statistics, summed over the ranks: how often disks
/// were re-drawn and with what energy, and how far beyond R − d/2 they got before the Python
/// fix saw them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExactWallStats {
    /// Simulated time covered.
    pub time: f64,
    /// Velocities re-drawn.
    pub hits: u64,
    /// Re-draws per time unit.
    pub hits_per_time_unit: f64,
    /// Mean kinetic energy of a disk arriving at the wall.
    pub mean_kinetic_energy_in: f64,
    /// Mean kinetic energy it leaves with (the flux-weighted Maxwellian's: (3/2) T0 in 2D).
    pub mean_kinetic_energy_out: f64,
    /// Mean distance beyond R − d/2 at the re-draw, in d.
    pub mean_overshoot_over_d: f64,
    /// Largest such distance, in d.
    pub max_overshoot_over_d: f64,
    /// Re-drawn disks followed until they were back inside R − d/2 (sampled).
    #[serde(default)]
    pub departures: u64,
    /// Their mean kinetic energy there: what the gas receives ((3/2) T0 for a hard thermal
    /// wall, 2D flux-weighted Maxwellian).
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub mean_kinetic_energy_departing: f64,
    /// KS p-value of their inward normal speeds against the Rayleigh law
    /// F(v) = 1 − exp(−m v²/2T0) (the flux-weighted Maxwellian's normal part).
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub departing_normal_ks_p_value: f64,
    /// KS p-value of their tangential speeds against Normal(0, T0/m).
    #[serde(default = "nan", deserialize_with = "crate::io::json::nan_if_null")]
    pub departing_tangential_ks_p_value: f64,
    /// Seconds spent in the Python wall over the last LAMMPS segment (warm-up and production
    /// calls; on several ranks the slowest rank's), timed inside the function.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub python_seconds: Option<f64>,
    /// Its share of that segment's LAMMPS loop time (run loops, "Loop time" in log.lammps).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub python_share_of_loop: Option<f64>,
    /// The temperature the wall's random stream realised over the production run, in T0:
    /// mean kinetic energy out / ((3/2) T0), the 2D flux-weighted Maxwellian's mean
    /// (`with_realized_temperature`). A finite number of draws puts it off 1 by about its error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "realized_wall_temperature_over_T0")]
    pub realized_wall_temperature_over_t0: Option<f64>,
    /// Its standard error, √(1/(1.5 hits)): the energy out of one re-draw has variance
    /// (3/2) T0² (T0² from the normal part's exponential energy, T0²/2 from the tangential).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[serde(rename = "realized_wall_temperature_over_T0_error")]
    pub realized_wall_temperature_over_t0_error: Option<f64>,
}

/// Invariant checks made during a run (`summary.json`'s `checks`).
#[derive(Debug, Default, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Checks {
    /// How many checks ran.
    pub count: u64,
    /// Largest overlap of two disks, in d.
    pub max_overlap_over_d: f64,
    /// Largest distance of a centre beyond R − d/2, in d (0 for LAMMPS runs, which are not
    /// checked against the hard wall).
    #[serde(default)]
    pub max_wall_excess_over_d: f64,
    /// Largest |ΔKE − injected + dissipated| relative to the largest of them.
    #[serde(default)]
    pub max_energy_budget_residual: f64,
}

/// The smallest gaps a run's disks came to (`summary.json`'s `precision`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Precision {
    /// Scans of the gaps (time-series rows with enough collisions since the last).
    pub checks: u64,
    /// Smallest gap of any pair at any check, in ulps of the pair's largest coordinate.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub smallest_gap_ulps: f64,
    /// Smallest over the checks of the 1st percentile (over disks) of the nearest-neighbour gap, in ulps.
    #[serde(deserialize_with = "crate::io::json::nan_if_null")]
    pub smallest_first_percentile_gap_ulps: f64,
    /// The threshold of the warning, in ulps (`run::precision::WARN_GAP_ULPS`).
    pub warn_below_ulps: f64,
    /// Simulated time of the first check whose 1st percentile fell below the threshold.
    pub warning_time: Option<f64>,
    /// The steady core's gap the hydrostatic theory predicts, in d (thermal wall, no TC).
    #[serde(default)]
    pub predicted_core_gap_over_d: Option<f64>,
    /// The same in ulps of the core's outer coordinates.
    #[serde(default)]
    pub predicted_core_gap_ulps: Option<f64>,
}

fn nan() -> f64 {
    f64::NAN
}

/// Departing (normal, tangential) speeds of the exact wall's sample file, one pair per line.
pub fn read_departures(path: &std::path::Path) -> Vec<(f64, f64)> {
    std::fs::read_to_string(path)
        .map(|t| {
            t.lines()
                .filter_map(|l| {
                    let mut w = l.split_whitespace().map(str::parse::<f64>);
                    match (w.next(), w.next()) {
                        (Some(Ok(a)), Some(Ok(b))) => Some((a, b)),
                        _ => None,
                    }
                })
                .collect()
        })
        .unwrap_or_default()
}

impl ExactWallStats {
    /// Adds what the departing disks' sample says, for a wall at temperature `t0` and disks of
    /// mass `m`: their mean kinetic energy and the two KS p-values.
    pub fn with_departures(mut self, deps: &[(f64, f64)], t0: f64, m: f64) -> ExactWallStats {
        use crate::observe::com::{ks_pvalue, ks_statistic_against, normal_cdf};
        self.departures = deps.len() as u64;
        if deps.is_empty() {
            return self;
        }
        let k = deps.len() as f64;
        self.mean_kinetic_energy_departing = deps.iter().map(|(a, b)| 0.5 * m * (a * a + b * b)).sum::<f64>() / k;
        let vn: Vec<f64> = deps.iter().map(|d| d.0).collect();
        let vt: Vec<f64> = deps.iter().map(|d| d.1).collect();
        let s = (t0 / m).sqrt();
        let rayleigh = |v: f64| if v <= 0.0 { 0.0 } else { 1.0 - (-0.5 * (v / s).powi(2)).exp() };
        self.departing_normal_ks_p_value = ks_pvalue(ks_statistic_against(&vn, rayleigh), k);
        self.departing_tangential_ks_p_value = ks_pvalue(ks_statistic_against(&vt, |v| normal_cdf(v / s)), k);
        self
    }

    /// Adds the wall's realised temperature for a wall at `t0`: the mean energy a re-draw gave,
    /// over the flux-weighted Maxwellian's (3/2) T0 (2D: normal energy exponential with mean
    /// T0, tangential T0/2). For hard disks with constant restitution every temperature of the
    /// steady state is proportional to the wall's (velocities scale as √T0, times as 1/√T0),
    /// so a run's T/T0 carries this ratio: the cross-check's wall comparisons divide it out
    /// (compare::wall_runs).
    pub fn with_realized_temperature(mut self, t0: f64) -> ExactWallStats {
        if self.hits > 0 && self.mean_kinetic_energy_out.is_finite() && t0 > 0.0 {
            self.realized_wall_temperature_over_t0 = Some(self.mean_kinetic_energy_out / (1.5 * t0));
            self.realized_wall_temperature_over_t0_error = Some((1.0 / (1.5 * self.hits as f64)).sqrt());
        }
        self
    }

    /// Reads the deck's one-line JSON (keys calls, hits, ke_in, ke_out, over_sum, over_max,
    /// seconds, time); `None` when the file is missing or holds no production time.
    pub fn read(path: &std::path::Path) -> Option<ExactWallStats> {
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
        let f = |k: &str| v.get(k).and_then(|x| x.as_f64());
        let (time, hits) = (f("time")?, f("hits")?);
        (time > 0.0).then(|| {
            let per = |x: f64| if hits > 0.0 { x / hits } else { f64::NAN };
            ExactWallStats {
                time,
                hits: hits as u64,
                hits_per_time_unit: hits / time,
                mean_kinetic_energy_in: per(f("ke_in").unwrap_or(f64::NAN)),
                mean_kinetic_energy_out: per(f("ke_out").unwrap_or(f64::NAN)),
                mean_overshoot_over_d: per(f("over_sum").unwrap_or(f64::NAN)),
                max_overshoot_over_d: f("over_max").unwrap_or(f64::NAN),
                departures: 0,
                mean_kinetic_energy_departing: f64::NAN,
                departing_normal_ks_p_value: f64::NAN,
                departing_tangential_ks_p_value: f64::NAN,
                python_seconds: f("seconds"),
                python_share_of_loop: None,
                realized_wall_temperature_over_t0: None,
                realized_wall_temperature_over_t0_error: None,
            }
        })
    }
}

/// 1 (the default of `ranks` and `segments` in files written before they existed).
fn one_rank() -> u32 {
    1
}

/// Everything `summary.json` holds. Native-only and LAMMPS-only fields are `None` for the
/// other engine (and absent from its file); analysis fields appear once the run is analysed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How it ended.
    pub status: Status,
    /// The error that ended it, if any.
    pub error: Option<String>,
    /// Which simulator.
    #[serde(default = "native")]
    pub engine: EngineKind,
    /// granclust version that wrote it.
    pub crate_version: String,
    /// The run's identity, 16 hex digits ([`super::identity::run_id`]): a digest of the
    /// version, engine, ranks and scene, so equal ids write equal files. The snapshot header
    /// carries its low 32 bits. Absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run_id: Option<String>,
    /// The data files the run wrote (`timeseries.csv`, `snapshots.bin`, the state file): bytes
    /// and CRC-32 of each, checked by every reader, so files of two runs are never read as one.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub files: std::collections::BTreeMap<String, super::identity::FileRecord>,
    /// The scene as run.
    pub scene: Scene,
    /// The RNG seed.
    pub seed: u64,
    /// Disks.
    pub n: usize,
    /// Executed events by kind (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub events: Option<EventCounts>,
    /// Pair collisions (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collisions: Option<u64>,
    /// Wall hits (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_hits: Option<u64>,
    /// Cell crossings (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell_crossings: Option<u64>,
    /// How the engine found collision candidates, `cells` or `lists` (native): the mode
    /// `engine.neighbours = "auto"` took. Absent in files written before it existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbours: Option<String>,
    /// Simulated time reached.
    pub simulated_time: f64,
    /// The scene's warm-up.
    #[serde(default)]
    pub warmup_time: f64,
    /// The scene's production time.
    #[serde(default)]
    pub production_time: f64,
    /// Snapshots written.
    pub snapshots_written: u64,
    /// Whether a LAMMPS dump ended inside a frame (that frame was dropped).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub snapshots_truncated: bool,
    /// Kinetic energy at t = 0 (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinetic_energy_initial: Option<f64>,
    /// Kinetic energy at the end (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kinetic_energy_final: Option<f64>,
    /// Energy injected by the wall (or the thermostat).
    pub energy_injected: f64,
    /// Energy dissipated by collisions (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_dissipated: Option<f64>,
    /// (ΔKE − injected + dissipated) relative to the largest of them (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_budget_residual: Option<f64>,
    /// Collisions the TC model made elastic (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tc_elastic_collisions: Option<u64>,
    /// Invariant checks (native) or the largest overlap LAMMPS showed.
    #[serde(default)]
    pub checks: Option<Checks>,
    /// How close the disks came to the resolution of f64 positions (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub precision: Option<Precision>,
    /// The LAMMPS deck's parameters (LAMMPS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lammps: Option<LammpsInfo>,
    /// Wall-clock seconds of the simulation (summed over resumed sessions).
    pub wall_clock_seconds: Option<f64>,
    /// Wall-clock seconds the planner predicted for this run before it started (`granclust
    /// plan`'s cost model with the embedded calibration; absent where it has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predicted_wall_clock_seconds: Option<f64>,
    /// Pair collisions per wall-clock second (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collisions_per_second: Option<f64>,
    /// Events per wall-clock second (native).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub events_per_second: Option<f64>,
    /// Simulated time per wall-clock second.
    pub simulated_time_per_wall_second: Option<f64>,
    /// Wall-clock seconds per simulated time unit.
    #[serde(default)]
    pub wall_seconds_per_time_unit: Option<f64>,
    /// n_max/n_c about the box centre (analysis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_max_over_nc: Option<f64>,
    /// Its error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_max_over_nc_error: Option<f64>,
    /// σ/R of the centre of mass (analysis).
    #[serde(rename = "sigma_over_R", default, skip_serializing_if = "Option::is_none")]
    pub sigma_over_r: Option<f64>,
    /// Its error.
    #[serde(rename = "sigma_over_R_error", default, skip_serializing_if = "Option::is_none")]
    pub sigma_over_r_error: Option<f64>,
    /// The relaxation time h/k (analysis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation_time: Option<f64>,
    /// Its error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relaxation_time_error: Option<f64>,
    /// The whole analysis without its long tables (profile, PDF, autocorrelation: those are
    /// in the CSVs).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<Analysis>,
    /// granclust 0.1.0 wrote a LAMMPS run's largest overlap here; read into `checks`.
    #[serde(default, skip_serializing)]
    max_overlap_over_d: Option<f64>,
}

fn native() -> EngineKind {
    EngineKind::Native
}

impl Summary {
    /// Records the run's identity (with its MPI `ranks`) and the data files it left in `dir`;
    /// called once, when the run has written them.
    pub fn seal(&mut self, dir: &Path, ranks: u32) -> Result<()> {
        self.run_id = Some(super::identity::run_id(self.engine, ranks.max(1), &self.scene));
        self.files = super::identity::record(dir)?;
        Ok(())
    }

    /// A summary with the fields every run has; the rest is filled in by whoever writes it.
    pub fn new(engine: EngineKind, scene: &Scene, status: Status, error: Option<String>) -> Summary {
        Summary {
            status,
            error,
            engine,
            crate_version: env!("CARGO_PKG_VERSION").to_string(),
            run_id: Some(super::identity::run_id(engine, 1, scene)),
            files: Default::default(),
            scene: scene.clone(),
            seed: scene.run.seed,
            n: scene.particles.n,
            events: None,
            collisions: None,
            wall_hits: None,
            cell_crossings: None,
            neighbours: None,
            simulated_time: 0.0,
            warmup_time: scene.run.warmup,
            production_time: scene.run.production,
            snapshots_written: 0,
            snapshots_truncated: false,
            kinetic_energy_initial: None,
            kinetic_energy_final: None,
            energy_injected: 0.0,
            energy_dissipated: None,
            energy_budget_residual: None,
            tc_elastic_collisions: None,
            checks: None,
            precision: None,
            lammps: None,
            wall_clock_seconds: None,
            predicted_wall_clock_seconds: None,
            collisions_per_second: None,
            events_per_second: None,
            simulated_time_per_wall_second: None,
            wall_seconds_per_time_unit: None,
            n_max_over_nc: None,
            n_max_over_nc_error: None,
            sigma_over_r: None,
            sigma_over_r_error: None,
            relaxation_time: None,
            relaxation_time_error: None,
            analysis: None,
            max_overlap_over_d: None,
        }
    }

    /// Sets the wall-clock cost fields from the seconds the simulation took.
    pub fn set_wall_clock(&mut self, seconds: f64) {
        let ok = seconds.is_finite() && seconds > 0.0;
        self.wall_clock_seconds = seconds.is_finite().then_some(seconds);
        self.simulated_time_per_wall_second = ok.then(|| self.simulated_time / seconds);
        self.wall_seconds_per_time_unit = (ok && self.simulated_time > 0.0).then(|| seconds / self.simulated_time);
        if let (true, Some(c)) = (ok, self.collisions) {
            self.collisions_per_second = Some(c as f64 / seconds);
        }
        if let (true, Some(e)) = (ok, self.events) {
            self.events_per_second = Some(e.total() as f64 / seconds);
        }
    }

    /// Records an analysis: the headline numbers at the top level, the rest under `analysis`.
    pub fn set_analysis(&mut self, an: &Analysis) {
        self.n_max_over_nc = Some(an.n_max_over_nc);
        self.n_max_over_nc_error = Some(an.n_max_over_nc_error);
        self.sigma_over_r = Some(an.com.sigma_over_r);
        self.sigma_over_r_error = Some(an.com.sigma_over_r_error);
        self.relaxation_time = Some(an.com.relaxation_time);
        self.relaxation_time_error = Some(an.com.relaxation_time_error);
        let mut compact = an.clone();
        compact.profile.clear();
        compact.com.pdf.clear();
        compact.com.acf.clear();
        if let Some(h) = compact.hexatic.as_mut() {
            h.profile.clear();
            h.series.clear();
        }
        self.analysis = Some(compact);
    }

    /// The largest overlap seen, in d (native checks, or LAMMPS's series).
    pub fn max_overlap_over_d(&self) -> Option<f64> {
        self.checks.map(|c| c.max_overlap_over_d)
    }

    /// Reads `dir/summary.json` (also as granclust 0.1.0 wrote it).
    pub fn read(dir: &Path) -> Result<Summary> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| FormatError::Io { path: path.clone(), error: e })?;
        Summary::from_json(&path, &text)
    }

    /// Parses summary text read from `path` (named in errors).
    pub fn from_json(path: &Path, text: &str) -> Result<Summary> {
        let value: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| FormatError::Corrupt { path: path.to_path_buf(), what: format!("not valid JSON: {e}") })?;
        if value.get("scene").is_none() {
            return Err(FormatError::Corrupt {
                path: path.to_path_buf(),
                what: "not a granclust run summary (no scene recorded)".into(),
            }
            .into());
        }
        let mut s: Summary = serde_json::from_value(value).map_err(|e| FormatError::Corrupt {
            path: path.to_path_buf(),
            what: format!("not a granclust run summary: {e}"),
        })?;
        if let (None, Some(m)) = (s.checks, s.max_overlap_over_d.take()) {
            s.checks = Some(Checks { max_overlap_over_d: m, ..Checks::default() });
        }
        Ok(s)
    }

    /// Writes `dir/summary.json` atomically.
    pub fn write(&self, dir: &Path) -> Result<()> {
        crate::io::atomic::write(&dir.join(FILE), serde_json::to_string_pretty(self)?.as_bytes())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};

    fn stats() -> ExactWallStats {
        ExactWallStats {
            time: 1.0,
            hits: 0,
            hits_per_time_unit: 0.0,
            mean_kinetic_energy_in: f64::NAN,
            mean_kinetic_energy_out: f64::NAN,
            mean_overshoot_over_d: f64::NAN,
            max_overshoot_over_d: f64::NAN,
            departures: 0,
            mean_kinetic_energy_departing: f64::NAN,
            departing_normal_ks_p_value: f64::NAN,
            departing_tangential_ks_p_value: f64::NAN,
            python_seconds: None,
            python_share_of_loop: None,
            realized_wall_temperature_over_t0: None,
            realized_wall_temperature_over_t0_error: None,
        }
    }

    #[test]
    fn the_realized_wall_temperature_is_the_mean_energy_out_over_three_halves_t0() {
        // Re-draws at T0/m = 1 and at 1.3: the realised temperature is their mean energy over
        // (3/2) T0, within 4 of its stated errors of the true one, and that error is the
        // spread √(Var E / k)/(1.5 T0) with Var E = (3/2) T0² measured from the draws.
        for (s2, t0) in [(1.0, 1.0), (1.3, 1.0), (2.0, 2.0)] {
            let k = 20_000;
            let d = draws(s2, k);
            let e: Vec<f64> = d.iter().map(|(a, b)| 0.5 * (a * a + b * b)).collect();
            let mean = e.iter().sum::<f64>() / k as f64;
            let var = e.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1) as f64;
            let mut w = stats();
            w.hits = k as u64;
            w.mean_kinetic_energy_out = mean;
            let w = w.with_realized_temperature(t0);
            let (t, err) =
                (w.realized_wall_temperature_over_t0.unwrap(), w.realized_wall_temperature_over_t0_error.unwrap());
            approx::assert_relative_eq!(t, mean / (1.5 * t0), max_relative = 1e-12);
            assert!((t - s2 / t0).abs() < 4.0 * err, "{t} {err}");
            approx::assert_relative_eq!(err, (var / k as f64).sqrt() / (1.5 * s2), max_relative = 0.05);
        }
        // No re-draws: nothing to say.
        assert!(stats().with_realized_temperature(1.0).realized_wall_temperature_over_t0.is_none());
    }

    /// Draws from the flux-weighted Maxwellian at T0/m = `s2` by inversion, as the deck does.
    fn draws(s2: f64, k: usize) -> Vec<(f64, f64)> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let normal = Normal::new(0.0, s2.sqrt()).unwrap();
        (0..k).map(|_| ((-2.0 * s2 * (1.0 - rng.r#gen::<f64>()).ln()).sqrt(), normal.sample(&mut rng))).collect()
    }

    #[test]
    fn departures_from_the_right_law_pass_and_from_a_hotter_one_fail() {
        let k = 5000;
        let ok = stats().with_departures(&draws(1.0, k), 1.0, 1.0);
        assert_eq!(ok.departures, k as u64);
        // Mean kinetic energy (3/2) T0 within 4σ (σ² = (3/2) T0² / k).
        assert!((ok.mean_kinetic_energy_departing - 1.5).abs() < 4.0 * (1.5 / k as f64).sqrt(), "{ok:?}");
        assert!(ok.departing_normal_ks_p_value > 1e-3 && ok.departing_tangential_ks_p_value > 1e-3, "{ok:?}");
        // A wall 30 % too hot: the largest CDF differences are 0.096 (Rayleigh) and 0.032
        // (Normal); with 4k samples the 5 % KS threshold is 1.36/√(4k) = 0.0096: both see it.
        let hot = stats().with_departures(&draws(1.3, 4 * k), 1.0, 1.0);
        assert!(hot.departing_normal_ks_p_value < 1e-3 && hot.departing_tangential_ks_p_value < 1e-3, "{hot:?}");
        // The sample file: one "vn vt" pair per line, anything else skipped.
        let dir = std::env::temp_dir().join(format!("granclust-departures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("d.txt");
        std::fs::write(&f, "1.5 -0.25\nnot a row\n0.5 2\n").unwrap();
        assert_eq!(read_departures(&f), vec![(1.5, -0.25), (0.5, 2.0)]);
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(read_departures(&dir.join("missing")).is_empty());
    }
}
