//! The durable job store: one folder per job under `DATA/jobs/<id>/` holding the request as
//! submitted (`request.json`), the status record (`status.json`) and the job's output files
//! (`out/`, written by `job::run_to_dir`). A new job is made durable by the submission log
//! ([`super::submission_log`], one shared fdatasync) and its folder later; every later write
//! is atomic (temporary file, fsync, rename) and the folder is fsynced, so what a client was
//! told is on disk survives a crash.

use super::error::ServiceError;
use super::group_commit::GroupSync;
use super::record::JobRecord;
use super::submission_log::{Entry, SubmissionLog, LOG_NAME};
use crate::output::{report, write_atomic};
use std::collections::{BTreeMap, BTreeSet};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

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
    log: SubmissionLog,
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
        let log_path = data.join(LOG_NAME);
        let (log, entries) = SubmissionLog::open(&log_path).map_err(io_err(&log_path))?;
        let store = Self {
            jobs_dir,
            // from the process id: two API nodes on one queue allocate in the same
            // millisecond without taking the same id
            seq: AtomicU64::new(u64::from(std::process::id()).wrapping_mul(0x9e37) & 0xffff),
            jobs_dir_sync: GroupSync::default(),
            log,
            lock: std::sync::Mutex::new(Some(lock)),
        };
        let restored = store.replay(entries)?;
        if restored > 0 {
            tracing::info!(
                restored,
                "rebuilt from the submission log the job folders a crash cut short"
            );
        }
        Ok(store)
    }

    /// Applies the submission log's records after a stop: every job it accepted and did not
    /// delete has its folder, request and a status record (the logged one where the folder
    /// has none); a job it deleted has no folder. Then the log is emptied. Returns how many
    /// folders needed something rebuilt.
    fn replay(&self, entries: Vec<Entry>) -> Result<usize, ServiceError> {
        let mut live: BTreeMap<String, Option<(String, Box<JobRecord>)>> = BTreeMap::new();
        for e in entries {
            match e {
                Entry::Create {
                    id,
                    request,
                    status,
                } if valid_id(&id) => {
                    live.insert(id, Some((request, status)));
                }
                Entry::Delete { id } if valid_id(&id) => {
                    live.insert(id, None);
                }
                _ => {}
            }
        }
        let mut restored = 0;
        for (id, job) in &live {
            let dir = self.job_dir(id);
            let Some((request, status)) = job else {
                if dir.exists() {
                    std::fs::remove_dir_all(&dir).map_err(io_err(&dir))?;
                }
                continue;
            };
            let mut rebuilt = false;
            if !dir.exists() {
                std::fs::create_dir(&dir).map_err(io_err(&dir))?;
                rebuilt = true;
            }
            let req = dir.join(REQUEST);
            if std::fs::read(&req).ok().as_deref() != Some(request.as_bytes()) {
                write_atomic(&req, request.as_bytes()).map_err(out_err(&dir))?;
                rebuilt = true;
            }
            let st = dir.join(STATUS);
            let valid = std::fs::read(&st)
                .ok()
                .and_then(|b| serde_json::from_slice::<JobRecord>(&b).ok())
                .is_some_and(|r| r.id == *id);
            if !valid {
                self.save(status)?;
                rebuilt = true;
            }
            restored += usize::from(rebuilt);
        }
        // whatever the folders were, they are durable from here on
        self.log
            .checkpoint(|_| self.sync_everything(live.keys()))
            .map_err(io_err(&self.jobs_dir))?;
        Ok(restored)
    }

    /// Makes the folders of `ids` durable, and `jobs/` with them.
    fn sync_everything<'a>(&self, ids: impl IntoIterator<Item = &'a String>) -> io::Result<()> {
        #[cfg(target_os = "linux")]
        {
            // one flush of the whole file system instead of three per folder
            let _ = ids;
            let dir = std::fs::File::open(&self.jobs_dir)?;
            use std::os::fd::AsRawFd;
            // SAFETY: syncfs only reads the descriptor, which `dir` keeps open.
            if unsafe { libc::syncfs(dir.as_raw_fd()) } != 0 {
                return Err(io::Error::last_os_error());
            }
            Ok(())
        }
        #[cfg(not(target_os = "linux"))]
        {
            for id in ids {
                self.sync_folder(id)?;
            }
            sync_dir(&self.jobs_dir)
        }
    }

    /// fsyncs a job's request, status and folder (not `jobs/`).
    #[cfg(not(target_os = "linux"))]
    fn sync_folder(&self, id: &str) -> io::Result<()> {
        let dir = self.job_dir(id);
        for f in [REQUEST, STATUS] {
            std::fs::File::open(dir.join(f))?.sync_all()?;
        }
        sync_dir(&dir)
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
        self.log.forget(id).map_err(io_err(&self.jobs_dir))?;
        std::fs::rename(&dir, &trash).map_err(io_err(&dir))?;
        self.sync_jobs_dir()?;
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

    /// [`out_dir`](Self::out_dir) relative to the data directory: where the workers of the
    /// shared queue, given this directory as their store, write the job's files.
    pub fn out_key(id: &str) -> String {
        format!("jobs/{id}/out")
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

    /// Writes the request and the first status record into the folder `allocate` made and
    /// returns once the job is durable (through the submission log: see
    /// [`super::submission_log`]). Returns the bytes the folder takes.
    pub fn create(&self, rec: &JobRecord, request: &str) -> Result<u64, ServiceError> {
        let dir = self.job_dir(&rec.id);
        let status = status_bytes(rec, &dir)?;
        // written before the log record: a checkpoint that empties the log once the record
        // is in it must find them there to make durable
        for (name, bytes) in [(REQUEST, request.as_bytes()), (STATUS, &status[..])] {
            let p = dir.join(name);
            std::fs::write(&p, bytes).map_err(io_err(&p))?;
        }
        self.log.create(rec, request).map_err(io_err(&dir))?;
        if self.log.wants_checkpoint() {
            self.log
                .checkpoint(|pending| self.sync_everything(pending))
                .map_err(io_err(&self.jobs_dir))?;
        }
        Ok((request.len() + status.len()) as u64)
    }

    /// Makes the folder of a job another API node submitted (adopted from the shared
    /// queue, with its id) and stores it as [`create`](Self::create) does; a folder left
    /// by an adoption that failed half-way is taken over. Returns the bytes written.
    pub fn adopt(&self, rec: &JobRecord, request: &str) -> Result<u64, ServiceError> {
        let dir = self.job_dir(&rec.id);
        std::fs::create_dir_all(&dir).map_err(io_err(&dir))?;
        self.create(rec, request)
    }

    /// Persists a status record (atomically). A job's first save after its creation makes
    /// its folder durable, so the submission log no longer needs its record.
    pub fn save(&self, rec: &JobRecord) -> Result<(), ServiceError> {
        let dir = self.job_dir(&rec.id);
        let bytes = status_bytes(rec, &dir)?;
        write_atomic(&dir.join(STATUS), &bytes).map_err(out_err(&dir))?;
        sync_dir(&dir).map_err(io_err(&dir))?;
        if self.log.is_pending(&rec.id) {
            let req = dir.join(REQUEST);
            std::fs::File::open(&req)
                .and_then(|f| f.sync_all())
                .map_err(io_err(&req))?;
            self.sync_jobs_dir()?;
            self.log.durable(&rec.id).map_err(io_err(&self.jobs_dir))?;
        }
        Ok(())
    }

    /// fsyncs `jobs/`, shared with concurrent callers.
    fn sync_jobs_dir(&self) -> Result<(), ServiceError> {
        self.jobs_dir_sync
            .sync(|| sync_dir(&self.jobs_dir))
            .map_err(io_err(&self.jobs_dir))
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

fn status_bytes(rec: &JobRecord, dir: &Path) -> Result<Vec<u8>, ServiceError> {
    serde_json::to_vec_pretty(rec).map_err(|e| ServiceError::Store {
        path: dir.to_path_buf(),
        source: io::Error::other(e),
    })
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
    use super::super::record::JobStatus;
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

    fn queued(id: &str) -> JobRecord {
        serde_json::from_value(serde_json::json!({
            "id": id, "name": "t", "status": "queued", "created_unix_ms": 1,
            "sections_total": 2, "samples_per_section": 4,
            "outputs": { "exr": true, "png": false, "spectra": true },
            "attempts": 0, "resumed_sections": 0, "sections_done": [], "render_seconds": 0.0,
        }))
        .unwrap()
    }

    #[test]
    fn what_a_crash_lost_of_acknowledged_folders_comes_back_from_the_log() {
        let tmp = std::env::temp_dir().join(format!("lsfm-store-log-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        let store = Store::open(&tmp).unwrap();
        let mut ids = Vec::new();
        for k in 0..4 {
            let id = store.allocate(5000).unwrap();
            let bytes = store
                .create(&queued(&id), &format!("{{\"job\":{k}}}"))
                .unwrap();
            assert_eq!(
                bytes,
                store.job_bytes(&id),
                "create reports the folder's bytes"
            );
            ids.push(id);
        }
        // job 3 starts (its first save makes its folder durable); job 2 is deleted
        let mut running = queued(&ids[3]);
        running.status = JobStatus::Running;
        store.save(&running).unwrap();
        store.delete(&ids[2]).unwrap();
        drop(store);
        let dir = |id: &String| tmp.join("jobs").join(id);
        // what a power cut could leave of writes never fsynced: job 0's folder gone, job
        // 1's files empty, job 2's deletion undone
        std::fs::remove_dir_all(dir(&ids[0])).unwrap();
        std::fs::write(dir(&ids[1]).join(REQUEST), b"").unwrap();
        std::fs::remove_file(dir(&ids[1]).join(STATUS)).unwrap();
        std::fs::create_dir(dir(&ids[2])).unwrap();
        std::fs::write(dir(&ids[2]).join(REQUEST), b"{}").unwrap();

        let store = Store::open(&tmp).unwrap();
        for (k, id) in ids.iter().enumerate().take(2) {
            assert_eq!(store.request(id).unwrap(), format!("{{\"job\":{k}}}"));
        }
        assert!(!dir(&ids[2]).exists(), "a deleted job stays deleted");
        let recs = store.load_all().unwrap();
        let got: Vec<_> = recs.iter().map(|r| (r.id.clone(), r.status)).collect();
        assert_eq!(
            got,
            vec![
                (ids[0].clone(), JobStatus::Queued),
                (ids[1].clone(), JobStatus::Queued),
                (ids[3].clone(), JobStatus::Running),
            ],
            "job 3 keeps the status saved after its creation"
        );
        assert_eq!(std::fs::metadata(tmp.join(LOG_NAME)).unwrap().len(), 0);
        drop(store);
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
