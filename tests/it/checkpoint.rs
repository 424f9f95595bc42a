//! Checkpoints: the engine's state restored exactly, interrupted runs resumed byte for byte
//! (by `--stop-at`, by real SIGINT and SIGTERM, inside a sweep), damaged checkpoints and
//! output refused, a full disk reported.

use crate::common;
use crate::common::{bin, tmp};
use granclust::edmd::{self, Calendar, Engine};
use std::path::Path;
use std::process::{Command, Output};

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Bit patterns of positions, velocities and counters.
fn fingerprint(e: &Engine<Calendar>) -> (Vec<u64>, String, u64, u64) {
    let (x, v) = e.state();
    let bits = x.iter().chain(&v).flat_map(|p| [p[0].to_bits(), p[1].to_bits()]).collect();
    (bits, format!("{:?}", e.counts()), e.energy_injected().to_bits(), e.now().to_bits())
}

#[test]
fn engine_state_restores_exactly() {
    let scenes = [
        // Thermal wall (RNG draws) with the TC model.
        "[container]\nradius = 15.0\n[particles]\nn = 300\n[collisions]\nrestitution = 0.8\ntc = 1e-3\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n",
        // Dense periodic box, elastic.
        "[container]\nkind = \"periodic\"\nside = 20.0\n[particles]\nn = 300\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n",
        // Both again on neighbour lists (build centres and list order are state too).
        "[container]\nradius = 15.0\n[particles]\nn = 300\n[collisions]\nrestitution = 0.8\ntc = 1e-3\n[wall]\nkind = \"thermal\"\n[run]\nproduction = 1.0\n[engine]\nneighbours = \"lists\"\n",
        "[container]\nkind = \"periodic\"\nside = 20.0\n[particles]\nn = 300\n[collisions]\nrestitution = 1.0\n[run]\nproduction = 1.0\n[engine]\nneighbours = \"lists\"\n",
    ];
    for text in scenes {
        let s = common::scene(text);
        let mut a = common::engine(&s);
        a.advance_to(37.3).unwrap();
        let saved = a.save();
        a.advance_to(90.0).unwrap();
        let mut b: Engine<Calendar> = edmd::build_fresh(&s).unwrap();
        b.restore(&saved).unwrap();
        assert_eq!(b.now(), 37.3);
        b.advance_to(90.0).unwrap();
        assert_eq!(fingerprint(&a), fingerprint(&b), "{text}");
        // A state saved for another N is refused, not misread.
        let other = common::scene(&text.replace("n = 300", "n = 200"));
        let mut c: Engine<Calendar> = edmd::build_fresh(&other).unwrap();
        let e = c.restore(&saved).unwrap_err().to_string();
        assert!(e.contains("holds 300 disks, the scene has 200"), "{e}");
        // Truncated state: an error, whatever the cut.
        for cut in [0, 7, saved.len() / 2, saved.len() - 1] {
            assert!(b.restore(&saved[..cut]).is_err());
        }
    }
}

const SCENE: &[&str] = &[
    "--set",
    "particles.n=400",
    "--set",
    "container.radius=25",
    "--set",
    "run.warmup=100",
    "--set",
    "run.production=600",
    "--set",
    "run.snapshot_interval=10",
    "--set",
    "collisions.tc=1e-3",
];

/// Every output of two runs is byte-identical, and summary.json is equal except its wall-clock costs.
fn assert_same_run(a: &Path, b: &Path) {
    for f in [
        "timeseries.csv",
        "snapshots.bin",
        "final_state.bin",
        "profile.csv",
        "com_pdf.csv",
        "com_acf.csv",
        "analysis.md",
    ] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
    let strip = |p: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p.join("summary.json")).unwrap()).unwrap();
        for k in [
            "wall_clock_seconds",
            "collisions_per_second",
            "events_per_second",
            "simulated_time_per_wall_second",
            "wall_seconds_per_time_unit",
        ] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(strip(a), strip(b));
    assert!(!b.join("checkpoint.bin").exists(), "a finished run keeps no checkpoint");
}

#[test]
fn interrupted_twice_and_resumed_is_byte_identical() {
    let (a, b) = (tmp("ckpt-ref"), tmp("ckpt-int"));
    assert!(bin().arg("run").arg("--out").arg(&a).args(SCENE).output().unwrap().status.success());
    let o = bin().arg("run").arg("--out").arg(&b).args(SCENE).args(["--stop-at", "333"]).output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("continue with `granclust run --resume --out"), "{}", stderr(&o));
    assert!(b.join("checkpoint.bin").exists() && !b.join("summary.json").exists());
    // A new run in the directory is refused; another scene on resume is refused, naming the key.
    let o = bin().arg("run").arg("--out").arg(&b).args(SCENE).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("holds an interrupted run"), "{}", stderr(&o));
    let o = bin().args(["run", "--resume", "--set", "run.production=700", "--out"]).arg(&b).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("another scene (scene key `run.production"), "{}", stderr(&o));
    // Resume, interrupt again, resume to the end.
    let o = bin().args(["run", "--resume", "--stop-at", "512", "--out"]).arg(&b).output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = bin().args(["run", "--resume", "--out"]).arg(&b).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_run(&a, &b);
    let o = bin().args(["run", "--resume", "--out"]).arg(&b).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("holds a finished run (summary.json) and no checkpoint: nothing to resume"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn real_signals_checkpoint_and_resume() {
    // Long enough (a few seconds) for the signal to land mid-run.
    let long = [SCENE, &["--set", "run.production=40000", "--set", "run.snapshot_interval=100"]].concat();
    let reference = tmp("ckpt-sig-ref");
    assert!(bin().arg("run").arg("--out").arg(&reference).args(&long).output().unwrap().status.success());
    for signal in ["INT", "TERM"] {
        let out = tmp(&format!("ckpt-sig-{signal}"));
        let child =
            bin().arg("run").arg("--out").arg(&out).args(&long).stderr(std::process::Stdio::piped()).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(700));
        let k = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status().unwrap();
        assert!(k.success());
        let o = child.wait_with_output().unwrap();
        if o.status.success() {
            eprintln!("the run finished before SIG{signal} arrived; nothing to test on this machine");
            continue;
        }
        assert_eq!(o.status.code(), Some(130), "SIG{signal}: {}", stderr(&o));
        assert!(out.join("checkpoint.bin").exists());
        let o = bin().args(["run", "--resume", "--out"]).arg(&out).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        assert_same_run(&reference, &out);
    }
}

#[test]
fn damaged_checkpoints_and_outputs_are_refused() {
    let b = tmp("ckpt-damaged");
    let o = bin().arg("run").arg("--out").arg(&b).args(SCENE).args(["--stop-at", "300"]).output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let ck = b.join("checkpoint.bin");
    let good = std::fs::read(&ck).unwrap();
    let resume = || bin().args(["run", "--resume", "--out"]).arg(&b).output().unwrap();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (good[..good.len() / 2].to_vec(), "damaged checkpoint (CRC-32 mismatch"),
        (
            {
                let mut v = good.clone();
                v[good.len() / 3] ^= 0x40;
                v
            },
            "CRC-32 mismatch",
        ),
        (b"GRANSNAP and not a checkpoint".to_vec(), "not a granclust checkpoint"),
    ];
    for (bytes, want) in cases {
        std::fs::write(&ck, bytes).unwrap();
        let o = resume();
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(want), "{want}: {e}");
        if want.contains("CRC") {
            // The advice names the way out that works (no loop back to --resume).
            assert!(e.contains("start the run afresh with --force"), "{e}");
        }
    }
    // A crash while writing the next checkpoint leaves checkpoint.bin.partial beside the
    // complete previous one: the previous one still resumes (checked by a full resume below,
    // after the failure cases that need the directory as it is).
    std::fs::write(&ck, &good).unwrap();
    std::fs::write(b.join("checkpoint.bin.partial"), &good[..good.len() / 3]).unwrap();
    let copy = tmp("ckpt-damaged-copy");
    std::fs::create_dir_all(&copy).unwrap();
    for f in std::fs::read_dir(&b).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, copy.join(f.file_name().unwrap())).unwrap();
    }
    let o = bin().args(["run", "--resume", "--out"]).arg(&copy).output().unwrap();
    assert!(o.status.success(), "a half-written newer checkpoint must not spoil the previous one: {}", stderr(&o));
    // The output the checkpoint covers has been lost (a truncated .partial file).
    std::fs::write(&ck, &good).unwrap();
    let series = b.join("timeseries.csv.partial");
    let text = std::fs::read(&series).unwrap();
    std::fs::write(&series, &text[..text.len() / 2]).unwrap();
    let o = resume();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the run's output was lost"), "{}", stderr(&o));
    // --force starts afresh.
    let o = bin().arg("run").arg("--out").arg(&b).args(SCENE).arg("--force").output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let none = tmp("ckpt-none");
    std::fs::create_dir_all(&none).unwrap();
    let o = bin().args(["run", "--resume", "--out"]).arg(&none).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("has no checkpoint.bin: nothing to resume"), "{}", stderr(&o));
}

#[test]
fn interrupted_sweep_continues_from_checkpoints() {
    let args = ["--n", "300,400", "--jobs", "2", "--set", "container.radius=25", "--set", "run.warmup=100"];
    let more = ["--set", "run.production=30000", "--set", "run.snapshot_interval=100"];
    let reference = tmp("ckpt-sweep-ref");
    let o = bin().arg("sweep").arg("--out").arg(&reference).args(args).args(more).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let out = tmp("ckpt-sweep");
    let child = bin()
        .arg("sweep")
        .arg("--out")
        .arg(&out)
        .args(args)
        .args(more)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    assert!(Command::new("kill").arg("-INT").arg(child.id().to_string()).status().unwrap().success());
    let o = child.wait_with_output().unwrap();
    if o.status.success() {
        eprintln!("the sweep finished before SIGINT arrived; nothing to test on this machine");
        return;
    }
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("Rerun the same command to continue"), "{}", stderr(&o));
    let ck: Vec<bool> = ["runs/native-n300-s1", "runs/native-n400-s1"]
        .iter()
        .map(|d| out.join(d).join("checkpoint.bin").exists())
        .collect();
    assert!(ck.iter().any(|&c| c), "an interrupted run leaves its checkpoint");
    let o = bin().arg("sweep").arg("--out").arg(&out).args(args).args(more).output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    for d in ["runs/native-n300-s1", "runs/native-n400-s1"] {
        assert_same_run(&reference.join(d), &out.join(d));
    }
}

#[test]
fn full_disk_is_reported_not_hidden() {
    // Needs a tiny file system: a tmpfs mounted by root (CI runs as root); skipped otherwise.
    let mnt = tmp("ckpt-tinyfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let ok = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=256k", "tmpfs"])
        .arg(&mnt)
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("skipped: cannot mount a small tmpfs here (needs root)");
        return;
    }
    let o = bin()
        .arg("run")
        .arg("--out")
        .arg(mnt.join("r"))
        .args(["--set", "particles.n=400", "--set", "container.radius=25", "--set", "run.production=3000"])
        .output()
        .unwrap();
    let _ = Command::new("umount").arg(&mnt).status();
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert_eq!(e.lines().filter(|l| l.starts_with("granclust: error")).count(), 1, "{e}");
    assert!(e.contains("No space left on device"), "{e}");
    assert_eq!(e.matches("No space left on device").count(), 1, "said once: {e}");
}

#[test]
fn a_checkpoint_keeps_its_way_of_finding_neighbours_when_auto_resolves_otherwise() {
    use granclust::record::RunCheckpoint;
    use granclust::run::{Checkpointing, RunOptions, run_scene};
    use granclust::scene::{Neighbours, SceneSource};
    // N = 400 in R = 25: "auto" takes cells here. A checkpoint written on lists (as another
    // version's rule for "auto" might have) is resumed under "auto" and continues on lists,
    // the same run bit for bit as one that ran through on lists.
    let sets = |mode: &str| -> Vec<String> {
        ["particles.n=400", "container.radius=25", "run.warmup=100", "run.production=300", "run.snapshots=false"]
            .iter()
            .map(|s| s.to_string())
            .chain([format!("engine.neighbours={mode}")])
            .collect()
    };
    let scene_of = |mode: &str| granclust::scene::Scene::parse(granclust::scene::DEFAULT_SCENE, &sets(mode)).unwrap();
    let (lists, auto) = (scene_of("lists"), scene_of("auto"));
    assert_eq!(auto.neighbours(), Neighbours::Cells);
    let options = |out: &Path, scene: &granclust::scene::Scene, resume, stop_at| {
        let mut o = RunOptions::quiet(out.to_path_buf(), None, None);
        o.analyze = false;
        let source = SceneSource::default_with(&sets(if scene.engine.neighbours == Neighbours::Auto {
            "auto"
        } else {
            "lists"
        }));
        o.checkpoints = Some(Checkpointing { source, interval: 0.0, resume, stop_at });
        o
    };
    let (a, b) = (tmp("mode-ref"), tmp("mode-int"));
    run_scene(&lists, &options(&a, &lists, None, None)).unwrap();
    let e = run_scene(&lists, &options(&b, &lists, None, Some(211.0))).err().unwrap().to_string();
    assert!(e.contains("interrupted"), "{e}");
    let cp = RunCheckpoint::read(&b).unwrap();
    let mut cells: Engine<Calendar> = edmd::build_fresh(&auto).unwrap();
    assert!(cells.restore(&cp.engine).is_err(), "a lists checkpoint does not fit a cells engine");
    run_scene(&auto, &options(&b, &auto, Some(cp), None)).unwrap();
    let mode = |dir: &Path| granclust::record::Summary::read(dir).unwrap().neighbours;
    assert_eq!((mode(&a), mode(&b)), (Some("lists".to_string()), Some("lists".to_string())));
    for f in ["timeseries.csv", "final_state.bin"] {
        assert!(std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
}

#[test]
fn a_state_from_the_other_neighbour_mode_is_refused_by_name() {
    // engine.cell_size = 2 gives both modes the same grid: only the lists section differs.
    let text = |mode: &str| {
        format!(
            "[container]\nradius = 15.0\n[particles]\nn = 300\n[collisions]\nrestitution = 0.8\n[wall]\nkind = \"thermal\"\n\
             [run]\nproduction = 1.0\n[engine]\ncell_size = 2.0\nneighbours = \"{mode}\"\n"
        )
    };
    let (lists, cells) = (common::scene(&text("lists")), common::scene(&text("cells")));
    let (mut a, mut b) = (common::engine(&lists), common::engine(&cells));
    a.advance_to(5.0).unwrap();
    b.advance_to(5.0).unwrap();
    let e = common::engine(&cells).restore(&a.save()).unwrap_err().to_string();
    assert!(e.contains("written with neighbour lists and the scene uses cells (engine.neighbours)"), "{e}");
    let e = common::engine(&lists).restore(&b.save()).unwrap_err().to_string();
    assert!(e.contains("written with cells and the scene uses neighbour lists (engine.neighbours)"), "{e}");
}
