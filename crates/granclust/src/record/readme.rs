//! The `README.md` every output directory carries (a run, a sweep, a cross-check, a coverage or
//! trade-off study, figures, a plan, a calibration): what each file in it is, in which units,
//! and for runs and sweeps how to read it from Python in two lines (the schema in full:
//! docs/reference/outputs.md).

use crate::error::Result;
use std::fmt::Write;
use std::path::Path;

/// File name inside the directory.
pub const FILE: &str = "README.md";

/// (file, what it is) for the files a run directory may hold; listed when present.
const RUN_FILES: &[(&str, &str)] = &[
    (
        "summary.json",
        "the run's record: status, scene, counts, costs, `run_id`, the `files` it wrote (bytes, CRC-32), and the analysis",
    ),
    (
        "timeseries.csv",
        "one row every `run.series_interval` from t = 0: centre of mass (units of d), kinetic energy (units of T0), cumulative counts and energies",
    ),
    (
        "snapshots.bin",
        "positions (d) and velocities (√(T0/m)) at `warmup + k·snapshot_interval`: 48-byte header, then per frame `time f64` and N records `x, y, vx, vy` in f32",
    ),
    ("final_state.bin", "the last state in f64 (same layout), loadable with `particles.placement = \"file\"`"),
    ("collapse_state.bin", "the state at an inelastic collapse, in f64"),
    ("profile.csv", "density n/n_c and temperature T/T0 in annuli, about the box centre and about the centre of mass"),
    ("com_pdf.csv", "P(r_m) of the centre of mass against the Gaussian of the same σ (1/R²)"),
    ("com_acf.csv", "ρ(t) of the centre of mass and its exponential fit (relaxation time h/k)"),
    ("analysis.md", "the analysis as a table to read"),
    ("profile.png", "the profile figure (also .svg)"),
    ("hexatic.csv", "the hexatic order ⟨|ψ6|⟩ in annuli, about the box centre and about the centre of mass"),
    ("hexatic_series.csv", "per analysed snapshot: ⟨|ψ6|⟩, the crystalline fraction and the largest crystal"),
    ("hexatic.png", "the hexatic order figure (also .svg)"),
    ("com_pdf.png", "the centre-of-mass PDF figure (also .svg)"),
    ("com_acf.png", "the autocorrelation figure (also .svg)"),
    ("snapshot.png", "the last snapshot drawn to scale (also .svg)"),
    ("analysis_error.txt", "why the analysis failed (sweep runs)"),
    ("in.granclust", "the LAMMPS input script (LAMMPS runs)"),
    ("data.granclust", "the LAMMPS data file (LAMMPS runs)"),
    ("log.lammps", "LAMMPS's own log"),
    ("lammps_segments.json", "the segments of a LAMMPS run continued with --resume"),
    ("series.granclust.txt", "LAMMPS's raw thermo series (converted into timeseries.csv)"),
    ("dump.granclust.txt", "LAMMPS's raw dump (converted into snapshots.bin)"),
    ("wall.granclust.txt", "the exact thermal wall's counters (LAMMPS exact wall)"),
    ("wall_departures.granclust.txt", "speeds of disks leaving the exact wall (LAMMPS exact wall)"),
    ("trajectory.extxyz", "the snapshots as extended XYZ for OVITO and ASE (`granclust export`)"),
    ("trajectory.lammpstrj", "the snapshots as a LAMMPS text dump (`granclust export`)"),
    ("movie.mp4", "the snapshots as a movie (`granclust movie`)"),
    ("movie.gif", "the snapshots as a GIF movie (`granclust movie` without ffmpeg)"),
    ("checkpoint.bin", "the checkpoint of an interrupted run: `granclust run --resume --out DIR`"),
];

const PYTHON_RUN: &str = r#"```python
import json, numpy as np
s = json.load(open("summary.json")); ts = np.genfromtxt("timeseries.csv", delimiter=",", names=True)
n = s["n"]; frames = np.fromfile("snapshots.bin", offset=48, dtype=[("time", "<f8"), ("xv", "<f4", (n, 4))])
```
`frames["xv"]` has shape (frames, N, 4): x, y, vx, vy. `frames["time"]` the times."#;

/// The README of a run directory, listing the files present in `dir`.
pub fn run_readme(dir: &Path, engine: &str, run_id: Option<&str>) -> String {
    let mut s = format!("# A granclust run ({engine})\n\n");
    if let Some(id) = run_id {
        let _ = writeln!(
            s,
            "Run id `{id}` (also in the snapshot header's run tag): every data file below is of this run.\n"
        );
    }
    s.push_str("Units: lengths in disk diameters d, times in d·√(m/T0), energies in T0.\n\n| file | what it is |\n| --- | --- |\n");
    for (name, what) in RUN_FILES {
        if dir.join(name).exists() {
            let _ = writeln!(s, "| `{name}` | {what} |");
        }
    }
    s.push_str("\nFrom Python:\n\n");
    s.push_str(PYTHON_RUN);
    s.push_str("\n\nEvery column and key: docs/reference/outputs.md of granclust. `granclust analyze DIR` re-analyses; `granclust export DIR` writes extended XYZ for OVITO.\n");
    s
}

/// Writes the README of a finished run directory.
pub fn write_run_readme(dir: &Path, summary: &super::Summary) -> Result<()> {
    let text = run_readme(dir, &summary.engine.to_string(), summary.run_id.as_deref());
    Ok(crate::io::atomic::write(&dir.join(FILE), text.as_bytes())?)
}

/// The README of a sweep directory.
pub fn sweep_readme() -> String {
    r#"# A granclust sweep

| file | what it is |
| --- | --- |
| `sweep.json` | the plan: scene text, overrides, and one job per engine, N and seed (its run directory) |
| `sweep.csv` | one row per run: status, n_max/n_c, σ/R, kurtosis, h/k with errors, costs, directory |
| `sweep_by_n.csv` | per engine and N: means over seeds, propagated errors and spreads |
| `plan.md`, `plan.json` | the planner's choice of engine per N (`--engine auto`) |
| `runs/` | one run directory per job (each with its own README.md) |
| `slurm/` | the sbatch scripts (one job array per engine, ranks and time limit; `submit.sh` submits them all), job ids and task logs (`--executor slurm`) |

From Python:

```python
import numpy as np
rows = np.genfromtxt("sweep.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
```

Every column: docs/reference/outputs.md of granclust. `granclust sweep --collect DIR` rewrites the tables;
`granclust figures DIR` draws the study's figures.
"#
    .to_string()
}

/// What kind of output directory a README describes, and the files such a directory may hold
/// (listed when present).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DirKind {
    /// `granclust cross-check --out DIR`.
    CrossCheck,
    /// `granclust coverage --out DIR`.
    Coverage,
    /// `granclust tradeoff --out DIR`.
    Tradeoff,
    /// `granclust figures --out DIR`.
    Figures,
    /// `granclust plan --out DIR`.
    Plan,
    /// `granclust plan --calibrate --out DIR`.
    Calibration,
}

impl DirKind {
    fn title(self) -> &'static str {
        match self {
            DirKind::CrossCheck => "A granclust cross-check: native engine, LAMMPS and theory on one scene",
            DirKind::Coverage => "A granclust coverage study: K seeds of one scene, every error bar against the spread",
            DirKind::Tradeoff => "A granclust trade-off study: speed against accuracy",
            DirKind::Figures => "The study's figures, regenerated by granclust",
            DirKind::Plan => "A granclust plan: each engine's predicted cost to reach a target",
            DirKind::Calibration => "A granclust calibration: the planner's inputs measured on this machine",
        }
    }

    fn files(self) -> &'static [(&'static str, &'static str)] {
        match self {
            DirKind::CrossCheck => &[
                ("crosscheck.md", "the verdicts in words and tables, with the model errors and their sources"),
                ("crosscheck.json", "the verdicts, what was compared and the model errors (typed record)"),
                (
                    "crosscheck.csv",
                    "the profile compared bin by bin: native, LAMMPS, Grossman theory, difference, allowed",
                ),
                ("crosscheck_profile.png", "the two profiles and the theory (also .svg)"),
                ("native", "the native run (or `native/seed-S/` for K seeds), a run directory"),
                ("lammps", "the LAMMPS run (or `lammps/seed-S/`), a run directory"),
            ],
            DirKind::Coverage => &[
                ("coverage.md", "every estimate's coverage (seed spread over mean reported error) and verdict"),
                ("coverage.csv", "the same as a table, one row per estimate and profile bin"),
                ("runs", "one run directory per seed (`runs/seed-S/`)"),
            ],
            DirKind::Tradeoff => &[
                ("tradeoff.md", "each study's configurations: cost against accuracy, with the commands"),
                ("tradeoff.csv", "one row per configuration (the table `cross-check --model-errors` reads)"),
                ("tradeoff_lammps.png", "LAMMPS's accuracy against its stiffness and time step (also .svg)"),
                ("tradeoff_methods.png", "cost per time unit against N, event-driven against DEM (also .svg)"),
                ("tradeoff_production.png", "the native engine's error bars against the production time (also .svg)"),
                ("runs", "one run directory per configuration"),
            ],
            DirKind::Figures => &[
                ("figures.md", "the index: which runs each figure draws, and the command that regenerates them"),
                ("fig1_snapshots.png", "Fig. 1, snapshots (data `fig1_snapshots.csv`)"),
                ("fig2_profiles.png", "Fig. 2, profiles against the hydrostatic theory (data `fig2_profiles.csv`)"),
                ("fig2b_marginal.png", "Fig. 2b, marginal stability (data `fig2b_marginal.csv`, `fig2b_kmax.csv`)"),
                ("fig3_nmax_sigma.png", "Fig. 3, n_max/n_c and σ/R against N (data `fig3_nmax_sigma.csv`)"),
                ("fig4_com_pdf.png", "Fig. 4, centre-of-mass PDFs (data `fig4_com_pdf.csv`)"),
                ("fig_relaxation_time.png", "h/k against N (data `fig_relaxation_time.csv`)"),
                ("fig_hexatic_order.png", "the hexatic order of the core against N (data `fig_hexatic_order.csv`)"),
            ],
            DirKind::Plan => &[
                (
                    "plan.md",
                    "per N every candidate engine: production, wall-clock, core-hours, memory, errors; the choice",
                ),
                ("plan.json", "the same as a typed record"),
                ("accuracy.md", "finished runs' predicted against measured wall-clock (`plan --accuracy`)"),
                ("accuracy.json", "the same as JSON"),
            ],
            DirKind::Calibration => &[
                ("calibration.toml", "the measured points, to pass as `--calibration FILE`"),
                ("runs", "the warm-up, timed and LAMMPS runs it measured"),
            ],
        }
    }
}

/// The README of an output directory of `kind`, listing the files present in `dir`.
pub fn dir_readme(dir: &Path, kind: DirKind) -> String {
    let mut s = format!(
        "# {}

| file | what it is |
| --- | --- |
",
        kind.title()
    );
    for (name, what) in kind.files() {
        if dir.join(name).exists() {
            let _ = writeln!(s, "| `{name}` | {what} |");
        }
    }
    s.push_str(
        "\nUnits: lengths in disk diameters d, times in d·√(m/T0), energies in T0. Every file, column and key: docs/reference/outputs.md of granclust.\n",
    );
    s
}

/// Writes the README of an output directory of `kind`.
pub fn write_dir_readme(dir: &Path, kind: DirKind) -> Result<()> {
    Ok(crate::io::atomic::write(&dir.join(FILE), dir_readme(dir, kind).as_bytes())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_readme_lists_the_files_present_and_only_those() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("summary.json"), "{}").unwrap();
        std::fs::write(tmp.path().join("timeseries.csv"), "").unwrap();
        let r = run_readme(tmp.path(), "native", Some("0123456789abcdef"));
        assert!(r.contains("| `summary.json` |") && r.contains("| `timeseries.csv` |"), "{r}");
        assert!(!r.contains("| `snapshots.bin` |"), "{r}");
        assert!(r.contains("Run id `0123456789abcdef`"), "{r}");
    }
}
