//! One writer per output directory, with real processes: two runs on one `--out`, a resume
//! while the run goes on, `analyze` during a run (and its live look), a killed run's lock taken
//! over, files of two runs mixed by hand, and two sweeps on one directory. Every assertion is
//! on consistency (each directory whole and of one run, or refused), never on timing.

use crate::common::{bin, tmp};
use std::path::Path;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// A native run of about 2.5 s on this machine (N = 1716, the default box).
const LONG: &[&str] = &[
    "--set",
    "particles.n=1716",
    "--set",
    "run.warmup=100",
    "--set",
    "run.production=6000",
    "--set",
    "run.snapshot_interval=50",
];

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn start(out: &Path, extra: &[&str]) -> Child {
    bin()
        .arg("run")
        .arg("--out")
        .arg(out)
        .args(LONG)
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until `f` holds (polling), up to a minute; false if it never did.
fn wait_for(mut f: impl FnMut() -> bool) -> bool {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if f() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// The pid recorded in DIR's lock, when a writer has recorded itself.
fn lock_pid(dir: &Path) -> Option<u32> {
    let text = std::fs::read_to_string(dir.join(".granclust.lock")).ok()?;
    let v: serde_json::Value = serde_json::from_str(text.trim()).ok()?;
    v["pid"].as_u64().map(|p| p as u32)
}

/// The directory holds one whole run of seed `seed`: `analyze` accepts it (it checks every
/// file against summary.json's record), and the series' last row has the summary's collisions.
fn whole_run_of(dir: &Path, seed: u64) {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["seed"].as_u64(), Some(seed));
    let rows = crate::common::csv_table(&dir.join("timeseries.csv"));
    assert_eq!(rows.last().unwrap()["collisions"], s["collisions"].to_string(), "series and summary of one run");
    let a = bin().arg("analyze").arg(dir).output().unwrap();
    assert!(a.status.success(), "{}", stderr(&a));
}

#[test]
fn two_runs_started_together_on_one_directory_leave_one_whole_run() {
    // The scenario of the issue: the same command twice, the second with another seed.
    let out = tmp("dup");
    let a = start(&out, &[]);
    let b = start(&out, &["--set", "run.seed=2"]);
    let (oa, ob) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let ok: Vec<&Output> = [&oa, &ob].into_iter().filter(|o| o.status.success()).collect();
    assert_eq!(ok.len(), 1, "exactly one run may write the directory:\nA: {}\nB: {}", stderr(&oa), stderr(&ob));
    let (winner_seed, loser) = if oa.status.success() { (1, &ob) } else { (2, &oa) };
    assert_eq!(loser.status.code(), Some(2));
    let msg = stderr(loser);
    assert!(
        msg.contains("is in use by granclust pid ") || msg.contains("already holds a run"),
        "the refusal says why: {msg}"
    );
    // The price line ("granclust run: predicted ...") may come first; the refusal is one line.
    let refusal: Vec<&str> = msg.trim().lines().filter(|l| !l.contains(": predicted ")).collect();
    assert_eq!(refusal.len(), 1, "one line: {msg}");
    whole_run_of(&out, winner_seed);
}

#[test]
fn resume_and_analyze_while_the_run_goes_on_are_refused_and_a_live_look_writes_nothing() {
    let out = tmp("busy");
    // Twice the usual length: the live look below needs a few seconds of output.
    let mut a = start(&out, &["--checkpoint-interval", "0.2", "--set", "run.production=12000"]);
    let pid = a.id();
    assert!(wait_for(|| out.join("checkpoint.bin").exists()), "a checkpoint appears");
    let r = bin().arg("run").arg("--resume").arg("--out").arg(&out).output().unwrap();
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains(&format!("is in use by granclust pid {pid} on ")), "{}", stderr(&r));
    let an = bin().arg("analyze").arg(&out).output().unwrap();
    assert_eq!(an.status.code(), Some(2), "{}", stderr(&an));
    assert!(stderr(&an).contains("is in progress"), "{}", stderr(&an));
    assert!(stderr(&an).contains("--live"), "{}", stderr(&an));
    // A live look succeeds once a few frames are written, and leaves no analysis files.
    let mut live = None;
    assert!(
        wait_for(|| {
            let l = bin().arg("analyze").arg("--live").arg(&out).output().unwrap();
            let ok = l.status.success();
            live = Some(l);
            ok || a.try_wait().unwrap().is_some()
        }),
        "the run or the live look ends"
    );
    let l = live.unwrap();
    assert!(l.status.success(), "live look while running: {}", stderr(&l));
    assert!(stderr(&l).contains("live look at"), "{}", stderr(&l));
    let running = lock_pid(&out) == Some(pid);
    if running {
        assert!(!out.join("profile.csv").exists(), "a live look writes nothing");
    }
    let oa = a.wait_with_output().unwrap();
    assert!(oa.status.success(), "{}", stderr(&oa));
    assert_eq!(lock_pid(&out), None, "the finished run released its lock");
    whole_run_of(&out, 1);
}

#[test]
fn a_killed_runs_lock_is_taken_over_by_its_resume() {
    let out = tmp("killed");
    let mut a = start(&out, &["--checkpoint-interval", "0.2"]);
    assert!(wait_for(|| out.join("checkpoint.bin").exists()), "a checkpoint appears");
    a.kill().unwrap();
    a.wait().unwrap();
    assert_eq!(lock_pid(&out), Some(a.id()), "kill -9 leaves the record");
    let r = bin().arg("run").arg("--resume").arg("--out").arg(&out).output().unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(stderr(&r).contains(&format!("taking over the lock left by pid {}", a.id())), "{}", stderr(&r));
    whole_run_of(&out, 1);
}

#[test]
fn files_of_two_runs_are_not_read_as_one() {
    let small = ["--set", "particles.n=200", "--set", "container.radius=20", "--set", "run.warmup=100"];
    let short = ["--set", "run.production=600", "--set", "run.snapshot_interval=10"];
    let (a, b) = (tmp("a"), tmp("b"));
    for (dir, seed) in [(&a, "run.seed=1"), (&b, "run.seed=2")] {
        let o = bin().arg("run").arg("--out").arg(dir).args(small).args(short).args(["--set", seed]).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let ok = bin().arg("analyze").arg(&a).output().unwrap();
    assert!(ok.status.success(), "{}", stderr(&ok));
    for file in ["timeseries.csv", "snapshots.bin"] {
        let keep = std::fs::read(a.join(file)).unwrap();
        std::fs::copy(b.join(file), a.join(file)).unwrap();
        let o = bin().arg("analyze").arg(&a).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("mixes runs: {file} (")), "{file}: {}", stderr(&o));
        std::fs::write(a.join(file), keep).unwrap();
    }
    // The snapshot header's run tag alone tells the runs apart (a reader without the record).
    let tag =
        |d: &Path| u32::from_le_bytes(std::fs::read(d.join("snapshots.bin")).unwrap()[36..40].try_into().unwrap());
    assert_ne!(tag(&a), tag(&b));
    assert_ne!(tag(&a), 0);
    let ok = bin().arg("analyze").arg(&a).output().unwrap();
    assert!(ok.status.success(), "restored: {}", stderr(&ok));
}

#[test]
fn a_second_sweep_on_one_directory_is_refused() {
    let out = tmp("sweeps");
    let args = ["--n", "1716", "--set", "run.warmup=100", "--set", "run.production=6000", "--jobs", "1"];
    let first = bin().arg("sweep").arg("--out").arg(&out).args(args).stderr(Stdio::piped()).spawn().unwrap();
    let pid = first.id();
    assert!(wait_for(|| lock_pid(&out) == Some(pid)), "the first sweep locks its directory");
    let second = bin().arg("sweep").arg("--out").arg(&out).args(args).output().unwrap();
    assert_eq!(second.status.code(), Some(2), "{}", stderr(&second));
    assert!(stderr(&second).contains(&format!("is in use by granclust pid {pid} on ")), "{}", stderr(&second));
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = crate::common::csv_table(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 1);
    assert_eq!(rows[0]["status"], "completed");
}
