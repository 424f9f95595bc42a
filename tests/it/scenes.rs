//! Scene files: every good/ file parses; every bad/ file is refused with exactly the message
//! on its first line (`# expect: …`, or `# expect-prefix: …` where the TOML parser words it).

use granclust::scene::Scene;
use std::path::Path;

fn files(dir: &str) -> Vec<std::path::PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes").join(dir);
    let mut v: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    assert!(!v.is_empty(), "no scenes in {}", d.display());
    v
}

#[test]
fn good_scenes_parse() {
    for p in files("good") {
        let text = std::fs::read_to_string(&p).unwrap();
        Scene::parse(&text, &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
}

#[test]
fn bad_scenes_fail_with_their_exact_message() {
    for p in files("bad") {
        let text = std::fs::read_to_string(&p).unwrap();
        let first = text.lines().next().unwrap();
        let err = Scene::parse(&text, &[]).err().unwrap_or_else(|| panic!("{} was accepted", p.display()));
        let msg = err.to_string();
        assert!(!msg.contains('\n'), "{}: message spans lines: {msg}", p.display());
        if let Some(want) = first.strip_prefix("# expect: ") {
            assert_eq!(msg, want, "{}", p.display());
        } else if let Some(want) = first.strip_prefix("# expect-prefix: ") {
            assert!(msg.starts_with(want), "{}: {msg}", p.display());
        } else {
            panic!("{} lacks an `# expect:` line", p.display());
        }
    }
}

/// `--set` overrides are validated like file keys, and malformed ones are refused.
#[test]
fn overrides_are_validated() {
    let base = granclust::scene::DEFAULT_SCENE;
    let e = |o: &str| Scene::parse(base, &[o.to_string()]).unwrap_err().to_string();
    assert_eq!(e("particles.n"), "override `particles.n` is not of the form key=value (e.g. particles.n=2761)");
    assert_eq!(e("particles..n=3"), "override `particles..n=3` is not of the form key=value (e.g. particles.n=2761)");
    assert_eq!(e("particles.n=-4"), "scene key `particles.n` = -4: must be an integer >= 1");
    assert_eq!(e("wall.kind=sticky"), "scene key `wall.kind` = \"sticky\": must be one of \"thermal\", \"elastic\"");
    assert_eq!(
        e("container.radius.x=1"),
        "scene key `container.radius` = 100.0: is not a table, so it has no sub-keys"
    );
    let s = Scene::parse(base, &["particles.n=500".into(), "collisions.tc=1e-4".into()]).unwrap();
    assert_eq!((s.particles.n, s.collisions.tc), (500, Some(1e-4)));
}

/// The ready scenes of `scenes/` (named in the README and the guide) are valid, and
/// `scenes/seed-n2761.toml` is the embedded default scene and `scenes/tradeoff-n150.toml` the
/// trade-off study's, key for key.
#[test]
fn the_ready_scenes_parse_and_the_seed_scene_is_the_default() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut names = vec![];
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let s = Scene::parse(&text, &[]).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        names.push(p.file_name().unwrap().to_string_lossy().to_string());
        if let Some(n) = names.last().unwrap().strip_prefix("seed-n").and_then(|r| r.strip_suffix(".toml")) {
            assert_eq!(s.particles.n.to_string(), n, "{}", p.display());
            assert_eq!(s.collisions.restitution, 0.888, "{}", p.display());
        }
    }
    names.sort();
    assert_eq!(
        names,
        [
            "crosscheck-small.toml",
            "periodic-gas.toml",
            "seed-n1716.toml",
            "seed-n2761.toml",
            "seed-n5055.toml",
            "seed-n700.toml",
            "tradeoff-n150.toml"
        ]
    );
    let seed = std::fs::read_to_string(dir.join("seed-n2761.toml")).unwrap();
    assert_eq!(Scene::parse(&seed, &[]).unwrap(), Scene::default_scene());
    let tradeoff = std::fs::read_to_string(dir.join("tradeoff-n150.toml")).unwrap();
    assert_eq!(Scene::parse(&tradeoff, &[]).unwrap(), Scene::tradeoff_scene());
}

/// Every key a scene file may hold is in docs/reference/scene.md, and the reference names no
/// key the reader does not take.
#[test]
fn every_scene_key_is_in_the_reference_and_only_those() {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/reference/scene.md")).unwrap();
    let mut keys = vec![];
    for (section, names) in granclust::scene::KEYS {
        for k in names {
            let key = format!("{section}.{k}");
            assert!(doc.contains(&format!("| `{key}` |")), "docs/reference/scene.md lacks a row for `{key}`");
            keys.push(key);
        }
    }
    let rows = doc.lines().filter_map(|l| l.strip_prefix("| `")?.split('`').next()).filter(|k| k.contains('.'));
    for r in rows {
        assert!(
            keys.iter().any(|k| k == r) || r.ends_with(".toml"),
            "docs/reference/scene.md documents `{r}`, which no scene takes"
        );
    }
}
