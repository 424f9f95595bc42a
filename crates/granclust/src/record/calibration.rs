//! `calibration.toml`: the measurements the planner predicts from (native collisions and
//! seconds per time unit against N, inelastic collapse, the centre of mass's relaxation time
//! and the error bars runs reported, the TC model's accuracy cost, LAMMPS's cost per
//! atom-step): the embedded set (`data/calibration.toml`), files written by
//! `plan --calibrate`, and their merge.

use crate::error::{Result, ResultExt};
use crate::scene::{Container, Scene, Wall};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The calibration shipped with granclust (`data/calibration.toml`: the default scene).
pub const EMBEDDED_CALIBRATION: &str = include_str!("../../../../data/calibration.toml");

/// The `format` value of a calibration file.
pub const FORMAT: &str = "granclust-calibration";

/// The system the points were measured on: everything that sets the cost but N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct System {
    /// Container radius R (in d).
    pub radius: f64,
    /// Disk diameter d.
    pub diameter: f64,
    /// Disk mass m.
    pub mass: f64,
    /// Normal restitution ε.
    pub restitution: f64,
    /// Thermal wall temperature T0.
    pub wall_temperature: f64,
}

impl System {
    /// The system of a scene; `None` for a scene the planner does not model (a periodic box
    /// or an elastic wall: no thermal-wall cluster).
    pub fn of(scene: &Scene) -> Option<System> {
        let Container::Circle { radius } = scene.container else { return None };
        let Some(Wall::Thermal { temperature }) = scene.wall else { return None };
        let p = &scene.particles;
        Some(System {
            radius,
            diameter: p.diameter,
            mass: p.mass,
            restitution: scene.collisions.restitution,
            wall_temperature: temperature,
        })
    }

    /// The first key in which `other` differs from this system: (scene key, this value, other).
    pub fn first_difference(&self, other: &System) -> Option<(&'static str, f64, f64)> {
        [
            ("container.radius", self.radius, other.radius),
            ("particles.diameter", self.diameter, other.diameter),
            ("particles.mass", self.mass, other.mass),
            ("collisions.restitution", self.restitution, other.restitution),
            ("wall.temperature", self.wall_temperature, other.wall_temperature),
        ]
        .into_iter()
        .find(|&(_, a, b)| (a - b).abs() > 1e-12 * a.abs().max(b.abs()))
    }
}

/// Native cost of the formed cluster at one N and t_c.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NativePoint {
    /// N.
    pub n: usize,
    /// TC duration t_c (0: no TC model).
    pub tc: f64,
    /// Pair collisions per simulated time unit.
    pub collisions_per_time_unit: f64,
    /// Wall-clock seconds per simulated time unit, when timed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_seconds_per_time_unit: Option<f64>,
    /// Fraction of the pair collisions the TC model made elastic (t_c > 0), when counted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elastic_fraction: Option<f64>,
    /// Where the numbers come from.
    pub source: String,
}

/// The TC model's bias on one quantity as a law in the fraction x of collisions it makes
/// elastic: (with TC − without)/without = β·x, fitted through the origin to paired ensembles
/// at several t_c from the same formed clusters (docs/validation/close-packed.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TcBiasLaw {
    /// The quantity (`n_max_over_nc`, `sigma_over_R`).
    pub quantity: String,
    /// The N it was measured at.
    pub n: usize,
    /// β.
    pub slope_per_elastic_fraction: f64,
    /// Its one-sigma error (Birge-scaled).
    pub slope_error: f64,
    /// The largest elastic fraction measured: the law is not carried beyond it.
    pub elastic_fraction_max: f64,
    /// Where the numbers come from.
    pub source: String,
}

impl TcBiasLaw {
    /// The bias bounded as the cross-check's model errors are, (|β| + 2σ_β)·x.
    pub fn bound(&self, elastic_fraction: f64) -> f64 {
        (self.slope_per_elastic_fraction.abs() + 2.0 * self.slope_error) * elastic_fraction
    }
}

/// An N (and t_c) at which the engine stopped with inelastic collapse.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollapsePoint {
    /// N.
    pub n: usize,
    /// t_c (0: no TC model).
    pub tc: f64,
    /// Simulated time of the collapse from the lattice (the scene's start).
    pub time: f64,
    /// Where it was seen.
    pub source: String,
}

/// The wandering's relaxation time and the error bars a run of known length reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RelaxationPoint {
    /// N.
    pub n: usize,
    /// h/k, the e-folding time of the centre of mass's autocorrelation.
    pub relaxation_time: f64,
    /// Production (all seeds together) the errors below belong to.
    pub production: f64,
    /// Relative error of σ/R reported.
    pub sigma_relative_error: f64,
    /// Relative error of n_max/n_c (centre-of-mass frame) reported.
    pub n_max_relative_error: f64,
    /// Where the numbers come from.
    pub source: String,
}

/// The TC model's accuracy cost on one quantity: its relative difference from the plain
/// engine on the same start, and that difference's error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TcAccuracyPoint {
    /// N.
    pub n: usize,
    /// t_c.
    pub tc: f64,
    /// The quantity (`n_max_over_nc`, `sigma_over_R`).
    pub quantity: String,
    /// (with TC − without) / without.
    pub relative_difference: f64,
    /// Its one-sigma error.
    pub relative_error: f64,
    /// Production of each of the two runs.
    pub production: f64,
    /// Where the numbers come from.
    pub source: String,
}

impl TcAccuracyPoint {
    /// The accuracy cost bounded the way the cross-check's model errors are: |d| + 2σ_d.
    pub fn bound(&self) -> f64 {
        self.relative_difference.abs() + 2.0 * self.relative_error
    }
}

/// LAMMPS's cost at one N, stiffness, resolution and rank count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LammpsPoint {
    /// N.
    pub n: usize,
    /// Normal stiffness kn.
    pub kn: f64,
    /// Steps per contact n_c.
    pub steps_per_contact: f64,
    /// MPI ranks.
    pub ranks: u32,
    /// Wall-clock ns per atom-step.
    pub ns_per_atom_step: f64,
    /// Where the number comes from.
    pub source: String,
}

/// A calibration: the measured points of one system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// Always [`FORMAT`].
    pub format: String,
    /// The system measured.
    pub system: System,
    /// Native cost points.
    #[serde(default)]
    pub native: Vec<NativePoint>,
    /// Collapses seen.
    #[serde(default)]
    pub collapse: Vec<CollapsePoint>,
    /// Relaxation times and reported errors.
    #[serde(default)]
    pub relaxation: Vec<RelaxationPoint>,
    /// LAMMPS cost points.
    #[serde(default)]
    pub lammps: Vec<LammpsPoint>,
    /// The TC model's measured accuracy cost.
    #[serde(default)]
    pub tc_accuracy: Vec<TcAccuracyPoint>,
    /// The TC model's bias laws in its elastic fraction.
    #[serde(default)]
    pub tc_bias: Vec<TcBiasLaw>,
}

impl Calibration {
    /// The embedded calibration with LAMMPS's measured costs.
    pub fn embedded() -> Calibration {
        // Parsed once per process: every run's summary and every Slurm task's time limit asks
        // for a prediction, and a sweep of thousands of runs would parse it thousands of times.
        static EMBEDDED: std::sync::OnceLock<Calibration> = std::sync::OnceLock::new();
        EMBEDDED
            .get_or_init(|| {
                // Every LAMMPS point is a run of 10 time units from a formed cluster
                // (docs/validation/dem-cost.md, "Why runs of 10 time units").
                Calibration::parse(EMBEDDED_CALIBRATION, "the embedded calibration")
                    .expect("valid embedded calibration")
            })
            .clone()
    }

    /// Parses calibration TOML; `origin` names it in errors.
    pub fn parse(text: &str, origin: &str) -> Result<Calibration> {
        let c: Calibration = toml::from_str(text)
            .map_err(|e| crate::damaged!("{origin}: not a granclust calibration: {}", e.message()))?;
        if c.format != FORMAT {
            crate::fail!("{origin}: key `format` = {:?}: allowed: {FORMAT:?}", c.format);
        }
        let bad = |what: &str, n: usize, key: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                crate::fail!("{origin}: {what} point at n = {n}: key `{key}` = {v}: allowed: a positive number")
            }
        };
        for p in &c.native {
            bad("native", p.n, "collisions_per_time_unit", p.collisions_per_time_unit)?;
            if let Some(s) = p.wall_seconds_per_time_unit {
                bad("native", p.n, "wall_seconds_per_time_unit", s)?;
            }
        }
        for p in &c.relaxation {
            bad("relaxation", p.n, "relaxation_time", p.relaxation_time)?;
            bad("relaxation", p.n, "production", p.production)?;
            bad("relaxation", p.n, "sigma_relative_error", p.sigma_relative_error)?;
            bad("relaxation", p.n, "n_max_relative_error", p.n_max_relative_error)?;
        }
        for p in &c.lammps {
            bad("lammps", p.n, "ns_per_atom_step", p.ns_per_atom_step)?;
        }
        for l in &c.tc_bias {
            bad("tc_bias", l.n, "elastic_fraction_max", l.elastic_fraction_max)?;
            bad("tc_bias", l.n, "slope_error", l.slope_error)?;
            if !l.slope_per_elastic_fraction.is_finite()
                || !["n_max_over_nc", "sigma_over_R"].contains(&l.quantity.as_str())
            {
                crate::fail!(
                    "{origin}: tc_bias law at n = {}: keys `slope_per_elastic_fraction` = {} and `quantity` = {:?}: allowed: a finite number, \"n_max_over_nc\" or \"sigma_over_R\"",
                    l.n,
                    l.slope_per_elastic_fraction,
                    l.quantity
                );
            }
        }
        for p in &c.native {
            if let Some(x) = p.elastic_fraction.filter(|x| !(x.is_finite() && (0.0..=1.0).contains(x))) {
                crate::fail!(
                    "{origin}: native point at n = {}: key `elastic_fraction` = {x}: allowed: a fraction in [0, 1]",
                    p.n
                );
            }
        }
        for p in &c.tc_accuracy {
            bad("tc_accuracy", p.n, "tc", p.tc)?;
            bad("tc_accuracy", p.n, "relative_error", p.relative_error)?;
            if !p.relative_difference.is_finite() {
                crate::fail!(
                    "{origin}: tc_accuracy point at n = {}: key `relative_difference` = {}: allowed: a finite number",
                    p.n,
                    p.relative_difference
                );
            }
            if !["n_max_over_nc", "sigma_over_R"].contains(&p.quantity.as_str()) {
                crate::fail!(
                    "{origin}: tc_accuracy point at n = {}: key `quantity` = {:?}: allowed: \"n_max_over_nc\", \"sigma_over_R\"",
                    p.n,
                    p.quantity
                );
            }
        }
        Ok(c)
    }

    /// The embedded calibration with the given files (`plan --calibrate` output) merged onto it,
    /// in order.
    pub fn embedded_with(files: &[std::path::PathBuf]) -> Result<Calibration> {
        let mut c = Calibration::embedded();
        for f in files {
            c = c.merged(Calibration::read(f)?, &f.display().to_string())?;
        }
        Ok(c)
    }

    /// Reads a calibration file.
    pub fn read(path: &Path) -> Result<Calibration> {
        let text = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
        Calibration::parse(&text, &path.display().to_string())
    }

    /// TOML text of this calibration.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a calibration serialises")
    }

    /// This calibration with `other`'s points added; a point of `other` replaces one of this
    /// at the same N (and t_c, or kn, n_c and ranks). Both must be of one system.
    pub fn merged(mut self, other: Calibration, origin: &str) -> Result<Calibration> {
        if let Some((key, a, b)) = self.system.first_difference(&other.system) {
            crate::fail!(
                "{origin}: measured with {key} = {b}, the calibration it extends has {a}: one system per calibration"
            );
        }
        put(&mut self.native, other.native, |a, b| a.n == b.n && a.tc == b.tc);
        put(&mut self.collapse, other.collapse, |a, b| a.n == b.n && a.tc == b.tc);
        put(&mut self.relaxation, other.relaxation, |a, b| a.n == b.n);
        put(&mut self.tc_accuracy, other.tc_accuracy, |a, b| a.n == b.n && a.tc == b.tc && a.quantity == b.quantity);
        put(&mut self.tc_bias, other.tc_bias, |a, b| a.quantity == b.quantity);
        put(&mut self.lammps, other.lammps, same_lammps_point);
        Ok(self)
    }
}

/// Adds `new`'s points to `v`, each replacing those of `v` it is the same point as.
fn put<T>(v: &mut Vec<T>, new: Vec<T>, same: impl Fn(&T, &T) -> bool) {
    for p in new {
        v.retain(|q| !same(q, &p));
        v.push(p);
    }
}

/// Two LAMMPS cost points of one deck (kn, n_c), N and rank count.
fn same_lammps_point(a: &LammpsPoint, b: &LammpsPoint) -> bool {
    a.n == b.n && a.kn == b.kn && a.steps_per_contact == b.steps_per_contact && a.ranks == b.ranks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_calibration_holds_the_documented_measurements() {
        let c = Calibration::embedded();
        assert_eq!(c.system, System::of(&Scene::default_scene()).unwrap());
        // The N = 2761 point of plan --calibrate.
        let p = c.native.iter().find(|p| p.n == 2761).unwrap();
        assert_eq!((p.collisions_per_time_unit, p.wall_seconds_per_time_unit), (1150.1, Some(1.2992e-3)));
        // LAMMPS: each of the four decks at each N on 1 and 2 ranks, once; kn = 1e4, n_c = 25
        // at N = 30 000 on two ranks is its run's 15.38 s of run loops over 30 000 atoms ×
        // 11 250 steps.
        assert_eq!(c.lammps.len(), 4 * 6 * 2);
        for kn in [1e4, 1e5] {
            for nc in [25.0, 50.0] {
                for n in [6000, 8000, 10000, 15000, 20000, 30000] {
                    for ranks in [1, 2] {
                        let at = |p: &&LammpsPoint| (p.n, p.kn, p.steps_per_contact, p.ranks) == (n, kn, nc, ranks);
                        assert_eq!(c.lammps.iter().filter(at).count(), 1, "kn {kn}, n_c {nc}, N {n}, {ranks} rank(s)");
                    }
                }
            }
        }
        let l = c.lammps.iter().find(|p| (p.n, p.kn, p.steps_per_contact, p.ranks) == (30000, 1e4, 25.0, 2)).unwrap();
        approx::assert_relative_eq!(l.ns_per_atom_step, 15.38e9 / (30000.0 * 11250.0), max_relative = 1e-3);
        // The TC model at N = 12 000 and 15 000 from the lattice, past the plain engine's
        // collapse (docs/validation/close-packed.md): the formed cluster's collision rate over the run's
        // collisions per second (1.840e6 and 1.8074e6 s⁻¹).
        let tc = c.native.iter().find(|p| p.n == 12000 && p.tc == 1e-4).unwrap();
        assert_eq!((tc.collisions_per_time_unit, tc.wall_seconds_per_time_unit), (290704.3, Some(0.1580)));
        approx::assert_relative_eq!(290704.3 / 1.840e6, 0.1580, max_relative = 1e-3);
        let tc = c.native.iter().find(|p| p.n == 15000 && p.tc == 1e-4).unwrap();
        assert_eq!((tc.collisions_per_time_unit, tc.wall_seconds_per_time_unit), (709604.6, Some(0.39261)));
        approx::assert_relative_eq!(709604.6 / 1.8074e6, 0.39261, max_relative = 1e-3);
        // And at N = 20 000: the production's collision rate over the run's collisions per
        // second (1.646e6 / 1.262e6 s⁻¹).
        let tc = c.native.iter().find(|p| p.n == 20000 && p.tc == 1e-4).unwrap();
        assert_eq!((tc.collisions_per_time_unit, tc.wall_seconds_per_time_unit), (1.646e6, Some(1.304)));
        // And at N = 30 000 (5.6371e6 / 1.198e6 s⁻¹), the largest N the TC model has run.
        let tc = c.native.iter().find(|p| p.n == 30000 && p.tc == 1e-4).unwrap();
        assert_eq!((tc.collisions_per_time_unit, tc.wall_seconds_per_time_unit), (5.6371e6, Some(4.7056)));
        approx::assert_relative_eq!(5.6371e6 / 1.198e6, 4.7056, max_relative = 1e-3);
        assert!(c.collapse.iter().any(|p| p.n == 12000 && p.tc == 0.0 && p.time == 1088.6));
        // The long same-start pair at N = 8000 (docs/validation/close-packed.md): the plain run collapsed
        // 17 355 time units from the lattice (2000 + 15 355), and the TC model's cost is
        // (TC − plain)/plain: σ/R 0.0456 against 0.0503, n_max/n_c 0.9914 against 0.9993.
        assert!(c.collapse.iter().any(|p| p.n == 8000 && p.tc == 0.0 && p.time == 2000.0 + 15355.0));
        let cost = |q: &str| c.tc_accuracy.iter().find(|a| a.n == 8000 && a.tc == 1e-4 && a.quantity == q).unwrap();
        approx::assert_relative_eq!(cost("sigma_over_R").relative_difference, 0.0456 / 0.0503 - 1.0, epsilon = 1e-3);
        approx::assert_relative_eq!(cost("n_max_over_nc").relative_difference, 0.9914 / 0.9993 - 1.0, epsilon = 1e-4);
        // Its error: the two bars in quadrature, relative (0.0090 and 0.0073 about ~0.995).
        approx::assert_relative_eq!(
            cost("n_max_over_nc").relative_error,
            0.0090f64.hypot(0.0073) / 0.9993,
            epsilon = 1e-4
        );
    }

    #[test]
    fn merging_replaces_points_at_the_same_n_and_refuses_another_system() {
        let base = Calibration::embedded();
        let mut new = base.clone();
        new.native = vec![NativePoint {
            n: 2761,
            tc: 0.0,
            collisions_per_time_unit: 1200.0,
            wall_seconds_per_time_unit: None,
            elastic_fraction: None,
            source: "test".into(),
        }];
        new.collapse.clear();
        new.relaxation.clear();
        new.lammps.clear();
        let m = base.clone().merged(new.clone(), "new").unwrap();
        assert_eq!(m.native.len(), base.native.len());
        assert_eq!(m.native.iter().find(|p| p.n == 2761).unwrap().collisions_per_time_unit, 1200.0);
        new.system.restitution = 0.9;
        let e = base.merged(new, "new.toml").unwrap_err().to_string();
        assert!(e.contains("collisions.restitution = 0.9") && e.contains("0.888"), "{e}");
    }

    #[test]
    fn a_bad_calibration_is_refused_naming_the_key() {
        let text =
            EMBEDDED_CALIBRATION.replacen("collisions_per_time_unit = 11.567", "collisions_per_time_unit = -1.0", 1);
        assert_ne!(text, EMBEDDED_CALIBRATION);
        let e = Calibration::parse(&text, "c.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "c.toml: native point at n = 500: key `collisions_per_time_unit` = -1: allowed: a positive number"
        );
        let e = Calibration::parse("format = \"x\"\n[system]\nradius = 1.0\ndiameter = 1.0\nmass = 1.0\nrestitution = 0.9\nwall_temperature = 1.0\n", "c.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("key `format` = \"x\""), "{e}");
        let text = EMBEDDED_CALIBRATION.replacen("quantity = \"n_max_over_nc\"", "quantity = \"T\"", 1);
        assert_ne!(text, EMBEDDED_CALIBRATION);
        let e = Calibration::parse(&text, "c.toml").unwrap_err().to_string();
        assert_eq!(
            e,
            "c.toml: tc_accuracy point at n = 8000: key `quantity` = \"T\": allowed: \"n_max_over_nc\", \"sigma_over_R\""
        );
    }
}
