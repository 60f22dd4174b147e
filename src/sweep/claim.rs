//! Task claims: several `sweep run` processes (two login shells, SLURM arrays that overlap,
//! nodes sharing the directory) may work on one sweep at once. Before a task runs, its worker
//! creates `tasks/NNNNN.claim` with `create_new` (atomic: exactly one creator wins), holding
//! the worker's host, pid, process start time and a token new for every claim; the claim is
//! removed after the result is written. A claim whose worker is dead is stale and taken over:
//! on the same host, the pid is gone or belongs to a process started at another time; on
//! another host (whose processes cannot be seen), the claim's modification time, which its
//! live worker refreshes every quarter of the timeout, is older than the heartbeat timeout.
//! Taking over a dead worker's claim also removes the temporary result file it may have been
//! killed writing.
//!
//! A worker on another host that is alive but silent past the timeout (stopped, swapped out,
//! its node frozen) is taken for dead, and may wake up later. Its claim then holds another
//! worker's token, so it does not commit: right before the rename of its result into the final
//! name it checks that the claim is still its own ([`Claim::still_mine`]) and otherwise
//! discards its staged result. Its heartbeat thread also stops refreshing a claim that is not
//! its own any more and marks it lost ([`Claim::lost`]). What remains is the window between
//! that check and the rename (a few microseconds, unless the worker is stopped exactly there
//! for longer than the timeout): then both workers rename a complete result of the same task
//! into the same name. A rename is atomic, so the file is one complete result either way, with
//! the same values (the runs are deterministic); only its `wall_seconds` and `worker` fields,
//! which `collect` does not read, tell which one won.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, SystemTime};

/// Default heartbeat timeout: a claim from another host not refreshed for this long is stale.
pub const HEARTBEAT_TIMEOUT: Duration = Duration::from_secs(600);

/// The heartbeat timeout: `GRANCHAIN_CLAIM_TIMEOUT` (seconds) if set, else
/// [`HEARTBEAT_TIMEOUT`].
pub fn heartbeat_timeout() -> Duration {
    std::env::var("GRANCHAIN_CLAIM_TIMEOUT")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|s| s.is_finite() && *s > 0.0)
        .map(Duration::from_secs_f64)
        .unwrap_or(HEARTBEAT_TIMEOUT)
}

/// Path of the claim of task `task`.
pub fn claim_path(dir: &Path, task: usize) -> PathBuf {
    dir.join("tasks").join(format!("{task:05}.claim"))
}

/// Who this process is, as written in a claim: `host pid start`.
pub fn me() -> String {
    let pid = std::process::id();
    format!("{} {pid} {}", host(), start_time(pid).unwrap_or_default())
}

/// This host's name as claims record it ([`crate::output::host_name`]: for tests,
/// `GRANCHAIN_HOST_NAME` makes a worker on this machine look like one on another host; its
/// claims are then judged by their heartbeat, not by their pid).
fn host() -> String {
    crate::output::host_name()
}

/// A token no other claim holds: the time in nanoseconds, this process's pid and a counter of
/// its claims (two claims of one process differ by the counter, two processes by the pid or
/// the time).
fn token() -> String {
    static CLAIMS: AtomicU64 = AtomicU64::new(0);
    let nanos = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or_default();
    let n = CLAIMS.fetch_add(1, Ordering::Relaxed);
    format!("{nanos:x}-{:x}-{n:x}", std::process::id())
}

/// Start time of process `pid` (clock ticks since boot, field 22 of /proc/PID/stat): with the
/// pid it names a process uniquely, so a reused pid is not mistaken for the claim's worker.
fn start_time(pid: u32) -> Option<String> {
    let s = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = &s[s.rfind(')')? + 2..];
    rest.split_whitespace().nth(19).map(str::to_string)
}

/// Whether a claim with `content`, last refreshed at `modified`, belongs to a dead worker.
fn stale(content: &str, modified: Option<SystemTime>, timeout: Duration) -> bool {
    let f: Vec<&str> = content.split_whitespace().collect();
    let (Some(h), Some(pid)) = (f.first(), f.get(1).and_then(|p| p.parse::<u32>().ok())) else {
        // Unreadable (its writer died between create and write): stale once old enough to
        // not be a claim being written right now.
        return modified
            .and_then(|m| m.elapsed().ok())
            .is_none_or(|e| e > Duration::from_secs(2));
    };
    if *h == host() {
        return start_time(pid).as_deref() != f.get(2).copied();
    }
    modified
        .and_then(|m| m.elapsed().ok())
        .is_some_and(|e| e > timeout)
}

/// A claim this worker made: the file and the exact content it wrote, which no other claim
/// has (its token).
#[derive(Debug, Clone)]
pub struct Claim {
    path: PathBuf,
    content: String,
    lost: Arc<AtomicBool>,
}

impl Claim {
    /// The claim file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the claim file still holds this claim (not taken over by another worker that
    /// took this one for dead). Read right before a result is committed.
    pub fn still_mine(&self) -> bool {
        let mine = std::fs::read_to_string(&self.path).is_ok_and(|c| c == self.content);
        if !mine {
            self.lost.store(true, Ordering::SeqCst);
        }
        mine
    }

    /// Whether the heartbeat (or [`Claim::still_mine`]) has seen the claim taken over.
    pub fn lost(&self) -> bool {
        self.lost.load(Ordering::SeqCst)
    }

    /// Who holds the claim file now (`host pid start token`), for messages.
    pub fn holder(&self) -> String {
        std::fs::read_to_string(&self.path)
            .map(|c| c.trim().to_string())
            .unwrap_or_else(|_| "none, released by its new holder".into())
    }
}

impl PartialEq for Claim {
    fn eq(&self, other: &Self) -> bool {
        self.path == other.path && self.content == other.content
    }
}

/// The answer of [`try_claim`].
#[derive(Debug, PartialEq)]
pub enum Claimed {
    /// This worker holds the claim now.
    Mine(Claim),
    /// A live worker holds it (its `host pid start`).
    Other(String),
}

/// Claim task `task`, taking over a stale claim. Taking over renames the stale claim to a
/// private name first and checks that it is still the one judged stale (another worker may
/// have taken it over meanwhile; its fresh claim is then put back), so two workers never
/// both hold a task (a worker taken for dead that wakes up finds another token in the claim:
/// [`Claim::still_mine`]).
pub fn try_claim(dir: &Path, task: usize) -> std::io::Result<Claimed> {
    let p = claim_path(dir, task);
    let content = format!("{} {}\n", me(), token());
    for _ in 0..4 {
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&p)
        {
            Ok(mut f) => {
                // A claim that cannot be written (a full disk) is removed, not left empty
                // for others to wait on until it looks abandoned.
                if let Err(e) = f.write_all(content.as_bytes()).and_then(|_| f.sync_all()) {
                    drop(f);
                    let _ = std::fs::remove_file(&p);
                    return Err(e);
                }
                return Ok(Claimed::Mine(Claim {
                    path: p,
                    content,
                    lost: Arc::default(),
                }));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(e) => return Err(e),
        }
        let seen = std::fs::read_to_string(&p).unwrap_or_default();
        let modified = std::fs::metadata(&p).and_then(|m| m.modified()).ok();
        if !stale(&seen, modified, heartbeat_timeout()) {
            return Ok(Claimed::Other(seen.trim().to_string()));
        }
        let private = dir
            .join("tasks")
            .join(format!(".{task:05}.claim.takeover{}", std::process::id()));
        if std::fs::rename(&p, &private).is_err() {
            continue; // someone else moved it first: look again
        }
        let moved = std::fs::read_to_string(&private).unwrap_or_default();
        if moved != seen {
            // Not the stale claim any more: a fresh one, put back (unless yet another exists).
            let _ = std::fs::hard_link(&private, &p);
            let _ = std::fs::remove_file(&private);
            return Ok(Claimed::Other(moved.trim().to_string()));
        }
        let _ = std::fs::remove_file(&private);
        // The dead worker may have been killed while staging the task's result: nobody else
        // writes its temporary name (`.NNNNN.json.tmpPID-HOST`), so it would stay forever.
        let mut who = seen.split_whitespace();
        if let (Some(h), Some(pid)) = (who.next(), who.next().and_then(|p| p.parse().ok())) {
            let path = super::dir::task_path(dir, task);
            let _ = std::fs::remove_file(crate::output::temporary_path_of(&path, h, pid));
        }
    }
    Ok(Claimed::Other("(claim contended)".into()))
}

/// Remove this worker's claim (after its result is written, or when it was not run); a claim
/// another worker has taken over is left to that worker.
pub fn release(claim: &Claim) {
    if claim.still_mine() {
        let _ = std::fs::remove_file(&claim.path);
    }
}

/// Refreshes the modification time of the claims this process holds, every quarter of the
/// heartbeat timeout, until dropped: a worker on another host sees them alive. A claim found
/// holding another worker's token (taken over while this process was silent) is not
/// refreshed but marked lost and dropped.
pub struct Heartbeat {
    held: Arc<Mutex<Vec<Claim>>>,
    stop: Arc<AtomicBool>,
}

impl Heartbeat {
    /// Start the heartbeat thread.
    pub fn start() -> Heartbeat {
        let held: Arc<Mutex<Vec<Claim>>> = Arc::default();
        let stop: Arc<AtomicBool> = Arc::default();
        let (h, s) = (held.clone(), stop.clone());
        let every = heartbeat_timeout() / 4;
        std::thread::spawn(move || {
            let tick = Duration::from_millis(100).min(every);
            let mut last = std::time::Instant::now();
            while !s.load(Ordering::Relaxed) {
                std::thread::sleep(tick);
                if last.elapsed() >= every {
                    last = std::time::Instant::now();
                    h.lock().unwrap().retain(|c| {
                        if !c.still_mine() {
                            return false;
                        }
                        if let Ok(f) = std::fs::File::options().append(true).open(&c.path) {
                            let _ = f.set_modified(SystemTime::now());
                        }
                        true
                    });
                }
            }
        });
        Heartbeat { held, stop }
    }

    /// Refresh this claim from now on.
    pub fn hold(&self, c: &Claim) {
        self.held.lock().unwrap().push(c.clone());
    }

    /// Stop refreshing this claim.
    pub fn drop_claim(&self, c: &Claim) {
        self.held.lock().unwrap().retain(|q| q != c);
    }
}

impl Drop for Heartbeat {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A claim of this process is live; one of a pid that does not exist on this host, or of
    /// this pid with another start time (a reused pid), is stale; another host's claim is
    /// stale only once older than the timeout.
    #[test]
    fn staleness() {
        let now = Some(SystemTime::now());
        let t = Duration::from_secs(60);
        assert!(!stale(&me(), now, t));
        let h = host();
        // pid_max is at most 2^22 on Linux: this pid cannot exist.
        assert!(stale(&format!("{h} 4194305 123"), now, t));
        assert!(stale(
            &format!("{h} {} not-my-start", std::process::id()),
            now,
            t
        ));
        let old = Some(SystemTime::now() - Duration::from_secs(120));
        assert!(!stale("other-host 1 1", now, t));
        assert!(stale("other-host 1 1", old, t));
    }

    /// Two claims of one task: the first wins, the second sees it; after release it can be
    /// claimed again; a dead worker's claim is taken over.
    #[test]
    fn claim_take_over_release() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("tasks")).unwrap();
        let Claimed::Mine(c) = try_claim(d.path(), 3).unwrap() else {
            panic!("the first claim wins")
        };
        assert!(matches!(try_claim(d.path(), 3).unwrap(), Claimed::Other(_)));
        release(&c);
        assert!(!claim_path(d.path(), 3).exists());
        std::fs::write(claim_path(d.path(), 4), format!("{} 4194305 1\n", host())).unwrap();
        let Claimed::Mine(c) = try_claim(d.path(), 4).unwrap() else {
            panic!("a dead worker's claim is taken over")
        };
        let text = std::fs::read_to_string(claim_path(d.path(), 4)).unwrap();
        assert!(text.starts_with(&format!("{} ", me())), "{text}");
        assert!(c.still_mine() && !c.lost());
    }

    /// Two claims of one process never hold the same content, so a claim made again after a
    /// take-over is told apart from the first.
    #[test]
    fn every_claim_has_its_own_token() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("tasks")).unwrap();
        let Claimed::Mine(a) = try_claim(d.path(), 1).unwrap() else {
            panic!()
        };
        release(&a);
        let Claimed::Mine(b) = try_claim(d.path(), 1).unwrap() else {
            panic!()
        };
        assert_ne!(a.content, b.content);
        assert!(
            !a.still_mine(),
            "an old claim of the same process is not the new one"
        );
        assert!(b.still_mine());
    }

    /// A claim from another host whose heartbeat stopped is taken over; its first holder
    /// (stood in for by a claim made here, then rewritten as the other host's) then sees it
    /// lost, and its release leaves the new holder's claim.
    #[test]
    fn a_claim_taken_over_is_lost_to_its_first_holder() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("tasks")).unwrap();
        let Claimed::Mine(first) = try_claim(d.path(), 2).unwrap() else {
            panic!()
        };
        let p = claim_path(d.path(), 2);
        // The first holder's claim as another host sees it: a foreign host, silent for twice
        // the heartbeat timeout.
        std::fs::write(&p, "other-host 1 1 t0\n").unwrap();
        let old = SystemTime::now() - 2 * heartbeat_timeout();
        std::fs::File::options()
            .append(true)
            .open(&p)
            .unwrap()
            .set_modified(old)
            .unwrap();
        let first = Claim {
            content: "other-host 1 1 t0\n".into(),
            ..first
        };
        assert!(first.still_mine());
        let Claimed::Mine(second) = try_claim(d.path(), 2).unwrap() else {
            panic!("a foreign claim silent past the timeout is stale")
        };
        assert!(!first.still_mine() && first.lost());
        release(&first);
        assert!(
            second.still_mine(),
            "the loser's release removed the new claim"
        );
        assert_eq!(std::fs::read_to_string(&p).unwrap(), second.content);
        release(&second);
        assert!(!p.exists());
    }
}
