//! What a long job is predicted to cost, said on stderr before it starts, and refused above a
//! limit unless the caller allows more: the one check every long job goes through (a native
//! run, a LAMMPS run, a cross-check, a sweep, a coverage study, a calibration). The prediction
//! itself is the planner's (`plan::predict_run_seconds`), passed in by the callers above it.

use crate::error::{Result, opt, switch};

/// The limit a job's predicted wall-clock time must stay under unless the caller allows more:
/// two hours.
pub const DEFAULT_MAX_HOURS: f64 = 2.0;

/// How a job is priced before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Pricing {
    /// Part of a larger job that was priced as a whole: not said, not refused.
    #[default]
    Inside,
    /// Said on stderr, and refused when predicted above this many hours.
    Limit(f64),
    /// Said, never refused (`--yes`).
    Unlimited,
}

impl Pricing {
    /// A top-level job's pricing: refused above `max_hours`, or never (`None`).
    pub fn top_level(max_hours: Option<f64>) -> Pricing {
        max_hours.map_or(Pricing::Unlimited, Pricing::Limit)
    }
}

/// A job's predicted cost, and what would make it cheaper.
#[derive(Debug, Clone, PartialEq)]
pub struct Price {
    /// The job, as its messages name it (`run`, `cross-check`).
    pub job: String,
    /// What is priced, in a few words (`N = 2761, 105000 time units`).
    pub what: String,
    /// The predicted wall-clock seconds; `None` where the planner has no calibration of the
    /// system (the job is then not priced, and not refused).
    pub seconds: Option<f64>,
    /// The cheaper ways to the same end, named when the job is refused.
    pub cheaper: String,
}

impl Price {
    /// The line said before the job starts.
    pub fn line(&self) -> String {
        match self.seconds {
            Some(s) => format!("granclust {}: predicted {} ({})", self.job, duration(s), self.what),
            None => format!(
                "granclust {}: not priced ({}; the planner has no calibration of this system: `granclust plan --calibrate`)",
                self.job, self.what
            ),
        }
    }

    /// Applies `pricing`: says the price on stderr and refuses a job predicted above the limit
    /// (nothing for a job inside a larger one).
    pub fn apply(&self, pricing: Pricing) -> Result<()> {
        match pricing {
            Pricing::Inside => Ok(()),
            Pricing::Limit(h) => self.check(Some(h), true),
            Pricing::Unlimited => self.check(None, true),
        }
    }

    /// Says the price on stderr (when `say`), and refuses the job when its prediction is above
    /// `max_hours` (`None`: no limit).
    pub fn check(&self, max_hours: Option<f64>, say: bool) -> Result<()> {
        if let (Some(s), Some(h)) = (self.seconds, max_hours)
            && s > 3600.0 * h
        {
            crate::fail!(
                "{}: predicted {} ({}), above the limit of {} h: {}; or allow it with {} HOURS or {}",
                self.job,
                duration(s),
                self.what,
                h,
                self.cheaper,
                opt("max_hours"),
                switch("yes")
            );
        }
        if say {
            eprintln!("{}", self.line());
        }
        Ok(())
    }
}

/// Seconds as a person reads a duration: `45 s`, `12.5 min`, `3.2 h`, `4.1 days`.
pub fn duration(s: f64) -> String {
    if !s.is_finite() {
        "?".into()
    } else if s < 90.0 {
        format!("{s:.0} s")
    } else if s < 5400.0 {
        format!("{:.1} min", s / 60.0)
    } else if s < 2.0 * 86400.0 {
        format!("{:.1} h", s / 3600.0)
    } else {
        format!("{:.1} days", s / 86400.0)
    }
}

/// The wall-clock time of `runs` (each its predicted seconds) on `jobs` workers taking the
/// longest first: at least the longest run, at least the total spread evenly (`None` when a
/// run has no prediction).
pub fn on_workers(runs: &[Option<f64>], jobs: usize) -> Option<f64> {
    let each: Option<Vec<f64>> = runs.iter().copied().collect();
    let each = each?;
    let longest = each.iter().copied().fold(0.0, f64::max);
    Some(longest.max(each.iter().sum::<f64>() / jobs.max(1) as f64))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn price(seconds: Option<f64>) -> Price {
        Price { job: "run".into(), what: "N = 2761".into(), seconds, cheaper: "shorten it".into() }
    }

    #[test]
    fn a_job_above_the_limit_is_refused_naming_the_cheaper_ways_and_the_options() {
        assert!(price(Some(7000.0)).check(Some(2.0), false).is_ok());
        let e = price(Some(7300.0)).check(Some(2.0), false).unwrap_err().to_string();
        assert_eq!(
            e,
            "run: predicted 2.0 h (N = 2761), above the limit of 2 h: shorten it; or allow it with --max-hours HOURS or --yes"
        );
        // No limit, or no prediction: never refused.
        assert!(price(Some(1e9)).check(None, false).is_ok());
        assert!(price(None).check(Some(0.001), false).is_ok());
        assert!(price(None).line().contains("not priced"));
    }

    #[test]
    fn runs_on_workers_take_the_longest_or_the_even_share() {
        assert_eq!(on_workers(&[Some(10.0), Some(10.0), Some(10.0), Some(10.0)], 2), Some(20.0));
        assert_eq!(on_workers(&[Some(100.0), Some(1.0)], 2), Some(100.0));
        assert_eq!(on_workers(&[Some(1.0), None], 2), None);
        assert_eq!(duration(45.0), "45 s");
        assert_eq!(duration(750.0), "12.5 min");
        assert_eq!(duration(3.0 * 3600.0), "3.0 h");
        assert_eq!(duration(4.0 * 86400.0), "4.0 days");
    }
}
