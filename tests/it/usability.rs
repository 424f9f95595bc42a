//! What a new user meets first: usage errors in one line, no empty directories left by a
//! refused command, every scene variant one `--set` from the default, progress in logs.

use crate::common::{bin, tmp};

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn usage_errors_are_one_line_with_exit_code_2() {
    for (args, want) in [
        (vec!["theory", "--lambda", "-5"], "--lambda = -5: must be a finite number in [0, 1e12]"),
        (vec!["stability", "--lambda", "-5"], "--lambda = -5: must be a finite number in (0, 1e12]"),
        (vec!["analyze", "somewhere", "--bins", "abc"], "invalid value 'abc' for '--bins <BINS>'"),
        (vec!["run", "--no-such-flag"], "unexpected argument '--no-such-flag' found"),
        (vec!["no-such-command"], "unrecognized subcommand 'no-such-command'"),
    ] {
        let o = bin().args(&args).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(e.starts_with("granclust: error: ") && e.contains(want), "{args:?}: {e}");
    }
    // Help is not an error.
    let o = bin().args(["run", "--help"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&o.stdout).contains("--checkpoint-interval"));
}

#[test]
fn refused_commands_leave_no_output_directory() {
    let out = tmp("refused");
    let cases: Vec<Vec<String>> = vec![
        vec!["stability".into(), "--lambda".into(), "1e5".into(), "--f-range".into(), "0.5,0.1".into()],
        vec!["stability".into(), "--kmax".into(), "5,1".into()],
        vec![
            "run".into(),
            "--set".into(),
            "particles.placement=\"file\"".into(),
            "--set".into(),
            "particles.state=\"/nonexistent/final_state.bin\"".into(),
        ],
        vec!["theory".into(), "--f".into(), "2".into()],
        vec!["cross-check".into(), "--lmp".into(), "/nonexistent/lmp".into()],
    ];
    for args in cases {
        let o = bin().args(&args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} left {}", out.display());
    }
}

#[test]
fn every_scene_variant_is_one_set_from_the_default() {
    let check = |args: &[&str]| {
        let o = bin().args(["scene", "check"]).args(args).output().unwrap();
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        (j, stderr(&o))
    };
    let (j, e) = check(&["--set", "wall.kind=elastic"]);
    assert_eq!(j["wall"]["kind"], "elastic");
    assert!(e.contains("granclust: note: scene key `wall.temperature` = 1.0 dropped"), "{e}");
    let (j, e) = check(&["--set", "container.kind=periodic", "--set", "container.side=200"]);
    assert_eq!(j["container"]["kind"], "periodic");
    assert!(j["wall"].is_null());
    assert!(e.contains("`container.radius` = 100.0 dropped") && e.contains("[wall] dropped"), "{e}");
    // TOML has no integer exponent: an exact float is accepted where an integer is due.
    let (j, _) = check(&["--set", "particles.n=1e3"]);
    assert_eq!(j["particles"]["n"], 1000);
    let o = bin().args(["scene", "check", "--set", "particles.n=1.5e3", "--set", "particles.n=10.5"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("scene key `particles.n` = 10.5: must be an integer >= 1"), "{}", stderr(&o));
}

#[test]
fn progress_reaches_a_log_file_as_plain_lines() {
    let out = tmp("progress");
    let o = bin()
        .args(["run", "--no-analyze", "--out"])
        .arg(&out)
        .args(["--set", "particles.n=200", "--set", "container.radius=20", "--set", "run.production=2000"])
        .env("GRANCLUST_PROGRESS_INTERVAL", "0")
        .output()
        .unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    let lines: Vec<&str> = e.lines().filter(|l| l.starts_with("granclust run: ")).collect();
    assert!(lines.len() > 10, "{e}");
    let last = lines.last().unwrap();
    assert!(last.contains("% (t = ") && last.contains("eta") && last.contains("collisions/s"), "{last}");
    // No terminal escape codes in a log.
    assert!(!e.contains('\u{1b}'), "{e}");
}

#[test]
fn theory_names_what_lies_above_close_packing_and_where_it_wrote() {
    let out = tmp("theory-text");
    let o = bin().arg("theory").arg("--out").arg(&out).output().unwrap();
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("enskog: n_max/n_c = 1.06") && e.contains("(above close packing)"), "{e}");
    assert!(!e.contains("NaN"), "{e}");
    assert!(e.contains(&format!("outputs in {}", out.display())), "{e}");
}

/// The command-line reference in docs/ is what the clap definitions generate: a flag added,
/// renamed or documented differently fails here until `granclust reference >
/// docs/reference/cli.md` regenerates it.
#[test]
fn the_cli_reference_is_generated_from_the_definitions() {
    let o = bin().arg("reference").output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/cli.md");
    let stored = std::fs::read_to_string(&docs).unwrap();
    let generated = String::from_utf8(o.stdout).unwrap();
    assert!(generated.contains("## `granclust cross-check`") && generated.contains("--max-hours"), "{generated}");
    assert!(
        stored == generated,
        "docs/reference/cli.md is stale: regenerate it with `granclust reference > docs/reference/cli.md`"
    );
}

/// The Markdown files a user reads: README, CONTRIBUTING and everything under docs/.
fn user_documents() -> Vec<std::path::PathBuf> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md"), root.join("CONTRIBUTING.md")];
    let mut dirs = vec![root.join("docs")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()) {
            if e.is_dir() {
                dirs.push(e);
            } else if e.extension().is_some_and(|x| x == "md") {
                files.push(e);
            }
        }
    }
    files
}

/// Text outside fenced code blocks (commands there name files a user creates).
fn prose(text: &str) -> String {
    let mut inside = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
        } else if !inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// Every relative link or image (`](path)`, relative to its file) and every repository path
/// quoted in code spans (`` `docs/…` ``, `` `data/…` ``, …, relative to the root; ones with a
/// placeholder such as N, KEY or `<…>` excepted) names a file or directory that exists.
#[test]
fn every_link_and_path_in_the_documents_resolves() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let tops = ["docs/", "data/", "scripts/", "scenes/", "examples/", "crates/", "tests/", "python/", "lammps_inputs/"];
    let placeholder = |p: &str| {
        p.contains(['<', '>', '*', '{', '}', '$', '…'])
            || p.contains("...")
            || p.split(|c: char| !c.is_ascii_alphanumeric()).any(|w| ["N", "TAG", "KEY", "NAME"].contains(&w))
    };
    let mut broken = vec![];
    for f in user_documents() {
        let text = prose(&std::fs::read_to_string(&f).unwrap());
        let name = f.strip_prefix(root).unwrap().display().to_string();
        for (k, _) in text.match_indices("](") {
            let rest = &text[k + 2..];
            let target = &rest[..rest.find([')', ' ']).unwrap_or(rest.len())];
            let path = target.split('#').next().unwrap();
            if path.is_empty() || target.contains("://") || target.starts_with("mailto:") {
                continue;
            }
            if !f.parent().unwrap().join(path).exists() {
                broken.push(format!("{name}: link ({target})"));
            }
        }
        for span in text.split('`').skip(1).step_by(2) {
            let path = span.trim_end_matches(['/', '.', ',']);
            let quoted = tops.iter().any(|t| path.starts_with(t)) && !path.contains(' ') && !placeholder(path);
            if quoted && !root.join(path).exists() {
                broken.push(format!("{name}: `{path}`"));
            }
        }
    }
    assert!(broken.is_empty(), "paths that do not exist:\n{}", broken.join("\n"));
}
