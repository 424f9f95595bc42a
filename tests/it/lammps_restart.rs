//! LAMMPS runs that continue: killed (SIGKILL) and stopped (SIGTERM) at random points, then
//! `lammps-run --resume`, against an uninterrupted run of the same scene: the same row and
//! frame times, bit-identical rows up to the first restart, the same physics within its
//! statistics after it; and the refusals around an interrupted run.

use crate::common::{bin, csv_table, rows_in, tmp, wait_for_rows};
use granclust::compare::compare;
use granclust::io::snapshot;
use granclust::record::verdict::{Measured, Outcome};
use rand::Rng;
use std::path::Path;
use std::process::{Child, Stdio};
use std::time::Duration;

/// A small inelastic scene with the exact thermal wall: 320 time units in about 40 s (long
/// enough for the mean temperature to be compared within its error bar).
const SET: [&str; 8] = [
    "particles.n=150",
    "container.radius=20",
    "collisions.restitution=0.95",
    "lammps.wall=exact",
    "run.seed=3",
    "run.warmup=20",
    "run.production=300",
    "run.snapshot_interval=5",
];

fn start(dir: &Path, resume: bool) -> Child {
    let mut c = bin();
    c.arg("lammps-run").arg("--out").arg(dir).args(["--checkpoint-interval", "10"]);
    if resume {
        c.arg("--resume");
    } else {
        for s in SET {
            c.args(["--set", s]);
        }
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

fn stderr_of(child: Child) -> (std::process::ExitStatus, String) {
    let o = child.wait_with_output().unwrap();
    (o.status, String::from_utf8_lossy(&o.stderr).into_owned())
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Kill at a random row (SIGKILL: no chance to clean up), continue, stop the continuation at
/// another random row (SIGTERM: LAMMPS writes a restart file and quits), continue again to the
/// end. The kill points are drawn afresh each time and printed (set GRANCLUST_KILL_ROWS=a,b to
/// replay a failure).
#[test]
fn a_killed_and_a_stopped_lammps_run_continue_without_a_duplicated_or_missing_row() {
    if !crate::lammps_mpi::mpi_lammps() {
        return;
    }
    let _one_at_a_time = crate::lammps_mpi::ranks_lock();
    let (whole, cut) = (tmp("whole"), tmp("cut"));
    // The uninterrupted reference.
    let (status, err) = stderr_of(start(&whole, false));
    assert!(status.success(), "{err}");
    let total_rows = rows_in(&whole.join("series.granclust.txt"));
    assert_eq!(total_rows, 321, "rows at t = 0, 1, …, 320");
    let (kill_row, stop_row) = match std::env::var("GRANCLUST_KILL_ROWS") {
        Ok(v) => {
            let (a, b) = v.split_once(',').expect("GRANCLUST_KILL_ROWS=a,b");
            (a.parse().unwrap(), b.parse().unwrap())
        }
        Err(_) => {
            let mut rng = rand::thread_rng();
            (rng.gen_range(15..160usize), rng.gen_range(10..120usize))
        }
    };
    eprintln!("killed after {kill_row} rows, then the continuation stopped after {stop_row} of its own rows");

    // 1. SIGKILL granclust. LAMMPS must die with it (no orphan writing on).
    let mut c = start(&cut, false);
    wait_for_rows(&mut c, &cut.join("series.granclust.txt"), kill_row);
    c.kill().unwrap();
    c.wait().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let after_kill = rows_in(&cut.join("series.granclust.txt"));
    std::thread::sleep(Duration::from_millis(1500));
    assert_eq!(rows_in(&cut.join("series.granclust.txt")), after_kill, "LAMMPS went on after granclust was killed");
    assert!(!cut.join("summary.json").exists(), "a killed run has no summary");

    // The refusals around an interrupted run, one line each.
    let refused = |args: &[&str], expect: &str| {
        let o = bin().arg("lammps-run").arg("--out").arg(&cut).args(args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(expect) && e.trim().lines().count() == 1, "{args:?}: {e}");
    };
    refused(&["--set", "run.seed=3"], "holds an interrupted LAMMPS run");
    refused(&["--resume", "--set", "run.seed=4"], "scene key `run.seed");
    refused(&["--resume", "--checkpoint-interval", "-1"], "--checkpoint-interval = -1");

    // 2. Continue; SIGTERM the continuation at a random row of its own.
    let mut c = start(&cut, true);
    wait_for_rows(&mut c, &cut.join("series.granclust.1.txt"), stop_row);
    // SAFETY: kill(2) on the pid of a child this test owns and has not yet reaped.
    assert_eq!(unsafe { libc::kill(c.id() as i32, libc::SIGTERM) }, 0);
    let (status, err) = stderr_of(c);
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("LAMMPS interrupted at t = ") && err.contains("lammps-run --resume"), "{err}");

    // 3. Continue to the end.
    let (status, err) = stderr_of(start(&cut, true));
    assert!(status.success(), "{err}");
    let s = summary(&cut);
    assert_eq!(s["status"], "completed");
    assert_eq!(s["lammps"]["segments"], 3);
    assert!(granclust::lammps::segments::restart_steps(&cut).is_empty(), "a finished run keeps no restart files");

    // Row and frame times: exactly the uninterrupted run's.
    let (a, b) = (csv_table(&whole.join("timeseries.csv")), csv_table(&cut.join("timeseries.csv")));
    let times =
        |t: &[std::collections::HashMap<String, String>]| t.iter().map(|r| r["time"].clone()).collect::<Vec<_>>();
    assert_eq!(times(&a), times(&b), "the same rows, none duplicated or missing");
    let (fa, fb) =
        (snapshot::read(&whole.join("snapshots.bin")).unwrap(), snapshot::read(&cut.join("snapshots.bin")).unwrap());
    let ft = |f: &snapshot::Snapshots| f.frames.iter().map(|f| f.time).collect::<Vec<_>>();
    assert_eq!(ft(&fa), ft(&fb), "the same frames");
    assert_eq!(fa.frames.len(), 61);

    // Bit-identical up to the first restart (same binary, same deck, one rank); after it the
    // wall and thermostat draw new random numbers, so only statistics agree.
    let log = granclust::lammps::segments::SegmentLog::read(&cut).unwrap();
    let dt = s["lammps"]["dt"].as_f64().unwrap();
    let first_restart = log.segments[1].restart_step as f64 * dt;
    assert!(first_restart > 0.0 && first_restart < kill_row as f64, "the first restart precedes the kill");
    let upto = a.iter().take_while(|r| r["time"].parse::<f64>().unwrap() <= first_restart + 1e-9).count();
    assert!(upto >= 11, "at least one checkpoint interval before the kill");
    assert_eq!(a[..upto], b[..upto], "rows up to t = {first_restart} are the uninterrupted run's");
    let (aa, ab) = (
        granclust::run::analyze_and_record(&whole, 50).unwrap(),
        granclust::run::analyze_and_record(&cut, 50).unwrap(),
    );
    for (q, (va, ea), (vb, eb)) in [
        (
            "mean_temperature_over_t0",
            (aa.mean_temperature_over_t0, aa.mean_temperature_over_t0_error),
            (ab.mean_temperature_over_t0, ab.mean_temperature_over_t0_error),
        ),
        ("n_max_over_nc", (aa.n_max_over_nc, aa.n_max_over_nc_error), (ab.n_max_over_nc, ab.n_max_over_nc_error)),
    ] {
        let v = compare(q, Measured::new(va, ea), Measured::new(vb, eb), 3.0, 0.0, 0.0);
        eprintln!("{q}: uninterrupted {va:.4} ± {ea:.4}, in three segments {vb:.4} ± {eb:.4}");
        assert_eq!(v.outcome, Outcome::Agree, "{v:?}");
    }
    // Nothing left to continue.
    let o = bin().arg("lammps-run").arg("--out").arg(&cut).arg("--resume").output().unwrap();
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds a finished LAMMPS run"));
}
