//! `granclust theory`: the arguments turned into [`TheoryOptions`], the report into text.

use super::{EXIT_OK, SceneArgs, load_scene};
use anyhow::Result;
use granclust::study::theory::{Relations, TheoryOptions, theory};
use std::path::PathBuf;

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Cr {
    /// Grossman, Zhou & Ben-Naim (1997).
    Grossman,
    /// Enskog-type (Jenkins & Richman 1985).
    Enskog,
    /// Both.
    Both,
}

#[derive(clap::Args, Debug)]
#[command(allow_negative_numbers = true)]
pub struct TheoryArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Constitutive relations to solve.
    #[arg(long, value_enum, default_value_t = Cr::Both)]
    cr: Cr,
    /// Grossman Λ directly (else from the scene's R, d, ε).
    #[arg(long)]
    lambda: Option<f64>,
    /// Mean density f = N/(n_c π R²) directly (else from the scene's N, R, d).
    #[arg(long)]
    f: Option<f64>,
    /// Radial points in the output.
    #[arg(long, default_value_t = 200)]
    points: usize,
    /// Output directory.
    #[arg(long, default_value = "granclust-theory")]
    out: PathBuf,
}

pub fn run(a: TheoryArgs) -> Result<u8> {
    let scene = load_scene(&a.scene)?;
    let relations = match a.cr {
        Cr::Grossman => Relations::Grossman,
        Cr::Enskog => Relations::Enskog,
        Cr::Both => Relations::Both,
    };
    let opts = TheoryOptions { relations, lambda: a.lambda, f: a.f, points: a.points, out: a.out.clone() };
    let (_, profiles) = theory(&scene, &opts)?;
    for p in &profiles {
        // Above close packing (the Enskog-type relation allows it) 1 − n_max/n_c < 0 has no
        // logarithm: say so instead of printing NaN.
        let gap = if p.n_max_over_nc > 1.0 {
            "above close packing".to_string()
        } else {
            format!("log10(1 - n_max/n_c) = {:.3}", p.log10_one_minus_n_max_over_nc)
        };
        eprintln!(
            "granclust theory: {}: n_max/n_c = {:.10} ({gap}), p/(n_c T0) = {:.6e}, residual {:.1e}",
            p.relation, p.n_max_over_nc, p.pressure_over_nc_t0, p.normalization_residual
        );
    }
    eprintln!("granclust theory: outputs in {} (theory.json, theory_profile.csv, theory_profile.png)", a.out.display());
    Ok(EXIT_OK)
}
