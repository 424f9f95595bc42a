//! The typed run directory: summaries written by granclust 0.1.0 still load (native and
//! LAMMPS), a summary survives a write and a read unchanged, and the library runs a scene and
//! reads its directory back without the binary.

use crate::common::tmp;
use granclust::record::{RunDir, Status, Summary};
use granclust::run::{RunOptions, run_scene};
use granclust::sweep::EngineKind;
use std::path::Path;

fn golden(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden").join(name)
}

#[test]
fn summaries_of_0_1_0_still_load() {
    // The default scene's summary as granclust 0.1.0 wrote it (NaN errors as null, no
    // `engine` key).
    let p = golden("summary-0.1.0-native.json");
    let s = Summary::from_json(&p, &std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!((s.status, s.engine, s.n, s.seed), (Status::Completed, EngineKind::Native, 2761, 1));
    assert_eq!(s.collisions, Some(122_088_875));
    assert_eq!(s.events.unwrap().cell_crossings, 105_541_525);
    assert_eq!(s.n_max_over_nc, Some(0.8857415041202511));
    let an = s.analysis.as_ref().unwrap();
    assert_eq!(an.com.sigma_over_r, s.sigma_over_r.unwrap());
    assert!(an.com.relaxation_time > 1000.0);
    assert_eq!(s.scene, granclust::scene::Scene::default_scene());
    // A LAMMPS run's: its largest overlap was a top-level key then; it is read into `checks`.
    let p = golden("summary-0.1.0-lammps.json");
    let l = Summary::from_json(&p, &std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(l.engine, EngineKind::Lammps);
    assert_eq!(l.max_overlap_over_d(), Some(0.001511258099999968));
    assert_eq!(l.lammps.as_ref().unwrap().steps, 142_260);
    assert_eq!(l.collisions, None);
    // Written by this version and read back: the same record (compared as JSON, where the
    // NaN of an error that 0.1.0 did not estimate is null on both sides).
    let dir = tmp("summary-roundtrip");
    std::fs::create_dir_all(&*dir).unwrap();
    for s in [s, l] {
        s.write(&dir).unwrap();
        let back = Summary::read(&dir).unwrap();
        assert_eq!(serde_json::to_value(&back).unwrap(), serde_json::to_value(&s).unwrap());
    }
}

#[test]
fn a_run_from_the_library_reads_back_as_a_run_directory() {
    let mut scene = granclust::scene::Scene::default_scene();
    scene.particles.n = 300;
    scene.container = granclust::scene::Container::Circle { radius: 20.0 };
    scene.run.warmup = 100.0;
    scene.run.production = 400.0;
    scene.run.snapshot_interval = 5.0;
    let scene = scene.validated().unwrap();
    let out = tmp("library-run");
    let report = run_scene(&scene, &RunOptions::new(&*out)).unwrap();
    let an = report.analysis.expect("a circle with snapshots is analysed");
    let d = RunDir::load(&out).unwrap();
    assert_eq!(d.summary, report.summary);
    assert_eq!(d.frames.len(), 81);
    assert_eq!(d.series.times.len(), 501);
    // The series' last row is the engine's state at the end: its collision count is the summary's.
    assert_eq!(d.series.rows.last().unwrap().collisions, report.summary.collisions.unwrap());
    assert_eq!(d.summary.n_max_over_nc, Some(an.n_max_over_nc));
    // A second run into the same directory is refused without force.
    let e = run_scene(&scene, &RunOptions::new(&*out)).err().unwrap().to_string();
    assert!(e.contains("already holds a run"), "{e}");
}
