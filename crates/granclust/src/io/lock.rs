//! One writer per output directory: an OS advisory lock (`flock`, through `std::fs::File::lock`)
//! on `DIR/.granclust.lock`, whose content names the holder (pid, host, start time, command),
//! so that a second writer is refused with who holds it, a dead holder's lock is taken over,
//! and readers can tell a directory in progress from a finished one.
//!
//! The lock file stays in the directory; an empty file means free. Deleting it would let two
//! processes lock two different files of the same name, so nothing here ever does.
//!
//! Rules (docs/reference/outputs.md, "Concurrency"):
//! - `flock` held by another open file → refused (even with `force`: a live process on this
//!   host holds it, and taking it over would mix two runs);
//! - `flock` taken but the record names a process → that process died without releasing
//!   (same host: taken over with a note) or ran on another host of a shared file system where
//!   `flock` may not reach (refused unless `force`);
//! - a process that already holds a directory's lock gets a nested guard (a run's analysis, a
//!   sweep's run), so library calls compose; the table lock never nests (threads wait).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::HashSet;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant, SystemTime};

/// The lock of a directory's writer.
pub const FILE: &str = ".granclust.lock";
/// The lock of a sweep's tables (`sweep.csv`, `sweep_by_n.csv`), taken briefly by whatever
/// rewrites them (the coordinator, each Slurm array task, `--collect`).
pub const TABLE_FILE: &str = ".granclust-table.lock";

/// Whether `name` is one of the lock files (not run output).
pub fn is_lock_file(name: &str) -> bool {
    name == FILE || name == TABLE_FILE
}

/// Who holds (or last held, when it died) a lock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Holder {
    /// Process id.
    pub pid: u32,
    /// Host name.
    pub host: String,
    /// When it took the lock (RFC 3339, UTC).
    pub since: String,
    /// What it is doing (`run`, `sweep`, ...).
    pub command: String,
    /// What a reader needs for a live look at the output so far (a native run: its engine and
    /// scene), when the writer offers one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<serde_json::Value>,
}

impl std::fmt::Display for Holder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "granclust pid {} on {} since {}", self.pid, self.host, self.since)
    }
}

impl Holder {
    fn me(command: &str, run: Option<serde_json::Value>) -> Holder {
        Holder {
            run,
            pid: std::process::id(),
            host: hostname(),
            since: humantime::format_rfc3339_seconds(SystemTime::now()).to_string(),
            command: command.to_string(),
        }
    }
}

/// This machine's host name (`gethostname`), or `unknown-host`.
pub fn hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname NUL-terminates on success
    // (a truncated name may lack the NUL: the length is then the buffer's).
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if rc != 0 {
        return "unknown-host".into();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

/// Whether a process with this pid exists on this host.
fn alive(pid: u32) -> bool {
    let Ok(pid) = i32::try_from(pid) else { return false };
    // SAFETY: signal 0 only checks that the process exists and may be signalled.
    let rc = unsafe { libc::kill(pid, 0) };
    rc == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

/// Locks this process holds, by canonical lock-file path (for nested guards and readers).
static HELD: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);

fn held() -> std::sync::MutexGuard<'static, Option<HashSet<PathBuf>>> {
    HELD.lock().unwrap_or_else(|p| p.into_inner())
}

fn held_by_me(key: &Path) -> bool {
    held().as_ref().is_some_and(|s| s.contains(key))
}

fn key_of(dir: &Path, name: &str) -> PathBuf {
    std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf()).join(name)
}

fn read_holder(f: &mut File) -> Option<Holder> {
    let mut text = String::new();
    f.seek(SeekFrom::Start(0)).ok()?;
    f.read_to_string(&mut text).ok()?;
    serde_json::from_str(text.trim()).ok()
}

/// What a held `flock` with an empty record turned out to be.
enum Settled {
    /// The lock came free: nobody writes.
    Free,
    /// Still held; the holder's record if it wrote one.
    Held(Option<Holder>),
}

/// How long an empty record under a held `flock` is waited out.
const SETTLE: Duration = Duration::from_millis(500);

/// Waits out an empty record under a held `flock`, which is a passing state: a writer between
/// taking the lock and recording itself, a guard between clearing its record and closing its
/// file, or a child forked by any thread of the holding process, which shares the lock's open
/// file description (flock(2)) from `fork` until its `exec` closes it. Polls `f`'s record and
/// `free` (whether the lock can be taken now) for up to [`SETTLE`].
fn settle(f: &mut File, free: impl Fn() -> bool) -> Settled {
    let started = Instant::now();
    loop {
        if let Some(h) = read_holder(f) {
            return Settled::Held(Some(h));
        }
        if free() {
            return Settled::Free;
        }
        if started.elapsed() >= SETTLE {
            return Settled::Held(None);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Whether `path`'s lock is free now: taken (shared) through a fresh open file and let go.
fn lock_is_free(path: &Path) -> bool {
    File::open(path).is_ok_and(|g| match g.try_lock_shared() {
        Ok(()) => {
            let _ = g.unlock();
            true
        }
        Err(_) => false,
    })
}

fn io_error(path: &Path, e: std::io::Error) -> Error {
    crate::err!("{}: {e}", path.display())
}

/// An exclusive lock on a directory, released (its record cleared) when dropped.
#[derive(Debug)]
pub struct DirLock {
    /// `None`: a nested guard of a lock this process already holds.
    file: Option<File>,
    key: PathBuf,
    /// The takeover note not yet printed (see [`LockOptions::defer_note`]).
    note: Option<String>,
}

/// How to take a lock.
#[derive(Debug, Clone, Default)]
pub struct LockOptions {
    /// Take over a lock whose record names a process on another host (a shared file system
    /// where `flock` may not reach it). Never overrides a `flock` held on this host.
    pub force: bool,
    /// Wait up to this long for a held lock instead of refusing at once.
    pub wait: Option<Duration>,
    /// Recorded in the lock for readers (see [`Holder::run`]).
    pub run: Option<serde_json::Value>,
    /// Keep a takeover note until [`DirLock::announce`], so that a command refused after
    /// taking the lock still prints one line.
    pub defer_note: bool,
}

impl DirLock {
    /// Takes `DIR/.granclust.lock` for `command`, creating the directory; refuses with
    /// [`Error::InUse`] when another writer holds it.
    pub fn acquire(dir: &Path, command: &str, force: bool) -> Result<DirLock> {
        DirLock::acquire_file(dir, FILE, command, &LockOptions { force, ..LockOptions::default() })
    }

    /// Takes the directory's lock for a run, recording `run` for readers' live looks.
    /// The takeover note, if any, waits for [`DirLock::announce`].
    pub fn acquire_run(dir: &Path, command: &str, force: bool, run: Option<serde_json::Value>) -> Result<DirLock> {
        DirLock::acquire_file(dir, FILE, command, &LockOptions { force, wait: None, run, defer_note: true })
    }

    /// Prints a deferred takeover note (once).
    pub fn announce(&mut self) {
        if let Some(n) = self.note.take() {
            eprintln!("{n}");
        }
    }

    /// Takes the lock file `name` in `dir` (see [`FILE`], [`TABLE_FILE`]).
    pub fn acquire_file(dir: &Path, name: &str, command: &str, o: &LockOptions) -> Result<DirLock> {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
        let key = key_of(dir, name);
        // Nesting is for a directory's writer only: the table lock is taken by several threads
        // of one sweep, and each must wait for the others.
        if name == FILE && held_by_me(&key) {
            return Ok(DirLock { file: None, key, note: None });
        }
        let path = dir.join(name);
        let mut f = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| io_error(&path, e))?;
        let started = Instant::now();
        let flock_works = loop {
            match f.try_lock() {
                Ok(()) => break true,
                Err(TryLockError::WouldBlock) => {
                    if o.wait.is_some_and(|w| started.elapsed() < w) {
                        std::thread::sleep(Duration::from_millis(20));
                        continue;
                    }
                    // An empty record under a held flock is a passing state (see [`settle`]):
                    // wait for it to free or to name its holder.
                    match settle(&mut f, || lock_is_free(&path)) {
                        Settled::Free => continue,
                        Settled::Held(h) => return Err(in_use(dir, h, "")),
                    }
                }
                // A file system without flock (some network mounts): the record decides.
                Err(TryLockError::Error(_)) => break false,
            }
        };
        let mut note = None;
        if let Some(h) = read_holder(&mut f) {
            let here = h.host == hostname();
            if here && h.pid == std::process::id() && !flock_works {
                // Our own record on a file system without flock: a guard dropped uncleanly.
            } else if here && (flock_works || !alive(h.pid)) {
                note = Some(format!(
                    "granclust: note: {}: taking over the lock left by pid {} on {} since {} ({}; the process is gone)",
                    dir.display(),
                    h.pid,
                    h.host,
                    h.since,
                    h.command
                ));
            } else if !o.force {
                let force = crate::error::switch("force");
                let hint = if here {
                    format!(" (this file system does not lock: if that process is not granclust, pass {force})")
                } else {
                    format!(" (another host: if that process is gone, pass {force} to take over)")
                };
                return Err(in_use(dir, Some(h), &hint));
            } else {
                note = Some(format!(
                    "granclust: note: {}: {} takes over the lock of {h}",
                    dir.display(),
                    crate::error::switch("force")
                ));
            }
        }
        let me = Holder::me(command, o.run.clone());
        let text = serde_json::to_string(&me)? + "\n";
        f.set_len(0).map_err(|e| io_error(&path, e))?;
        f.seek(SeekFrom::Start(0)).map_err(|e| io_error(&path, e))?;
        f.write_all(text.as_bytes()).map_err(|e| io_error(&path, e))?;
        f.sync_data().map_err(|e| io_error(&path, e))?;
        held().get_or_insert_with(HashSet::new).insert(key.clone());
        let mut lock = DirLock { file: Some(f), key, note };
        if !o.defer_note {
            lock.announce();
        }
        Ok(lock)
    }

    /// Whether this guard is the outermost one (it releases the lock when dropped).
    pub fn is_outermost(&self) -> bool {
        self.file.is_some()
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        if let Some(f) = self.file.take() {
            // Cleared before the flock goes with the file: an empty record means free.
            let _ = f.set_len(0);
            let _ = f.sync_data();
            if let Some(s) = held().as_mut() {
                s.remove(&self.key);
            }
            drop(f);
        }
    }
}

fn in_use(dir: &Path, h: Option<Holder>, hint: &str) -> Error {
    Error::InUse {
        dir: dir.display().to_string(),
        holder: h
            .map_or_else(|| "another granclust process (it has not recorded itself yet)".into(), |h| h.to_string()),
        hint: hint.to_string(),
    }
}

/// Who is writing `dir` now, if anyone but this process: a held `flock`, or a record of a
/// process on another host (where `flock` may not reach). A record left by a dead process on
/// this host is not a writer.
pub fn writer(dir: &Path) -> Option<Holder> {
    let path = dir.join(FILE);
    if held_by_me(&key_of(dir, FILE)) {
        return None;
    }
    let mut f = File::open(&path).ok()?;
    let unknown = || Holder { pid: 0, host: "?".into(), since: "?".into(), command: "?".into(), run: None };
    match f.try_lock_shared() {
        Err(TryLockError::WouldBlock) => match settle(&mut f, || lock_is_free(&path)) {
            Settled::Free => None,
            Settled::Held(h) => Some(h.unwrap_or_else(unknown)),
        },
        Ok(()) => {
            let h = read_holder(&mut f);
            let _ = f.unlock();
            h.filter(|h| h.host != hostname())
        }
        Err(TryLockError::Error(_)) => read_holder(&mut f).filter(|h| h.host != hostname() || alive(h.pid)),
    }
}

/// The record in `dir`'s lock, held or left by a dead writer (`None`: free or no lock file).
pub fn record(dir: &Path) -> Option<Holder> {
    read_holder(&mut File::open(dir.join(FILE)).ok()?)
}

/// For a command that rewrites files of an existing directory (`analyze`, `export`): refuses
/// while another process writes it ([`refuse_in_progress`] with `hint`), then locks it.
/// `None` when `dir` does not exist (the caller's own error says so).
pub fn lock_existing(dir: &Path, command: &str, hint: &str) -> Result<Option<DirLock>> {
    if !dir.is_dir() {
        return Ok(None);
    }
    refuse_in_progress(dir, hint)?;
    DirLock::acquire(dir, command, false).map(Some)
}

/// Refuses to read `dir` as a finished run while another process writes it: [`Error::InProgress`]
/// with `hint` (how to look at it anyway, if there is a way).
pub fn refuse_in_progress(dir: &Path, hint: &str) -> Result<()> {
    match writer(dir) {
        None => Ok(()),
        Some(h) => Err(Error::InProgress { dir: dir.display().to_string(), holder: h.to_string(), hint: hint.into() }),
    }
}

/// Empties `dir` for a fresh run, keeping its lock files (see the module note).
pub fn clear_dir(dir: &Path) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        if is_lock_file(&e.file_name().to_string_lossy()) {
            continue;
        }
        if e.file_type()?.is_dir() {
            std::fs::remove_dir_all(e.path())?;
        } else {
            std::fs::remove_file(e.path())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_in_another_open_file_is_refused_and_a_nested_one_is_not() {
        let tmp = tempfile::tempdir().unwrap();
        let g = DirLock::acquire(tmp.path(), "run", false).unwrap();
        assert!(g.is_outermost());
        let rec: Holder = serde_json::from_str(std::fs::read_to_string(tmp.path().join(FILE)).unwrap().trim()).unwrap();
        assert_eq!(rec.pid, std::process::id());
        assert_eq!(rec.command, "run");
        // The same process again: nested, not refused.
        let nested = DirLock::acquire(tmp.path(), "analyze", false).unwrap();
        assert!(!nested.is_outermost());
        drop(nested);
        // A flock through another open file (as another process would hold it) is refused,
        // and the message names the holder.
        let other = File::open(tmp.path().join(FILE)).unwrap();
        drop(g);
        assert_eq!(std::fs::read_to_string(tmp.path().join(FILE)).unwrap(), "", "released: record cleared");
        other.lock().unwrap();
        let e = DirLock::acquire(tmp.path(), "run", true).unwrap_err().to_string();
        assert!(e.contains("is in use by another granclust process"), "{e}");
        assert!(writer(tmp.path()).is_some());
        other.unlock().unwrap();
        assert!(writer(tmp.path()).is_none());
    }

    #[test]
    fn dead_holders_are_taken_over_and_foreign_hosts_need_force() {
        let tmp = tempfile::tempdir().unwrap();
        let record = |pid: u32, host: &str| {
            let h = Holder {
                pid,
                host: host.into(),
                since: "2026-01-01T00:00:00Z".into(),
                command: "run".into(),
                run: None,
            };
            std::fs::write(tmp.path().join(FILE), serde_json::to_string(&h).unwrap()).unwrap();
        };
        // A process that died without releasing (pid beyond pid_max), this host: taken over.
        record(4_000_000_000, &hostname());
        assert!(writer(tmp.path()).is_none(), "a dead holder on this host is not a writer");
        drop(DirLock::acquire(tmp.path(), "run", false).unwrap());
        // Another host: a reader sees a writer; a writer is refused without --force.
        record(1, "elsewhere.example");
        let h = writer(tmp.path()).expect("a foreign record counts as a writer");
        assert_eq!(h.host, "elsewhere.example");
        let e = DirLock::acquire(tmp.path(), "run", false).unwrap_err().to_string();
        assert!(e.contains("in use by granclust pid 1 on elsewhere.example since 2026-01-01T00:00:00Z"), "{e}");
        assert!(e.contains("--force"), "{e}");
        let g = DirLock::acquire(tmp.path(), "run", true).unwrap();
        assert!(g.is_outermost());
    }

    /// Forks a child that holds `g`'s lock until it execs 200 ms later, then lets `g` go:
    /// the lock is left held through the child alone, with an empty record.
    fn release_while_a_forked_child_holds(g: DirLock) -> std::thread::JoinHandle<std::process::ExitStatus> {
        use std::io::Read as _;
        use std::os::unix::process::CommandExt;
        let (mut forked, tell) = std::io::pipe().unwrap();
        let spawner = std::thread::spawn(move || {
            let mut cmd = std::process::Command::new("true");
            let fd = std::os::fd::AsRawFd::as_raw_fd(&tell);
            // SAFETY: only async-signal-safe calls (write, nanosleep) between fork and exec.
            unsafe {
                cmd.pre_exec(move || {
                    libc::write(fd, b"f".as_ptr().cast(), 1);
                    let pause = libc::timespec { tv_sec: 0, tv_nsec: 200_000_000 };
                    libc::nanosleep(&pause, std::ptr::null_mut());
                    Ok(())
                });
            }
            let status = cmd.status().unwrap();
            drop(tell);
            status
        });
        let mut byte = [0u8; 1];
        forked.read_exact(&mut byte).unwrap();
        drop(g);
        spawner
    }

    #[test]
    fn a_lock_a_forked_child_shares_until_its_exec_is_waited_out() {
        // The CI failure this guards against: another thread of the process forked a child
        // while a run held its lock; the child kept the lock's file description until its exec,
        // so the run's own analysis, right after the run let go, found the lock held with an
        // empty record and refused ("granclust pid 0 on ? since ?").
        let tmp = tempfile::tempdir().unwrap();
        let child = release_while_a_forked_child_holds(DirLock::acquire(tmp.path(), "run", false).unwrap());
        assert!(writer(tmp.path()).is_none(), "a forked child's copy of a released lock is not a writer");
        assert!(child.join().unwrap().success());
        // A writer waits it out too instead of refusing.
        let child = release_while_a_forked_child_holds(DirLock::acquire(tmp.path(), "run", false).unwrap());
        let g = DirLock::acquire(tmp.path(), "analyze", false).unwrap();
        assert!(g.is_outermost());
        assert!(child.join().unwrap().success());
        // A flock that keeps an empty record past the wait is still reported, as an unknown holder.
        drop(g);
        let other = File::open(tmp.path().join(FILE)).unwrap();
        other.lock().unwrap();
        assert_eq!(writer(tmp.path()).map(|h| h.pid), Some(0));
    }

    #[test]
    fn clearing_keeps_the_lock_files() {
        let tmp = tempfile::tempdir().unwrap();
        let _g = DirLock::acquire(tmp.path(), "sweep", false).unwrap();
        std::fs::write(tmp.path().join("summary.json"), "{}").unwrap();
        std::fs::create_dir(tmp.path().join("sub")).unwrap();
        clear_dir(tmp.path()).unwrap();
        let left: Vec<String> =
            std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into()).collect();
        assert_eq!(left, vec![FILE.to_string()]);
    }
}
