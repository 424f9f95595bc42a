//! `granclust export`: trajectories read back — by a parser here and, for the LAMMPS dump, by
//! LAMMPS's own `read_dump` — equal the snapshots the Rust reader returns, bit for bit at the
//! file's f32 precision; frame selection and bad input.

use crate::common::{bin, have_lammps, tmp_dir};
use granclust::io::snapshot;
use std::path::Path;

fn short_run(dir: &Path) {
    let o = bin()
        .args(["run", "--no-analyze", "--set", "particles.n=200", "--set", "run.warmup=5"])
        .args(["--set", "run.production=60", "--set", "run.snapshot_interval=5", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn export(dir: &Path, args: &[&str]) -> std::process::Output {
    bin().arg("export").arg(dir).args(args).output().unwrap()
}

/// (time, rows of the 4 numbers x y vx vy) per frame of an extended XYZ file, checking each
/// frame's header.
fn read_extxyz(text: &str, n: usize) -> Vec<(f64, Vec<[f32; 4]>)> {
    let mut lines = text.lines();
    let mut frames = vec![];
    while let Some(count) = lines.next() {
        assert_eq!(count.parse::<usize>().unwrap(), n);
        let head = lines.next().unwrap();
        assert!(head.starts_with("Lattice=\"200 0 0 0 200 0 0 0 1\" Origin=\"-100 -100 -0.5\""), "{head}");
        assert!(
            head.contains("Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1") && head.ends_with("pbc=\"F F F\""),
            "{head}"
        );
        let time: f64 = head.split("Time=").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
        let rows = (0..n)
            .map(|_| {
                let f: Vec<&str> = lines.next().unwrap().split(' ').collect();
                assert_eq!((f[0], f[3], f[6], f[7]), ("X", "0", "0", "0.5"));
                [f[1], f[2], f[4], f[5]].map(|t| t.parse::<f32>().unwrap())
            })
            .collect();
        frames.push((time, rows));
    }
    frames
}

fn same_bits(rows: &[[f32; 4]], f: &snapshot::Frame) {
    assert_eq!(rows.len(), f.x.len());
    for (r, (x, v)) in rows.iter().zip(f.x.iter().zip(&f.v)) {
        let want = [x[0], x[1], v[0], v[1]].map(|w| (w as f32).to_bits());
        assert_eq!(r.map(f32::to_bits), want, "{r:?} against {x:?} {v:?}");
    }
}

#[test]
fn extxyz_holds_every_snapshot_bit_for_bit() {
    let root = tmp_dir("export");
    let run = root.join("run");
    short_run(&run);
    let snaps = snapshot::read(&run.join("snapshots.bin")).unwrap();
    assert_eq!(snaps.header.precision, 4);
    let o = export(&run, &["--format", "extxyz"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let frames = read_extxyz(&std::fs::read_to_string(run.join("trajectory.extxyz")).unwrap(), 200);
    assert_eq!(frames.len(), snaps.frames.len());
    for ((t, rows), f) in frames.iter().zip(&snaps.frames) {
        assert_eq!(*t, f.time);
        same_bits(rows, f);
    }
    // Every third frame from 1, into a file of one's choice.
    let out = root.join("pick.extxyz");
    let o = export(&run, &["--format", "extxyz", "--frames", "1::3", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let picked = read_extxyz(&std::fs::read_to_string(&out).unwrap(), 200);
    let want: Vec<usize> = (1..snaps.frames.len()).step_by(3).collect();
    assert_eq!(picked.len(), want.len());
    for ((t, rows), &k) in picked.iter().zip(&want) {
        assert_eq!(*t, snaps.frames[k].time);
        same_bits(rows, &snaps.frames[k]);
    }
}

#[test]
fn lammps_reads_the_dump_back_as_the_snapshot() {
    let root = tmp_dir("export-dump");
    let run = root.join("run");
    short_run(&run);
    let snaps = snapshot::read(&run.join("snapshots.bin")).unwrap();
    let o = export(&run, &["--format", "lammps-dump"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(run.join("trajectory.lammpstrj")).unwrap();
    assert_eq!(text.matches("ITEM: TIMESTEP\n").count(), snaps.frames.len());
    assert!(text.starts_with(&format!(
        "ITEM: TIME\n{}\nITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n200\nITEM: BOX BOUNDS ff ff ff\n-100 100\n-100 100\n-0.5 0.5\nITEM: ATOMS id type x y z vx vy vz radius\n",
        snaps.frames[0].time
    )));
    // Every atom row ends in its radius, d/2 (`atom_style sphere`'s column, OVITO's Radius).
    let rows = text.lines().filter(|l| l.split(' ').count() == 9);
    assert_eq!(rows.clone().count(), 200 * snaps.frames.len());
    assert!(rows.into_iter().all(|l| l.ends_with(" 0.5")));
    if !have_lammps() {
        return;
    }
    // LAMMPS's own reader: frame 7 into a fresh 2D box, written back at 17 digits.
    let k = 7;
    let input = format!(
        "units lj\ndimension 2\natom_style atomic\nboundary f f p\nregion box block -100 100 -100 100 -0.5 0.5\ncreate_box 1 box\nmass 1 1\n\
         read_dump {} {k} x y vx vy box yes add keep\nwrite_dump all custom {} id x y vx vy modify sort id format float %.17g\n",
        run.join("trajectory.lammpstrj").display(),
        root.join("back.txt").display()
    );
    std::fs::write(root.join("in.read"), input).unwrap();
    let o = std::process::Command::new("lmp")
        .args(["-in", "in.read", "-log", "none", "-screen", "none"])
        .current_dir(&*root)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let back = std::fs::read_to_string(root.join("back.txt")).unwrap();
    let rows: Vec<[f32; 4]> = back
        .lines()
        .skip_while(|l| !l.starts_with("ITEM: ATOMS"))
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(' ').map(|t| t.parse().unwrap()).collect();
            // LAMMPS holds the decimal as the nearest f64; its nearest f32 is the stored one.
            [f[1], f[2], f[3], f[4]].map(|v| v as f32)
        })
        .collect();
    same_bits(&rows, &snaps.frames[k]);
}

#[test]
fn bad_export_input_is_one_line() {
    let root = tmp_dir("export-bad");
    let run = root.join("run");
    short_run(&run);
    for (args, want) in [
        (vec!["--format", "pdb"], "granclust: error: --format = \"pdb\": allowed: extxyz, lammps-dump or gsd"),
        (vec!["--format", "extxyz", "--frames", "3:1"], "granclust: error: --frames = \"3:1\": an empty range"),
        (
            vec!["--format", "extxyz", "--frames", "500:"],
            "granclust: error: --frames 500::1 selects no frame: the file holds 13",
        ),
    ] {
        let o = export(&run, &args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.starts_with(want) && err.lines().count() == 1, "{args:?}: {err}");
    }
    assert!(!run.join("trajectory.extxyz").exists(), "a refused export writes nothing");
    let o = export(&root, &["--format", "extxyz"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("no snapshots.bin"));
}

/// Issue 37: `analyze` refused a `snapshots.bin` whose CRC-32 did not match the run's record,
/// but `export`, `movie` and `snapshot` read the same damaged file and exited 0, writing the
/// damaged positions. Every reader now goes through the record layer's verification: 64
/// zeroed bytes in the middle of the file are refused by all four in one line, and nothing is
/// written.
#[test]
fn issue_37_every_reader_refuses_a_damaged_snapshot_file() {
    let root = tmp_dir("export-damaged");
    let run = root.join("run");
    short_run(&run);
    let path = run.join("snapshots.bin");
    let mut bytes = std::fs::read(&path).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid..mid + 64].fill(0);
    std::fs::write(&path, &bytes).unwrap();
    let before: Vec<_> = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().file_name()).collect();
    let out = root.join("elsewhere");
    std::fs::create_dir_all(&out).unwrap();
    for args in [
        vec!["analyze".to_string(), run.display().to_string()],
        vec!["export".into(), run.display().to_string(), "--format".into(), "extxyz".into()],
        vec!["movie".into(), run.display().to_string(), "--out".into(), out.join("m.gif").display().to_string()],
        vec![
            "snapshot".into(),
            run.display().to_string(),
            "--frame".into(),
            "0".into(),
            "--out".into(),
            out.join("s.png").display().to_string(),
        ],
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("mixes runs: snapshots.bin") && err.contains("CRC-32"), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    }
    let after: Vec<_> = std::fs::read_dir(&run).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(before.len(), after.len(), "a refused reader wrote into the run: {after:?}");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0, "a refused reader wrote its output");
}
