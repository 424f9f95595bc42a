//! Property test of the scene parser: random TOML-ish text and random `--set` overrides never
//! panic, and every refusal is one line that names what is wrong.

use granclust::scene::{DEFAULT_SCENE, Scene};
use proptest::prelude::*;

const KEYS: &[&str] = &[
    "container.kind",
    "container.radius",
    "container.side",
    "particles.n",
    "particles.diameter",
    "particles.mass",
    "particles.temperature",
    "particles.placement",
    "particles.state",
    "collisions.restitution",
    "collisions.tc",
    "wall.kind",
    "wall.temperature",
    "run.seed",
    "run.warmup",
    "run.production",
    "run.snapshot_interval",
    "run.series_interval",
    "run.snapshots",
    "engine.cell_size",
    "engine.check_interval",
    "engine.collapse_window",
    "engine.collapse_min_advance",
    "lammps.kn",
    "lammps.steps_per_contact",
    "lammps.wall",
    "lammps.layer_width",
    "lammps.layer_damping",
    "bogus.key",
    "particles",
    "run.seed.deeper",
];
const VALUES: &[&str] = &[
    "0",
    "-1",
    "1",
    "2761",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "0.5",
    "1.0",
    "1.5",
    "\"circle\"",
    "\"periodic\"",
    "\"thermal\"",
    "\"elastic\"",
    "\"file\"",
    "\"lattice\"",
    "true",
    "false",
    "[1, 2]",
    "{ a = 1 }",
    "\"\"",
    "18446744073709551615",
    "9223372036854775807",
    "abc",
    "",
];

fn check(result: Result<Scene, granclust::error::SceneError>) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        let m = e.to_string();
        prop_assert!(!m.contains('\n'), "multi-line message: {m}");
        prop_assert!(
            m.starts_with("scene key `") || m.starts_with("override `") || m.starts_with("scene is not valid TOML"),
            "message does not name the key: {m}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn overrides_never_panic(picks in proptest::collection::vec((0..KEYS.len(), 0..VALUES.len()), 1..6)) {
        let overrides: Vec<String> = picks.iter().map(|&(k, v)| format!("{}={}", KEYS[k], VALUES[v])).collect();
        check(Scene::parse(DEFAULT_SCENE, &overrides))?;
    }

    #[test]
    fn arbitrary_text_never_panics(text in r"\PC{0,200}") {
        check(Scene::parse(&text, &[]))?;
    }

    #[test]
    fn mangled_default_scene_never_panics(cut in 0usize..2000, insert in r#"[\[\]="a-z0-9.\n ]{0,12}"#) {
        let base = DEFAULT_SCENE;
        let cut = cut.min(base.len());
        let cut = (0..=cut).rev().find(|&c| base.is_char_boundary(c)).unwrap_or(0);
        let text = format!("{}{}{}", &base[..cut], insert, &base[cut..]);
        check(Scene::parse(&text, &[]))?;
    }
}
