//! `granclust scene default|check`: print the embedded default scene, validate a scene.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use clap::Subcommand;

#[derive(Subcommand, Debug)]
pub enum SceneCmd {
    /// Print the embedded default scene (TOML, with comments).
    Default,
    /// Validate a scene (with overrides) and print it resolved, as JSON.
    Check(SceneArgs),
}

pub fn run(cmd: SceneCmd) -> Result<u8> {
    match cmd {
        SceneCmd::Default => print!("{}", granclust::scene::DEFAULT_SCENE),
        SceneCmd::Check(a) => {
            let s = load_scene(&a)?;
            println!("{}", serde_json::to_string_pretty(&s)?);
        }
    }
    Ok(EXIT_OK)
}
