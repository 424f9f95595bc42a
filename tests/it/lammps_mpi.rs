//! LAMMPS on several MPI ranks through real `mpirun` (Open MPI, which Debian's `lammps`
//! brings): the same physics as one rank, the exact thermal wall with each rank re-drawing
//! only its own disks, and sweeps that ask Slurm for the ranks. Required like the other LAMMPS
//! tests under scripts/test.sh (GRANCLUST_REQUIRE_LAMMPS=1).

use crate::common::{bin, tmp};
use granclust::compare::compare;
use granclust::observe::analysis::Analysis;
use granclust::record::verdict::{Measured, Outcome};
use std::path::Path;

/// One multi-rank LAMMPS at a time in this test binary: two 2-rank runs on a 2-core machine
/// starve each other (the sweep's Slurm test takes it too).
static RANKS: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The lock on [`RANKS`], whatever an earlier test that held it did.
pub fn ranks_lock() -> std::sync::MutexGuard<'static, ()> {
    RANKS.lock().unwrap_or_else(|e| e.into_inner())
}

/// `lmp` and `mpirun` both present, or a skip (a failure under scripts/test.sh).
pub fn mpi_lammps() -> bool {
    let lmp = granclust::lammps::runner::find(None).is_ok();
    let mpirun = granclust::lammps::runner::on_path("mpirun").is_some();
    if lmp && mpirun {
        return true;
    }
    assert!(
        std::env::var_os("GRANCLUST_REQUIRE_LAMMPS").is_none(),
        "lmp found: {lmp}, mpirun found: {mpirun} (Debian's lammps package brings both)"
    );
    eprintln!("skipped: lmp or mpirun not found");
    false
}

/// `granclust lammps-run --np RANKS` of the default scene with `set` into `dir`; its analysis
/// and summary.
fn lammps_run(dir: &Path, ranks: u32, set: &[&str]) -> (Analysis, serde_json::Value) {
    let mut c = bin();
    c.arg("lammps-run").arg("--out").arg(dir).args(["--np", &ranks.to_string()]);
    for s in set {
        c.args(["--set", s]);
    }
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{ranks} ranks: {err}");
    eprintln!(
        "{ranks} rank(s): {}",
        err.lines().filter(|l| l.contains("rank(s)") || l.contains("time units in")).collect::<Vec<_>>().join("; ")
    );
    let an = granclust::run::analyze_and_record(dir, 50).unwrap();
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["lammps"]["ranks"], ranks, "the summary records the ranks");
    assert!(s["lammps"]["core_ns_per_atom_step"].as_f64().unwrap() > 0.0);
    (an, s)
}

/// A value and its error, read from an analysis.
type Scalar = fn(&Analysis) -> (f64, f64);

/// χ² per bin of two density profiles (box frame), over the bins where both have an error.
fn profile_chi2_per_bin(a: &Analysis, b: &Analysis) -> (f64, usize) {
    let (mut chi2, mut k) = (0.0, 0);
    for (x, y) in a.profile.iter().zip(&b.profile) {
        let (p, q) = (x.density_box, y.density_box);
        let var = p.error * p.error + q.error * q.error;
        if var > 0.0 && var.is_finite() {
            chi2 += (p.value - q.value).powi(2) / var;
            k += 1;
        }
    }
    (chi2 / k.max(1) as f64, k)
}

/// The small cross-check scene (inelastic, exact thermal wall) on one rank and on two: the
/// profile, n_max and the mean temperature agree within their statistics (z = 3 for the
/// scalars; χ²/bin below 2, about five standard deviations of χ²/50 above 1). The two runs
/// differ in their random wall re-draws (one stream per rank), so agreement is statistical.
#[test]
fn lammps_on_two_ranks_gives_the_physics_of_one() {
    if !mpi_lammps() {
        return;
    }
    let _one_at_a_time = ranks_lock();
    let set = [
        "particles.n=150",
        "container.radius=20",
        "collisions.restitution=0.95",
        "lammps.wall=exact",
        "run.seed=3",
        "run.warmup=100",
        "run.production=600",
        "run.snapshot_interval=5",
    ];
    let (d1, d2) = (tmp("mpi-np1"), tmp("mpi-np2"));
    let (a1, s1) = lammps_run(&d1, 1, &set);
    let (a2, s2) = lammps_run(&d2, 2, &set);
    // Scalars at z = 3 with no model error (the same model on both). The energy the wall put
    // in must be the whole wall's on both (summed over the ranks), not one rank's share.
    let scalars: [(&str, Scalar); 3] = [
        ("n_max_over_nc", |a| (a.n_max_over_nc, a.n_max_over_nc_error)),
        ("mean_temperature_over_t0", |a| (a.mean_temperature_over_t0, a.mean_temperature_over_t0_error)),
        ("energy_input_rate", |a| (a.energy_input_rate, a.energy_input_rate_error)),
    ];
    for (q, get) in scalars {
        let ((v1, e1), (v2, e2)) = (get(&a1), get(&a2));
        let v = compare(q, Measured::new(v1, e1), Measured::new(v2, e2), 3.0, 0.0, 0.0);
        eprintln!("{q}: 1 rank {v1:.4} ± {e1:.4}, 2 ranks {v2:.4} ± {e2:.4}");
        assert_eq!(v.outcome, Outcome::Agree, "{v:?}");
    }
    let (chi2, bins) = profile_chi2_per_bin(&a1, &a2);
    eprintln!("profile: chi2/bin = {chi2:.2} over {bins} bins");
    assert!(bins >= 30 && chi2 < 2.0, "chi2/bin = {chi2} over {bins} bins");
    let speedup = s1["lammps"]["loop_seconds"].as_f64().unwrap() / s2["lammps"]["loop_seconds"].as_f64().unwrap();
    eprintln!("speed-up of the run loops on 2 ranks at N = 150: {speedup:.2} (reported, not asserted)");
}

/// The exact wall on two ranks holds an elastic gas at T0 (k_B = 1, 2D: mean kinetic energy
/// per disk = T0) within three of its errors (about 1.2 %), and its density stays uniform (every bin clear of the wall's
/// layering at the mean density within 4 of its errors; 1 in 16 000 false alarms per bin). A rank that re-drew nobody, or
/// every rank drawing the same numbers for different disks, shows here.
#[test]
fn exact_wall_on_two_ranks_holds_an_ideal_gas_at_t0() {
    if !mpi_lammps() {
        return;
    }
    let _one_at_a_time = ranks_lock();
    let dir = tmp("mpi-ideal");
    let (an, s) = lammps_run(
        &dir,
        2,
        &[
            "particles.n=800",
            "container.radius=25",
            "collisions.restitution=1.0",
            "lammps.wall=exact",
            "lammps.kn=1e3",
            "lammps.steps_per_contact=25",
            "run.warmup=20",
            "run.production=1200",
            "run.snapshot_interval=4",
        ],
    );
    let (t, e) = (an.mean_temperature_over_t0, an.mean_temperature_over_t0_error);
    eprintln!("ideal gas on 2 ranks, exact wall: T/T0 = {t:.4} ± {e:.4}");
    // T to 1 % at three errors takes ~2400 time units of 1600 disks (measured: 0.9972 ±
    // 0.0065 at 2400; 0.9992 ± 0.0040 by blocks at 1200), minutes of both cores of the test
    // machine: the suite runs 800 disks for 1200 and asks for T0 within three of its errors,
    // which it must resolve to better than 1.5 %.
    assert!(e < 0.015, "the run must resolve T to 1.5 %: error {e}");
    assert!((t - 1.0).abs() < 3.0 * e, "T/T0 = {t} ± {e}");
    // What leaves the wall, gathered from both ranks, is the flux-weighted Maxwellian at T0 (KS
    // of normal and tangential speeds; a disk that crossed to the other rank before it was
    // back inside is not followed, a few per cent at most).
    let w = &s["lammps"]["exact_wall"];
    let g = |k: &str| w[k].as_f64().unwrap_or_else(|| panic!("exact_wall.{k} in {w}"));
    assert!(g("departures") > 0.9 * g("hits"), "{w}");
    assert!(g("departing_normal_ks_p_value") > 1e-3 && g("departing_tangential_ks_p_value") > 1e-3, "{w}");
    // Uniform density away from the wall: at this area fraction (0.32) a fluid layers within
    // a few d of any wall, so the flat profile is asked of r < R − 3 d.
    let inner: Vec<_> = an.profile.iter().filter(|b| b.r_hi < 1.0 - 3.0 / 25.0).map(|b| b.density_box).collect();
    let mean = inner.iter().map(|d| d.value).sum::<f64>() / inner.len() as f64;
    for (k, d) in inner.iter().enumerate() {
        assert!(
            (d.value - mean).abs() <= 4.0 * d.error.max(1e-9),
            "bin {k}: {} ± {} against the mean {mean}",
            d.value,
            d.error
        );
    }
}

/// Ranks are checked before anything runs: --np 0 is a one-line error naming the flag.
#[test]
fn zero_ranks_is_a_one_line_error() {
    let dir = tmp("mpi-zero");
    let o = bin().arg("lammps-run").arg("--out").arg(&dir).args(["--np", "0"]).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(e.contains("--np = 0: allowed: 1 to 4096 MPI ranks"), "{e}");
    assert!(!dir.exists());
    let o = bin().arg("sweep").arg("--out").arg(&dir).args(["--n", "40", "--lmp-np", "2"]).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--lmp-np = 2: only LAMMPS runs take ranks"), "{e}");
}
