//! The trade-off's studies, each a list of measured configurations ([`Entry`]).

use super::{Ctx, Entry, accuracy};
use crate::edmd;
use crate::error::Result;
use crate::io::snapshot;
use crate::lammps::run::{LammpsRunOptions, run_lammps};
use crate::observe::analysis::{self, Analysis};
use crate::pool::pool;
use crate::record::{RunDir, Summary};
use crate::run::{DEFAULT_PROFILE_BINS, RunOptions, analyze_and_record, run_scene};
use crate::scene::{Container, LammpsWall, Placement, Scene};
use std::time::Instant;

/// LAMMPS stiffness kn and time step dt = t_c/n_c.
pub(super) fn lammps_grid(cx: &Ctx, base: &Scene, reference: &Analysis) -> Result<Vec<Entry>> {
    let kns: &[f64] = if cx.quick { &[1e3, 1e5] } else { &[1e3, 1e4, 1e5, 1e6] };
    let ncs: &[f64] = if cx.quick { &[25.0, 50.0] } else { &[25.0, 50.0, 100.0] };
    let eps = base.collisions.restitution;
    let lmp = cx.lmp.clone().ok_or_else(|| crate::err!("the LAMMPS grid needs LAMMPS"))?;
    let grid: Vec<(f64, f64)> = kns.iter().flat_map(|&k| ncs.iter().map(move |&n| (k, n))).collect();
    let results = pool(cx.jobs, grid, |(kn, nc)| -> Result<Entry> {
        let name = format!("lammps-kn{kn:e}-nc{nc}");
        let scene = cx.small(|s| {
            s.lammps.kn = kn;
            s.lammps.steps_per_contact = nc;
        })?;
        let contact = crate::lammps::deck::build(&scene).map_err(|e| crate::err!("{e}"))?.contact;
        let achieved = crate::lammps::checks::two_disk_restitution(
            &lmp,
            &cx.out.join("runs").join(format!("{name}-pair")),
            kn,
            eps,
            nc,
        )?;
        let (an, o) = cx.lammps(&scene, &name)?;
        let mut e = Entry {
            study: "lammps",
            label: name,
            kn: Some(kn),
            steps_per_contact: Some(nc),
            n: Some(scene.particles.n),
            production: Some(scene.run.production),
            steps_per_time_unit: Some(1.0 / contact.dt),
            wall_seconds_per_time_unit: Some(o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time),
            restitution_target: Some(eps),
            restitution_achieved: Some(achieved),
            max_overlap_over_d: Some(o.max_overlap),
            typical_overlap_over_d: Some(contact.typical_overlap),
            lammps_wall: Some(scene.lammps.wall_name()),
            ..Default::default()
        };
        accuracy(&mut e, &an, reference);
        cx.say(&format!(
            "LAMMPS kn = {kn:e}, n_c = {nc}: {:.4} s per time unit, epsilon {achieved:.5} (target {eps}), profile chi2/bin {:.2}",
            e.wall_seconds_per_time_unit.unwrap_or(f64::NAN),
            e.profile_chi2_per_bin.unwrap_or(f64::NAN)
        ));
        Ok(e)
    });
    results.into_iter().collect()
}

/// LAMMPS thermal wall: Langevin layer widths and damping times against the exact wall.
pub(super) fn wall_study(cx: &Ctx, reference: &Analysis) -> Result<Vec<Entry>> {
    // (label, exact wall, layer width, layer damping)
    let configs: Vec<(String, bool, f64, f64)> = if cx.quick {
        vec![("layer w=2 damping=1".into(), false, 2.0, 1.0), ("exact".into(), true, 2.0, 1.0)]
    } else {
        let mut v: Vec<(String, bool, f64, f64)> = [(1.0, 1.0), (2.0, 1.0), (4.0, 1.0), (2.0, 0.25), (2.0, 4.0)]
            .iter()
            .map(|&(w, g)| (format!("layer w={w} damping={g}"), false, w, g))
            .collect();
        v.push(("exact".into(), true, 2.0, 1.0));
        v
    };
    let results = pool(cx.jobs, configs, |(label, exact, width, damping)| -> Result<Entry> {
        let scene = cx.small(|s| {
            s.lammps.wall = if exact { LammpsWall::Exact } else { LammpsWall::Layer };
            s.lammps.layer_width = width;
            s.lammps.layer_damping = damping;
        })?;
        let name = format!("wall-{}", label.replace([' ', '='], "_"));
        let (an, o) = cx.lammps(&scene, &name)?;
        let mut e = Entry {
            study: "wall",
            label: label.clone(),
            n: Some(scene.particles.n),
            production: Some(scene.run.production),
            steps_per_time_unit: Some(1.0 / o.deck_dt),
            wall_seconds_per_time_unit: Some(o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time),
            max_overlap_over_d: Some(o.max_overlap),
            kn: Some(scene.lammps.kn),
            steps_per_contact: Some(scene.lammps.steps_per_contact),
            // The deck the run used recorded it in summary.json: no second deck to build.
            typical_overlap_over_d: o.summary.lammps.as_ref().map(|l| l.typical_overlap_over_d),
            lammps_wall: Some(scene.lammps.wall_name()),
            lammps_realized_wall_temperature: o
                .summary
                .lammps
                .as_ref()
                .and_then(|l| l.exact_wall.as_ref())
                .and_then(|w| w.realized_wall_temperature_over_t0.zip(w.realized_wall_temperature_over_t0_error)),
            ..Default::default()
        };
        accuracy(&mut e, &an, reference);
        cx.say(&format!(
            "LAMMPS wall {label}: {:.4} s per time unit, T/T0 {:.4} (native {:.4})",
            e.wall_seconds_per_time_unit.unwrap_or(f64::NAN),
            an.mean_temperature_over_t0,
            reference.mean_temperature_over_t0
        ));
        Ok(e)
    });
    results.into_iter().collect()
}

/// Native TC threshold t_c on the dense seed scene.
pub(super) fn tc_study(cx: &Ctx) -> Result<Vec<Entry>> {
    let tcs: Vec<Option<f64>> =
        if cx.quick { vec![None, Some(1e-2)] } else { vec![None, Some(1e-5), Some(1e-3), Some(1e-1)] };
    let results = pool(cx.jobs, tcs, |tc| -> Result<(Option<f64>, Analysis, Summary)> {
        let scene = cx.seed(|s| {
            if !cx.quick {
                s.run.production = 20000.0;
            }
            s.collisions.tc = tc;
        })?;
        let name = tc.map_or("tc-off".to_string(), |t| format!("tc-{t:e}"));
        let (an, s) = cx.native(&scene, &name)?;
        cx.say(&format!(
            "native TC t_c = {}: {:.3e} collisions/s",
            tc.map_or("off".into(), |t| format!("{t:e}")),
            s.collisions_per_second.unwrap_or(f64::NAN)
        ));
        Ok((tc, an, s))
    });
    let results: Vec<_> = results.into_iter().collect::<Result<_>>()?;
    let reference = &results[0].1;
    Ok(results
        .iter()
        .map(|(tc, an, s)| {
            let collisions = s.collisions.map_or(f64::NAN, |c| c as f64);
            let mut e = Entry {
                study: "tc",
                label: tc.map_or("off".into(), |t| format!("t_c = {t:e}")),
                tc: *tc,
                n: Some(s.n),
                production: Some(s.production_time),
                wall_seconds_per_time_unit: s.wall_seconds_per_time_unit,
                collisions_per_second: s.collisions_per_second,
                collisions_per_time_unit: Some(collisions / s.simulated_time),
                elastic_fraction: s.tc_elastic_collisions.map(|k| k as f64 / collisions),
                ..Default::default()
            };
            accuracy(&mut e, an, reference);
            e
        })
        .collect())
}

/// Production length against the error bars: one long native run analysed over growing prefixes.
pub(super) fn production_study(cx: &Ctx) -> Result<Vec<Entry>> {
    let scene = cx.seed(|_| {})?;
    cx.say(&format!("native production run of {} time units for the error-versus-length study", scene.run.production));
    let dir = cx.out.join("runs").join("production");
    let opts =
        RunOptions::quiet(dir.clone(), None, None).with_predicted_seconds(crate::plan::predict_native_seconds(&scene));
    let wall = run_scene(&scene, &opts)?.wall_seconds;
    // The whole run is analysed as `analyze` would (summary.json, figures); prefixes below.
    analyze_and_record(&dir, DEFAULT_PROFILE_BINS)?;
    let data = RunDir::load(&dir)?;
    let per_unit = wall / (scene.run.warmup + scene.run.production);
    let mut out = vec![];
    for k in [16.0, 8.0, 4.0, 2.0, 1.0] {
        let t = scene.run.production / k;
        let an = match analysis::analyse(&data.input(DEFAULT_PROFILE_BINS, scene.run.warmup + t)) {
            Ok(a) => a,
            Err(e) => {
                cx.say(&format!("production {t}: not analysable ({e})"));
                continue;
            }
        };
        out.push(Entry {
            study: "production",
            label: format!("production = {t}"),
            n: Some(scene.particles.n),
            production: Some(t),
            wall_seconds_per_time_unit: Some(per_unit),
            n_max_over_nc: Some((an.n_max_over_nc_com_frame, an.n_max_over_nc_com_frame_error)),
            sigma_over_r: Some((an.com.sigma_over_r, an.com.sigma_over_r_error)),
            mean_temperature_over_t0: Some(an.mean_temperature_over_t0),
            ..Default::default()
        });
    }
    if out.is_empty() {
        return Err(crate::failed!("the production study's run gave no analysable prefix"));
    }
    Ok(out)
}

/// Event-driven against soft-disk cost versus N at the seed's ε: both start from the same
/// warmed-up cluster (the native state handed to LAMMPS).
pub(super) fn methods_study(cx: &Ctx, ns: &[usize]) -> Result<Vec<Entry>> {
    let (warm, span, lspan) = if cx.quick { (100.0, 20.0, 2.0) } else { (3000.0, 300.0, 10.0) };
    let mut out = vec![];
    for &n in ns {
        let scene = cx.seed(|s| s.particles.n = n)?;
        let mut e: edmd::Engine<edmd::Calendar> = edmd::build_fresh(&scene)?;
        e.advance_to(warm)?;
        let c0 = e.counts().pair_collisions;
        let t = Instant::now();
        e.advance_to(warm + span)?;
        let native = t.elapsed().as_secs_f64() / span;
        let coll = (e.counts().pair_collisions - c0) as f64;
        let state = cx.out.join("runs").join(format!("methods-n{n}-state.bin"));
        let (x, v) = e.state();
        let Container::Circle { radius } = scene.container else { unreachable!("the seed scene is a circle") };
        let header = snapshot::Header {
            precision: 8,
            n: n as u64,
            diameter: scene.particles.diameter,
            periodic: false,
            size: radius,
            run_tag: 0,
        };
        snapshot::write_state(&state, header, e.now(), &x, &v)?;
        let lscene = cx.seed(|s| {
            s.particles.n = n;
            s.particles.placement = Placement::File(state.clone());
            s.run.warmup = 0.0;
            s.run.production = lspan;
            s.run.snapshot_interval = lspan;
        })?;
        let lmp = cx.lmp.clone().ok_or_else(|| crate::err!("the methods study needs LAMMPS"))?;
        let dir = cx.out.join("runs").join(format!("methods-lammps-n{n}"));
        let opts = LammpsRunOptions::quiet(dir, lmp)
            .with_predicted_seconds(crate::plan::predict_lammps_seconds(&lscene, None));
        let o = run_lammps(&lscene, &opts)?;
        let lammps = o.loop_seconds.unwrap_or(o.wall_seconds) / o.simulated_time;
        cx.say(&format!(
            "N = {n}: native {native:.3e} s per time unit ({:.0} collisions per time unit), LAMMPS {lammps:.3e} s per time unit",
            coll / span
        ));
        out.push(Entry {
            study: "methods",
            label: "native".into(),
            n: Some(n),
            production: Some(span),
            wall_seconds_per_time_unit: Some(native),
            collisions_per_second: Some(coll / (native * span)),
            collisions_per_time_unit: Some(coll / span),
            ..Default::default()
        });
        out.push(Entry {
            study: "methods",
            label: "lammps".into(),
            n: Some(n),
            kn: Some(lscene.lammps.kn),
            steps_per_contact: Some(lscene.lammps.steps_per_contact),
            production: Some(o.simulated_time),
            steps_per_time_unit: Some(1.0 / o.deck_dt),
            wall_seconds_per_time_unit: Some(lammps),
            max_overlap_over_d: Some(o.max_overlap),
            ..Default::default()
        });
    }
    Ok(out)
}
