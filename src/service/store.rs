//! The durable job store: one folder per job under `DATA/jobs/<id>/` holding the request as
//! submitted (`request.json`), the status record (`status.json`) and the job's output files
//! (`out/`, written by `job::run_to_dir`). Every write is atomic (temporary file, fsync,
//! rename) and the folder is fsynced, so what a client was told is on disk survives a crash.

use super::error::ServiceError;
use super::record::JobRecord;
use crate::output::{report, write_atomic};
use std::collections::BTreeSet;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};

const REQUEST: &str = "request.json";
const STATUS: &str = "status.json";
/// Prefix of a job folder being deleted (renamed first, so a deletion cut short by a crash
/// never brings the job back; what is left is removed at the next start).
const TRASH_PREFIX: &str = ".deleted-";

/// The job folders on local disk.
#[derive(Debug)]
pub struct Store {
    jobs_dir: PathBuf,
    seq: AtomicU64,
    jobs_dir_sync: GroupSync,
    /// `DATA/lsfm.lock`, held until the store is dropped or the server has shut down: two servers on one data directory would both resume the same
    /// jobs.
    lock: std::sync::Mutex<Option<DataDirLock>>,
}

/// The data directory's lock: a POSIX record lock on `DATA/lsfm.lock` against other
/// processes (unlike `flock`, it is not shared with a child between fork and exec, so it
/// comes free the moment it is dropped), and a process-wide set against a second server in
/// the same process (record locks do not conflict within one process).
#[derive(Debug)]
pub struct DataDirLock {
    dir: PathBuf,
    _file: std::fs::File,
}

static LOCKED_HERE: std::sync::Mutex<std::collections::BTreeSet<PathBuf>> =
    std::sync::Mutex::new(std::collections::BTreeSet::new());

impl Drop for DataDirLock {
    fn drop(&mut self) {
        if let Ok(mut here) = LOCKED_HERE.lock() {
            here.remove(&self.dir);
        }
        // closing the file releases the record lock
    }
}

/// Takes the data directory's lock, or says which process holds it.
fn lock_data_dir(data: &Path) -> Result<DataDirLock, ServiceError> {
    use std::io::{Read, Seek, Write};
    use std::os::fd::AsRawFd;
    let dir = data.canonicalize().map_err(io_err(data))?;
    let path = dir.join("lsfm.lock");
    let in_use = |holder: &str| {
        ServiceError::Config(format!(
            "the data directory {} is in use by another lsfm serve (pid {holder}): give each server its own --data",
            data.display()
        ))
    };
    let mut here = LOCKED_HERE
        .lock()
        .map_err(|_| ServiceError::Config("the data directory lock table is poisoned".into()))?;
    if here.contains(&dir) {
        return Err(in_use(&std::process::id().to_string()));
    }
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(io_err(&path))?;
    // SAFETY: a zeroed flock struct is a valid value; fcntl reads the one struct passed.
    let locked = unsafe {
        let mut l: libc::flock = std::mem::zeroed();
        l.l_type = libc::F_WRLCK as libc::c_short;
        l.l_whence = libc::SEEK_SET as libc::c_short;
        libc::fcntl(f.as_raw_fd(), libc::F_SETLK, &l) == 0
    };
    if !locked {
        let mut holder = String::new();
        let _ = f.read_to_string(&mut holder);
        return Err(in_use(holder.trim()));
    }
    let pid = std::process::id().to_string();
    let written = f
        .set_len(0)
        .and_then(|_| f.rewind())
        .and_then(|_| f.write_all(pid.as_bytes()));
    written.map_err(io_err(&path))?;
    here.insert(dir.clone());
    Ok(DataDirLock { dir, _file: f })
}

/// Group commit of the fsync of one directory: concurrent callers share one fsync that
/// started after they asked (every submission needs the `jobs/` folder synced after its
/// `create_dir`; fsyncs of one directory serialise, so sharing them keeps latency flat).
#[derive(Debug, Default)]
struct GroupSync {
    // A std Mutex + Condvar: called from blocking threads only; held for a few integer
    // updates, never across the fsync itself.
    state: Mutex<SyncState>,
    cv: Condvar,
}

#[derive(Debug, Default)]
struct SyncState {
    requested: u64,
    done: u64,
    syncing: bool,
}

impl GroupSync {
    fn sync(&self, dir: &Path) -> io::Result<()> {
        let lock = || self.state.lock().unwrap_or_else(|p| p.into_inner());
        let mut g = lock();
        g.requested += 1;
        let ticket = g.requested;
        loop {
            if g.done >= ticket {
                return Ok(());
            }
            if !g.syncing {
                g.syncing = true;
                let target = g.requested;
                drop(g);
                let r = sync_dir(dir);
                let mut g2 = lock();
                g2.syncing = false;
                if r.is_ok() {
                    g2.done = g2.done.max(target);
                }
                drop(g2);
                self.cv.notify_all();
                return r;
            }
            g = self.cv.wait(g).unwrap_or_else(|p| p.into_inner());
        }
    }
}

/// Whether `id` has the shape of a job id (so it can never name a path outside the store).
pub fn valid_id(id: &str) -> bool {
    id.len() == 16
        && id
            .bytes()
            .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> ServiceError + '_ {
    move |source| ServiceError::Store {
        path: path.to_path_buf(),
        source,
    }
}

impl Store {
    /// Opens (creating if needed) the store under `data`.
    pub fn open(data: &Path) -> Result<Self, ServiceError> {
        let jobs_dir = data.join("jobs");
        std::fs::create_dir_all(&jobs_dir).map_err(io_err(&jobs_dir))?;
        let lock = lock_data_dir(data)?;
        Ok(Self {
            jobs_dir,
            seq: AtomicU64::new(0),
            jobs_dir_sync: GroupSync::default(),
            lock: std::sync::Mutex::new(Some(lock)),
        })
    }

    /// Start-up clean-up, before the jobs are loaded: temporary files left by writes a crash
    /// (or a full disk) cut short; job folders without a status record, which a crash or an
    /// error between `allocate` and `create` left (never acknowledged: the client got no
    /// 202); and folders whose deletion a crash interrupted. Returns how many of each went.
    pub fn sweep(&self) -> Result<SweepReport, ServiceError> {
        let mut report = SweepReport::default();
        let entries = std::fs::read_dir(&self.jobs_dir).map_err(io_err(&self.jobs_dir))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = entry.path();
            if name.starts_with(TRASH_PREFIX) {
                if std::fs::remove_dir_all(&path).is_ok() {
                    report.deleted_folders += 1;
                }
                continue;
            }
            if !valid_id(&name) {
                continue;
            }
            if !path.join(STATUS).exists() {
                if std::fs::remove_dir_all(&path).is_ok() {
                    report.incomplete_folders += 1;
                }
                continue;
            }
            report.temp_files +=
                remove_temp_files_in(&path) + remove_temp_files_in(&path.join("out"));
        }
        Ok(report)
    }

    /// Removes a job's temporary files (those of writes that failed, which `write_atomic`
    /// removes itself unless the process died first).
    pub fn remove_temp_files(&self, id: &str) -> usize {
        let dir = self.job_dir(id);
        remove_temp_files_in(&dir) + remove_temp_files_in(&dir.join("out"))
    }

    /// Removes a folder `allocate` made whose `create` failed (the submission was refused).
    pub fn discard(&self, id: &str) {
        let _ = std::fs::remove_dir_all(self.job_dir(id));
    }

    /// Deletes a job's folder: renamed out of the store first (atomic: the job is gone
    /// from the next start on), then removed.
    pub fn delete(&self, id: &str) -> Result<(), ServiceError> {
        let dir = self.job_dir(id);
        let trash = self.jobs_dir.join(format!("{TRASH_PREFIX}{id}"));
        std::fs::rename(&dir, &trash).map_err(io_err(&dir))?;
        self.jobs_dir_sync
            .sync(&self.jobs_dir)
            .map_err(io_err(&self.jobs_dir))?;
        std::fs::remove_dir_all(&trash).map_err(io_err(&trash))
    }

    /// Bytes a job's folder takes (its files' lengths).
    pub fn job_bytes(&self, id: &str) -> u64 {
        tree_bytes(&self.job_dir(id))
    }

    /// Bytes the files of section k of a job take (counted as each section lands, so the
    /// store's size needs no walk of the folder per section).
    pub fn section_bytes(&self, id: &str, k: usize) -> u64 {
        let out = self.out_dir(id);
        [
            crate::output::section_exr_name(k),
            crate::output::section_png_name(k),
            crate::output::stack_spill_name(k),
            report::section_record_name(k),
        ]
        .iter()
        .filter_map(|n| std::fs::metadata(out.join(n)).ok())
        .map(|m| m.len())
        .sum()
    }

    /// Lets another server have the data directory (called once this one has shut down:
    /// its handles on the store may outlive it a moment, the lock should not).
    pub fn release_lock(&self) {
        if let Ok(mut l) = self.lock.lock() {
            l.take();
        }
    }

    pub fn job_dir(&self, id: &str) -> PathBuf {
        self.jobs_dir.join(id)
    }

    /// Where the job's output files go.
    pub fn out_dir(&self, id: &str) -> PathBuf {
        self.job_dir(id).join("out")
    }

    /// Creates a fresh job folder and returns its id: 12 hex digits of Unix milliseconds
    /// and 4 of a sequence number, so ids sort by submission time. `create_dir` (not
    /// `create_dir_all`) makes the id unique even across processes.
    pub fn allocate(&self, now_ms: u64) -> Result<String, ServiceError> {
        loop {
            let seq = self.seq.fetch_add(1, Ordering::Relaxed) & 0xffff;
            let id = format!("{:012x}{seq:04x}", now_ms & 0xffff_ffff_ffff);
            let dir = self.job_dir(&id);
            match std::fs::create_dir(&dir) {
                Ok(()) => return Ok(id),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(io_err(&dir)(e)),
            }
        }
    }

    /// Writes the request and the first status record, durably.
    pub fn create(&self, rec: &JobRecord, request: &str) -> Result<(), ServiceError> {
        let dir = self.job_dir(&rec.id);
        write_atomic(&dir.join(REQUEST), request.as_bytes()).map_err(out_err(&dir))?;
        self.save(rec)?;
        self.jobs_dir_sync
            .sync(&self.jobs_dir)
            .map_err(io_err(&self.jobs_dir))
    }

    /// Persists a status record (atomically).
    pub fn save(&self, rec: &JobRecord) -> Result<(), ServiceError> {
        let dir = self.job_dir(&rec.id);
        let bytes = serde_json::to_vec_pretty(rec).map_err(|e| ServiceError::Store {
            path: dir.clone(),
            source: io::Error::other(e),
        })?;
        write_atomic(&dir.join(STATUS), &bytes).map_err(out_err(&dir))?;
        sync_dir(&dir).map_err(io_err(&dir))
    }

    /// The request text as submitted.
    pub fn request(&self, id: &str) -> Result<String, ServiceError> {
        let p = self.job_dir(id).join(REQUEST);
        std::fs::read_to_string(&p).map_err(io_err(&p))
    }

    /// Every job on disk, oldest first, with its finished sections rebuilt from the
    /// renderer's state file (a section counts when it is recorded there and, for jobs that
    /// write EXR, its EXR is present: the same rule `run_to_dir` applies when resuming).
    /// Folders without a readable record (a crash between `allocate` and `create`) are
    /// skipped with a warning.
    pub fn load_all(&self) -> Result<Vec<JobRecord>, ServiceError> {
        let mut out = Vec::new();
        let entries = std::fs::read_dir(&self.jobs_dir).map_err(io_err(&self.jobs_dir))?;
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if !valid_id(&name) {
                continue;
            }
            let path = entry.path().join(STATUS);
            let rec = std::fs::read(&path)
                .ok()
                .and_then(|b| serde_json::from_slice::<JobRecord>(&b).ok());
            match rec {
                Some(mut rec) if rec.id == name => {
                    rec.sections_done = self.finished_sections(&rec);
                    out.push(rec);
                }
                _ => {
                    tracing::warn!(dir = %entry.path().display(), "skipping a job folder without a valid status.json")
                }
            }
        }
        out.sort_by(|a, b| a.id.cmp(&b.id));
        Ok(out)
    }

    fn finished_sections(&self, rec: &JobRecord) -> BTreeSet<usize> {
        report::finished_sections(&self.out_dir(&rec.id), rec.sections_total, rec.outputs.exr)
    }
}

/// What [`Store::sweep`] removed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SweepReport {
    pub temp_files: usize,
    pub incomplete_folders: usize,
    pub deleted_folders: usize,
}

/// Removes the temporary files (see [`crate::output::TEMP_SUFFIX`]) directly in `dir`.
fn remove_temp_files_in(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_str()
                .is_some_and(|n| n.ends_with(crate::output::TEMP_SUFFIX))
        })
        .filter(|e| std::fs::remove_file(e.path()).is_ok())
        .count()
}

/// The lengths of the files under `dir` (symbolic links not followed).
fn tree_bytes(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    entries
        .flatten()
        .filter_map(|e| {
            let m = e.metadata().ok()?;
            Some(if m.is_dir() {
                tree_bytes(&e.path())
            } else {
                m.len()
            })
        })
        .sum()
}

/// An output write's error as the store's, keeping its I/O kind (a full disk stays one).
fn out_err(dir: &Path) -> impl FnOnce(crate::output::OutputError) -> ServiceError + '_ {
    move |e| {
        let source = match &e {
            crate::output::OutputError::Io { source, .. } => {
                io::Error::new(source.kind(), e.to_string())
            }
            _ => io::Error::other(e.to_string()),
        };
        ServiceError::Store {
            path: dir.to_path_buf(),
            source,
        }
    }
}

/// fsyncs a directory so a rename or a new entry in it is durable.
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        std::fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_are_unique_sortable_and_path_safe() {
        let tmp = std::env::temp_dir().join(format!("lsfm-store-{}", std::process::id()));
        let store = Store::open(&tmp).unwrap();
        let a = store.allocate(1000).unwrap();
        let b = store.allocate(1000).unwrap();
        let c = store.allocate(2000).unwrap();
        assert!(a < b && b < c, "{a} {b} {c}");
        assert!(valid_id(&a) && valid_id(&c));
        assert!(!valid_id("../../etc/passwd"));
        assert!(!valid_id("00000000000003E8"));
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
