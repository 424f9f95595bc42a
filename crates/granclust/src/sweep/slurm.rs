//! Slurm job arrays of a sweep: the unfinished runs grouped by the resources their engine needs
//! (MPI ranks for LAMMPS, a time limit from the planner's predicted wall-clock time), one
//! `sbatch` script per group with `submit.sh` over them, and their submission.

use super::exec::{job_scene, pending};
use super::{EngineKind, SweepPlan};
use crate::error::{Result, ResultExt};
use crate::io::atomic;
use std::collections::BTreeMap;
use std::path::Path;

/// Resources of a Slurm job array.
#[derive(Debug, Clone, Default)]
pub struct SlurmResources {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm syntax, e.g. 02:00:00).
    pub time: Option<String>,
    /// `--mem` (e.g. 2G).
    pub mem: Option<String>,
    /// `--cpus-per-task`.
    pub cpus_per_task: u32,
    /// At most this many tasks at once (`%J` on the array).
    pub max_parallel: Option<usize>,
    /// Extra `#SBATCH` lines, verbatim (e.g. `--account=phys`).
    pub extra: Vec<String>,
    /// `--ntasks` of each array task: the MPI ranks of a LAMMPS run (0 or 1: one task).
    pub ntasks: u32,
}

/// The `sbatch` script of a job array over `indices` of the plan: each task runs
/// `granclust sweep --out DIR --task $SLURM_ARRAY_TASK_ID`; `about` goes in as comment lines.
pub fn sbatch_script(dir: &Path, exe: &Path, indices: &[usize], r: &SlurmResources, about: &str) -> String {
    let array = compress_indices(indices);
    let mut s = String::from("#!/bin/bash\n# Written by granclust sweep --executor slurm: one array task per run.\n");
    for line in about.lines() {
        s.push_str(&format!("# {line}\n"));
    }
    s.push_str("#SBATCH --job-name=granclust-sweep\n");
    match r.max_parallel {
        Some(p) => s.push_str(&format!("#SBATCH --array={array}%{p}\n")),
        None => s.push_str(&format!("#SBATCH --array={array}\n")),
    }
    s.push_str(&format!("#SBATCH --output={}/slurm/%A_%a.out\n", dir.display()));
    s.push_str(&format!("#SBATCH --cpus-per-task={}\n", r.cpus_per_task));
    // A LAMMPS run on K ranks asks for K tasks; granclust itself runs once per array task
    // and starts `mpirun -np K`, which takes its slots from this allocation.
    s.push_str(&format!("#SBATCH --ntasks={}\n", r.ntasks.max(1)));
    if let Some(p) = &r.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    if let Some(t) = &r.time {
        s.push_str(&format!("#SBATCH --time={t}\n"));
    }
    if let Some(m) = &r.mem {
        s.push_str(&format!("#SBATCH --mem={m}\n"));
    }
    for e in &r.extra {
        s.push_str(&format!("#SBATCH {e}\n"));
    }
    s.push_str("set -eu\n");
    s.push_str(&format!(
        "exec {} sweep --out {} --task \"$SLURM_ARRAY_TASK_ID\"\n",
        shell_quote(&exe.display().to_string()),
        shell_quote(&dir.display().to_string())
    ));
    s
}

/// `0,1,2,5,7,8` → `0-2,5,7-8`.
pub fn compress_indices(ix: &[usize]) -> String {
    let mut v = ix.to_vec();
    v.sort_unstable();
    v.dedup();
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        parts.push(if j == i { v[i].to_string() } else { format!("{}-{}", v[i], v[j]) });
        i = j + 1;
    }
    parts.join(",")
}

/// Single-quotes a string for bash.
pub fn shell_quote(s: &str) -> String {
    if s.chars().all(|c| c.is_ascii_alphanumeric() || "/._-+=:,".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

/// The shortest time limit an array asks for (ten minutes): short runs still start, write their
/// tables and leave.
pub const MIN_TIME_LIMIT_SECONDS: f64 = 600.0;
/// Margin on the planner's prediction: the prediction's goal is to be within a factor 1.5 of
/// the actual cost (docs/validation/planner.md), so twice the prediction covers it with room for a slower node.
pub const TIME_LIMIT_MARGIN: f64 = 2.0;
/// Each time limit is four times the one before (10 min, 40 min, 2 h 40 min, 10 h 40 min, ...),
/// so no task asks for more than 4 × 2 times its predicted time and arrays stay few.
pub const TIME_LIMIT_STEP: f64 = 4.0;

/// The time limit of a task predicted to take `seconds`: the smallest 600 s × 4^k that is at
/// least twice the prediction; `None` for a prediction that is not a finite, non-negative number.
pub fn time_limit_seconds(seconds: f64) -> Option<f64> {
    if !seconds.is_finite() || seconds < 0.0 {
        return None;
    }
    let need = TIME_LIMIT_MARGIN * seconds;
    let mut t = MIN_TIME_LIMIT_SECONDS;
    while t < need {
        t *= TIME_LIMIT_STEP;
    }
    Some(t)
}

/// Seconds in Slurm's time syntax: `HH:MM:SS`, or `D-HH:MM:SS` from a day on.
pub fn slurm_duration(seconds: f64) -> String {
    let s = seconds.max(0.0).ceil() as u64;
    let (d, h, m, sec) = (s / 86_400, s % 86_400 / 3600, s % 3600 / 60, s % 60);
    if d > 0 { format!("{d}-{h:02}:{m:02}:{sec:02}") } else { format!("{h:02}:{m:02}:{sec:02}") }
}

/// One job array: the unfinished runs that ask for the same resources.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmArray {
    /// The script's file name in `DIR/slurm/`: `sweep.sbatch` when the sweep needs one array,
    /// else `sweep-K-ENGINE.sbatch` (K from 1).
    pub script: String,
    /// The simulator of every run in it.
    pub engine: EngineKind,
    /// `--ntasks` of each task: the LAMMPS run's MPI ranks, 1 for the native engine.
    pub ntasks: u32,
    /// `--time` of each task: the user's `--slurm-time`, or [`time_limit_seconds`] of the
    /// longest prediction; `None` (the partition's default) where a run has no prediction.
    pub time: Option<String>,
    /// The plan's job indices (array task ids).
    pub indices: Vec<usize>,
    /// The N values of its runs, ascending.
    pub ns: Vec<usize>,
    /// The longest of its runs' predicted wall-clock seconds, when every run has one.
    pub longest_predicted_seconds: Option<f64>,
}

/// Groups the unfinished jobs `todo` of `plan` into job arrays by engine, ranks and time limit.
/// `predicted(i)` is the planner's wall-clock seconds for job i. With `user_time`, every array
/// takes it and arrays differ only in engine and ranks.
pub fn slurm_arrays(
    plan: &SweepPlan,
    todo: &[usize],
    user_time: Option<&str>,
    predicted: impl Fn(usize) -> Option<f64>,
) -> Vec<SlurmArray> {
    // Key: engine, ranks, time limit in whole seconds (u64::MAX: no prediction); members: job
    // index and its prediction.
    type Key = (EngineKind, u32, u64);
    let mut groups: BTreeMap<Key, Vec<(usize, Option<f64>)>> = BTreeMap::new();
    for &i in todo {
        let j = &plan.jobs[i];
        let ntasks = if j.engine == EngineKind::Lammps { plan.lmp_np.unwrap_or(1).max(1) } else { 1 };
        let p = predicted(i).filter(|s| s.is_finite() && *s >= 0.0);
        let limit = match (user_time, p) {
            (Some(_), _) => 0,
            (None, Some(s)) => time_limit_seconds(s).map_or(u64::MAX, |t| t as u64),
            (None, None) => u64::MAX,
        };
        groups.entry((j.engine, ntasks, limit)).or_default().push((i, p));
    }
    let single = groups.len() == 1;
    groups
        .into_iter()
        .enumerate()
        .map(|(k, ((engine, ntasks, limit), members))| {
            let mut ns: Vec<usize> = members.iter().map(|&(i, _)| plan.jobs[i].n).collect();
            ns.sort_unstable();
            ns.dedup();
            let longest = members.iter().map(|m| m.1).try_fold(0.0f64, |a, p| p.map(|p| a.max(p)));
            let time = match user_time {
                Some(t) => Some(t.to_string()),
                None => (limit != u64::MAX).then(|| slurm_duration(limit as f64)),
            };
            SlurmArray {
                script: if single { "sweep.sbatch".into() } else { format!("sweep-{}-{engine}.sbatch", k + 1) },
                engine,
                ntasks,
                time,
                indices: members.iter().map(|m| m.0).collect(),
                ns,
                longest_predicted_seconds: longest,
            }
        })
        .collect()
}

/// What a script says about its array, as comment lines.
fn about(a: &SlurmArray, user_time: bool) -> String {
    let ns: Vec<String> = a.ns.iter().map(|n| n.to_string()).collect();
    let mut s = format!(
        "{} run{} of {}, N = {}; {} MPI task{} each",
        a.indices.len(),
        if a.indices.len() == 1 { "" } else { "s" },
        a.engine,
        ns.join(", "),
        a.ntasks,
        if a.ntasks == 1 { "" } else { "s" }
    );
    match (a.longest_predicted_seconds, user_time) {
        (_, true) => s.push_str("\ntime limit: --slurm-time"),
        (Some(p), false) => s.push_str(&format!(
            "\nlongest predicted run: {} (granclust plan's calibration); time limit: the smallest 10 min x 4^k >= 2 x that",
            slurm_duration(p)
        )),
        (None, false) => s.push_str("\nno cost prediction for some run: the partition's default time limit"),
    }
    s
}

/// The planner's wall-clock seconds for job `i` (its scene on its engine and ranks).
pub(super) fn predicted_seconds(plan: &SweepPlan, i: usize) -> Option<f64> {
    let j = &plan.jobs[i];
    let scene = job_scene(plan, j).ok()?;
    let ranks = match j.engine {
        EngineKind::Native => 1,
        EngineKind::Lammps => plan.lmp_np.unwrap_or(1),
    };
    crate::plan::predict_run_seconds(&scene, j.engine, ranks)
}

/// How a Slurm submission went.
pub enum SlurmOutcome {
    /// Nothing left to run.
    NothingToDo,
    /// The scripts were written, not submitted.
    Written {
        /// The job arrays (their scripts in `DIR/slurm/`, and `submit.sh` over them).
        arrays: Vec<SlurmArray>,
        /// Array tasks in all.
        tasks: usize,
    },
    /// Submitted.
    Submitted {
        /// The job arrays, in the order of `job_ids`.
        arrays: Vec<SlurmArray>,
        /// Each array's job id.
        job_ids: Vec<String>,
        /// Array tasks in all.
        tasks: usize,
        /// With `wait`: whether every task of every array succeeded.
        all_succeeded: Option<bool>,
    },
}

/// Writes one `sbatch` script per job array of the pending jobs into `DIR/slurm/` (see
/// [`slurm_arrays`]) and `DIR/slurm/submit.sh` over them, and submits them (unless
/// `no_submit`), waiting for every array with `wait`; job ids are logged in `slurm/jobs.txt`.
pub fn submit_slurm(
    dir: &Path,
    plan: &SweepPlan,
    res: &SlurmResources,
    exe: &Path,
    force: bool,
    no_submit: bool,
    wait: bool,
) -> Result<SlurmOutcome> {
    if force {
        // Rerun everything: clear the finished runs' summaries so the tasks do not skip them.
        for j in &plan.jobs {
            let _ = std::fs::remove_file(dir.join(&j.dir).join(crate::record::summary::FILE));
        }
    }
    let todo = pending(dir, plan, false);
    if todo.is_empty() {
        return Ok(SlurmOutcome::NothingToDo);
    }
    if res.cpus_per_task == 0 {
        crate::fail!("{} = 0: allowed: 1 or more", crate::error::opt("cpus_per_task"));
    }
    let slurm = dir.join("slurm");
    std::fs::create_dir_all(&slurm).with_context(|| format!("cannot create {}", slurm.display()))?;
    let arrays = slurm_arrays(plan, &todo, res.time.as_deref(), |i| predicted_seconds(plan, i));
    // Scripts of an earlier submission of other arrays would sit beside these: remove them.
    for e in std::fs::read_dir(&slurm).with_context(|| format!("cannot read {}", slurm.display()))?.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        if name.starts_with("sweep") && name.ends_with(".sbatch") && !arrays.iter().any(|a| a.script == name) {
            let _ = std::fs::remove_file(e.path());
        }
    }
    let mut submit = String::from(
        "#!/bin/bash\n# Written by granclust sweep --executor slurm: submits the sweep's job arrays.\nset -eu\n",
    );
    for a in &arrays {
        let r = SlurmResources { ntasks: a.ntasks, time: a.time.clone(), ..res.clone() };
        let text = sbatch_script(dir, exe, &a.indices, &r, &about(a, res.time.is_some()));
        let path = slurm.join(&a.script);
        atomic::write(&path, text.as_bytes())?;
        submit.push_str(&format!("sbatch {}\n", shell_quote(&path.display().to_string())));
    }
    atomic::write(&slurm.join("submit.sh"), submit.as_bytes())?;
    if no_submit {
        return Ok(SlurmOutcome::Written { arrays, tasks: todo.len() });
    }
    // Every array is submitted before any is waited for (sbatch --wait blocks until its array
    // ends), so the arrays run side by side.
    let mut children = vec![];
    for a in &arrays {
        let mut cmd = std::process::Command::new("sbatch");
        cmd.arg("--parsable");
        if wait {
            cmd.arg("--wait");
        }
        cmd.arg(slurm.join(&a.script)).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::piped());
        children.push(cmd.spawn().map_err(|e| {
            crate::failed!(
                "cannot run sbatch ({e}); is Slurm installed? The scripts are in {}: submit them with `bash {}`",
                slurm.display(),
                slurm.join("submit.sh").display()
            )
        })?);
    }
    let mut job_ids = vec![];
    let mut refused = vec![];
    let mut all_ok = true;
    for (a, c) in arrays.iter().zip(children) {
        let out = c.wait_with_output().with_context(|| format!("sbatch {}", a.script))?;
        let stdout = String::from_utf8_lossy(&out.stdout);
        let id = stdout.lines().next().unwrap_or("").split(';').next().unwrap_or("").trim().to_string();
        if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
            let why = String::from_utf8_lossy(&out.stderr).trim().lines().last().unwrap_or("no message").to_string();
            refused.push(format!("{}: {why}", a.script));
            continue;
        }
        all_ok &= out.status.success();
        job_ids.push((id, a));
    }
    let mut log = std::fs::read_to_string(slurm.join("jobs.txt")).unwrap_or_default();
    for (id, a) in &job_ids {
        log.push_str(&format!("{id} {}\n", compress_indices(&a.indices)));
    }
    atomic::write(&slurm.join("jobs.txt"), log.as_bytes())?;
    if !refused.is_empty() {
        let submitted: Vec<String> = job_ids.iter().map(|(id, a)| format!("{id} ({})", a.script)).collect();
        return Err(crate::failed!(
            "sbatch refused the job array {}{}",
            refused.join("; "),
            if submitted.is_empty() { String::new() } else { format!(" (submitted: {})", submitted.join(", ")) }
        ));
    }
    let (job_ids, arrays): (Vec<String>, Vec<SlurmArray>) = job_ids.into_iter().map(|(id, a)| (id, a.clone())).unzip();
    Ok(SlurmOutcome::Submitted { arrays, job_ids, tasks: todo.len(), all_succeeded: wait.then_some(all_ok) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn script_runs_each_task() {
        let r = SlurmResources {
            cpus_per_task: 1,
            time: Some("01:00:00".into()),
            max_parallel: Some(4),
            ..Default::default()
        };
        let s = sbatch_script(
            Path::new("/tmp/my sweep"),
            Path::new("/usr/bin/granclust"),
            &[0, 1, 3],
            &r,
            "engine native\nN = 10",
        );
        assert!(s.contains("#SBATCH --array=0-1,3%4\n"));
        assert!(s.starts_with("#!/bin/bash\n# Written by granclust sweep --executor slurm: one array task per run.\n# engine native\n# N = 10\n#SBATCH"), "{s}");
        assert!(s.contains("#SBATCH --time=01:00:00\n"));
        assert!(s.contains("#SBATCH --ntasks=1\n"));
        let k = sbatch_script(Path::new("/s"), Path::new("/g"), &[0], &SlurmResources { ntasks: 4, ..r.clone() }, "");
        assert!(k.contains("#SBATCH --ntasks=4\n") && !k.contains("--ntasks=1"));
        assert!(s.contains("exec /usr/bin/granclust sweep --out '/tmp/my sweep' --task \"$SLURM_ARRAY_TASK_ID\""));
    }

    #[test]
    fn time_limits_step_by_four_from_ten_minutes() {
        assert_eq!(time_limit_seconds(0.0), Some(600.0));
        assert_eq!(time_limit_seconds(300.0), Some(600.0));
        assert_eq!(time_limit_seconds(300.5), Some(2400.0));
        assert_eq!(time_limit_seconds(4000.0), Some(9600.0));
        assert_eq!(time_limit_seconds(f64::INFINITY), None);
        assert_eq!(time_limit_seconds(-1.0), None);
        assert_eq!(slurm_duration(600.0), "00:10:00");
        assert_eq!(slurm_duration(38_400.0), "10:40:00");
        assert_eq!(slurm_duration(153_600.0), "1-18:40:00");
    }

    #[test]
    fn arrays_split_by_engine_ranks_and_time_limit() {
        let e = [EngineKind::Native, EngineKind::Lammps];
        let mut plan = SweepPlan::new("".into(), "x".into(), vec![], &e, &[100, 8000], &[1]);
        plan.lmp_np = Some(4);
        let n: Vec<usize> = plan.jobs.iter().map(|j| j.n).collect();
        // Native N = 100 takes a minute, native N = 8000 five hours (limit 600 s × 4³ ≥ 2 × 5 h),
        // LAMMPS ten minutes each (limit 600 s × 4 ≥ 2 × 10 min).
        let predicted = |i: usize| match (plan.jobs[i].engine, n[i]) {
            (EngineKind::Native, 100) => Some(60.0),
            (EngineKind::Native, _) => Some(18_000.0),
            _ => Some(600.0),
        };
        let all: Vec<usize> = (0..plan.jobs.len()).collect();
        let a = slurm_arrays(&plan, &all, None, predicted);
        type Summary = (String, EngineKind, u32, Option<String>, Vec<usize>);
        let summary: Vec<Summary> =
            a.iter().map(|a| (a.script.clone(), a.engine, a.ntasks, a.time.clone(), a.ns.clone())).collect();
        assert_eq!(
            summary,
            vec![
                ("sweep-1-native.sbatch".into(), EngineKind::Native, 1, Some("00:10:00".into()), vec![100]),
                ("sweep-2-native.sbatch".into(), EngineKind::Native, 1, Some("10:40:00".into()), vec![8000]),
                ("sweep-3-lammps.sbatch".into(), EngineKind::Lammps, 4, Some("00:40:00".into()), vec![100, 8000]),
            ]
        );
        assert_eq!(a[2].longest_predicted_seconds, Some(600.0));
        // Every job is in exactly one array.
        let mut seen: Vec<usize> = a.iter().flat_map(|a| a.indices.clone()).collect();
        seen.sort_unstable();
        assert_eq!(seen, all);
        // The user's time limit: one array per engine and ranks, each with that limit.
        let u = slurm_arrays(&plan, &all, Some("02:00:00"), predicted);
        assert_eq!(u.len(), 2);
        assert!(u.iter().all(|a| a.time.as_deref() == Some("02:00:00")));
        // One group keeps the one script name; a run without a prediction gets no --time.
        let native: Vec<usize> = all.iter().copied().filter(|&i| plan.jobs[i].engine == EngineKind::Native).collect();
        let one = slurm_arrays(&plan, &native, None, |_| None);
        assert_eq!(one.len(), 1);
        assert_eq!(
            (one[0].script.as_str(), one[0].time.clone(), one[0].longest_predicted_seconds),
            ("sweep.sbatch", None, None)
        );
    }
}
