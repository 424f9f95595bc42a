//! The engine on its own, without the granclust harness: elastic hard disks in a circle whose
//! wall is thermal at T0 relax to equilibrium at T0, so the kinetic energy per disk tends to
//! T0 (two degrees of freedom of T0/2 each). An observer samples it on a schedule.
//!
//! `cargo run --release -p granclust-engine --example thermal_gas`

use granclust_engine::wall::WallRule;
use granclust_engine::{
    Container, Control, Engine, EngineConfig, EngineError, Observer, RunRng, Schedule, maxwellian_velocities, placement,
};

/// Mean kinetic energy per disk every `dt` of simulated time.
struct Temperature {
    dt: f64,
    k: u64,
    samples: Vec<f64>,
}

impl Observer<EngineError> for Temperature {
    fn name(&self) -> &'static str {
        "temperature"
    }
    fn next_time(&self) -> f64 {
        self.k as f64 * self.dt
    }
    fn observe(&mut self, e: &Engine) -> Result<Control, EngineError> {
        self.samples.push(e.kinetic_energy() / e.len() as f64);
        self.k += 1;
        Ok(Control::Continue)
    }
}

/// Runs `n` elastic disks (d = m = 1) in a circle of radius `radius` with a thermal wall at
/// T0 = 1 from a cold start (T = 0.2) to `t_end`; returns the mean kinetic energy per disk
/// over the second half, in units of T0.
pub fn mean_energy_per_disk(n: usize, radius: f64, t_end: f64) -> Result<f64, EngineError> {
    let container = Container::Circle { radius };
    let cfg = EngineConfig::new(container, 1.0, Some(WallRule::Thermal { t_over_m: 1.0 }));
    let mut rng = RunRng::from_seed(7);
    let x = placement::random(&container, n, 1.0, &mut rng)?;
    let v = maxwellian_velocities(n, 0.2, false, &mut rng);
    let mut engine: Engine = Engine::new(&cfg, &x, &v, rng)?;
    let mut schedule: Schedule<Temperature> = Schedule::new();
    schedule.push(Box::new(Temperature { dt: 1.0, k: 0, samples: vec![] }));
    while schedule.advance::<EngineError>(&mut engine, t_end)?.is_some() {}
    let samples = &schedule.observers_mut()[0].samples;
    let late = &samples[samples.len() / 2..];
    Ok(late.iter().sum::<f64>() / late.len() as f64)
}

#[allow(dead_code)]
fn main() -> Result<(), EngineError> {
    let e = mean_energy_per_disk(400, 20.0, 400.0)?;
    println!("kinetic energy per disk over the second half: {e:.4} T0 (equilibrium: 1)");
    Ok(())
}
