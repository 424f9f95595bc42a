//! Progress of long work on stderr: an indicatif bar on a terminal, and a plain line at most
//! every ~30 s otherwise (a log file, a Slurm job), so batch users see progress too.
//!
//! A plain line reads `granclust run: 42.0 % (t = 4200 of 10000), elapsed 1m02s, eta 1m25s,
//! 2.10e6 collisions/s`. The interval can be changed with the environment variable
//! `GRANCLUST_PROGRESS_INTERVAL` (seconds; 0 prints at every update), which the tests use.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Seconds between plain progress lines when stderr is not a terminal.
pub const PLAIN_INTERVAL_SECONDS: f64 = 30.0;

/// Where a progress report goes.
enum Sink {
    /// Nowhere (quiet runs inside larger jobs).
    Hidden,
    /// An indicatif bar on a terminal.
    Bar(ProgressBar),
    /// Plain lines, at most one per interval.
    Lines(Arc<Lines>),
}

/// State of the plain-line sink, shared with an optional heartbeat thread.
struct Lines {
    interval: Duration,
    /// When the last line was printed.
    last: Mutex<Option<Instant>>,
    /// The last reported amount done and rate text (what a heartbeat repeats).
    latest: Mutex<(f64, String)>,
    /// The first report: when and how much was done (a resumed run starts part-way).
    first: Mutex<Option<(Instant, f64)>>,
    /// Work done before this process that appeared in the amount done after the first report
    /// (a sweep's run resumed from its checkpoint), left out of the rate.
    resumed: Mutex<f64>,
    stop: AtomicBool,
}

/// Progress of one piece of work measured in some unit (simulated time, points, runs).
pub struct Progress {
    label: String,
    unit: String,
    total: f64,
    started: Instant,
    sink: Sink,
    /// Whether anything has been reported yet (the bar's estimate restarts at the first report).
    reported: AtomicBool,
    /// The bar's last `set_resumed` amount, as f64 bits (its estimate restarts when it grows).
    bar_resumed: AtomicU64,
    heartbeat: Option<std::thread::JoinHandle<()>>,
}

fn plain_interval() -> Duration {
    let s = std::env::var("GRANCLUST_PROGRESS_INTERVAL")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v >= 0.0)
        .unwrap_or(PLAIN_INTERVAL_SECONDS);
    Duration::from_secs_f64(s)
}

/// `1m02s`, `3h05m`, `12s`.
pub fn duration_text(seconds: f64) -> String {
    if !seconds.is_finite() || seconds < 0.0 {
        return "?".into();
    }
    let s = seconds.round() as u64;
    match s {
        0..60 => format!("{s}s"),
        60..3600 => format!("{}m{:02}s", s / 60, s % 60),
        _ => format!("{}h{:02}m", s / 3600, (s % 3600) / 60),
    }
}

impl Progress {
    /// Progress of `label` towards `total` units called `unit` ("t" for simulated time), shown
    /// as a bar on a terminal and as plain lines elsewhere.
    pub fn new(label: &str, unit: &str, total: f64) -> Progress {
        let sink = if std::io::stderr().is_terminal() {
            let pb = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
            pb.set_style(
                ProgressStyle::with_template(&format!("{label} {{bar:30}} {{msg}} [{{elapsed_precise}}, eta {{eta}}]"))
                    .expect("static template")
                    .progress_chars("=> "),
            );
            Sink::Bar(pb)
        } else {
            Sink::Lines(Arc::new(Lines {
                interval: plain_interval(),
                last: Mutex::new(None),
                latest: Mutex::new((0.0, String::new())),
                first: Mutex::new(None),
                resumed: Mutex::new(0.0),
                stop: AtomicBool::new(false),
            }))
        };
        Progress {
            label: label.to_string(),
            unit: unit.to_string(),
            total,
            started: Instant::now(),
            sink,
            reported: AtomicBool::new(false),
            bar_resumed: AtomicU64::new(0),
            heartbeat: None,
        }
    }

    /// Progress that shows nothing.
    pub fn hidden() -> Progress {
        Progress {
            label: String::new(),
            unit: String::new(),
            total: 1.0,
            started: Instant::now(),
            sink: Sink::Hidden,
            reported: AtomicBool::new(false),
            bar_resumed: AtomicU64::new(0),
            heartbeat: None,
        }
    }

    /// For work whose updates can be minutes apart (one per finished configuration): when
    /// stderr is not a terminal, a background thread repeats the latest state once per
    /// interval, so a log shows the job is alive. Stopped when the progress is dropped.
    pub fn with_heartbeat(mut self) -> Progress {
        if let Sink::Lines(lines) = &self.sink {
            let lines = Arc::clone(lines);
            let (label, unit, total, started) = (self.label.clone(), self.unit.clone(), self.total, self.started);
            self.heartbeat = Some(std::thread::spawn(move || {
                let tick = lines.interval.clamp(Duration::from_millis(100), Duration::from_millis(500));
                while !lines.stop.load(Ordering::Relaxed) {
                    std::thread::park_timeout(tick);
                    let (done, rate) = lines.latest.lock().unwrap_or_else(|e| e.into_inner()).clone();
                    print_line(&lines, &label, &unit, total, started, done, || rate);
                }
            }));
        }
        self
    }

    /// Reports `done` of the total; `rate` says how fast (e.g. "2.1e6 collisions/s"), empty for
    /// nothing. A plain line is printed only when the interval has passed since the last one.
    /// The estimate of the time left counts from the first report, so a run resumed part-way
    /// is not credited with the work done before it started.
    pub fn set(&self, done: f64, rate: impl FnOnce() -> String) {
        let fraction = if self.total > 0.0 { (done / self.total).clamp(0.0, 1.0) } else { 1.0 };
        match &self.sink {
            Sink::Hidden => {}
            Sink::Bar(pb) => {
                pb.set_position((fraction * 1000.0) as u64);
                if !self.reported.swap(true, Ordering::Relaxed) {
                    pb.reset_eta();
                }
                let r = rate();
                let sep = if r.is_empty() { "" } else { ", " };
                pb.set_message(format!("{} = {} of {}{sep}{r}", self.unit, short(done), short(self.total)));
            }
            Sink::Lines(lines) => {
                let r = rate();
                *lines.latest.lock().unwrap_or_else(|e| e.into_inner()) = (done, r.clone());
                lines.first.lock().unwrap_or_else(|e| e.into_inner()).get_or_insert((Instant::now(), done));
                print_line(lines, &self.label, &self.unit, self.total, self.started, done, || r);
            }
        }
    }

    /// Says that `before` of the amount reported (in total, so far) was done before this
    /// process started, though it appeared after the first report: a sweep's runs that resume
    /// from their checkpoints one after another. The time left is then estimated from the work
    /// done here only.
    pub fn set_resumed(&self, before: f64) {
        match &self.sink {
            Sink::Hidden => {}
            Sink::Bar(pb) => {
                if self.bar_resumed.swap(before.to_bits(), Ordering::Relaxed) != before.to_bits() {
                    pb.reset_eta();
                }
            }
            Sink::Lines(lines) => *lines.resumed.lock().unwrap_or_else(|e| e.into_inner()) = before,
        }
    }

    /// Prints a message without tearing the bar.
    pub fn println(&self, line: &str) {
        match &self.sink {
            Sink::Bar(pb) => pb.suspend(|| eprintln!("{line}")),
            _ => eprintln!("{line}"),
        }
    }

    /// Removes the bar (plain lines need no clean-up).
    pub fn finish(&self) {
        if let Sink::Bar(pb) = &self.sink {
            pb.finish_and_clear();
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let (Sink::Lines(lines), Some(h)) = (&self.sink, self.heartbeat.take()) {
            lines.stop.store(true, Ordering::Relaxed);
            h.thread().unpark();
            let _ = h.join();
        }
    }
}

/// Prints one plain progress line when the interval has passed since the last one.
fn print_line(
    lines: &Lines,
    label: &str,
    unit: &str,
    total: f64,
    started: Instant,
    done: f64,
    rate: impl FnOnce() -> String,
) {
    let now = Instant::now();
    let mut last = lines.last.lock().unwrap_or_else(|e| e.into_inner());
    let since = now.duration_since(last.unwrap_or(started));
    if since < lines.interval {
        return;
    }
    *last = Some(now);
    let fraction = if total > 0.0 { (done / total).clamp(0.0, 1.0) } else { 1.0 };
    let elapsed = now.duration_since(started).as_secs_f64();
    let eta = seconds_left(lines, started, now, done, total);
    let r = rate();
    let sep = if r.is_empty() { "" } else { ", " };
    eprintln!(
        "{label}: {:.1} % ({unit} = {} of {}), elapsed {}, eta {}{sep}{r}",
        100.0 * fraction,
        short(done),
        short(total),
        duration_text(elapsed),
        duration_text(eta)
    );
}

/// Seconds left at `now` with `done` of `total`, at the rate of the work done in this process:
/// since the first report, less what resumed runs had done before it.
fn seconds_left(lines: &Lines, started: Instant, now: Instant, done: f64, total: f64) -> f64 {
    let (since, done0) = lines.first.lock().unwrap_or_else(|e| e.into_inner()).unwrap_or((started, 0.0));
    let before = *lines.resumed.lock().unwrap_or_else(|e| e.into_inner());
    time_left(now.duration_since(since).as_secs_f64(), done - done0 - before, total - done)
}

/// Seconds left at the rate since the first report: `seconds` to do `progressed`, `left` to go
/// (unknown until something has been done).
fn time_left(seconds: f64, progressed: f64, left: f64) -> f64 {
    if left <= 0.0 {
        0.0
    } else if progressed > 0.0 {
        seconds * left / progressed
    } else {
        f64::NAN
    }
}

/// A number as a progress line shows it: integers plainly, others with 4 significant digits.
fn short(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e15 { format!("{x:.0}") } else { format!("{x:.4}") }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_like_a_clock() {
        assert_eq!(duration_text(5.2), "5s");
        assert_eq!(duration_text(62.0), "1m02s");
        assert_eq!(duration_text(3.0 * 3600.0 + 5.0 * 60.0), "3h05m");
        assert_eq!(duration_text(f64::NAN), "?");
    }

    #[test]
    fn the_time_left_counts_from_the_first_report() {
        // A run resumed at 60 % that took 36 s for the next 3 % has 37 % left: 444 s, not the
        // 24 s that the whole fraction done would claim.
        assert!((time_left(36.0, 3.0, 37.0) - 444.0).abs() < 1e-9);
        assert!(time_left(10.0, 0.0, 50.0).is_nan());
        assert_eq!(time_left(10.0, 5.0, 0.0), 0.0);
    }

    #[test]
    fn work_resumed_after_the_first_report_is_not_counted_as_done_here() {
        let lines = Lines {
            interval: Duration::ZERO,
            last: Mutex::new(None),
            latest: Mutex::new((0.0, String::new())),
            first: Mutex::new(Some((Instant::now(), 0.0))),
            resumed: Mutex::new(0.0),
            stop: AtomicBool::new(false),
        };
        let progress = Progress {
            label: "test".into(),
            unit: "t".into(),
            total: 1000.0,
            started: Instant::now(),
            sink: Sink::Lines(Arc::new(lines)),
            reported: AtomicBool::new(true),
            bar_resumed: AtomicU64::new(0),
            heartbeat: None,
        };
        // A sweep reported 0 at its start; its run then resumed at t = 600 and reached 630 in
        // 30 s: 370 to go at 1 per second, not the 30 s that 630 in 30 s would give.
        progress.set_resumed(600.0);
        let Sink::Lines(l) = &progress.sink else { unreachable!() };
        let (since, _) = l.first.lock().unwrap().unwrap();
        let eta = seconds_left(l, since, since + Duration::from_secs(30), 630.0, 1000.0);
        assert!((eta - 370.0).abs() < 1e-9, "eta {eta}");
    }
}
