//! Observers on a schedule of simulated time (lumol's `Output`, DynamO's output plugins): each
//! says when it next wants the state, acts on it, and saves and restores itself for a
//! checkpoint; a [`Schedule`] advances the engine from one wanted time to the next.

use crate::{Engine, EngineError};

/// What an observer asks of the run after seeing the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Control {
    /// Go on.
    Continue,
    /// Write a checkpoint, then go on.
    Checkpoint,
    /// Write a checkpoint, then stop (a signal, or a requested stop time).
    Stop,
}

/// Something scheduled on simulated time that looks at the engine; `E` is the error type of
/// the program that runs it (it must take the engine's own errors, `E: From<EngineError>`).
///
/// A [`Schedule`] advances the engine to the earliest `next_time()` of its observers and calls
/// `observe` on every observer due then, in the order they were added. Times must come from
/// integer counters (k·Δt), never from accumulated sums, so that a resumed run stops at
/// bit-identical times.
pub trait Observer<E> {
    /// A short name (checkpoints store observer states under it).
    fn name(&self) -> &'static str;

    /// The next simulated time at which it wants the state (∞: never again).
    fn next_time(&self) -> f64;

    /// A fresh run starts (not called on resume): create outputs, write headers.
    fn start(&mut self, _e: &Engine) -> Result<(), E> {
        Ok(())
    }

    /// The engine is at `next_time()`; act and advance the own schedule.
    fn observe(&mut self, e: &Engine) -> Result<Control, E>;

    /// Makes the output so far durable and returns what a checkpoint must hold to continue
    /// exactly from here.
    fn save(&mut self) -> Result<Vec<u8>, E> {
        Ok(vec![])
    }

    /// Continues from what `save` returned (instead of `start`).
    fn restore(&mut self, _bytes: &[u8]) -> Result<(), E> {
        Ok(())
    }
}

/// Observers in the order they were added, served at their times. `O` is the observer type:
/// `dyn Observer<E>`, or a richer trait object of the program's own whose supertrait it is.
pub struct Schedule<O: ?Sized> {
    observers: Vec<Box<O>>,
    due: Vec<usize>,
}

impl<O: ?Sized> Default for Schedule<O> {
    fn default() -> Self {
        Schedule { observers: vec![], due: vec![] }
    }
}

impl<O: ?Sized> Schedule<O> {
    /// An empty schedule.
    pub fn new() -> Schedule<O> {
        Schedule::default()
    }

    /// Adds an observer; observers due at the same time are called in the order added.
    pub fn push(&mut self, o: Box<O>) {
        self.observers.push(o);
    }

    /// The observers, in order.
    pub fn observers_mut(&mut self) -> &mut [Box<O>] {
        &mut self.observers
    }

    /// Advances `engine` to `end`, serving every observer at its times. Returns early with the
    /// strongest request (`Checkpoint` or `Stop`) the observers due at one time made, the engine
    /// at that time: call again to go on. Returns `None` once the engine is at `end`.
    pub fn advance<E>(&mut self, engine: &mut Engine, end: f64) -> Result<Option<Control>, E>
    where
        O: Observer<E>,
        E: From<EngineError>,
    {
        loop {
            let t = self.observers.iter().map(|o| o.next_time()).fold(f64::INFINITY, f64::min);
            if t > end {
                break;
            }
            engine.advance_to(t)?;
            self.due.clear();
            self.due.extend((0..self.observers.len()).filter(|&k| self.observers[k].next_time() == t));
            let mut control = Control::Continue;
            for &k in &self.due {
                control = control.max(self.observers[k].observe(engine)?);
            }
            if control != Control::Continue {
                return Ok(Some(control));
            }
        }
        engine.advance_to(end)?;
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wall::WallRule;
    use crate::{Container, EngineConfig, RunRng};

    /// Counts its calls every `dt`, asking for a checkpoint at the third.
    struct Every {
        k: u64,
        dt: f64,
        seen: Vec<f64>,
    }

    impl Observer<EngineError> for Every {
        fn name(&self) -> &'static str {
            "every"
        }
        fn next_time(&self) -> f64 {
            self.k as f64 * self.dt
        }
        fn observe(&mut self, e: &Engine) -> Result<Control, EngineError> {
            self.seen.push(e.now());
            self.k += 1;
            Ok(if self.k == 3 { Control::Checkpoint } else { Control::Continue })
        }
    }

    #[test]
    fn observers_are_served_at_their_times_and_requests_return_early() {
        let cfg = EngineConfig::new(Container::Circle { radius: 10.0 }, 0.9, Some(WallRule::Elastic));
        let mut engine = Engine::new(&cfg, &[[0.0, 0.0], [3.0, 0.0]], &[[1.0, 0.0], [-1.0, 0.0]], RunRng::from_seed(1))
            .expect("two disks fit");
        let mut s: Schedule<Every> = Schedule::new();
        s.push(Box::new(Every { k: 0, dt: 0.5, seen: vec![] }));
        // The third call (t = 1.0) asks for a checkpoint: the schedule stops there.
        assert_eq!(s.advance::<EngineError>(&mut engine, 2.2).unwrap(), Some(Control::Checkpoint));
        assert_eq!(engine.now(), 1.0);
        // Going on serves t = 1.5 and 2.0, then ends at 2.2 exactly.
        assert_eq!(s.advance::<EngineError>(&mut engine, 2.2).unwrap(), None);
        assert_eq!(engine.now(), 2.2);
        assert_eq!(s.observers_mut()[0].seen, [0.0, 0.5, 1.0, 1.5, 2.0]);
    }
}
